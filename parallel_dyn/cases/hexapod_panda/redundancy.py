"""Redundancy resolution of the macro-mini chain: 15 actuators (6 legs, 7 arm joints, 2 fingers) for a
6-coordinate tool task.

Three tasks in strict priority (Siciliano-Slotine), solved by Gauss-Newton steps over the full joint
velocity space (truncated pseudo-inverses) with the loop closures as hard equations:

1. the loops closed and the tool frame at its pose x (6 task coordinates, world frame);
2. in the null space of 1, the platform frame at its pose p (the hexapod at home, or compensating a
   base motion: its home minus the base displacement), weight `platform_weight`;
3. in the null space of 1 and 2, every actuated joint towards its home value (`posture_weight`): what
   tasks 1-2 leave free, the arm's one self-motion (7 joints + 6 legs for 12 task rows) and the two
   fingers, which no other task moves.

With a 7-joint arm and a 6-leg hexapod, tasks 1 and 2 are both met whenever the arm can reach the tool
pose from the platform pose; task 3 then fixes the arm's elbow and the fingers. With both gains 1 each
iteration is a full Gauss-Newton step of every level, and at the converged q the actuated posture error is
stationary (locally least) over the configurations meeting tasks 1 and 2 (a test checks it). Step:
dv = A1^+ e1 + N1 (A2 N1)^+ (w2 e2 - A2 A1^+ e1) + N12 (A3 N12)^+ (w3 e3 - A3 dv12), N = I - A^+ A.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from ... import closure, kinematics as K
from ...errors import UnreachablePoseError
from ...registry import load_params

PLATFORM = "platform"
NAME = "hexapod_panda"


def _pinv(A, rcond=1e-10):
    return np.linalg.pinv(A, rcond=rcond) if A.size else A.T


def platform_pose(robot, rd, q) -> np.ndarray:
    """Pose of the platform frame [x y z roll pitch yaw] (world frame) at q."""
    pin.forwardKinematics(robot.model, rd.data, q)
    M = pin.updateFramePlacement(robot.model, rd.data, robot.frame_id(PLATFORM))
    return np.concatenate([M.translation, pin.rpy.matrixToRpy(M.rotation)])


def _pose_error_and_jacobian(robot, rd, fid, target):
    """(pose - target with wrapped angles, d pose / d v) of frame fid; kinematics done in rd.data."""
    m, d = robot.model, rd.data
    M = pin.updateFramePlacement(m, d, fid)
    rpy = pin.rpy.matrixToRpy(M.rotation)
    e = np.concatenate([M.translation, rpy]) - target
    e[3:] = (e[3:] + np.pi) % (2 * np.pi) - np.pi
    J = pin.getFrameJacobian(m, d, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    E = pin.rpy.computeRpyJacobian(rpy, pin.ReferenceFrame.WORLD)
    return e, np.vstack([J[:3], np.linalg.solve(E, J[3:])])


def resolve(robot, rd, x, p_platform, q_guess, weights=None, tol=1e-11, max_iter=50):
    """Full configuration q (nq,) for tool pose x (6,) and platform target p_platform (6,) [m, rad],
    by the three-level priority of the module docstring, from q_guess (a closed configuration near the
    answer). Raises UnreachablePoseError when the tool pose (level 1) cannot be met."""
    w = weights or load_params(NAME)
    w2, w3 = float(w["platform_weight"]), float(w["posture_weight"])
    fid_p = robot.frame_id(PLATFORM)
    qa_home = robot.q_home[robot.idx_qa]
    q = np.array(q_guess, float)
    for it in range(max_iter):
        r, Jc = closure.residual_and_jacobian(robot, rd, q)  # joint Jacobians of q in rd.data
        Jt = K.task_jacobian(robot, rd, q, kinematics_done=True)
        et = K.task_error(robot, K.task_pose(robot, rd, q), x)
        A1, e1 = np.vstack([Jc, Jt]), -np.concatenate([r, et])
        ep, A2 = _pose_error_and_jacobian(robot, rd, fid_p, p_platform)
        A3 = np.zeros((robot.n_act, robot.nv))
        A3[np.arange(robot.n_act), robot.idx_va] = 1.0
        e3 = qa_home - q[robot.idx_qa]
        P1 = _pinv(A1)
        dv = P1 @ e1
        N1 = np.eye(robot.nv) - P1 @ A1
        B = A2 @ N1
        dv = dv + N1 @ _pinv(B, 1e-8) @ (-w2 * ep - A2 @ dv)
        N12 = N1 - N1 @ _pinv(B, 1e-8) @ B
        C = A3 @ N12
        dv = dv + N12 @ _pinv(C, 1e-8) @ (w3 * e3 - A3 @ dv)
        if np.linalg.norm(e1) < tol and np.linalg.norm(dv) < 1e-10:
            break
        q = pin.integrate(robot.model, q, dv)
    r = closure.residual(robot, rd, q)
    et = K.task_error(robot, K.task_pose(robot, rd, q), x)
    if np.linalg.norm(r) > 1e-9 or np.linalg.norm(et) > 1e-9:
        raise UnreachablePoseError(f"{robot.name}: tool pose {np.round(x, 6).tolist()} with the platform at "
                                   f"{np.round(p_platform, 6).tolist()} not reached (closure {np.linalg.norm(r):.3g}, "
                                   f"tool error {np.linalg.norm(et):.3g})")
    K.check_joint_limits(robot, q, f"tool pose {np.round(x, 6).tolist()}")
    return q


def resolve_path(robot, rd, X, P, q0=None):
    """Configurations Q (N, nq) along tool poses X (N, 6) and platform targets P (N, 6), each sample
    warm-started from the previous one (q0: the first guess, default the closed home)."""
    q = closure.solve_closure(robot, rd, robot.q_home) if q0 is None else np.asarray(q0, float)
    w = load_params(NAME)
    Q = np.empty((len(X), robot.nq))
    for k, (x, p) in enumerate(zip(X, P)):
        q = Q[k] = resolve(robot, rd, x, p, q, w)
    return Q
