"""Parse the URDF extension elements of docs/description-format.md.

The result is plain data (dataclasses) that says *what* the robot is; `robot.py` turns it into
Pinocchio objects.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from lxml import etree

from .errors import DescriptionError

CLOSURE_TYPES = ("spherical", "weld", "revolute", "masked_point")
POINT_AXES = ("x", "y", "z")  # a masked point's axes: those of link1's anchor frame
POSE_COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")
# Deepest kinematic tree accepted (links from the root to the farthest leaf). Pinocchio's URDF parser
# recurses once per link on the C stack and dies of a segfault past ~3750 links in an 8 MiB main thread
# and ~930 in a thread with a 2 MiB stack (glibc's thread default when `ulimit -s` is unlimited; Dask
# runs tasks in threads): tools/urdf_depth_limit.py. Real robots are tens of links deep.
MAX_TREE_DEPTH = 500
# Links at most: Pinocchio's URDF parser and the geometry builder take time quadratic in them (8000 links:
# 1.5 s, 300,000: about half an hour). The largest robots here have a few hundred.
MAX_LINKS = 10_000


@dataclass(frozen=True)
class Anchor:
    """A frame attached to a link or to any named frame (a joint's frame, a `<frame>`): `xyz` [m] and
    `rpy` [rad] in that frame. `link` holds the name either way (`world`: the ground)."""

    link: str
    xyz: tuple
    rpy: tuple


@dataclass(frozen=True)
class FrameSpec:
    """A named frame `<frame name link xyz rpy/>`: a placement [m, rad] in a link's (or frame's) frame."""

    name: str
    anchor: Anchor


@dataclass(frozen=True)
class SphericalSpec:
    """`<spherical_joint name joints="j1 j2 j3"/>`: three consecutive revolute joints whose axes meet at
    one point, built as one Pinocchio spherical joint (the links between them must be massless)."""

    name: str
    joints: tuple


@dataclass(frozen=True)
class ClosureSpec:
    name: str
    type: str  # one of CLOSURE_TYPES
    link1: Anchor
    link2: Anchor  # link "world" = fixed to the ground
    axis_length: float = 0.1  # revolute only: distance between the two point anchors [m]
    axes: str = ""  # masked_point only: the rows kept, axes of link1's anchor frame ("xz"), in xyz order


@dataclass(frozen=True)
class JointCoordinate:
    name: str
    joint: str
    scale: float


@dataclass(frozen=True)
class TaskSpec:
    """Task coordinates: pose coordinates of `link`'s frame, then scaled joint coordinates."""

    link: str  # a link or any named frame
    coordinates: tuple  # subset of POSE_COORDINATES, in order
    joint_coordinates: tuple = ()
    name: str = ""  # prefixes the coordinate names ("left.x") when given

    @property
    def names(self):
        pre = f"{self.name}." if self.name else ""
        return tuple(pre + c for c in self.coordinates) + tuple(j.name for j in self.joint_coordinates)


@dataclass(frozen=True)
class HomeSpec:
    """A starting guess for closure solves: joint values (a floating joint takes x y z qx qy qz qw)."""

    joints: tuple = ()  # ((joint name, tuple of values), ...)


@dataclass(frozen=True)
class PhaseSpec:
    """A named set of active closures (a walking robot's stance phase); the others are switched off."""

    name: str
    closures: tuple  # closure names, in description order


@dataclass(frozen=True)
class SpringSpec:
    """A joint spring and damper: tau = -stiffness (q - reference) - damping v on a revolute [N m/rad, rad,
    N m s/rad] or prismatic [N/m, m, N s/m] joint (`<spring>` and URDF `<dynamics damping>`)."""

    joint: str
    stiffness: float = 0.0
    reference: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class TendonSpec:
    """`<tendon_transmission>`: one actuator over several 1-DOF joints, its coordinate
    q_a = sum(coefficient_j q_j) and its effort applied as coefficient_j tau_a on each joint (MuJoCo's
    fixed tendon). `index`: its place among the robot's actuators (transmissions in document order)."""

    name: str
    joints: tuple  # ((joint, coefficient), ...)
    reduction: float = 1.0
    index: int = 0

    @property
    def primary(self) -> str:
        """The joint with the largest |coefficient| (the first of equal ones): the actuator's joint where
        one is needed (its velocity index in `Robot.idx_va`)."""
        return max(self.joints, key=lambda jc: abs(jc[1]))[0]


