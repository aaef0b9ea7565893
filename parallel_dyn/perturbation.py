"""Plant parameters perturbed from the nominal description (seeded), for plant-vs-model studies."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import closure
from .errors import ClosureError, InputError
from .robot import Robot


@dataclass(frozen=True)
class Perturbation:
    """Maximum perturbations at level 1 (spec 02 section 10): distances [m], masses [kg], inertias
    (relative). Each parameter is drawn uniformly in [-level * max, +level * max]."""

    distance: float = 1e-4
    mass: float = 0.01
    inertia_rel: float = 0.10


def perturbed(robot: Robot, level: float, seed: int, bounds: Perturbation = Perturbation()) -> Robot:
    """A copy of `robot` with every body's mass and rotational inertia, every joint placement and
    every closure anchor perturbed. level in [0, 1] scales `bounds`; the same seed gives the same plant.
    Massless bodies stay massless (a lumped point mass stays a point mass)."""
    if not 0.0 <= level <= 1.0:
        raise InputError(f"perturbation level must be in [0, 1], got {level}")
    rng = np.random.default_rng(seed)
    r = robot.copy()
    m = r.model
    u = lambda n=1: rng.uniform(-1.0, 1.0, n)  # noqa: E731
    for j in range(1, m.njoints):
        Y = m.inertias[j]
        if Y.mass > 0:
            mass = max(Y.mass + level * bounds.mass * u()[0], 1e-3 * Y.mass)
            I = Y.inertia * (1.0 + level * bounds.inertia_rel * u()[0])
            m.inertias[j] = pin.Inertia(mass, Y.lever.copy(), I)
        M = m.jointPlacements[j]
        m.jointPlacements[j] = pin.SE3(M.rotation, M.translation + level * bounds.distance * u(3))

    def anchor(M):
        return pin.SE3(M.rotation, M.translation + level * bounds.distance * u(3))
    r.rebuild_closures(anchor)
    try:  # over-constrained loops (parallelograms) may no longer assemble with independent offsets
        closure.solve_closure(r, r.create_data(), r.q_home, fixed_v=[])
    except ClosureError as e:
        raise ClosureError(f"{robot.name}: the perturbed plant (level {level}, seed {seed}) cannot be assembled: "
                           f"{e}. Geometric perturbations suit non-redundant closures only; use "
                           f"Perturbation(distance=0) for this robot") from None
    return r
