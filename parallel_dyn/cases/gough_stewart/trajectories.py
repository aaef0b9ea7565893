"""The Gough-Stewart platform's named trajectories that are not plain sinusoids (registered in
models/gough_stewart/robot.yaml)."""
from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...trajectories import Trajectory

# --- helix ----------------------------------------------------------------------------------
HELIX_CENTER_X = -1.5  # m, spec 02 §9: the offset lost in extraction (Fig. 9 axes, workspace centre)
HELIX_DURATION = 3.5  # s, spec 02 §9: time axes of Figs. 12-13
_HELIX_R, _HELIX_W, _HELIX_Z0, _HELIX_VZ = 0.4, 10.0, 1.2, 0.1592  # m, rad/s, m, m/s (eq 67)
_HELIX_ANG, _HELIX_WANG = 10 * np.pi / 180, 12.0  # rad, rad/s (eq 67)


def helix(center_x=HELIX_CENTER_X, duration=HELIX_DURATION) -> Trajectory:
    """Helicoidal reference of spec 02 eq 67, horizontally centred at (center_x, 0):
        x = center_x + 0.4 cos 10t,  y = 0.4 sin 10t,  z = 1.2 + 0.1592 t            [m]
        roll = a sin 12t,  pitch = a cos 12t,  yaw = a sin 12t,  a = 10 pi / 180      [rad]
    center_x = 0 is eq 67 as printed; the default -1.5 m is the workspace centre (spec 02 §9).
    Analytic derivatives. Duration 3.5 s by default (z from 1.2 to 1.757 m)."""
    cx, duration = float(center_x), float(duration)
    if not np.isfinite(cx) or not (np.isfinite(duration) and duration > 0):
        raise InputError(f"helix: center_x must be finite and duration positive, got {center_x}, {duration}")
    R, w, a, wa = _HELIX_R, _HELIX_W, _HELIX_ANG, _HELIX_WANG

    def fn(t):
        c, s, ca, sa = np.cos(w * t), np.sin(w * t), np.cos(wa * t), np.sin(wa * t)
        x = np.array([cx + R * c, R * s, _HELIX_Z0 + _HELIX_VZ * t, a * sa, a * ca, a * sa])
        xd = np.array([-R * w * s, R * w * c, _HELIX_VZ, a * wa * ca, -a * wa * sa, a * wa * ca])
        xdd = np.array([-R * w * w * c, -R * w * w * s, 0.0, -a * wa * wa * sa, -a * wa * wa * ca,
                        -a * wa * wa * sa])
        return x, xd, xdd
    return Trajectory("helix", duration, fn, f"spec 02 eq 67 helix centred at x = {cx:g} m, {duration:g} s")


