"""parallel_dyn.mjcf against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent reference: MuJoCo's compilation of the exported text, against Pinocchio. On a serial arm
with every joint kind the export writes (RX, RUBY, PZ, revolute / prismatic / continuous on unaligned
axes, a ball) and on a free-flying base: every body's world pose at random configurations
(mj_kinematics of qpos_from_pin(q) against Pinocchio's forward kinematics), body velocities
(mj_objectVelocity against Pinocchio's), the free joint's qacc against central differences of qvel
along the motion, the mass matrix (mj_fullM against pin.crba of the same inertias), the joint data
(armature, stiffness, springref, damping, frictionloss), the motors' gears and ctrlranges from the
URDF's effort limits and reductions, the closures' sites against Robot.anchor_pairs and MuJoCo's own
equality violation (efc_pos) against ours, the joint equality's polynomial against the coupling's
residual; the timing's formula on a fake clock; the words of every message.
Equivalent mutants: tools/equivalent_mutants.md."""
import re
import warnings
from types import SimpleNamespace
from xml.sax import saxutils

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, mjcf
from parallel_dyn.errors import DescriptionError, InputError
from parallel_dyn.registry import urdf_dir
from parallel_dyn.robot import robot_from_text

INERTIA = "0.02 0.025 0.03 0.001 0.002 0.003"  # ixx iyy izz ixy ixz iyz


def link(name, mass=1.0, visual="", inertia=INERTIA, com="0.01 0.02 0.03"):
    if mass is None:
        return f'<link name="{name}">{visual}</link>'
    i = dict(zip(("ixx", "iyy", "izz", "ixy", "ixz", "iyz"), inertia.split()))
    return (f'<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/><inertia '
            + " ".join(f'{k}="{v}"' for k, v in i.items()) + f'/></inertial>{visual}</link>')


def joint(name, kind, parent, child, axis="1 0 0", xyz="0 0 0", rpy="0 0 0", effort="10", extra=""):
    limits = ' lower="-3" upper="3"' if kind in ("revolute", "prismatic") else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/><limit effort="{effort}" velocity="10"{limits}/>'
            f'{extra}</joint>')


def visual(geometry, xyz="0 0 0", rpy="0 0 0", rgba=None):
    color = f'<material name="c{rgba.replace(" ", "_")}"><color rgba="{rgba}"/></material>' if rgba else ""
    return f'<visual><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geometry}</geometry>{color}</visual>'


def transmission(jn, n):
    return (f'<transmission name="t_{jn}"><type>transmission_interface/SimpleTransmission</type><joint name="{jn}">'
            f'<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>'
            f'<actuator name="{jn}_m"><mechanicalReduction>{n}</mechanicalReduction></actuator></transmission>')


# every joint kind the export writes; j4's link without inertia, the ball's two first links massless
SERIAL = ('<robot name="serial">'
          + link("base", None, visual('<box size="0.2 0.4 0.6"/>', "0.1 0 0", "0.1 0 0"))
          + link("l1", 1.0, visual('<box size="0.1 0.2 0.3"/>', "0.01 0.02 0.03", "0.3 0.2 0.1", "1 0.2 0 0.5"))
          + joint("j1", "revolute", "base", "l1", "1 0 0", "0.1 0 0.2", "0.1 0.2 0.3", "4",
                  '<dynamics damping="0.3" friction="0.2"/>')
          + link("l2", 0.5, visual('<cylinder radius="0.02" length="0.3"/>', "0 0 0.1"))
          + joint("j2", "continuous", "l1", "l2", "0 1 0", "0 0.1 0", effort="6")
          + link("l3", 0.4, visual('<sphere radius="0.03"/>'))
          + joint("j3", "prismatic", "l2", "l3", "0 0 1", "0 0 0.2", effort="0")
          + link("l4", 0.3, inertia="0 0 0 0 0 0")
          + joint("j4", "revolute", "l3", "l4", "0.6 0.8 0", "0.1 0 0", effort="5")
          + link("l5", 0.2, visual('<mesh filename="nothing.stl"/>'))
          + joint("j5", "prismatic", "l4", "l5", "0 0.6 0.8", "0 0.1 0")
          + link("l6", 0.2) + joint("j6", "continuous", "l5", "l6", "0.6 0 0.8", "0.05 0 0", extra='<dynamics friction="0.4"/>')
          + link("bx", None) + joint("ball_x", "revolute", "l6", "bx", "1 0 0", "0 0 0.1", extra='<dynamics damping="0.05"/>')
          + link("by", None) + joint("ball_y", "revolute", "bx", "by", "0 1 0", extra='<dynamics damping="0.05"/>')
          + link("tip", 0.1) + joint("ball_z", "revolute", "by", "tip", "0 0 1", extra='<dynamics damping="0.05"/>')
          + '<spherical_joint name="ball" joints="ball_x ball_y ball_z"/>'
          + '<spring joint="j4" stiffness="0.5" reference="0.1"/><spring joint="j5" stiffness="3.0" reference="-0.05"/>'
          + '<armature joint="j1" value="0.02"/><armature joint="ball" value="0.01"/>'
          + "".join(transmission(j, n) for j, n in (("j4", 1), ("j1", 8), ("j3", -0.5), ("j5", 1)))
          + '<task link="tip" coordinates="x y z roll pitch yaw"/></robot>')