@dataclass(frozen=True)
class CouplingSpec:
    """`<joint_coupling>`: a holonomic constraint between two 1-DOF joints (MuJoCo's joint equality),
    residual (q_joint - origin[0]) - sum_k polycoef[k] (q_with - origin[1])^k; without `with`, the joint
    held at origin[0] + polycoef[0]."""

    name: str
    joint: str
    other: str | None
    polycoef: tuple  # (a0, a1, a2, a3, a4)
    origin: tuple = (0.0, 0.0)


@dataclass(frozen=True)
class Description:
    name: str
    source: str  # file path or "<string>"
    actuated_joints: tuple
    closures: tuple
    tasks: tuple  # of TaskSpec, in the order of the task vector
    home: HomeSpec = HomeSpec()
    links: tuple = field(default=())
    joints: tuple = field(default=())
    frames: tuple = ()  # of FrameSpec
    spherical_joints: tuple = ()  # of SphericalSpec
    # ((joint, lower or None, upper or None), ...) of revolute/prismatic joints; None = unbounded on that side
    position_limits: tuple = ()
    reductions: tuple = ()  # mechanicalReduction of each actuated joint (motor turns per joint turn)
    armature: tuple = ()  # ((joint, value [kg m^2 or kg]), ...) from <armature joint value/>
    link_masses: tuple = ()  # ((link, mass [kg]), ...); 0 for a link without <inertial>
    # ((joint, primary joint, multiplier, offset), ...): q_joint = multiplier q_primary + offset (URDF <mimic>)
    mimic: tuple = ()
    phases: tuple = ()  # PhaseSpec: named sets of active closures (see `phases.py`)
    runtime_pose_closures: tuple = ()  # names of closures whose world anchor is given at run time
    all_closures: tuple = ()  # every closure when a default phase leaves some out of `closures`
    springs: tuple = ()  # SpringSpec of every joint with a spring or a damper
    friction: tuple = ()  # ((joint, dry friction [N m or N]), ...) from URDF <dynamics friction> (Robot.dry_friction)
    tendons: tuple = ()  # TendonSpec: actuators over several joints (their primary joint in actuated_joints)
    couplings: tuple = ()  # CouplingSpec: joint equalities, constraint rows after the closures'

    @property
    def task(self) -> TaskSpec:
        """The first task (the only one of most robots)."""
        return self.tasks[0]

    def every_closure(self) -> tuple:
        """All the described closures (`closures` holds those of the default phase, if one is marked)."""
        return self.all_closures or self.closures


def _floats(text, n, where):
    try:
        vals = tuple(float(v) for v in (text or "").split())
    except ValueError:
        raise DescriptionError(f"{where}: expected {n} numbers, got {text!r}") from None
    if text is None:
        return (0.0,) * n
    if len(vals) != n or not all(np.isfinite(vals)):
        raise DescriptionError(f"{where}: expected {n} finite numbers, got {text!r}")
    return vals


def _anchor(el, tag, where, links, frames=()):
    """The Anchor of child `tag` of `el` (or of `el` itself when tag is None): `link=` names a link,
    `frame=` a link, a joint's frame or a `<frame>`."""
    a = el if tag is None else el.find(tag)
    if a is None:
        raise DescriptionError(f"{where}: missing <{tag}> child")
    where = where if tag is None else f"{where}/<{tag}>"
    link, frame = a.get("link"), a.get("frame")
    if link and frame:
        raise DescriptionError(f"{where}: give 'link' or 'frame', not both")
    if not (link or frame):
        raise DescriptionError(f"{where}: missing attribute 'link' (or 'frame')")
    if link and link != "world" and link not in links:
        raise DescriptionError(f"{where}: unknown link {link!r}")
    if frame and frame not in frames:
        raise DescriptionError(f"{where}: unknown frame {frame!r} (not a link, a joint or a <frame>)")
    return Anchor(link or frame, _floats(a.get("xyz"), 3, f"{where} xyz"), _floats(a.get("rpy"), 3, f"{where} rpy"))


