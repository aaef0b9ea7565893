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
# Deepest kinematic tree accepted (links from the root to the farthest leaf). Pinocchio's URDF parser
# recurses once per link on the C stack and dies of a segfault past ~3750 links in an 8 MiB main thread
# and ~930 in a thread with a 2 MiB stack (glibc's thread default when `ulimit -s` is unlimited; Dask
# runs tasks in threads): tools/urdf_depth_limit.py. Real robots are tens of links deep.
MAX_TREE_DEPTH = 500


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
class Description:
    name: str
    source: str  # file path or "<string>"
    actuated_joints: tuple
    closures: tuple
    task: TaskSpec
    home: HomeSpec = HomeSpec()
    links: tuple = field(default=())
    joints: tuple = field(default=())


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
    MAX_TREE_DEPTH links: refused before Pinocchio's recursive parser would crash on it."""
    root = xml if isinstance(xml, etree._Element) else _xml_root(xml, source)
    depth, link = tree_depth(root)
    if depth > MAX_TREE_DEPTH:
        raise DescriptionError(f"{source}: the kinematic tree is {depth} joints deep (root to link {link!r}); at most "
                               f"{MAX_TREE_DEPTH} are accepted (Pinocchio's URDF parser overflows the stack "
                               f"at a few thousand)")


def _xml_root(xml_text, source):
    try:
        return etree.fromstring(xml_text.encode() if isinstance(xml_text, str) else xml_text)
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{source}: not well-formed XML: {e}") from None


def parse(xml_text: str, source: str = "<string>") -> Description:
    """Parse URDF text with parallel_dyn extensions. Raises DescriptionError naming `source`."""
    root = _xml_root(xml_text, source)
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
    return Description(name, source, tuple(actuated), tuple(closures), task, HomeSpec(tuple(home_joints)),
                       links, tuple(joints))
