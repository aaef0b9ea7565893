"""Peer models and variants of them that no one here has seen (issue 24): placo's URDFs (planar-2dof,
orbita, spm) and MJCF SPM, MuJoCo's Robotiq 2F-85 and Cassie, written again in tmp_path with every name
prefixed, the tree re-rooted (URDF: `importers.common.reroot`; MJCF: nested under an extra body, the
children's order reversed) and a 0.3 um gap added to a closure anchor. Each imports with the same DOF,
actuators, mobility and closure at round-off; the fully actuated ones pass FK o IK and FD(ID). The SPM as
MJCF: its two connects per loop read as a revolute closure lock it by CAD rounding, relaxed on import."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from parallel_dyn import closure as C, dynamics as D, kinematics as K
from parallel_dyn.importers import import_urdf
from parallel_dyn.importers.common import reroot
from parallel_dyn.robot import robot_from_text

PEER = Path(os.environ.get("PARALLEL_DYN_PEER_MODELS", "/work/shared/peer-models"))
PLACO = PEER / "placo-examples"
SPM_XML = PLACO / "spm" / "robot.xml"
GRIPPER = PEER / "mujoco_menagerie" / "robotiq_2f85" / "2f85.xml"
CASSIE = PEER / "mujoco_menagerie" / "agility_cassie" / "cassie.xml"
pytestmark = pytest.mark.skipif(not PLACO.is_dir(), reason=f"the peer models are not here ({PEER})")
PREFIX = "x_"
GAP = 3e-7  # [m] added to a closing frame's origin, along (1, -1, 1)
# name: (DOF, actuated joints, --actuated needed, a moving link to re-root at, a closing frame's joint)
URDF = {"planar-2dof": (2, ("motor1", "motor2"), False, "branch1", "closing_effector_2_frame"),
        "orbita": (3, ("ring1", "ring2", "ring3"), True, "ring1", "closing_ring2_br2_2_frame"),
        "spm": (3, ("m1", "m2", "m3"), False, "2_arbremoteur3", "closing_m1_p2_2_frame")}


def check(robot, dof, motors, fully_actuated=True):
    """Closure at round-off and mobility `dof` at home, `motors` actuated; fully actuated: FK o IK gives the
    motor angles back and FD(ID) the accelerations, away from home (the rows of test_import_urdf)."""
    rd = robot.create_data()
    q = robot.q_home
    assert robot.actuated_joints == tuple(motors)
    assert np.abs(C.residual(robot, rd, q)).max() < 1e-12 and K.mobility(robot, rd, q) == dof
    if not fully_actuated:
        return
    qa = q[robot.idx_qa] + np.array([0.1, -0.07, 0.05])[:dof]
    x, qf = K.forward_kinematics(robot, rd, qa, q)
    np.testing.assert_allclose(K.inverse_kinematics(robot, rd, x, q)[0], qa, atol=1e-9)
    va, aa = np.array([0.4, -0.3, 0.2])[:dof], np.array([2.0, 1.0, -1.5])[:dof]
    idr = D.inverse_dynamics_actuated(robot, rd, qa, va, aa, qf)
    a = D.forward_dynamics(robot, rd, idr.q, idr.v, D.actuator_torque_vector(robot, idr.tau_a))
    np.testing.assert_allclose(a, idr.a, atol=1e-8)
    return x


# --- URDF variants -------------------------------------------------------------------------------------
def urdf_renamed(root, prefix=PREFIX):
    """Every link and joint name of the URDF `root` prefixed (and every reference to them)."""
    for el in root.iter("link", "joint"):
        if el.get("name"):
            el.set("name", prefix + el.get("name"))
    for el in root.iter("parent", "child"):
        el.set("link", prefix + el.get("link"))
    for el in root.iter("mimic"):
        el.set("joint", prefix + el.get("joint"))


def urdf_gap(root, joint, d=GAP):
    """Move the <origin> of `joint` by d [m] along (1, -1, 1) (its parent link's frame)."""
    o = next(j for j in root.iter("joint") if j.get("name") == joint).find("origin")
    xyz = np.fromstring(o.get("xyz"), sep=" ") + d * np.array([1.0, -1.0, 1.0]) / np.sqrt(3)
    o.set("xyz", " ".join(repr(float(v)) for v in xyz))


def write(tmp_path, name, root):
    p = tmp_path / name
    p.write_text(etree.tostring(root, encoding="unicode"))
    return p


def parsed(path):
    return etree.parse(str(path), etree.XMLParser(remove_blank_text=True)).getroot()


def import_placo(name, path=None, prefix=""):
    dof, motors, given, _, _ = URDF[name]
    res = import_urdf(path or PLACO / name / "robot.urdf", actuated=[prefix + m for m in motors] if given else None)
    return res, robot_from_text(res.urdf_text, name)


@pytest.fixture(scope="module")
def originals():
    return {n: import_placo(n) for n in URDF}


@pytest.mark.parametrize("name", list(URDF))
def test_urdf_renamed_with_a_sub_micron_gap(tmp_path, originals, name):
    """Every name prefixed and a closing frame moved by 0.3 um: the same robot (motors and the closing_
    pairs found by name, the effector by its suffix), the gap closed by moving that anchor and logged;
    the same task pose as the original for the same motor angles."""
    dof, motors, _, _, frame = URDF[name]
    root = parsed(PLACO / name / "robot.urdf")
    urdf_renamed(root)
    urdf_gap(root, PREFIX + frame)
    res, robot = import_placo(name, write(tmp_path, f"{name}.urdf", root), PREFIX)
    x = check(robot, dof, [PREFIX + m for m in motors])
    loop = PREFIX + frame[:-len("_2_frame")]
    line, = [n for n in res.notes if n.startswith("CAD tolerance") and repr(loop) in n]
    was = [n for n in originals[name][0].notes if n.startswith("CAD tolerance") and repr(loop[len(PREFIX):]) in n]
    assert ("0.3 um" in line) if not was else (line.split("open by")[1] != was[0].split("open by")[1]), (line, was)
    ref = originals[name][1]
    rd = ref.create_data()
    qa = ref.q_home[ref.idx_qa] + np.array([0.1, -0.07, 0.05])[:dof]
    np.testing.assert_allclose(x, K.forward_kinematics(ref, rd, qa, ref.q_home)[0], atol=2e-6)  # the moved anchor


@pytest.mark.parametrize("name", list(URDF))
def test_urdf_rerooted(tmp_path, originals, name):
    """The same tree re-rooted at a moving link (a leg's: the base now moves): the same DOF, motors,
    closure at round-off; every pair of closing frames placed relative to each other as in the original for
    the same joint values (the joints reversed keep their coordinate)."""
    dof, motors, _, link, _ = URDF[name]
    root = parsed(PLACO / name / "robot.urdf")
    reroot(root, link, "test")
    res, robot = import_placo(name, write(tmp_path, f"{name}.urdf", root))
    check(robot, dof, motors, fully_actuated=False)
    ref = originals[name][1]
    q = {n: v for n, v in zip(ref.model.names[1:], np.random.default_rng(0).uniform(-1, 1, ref.model.njoints - 1))}
    frames = [f.name for f in ref.model.frames if f.type == pin.FrameType.BODY and "closing_" in f.name]
    rel = []
    for r in (ref, robot):
        d = r.model.createData()
        pin.framesForwardKinematics(r.model, d, np.array([q[r.model.names[j]] for j in range(1, r.model.njoints)]))
        M = [d.oMf[r.model.getFrameId(f, pin.FrameType.BODY)] for f in frames]
        rel.append(np.array([(M[0].inverse() * Mk).homogeneous for Mk in M[1:]]))
    np.testing.assert_allclose(rel[1], rel[0], atol=1e-12)


def test_reroot_refusals():
    """Re-rooting at a link the file lacks, or through a joint that cannot be reversed: one line naming it."""
    from parallel_dyn.errors import DescriptionError
    with pytest.raises(DescriptionError, match=r"robot.urdf: --root 'nolink': no such link$"):
        import_urdf(PLACO / "planar-2dof" / "robot.urdf", root_link="nolink")
    root = etree.fromstring('<robot name="r"><link name="a"/><link name="b"/><joint name="free" type="floating">'
                            '<parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(DescriptionError, match=r"f.urdf: --root 'b': the floating joint 'free' on the way to the "
                                               r"root cannot be reversed"):
        reroot(root, "b", "f.urdf")


# --- MJCF variants -------------------------------------------------------------------------------------
REFS = ("joint", "joint1", "joint2", "site", "site1", "site2", "body", "body1", "body2", "tendon", "target", "actuator",
        "objname", "refname")


def mjcf_renamed(xml, prefix=PREFIX):
    """Every named body, joint, site, geom, tendon, equality and actuator prefixed, and the references
    to them (classes, meshes and materials are another namespace: left alone)."""
    scopes = [xml.find("worldbody"), xml.find("tendon"), xml.find("equality"), xml.find("actuator"),
              xml.find("contact"), xml.find("sensor")]
    for scope in (s for s in scopes if s is not None):
        for el in scope.iter():
            if not isinstance(el.tag, str):
                continue
            if el.get("name"):
                el.set("name", prefix + el.get("name"))
            for a in REFS:
                if el.get(a):
                    el.set(a, prefix + el.get(a))


def mjcf_nested(xml):
    """The world's bodies nested under an extra body (an offset, turned mount), then `mjcf_reordered`."""
    world = xml.find("worldbody")
    mount = etree.Element("body", name="extra_mount", pos="0.12 -0.05 0.3", quat="0.9 0.1 -0.3 0.2")
    for b in world.findall("body"):
        world.remove(b)
        mount.append(b)
    world.append(mount)
    mjcf_reordered(xml)


def mjcf_reordered(xml):
    """The child bodies of the world and of every body in reverse order (other body, joint and dof numbers;
    keyframes dropped: their qpos follow the joint order)."""
    for key in xml.iter("keyframe"):
        key.getparent().remove(key)
    for body in [xml.find("worldbody")] + list(xml.find("worldbody").iter("body")):
        kids = body.findall("body")
        for b in kids:
            body.remove(b)
        for b in reversed(kids):
            body.append(b)


def mjcf_variant(tmp_path, src, *edits):
    xml = parsed(src)
    for e in edits:
        e(xml)
    return write(tmp_path, src.name, xml)


def import_spm_mjcf(path, prefix=""):
    from parallel_dyn.importers.mjcf import import_mjcf
    res = import_mjcf(path, actuated=[prefix + m for m in ("m1", "m2", "m3")])
    return res, robot_from_text(res.urdf_text, "spm")


@pytest.mark.skipif(not SPM_XML.is_file(), reason=f"peer model not found: {SPM_XML}")
def test_spm_mjcf_relaxed_where_cad_rounding_locks_it():
    """placo's SPM as MJCF, --actuated m1 m2 m3 of seven position servos: the two connects of each loop on
    one axis would be a revolute closure, but the tree's axes miss their common point by 0.1 um, which
    locks it (mobility 0 at round-off, 3 within the CAD tolerance); the import relaxes each loop to a
    masked point across the axis (logged) and the robot passes the URDF's checks: 3 DOF, m1-m3, FK o IK,
    FD(ID) (its joints' frictionloss applied in both)."""
    res, r = import_spm_mjcf(SPM_XML)
    assert [(c.spec.type, c.spec.axes) for c in r.closures] == [("masked_point", "xy")] * 2
    line, = [n for n in res.notes if n.startswith("CAD rounding locked the mechanism")]
    assert "mobility 0 at round-off, 3 within the CAD tolerance" in line and "'closing_m1_p2_1'" in line
    assert not any("warning: the mechanism is locked" in n for n in res.notes)
    assert any("left out" in n and "m1_p1" in n for n in res.notes)
    assert r.dry_friction[1].tolist() == [0.1] * 7
    check(r, 3, ("m1", "m2", "m3"))


@pytest.mark.skipif(not SPM_XML.is_file(), reason=f"peer model not found: {SPM_XML}")
def test_spm_mjcf_variant(tmp_path):
    """The SPM's MJCF renamed, nested under a turned mount, its bodies' order reversed and a closing site
    moved by 0.3 um: relaxed the same way, the gap closed and logged; the same robot (FK o IK, FD(ID)) and
    the same task pose for the same motor angles, the mount aside."""
    def gap(xml):
        s = next(s for s in xml.iter("site") if s.get("name") == PREFIX + "closing_m1_p2_2")
        pos = np.fromstring(s.get("pos"), sep=" ") + GAP * np.array([1.0, -1.0, 1.0]) / np.sqrt(3)
        s.set("pos", " ".join(repr(float(v)) for v in pos))
    res, r = import_spm_mjcf(mjcf_variant(tmp_path, SPM_XML, mjcf_renamed, mjcf_nested, gap), PREFIX)
    assert any(n.startswith("CAD rounding locked the mechanism") for n in res.notes)
    assert any(n.startswith("CAD tolerance") and "'eq0'" in n for n in res.notes)
    check(r, 3, [PREFIX + m for m in ("m1", "m2", "m3")])


@pytest.mark.skipif(not GRIPPER.is_file(), reason=f"peer model not found: {GRIPPER}")
def test_gripper_variant(tmp_path):
    """The 2F-85 renamed, nested under a turned mount, its bodies' order reversed: 3 DOF, the one actuator on
    the tendon, two closures and the coupling, closed at round-off; the same joint-space mass matrix as
    the original's import at home (by joint name)."""
    from parallel_dyn.importers.mjcf import import_mjcf
    pads = ["right_pad", "left_pad"]
    ref = robot_from_text(import_mjcf(GRIPPER, task=pads).urdf_text, "2f85")
    path = mjcf_variant(tmp_path, GRIPPER, mjcf_renamed, mjcf_nested)
    r = robot_from_text(import_mjcf(path, task=[PREFIX + p for p in pads]).urdf_text, "2f85 variant")
    assert (r.nv, r.n_act, len(r.closures), len(r.couplings), r.tendon_actuated) == (8, 1, 2, 1, True)
    check(r, 3, [PREFIX + j for j in ref.actuated_joints], fully_actuated=False)
    rd, d0 = r.create_data(), ref.create_data()
    q, q0 = C.assemble(r, rd), C.assemble(ref, d0)
    perm = [r.joint_v_index(PREFIX + ref.model.names[j]) for j in range(1, ref.model.njoints)]
    M = pin.crba(r.model, rd.data, q)[np.ix_(perm, perm)]
    np.testing.assert_allclose(M, pin.crba(ref.model, d0.data, q0), atol=1e-12 * np.abs(M).max())


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE}")
def test_cassie_variant(tmp_path):
    """Cassie renamed and its bodies reordered (its free joint must stay at the top: not nested): 10
    motors, 4 closures, its 4 sprung DOFs unactuated, closed."""
    from parallel_dyn.importers.mjcf import import_mjcf
    r = robot_from_text(import_mjcf(mjcf_variant(tmp_path, CASSIE, mjcf_renamed, mjcf_reordered)).urdf_text, "cassie")
    assert (r.n_act, len(r.closures), len(K.unactuated_dofs(r))) == (10, 4, 4)
    rd = r.create_data()
    assert np.abs(C.residual(r, rd, C.assemble(r, rd))).max() < 1e-12