def _limits(j):
    """(lower or None, upper or None) of a joint's <limit>; a missing bound is unbounded on its side."""
    lim = j.find("limit")
    if lim is None:
        return None, None
    out = []
    for k in ("lower", "upper"):
        try:
            out.append(None if lim.get(k) is None else float(lim.get(k)))
        except ValueError:
            out.append(0.0)  # physics_checks names the bad number
    return tuple(out)


def _named(root, tag: str, what: str, source: str, name_required: bool = True):
    """(element, name, where) of each <tag> under root, in order: a missing (when required) or repeated
    name is a DescriptionError naming `source` and the element."""
    seen = set()
    for el in (root.xpath("transmission | tendon_transmission") if tag == "transmission" else root.findall(tag)):
        name = el.get("name")
        where = f"{source}: <{tag} name={name!r}>"
        if name_required and not name:
            raise DescriptionError(f"{source}: <{tag}> without a 'name' attribute")
        if name is not None and name in seen:  # an optional name may be left out more than once
            raise DescriptionError(f"{where}: duplicate {what} name")
        seen.add(name)
        yield el, name, where


def _reduction(tr, where):
    """mechanicalReduction of a transmission's actuator (1 when absent); must be finite and non-zero."""
    el = tr.find("actuator/mechanicalReduction")
    if el is None:
        el = tr.find("joint/mechanicalReduction")
    if el is None:
        return 1.0
    n = _floats(el.text or "", 1, f"{where}/<mechanicalReduction>")[0]
    if n == 0:
        raise DescriptionError(f"{where}/<mechanicalReduction>: must be non-zero")
    return n


def tree_depth(root) -> tuple[int, str | None]:
    """(depth, deepest link) of the URDF tree of an lxml <robot> element: the number of joints from a
    root link to its farthest descendant (0 for a single link). Cycles and links with two parents are
    left to Pinocchio's parser, which refuses them; they are only not followed twice here."""
    children: dict = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            children.setdefault(p.get("link"), []).append(c.get("link"))
    child_links = {c for cs in children.values() for c in cs}
    best, deepest, seen = 0, None, set()
    stack = [(ln.get("name"), 0) for ln in root.findall("link") if ln.get("name") not in child_links]
    while stack:  # iterative: this check must not recurse either
        link, d = stack.pop()
        if link in seen:
            continue
        seen.add(link)
        if d > best:
            best, deepest = d, link
        stack.extend((c, d + 1) for c in children.get(link, ()))
    return best, deepest


def check_tree_depth(xml, source: str = "<string>") -> None:
    """Raise DescriptionError naming `source` when the URDF tree (text or lxml root) is deeper than
    MAX_TREE_DEPTH links (refused before Pinocchio's recursive parser would crash on it) or has more than
    MAX_LINKS links (its parser's time grows as their square)."""
    root = xml if isinstance(xml, etree._Element) else _xml_root(xml, source)
    check_link_count(len(root.findall("link")), source)
    depth, link = tree_depth(root)
    if depth > MAX_TREE_DEPTH:
        raise DescriptionError(f"{source}: the kinematic tree is {depth} joints deep (root to link {link!r}); at most "
                               f"{MAX_TREE_DEPTH} are accepted (Pinocchio's URDF parser overflows the stack "
                               f"at a few thousand)")


def check_link_count(text_or_count, source: str = "<string>") -> None:
    """DescriptionError naming `source` beyond MAX_LINKS links: a count, or a URDF text (its `<link` tags
    counted without parsing it, before anything else reads it)."""
    n = text_or_count if isinstance(text_or_count, int) else len(_LINK_TAG.findall(text_or_count))
    if n > MAX_LINKS:
        raise DescriptionError(f"{source}: {n} links; at most {MAX_LINKS} are accepted "
                               f"(description.MAX_LINKS: loading time grows as their square)")


