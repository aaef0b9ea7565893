"""Closed-loop kinematics: task coordinates, forward/inverse kinematics, velocity and acceleration maps,
singularity measures.

Frames and units: task positions are the task frame's origin in the world frame [m]; orientations are
roll-pitch-yaw with R = Rz(yaw) Ry(pitch) Rx(roll) [rad]; joint coordinates are scaled joint positions.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import closure
from .errors import ClosureError, InputError, SingularityError, UnderactuatedError, UnreachablePoseError
from .robot import Robot, RobotData, check_data
from .validate import vector

_POS = {"x": 0, "y": 1, "z": 2}
_ROT = {"roll": 0, "pitch": 1, "yaw": 2}
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class SingularityWarning(UserWarning):
    """Issued when a configuration is close to (but not at) a singularity."""


# The condition number beyond which a map through a Jacobian's inverse is refused (SingularityError): the
# task-space model (dynamics.task_model), IK (type I, the scale-aware condition of the actuated Jacobian,
# `actuated_conditioning`), FK (type II, the passive closure Jacobian) and check_singularity's default.
# The closure is solved to 1e-10 (closure.py): at 1e6 that error reaches 1e-4 of the result, a bound on
# what a controller or a plot may trust; beyond it the inverse is numerical noise (the four-bar 5e-9 rad
# from its dead point: 4.8e7, and task_model's inverse amplified errors 5e7-fold).
MAX_CONDITION = 1e6
# check_singularity warns (SingularityWarning) beyond this
WARN_CONDITION = 1e4


# --- task coordinates --------------------------------------------------------------------------------
def task_pose(robot: Robot, rd: RobotData, q) -> np.ndarray:
    """Task coordinates x(q) (n_task,). Updates frame placements in rd.data."""
    check_data(robot, rd)
    q = vector(q, robot.nq, "q")
    pin.forwardKinematics(robot.model, rd.data, q)
    return _task_from_placement(robot, rd, q)


def _task_from_placement(robot, rd, q):
    return task_reader(robot)(robot.model, rd.data, q)


class TaskReader:
    """x(q) read from joint placements already in a Data (after forwardKinematics or a dynamics
    call): the robot's task-coordinate bookkeeping resolved once into index arrays, for loops."""

    def __init__(self, robot: Robot):
        self.frame_id, self.n = robot.task_frame_id, robot.n_task
        # per task frame: (frame id, rows and sources of its positions, rows and sources of its angles)
        self.parts = []
        for fid, coords, row in robot.task_frames:
            idx = lambda table: (row + np.array([k for k, c in enumerate(coords) if c in table], int),  # noqa: E731
                                 np.array([table[c] for c in coords if c in table], int))
            self.parts.append((fid, *idx(_POS), *idx(_ROT)))
        _, self.pos_out, self.pos_src, self.rot_out, self.rot_src = self.parts[0]
        self.joint_out = np.array([r for *_, r in robot.task_joint_indices], int)
        self.joint_q = np.array([iq for iq, *_ in robot.task_joint_indices], int)
        self.joint_scale = np.array([s for _, _, s, _ in robot.task_joint_indices], float)

    def __call__(self, model, data, q, out=None):
        x = np.empty(self.n) if out is None else out
        for fid, pos_out, pos_src, rot_out, rot_src in self.parts:
            M = pin.updateFramePlacement(model, data, fid)
            self._pose_part(M.translation, M.rotation, x, pos_out, pos_src, rot_out, rot_src)
        return self.from_joints(q, x)

    def from_pose(self, pose, out):
        """The pose part of x from the task frame's placement given as 12 numbers (translation, then
        the rotation row-major; world frame), as the native plant step records it (one task frame)."""
        return self._pose_part(pose[:3], pose[3:].reshape(3, 3), out, *self.parts[0][1:])

    @staticmethod
    def _pose_part(translation, rotation, out, pos_out, pos_src, rot_out, rot_src):
        if pos_out.size:
            out[pos_out] = translation[pos_src]
        if rot_out.size:
            out[rot_out] = pin.rpy.matrixToRpy(rotation)[rot_src]
        return out

    def from_joints(self, q, out):
        """The joint-coordinate part of x (e.g. a tool rotation read from a screw joint) from q."""
        if self.joint_out.size:
            out[self.joint_out] = self.joint_scale * q[self.joint_q]
        return out


def task_reader(robot: Robot) -> TaskReader:
    """The robot's TaskReader (built on first use)."""
    r = robot.__dict__.get("_task_reader")
    if r is None:
        r = robot.__dict__["_task_reader"] = TaskReader(robot)
    return r


def task_jacobian(robot: Robot, rd: RobotData, q, kinematics_done=False) -> np.ndarray:
    """J_x = dx/dv (n_task, nv): xdot = J_x v. Angular rows map v to d(rpy)/dt."""
    m, d = check_data(robot, rd).robot.model, rd.data
    if not kinematics_done:
        pin.computeJointJacobians(m, d, vector(q, robot.nq, "q"))
    J = np.zeros((robot.n_task, m.nv))
    for fid, coords, row in robot.task_frames:
        pin.updateFramePlacement(m, d, fid)
        Jf = pin.getFrameJacobian(m, d, fid, LWA)
        if any(c in _ROT for c in coords):
            Jrpy = _rpy_rate_inverse(pin.rpy.matrixToRpy(d.oMf[fid].rotation)) @ Jf[3:]
        for k, c in enumerate(coords):
            J[row + k] = Jf[_POS[c]] if c in _POS else Jrpy[_ROT[c]]
    for _, iv, scale, row in robot.task_joint_indices:
        J[row, iv] = scale
    return J