# a free-flying trunk carrying an arm
FREE = ('<robot name="flyer">' + link("world", None)
        + link("trunk", 2.0, inertia="0.1 0.12 0.14 0.01 0 0.02", com="0.05 0 -0.02")
        + '<joint name="root" type="floating"><parent link="world"/><child link="trunk"/>'
          '<origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/></joint>'
        + link("arm", 0.5) + joint("arm_joint", "revolute", "trunk", "arm", "0 1 0", "0.2 0 0")
        + transmission("arm_joint", 1) + '<task link="arm" coordinates="x"/></robot>')


def quiet(text, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robot_from_text(text, name)


@pytest.fixture(scope="module")
def serial_robot():
    return quiet(SERIAL, "serial")


@pytest.fixture(scope="module")
def flyer_robot():
    return quiet(FREE, "flyer")


# exported again for each test: mutmut runs a mutant against the tests whose own run calls the mutated
# function (a module fixture's calls count for its first test only)
@pytest.fixture
def serial(serial_robot):
    return (serial_robot, *mjcf.load_mujoco(serial_robot))


@pytest.fixture
def flyer(flyer_robot):
    return (flyer_robot, *mjcf.load_mujoco(flyer_robot))


def fourbar(ctype=None, rpy="0 0 0", xyz2="0.8 0 0", extra="", link2="rocker"):
    text = (urdf_dir() / "fourbar.urdf").read_text()
    if ctype:
        text = re.sub(r"<loop_closure.*?</loop_closure>",
                      f'<loop_closure name="loop" type="{ctype}"><link1 link="coupler" xyz="1 0 0" rpy="{rpy}"/>'
                      f'<link2 link="{link2}" xyz="{xyz2}" rpy="{rpy}"/></loop_closure>', text, flags=re.S)
    return quiet(text.replace("</robot>", extra + "</robot>"), "fourbar")


def random_q(r, rng):
    return pin.randomConfiguration(r.model, -np.ones(r.nq), np.ones(r.nq)) if r.model.nq == r.model.nv else \
        pin.integrate(r.model, pin.neutral(r.model), rng.uniform(-1, 1, r.nv))


def full_mass_matrix(m, d):
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return M


def symmetric(M):
    """Pinocchio's crba fills the upper triangle."""
    return np.triu(M) + np.triu(M, 1).T


def body_id(m, name):
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)


# --- the serial arm: structure, kinematics, inertia, joint data, motors, options -------------------------

def test_joint_kinds_and_layout(serial):
    r, m, _ = serial
    layout = mjcf.joint_layout(r)
    assert [(j.name, j.kind, j.qadr, j.vadr) for j in layout] == [
        ("j1", "hinge", 0, 0), ("j2", "hinge_unbounded", 1, 1), ("j3", "slide", 2, 2), ("j4", "hinge", 3, 3),
        ("j5", "slide", 4, 4), ("j6", "hinge_unbounded", 5, 5), ("ball", "ball", 6, 6)]
    np.testing.assert_allclose([j.axis for j in layout[:6]], [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, 0.8, 0],
                                                              [0, 0.6, 0.8], [0.6, 0, 0.8]], atol=1e-15)
    assert [(j.idx_q, j.idx_v) for j in layout] == [(0, 0), (1, 1), (3, 2), (4, 3), (5, 4), (6, 5), (8, 6)]
    assert mjcf.joint_layout(r, m) == layout and mjcf._layout_sizes(layout) == (10, 9)
    assert (m.nq, m.nv, m.njnt) == (10, 9, 7)
    for j in layout:  # the compiled model's joint types, axes and addresses
        mj = m.joint(j.name)
        assert int(mj.type[0]) == {"hinge": 3, "hinge_unbounded": 3, "slide": 2, "ball": 1}[j.kind]
        assert (int(mj.qposadr[0]), int(mj.dofadr[0])) == (j.qadr, j.vadr)
        if j.kind != "ball":
            np.testing.assert_allclose(mj.axis, j.axis, atol=1e-15)


def test_bodies_follow_pinocchio_at_random_configurations(serial):
    r, m, d = serial
    data = r.model.createData()
    names = mjcf._body_names(r)
    assert [names[j] for j in range(r.model.njoints)] == ["world", "l1", "l2", "l3", "l4", "l5", "l6", "bx"]
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = random_q(r, rng)
        d.qpos[:] = mjcf.qpos_from_pin(r, q)
        mujoco.mj_kinematics(m, d)
        pin.forwardKinematics(r.model, data, q)
        for j in range(1, r.model.njoints):
            b = body_id(m, names[j])
            np.testing.assert_allclose(d.xpos[b], data.oMi[j].translation, atol=1e-12)
            np.testing.assert_allclose(d.xmat[b].reshape(3, 3), data.oMi[j].rotation, atol=1e-12)
        np.testing.assert_allclose(mjcf.q_from_mujoco(r, d.qpos), q, atol=1e-14)
        assert mjcf.q_from_mujoco(r, d.qpos, m).tolist() == mjcf.q_from_mujoco(r, d.qpos).tolist()


def test_serial_velocities_and_accelerations_are_pinocchios(serial):
    r, m, d = serial
    data = r.model.createData()
    names = mjcf._body_names(r)
    rng = np.random.default_rng(5)
    q, v, a = random_q(r, rng), rng.uniform(-1, 1, r.nv), rng.uniform(-1, 1, r.nv)
    d.qpos[:], d.qvel[:] = mjcf.qpos_from_pin(r, q), mjcf.qvel_from_pin(r, q, v)
    mujoco.mj_forward(m, d)
    pin.forwardKinematics(r.model, data, q, v)
    for j in range(1, r.model.njoints):
        vel = np.zeros(6)  # (angular, linear) of the body frame, in the body frame
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body_id(m, names[j]), vel, 1)
        np.testing.assert_allclose(vel, np.r_[data.v[j].angular, data.v[j].linear], atol=1e-12)
    assert mjcf.qvel_from_pin(r, q, v, m).tolist() == v.tolist() == mjcf.v_from_mujoco(r, d.qpos, d.qvel).tolist()
    assert mjcf.qacc_from_pin(r, q, v, a).tolist() == a.tolist()  # no free joint: the same numbers
    np.testing.assert_array_equal(mjcf.velocity_transform(r, q), np.eye(r.nv))


