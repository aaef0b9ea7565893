"""Closed-loop kinematics: task coordinates, forward/inverse kinematics, velocity and acceleration maps,
singularity measures.

Frames and units: task positions are the task frame's origin in the world frame [m]; orientations are
roll-pitch-yaw with R = Rz(yaw) Ry(pitch) Rx(roll) [rad]; joint coordinates are scaled joint positions.
"""
from __future__ import annotations

import warnings
import weakref

import numpy as np
import pinocchio as pin

from . import closure
from .errors import ClosureError, SingularityError, UnreachablePoseError
from .robot import Robot, RobotData
from .validate import vector

_POS = {"x": 0, "y": 1, "z": 2}
_ROT = {"roll": 0, "pitch": 1, "yaw": 2}
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class SingularityWarning(UserWarning):
    """Issued when a configuration is close to (but not at) a singularity."""


# --- task coordinates --------------------------------------------------------------------------------
def task_pose(robot: Robot, rd: RobotData, q) -> np.ndarray:
    """Task coordinates x(q) (n_task,). Updates frame placements in rd.data."""
    pin.forwardKinematics(robot.model, rd.data, q)
    return _task_from_placement(robot, rd, q)


def _task_from_placement(robot, rd, q):
    return task_reader(robot)(robot.model, rd.data, q)


class TaskReader:
    """x(q) read from joint placements already in a Data (after forwardKinematics or a dynamics
    call): the robot's task-coordinate bookkeeping resolved once into index arrays, for loops."""

    def __init__(self, robot: Robot):
        coords = robot.task.coordinates
        self.frame_id, self.n = robot.task_frame_id, robot.n_task
        idx = lambda table: (np.array([k for k, c in enumerate(coords) if c in table], int),  # noqa: E731
                             np.array([table[c] for c in coords if c in table], int))
        self.pos_out, self.pos_src = idx(_POS)
        self.rot_out, self.rot_src = idx(_ROT)
        nc = len(coords)
        self.joint_out = np.arange(nc, nc + len(robot.task_joint_indices))
        self.joint_q = np.array([iq for iq, _, _ in robot.task_joint_indices], int)
        self.joint_scale = np.array([s for _, _, s in robot.task_joint_indices], float)

    def __call__(self, model, data, q, out=None):
        M = pin.updateFramePlacement(model, data, self.frame_id)
        x = np.empty(self.n) if out is None else out
        self._pose_part(M.translation, M.rotation, x)
        return self.from_joints(q, x)

    def from_pose(self, pose, out):
        """The pose part of x from the task frame's placement given as 12 numbers (translation, then
        the rotation row-major; world frame), as the native plant step records it."""
        return self._pose_part(pose[:3], pose[3:].reshape(3, 3), out)

    def _pose_part(self, translation, rotation, out):
        if self.pos_out.size:
            out[self.pos_out] = translation[self.pos_src]
        if self.rot_out.size:
            out[self.rot_out] = pin.rpy.matrixToRpy(rotation)[self.rot_src]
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
    m, d = robot.model, rd.data
    if not kinematics_done:
        pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacement(m, d, robot.task_frame_id)
    Jf = pin.getFrameJacobian(m, d, robot.task_frame_id, LWA)
    coords = robot.task.coordinates
    J = np.zeros((robot.n_task, m.nv))
    if any(c in _ROT for c in coords):
        rpy = pin.rpy.matrixToRpy(d.oMf[robot.task_frame_id].rotation)
        Einv = _rpy_rate_inverse(rpy)
        Jrpy = Einv @ Jf[3:]
    for k, c in enumerate(coords):
        J[k] = Jf[_POS[c]] if c in _POS else Jrpy[_ROT[c]]
    for k, (_, iv, scale) in enumerate(robot.task_joint_indices):
        J[len(coords) + k, iv] = scale
    return J


def _rpy_rate_inverse(rpy):
    """E^-1 with omega_world = E d(rpy)/dt; raises near pitch = +-90 deg (representation singularity)."""
    E = pin.rpy.computeRpyJacobian(rpy, pin.ReferenceFrame.WORLD)
    if abs(np.cos(rpy[1])) < 1e-6:
        raise SingularityError(f"roll-pitch-yaw representation singular at pitch = {np.degrees(rpy[1]):.4f} deg")
    return np.linalg.inv(E)


