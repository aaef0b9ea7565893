"""Closed forms of the two 2R2T robots (outputs x = (x, y, alpha, beta) [m, m, rad, rad]; O' = (x, y, z0),
R = Rx(alpha) Ry(beta)). Checked against the general numerical solvers by the tests."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...errors import UnreachablePoseError
from ...registry import load_params


@lru_cache(maxsize=1)
def _d4():
    """d4 [m] of models/uncoupled_2r2t/params.yaml (read once)."""
    return float(load_params("uncoupled_2r2t")["d4"])


def isotropic_inverse_kinematics(x):
    """The fully-isotropic robot: q_a = x (its Jacobian is I4)."""
    return np.array(x, float)


def uncoupled_inverse_kinematics(x):
    """The uncoupled robot: q_a = (x, y, alpha, d4 sin(beta) cos(alpha)); x (4,) or (N, 4)."""
    x = np.array(x, float)
    qa = x.copy()
    qa[..., 3] = _d4() * np.sin(x[..., 3]) * np.cos(x[..., 2])
    return qa


def uncoupled_forward_kinematics(qa, x0=None):
    """The uncoupled robot: beta = asin(q4 / (d4 cos alpha)) (the branch |beta| < 90 deg)."""
    qa = np.array(qa, float)
    x = qa.copy()
    s = qa[..., 3] / (_d4() * np.cos(qa[..., 2]))
    if np.any(np.abs(s) > 1):
        raise UnreachablePoseError(f"uncoupled_2r2t: limb 4 slide q4 = {qa[..., 3]} out of reach at alpha = {qa[..., 2]}")
    x[..., 3] = np.arcsin(s)
    return x


def uncoupled_jacobian(x):
    """J = dx/dq_a (4, 4) of the uncoupled robot, lower triangular:
    beta_dot = tan(alpha) tan(beta) alpha_dot + q4_dot / (d4 cos(alpha) cos(beta))."""
    a, b = float(x[2]), float(x[3])
    J = np.eye(4)
    J[3, 2] = np.tan(a) * np.tan(b)
    J[3, 3] = 1.0 / (_d4() * np.cos(a) * np.cos(b))
    return J
