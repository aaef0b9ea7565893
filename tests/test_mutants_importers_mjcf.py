"""parallel_dyn.importers.mjcf against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent reference: MuJoCo itself. Each hand-written MJCF is compiled by MuJoCo and the import is
checked against the compiled model at random configurations: every body's and site's world pose
(Pinocchio's forward kinematics of the imported tree against mj_kinematics), the joint-space mass
matrix (pin.crba with the imported armature against mj_fullM), the joint ranges, damping, frictionloss,
stiffness and springref, and the closures' anchors against the points MuJoCo's equalities join (the
connects' second anchors and the welds' relative poses MuJoCo computes at compile time). The visuals,
the notes and every error message are checked word for word against the numbers written in the MJCF.
Equivalent mutants: tools/equivalent_mutants.md."""
import warnings
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from parallel_dyn import closure
from parallel_dyn.errors import DescriptionError
from parallel_dyn.importers import common, mjcf as I
from parallel_dyn.importers.mjcf import import_mjcf
from parallel_dyn.robot import robot_from_text

OBJ = mujoco.mjtObj

# A serial tree with what a body can carry: a hinge off the body's origin with ref, range, damping,
# armature and a spring; a slide and a hinge on one body (a chain), a ball with armature and damping off
# the origin, a body without joint or mass, rotated inertias, sites, geoms of every primitive type.
TREE = """<mujoco model="tree"><compiler angle="radian"/>
<worldbody>
 <geom type="plane" size="1 1 0.1"/>
 <body name="base" pos="0.1 0.2 0.3" quat="0.9 0.1 0.3 0.2">
  <inertial pos="0.01 0.02 0.03" quat="0.8 0.2 0.1 0.4" mass="1.5" diaginertia="0.01 0.02 0.03"/>
  <joint name="h1" type="hinge" axis="0.3 0.4 0.866" pos="0.05 -0.02 0.01" ref="0.3" range="-1 2" damping="0.2"
         armature="0.05" stiffness="3" springref="0.4"/>
  <geom type="box" size="0.1 0.2 0.3" pos="0.01 0.02 0.03" quat="0.7 0.1 0.2 0.3" mass="0"/>
  <geom type="sphere" size="0.05" mass="0"/>
  <body name="arm" pos="0.3 0 0" quat="0.6 0.0 0.8 0.0">
   <inertial pos="0.1 0 0.02" mass="0.7" fullinertia="0.003 0.004 0.005 0.0005 -0.0002 0.0001"/>
   <joint name="s1" type="slide" axis="1 1 0" pos="0 0.1 0" ref="0.05" frictionloss="0.3" range="-0.2 0.3"/>
   <joint name="h2" type="hinge" axis="0 0 1" pos="0.02 0 0" ref="-0.2"/>
   <geom type="cylinder" size="0.02 0.1" mass="0"/>
   <geom type="capsule" size="0.03 0.2" pos="0 0 0.1" mass="0"/>
   <site name="tool_site" pos="0.1 0.05 0" quat="0.5 0.5 0.5 0.5"/>
   <body name="wrist" pos="0 0 0.2">
    <inertial pos="0.01 0.02 0.05" mass="0.3" diaginertia="0.001 0.002 0.0015"/>
    <joint name="b" type="ball" armature="0.01" damping="0.1" pos="0.01 0 0.02"/>
    <geom type="ellipsoid" size="0.01 0.04 0.02" mass="0"/>
    <body name="end_effector" pos="0.1 0 0" quat="0.8 0.6 0 0">
      <site name="task" pos="0.02 0 0"/>
    </body>
   </body>
  </body>
 </body>
</worldbody>
<actuator><motor joint="h1" gear="2" ctrlrange="-3 1"/><motor joint="s1"/><motor joint="h2" name="m2" gear="-0.5"/>
</actuator>{extra}
</mujoco>"""

# A parallelogram four-bar in the x-z plane: crank (motor) and rocker vertical, 0.4 apart, the coupler
# between their tops; closed at qpos0 by the equalities given.
FOURBAR = """<mujoco model="fourbar"><compiler angle="radian"/><worldbody>
 <body name="crank"><joint name="qa" axis="0 1 0"/><inertial pos="0 0 0.05" mass="0.2" diaginertia="1e-4 1e-4 1e-4"/>
  <body name="coupler" pos="0 0 0.1"><joint name="qb" axis="0 1 0"/>
   <inertial pos="0.2 0 0" mass="0.3" diaginertia="1e-4 1e-3 1e-3"/>
   <site name="cs" pos="0.4 0 0"/><site name="effector" pos="0.2 0 0.05"/></body></body>
 <body name="rocker" pos="0.4 0 0"><joint name="qc" axis="0 1 0"/><inertial pos="0 0 0.05" mass="0.2" diaginertia="1e-4 1e-4 1e-4"/>
  <site name="rs" pos="0 0 0.1"/></body>
</worldbody><equality>{eq}</equality><actuator><motor joint="qa"/>{act}</actuator>{extra}</mujoco>"""

# a one-link arm: the smallest model that imports
ONE = ('<mujoco><worldbody><body name="b"><joint name="j" axis="0 1 0"/><inertial pos="0.1 0 0" mass="0.5" '
       'diaginertia="1e-3 1e-3 1e-3"/><site name="task" pos="0.3 0 0"/></body></worldbody>'
       '<actuator><motor joint="j"/></actuator>{extra}</mujoco>')


