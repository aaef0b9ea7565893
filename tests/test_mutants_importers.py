"""parallel_dyn.importers (common, epr, urdf and import_file) against their mutmut mutants (pyproject.toml
[tool.mutmut]).

The importers checked on a planar five-bar written out by hand (motors at (-a, 0) and (a, 0) about z,
proximal links of length l along -y, distal links meeting at (0, -l - h): its assembly, reach, model size
and Jacobians known in closed form), on hand-built XML whose answer is known (the elements written, the
balls found, the meshes found or copied), on Pinocchio models built joint by joint and against
Pinocchio's own kinematics (a re-rooted tree keeps every relative placement); every message word for
word."""
from __future__ import annotations

import itertools
import os
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from parallel_dyn import closure, kinematics
from parallel_dyn.errors import ClosureError, DescriptionError, InputError
from parallel_dyn.importers import FORMATS, common as C, epr as E, import_file, urdf as U
from parallel_dyn.robot import robot_from_text

A, L, H = 0.1, 0.2, 0.15  # the five-bar: base half-width, proximal length, distal drop
SIZE = np.hypot(2 * A, L + H)  # the diagonal of the box of its joint origins and frames at q = 0


# --- hand-built URDFs ---------------------------------------------------------------------------------

def link(name, mass=0.1, body=""):
    inertial = (f'<inertial><mass value="{mass}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" '
                f'izz="1e-3"/></inertial>' if mass is not None else "")
    return f'<link name="{name}">{inertial}{body}</link>'


def joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis="0 0 1", limit=True):
    """`limit`: True (lower and upper), "ev" (only effort and velocity: no stops), False (no <limit>)."""
    lim = {True: '<limit lower="-3" upper="3" effort="1" velocity="1"/>', "ev": '<limit effort="1" velocity="1"/>',
           False: ""}[limit] if kind != "fixed" else ""
    ax = f'<axis xyz="{axis}"/>' if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><origin xyz="{xyz}" rpy="{rpy}"/><parent link="{parent}"/>'
            f'<child link="{child}"/>{ax}{lim}</joint>')


def fivebar(gap=(0.0, 0.0, 0.0), motors=("motor1", "motor2"), effector="effector", extra="", x2=A, scale=1.0,
            closing=("closing_loop_1", "closing_loop_2"), rpy2="0 0 0", axis1="0 0 1", effector_on="dist1",
            effector_xyz="0 0 0", h=H, plane="0 0 0"):
    """The five-bar's URDF: closing frames `closing` at the distal tips, the second's offset by `gap` and
    turned by `rpy2`; motor 2 at (x2, 0), motor 1 about `axis1`; the distal drop `h`; every length times `scale`; the effector on
    distal 1's tip, or at `effector_xyz` on `effector_on`; the plane turned by the motors' origin rpy `plane`;
    `extra`: more elements."""
    a, l, h, x2 = A * scale, L * scale, h * scale, x2 * scale
    m1, m2 = motors
    c2 = np.array([-a, -h, 0.0]) + gap
    parts = [link("base", 1.0), link("prox1"), link("prox2"), link("dist1"), link("dist2"), link(effector, 0.05),
             link(closing[0], None), link(closing[1], None),
             joint(m1, "revolute", "base", "prox1", f"{-a} 0 0", plane, axis=axis1),
             joint(m2, "revolute", "base", "prox2", f"{x2} 0 0", plane),
             joint("passive1", "revolute", "prox1", "dist1", f"0 {-l} 0"),
             joint("passive2", "revolute", "prox2", "dist2", f"0 {-l} 0"),
             joint("effector_fix", "fixed", effector_on, effector, f"{a} {-h} 0" if effector_on == "dist1" else effector_xyz),
             joint("c1", "fixed", "dist1", closing[0], f"{a} {-h} 0"),
             joint("c2", "fixed", "dist2", closing[1], " ".join(map(repr, map(float, c2))), rpy=rpy2), extra]
    return '<robot name="fivebar">' + "".join(parts) + "</robot>"


@pytest.fixture
def write(tmp_path):
    """write(text, name='robot.urdf') -> the file's Path in tmp_path."""
    def w(text, name="robot.urdf"):
        p = tmp_path / name
        p.write_text(text)
        return p
    return w


def loaded(result, source="x"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robot_from_text(result.urdf_text, source)


def prepared(path, closures=(("c", "closing_loop_1", "closing_loop_2"),), ctype="spherical"):
    """The tree of the URDF file `path` with its motors and closures written ((name, frame1, frame2), ...), as
    an importer hands it to `finish`."""
    root = C.read_tree(Path(path), (), C.ImportResult(""))
    for name, a, b in closures:
        C.add_closure(root, name, ctype, {"frame": a}, {"frame": b})
    for m in ("motor1", "motor2"):
        C.add_transmission(root, m)
    return root


def tips(q, a=A, l=L, h=H, x2=A, gap=(0.0, 0.0)):
    """The two distal tips (x, y) of the five-bar at q = (motor1, passive1, motor2, passive2): its closed form."""
    def rz(t):
        return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    m1, p1, m2, p2 = q
    t1 = np.array([-a, 0]) + rz(m1) @ ([0, -l] + rz(p1) @ [a, -h])
    t2 = np.array([x2, 0]) + rz(m2) @ ([0, -l] + rz(p2) @ (np.array([-a, -h]) + gap))
    return t1, t2


def closed_form_pose(qa, a=A, l=L, h=H):
    """The five-bar at motor angles qa, in closed form: ((x, y, yaw) of the effector, of tip 1 on proximal 1,
    of distal 2's origin): the effector where the circles of radius hypot(a, h) about the elbows meet."""
    b1 = np.array([-a + l * np.sin(qa[0]), -l * np.cos(qa[0])])
    b2 = np.array([a + l * np.sin(qa[1]), -l * np.cos(qa[1])])
    m, d = (b1 + b2) / 2, b2 - b1
    n = np.array([d[1], -d[0]]) / np.linalg.norm(d)  # the normal pointing down
    p = m + np.sqrt(a * a + h * h - d @ d / 4) * n
    yaw1 = np.arctan2(*(p - b1)[::-1]) - np.arctan2(-h, a)
    yaw2 = np.arctan2(*(p - b2)[::-1]) - np.arctan2(-h, -a)
    return np.array([*p, yaw1]), np.array([*b1, qa[0]]), np.array([*b2, yaw2])


def fd_jacobian(f, x0=(0.0, 0.0), eps=1e-6):
    x0 = np.asarray(x0, float)
    return np.array([(f(x0 + eps * e) - f(x0 - eps * e)) / (2 * eps) for e in np.eye(len(x0))]).T


def xml(s):
    return etree.fromstring(s, etree.XMLParser(remove_blank_text=True))


def tostr(el):
    return etree.tostring(el, encoding="unicode")


# --- common: the elements written ----------------------------------------------------------------------

def test_report_lists_the_notes_and_each_result_has_its_own_list():
    r1, r2 = C.ImportResult("t"), C.ImportResult("u")
    r1.notes.append("a")
    assert r2.notes == [] and r1.report() == "- a"
    assert C.ImportResult("", ["kept x", "dropped y"]).report() == "- kept x\n- dropped y"


def test_the_output_may_not_be_an_input(tmp_path):
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    a.write_text("x")
    b.write_text("y")
    os.symlink(a, tmp_path / "link.urdf")
    assert C.check_output(None, [a]) is None
    C.check_output(b, [a])  # another file
    C.check_output(tmp_path / "new.urdf", [a])  # not written yet
    C.check_output(a, [tmp_path / "missing.urdf"])  # an input that is not there
    for out in (a, tmp_path / "link.urdf"):
        with pytest.raises(DescriptionError) as e:
            C.check_output(out, [b, a])
        assert str(e.value) == f"--out {out}: is the input file {a}; write the import to another file"


def test_fmt_writes_floats_as_repr():
    assert C.fmt(1) == "1.0" and C.fmt([1, 2.5, -0.1]) == "1.0 2.5 -0.1" and C.fmt(np.array([1e-17])) == "1e-17"


def test_transmission_and_closure_elements_word_for_word():
    root = etree.Element("robot")
    C.add_transmission(root, "j1")
    C.add_transmission(root, "j2", 2.5, "m")
    C.add_closure(root, "c", "weld", {"frame": "f1"}, {"link": "b", "xyz": "0 1 0"})
    tr = ('<transmission name="{j}_transmission"><type>transmission_interface/SimpleTransmission</type>'
          '<joint name="{j}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>'
          '<actuator name="{m}"><mechanicalReduction>{r}</mechanicalReduction></actuator></transmission>')
    assert tostr(root) == ("<robot>" + tr.format(j="j1", m="j1_motor", r="1.0") + tr.format(j="j2", m="m", r="2.5")
                           + '<loop_closure name="c" type="weld"><link1 frame="f1"/><link2 link="b" xyz="0 1 0"/>'
                           "</loop_closure></robot>")
    assert C.text(etree.fromstring("<a><b/></a>")) == "<a>\n  <b/>\n</a>\n"


def test_strip_extensions_removes_each_extension_element_and_keeps_the_tree():
    root = xml("<robot><link name='a'/><transmission/><loop_closure/><task/><home/><spherical_joint/><frame/>"
               "<armature/><transmission/><joint name='j'/></robot>")
    C.strip_extensions(root)
    assert tostr(root) == '<robot><link name="a"/><joint name="j"/></robot>'


def test_massless_and_origin():
    assert C.massless(xml("<link/>")) and C.massless(xml("<link><inertial/></link>"))
    assert C.massless(xml("<link><inertial><mass/></inertial></link>"))
    assert C.massless(xml("<link><inertial><mass value='1e-6'/></inertial></link>"))
    assert not C.massless(xml("<link><inertial><mass value='1.1e-6'/></inertial></link>"))
    assert C.origin(xml("<joint/>")).isIdentity()
    M = C.origin(xml("<joint><origin xyz='1 2 3'/></joint>"))
    assert M.translation.tolist() == [1, 2, 3] and np.array_equal(M.rotation, np.eye(3))
    M = C.origin(xml("<joint><origin rpy='0.5 0 0'/></joint>"))
    np.testing.assert_allclose(M.rotation, [[1, 0, 0], [0, np.cos(.5), -np.sin(.5)], [0, np.sin(.5), np.cos(.5)]],
                               atol=1e-15)
    assert M.translation.tolist() == [0, 0, 0]
    M = C.origin(xml("<joint><origin xyz='0 0 1' rpy='0 0 1.5'/></joint>"))
    np.testing.assert_allclose(M.rotation @ [1, 0, 0], [np.cos(1.5), np.sin(1.5), 0], atol=1e-15)


def test_length_in_micrometres_below_a_tenth_of_a_millimetre():
    assert C._length(3e-7) == "0.3 um" and C._length(9.99e-5) == "99.9 um" and C._length(1.23456e-5) == "12.3 um"
    assert C._length(1e-4) == "0.1 mm" and C._length(0.0123456) == "12.35 mm"


def test_pivot_takes_the_largest_independent_rows_first():
    A_ = np.array([[1.0, 0, 0], [0, 3.0, 0], [0, 6.0, 0], [0, 0, 2.0]])
    assert C._pivot(A_, 3, [10, 11, 12, 13]) == [12, 13, 10]  # row 11 is row 12 halved
    assert C._pivot(A_, 2, np.array([10, 11, 12, 13])) == [12, 13]
    assert C._pivot(A_, 0, [0, 1, 2, 3]) == [] and C._pivot(np.zeros((0, 3)), 2, []) == []
    # a row below 1e-6 of the largest is dependent, above it is not
    assert C._pivot(np.array([[1.0, 0], [0, 0.9e-6]]), 2, [0, 1]) == [0]
    assert C._pivot(np.array([[1.0, 0], [0, 1.1e-6]]), 2, [0, 1]) == [0, 1]
    assert C._pivot(np.zeros((2, 2)), 2, [0, 1]) == []  # nothing moves: no row


def test_write_anchors_sets_the_second_anchor_of_each_moved_closure():
    root = xml("<robot><loop_closure name='a'><link1 frame='f'/><link2 frame='g'/></loop_closure>"
               "<loop_closure name='b'><link1 frame='f'/><link2 frame='h'/></loop_closure></robot>")
    C.write_anchors(root, [C.MovedAnchor("b", (1, 2, 3), (0.0, 0.5, 0), 1e-7)])
    assert tostr(root) == ('<robot><loop_closure name="a"><link1 frame="f"/><link2 frame="g"/></loop_closure>'
                           '<loop_closure name="b"><link1 frame="f"/><link2 frame="h" xyz="1.0 2.0 3.0" '
                           'rpy="0.0 0.5 0.0"/></loop_closure></robot>')


def test_lock_joints_makes_them_fixed_with_a_note():
    root = xml("<robot><joint name='a' type='revolute'/><joint name='b' type='revolute'/></robot>")
    r = C.ImportResult("")
    C.lock_joints(root, [], "src", r)
    assert r.notes == []
    C.lock_joints(root, ["b", "a"], "src", r)
    assert [j.get("type") for j in root] == ["fixed", "fixed"] and r.notes == ["locked at 0 (now fixed joints): b, a"]
    with pytest.raises(DescriptionError) as e:
        C.lock_joints(root, ["c"], "src", r)
    assert str(e.value) == "src: --lock 'c': no such joint"


def test_set_home_writes_one_dof_joints_balls_and_floating_joints():
    m = pin.Model()
    for k, jm in enumerate([pin.JointModelRZ(), pin.JointModelSpherical(), pin.JointModelFreeFlyer(),
                            pin.JointModelPlanar(), pin.JointModelPX()]):
        m.addJoint(0, jm, pin.SE3.Identity(), f"j{k}")
    q = np.arange(m.nq) + 0.5
    root = xml("<robot><home/><link name='a'/><home/></robot>")
    C._set_home(root, SimpleNamespace(model=m), q)
    home = root.findall("home")
    assert len(home) == 1 and root[0].tag == "link"
    assert [(j.get("name"), j.get("value")) for j in home[0]] == [
        ("j0", "0.5"), ("j1", "1.5 2.5 3.5 4.5"), ("j2", " ".join(repr(x + 0.5) for x in range(5, 12))),
        ("j4", repr(16.5))]


# --- common: reading the tree --------------------------------------------------------------------------

def test_read_tree_refusals_name_the_file(write, tmp_path):
    with pytest.raises(DescriptionError) as e:
        C.read_tree(tmp_path / "none.urdf", (), C.ImportResult(""))
    assert str(e.value) == f"{tmp_path / 'none.urdf'}: no such file"
    bad = write("<robot><link></robot>", "bad.urdf")
    with pytest.raises(etree.XMLSyntaxError) as lx:
        etree.parse(str(bad))
    with pytest.raises(DescriptionError) as e:
        C.read_tree(bad, (), C.ImportResult(""))
    assert str(e.value) == f"{bad}: not well-formed XML: {lx.value}"
    with pytest.raises(DescriptionError) as e:
        C.read_tree(write("<mujoco/>", "m.xml"), (), C.ImportResult(""))
    assert str(e.value) == f"{tmp_path / 'm.xml'}: root element is <mujoco>, expected <robot>"


def test_read_tree_strips_extensions_finds_meshes_and_locks(write, tmp_path):
    (tmp_path / "part.stl").write_text("solid")
    base = link("base", 1.0, visual("package://pkg/part.stl"))
    p = write(f"<robot>\n  {base}{link('b')}{joint('j', 'revolute', 'base', 'b')}<task frame='b'/><loop_closure/></robot>")
    r = C.ImportResult("")
    root = C.read_tree(p, ["j"], r)
    assert [el.tag for el in root] == ["link", "link", "joint"]  # the blank text dropped, extensions stripped
    assert root.find("link/visual/geometry/mesh").get("filename") == str(tmp_path / "part.stl")
    assert root.find("joint").get("type") == "fixed" and r.notes == ["locked at 0 (now fixed joints): j"]


@pytest.mark.parametrize("body,what", [
    ("<joint type='fixed'><parent link='a'/><child link='b'/></joint>", "joint #2: needs a 'name' and a 'type'"),
    ("<joint name='k'><parent link='a'/><child link='b'/></joint>", "<joint name='k'>: needs a 'name' and a 'type'"),
    ("<joint name='k' type='fixed'><child link='b'/></joint>", "<joint name='k'>: no <parent link=...>"),
    ("<joint name='k' type='fixed'><parent/><child link='b'/></joint>", "<joint name='k'>: no <parent link=...>"),
    ("<joint name='k' type='fixed'><parent link='a'/></joint>", "<joint name='k'>: no <child link=...>"),
    ("<joint name='k' type='fixed'><parent link='a'/><child link=''/></joint>", "<joint name='k'>: no <child link=...>"),
])
def test_check_tree_names_the_joint_and_what_it_lacks(body, what):
    root = xml("<robot><link name='a'/><link name='b'/><joint name='j' type='fixed'><parent link='a'/>"
               f"<child link='b'/></joint>{body}</robot>")
    with pytest.raises(DescriptionError) as e:
        C._check_tree(root, Path("src.urdf"))
    assert str(e.value) == f"src.urdf: {what}"


def test_check_tree_refuses_a_tree_deeper_than_the_loader_takes():
    n = 502
    root = xml("<robot>" + "".join(f"<link name='l{k}'/>" for k in range(n)) + "".join(
        f"<joint name='j{k}' type='fixed'><parent link='l{k}'/><child link='l{k + 1}'/></joint>" for k in range(n - 1))
        + "</robot>")
    with pytest.raises(DescriptionError) as e:
        C._check_tree(root, Path("deep.urdf"))
    assert str(e.value).startswith("deep.urdf: the kinematic tree is 501 joints deep (root to link 'l501')")


def test_task_frames_by_name_order_then_by_suffix():
    def choose(links, task=None, coordinates=None, frames=None):
        root = xml("<robot>" + "".join(f"<link name='{n}'/>" for n in links) + "</robot>")
        r = C.ImportResult("")
        out = C.choose_task_frames(root, "src", set(frames or links), task, coordinates, r)
        assert r.notes == [f"task frame(s): {', '.join(out)}"]
        return out
    assert choose(["a", "foot", "tcp", "ee"]) == ["ee"]  # TASK_NAMES order, not the file's
    assert choose(["a", "left/foot", "r_tool"]) == ["r_tool"]  # a suffix after _ / : -
    assert choose(["x-tcp", "y:ee"]) == ["y:ee"] and choose(["effector", "my_effector"]) == ["effector"]
    assert choose(["a", "b"], task=["b", "a"], coordinates=["x", "y"]) == ["b", "a"]
    with pytest.raises(DescriptionError) as e:
        choose(["a", "footx", "myfoot", "foot_1"])
    assert str(e.value) == ("src: no link named effector / end_effector / ee / tool / tcp / foot; give the task frame "
                            "(--task)")
    with pytest.raises(DescriptionError) as e:
        choose(["a"], task=["j"], frames=["a"])
    assert str(e.value) == "src: task frame 'j' is not a link or joint"
    with pytest.raises(DescriptionError) as e:
        choose(["a", "ee"], coordinates=["x", "y"])
    assert str(e.value) == "src: 2 coordinate lists for 1 task frames"
    assert choose(["a"], task=["j"], frames=["a", "j"], coordinates=["x y"]) == ["j"]


# --- common: meshes ------------------------------------------------------------------------------------

def visual(fn, tag="visual"):
    return f'<{tag}><geometry><mesh filename="{fn}"/></geometry></{tag}>'


def test_resolve_meshes_finds_them_beside_the_source_and_drops_the_missing(tmp_path):
    (tmp_path / "a.stl").write_text("solid")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "b.stl").write_text("solid")
    names = [f"package://x/m{k}.stl" for k in range(7)]
    root = xml("<robot><link name='l'>" + visual("package://nowhere/a.stl") + visual("pkg/b.stl", "collision")
               + "<visual><geometry><box size='1 1 1'/></geometry></visual>"
               + "".join(visual(n) for n in names[::-1] + names[:1]) + "</link></robot>")
    r = C.ImportResult("")
    C.resolve_meshes(root, tmp_path, r)
    assert [m.get("filename") for m in root.iter("mesh")] == [str(tmp_path / "a.stl"), str(tmp_path / "pkg" / "b.stl")]
    assert len(root.findall("link/visual")) == 2 and len(root.findall("link/collision")) == 1  # the box kept
    assert r.notes == ["8 visual/collision meshes not found next to the source, dropped: "
                       + ", ".join(names[:6]) + " ..."]
    root = xml("<robot><link name='l'>" + visual("m.stl") + visual("m.stl") + "</link><link name='k'>"
               + visual("package://p/n.stl", "collision") + "</link></robot>")
    r = C.ImportResult("")
    C.resolve_meshes(root, tmp_path, r)
    assert r.notes == ["3 visual/collision meshes not found next to the source, dropped: m.stl, package://p/n.stl"]
    assert root.find("link/visual") is None and root.find("link/collision") is None
    r = C.ImportResult("")
    C.resolve_meshes(xml("<robot><link name='l'/></robot>"), tmp_path, r)
    assert r.notes == []