_LINK_TAG = re.compile(r"<link[\s>/]")


def _xml_root(xml_text, source):
    try:
        return etree.fromstring(xml_text.encode() if isinstance(xml_text, str) else xml_text)
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{source}: not well-formed XML: {e}") from None


def _mimic_joints(root, source, joints) -> dict:
    """{joint: (primary, multiplier, offset)} of the joints with a URDF `<mimic>`. Honoured in a robot
    without loop closures (Pinocchio builds them as mimic joints, without a coordinate of their own);
    Pinocchio 4.1's constraint algorithms reject mimic joints, so a closed-chain robot must declare each
    one an independent joint (`<independent_mimic joints="..."/>`) or be refused."""
    mimic = {}
    for j in root.findall("joint"):
        el = j.find("mimic")
        if el is None:
            continue
        jn, where = j.get("name"), f"{source}: <joint name={j.get('name')!r}> <mimic>"
        primary = el.get("joint")
        if primary not in joints:
            raise DescriptionError(f"{where}: joint={primary!r} is not a joint of this robot")
        if joints[jn] not in ("revolute", "prismatic", "continuous") or joints[primary] != joints[jn]:
            raise DescriptionError(f"{where}: a {joints[jn]!r} joint cannot mimic the {joints[primary]!r} joint "
                                   f"{primary!r} (both must be revolute, or both prismatic)")
        mult = _floats(el.get("multiplier", "1"), 1, f"{where} multiplier")[0]
        offset = _floats(el.get("offset"), 1, f"{where} offset")[0]  # absent: 0 (_floats of None)
        mimic[jn] = (primary, mult, offset)
    for jn, (primary, _, _) in mimic.items():
        if primary in mimic:
            raise DescriptionError(f"{source}: <joint name={jn!r}> <mimic>: its joint {primary!r} is itself a mimic "
                                   f"joint; mimic the primary {mimic[primary][0]!r} directly")
    return mimic