def task_drift(robot: Robot, rd: RobotData, q, v) -> np.ndarray:
    """J_x_dot v (n_task,): xddot = J_x a + J_x_dot v."""
    m, d = robot.model, rd.data
    pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
    pin.updateFramePlacement(m, d, robot.task_frame_id)
    acc = pin.getFrameClassicalAcceleration(m, d, robot.task_frame_id, LWA)
    coords = robot.task.coordinates
    out = np.zeros(robot.n_task)
    if any(c in _ROT for c in coords):
        rpy = pin.rpy.matrixToRpy(d.oMf[robot.task_frame_id].rotation)
        omega = pin.getFrameVelocity(m, d, robot.task_frame_id, LWA).angular
        Einv = _rpy_rate_inverse(rpy)
        rpy_dot = Einv @ omega
        Edot = pin.rpy.computeRpyJacobianTimeDerivative(rpy, rpy_dot, pin.ReferenceFrame.WORLD)
        rot = Einv @ (acc.angular - Edot @ rpy_dot)
    for k, c in enumerate(coords):
        out[k] = acc.linear[_POS[c]] if c in _POS else rot[_ROT[c]]
    return out  # joint coordinates have no drift


def task_error(robot: Robot, x, x_ref) -> np.ndarray:
    """x - x_ref with angles wrapped to [-pi, pi); x, x_ref (n_task,) or (N, n_task)."""
    e = np.asarray(x, float) - np.asarray(x_ref, float)
    for k, c in enumerate(robot.task.coordinates):
        if c in _ROT:
            e[..., k] = (e[..., k] + np.pi) % (2 * np.pi) - np.pi
    return e


# --- forward / inverse kinematics --------------------------------------------------------------------
def complete_configuration(robot: Robot, rd: RobotData, qa, q_guess=None) -> np.ndarray:
    """Full configuration q (nq,) with actuated positions qa, loops closed. Warm-starts from the last
    solution (or q_guess)."""
    qa = vector(qa, robot.n_act, "actuated positions qa")
    q0 = (rd.q_warm if q_guess is None else vector(q_guess, robot.nq, "q_guess")).copy()
    q0[robot.idx_qa] = qa
    return closure.solve_closure(robot, rd, q0)


def forward_kinematics(robot: Robot, rd: RobotData, qa, q_guess=None):
    """Actuated positions -> (task pose x, full configuration q)."""
    q = complete_configuration(robot, rd, qa, q_guess)
    return task_pose(robot, rd, q), q


def inverse_kinematics(robot: Robot, rd: RobotData, x, q_guess=None, tol=1e-12, max_iter=80, diagnose=True):
    """Task pose x -> (actuated positions qa, full configuration q), for any described robot.

    Solves the closure equations and x(q) = x together (damped Newton over all joints).
    Raises UnreachablePoseError naming the loop that cannot close (the leg that cannot reach); with
    diagnose=False without looking for that leg (a few solves per leg saved: for scans of many poses).
    """
    x = vector(x, robot.n_task, f"task pose {list(robot.task_names)}")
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
            raise UnreachablePoseError(f"{robot.name}: pose {np.round(x, 6).tolist()} not reachable (||r|| = {nr:.3g})")
        if not ok:
            _, _, fun_x, _ = solve(q_prev, x) if s < 1.0 else (None, None, fun, None)
            raise UnreachablePoseError(f"{robot.name}: pose {np.round(x, 6).tolist()} not reachable "
                                       f"(||r|| = {nr:.3g}): "
                                       f"{_diagnose_unreachable(robot, rd, q_prev, fun_x, tol, max_iter)}")
    check_joint_limits(robot, q, f"pose {np.round(x, 6).tolist()}", UnreachablePoseError)
    rd.q_warm = q.copy()
    return q[robot.idx_qa].copy(), q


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
        j = robot.model.frames[robot.frame_id(c.spec.link1.link)].parentJoint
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
    for k, c in enumerate(robot.task.coordinates):
        if c in _POS:
            q[j.idx_q + _POS[c]] = x[k]
    if any(c in _ROT for c in robot.task.coordinates):
        rpy = pin.rpy.matrixToRpy(pin.Quaternion(q[j.idx_q + 3:j.idx_q + 7]).normalized().matrix())
        for k, c in enumerate(robot.task.coordinates):
            if c in _ROT:
                rpy[_ROT[c]] = x[k]
        q[j.idx_q + 3:j.idx_q + 7] = pin.Quaternion(pin.rpy.rpyToMatrix(rpy)).coeffs()
    return q