def test_mass_matrix_is_crba_of_the_exported_inertias(serial):
    r, m, d = serial
    model = r.model.copy()
    for j, (mass, lever, C) in enumerate(mjcf.mujoco_inertias(r), start=1):
        model.inertias[j] = pin.Inertia(mass, lever, C)
    rng = np.random.default_rng(1)
    for _ in range(2):
        q = random_q(r, rng)
        d.qpos[:] = mjcf.qpos_from_pin(r, q)
        mujoco.mj_forward(m, d)
        M = symmetric(pin.crba(model, model.createData(), q))
        np.testing.assert_allclose(full_mass_matrix(m, d), M, atol=1e-13)
        assert np.abs(symmetric(pin.crba(r.model, r.model.createData(), q)) - M).max() < 1e-8  # the additions: that small


def test_massless_bodies_and_zero_inertias_get_the_minimum(serial):
    r, m, _ = serial
    inert = mjcf.mujoco_inertias(r)
    assert len(inert) == 7
    mass, lever, C = inert[3]  # l4: 0.3 kg, no inertia
    assert mass == 0.3 and lever.tolist() == [0.01, 0.02, 0.03] and C.tolist() == (mjcf.MIN_INERTIA * np.eye(3)).tolist()
    mass, lever, C = mjcf._inertial(pin.Inertia(0.0, np.array([1.0, 2.0, 3.0]), np.zeros((3, 3))))
    assert (mass, lever.tolist(), C) == (mjcf.MIN_MASS, [0.0, 0.0, 0.0], (1e-12, 1e-12, 1e-12, 0.0, 0.0, 0.0))
    I = np.array([[2.0, 0.1, 0.2], [0.1, 3.0, 0.3], [0.2, 0.3, 4.0]])
    mass, lever, C = mjcf._inertial(pin.Inertia(0.5, np.array([1.0, 2.0, 3.0]), I))
    assert (mass, lever.tolist(), C) == (0.5, [1.0, 2.0, 3.0], (2.0, 3.0, 4.0, 0.1, 0.2, 0.3))
    # the thresholds: a mass of MIN_MASS is kept, an inertia of smallest eigenvalue MIN_INERTIA is kept
    mass, lever, _ = mjcf._inertial(pin.Inertia(1e-9, np.ones(3), np.eye(3)))
    assert (mass, lever.tolist()) == (1e-9, [1.0, 1.0, 1.0])
    assert mjcf._inertial(pin.Inertia(0.9e-9, np.ones(3), np.eye(3)))[1].tolist() == [0.0, 0.0, 0.0]
    assert mjcf._inertial(pin.Inertia(1.0, np.ones(3), 1e-12 * np.eye(3)))[2][:3] == (1e-12, 1e-12, 1e-12)
    assert mjcf._inertial(pin.Inertia(1.0, np.ones(3), 0.9e-12 * np.eye(3)))[2][0] == pytest.approx(1.9e-12, rel=1e-12)
    assert (m.body_mass[body_id(m, "bx")], m.body_mass[body_id(m, "l4")]) == (0.1, 0.3)
    assert m.body_inertia[body_id(m, "l4")].tolist() == pytest.approx([1e-12] * 3, rel=1e-9)


def test_joint_data_motors_and_options(serial):
    r, m, _ = serial
    dof = {n: int(m.joint(n).dofadr[0]) for n in ("j1", "j2", "j3", "j4", "j5", "j6", "ball")}
    assert m.dof_armature.tolist() == [0.02, 0, 0, 0, 0, 0, 0.01, 0.01, 0.01]
    assert m.dof_damping.tolist() == [0.3, 0, 0, 0, 0, 0, 0.05, 0.05, 0.05]
    assert m.dof_frictionloss.tolist() == [0.2, 0, 0, 0, 0, 0.4, 0, 0, 0]
    assert m.jnt_stiffness.tolist() == [0, 0, 0, 0.5, 3.0, 0, 0]
    assert m.qpos_spring[[3, 4]].tolist() == [0.1, -0.05] and dof["ball"] == 6
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(m.nu)] == [
        "j4_motor", "j1_motor", "j3_motor", "j5_motor"]
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.actuator_trnid[a][0]) for a in range(m.nu)] == [
        "j4", "j1", "j3", "j5"]
    assert m.actuator_gear[:, 0].tolist() == [1.0, 8.0, -0.5, 1.0]
    # ctrlrange = effort limit / |n|: j4 5 / 1, j1 4 / 8, j3 effort 0: none, j5 10 / 1
    assert m.actuator_ctrllimited.tolist() == [1, 1, 0, 1]
    assert m.actuator_ctrlrange[[0, 1, 3]].tolist() == [[-5.0, 5.0], [-0.5, 0.5], [-10.0, 10.0]]
    assert 'name="j3_motor" joint="j3" gear="-0.5"/>' in mjcf.to_mjcf(r)  # (no ctrlrange="0 0" written)
    assert m.opt.timestep == 1e-4 and m.opt.gravity.tolist() == [0, 0, -9.81]
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert m.geom_contype.tolist() == [0] * m.ngeom and m.geom_conaffinity.tolist() == [0] * m.ngeom
    unlimited = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, ctrl_limits=False, timestep=2e-3, integrator="RK4"))
    assert unlimited.actuator_ctrllimited.tolist() == [0, 0, 0, 0] and unlimited.opt.timestep == 2e-3
    assert unlimited.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def test_no_ctrlrange_for_an_infinite_effort_limit(serial_robot):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (the missing mesh, named again)
        r = serial_robot.copy()
    r.model.effortLimit[r.joint_v_index("j5")] = np.inf
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r))
    assert m.actuator_ctrllimited.tolist() == [1, 1, 0, 0]


