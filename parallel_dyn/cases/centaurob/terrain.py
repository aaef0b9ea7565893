"""Terrains for CENTAUROB's walks: a height function z(x, y) [m] (world frame, z up), the boxes that
draw it, and the walking path with its footholds (tread positions on stairs).

Every terrain is built from the robot's params (spec 03-05 ch. 4 [OURS]): flat; rough (a seeded sum
of smooth modes scaled to +-`rough_amplitude`); obstacle (a beam of `obstacle_height` across the path);
straight stairs (`stair_rise`, `stair_going`); circular stairs (walking-line radius `circular_radius`,
`circular_yaw_step` per tread, turning left).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError

NAMES = ("flat", "rough", "obstacle", "straight_stairs", "circular_stairs")
START_X = 0.0  # the nested start foothold, world origin
START_BACK = 0.15  # m: the start foothold's distance from the riser behind it (foot A's back edge + 1 cm)


@dataclass
class Terrain:
    """height(x, y) [m] (vectorised); `boxes` [(centre (3,), size (3,), yaw [rad])] drawn in meshcat;
    `path(s)` -> (x, y, yaw) of the walking line at arc length s [m]; `treads` the arc lengths of the
    tread starts on stairs (footholds are placed on a tread), else None."""

    name: str
    height: callable
    boxes: list = field(default_factory=list)
    path: callable = None
    treads: np.ndarray | None = None
    rise: float = 0.0
    going: float = 0.0
    doc: str = ""


def _straight_path(s):
    return START_X + s, 0.0, 0.0


def flat(p) -> Terrain:
    return Terrain("flat", lambda x, y: np.zeros(np.broadcast(x, y).shape), [], _straight_path, doc="flat ground")


def rough(p, seed=3) -> Terrain:
    """Smooth random heightfield: 12 plane-wave modes of wavelength >= `rough_wavelength`, scaled so that
    its extreme over the walking area is +-`rough_amplitude`."""
    amp, lam = p["rough_amplitude"], p["rough_wavelength"]
    rng = np.random.default_rng(seed)
    k = 2 * np.pi / (lam * rng.uniform(1.0, 2.5, 12))
    th = rng.uniform(0, 2 * np.pi, 12)
    ph = rng.uniform(0, 2 * np.pi, 12)
    kx, ky = k * np.cos(th), k * np.sin(th)

    def raw(x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        return np.sum(np.sin(kx * x[..., None] + ky * y[..., None] + ph), axis=-1)

    gx, gy = np.meshgrid(np.linspace(-0.5, 2.5, 121), np.linspace(-0.6, 0.6, 49))
    g = raw(gx, gy)
    off, scale = (g.max() + g.min()) / 2, amp / ((g.max() - g.min()) / 2)
    return Terrain("rough", lambda x, y: scale * (raw(x, y) - off), [], _straight_path,
                   doc=f"smooth random heightfield, +-{amp:g} m, wavelengths >= {lam:g} m (seed {seed})")


def obstacle(p, x0=0.3) -> Terrain:
    """A beam across the path: `obstacle_depth` long in x from x0, `obstacle_height` high, 1 m wide."""
    h, d = p["obstacle_height"], p["obstacle_depth"]

    def height(x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        return np.where((x >= x0) & (x <= x0 + d) & (np.abs(y) <= 0.5), h, 0.0)
    return Terrain("obstacle", height, [(np.array([x0 + d / 2, 0, h / 2]), np.array([d, 1.0, h]), 0.0)],
                   _straight_path, doc=f"a {h:g} m high, {d:g} m deep beam at x = {x0:g} m")


def straight_stairs(p, n_steps=4, first=None) -> Terrain:
    """Straight stairs along +x: tread k (k = 1..n) is k * rise high from x = first + (k-1) going;
    by default the start foothold (the origin) sits on the floor as the gait places feet on a tread."""
    r, g = p["stair_rise"], p["stair_going"]
    first = g - START_BACK if first is None else first

    def height(x, y):
        x = np.asarray(x, float) + 0 * np.asarray(y, float)
        return r * np.clip(np.floor((x - first) / g) + 1, 0, n_steps)
    boxes = [(np.array([first + (k - 0.5) * g + (n_steps - k) * g / 2, 0, (k - 0.5) * r]),
              np.array([g * (n_steps - k + 1), 1.0, r]), 0.0) for k in range(1, n_steps + 1)]
    treads = np.concatenate([[first - g], first + g * np.arange(n_steps)]) - START_X
    return Terrain("straight_stairs", height, boxes, _straight_path, treads, r, g,
                   doc=f"{n_steps} straight steps, {r:g} m rise, {g:g} m going")


def circular_stairs(p, n_steps=4, first_arc=None) -> Terrain:
    """Circular stairs turning left about the centre (0, R): on the walking line of radius R the
    robot starts at the origin heading +x; tread k spans `circular_yaw_step` of angle."""
    r, R, dpsi = p["stair_rise"], p["circular_radius"], p["circular_yaw_step"]
    c = np.array([0.0, R])
    # the start foothold centred on its tread (the nested feet span 0.23 m of the 0.236 m going)
    going = R * dpsi
    ext_back, ext_front = p["footA_radii"][1], p["footB_radii"][1]
    first_arc = going - ext_back - (going - ext_back - ext_front) / 2 if first_arc is None else first_arc
    a0 = first_arc / R  # the first riser's angle from the start [rad]

    def ang(x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        return np.arctan2(x - c[0], -(y - c[1]))  # 0 at the start, increasing to the left (ccw)

    def height(x, y):
        a = ang(x, y)
        rad = np.hypot(np.asarray(x, float) - c[0], np.asarray(y, float) - c[1])
        k = np.clip(np.floor((a - a0) / dpsi) + 1, 0, n_steps)
        return np.where((rad > R - 0.6) & (rad < R + 0.6) & (a > -np.pi / 2), r * k, 0.0)

    def path(s):
        a = s / R
        return c[0] + R * np.sin(a), c[1] - R * np.cos(a), a

    boxes = []
    for k in range(1, n_steps + 1):
        am = a0 + (k - 0.5) * dpsi
        for rr in np.linspace(R - 0.45, R + 0.45, 4):  # a wedge drawn as four boxes
            w = rr * dpsi
            boxes.append((np.array([c[0] + rr * np.sin(am), c[1] - rr * np.cos(am), k * r / 2]),
                          np.array([w, 0.9 / 4, k * r]), am))
    treads = R * np.concatenate([[a0 - dpsi], a0 + dpsi * np.arange(n_steps)])
    return Terrain("circular_stairs", height, boxes, path, treads, r, R * dpsi,
                   doc=f"{n_steps} circular steps, {r:g} m rise, {np.degrees(dpsi):g} deg per tread on a {R:g} m walking line")


def get(name: str, p) -> Terrain:
    """The terrain `name` (one of NAMES) with the robot's params `p` {name: value}."""
    makers = {"flat": flat, "rough": rough, "obstacle": obstacle, "straight_stairs": straight_stairs,
              "circular_stairs": circular_stairs}
    if name not in makers:
        raise InputError(f"unknown terrain {name!r}; terrains are {list(NAMES)}")
    return makers[name](p)