def parse(xml_text: str, source: str = "<string>") -> Description:
    """Parse URDF text with parallel_dyn extensions. Raises DescriptionError naming `source`."""
    root = _xml_root(xml_text, source)
    if root.tag != "robot":
        raise DescriptionError(f"{source}: root element is <{root.tag}>, expected <robot>")
    name = root.get("name") or Path(source).stem
    links = tuple(l.get("name") for l in root.findall("link"))
    joints = {j.get("name"): j.get("type") for j in root.findall("joint")}
    mimic = _mimic_joints(root, source, joints)
    limits = tuple((j.get("name"), *_limits(j)) for j in root.findall("joint") if j.get("type") in ("revolute", "prismatic"))
    spherical = _spherical_joints(root, source, joints)
    frames, frame_names = [], set(links) | set(joints) | {sp.name for sp in spherical}
    for f in root.findall("frame"):
        fname = f.get("name")
        where = f"{source}: <frame name={fname!r}>"
        if not fname or fname in frame_names:
            raise DescriptionError(f"{where}: a frame needs a name that no link, joint or other frame has")
        frames.append(FrameSpec(fname, _anchor(f, None, where, links, frame_names)))
        frame_names.add(fname)

    actuated, reductions, tendons = [], [], []
    # pragma below: name_required=None is as falsy as False (no behaviour can differ)
    for tr, _, where in _named(root, "transmission", "transmission", source, name_required=False):  # pragma: no mutate
        if tr.tag == "tendon_transmission":
            tendons.append(_tendon(tr, where, joints, spherical, len(actuated)))
            if tendons[-1].primary in actuated:
                raise DescriptionError(f"{where}: joint {tendons[-1].primary!r} is actuated twice")
            actuated.append(tendons[-1].primary)
            reductions.append(tendons[-1].reduction)
            continue
        js = tr.findall("joint")
        if len(js) != 1:
            raise DescriptionError(f"{where}: expected exactly one <joint>, found {len(js)}")
        jn = js[0].get("name")
        if jn not in joints:
            raise DescriptionError(f"{where}: unknown joint {jn!r}")
        if joints[jn] not in ("revolute", "prismatic"):
            raise DescriptionError(f"{where}: joint {jn!r} is {joints[jn]!r}; an actuated joint must be a revolute "
                                   f"(with limits) or prismatic joint")
        if jn in actuated:
            raise DescriptionError(f"{where}: joint {jn!r} is actuated twice")
        if any(jn in sp.joints for sp in spherical):
            raise DescriptionError(f"{where}: joint {jn!r} is part of a <spherical_joint>; it cannot be actuated")
        actuated.append(jn)
        reductions.append(_reduction(tr, where))

    closures = []
    for el, cname, where in _named(root, "loop_closure", "closure", source):
        ctype = el.get("type")
        if ctype not in CLOSURE_TYPES:
            raise DescriptionError(f"{where}: type {ctype!r} is not one of {CLOSURE_TYPES}")
        l1, l2 = _anchor(el, "link1", where, links, frame_names), _anchor(el, "link2", where, links, frame_names)
        if l1.link == "world":
            raise DescriptionError(f"{where}: link1 must be a robot link; put 'world' in link2")
        axis_length = _floats(el.get("axis_length", "0.1"), 1, f"{where} axis_length")[0]
        if not axis_length > 0:
            raise DescriptionError(f"{where}: axis_length must be > 0, got {axis_length}")
        closures.append(ClosureSpec(cname, ctype, l1, l2, axis_length, _point_axes(el, ctype, where)))

    kept = {jn for el in root.findall("independent_mimic") for jn in (el.get("joints") or "").split()}
    for jn in sorted(kept - set(mimic)):
        raise DescriptionError(f"{source}: <independent_mimic>: {jn!r} is not a joint with a <mimic>")
    if closures and set(mimic) - kept:
        raise DescriptionError(f"{source}: joint(s) {sorted(set(mimic) - kept)} have a <mimic>, which Pinocchio 4.1's "
                               f"constraint algorithms do not support in a robot with loop closures: write the "
                               f"coupling as a closure, drop the <mimic>, or declare them independent joints with "
                               f"<independent_mimic joints=\"...\"/>")
    if not closures:  # honoured (see _mimic_joints): a mimic joint has no coordinate to actuate
        for jn in actuated:
            if jn in mimic:
                raise DescriptionError(f"{source}: <transmission> of joint {jn!r}: it mimics {mimic[jn][0]!r} (<mimic>) "
                                       f"and has no coordinate of its own; actuate {mimic[jn][0]!r} instead")
    tasks = [_task(t, source, links, joints, frame_names) for t in root.findall("task")]
    if not tasks:
        raise DescriptionError(f"{source}: no <task> element (the task frame and its coordinates)")
    names = [n for t in tasks for n in t.names]
    if len(set(names)) != len(names):
        raise DescriptionError(f"{source}: <task>: duplicate coordinate names {tuple(names)} (give each <task> "
                               f"a 'name' to prefix its coordinates)")
    homes = root.findall("home")
    if len(homes) > 1:
        raise DescriptionError(f"{source}: more than one <home> element")
    home_joints = []
    for hj in (homes[0].findall("joint") if homes else []):
        jn = hj.get("name")
        if jn in (sp.name for sp in spherical):  # a ball: its quaternion
            home_joints.append((jn, _floats(hj.get("value"), 4, f"{source}: <home>/<joint name={jn!r}> value (qx qy qz qw)")))
            continue
        if jn not in joints:
            raise DescriptionError(f"{source}: <home>/<joint name={jn!r}>: unknown joint")
        if joints[jn] == "continuous":
            raise DescriptionError(f"{source}: <home>/<joint name={jn!r}>: continuous joints are not supported here")
        n = 7 if joints[jn] == "floating" else 1
        home_joints.append((jn, _floats(hj.get("value"), n, f"{source}: <home>/<joint name={jn!r}> value")))
    armature = []
    for el in root.findall("armature"):
        jn = el.get("joint")
        where = f"{source}: <armature joint={jn!r}>"
        if joints.get(jn) not in ("revolute", "prismatic", "continuous") and not any(jn == sp.name for sp in spherical):
            raise DescriptionError(f"{where}: not a revolute, prismatic or spherical joint")
        value = _floats(el.get("value"), 1, f"{where} value")[0]
        if value < 0:
            raise DescriptionError(f"{where}: value must be >= 0, got {value}")
        armature.append((jn, value))
    springs, friction = _springs(root, source, joints, spherical)
    couplings = _couplings(root, source, joints)
    phases = _phases(root, closures, source)
    default = [p for p, el in zip(phases, root.findall("phase")) if el.get("default") == "true"]
    if len(default) > 1:
        raise DescriptionError(f"{source}: more than one <phase default=\"true\">: {[p.name for p in default]}")
    active = tuple(c for c in closures if not default or c.name in default[0].closures)
    return Description(name, source, tuple(actuated), active, tuple(tasks), HomeSpec(tuple(home_joints)),
                       links, tuple(joints), tuple(frames), spherical, limits, tuple(reductions), tuple(armature),
                       _link_masses(root), tuple((jn, *v) for jn, v in mimic.items()), phases=phases,
                       runtime_pose_closures=_runtime_pose_closures(root, closures, source),
                       all_closures=tuple(closures) if len(active) < len(closures) else (), springs=springs,
                       friction=friction, tendons=tuple(tendons), couplings=couplings)


