"""The Delta-type plant family (TranslatingPlant, parallel_dyn/native/translating_plant.cpp on
reduced_plant.hpp): one free-flyer part on the world (the platform), optional prismatic parts on it, and
revolute arms on the world, each carrying bars on U joints (RY then RX, through the elbow, the RX joint
with no offset), every bar closed by a spherical closure at a point of its -z axis on a platform part;
the closures must hold the platform's orientation (the closed chain's velocities have no platform
rotation). Parallelogram forearms are such bars. State: the platform position and the prismatic
coordinates; every other joint follows in closed form, so the closures hold exactly (no Baumgarte term,
no projection). The accelerations equal constraintDynamics' at every consistent state
(tests/test_reduced_plant.py).

    layout = fits(robot, q)     # a TranslatingLayout, or ReducedPlantUnavailable naming what does not fit
    compiled(mod, plant, options, layout, q, v, h, tau_applied, frame_pose)   # the C++ plant
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .readers import PRISMATIC, REVOLUTE, TOL, axis, chunk, closure_ends, construct, freedoms, reader

NAME = "translating"
DOC = "Delta-type robots"


@dataclass
class TranslatingLayout:
    """The Delta-type reading of a model: indices (q, v) and geometry, as TranslatingPlant takes them."""

    kind = "translating"
    ff_joint: int
    ff_iq: int
    ff_iv: int
    part_joint: list = field(default_factory=list)
    part_iq: list = field(default_factory=list)
    part_iv: list = field(default_factory=list)
    part_axis: list = field(default_factory=list)  # world direction of each prismatic part's motion
    part_geo: list = field(default_factory=list)  # placement in the free flyer's frame: t (3), R row-major (9)
    arm_joint: list = field(default_factory=list)
    arm_iq: list = field(default_factory=list)
    arm_iv: list = field(default_factory=list)
    arm_geo: list = field(default_factory=list)  # O (3), R0 row-major (9), axis in the joint frame (3)
    bar_joint: list = field(default_factory=list)  # the u1 joint's id (u2 is the next)
    bar_arm: list = field(default_factory=list)
    bar_iq: list = field(default_factory=list)  # the u1 joint's (u2 follows)
    bar_iv: list = field(default_factory=list)
    bar_part: list = field(default_factory=list)  # -1: the free-flyer part, else the prismatic part's index
    bar_geo: list = field(default_factory=list)  # elbow e (3), R_u1 row-major (9), tip offset s (3, world), l

    @property
    def n_x(self) -> int:
        """The reduced coordinates: platform position (3) and prismatic coordinates."""
        return 3 + len(self.part_iq)


def fits(robot, q: np.ndarray) -> TranslatingLayout:
    """The Delta-type layout of `robot` at the consistent configuration q (the platform's orientation there
    is held). ReducedPlantUnavailable names the joint or closure that does not fit."""
    m, refuse, kinds, ff = reader(robot, "a Delta-type chain")
    quat = np.asarray(q[m.joints[ff].idx_q + 3:m.joints[ff].idx_q + 7], float)
    R_p = pin.Quaternion(quat[3], *quat[:3]).normalized().toRotationMatrix()
    L = TranslatingLayout(ff_joint=ff, ff_iq=m.joints[ff].idx_q, ff_iv=m.joints[ff].idx_v)
    part_index = {ff: -1}
    part_frame = {ff: (np.zeros(3), np.eye(3))}  # placement relative to the free flyer (t, R)
    for i in range(1, m.njoints):
        if m.parents[i] == ff and kinds[i] in PRISMATIC:
            M = m.jointPlacements[i]
            part_index[i] = len(L.part_iq)
            part_frame[i] = (np.array(M.translation), np.array(M.rotation))
            L.part_joint.append(i)
            L.part_geo.extend([*M.translation, *np.array(M.rotation).ravel()])
            L.part_iq.append(m.joints[i].idx_q)
            L.part_iv.append(m.joints[i].idx_v)
            L.part_axis.extend(R_p @ M.rotation @ axis(m.joints[i]))
    arms, covered = {}, set(part_index)
    for k, cm in enumerate(robot.rigid_constraint_models):
        where, bar, tip, part, anchor = closure_ends(robot, k, cm, part_index, refuse)
        u1 = m.parents[bar]
        arm = m.parents[u1] if u1 > 0 else 0
        if kinds[bar] != "JointModelRX" or kinds[u1] != "JointModelRY" or bar != u1 + 1:
            refuse(f"{where}: the bar {m.names[bar]!r} is not on a U joint (RY then RX)")
        if not m.jointPlacements[bar].isIdentity(TOL):
            refuse(f"{where}: the U joint's RX joint {m.names[bar]!r} has an offset from its RY joint")
        if kinds[arm] not in REVOLUTE or m.parents[arm] != 0:
            refuse(f"{where}: the bar's U joint is not on a revolute arm on the world")
        t = np.array(tip.translation)
        if abs(t[0]) > TOL or abs(t[1]) > TOL or not t[2] < 0:
            refuse(f"{where}: the bar's anchor {t.tolist()} is not on its -z axis")
        if arm not in arms:
            arms[arm] = len(L.arm_iq)
            P = m.jointPlacements[arm]
            L.arm_joint.append(arm)
            L.arm_iq.append(m.joints[arm].idx_q)
            L.arm_iv.append(m.joints[arm].idx_v)
            L.arm_geo.extend([*P.translation, *np.array(P.rotation).ravel(), *axis(m.joints[arm])])
        t_part, R_part = part_frame[part]
        M1 = m.jointPlacements[u1]
        L.bar_joint.append(u1)
        L.bar_arm.append(arms[arm])
        L.bar_iq.append(m.joints[u1].idx_q)
        L.bar_iv.append(m.joints[u1].idx_v)
        L.bar_part.append(part_index[part])
        L.bar_geo.extend([*M1.translation, *np.array(M1.rotation).ravel(),
                          *(R_p @ (t_part + R_part @ np.array(anchor.translation))), -t[2]])
        covered |= {bar, u1, arm}
    idle = [m.names[i] for i in range(1, m.njoints) if i not in covered]
    if idle:
        refuse(f"joints {idle} are not platform parts, arms or bars")
    null = freedoms(robot, q)
    if null.shape[0] != L.n_x or np.abs(null[:, L.ff_iv + 3:L.ff_iv + 6]).max() > 1e-9:
        refuse(f"at this configuration the closed chain has {null.shape[0]} freedoms (the reduced plant: {L.n_x}) "
               f"or lets the platform rotate")
    return L


def typed(mod, L: TranslatingLayout):
    """`L` as the compiled module's mod.TranslatingLayout (its TranslatingPart, TranslatingArm, TranslatingBar)."""
    parts = [mod.TranslatingPart(int(j), int(iq), int(iv), chunk(L.part_axis, 3, k), chunk(L.part_geo, 12, k))
             for k, (j, iq, iv) in enumerate(zip(L.part_joint, L.part_iq, L.part_iv))]
    arms = [mod.TranslatingArm(int(j), int(iq), int(iv), chunk(L.arm_geo, 15, k))
            for k, (j, iq, iv) in enumerate(zip(L.arm_joint, L.arm_iq, L.arm_iv))]
    bars = [mod.TranslatingBar(int(j), int(a), int(iq), int(iv), int(p), chunk(L.bar_geo, 16, k))
            for k, (j, a, iq, iv, p) in enumerate(zip(L.bar_joint, L.bar_arm, L.bar_iq, L.bar_iv, L.bar_part))]
    return mod.TranslatingLayout(int(L.ff_joint), int(L.ff_iq), int(L.ff_iv), parts, arms, bars)


def compiled(mod, plant, o, layout: TranslatingLayout, q, v, h: float, tau_applied, frame_pose):
    """The TranslatingPlant of a run's plant on its arrays (see readers.construct)."""
    return construct(mod.TranslatingPlant, plant, o, q, v, h, tau_applied, frame_pose, typed(mod, layout))
