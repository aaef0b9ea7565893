"""Reading a model's joints and closures for the specialised plant families (translating.py, ups.py): the
joint kinds and axes, the platform's free flyer, the two ends of a spherical closure, the closed
chain's freedoms at a configuration, and the compiled plant's constructor they share."""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from ... import closure
from ...errors import ReducedPlantUnavailable

REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
UNIT = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
TOL = 1e-12  # a placement offset or rotation this close to zero counts as none [m, -]


def axis(jm) -> np.ndarray:
    """The unit axis of a 1-DOF joint model, in its joint frame."""
    short = jm.shortname()
    if short.endswith("Unaligned"):
        return np.array(jm.extract().axis, float)
    return np.array(UNIT[short[-1]])


def refuser(robot, family: str):
    """refuse(why), raising ReducedPlantUnavailable for `family`, and the model's joint kinds; refused
    at once when the robot has what the specialised families do not read (masked points, joint couplings,
    rotor inertias: the generic family holds them)."""
    def refuse(why):
        raise ReducedPlantUnavailable(f"{robot.name}: not {family}: {why}")

    if robot.closure_rows is not None or robot.couplings:
        refuse("it has masked points or joint couplings")
    m = robot.model
    if np.any(np.asarray(m.armature) != 0):  # their C++ sums the bodies' inertias only
        refuse("it has rotor inertias (armature)")
    return refuse, [m.joints[i].shortname() for i in range(m.njoints)]


def reader(robot, family: str):
    """(model, refuse(why) raising ReducedPlantUnavailable for `family`, joint kinds, the platform's
    free-flyer joint) for a layout reader."""
    m = robot.model
    refuse, kinds = refuser(robot, family)
    ff = [i for i in range(1, m.njoints) if kinds[i] == "JointModelFreeFlyer"]
    if len(ff) != 1 or m.parents[ff[0]] != 0:
        refuse(f"it needs one free-flyer joint on the world (the platform), found {len(ff)}")
    return m, refuse, kinds, ff[0]


def closure_ends(robot, k, cm, platform, refuse):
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


def freedoms(robot, q) -> np.ndarray:
    """An orthonormal basis (rows) of the closed chain's velocities at q (the closure Jacobian's null space)."""
    _, J = closure.residual_and_jacobian(robot, robot.create_data(), q)
    _, s, vt = np.linalg.svd(J)
    rank = int((s > 1e-9 * s[0]).sum())
    return vt[rank:]


def chunk(xs, n: int, k: int) -> list:
    """The k-th n numbers of a flat geometry list, as floats."""
    return [float(x) for x in xs[n * k:n * (k + 1)]]


def construct(cls, plant, o, q, v, h: float, tau_applied, frame_pose, typed_layout):
    """A specialised compiled plant `cls` (TranslatingPlant, UpsPlant) of a run's plant (its Model, so a
    payload added to it is seen) on the arrays q, v (the state, in place), tau_applied, frame_pose, with
    step h [s] and the family's typed layout."""
    robot = plant.robot
    return cls(plant.model, q, v, tau_applied, frame_pose, [int(i) for i in robot.idx_va], h, o.substeps,
               int(robot.task_frame_id), o.v_max, typed_layout)