def write(tmp_path, text, name="m.xml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def imp(tmp_path, text, **kw):
    return import_mjcf(write(tmp_path, text), **kw)


def load(res, name="m"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robot_from_text(res.urdf_text, name)


def root(res):
    return etree.fromstring(res.urdf_text)


def compiled(text):
    m = mujoco.MjModel.from_xml_string(text)
    return m, mujoco.MjData(m)


def name_of(m, obj, i):
    return mujoco.mj_id2name(m, obj, i)


def writer(text, base="fixed", path="/models/m.xml"):
    """The import's writer of the compiled `text` after its bodies (MuJoCo's data at qpos0)."""
    m, d = compiled(text)
    mujoco.mj_kinematics(m, d)
    w = I._Writer(m, Path(path), base, I.ImportResult(""))
    w.bodies()
    return w, m, d


def probe(w, task):
    """The robot of the writer's description (a task on frame `task`), before the import's finish."""
    return common._probe(w.root, "probe", [task])


def pin_q(r, m, qpos):
    """The imported robot's q of MuJoCo's qpos, joints matched by name (a ball's w x y z -> x y z w)."""
    q = pin.neutral(r.model)
    for j in range(m.njnt):
        a, jm = m.jnt_qposadr[j], r.model.joints[r.model.getJointId(name_of(m, OBJ.mjOBJ_JOINT, j))]
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            q[jm.idx_q:jm.idx_q + 4] = qpos[a + 1:a + 4].tolist() + [qpos[a]]
        else:
            q[jm.idx_q] = qpos[a]
    return q


def pin_v_index(r, m, j):
    return r.model.joints[r.model.getJointId(name_of(m, OBJ.mjOBJ_JOINT, j))].idx_v


def random_states(m, d, n=3, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d.qpos[:] = rng.uniform(-1, 1, m.nq)
        mujoco.mj_normalizeQuat(m, d.qpos)
        mujoco.mj_forward(m, d)
        yield d


def world(r, q):
    data = r.model.createData()
    pin.framesForwardKinematics(r.model, data, q)
    return data


def assert_same_kinematics_and_inertia(r, text):
    """Every body's and site's world pose and the mass matrix of the import are MuJoCo's (random qpos)."""
    m, d = compiled(text)
    for d in random_states(m, d):
        q = pin_q(r, m, d.qpos)
        data = world(r, q)
        for b in range(1, m.nbody):
            M = data.oMf[r.model.getFrameId(name_of(m, OBJ.mjOBJ_BODY, b))]
            np.testing.assert_allclose(M.translation, d.xpos[b], atol=1e-12)
            np.testing.assert_allclose(M.rotation, d.xmat[b].reshape(3, 3), atol=1e-12)
        for s in range(m.nsite):
            M = data.oMf[r.model.getFrameId(name_of(m, OBJ.mjOBJ_SITE, s))]
            np.testing.assert_allclose(M.translation, d.site_xpos[s], atol=1e-12)
            np.testing.assert_allclose(M.rotation, d.site_xmat[s].reshape(3, 3), atol=1e-12)
        Mm = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, Mm, d.qM) if hasattr(d, "qM") else mujoco.mj_fullM(m, d, Mm)
        perm = [pin_v_index(r, m, j) + k for j in range(m.njnt) for k in range(3 if m.jnt_type[j] == 1 else 1)]
        Mp = pin.crba(r.model, data, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(Mp[np.ix_(perm, perm)], Mm, atol=1e-14)


# --- the tree: kinematics, inertia, joint data, motors, notes ---------------------------------------------

@pytest.fixture
def tree(tmp_path):
    """The tree imported (again for each test: mutmut runs a mutant against the tests whose own run calls
    the mutated function, a module fixture's calls count for its first test only)."""
    res = imp(tmp_path, TREE.format(extra=""))
    return res, load(res, "tree")


def test_the_tree_has_mujocos_kinematics_and_mass_matrix(tree):
    assert_same_kinematics_and_inertia(tree[1], TREE.format(extra=""))


def test_the_tree_keeps_ranges_damping_friction_springs_and_armature(tree):
    res, r = tree
    m, _ = compiled(TREE.format(extra=""))
    lo, hi = r.model.lowerPositionLimit, r.model.upperPositionLimit
    for j in range(m.njnt):
        iv = pin_v_index(r, m, j)
        n = 3 if m.jnt_type[j] == 1 else 1
        np.testing.assert_array_equal(r.model.armature[iv:iv + n], m.dof_armature[m.jnt_dofadr[j]:m.jnt_dofadr[j] + n])
        if m.jnt_type[j] != 1:
            iq = r.model.joints[r.model.getJointId(name_of(m, OBJ.mjOBJ_JOINT, j))].idx_q
            if m.jnt_limited[j]:
                assert (lo[iq], hi[iq]) == tuple(m.jnt_range[j])
            else:
                assert lo[iq] == -np.inf and hi[iq] == np.inf
    iq, iv, k, q0, damping = r.springs  # h1: spring and damper; the ball: damper on its three velocities
    h1, ball = r.joint_v_index("h1"), r.joint_v_index("b")
    assert iv.tolist() == [h1, ball, ball + 1, ball + 2]
    assert k.tolist() == [3.0, 0.0, 0.0, 0.0] and q0.tolist() == [0.4, 0.0, 0.0, 0.0]
    assert damping.tolist() == [0.2, 0.1, 0.1, 0.1]
    assert r.dry_friction[0].tolist() == [r.joint_v_index("s1")] and r.dry_friction[1].tolist() == [0.3]
    el = root(res)
    assert [c.tag for c in el.find("joint[@name='h1']")] == ["origin", "parent", "child", "axis", "dynamics", "limit"]
    assert dict(el.find("joint[@name='h1']/dynamics").attrib) == {"damping": "0.2", "friction": "0.0"}
    assert dict(el.find("joint[@name='s1']/dynamics").attrib) == {"damping": "0.0", "friction": "0.3"}
    assert el.find("joint[@name='h2']/dynamics") is None
    assert dict(el.find("joint[@name='h2']/limit").attrib) == {"effort": "1e9", "velocity": "1e9"}
    assert dict(el.find("spring").attrib) == {"joint": "h1", "stiffness": "3.0", "reference": "0.4"}
    assert [dict(a.attrib) for a in el.findall("armature")] == [{"joint": "h1", "value": "0.05"},
                                                                 {"joint": "b", "value": "0.01"}]


def test_the_tree_joints_links_and_frames_are_named_as_documented(tree):
    el = root(tree[0])
    joints = [(j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"))
              for j in el.findall("joint")]
    assert joints == [
        ("h1", "revolute", "world", "base_h1_link"), ("base_offset", "fixed", "base_h1_link", "base"),
        ("s1", "prismatic", "base", "arm_s1_link"), ("h2", "revolute", "arm_s1_link", "arm_h2_link"),
        ("arm_offset", "fixed", "arm_h2_link", "arm"),
        ("b_x", "revolute", "arm", "wrist_b_x_link"), ("b_y", "revolute", "wrist_b_x_link", "wrist_b_y_link"),
        ("b_z", "revolute", "wrist_b_y_link", "wrist_b_z_link"), ("wrist_offset", "fixed", "wrist_b_z_link", "wrist"),
        ("end_effector_fixed", "fixed", "wrist", "end_effector")]
    assert [j.find("axis").get("xyz") for j in el.findall("joint")[5:8]] == ["1.0 0.0 0.0", "0.0 1.0 0.0", "0.0 0.0 1.0"]
    assert dict(el.find("spherical_joint").attrib) == {"name": "b", "joints": "b_x b_y b_z"}
    assert [lk.get("name") for lk in el.findall("link")] == [
        "world", "base", "base_h1_link", "arm", "arm_s1_link", "arm_h2_link", "wrist", "wrist_b_x_link",
        "wrist_b_y_link", "wrist_b_z_link", "end_effector"]
    assert el.find("link[@name='end_effector']/inertial") is None and el.find("link[@name='base_h1_link']") is not None
    assert [f.get("name") for f in el.findall("frame")] == ["tool_site", "task"]
    assert [f.get("link") for f in el.findall("frame")] == ["arm", "end_effector"]


def test_the_tree_inertials_are_mujocos_rotated_to_the_body_frame(tree):
    m, _ = compiled(TREE.format(extra=""))
    el = root(tree[0])
    for b in (1, 2):
        inert = el.find(f"link[@name='{name_of(m, OBJ.mjOBJ_BODY, b)}']/inertial")
        assert inert.find("mass").get("value") == repr(float(m.body_mass[b]))
        assert dict(inert.find("origin").attrib) == {"xyz": " ".join(repr(float(x)) for x in m.body_ipos[b]),
                                                     "rpy": "0 0 0"}
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.body_iquat[b])
        R = R.reshape(3, 3)
        I = R @ np.diag(m.body_inertia[b]) @ R.T
        got = {k: float(v) for k, v in inert.find("inertia").attrib.items()}
        want = dict(ixx=I[0, 0], ixy=I[0, 1], ixz=I[0, 2], iyy=I[1, 1], iyz=I[1, 2], izz=I[2, 2])
        assert got == pytest.approx(want, abs=1e-15)
    arm = {k: float(v) for k, v in el.find("link[@name='arm']/inertial/inertia").attrib.items()}
    assert arm == pytest.approx(dict(ixx=0.003, iyy=0.004, izz=0.005, ixy=0.0005, ixz=-0.0002, iyz=0.0001), abs=1e-15)


def test_the_tree_visuals_are_its_primitive_geoms(tree):
    el = root(tree[0])
    shapes = [(lk.get("name"), v.find("geometry")[0].tag, dict(v.find("geometry")[0].attrib))
              for lk in el.findall("link") for v in lk.findall("visual")]
    assert shapes == [("base", "box", {"size": "0.2 0.4 0.6"}), ("base", "sphere", {"radius": "0.05"}),
                      ("arm", "cylinder", {"radius": "0.02", "length": "0.2"}),
                      ("arm", "cylinder", {"radius": "0.03", "length": "0.4"}),
                      ("wrist", "sphere", {"radius": "0.04"})]
    box = el.find("link[@name='base']/visual/origin")
    M = pin.SE3(pin.rpy.rpyToMatrix(*map(float, box.get("rpy").split())), np.array(box.get("xyz").split(), float))
    np.testing.assert_allclose(M.translation, [0.01, 0.02, 0.03])
    np.testing.assert_allclose(M.rotation, pin.Quaternion(0.7, 0.1, 0.2, 0.3).normalized().matrix(), atol=1e-15)
    assert el.find("link[@name='arm']/visual[2]/origin").get("xyz") == "0.0 0.0 0.1"


def test_the_tree_motors_and_notes(tree):
    res, r = tree
    assert r.actuated_joints == ("h1", "s1", "h2") and r.reduction.tolist() == [2.0, 1.0, -0.5]
    el = root(res)
    assert [t.find("actuator").get("name") for t in el.findall("transmission")] == ["actuator0", "actuator1", "m2"]
    # effort limit gear x ctrlrange: |2| x max(|-3|, |1|); no ctrlrange: unbounded
    assert [el.find(f"joint[@name='{j}']/limit").get("effort") for j in ("h1", "s1", "h2")] == ["6.0", "1e9", "1e9"]
    assert res.notes[:5] == [
        "armature kept on 2 joints",
        "joint springs kept as <spring> (they move; --lock JOINT makes one rigid): h1 (stiffness 3, reference 0.4)",
        "0 equalities as loop closures",
        "3 motors (gear -> mechanicalReduction, gear x ctrlrange -> joint effort limit)",
        "task frame(s): task"]
    # <home> from qpos0: the joints' ref, the ball's identity (x y z w)
    assert [(j.get("name"), j.get("value")) for j in el.findall("home/joint")] == [
        ("h1", "0.3"), ("s1", "0.05"), ("h2", "-0.2"), ("b", "0.0 0.0 0.0 1.0")]


def test_a_home_keyframe_is_the_home(tmp_path):
    keys = ('<keyframe><key name="first" qpos="0.1 0.1 0.1 1 0 0 0"/>'
            '<key name="home" qpos="0.5 0.02 0.1 0.8 0 0.6 0"/></keyframe>')
    el = root(imp(tmp_path, TREE.format(extra=keys)))
    assert [(j.get("name"), j.get("value")) for j in el.findall("home/joint")] == [
        ("h1", "0.5"), ("s1", "0.02"), ("h2", "0.1"), ("b", "0.0 0.6 0.0 0.8")]


TWO = """<mujoco><worldbody><body name="a"><joint name="ja" axis="0 1 0" damping="0.1" armature="0.2" stiffness="1"/>
 <inertial pos="0.1 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
 <body name="b" pos="0.2 0 0"><joint name="jb" axis="0 1 0" frictionloss="0.1" armature="0.3" stiffness="2"/>
  <inertial pos="0.1 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/><site name="task" pos="0.2 0 0"/></body></body>
</worldbody><actuator><motor joint="ja"/><motor joint="jb"/></actuator>
<keyframe><key name="home" qpos="0.1 0.2"/></keyframe></mujoco>"""


def test_locked_joints_lose_their_spring_armature_home_and_dynamics(tmp_path):
    res = imp(tmp_path, TWO, lock=["jb"], actuated=["ja"])
    el = root(res)
    assert [j.get("joint") for j in el.findall("spring")] == ["ja"]
    assert [j.get("joint") for j in el.findall("armature")] == ["ja"]
    assert [j.get("name") for j in el.findall("home/joint")] == ["ja"]
    assert el.find("joint[@name='jb']/dynamics") is None and el.find("joint[@name='ja']/dynamics") is not None
    assert el.find("joint[@name='jb']").get("type") == "fixed"
    assert "locked at 0 (now fixed joints): jb" in res.notes
    assert "motors left out (not in --actuated; their joints passive): actuator1" in res.notes
    r = load(res)
    assert r.actuated_joints == ("ja",) and r.model.armature.tolist() == [0.2] and r.q_home.tolist() == [0.1]
    el = root(imp(tmp_path, TWO))
    assert [j.get("joint") for j in el.findall("armature")] == ["ja", "jb"]
    assert [j.get("joint") for j in el.findall("spring")] == ["ja", "jb"]
    assert [j.get("value") for j in el.findall("home/joint")] == ["0.1", "0.2"]


def test_a_gravity_other_than_the_toolkits_is_noted(tmp_path):
    def notes(g):
        return [n for n in imp(tmp_path, ONE.format(extra=f'<option gravity="{g}"/>')).notes if "gravity" in n]
    assert notes("0 0 -9.81") == [] and notes("0 0 -9.8100000005") == []
    assert notes("0 0 -9.810000002") == ["gravity [0.0, 0.0, -9.810000002] not kept (the toolkit uses 0 0 -9.81)"]
    assert notes("0 1 -9.81") == ["gravity [0.0, 1.0, -9.81] not kept (the toolkit uses 0 0 -9.81)"]


# --- unnamed objects, names, task frames ---------------------------------------------------------------

def test_unnamed_bodies_joints_sites_and_motors_get_numbered_names():
    w, m, _ = writer('<mujoco><worldbody><body><joint axis="0 1 0"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
                     '<site pos="0.1 0 0"/><body name="body1_tool" pos="0.2 0 0"><joint name="a" axis="0 1 0"/>'
                     '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><site name="body1"/></body></body>'
                     '<body><joint type="slide"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody>'
                     '<actuator><motor joint="a"/><motor name="x" joint="a"/></actuator></mujoco>')
    assert w.links == ["world", "body1", "body1_tool", "body3"]
    assert [j.get("name") for j in w.root.findall("joint")] == ["body1_joint0", "a", "body3_joint2"]
    assert [f.get("name") for f in w.root.findall("frame")] == ["site0", "site_body1"]  # a site named as a link
    assert w.sites == {0: "site0", 1: "site_body1"} and {"site0", "site_body1", "body3"} <= w.frame_names
    assert w.default_tasks() == ["body1_tool"]  # ..._tool, one of TASK_NAMES
    w.actuators()
    assert [t.find("actuator").get("name") for t in w.root.findall("transmission")] == ["actuator0", "x"]


@pytest.mark.parametrize("sites,bodies,want", [
    ('<site name="task"/><site name="x_effector"/>', ("a_ee", "b"), ["task"]),
    ('<site name="x_effector"/><site name="y-effector"/>', ("a_foot", "b_foot"), ["a_foot", "b_foot"]),
    ('<site name="x_effector"/><site name="y-tcp"/><site name="ztool"/>', ("a", "b"), ["x_effector"]),
    ('<site name="y-tcp"/><site name="x_effectors"/>', ("a", "b"), ["y-tcp"]),
    ('<site name="y-tcp"/>', ("a-ee", "end_effector"), ["end_effector"]),
], ids=["site task", "bodies", "site", "site dash", "order of names"])
def test_default_task_frames(sites, bodies, want):
    a, b = bodies
    w, _, _ = writer(f'<mujoco><worldbody><body name="{a}"><joint name="j" axis="0 1 0"/><inertial pos="0.1 0 0" mass="1" '
                     f'diaginertia="1 1 1"/>{sites}<body name="{b}" pos="0.3 0 0"><joint name="k" axis="0 1 0"/>'
                     f'<inertial pos="0.1 0 0" mass="1" diaginertia="1 1 1"/></body></body></worldbody></mujoco>')
    assert w.default_tasks() == want


def test_a_task_named_task_that_is_a_body_is_not_the_site_task():
    w, _, _ = writer('<mujoco><worldbody><body name="task"><joint name="j" axis="0 1 0"/><inertial pos="0.1 0 0" '
                     'mass="1" diaginertia="1 1 1"/><site name="tip_tool" pos="0.2 0 0"/></body></worldbody></mujoco>')
    assert w.default_tasks() == ["tip_tool"]


def test_no_task_frame_and_an_unknown_one_are_refused(tmp_path):
    text = ONE.format(extra="").replace('name="task"', 'name="tip"')
    p = write(tmp_path, text)
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == (f"{p}: no site 'task' and no body named ...effector / end_effector / ee / tool / tcp / "
                            f"foot; give the task frame (--task)")
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p, task=["tap"])
    assert str(e.value) == f"{p}: task frame 'tap' is not a body or site"
    res = import_mjcf(p, task=["tip", "b"], coordinates=["x", "z"])
    assert "task frame(s): tip, b" in res.notes and [t.link for t in load(res).tasks] == ["tip", "b"]


# --- files: missing, broken, includes, meshes ----------------------------------------------------------

def test_missing_broken_and_uncompilable_files_are_refused_naming_them(tmp_path):
    with pytest.raises(DescriptionError) as e:
        import_mjcf(tmp_path / "no.xml")
    assert str(e.value) == f"{tmp_path / 'no.xml'}: no such file"
    p = write(tmp_path, "<mujoco><worldbody>")
    try:
        etree.parse(str(p))
    except etree.XMLSyntaxError as err:
        want = f"{p}: not well-formed XML: {err}"
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == want
    p = write(tmp_path, '<mujoco><worldbody><body><joint type="nonsense"/></body></worldbody></mujoco>')
    try:
        mujoco.MjModel.from_xml_string(p.read_text())
    except ValueError as err:
        words = " ".join(str(err).split())
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == f"{p}: MuJoCo cannot compile the model: {words}" and "\n" not in str(e.value)


def test_includes_are_read_from_the_including_files_folder_in_place(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "arm.xml").write_text(
        '<mujoco><body name="a" pos="0 0 0.1"><joint name="ja" axis="0 1 0"/><inertial pos="0 0 0" mass="1" '
        'diaginertia="1 1 1"/></body><include file="tip.xml"/></mujoco>')
    (tmp_path / "parts" / "tip.xml").write_text(
        '<body name="c" pos="0 0 0.3"><joint name="jc" axis="0 1 0"/><inertial pos="0 0 0" mass="1" '
        'diaginertia="1 1 1"/><site name="task"/></body>')  # not a <mujoco> root: the element itself
    p = write(tmp_path, '<mujoco><worldbody><body name="first" pos="0 0 0.2"><joint name="j0" axis="0 1 0"/>'
                        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body><include file="parts/arm.xml"/>'
                        '<body name="last"><joint name="jl" axis="0 1 0"/><inertial pos="0 0 0" mass="1" '
                        'diaginertia="1 1 1"/></body></worldbody><actuator><motor joint="ja"/></actuator></mujoco>')
    xml = I._resolve_includes(p, set())
    assert [b.get("name") for b in xml.find("worldbody")] == ["first", "a", "c", "last"]
    w, _, _ = writer(etree.tostring(xml, encoding="unicode"))
    assert w.links == ["world", "first", "a", "c", "last"]


def test_include_cycles_and_missing_includes_are_refused(tmp_path):
    a = write(tmp_path, '<mujoco><include file="b.xml"/></mujoco>', "a.xml")
    b = write(tmp_path, '<mujoco><include file="a.xml"/></mujoco>', "b.xml")
    with pytest.raises(DescriptionError) as e:
        import_mjcf(a)
    assert str(e.value) == f"{a.resolve()}: included twice (an include cycle)"
    (tmp_path / "sub").mkdir()
    c = write(tmp_path, '<mujoco><include file="a.xml"/></mujoco>', "sub/c.xml")
    with pytest.raises(DescriptionError) as e:
        import_mjcf(c)
    assert str(e.value) == (f"{c.resolve()}: <include file='a.xml'>: no such file next to the model "
                            f"({c.resolve().parent})")
    n = write(tmp_path, '<mujoco><include/></mujoco>', "n.xml")
    with pytest.raises(DescriptionError) as e:
        import_mjcf(n)
    assert str(e.value) == f"{n.resolve()}: <include file=None>: no such file next to the model ({tmp_path.resolve()})"
    d = write(tmp_path, '<mujoco><include file="sub"/></mujoco>', "d.xml")  # a folder, not a file
    with pytest.raises(DescriptionError, match=r"<include file='sub'>: no such file next to the model"):
        import_mjcf(d)
    assert b.exists()


def test_an_unreadable_include_is_refused_naming_it(tmp_path, monkeypatch):
    p = write(tmp_path, ONE.format(extra=""))
    real = etree.parse

    def parse(f, *a, **kw):
        raise OSError("Permission denied") if f == str(p.resolve()) else real(f, *a, **kw)
    monkeypatch.setattr(I.etree, "parse", parse)
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == f"{p.resolve()}: cannot read: Permission denied"


def test_files_next_to_the_model_are_stripped_and_counted():
    xml = etree.fromstring(
        '<mujoco><compiler meshdir="m" texturedir="t" assetdir="a" angle="radian"/><asset><mesh name="m1" file="a.stl"/>'
        '<mesh name="m2" file="b.stl"/><texture name="t" file="t.png"/><hfield name="h" file="h.png"/>'
        '<skin file="s.skn"/><material name="mat" texture="t" rgba="1 0 0 1"/><material name="plain"/></asset>'
        '<asset><mesh file="c.stl"/></asset><worldbody><body name="flex"><flexcomp name="fc" type="mesh" file="f.obj"/></body><geom type="mesh" mesh="m1"/><geom mesh="m2"/><geom type="hfield" hfield="h"/>'
        '<geom type="sdf"/><geom type="box" size="1 1 1" material="mat"/><body><geom type="sphere" size="1"/>'
        '<geom type="mesh"/></body></worldbody></mujoco>')
    assert I._strip_files(xml) == 3 + 5  # three mesh assets, five geoms
    assert [el.tag for a in xml.iter("asset") for el in a] == ["material", "material"]
    assert xml.find("worldbody/body/flexcomp").get("type") == "mesh"  # not a geom: left for MuJoCo to refuse
    assert dict(xml.find("asset/material").attrib) == {"name": "mat", "rgba": "1 0 0 1"}
    assert [g.get("type") for g in xml.iter("geom")] == ["box", "sphere"]
    assert dict(xml.find("compiler").attrib) == {"angle": "radian"}
    assert I._strip_files(etree.fromstring("<mujoco><worldbody/></mujoco>")) == 0


def test_an_import_with_meshes_notes_them_and_keeps_the_rest(tmp_path):
    res = imp(tmp_path, ONE.format(extra="").replace(
        "<worldbody>", '<asset><mesh name="x" file="x.stl"/></asset><worldbody><geom type="mesh" mesh="x"/>'))
    assert res.notes[0] == "2 mesh geoms/assets dropped (files not read: visual only, explicit inertials kept)"
    assert not any("dropped (files" in n for n in imp(tmp_path, ONE.format(extra="")).notes)


# --- joints: errors, free joints ------------------------------------------------------------------------

def test_a_negative_armature_is_refused_naming_the_joint(tmp_path):
    p = write(tmp_path, ONE.format(extra="").replace('axis="0 1 0"', 'axis="0 1 0" armature="-0.25"'))
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == f"{p}: joint 'j': negative armature -0.25 (a reflected inertia is >= 0)"
    p = write(tmp_path, TREE.format(extra="").replace('armature="0.01"', 'armature="-0.5"'))
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    assert str(e.value) == f"{p}: joint 'b': negative armature -0.5 (a reflected inertia is >= 0)"
    p = write(tmp_path, ONE.format(extra="").replace('axis="0 1 0"', 'axis="0 1 0" armature="0"'))
    assert load(import_mjcf(p)).model.armature.tolist() == [0.0]


FREE = """<mujoco><worldbody>
 <body name="trunk" pos="0.1 0.2 0.5" quat="0.8 0 0.6 0"><freejoint name="root"/><inertial pos="0 0 0" mass="2" diaginertia="0.1 0.1 0.1"/>
  <body name="leg" pos="0 0 -0.1"><joint name="hip" axis="0 1 0"/><inertial pos="0 0 -0.1" mass="0.5" diaginertia="1e-3 1e-3 1e-3"/>
   <site name="foot" pos="0 0 -0.3"/></body></body>
 <body name="plate" pos="1 0 0"><freejoint/><inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/></body>
</worldbody><actuator><motor joint="hip"/></actuator></mujoco>"""


def test_a_free_base_with_motors_is_welded_at_its_pose_and_a_free_body_without_floats():
    w, m, d = writer(FREE)
    j = w.root.find("joint[@name='trunk_fixed']")
    assert j.get("type") == "fixed" and j.find("parent").get("link") == "world"
    assert w.result.notes[0] == "free joint 'root' of 'trunk' welded to the world at its pose (--base floating keeps it)"
    assert w.locked == {0: None} and sorted(w.joint_names.values()) == ["hip"]
    plate = w.root.find("joint[@name='plate_free2']")
    assert plate.get("type") == "floating" and plate.find("parent").get("link") == "world"
    assert plate.find("limit") is None and plate.find("axis") is None
    r = probe(w, "foot")
    data = world(r, pin.neutral(r.model))
    for b in (1, 2, 3):  # the welded trunk, its leg and the floating plate at neutral: MuJoCo's qpos0 poses
        M = data.oMf[r.model.getFrameId(name_of(m, OBJ.mjOBJ_BODY, b))]
        np.testing.assert_allclose(M.homogeneous, I.d_pose_data(d, b), atol=1e-12)
    np.testing.assert_allclose(I.d_pose(m, 1), I.d_pose_data(d, 1), atol=0)
    w, _, _ = writer(FREE, base="floating")
    assert w.root.find("joint[@name='root']").get("type") == "floating" and w.root.find("joint[@name='trunk_fixed']") is None
    assert w.result.notes == [] and w.locked == {}
    w, _, _ = writer(FREE.replace('<motor joint="hip"/>', ""))  # no motor under the trunk: it floats
    assert w.root.find("joint[@name='root']").get("type") == "floating"


# --- closures -------------------------------------------------------------------------------------------

def anchors_world(r, q, c):
    data = world(r, q)
    return [(data.oMi[j1] * M1, data.oMi[j2] * M2) for j1, M1, j2, M2, _ in r.anchor_pairs(c.spec)]


def fourbar(tmp_path, eq, act="", extra="", **kw):
    text = FOURBAR.format(eq=eq, act=act, extra=extra)
    res = imp(tmp_path, text, **kw)
    return res, load(res), compiled(text)


def test_a_connect_between_bodies_joins_the_points_mujoco_joins(tmp_path):
    res, r, (m, d) = fourbar(tmp_path, '<connect name="c" body1="coupler" body2="rocker" anchor="0.4 0 0.01"/>')
    (c,) = r.closures
    assert c.spec.type == "spherical" and c.spec.name == "c"
    for d in random_states(m, d):
        (A1, A2), = anchors_world(r, pin_q(r, m, d.qpos), c)
        np.testing.assert_allclose(A1.translation, d.xpos[2] + d.xmat[2].reshape(3, 3) @ m.eq_data[0][:3], atol=1e-12)
        np.testing.assert_allclose(A2.translation, d.xpos[3] + d.xmat[3].reshape(3, 3) @ m.eq_data[0][3:6], atol=1e-12)
    assert res.notes[0] == "1 equalities as loop closures"
    assert assert_same_kinematics_and_inertia(r, FOURBAR.format(eq="", act="", extra="")) is None


def closures_of(eq, extra=""):
    """(writer, robot, MuJoCo model) of the four-bar with the equalities `eq`, before the import's finish."""
    text = FOURBAR.format(eq=eq, act="", extra=extra)
    w, m, d = writer(text)
    w.equalities(d)
    return w, probe(w, "effector"), m


def test_connects_and_welds_to_the_world_swap_their_links():
    w, r, m = closures_of('<connect body1="world" body2="rocker" anchor="0.4 0 0.1"/>'
                          '<weld body1="world" body2="crank" relpose="0.1 0 0 1 0 0 0"/>'
                          '<connect body1="coupler" body2="world" anchor="0.4 0 0"/>')
    c1, c2, c3 = r.closures
    assert (c1.spec.link1.link, c1.spec.link2.link, c1.spec.type) == ("rocker", "world", "spherical")
    assert (c2.spec.link1.link, c2.spec.link2.link, c2.spec.type) == ("crank", "world", "weld")
    assert (c3.spec.link1.link, c3.spec.link2.link, c3.spec.type) == ("coupler", "world", "spherical")
    d = mujoco.MjData(m)
    for d in random_states(m, d):
        q = pin_q(r, m, d.qpos)
        (A1, A2), = anchors_world(r, q, c1)
        np.testing.assert_allclose(A1.translation, d.xpos[3] + d.xmat[3].reshape(3, 3) @ m.eq_data[0][3:6], atol=1e-12)
        np.testing.assert_allclose(A2.translation, m.eq_data[0][:3], atol=1e-12)
        (W1, W2), = anchors_world(r, q, c2)  # the world's frame at relpose^-1 on the crank, the world's origin
        rel = np.eye(4)
        rel[:3, 3] = m.eq_data[1][3:6]
        np.testing.assert_allclose(W1.homogeneous, I.d_pose_data(d, 1) @ np.linalg.inv(rel), atol=1e-12)
        np.testing.assert_allclose(W2.homogeneous, np.eye(4), atol=1e-12)
        (B1, B2), = anchors_world(r, q, c3)
        np.testing.assert_allclose(B1.translation, d.xpos[2] + d.xmat[2].reshape(3, 3) @ m.eq_data[2][:3], atol=1e-12)
        np.testing.assert_allclose(B2.translation, m.eq_data[2][3:6], atol=1e-12)
    assert w.result.notes[-1] == "3 equalities as loop closures"


def test_a_weld_between_bodies_holds_mujocos_relative_pose(tmp_path):
    for eq in ('<weld body1="coupler" body2="rocker"/>', '<weld body1="coupler" body2="rocker" relpose="0.4 0 -0.1 1 0 0 0"/>'):
        _, r, (m, d) = fourbar(tmp_path, eq)
        (c,) = r.closures
        rel = np.eye(4)
        rel[:3, 3] = m.eq_data[0][3:6]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.eq_data[0][6:10])
        rel[:3, :3] = R.reshape(3, 3)
        for d in random_states(m, d):
            (A1, A2), = anchors_world(r, pin_q(r, m, d.qpos), c)
            np.testing.assert_allclose(A1.homogeneous, I.d_pose_data(d, 2) @ rel, atol=1e-12)
            np.testing.assert_allclose(A2.homogeneous, I.d_pose_data(d, 3), atol=1e-12)


def test_connects_and_welds_between_sites_are_closures_between_their_frames(tmp_path):
    res, r, _ = fourbar(tmp_path, '<connect site1="cs" site2="rs"/>')
    assert [(c.spec.type, c.spec.link1.link, c.spec.link2.link) for c in r.closures] == [("spherical", "cs", "rs")]
    res, r, _ = fourbar(tmp_path, '<weld name="w" site1="rs" site2="cs"/>')
    assert [(c.spec.type, c.spec.name, c.spec.link1.link, c.spec.link2.link) for c in r.closures] == [
        ("weld", "w", "rs", "cs")]


def test_two_connects_on_one_axis_are_one_revolute_closure_on_it(tmp_path):
    eq = ('<connect name="p" body1="coupler" body2="rocker" anchor="0.4 -0.05 0"/>'
          '<connect name="near" body1="coupler" body2="rocker" anchor="0.4 -0.0495 0"/>'
          '<connect name="n" body1="coupler" body2="rocker" anchor="0.4 0.07 0"/>')
    res, r, (m, d) = fourbar(tmp_path, eq)
    assert [c.spec.type for c in r.closures] == ["revolute", "spherical"]
    c = r.closures[0]
    assert (c.spec.name, c.spec.axis_length) == ("p", pytest.approx(0.12, abs=1e-15))
    for d in random_states(m, d):
        pairs = anchors_world(r, pin_q(r, m, d.qpos), c)
        for (A1, A2), e in zip(pairs, (0, 2)):
            np.testing.assert_allclose(A1.translation, d.xpos[2] + d.xmat[2].reshape(3, 3) @ m.eq_data[e][:3], atol=1e-12)
            np.testing.assert_allclose(A2.translation, d.xpos[3] + d.xmat[3].reshape(3, 3) @ m.eq_data[e][3:6], atol=1e-12)
    assert res.notes[0] == "3 equalities as loop closures (1 revolute closures from two connects on one axis: p + n)"
    w, m, d = writer(FOURBAR.format(eq=eq, act="", extra=""))
    w.equalities(d)
    forms = w.hinges["p"]
    assert [f[1] for f in forms] == ["a masked point at 'coupler' [0.4, -0.05, 0.0] across the axis",
                                     "a masked point at 'coupler' [0.4, 0.07, 0.0] across the axis"]
    el = forms[1][0]
    assert dict(el.attrib) == {"name": "p", "type": "masked_point", "axes": "xy"}
    assert [dict(x.attrib) for x in el] == [{"link": "coupler", **I._axis_anchor(np.array([0.4, 0.07, 0]),
                                                                                  np.array([0.4, -0.05, 0]))},
                                            {"link": "rocker", "xyz": I.fmt(m.eq_data[2][3:6])}]
    assert w.site_closures == []


def test_two_site_connects_on_one_axis(tmp_path):
    extra = ""
    text = FOURBAR.format(eq='<connect site1="cs" site2="rs"/><connect site1="cs2" site2="rs2"/>', act="", extra=extra)
    text = text.replace('<site name="cs" pos="0.4 0 0"/>', '<site name="cs" pos="0.4 0 0"/><site name="cs2" pos="0.4 0.1 0"/>')
    text = text.replace('<site name="rs" pos="0 0 0.1"/>', '<site name="rs" pos="0 0 0.1"/><site name="rs2" pos="0 0.1 0.1"/>')
    res = imp(tmp_path, text)
    r = load(res)
    assert [(c.spec.type, c.spec.link1.link, c.spec.axis_length) for c in r.closures] == [("revolute", "coupler", 0.1)]
    m, d = compiled(text)
    mujoco.mj_kinematics(m, d)
    w = I._Writer(m, tmp_path / "m.xml", "fixed", I.ImportResult(""))
    w.bodies()
    w.equalities(d)
    assert w.site_closures == ["eq0"] and [f[1] for f in w.hinges["eq0"]] == [
        "a masked point at 'cs' across the axis", "a masked point at 'cs2' across the axis"]


COUPLED = ('<connect site1="cs" site2="rs"/><joint name="jc" joint1="qc" joint2="qa" polycoef="0 1 0 0 0"/>'
           '<joint joint1="qb" joint2="qa" polycoef="0 -1 0 0 0"/>')


def refs(text):
    """The four-bar's joints given refs (qa 0.3, qb 0.25, qc 0): MuJoCo's qpos0, the couplings' origin."""
    return text.replace('<joint name="qa" axis="0 1 0"/>', '<joint name="qa" axis="0 1 0" ref="0.3"/>').replace(
        '<joint name="qb" axis="0 1 0"/>', '<joint name="qb" axis="0 1 0" ref="0.25"/>')


def test_joint_equalities_are_written_about_qpos0():
    w, m, d = writer(refs(FOURBAR.format(eq=COUPLED, act="", extra="")))
    w.equalities(d)
    assert [(c.get("origin"), c.get("with")) for c in w.root.findall("joint_coupling")] == [("0.0 0.3", "qa"),
                                                                                           ("0.25 0.3", "qa")]


def test_joint_equalities_are_couplings_and_others_are_dropped(tmp_path):
    # the parallelogram's joints: qc - 0 = qa - 0.3, qb - 0.25 = -(qa - 0.3)
    text = refs(FOURBAR.format(eq=COUPLED + '<connect name="off" site1="cs" site2="rs" active="false"/>'
                                            '<tendon name="te" tendon1="t1"/>',
                               act="", extra='<tendon><fixed name="t1"><joint joint="qa" coef="1"/></fixed></tendon>'))
    res = imp(tmp_path, text)
    el = root(res)
    assert [dict(c.attrib) for c in el.findall("joint_coupling")] == [
        {"name": "jc", "origin": "0.0 0.3", "joint": "qc", "polycoef": "0.0 1.0 0.0 0.0 0.0", "with": "qa"},
        {"name": "eq2", "origin": "0.25 0.3", "joint": "qb", "polycoef": "0.0 -1.0 0.0 0.0 0.0", "with": "qa"}]
    assert res.notes[0] == ("1 equalities as loop closures; 2 joint equalities as <joint_coupling>; dropped (inactive or "
                            "not connect/weld/joint): off, te")
    r = load(res)
    q = r.q_home.copy()
    for t in (0.1, -0.2):  # along the parallelogram's motion: the closure and both couplings hold
        q[[r.joint_q_index(j) for j in ("qa", "qb", "qc")]] = 0.3 + t, 0.25 - t, t
        assert np.abs(closure.residual(r, r.create_data(), q)).max() < 1e-12


def test_a_joint_equality_on_a_ball_is_refused_naming_it(tmp_path):
    text = TREE.format(extra='<equality><joint name="je" joint1="h2" joint2="b"/></equality>')
    with pytest.raises(ValueError):  # MuJoCo itself refuses it
        compiled(text)
    m, d = compiled(TREE.format(extra=""))
    w = I._Writer(m, tmp_path / "m.xml", "fixed", I.ImportResult(""))
    w.bodies()
    ball = mujoco.mj_name2id(m, OBJ.mjOBJ_JOINT, "b")
    with pytest.raises(DescriptionError) as e:
        w._coupling("je", 2, ball, np.zeros(11))
    assert str(e.value) == f"{tmp_path / 'm.xml'}: joint equality 'je': joint 'b' is not a hinge or slide of the tree"
    with pytest.raises(DescriptionError, match="joint equality 'je': joint 'b' is not"):
        w._coupling("je", ball, -1, np.zeros(11))
    w._coupling("ok", 2, -1, np.arange(11.0))
    assert dict(w.root.find("joint_coupling").attrib) == {"name": "ok", "origin": "-0.2 0.0", "joint": "h2",
                                                          "polycoef": "0.0 1.0 2.0 3.0 4.0"}


def test_axis_pairs_pair_distinct_points_between_the_same_bodies_in_order():
    p = {0: (1, np.zeros(3), 2, np.zeros(3)), 1: (1, np.array([0, 0, 5e-4]), 2, np.zeros(3)),
         2: (1, np.array([0, 0, 0.1]), 2, np.zeros(3)), 3: (2, np.zeros(3), 1, np.zeros(3)),
         4: (1, np.array([0, 0.0011, 0]), 2, np.zeros(3)), 5: (1, np.array([0, 0, 1.001e-3]), 2, np.zeros(3))}
    assert I._axis_pairs(p) == {0: 2, 2: None, 1: 4, 4: None}
    q = {0: p[0], 5: p[5], 7: (1, np.array([0, 0, 1e-3]), 2, np.zeros(3))}
    assert I._axis_pairs(q) == {0: 5, 5: None}
    assert I._axis_pairs({0: p[0], 9: (1, np.array([0, 0, 0.999e-3]), 2, np.zeros(3))}) == {}
    # exactly 1 mm apart is not "more than 1 mm": the next connect pairs
    assert I._axis_pairs({0: p[0], 7: q[7], 5: p[5]}) == {0: 5, 5: None}
    # the first connect without a partner left out, the next two pair up
    near = {0: p[0], 1: (1, np.array([0, 0, -0.9e-3]), 2, np.zeros(3)), 2: (1, np.array([0, 0, 0.9e-3]), 2, np.zeros(3))}
    assert I._axis_pairs(near) == {1: 2, 2: None}


@pytest.mark.parametrize("p,p_other", [([0.1, 0.2, 0.3], [0.4, -0.2, 1.0]), ([0, 0, 0], [0, 2, 0]),
                                       ([0, 0, 0], [0, -1, 0.1]), ([1, 0, 0], [1, 0.95, 0.3]), ([0, 0, 0], [2, 0, 0]),
                                       ([0, 0, 0], [0, 1, 1]), ([0, 0, 0], [1, 1, 0]), ([0, 0, 0], [1, 0, 1])])
def test_axis_anchor_frames_have_z_towards_the_other_point(p, p_other):
    a = I._axis_anchor(np.array(p, float), np.array(p_other, float))
    assert a["xyz"] == I.fmt(p)
    R = pin.rpy.rpyToMatrix(*map(float, a["rpy"].split()))
    d = np.subtract(p_other, p) / np.linalg.norm(np.subtract(p_other, p))
    np.testing.assert_allclose(R[:, 2], d, atol=1e-12)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_shift_se3_and_origin_are_the_joint_transforms():
    M = I._shift("revolute", [0, 0, 2], 0.5)
    np.testing.assert_allclose(M.rotation, pin.rpy.rpyToMatrix(0, 0, 0.5), atol=1e-15)
    assert M.translation.tolist() == [0, 0, 0]
    M = I._shift("prismatic", [0, 0.6, 0.8], -0.5)
    assert M.rotation.tolist() == np.eye(3).tolist()
    np.testing.assert_allclose(M.translation, [0, -0.3, -0.4], atol=1e-16)
    M = I._se3([1, 2, 3], [0, 0, 0, 2])
    np.testing.assert_allclose(M.rotation, np.diag([-1.0, -1.0, 1.0]), atol=1e-15)
    assert M.translation.tolist() == [1, 2, 3]
    el = etree.Element("x")
    I._origin(el, pin.SE3(pin.rpy.rpyToMatrix(0.1, 0.2, 0.3), np.array([1.0, 2.0, 3.0])))
    o = el.find("origin")
    assert o.get("xyz") == "1.0 2.0 3.0"
    np.testing.assert_allclose([float(x) for x in o.get("rpy").split()], [0.1, 0.2, 0.3], atol=1e-15)


# --- motors ---------------------------------------------------------------------------------------------

TENDONS = '<tendon><fixed name="tw"><joint joint="qb" coef="2"/><joint joint="qc" coef="-1"/></fixed>' \
          '<fixed name="t1"><joint joint="qc" coef="-3"/></fixed><fixed><joint joint="qb" coef="1"/><joint joint="qa" coef="1"/></fixed>' \
          '<spatial name="sp"><site site="cs"/><site site="rs"/></spatial></tendon>'


def test_motors_on_tendons_sites_and_servos():
    act = ('<motor name="mt" tendon="tw" gear="1.5"/><motor name="m1" tendon="t1" gear="2" ctrlrange="-1 2"/>'
           '<motor tendon="sp"/><motor name="ms" site="cs" gear="1 0 0 0 0 0"/><position name="servo" joint="qb" kp="3"/>'
           '<general name="filt" joint="qc" dyntype="filter" gainprm="1"/><motor name="mb" joint="qb" ctrlrange="-4 0.5"/>')
    w, m, d = writer(FOURBAR.format(eq="", act=act, extra=TENDONS))
    w.actuators()
    el = w.root
    tr = el.findall("tendon_transmission")
    assert [t.get("name") for t in tr] == ["tw"]
    assert [dict(j.attrib) for j in tr[0].findall("joint")] == [{"name": "qb", "coefficient": "2.0"},
                                                                  {"name": "qc", "coefficient": "-1.0"}]
    assert tr[0].find("actuator").get("name") == "mt" and tr[0].find("actuator/mechanicalReduction").text == "1.5"
    # a tendon over one joint: that joint's motor, gear x coefficient; the effort limit |gear| x max |ctrlrange|
    trans = [(t.find("joint").get("name"), t.find("actuator").get("name"), t.find("actuator/mechanicalReduction").text)
             for t in el.findall("transmission")]
    assert trans == [("qa", "actuator0", "1.0"), ("qc", "m1", "-6.0"), ("qb", "servo", "1.0"), ("qc", "filt", "1.0"),
                     ("qb", "mb", "1.0")]
    assert el.find("joint[@name='qc']/limit").get("effort") == "12.0"  # |2 x -3| x 2
    assert el.find("joint[@name='qb']/limit").get("effort") == "4.0"
    assert el.find("joint[@name='qa']/limit").get("effort") == "1e9"
    assert w.result.notes[-1] == (
        "6 motors (gear -> mechanicalReduction, gear x ctrlrange -> joint effort limit); mt: on the fixed tendon 'tw' "
        "over 2 joints (<tendon_transmission>); actuator3 (not on a hinge/slide joint or a fixed tendon of the tree: "
        "not imported); ms (not on a hinge/slide joint or a fixed tendon of the tree: not imported); servo: a servo / "
        "actuator dynamics, imported as an effort motor; filt: a servo / actuator dynamics, imported as an effort motor")


def test_a_servo_on_a_tendon_is_noted_and_tendon_motors_chosen_by_joint_or_name():
    act = '<position name="pt" tendon="tw" kp="2"/><motor name="m1" tendon="t1"/><motor name="m0" tendon="t0"/>'
    extra = TENDONS.replace("<tendon>", '<tendon><fixed name="t0"><joint joint="qa" coef="0"/></fixed>')
    w, m, d = writer(FOURBAR.format(eq="", act=act, extra=extra))
    w.actuators(["qb", "qc", "qa"])  # qb and qc: pt's joints (the first motor on a joint is its motor); qa: actuator0
    assert w.result.notes[-1] == (
        "2 motors (gear -> mechanicalReduction, gear x ctrlrange -> joint effort limit); pt: on the fixed tendon 'tw' "
        "over 2 joints (<tendon_transmission>); pt: a servo / actuator dynamics, imported as an effort motor")
    assert w.result.notes[-2] == "motors left out (not in --actuated; their joints passive): m1, m0"
    assert [t.get("name") for t in w.root.findall("tendon_transmission")] == ["tw"]
    assert [t.find("actuator").get("name") for t in w.root.findall("transmission")] == ["actuator0"]
    w, m, d = writer(FOURBAR.format(eq="", act=act, extra=extra))
    w.actuators(["m0"])  # a tendon over one joint with a zero coefficient: a tendon transmission
    assert [t.get("name") for t in w.root.findall("tendon_transmission")] == ["t0"]
    assert [t.get("name") for t in w.root.findall("transmission")] == []
    assert w.result.notes[-2] == "motors left out (not in --actuated; their joints passive): actuator0, pt, m1"


def test_unknown_actuated_motors_and_no_motor_are_refused():
    w, m, d = writer(FOURBAR.format(eq="", act='<motor name="mt" tendon="tw"/>', extra=TENDONS))
    with pytest.raises(DescriptionError) as e:
        w.actuators(["qa", "nope", "qc", "q'"])
    assert str(e.value) == ("/models/m.xml: --actuated 'nope', \"q'\": no motor on such a joint or of that name "
                            "(motors: actuator0, mt)")
    w, m, d = writer(FOURBAR.format(eq="", act="", extra="").replace('<actuator><motor joint="qa"/></actuator>', ""))
    with pytest.raises(DescriptionError) as e:
        w.actuators(["qa"])
    assert str(e.value) == ("/models/m.xml: --actuated 'qa': no motor on such a joint or of that name (motors: none)")
    with pytest.raises(DescriptionError) as e:
        w.actuators()
    assert str(e.value) == "/models/m.xml: no motor imported (the model has no actuator); a robot needs at least one"
    w, m, d = writer(FOURBAR.format(eq="", act="", extra=TENDONS).replace('<motor joint="qa"/>',
                                                                          '<motor tendon="sp"/><motor site="cs"/>'))
    with pytest.raises(DescriptionError) as e:
        w.actuators()
    assert str(e.value) == ("/models/m.xml: no motor imported (actuator0 (not on a hinge/slide joint or a fixed tendon "
                            "of the tree: not imported); actuator1 (not on a hinge/slide joint or a fixed tendon of the "
                            "tree: not imported)); a robot needs at least one")


def test_motors_on_a_ball_are_not_imported():
    w, m, d = writer(TREE.format(extra="").replace('<motor joint="s1"/>', '<motor name="mb" joint="b"/>'))
    w.actuators()
    assert [t.find("joint").get("name") for t in w.root.findall("transmission")] == ["h1", "h2"]
    assert "mb (not on a hinge/slide joint or a fixed tendon of the tree: not imported)" in w.result.notes[-1]
    extra = '<tendon><fixed name="tb"><joint joint="h2" coef="1"/><joint joint="h1" coef="1"/></fixed></tendon>'
    w, m, d = writer(TREE.format(extra=extra).replace('<motor joint="s1"/>', '<motor name="mt" tendon="tb"/>'))
    w.actuators(["mt"])
    assert [t.get("name") for t in w.root.findall("tendon_transmission")] == ["tb"]


def test_free_joints_carrying_motors_through_tendons_are_welded():
    text = FREE.replace('<motor joint="hip"/>', '<motor tendon="th"/>').replace(
        "</mujoco>", '<tendon><fixed name="th"><joint joint="hip" coef="1"/></fixed></tendon></mujoco>')
    w, m, d = writer(text)
    assert w.root.find("joint[@name='trunk_fixed']") is not None and w.root.find("joint[@name='root']") is None
    assert w._actuator_joints(0) == [mujoco.mj_name2id(m, OBJ.mjOBJ_JOINT, "hip")]
    w, m, d = writer(FOURBAR.format(eq="", act='<motor tendon="sp"/><motor site="cs" gear="1 0 0 0 0 0"/>', extra=TENDONS))
    assert w._actuator_joints(1) == [] and w._actuator_joints(2) == [] and w._fixed_tendon(3) is None
    assert w._fixed_tendon(0) == [(1, 2.0), (2, -1.0)]


def test_a_tree_with_a_passive_joint_and_no_closure_is_refused_naming_the_joint(tmp_path):
    """(common.unlocked_motion took the largest singular value of an empty closure Jacobian: IndexError)"""
    p = write(tmp_path, TWO.replace('<motor joint="jb"/>', "").replace(' stiffness="2"', "").replace(' stiffness="1"', ""))
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p)
    # jb turns the task frame 0.2 m away: |(0.2 linear, 1 angular)| = 1.02 per unit speed
    assert str(e.value) == (f"{p}: with the motors locked, passive joints still move the task frame: joints jb (task "
                            f"motion 1 per unit joint speed) (mobility 2 for 1 motors and 0 idle DOFs). If that motion is "
                            f"meant to be idle (a revolute meant coaxial with a ball, off by CAD rounding), lock one of its "
                            f"joints (--lock JOINT); else give the task coordinates (--coordinates)")


