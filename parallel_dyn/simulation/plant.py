"""The simulated plant: a private copy of the robot's model with its constraints set up for
`pin.constraintDynamics`, and one control period of it in Python (the definition that the compiled
plant step of parallel_dyn.native follows operation by operation).

Plant equations: M a + b = S^T sat(tau_a) - tau_friction(v) + tau_s(q, v) + tau_ext(t) + J_c^T lam
(closures; tau_s the joint springs, dampers and dry friction, dynamics.joint_spring_forces, the friction
smoothed by the run's v_smooth, options.friction_smoothing), with Baumgarte drift
correction inside the KKT solve (`dynamics.kkt_dynamics` for a robot with joint couplings or masked
points, which constraintDynamics has no model for); semi-implicit Euler v+ = v + h a, q+ = q (+) h v+.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .. import closure, kinematics
from ..dynamics import (ForwardDynamicsSettings, has_joint_forces, kkt_dynamics, init_constraint_dynamics,
                        joint_spring_forces)
from ..errors import InputError
from ..robot import Robot, copy_rigid_constraint_models
from .options import Payload, SimulationOptions, friction_smoothing


def constraint_dynamics_lacks(robot) -> str | None:
    """Why `pin.constraintDynamics` (the closed-chain plant, compiled or Python) cannot hold `robot`'s
    constraint rows, or None: joint couplings and masked points have no form in Pinocchio's constraint
    models (a masked point's three rows would over-constrain its loop). The Python plant then solves the
    KKT system over every row (`dynamics.kkt_dynamics`); the generic reduced plant holds them."""
    masked = [c.spec.name for c in robot.closures if c.spec.type == "masked_point"]
    parts = ([f"joint couplings ({', '.join(c.spec.name for c in robot.couplings)})"] if robot.couplings else []) + \
            ([f"masked points ({', '.join(masked)})"] if masked else [])
    return None if not parts else f"constraintDynamics has no model for {robot.name}'s {' and '.join(parts)}"


class Plant:
    """A run's plant: `model` (a private copy: a payload edits its inertias), `data`, the constraint
    models with the Baumgarte gains of `settings`, their datas and the proximal settings."""

    def __init__(self, robot: Robot, settings: ForwardDynamicsSettings):
        self.robot = robot
        self.model = pin.Model(robot.model)
        self.data = self.model.createData()
        self.constraint_models = copy_rigid_constraint_models(robot)
        self.constraint_datas, self.prox = init_constraint_dynamics(self.model, self.data, self.constraint_models,
                                                                    settings)
        self.settings = settings

    def check_mass_matrix(self, q):
        """Raise InputError when the tree's mass matrix at q is singular: such a model can serve as a
        controller's nominal model, not as a plant."""
        if np.linalg.eigvalsh(pin.crba(self.model, self.data, q)).min() <= 1e-12:
            raise InputError(f"{self.robot.name}: the tree's mass matrix is singular (massless bodies such as "
                             f"the simplified forearms); this model can serve as a controller's nominal model, "
                             f"not as a plant")

    def add_payload(self, payload: Payload):
        """Add `payload` to this plant's model (from now on)."""
        add_payload(self.model, self.robot, payload)


def add_payload(model: pin.Model, robot: Robot, payload: Payload):
    """Add the rigid `payload` (mass [kg], inertia about its CoM [kg m^2] and CoM [m] in the task link's
    frame) to the inertia of the joint that carries `robot`'s task frame, in `model` (edited in place:
    pass a copy to keep the robot's own model)."""
    f = robot.model.frames[robot.task_frame_id]
    Y = pin.Inertia(payload.mass, np.asarray(payload.com, float), np.asarray(payload.inertia, float))
    model.inertias[f.parentJoint] = model.inertias[f.parentJoint] + f.placement.act(Y)


class PythonPlantStep:
    """One control period of the plant in Python: saturation, friction, disturbance and task wrench,
    the moving base's gravity g0 - a(t), `constraintDynamics` and semi-implicit Euler for every substep. The state is `q`, `v` (new arrays
    after each step; `set_state` replaces them); after `step`: `tau_applied` (the saturated efforts
    [N m or N]) and `t_end` [s]."""

    def __init__(self, plant: Plant, o: SimulationOptions, q, v, h: float, limit):
        robot = plant.robot
        self.m, self.d, self.cms, self.cds, self.prox = (plant.model, plant.data, plant.constraint_models,
                                                          plant.constraint_datas, plant.prox)
        self.frame = robot.task_frame_id
        self.q, self.v, self.h = q, v, h
        self.substeps, self.v_max, self.v_max2 = o.substeps, o.v_max, o.v_max ** 2
        self.friction, self.disturbance, self.task_wrench = o.friction, o.disturbance, o.task_wrench
        self.limit, self.neg_limit = limit, None if limit is None else -limit
        self.ia = robot.idx_va
        self.S = robot.S if robot.tendon_actuated else None  # a tendon: tau = S^T tau_a
        self.springs, self.v_smooth = has_joint_forces(robot), friction_smoothing(o)
        self.robot = robot
        if constraint_dynamics_lacks(robot):  # rows constraintDynamics has no model for: the KKT solve over every row
            rd = robot.create_data()
            rd.data = self.d  # (the plant's model: a payload is seen)
            robot_m = _ModelView(robot, self.m)
            self.dynamics = lambda m, d, q, v, tau, cms, cds, prox: kkt_dynamics(robot_m, rd, q, v, tau,
                                                                                     plant.settings)
        else:
            self.dynamics = pin.constraintDynamics
        self.tau_full = np.zeros(plant.model.nv)
        self.tau_applied = None
        self.read_task = kinematics.task_reader(robot)
        self.t_end = 0.0
        self.base, self.g0 = o.base_acceleration, plant.model.gravity.linear.copy()

    def step(self, tau_a, x_out, t: float) -> bool:
        """Hold tau_a over the period that starts at t [s], writing the task coordinates at its start
        into x_out (n_task,) unless it is None; False when v diverged (non-finite, or |v|_inf > v_max),
        the state then left as computed for the caller's message."""
        m, d, cms, cds, prox = self.m, self.d, self.cms, self.cds, self.prox
        if self.limit is not None:  # (np.clip costs several times more on short vectors)
            tau_a = np.minimum(np.maximum(tau_a, self.neg_limit), self.limit)
        self.tau_applied = tau_a
        if self.S is None:
            self.tau_full[self.ia] = tau_a
        else:
            self.tau_full = self.S.T @ tau_a
        q, v, h = self.q, self.v, self.h
        friction, disturbance, task_wrench, base = self.friction, self.disturbance, self.task_wrench, self.base
        for sub in range(self.substeps):
            if base is not None:  # in the ground frame, the ground's acceleration is a change of gravity
                m.gravity.linear = self.g0 - np.asarray(base(t), float)
            tau = self.tau_full
            if friction is not None:
                tau = tau - friction(v)
            if self.springs:
                tau = tau + joint_spring_forces(self.robot, q, v, self.v_smooth)
            if disturbance is not None:
                tau = tau + disturbance(t)
            if task_wrench is not None:  # tau_ext = J^T F, J the task frame's world-aligned Jacobian
                Jf = pin.computeFrameJacobian(m, d, q, self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                tau = tau + Jf.T @ np.asarray(task_wrench(t), float)
            a = self.dynamics(m, d, q, v, tau, cms, cds, prox)
            if x_out is not None and sub == 0:  # constraintDynamics left the placements of q in d
                self.read_task(m, d, q, x_out)
            v = v + h * a
            q = pin.integrate(m, q, h * v)
            t += h
        self.q, self.v, self.t_end = q, v, t
        # |v|_inf <= |v|_2: one dot product clears the common case; NaN fails the comparison
        return v.dot(v) <= self.v_max2 or (np.isfinite(v).all() and np.abs(v).max() <= self.v_max)

    def set_state(self, q, v):
        """Continue from (q, v)."""
        self.q, self.v = q, v


class _ModelView:
    """A robot seen with another Pinocchio model (the plant's copy, a payload added to it)."""

    def __init__(self, robot, model):
        self._robot, self.model = robot, model

    def __getattr__(self, name):
        return getattr(self._robot, name)


PROJECTION_ITERATIONS = 2  # minimal-norm position corrections of project_state (the compiled projection's too)


def project_state(robot: Robot, rd, q, v, iterations: int = PROJECTION_ITERATIONS):
    """(q, v) moved to the nearest closure-consistent state (minimal-norm corrections; q [rad or m],
    v [rad/s or m/s])."""
    for _ in range(iterations):
        r, J = closure.residual_and_jacobian(robot, rd, q)
        q = pin.integrate(robot.model, q, -np.linalg.lstsq(J, r, rcond=1e-10)[0])
    _, J = closure.residual_and_jacobian(robot, rd, q)
    v = v - np.linalg.lstsq(J, J @ v, rcond=1e-10)[0]
    return q, v
