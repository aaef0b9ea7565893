"""Ball joints inside the tree: three revolute joints of a URDF merged into one Pinocchio spherical joint.

URDF has no ball joint, so a ball is written as three revolutes in a chain with massless links between
them (what a plain URDF parser loads: the same kinematics, with a gimbal lock where two axes align).
`<spherical_joint name joints="j1 j2 j3"/>` asks for one `JointModelSpherical` (a quaternion, no gimbal
lock) in their place. Requirements, checked: the three axes meet at the origin of j1 (j2 and j3 have no
translation in their origins), they are independent at q = 0, and the links carried by j1 and j2 are
massless (at most `MAX_DROPPED_MASS`). The ball's frame is j1's; the bodies and frames that j3 carried
keep their placements at q = 0 (quaternion identity = the three angles zero).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import DescriptionError

MAX_DROPPED_MASS = 1e-6  # [kg] the mass a link between the three revolutes may carry (dummy links: 1e-9)
# Model arrays indexed by configuration or velocity coordinate (those this Pinocchio has are copied)
_PER_COORDINATE = ("lowerPositionLimit", "upperPositionLimit", "positionLimitMargin", "effortLimit", "velocityLimit",
                   "lowerEffortLimit", "upperEffortLimit", "lowerVelocityLimit", "upperVelocityLimit",
                   "lowerDryFrictionLimit", "upperDryFrictionLimit", "armature", "damping", "friction",
                   "rotorInertia", "rotorGearRatio")


def merge_spherical(model: pin.Model, geom_models: list, specs, source: str):
    """A copy of `model` with each spherical spec's three revolutes replaced by one spherical joint, and
    copies of the geometry models re-attached. Returns (model, [geometry models])."""
    if not specs:
        return model, geom_models
    jid = {model.names[j]: j for j in range(model.njoints)}
    role = {}  # original joint id -> (spec, position in the triple)
    for sp in specs:
        for k, jn in enumerate(sp.joints):
            role[jid[jn]] = (sp, k)
    # placement of each original joint's frame in the frame of the joint that replaces it (at q = 0)
    offset = {j: pin.SE3.Identity() for j in range(model.njoints)}
    for sp in specs:
        j1, j2, j3 = (jid[n] for n in sp.joints)
        _check(model, sp, j1, j2, j3, source)
        offset[j2] = model.jointPlacements[j2]
        offset[j3] = model.jointPlacements[j2] * model.jointPlacements[j3]

    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    jmap = {0: 0}
    for j in range(1, model.njoints):
        sp, k = role.get(j, (None, None))
        if sp is not None and k > 0:
            jmap[j] = jmap[jid[sp.joints[0]]]
            continue
        parent = model.parents[j]
        placement = offset[parent] * model.jointPlacements[j]
        jm = pin.JointModelSpherical() if sp is not None else model.joints[j]
        name = sp.name if sp is not None else model.names[j]
        nj = new.addJoint(jmap[parent], jm, placement, name)
        jmap[j] = nj
        if sp is None:  # copy the per-coordinate data of an unchanged joint (nq- or nv-sized arrays)
            a, b = model.joints[j], new.joints[nj]
            for attr in _PER_COORDINATE:
                src, dst = getattr(model, attr, None), getattr(new, attr, None)
                if src is None or dst is None:
                    continue
                if len(src) == model.nq and len(dst) == new.nq:
                    dst[b.idx_q:b.idx_q + b.nq] = src[a.idx_q:a.idx_q + a.nq]
                elif len(src) == model.nv and len(dst) == new.nv:
                    dst[b.idx_v:b.idx_v + b.nv] = src[a.idx_v:a.idx_v + a.nv]
    for j in range(model.njoints):  # the universe's too (a fixed base link's inertia)
        new.inertias[jmap[j]] = new.inertias[jmap[j]] + offset[j].act(model.inertias[j])
    fmap, ball_frame = {0: 0}, {}  # old frame id -> new; the frame parents precede their children
    for f in range(1, len(model.frames)):
        fr = model.frames[f]
        sp, k = role.get(fr.parentJoint, (None, None))
        if fr.type == pin.FrameType.JOINT and sp is not None:
            if k == 0:  # j1's frame becomes the ball's; those of j2, j3 are gone: what hung on them hangs on it
                ball_frame[sp.name] = new.addJointFrame(jmap[fr.parentJoint], fmap[fr.parentFrame])
            fmap[f] = ball_frame[sp.name]
            continue
        nf = pin.Frame(fr.name, jmap[fr.parentJoint], fmap[fr.parentFrame],
                       offset[fr.parentJoint] * fr.placement, fr.type, fr.inertia)
        fmap[f] = new.addFrame(nf, False)  # inertias are already in new.inertias
    out = []
    for gm in geom_models:
        g2 = pin.GeometryModel()
        for go in gm.geometryObjects:
            c = go.copy()
            c.parentJoint = jmap[go.parentJoint]
            c.parentFrame = fmap[go.parentFrame]
            c.placement = offset[go.parentJoint] * go.placement
            g2.addGeometryObject(c)
        out.append(g2)
    return new, out


def _check(model, sp, j1, j2, j3, source):
    where = f"{source}: <spherical_joint name={sp.name!r}>"
    for j in (j2, j3):
        t = np.linalg.norm(model.jointPlacements[j].translation)
        if t > 1e-9:
            raise DescriptionError(f"{where}: the axes must meet at the origin of {sp.joints[0]!r}, but the origin "
                                   f"of {model.names[j]!r} is {t:.3g} m away")
    for j in (j1, j2):
        if model.inertias[j].mass > MAX_DROPPED_MASS:
            raise DescriptionError(f"{where}: the link carried by {model.names[j]!r} has mass "
                                   f"{model.inertias[j].mass:.3g} kg; the links inside a ball joint must be massless")
    if any(model.nqs[j] != 1 or model.nvs[j] != 1 for j in (j1, j2, j3)):
        raise DescriptionError(f"{where}: the three joints must be revolute joints with one coordinate")
    axes = []
    R = np.eye(3)
    for k, j in enumerate((j1, j2, j3)):
        if k:
            R = R @ model.jointPlacements[j].rotation
        axes.append(R @ _axis(model.joints[j]))
    if abs(np.linalg.det(np.array(axes))) < 1e-3:
        raise DescriptionError(f"{where}: the three axes are not independent at q = 0 (a ball needs three "
                               f"independent rotation axes)")


def _axis(jm):
    """Unit axis of a revolute joint model with one coordinate (`_check` refuses the others) in its own frame."""
    sn = jm.shortname()
    if sn == "JointModelRX":
        return np.array([1.0, 0, 0])
    if sn == "JointModelRY":
        return np.array([0, 1.0, 0])
    if sn == "JointModelRZ":
        return np.array([0, 0, 1.0])
    return np.array(jm.extract().axis, float)
