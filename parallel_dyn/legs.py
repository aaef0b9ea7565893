"""Leg-space kinematics and statics of a platform on legs (six, usually), in closed form.

Such a platform joins a base to a platform by legs i from the base point a_i (base frame) to the platform
point d_i (platform frame). With the platform pose (p, R) in the base frame:

    l_i = p + R d_i - a_i,     |l_i| = leg length,     u_i = l_i / |l_i|
    ldot_i = u_i . v + ((R d_i) x u_i) . omega          (v, omega: platform origin velocity and
                                                         angular velocity, base frame)

so the inverse Jacobian J (n, 6) has rows [u_i, (R d_i) x u_i], and leg forces f (tension < 0,
compression/pushing the platform > 0) balance a platform wrench w = [force; moment about p] when
J^T f = w. Everything is plain numpy; points are (n, 3) arrays in metres.
"""
from __future__ import annotations

import numpy as np

from .errors import InputError, SingularityError


def _points(a, name):
    a = np.asarray(a, float)
    if a.ndim != 2 or a.shape[1] != 3 or not np.all(np.isfinite(a)):
        raise InputError(f"{name}: expected a finite (n, 3) array of points [m], got shape {a.shape}")
    return a


def _pose(position, rotation):
    p = np.asarray(position, float).reshape(3)
    R = np.asarray(rotation, float).reshape(3, 3)
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(R))):
        raise InputError("platform pose: non-finite position or rotation")
    return p, R


def leg_vectors(base_points, platform_points, position, rotation) -> np.ndarray:
    """l_i = p + R d_i - a_i (n, 3) [m], base frame."""
    a = _points(base_points, "base points a_i")
    d = _points(platform_points, "platform points d_i")
    if a.shape != d.shape:
        raise InputError(f"legs: {len(a)} base points but {len(d)} platform points")
    p, R = _pose(position, rotation)
    return p + d @ R.T - a


def leg_lengths(base_points, platform_points, position, rotation) -> np.ndarray:
    """Leg lengths |l_i| (n,) [m] of the platform pose (p [m], R) in the base frame."""
    return np.linalg.norm(leg_vectors(base_points, platform_points, position, rotation), axis=1)


def inverse_jacobian(base_points, platform_points, position, rotation) -> np.ndarray:
    """J (n, 6) with ldot = J [v; omega] (v: platform origin velocity, omega: angular velocity, both
    in the base frame)."""
    l = leg_vectors(base_points, platform_points, position, rotation)
    n = np.linalg.norm(l, axis=1)
    if np.any(n < 1e-12):
        raise SingularityError(f"legs: leg {int(np.argmin(n)) + 1} has zero length")
    u = l / n[:, None]
    rd = np.asarray(platform_points, float) @ np.asarray(rotation, float).reshape(3, 3).T
    J = np.empty((len(u), 6))
    J[:, :3] = u
    # (R d_i) x u_i, written out: np.cross costs ten times more on these small arrays
    J[:, 3] = rd[:, 1] * u[:, 2] - rd[:, 2] * u[:, 1]
    J[:, 4] = rd[:, 2] * u[:, 0] - rd[:, 0] * u[:, 2]
    J[:, 5] = rd[:, 0] * u[:, 1] - rd[:, 1] * u[:, 0]
    return J


def leg_forces(jacobian, wrench, max_cond=1e8) -> np.ndarray:
    """Leg forces f (n,) [N] (> 0 pushes the platform away from the base) with J^T f = wrench
    ([force (N); moment about the platform origin (N m)], base frame); minimum norm when n > 6.
    Raises SingularityError when J has rank < 6."""
    J = np.asarray(jacobian, float)
    w = np.asarray(wrench, float).reshape(6)
    if J.shape == (6, 6):  # six legs: one solution (an LU solve, checked by its 1-norm condition)
        try:
            f = np.linalg.solve(J.T, w)
        except np.linalg.LinAlgError:
            f = None
        if f is not None and np.linalg.norm(J, 1) * np.linalg.norm(np.linalg.inv(J), 1) < max_cond:
            return f
        raise SingularityError("legs: leg Jacobian singular (6 legs, condition above "
                               f"{max_cond:g})")
    s = np.linalg.svd(J, compute_uv=False)
    if s[-1] <= s[0] / max_cond:
        raise SingularityError(f"legs: leg Jacobian singular (condition {s[0] / max(s[-1], 1e-300):.3g})")
    return np.linalg.lstsq(J.T, w, rcond=None)[0]
