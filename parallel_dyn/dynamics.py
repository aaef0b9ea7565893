"""Closed-chain dynamics: inverse dynamics with constraint forces, the actuated-space model
M(q) qdd_a + c(q, qd) + g(q) = tau_a (spec 01 eq 29 form), its task-space form, and constrained
forward dynamics.

Tree equations (closures cut): M a + b(q, v) = S^T tau_a + tau_s(q, v) + J_c^T lam, with tau_s the
described joint springs, dampers and dry friction (`joint_spring_forces`) and J_c the closure Jacobian of
`closure.py` (new-family sign). `lam` for a closure is the force [N] (and moment [N m] for a weld)
applied by the closure on link2's anchor, expressed in link1's anchor frame (minus that on link1).
Units: tau_a in N m (revolute) or N (prismatic).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import closure, kinematics
from .errors import InputError, SimulationDiverged, SingularityError
from .robot import Robot, RobotData, check_data
from .validate import vector


# [rad/s or m/s] the described dry friction Fc sign(v) is smoothed as Fc tanh(v / DRY_FRICTION_V_SMOOTH),
# as simulation.Friction's default: smooth for the explicit integrators, within 1e-3 of Fc beyond 4 mrad/s
DRY_FRICTION_V_SMOOTH = 1e-3


def joint_spring_forces(robot: Robot, q, v=None, v_smooth=DRY_FRICTION_V_SMOOTH, friction=True) -> np.ndarray:
    """The joint efforts (nv,) of the described springs, dampers and dry friction: -stiffness (q -
    reference) - damping v - Fc tanh(v / v_smooth) on each joint that has them (`<spring>`, URDF
    `<dynamics damping friction>`; `v_smooth` [rad/s or m/s]); without v, the springs only; without
    `friction`, no dry friction."""
    iq, iv, k, q0, d = robot.springs
    tau = np.zeros(robot.nv)
    if iv.size:
        tau[iv] = -k * (np.asarray(q)[iq] - q0) - (0.0 if v is None else d * np.asarray(v)[iv])
    fv, fc = robot.dry_friction
    if v is not None and friction and fv.size:
        tau[fv] -= fc * np.tanh(np.asarray(v)[fv] / v_smooth)
    return tau


def has_joint_forces(robot: Robot) -> bool:
    """Whether the robot has joint springs, dampers or dry friction (`joint_spring_forces` is not 0)."""
    return bool(robot.springs[0].size or robot.dry_friction[0].size)


def spring_energy(robot: Robot, q) -> float:
    """Potential energy of the joint springs [J]: sum of stiffness (q - reference)^2 / 2."""
    iq, _, k, q0, _ = robot.springs
    return float(0.5 * np.sum(k * (np.asarray(q)[iq] - q0) ** 2))


def unactuated_dofs(robot: Robot) -> tuple:
    """The robot's degrees of freedom beyond its actuators and idle DOFs, each named by the passive joint
    that moves most in it (pivoted QR of the motions the locked motors allow, at the assembled home),
    cached: () for a fully actuated robot."""
    return kinematics.unactuated_dofs(robot)


@dataclass
class InverseDynamicsResult:
    tau_a: np.ndarray  # actuator efforts, actuated order
    lam: np.ndarray  # stacked closure forces (nc,), see module docstring
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def closure_forces(self, robot: Robot) -> dict:
        """{closure name: force (3,) or wrench (6,) [N, N m]} in link1's anchor frame."""
        return {c.spec.name: self.lam[c.rows] for c in robot.closures}


def check_parallel_singularity(robot: Robot, rd: RobotData, q, Jc, what: str, singular: str = "refuse") -> float:
    """The type-II condition number at q (`kinematics.passive_conditioning` of the closure Jacobian Jc):
    beyond kinematics.MAX_CONDITION refused or warned per `singular` ("refuse", "warn", "ignore"; as
    `kinematics.refuse_singular`), beyond kinematics.WARN_CONDITION a SingularityWarning (unless "ignore"):
    efforts and closure forces grow like it (a robot 1e-3 deg of yaw from such a singularity: 2.6e5 N)."""
    if singular == "ignore":
        return float("nan")
    cond = kinematics.passive_conditioning(robot, Jc)
    if cond > kinematics.MAX_CONDITION or singular not in ("refuse", "warn"):
        kinematics.refuse_singular(robot, rd, q, "II", what, singular)  # names the joint; raises or warns
    elif cond > kinematics.WARN_CONDITION:
        warnings.warn(f"{robot.name}: {what}: near a parallel (type-II) singularity, condition number {cond:.3g} > "
                      f"{kinematics.WARN_CONDITION:g} (kinematics.WARN_CONDITION): efforts and closure forces grow "
                      f"like it", kinematics.SingularityWarning, stacklevel=3)
    return cond