# --- import paths through the finish: defaults, locks, CAD rounding --------------------------------------

def test_home_of_a_ball_before_other_joints():
    w, m, d = writer('<mujoco><worldbody><body name="a"><joint name="ball" type="ball"/><inertial pos="0.1 0 0" mass="1" '
                     'diaginertia="1 1 1"/><body name="b" pos="0.2 0 0"><joint name="h" axis="0 1 0"/><inertial '
                     'pos="0.1 0 0" mass="1" diaginertia="1 1 1"/></body></body></worldbody></mujoco>')
    w.home(np.array([0.8, 0.0, 0.6, 0.0, 0.25]))  # MuJoCo's w x y z, then the hinge
    assert [(j.get("name"), j.get("value")) for j in w.root.findall("home/joint")] == [
        ("ball", "0.0 0.6 0.0 0.8"), ("h", "0.25")]


def test_a_free_base_carrying_the_motors_is_welded_by_default(tmp_path):
    res = imp(tmp_path, FREE.replace(FREE[FREE.index(' <body name="plate"'):FREE.index("</worldbody>")], ""))
    assert res.notes[0] == "free joint 'root' of 'trunk' welded to the world at its pose (--base floating keeps it)"
    assert load(res).actuated_joints == ("hip",) and root(res).find("joint[@name='trunk_fixed']") is not None