ONE_DOF = ("revolute", "prismatic", "continuous")
# joints whose coordinate is one number: a continuous joint's is Pinocchio's (cos, sin) pair, which a spring, a
# tendon or a coupling would read as its angle
ONE_COORDINATE = ("revolute", "prismatic")


def _tendon(tr, where, joints, spherical, index) -> TendonSpec:
    """A <tendon_transmission>: <joint name coefficient/> children (1-DOF joints, non-zero coefficients,
    each once) and an optional <actuator><mechanicalReduction>."""
    pairs = []
    for j in tr.findall("joint"):
        jn = j.get("name")
        if joints.get(jn) not in ONE_COORDINATE or any(jn in sp.joints for sp in spherical):
            raise DescriptionError(f"{where}: joint {jn!r} is not a revolute or prismatic joint of the tree")
        c = _floats(j.get("coefficient"), 1, f"{where}/<joint name={jn!r}> coefficient")[0]
        if c == 0 or jn in dict(pairs):
            raise DescriptionError(f"{where}: joint {jn!r}: {'listed twice' if c else 'coefficient must be non-zero'}")
        pairs.append((jn, c))
    if not pairs:
        raise DescriptionError(f"{where}: a tendon needs at least one <joint name coefficient/>")
    return TendonSpec(tr.get("name") or pairs[0][0], tuple(pairs), _reduction(tr, where), index)


