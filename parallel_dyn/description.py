"""Parse the URDF extension elements of docs/description-format.md.

The result is plain data (dataclasses) that says *what* the robot is; `robot.py` turns it into
Pinocchio objects.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from lxml import etree

from .errors import DescriptionError

CLOSURE_TYPES = ("spherical", "weld", "revolute")
POSE_COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class Anchor:
    """A frame attached to a link: `xyz` [m] and `rpy` [rad] in the link frame."""

    link: str
    xyz: tuple
    rpy: tuple


@dataclass(frozen=True)
class ClosureSpec:
    name: str
    type: str  # one of CLOSURE_TYPES
    link1: Anchor
    link2: Anchor  # link "world" = fixed to the ground
    axis_length: float = 0.1  # revolute only: distance between the two point anchors [m]


@dataclass(frozen=True)
class JointCoordinate:
    name: str
    joint: str
    scale: float


@dataclass(frozen=True)
class TaskSpec:
    """Task coordinates: pose coordinates of `link`'s frame, then scaled joint coordinates."""

    link: str
    coordinates: tuple  # subset of POSE_COORDINATES, in order
    joint_coordinates: tuple = ()

    @property
    def names(self):
        return tuple(self.coordinates) + tuple(j.name for j in self.joint_coordinates)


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
class Description:
    name: str
    source: str  # file path or "<string>"
    actuated_joints: tuple
    closures: tuple
    task: TaskSpec
    home: HomeSpec = HomeSpec()
    links: tuple = field(default=())
    joints: tuple = field(default=())
    phases: tuple = ()  # PhaseSpec: named sets of active closures (see `phases.py`)
    runtime_pose_closures: tuple = ()  # names of closures whose world anchor is given at run time
    all_closures: tuple = ()  # every closure when a default phase leaves some out of `closures`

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


def _anchor(el, tag, where, links):
    a = el.find(tag)
    if a is None:
        raise DescriptionError(f"{where}: missing <{tag}> child")
    link = a.get("link")
    if not link:
        raise DescriptionError(f"{where}/<{tag}>: missing attribute 'link'")
    if link != "world" and link not in links:
        raise DescriptionError(f"{where}/<{tag}>: unknown link {link!r}")
    return Anchor(link, _floats(a.get("xyz"), 3, f"{where}/<{tag}> xyz"),
                  _floats(a.get("rpy"), 3, f"{where}/<{tag}> rpy"))


