"""The specialised reduced-coordinate plants, two families of closed chains with closed forms
(parallel_dyn/native/reduced_plant.hpp), registered in simulation/plants before the generic family:

- Delta type (`TranslatingLayout`, translating_plant.cpp): one free-flyer part on the world (the
  platform), optional prismatic parts on it, and revolute arms on the world, each carrying bars on U
  joints (RY then RX, through the elbow, the RX joint with no offset), every bar closed by a spherical
  closure at a point of its -z axis on a platform part; the closures must hold the platform's
  orientation (the closed chain's velocities have no platform rotation). Parallelogram forearms are
  such bars. State: the platform position and the prismatic coordinates.
- U-P-S platform (`UpsLayout`, ups_plant.cpp; six-legged platforms): one free flyer on the world (the
  platform) and legs of a revolute joint on the world, a second revolute joint through the same point,
  a prismatic joint with no offset, closed by a spherical closure at a point of the prismatic axis on
  the platform, and optionally revolute or prismatic joints on the platform that no closure constrains
  (a serial arm: further coordinates; the reduced equations then come from crba and rnea). State: the
  platform pose and twist (and the arm's joints).

Nothing else may be in the tree. Every other joint follows in closed form, so the closures hold exactly
(no Baumgarte term, no projection). The accelerations equal constraintDynamics' at every consistent
state (tests/test_reduced_plant.py: 1e-9 over 1,000 random states); the trajectories differ by the
integration scheme's order (h).

    layout(robot, q)            # -> a layout, or ReducedPlantUnavailable saying why the robot fits neither
                                # (simulation.plants.layout: these, then the generic family)
    SimulationOptions(plant="reduced")   # simulate on it (engines.CompiledPlantStep with compiled_plant)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .. import closure
from ..errors import ReducedPlantUnavailable
from .options import SimulationOptions
from .plant import Plant

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
_UNIT = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
TOL = 1e-12  # a placement offset or rotation this close to zero counts as none [m, -]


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

    @property
    def n_x(self) -> int:
        """The reduced coordinates: the platform pose (position, quaternion) and the free joints."""
        return 7 + len(self.free_iq)


def _axis(jm) -> np.ndarray:
    short = jm.shortname()
    if short.endswith("Unaligned"):
        return np.array(jm.extract().axis, float)
    return np.array(_UNIT[short[-1]])


def layout(robot, q: np.ndarray):
    """The specialised layout of `robot` at the consistent configuration q (nq,): a TranslatingLayout or
    an UpsLayout. ReducedPlantUnavailable says, for each family, the joint or closure that does not fit."""
    reasons = []
    for read in (translating_layout, ups_layout):
        try:
            return read(robot, q)
        except ReducedPlantUnavailable as e:
            reasons.append(str(e).split(": ", 1)[1])
    raise ReducedPlantUnavailable(f"{robot.name}: the reduced plant does not apply: " + "; ".join(reasons))


def _refuser(robot, family: str):
    """refuse(why), raising ReducedPlantUnavailable for `family`, and the model's joint kinds."""
    def refuse(why):
        raise ReducedPlantUnavailable(f"{robot.name}: not {family}: {why}")

    m = robot.model
    return refuse, [m.joints[i].shortname() for i in range(m.njoints)]


def _reader(robot, family: str):
    """(model, refuse(why) raising ReducedPlantUnavailable for `family`, joint kinds, the platform's
    free-flyer joint) for a layout reader."""
    m = robot.model
    refuse, kinds = _refuser(robot, family)
    ff = [i for i in range(1, m.njoints) if kinds[i] == "JointModelFreeFlyer"]
    if len(ff) != 1 or m.parents[ff[0]] != 0:
        refuse(f"it needs one free-flyer joint on the world (the platform), found {len(ff)}")
    return m, refuse, kinds, ff[0]


def _closure_ends(robot, k, cm, platform, refuse):
    """(leg joint, its anchor placement, platform joint, its anchor placement) of spherical closure k."""
    m = robot.model
    where = f"closure {k} ({m.names[cm.joint1_id]} - {m.names[cm.joint2_id]})"
    if cm.type != pin.ContactType.CONTACT_3D:
        refuse(f"{where} is not spherical")
    if cm.joint2_id in platform and cm.joint1_id not in platform:
        return where, cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement
    if cm.joint1_id in platform and cm.joint2_id not in platform:
        return where, cm.joint2_id, cm.joint2_placement, cm.joint1_id, cm.joint1_placement
    refuse(f"{where} does not join a leg to the platform")