def test_an_unknown_locked_joint_is_refused_naming_the_file(tmp_path):
    p = write(tmp_path, TWO)
    with pytest.raises(DescriptionError) as e:
        import_mjcf(p, lock=["nope"])
    assert str(e.value) == f"{p}: --lock 'nope': no such joint"


def test_given_task_coordinates_are_kept(tmp_path):
    res = imp(tmp_path, TWO, coordinates=["x z"])
    assert [t.coordinates for t in load(res).tasks] == [("x", "z")]
    assert not any(n.startswith("task coordinates chosen") for n in res.notes)


def hinge_pair_fourbar(tilt, z="0.0000004"):
    """The four-bar closed by two connects on the rocker-coupler axis, the rocker's hinge tilted by `tilt`
    [rad] and the first point `z` [m] off the plane (CAD rounding: the revolute closure's rows about the axis
    then lock the planar mechanism)."""
    eq = (f'<connect name="p" body1="coupler" body2="rocker" anchor="0.4 -0.05 {z}"/>'
          '<connect name="n" body1="coupler" body2="rocker" anchor="0.4 0.07 0"/>')
    return FOURBAR.format(eq=eq, act="", extra="").replace('<joint name="qc" axis="0 1 0"/>',
                                                           f'<joint name="qc" axis="0 1 {tilt}"/>')