def _rpy_rate_inverse(rpy):
    """E^-1 with omega_world = E d(rpy)/dt; raises near pitch = +-90 deg (representation singularity)."""
    E = pin.rpy.computeRpyJacobian(rpy, pin.ReferenceFrame.WORLD)
    if abs(np.cos(rpy[1])) < 1e-6:
        raise SingularityError(f"roll-pitch-yaw representation singular at pitch = {np.degrees(rpy[1]):.4f} deg")
    return np.linalg.inv(E)


def task_drift(robot: Robot, rd: RobotData, q, v) -> np.ndarray:
    """J_x_dot v (n_task,): xddot = J_x a + J_x_dot v."""
    m, d = robot.model, check_data(robot, rd).data
    pin.forwardKinematics(m, d, vector(q, robot.nq, "q"), vector(v, robot.nv, "v"), np.zeros(m.nv))
    out = np.zeros(robot.n_task)
    for fid, coords, row in robot.task_frames:
        pin.updateFramePlacement(m, d, fid)
        acc = pin.getFrameClassicalAcceleration(m, d, fid, LWA)
        if any(c in _ROT for c in coords):
            rpy = pin.rpy.matrixToRpy(d.oMf[fid].rotation)
            omega = pin.getFrameVelocity(m, d, fid, LWA).angular
            Einv = _rpy_rate_inverse(rpy)
            rpy_dot = Einv @ omega
            Edot = pin.rpy.computeRpyJacobianTimeDerivative(rpy, rpy_dot, pin.ReferenceFrame.WORLD)
            rot = Einv @ (acc.angular - Edot @ rpy_dot)
        for k, c in enumerate(coords):
            out[row + k] = acc.linear[_POS[c]] if c in _POS else rot[_ROT[c]]
    return out  # joint coordinates have no drift


def task_error(robot: Robot, x, x_ref) -> np.ndarray:
    """x - x_ref with angles wrapped to [-pi, pi); x, x_ref (n_task,) or (N, n_task)."""
    e = np.asarray(x, float) - np.asarray(x_ref, float)
    for _, coords, row in robot.task_frames:
        for k, c in enumerate(coords):
            if c in _ROT:
                e[..., row + k] = (e[..., row + k] + np.pi) % (2 * np.pi) - np.pi
    return e


# --- forward / inverse kinematics --------------------------------------------------------------------
# Largest actuated displacement [rad or m] from the start configuration that the closure solver takes in
# one go; a larger one is continued in steps of at most this (a Newton solve from far away may converge
# on another assembly mode: the four-bar's crank moved 2 rad from home lands on the mirrored rocker).
FK_STEP = 0.1
# The most continuation steps one solve takes (100 rad or m of actuated travel from the start): legs of
# 1e6 m would otherwise be walked to in 10^7 solves (a hang), a crank of 1e4 rad in 67 s. A target
# farther from the start than this is refused, naming the joint; start nearer it (q_guess).
MAX_FK_STEPS = 1000


def complete_configuration(robot: Robot, rd: RobotData, qa, q_guess=None) -> np.ndarray:
    """Full configuration q (nq,) with actuated positions qa, loops closed, on the assembly mode of the
    start configuration: q_guess, else rd.q_warm (the last solution, the robot's home for a new
    RobotData). When qa is more than FK_STEP from the start's actuated positions the start is moved to
    qa along the straight actuated path, so the result is the start's branch (the solution the mechanism
    reaches by moving its motors), whatever the data object's history; if that path crosses a
    singularity, the solution nearest to the start. Raises ClosureError when no solution is found."""
    require_actuated(robot, "completing q from the actuated positions")
    qa = vector(qa, robot.n_act, "actuated positions qa")
    check_data(robot, rd)
    start = (rd.q_warm if q_guess is None else vector(q_guess, robot.nq, "q_guess")).copy()
    q0 = start.copy()
    q0[robot.idx_qa] = qa
    moves = np.abs(qa - start[robot.idx_qa])
    step = float(moves.max()) if robot.n_act else 0.0
    if step <= FK_STEP:
        return closure.solve_closure(robot, rd, q0)
    if step > FK_STEP * MAX_FK_STEPS:
        k = int(np.argmax(moves))
        raise UnreachablePoseError(f"{robot.name}: actuated joint {robot.actuated_joints[k]!r} = {qa[k]:.6g} is "
                                   f"{step:.3g} from the start configuration's {start[robot.idx_qa][k]:.6g}; the "
                                   f"closure is followed at most {FK_STEP * MAX_FK_STEPS:g} rad or m "
                                   f"(kinematics.MAX_FK_STEPS): give a q_guess near the target")
    try:
        q, error = closure.solve_closure(robot, rd, q0), None
    except ClosureError as e:
        q, error = None, e
    qc = _continued_configuration(robot, rd, start, qa, int(np.ceil(step / FK_STEP)))
    if qc is None and q is None:
        raise error
    if qc is not None and (q is None or np.abs(pin.difference(robot.model, q, qc)).max() > 1e-8):
        q = qc  # the direct solve left the start's assembly mode
    rd.q_warm = q.copy()
    return q


def _continued_configuration(robot, rd, start, qa, n):
    """The closed configuration at qa reached from `start` in n equal actuated steps, or None when a step
    does not converge (a singularity on the way)."""
    try:
        q = closure.solve_closure(robot, rd, start)
        qa0 = q[robot.idx_qa].copy()
        for s in np.linspace(0.0, 1.0, n + 1)[1:]:
            q = q.copy()
            q[robot.idx_qa] = qa0 + s * (qa - qa0)
            q = closure.solve_closure(robot, rd, q)
    except ClosureError:
        return None
    return q