def test_relative_meshes_relative_inside_the_output_folder_copied_from_outside(tmp_path):
    out_dir, src = tmp_path / "out", tmp_path / "src"
    (out_dir / "meshes").mkdir(parents=True)
    (src / "one").mkdir(parents=True)
    (src / "two").mkdir()
    (src / "three").mkdir()
    inside = out_dir / "meshes" / "in.stl"
    a, b, c = src / "one" / "part.stl", src / "two" / "part.stl", src / "three" / "part.stl"
    for f, body in ((inside, "i"), (a, "a"), (b, "b"), (c, "c")):
        f.write_text(body)
    texture = "<visual><geometry><box size='1 1 1'/></geometry><material name='m'><texture filename='/no/t.png'/>" \
              "</material></visual>"
    text = ("<robot><link name='l'>" + visual("rel/c.stl") + visual(str(inside)) + visual(str(a)) + visual(str(b))
            + visual(str(a)) + visual(str(c)) + "<visual><geometry><mesh/></geometry></visual>" + texture
            + "</link></robot>")
    r = C.ImportResult("")
    got = etree.fromstring(C.relative_meshes(text, out_dir / "robot.urdf", r).encode())
    assert [m.get("filename") for m in got.iter("mesh")] == [
        "rel/c.stl", "meshes/in.stl", "robot_meshes/part.stl", "robot_meshes/part_1.stl", "robot_meshes/part.stl",
        "robot_meshes/part_2.stl", None]
    assert got.find("link/visual/material/texture").get("filename") == "/no/t.png"  # only meshes are rewritten
    for name, body in (("part", "a"), ("part_1", "b"), ("part_2", "c")):
        assert (out_dir / "robot_meshes" / f"{name}.stl").read_text() == body
    assert r.notes == [f"3 mesh file(s) outside {out_dir} copied into {out_dir / 'robot_meshes'} (the loader reads "
                       "no file outside a robot's folder and package roots)"]
    r = C.ImportResult("")
    C.relative_meshes("<robot><link name='l'>" + visual(str(inside)) + "</link></robot>", out_dir / "r.urdf", r)
    assert r.notes == [] and not (out_dir / "r_meshes").exists()


# --- common: finish, on the five-bar -------------------------------------------------------------------

def test_the_five_bar_imports_with_its_closed_form_kinematics(write):
    r = U.import_urdf(write(fivebar()))
    assert r.notes == ["1 closures: closing_loop (closing_loop_1 -> closing_loop_2, axes=xy)",
                       "2 actuated joints ['motor1', 'motor2'] (named like motors)", "task frame(s): effector",
                       "task coordinates chosen for 2 actuators (best conditioned at home): effector: x y"]
    root = xml(r.urdf_text)
    assert [(t.get("frame"), t.get("coordinates"), t.get("name")) for t in root.findall("task")] == [
        ("effector", "x y", None)]
    assert [(j.get("name"), j.get("value")) for j in root.find("home")] == [
        ("motor1", "0.0"), ("passive1", "0.0"), ("motor2", "0.0"), ("passive2", "0.0")]
    robot = loaded(r)
    assert robot.n_act == 2 and robot.nc == 2 and robot.nv == 4
    rd = robot.create_data()
    for qa in ([0.1, -0.05], [-0.2, 0.15]):  # the effector where the two circles of radius hypot(a, h) meet
        q = closure.assemble(robot, rd, np.array([qa[0], 0, qa[1], 0.0]))
        t1, t2 = tips(q[[0, 1, 2, 3]])
        np.testing.assert_allclose(t1, t2, atol=1e-9)
        pin.framesForwardKinematics(robot.model, rd.data, q)
        np.testing.assert_allclose(rd.data.oMf[robot.model.getFrameId("effector")].translation[:2], t1, atol=1e-9)


def test_home_is_the_assembly_when_the_cad_pose_does_not_close(write):
    gap = (0.0, 0.01, 0.0)  # distal 2 a centimetre shorter: the loop closes elsewhere
    r = U.import_urdf(write(fivebar(gap=gap)))
    q = np.array([float(j.get("value")) for j in xml(r.urdf_text).find("home")])
    assert np.abs(q).max() > 1e-3  # moved from the CAD pose...
    t1, t2 = tips(q, gap=gap[:2])
    np.testing.assert_allclose(t1, t2, atol=1e-9)  # ...to a closed loop
    assert not any("CAD tolerance" in n for n in r.notes)


