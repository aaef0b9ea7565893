"""Veloce's named trajectories (registered in models/veloce/robot.yaml)."""
from __future__ import annotations

import numpy as np

from ...trajectories import Trajectory, piecewise_quintic

# --- pick-and-place -----------------------------------------------------------------------------
PICK_AND_PLACE_MOVE_TIME = 0.2  # s, spec 01 §11: 5th-order segments of 0.2 s each
PICK_AND_PLACE_DWELL = 0.2  # s held at each pick and place point (gripper time); 0.1 s at the two ends
_PICK = (-0.10, 0.05)
_PLACE = (0.10, -0.05)
_Z_WORK, _Z_UP = -0.55, -0.45
_CYCLES = 5


def _pick_and_place_waypoints():
    """Waypoints and per-waypoint dwells of the Veloce pick-and-place cycle, repeated _CYCLES times."""
    wps, dwell = [(*_PICK, _Z_WORK, 0.0)], [PICK_AND_PLACE_DWELL / 2]
    for k in range(_CYCLES):
        s = 0.5 if k % 2 == 0 else -0.5  # the tool turns by +-0.5 rad during each transfer
        for w, d in [((*_PICK, _Z_UP, 0.0), 0.0),  # lift
                     ((*_PLACE, _Z_UP, s), 0.0),  # transfer and turn
                     ((*_PLACE, _Z_WORK, s), PICK_AND_PLACE_DWELL),  # lower, place
                     ((*_PLACE, _Z_UP, s), 0.0),  # lift
                     ((*_PICK, _Z_UP, 0.0), 0.0),  # transfer back, turn back
                     ((*_PICK, _Z_WORK, 0.0), PICK_AND_PLACE_DWELL)]:  # lower, pick
            wps.append(w)
            dwell.append(d)
    dwell[-1] = PICK_AND_PLACE_DWELL / 2
    return np.array(wps), np.array(dwell)


def pick_and_place() -> Trajectory:
    """Veloce pick-and-place (spec 01 §11): rest-to-rest 0.2 s quintic moves, 8.0 s in all.

    Cycle (1.6 s, 5 cycles): pick P = (-0.10, 0.05, -0.55) m, s = 0 -> lift to z = -0.45 -> transfer to
    (0.10, -0.05, -0.45) while turning s to +0.5 rad (odd cycles) or -0.5 rad (even cycles) -> lower to
    place at z = -0.55 -> lift -> transfer back turning s to 0 -> lower to P. The plate rests 0.2 s at
    each pick and place (0.1 s at t = 0 and at the end) and stops without dwelling at the lifted points.
    Path range: x in [-0.10, 0.10], y in [-0.05, 0.05], z in [-0.55, -0.45] m, s in [-0.5, 0.5] rad,
    reachable everywhere (checked with analytic.inverse_kinematics on dense samples).
    Peaks: translation speed 2.10 m/s and acceleration 32.3 m/s^2 (transfers; limits 10 m/s, 200 m/s^2),
    vertical moves 0.94 m/s, 14.4 m/s^2; tool rotation 4.69 rad/s, 72.2 rad/s^2.
    """
    W, d = _pick_and_place_waypoints()
    pq = piecewise_quintic(W, PICK_AND_PLACE_MOVE_TIME, d)
    return Trajectory("pick-and-place", pq.duration, pq, pick_and_place.__doc__.splitlines()[0])


