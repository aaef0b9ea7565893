"""The Wide-Open robot's fracture-reduction sequence (spec 03-05 [OURS]), registered in
models/wide_open/robot.yaml."""
from __future__ import annotations

import numpy as np

from ...trajectories import Trajectory, piecewise_quintic
from .analytic import geometry

SEGMENT_TIME = 5.0  # s, one quintic rest-to-rest move per step (spec 03-05 [OURS])
# the reduction steps, relative moves of (x, y, z [m], roll, pitch, yaw [rad]) (spec 03-05 [OURS])
STEPS = (("distraction", [0.0, 0.0, 0.020, 0.0, 0.0, 0.0]),
         ("alignment", [0.008, -0.005, 0.0, 0.0, 0.0, 0.0]),
         ("angulation", [0.0, 0.0, 0.0, np.radians(8.0), np.radians(5.0), 0.0]),
         ("torsion", [0.0, 0.0, 0.0, 0.0, 0.0, np.radians(15.0)]),
         ("compression", [0.0, 0.0, -0.005, 0.0, 0.0, 0.0]))


def waypoints(start=None) -> np.ndarray:
    """(6, 6) poses: the start (default: the home pose) and the pose after each step."""
    x0 = np.array([0.0, 0.0, geometry().home_height, 0.0, 0.0, 0.0]) if start is None else np.asarray(start, float)
    return np.cumsum(np.vstack([x0] + [s for _, s in STEPS]), axis=0)


def reduction() -> Trajectory:
    """The reduction sequence from the home pose: distraction +20 mm along z, alignment 8 mm in x and
    -5 mm in y, angulation 8 deg about x and 5 deg about y, torsion 15 deg about z, compression -5 mm,
    each a 5 s quintic move (25 s; rest to rest, analytic derivatives)."""
    pq = piecewise_quintic(waypoints(), SEGMENT_TIME)
    return Trajectory("reduction", pq.duration, pq,
                      "fracture reduction: distraction, alignment, angulation, torsion, compression (5 s each)")