def test_a_hinge_pair_locked_by_cad_rounding_is_relaxed_to_a_masked_point(tmp_path):
    res = imp(tmp_path, hinge_pair_fourbar(1e-6))
    assert res.notes[3] == ("CAD rounding locked the mechanism (mobility 0 at round-off, 1 within the CAD tolerance: "
                            "axes meant to meet miss each other); relaxed to mobility 1, the rows the geometry makes "
                            "redundant dropped: 'p' as a masked point at 'coupler' [0.4, -0.05, 0.0] across the axis")
    r = load(res)
    (c,) = r.closures
    assert (c.spec.type, c.spec.axes, c.spec.link1.link, c.spec.link2.link) == ("masked_point", "xy", "coupler", "rocker")
    m, d = compiled(hinge_pair_fourbar(1e-6))
    mujoco.mj_kinematics(m, d)
    (j1, M1, j2, M2, _), = r.anchor_pairs(c.spec)  # at the first connect's points, z along the axis
    np.testing.assert_allclose(M1.translation, m.eq_data[0][:3], atol=1e-15)
    np.testing.assert_allclose(M2.translation, m.eq_data[0][3:6], atol=1e-12)
    axis = m.eq_data[1][:3] - m.eq_data[0][:3]
    np.testing.assert_allclose(M1.rotation[:, 2], axis / np.linalg.norm(axis), atol=1e-12)
    # a tolerance below the tilt's gaps: the revolute closure kept, the lock warned about
    res = imp(tmp_path, hinge_pair_fourbar(1e-6), cad_tolerance=1e-12)
    assert [c.spec.type for c in load(res).closures] == ["revolute"]
    assert ("warning: mobility 0 for 1 motors: the closures hold motions the motors drive, the motors would fight "
            "each other. Check the closure types") in res.notes
    assert not any(n.startswith("CAD rounding") for n in imp(tmp_path, hinge_pair_fourbar(0, "0")).notes)


