"""Named reference trajectories with analytic derivatives.

A trajectory maps time t [s] to (x, xd, xdd) in the robot's task coordinates (see kinematics.py).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import InputError, UnknownNameError
from .robot import normalize_name


@dataclass(frozen=True)
class Trajectory:
    name: str
    duration: float  # [s]
    fn: Callable  # t -> (x, xd, xdd)
    doc: str = ""

    def __call__(self, t):
        return self.fn(float(t))

    def times(self, samples: int) -> np.ndarray:
        """`samples` instants evenly spaced over [0, duration], both ends included."""
        if int(samples) < 2:
            raise InputError(f"trajectory {self.name!r}: need at least 2 samples, got {samples}")
        return np.linspace(0.0, self.duration, int(samples))


def _sine(center, amplitude, omega, phase=None):
    """x = center + amplitude * sin(omega t + phase), per coordinate."""
    c, A, w = (np.asarray(v, float) for v in (center, amplitude, omega))
    ph = np.zeros_like(c) if phase is None else np.asarray(phase, float)

    def fn(t):
        s, co = np.sin(w * t + ph), np.cos(w * t + ph)
        return c + A * s, A * w * co, -A * w ** 2 * s
    return fn


_TSAI_OMEGA = 3.0  # rad/s, spec 02 section 6.2
_TSAI_HOME = [-1.5, 0.0, 1.0, 0.0, 0.0, 0.0]

_REGISTRY = {
    "gough_stewart": [
        Trajectory("tsai-constant-orientation", 2 * np.pi / _TSAI_OMEGA,
                   _sine(_TSAI_HOME, [0.2, 0.2, 0.2, 0, 0, 0], _TSAI_OMEGA),
                   "spec 02 6.2 trajectory 1: p = [-1.5 + 0.2 sin 3t, 0.2 sin 3t, 1 + 0.2 sin 3t], zero orientation"),
        Trajectory("tsai-constant-position", 2 * np.pi / _TSAI_OMEGA,
                   _sine(_TSAI_HOME, [0, 0, 0, 0, 0, 0.35], _TSAI_OMEGA),
                   "spec 02 6.2 trajectory 2: p = [-1.5, 0, 1], yaw = 0.35 sin 3t"),
    ],
    "veloce": [
        Trajectory("sine", 2.0, _sine([0, 0, -0.5, 0], [0.05, 0.05, 0.03, 0.3], [np.pi, np.pi, 2 * np.pi, np.pi],
                                      [0, np.pi / 2, 0, 0]),
                   "a circle of radius 5 cm with a 3 cm vertical oscillation and +-0.3 rad of s"),
    ],
    "veloce_simplified": [],  # filled below: same trajectories as veloce
    "delta": [
        Trajectory("sine", 2.0, _sine([0, 0, -0.6], [0.08, 0.08, 0.04], [np.pi, np.pi, 2 * np.pi], [0, np.pi / 2, 0]),
                   "a circle of radius 8 cm with a 4 cm vertical oscillation"),
    ],
    "fourbar": [
        Trajectory("sine", 2.0, _sine([1.95], [0.3], [np.pi]), "rocker angle 1.95 + 0.3 sin(pi t) rad"),
    ],
}
_REGISTRY["veloce_simplified"] = _REGISTRY["veloce"]


def names(robot: str) -> list[str]:
    return [t.name for t in _REGISTRY.get(normalize_name(robot), [])]


def get(robot: str, name: str) -> Trajectory:
    """The named trajectory of a robot; hyphens and underscores are interchangeable."""
    trajs = _REGISTRY.get(normalize_name(robot), [])
    for t in trajs:
        if normalize_name(t.name) == normalize_name(name):
            return t
    raise UnknownNameError(f"unknown trajectory {name!r} for robot {robot!r}; available: "
                           f"{', '.join(t.name for t in trajs) or 'none'}")