def _springs(root, source, joints, spherical):
    """SpringSpec per joint from `<spring joint stiffness reference/>` and the joints' URDF
    `<dynamics damping friction>`; (springs, ((joint, friction), ...)). Negative or non-finite values are
    refused naming the joint."""
    k, d, fr = {}, {}, {}
    for el in root.findall("spring"):
        jn = el.get("joint")
        where = f"{source}: <spring joint={jn!r}>"
        if joints.get(jn) not in ONE_COORDINATE or any(jn in sp.joints for sp in spherical):
            raise DescriptionError(f"{where}: not a revolute or prismatic joint of the tree")
        if jn in k:
            raise DescriptionError(f"{where}: a second spring on the joint")
        stiffness = _floats(el.get("stiffness"), 1, f"{where} stiffness")[0]
        if stiffness < 0:
            raise DescriptionError(f"{where}: stiffness must be >= 0, got {stiffness}")
        k[jn] = (stiffness, _floats(el.get("reference"), 1, f"{where} reference")[0])
    for j in root.findall("joint"):
        dyn = j.find("dynamics")
        if dyn is None:
            continue
        jn, where = j.get("name"), f"{source}: <joint name={j.get('name')!r}> <dynamics>"
        for attr, out in (("damping", d), ("friction", fr)):
            val = _floats(dyn.get(attr), 1, f"{where} {attr}")[0]
            if val < 0:
                raise DescriptionError(f"{where}: {attr} must be >= 0, got {val}")
            if val > 0:
                if joints.get(jn) not in ONE_DOF:
                    raise DescriptionError(f"{where}: {attr} on a {joints.get(jn)!r} joint (only revolute or "
                                           f"prismatic joints have it)")
                out[jn] = val
    names = [jn for jn in joints if jn in k or jn in d]
    springs = tuple(SpringSpec(jn, *k.get(jn, (0.0, 0.0)), d.get(jn, 0.0)) for jn in names)
    return springs, tuple(fr.items())


def _couplings(root, source, joints):
    """The <joint_coupling name joint with polycoef origin/> elements (CouplingSpec)."""
    out = []
    for el, name, where in _named(root, "joint_coupling", "joint coupling", source):
        jn, other = el.get("joint"), el.get("with")
        for x in (jn, other):
            if x is not None and joints.get(x) not in ONE_COORDINATE:
                raise DescriptionError(f"{where}: {x!r} is not a revolute or prismatic joint of the tree")
        if jn is None or jn == other:
            raise DescriptionError(f"{where}: needs joint= (and with= another joint, or none)")
        coef = tuple(float(c) for c in _floats_any(el.get("polycoef", "0 1"), f"{where} polycoef"))
        if not 1 <= len(coef) <= 5:
            raise DescriptionError(f"{where}: polycoef takes 1 to 5 numbers, got {len(coef)}")
        out.append(CouplingSpec(name, jn, other, coef + (0.0,) * (5 - len(coef)),
                                _floats(el.get("origin", "0 0"), 2, f"{where} origin")))
    return tuple(out)


def _floats_any(text, where):
    try:
        vals = [float(v) for v in text.split()]
    except ValueError:
        raise DescriptionError(f"{where}: expected numbers, got {text!r}") from None
    if not all(np.isfinite(vals)):
        raise DescriptionError(f"{where}: expected finite numbers, got {text!r}")
    return vals


def _point_axes(el, ctype, where) -> str:
    """The `axes` of a masked point (a non-empty subset of x, y, z, each once; returned in xyz order); ''
    for the other types, which take no `axes`."""
    axes = el.get("axes")
    if ctype != "masked_point":
        if axes is not None:
            raise DescriptionError(f"{where}: 'axes' is for type 'masked_point', not {ctype!r}")
        return ""
    if axes is None:
        raise DescriptionError(f"{where}: a masked_point needs 'axes' (e.g. axes=\"xz\": the rows kept, in link1's frame)")
    if not axes or any(a not in POINT_AXES for a in axes) or len(set(axes)) != len(axes):
        raise DescriptionError(f"{where}: axes={axes!r}: give each of x, y, z at most once, at least one")
    return "".join(a for a in POINT_AXES if a in axes)


def _link_masses(root):
    out = []
    for lk in root.findall("link"):
        el = lk.find("inertial/mass")
        try:
            out.append((lk.get("name"), float(el.get("value")) if el is not None else 0.0))
        except (TypeError, ValueError):
            out.append((lk.get("name"), 0.0))  # physics_checks names the bad number
    return tuple(out)