def test_given_coordinates_and_several_task_frames(write):
    r = U.import_urdf(write(fivebar()), task=["effector", "dist2"], coordinates=["x", "yaw"])
    assert [(t.get("frame"), t.get("coordinates"), t.get("name")) for t in xml(r.urdf_text).findall("task")] == [
        ("effector", "x", "effector"), ("dist2", "yaw", "dist2")]
    assert r.notes[-1] == "task frame(s): effector, dist2"
    # chosen: the two largest independent position rows of the closed form's actuated Jacobian (Gram-Schmidt)
    J = fd_jacobian(lambda qa: np.concatenate([closed_form_pose(qa)[0][:2], closed_form_pose(qa)[2][:2]]))
    rows, picked = list(J), []
    for _ in range(2):
        k = int(np.argmax([np.linalg.norm(row) for row in rows]))
        picked.append(k)
        u = rows[k] / np.linalg.norm(rows[k])
        rows = [row - (row @ u) * u for row in rows]
    names = [("effector", "x"), ("effector", "y"), ("dist2", "x"), ("dist2", "y")]
    words = {f: " ".join(c for (ff, c) in names if ff == f and names.index((ff, c)) in picked)
             for f in ("effector", "dist2")}
    r = U.import_urdf(write(fivebar()), task=["effector", "dist2"])
    assert r.notes[-1] == ("task coordinates chosen for 2 actuators (best conditioned at home): "
                           f"effector: {words['effector']}; dist2: {words['dist2']}")


def test_positions_first_then_the_angles_that_add_most(write):
    """A tip on proximal 1 moves along x with motor 1 only; proximal 2 turns about z with motor 2 only:
    x of the tip, then yaw of proximal 2 (the tip's yaw is motor 1 again, what x already spans)."""
    tip = link("tip1") + joint("tip_fix", "fixed", "prox1", "tip1", f"0 {-L} 0")
    r = U.import_urdf(write(fivebar(extra=tip)), task=["tip1", "prox2"])
    assert r.notes[-1] == ("task coordinates chosen for 2 actuators (best conditioned at home): tip1: x; prox2: yaw")
    r = U.import_urdf(write(fivebar(extra=tip)), task=["prox1", "prox2"])
    assert r.notes[-1] == ("task coordinates chosen for 2 actuators (best conditioned at home): prox1: yaw; "
                           "prox2: yaw")
    p = write(fivebar())
    with pytest.raises(DescriptionError) as e:
        U.import_urdf(p, task=["prox1"])
    assert str(e.value) == (f"{p}: no 2 independent task coordinates at home (the task frames move in 1 directions); "
                            "give them (--coordinates)")


# --- epr -----------------------------------------------------------------------------------------------

def epr_files(write, urdf_text=None, yaml_text=None):
    u = write(urdf_text or fivebar(), "robot.urdf")
    y = write(yaml_text if yaml_text is not None else
              "closed_loop: [[closing_loop_1, closing_loop_2]]\ntype: ['3d']\nname_mot: [motor2, motor1]\n",
              "robot.yaml")
    return u, y


def test_epr_five_bar_closed_by_a_ball_with_its_motors_in_name_mot_order(write):
    u, y = epr_files(write)
    r = E.import_epr(u, y)
    assert r.notes == ["2 actuated joints ['motor2', 'motor1']; 1 closures (3d -> spherical)", "task frame(s): effector",
                       "task coordinates chosen for 2 actuators (best conditioned at home): effector: x y"]
    root = xml(r.urdf_text)
    assert [t.find("joint").get("name") for t in root.findall("transmission")] == ["motor2", "motor1"]
    assert [(c.get("name"), c.get("type"), c.find("link1").attrib, c.find("link2").attrib)
            for c in root.findall("loop_closure")] == [
        ("loop1_closing_loop_1_closing_loop_2", "spherical", {"frame": "closing_loop_1"}, {"frame": "closing_loop_2"})]
    assert root.find("spherical_joint") is None
    robot = loaded(r)
    rd = robot.create_data()
    q = closure.assemble(robot, rd, np.array([0.1, 0.0, -0.1, 0.0]))
    t1, t2 = tips(q)
    np.testing.assert_allclose(t1, t2, atol=1e-9)


def test_epr_weld_through_two_coaxial_revolutes_has_an_idle_spin(write):
    """Two revolutes about z at the distal tips welded together: their common spin moves nothing (idle)."""
    extra = (link("lkA", 0.01) + link("lkB", 0.01)
             + joint("jA", "continuous", "dist1", "lkA", f"{A} {-H} 0", limit=False)
             + joint("jB", "revolute", "dist2", "lkB", f"{-A} {-H} 0", limit="ev"))
    u, y = epr_files(write, fivebar(extra=extra),
                     "closed_loop: [[lkA, jB]]\ntype: ['6d']\nname_mot: [motor1, motor2]\n")
    r = E.import_epr(u, y, task=["effector"], coordinates=["x y"])
    robot = loaded(r)
    idle = kinematics.idle_dofs(robot)
    assert len(idle) == 1 and set(idle[0].joints) == {"jA", "jB"}
    assert r.notes == ["2 actuated joints ['motor1', 'motor2']; 1 closures (6d -> weld)",
                       "1 joints without lower/upper limits: unlimited", "task frame(s): effector",
                       f"idle internal DOF (carries no effort; the velocity map leaves it at rest): {idle[0]}"]
    assert xml(r.urdf_text).find("loop_closure").get("type") == "weld"


def test_epr_the_unlimited_joints_are_the_moving_ones_without_a_lower_limit(write):
    extra = (link("t1") + link("t2") + link("t3")
             + joint("free1", "revolute", "prox1", "t1", limit="ev")
             + joint("free2", "prismatic", "prox1", "t2", limit="ev").replace("effort", "upper='1' effort")
             + joint("lim", "prismatic", "prox1", "t3"))
    u, y = epr_files(write, fivebar(extra=extra))
    r = E.import_epr(u, y, task=["effector"], coordinates=["x y"], lock=["free1", "free2", "lim"])
    assert "2 joints without lower/upper limits: unlimited" not in r.notes  # locked: fixed now
    r = E.import_epr(*epr_files(write, fivebar(extra=extra)), task=["effector"], coordinates=["x y"], lock=["lim"])
    assert r.notes[2] == "2 joints without lower/upper limits: unlimited"


@pytest.mark.parametrize("yaml_text,words", [
    ("[1, 2]", "expected a mapping of closed_loop, type, name_mot"),
    ("type: []\nname_mot: []\n", "'closed_loop' must be a list, got None"),
    ("closed_loop: []\ntype: 3d\nname_mot: []\n", "'type' must be a list, got '3d'"),
    ("closed_loop: []\ntype: []\nname_mot: {a: 1}\n", "'name_mot' must be a list, got {'a': 1}"),
    ("closed_loop: [[a, b]]\ntype: [3]\nname_mot: []\n", "type[0] must be a string, got 3"),
    ("closed_loop: []\ntype: []\nname_mot: [m, 2]\n", "name_mot[1] must be a string, got 2"),
    ("closed_loop: [[a, b]]\ntype: []\nname_mot: []\n", "1 closed_loop pairs but 0 types"),
    ("closed_loop: [[a, b], [a]]\ntype: ['3d', '3d']\nname_mot: []\n",
     "closed_loop[1] must be a pair of frame names, got ['a']"),
    ("closed_loop: [[a, 1]]\ntype: ['3d']\nname_mot: []\n", "closed_loop[0] must be a pair of frame names, got ['a', 1]"),
    ("closed_loop: [a]\ntype: ['3d']\nname_mot: []\n", "closed_loop[0] must be a pair of frame names, got 'a'"),
    ("closed_loop: [[a, b, c]]\ntype: ['3d']\nname_mot: []\n",
     "closed_loop[0] must be a pair of frame names, got ['a', 'b', 'c']"),
    ("closed_loop: [[a, b]]\ntype: ['4d']\nname_mot: []\n", "type[0] = '4d' is not one of ['3d', '6d']"),
])
def test_epr_yaml_refusals_word_for_word(write, yaml_text, words):
    u, y = epr_files(write, yaml_text=yaml_text)
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == f"{y}: {words}"


def test_epr_refusals_of_files_frames_and_motors(write, tmp_path):
    u, y = epr_files(write)
    for files, missing in (((tmp_path / "no.urdf", y), tmp_path / "no.urdf"), ((u, tmp_path / "no.yaml"),
                                                                                   tmp_path / "no.yaml")):
        with pytest.raises(DescriptionError) as e:
            E.import_epr(*files)
        assert str(e.value) == f"{missing}: no such file"
    u, y = epr_files(write, yaml_text="closed_loop: []\ntype: []\nname_mot: [motor1, base]\n")
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == f"{y}: name_mot: 'base' is not a joint of {u}"
    u, y = epr_files(write, yaml_text="closed_loop: [[closing_loop_1, c2], [effector, nowhere]]\ntype: ['3d', '6d']\n"
                                      "name_mot: [motor1]\n")
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == f"{y}: closed_loop[1]: 'nowhere' is not a link or joint of {u}"


# find_balls: chains j1 -> j2 -> j3 of revolutes with massless links between them, meeting at j1's origin

def ball_chain(axes=("1 0 0", "0 1 0", "0 0 1"), names=("r0", "r1", "r2"), kinds=("revolute",) * 3, prefix="",
               mid_mass=(None, None), xyz=("0 0.3 0", "0 0 0", "0 0 0"), rpy=("0 0 0",) * 3, mid_body=("", "")):
    p = prefix
    return (link(f"{p}m1", mid_mass[0], mid_body[0]) + link(f"{p}m2", mid_mass[1], mid_body[1]) + link(f"{p}end")
            + joint(names[0], kinds[0], "base", f"{p}m1", xyz[0], rpy[0], axes[0])
            + joint(names[1], kinds[1], f"{p}m1", f"{p}m2", xyz[1], rpy[1], axes[1])
            + joint(names[2], kinds[2], f"{p}m2", f"{p}end", xyz[2], rpy[2], axes[2]))


def balls(body, excluded=()):
    return E.find_balls(xml(f"<robot>{link('base', 1.0)}{body}</robot>"), excluded)


def test_find_balls_takes_three_revolutes_through_one_point():
    assert balls(ball_chain()) == [("r0", "r1", "r2")]
    assert balls(ball_chain(kinds=("continuous", "continuous", "continuous"))) == [("r0", "r1", "r2")]
    assert balls(ball_chain(mid_mass=(1e-6, 1e-9))) == [("r0", "r1", "r2")]  # dummy masses
    # the axes turned by the joints' origins: x, then y about z by 90 deg is -x: not independent
    assert balls(ball_chain(axes=("1 0 0", "0 1 0", "0 0 1"), rpy=("0 0 0", "0 0 1.5707963267948966", "0 0 0"))) == []
    assert balls(ball_chain(axes=("1 0 0", "0 2 0", "1 0 0.0"))) == []  # x, y, x
    assert balls(ball_chain(axes=("1 0 0", "0 2 0", "0 0 5"))) == [("r0", "r1", "r2")]  # lengths do not matter
    assert balls(ball_chain(axes=("1 0 0", "0 1 0", "1 0 0.002"))) == [("r0", "r1", "r2")]  # det 2e-3
    assert balls(ball_chain(axes=("1 0 0", "0 1 0", "1 0 0.0009"))) == []  # det below 1e-3
    assert balls(ball_chain(), excluded={"r1"}) == []  # a motor among them


def test_find_balls_default_axis_is_x_and_axes_missing_count_as_x():
    body = ball_chain(axes=("0 0 1", "0 1 0", "X")).replace('<axis xyz="X"/>', "")
    assert balls(body) == [("r0", "r1", "r2")]  # z, y, then x (no <axis>)
    body = ball_chain(axes=("0 0 1", "0 1 0", "Y")).replace('<axis xyz="Y"/>', "<axis/>")
    assert balls(body) == [("r0", "r1", "r2")]


@pytest.mark.parametrize("edit", [
    dict(mid_mass=(0.1, None)), dict(mid_mass=(None, 0.01)),  # a link with mass between them
    dict(kinds=("revolute", "prismatic", "revolute")), dict(kinds=("revolute", "revolute", "fixed")),
    dict(kinds=("prismatic", "revolute", "revolute")),
    dict(xyz=("0 0.3 0", "0 0 1e-8", "0 0 0")), dict(xyz=("0 0.3 0", "0 0 0", "2e-9 0 0")),  # off the point
    dict(mid_body=(visual("a.stl"), "")), dict(mid_body=("", visual("a.stl"))),  # a visible link
])
def test_find_balls_refuses_chains_that_are_not_balls(edit):
    assert balls(ball_chain(**edit)) == []


