"""Import a plain URDF whose loops are closed by pairs of frames: onshape-to-robot's `closing_<name>_1` /
`closing_<name>_2` (found without flags) and any pair given as `FRAME1:FRAME2[:TYPE]`.

The output is this toolkit's description (docs/description-format.md, docs/importing.md): the same tree
with `<loop_closure>`s anchored on the named frames, `<transmission>`s for the actuated joints (given, or
the joints named like motors), a `<task>` (the `effector` link unless given; the best conditioned
coordinates unless given) and an assembled `<home>`. A loop open by CAD rounding (below the tolerance of
`common.close_cad_gaps`) is closed by moving its anchor on the second body, with a note.

Closure types (`TYPE`): `ball` (the origins coincide), `revolute` (the frames share frame 1's z axis
through the point), `weld` (the frames coincide), `axes=xz` (the origins coincide along those axes of
frame 1: placo's relative-position task with a mask). A `closing_` pair is `axes=xy`, what placo's
examples use for every onshape-to-robot loop (the point may slide along the loop's axis, z: the rows
left are the loop's independent ones in a planar or spherical mechanism); a pair given without a type
is a `ball`. A given pair that names a `closing_` pair replaces its type.
"""
from __future__ import annotations

import re
from pathlib import Path

from lxml import etree

from ..errors import DescriptionError
from .common import ImportResult, add_closure, add_transmission, choose_task_frames, finish, read_tree, reroot

# --closure TYPE -> (loop_closure type, axes)
TYPES = {"ball": ("spherical", ""), "spherical": ("spherical", ""), "revolute": ("revolute", ""), "weld": ("weld", "")}
CLOSING_TYPE = "axes=xy"  # a closing_ pair: placo's mask for onshape-to-robot loops
GIVEN_TYPE = "ball"  # a --closure pair without a type
# joint names that say "motor" (motor1, mot_knee, m1, hip_actuator, servo2, drive_left), also after a
# prefix (left_m1, robot1/mot_knee: a xacro or CAD namespace)
MOTOR_NAME = re.compile(r"motor|(^|[_/:-])mot([_\d]|$)|(^|[_/:-])m\d+$|actuat|servo|drive", re.IGNORECASE)
MOVING = ("revolute", "prismatic", "continuous")


def import_urdf(path, out=None, actuated=None, closures=(), task=None, coordinates=None, lock=(),
                cad_tolerance=None, root_link=None) -> ImportResult:
    """Read a URDF tree whose loops close on pairs of frames. `actuated`: joint names (default: the moving
    joints named like motors, MOTOR_NAME); `closures`: "FRAME1:FRAME2[:TYPE]" strings (TYPE: ball,
    revolute, weld, axes=xz; see the module docstring), added to the `closing_` pairs; `task`: frame
    name(s), one <task> each; `coordinates`: their pose coordinates (one string per frame); `lock`: joints
    to make fixed; `cad_tolerance` [m]: the largest loop gap closed by moving an anchor (default
    `common.close_cad_gaps`'s: 1 um, or 1e-6 of the model's size); `root_link`: the link to make the
    tree's root, fixed to the world (`common.reroot`; default the file's root); `out`: where the result
    will be written (mesh paths relative to its folder). Raises DescriptionError naming the file."""
    path, result = Path(path), ImportResult("")
    root = read_tree(path, lock, result)
    if root_link is not None:
        reroot(root, root_link, path, result)
    _unlimited(root, result)
    joints = {j.get("name"): j.get("type") for j in root.findall("joint")}
    frames = set(joints) | {lk.get("name") for lk in root.findall("link")}

    loops = _closures(path, frames, list(closures))
    if not loops:
        raise DescriptionError(f"{path}: no loop to close: no closing_<name>_1 / closing_<name>_2 frames and no "
                               f"--closure FRAME1:FRAME2[:TYPE]")
    for name, (f1, f2, kind) in loops.items():
        ctype, axes = _closure_type(kind, path, f"{f1}:{f2}")
        add_closure(root, name, ctype, {"frame": f1}, {"frame": f2})
        if axes:
            root.findall("loop_closure")[-1].set("axes", axes)
    result.notes.append(f"{len(loops)} closures: " + "; ".join(f"{n} ({f1} -> {f2}, {k})"
                                                              for n, (f1, f2, k) in loops.items()))

    motors = _actuated(path, joints, actuated, root)
    for m in motors:
        add_transmission(root, m)
    result.notes.append(f"{len(motors)} actuated joints {motors}" + ("" if actuated else " (named like motors)"))

    task_frames = choose_task_frames(root, path, frames, task, coordinates, result)
    return finish(root, str(path), task_frames, coordinates, result, out=out, close_gaps=True,
                  tolerance=cad_tolerance)