def forward_kinematics(robot: Robot, rd: RobotData, qa, q_guess=None, singular="refuse"):
    """Actuated positions -> (task pose x, full configuration q): the assembly mode of q_guess, else of
    rd.q_warm (the last solution; the robot's home for a new RobotData), see `complete_configuration`.
    singular: "refuse" (SingularityError), "warn" or "ignore" a configuration whose passive closure
    Jacobian (type II) has a condition number above MAX_CONDITION (`refuse_singular`)."""
    qa = vector(qa, robot.n_act, "actuated positions qa")
    require_actuated(robot, "forward kinematics")  # first: no qa makes it meaningful
    check_actuated_limits(robot, qa, "forward kinematics")
    q = complete_configuration(robot, rd, qa, q_guess)
    refuse_singular(robot, rd, q, "II", f"forward kinematics of qa = {np.round(np.asarray(qa, float), 9).tolist()}",
                    singular)
    return task_pose(robot, rd, q), q


def inverse_kinematics(robot: Robot, rd: RobotData, x, q_guess=None, tol=1e-12, max_iter=80, diagnose=True,
                       singular="refuse"):
    """Task pose x -> (actuated positions qa, full configuration q), for any described robot.

    Solves the closure equations and x(q) = x together (damped Newton over all joints).
    Raises UnreachablePoseError naming the loop that cannot close (the leg that cannot reach); with
    diagnose=False without looking for that leg (a few solves per leg saved: for scans of many poses).
    singular: "refuse" (SingularityError), "warn" or "ignore" a solution whose actuated Jacobian (type
    I, scale-aware) has a condition number above MAX_CONDITION (`refuse_singular`).
    """
    x = vector(x, robot.n_task, f"task pose {list(robot.task_names)}")
    check_data(robot, rd)
    require_actuated(robot, "inverse kinematics")  # the motors would not hold the pose
    q0 = (rd.q_warm if q_guess is None else vector(q_guess, robot.nq, "q_guess")).copy()
    q0 = _seed_task_frame(robot, q0, x)

    def solve(q_start, target):
        def fun(q_):
            r, Jc = closure.residual_and_jacobian(robot, rd, q_)
            et = task_error(robot, _task_from_placement(robot, rd, q_), target)
            Jt = task_jacobian(robot, rd, q_, kinematics_done=True)
            return np.concatenate([r, et]), np.vstack([Jc, Jt])
        q_, nr_, it_ = closure.solve_least_squares(robot, rd, q_start, fun, np.arange(robot.nv), tol=tol,
                                                   max_iter=max_iter)
        return q_, nr_ <= max(tol, 1e-10), fun, nr_

    q, ok, fun, nr = solve(q0, x)
    nr_x = nr  # the residual at x (the continuation's below are at poses on the way)
    if not ok:
        # Far from the guess: continuation along the straight task-space path from the guess's pose.
        q_prev, target, s = q0, x, 1.0
        try:
            q_prev = closure.solve_closure(robot, rd, q0)
            x0 = task_pose(robot, rd, q_prev)
            for s in np.linspace(0.0, 1.0, 11)[1:]:
                target = x0 - s * task_error(robot, x0, x)
                q, ok, fun, nr = solve(q_prev, target)
                if not ok:
                    break
                q_prev = q
        except ClosureError:
            pass
        if not ok and not diagnose:
            raise UnreachablePoseError(f"{robot.name}: pose {np.round(x, 6).tolist()} not reachable (||r|| = {nr_x:.3g})")
        if not ok:
            _, _, fun_x, _ = solve(q_prev, x) if s < 1.0 else (None, None, fun, None)
            raise UnreachablePoseError(f"{robot.name}: pose {np.round(x, 6).tolist()} not reachable "
                                       f"(||r|| = {nr_x:.3g}): "
                                       f"{_diagnose_unreachable(robot, rd, q_prev, fun_x, tol, max_iter)}")
    check_joint_limits(robot, q, f"pose {np.round(x, 6).tolist()}", UnreachablePoseError)
    refuse_singular(robot, rd, q, "I", f"inverse kinematics of pose {np.round(x, 9).tolist()}", singular)
    rd.q_warm = q.copy()
    return q[robot.idx_qa].copy(), q


def check_actuated_limits(robot: Robot, qa, what):
    """UnreachablePoseError naming the actuated joints whose target qa lies outside their URDF limits."""
    m = robot.model
    lo, hi = m.lowerPositionLimit[robot.idx_qa], m.upperPositionLimit[robot.idx_qa]
    bad = [f"{n} = {v:.6g} outside [{a:.6g}, {b:.6g}]" for n, v, a, b in zip(robot.actuated_joints, qa, lo, hi)
           if v < a - 1e-12 or v > b + 1e-12]
    if bad:
        raise UnreachablePoseError(f"{robot.name}: {what}: actuated joint(s) beyond their limits: {'; '.join(bad)}")


def check_joint_limits(robot: Robot, q, what, error=UnreachablePoseError):
    """Raise `error` naming the joints of 1-DOF type whose position lies outside the URDF limits."""
    m = robot.model
    lo, hi = m.lowerPositionLimit, m.upperPositionLimit
    bad = []
    for j in range(1, m.njoints):
        jm = m.joints[j]
        if jm.nq != 1:
            continue
        i = jm.idx_q
        if q[i] < lo[i] - 1e-12 or q[i] > hi[i] + 1e-12:
            bad.append(f"{m.names[j]} = {q[i]:.6g} outside [{lo[i]:.6g}, {hi[i]:.6g}]")
    if bad:
        raise error(f"{robot.name}: {what} needs joint(s) beyond their limits: {'; '.join(bad)}")