def parse(xml_text: str, source: str = "<string>") -> Description:
    """Parse URDF text with parallel_dyn extensions. Raises DescriptionError naming `source`."""
    try:
        root = etree.fromstring(xml_text.encode() if isinstance(xml_text, str) else xml_text)
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{source}: not well-formed XML: {e}") from None
    if root.tag != "robot":
        raise DescriptionError(f"{source}: root element is <{root.tag}>, expected <robot>")
    name = root.get("name") or Path(source).stem
    links = tuple(l.get("name") for l in root.findall("link"))
    joints = {j.get("name"): j.get("type") for j in root.findall("joint")}

    actuated, tr_names = [], set()
    for k, tr in enumerate(root.findall("transmission")):
        where = f"{source}: <transmission name={tr.get('name')!r}>"
        if tr.get("name") in tr_names:
            raise DescriptionError(f"{where}: duplicate transmission name")
        tr_names.add(tr.get("name"))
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
        actuated.append(jn)

    closures = []
    for el in root.findall("loop_closure"):
        cname = el.get("name")
        where = f"{source}: <loop_closure name={cname!r}>"
        if not cname:
            raise DescriptionError(f"{source}: <loop_closure> without a 'name' attribute")
        if cname in (c.name for c in closures):
            raise DescriptionError(f"{where}: duplicate closure name")
        ctype = el.get("type")
        if ctype not in CLOSURE_TYPES:
            raise DescriptionError(f"{where}: type {ctype!r} is not one of {CLOSURE_TYPES}")
        l1, l2 = _anchor(el, "link1", where, links), _anchor(el, "link2", where, links)
        if l1.link == "world":
            raise DescriptionError(f"{where}: link1 must be a robot link; put 'world' in link2")
        axis_length = _floats(el.get("axis_length", "0.1"), 1, f"{where} axis_length")[0]
        if not axis_length > 0:
            raise DescriptionError(f"{where}: axis_length must be > 0, got {axis_length}")
        closures.append(ClosureSpec(cname, ctype, l1, l2, axis_length))

    tasks = root.findall("task")
    if len(tasks) != 1:
        raise DescriptionError(f"{source}: expected exactly one <task> element, found {len(tasks)}")
    t = tasks[0]
    tlink = t.get("link")
    if tlink not in links:
        raise DescriptionError(f"{source}: <task link={tlink!r}>: unknown link")
    coords = tuple((t.get("coordinates") or "").split())
    for c in coords:
        if c not in POSE_COORDINATES:
            raise DescriptionError(f"{source}: <task>: coordinate {c!r} is not one of {POSE_COORDINATES}")
    jcs = []
    for jc in t.findall("joint_coordinate"):
        jn = jc.get("joint")
        if joints.get(jn) == "continuous":
            raise DescriptionError(f"{source}: <task>/<joint_coordinate joint={jn!r}>: a continuous joint has no "
                                   f"scalar position; use a revolute joint with limits")
        if jn not in joints:
            raise DescriptionError(f"{source}: <task>/<joint_coordinate name={jc.get('name')!r}>: unknown joint {jn!r}")
        scale = _floats(jc.get("scale", "1"), 1, f"{source}: <joint_coordinate name={jc.get('name')!r}> scale")[0]
        jcs.append(JointCoordinate(jc.get("name") or jn, jn, scale))
    task = TaskSpec(tlink, coords, tuple(jcs))
    if len(set(task.names)) != len(task.names):
        raise DescriptionError(f"{source}: <task>: duplicate coordinate names {task.names}")
    homes = root.findall("home")
    if len(homes) > 1:
        raise DescriptionError(f"{source}: more than one <home> element")
    home_joints = []
    for hj in (homes[0].findall("joint") if homes else []):
        jn = hj.get("name")
        if jn not in joints:
            raise DescriptionError(f"{source}: <home>/<joint name={jn!r}>: unknown joint")
        if joints[jn] == "continuous":
            raise DescriptionError(f"{source}: <home>/<joint name={jn!r}>: continuous joints are not supported here")
        n = 7 if joints[jn] == "floating" else 1
        home_joints.append((jn, _floats(hj.get("value"), n, f"{source}: <home>/<joint name={jn!r}> value")))
    phases = _phases(root, closures, source)
    default = [p for p, el in zip(phases, root.findall("phase")) if el.get("default") == "true"]
    if len(default) > 1:
        raise DescriptionError(f"{source}: more than one <phase default=\"true\">: {[p.name for p in default]}")
    active = tuple(c for c in closures if not default or c.name in default[0].closures)
    return Description(name, source, tuple(actuated), active, task, HomeSpec(tuple(home_joints)),
                       links, tuple(joints), phases, _runtime_pose_closures(root, closures, source),
                       tuple(closures) if len(active) < len(closures) else ())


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
    for el in root.findall("phase"):
        pname = el.get("name")
        where = f"{source}: <phase name={pname!r}>"
        if not pname:
            raise DescriptionError(f"{source}: <phase> without a 'name' attribute")
        if pname in (p.name for p in out):
            raise DescriptionError(f"{where}: duplicate phase name")
        listed = (el.get("closures") or "").split()
        unknown = [c for c in listed if c not in names]
        if unknown:
            raise DescriptionError(f"{where}: unknown closure(s) {unknown}; closures are {names}")
        if len(set(listed)) != len(listed):
            raise DescriptionError(f"{where}: a closure is listed twice")
        out.append(PhaseSpec(pname, tuple(c for c in names if c in listed)))
    return tuple(out)