def inverse_dynamics(robot: Robot, rd: RobotData, q, v, a, singular: str = "refuse") -> InverseDynamicsResult:
    """Actuator efforts and closure forces for a closure-consistent state (q, v, a).

    tau_a = G^T rnea(q, v, a) (null-space projection: J_c G = 0 removes lam); lam from
    J_c^T lam = rnea - S^T tau_a (least squares; minimum norm when closures are redundant).
    Near a parallel (type-II) singularity: a SingularityWarning, and `singular` ("refuse", "warn",
    "ignore") beyond kinematics.MAX_CONDITION (`check_parallel_singularity`).
    """
    check_data(robot, rd)
    kinematics.require_actuated(robot, "inverse dynamics")  # before its singularity test: no G exists
    q = vector(q, robot.nq, "q")
    v = vector(v, robot.nv, "v")
    a = vector(a, robot.nv, "a")
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    check_parallel_singularity(robot, rd, q, Jc, "inverse dynamics", singular)
    G = kinematics.velocity_map(robot, rd, q, Jc)
    spring = joint_spring_forces(robot, q, v)  # what the springs, dampers and friction give, the motors need not
    tau_tree = pin.rnea(robot.model, rd.data, q, v, a) - spring
    if kinematics.idle_dofs(robot):
        # Idle internal DOFs carry no effort: give them the acceleration for which N^T rnea = 0
        N = kinematics.idle_basis(robot, rd, q, Jc)
        if N.shape[1]:
            MN = pin.crba(robot.model, rd.data, q) @ N
            a = a - N @ np.linalg.solve(N.T @ MN, N.T @ tau_tree)
            tau_tree = pin.rnea(robot.model, rd.data, q, v, a) - spring
    tau_a = G.T @ tau_tree
    lam = np.linalg.lstsq(Jc.T, tau_tree - robot.S.T @ tau_a, rcond=None)[0] if robot.nc else np.zeros(0)
    return InverseDynamicsResult(tau_a, lam, q, v, a)


def inverse_dynamics_actuated(robot: Robot, rd: RobotData, qa, va, aa, q_guess=None) -> InverseDynamicsResult:
    """Inverse dynamics for an actuated-joint motion (positions, velocities, accelerations)."""
    q = kinematics.complete_configuration(robot, rd, qa, q_guess)
    G = kinematics.velocity_map(robot, rd, q)
    v = G @ vector(va, robot.n_act, "va")
    a = kinematics.complete_acceleration(robot, rd, q, v, aa, G)
    return inverse_dynamics(robot, rd, q, v, a)


def inverse_dynamics_task(robot: Robot, rd: RobotData, x, xd, xdd, q_guess=None) -> InverseDynamicsResult:
    """Inverse dynamics for a task-space motion (pose, velocity, acceleration in task coordinates)."""
    _, q = kinematics.inverse_kinematics(robot, rd, x, q_guess)
    v = kinematics.task_to_joint_velocity(robot, rd, q, xd)
    a = kinematics.task_to_joint_acceleration(robot, rd, q, v, xdd)
    return inverse_dynamics(robot, rd, q, v, a)


@dataclass
class ActuatedModel:
    """tau_a = M qdd_a + c + g, with c = C(q, qd) qd_a (Coriolis/centrifugal) and g the gravity term."""

    M: np.ndarray  # (n_act, n_act)
    c: np.ndarray  # (n_act,)
    g: np.ndarray  # (n_act,)
    G: np.ndarray  # (nv, n_act) velocity map used
    a0: np.ndarray  # (nv,) closure acceleration offset for qdd_a = 0