def closure_branches(robot: Robot) -> dict:
    """{joint name: [closure indices]}: closures grouped by the tree branch (leg) of their link1,
    named after the branch's first joint from the base."""
    m, groups = robot.model, {}
    for k, c in enumerate(robot.closures):
        j = robot.model.frames[robot.anchor_frame_id(c.spec.link1)].parentJoint
        while m.parents[j] != 0:
            j = m.parents[j]
        groups.setdefault(m.names[j], []).append(k)
    return groups


def _diagnose_unreachable(robot, rd, q, fun, tol, max_iter):
    """Name the leg whose loops cannot close: the branch whose removal makes the pose solvable."""
    groups = closure_branches(robot)
    if len(groups) < 2:
        return "the loops cannot close at this pose"
    n_rows = robot.nc + robot.n_task

    def solvable(rows):
        def sub(q_):
            r, J = fun(q_)
            return r[rows], J[rows]
        return closure.solve_least_squares(robot, rd, q, sub, np.arange(robot.nv), tol=tol, max_iter=max_iter)[1] <= 1e-9

    def rows_of(ks):
        return np.concatenate([np.arange(robot.closures[k].rows.start, robot.closures[k].rows.stop) for k in ks])

    def leg(joint, ks):
        return f"the leg of joint {joint!r} (loops {', '.join(robot.closures[k].spec.name for k in ks)})"

    task_rows = np.arange(robot.nc, n_rows)
    # legs that cannot reach the pose even on their own
    alone = [leg(j, ks) for j, ks in groups.items() if not solvable(np.concatenate([rows_of(ks), task_rows]))]
    if alone:
        return " and ".join(alone) + " cannot reach"
    # otherwise the leg whose removal makes the pose reachable
    culprits = [leg(j, ks) for j, ks in groups.items() if solvable(np.setdiff1d(np.arange(n_rows), rows_of(ks)))]
    if culprits:
        return " or ".join(culprits) + " cannot reach"
    return "no single leg is to blame: the legs cannot close together at this pose"


def _seed_task_frame(robot, q, x):
    """If the task frame sits on a floating joint, put that joint at the target pose (a better guess)."""
    m = robot.model
    jid = m.frames[robot.task_frame_id].parentJoint
    j = m.joints[jid]
    if j.nq != 7 or m.parents[jid] != 0 or not np.allclose(m.frames[robot.task_frame_id].placement.np, np.eye(4)):
        return q
    q = q.copy()
    coords = robot.task_frames[0][1]
    for k, c in enumerate(coords):
        if c in _POS:
            q[j.idx_q + _POS[c]] = x[k]
    if any(c in _ROT for c in coords):
        rpy = pin.rpy.matrixToRpy(pin.Quaternion(q[j.idx_q + 3:j.idx_q + 7]).normalized().matrix())
        for k, c in enumerate(coords):
            if c in _ROT:
                rpy[_ROT[c]] = x[k]
        q[j.idx_q + 3:j.idx_q + 7] = pin.Quaternion(pin.rpy.rpyToMatrix(rpy)).coeffs()
    return q


# --- velocity and acceleration maps ------------------------------------------------------------------
def passive_map(robot: Robot, Jc) -> np.ndarray:
    """K_p = -pinv(J_cp) J_ca (n_passive, n_act): v_p = K_p v_a. Raises SingularityError when the
    passive Jacobian loses column rank (the loops do not lock the passive joints: type-II singularity).
    Idle internal DOFs (`idle_dofs`: a rod spinning about its own axis) are expected rank loss: the map
    is then the minimum-norm one (`velocity_map` then removes the idle DOFs' momentum)."""
    Jp, Ja = Jc[:, robot.idx_vp], Jc[:, robot.idx_va]
    if Jp.shape[1] == 0:
        return np.zeros((0, robot.n_act))
    n_idle = len(idle_dofs(robot))
    need = Jp.shape[1] - n_idle
    if Jp.shape[0] < need:
        raise SingularityError(f"{robot.name}: {Jp.shape[0]} closure rows cannot lock {Jp.shape[1]} passive joints: "
                               f"the passive joints move with the actuators locked{_mobility_note(robot, Jc)}")
    if n_idle:
        U, sv, Vt = np.linalg.svd(Jp, full_matrices=False)
        if sv[need - 1] <= 1e-9 * max(sv[0], 1.0):
            raise SingularityError(f"{robot.name}: passive-joint Jacobian rank-deficient beyond its {n_idle} idle "
                                   f"DOF(s) (sigma = {sv[need - 1]:.2e}): parallel (type-II) singularity"
                                   f"{_mobility_note(robot, Jc)}")
        return -(Vt[:need].T / sv[:need]) @ (U[:, :need].T @ Ja)
    # QR (half the cost of an SVD): least squares over redundant rows, |R_ii| flags rank loss
    Qm, R = np.linalg.qr(Jp)
    d = np.abs(np.diag(R))
    if d.min() <= 1e-9 * max(d.max(), 1.0):
        raise SingularityError(f"{robot.name}: passive-joint Jacobian rank-deficient (min/max |R_ii| = "
                               f"{d.min() / max(d.max(), 1e-300):.2e}): parallel (type-II) singularity"
                               f"{_mobility_note(robot, Jc)}")
    return -np.linalg.solve(R, Qm.T @ Ja)


