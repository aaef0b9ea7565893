"""Serial robots of example-robot-data through load_urdf (serial defaults, meshes), mesh resolution,
and the Gough-Stewart's telescopic leg visuals."""
import warnings

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K, packages
from parallel_dyn.robot import MissingMeshWarning

ERD = packages.share_dir("example-robot-data")
ARMS = {"ur5": "ur_description/urdf/ur5_robot.urdf", "panda": "panda_description/urdf/panda.urdf"}


@pytest.fixture(scope="module")
def arms():
    return {n: pd.load_urdf(ERD / "robots" / f) for n, f in ARMS.items()}


def test_share_dir_is_the_installed_wheel():
    assert ERD is not None and (ERD / "robots" / ARMS["ur5"]).is_file()
    assert packages.share_dir("no-such-distribution") is None


@pytest.mark.parametrize("name, n, end", [("ur5", 6, "wrist_3_link"), ("panda", 8, "panda_hand")])
def test_serial_arm_loads_as_it_is(arms, name, n, end):
    r = arms[name]
    independent = pin.buildModelFromUrdf(str(ERD / "robots" / ARMS[name]), mimic=True)
    # every joint actuated but a <mimic> one (the Panda's second finger follows the first), no closure
    assert r.nc == 0 and r.n_act == r.nv == independent.nv == n and r.mimic_honoured == (name == "panda")
    assert r.task.link == end and r.task_names == ("x", "y", "z", "roll", "pitch", "yaw")
    # every visual is a mesh found in the installed package
    assert r.visual_model.ngeoms >= 7
    assert all(str(g.meshPath).startswith(str(ERD)) for g in r.visual_model.geometryObjects)


@pytest.mark.parametrize("name", ARMS)
def test_serial_inverse_dynamics_is_rnea(arms, name):
    """Task-space ID (IK, velocity and acceleration maps, G^T rnea) against pinocchio.rnea of the file
    loaded by Pinocchio alone, at the joint motion the task motion implies."""
    r = arms[name]
    rd = r.create_data()
    m = pin.buildModelFromUrdf(str(ERD / "robots" / ARMS[name]), mimic=True)  # the Panda's fingers: one coordinate
    d = m.createData()
    rng = np.random.default_rng(1)
    q0 = (m.lowerPositionLimit + m.upperPositionLimit) / 2 + rng.uniform(-0.3, 0.3, m.nq) * np.minimum(
        1.0, (m.upperPositionLimit - m.lowerPositionLimit) / 2)
    x, _ = K.forward_kinematics(r, rd, q0)
    xd, xdd = rng.normal(size=6) * 0.1, rng.normal(size=6) * 0.1
    res = D.inverse_dynamics_task(r, rd, x, xd, xdd, q_guess=q0)
    assert np.allclose(K.task_pose(r, rd, res.q), x, atol=1e-10)
    assert np.allclose(K.task_jacobian(r, rd, res.q) @ res.v, xd, atol=1e-10)
    assert np.allclose(K.task_jacobian(r, rd, res.q) @ res.a + K.task_drift(r, rd, res.q, res.v), xdd, atol=1e-9)
    tau = pin.rnea(m, d, res.q, res.v, res.a) + m.damping * res.v  # the URDF's joint dampers (Pinocchio reads them)
    assert np.abs(res.tau_a - tau).max() < 1e-9 * max(1.0, np.abs(tau).max())
    assert np.abs(tau).max() > 1.0  # gravity at least: the comparison is not of zeros


def test_continuous_joints_and_untransmitted_joints_of_serial_arms():
    """Kinova's continuous joints become one-angle revolute joints without stops (same dynamics as
    Pinocchio's (cos, sin) joints); Z1's gripper joint, which its transmissions leave out, is actuated."""
    f = ERD / "robots/kinova_description/robots/kinova.urdf"
    with pytest.warns(pd.robot.LoadWarning, match="j2s6s200_joint_finger_1_trans'> of the fixed joint"):
        r = pd.load_urdf(f)
    m = pin.buildModelFromUrdf(str(f))
    assert r.n_act == r.nv == m.nv == 6 and m.nq == 9  # three continuous joints: (cos, sin) in Pinocchio
    rng = np.random.default_rng(2)
    q = (r.model.lowerPositionLimit + r.model.upperPositionLimit) / 2
    q = np.clip(q, -1, 1) + rng.uniform(-0.5, 0.5, r.nq)
    v, a = rng.normal(size=r.nv), rng.normal(size=r.nv)
    q_pin = np.concatenate([[np.cos(q[k]), np.sin(q[k])] if m.joints[k + 1].nq == 2 else [q[k]] for k in range(r.nq)])
    tau = pin.rnea(m, m.createData(), q_pin, v, a)
    assert np.abs(D.inverse_dynamics(r, r.create_data(), q, v, a).tau_a - tau).max() < 1e-10
    assert r.model.upperPositionLimit[0] >= 1e9
    z1 = pd.load_urdf(ERD / "robots/z1_description/urdf/z1.urdf")
    assert z1.actuated_joints[-1] == "jointGripper" and z1.n_act == z1.nv == 7