# --- velocity and acceleration maps ------------------------------------------------------------------
def passive_map(robot: Robot, Jc) -> np.ndarray:
    """K_p = -pinv(J_cp) J_ca (n_passive, n_act): v_p = K_p v_a. Raises SingularityError when the
    passive Jacobian loses column rank (the loops do not lock the passive joints: type-II singularity)."""
    Jp, Ja = Jc[:, robot.idx_vp], Jc[:, robot.idx_va]
    if Jp.shape[1] == 0:
        return np.zeros((0, robot.n_act))
    if Jp.shape[0] < Jp.shape[1]:
        raise SingularityError(f"{robot.name}: {Jp.shape[0]} closure rows cannot lock {Jp.shape[1]} passive joints: "
                               f"the passive joints move with the actuators locked")
    # QR (half the cost of an SVD): least squares over redundant rows, |R_ii| flags rank loss
    Qm, R = np.linalg.qr(Jp)
    d = np.abs(np.diag(R))
    if d.min() <= 1e-9 * max(d.max(), 1.0):
        raise SingularityError(f"{robot.name}: passive-joint Jacobian rank-deficient (min/max |R_ii| = "
                               f"{d.min() / max(d.max(), 1e-300):.2e}): parallel (type-II) singularity")
    return -np.linalg.solve(R, Qm.T @ Ja)


def velocity_map(robot: Robot, rd: RobotData, q, Jc=None) -> np.ndarray:
    """G (nv, n_act) with v = G v_a for every velocity that keeps the loops closed (J_c G = 0)."""
    if Jc is None:
        _, Jc = closure.residual_and_jacobian(robot, rd, q)
    G = np.zeros((robot.nv, robot.n_act))
    G[robot.idx_va] = np.eye(robot.n_act)
    G[robot.idx_vp] = passive_map(robot, Jc)
    return G


def complete_velocity(robot: Robot, rd: RobotData, q, va) -> np.ndarray:
    """Full joint velocity v (nv,) from actuated velocities va."""
    return velocity_map(robot, rd, q) @ vector(va, robot.n_act, "actuated velocities va")