def _mobility_note(robot, Jc):
    """'; mobility m for n actuators' when the chain has more DOFs than actuators at this configuration."""
    s = np.linalg.svd(Jc, compute_uv=False) if Jc.size else np.zeros(0)
    mob = robot.nv - int(np.sum(s > 1e-9 * max(s[0], 1.0))) if s.size else robot.nv
    if mob <= robot.n_act:
        return ""
    return (f"; mobility {mob} for {robot.n_act} actuators ({len(idle_dofs(robot))} idle internal DOF(s) at home: "
            f"`kinematics.idle_dofs`)")


def velocity_map(robot: Robot, rd: RobotData, q, Jc=None) -> np.ndarray:
    """G (nv, n_act) with v = G v_a for every velocity that keeps the loops closed (J_c G = 0).
    Raises UnderactuatedError for a robot with more DOFs than actuators (`require_actuated`)."""
    require_actuated(robot, "the velocity map v = G v_a")
    if Jc is None:
        _, Jc = closure.residual_and_jacobian(robot, rd, vector(q, robot.nq, "q"))
    G = np.zeros((robot.nv, robot.n_act))
    G[robot.idx_va] = np.eye(robot.n_act)
    G[robot.idx_vp] = passive_map(robot, Jc)
    return _without_idle_momentum(robot, rd, q, Jc, G) if idle_dofs(robot) else G


def complete_velocity(robot: Robot, rd: RobotData, q, va) -> np.ndarray:
    """Full joint velocity v (nv,) from actuated velocities va."""
    return velocity_map(robot, rd, q) @ vector(va, robot.n_act, "actuated velocities va")


def complete_acceleration(robot: Robot, rd: RobotData, q, v, aa, G=None) -> np.ndarray:
    """Full joint acceleration a (nv,) from actuated accelerations aa: J_c a = -J_c_dot v."""
    q = vector(q, robot.nq, "q")
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    if G is None:
        G = velocity_map(robot, rd, q, Jc)
    return G @ vector(aa, robot.n_act, "actuated accelerations aa") + acceleration_offset(robot, rd, q, v, Jc)


def acceleration_offset(robot, rd, q, v, Jc=None):
    """a0 (nv,): the closure-consistent acceleration for zero actuated acceleration
    (J_c a0 = -J_c_dot v, a0 = 0 on the actuated joints). Jc: the closure Jacobian at q, if known."""
    q = vector(q, robot.nq, "q")
    gamma = closure.drift(robot, rd, q, v)
    if Jc is None:
        _, Jc = closure.residual_and_jacobian(robot, rd, q)
    a0 = np.zeros(robot.nv)
    if robot.nc:
        Jp = Jc[:, robot.idx_vp]
        a0[robot.idx_vp] = -np.linalg.lstsq(Jp, gamma, rcond=None)[0]
    return _without_idle_momentum(robot, rd, q, Jc, a0[:, None])[:, 0] if idle_dofs(robot) else a0


def actuated_jacobian(robot: Robot, rd: RobotData, q) -> np.ndarray:
    """J (n_task, n_act) with xdot = J qdot_a (spec 01 eq 13; the inverse of spec 02's J_qa)."""
    G = velocity_map(robot, rd, q)  # leaves the joint Jacobians of q in rd.data
    return task_jacobian(robot, rd, q, kinematics_done=True) @ G


def task_to_joint_velocity(robot: Robot, rd: RobotData, q, xd) -> np.ndarray:
    """Full joint velocity v from a task velocity xd: [J_c; J_x] v = [0; xd]."""
    require_actuated(robot, "the task-to-joint velocity map")  # else xd leaves DOFs undetermined
    _, Jc = closure.residual_and_jacobian(robot, rd, vector(q, robot.nq, "q"))
    Jx = task_jacobian(robot, rd, q, kinematics_done=True)
    A = np.vstack([Jc, Jx])
    b = np.concatenate([np.zeros(robot.nc), vector(xd, robot.n_task, "task velocity xd")])
    return _consistent_solve(robot, A, b, q, "task velocity")


def task_to_joint_acceleration(robot: Robot, rd: RobotData, q, v, xdd) -> np.ndarray:
    """Full joint acceleration a from a task acceleration: [J_c; J_x] a = [-J_c_dot v; xdd - J_x_dot v]."""
    xdd = vector(xdd, robot.n_task, "task acceleration xdd")
    require_actuated(robot, "the task-to-joint acceleration map")
    q, v = vector(q, robot.nq, "q"), vector(v, robot.nv, "v")
    gamma_c = closure.drift(robot, rd, q, v)
    gamma_x = task_drift(robot, rd, q, v)
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    Jx = task_jacobian(robot, rd, q, kinematics_done=True)
    A = np.vstack([Jc, Jx])
    b = np.concatenate([-gamma_c, xdd - gamma_x])
    return _consistent_solve(robot, A, b, q, "task acceleration")


def _consistent_solve(robot, A, b, q, what):
    sol, *_ = np.linalg.lstsq(A, b, rcond=1e-12)
    res = np.linalg.norm(A @ sol - b)
    if res > 1e-8 * max(1.0, np.linalg.norm(b)):
        raise SingularityError(f"{robot.name}: {what} not realisable at this configuration "
                               f"(residual {res:.3g}): singular configuration")
    return sol


# --- singularities -----------------------------------------------------------------------------------
def jacobian_scale(robot: Robot) -> float:
    """The largest singular value of the actuated Jacobian J (xdot = J qdot_a) at the robot's home
    configuration, closure solved [m/rad, rad/rad, ...]: the scale a small singular value is compared
    with (computed once per robot; 0 when home cannot be closed or is itself singular)."""
    derived = robot.derived
    if "jacobian_scale" not in derived:
        rd = robot.create_data()
        try:
            q = closure.solve_closure(robot, rd, robot.q_home)
            scale = float(np.linalg.svd(actuated_jacobian(robot, rd, q), compute_uv=False)[0])
        except (ClosureError, SingularityError):
            scale = 0.0
        derived["jacobian_scale"] = scale
    return derived["jacobian_scale"]