def test_a_site_loop_open_by_cad_rounding_is_closed_within_the_tolerance(tmp_path):
    text = FOURBAR.format(eq='<connect site1="cs" site2="rs"/>', act="", extra="").replace(
        '<site name="rs" pos="0 0 0.1"/>', '<site name="rs" pos="3e-7 0 0.1"/>')
    res = imp(tmp_path, text)
    assert ("CAD tolerance 1 um: loop 'eq0' (spherical) open by 0.3 um at home, closed by moving its anchor on 'rs' by "
            "that much") in res.notes
    assert not any(n.startswith("CAD tolerance") for n in imp(tmp_path, text, cad_tolerance=1e-7).notes)
    body = FOURBAR.format(eq='<connect body1="coupler" body2="rocker" anchor="0.4000003 0 0"/>', act="", extra="")
    assert not any(n.startswith("CAD tolerance") for n in imp(tmp_path, body).notes)  # closed at qpos0 by definition


def test_the_gravity_threshold(tmp_path):
    def notes(g):
        return [n for n in imp(tmp_path, ONE.format(extra=f'<option gravity="{g}"/>')).notes if "gravity" in n]
    assert notes("1e-9 0 -9.81") == [] and len(notes("1.1e-9 0 -9.81")) == 1


# --- which connects pair up ----------------------------------------------------------------------------