def translating_layout(robot, q: np.ndarray) -> TranslatingLayout:
    """The Delta-type layout of `robot` at the consistent configuration q (the platform's orientation there
    is held). ReducedPlantUnavailable names the joint or closure that does not fit."""
    m, refuse, kinds, ff = _reader(robot, "a Delta-type chain")
    quat = np.asarray(q[m.joints[ff].idx_q + 3:m.joints[ff].idx_q + 7], float)
    R_p = pin.Quaternion(quat[3], *quat[:3]).normalized().toRotationMatrix()
    L = TranslatingLayout(ff_joint=ff, ff_iq=m.joints[ff].idx_q, ff_iv=m.joints[ff].idx_v)
    part_index = {ff: -1}
    part_frame = {ff: (np.zeros(3), np.eye(3))}  # placement relative to the free flyer (t, R)
    for i in range(1, m.njoints):
        if m.parents[i] == ff and kinds[i] in _PRISMATIC:
            M = m.jointPlacements[i]
            part_index[i] = len(L.part_iq)
            part_frame[i] = (np.array(M.translation), np.array(M.rotation))
            L.part_joint.append(i)
            L.part_geo.extend([*M.translation, *np.array(M.rotation).ravel()])
            L.part_iq.append(m.joints[i].idx_q)
            L.part_iv.append(m.joints[i].idx_v)
            L.part_axis.extend(R_p @ M.rotation @ _axis(m.joints[i]))
    arms, covered = {}, set(part_index)
    for k, cm in enumerate(robot.rigid_constraint_models):
        where, bar, tip, part, anchor = _closure_ends(robot, k, cm, part_index, refuse)
        u1 = m.parents[bar]
        arm = m.parents[u1] if u1 > 0 else 0
        if kinds[bar] != "JointModelRX" or kinds[u1] != "JointModelRY" or bar != u1 + 1:
            refuse(f"{where}: the bar {m.names[bar]!r} is not on a U joint (RY then RX)")
        if not m.jointPlacements[bar].isIdentity(TOL):
            refuse(f"{where}: the U joint's RX joint {m.names[bar]!r} has an offset from its RY joint")
        if kinds[arm] not in _REVOLUTE or m.parents[arm] != 0:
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
            L.arm_geo.extend([*P.translation, *np.array(P.rotation).ravel(), *_axis(m.joints[arm])])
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
    null = _freedoms(robot, q)
    if null.shape[0] != L.n_x or np.abs(null[:, L.ff_iv + 3:L.ff_iv + 6]).max() > 1e-9:
        refuse(f"at this configuration the closed chain has {null.shape[0]} freedoms (the reduced plant: {L.n_x}) "
               f"or lets the platform rotate")
    return L


def ups_layout(robot, q: np.ndarray) -> UpsLayout:
    """The U-P-S platform layout of `robot` (q: a consistent configuration). ReducedPlantUnavailable names
    the joint or closure that does not fit."""
    m, refuse, kinds, ff = _reader(robot, "a U-P-S platform")
    L = UpsLayout(ff_joint=ff, ff_iq=m.joints[ff].idx_q, ff_iv=m.joints[ff].idx_v)
    covered = {ff}
    for k, cm in enumerate(robot.rigid_constraint_models):
        where, j3, tip, _, anchor = _closure_ends(robot, k, cm, {ff}, refuse)
        j2 = m.parents[j3]
        j1 = m.parents[j2] if j2 > 0 else 0
        if (kinds[j3] not in _PRISMATIC or kinds[j2] not in _REVOLUTE or kinds[j1] not in _REVOLUTE
                or m.parents[j1] != 0 or (j2, j3) != (j1 + 1, j1 + 2)):
            refuse(f"{where}: the leg {m.names[j3]!r} is not a prismatic joint on two revolute joints on the world")
        if np.abs(m.jointPlacements[j2].translation).max() > TOL or np.abs(m.jointPlacements[j3].translation).max() > TOL:
            refuse(f"{where}: the leg's second revolute or prismatic joint is offset from the first joint's centre")
        ap = _axis(m.joints[j3])
        t = np.array(tip.translation)
        s = float(t @ ap)
        if np.abs(t - s * ap).max() > TOL:
            refuse(f"{where}: the closure point {t.tolist()} is off the prismatic axis of {m.names[j3]!r}")
        P1, P2, P3 = m.jointPlacements[j1], m.jointPlacements[j2], m.jointPlacements[j3]
        L.leg_joint.append(j1)
        L.leg_iq.append(m.joints[j1].idx_q)
        L.leg_iv.append(m.joints[j1].idx_v)
        L.leg_geo.extend([*P1.translation, *np.array(P1.rotation).ravel(), *_axis(m.joints[j1]),
                          *np.array(P2.rotation).ravel(), *_axis(m.joints[j2]), *np.array(P3.rotation).ravel(), *ap, s])
        L.leg_anchor.extend(np.array(anchor.translation))
        covered |= {j1, j2, j3}
    for i in range(1, m.njoints):  # joints on the platform's side that no closure constrains: a serial arm
        if i not in covered and (m.parents[i] == ff or m.parents[i] in L.free_joints) and \
                (kinds[i] in _REVOLUTE or kinds[i] in _PRISMATIC):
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
    null = _freedoms(robot, q)
    if null.shape[0] != 6 + len(L.free_iq):
        refuse(f"at this configuration the closed chain has {null.shape[0]} freedoms (the platform and the "
               f"joints it carries: {6 + len(L.free_iq)})")
    return L


