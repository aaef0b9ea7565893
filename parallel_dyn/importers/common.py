"""What the importers share: the extension elements written into a URDF tree, the choice of task
coordinates, the assembled `<home>`, and the report of what was kept, changed or dropped."""
from __future__ import annotations

import copy
import os
import re
import shutil
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from .. import closure, kinematics
from ..description import check_tree_depth
from ..errors import ClosureError, DescriptionError, SingularityError, UnderactuatedError
from ..packages import inside_roots, resolve_mesh
from ..robot import Robot, robot_from_text

# Link names taken as the task frame when none is given, in this order
TASK_NAMES = ("effector", "end_effector", "ee", "tool", "tcp", "foot")


@dataclass
class ImportResult:
    """The toolkit description (`urdf_text`, a file to commit and edit) and what the import did."""

    urdf_text: str
    notes: list = field(default_factory=list)  # one line each: kept / changed / dropped / warned

    def report(self) -> str:
        return "\n".join(f"- {n}" for n in self.notes)


def check_output(out, inputs):
    """Refuse an output path that is one of the input files (the import would overwrite its own source)."""
    if out is None:
        return
    for f in inputs:
        if Path(f).exists() and Path(out).exists() and os.path.samefile(f, out):
            raise DescriptionError(f"--out {out}: is the input file {f}; write the import to another file")


def sub(parent, tag, **attrs):
    el = etree.SubElement(parent, tag)
    for k, v in attrs.items():
        el.set(k, v)
    return el


def fmt(x) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(x))


def add_transmission(root, joint: str, reduction: float = 1.0, motor: str | None = None):
    tr = sub(root, "transmission", name=f"{joint}_transmission")
    etree.SubElement(tr, "type").text = "transmission_interface/SimpleTransmission"
    j = sub(tr, "joint", name=joint)
    etree.SubElement(j, "hardwareInterface").text = "hardware_interface/EffortJointInterface"
    a = sub(tr, "actuator", name=motor or f"{joint}_motor")
    etree.SubElement(a, "mechanicalReduction").text = repr(float(reduction))


def add_closure(root, name, ctype, a1: dict, a2: dict):
    """a1, a2: attributes of <link1>/<link2> ({'frame': ..} or {'link': .., 'xyz': ..})."""
    c = sub(root, "loop_closure", name=name, type=ctype)
    sub(c, "link1", **a1)
    sub(c, "link2", **a2)


def text(root) -> str:
    return etree.tostring(root, pretty_print=True, encoding="unicode")


def strip_extensions(root):
    for tag in ("transmission", "loop_closure", "task", "home", "spherical_joint", "frame", "armature"):
        for el in root.findall(tag):
            root.remove(el)


def read_tree(path: Path, lock, result: ImportResult):
    """The <robot> root of the URDF file `path`, its extension elements stripped, its meshes found next to
    it (`resolve_meshes`) and the joints `lock` made fixed (`lock_joints`). Raises DescriptionError."""
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    try:
        root = etree.parse(str(path), etree.XMLParser(remove_blank_text=True)).getroot()
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{path}: not well-formed XML: {e}") from None
    if root.tag != "robot":
        raise DescriptionError(f"{path}: root element is <{root.tag}>, expected <robot>")
    _check_tree(root, path)
    strip_extensions(root)
    resolve_meshes(root, path.parent, result)
    lock_joints(root, list(lock), str(path), result)
    return root


def _check_tree(root, source):
    """Every <joint> has a name, a type and <parent>/<child> naming links (the URDF parsers assume it); the
    tree's size within the loader's limits (`description.check_tree_depth`)."""
    check_tree_depth(root, str(source))
    for k, j in enumerate(root.findall("joint")):
        what = f"<joint name={j.get('name')!r}>" if j.get("name") else f"joint #{k + 1}"
        if not j.get("name") or not j.get("type"):
            raise DescriptionError(f"{source}: {what}: needs a 'name' and a 'type'")
        for tag in ("parent", "child"):
            el = j.find(tag)
            if el is None or not el.get("link"):
                raise DescriptionError(f"{source}: {what}: no <{tag} link=...>")