def _closures(path, frames, given) -> dict:
    """{closure name: (frame1, frame2, TYPE)}: the closing_ pairs, then the given ones (a given pair of
    the same two frames replaces a closing_ pair's type)."""
    loops = {}
    for f in sorted(frames):
        if "closing_" not in f or f[-2:] not in ("_1", "_2"):
            continue
        partner = f[:-1] + ("2" if f[-1] == "1" else "1")
        if partner not in frames:
            raise DescriptionError(f"{path}: closing frame {f!r} has no partner {partner!r} (a closing_<name>_1 / "
                                   f"closing_<name>_2 pair closes one loop)")
        if f[-1] == "1":
            loops[f[:-2]] = (f, partner, CLOSING_TYPE)
    for spec in given:
        parts = spec.split(":")
        if len(parts) not in (2, 3) or not all(parts):
            raise DescriptionError(f"{path}: --closure {spec!r}: give FRAME1:FRAME2[:TYPE]")
        f1, f2, kind = parts[0], parts[1], parts[2] if len(parts) == 3 else GIVEN_TYPE
        for f in (f1, f2):
            if f not in frames:
                raise DescriptionError(f"{path}: --closure {spec!r}: no link or joint named {f!r}")
        _closure_type(kind, path, spec)
        same = [n for n, (a, b, _) in loops.items() if {a, b} == {f1, f2}]
        loops[same[0] if same else f"{f1}__{f2}"] = (f1, f2, kind)
    return loops


def _closure_type(kind, path, spec):
    """(loop_closure type, axes) of a --closure TYPE."""
    if kind in TYPES:
        return TYPES[kind]
    if kind.startswith("axes="):
        axes = kind[5:]
        if axes and all(a in "xyz" for a in axes) and len(set(axes)) == len(axes):
            return ("spherical", "") if len(axes) == 3 else ("masked_point", "".join(a for a in "xyz" if a in axes))
    raise DescriptionError(f"{path}: --closure {spec!r}: type {kind!r} is not ball, revolute, weld or axes=AXES "
                           f"(some of x y z, e.g. axes=xz)")


def _actuated(path, joints, actuated, root) -> list:
    """The actuated joints: those given (each a moving joint), else those named like motors."""
    moving = [j for j, t in joints.items() if t in MOVING]
    if actuated:
        for j in actuated:
            if j not in joints:
                raise DescriptionError(f"{path}: --actuated {j!r}: no such joint; the moving joints are "
                                       f"{', '.join(moving)}")
            if joints[j] not in MOVING:
                raise DescriptionError(f"{path}: --actuated {j!r}: a {joints[j]} joint cannot be actuated")
        return list(actuated)
    motors = [j for j in moving if MOTOR_NAME.search(j)]
    if motors:
        return motors
    base = {lk.get("name") for lk in root.findall("link")} - {j.find("child").get("link") for j in root.findall("joint")}
    for j in root.findall("joint"):  # the root link and what is welded to it (parents come first in most files)
        if j.get("type") == "fixed" and j.find("parent").get("link") in base:
            base.add(j.find("child").get("link"))
    on_base = [j.get("name") for j in root.findall("joint") if j.get("name") in moving
               and j.find("parent").get("link") in base]
    raise DescriptionError(f"{path}: no joint is named like a motor; give --actuated J1,J2,... among the moving joints "
                           f"{', '.join(moving)}" + (f" (on the base: {','.join(on_base)})" if on_base else ""))


def _unlimited(root, result):
    """A `continuous` joint becomes a revolute joint without stops; a <limit> with only effort and velocity
    is unlimited (the format reads a missing lower/upper as no bound)."""
    cont, free = [], []
    for j in root.findall("joint"):
        if j.get("type") == "continuous":
            j.set("type", "revolute")
            lim = j.find("limit")
            if lim is None:
                lim = etree.SubElement(j, "limit", effort="0", velocity="0")
            for k in ("lower", "upper"):  # a continuous joint has no stops
                lim.attrib.pop(k, None)
            cont.append(j.get("name"))
        elif j.get("type") in ("revolute", "prismatic"):
            lim = j.find("limit")
            if lim is None or lim.get("lower") is None and lim.get("upper") is None:
                free.append(j.get("name"))
    if cont:
        result.notes.append(f"{len(cont)} continuous joints read as revolute joints without stops: {', '.join(cont)}")
    if free:
        result.notes.append(f"{len(free)} joints without lower/upper limits: unlimited ({', '.join(free)})")