def actuated_conditioning(robot: Robot, J) -> float:
    """Scale-aware condition number of the actuated Jacobian J (n_task, n_act): sigma_max / sigma_min with
    sigma_max at least the Jacobian's scale at home (`jacobian_scale`). Unlike sigma_max / sigma_min of J
    alone it is not 1 for a 1 x 1 J at a type-I singularity (the four-bar at its dead point: J = 0);
    inf when J has lost rank."""
    sv = np.linalg.svd(np.atleast_2d(J), compute_uv=False)
    top = max(float(sv[0]), jacobian_scale(robot))
    return top / float(sv[-1]) if sv[-1] > 0 else np.inf


def singular_joint(names, J, k=None) -> str:
    """The name (of `names`, one per column of J) that moves most along J's k-th right singular vector
    (default: the last of the min(J.shape) singular values, the smallest): the joint that a
    singularity of J locks or frees."""
    J = np.atleast_2d(J)
    vt = np.linalg.svd(J)[2]
    return names[int(np.argmax(np.abs(vt[min(J.shape) - 1 if k is None else k])))]


def velocity_names(robot: Robot) -> list:
    """The joint name of each velocity coordinate (nv,), a multi-DOF joint's suffixed [i]."""
    m, out = robot.model, [""] * robot.model.nv
    for j in range(1, m.njoints):
        jm = m.joints[j]
        for i in range(jm.nv):
            out[jm.idx_v + i] = m.names[j] if jm.nv == 1 else f"{m.names[j]}[{i}]"
    return out