def test_find_balls_each_joint_in_one_ball_and_a_link_with_two_children_not_a_ball():
    chain4 = ball_chain() + link("m3", None) + joint("r3", "revolute", "end", "m3", axis="1 0 0")
    # r0 r1 r2 is a ball; r1 r2 r3 would need 'end' massless
    assert balls(chain4.replace('<link name="end"><inertial><mass value="0.1"/>', '<link name="end"><inertial>'
                                '<mass value="0.1"/>')) == [("r0", "r1", "r2")]
    two = ball_chain() + link("side") + joint("s", "revolute", "m1", "side")
    assert balls(two) == []
    assert balls(ball_chain() + ball_chain(names=("b0", "b1", "b2"), prefix="p")) == [("r0", "r1", "r2"),
                                                                                        ("b0", "b1", "b2")]
    # m1 -> m2 -> end -> e2 -> e3 with massless end: r0 r1 r2 found first, r2 is then used
    chain = (ball_chain(mid_mass=(None, None)).replace('<link name="end"><inertial><mass value="0.1"/><inertia '
                                                       'ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>'
                                                       '</inertial></link>', '<link name="end"/>')
             + link("e2", None) + link("e3") + joint("r3", "revolute", "end", "e2", axis="1 0 0")
             + joint("r4", "revolute", "e2", "e3", axis="0 1 0"))
    assert balls(chain) == [("r0", "r1", "r2")]


def test_epr_writes_the_balls_it_finds_and_can_leave_them(write):
    chain = ball_chain(names=("b0", "b1", "b2")).replace('name="base"', 'name="dist1"', 1)
    u, y = epr_files(write, fivebar(extra=chain))
    r = E.import_epr(u, y, coordinates=["x y"])
    assert [(s.get("name"), s.get("joints")) for s in xml(r.urdf_text).findall("spherical_joint")] == [
        ("ball_b0", "b0 b1 b2")]
    assert r.notes[1] == "1 three-revolute chains with massless links written as ball joints: b0 b1 b2"
    r = E.import_epr(u, y, coordinates=["x y"], spherical=False)
    assert xml(r.urdf_text).find("spherical_joint") is None and not any("ball" in n for n in r.notes)


# --- urdf ----------------------------------------------------------------------------------------------

def test_closure_types_and_their_refusal():
    assert [U._closure_type(k, "p", "s") for k in ("ball", "spherical", "revolute", "weld")] == [
        ("spherical", ""), ("spherical", ""), ("revolute", ""), ("weld", "")]
    assert U._closure_type("axes=zx", "p", "s") == ("masked_point", "xz")
    assert U._closure_type("axes=y", "p", "s") == ("masked_point", "y")
    assert U._closure_type("axes=zyx", "p", "s") == ("spherical", "")
    for bad in ("axes=", "axes=xx", "axes=xw", "hinge", "Axes=x", "axes=xyzx"):
        with pytest.raises(DescriptionError) as e:
            U._closure_type(bad, "p", "F:G")
        assert str(e.value) == (f"p: --closure 'F:G': type {bad!r} is not ball, revolute, weld or axes=AXES "
                                "(some of x y z, e.g. axes=xz)")


def test_closing_pairs_and_given_closures():
    frames = {"closing_a_1", "closing_a_2", "closing_b_2", "closing_b_1", "f", "g", "closing_c", "xclosing_d_1",
              "xclosing_d_2", "closing_e_3"}
    assert U._closures("p", frames, []) == {"closing_a": ("closing_a_1", "closing_a_2", "axes=xy"),
                                            "closing_b": ("closing_b_1", "closing_b_2", "axes=xy"),
                                            "xclosing_d": ("xclosing_d_1", "xclosing_d_2", "axes=xy")}
    got = U._closures("p", frames, ["f:g", "closing_b_2:closing_b_1:weld", "g:f:axes=z"])
    assert got["closing_b"] == ("closing_b_2", "closing_b_1", "weld") and got["f__g"] == ("g", "f", "axes=z")
    assert list(got) == ["closing_a", "closing_b", "xclosing_d", "f__g"]
    assert U._closures("p", {"f", "g"}, ["f:g"]) == {"f__g": ("f", "g", "ball")}
    for frames_, given, words in [
            ({"closing_a_1"}, [], "closing frame 'closing_a_1' has no partner 'closing_a_2' (a closing_<name>_1 / "
                                  "closing_<name>_2 pair closes one loop)"),
            ({"closing_a_2"}, [], "closing frame 'closing_a_2' has no partner 'closing_a_1' (a closing_<name>_1 / "
                                  "closing_<name>_2 pair closes one loop)"),
            ({"f", "g"}, ["f"], "--closure 'f': give FRAME1:FRAME2[:TYPE]"),
            ({"f", "g"}, ["f:g:ball:x"], "--closure 'f:g:ball:x': give FRAME1:FRAME2[:TYPE]"),
            ({"f", "g"}, ["f::ball"], "--closure 'f::ball': give FRAME1:FRAME2[:TYPE]"),
            ({"f", "g"}, ["f:g:"], "--closure 'f:g:': give FRAME1:FRAME2[:TYPE]"),
            ({"f", "g"}, ["f:h"], "--closure 'f:h': no link or joint named 'h'"),
            ({"f", "g"}, ["h:g"], "--closure 'h:g': no link or joint named 'h'"),
            ({"f", "g"}, ["f:g:axes=w"], "--closure 'f:g:axes=w': type 'axes=w' is not ball, revolute, weld or "
                                         "axes=AXES (some of x y z, e.g. axes=xz)")]:
        with pytest.raises(DescriptionError) as e:
            U._closures("p", frames_, given)
        assert str(e.value) == f"p: {words}"


@pytest.mark.parametrize("name,motor", [
    ("motor1", True), ("Left_MOTOR", True), ("mot_knee", True), ("mot1", True), ("knee_mot", True), ("mot", True),
    ("robot1/mot_knee", True), ("m1", True), ("left_m12", True), ("a:m3", True), ("hip_actuator", True),
    ("servo2", True), ("drive_left", True), ("remote", False), ("mota", False), ("m1x", False), ("arm1", False),
    ("km1", False), ("smot_", False), ("passive", False)])
def test_motor_names(name, motor):
    assert bool(U.MOTOR_NAME.search(name)) is motor


def tree_root(joints):
    """<robot> with links l0.. and the joints (name, type, parent, child)."""
    links = sorted({p for _, _, p, _ in joints} | {c for _, _, _, c in joints})
    return xml("<robot>" + "".join(f"<link name='{n}'/>" for n in links) + "".join(
        f"<joint name='{n}' type='{t}'><parent link='{p}'/><child link='{c}'/></joint>" for n, t, p, c in joints)
        + "</robot>")


def test_actuated_given_named_or_refused_with_the_joints_on_the_base():
    js = [("m_fix", "fixed", "base", "plate"), ("a", "revolute", "plate", "l1"), ("b", "prismatic", "base", "l2"),
          ("c", "continuous", "l1", "l3"), ("fx", "fixed", "l1", "l4"), ("fl", "floating", "base", "l5")]
    root = tree_root(js)
    joints = {n: t for n, t, _, _ in js}
    assert U._actuated("p", joints, ["c", "a"], root) == ["c", "a"]
    with pytest.raises(DescriptionError) as e:
        U._actuated("p", joints, None, root)
    assert str(e.value) == ("p: no joint is named like a motor; give --actuated J1,J2,... among the moving joints "
                            "a, b, c (on the base: a,b)")
    with pytest.raises(DescriptionError) as e:
        U._actuated("p", joints, ["a", "zz"], root)
    assert str(e.value) == "p: --actuated 'zz': no such joint; the moving joints are a, b, c"
    for j in ("fx", "fl"):
        with pytest.raises(DescriptionError) as e:
            U._actuated("p", joints, [j], root)
        assert str(e.value) == f"p: --actuated {j!r}: a {joints[j]} joint cannot be actuated"
    js2 = [("x", "revolute", "l1", "l2"), ("motor_y", "fixed", "l2", "l3"), ("servo", "revolute", "l2", "l4"),
           ("m2", "prismatic", "l0", "l1")]
    assert U._actuated("p", {n: t for n, t, _, _ in js2}, None, tree_root(js2)) == ["servo", "m2"]
    js3 = [("x", "revolute", "l1", "l2")]
    with pytest.raises(DescriptionError) as e:
        U._actuated("p", {"x": "revolute"}, [], tree_root(js3 + [("y", "fixed", "l0", "l1")]))
    assert str(e.value) == ("p: no joint is named like a motor; give --actuated J1,J2,... among the moving joints x "
                            "(on the base: x)")
    with pytest.raises(DescriptionError) as e:
        U._actuated("p", {"x": "revolute"}, None, tree_root([("x", "revolute", "l1", "l2"), ("y", "revolute", "l0",
                                                                                             "l1")]))
    assert str(e.value) == "p: no joint is named like a motor; give --actuated J1,J2,... among the moving joints x"


def test_unlimited_reads_continuous_as_revolute_without_stops():
    root = xml("<robot><joint name='c1' type='continuous'/>"
               "<joint name='c2' type='continuous'><limit lower='-1' upper='1' effort='3' velocity='4'/></joint>"
               "<joint name='r1' type='revolute'><limit effort='1' velocity='1'/></joint>"
               "<joint name='r2' type='revolute'><limit lower='0' effort='1' velocity='1'/></joint>"
               "<joint name='r3' type='revolute'><limit upper='0' effort='1' velocity='1'/></joint>"
               "<joint name='p1' type='prismatic'/><joint name='f' type='fixed'/></robot>")
    r = C.ImportResult("")
    U._unlimited(root, r)
    assert [j.get("type") for j in root] == ["revolute"] * 5 + ["prismatic", "fixed"]
    assert [dict(j.find("limit").attrib) for j in root[:2]] == [{"effort": "0", "velocity": "0"},
                                                               {"effort": "3", "velocity": "4"}]
    assert r.notes == ["2 continuous joints read as revolute joints without stops: c1, c2",
                       "2 joints without lower/upper limits: unlimited (r1, p1)"]
    r = C.ImportResult("")
    U._unlimited(xml("<robot/>"), r)
    assert r.notes == []


def test_import_urdf_writes_the_given_closures_and_motors(write):
    p = write(fivebar(motors=("a1", "a2"), closing=("cl_1", "cl_2")))
    r = U.import_urdf(p, actuated=["a2", "a1"], closures=["cl_1:cl_2:axes=yx"], coordinates=["y x"])
    root = xml(r.urdf_text)
    assert [(c.get("name"), c.get("type"), c.get("axes")) for c in root.findall("loop_closure")] == [
        ("cl_1__cl_2", "masked_point", "xy")]
    assert [t.find("joint").get("name") for t in root.findall("transmission")] == ["a2", "a1"]
    assert r.notes == ["1 closures: cl_1__cl_2 (cl_1 -> cl_2, axes=yx)", "2 actuated joints ['a2', 'a1']",
                       "task frame(s): effector"]
    r = U.import_urdf(p, actuated=["a1", "a2"], closures=["cl_1:cl_2"], coordinates=["x y"])
    assert [(c.get("type"), c.get("axes")) for c in xml(r.urdf_text).findall("loop_closure")] == [("spherical", None)]


# --- import_file ---------------------------------------------------------------------------------------

@pytest.fixture
def calls(monkeypatch):
    """The importers import_file dispatches to, replaced by recorders: [(format, args, kwargs)]."""
    import parallel_dyn.importers as I
    seen = []
    for name in ("epr", "mjcf", "urdf"):
        monkeypatch.setattr(I, f"import_{name}", lambda *a, _n=name, **k: seen.append((_n, a, k)) or _n)
    return seen


def test_import_file_dispatches_with_each_format_s_options(calls, tmp_path):
    out = tmp_path / "out.urdf"
    assert import_file("epr", ["r.urdf", "r.yaml"], out=out, task=["t"], coordinates=["x y"], lock=None) == "epr"
    assert import_file("mjcf", ["m.xml"], out=out, task=["t"], coordinates=["y"], base="floating", lock=("j",),
                       actuated=["a"], cad_tolerance=1e-5) == "mjcf"
    assert import_file("urdf", ["r.urdf"], out=out, actuated=["a"], closures=None, task=["t"], coordinates=["x"],
                       lock=None, cad_tolerance=2e-6, root_link="base") == "urdf"
    assert import_file("urdf", ["r.urdf"]) == "urdf"
    assert calls == [
        ("epr", ("r.urdf", "r.yaml"), dict(out=out, task=["t"], coordinates=["x y"], lock=())),
        ("mjcf", ("m.xml",), dict(out=out, task=["t"], coordinates=["y"], base="floating", lock=("j",), actuated=["a"],
                                  cad_tolerance=1e-5)),
        ("urdf", ("r.urdf",), dict(out=out, actuated=["a"], closures=(), task=["t"], coordinates=["x"], lock=(),
                                   cad_tolerance=2e-6, root_link="base")),
        ("urdf", ("r.urdf",), dict(out=None, actuated=None, closures=(), task=None, coordinates=None, lock=(),
                                   cad_tolerance=None, root_link=None))]
    import_file("mjcf", ["m.xml"])
    assert calls[-1] == ("mjcf", ("m.xml",), dict(out=None, task=None, coordinates=None, base="fixed", lock=(),
                                                  actuated=None, cad_tolerance=None))