def actuated_model(robot: Robot, rd: RobotData, q, v=None, *, va=None) -> ActuatedModel:
    """Actuated-space dynamics at a closure-consistent state: (q, v), or (q, va) with v = G va.

    M_a = G^T M G, g_a = G^T (g(q) + k (q - q_ref)), c_a = G^T (M a0 + b(q, v) - g(q) + d v + Fc tanh(v / v_s)),
    where a0 is the joint acceleration that keeps the loops closed when qdd_a = 0 and k, d, Fc the joint
    springs, dampers and dry friction (`joint_spring_forces`).
    """
    m, d = robot.model, check_data(robot, rd).data
    q = vector(q, robot.nq, "q")  # a NaN would surface as a LinAlgError of the velocity map
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    G = kinematics.velocity_map(robot, rd, q, Jc)
    if v is None:
        v = G @ vector(va, robot.n_act, "va")
    else:
        v = vector(v, robot.nv, "v")
    a0 = kinematics.acceleration_offset(robot, rd, q, v, Jc)
    M = pin.crba(m, d, q)
    grav = pin.computeGeneralizedGravity(m, d, q)
    b = pin.nonLinearEffects(m, d, q, v)
    spring_q = joint_spring_forces(robot, q)
    spring_v = joint_spring_forces(robot, q, v) - spring_q
    return ActuatedModel(G.T @ M @ G, G.T @ (M @ a0 + b - grav - spring_v), G.T @ (grav - spring_q), G, a0)


@dataclass
class TaskModel:
    """tau_a = J^T (Lambda xdd + mu + p), with J the actuated Jacobian (xdot = J qdot_a)."""

    Lambda: np.ndarray  # task inertia (n_task, n_task)
    mu: np.ndarray  # velocity-dependent task force (n_task,)
    p: np.ndarray  # gravity task force (n_task,)
    J: np.ndarray  # (n_task, n_act)


# Beyond this scale-aware condition of J (kinematics.actuated_conditioning) J^-1 and Lambda ~ J^-T M J^-1
# are numerical noise: kinematics.MAX_CONDITION, the one bound of every refusal.
TASK_MODEL_MAX_COND = kinematics.MAX_CONDITION


def task_model(robot: Robot, rd: RobotData, q, v) -> TaskModel:
    """Task-space form of the actuated model (for n_task == n_act, non-singular J); raises
    SingularityError near a type-I singularity."""
    if robot.n_task != robot.n_act:
        raise InputError(f"{robot.name}: task-space model needs as many task coordinates "
                         f"({robot.n_task}) as actuators ({robot.n_act})")
    am = actuated_model(robot, rd, q, v)
    Jx = kinematics.task_jacobian(robot, rd, q)
    J = Jx @ am.G
    cond = kinematics.actuated_conditioning(robot, J)  # scale-aware: a 1 x 1 J has condition 1
    if cond > TASK_MODEL_MAX_COND:
        raise SingularityError(f"{robot.name}: task-space model: serial (type-I) singularity, scale-aware "
                               f"condition number {cond:.3g} > {TASK_MODEL_MAX_COND:g} (kinematics.MAX_CONDITION) "
                               f"at joint {kinematics.singular_joint(list(robot.actuated_joints), J)!r}")
    K = np.linalg.inv(J)  # qdot_a = K xdot
    delta = Jx @ am.a0 + kinematics.task_drift(robot, rd, q, v)  # xdd = J qdd_a + delta
    return TaskModel(K.T @ am.M @ K, K.T @ (am.c - am.M @ K @ delta), K.T @ am.g, J)


# --- forward dynamics --------------------------------------------------------------------------------
# Proximal KKT solver of pin.constraintDynamics: (absolute accuracy, relative accuracy, mu, max
# iterations). With redundant closures (parallelograms, planar loops closed in 3-D) the null-space part
# of the multipliers moves by O(mu) every iteration, so the relative residual stalls near 1e-8 and an
# accuracy of 1e-12 is never met: a 24-closure-row robot then ran all 20 iterations per call. A
# relative accuracy of 1e-6 stops after 2 (measured on that robot: within 4e-14 of the 200-iteration
# solution; a test checks every robot off the closure manifold). Non-redundant robots also stop after 2 instead of 3.
PROXIMAL = (1e-12, 1e-6, 1e-8, 20)