def _task(t, source, links, joints, frame_names):
    where = f"{source}: <task{' name=' + repr(t.get('name')) if t.get('name') else ''}>"
    tlink = t.get("link") or t.get("frame")
    if t.get("frame") and t.get("link") or tlink not in (links if t.get("link") else frame_names):
        raise DescriptionError(f"{where}: unknown link/frame {tlink!r}")
    coords = tuple((t.get("coordinates") or "").split())
    for c in coords:
        if c not in POSE_COORDINATES:
            raise DescriptionError(f"{where}: coordinate {c!r} is not one of {POSE_COORDINATES}")
    jcs = []
    for jc in t.findall("joint_coordinate"):
        jn = jc.get("joint")
        if joints.get(jn) == "continuous":
            raise DescriptionError(f"{where}/<joint_coordinate joint={jn!r}>: a continuous joint has no "
                                   f"scalar position; use a revolute joint with limits")
        if jn not in joints:
            raise DescriptionError(f"{where}/<joint_coordinate name={jc.get('name')!r}>: unknown joint {jn!r}")
        scale = _floats(jc.get("scale", "1"), 1, f"{source}: <joint_coordinate name={jc.get('name')!r}> scale")[0]
        jcs.append(JointCoordinate(jc.get("name") or jn, jn, scale))
    return TaskSpec(tlink, coords, tuple(jcs), t.get("name") or "")


def _spherical_joints(root, source, joints):
    """The <spherical_joint> elements: three revolute joints in a chain (child link of one = parent
    link of the next). Whether their axes meet and the links between are massless is checked by Robot."""
    parent = {j.get("name"): (j.find("parent").get("link") if j.find("parent") is not None else None,
                              j.find("child").get("link") if j.find("child") is not None else None)
              for j in root.findall("joint")}
    out, used = [], set()
    for el in root.findall("spherical_joint"):
        name, js = el.get("name"), tuple((el.get("joints") or "").split())
        where = f"{source}: <spherical_joint name={name!r}>"
        if not name or name in joints or name in (o.name for o in out):
            raise DescriptionError(f"{where}: needs a name that no joint has")
        if len(js) != 3:
            raise DescriptionError(f"{where}: 'joints' must name 3 revolute joints, got {js}")
        for k, jn in enumerate(js):
            if joints.get(jn) not in ("revolute", "continuous"):
                raise DescriptionError(f"{where}: {jn!r} is not a revolute joint of the tree")
            if jn in used:
                raise DescriptionError(f"{where}: joint {jn!r} is in two spherical joints")
            if k and parent[jn][0] != parent[js[k - 1]][1]:
                raise DescriptionError(f"{where}: {jn!r} does not follow {js[k - 1]!r} (its parent link is "
                                       f"{parent[jn][0]!r}, not {parent[js[k - 1]][1]!r})")
        used.update(js)
        out.append(SphericalSpec(name, js))
    return tuple(out)


def _runtime_pose_closures(root, closures, source):
    """Names of the `<loop_closure pose="runtime">` elements: closures to the world whose world anchor
    (link2's xyz/rpy, the default) is replaced at run time (a foot welded where it was placed)."""
    out = []
    by_name = {c.name: c for c in closures}
    for el in root.findall("loop_closure"):
        pose = el.get("pose")
        if pose is None:
            continue
        where = f"{source}: <loop_closure name={el.get('name')!r}>"
        if pose != "runtime":
            raise DescriptionError(f"{where}: pose={pose!r}; the only value is 'runtime'")
        if by_name[el.get("name")].link2.link != "world":
            raise DescriptionError(f"{where}: pose='runtime' needs link2 'world' (the pose is a world pose)")
        out.append(el.get("name"))
    return tuple(out)


def _phases(root, closures, source):
    """`<phase name="..." closures="a b c" [default="true"]/>` elements -> PhaseSpec tuple (closure names
    checked); the robot as loaded has the closures of its default phase (all of them without one)."""
    names = [c.name for c in closures]
    out = []
    for el, pname, where in _named(root, "phase", "phase", source):
        listed = (el.get("closures") or "").split()
        unknown = [c for c in listed if c not in names]
        if unknown:
            raise DescriptionError(f"{where}: unknown closure(s) {unknown}; closures are {names}")
        if len(set(listed)) != len(listed):
            raise DescriptionError(f"{where}: a closure is listed twice")
        out.append(PhaseSpec(pname, tuple(c for c in names if c in listed)))
    return tuple(out)
