"""The U-P-S platform family (UpsPlant, parallel_dyn/native/ups_plant.cpp on reduced_plant.hpp; six-legged
platforms): one free flyer on the world (the platform) and legs of a revolute joint on the world, a
second revolute joint through the same point, a prismatic joint with no offset, closed by a spherical
closure at a point of the prismatic axis on the platform, and optionally revolute or prismatic joints on
the platform that no closure constrains (a serial arm: further coordinates; the platform's subtree then
enters from crba and rnea on its own model, `platform_model`). State: the platform pose and twist (and the arm's joints); the legs follow in
closed form, so the closures hold exactly (no Baumgarte term, no projection). The accelerations equal
constraintDynamics' at every consistent state (tests/test_reduced_plant.py).

    layout = fits(robot, q)     # an UpsLayout, or ReducedPlantUnavailable naming what does not fit
    compiled(mod, plant, options, layout, q, v, h, tau_applied, frame_pose)   # the C++ plant
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .readers import PRISMATIC, REVOLUTE, TOL, axis, chunk, closure_ends, construct, freedoms, reader

NAME = "ups"
DOC = "platforms on U-P-S legs"


@dataclass
class UpsLayout:
    """The U-P-S platform's reading of a model, as UpsPlant takes it."""

    kind = "ups"
    ff_joint: int
    ff_iq: int
    ff_iv: int
    leg_joint: list = field(default_factory=list)  # each leg's first revolute joint (the other two follow)
    leg_iq: list = field(default_factory=list)
    leg_iv: list = field(default_factory=list)
    leg_geo: list = field(default_factory=list)  # B (3), R1p (9), a1 (3), R2p (9), a2 (3), R3p (9), ap (3), s
    leg_anchor: list = field(default_factory=list)  # the closure point on the platform (platform frame, 3)
    free_joints: list = field(default_factory=list)  # joints on the platform no closure constrains (a serial arm)
    free_iq: list = field(default_factory=list)
    free_iv: list = field(default_factory=list)
    platform_model: pin.Model | None = None  # with free joints: the platform's subtree alone (legs locked)

    @property
    def n_x(self) -> int:
        """The reduced coordinates: the platform pose (position, quaternion) and the free joints."""
        return 7 + len(self.free_iq)


def fits(robot, q: np.ndarray) -> UpsLayout:
    """The U-P-S platform layout of `robot` (q: a consistent configuration). ReducedPlantUnavailable names
    the joint or closure that does not fit."""
    m, refuse, kinds, ff = reader(robot, "a U-P-S platform")
    L = UpsLayout(ff_joint=ff, ff_iq=m.joints[ff].idx_q, ff_iv=m.joints[ff].idx_v)
    covered = {ff}
    for k, cm in enumerate(robot.rigid_constraint_models):
        where, j3, tip, _, anchor = closure_ends(robot, k, cm, {ff}, refuse)
        j2 = m.parents[j3]
        j1 = m.parents[j2] if j2 > 0 else 0
        if (kinds[j3] not in PRISMATIC or kinds[j2] not in REVOLUTE or kinds[j1] not in REVOLUTE
                or m.parents[j1] != 0 or (j2, j3) != (j1 + 1, j1 + 2)):
            refuse(f"{where}: the leg {m.names[j3]!r} is not a prismatic joint on two revolute joints on the world")
        if np.abs(m.jointPlacements[j2].translation).max() > TOL or np.abs(m.jointPlacements[j3].translation).max() > TOL:
            refuse(f"{where}: the leg's second revolute or prismatic joint is offset from the first joint's centre")
        ap = axis(m.joints[j3])
        t = np.array(tip.translation)
        s = float(t @ ap)
        if np.abs(t - s * ap).max() > TOL:
            refuse(f"{where}: the closure point {t.tolist()} is off the prismatic axis of {m.names[j3]!r}")
        P1, P2, P3 = m.jointPlacements[j1], m.jointPlacements[j2], m.jointPlacements[j3]
        L.leg_joint.append(j1)
        L.leg_iq.append(m.joints[j1].idx_q)
        L.leg_iv.append(m.joints[j1].idx_v)
        L.leg_geo.extend([*P1.translation, *np.array(P1.rotation).ravel(), *axis(m.joints[j1]),
                          *np.array(P2.rotation).ravel(), *axis(m.joints[j2]), *np.array(P3.rotation).ravel(), *ap, s])
        L.leg_anchor.extend(np.array(anchor.translation))
        covered |= {j1, j2, j3}
    for i in range(1, m.njoints):  # joints on the platform's side that no closure constrains: a serial arm
        if i not in covered and (m.parents[i] == ff or m.parents[i] in L.free_joints) and \
                (kinds[i] in REVOLUTE or kinds[i] in PRISMATIC):
            L.free_joints.append(i)
            L.free_iq.append(m.joints[i].idx_q)
            L.free_iv.append(m.joints[i].idx_v)
    covered |= set(L.free_joints)
    idle = [m.names[i] for i in range(1, m.njoints) if i not in covered]
    if idle:
        refuse(f"joints {idle} are not the platform, legs or 1-DOF joints carried by the platform")
    for k, j in enumerate(L.leg_joint):  # the closed form takes the leg's axis from its base to the platform
        if q[m.joints[j + 2].idx_q] + L.leg_geo[40 * k + 39] <= 0:
            refuse(f"the leg {m.names[j + 2]!r} has no positive length at this configuration")
    null = freedoms(robot, q)
    if null.shape[0] != 6 + len(L.free_iq):
        refuse(f"at this configuration the closed chain has {null.shape[0]} freedoms (the platform and the "
               f"joints it carries: {6 + len(L.free_iq)})")
    if L.free_joints:
        keep = {ff, *L.free_joints}
        L.platform_model = pin.buildReducedModel(m, [i for i in range(1, m.njoints) if i not in keep], q)
    return L


def typed(mod, L: UpsLayout):
    """`L` as the compiled module's mod.UpsLayout (its UpsLeg)."""
    legs = [mod.UpsLeg(int(j), int(iq), int(iv), chunk(L.leg_geo, 40, k), chunk(L.leg_anchor, 3, k))
            for k, (j, iq, iv) in enumerate(zip(L.leg_joint, L.leg_iq, L.leg_iv))]
    return mod.UpsLayout(int(L.ff_joint), int(L.ff_iq), int(L.ff_iv), legs, [int(i) for i in L.free_iq],
                         [int(i) for i in L.free_iv], L.platform_model)


def compiled(mod, plant, o, layout: UpsLayout, q, v, h: float, tau_applied, frame_pose):
    """The UpsPlant of a run's plant on its arrays (see readers.construct)."""
    return construct(mod.UpsPlant, plant, o, q, v, h, tau_applied, frame_pose, typed(mod, layout))