def choose_task_frames(root, source, frames, task, coordinates, result: ImportResult) -> list:
    """The task frames of a URDF import: `task` (names among `frames`), else the first link named as in
    TASK_NAMES, or ending so after a prefix (`x_effector`, `robot/tcp`); `coordinates` (None or one
    string per frame) must match them. Noted in `result`."""
    links = [lk.get("name") for lk in root.findall("link")]
    named = [n for n in TASK_NAMES if n in links] + [lk for n in TASK_NAMES for lk in links
                                                      if re.split(r"[_/:-]", lk)[-1] == n and lk != n]
    task_frames = list(task) if task else named[:1]
    if not task_frames:
        raise DescriptionError(f"{source}: no link named {' / '.join(TASK_NAMES)}; give the task frame (--task)")
    for f in task_frames:
        if f not in frames:
            raise DescriptionError(f"{source}: task frame {f!r} is not a link or joint")
    if coordinates is not None and len(coordinates) != len(task_frames):
        raise DescriptionError(f"{source}: {len(coordinates)} coordinate lists for {len(task_frames)} task frames")
    result.notes.append(f"task frame(s): {', '.join(task_frames)}")
    return task_frames


def finish(root, source: str, task_frames, coordinates, result: ImportResult, q_start=None, out=None,
           close_gaps=False, tolerance=None) -> ImportResult:
    """Add `<task>` (coordinates chosen when `coordinates` is None) and an assembled `<home>` to `root`,
    load the result and note its idle DOFs, mass warnings and a mechanism locked by CAD rounding
    (`rounding_lock`). `task_frames`: frame names, one <task> each; `coordinates`: one string per frame,
    or None. `close_gaps`: close the loops open by CAD rounding (`close_cad_gaps`, up to `tolerance` [m],
    default its own) by moving their anchors, with a note each."""
    multi = len(task_frames) > 1

    def with_tasks(coords):
        for el in root.findall("task"):
            root.remove(el)
        for f, c in zip(task_frames, coords):
            kw = {"name": f} if multi else {}
            sub(root, "task", frame=f, coordinates=c, **kw)
        return text(root)

    probe = _probe(root, source, task_frames)
    q0 = probe.q_home if q_start is None else q_start
    if close_gaps:
        moved, lines = close_cad_gaps(probe, tolerance, q0)
        result.notes += lines
        if moved:
            write_anchors(root, moved)
            probe = _probe(root, source, task_frames)
    rd = probe.create_data()
    try:
        q = closure.assemble(probe, rd, q0)
    except ClosureError as e:
        raise DescriptionError(f"{source}: cannot assemble the imported robot from q = 0: "
                               f"{lone_loops(probe, rd, q0) or e}") from None
    tight, loose = rounding_lock(probe, rd, q, cad_tolerance(probe, rd, q, tolerance))
    if tight < loose:
        result.notes.append(f"warning: the mechanism is locked by CAD rounding: mobility {tight} at round-off, "
                            f"{loose} within the CAD tolerance; rows of its closures are redundant in the geometry "
                            f"as designed (axes meant to meet). Close those loops on fewer rows (a masked point: "
                            f"--closure F1:F2:axes=xy in a URDF import)")
    elif tight < probe.n_act:
        result.notes.append(f"warning: mobility {tight} for {probe.n_act} motors: the closures hold motions the motors "
                            f"drive, the motors would fight each other. Check the closure types")
    if coordinates is None:
        coordinates = choose_coordinates(probe, rd, q)
        result.notes.append(f"task coordinates chosen for {probe.n_act} actuators (best conditioned at home): "
                            + "; ".join(f"{f}: {c}" for f, c in zip(task_frames, coordinates)))
    with_tasks(coordinates)
    _set_home(root, probe, q)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = robot_from_text(text(root), source)
    for w in caught:
        result.notes.append(f"warning: {w.message}")
    for idle in kinematics.idle_dofs(robot):
        result.notes.append(f"idle internal DOF (carries no effort; the velocity map leaves it at rest): {idle}")
    result.urdf_text = text(root) if out is None else relative_meshes(text(root), out, result)
    return result