def complete_acceleration(robot: Robot, rd: RobotData, q, v, aa, G=None) -> np.ndarray:
    """Full joint acceleration a (nv,) from actuated accelerations aa: J_c a = -J_c_dot v."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    if G is None:
        G = velocity_map(robot, rd, q, Jc)
    return G @ vector(aa, robot.n_act, "actuated accelerations aa") + acceleration_offset(robot, rd, q, v, Jc)


def acceleration_offset(robot, rd, q, v, Jc=None):
    """a0 (nv,): the closure-consistent acceleration for zero actuated acceleration
    (J_c a0 = -J_c_dot v, a0 = 0 on the actuated joints). Jc: the closure Jacobian at q, if known."""
    gamma = closure.drift(robot, rd, q, v)
    if Jc is None:
        _, Jc = closure.residual_and_jacobian(robot, rd, q)
    a0 = np.zeros(robot.nv)
    if robot.nc:
        Jp = Jc[:, robot.idx_vp]
        a0[robot.idx_vp] = -np.linalg.lstsq(Jp, gamma, rcond=None)[0]
    return a0


def actuated_jacobian(robot: Robot, rd: RobotData, q) -> np.ndarray:
    """J (n_task, n_act) with xdot = J qdot_a (spec 01 eq 13; the inverse of spec 02's J_qa)."""
    G = velocity_map(robot, rd, q)  # leaves the joint Jacobians of q in rd.data
    return task_jacobian(robot, rd, q, kinematics_done=True) @ G


def task_to_joint_velocity(robot: Robot, rd: RobotData, q, xd) -> np.ndarray:
    """Full joint velocity v from a task velocity xd: [J_c; J_x] v = [0; xd]."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    Jx = task_jacobian(robot, rd, q, kinematics_done=True)
    A = np.vstack([Jc, Jx])
    b = np.concatenate([np.zeros(robot.nc), vector(xd, robot.n_task, "task velocity xd")])
    return _consistent_solve(robot, A, b, q, "task velocity")


def task_to_joint_acceleration(robot: Robot, rd: RobotData, q, v, xdd) -> np.ndarray:
    """Full joint acceleration a from a task acceleration: [J_c; J_x] a = [-J_c_dot v; xdd - J_x_dot v]."""
    xdd = vector(xdd, robot.n_task, "task acceleration xdd")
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
_JACOBIAN_SCALE = weakref.WeakKeyDictionary()  # Robot -> sigma_max of its actuated Jacobian at home


def jacobian_scale(robot: Robot) -> float:
    """The largest singular value of the actuated Jacobian J (xdot = J qdot_a) at the robot's home
    configuration, closure solved [m/rad, rad/rad, ...]: the scale a small singular value is compared
    with (computed once per robot; 0 when home cannot be closed or is itself singular)."""
    if robot not in _JACOBIAN_SCALE:
        rd = robot.create_data()
        try:
            q = closure.solve_closure(robot, rd, robot.q_home)
            scale = float(np.linalg.svd(actuated_jacobian(robot, rd, q), compute_uv=False)[0])
        except (ClosureError, SingularityError):
            scale = 0.0
        _JACOBIAN_SCALE[robot] = scale
    return _JACOBIAN_SCALE[robot]


def actuated_conditioning(robot: Robot, J) -> float:
    """Scale-aware condition number of the actuated Jacobian J (n_task, n_act): sigma_max / sigma_min with
    sigma_max at least the Jacobian's scale at home (`jacobian_scale`). Unlike sigma_max / sigma_min of J
    alone it is not 1 for a 1 x 1 J at a type-I singularity (the four-bar at its dead point: J = 0);
    inf when J has lost rank."""
    sv = np.linalg.svd(np.atleast_2d(J), compute_uv=False)
    top = max(float(sv[0]), jacobian_scale(robot))
    return top / float(sv[-1]) if sv[-1] > 0 else np.inf


def singularity_measures(robot: Robot, rd: RobotData, q) -> dict:
    """Conditioning of the passive closure Jacobian (type II, parallel) and of the actuated task
    Jacobian (type I, serial). Returns {'cond_passive', 'cond_actuated', 'sigma_min_passive',
    'sigma_min_actuated', 'cond_actuated_scaled'}; cond = inf at a singularity. cond_actuated is
    sigma_max / sigma_min of J (always 1 for one actuator); cond_actuated_scaled
    (`actuated_conditioning`) compares sigma_min with the Jacobian's scale at home too, and is the
    type-I test of `check_singularity`."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    Jx = task_jacobian(robot, rd, q, kinematics_done=True)
    Jp = Jc[:, robot.idx_vp]
    sp = np.linalg.svd(Jp, compute_uv=False) if Jp.size else np.array([1.0])
    sp = sp[:Jp.shape[1]] if Jp.size else sp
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


def check_singularity(robot: Robot, rd: RobotData, q, warn_cond=1e4, fail_cond=1e8) -> dict:
    """Warn (SingularityWarning) above `warn_cond`, raise SingularityError above `fail_cond`: the
    condition number of the passive closure Jacobian (type II) and the scale-aware one of the actuated
    Jacobian (type I, `actuated_conditioning`). Returns `singularity_measures`."""
    s = singularity_measures(robot, rd, q)
    for kind, key in (("parallel (type-II)", "cond_passive"), ("serial (type-I)", "cond_actuated_scaled")):
        what = f"condition number {s[key]:.3g}"
        if key == "cond_actuated_scaled":
            what += (f" (sigma_min of the actuated Jacobian {s['sigma_min_actuated']:.3g} against its scale "
                     f"{jacobian_scale(robot):.3g} at home)")
        if s[key] > fail_cond:
            raise SingularityError(f"{robot.name}: {kind} singularity: {what}")
        if s[key] > warn_cond:
            warnings.warn(f"{robot.name}: near a {kind} singularity: {what}", SingularityWarning, stacklevel=2)
    return s


def mobility(robot: Robot, rd: RobotData, q, tol=1e-9) -> int:
    """Degrees of freedom of the closed chain at q: nv - rank(J_c)."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    if robot.nc == 0:
        return robot.nv
    s = np.linalg.svd(Jc, compute_uv=False)
    return robot.nv - int(np.sum(s > tol * max(s[0], 1.0)))