def test_the_text_is_indented_by_nesting(serial_robot):
    """Two spaces per level: the bodies nested as the tree, their elements one level in."""
    lines = mjcf.to_mjcf(serial_robot).splitlines()
    start, end = lines.index("  <worldbody>"), lines.index("  </worldbody>")
    depth = 2
    for line in lines[start + 1:end]:
        depth -= line.strip().startswith("</body")
        assert line == "  " * depth + line.strip(), line
        depth += line.strip().startswith("<body")
    assert depth == 2 and sum(x.strip().startswith("<body") for x in lines) == 7
    assert all(re.fullmatch(r"(  )*<.*>", x) for x in lines)  # whole levels of indentation, one element a line


def test_a_ball_without_damper_takes_no_spring_of_the_joint_before(serial_robot):
    r = quiet(SERIAL.replace('<dynamics damping="0.05"/>', ""), "serial")
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, keyframe=False))
    assert m.jnt_stiffness.tolist() == [0, 0, 0, 0.5, 3.0, 0, 0] and m.dof_damping[6:].tolist() == [0, 0, 0]


def test_the_robots_gravity_is_the_models():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = robot_from_text(BALL_FIRST, "ballfirst", gravity=3.71)
    assert mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r)).opt.gravity.tolist() == [0.0, 0.0, -3.71]


def test_visuals_are_the_primitive_geoms(serial):
    r, m, _ = serial
    geoms = [(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g), int(m.geom_type[g]), m.geom_bodyid[g],
              m.geom_size[g].tolist()) for g in range(m.ngeom)]
    G = mujoco.mjtGeom
    assert geoms == [("base_0", G.mjGEOM_BOX, 0, pytest.approx([0.1, 0.2, 0.3])),
                     ("l1_0", G.mjGEOM_BOX, body_id(m, "l1"), pytest.approx([0.05, 0.1, 0.15])),
                     ("l2_0", G.mjGEOM_CYLINDER, body_id(m, "l2"), pytest.approx([0.02, 0.15, 0])),
                     ("l3_0", G.mjGEOM_SPHERE, body_id(m, "l3"), pytest.approx([0.03, 0, 0]))]
    np.testing.assert_allclose(m.geom_pos[1], [0.01, 0.02, 0.03])
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.geom_quat[1])
    np.testing.assert_allclose(R.reshape(3, 3), pin.rpy.rpyToMatrix(0.3, 0.2, 0.1), atol=1e-12)
    np.testing.assert_allclose(m.geom_pos[0], [0.1, 0, 0])
    np.testing.assert_allclose(m.geom_rgba[1], [1, 0.2, 0, 0.5], atol=1e-7)
    np.testing.assert_allclose(m.geom_pos[2], [0, 0, 0.1])
    assert mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, visuals=False)).ngeom == 0


def test_geoms_of_capsules_clip_colours_and_skip_other_shapes():
    import coal
    gm = pin.GeometryModel()
    for k, (name, geo) in enumerate([("cap", coal.Capsule(0.1, 0.4)), ("box", coal.Box(0.2, 0.4, 0.6)),
                                     ("other", coal.Cone(0.1, 0.2)), ("ball", coal.Sphere(0.5)),
                                     ("elsewhere", coal.Sphere(0.5))]):
        g = pin.GeometryObject(name, 1 if k < 4 else 2, pin.SE3(np.eye(3), np.array([0.1 * k, 0, 0])), geo)
        g.meshColor = np.array([1.5, -0.5, 0.5, 1.0])
        gm.addGeometryObject(g)
    lines = mjcf._geoms(SimpleNamespace(visual_model=gm), 1, "  ")
    assert lines == [
        '  <geom name="cap" type="capsule" size="0.1 0.2" pos="0.0 0.0 0.0" quat="1.0 0.0 0.0 0.0" rgba="1.0 0.0 0.5 1.0"/>',
        '  <geom name="box" type="box" size="0.1 0.2 0.3" pos="0.1 0.0 0.0" quat="1.0 0.0 0.0 0.0" rgba="1.0 0.0 0.5 1.0"/>',
        '  <geom name="ball" type="sphere" size="0.5" pos="0.30000000000000004 0.0 0.0" quat="1.0 0.0 0.0 0.0" '
        'rgba="1.0 0.0 0.5 1.0"/>']


def test_the_home_keyframe_is_the_closed_home():
    r = fourbar()
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r))
    q = closure.solve_closure(r, r.create_data(), r.q_home)
    assert m.nkey == 1 and mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, 0) == "home"
    np.testing.assert_allclose(m.key_qpos[0], mjcf.qpos_from_pin(r, q), atol=0)
    assert mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, keyframe=False)).nkey == 0
    far = fourbar(xyz2="3 0 0", ctype="spherical")  # a loop that cannot close: no keyframe, the rest written
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(far))
    assert m.nkey == 0 and m.neq == 1


# --- the free-flying base: state conversions -------------------------------------------------------------