@pytest.mark.parametrize("args,words", [
    (("sdf", ["a"]), "unknown import format 'sdf'; use 'epr', 'mjcf', 'urdf'"),
    (("epr", ["a.urdf"]), "import epr: give ROBOT.urdf ROBOT.yaml, got 1 file(s)"),
    (("urdf", ["a", "b"]), "import urdf: give ROBOT.urdf, got 2 file(s)"),
    (("mjcf", []), "import mjcf: give MODEL.xml, got 0 file(s)"),
    (("urdf", ["a"], dict(coordinates=["x", " "])), "--coordinates #2: ' ' names no task coordinate; give them, e.g. "
                                                    "'x y z'"),
    (("urdf", ["a"], dict(coordinates=[3])), "--coordinates #1: 3 names no task coordinate; give them, e.g. 'x y z'"),
    (("epr", ["a", "b"], dict(root_link="l")), "import epr: --root is for urdf (a URDF tree to re-root)"),
    (("mjcf", ["a"], dict(root_link="l")), "import mjcf: --root is for urdf (a URDF tree to re-root)"),
])
def test_import_file_refusals_word_for_word(calls, args, words):
    with pytest.raises(InputError) as e:
        import_file(*args[:2], **(args[2] if len(args) > 2 else {}))
    assert str(e.value) == words and calls == []
    assert FORMATS == dict(epr="ROBOT.urdf ROBOT.yaml", mjcf="MODEL.xml", urdf="ROBOT.urdf")


def test_import_file_refuses_to_overwrite_its_input(calls, tmp_path):
    f = tmp_path / "r.urdf"
    f.write_text("x")
    with pytest.raises(DescriptionError) as e:
        import_file("urdf", [str(f)], out=f)
    assert str(e.value) == f"--out {f}: is the input file {f}; write the import to another file" and calls == []


# --- common: CAD gaps ----------------------------------------------------------------------------------

def anchor(result, name="closing_loop"):
    """(xyz, rpy) written on the <link2> of closure `name`, or None."""
    el = next(c for c in xml(result.urdf_text).findall("loop_closure") if c.get("name") == name).find("link2")
    return None if el.get("xyz") is None else (np.fromstring(el.get("xyz"), sep=" "), np.fromstring(el.get("rpy"),
                                                                                                      sep=" "))


def closed_at_home(result):
    robot = loaded(result)
    return np.linalg.norm(closure.residual(robot, robot.create_data(), robot.q_home))


def moved_note(gap, kind="masked_point", tol="1 um", where="at home", name="closing_loop"):
    return (f"CAD tolerance {tol}: loop {name!r} ({kind}) open by {gap} {where}, closed by moving its anchor on "
            f"'closing_loop_2' by that much")


@pytest.mark.parametrize("gap,kind,note,xyz,rpy", [
    ((0, 3e-7, 0), "axes=xy", "0.3 um", (0, -3e-7, 0), "0 0 0"),  # within the tolerance: the whole point
    ((0, 3e-7, 9e-7), "axes=xy", "0.949 um", (0, -3e-7, -9e-7), "0 0 0"),
    ((3e-7, 0, 5e-6), "axes=xy", "0.3 um", (-3e-7, 0, 0), "0 0 0"),  # beyond: along its axes only
    ((3e-7, 4e-7, 0), "ball", "0.5 um", (-3e-7, -4e-7, 0), "0 0 0"),
    ((0, 0, 0), "revolute", "0.5 um", (0, 0, 0), "5e-6 0 0"),  # 0.1 m (axis_length) x 5e-6 rad
    ((0, 6e-7, 0), "revolute", "0.6 um", (0, -6e-7, 0), "0 0 0"),
])
def test_a_gap_within_the_cad_tolerance_is_closed_by_moving_the_second_anchor(write, gap, kind, note, xyz, rpy):
    closures = [] if kind == "axes=xy" else [f"closing_loop_1:closing_loop_2:{kind}"]
    r = U.import_urdf(write(fivebar(gap=gap, rpy2=rpy)), closures=closures)
    ctype = {"axes=xy": "masked_point", "ball": "spherical"}.get(kind, kind)
    assert moved_note(note, ctype) in r.notes
    got_xyz, got_rpy = anchor(r)
    np.testing.assert_allclose(got_xyz, xyz, atol=1e-12)
    np.testing.assert_allclose(got_rpy, -np.fromstring(rpy, sep=" "), atol=1e-12)
    assert closed_at_home(r) < 1e-12


def test_a_weld_gap_counts_its_angle_times_the_model_size(write):
    r = U.import_urdf(write(fivebar(rpy2="0 0 1e-6")), closures=["closing_loop_1:closing_loop_2:weld"],
                      coordinates=["x y"])
    assert moved_note(f"{SIZE * 1e-6 * 1e6:.3g} um", "weld") in r.notes
    xyz_, rpy_ = anchor(r)
    np.testing.assert_allclose(xyz_, 0, atol=1e-12)
    np.testing.assert_allclose(rpy_, [0, 0, -1e-6], atol=1e-12)
    assert closed_at_home(r) < 1e-12
    # a weld holds the relative turn the planar five-bar needs: one DOF left for two motors
    assert ("warning: mobility 1 for 2 motors: the closures hold motions the motors drive, the motors would fight "
            "each other. Check the closure types") in r.notes


def test_the_cad_tolerance_grows_with_a_model_beyond_a_metre(write):
    r = U.import_urdf(write(fivebar(scale=3.0, gap=(0, 1.1e-6, 0))))
    tol = 1e-6 * 3 * SIZE
    assert r.notes[3] == moved_note("1.1 um", tol=f"{tol * 1e6:.3g} um")
    robot = loaded(r)
    rd = robot.create_data()
    assert C._model_size(robot, rd, robot.q_home) == pytest.approx(3 * SIZE, rel=1e-12)
    assert C.cad_tolerance(robot, rd, robot.q_home) == pytest.approx(tol, rel=1e-12)
    assert C.cad_tolerance(robot, rd, robot.q_home, 5e-4) == 5e-4
    small = loaded(U.import_urdf(write(fivebar())))
    assert C.cad_tolerance(small, small.create_data(), small.q_home) == 1e-6  # SIZE < 1 m: the floor
    # a larger tolerance given closes a wider gap, a smaller one refuses it
    r = U.import_urdf(write(fivebar(gap=(0, 2e-5, 0))), cad_tolerance=3e-5)
    assert moved_note("20 um", tol="30 um") in r.notes


def test_a_loop_that_cannot_close_within_the_tolerance_names_its_best_gap(write):
    """A ball whose second frame is 1 mm off the five-bar's plane: no planar motion closes that."""
    p = write(fivebar(gap=(0, 0, 1e-3)))
    with pytest.raises(DescriptionError) as e:
        U.import_urdf(p, closures=["closing_loop_1:closing_loop_2:ball"])
    assert str(e.value) == (f"{p}: 1 of 1 loops cannot close, open beyond the CAD tolerance (1 um) at the best "
                            "assembly with every joint free: 'closing_loop' (spherical) open by 1 mm. Check those "
                            "loops' frames and closure types")


def test_a_loop_closed_at_the_best_assembly(write):
    """0.5 um off the plane and distal 2 a centimetre short: closed in the plane away from the CAD pose, the
    0.5 um across it moved."""
    r = U.import_urdf(write(fivebar(gap=(0, 0.01, 5e-7))), closures=["closing_loop_1:closing_loop_2:ball"])
    assert moved_note("0.5 um", "spherical", where="at the best assembly") in r.notes
    assert closed_at_home(r) < 1e-10
    np.testing.assert_allclose(anchor(r)[0][2], -5e-7, atol=1e-12)


# --- common: what cannot be imported, and why -----------------------------------------------------------

def test_a_free_passive_joint_that_moves_the_task_is_named(write):
    """A wrist on distal 1 carrying the effector 1 m off its axis: with the motors locked it moves the
    effector by (1 m/s, 1 rad/s) per rad/s, norm sqrt 2."""
    wrist = link("wl") + joint("wrist", "revolute", "dist1", "wl", f"{A} {-H} 0")
    p = write(fivebar(extra=wrist, effector_on="wl", effector_xyz="1 0 0"))
    with pytest.raises(DescriptionError) as e:
        U.import_urdf(p)
    assert str(e.value) == (f"{p}: with the motors locked, passive joints still move the task frame: joints wrist (task "
                            f"motion {np.sqrt(2):.2g} per unit joint speed) (mobility 3 for 2 motors and 0 idle DOFs). "
                            "If that motion is meant to be idle (a revolute meant coaxial with a ball, off by CAD "
                            "rounding), lock one of its joints (--lock JOINT); else give the task coordinates "
                            "(--coordinates)")
    assert U.import_urdf(p, lock=["wrist"]).notes[-1].endswith("effector: x y")  # locked, it imports


def test_a_mechanism_locked_by_cad_rounding_is_warned(write):
    """A ball closing the planar five-bar: its z row is zero (three rows, rank 2) until motor 1's axis tilts by
    1e-7 rad: then the z row's singular value is about 1e-8 m, above round-off, below the CAD tolerance."""
    r = U.import_urdf(write(fivebar(axis1="1e-7 0 1")), closures=["closing_loop_1:closing_loop_2:ball"],
                      coordinates=["x y"])
    assert r.notes[3] == ("warning: the mechanism is locked by CAD rounding: mobility 1 at round-off, 2 within the CAD "
                          "tolerance; rows of its closures are redundant in the geometry as designed (axes meant to "
                          "meet). Close those loops on fewer rows (a masked point: --closure F1:F2:axes=xy in a URDF "
                          "import)")
    robot = loaded(r)
    rd = robot.create_data()
    assert C.rounding_lock(robot, rd, robot.q_home, 1e-6) == (1, 2)
    assert C.rounding_lock(robot, rd, robot.q_home, 1e-9) == (1, 1)  # a tolerance below that row: locked
    r = U.import_urdf(write(fivebar()), closures=["closing_loop_1:closing_loop_2:ball"])  # axes exactly parallel
    assert not any(n.startswith("warning") for n in r.notes)
    robot = loaded(r)
    assert C.rounding_lock(robot, robot.create_data(), robot.q_home, 1e-6) == (2, 2)


def test_rounding_lock_of_a_robot_without_closures_is_its_dof_count():
    text = ("<robot name='arm'>" + link("base", 1.0) + link("a") + link("effector")
            + joint("motor1", "revolute", "base", "a") + joint("motor2", "revolute", "a", "effector", "0.3 0 0")
            + "<transmission name='t1'><joint name='motor1'/></transmission>"
              "<transmission name='t2'><joint name='motor2'/></transmission>"
              "<task frame='effector' coordinates='x y'/></robot>")
    robot = robot_from_text(text, "arm")
    assert robot.nc == 0 and C.rounding_lock(robot, robot.create_data(), robot.q_home, 1e-6) == (2, 2)
    np.testing.assert_array_equal(C.motions(robot, robot.create_data(), robot.q_home), np.eye(2))


def test_motions_are_an_orthonormal_basis_of_the_closed_loop_velocities(write):
    robot = loaded(U.import_urdf(write(fivebar())))
    rd = robot.create_data()
    N = C.motions(robot, rd, robot.q_home)
    _, Jc = closure.residual_and_jacobian(robot, rd, robot.q_home)
    assert N.shape == (4, 2)
    np.testing.assert_allclose(N.T @ N, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(Jc @ N, 0, atol=1e-12)


def test_underactuated_means_tendons_or_springs_on_the_free_dofs_without_a_floating_one(monkeypatch):
    m = pin.Model()
    m.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "hinge")
    m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "float")

    def robot(tendon, free, stiffness):
        monkeypatch.setattr(kinematics, "unactuated_dofs", lambda r: free)
        return C.underactuated(SimpleNamespace(model=m, tendon_actuated=tendon,
                                               springs=(None, None, np.array(stiffness, float))))
    assert robot(True, (), []) and robot(True, ("hinge",), [0.0]) and robot(False, ("hinge",), [0.0, 2.0])
    assert not robot(False, ("hinge",), [0.0]) and not robot(False, (), [3.0]) and not robot(True, ("float",), [])
    assert not robot(False, ("hinge", "float"), [1.0])