def closure_types(eq):
    w, r, m = closures_of(eq)
    return [(c.spec.type, c.spec.link1.link, c.spec.link2.link) for c in r.closures]


def test_connects_from_the_world_and_other_equalities_do_not_pair():
    # two world connects on the rocker's hinge axis: spherical closures, the world as link2
    assert closure_types('<connect body1="world" body2="rocker" anchor="0.4 -0.05 0"/>'
                         '<connect body1="world" body2="rocker" anchor="0.4 0.05 0"/>') == [
        ("spherical", "rocker", "world"), ("spherical", "rocker", "world")]
    # the crank (body 1) pairs like any body
    assert closure_types('<connect body1="crank" body2="world" anchor="0 -0.05 0"/>'
                         '<connect body1="crank" body2="world" anchor="0 0.05 0"/>') == [("revolute", "crank", "world")]
    # a weld and an inactive connect between the same bodies do not pair with a connect
    assert closure_types('<weld body1="coupler" body2="rocker"/><connect body1="coupler" body2="rocker" anchor="0.4 0 0" '
                         'active="false"/><connect body1="coupler" body2="rocker" anchor="0.4 0.05 0"/>') == [
        ("weld", "coupler", "rocker"), ("spherical", "coupler", "rocker")]
    # other equalities before them do not stop the pairing
    w, r, m = closures_of('<joint joint1="qb" joint2="qa" polycoef="0 -1"/><connect body1="coupler" body2="rocker" '
                          'anchor="0.4 -0.05 0"/><connect body1="coupler" body2="rocker" anchor="0.4 0.05 0"/>')
    assert [c.spec.type for c in r.closures] == ["revolute"] and w.site_closures == []