def test_free_joint_positions_velocities_and_accelerations(flyer):
    r, m, d = flyer
    layout = mjcf.joint_layout(r)
    assert [(j.kind, j.qadr, j.vadr) for j in layout] == [("free", 0, 0), ("hinge", 7, 6)]
    rng = np.random.default_rng(2)
    data = r.model.createData()
    for _ in range(3):
        q, v, a = random_q(r, rng), rng.uniform(-1, 1, r.nv), rng.uniform(-1, 1, r.nv)
        d.qpos[:], d.qvel[:] = mjcf.qpos_from_pin(r, q, m), mjcf.qvel_from_pin(r, q, v, m)
        mujoco.mj_forward(m, d)
        pin.forwardKinematics(r.model, data, q, v)
        for j, name in ((1, "trunk"), (2, "arm")):
            b = body_id(m, name)
            np.testing.assert_allclose(d.xpos[b], data.oMi[j].translation, atol=1e-12)
            np.testing.assert_allclose(d.xmat[b].reshape(3, 3), data.oMi[j].rotation, atol=1e-12)
            vel = np.zeros(6)  # (angular, linear) of the body frame, in the body frame
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, b, vel, 1)
            np.testing.assert_allclose(vel[3:], data.v[j].linear, atol=1e-12)
            np.testing.assert_allclose(vel[:3], data.v[j].angular, atol=1e-12)
        np.testing.assert_allclose(mjcf.q_from_mujoco(r, d.qpos, m)[:3], q[:3], atol=1e-12)
        qq = mjcf.q_from_mujoco(r, d.qpos)
        assert np.abs(pin.difference(r.model, q, qq)).max() < 1e-12
        np.testing.assert_allclose(mjcf.v_from_mujoco(r, d.qpos, d.qvel, m), v, atol=1e-12)
        T = mjcf.velocity_transform(r, q, m)
        np.testing.assert_allclose(T @ d.qvel, v, atol=1e-12)
        np.testing.assert_allclose(full_mass_matrix(m, d), T.T @ symmetric(pin.crba(r.model, data, q)) @ T, atol=1e-12)
        # qacc: d/dt of qvel along q(t) = q (+) (v t + a t^2 / 2), v(t) = v + a t
        h = 1e-5

        def qvel(t):
            return mjcf.qvel_from_pin(r, pin.integrate(r.model, q, v * t + a * t * t / 2), v + a * t)
        np.testing.assert_allclose(mjcf.qacc_from_pin(r, q, v, a, m), (qvel(h) - qvel(-h)) / (2 * h), atol=1e-8)
        assert mjcf.qacc_from_pin(r, q, v, a).tolist() == mjcf.qacc_from_pin(r, q, v, a, m).tolist()


def test_the_free_body_starts_at_its_home_pose(flyer):
    r, m, d = flyer
    q = closure.solve_closure(r, r.create_data(), r.q_home)
    np.testing.assert_allclose(m.qpos0, mjcf.qpos_from_pin(r, q), atol=1e-15)
    P = r.model.jointPlacements[1]
    assert m.body_pos[1].tolist() == pytest.approx(P.translation.tolist(), abs=1e-15)
    r2 = quiet(FREE.replace("</robot>", '<home><joint name="root" value="0.5 0.1 0.2 0 0 0.6 0.8"/></home></robot>'),
               "flyer")
    m2 = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r2))
    M = P * pin.XYZQUATToSE3(np.array([0.5, 0.1, 0.2, 0, 0, 0.6, 0.8]))
    np.testing.assert_allclose(m2.body_pos[1], M.translation, atol=1e-12)
    np.testing.assert_allclose(m2.qpos0[:3], M.translation, atol=1e-12)
    m3 = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r2, keyframe=False))  # no home solved: the placement
    np.testing.assert_allclose(m3.body_pos[1], P.translation, atol=1e-15)


def test_the_conversions_use_the_models_addresses():
    """With an MjModel the joints are looked up by name (here a fake model numbering them backwards)."""
    r = fourbar()
    order = {"crank_joint": 2, "coupler_joint": 0, "rocker_joint": 1}
    fake = SimpleNamespace(joint=lambda n: SimpleNamespace(qposadr=[order[n]], dofadr=[order[n]]))
    assert [(j.qadr, j.vadr) for j in mjcf.joint_layout(r, fake)] == [(2, 2), (0, 0), (1, 1)]
    q, v, a = np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    assert mjcf.qpos_from_pin(r, q, fake).tolist() == [0.2, 0.3, 0.1]
    assert mjcf.qvel_from_pin(r, q, v, fake).tolist() == [2.0, 3.0, 1.0]
    assert mjcf.qacc_from_pin(r, q, v, a, fake).tolist() == [5.0, 6.0, 4.0]
    assert mjcf.q_from_mujoco(r, [0.2, 0.3, 0.1], fake).tolist() == q.tolist()
    assert mjcf.v_from_mujoco(r, [0.2, 0.3, 0.1], [2.0, 3.0, 1.0], fake).tolist() == v.tolist()
    np.testing.assert_array_equal(mjcf.velocity_transform(r, q, fake), [[0, 0, 1], [1, 0, 0], [0, 1, 0]])  # v = T qvel


BALL_FIRST = ('<robot name="ballfirst">' + link("base", None) + link("bx", None)
              + joint("ball_x", "revolute", "base", "bx", "1 0 0", "0 0 0.1") + link("by", None)
              + joint("ball_y", "revolute", "bx", "by", "0 1 0") + link("cup", 0.5)
              + joint("ball_z", "revolute", "by", "cup", "0 0 1") + '<spherical_joint name="ball" joints="ball_x ball_y ball_z"/>'
              + link("arm", 0.3) + joint("h", "revolute", "cup", "arm", "0 1 0", "0.2 0 0") + transmission("h", 1)
              + '<task link="arm" coordinates="x"/></robot>')