@dataclass
class ForwardDynamicsSettings:
    """Constrained forward dynamics settings.

    Drift correction: Baumgarte stabilisation inside the KKT solve, J_c a = -J_c_dot v - Kd J_c v - Kp r,
    which turns closure drift into a damped second-order error (cheap: no extra solve per step).
    mu > 0 is the proximal regularisation that makes redundant closures (parallelograms, planar loops
    closed in 3-D) solvable; it does not bias the solution (pinocchio-4.1-notes §1c). Accuracies and
    iterations: see PROXIMAL.
    """

    baumgarte_kp: float = 0.0
    baumgarte_kd: float = 0.0
    mu: float = PROXIMAL[2]
    accuracy: float = PROXIMAL[0]
    relative_accuracy: float = PROXIMAL[1]
    max_iter: int = PROXIMAL[3]

    @classmethod
    def from_tuples(cls, baumgarte, proximal) -> "ForwardDynamicsSettings":
        """From (Kp [1/s^2], Kd [1/s]) and (accuracy, relative accuracy, mu, max_iter) in PROXIMAL's order."""
        (kp, kd), (accuracy, relative, mu, max_iter) = baumgarte, proximal
        return cls(kp, kd, mu, accuracy, relative, max_iter)


def init_constraint_dynamics(model: pin.Model, data: pin.Data, constraint_models, settings: ForwardDynamicsSettings):
    """Ready `data` for `pin.constraintDynamics` on `constraint_models` (their Baumgarte gains set in place
    from `settings`); returns (constraint datas, ProximalSettings). The one setup of the constrained
    dynamics, used by `setup_forward_dynamics` and the simulator's plant."""
    s = settings
    bp = pin.BaumgarteCorrectorParameters(s.baumgarte_kp, s.baumgarte_kd)
    for cm in constraint_models:
        cm.setBaumgarteCorrectorParameters(bp)
    cds = pin.StdVec_RigidConstraintData()
    for cm in constraint_models:
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, constraint_models, cds)
    return cds, pin.ProximalSettings(s.accuracy, s.relative_accuracy, s.mu, s.max_iter)


def setup_forward_dynamics(robot: Robot, rd: RobotData, settings: ForwardDynamicsSettings | None = None):
    """Prepare rd for `forward_dynamics` (done once; call again to change the settings)."""
    s = settings or ForwardDynamicsSettings()
    # rd's own constraint models: other datas keep their settings
    rd.rigid_constraint_datas, rd.prox = init_constraint_dynamics(robot.model, rd.data, rd.rigid_constraint_models, s)
    rd.fd_settings = s


def forward_dynamics(robot: Robot, rd: RobotData, q, v, tau) -> np.ndarray:
    """Joint accelerations a (nv,) of the closed chain under joint efforts tau (nv,) (use S^T tau_a
    for actuator efforts) and the described joint springs, dampers and dry friction. Closure forces are left in
    rd.rigid_constraint_datas[i].contact_force (legacy sign: equal to -lam); for a robot with joint
    couplings or masked points (`kkt_dynamics`), in rd.lam (new sign, every row)."""
    if check_data(robot, rd).fd_settings is None:
        setup_forward_dynamics(robot, rd)
    if has_joint_forces(robot):
        tau = tau + joint_spring_forces(robot, q, v)
    if robot.couplings or robot.closure_rows is not None:
        return kkt_dynamics(robot, rd, q, v, tau)
    a = pin.constraintDynamics(robot.model, rd.data, q, v, tau, rd.rigid_constraint_models,
                               rd.rigid_constraint_datas, rd.prox)
    if not np.isfinite(a).all():  # inputs checked only then: this is the simulators' inner call
        vector(q, robot.nq, "q"), vector(v, robot.nv, "v"), vector(tau, robot.nv, "joint efforts tau")
    return a


