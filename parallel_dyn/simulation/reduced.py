"""The reduced-coordinate plant of a Delta-type closed chain (parallel_dyn/native/translating_plant.cpp).

A robot fits when its tree is: one free-flyer part on the world (the platform), optional prismatic parts
on it, and revolute arms on the world, each carrying bars on U joints (RY then RX, through the elbow,
the RX joint with no offset), every bar closed by a spherical closure at a point of its -z axis on a
platform part, and nothing else; and when its closures hold the platform's orientation (the closed
chain's velocities have no platform rotation). Parallelogram forearms are such bars.

On such a robot the plant's state is the platform position and the prismatic coordinates; every other
joint follows in closed form, so the closures hold exactly (no Baumgarte term, no projection). Its
accelerations equal constraintDynamics' at every consistent state (tests/test_reduced_plant.py: 1e-9
over 1,000 random states); the trajectories differ by the integration scheme's order (h).

    layout(robot, q)            # -> Layout, or ReducedPlantUnavailable saying why the robot does not fit
    SimulationOptions(plant="reduced")   # simulate on it (engines.CompiledPlantStep with compiled_plant)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .. import closure
from ..errors import InputError
from .options import SimulationOptions
from .plant import Plant

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
_UNIT = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
TOL = 1e-12  # a placement offset or rotation this close to zero counts as none [m, -]


class ReducedPlantUnavailable(InputError):
    """The robot's structure is not one the reduced plant represents (the message says where)."""


@dataclass
class Layout:
    """The reduced plant's reading of a model: indices (q, v) and geometry, as TranslatingPlant takes them."""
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


def _axis(jm) -> np.ndarray:
    short = jm.shortname()
    if short.endswith("Unaligned"):
        return np.array(jm.extract().axis, float)
    return np.array(_UNIT[short[-1]])


def layout(robot, q: np.ndarray) -> Layout:
    """The reduced plant's layout of `robot` at the consistent configuration q (nq,) (the platform's
    orientation there is held). ReducedPlantUnavailable names the joint or closure that does not fit."""
    m = robot.model
    name = robot.name

    def refuse(why):
        raise ReducedPlantUnavailable(f"{name}: the reduced plant does not apply: {why}")

    kinds = [m.joints[i].shortname() for i in range(m.njoints)]
    ff = [i for i in range(1, m.njoints) if kinds[i] == "JointModelFreeFlyer"]
    if len(ff) != 1 or m.parents[ff[0]] != 0:
        refuse(f"it needs one free-flyer joint on the world (the platform), found {len(ff)}")
    ff = ff[0]
    quat = np.asarray(q[m.joints[ff].idx_q + 3:m.joints[ff].idx_q + 7], float)
    R_p = pin.Quaternion(quat[3], *quat[:3]).normalized().toRotationMatrix()
    L = Layout(ff_joint=ff, ff_iq=m.joints[ff].idx_q, ff_iv=m.joints[ff].idx_v)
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
        where = f"closure {k} ({m.names[cm.joint1_id]} - {m.names[cm.joint2_id]})"
        if cm.type != pin.ContactType.CONTACT_3D:
            refuse(f"{where} is not spherical")
        if cm.joint2_id in part_index and cm.joint1_id not in part_index:
            bar, tip, part, anchor = cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement
        elif cm.joint1_id in part_index and cm.joint2_id not in part_index:
            bar, tip, part, anchor = cm.joint2_id, cm.joint2_placement, cm.joint1_id, cm.joint1_placement
        else:
            refuse(f"{where} does not join a bar to a platform part")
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
    _check_translation(robot, q, L)
    return L


def _check_translation(robot, q, L: Layout):
    """The closed chain's velocities at q have no platform rotation, and as many freedoms as x."""
    _, J = closure.residual_and_jacobian(robot, robot.create_data(), q)
    _, s, vt = np.linalg.svd(J)
    rank = int((s > 1e-9 * s[0]).sum())
    null = vt[rank:]
    if null.shape[0] != L.n_x or np.abs(null[:, L.ff_iv + 3:L.ff_iv + 6]).max() > 1e-9:
        raise ReducedPlantUnavailable(
            f"{robot.name}: the reduced plant does not apply: at this configuration the closed chain has "
            f"{null.shape[0]} freedoms (the reduced plant: {L.n_x}) or lets the platform rotate")


def compiled_plant(mod, plant: Plant, o: SimulationOptions, layout: Layout, q, v, h: float, tau_applied, frame_pose):
    """The compiled TranslatingPlant of a run's plant (its Model, so a payload added to it is seen) on the
    arrays q, v (the state, in place), tau_applied, frame_pose, with step h [s] (engines.CompiledPlantStep
    holds it as its handle)."""
    robot = plant.robot
    d = {k: (np.ascontiguousarray(val, float) if k.endswith(("_axis", "_geo")) else val)
         for k, val in vars(layout).items()}
    return mod.TranslatingPlant(plant.model, q, v, tau_applied, frame_pose, [int(i) for i in robot.idx_va], h,
                                o.substeps, int(robot.task_frame_id), o.v_max, d)