def _probe(root, source, task_frames) -> Robot:
    """The robot of the description `root` (left as it is) with every pose coordinate of each task frame as
    its task, warnings silenced: what an import measures before it chooses the task coordinates."""
    el = copy.deepcopy(root)
    for t in el.findall("task"):
        el.remove(t)
    for f in task_frames:
        sub(el, "task", frame=f, coordinates="x y z roll pitch yaw", **({"name": f} if len(task_frames) > 1 else {}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robot_from_text(text(el), source)


def cad_tolerance(robot, rd, q, tolerance=None) -> float:
    """The CAD tolerance [m]: `tolerance` if given, else CAD_TOLERANCE or 1e-6 of the model's size at q
    (`_model_size`), whichever is larger."""
    return max(CAD_TOLERANCE, 1e-6 * _model_size(robot, rd, q)) if tolerance is None else float(tolerance)


def rounding_lock(robot, rd, q, tol) -> tuple[int, int]:
    """(mobility at round-off, mobility within the CAD tolerance `tol` [m]) of the closed chain at q. The
    closure Jacobian's singular values [m per rad or m] between round-off (`kinematics.mobility`'s rank
    tolerance) and `tol` are rows independent only by CAD rounding: redundant in the geometry as
    designed (the joint axes of a spherical mechanism missing their common point by 0.1 um), they lock it."""
    tight = kinematics.mobility(robot, rd, q)
    if robot.nc == 0:
        return tight, tight
    s = np.linalg.svd(closure.residual_and_jacobian(robot, rd, q)[1], compute_uv=False)
    return tight, robot.nv - int(np.sum(s > tol))


def _closed_mobility(root, source, task_frames, tolerance) -> tuple | None:
    """`rounding_lock` of the description `root` (left as it is) at its home, its CAD gaps closed and
    assembled; None when it does not close."""
    probe = _probe(root, source, task_frames)
    try:
        moved, _ = close_cad_gaps(probe, tolerance)
        if moved:
            el = copy.deepcopy(root)
            write_anchors(el, moved)
            probe = _probe(el, source, task_frames)
        rd = probe.create_data()
        q = closure.assemble(probe, rd, probe.q_home)
    except (ClosureError, DescriptionError):
        return None
    return rounding_lock(probe, rd, q, cad_tolerance(probe, rd, q, tolerance))


def relax_locked_loops(root, source, task_frames, alternatives: dict, result: ImportResult, tolerance=None):
    """Free a mechanism that CAD rounding locks through closures holding more rows than its geometry needs.

    `alternatives`: {closure name: [(<loop_closure> element with fewer rows, what it is), ...]}, the
    closures of `root` that may be relaxed (two connects on one axis read as a revolute closure), each with
    its weaker forms, the same number of them, in order of preference. When the mechanism's mobility at
    round-off is below its mobility within the CAD tolerance (`rounding_lock`), every such closure takes
    its k-th form, for the first k that gives the tolerance's mobility at round-off and frees no motion
    beyond it (a form that frees a motion the geometry really holds is refused); then each closure whose
    own form is not needed for that (the others relaxed) gets its full form back. Each change is noted;
    `root` is edited in place."""
    state = _closed_mobility(root, source, task_frames, tolerance)
    if not alternatives or state is None or state[0] >= state[1]:
        return
    loose = state[1]
    for k in range(min(len(forms) for forms in alternatives.values())):
        trial = copy.deepcopy(root)
        for name, forms in alternatives.items():
            _replace_closure(trial, name, forms[k][0])
        if _closed_mobility(trial, source, task_frames, tolerance) == (loose, loose):
            break
    else:
        return  # no form frees it: finish warns of the lock
    relaxed = dict(alternatives)
    for name in alternatives:  # the smallest set of relaxed closures: give back those not needed
        back = copy.deepcopy(trial)
        _replace_closure(back, name, _closure(root, name))
        if _closed_mobility(back, source, task_frames, tolerance) == (loose, loose):
            trial = back
            del relaxed[name]
    for name in relaxed:
        _replace_closure(root, name, _closure(trial, name))
    result.notes.append(f"CAD rounding locked the mechanism (mobility {state[0]} at round-off, {loose} within the CAD "
                        f"tolerance: axes meant to meet miss each other); relaxed to mobility {loose}, the rows the "
                        f"geometry makes redundant dropped: "
                        + "; ".join(f"{n!r} as {alternatives[n][k][1]}" for n in relaxed))


def _closure(root, name):
    return next(el for el in root.findall("loop_closure") if el.get("name") == name)


def _replace_closure(root, name, form):
    """Put a copy of the <loop_closure> `form` in place of the one of `root` named `name`."""
    root.replace(_closure(root, name), copy.deepcopy(form))


@dataclass(frozen=True)
class MovedAnchor:
    """A closure's anchor on its second body (`<link2>`) moved to close a loop open by CAD rounding: the new
    `xyz` [m] and `rpy` [rad] in the frame the anchor names, and how far its point moved, `gap` [m]."""

    closure: str
    xyz: tuple
    rpy: tuple
    gap: float


CAD_TOLERANCE = 1e-6  # [m] the default largest gap closed by moving an anchor (or 1e-6 of the model's size)
ROUND_OFF = 1e-12  # [m, rad] a loop closer than this is closed


def close_cad_gaps(robot, tolerance=None, q0=None) -> tuple[list, list]:
    """Close the loops of `robot` that CAD rounding leaves open: (moved anchors, log lines).

    Each loop open by at most `tolerance` [m] (default: CAD_TOLERANCE, or 1e-6 of the model's size if
    larger) is closed by moving its anchor on the second body: at q0 (default the robot's home: the CAD
    pose of an export), else, when loops stay open wider than that there, at the best assembly (least
    squares with every joint free) if the loops cannot close exactly. The gap of a point is the distance of
    its origins (a masked point's along its axes; when the whole gap is within the tolerance the point is
    closed on every axis), of a revolute closure its two points', of a weld its origins' and its angle
    times the model's size. Raises DescriptionError naming each loop and its gap when some stay open
    wider. `write_anchors(root, moved)` writes the result into a description's <loop_closure>s."""
    rd = robot.create_data()
    q0 = robot.q_home if q0 is None else np.asarray(q0, float)
    size = _model_size(robot, rd, q0)
    tol = cad_tolerance(robot, rd, q0, tolerance)
    gaps = _gaps(robot, rd, q0, size, tol)
    moved = {c.spec.name: (g, M) for c, (g, M) in zip(robot.closures, gaps) if ROUND_OFF < g <= tol}
    where = "at home"
    if any(g > tol for g, _ in gaps):  # q0 is no assembly: does the mechanism close elsewhere?
        fixed = _with_anchors(robot, moved)
        fd = fixed.create_data()
        try:
            closure.assemble(fixed, fd, q0)
        except ClosureError:
            full = lambda x: closure.residual_and_jacobian(fixed, fd, x)  # noqa: E731
            q, _, _ = closure.solve_least_squares(fixed, fd, q0, full, np.arange(fixed.nv), max_iter=200)
            gaps = _gaps(fixed, fd, q, size, tol)
            wide = [f"{c.spec.name!r} ({c.spec.type}) open by {_length(g)}" for c, (g, _) in zip(fixed.closures, gaps)
                    if g > tol]
            if wide:
                raise DescriptionError(
                    f"{robot.description.source}: {len(wide)} of {len(gaps)} loops cannot close, open beyond the "
                    f"CAD tolerance ({_length(tol)}) at the best assembly with every joint free: {'; '.join(wide)}. "
                    f"Check those loops' frames and closure types") from None
            moved.update({c.spec.name: (g, M) for c, (g, M) in zip(fixed.closures, gaps) if g > ROUND_OFF})
            where = "at the best assembly"
    out, lines = [], []
    for c in robot.closures:
        if c.spec.name in moved:
            g, M = moved[c.spec.name]
            xyz, rpy = _local(robot, c.spec.link2, M)
            out.append(MovedAnchor(c.spec.name, xyz, rpy, g))
            lines.append(f"CAD tolerance {_length(tol)}: loop {c.spec.name!r} ({c.spec.type}) open by {_length(g)} "
                         f"{where}, closed by moving its anchor on {c.spec.link2.link!r} by that much")
    return out, lines


def write_anchors(root, moved):
    """Set the `<link2>` xyz/rpy of each moved anchor's `<loop_closure>` in the description `root`."""
    by_name = {el.get("name"): el for el in root.findall("loop_closure")}
    for a in moved:
        el = by_name[a.closure].find("link2")
        el.set("xyz", fmt(a.xyz))
        el.set("rpy", fmt(a.rpy))


def _length(x) -> str:
    return f"{x * 1e6:.3g} um" if x < 1e-4 else f"{x * 1e3:.4g} mm"


def _model_size(robot, rd, q) -> float:
    """The diagonal [m] of the box holding every joint origin and frame at q."""
    pin.framesForwardKinematics(robot.model, rd.data, q)
    pts = np.array([M.translation for M in rd.data.oMf])
    return float(np.linalg.norm(pts.max(0) - pts.min(0)))


def _local(robot, anchor, M) -> tuple:
    """(xyz, rpy) in the frame `anchor` names of the placement M in that frame's joint."""
    local = robot.model.frames[robot.anchor_frame_id(anchor)].placement.actInv(M)  # frame 0: the world
    return tuple(local.translation), tuple(pin.rpy.matrixToRpy(local.rotation))


def _gaps(robot, rd, q, size, tol) -> list:
    """Per closure at q: (its gap [m], the placement in its second joint's frame of the second anchor
    that closes it): the anchor moved by the least that closes the loop (the point, the axis, the frame)."""
    pin.framesForwardKinematics(robot.model, rd.data, q)
    out = []
    for c in robot.closures:
        (j1, M1, j2, M2, _), *rest = robot.anchor_pairs(c.spec)
        o1, o2 = rd.data.oMi[j1] * M1, rd.data.oMi[j2] * M2
        d = o2.translation - o1.translation
        target = pin.SE3(o2.rotation, o1.translation)
        if c.spec.type == "spherical":
            gap = np.linalg.norm(d)
        elif c.spec.type == "masked_point":
            d1 = o1.rotation.T @ d
            kept = np.array(["xyz"[k] in c.spec.axes for k in range(3)])
            gap = np.linalg.norm(d)  # within the tolerance, a rounding: the whole point is closed
            if gap > tol:  # only along its axes (the others are free)
                gap = np.linalg.norm(d1[kept])
                target = pin.SE3(o2.rotation, o2.translation - o1.rotation @ (d1 * kept))
        elif c.spec.type == "weld":
            gap = max(np.linalg.norm(d), np.linalg.norm(pin.log3(o1.rotation.T @ o2.rotation)) * size)
            target = o1
        else:  # revolute: the second frame's z turned onto the first's, its origin onto the first's
            z1, z2 = o1.rotation[:, 2], o2.rotation[:, 2]
            gap = max(np.linalg.norm(d), np.linalg.norm(d + c.spec.axis_length * (z2 - z1)))
            axis = np.cross(z2, z1)
            turn = pin.exp3(axis / max(np.linalg.norm(axis), 1e-300) * np.arctan2(np.linalg.norm(axis), z1 @ z2))
            target = pin.SE3(turn @ o2.rotation, o1.translation)
        out.append((float(gap), rd.data.oMi[j2].actInv(target) if j2 else target))
    return out


def _with_anchors(robot, moved):
    """A copy of `robot` with the second anchors of `moved` ({closure: (gap, placement in joint 2)})."""
    if not moved:
        return robot
    closures = []
    for c in robot.description.closures:
        if c.name in moved:
            xyz, rpy = _local(robot, c.link2, moved[c.name][1])
            c = replace(c, link2=replace(c.link2, xyz=xyz, rpy=rpy))
        closures.append(c)
    return Robot(replace(robot.description, closures=tuple(closures)), robot.urdf_text, robot.urdf_path, robot.gravity)


def lone_loops(robot, rd, q0, starts=6) -> str:
    """Which closures cannot close even on their own (each alone, every joint free, from q0 and `starts`
    seeded restarts): what the geometry of a model refuses, whatever the other loops do. '' when each
    closes alone (then the loops conflict, or the solver missed the assembly)."""
    rng = np.random.default_rng(0)  # seeded: the same message every time

    def closest(rows):
        """The smallest residual of `rows` found, and the closure's whole residual there."""
        def fun(x):
            r, J = closure.residual_and_jacobian(robot, rd, x)
            return r[rows], J[rows]
        best = None
        for k in range(starts + 1):
            qs = q0 if k == 0 else pin.integrate(robot.model, q0, rng.uniform(-np.pi, np.pi, robot.nv))
            q, nr, _ = closure.solve_least_squares(robot, rd, qs, fun, np.arange(robot.nv), max_iter=100)
            if best is None or nr < best[0]:
                best = nr, q
            if nr <= 1e-10:
                break
        return best

    bad = []
    for c in robot.closures:
        rows = np.arange(c.rows.start, c.rows.stop)
        nr, q = closest(rows)
        if nr <= 1e-10:
            continue
        r = closure.residual(robot, rd, q)[rows]
        gap = f"{np.linalg.norm(r[:3]) * 1e3:.4g} mm" + (f" / {np.linalg.norm(r[3:]):.2g} rad" if len(r) == 6 else "")
        meet = len(rows) == 6 and closest(rows[:3])[0] <= 1e-10
        bad.append(f"{c.spec.name!r} ({c.spec.type}: its frames stay {gap} apart"
                   f"{'; its anchor points alone do meet' if meet else ''})")
    if not bad:
        return ""
    return (f"{len(bad)} of {len(robot.closures)} loops cannot close even alone, with every joint free (from q = 0 "
            f"and {starts} seeded starts): {'; '.join(bad)}. The geometry as published does not close there: check "
            f"those loops' joint axes and offsets")


def _set_home(root, robot, q):
    """<home> with every 1-DOF joint and ball of the assembled configuration q."""
    for el in root.findall("home"):
        root.remove(el)
    home = sub(root, "home")
    m = robot.model
    for j in range(1, m.njoints):
        jm = m.joints[j]
        if jm.nq == 1 or jm.shortname() == "JointModelSpherical" or jm.nq == 7:
            sub(home, "joint", name=m.names[j], value=fmt(q[jm.idx_q:jm.idx_q + jm.nq]))


def choose_coordinates(robot, rd, q) -> list:
    """For each task frame, the pose coordinates that make the actuated Jacobian best conditioned, as many
    in all as actuators: positions first (pivoted QR on the position rows), then the angles that add most."""
    J = kinematics.task_jacobian(robot, rd, q)
    try:
        J = J @ (kinematics.velocity_map(robot, rd, q) if not underactuated(robot) else motions(robot, rd, q))
    except (SingularityError, UnderactuatedError) as e:
        raise DescriptionError(f"{robot.description.source}: {unlocked_motion(robot, rd, q) or e}") from None
    names = [(k, c) for k, (_, coords, _) in enumerate(robot.task_frames) for c in coords]
    rows = np.arange(J.shape[0])
    pos = rows[[c in ("x", "y", "z") for _, c in names]]
    rot = rows[[c not in ("x", "y", "z") for _, c in names]]
    chosen = _pivot(J[pos], robot.n_act, pos)
    if len(chosen) < robot.n_act:
        # what the positions already span is projected out of the angle rows
        import scipy.linalg  # scipy.linalg: 0.3 s to import, kept off every command's start
        Q = scipy.linalg.orth(J[chosen].T) if chosen else np.zeros((J.shape[1], 0))
        R = J[rot] - (J[rot] @ Q) @ Q.T
        chosen += _pivot(R, robot.n_act - len(chosen), rot)
    if len(chosen) < robot.n_act:
        raise DescriptionError(f"{robot.description.source}: no {robot.n_act} independent task coordinates at home "
                               f"(the task frames move in {len(chosen)} directions); give them (--coordinates)")
    out = []
    for k in range(len(robot.task_frames)):
        out.append(" ".join(c for r, (kk, c) in enumerate(names) if kk == k and r in chosen))
    return out


def underactuated(robot) -> bool:
    """Meant to have fewer actuators than DOFs (a tendon actuator, or sprung joints, and no floating joint
    among the unactuated DOFs): no velocity map v = G v_a. Other unactuated motion is an import error
    (`unlocked_motion` names it)."""
    free = kinematics.unactuated_dofs(robot)
    m = robot.model
    floating = any(m.joints[m.getJointId(n)].nq == 7 for n in free)
    return (robot.tendon_actuated or bool(free) and bool(np.any(robot.springs[2] > 0))) and not floating


def motions(robot, rd, q) -> np.ndarray:
    """An orthonormal basis (nv, mobility) of the velocities that keep the loops closed at q."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    if Jc.shape[0] == 0:
        return np.eye(robot.nv)
    _, sv, Vt = np.linalg.svd(Jc)
    return Vt[int(np.sum(sv > 1e-9 * max(sv[0], 1.0))):].T


def _pivot(A, n, labels) -> list:
    """Up to n rows of A (their labels) that are independent, largest first (QR with column pivoting)."""
    if A.shape[0] == 0 or n <= 0:
        return []
    import scipy.linalg  # scipy.linalg: 0.3 s to import, kept off every command's start
    _, R, piv = scipy.linalg.qr(A.T, mode="economic", pivoting=True)
    d = np.abs(np.diag(R))
    keep = [int(labels[p]) for p, dd in zip(piv, d) if dd > 1e-6 * max(d[0], 1e-300)]
    return keep[:n]


def massless(link) -> bool:
    """A link without <inertial> or with a mass of at most 1e-6 kg (dummy frames of CAD exports)."""
    m = link.find("inertial/mass")
    return m is None or float(m.get("value", "0")) <= 1e-6


def origin(el):
    """SE3 of an element's <origin> (identity if absent)."""
    o = el.find("origin")
    xyz = np.fromstring(o.get("xyz", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
    rpy = np.fromstring(o.get("rpy", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def resolve_meshes(root, src_dir: Path, result: ImportResult):
    """Point every mesh of `root` at its file (`packages.resolve_mesh`, the loader's lookup from `src_dir`;
    else a file of the same name in `src_dir`: CAD exports name package folders they do not ship), as an
    absolute path (`relative_meshes` rewrites them for the output file). A <visual>/<collision> whose mesh
    is not found is dropped, with a note naming the files. Whether a file may be read is the loader's
    check, when the output is loaded (`packages.check_inside`)."""
    missing = []
    for link in root.findall("link"):
        for shape in link.findall("visual") + link.findall("collision"):
            mesh = shape.find("geometry/mesh")
            if mesh is None:
                continue
            fn = mesh.get("filename", "")
            found = resolve_mesh(fn, src_dir) or resolve_mesh(fn.rsplit("/", 1)[-1], src_dir)
            if found is None:
                missing.append(fn)
                link.remove(shape)
                continue
            mesh.set("filename", str(found))
    if missing:
        result.notes.append(f"{len(missing)} visual/collision meshes not found next to the source, dropped: "
                            f"{', '.join(sorted(set(missing))[:6])}{' ...' if len(set(missing)) > 6 else ''}")


def relative_meshes(urdf_text: str, out: Path, result: ImportResult) -> str:
    """The text with absolute mesh paths made relative to the folder of `out` (the file the import writes).
    A mesh the loader would refuse from there (outside that folder and the package roots,
    `packages.inside_roots`) is copied into `<out's stem>_meshes/` beside it, so that the imported robot
    loads wherever it is written; `result` notes the copies."""
    out = Path(out).resolve()
    out_dir, mesh_dir = out.parent, out.parent / f"{out.stem}_meshes"
    root = etree.fromstring(urdf_text.encode())
    copies: dict[Path, Path] = {}  # source file -> its copy
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename", "")
        if not os.path.isabs(fn):
            continue
        real = Path(os.path.realpath(fn))
        if not any(real == r or r in real.parents for r in inside_roots(fn, out_dir)):
            if real not in copies:
                dst = mesh_dir / real.name
                k = 1
                while dst in copies.values():  # two sources of one name
                    dst, k = mesh_dir / f"{real.stem}_{k}{real.suffix}", k + 1
                mesh_dir.mkdir(exist_ok=True)
                shutil.copyfile(real, dst)
                copies[real] = dst
            fn = str(copies[real])
        mesh.set("filename", os.path.relpath(fn, out_dir))
    if copies:
        result.notes.append(f"{len(copies)} mesh file(s) outside {out_dir} copied into {mesh_dir} (the loader reads "
                            "no file outside a robot's folder and package roots)")
    return text(root)


def unlocked_motion(robot, rd, q) -> str:
    """What moves the task frames with the motors locked, beyond the idle DOFs (named by their largest
    joints), or '' when nothing does."""
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    Jp = Jc[:, robot.idx_vp]
    _, sv, Vt = np.linalg.svd(Jp)
    rank = int(np.sum(sv > 1e-8 * max(sv[0] if sv.size else 0.0, 1.0)))  # (no closure: no singular value)
    N = Vt[rank:].T
    idle = kinematics.idle_basis(robot, rd, q, Jc)[robot.idx_vp]
    if idle.shape[1]:
        N = N - idle @ (idle.T @ N)
    U, s, _ = np.linalg.svd(N, full_matrices=False)
    N = U[:, s > 1e-6]
    if N.shape[1] == 0:
        return ""
    Jx = kinematics.task_jacobian(robot, rd, q, kinematics_done=True)[:, robot.idx_vp]
    m, names = robot.model, {}
    for j in range(1, m.njoints):
        for iv in range(m.idx_vs[j], m.idx_vs[j] + m.nvs[j]):
            names[iv] = m.names[j]
    vp = list(robot.idx_vp)
    parts, free = [], set()
    for k in range(N.shape[1]):
        # the joints that move in it (a unit vector: below 1e-9 is round-off), largest first
        top = list(dict.fromkeys(names[vp[i]] for i in np.argsort(-np.abs(N[:, k]))[:6] if abs(N[i, k]) > 1e-9))[:3]
        free |= {n for n in top if m.joints[m.getJointId(n)].nq == 7}
        parts.append(f"joints {', '.join(top)} (task motion {np.linalg.norm(Jx @ N[:, k]):.2g} per unit joint speed)")
    mob = kinematics.mobility(robot, rd, q)
    hint = (f"the floating joint {', '.join(sorted(free))} moves freely: fix the base (--base fixed) or close the feet "
            f"on the world" if free else
            "if that motion is meant to be idle (a revolute meant coaxial with a ball, off by CAD rounding), lock one "
            "of its joints (--lock JOINT); else give the task coordinates (--coordinates)")
    return (f"with the motors locked, passive joints still move the task frame: {'; '.join(parts)} (mobility {mob} "
            f"for {robot.n_act} motors and {len(kinematics.idle_dofs(robot))} idle DOFs). {hint[0].upper()}{hint[1:]}")


def lock_joints(root, names, source, result: ImportResult):
    """Turn the named joints into fixed joints (at their zero), with a note."""
    joints = {j.get("name"): j for j in root.findall("joint")}
    for n in names:
        if n not in joints:
            raise DescriptionError(f"{source}: --lock {n!r}: no such joint")
        joints[n].set("type", "fixed")
    if names:
        result.notes.append(f"locked at 0 (now fixed joints): {', '.join(names)}")


def reroot(root, link: str, source, result: ImportResult | None = None):
    """Make `link` the root of the URDF tree `root` (edited in place; extension elements stripped first, as
    `read_tree` does): the joints on the path from the old root are reversed, each keeping its name, type,
    coordinate and limits (the axis turned over: q is the same relative motion), and each link on that
    path takes as its frame the frame of the joint that now carries it, its inertial, visuals, collisions
    and other joints re-expressed there. Every configuration q places the links relative to one another
    as before; what is fixed to the world is `link`'s body instead. Raises DescriptionError naming the
    file for an unknown link or a floating or planar joint on the path."""
    links = {lk.get("name"): lk for lk in root.findall("link")}
    if link not in links:
        raise DescriptionError(f"{source}: --root {link!r}: no such link")
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    path, at = [], link  # the joints from `link` up to the old root
    while at in by_child:
        j = by_child[at]
        if j.get("type") in ("floating", "planar"):
            raise DescriptionError(f"{source}: --root {link!r}: the {j.get('type')} joint {j.get('name')!r} on the way "
                                   f"to the root cannot be reversed")
        path.append(j)
        at = j.find("parent").get("link")
        if len(path) > len(by_child):
            raise DescriptionError(f"{source}: --root {link!r}: the joints form a cycle")
    if not path:
        return
    frames = [origin(j) for j in path]  # O_k: each path joint's origin, from link up
    for k, j in enumerate(path):
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        # the old parent's new frame is this joint's frame at q = 0: what it carried moves by O^-1
        X = frames[k].inverse()
        _reframe(links[parent], X, [jj for jj in root.findall("joint") if jj.find("parent").get("link") == parent
                                    and jj not in path])
        new_origin = pin.SE3.Identity() if k == 0 else frames[k - 1].inverse()
        _set_origin(j, new_origin)
        j.find("parent").set("link", child)
        j.find("child").set("link", parent)
        if j.get("type") != "fixed":
            ax = j.find("axis")
            if ax is None:
                ax = sub(j, "axis", xyz="1 0 0")
            ax.set("xyz", fmt(-np.fromstring(ax.get("xyz", "1 0 0"), sep=" ")))
    if result is not None:
        names = ", ".join(j.get("name") for j in path)
        result.notes.append(f"re-rooted at {link!r}: {len(path)} joints reversed ({names})")


def _reframe(link_el, X, joints):
    """Re-express what a link carries (inertial, visuals, collisions, the `joints` it is the parent of) in
    its new frame, X (SE3) taking placements in the old frame to the new one."""
    for el in link_el.findall("inertial") + link_el.findall("visual") + link_el.findall("collision"):
        _set_origin(el, X * origin(el))
    for j in joints:
        _set_origin(j, X * origin(j))


def _set_origin(el, M):
    o = el.find("origin")
    if o is None:
        o = etree.Element("origin")
        el.insert(0, o)
    o.set("xyz", fmt(M.translation))
    o.set("rpy", fmt(pin.rpy.matrixToRpy(M.rotation)))