def test_a_ball_before_other_joints_converts_both():
    r = quiet(BALL_FIRST, "ballfirst")
    m, d = mjcf.load_mujoco(r, keyframe=False, timestep=2e-3)
    assert m.nkey == 0 and m.opt.timestep == 2e-3  # the keywords reach to_mjcf
    q = pin.integrate(r.model, pin.neutral(r.model), np.array([0.3, -0.2, 0.5, 0.7]))
    d.qpos[:] = mjcf.qpos_from_pin(r, q)
    mujoco.mj_kinematics(m, d)
    data = r.model.createData()
    pin.forwardKinematics(r.model, data, q)
    np.testing.assert_allclose(d.xmat[body_id(m, "arm")].reshape(3, 3), data.oMi[2].rotation, atol=1e-12)
    np.testing.assert_allclose(d.xpos[body_id(m, "arm")], data.oMi[2].translation, atol=1e-12)
    np.testing.assert_allclose(mjcf.q_from_mujoco(r, d.qpos), q, atol=1e-15)
    np.testing.assert_allclose(mjcf.q_from_mujoco(r, d.qpos, m), q, atol=1e-15)


def test_preorder_visits_children_depth_first_by_increasing_id():
    model = pin.Model()
    a = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "a")
    b = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "b")
    c = model.addJoint(a, pin.JointModelRX(), pin.SE3.Identity(), "c")
    model.addJoint(b, pin.JointModelRX(), pin.SE3.Identity(), "d")
    model.addJoint(a, pin.JointModelRX(), pin.SE3.Identity(), "e")
    assert mjcf._children(model) == {0: [1, 2], 1: [3, 5], 2: [4], 3: [], 4: [], 5: []} and c == 3
    assert mjcf._preorder(model) == [1, 3, 5, 2, 4]


def test_bad_configurations_and_joint_types_are_refused(serial):
    r, _, _ = serial
    with pytest.raises(InputError) as e:  # (two continuous joints: nq 12)
        mjcf.qpos_from_pin(r, np.zeros(10))
    assert str(e.value) == "q: expected a vector of length 12, got shape (10,)"
    with pytest.raises(InputError, match=r"got shape \(1, 12\)"):
        mjcf.qpos_from_pin(r, np.zeros((1, 12)))
    with pytest.raises(DescriptionError) as e:
        mjcf._joint_kind(pin.JointModelPlanar())
    assert str(e.value) == "MJCF export: joint type JointModelPlanar is not supported"
    assert mjcf._joint_kind(pin.JointModelRUBX()) == ("hinge_unbounded", (1, 0, 0))
    assert mjcf._joint_kind(pin.JointModelRUBZ()) == ("hinge_unbounded", (0, 0, 1))
    assert mjcf._joint_kind(pin.JointModelPX()) == ("slide", (1, 0, 0))
    assert mjcf._joint_kind(pin.JointModelRY()) == ("hinge", (0, 1, 0))


def test_body_names_are_the_links_and_unique():
    """Each joint's first BODY frame names its body, else the joint; a name taken already: the joint's."""
    model = pin.Model()
    a = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "a")  # no BODY frame: named "a"
    j2 = model.addJoint(a, pin.JointModelRX(), pin.SE3.Identity(), "j2")
    j3 = model.addJoint(j2, pin.JointModelRX(), pin.SE3.Identity(), "j3")
    for name, j, kind in (("root", 0, pin.FrameType.BODY), ("l1", a, pin.FrameType.OP_FRAME),
                          ("a", j2, pin.FrameType.BODY), ("extra", j2, pin.FrameType.BODY), ("l3", j3, pin.FrameType.BODY)):
        model.addFrame(pin.Frame(name, j, 0, pin.SE3.Identity(), kind))
    assert mjcf._body_names(SimpleNamespace(model=model)) == {0: "world", 1: "a", 2: "j2", 3: "l3"}


def test_quoteattr_is_saxutils():
    for text in ["", "a<b>&c", 'say "hi"', "it's", "both ' and \"", "tab\tnew\nline\rret", "&amp;", "<&>\"'"]:
        assert mjcf.quoteattr(text) == saxutils.quoteattr(text), text
    assert mjcf._a(x="a b", y=1) == 'x="a b" y="1"' and mjcf._f([1, 2.5]) == "1.0 2.5" and mjcf._f(3) == "3.0"


# --- closures, couplings, tendons ------------------------------------------------------------------------

def sites_world(m, d, name):
    s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
    return d.site_xpos[s], d.site_xmat[s].reshape(3, 3)


@pytest.mark.parametrize("ctype,rpy,xyz2,neq,rows,link2", [
    ("spherical", "0 0 0", "0.8 0 0", 1, 3, "rocker"), ("weld", "0 0 0", "0.2 0 0", 1, 6, "rocker"),
    ("revolute", "-1.5707963267948966 0 0", "0.8 0 0", 2, 6, "rocker"), ("spherical", "0 0 0", None, 1, 3, "base")])