def test_lone_loops_name_the_loops_that_cannot_close_alone(write):
    """A weld whose second frame is rolled 0.3 rad out of the five-bar's plane: the points meet, the frames
    cannot (0.3 rad); a ball 1 mm off the plane: 1 mm."""
    u, y = epr_files(write, fivebar(rpy2="0.3 0 0"), "closed_loop: [[closing_loop_1, closing_loop_2]]\n"
                                                     "type: ['6d']\nname_mot: [motor1, motor2]\n")
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    head, mm, tail = str(e.value).partition(" mm / ")
    assert head.startswith(f"{u}: cannot assemble the imported robot from q = 0: 1 of 1 loops cannot close even "
                           "alone, with every joint free (from q = 0 and 6 seeded starts): 'loop1_closing_loop_1_"
                           "closing_loop_2' (weld: its frames stay ")
    assert float(head.rsplit(" ", 1)[1]) < 1e-6  # mm: the points meet
    assert tail == ("0.3 rad apart; its anchor points alone do meet). The geometry as published does not close there: "
                    "check those loops' joint axes and offsets")
    u, y = epr_files(write, fivebar(gap=(0, 0, 1e-3)))
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == (f"{u}: cannot assemble the imported robot from q = 0: 1 of 1 loops cannot close even alone, "
                            "with every joint free (from q = 0 and 6 seeded starts): 'loop1_closing_loop_1_closing_loop_2' "
                            "(spherical: its frames stay 1 mm apart). The geometry as published does not close there: "
                            "check those loops' joint axes and offsets")


def test_loops_that_close_alone_but_not_together_keep_the_solver_s_words(write):
    """Tip 1 on a base point that tip 2 cannot reach: each loop closes alone, the two do not."""
    post = link("post", None) + joint("post_fix", "fixed", "base", "post", "-0.45 -0.1 0")
    u, y = epr_files(write, fivebar(extra=post), "closed_loop: [[closing_loop_1, closing_loop_2], [closing_loop_1, "
                                                 "post]]\ntype: ['3d', '3d']\nname_mot: [motor1, motor2]\n")
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    root = prepared(u, [(f"loop{k + 1}_{a}_{b}", a, b) for k, (a, b) in
                        enumerate((("closing_loop_1", "closing_loop_2"), ("closing_loop_1", "post")))])
    probe = C._probe(root, str(u), ["effector"])
    with pytest.raises(ClosureError) as solver:
        closure.assemble(probe, probe.create_data(), probe.q_home)
    assert str(e.value) == f"{u}: cannot assemble the imported robot from q = 0: {solver.value}"


# --- common: re-rooting --------------------------------------------------------------------------------

def reroot_tree():
    inertial = ('<inertial><origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/><mass value="2"/>'
                '<inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0.02" izz="0.3"/></inertial>')
    shape = '<{0}><origin xyz="0 0.1 0" rpy="0 0 0.5"/><geometry><box size="1 1 1"/></geometry></{0}>'
    return ("<robot name='t'>" + link("base", 1.0) + link("a", 0.5, shape.format("visual") + shape.format("collision"))
            + link("c", 0.25)
            + f"<link name='b'>{inertial}{shape.format('visual')}{shape.format('collision')}</link>" + link("d", 0.3)
            + joint("j1", "revolute", "base", "a", "1 0 0", "0 0 0.3", axis="0 0 1")
            + joint("js", "fixed", "a", "c", "0 0 1", "0.2 0 0")
            + joint("j2", "prismatic", "a", "b", "0 0.5 0", "0.1 0.2 0", axis="1 0 0").replace('<axis xyz="1 0 0"/>', "")
            + joint("j3", "revolute", "b", "d", "0 0 0.4", axis="0 1 0")
            + joint("jf", "fixed", "c", "e", "0.1 0 0") + link("e", 0.1) + "</robot>")


def test_reroot_keeps_every_relative_placement_and_the_mass_distribution():
    root = xml(reroot_tree())
    r = C.ImportResult("")
    C.reroot(root, "b", "t.urdf", r)
    assert r.notes == ["re-rooted at 'b': 2 joints reversed (j2, j1)"]
    j2 = next(j for j in root.findall("joint") if j.get("name") == "j2")
    assert (j2.find("parent").get("link"), j2.find("child").get("link"), j2.find("axis").get("xyz")) == ("b", "a",
                                                                                                        "-1.0 -0.0 -0.0")
    models = [pin.buildModelFromXML(reroot_tree()), pin.buildModelFromXML(C.text(root))]
    # the links on the path take the frame of the joint that now carries them: base that of j1, a that of j2
    O1, O2 = (C.origin(xml(joint(n, "fixed", "x", "y", xyz, rpy))) for n, xyz, rpy in
              (("j1", "1 0 0", "0 0 0.3"), ("j2", "0 0.5 0", "0.1 0.2 0")))
    new_frame = [{"base": O1, "a": O2}, {}]
    rng = np.random.default_rng(1)
    for _ in range(3):
        qn = dict(zip(["j1", "j2", "j3"], rng.uniform(-1, 1, 3)))
        rel, inertia = [], []
        for m, moved in zip(models, new_frame):
            d = m.createData()
            q = np.array([qn[m.names[j]] for j in range(1, m.njoints)])
            pin.framesForwardKinematics(m, d, q)
            Mb = d.oMf[m.getFrameId("b", pin.FrameType.BODY)]
            rel.append([(Mb.inverse() * d.oMf[m.getFrameId(n, pin.FrameType.BODY)]
                         * moved.get(n, pin.SE3.Identity())).homogeneous for n in ("base", "a", "c", "d", "e")])
            pin.forwardKinematics(m, d, q)
            # the spatial inertia of the whole robot in b's frame, the root's (joint 0) included
            inertia.append(sum(((Mb.inverse() * d.oMi[j]).act(I).matrix() for j, I in enumerate(m.inertias)),
                           np.zeros((6, 6))))
        np.testing.assert_allclose(rel[1], rel[0], atol=1e-12)
        np.testing.assert_allclose(inertia[1], inertia[0], atol=1e-12)
    # b's own visual and collision did not move (b keeps its frame: it is the root); a's moved with a's frame
    b = next(lk for lk in root.findall("link") if lk.get("name") == "b")
    assert b.find("visual/origin").get("xyz") == "0 0.1 0" and b.find("collision/origin").get("rpy") == "0 0 0.5"
    a = next(lk for lk in root.findall("link") if lk.get("name") == "a")
    Xa = C.origin(xml(joint("j2", "fixed", "a", "b", "0 0.5 0", "0.1 0.2 0"))).inverse()
    for tag in ("visual", "collision"):
        np.testing.assert_allclose(C.origin(a.find(tag)).homogeneous,
                                   (Xa * pin.SE3(pin.rpy.rpyToMatrix(0, 0, 0.5), np.array([0, 0.1, 0]))).homogeneous,
                                   atol=1e-15)
    assert all(len(el.findall("origin")) <= 1 for el in root.iter("joint", "inertial", "visual", "collision"))


def test_reroot_at_the_root_changes_nothing_and_the_refusals():
    root = xml(reroot_tree())
    r = C.ImportResult("")
    C.reroot(root, "base", "t.urdf", r)
    assert C.text(root) == C.text(xml(reroot_tree())) and r.notes == []
    C.reroot(root, "d", "t.urdf")  # without a result: no note to write
    assert next(j for j in root.findall("joint") if j.get("name") == "j1").find("child").get("link") == "base"
    for body, words in [("<joint name='p' type='planar'><parent link='b'/><child link='a'/></joint>",
                         "the planar joint 'p' on the way to the root cannot be reversed"),
                        ("<joint name='f' type='floating'><parent link='b'/><child link='a'/></joint>",
                         "the floating joint 'f' on the way to the root cannot be reversed"),
                        ("<joint name='x' type='fixed'><parent link='a'/><child link='b'/></joint>"
                         "<joint name='y' type='fixed'><parent link='b'/><child link='a'/></joint>",
                         "the joints form a cycle")]:
        with pytest.raises(DescriptionError) as e:
            C.reroot(xml(f"<robot><link name='a'/><link name='b'/>{body}</robot>"), "a", "t.urdf")
        assert str(e.value) == f"t.urdf: --root 'a': {words}"
    with pytest.raises(DescriptionError) as e:
        C.reroot(xml(reroot_tree()), "zz", "t.urdf")
    assert str(e.value) == "t.urdf: --root 'zz': no such link"


def test_set_origin_adds_an_origin_first_when_there_is_none():
    el = xml("<inertial><mass value='1'/></inertial>")
    C._set_origin(el, pin.SE3(pin.rpy.rpyToMatrix(0.1, 0.2, 0.3), np.array([1.0, 2.0, 3.0])))
    assert el[0].tag == "origin" and el[0].get("xyz") == "1.0 2.0 3.0"
    np.testing.assert_allclose(np.fromstring(el[0].get("rpy"), sep=" "), [0.1, 0.2, 0.3], atol=1e-15)


def test_import_urdf_re_roots_before_it_closes(write):
    r = U.import_urdf(write(fivebar()), root_link="prox1", coordinates=["x y"])
    assert r.notes[0] == "re-rooted at 'prox1': 1 joints reversed (motor1)"
    robot = loaded(r)
    assert robot.nv == 4 and robot.n_act == 2


# --- common: relaxing closures locked by CAD rounding ---------------------------------------------------

def closure_el(name, ctype, f1, f2, axes=None):
    el = etree.Element("loop_closure", name=name, type=ctype)
    if axes:
        el.set("axes", axes)
    C.sub(el, "link1", frame=f1)
    C.sub(el, "link2", frame=f2)
    return el


@pytest.fixture
def locked(write):
    """locked(second) -> (root, source): the five-bar closed by a ball, motor 1's axis tilted by 1e-7 rad (locked
    by CAD rounding); with `second`, a second closure, a point in x y from the effector (on distal 1's tip) to
    closing frame 2: the x y rows of the ball again, redundant."""
    def make(second=True):
        p = write(fivebar(axis1="1e-7 0 1"))
        r = U.import_urdf(p, closures=["closing_loop_1:closing_loop_2:ball"]
                          + ["effector:closing_loop_2:axes=xy"] * second, coordinates=["x y"])
        return xml(r.urdf_text), str(p)
    return make


def relax(root, source, alternatives, tolerance=None):
    r = C.ImportResult("")
    C.relax_locked_loops(root, source, ["effector"], alternatives, r, tolerance)
    return [(c.get("name"), c.get("type"), c.get("axes")) for c in root.findall("loop_closure")], r.notes


BALLS = [("closing_loop", "spherical", None), ("effector__closing_loop_2", "masked_point", "xy")]


def test_relax_frees_the_locked_closure_with_its_first_form_that_gives_the_tolerance_mobility(locked):
    root, src = locked(second=False)
    masked = closure_el("closing_loop", "masked_point", "closing_loop_1", "closing_loop_2", "xy")
    masked_too = closure_el("closing_loop", "masked_point", "closing_loop_1", "closing_loop_2", "x")
    same = closure_el("closing_loop", "spherical", "closing_loop_1", "closing_loop_2")
    other = closure_el("effector__closing_loop_2", "masked_point", "effector", "closing_loop_2", "x")
    kept, notes = relax(root, src, {"closing_loop": [(masked_too, "too free"), (same, "as is"), (masked, "a point")]})
    assert kept == [("closing_loop", "masked_point", "xy")]
    assert notes == ["CAD rounding locked the mechanism (mobility 1 at round-off, 2 within the CAD tolerance: axes meant "
                     "to meet miss each other); relaxed to mobility 2, the rows the geometry makes redundant dropped: "
                     "'closing_loop' as a point"]
    # both relaxed first, then the one not needed given back
    root, src = locked()
    kept, notes = relax(root, src, {"effector__closing_loop_2": [(other, "x of it")],
                                    "closing_loop": [(masked, "a point")]})
    assert kept == [("closing_loop", "masked_point", "xy"), BALLS[1]] and notes[0].endswith(": 'closing_loop' as a point")