def test_a_joint_equality_on_a_free_joint_is_refused():
    w, m, d = writer(FREE)
    with pytest.raises(DescriptionError) as e:
        w._coupling("je", 0, 1, np.zeros(11))
    assert str(e.value) == "/models/m.xml: joint equality 'je': joint 'root' is not a hinge or slide of the tree"


def test_rotated_welds_keep_the_relative_rotation():
    rel = np.eye(4)
    rel[:3, :3] = pin.Quaternion(0.8, 0, 0.6, 0).matrix()
    w, r, m = closures_of('<weld body1="coupler" body2="rocker" relpose="0.4 0 -0.1 0.8 0 0.6 0"/>'
                          '<weld body1="world" body2="rocker" relpose="0.4 0 0 0.8 0 0.6 0"/>')
    c1, c2 = r.closures
    d = mujoco.MjData(m)
    for d in random_states(m, d):  # MuJoCo's weld: body2 = body1 * relpose
        q = pin_q(r, m, d.qpos)
        (A1, A2), = anchors_world(r, q, c1)
        rel[:3, 3] = m.eq_data[0][3:6]
        np.testing.assert_allclose(A1.homogeneous, I.d_pose_data(d, 2) @ rel, atol=1e-12)
        np.testing.assert_allclose(A2.homogeneous, I.d_pose_data(d, 3), atol=1e-12)
        (W1, W2), = anchors_world(r, q, c2)  # swapped: the world's frame (relpose^-1) on the rocker
        rel[:3, 3] = m.eq_data[1][3:6]
        np.testing.assert_allclose(W1.homogeneous, I.d_pose_data(d, 3) @ np.linalg.inv(rel), atol=1e-12)
        np.testing.assert_allclose(W2.homogeneous, np.eye(4), atol=1e-12)


def test_negative_armature_after_a_ball_or_a_free_joint_names_its_own_joint():
    ball = ('<mujoco><worldbody><body name="a"><joint name="ball" type="ball"/><inertial pos="0.1 0 0" mass="1" '
            'diaginertia="1 1 1"/><body name="b" pos="0.2 0 0"><joint name="h" axis="0 1 0" armature="-0.5"/><inertial '
            'pos="0.1 0 0" mass="1" diaginertia="1 1 1"/></body></body></worldbody></mujoco>')
    for text, bad in ((ball, "h"), (FREE.replace('<joint name="hip" axis="0 1 0"/>',
                                                 '<joint name="hip" axis="0 1 0" armature="-0.5"/>'), "hip")):
        with pytest.raises(DescriptionError) as e:
            writer(text)
        assert str(e.value) == f"/models/m.xml: joint {bad!r}: negative armature -0.5 (a reflected inertia is >= 0)"


def test_jointless_bodies_before_others_sites_named_as_a_ball_and_balls_without_armature():
    w, m, d = writer('<mujoco><worldbody><body name="a"><joint name="ball" type="ball"/><inertial pos="0.1 0 0" mass="1" '
                     'diaginertia="1 1 1"/><site name="ball"/><body name="f" pos="0.2 0 0"><inertial pos="0 0 0" '
                     'mass="1" diaginertia="1 1 1"/><body name="c" pos="0.2 0 0"><joint name="h" axis="0 1 0"/>'
                     '<inertial pos="0.1 0 0" mass="1" diaginertia="1 1 1"/></body></body></body></worldbody></mujoco>')
    assert [j.get("name") for j in w.root.findall("joint")] == ["ball_x", "ball_y", "ball_z", "f_fixed", "h"]
    assert [f.get("name") for f in w.root.findall("frame")] == ["site_ball"]  # the ball's name is a frame's
    assert w.root.findall("armature") == [] and w.result.notes == []


def test_notes_list_every_spring_and_revolute_pair():
    w, m, d = writer(TWO)
    assert w.result.notes == ["armature kept on 2 joints",
                              "joint springs kept as <spring> (they move; --lock JOINT makes one rigid): ja (stiffness 1, "
                              "reference 0); jb (stiffness 2, reference 0)"]
    w, r, m = closures_of('<connect name="p" body1="coupler" body2="rocker" anchor="0.4 -0.05 0"/><connect name="n" '
                          'body1="coupler" body2="rocker" anchor="0.4 0.07 0"/><connect name="a" body1="crank" '
                          'anchor="0 -0.05 0"/><connect name="b" body1="crank" anchor="0 0.05 0"/>'
                          '<connect name="s" site1="cs" site2="rs"/>')
    assert w.result.notes[-1] == ("5 equalities as loop closures (2 revolute closures from two connects on one axis: "
                                  "p + n, a + b)")
    assert w.site_closures == ["s"]