def test_closures_are_sites_at_the_anchors_and_equalities_between_them(ctype, rpy, xyz2, neq, rows, link2):
    if xyz2 is None:  # the coupler's end pinned to the base (the world body) where it is at home
        r0 = fourbar()
        rd = r0.create_data()
        pin.forwardKinematics(r0.model, rd.data, closure.solve_closure(r0, rd, r0.q_home))
        xyz2 = " ".join(map(repr, (rd.data.oMi[r0.model.getJointId("coupler_joint")] * np.array([1.0, 0, 0])).tolist()))
    r = fourbar(ctype, rpy, xyz2, link2=link2)
    m, d = mjcf.load_mujoco(r)
    assert m.neq == neq and [int(t) for t in m.eq_type] == [int(mujoco.mjtEq.mjEQ_WELD if ctype == "weld" else
                                                                 mujoco.mjtEq.mjEQ_CONNECT)] * neq
    tags = ["loop"] if neq == 1 else ["loop_a", "loop_b"]
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_EQUALITY, e) for e in range(m.neq)] == tags
    np.testing.assert_allclose(m.eq_solref, [[0.002, 1.0]] * neq)
    np.testing.assert_allclose(m.eq_solimp, [[0.9999, 0.9999, 0.001, 0.5, 2.0]] * neq)
    data = r.model.createData()
    rng = np.random.default_rng(3)
    for q in (closure.solve_closure(r, r.create_data(), r.q_home, fixed_v=[]), rng.uniform(-1, 1, 3)):
        d.qpos[:] = mjcf.qpos_from_pin(r, q)
        mujoco.mj_forward(m, d)
        pin.forwardKinematics(r.model, data, q)
        for tag, (j1, M1, j2, M2, six) in zip(tags, r.anchor_pairs(r.closures[0].spec)):
            for s, j, M in ((f"{tag}_1", j1, M1), (f"{tag}_2", j2, M2)):
                p, R = sites_world(m, d, s)
                np.testing.assert_allclose(p, (data.oMi[j] * M).translation, atol=1e-12)
                np.testing.assert_allclose(R, (data.oMi[j] * M).rotation, atol=1e-12)
        assert d.nefc == rows
        assert [m.site_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{tags[0]}_2")]] == [body_id(m, link2) if
                                                                                               link2 != "base" else 0]
        ours = closure.residual(r, r.create_data(), q)
        if ctype != "weld":  # the points' gaps: MuJoCo's violation is ours (world frame: the same norms)
            np.testing.assert_allclose(np.linalg.norm(d.efc_pos.reshape(-1, 3), axis=1),
                                       np.linalg.norm(ours.reshape(-1, 3), axis=1), atol=1e-12)
        else:
            assert (np.abs(d.efc_pos).max() < 1e-10) == (np.abs(ours).max() < 1e-10)


def test_task_site_and_custom_solver_settings():
    r = fourbar()
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, solref=(0.01, 0.5), solimp=(0.9, 0.95, 0.002, 0.4, 3.0)))
    np.testing.assert_allclose(m.eq_solref[0], [0.01, 0.5])
    np.testing.assert_allclose(m.eq_solimp[0], [0.9, 0.95, 0.002, 0.4, 3.0])
    s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "task")
    assert s >= 0
    f = r.model.frames[r.task_frame_id]
    assert m.site_bodyid[s] == body_id(m, mjcf._body_names(r)[f.parentJoint])
    np.testing.assert_allclose(m.site_pos[s], f.placement.translation, atol=1e-15)
    np.testing.assert_allclose(m.site_size[s], [0.005, 0.005, 0.005])
    np.testing.assert_allclose(m.site_rgba[s], [1, 0.3, 0.1, 1], atol=1e-7)


def test_joint_couplings_are_joint_equalities_with_mujocos_polynomial():
    r = fourbar(extra='<joint_coupling name="cp" joint="rocker_joint" with="crank_joint" polycoef="0.1 -0.5 0.3" '
                      'origin="0.2 0.3"/>')
    m, d = mjcf.load_mujoco(r, keyframe=False)
    assert m.neq == 2 and m.eq_type[1] == mujoco.mjtEq.mjEQ_JOINT
    assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_EQUALITY, 1) == "cp"
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in (m.eq_obj1id[1], m.eq_obj2id[1])] == [
        "rocker_joint", "crank_joint"]
    rng = np.random.default_rng(4)
    for _ in range(3):  # MuJoCo's violation of its polynomial (about qpos0 = 0) is the coupling's residual
        q = rng.uniform(-1, 1, 3)
        d.qpos[:] = mjcf.qpos_from_pin(r, q)
        mujoco.mj_forward(m, d)
        assert d.efc_pos[3] == pytest.approx(r.couplings[0].residual(q), abs=1e-12)
    single = fourbar(extra='<joint_coupling name="one" joint="rocker_joint" polycoef="0.25" origin="0.1 0"/>')
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(single, keyframe=False))
    assert m.eq_obj2id[1] == -1 and m.eq_data[1][:5].tolist() == [0.35, 0, 0, 0, 0]


@pytest.mark.parametrize("element,words", [
    ('<spring joint="j2" stiffness="1" reference="0"/>', "<spring joint='j2'>: not a revolute or prismatic joint of the tree"),
    ('<joint_coupling name="c" joint="j4" with="j6"/>', "<joint_coupling name='c'>: 'j6' is not a revolute or prismatic "
                                                         "joint of the tree"),
    ('<tendon_transmission name="t"><joint name="j2" coefficient="1"/></tendon_transmission>',
     "<transmission name='t'>: joint 'j2' is not a revolute or prismatic joint of the tree")])
def test_a_continuous_joint_has_no_spring_coupling_or_tendon(element, words):
    """(its q is Pinocchio's (cos, sin) pair, which they read as the angle: the export's MuJoCo model, whose
    hinge has the angle, disagreed with ours)"""
    with pytest.raises(DescriptionError) as e:
        quiet(SERIAL.replace("</robot>", element + "</robot>"), "serial")
    assert str(e.value) == f"serial: {words}"
    r = quiet(SERIAL.replace("</robot>", '<joint_coupling name="c" joint="j4" with="j1"/></robot>'), "serial")
    assert r.couplings[0].spec.other == "j1"