def kkt_dynamics(robot: Robot, rd: RobotData, q, v, tau, settings: ForwardDynamicsSettings | None = None):
    """Constrained forward dynamics over every constraint row as `closure.py` stacks them (closures, a
    masked point's kept axes, joint couplings: what `pin.constraintDynamics` has no model for): M a + b = tau + J_c^T lam with
    J_c a = -J_c_dot v - Kd J_c v - Kp r (the Baumgarte gains of rd's settings), lam of minimum norm
    over redundant rows (`rd.lam`). tau: the whole joint efforts (springs included)."""
    s = settings or rd.fd_settings or ForwardDynamicsSettings()
    m, d = robot.model, rd.data
    r, J = closure.residual_and_jacobian(robot, rd, q)
    gamma = closure.drift(robot, rd, q, v)
    M = pin.crba(m, d, q)
    f = np.asarray(tau, float) - pin.nonLinearEffects(m, d, q, v)
    L = np.linalg.cholesky(M)
    Minv_f = np.linalg.solve(L.T, np.linalg.solve(L, f))
    Y = np.linalg.solve(L, J.T)  # L^-1 J^T: Delassus = Y^T Y
    rhs = -gamma - s.baumgarte_kd * (J @ v) - s.baumgarte_kp * r - J @ Minv_f
    rd.lam = np.linalg.lstsq(Y.T @ Y, rhs, rcond=1e-12)[0]
    return Minv_f + np.linalg.solve(L.T, Y @ rd.lam)


def actuator_torque_vector(robot: Robot, tau_a) -> np.ndarray:
    """S^T tau_a (nv,)."""
    return robot.S.T @ vector(tau_a, robot.n_act, "actuator efforts tau_a")


def simulate_passive(robot: Robot, rd: RobotData, q0, v0, duration, dt, tau_a=None, method="rk4",
                     callback=None):
    """Integrate the closed chain from (q0, v0) with constant actuator efforts (default zero).

    method: 'rk4' (4th order; for energy checks) or 'euler' (semi-implicit). Returns (t, Q, V).
    Raises SimulationDiverged on a non-finite state.
    """
    m = robot.model
    if method not in ("rk4", "euler"):
        raise InputError(f"unknown integration method {method!r}; use 'rk4' or 'euler'")
    if not (dt > 0 and duration >= dt):
        raise InputError(f"need dt > 0 and duration >= dt, got dt = {dt}, duration = {duration}")
    q0, v0 = vector(q0, m.nq, "q0"), vector(v0, m.nv, "v0")
    tau = np.zeros(m.nv) if tau_a is None else actuator_torque_vector(robot, tau_a)
    n = int(round(duration / dt))
    Q, V = np.empty((n + 1, m.nq)), np.empty((n + 1, m.nv))
    q, v = np.array(q0, float), np.array(v0, float)
    Q[0], V[0] = q, v

    def f(q_, v_):  # an RK4 stage that left the finite states: the step diverged (reported below), not an input
        if not (np.isfinite(q_).all() and np.isfinite(v_).all()):
            return np.full(m.nv, np.nan)
        return forward_dynamics(robot, rd, q_, v_, tau)
    for k in range(n):
        if method == "euler":
            v = v + dt * f(q, v)
            q = pin.integrate(m, q, v * dt)
        else:  # rk4
            k1v = f(q, v); k1q = v
            q2 = pin.integrate(m, q, 0.5 * dt * k1q); v2 = v + 0.5 * dt * k1v
            k2v = f(q2, v2); k2q = v2
            q3 = pin.integrate(m, q, 0.5 * dt * k2q); v3 = v + 0.5 * dt * k2v
            k3v = f(q3, v3); k3q = v3
            q4 = pin.integrate(m, q, dt * k3q); v4 = v + dt * k3v
            k4v = f(q4, v4); k4q = v4
            q = pin.integrate(m, q, dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q))
            v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise SimulationDiverged(f"{robot.name}: non-finite state at t = {(k + 1) * dt:.6g} s; "
                                     f"last finite q = {Q[k].tolist()}")
        Q[k + 1], V[k + 1] = q, v
        if callback is not None:
            callback(k + 1, q, v)
    return np.arange(n + 1) * dt, Q, V


def mechanical_energy(robot: Robot, rd: RobotData, q, v) -> float:
    """Kinetic + potential energy [J] (potential with gravity -z, plus the joint springs')."""
    check_data(robot, rd)
    q, v = vector(q, robot.nq, "q"), vector(v, robot.nv, "v")
    return float(pin.computeKineticEnergy(robot.model, rd.data, q, v)
                 + pin.computePotentialEnergy(robot.model, rd.data, q)) + spring_energy(robot, q)