def _freedoms(robot, q) -> np.ndarray:
    """An orthonormal basis (rows) of the closed chain's velocities at q (the closure Jacobian's null space)."""
    _, J = closure.residual_and_jacobian(robot, robot.create_data(), q)
    _, s, vt = np.linalg.svd(J)
    rank = int((s > 1e-9 * s[0]).sum())
    return vt[rank:]


def compiled_plant(mod, plant: Plant, o: SimulationOptions, layout, q, v, h: float, tau_applied, frame_pose):
    """The compiled reduced plant (TranslatingPlant or UpsPlant, by the layout's kind) of a
    run's plant (its Model, so a payload added to it is seen) on the arrays q, v (the state, in place),
    tau_applied, frame_pose, with step h [s] (engines.CompiledPlantStep holds it as its handle). The layout
    crosses the binding as the family's typed struct (`typed_layout`)."""
    robot = plant.robot
    cls = {"translating": mod.TranslatingPlant, "ups": mod.UpsPlant}[layout.kind]
    return cls(plant.model, q, v, tau_applied, frame_pose, [int(i) for i in robot.idx_va], h, o.substeps,
               int(robot.task_frame_id), o.v_max, typed_layout(mod, layout))


def typed_layout(mod, layout):
    """`layout` as the compiled module's struct: mod.TranslatingLayout (its TranslatingPart, TranslatingArm,
    TranslatingBar) or mod.UpsLayout (its UpsLeg)."""
    def chunk(xs, n, k):  # the k-th n numbers of a flat geometry list
        return [float(x) for x in xs[n * k:n * (k + 1)]]

    ints = lambda xs: [int(i) for i in xs]  # noqa: E731
    L = layout
    if L.kind == "translating":
        parts = [mod.TranslatingPart(int(j), int(iq), int(iv), chunk(L.part_axis, 3, k), chunk(L.part_geo, 12, k))
                 for k, (j, iq, iv) in enumerate(zip(L.part_joint, L.part_iq, L.part_iv))]
        arms = [mod.TranslatingArm(int(j), int(iq), int(iv), chunk(L.arm_geo, 15, k))
                for k, (j, iq, iv) in enumerate(zip(L.arm_joint, L.arm_iq, L.arm_iv))]
        bars = [mod.TranslatingBar(int(j), int(a), int(iq), int(iv), int(p), chunk(L.bar_geo, 16, k))
                for k, (j, a, iq, iv, p) in enumerate(zip(L.bar_joint, L.bar_arm, L.bar_iq, L.bar_iv, L.bar_part))]
        return mod.TranslatingLayout(int(L.ff_joint), int(L.ff_iq), int(L.ff_iv), parts, arms, bars)
    legs = [mod.UpsLeg(int(j), int(iq), int(iv), chunk(L.leg_geo, 40, k), chunk(L.leg_anchor, 3, k))
            for k, (j, iq, iv) in enumerate(zip(L.leg_joint, L.leg_iq, L.leg_iv))]
    return mod.UpsLayout(int(L.ff_joint), int(L.ff_iq), int(L.ff_iv), legs, ints(L.free_iq), ints(L.free_iv))