def test_relax_leaves_a_mechanism_it_cannot_or_need_not_free(locked, write):
    root, src = locked(second=False)
    too_free = closure_el("closing_loop", "masked_point", "closing_loop_1", "closing_loop_2", "x")
    assert relax(root, src, {"closing_loop": [(too_free, "x")]}) == (BALLS[:1], [])
    root, src = locked()
    base = C.text(root)
    assert relax(root, src, {}) == (BALLS, [])
    masked = closure_el("closing_loop", "masked_point", "closing_loop_1", "closing_loop_2", "xy")
    # a CAD tolerance below the tilt's row: not locked within it
    assert relax(root, src, {"closing_loop": [(masked, "a point")]}, tolerance=1e-9) == (BALLS, [])
    assert C.text(root) == base
    free = xml(U.import_urdf(write(fivebar()), closures=["closing_loop_1:closing_loop_2:ball"]).urdf_text)
    assert relax(free, src, {"closing_loop": [(masked, "a point")]})[1] == []  # not locked
    open_ = xml(C.text(root).replace('<loop_closure name="effector__closing_loop_2" type="masked_point" axes="xy">',
                                     '<loop_closure name="effector__closing_loop_2" type="weld">')
                .replace('<link2 frame="closing_loop_2"/>\n  </loop_closure>\n  <transmission',
                         '<link2 frame="closing_loop_2" rpy="0.5 0 0"/>\n  </loop_closure>\n  <transmission'))
    assert C._closed_mobility(open_, src, ["effector"], None) is None  # does not close: left
    assert relax(open_, src, {"closing_loop": [(masked, "a point")]})[1] == []


def test_closed_mobility_closes_the_cad_gaps_first(write):
    p = write(fivebar(gap=(0, 0, 4e-7), axis1="1e-7 0 1"))
    root = prepared(p)
    before = C.text(root)
    assert C._closed_mobility(root, str(p), ["effector"], None) == (1, 2)
    assert C._closed_mobility(root, str(p), ["effector"], 1e-7) is None  # 0.4 um across the plane: open
    assert C.text(root) == before  # left as it was


# --- common: finish's output ----------------------------------------------------------------------------

def test_finish_writes_meshes_relative_to_the_output_and_notes_the_load_warnings(write, tmp_path):
    (tmp_path / "part.stl").write_text("solid x\nendsolid x\n")
    heavy = fivebar(effector="effector").replace('<link name="effector"><inertial><mass value="0.05"/>',
                                                 '<link name="effector"><inertial><mass value="1e6"/>')
    heavy = heavy.replace('<link name="prox1">', '<link name="prox1">' + visual("package://x/part.stl"), 1)
    p = write(heavy)
    out = tmp_path / "out" / "robot.urdf"
    out.parent.mkdir()
    r = U.import_urdf(p, out=out)
    assert xml(r.urdf_text).find("link/visual/geometry/mesh").get("filename") == "robot_meshes/part.stl"
    assert f"1 mesh file(s) outside {out.parent} copied into {out.parent / 'robot_meshes'} (the loader reads no file " \
           "outside a robot's folder and package roots)" in r.notes
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot_from_text(U.import_urdf(p).urdf_text, str(p))
    assert caught and [n for n in r.notes if n.startswith("warning: ")] == [f"warning: {w.message}" for w in caught]
    assert U.import_urdf(p).urdf_text.count(str(tmp_path / "part.stl")) == 1  # without out: the absolute path


def test_finish_assembles_from_the_start_given_and_replaces_an_old_task(write):
    """Started from a closed configuration (the closed form's at motors (0.2, -0.1)), home is that one."""
    qa = np.array([0.2, -0.1])
    pose = closed_form_pose(qa)
    q = np.array([qa[0], pose[0][2] - qa[0], qa[1], pose[2][2] - qa[1]])
    p = write(fivebar())
    root = prepared(p)
    C.sub(root, "task", frame="dist2", coordinates="x")
    r = C.finish(root, str(p), ["effector"], ["x y"], C.ImportResult(""), q_start=q)
    home = np.array([float(j.get("value")) for j in xml(r.urdf_text).find("home")])
    np.testing.assert_allclose(home, q, atol=1e-9)
    assert [(t.get("frame"), t.get("coordinates")) for t in xml(r.urdf_text).findall("task")] == [("effector", "x y")]
    r = C.finish(prepared(p), str(p), ["effector"], ["x y"], C.ImportResult(""))
    assert [float(j.get("value")) for j in xml(r.urdf_text).find("home")] == [0.0] * 4


def test_read_tree_checks_the_joints_and_the_locks_naming_the_file(write):
    p = write("<robot><link name='a'/><joint name='j'><parent link='a'/><child link='a'/></joint></robot>")
    with pytest.raises(DescriptionError) as e:
        C.read_tree(p, (), C.ImportResult(""))
    assert str(e.value) == f"{p}: <joint name='j'>: needs a 'name' and a 'type'"
    p = write(fivebar())
    with pytest.raises(DescriptionError) as e:
        C.read_tree(p, ("motor1", "nope"), C.ImportResult(""))
    assert str(e.value) == f"{p}: --lock 'nope': no such joint"


@pytest.mark.parametrize("sv,rank", [((10.0, 5e-9), 1), ((10.0, 1.1e-8), 2), ((1.5, 1.8e-9), 2), ((1.5, 1.4e-9), 1),
                                     ((1.0, 1e-9), 1), ((0.5, 1.1e-9), 2)])
def test_motions_rank_is_relative_to_the_largest_singular_value_above_one(monkeypatch, sv, rank):
    """The closed-loop motions: the null space of Jc, its rank counting the singular values above 1e-9 of the
    largest (or of 1, for a smaller one)."""
    Jc = np.zeros((2, 3))
    Jc[0, 0], Jc[1, 1] = sv
    monkeypatch.setattr(C.closure, "residual_and_jacobian", lambda robot, rd, q: (None, Jc))
    N = C.motions(SimpleNamespace(nv=3), None, None)
    assert N.shape == (3, 3 - rank)
    np.testing.assert_allclose(np.abs(N).sum(axis=1), [0.0] * rank + [1.0] * (3 - rank), atol=1e-15)  # the last DOFs


# --- common: unlocked_motion on hand-written Jacobians ---------------------------------------------------

def fake_motion_robot(monkeypatch, joints, Jc, Jx=None, idle=None):
    """A robot of the given Pinocchio joints [(name, JointModel)], the last one the motor, whose closure
    Jacobian is Jc, task Jacobian Jx (default: none moves), idle basis `idle` (default none); mobility 7 and
    two idle DOFs, for the message."""
    m = pin.Model()
    for name, jm in joints:
        m.addJoint(0, jm, pin.SE3.Identity(), name)
    nv = m.nv
    Jc = np.asarray(Jc, float)
    monkeypatch.setattr(C.closure, "residual_and_jacobian", lambda robot, rd, q: (None, Jc))
    monkeypatch.setattr(kinematics, "idle_basis", lambda robot, rd, q, J=None: np.zeros((nv, 0)) if idle is None
                        else np.asarray(idle, float))
    monkeypatch.setattr(kinematics, "task_jacobian", lambda robot, rd, q, kinematics_done=False: np.asarray(
        np.zeros((6, nv)) if Jx is None else Jx, float))
    monkeypatch.setattr(kinematics, "mobility", lambda robot, rd, q: 7)
    monkeypatch.setattr(kinematics, "idle_dofs", lambda robot: ("i1", "i2"))
    return SimpleNamespace(model=m, idx_vp=np.arange(nv - 1), n_act=1)


HINGE_HINT = ("If that motion is meant to be idle (a revolute meant coaxial with a ball, off by CAD rounding), lock one "
              "of its joints (--lock JOINT); else give the task coordinates (--coordinates)")


def unlocked(parts, hint=HINGE_HINT):
    return (f"with the motors locked, passive joints still move the task frame: {parts} (mobility 7 for 1 motors and 2 "
            f"idle DOFs). {hint}")


@pytest.mark.parametrize("big,small,free", [(10.0, 5e-8, True), (10.0, 1.1e-7, False), (0.5, 8e-9, True),
                                            (0.5, 1.1e-8, False), (1.5, 1.8e-8, False), (1.5, 1.4e-8, True)])
def test_unlocked_motion_rank_is_relative_to_the_largest_singular_value_above_one(monkeypatch, big, small, free):
    """Joints a, b passive, m the motor: a held by a row of `big`, b by one of `small`, free (unlocked) when
    `small` is below 1e-8 of max(big, 1)."""
    Jx = np.zeros((6, 3))
    Jx[:2, 1] = 3.0, 4.0  # b moves the task frame by 5 per unit speed
    robot = fake_motion_robot(monkeypatch, [("a", pin.JointModelRZ()), ("b", pin.JointModelRZ()),
                                            ("m", pin.JointModelRZ())], [[big, 0, 0], [0, small, 0]], Jx)
    assert C.unlocked_motion(robot, None, None) == (unlocked("joints b (task motion 5 per unit joint speed)") if free
                                                    else "")


def test_unlocked_motion_leaves_the_idle_motions_out(monkeypatch):
    """a held; b and c free, c idle: only b is named."""
    joints = [("a", pin.JointModelRZ()), ("b", pin.JointModelRZ()), ("c", pin.JointModelRZ()), ("m", pin.JointModelRZ())]
    robot = fake_motion_robot(monkeypatch, joints, [[1, 0, 0, 0]], idle=[[0], [0], [1], [0]])
    assert C.unlocked_motion(robot, None, None) == unlocked("joints b (task motion 0 per unit joint speed)")


def null_complement(n, scale=(1.0,)):
    """Rows spanning the orthogonal complement of the unit vectors `n` (columns), scaled."""
    Q, _ = np.linalg.qr(np.hstack([n, np.random.default_rng(0).normal(size=(n.shape[0], n.shape[0] - n.shape[1]))]))
    B = Q[:, n.shape[1]:].T
    return B * np.resize(scale, len(B))[:, None]


def test_unlocked_motion_names_the_three_largest_joints_of_a_motion(monkeypatch):
    """One free motion over joints p, q, r, s with weights 0.8, 0.5, 0.3, 0.1: named p, q, r."""
    joints = [(n, pin.JointModelRZ()) for n in ("p", "q", "r", "s", "m")]
    n = np.array([[0.8, 0.5, 0.3, 0.1]]).T / np.linalg.norm([0.8, 0.5, 0.3, 0.1])
    Jc = np.hstack([null_complement(n, (1.0, 2.0, 3.0)), np.zeros((3, 1))])
    robot = fake_motion_robot(monkeypatch, joints, Jc)
    assert C.unlocked_motion(robot, None, None) == unlocked("joints p, q, r (task motion 0 per unit joint speed)")