def _conditioning(robot, rd, q, kind):
    """(condition, label, joint()) of kind "I" (the actuated Jacobian, scale-aware) or "II" (the passive
    closure Jacobian, its idle DOFs excluded) at q; joint() names the joint (an SVD more: called only
    for a message)."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    if kind == "I":
        try:
            J = task_jacobian(robot, rd, q, kinematics_done=True) @ velocity_map(robot, rd, q, Jc)
        except SingularityError:  # the passive map failed first: name that joint
            return np.inf, "serial (type-I)", _conditioning(robot, rd, q, "II")[2]
        return (actuated_conditioning(robot, J), "serial (type-I)",
                lambda: singular_joint(list(robot.actuated_joints), J))
    J = Jc[:, robot.idx_vp]
    if J.size == 0:
        return 1.0, "parallel (type-II)", lambda: ""
    k = J.shape[1] - len(idle_dofs(robot)) - 1
    return (passive_conditioning(robot, Jc), "parallel (type-II)",
            lambda: singular_joint([velocity_names(robot)[i] for i in robot.idx_vp], J, k))


def passive_conditioning(robot: Robot, Jc) -> float:
    """The condition number of the passive closure Jacobian (type II), its idle DOFs excluded; inf at a
    parallel singularity, 1 without passive joints. Jc: the closure Jacobian (nc, nv)."""
    J = Jc[:, robot.idx_vp]
    if J.size == 0:
        return 1.0
    k = J.shape[1] - len(idle_dofs(robot)) - 1
    sv = np.linalg.svd(J, compute_uv=False)
    return float(sv[0] / sv[k]) if sv[k] > 0 else np.inf


def refuse_singular(robot: Robot, rd: RobotData, q, kind: str, what: str, on: str = "refuse",
                    limit: float = MAX_CONDITION) -> float:
    """Raise SingularityError (on="refuse") or warn (on="warn"; "ignore": nothing) when the condition
    of kind "I" (type I: the actuated Jacobian, scale-aware) or "II" (type II: the passive closure
    Jacobian, idle DOFs excluded) at q exceeds `limit`; the message names the robot, `what` was asked,
    the condition number and the joint. Returns the condition number (nan for "ignore")."""
    if on not in ("refuse", "warn", "ignore"):
        raise InputError(f"{robot.name}: {what}: singular must be 'refuse', 'warn' or 'ignore', got {on!r}")
    if on == "ignore":
        return float("nan")
    cond, label, joint = _conditioning(robot, rd, vector(q, robot.nq, "q"), kind)
    if cond > limit:
        msg = (f"{robot.name}: {what}: {label} singularity, condition number {cond:.3g} > {limit:g} "
               f"(kinematics.MAX_CONDITION) at joint {joint()!r}")
        if on == "refuse":
            raise SingularityError(msg)
        warnings.warn(msg, SingularityWarning, stacklevel=3)
    return cond


def singularity_measures(robot: Robot, rd: RobotData, q) -> dict:
    """Conditioning of the passive closure Jacobian (type II, parallel; its idle DOFs excluded) and of the
    actuated task Jacobian (type I, serial). Returns {'cond_passive', 'cond_actuated', 'sigma_min_passive',
    'sigma_min_actuated', 'cond_actuated_scaled'}; cond = inf at a singularity. cond_actuated is
    sigma_max / sigma_min of J (always 1 for one actuator); cond_actuated_scaled
    (`actuated_conditioning`) compares sigma_min with the Jacobian's scale at home too, and is the
    type-I test of `check_singularity`."""
    _, Jc = closure.residual_and_jacobian(robot, rd, vector(q, robot.nq, "q"))
    Jx = task_jacobian(robot, rd, q, kinematics_done=True)
    Jp = Jc[:, robot.idx_vp]
    n = Jp.shape[1] - len(idle_dofs(robot))  # idle DOFs excluded (zero singular values), as passive_conditioning
    sp = np.linalg.svd(Jp, compute_uv=False)[:n] if Jp.size and n else np.array([1.0])
    out = {"sigma_min_passive": float(sp[-1]),
           "cond_passive": float(sp[0] / sp[-1]) if sp[-1] > 0 else np.inf}
    try:
        G = velocity_map(robot, rd, q, Jc)
        J = Jx @ G
        sa = np.linalg.svd(J, compute_uv=False)
        # J_x G maps qdot_a to xdot; its inverse (the IK Jacobian) blows up at a type-I singularity
        out["sigma_min_actuated"] = float(sa[-1])
        out["cond_actuated"] = float(sa[0] / sa[-1]) if sa[-1] > 0 else np.inf
        out["cond_actuated_scaled"] = actuated_conditioning(robot, J)
    except SingularityError:
        out["sigma_min_actuated"], out["cond_actuated"], out["cond_actuated_scaled"] = 0.0, np.inf, np.inf
    return out


def check_singularity(robot: Robot, rd: RobotData, q, warn_cond=WARN_CONDITION, fail_cond=MAX_CONDITION) -> dict:
    """Warn (SingularityWarning) above `warn_cond`, raise SingularityError above `fail_cond`: the
    condition number of the passive closure Jacobian (type II) and the scale-aware one of the actuated
    Jacobian (type I, `actuated_conditioning`). Returns `singularity_measures`."""
    q = vector(q, robot.nq, "q")
    s = singularity_measures(robot, rd, q)
    for kind, key in (("parallel (type-II)", "cond_passive"), ("serial (type-I)", "cond_actuated_scaled")):
        what = f"condition number {s[key]:.3g}"
        if key == "cond_actuated_scaled":
            what += (f" (sigma_min of the actuated Jacobian {s['sigma_min_actuated']:.3g} against its scale "
                     f"{jacobian_scale(robot):.3g} at home)")
        if s[key] > warn_cond:
            what += f" at joint {_conditioning(robot, rd, q, 'I' if key == 'cond_actuated_scaled' else 'II')[2]()!r}"
        if s[key] > fail_cond:
            raise SingularityError(f"{robot.name}: {kind} singularity: {what}")
        if s[key] > warn_cond:
            warnings.warn(f"{robot.name}: near a {kind} singularity: {what}", SingularityWarning, stacklevel=2)
    return s


def mobility(robot: Robot, rd: RobotData, q, tol=1e-9) -> int:
    """Degrees of freedom of the closed chain at q: nv - rank(J_c), the rank counting the singular values
    above tol max(sigma_max, 1)."""
    _, Jc = closure.residual_and_jacobian(robot, rd, vector(q, robot.nq, "q"))
    if robot.nc == 0:
        return robot.nv
    s = np.linalg.svd(Jc, compute_uv=False)
    return robot.nv - int(np.sum(s > tol * max(s[0], 1.0)))


# --- underactuation ----------------------------------------------------------------------------------
def unactuated_dofs(robot: Robot) -> tuple:
    """Names of the robot's DOFs beyond its actuators and idle DOFs, found once at its assembled home: the
    motions the locked actuators (S v = 0) and the closures allow, idle ones removed, each named by a
    passive joint that moves in it (pivoted QR: the joints that span them). () when fully actuated."""
    derived = robot.derived
    if "unactuated" not in derived:
        derived["unactuated"] = ()
        rd = robot.create_data()
        try:
            q = closure.assemble(robot, rd, robot.q_home) if robot.nc else robot.q_home
        except ClosureError:
            q = robot.q_home
        _, Jc = closure.residual_and_jacobian(robot, rd, q)
        A = np.vstack([Jc, robot.S])
        _, sv, Vt = np.linalg.svd(A)
        rank = int(np.sum(sv > 1e-9 * max(sv[0] if sv.size else 0.0, 1.0)))
        N = Vt[rank:].T
        idle = idle_basis(robot, rd, q, Jc) if idle_dofs(robot) else np.zeros((robot.nv, 0))
        if idle.shape[1] and N.shape[1]:
            N = N - idle @ (idle.T @ N)
            U, s, _ = np.linalg.svd(N, full_matrices=False)
            N = U[:, s > 1e-6]
        if N.shape[1]:
            import scipy.linalg  # 0.3 s to import: only an underactuated robot needs it
            _, _, piv = scipy.linalg.qr(N.T, pivoting=True)
            names = {}
            m = robot.model
            for j in range(1, m.njoints):
                for iv in range(m.idx_vs[j], m.idx_vs[j] + m.nvs[j]):
                    names[iv] = m.names[j]
            derived["unactuated"] = tuple(names[int(i)] for i in piv[:N.shape[1]])
    return derived["unactuated"]


def require_actuated(robot: Robot, what: str):
    """Raise UnderactuatedError (one line: what was asked, the unactuated DOFs) unless every DOF of the
    robot is actuated (idle DOFs aside) and each actuator drives one joint."""
    free = unactuated_dofs(robot)
    if not (free or robot.tendon_actuated):
        return
    tendons = ", ".join(repr(t.name) for t in robot.description.tendons)
    split = f"the tendon transmission(s) {tendons} each over several joints" if tendons else ""
    dofs = (f"{len(free)} DOF(s) are not actuated: joints {', '.join(dict.fromkeys(free))} ({robot.n_act} actuator(s)"
            f"{', ' + split if split else ''})" if free else split)
    need = "as many actuators as DOFs, each on one joint" if tendons else "as many actuators as DOFs"
    raise UnderactuatedError(f"{robot.name}: {what} needs {need}; {dofs} (forward dynamics, simulate_passive and the "
                             f"simulator with a controller without an inverse model work)")


# --- idle internal DOFs ------------------------------------------------------------------------------
@dataclass(frozen=True)
class IdleDof:
    """A motion of the passive joints with the actuators locked that moves no task frame: a rod between two
    ball joints spinning about its own axis, two revolutes in series on one axis. `axis` (unit) and `point`
    [m] give the world rotation axis of the moving bodies at the configuration analysed."""

    joints: tuple  # the joints that move
    bodies: tuple  # the links that move (massive ones first)
    axis: tuple
    point: tuple

    def __str__(self):
        return (f"{', '.join(self.bodies)} turn(s) about the axis {np.round(self.axis, 4).tolist()} through "
                f"{np.round(self.point, 4).tolist()} m (joints {', '.join(self.joints)})")


def idle_dofs(robot: Robot) -> tuple:
    """The robot's idle internal DOFs (IdleDof), found once at its home configuration assembled
    (`closure.assemble`). They carry no actuator effort: the velocity map and the acceleration offset give
    them no momentum (N^T M G = 0), inverse dynamics the acceleration for which they need no effort, the
    simulator integrates them."""
    derived = robot.derived
    if "idle_dofs" not in derived:
        derived["idle_dofs"] = ()  # while computing (passive_map asks)
        if robot.nc == 0:
            return ()
        rd = robot.create_data()
        try:
            q = closure.assemble(robot, rd, robot.q_home)
            derived["idle_dofs"] = describe_idle(robot, rd, q, idle_basis(robot, rd, q))
        except (ClosureError, SingularityError):
            derived["idle_dofs"] = ()
    return derived["idle_dofs"]


def _without_idle_momentum(robot, rd, q, Jc, X):
    """X (nv, k) minus its idle part, the one that leaves X's columns without momentum along the idle DOFs
    (N^T M X = 0: the kinetic-energy-minimal choice, the same for any coordinates of the joints, e.g. a
    ball as a quaternion or as three angles). Leaves the joint Jacobians of q in rd.data."""
    M = pin.crba(robot.model, rd.data, q)
    N = idle_basis(robot, rd, q, Jc)
    if N.shape[1] == 0:
        return X
    MN = M @ N
    return X - N @ np.linalg.solve(N.T @ MN, MN.T @ X)


def idle_basis(robot: Robot, rd: RobotData, q, Jc=None, tol=1e-8) -> np.ndarray:
    """Orthonormal basis (nv, k) of the joint velocities with zero actuated part that keep the loops closed,
    move no task coordinate and no sprung joint (a spring acts on that motion: not idle) at q."""
    q = vector(q, robot.nq, "q")
    if Jc is None:
        _, Jc = closure.residual_and_jacobian(robot, rd, q)
    Jx = task_jacobian(robot, rd, q)
    sprung = np.zeros((0, robot.nv)) if not robot.springs[0].size else \
        np.eye(robot.nv)[robot.springs[1][robot.springs[2] > 0]]
    # passive velocities in the null space of both the closure and the task Jacobians
    A = np.vstack([Jc[:, robot.idx_vp], Jx[:, robot.idx_vp], sprung[:, robot.idx_vp]])
    if A.shape[1] == 0:
        return np.zeros((robot.nv, 0))
    _, sv, Vt = np.linalg.svd(A)
    rank = int(np.sum(sv > tol * max(sv[0] if sv.size else 0.0, 1.0)))
    N = np.zeros((robot.nv, A.shape[1] - rank))
    N[robot.idx_vp] = Vt[rank:].T
    return N


def describe_idle(robot: Robot, rd: RobotData, q, N, tol=1e-8) -> tuple:
    """IdleDof entries for a basis N of idle motions: one per group of joints that move together."""
    if N.shape[1] == 0:
        return ()
    from scipy.sparse.csgraph import connected_components  # scipy.sparse: 0.5 s to import, only an idle robot needs it
    m, d = robot.model, rd.data
    P = N @ N.T
    moving = np.flatnonzero(np.diag(P) > tol)
    _, labels = connected_components(np.abs(P[np.ix_(moving, moving)]) > tol, directed=False)
    out = []
    for g in range(labels.max() + 1):
        idx = moving[labels == g]
        for col in np.linalg.svd(P[:, idx], full_matrices=False)[0].T[:np.linalg.matrix_rank(P[np.ix_(idx, idx)], tol)]:
            pin.forwardKinematics(m, d, q, col)
            vel = [(j, d.oMi[j].act(d.v[j])) for j in range(1, m.njoints)]
            vel = [(j, w) for j, w in vel if np.linalg.norm(w.vector) > tol]
            joints = tuple(m.names[j] for j in range(1, m.njoints) if np.any(np.abs(col[m.idx_vs[j]:m.idx_vs[j] + m.nvs[j]]) > tol))
            masses = dict(robot.description.link_masses)
            links = [(masses.get(f.name, 0.0), f.name) for f in m.frames
                     if f.type == pin.FrameType.BODY and f.parentJoint in dict(vel)]
            heaviest = max(vel, key=lambda jw: m.inertias[jw[0]].mass)[1]
            w = heaviest.angular
            axis = w / max(np.linalg.norm(w), 1e-300)
            point = np.cross(w, heaviest.linear) / max(w @ w, 1e-300)
            named = [n for mass, n in sorted(links, key=lambda t: -t[0]) if mass > 1e-6] or [n for _, n in links]
            out.append(IdleDof(joints, tuple(named), tuple(axis), tuple(point)))
    return tuple(out)