def test_task_link_and_coordinates_can_be_chosen():
    r = pd.load_urdf(ERD / "robots" / ARMS["ur5"], task_link="tool0", task_coordinates="x y z")
    assert r.task.link == "tool0" and r.n_task == 3
    with pytest.raises(pd.ParallelDynError, match="serial URDF"):
        pd.robot.robot_from_text(pd.load("fourbar").urdf_text, "fourbar", task_link="crank")


STL = """solid t
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0.1 0
 endloop
endfacet
endsolid t
"""


def _urdf(mesh_names):
    links = "".join(f'<link name="l{k}"><visual><geometry><mesh filename="{m}"/></geometry></visual></link>'
                    for k, m in enumerate(mesh_names))
    joints = "".join(f'<joint name="j{k}" type="revolute"><parent link="l{k - 1}"/><child link="l{k}"/>'
                     f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                     for k in range(1, len(mesh_names)))
    return f'<robot name="meshy">{links}{joints}</robot>'


def test_meshes_resolve_against_the_urdf_folder_and_a_missing_one_warns(tmp_path):
    pkg = tmp_path / "meshy_description"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    (pkg / "meshes" / "a.stl").write_text(STL)
    f = pkg / "urdf" / "meshy.urdf"
    f.write_text(_urdf(["package://meshy_description/meshes/a.stl", "../meshes/a.stl",
                        "package://meshy_description/meshes/gone.stl", f"file://{pkg / 'meshes' / 'a.stl'}"]))
    with pytest.warns(MissingMeshWarning, match=r"link 'l2': mesh 'package://meshy_description/meshes/gone.stl'"):
        r = pd.load_urdf(f)
    names = [g.name.rsplit("_", 1)[0] for g in r.visual_model.geometryObjects]
    assert names == ["l0", "l1", "l3"]  # the missing one left out, the load went on
    assert all(g.meshPath == str(pkg / "meshes" / "a.stl") for g in r.visual_model.geometryObjects)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert r.n_act == 3 and r.nv == 3  # the dynamics do not depend on meshes


def test_gough_stewart_legs_are_connected_telescopes():
    """Barrel (from the U joint) and rod (back from the S joint) overlap along each leg at the home
    pose and at poses whose legs span 0.92-1.85 m: read from the visual model's placed cylinders, not
    from the parameters."""
    r = pd.load("gough_stewart")
    rd = r.create_data()
    gm = r.visual_model
    gd = gm.createData()
    m = r.model
    lengths = []
    for x in ([-1.5, 0, 1, 0, 0, 0], [-1.7, 0.2, 0.8, 0, 0, 0], [-1.25, -0.25, 1.2, 0.2, 0.2, 0.4]):
        qa, q = K.inverse_kinematics(r, rd, x, q_guess=r.q_home)
        lengths += list(qa)
        pin.forwardKinematics(m, rd.data, q)
        pin.updateGeometryPlacements(m, rd.data, gm, gd)
        for i in range(1, 7):
            base = rd.data.oMi[m.getJointId(f"leg{i}_phi")].translation
            axis = rd.data.oMi[m.getJointId(f"leg{i}_l")].rotation[:, 0]
            s = {}
            for k, g in enumerate(gm.geometryObjects):
                if type(g.geometry).__name__ == "Cylinder" and g.name.startswith((f"leg{i}_cyl", f"leg{i}_rod")):
                    h = g.geometry.halfLength
                    s[g.name.split("_")[1]] = sorted(float((gd.oMg[k].act(np.array([0, 0, z])) - base) @ axis)
                                                     for z in (-h, h))
            assert set(s) == {"cyl", "rod"}
            overlap = min(s["cyl"][1], s["rod"][1]) - max(s["cyl"][0], s["rod"][0])
            assert overlap > 0.01, (i, x, s)
            assert s["cyl"][1] < qa[i - 1] and abs(s["rod"][1] - qa[i - 1]) < 1e-9  # barrel short of the S joint
    assert min(lengths) < 0.93 and max(lengths) > 1.85


def test_a_relative_mesh_name_is_not_looked_up_in_the_working_folder(tmp_path, monkeypatch):
    (tmp_path / "a.stl").write_text("solid a\nendsolid a\n")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robot").mkdir()
    assert packages.resolve_mesh("a.stl", tmp_path / "robot") is None
    assert packages.resolve_mesh("a.stl", None) is None
    assert packages.resolve_mesh("../a.stl", tmp_path / "robot") == (tmp_path / "a.stl").resolve()
    assert packages.resolve_mesh(f"file://{tmp_path / 'a.stl'}", None) == (tmp_path / "a.stl").resolve()
