"""Plant parameters perturbed from the nominal description (seeded), for plant-vs-model studies."""
from __future__ import annotations

import dataclasses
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


def perturbed_parameters(robot: Robot, level: float, seed: int, points=(), anchors=(), com_distances=(),
                         bounds: Perturbation = Perturbation()) -> Robot:
    """A copy of `robot` with only the parameters a description states perturbed, each drawn uniformly
    in [-level * bound, +level * bound] (`bounds`: distances [m], masses [kg], inertias (relative)):

    - every body's mass (massless bodies stay massless) and its rotational inertia about its centre of
      mass (one relative factor per body);
    - points: names of joints whose placement translation (in the parent joint's frame) is a stated
      point: each of its three coordinates;
    - anchors: (closure name, 1 or 2): the closure anchor on that side is a stated point on its link:
      each coordinate (the other anchor, and every closure not named, stay as described);
    - com_distances: names of joints whose body's centre of mass lies at a stated distance from the
      joint origin: that distance (the CoM moves along its direction; the inertia about the CoM is kept).

    Draws come from one `np.random.default_rng(seed)` stream in a fixed order: for each joint in model
    order its mass and inertia factor (massive bodies), its CoM distance, its point; then the anchors
    in the order given. The same seed gives the same plant. Raises InputError for unknown names."""
    if not 0.0 <= level <= 1.0:
        raise InputError(f"perturbation level must be in [0, 1], got {level}")
    rng = np.random.default_rng(seed)
    r = robot.copy()
    m = r.model
    names = set(m.names)
    for what, items in (("points", points), ("com_distances", com_distances)):
        bad = [n for n in items if n not in names]
        if bad:
            raise InputError(f"perturbed_parameters: {what}: no joint {bad[0]!r} in {robot.name}")
    u = lambda n=1: rng.uniform(-1.0, 1.0, n)  # noqa: E731
    dist, points, com_distances = level * bounds.distance, set(points), set(com_distances)
    for j in range(1, m.njoints):
        Y = m.inertias[j]
        mass, lever, I = Y.mass, Y.lever.copy(), Y.inertia.copy()
        if Y.mass > 0:
            mass = max(Y.mass + level * bounds.mass * u()[0], 1e-3 * Y.mass)
            I = I * (1.0 + level * bounds.inertia_rel * u()[0])
        if m.names[j] in com_distances:
            n = np.linalg.norm(lever)
            if n == 0:
                raise InputError(f"perturbed_parameters: com_distances: the body of joint {m.names[j]!r} has its "
                                 f"centre of mass at the joint origin (no direction to move it along)")
            lever = lever * (1.0 + dist * u()[0] / n)
        m.inertias[j] = pin.Inertia(mass, lever, I)
        if m.names[j] in points:
            M = m.jointPlacements[j]
            m.jointPlacements[j] = pin.SE3(M.rotation, M.translation + dist * u(3))
    closures = {c.name: c for c in r.description.closures}
    moved = dict(closures)
    for name, side in anchors:
        if name not in closures or side not in (1, 2):
            raise InputError(f"perturbed_parameters: anchors: no closure {name!r} side {side!r} in {robot.name} "
                             f"(closures: {', '.join(closures)}; side 1 or 2)")
        key = "link1" if side == 1 else "link2"
        a = getattr(moved[name], key)
        a = dataclasses.replace(a, xyz=tuple(np.asarray(a.xyz, float) + dist * u(3)))
        moved[name] = dataclasses.replace(moved[name], **{key: a})
    if anchors:
        r.description = dataclasses.replace(r.description, closures=type(r.description.closures)(
            moved[c.name] for c in r.description.closures))
        r.rebuild_closures()
    return r