def test_tendon_transmissions_are_fixed_tendons_with_a_motor():
    text = SERIAL.replace(transmission("j3", -0.5), "").replace(transmission("j4", 1), "").replace(
        "<transmission", '<tendon_transmission name="tt"><joint name="j3" coefficient="1.5"/><joint name="j4" '
                         'coefficient="-0.5"/><actuator name="tm"><mechanicalReduction>2</mechanicalReduction></actuator>'
                         '</tendon_transmission><transmission', 1)  # the first motor: the others follow it
    r = quiet(text, "tendon")
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(r, keyframe=False))
    assert m.ntendon == 1 and mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, 0) == "tt"
    adr = m.tendon_adr[0]
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.wrap_objid[w]) for w in range(adr, adr + 2)] == ["j3", "j4"]
    assert m.wrap_prm[adr:adr + 2].tolist() == [1.5, -0.5]
    k = list(r.actuated_joints).index("j3")
    assert k == 0
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(m.nu)]
    assert names[k] == "tt_motor" and m.actuator_trntype[k] == mujoco.mjtTrn.mjTRN_TENDON
    assert m.actuator_gear[k][0] == 2.0 and m.actuator_ctrllimited[k] == 0
    assert [n for i, n in enumerate(names) if i != k] == [f"{j}_motor" for j in r.actuated_joints if j != "j3"]


# --- files, timing ----------------------------------------------------------------------------------------

def test_export_writes_the_file_into_new_folders(tmp_path, serial):
    r = serial[0]
    path = mjcf.export_mjcf(r, tmp_path / "a" / "b" / "s.xml", visuals=False)
    assert path == tmp_path / "a" / "b" / "s.xml" and path.read_text() == mjcf.to_mjcf(r, visuals=False)
    path = mjcf.export_mjcf("fourbar", tmp_path / "f.xml")
    assert path.read_text() == mjcf.to_mjcf(pd.load("fourbar"))
    text = mjcf.to_mjcf(pd.load("fourbar"))
    assert text.startswith('<mujoco model="fourbar">\n  <!-- generated by parallel_dyn.mjcf from fourbar.urdf -->\n')
    assert text.endswith("</mujoco>\n")
    assert "<!-- generated by parallel_dyn.mjcf from serial -->" in mjcf.to_mjcf(r)


def fake_clock(monkeypatch, durations):
    """perf_counter() giving the step loop these durations [s], one per sample; mj_step records its n."""
    ticks = iter([t for k, dt in enumerate(durations) for t in (10.0 * k, 10.0 * k + dt)])
    monkeypatch.setattr(mjcf.time, "perf_counter", lambda: next(ticks))
    steps = []
    monkeypatch.setattr(mujoco, "mj_step", lambda m, d, n: steps.append(n))
    return steps


def test_step_timing_on_a_fake_clock(monkeypatch):
    steps = fake_clock(monkeypatch, [1.0, 4.0, 2.0])
    assert mjcf.mujoco_step_us("fourbar", repeat=3, steps=4) == 2e6 / 4  # the median sample, per step
    assert steps == [4, 4, 4]
    steps = fake_clock(monkeypatch, [1.0, 4.0, 2.0] * 3)
    timed = mjcf.mujoco_stepper(pd.load("fourbar"))
    assert timed(3, 5) == 1e6 / 5 and timed(3, 5, reduce=np.sum) == 7e6 / 5 and timed(3, 2, np.max) == 4e6 / 2
    steps = fake_clock(monkeypatch, [0.5] * 200)
    assert mjcf.mujoco_step_us("fourbar") == 0.5e6 / 100 and steps == [100] * 200  # the defaults
    seen = []
    monkeypatch.setattr(mujoco, "mj_step", lambda m, d, n: seen.append(m.opt.timestep))
    fake_clock_ticks = iter(np.arange(0.0, 10.0, 1.0))
    monkeypatch.setattr(mjcf.time, "perf_counter", lambda: next(fake_clock_ticks))
    assert mjcf.mujoco_step_us("fourbar", repeat=1, steps=1, timestep=2e-3) == 1e6 and seen == [2e-3]  # to the export


def test_the_stepper_holds_the_robot_at_rest_with_gravity_compensation(monkeypatch):
    seen = []
    real = mujoco.mj_forward

    def forward(m, d):
        real(m, d)
        seen.append((d.qpos.copy(), d.ctrl.copy(), d.qvel.copy()))
    monkeypatch.setattr(mujoco, "mj_forward", forward)
    r = pd.load("fourbar")
    mjcf.mujoco_stepper(r)(2, 50)  # each sample from the same state (reset: at rest)
    q = closure.solve_closure(r, r.create_data(), r.q_home)
    from parallel_dyn import dynamics
    tau = dynamics.inverse_dynamics(r, r.create_data(), q, np.zeros(3), np.zeros(3)).tau_a
    assert len(seen) == 2
    for qpos, ctrl, qvel in seen:
        np.testing.assert_allclose(qpos, mjcf.qpos_from_pin(r, q), atol=0)
        np.testing.assert_allclose(ctrl, tau, atol=1e-12)
        np.testing.assert_array_equal(qvel, 0)
    assert np.abs(tau).max() > 0.1
    under = quiet(SERIAL, "serial")  # an underactuated robot: no inverse model, no effort
    seen.clear()
    mjcf.mujoco_stepper(under, keyframe=False)(1, 1)
    assert seen[0][1].tolist() == [0.0] * 4