def test_unlocked_motion_of_a_floating_joint_says_to_fix_the_base(monkeypatch):
    """A free motion over the floating joint's six coordinates (the largest) and hinge x (smaller): named by
    the first six, the floating joint; then a second case with the floating motion and a hinge's apart."""
    joints = [("x", pin.JointModelRZ()), ("float", pin.JointModelFreeFlyer()), ("m", pin.JointModelRZ())]
    w = np.array([0.05, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    n = (w / np.linalg.norm(w))[:, None]
    Jc = np.hstack([null_complement(n, (1.0, 2.0)), np.zeros((6, 1))])
    robot = fake_motion_robot(monkeypatch, joints, Jc)
    floating = ("The floating joint float moves freely: fix the base (--base fixed) or close the feet on the world")
    assert C.unlocked_motion(robot, None, None) == unlocked("joints float (task motion 0 per unit joint speed)",
                                                            floating)
    # three motions: x alone, each floating joint's first coordinate alone (their other five held)
    joints.insert(2, ("float2", pin.JointModelFreeFlyer()))
    Jc = np.zeros((10, 14))
    Jc[np.arange(10), [2, 3, 4, 5, 6, 8, 9, 10, 11, 12]] = 1.0
    robot = fake_motion_robot(monkeypatch, joints, Jc)
    got = C.unlocked_motion(robot, None, None)
    floating = floating.replace("joint float ", "joint float, float2 ")
    parts = [f"joints {n} (task motion 0 per unit joint speed)" for n in ("x", "float", "float2")]
    assert got in [unlocked("; ".join(p), floating) for p in itertools.permutations(parts)]


def test_reroot_through_fixed_joints_writes_no_axis_and_a_chain_of_every_joint_is_no_cycle():
    root = xml(reroot_tree())
    C.reroot(root, "e", "t.urdf")
    js = {j.get("name"): j for j in root.findall("joint")}
    assert js["jf"].find("axis") is None and js["js"].find("axis") is None
    assert js["j1"].find("axis").get("xyz") == "-0.0 -0.0 -1.0"
    chain = xml("<robot><link name='a'/><link name='b'/><link name='c'/>" + joint("j1", "revolute", "a", "b")
                + joint("j2", "revolute", "b", "c") + "</robot>")
    r = C.ImportResult("")
    C.reroot(chain, "c", "t.urdf", r)
    assert r.notes == ["re-rooted at 'c': 2 joints reversed (j2, j1)"]


def test_probe_measures_every_pose_coordinate_of_each_task_frame_silently(write):
    heavy = fivebar().replace('<link name="effector"><inertial><mass value="0.05"/>',
                              '<link name="effector"><inertial><mass value="1e6"/>')
    p = write(heavy)
    root = prepared(p)
    C.sub(root, "task", frame="dist2", coordinates="x")
    before = C.text(root)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        one = C._probe(root, str(p), ["effector"])
        two = C._probe(root, str(p), ["effector", "dist1"])
    assert caught == [] and C.text(root) == before
    pose = ("x", "y", "z", "roll", "pitch", "yaw")
    assert [tuple(c) for _, c, _ in one.task_frames] == [pose] and one.n_task == 6
    assert [tuple(c) for _, c, _ in two.task_frames] == [pose, pose] and two.n_task == 12
    assert [t.get("name") for t in xml(two.urdf_text).findall("task")] == ["effector", "dist1"]
    assert [t.get("name") for t in xml(one.urdf_text).findall("task")] == [None]


def posts(*specs):
    """Frames fixed on the base: (name, xyz, rpy)."""
    return "".join(link(n, None) + joint(f"{n}_fix", "fixed", "base", n, xyz, rpy) for n, xyz, rpy in specs)


def test_lone_loops_checks_each_loop_and_lists_those_that_cannot_close(write):
    """Loop 1 (the tips) closes; loop 2, a ball on a base point 1 mm off the plane, cannot; loop 3, a weld on
    a base frame 1 mm off the plane, cannot, its points neither."""
    extra = posts(("post", f"0 {-L - H} 0.001", "0 0 0"), ("post2", f"0 {-L - H} 0.001", "0 0 0"))
    u, y = epr_files(write, fivebar(extra=extra), "closed_loop: [[closing_loop_1, closing_loop_2], [effector, post], "
                                                  "[closing_loop_1, post2]]\ntype: ['3d', '3d', '6d']\n"
                                                  "name_mot: [motor1, motor2]\n")
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == (f"{u}: cannot assemble the imported robot from q = 0: 2 of 3 loops cannot close even alone, "
                            "with every joint free (from q = 0 and 6 seeded starts): 'loop2_effector_post' (spherical: "
                            "its frames stay 1 mm apart); 'loop3_closing_loop_1_post2' (weld: its frames stay 1 mm / "
                            "0 rad apart). The geometry as published does not close there: check those loops' joint "
                            "axes and offsets")


def test_epr_options_reach_the_task_the_coordinates_and_the_output(write, tmp_path):
    (tmp_path / "part.stl").write_text("solid x\nendsolid x\n")
    text = fivebar().replace('<link name="prox1">', '<link name="prox1">' + visual("package://x/part.stl"), 1)
    u, y = epr_files(write, text, "closed_loop: [[closing_loop_1, closing_loop_2], [effector, closing_loop_2]]\n"
                                  "type: ['3d', '3d']\nname_mot: [motor1, motor2]\n")
    out = tmp_path / "out" / "r.urdf"
    out.parent.mkdir()
    r = E.import_epr(u, y, out=out, task=["effector", "dist2"], coordinates=["x", "yaw"])
    root = xml(r.urdf_text)
    assert [(t.get("frame"), t.get("coordinates")) for t in root.findall("task")] == [("effector", "x"),
                                                                                      ("dist2", "yaw")]
    assert root.find("link/visual/geometry/mesh").get("filename") == "r_meshes/part.stl"
    assert r.notes[0] == "2 actuated joints ['motor1', 'motor2']; 2 closures (3d, 3d -> spherical, spherical)"
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y, coordinates=["x", "y"])
    assert str(e.value) == f"{u}: 2 coordinate lists for 1 task frames"
    u, y = epr_files(write, fivebar(effector="plate"))
    with pytest.raises(DescriptionError) as e:
        E.import_epr(u, y)
    assert str(e.value) == f"{u}: no link named effector / end_effector / ee / tool / tcp / foot; give the task frame (--task)"


def test_epr_leaves_a_chain_through_a_motor_as_revolutes(write):
    chains = (ball_chain(names=("b0", "b1", "b2")).replace('name="base"', 'name="dist1"', 1)
              + ball_chain(names=("k0", "k1", "k2"), prefix="q").replace('name="base"', 'name="dist2"', 1))
    u, y = epr_files(write, fivebar(extra=chains), "closed_loop: [[closing_loop_1, closing_loop_2]]\ntype: ['3d']\n"
                                                   "name_mot: [motor1, motor2, k1]\n")
    r = E.import_epr(u, y, coordinates=["x y"])
    assert [s.get("joints") for s in xml(r.urdf_text).findall("spherical_joint")] == ["b0 b1 b2"]
    two = ball_chain(names=("d0", "d1", "d2"), prefix="r").replace('name="base"', 'name="dist2"', 1)
    u, y = epr_files(write, fivebar(extra=chains + two))
    r = E.import_epr(u, y, coordinates=["x y"])
    assert r.notes[1] == ("3 three-revolute chains with massless links written as ball joints: b0 b1 b2; k0 k1 k2; "
                          "d0 d1 d2")


def test_relax_with_a_given_tolerance_and_two_closures_relaxed(write):
    """Closure A, the tips' ball, locked by the tilt; B, a ball from a point 3 um across the plane from tip 1
    to the same closing point: its gap closed within a CAD tolerance of 10 um. Each ball locks the
    mechanism whatever the other is: both relaxed."""
    extra = link("tip1b", None) + joint("tip1b_fix", "fixed", "dist1", "tip1b", f"{A} {-H} 3e-6")
    p = write(fivebar(axis1="1e-7 0 1", extra=extra))
    pair = {"A": ("closing_loop_1", "closing_loop_2"), "B": ("tip1b", "closing_loop_2")}
    root = prepared(p, list((n, *f) for n, f in pair.items()))
    kept, notes = relax(root, str(p), {n: [(closure_el(n, "masked_point", *f, "xy"), f"x y of {n}")]
                                       for n, f in pair.items()}, tolerance=1e-5)
    assert kept == [("A", "masked_point", "xy"), ("B", "masked_point", "xy")]
    assert notes == ["CAD rounding locked the mechanism (mobility 1 at round-off, 2 within the CAD tolerance: axes meant "
                     "to meet miss each other); relaxed to mobility 2, the rows the geometry makes redundant dropped: "
                     "'A' as x y of A; 'B' as x y of B"]


def test_an_underactuated_import_chooses_its_coordinates_on_the_closed_loop_motions(write):
    """Motor 2's joint sprung, not driven: one motor; the coordinate whose row has the largest projection on the
    closed-loop motions (closed form: J_qa R^-1, G = Q R the motion map's QR)."""
    p = write(fivebar(motors=("motor1", "hinge2"), extra='<spring joint="hinge2" stiffness="1" reference="0"/>'))
    r = U.import_urdf(p, actuated=["motor1"])

    def joint_angles(qa):
        eff, _, d2 = closed_form_pose(qa)
        return np.array([qa[0], eff[2] - qa[0], qa[1], d2[2] - qa[1]])
    G = fd_jacobian(joint_angles)
    _, R = np.linalg.qr(G)
    rows = fd_jacobian(lambda qa: closed_form_pose(qa)[0][:2]) @ np.linalg.inv(R)
    best = "xy"[int(np.argmax(np.linalg.norm(rows, axis=1)))]
    assert r.notes[-1] == f"task coordinates chosen for 1 actuators (best conditioned at home): effector: {best}"


def test_find_balls_goes_on_past_a_chain_that_is_not_one():
    first_heavy = ball_chain(names=("h0", "h1", "h2"), prefix="h", mid_mass=(1.0, None))
    first_flat = ball_chain(names=("f0", "f1", "f2"), prefix="f", axes=("1 0 0", "0 1 0", "1 0 0"))
    good = ball_chain(axes=("1 0 0", "0 1 0", "0 0 0.01"))  # a short axis is a direction all the same
    assert balls(first_heavy + good) == [("r0", "r1", "r2")]
    assert balls(first_flat + good) == [("r0", "r1", "r2")]


def test_a_five_bar_in_the_xz_plane_takes_x_and_z(write):
    """The plane turned about x by 90 deg: the effector moves in x and z, which come before any angle."""
    r = U.import_urdf(write(fivebar(plane="1.5707963267948966 0 0")))
    assert r.notes[-1] == "task coordinates chosen for 2 actuators (best conditioned at home): effector: x z"


def test_import_urdf_names_the_file_in_each_refusal(write):
    p = write(fivebar())
    for kw, words in [(dict(root_link="zz"), "--root 'zz': no such link"),
                      (dict(closures=["closing_loop_1:nowhere"]), "--closure 'closing_loop_1:nowhere': no link or joint "
                                                                  "named 'nowhere'"),
                      (dict(actuated=["zz"]), "--actuated 'zz': no such joint; the moving joints are motor1, motor2, "
                                              "passive1, passive2"),
                      (dict(task=["zz"]), "task frame 'zz' is not a link or joint")]:
        with pytest.raises(DescriptionError) as e:
            U.import_urdf(p, **kw)
        assert str(e.value) == f"{p}: {words}"
    for text, words in [(fivebar(motors=("left", "right")),
                         "no joint is named like a motor; give --actuated J1,J2,... among the moving joints left, right, "
                         "passive1, passive2 (on the base: left,right)"),
                        (fivebar(closing=("cl_1", "cl_2")), "no loop to close: no closing_<name>_1 / closing_<name>_2 "
                                                            "frames and no --closure FRAME1:FRAME2[:TYPE]")]:
        p = write(text)
        with pytest.raises(DescriptionError) as e:
            U.import_urdf(p)
        assert str(e.value) == f"{p}: {words}"


def test_import_urdf_notes_continuous_joints_and_each_closure(write):
    post = posts(("post", f"0 {-L - H} 0", "0 0 0"))
    text = fivebar(extra=post).replace('name="passive1" type="revolute"', 'name="passive1" type="continuous"')
    r = U.import_urdf(write(text), closures=["effector:post:axes=xy"], coordinates=["x y"])
    assert r.notes[:2] == ["1 continuous joints read as revolute joints without stops: passive1",
                           "2 closures: closing_loop (closing_loop_1 -> closing_loop_2, axes=xy); effector__post "
                           "(effector -> post, axes=xy)"]


def test_closure_axes_are_lower_case():
    with pytest.raises(DescriptionError) as e:
        U._closure_type("axes=X", "p", "F:G")
    assert str(e.value) == "p: --closure 'F:G': type 'axes=X' is not ball, revolute, weld or axes=AXES (some of x y z, " \
                           "e.g. axes=xz)"


def test_reroot_turns_over_an_axis_without_xyz_as_the_default_x():
    root = xml("<robot><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
               "<child link='b'/><axis/><limit effort='1' velocity='1'/></joint></robot>")
    C.reroot(root, "b", "t.urdf")
    assert root.find("joint/axis").get("xyz") == "-1.0 -0.0 -0.0"


def test_pivot_threshold_is_relative_to_the_largest_row_and_one_row_is_enough():
    assert C._pivot(np.array([[2.0, 0.0]]), 1, [7]) == [7]
    assert C._pivot(np.array([[10.0, 0], [0, 5e-6]]), 2, [0, 1]) == [0]  # below 1e-6 of 10
    assert C._pivot(np.array([[10.0, 0], [0, 2e-5]]), 2, [0, 1]) == [0, 1]
    assert C._pivot(np.array([[0.5, 0], [0, 7e-7]]), 2, [0, 1]) == [0, 1]  # above 1e-6 of 0.5
    assert C._pivot(np.array([[0.5, 0], [0, 3e-7]]), 2, [0, 1]) == [0]


def test_a_gap_closed_at_home_while_another_loop_closes_elsewhere(write):
    """Loop B, the effector on a base point 0.3 um off it, closed by moving that point; the tips' loop, distal 2
    a centimetre short, closed by the assembly away from the CAD pose (chain 2 moves, chain 1 is held by B)."""
    extra = posts(("post", f"0 {-L - H + 3e-7} 0", "0 0 0"))
    r = U.import_urdf(write(fivebar(gap=(0, 0.01, 0), extra=extra)), closures=["effector:post:ball"],
                      coordinates=["x y"])
    assert ("CAD tolerance 1 um: loop 'effector__post' (spherical) open by 0.3 um at home, closed by moving its anchor "
            "on 'post' by that much") in r.notes
    np.testing.assert_allclose(anchor(r, "effector__post")[0], [0, -3e-7, 0], atol=1e-12)
    assert closed_at_home(r) < 1e-10
    q = np.array([float(j.get("value")) for j in xml(r.urdf_text).find("home")])
    np.testing.assert_allclose(q[:2], 0, atol=1e-9)  # chain 1 where it was
    t1, t2 = tips(q, gap=(0, 0.01))
    np.testing.assert_allclose(t1, t2, atol=1e-9)
