"""Importers of peer formats (parallel_dyn.importers) and what those robots need of the format: frames as
anchors, ball joints in the tree, unlimited joints, idle internal DOFs, assembly from far away, mass
warnings. The peer models are read from PARALLEL_DYN_PEER_MODELS (default /work/shared/peer-models),
never copied into the repository; the tests that need them skip, saying so, when the folder is absent."""
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K
from parallel_dyn.importers.epr import import_epr
from parallel_dyn.physics_checks import PhysicsWarning
from parallel_dyn.robot import robot_from_text

PEER = Path(os.environ.get("PARALLEL_DYN_PEER_MODELS", "/work/shared/peer-models"))
EPR = PEER / "example-parallel-robots"
needs_peer = pytest.mark.skipif(not EPR.is_dir(), reason=f"peer models not found at {EPR} "
                                "(set PARALLEL_DYN_PEER_MODELS to the folder holding example-parallel-robots/)")
EPR_MODELS = sorted(p.name for p in EPR.iterdir() if (p / "robot.yaml").is_file()) if EPR.is_dir() else []
# As published, kangaroo_like cannot close: five of its welds cannot close even alone (two proven from the
# URDF's numbers in test_kangaroo_loops_cannot_close_as_published), so its import is refused naming them.
CANNOT_CLOSE = {"kangaroo_like": ["loop2_", "loop7_", "loop8_", "loop9_", "loop10_"]}
# disney_like: free_universal4's axis misses the ankle ball's centre by 0.3 mm (CAD rounding), so the spin of
# universal_2 between them is not exactly idle and moves the foot (3e-4 per unit speed): locked on import
LOCK = {"disney_like": ["free_universal4"]}


def _load(text, source):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        return robot_from_text(text, source)


@pytest.fixture(scope="session")
def imported():
    """{name: Robot} of every example-parallel-robots model, imported once."""
    out = {}
    for n in EPR_MODELS:
        if n not in CANNOT_CLOSE:
            r = import_epr(EPR / n / "robot.urdf", EPR / n / "robot.yaml", lock=LOCK.get(n, ()))
            out[n] = _load(r.urdf_text, n)
    return out


@pytest.fixture(scope="session")
def refusals():
    """{name: the import's error message} of the models that cannot close."""
    out = {}
    for n in CANNOT_CLOSE:
        with pytest.raises(pd.DescriptionError, match="loops cannot close even alone") as e:
            import_epr(EPR / n / "robot.urdf", EPR / n / "robot.yaml")
        out[n] = str(e.value)
    return out


@needs_peer
@pytest.mark.parametrize("name", EPR_MODELS)
def test_epr_model_loads_solves_and_simulates(imported, refusals, name):
    """Closure solve, FK o IK, FD(ID) = identity and a short simulation conserving energy, per model."""
    if name in CANNOT_CLOSE:  # refused, naming each loop that cannot close even alone
        named = re.findall(r"'(loop\d+_)\w*' \(weld: its frames stay", refusals[name])
        assert named == CANNOT_CLOSE[name], refusals[name]
        return
    r = imported[name]
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)  # <home> is assembled: the passive joints stay
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-10
    assert np.all(np.isinf(r.model.upperPositionLimit[r.idx_qa]))  # no lower/upper: unlimited
    # FK o IK: a task pose near home back to the same actuated positions
    qa = q[r.idx_qa] + 1e-3 * np.cos(np.arange(r.n_act))  # digit_like: its assembled home has cond_passive 2e3
    x, q1 = K.forward_kinematics(r, rd, qa)
    qa2, q2 = K.inverse_kinematics(r, rd, x, q_guess=q)
    np.testing.assert_allclose(qa2, qa, atol=1e-8)
    # FD(ID) = identity: random actuator efforts -> accelerations -> the same efforts
    rng = np.random.default_rng(1)
    G = K.velocity_map(r, rd, q1)
    v = G @ rng.normal(size=r.n_act)
    tau_a = rng.normal(size=r.n_act)
    a = D.forward_dynamics(r, rd, q1, v, D.actuator_torque_vector(r, tau_a))
    res = D.inverse_dynamics(r, rd, q1, v, a)
    np.testing.assert_allclose(res.tau_a, tau_a, atol=1e-6 * max(1.0, np.abs(tau_a).max()))
    np.testing.assert_allclose(res.a, a, atol=1e-6 * max(1.0, np.abs(a).max()))  # idle DOFs already effort-free
    # short passive simulation from rest: closed loops, energy kept (RK4)
    E0 = D.mechanical_energy(r, rd, q1, 0 * v)
    _, Q, V = D.simulate_passive(r, rd, q1, 0 * v, 0.02, 1e-3)
    E1 = D.mechanical_energy(r, rd, Q[-1], V[-1])
    assert np.linalg.norm(closure.residual(r, rd, Q[-1])) < 1e-6
    assert abs(E1 - E0) < 1e-4 * max(1.0, abs(E0), D.mechanical_energy(r, rd, Q[-1], 0 * V[-1]) - E0 + 1)


def _off_plane_gap(m, d, loop, hinge, spin, slide, ball):
    """kangaroo_like's actuator loops (2: an ankle motor, 8: the knee motor): the motor body turns about the
    rod's own slide line (`spin`, then `slide` along it), the rod end is welded to a ball (`ball`: three
    revolutes at one point) and the only other joint of the loop is a `hinge`. Checks that structure and
    returns n.(c - C): c the point of the slide line the ball's centre must reach, C the ball's centre, n
    the hinge axis. Each joint of the loop keeps n.c and n.C (the line is perpendicular to n and turns
    about n or not at all; C turns about n or not at all), so a nonzero value means the loop never closes."""
    pin.framesForwardKinematics(m, d, pin.neutral(m))
    J = {k: m.getJointId(n) for k, n in dict(hinge=hinge, spin=spin, slide=slide, ball=ball).items()}
    b1, b2 = J["ball"] + 1, J["ball"] + 2  # the ball's other two revolutes, at its centre
    assert m.parents[b1] == J["ball"] and m.parents[b2] == b1
    assert np.linalg.norm(m.jointPlacements[b1].translation) + np.linalg.norm(m.jointPlacements[b2].translation) == 0
    fa, fb = m.getFrameId(f"closedloop{loop}_A"), m.getFrameId(f"closedloop{loop}_B")
    ends = {m.frames[fa].parentJoint, m.frames[fb].parentJoint}
    assert ends == {J["slide"], b2} and m.parents[J["slide"]] == J["spin"]

    def up(j):
        out = []
        while j:
            out.append(j)
            j = m.parents[j]
        return out
    chains = [up(j) for j in ends]
    loop_joints = set(chains[0]) ^ set(chains[1])  # the joints between the common body and each frame
    assert loop_joints == {J["hinge"], J["spin"], J["slide"], J["ball"], b1, b2}
    assert {m.joints[J[k]].shortname() for k in ("hinge", "spin")} == {"JointModelRZ"}
    assert m.joints[J["slide"]].shortname() == "JointModelPZ"
    n = d.oMi[J["hinge"]].rotation[:, 2]
    o, a = d.oMi[J["spin"]].translation, d.oMi[J["spin"]].rotation[:, 2]
    assert abs(n @ a) < 1e-12 and np.linalg.norm(np.cross(a, d.oMi[J["slide"]].rotation[:, 2])) < 1e-12
    assert m.frames[fa].parentJoint == J["slide"]  # A on the rod, B on the ball's last body
    c = (d.oMf[fa] * m.frames[fb].placement.inverse()).translation  # where the weld puts the ball's centre
    assert np.linalg.norm(np.cross(c - o, a)) < 1e-12  # c on the slide line
    return float(n @ (c - d.oMi[J["ball"]].translation))


@needs_peer
def test_kangaroo_loops_cannot_close_as_published(refusals):
    """The proof that kangaroo_like as published does not assemble, from its URDF's own numbers: loop 2
    (ankle motor 1) and loop 8 (knee motor) each keep a fixed offset along their hinge axis between the
    rod's end and the ball it is welded to, 5.25 mm and 0.5 mm: no joint values close them. The import's
    refusal (a second, numerical formulation) reports the same gaps for those loops."""
    m = pin.buildModelFromUrdf(str(EPR / "kangaroo_like" / "robot.urdf"))
    d = m.createData()
    g2 = _off_plane_gap(m, d, 2, "hip_transmission_2", "frame_motor_foot2", "motor_ankle1", "part_9_cylinder_5_rev0")
    g8 = _off_plane_gap(m, d, 8, "upper_knee", "frame_motor_knee", "motor_knee", "part_1_cylinder_6_rev0")
    assert abs(g2) == pytest.approx(5.25e-3, abs=1e-10) and abs(g8) == pytest.approx(5.0e-4, abs=1e-10)  # CAD digits
    msg = refusals["kangaroo_like"]
    for k, g in ((2, g2), (8, g8)):
        mm = float(re.search(rf"'loop{k}_\w*' \(weld: its frames stay ([0-9.]+) mm", msg).group(1))
        assert mm == pytest.approx(abs(g) * 1e3, rel=2e-3)  # the closest the solver finds, rotations traded in
    # Not CAD rounding alone: with loop 8's ball moved onto the plane the loop closes, but its one motion
    # left is the rod's idle spin: the knee and its motor are locked (the motor body needs a pivot across)
    from scipy.linalg import null_space
    from scipy.optimize import least_squares
    text = (EPR / "kangaroo_like" / "robot.urdf").read_text()
    i = text.index('<joint name="part_1_cylinder_6_rev0"')
    text = text[:i] + text[i:].replace("-0.072000000000000036193", f"{-0.072 + abs(g8)!r}", 1)
    m = pin.buildModelFromXML(text)
    d = m.createData()
    fa, fb = m.getFrameId("closedloop8_A"), m.getFrameId("closedloop8_B")

    def weld(q):
        pin.framesForwardKinematics(m, d, q)
        return pin.log6(d.oMf[fa].inverse() * d.oMf[fb]).vector
    q = least_squares(weld, np.zeros(m.nq), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    assert np.linalg.norm(weld(q)) < 1e-9
    pin.computeJointJacobians(m, d, q)
    names = ["upper_knee", "motor_knee", "frame_motor_knee", "part_1_cylinder_6_rev0", "part_1_cylinder_6_rev1",
             "part_1_cylinder_6_rev2"]
    J = (d.oMf[fa].inverse() * d.oMf[fb]).action @ pin.getFrameJacobian(m, d, fb, pin.LOCAL) \
        - pin.getFrameJacobian(m, d, fa, pin.LOCAL)  # the relative twist of B in A's frame
    N = null_space(J[:, [m.joints[m.getJointId(n)].idx_v for n in names]])
    assert N.shape[1] == 1 and np.abs(N[:2, 0]).max() < 1e-8  # upper_knee and motor_knee cannot move


@needs_peer
def test_fivebar_dummy_spheres_warned_and_spin_idle():
    """The 654-tonne spheres at the five-bar's closure load with a warning naming them; welding the two
    spheres leaves one idle DOF (they spin about the closure joints' common axis), found and named, and
    the velocity map, the dynamics and mobility agree with it."""
    r = import_epr(EPR / "5bar_linkage" / "robot.urdf", EPR / "5bar_linkage" / "robot.yaml")
    with pytest.warns(PhysicsWarning, match=r"'sphere' 6\.545e\+05 kg, 'sphere_2'"):
        robot = robot_from_text(r.urdf_text, "fivebar")
    assert any("sphere" in n and "idle" in n for n in r.notes)
    idle = K.idle_dofs(robot)
    assert len(idle) == 1 and set(idle[0].bodies[:2]) == {"sphere", "sphere_2"}
    assert set(idle[0].joints) == {"closedloop1_A", "closedloop1_B"}
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    pin.forwardKinematics(robot.model, rd.data, q)
    jz = rd.data.oMi[robot.model.getJointId("closedloop1_A")].rotation[:, 2]  # the joint's axis (z) in world
    assert abs(abs(np.dot(jz, idle[0].axis)) - 1) < 1e-9
    assert K.mobility(robot, rd, q) == robot.n_act + 1
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    assert np.abs(Jc @ K.velocity_map(robot, rd, q, Jc)).max() < 1e-10


@needs_peer
def test_ball_joints_match_three_revolutes():
    """The same robot with its three-revolute balls merged into spherical joints and without: the same
    forward kinematics (two formulations of the same mechanism)."""
    text = import_epr(EPR / "talos_like" / "robot.urdf", EPR / "talos_like" / "robot.yaml").urdf_text
    text = re.sub(r'<joint name="ball_[^"]*" value="[^"]*"/>', "", text)  # both start at zero rotation
    ball = _load(text, "ball")
    rev = _load(re.sub(r"<spherical_joint [^>]*/>", "", text), "rev")
    assert len(ball.description.spherical_joints) == 2 and not rev.description.spherical_joints
    assert ball.nv == rev.nv and ball.nq == rev.nq + 2  # a quaternion (4) for three angles, twice
    rb, rr = ball.create_data(), rev.create_data()
    qa = ball.q_home[ball.idx_qa]
    np.testing.assert_allclose(K.forward_kinematics(ball, rb, qa)[0], K.forward_kinematics(rev, rr, qa)[0], atol=1e-9)
    # the same physics at the same configuration (the rods' idle spins set equal: their CoMs are a little
    # off their axes): the actuated model and the foot's acceleration from rest under the same efforts
    qb = closure.solve_closure(ball, rb, ball.q_home)
    qr = _same_configuration(ball, qb, rev)
    assert np.linalg.norm(closure.residual(rev, rr, qr)) < 1e-10
    amb, amr = D.actuated_model(ball, rb, qb, va=np.zeros(6)), D.actuated_model(rev, rr, qr, va=np.zeros(6))
    np.testing.assert_allclose(amb.M, amr.M, rtol=1e-8, atol=1e-10 * np.abs(amr.M).max())
    np.testing.assert_allclose(amb.g, amr.g, rtol=1e-8, atol=1e-10 * np.abs(amr.g).max())
    tau = np.linspace(-1, 1, 6)
    xdd = [K.task_jacobian(r, d, q) @ D.forward_dynamics(r, d, q, np.zeros(r.nv), D.actuator_torque_vector(r, tau))
           for r, d, q in ((ball, rb, qb), (rev, rr, qr))]
    np.testing.assert_allclose(xdd[0], xdd[1], rtol=1e-7, atol=1e-9 * np.abs(xdd[1]).max())


def _same_configuration(ball, qb, rev):
    """rev's configuration equal to ball's qb: 1-DOF joints copied, each ball's three angles solved so that
    the body after them has the ball's orientation."""
    from scipy.optimize import least_squares
    qr = pin.neutral(rev.model)
    for j in range(1, rev.model.njoints):
        n = rev.model.names[j]
        if ball.model.existJointName(n):
            qr[rev.model.joints[j].idx_q] = qb[ball.model.joints[ball.model.getJointId(n)].idx_q]
    mb, mr = ball.model, rev.model
    for sp in ball.description.spherical_joints:
        jb = mb.joints[mb.getJointId(sp.name)]
        R = pin.Quaternion(qb[jb.idx_q:jb.idx_q + 4]).matrix()
        ids = [mr.getJointId(n) for n in sp.joints]
        target = R @ mr.jointPlacements[ids[1]].rotation @ mr.jointPlacements[ids[2]].rotation  # at q = 0

        def resid(t):
            d = mr.createData()
            q = qr.copy()
            q[[mr.joints[i].idx_q for i in ids]] = t
            pin.forwardKinematics(mr, d, q)
            Rj = (d.oMi[mr.parents[ids[0]]] * mr.jointPlacements[ids[0]]).rotation.T @ d.oMi[ids[2]].rotation
            return pin.log3(Rj.T @ target)
        t = least_squares(resid, np.zeros(3), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        qr[[mr.joints[i].idx_q for i in ids]] = t
    return qr


@needs_peer
def test_assembly_from_far_away(imported):
    """wl16_like at q = 0: with its motors held at 0 the loops cannot close (the issue's symptom);
    `closure.assemble` (every joint free, loop by loop if needed) finds an assembled configuration."""
    r = imported["wl16_like"]
    rd = r.create_data()
    q0 = pin.neutral(r.model)
    with pytest.raises(pd.ClosureError, match="did not converge"):
        closure.solve_closure(r, rd, q0)
    q = closure.assemble(r, rd, q0)
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-10 and np.abs(q[r.idx_qa]).max() > 0.1


def test_true_type_two_singularity_keeps_its_error(imported):
    """With an idle DOF the velocity map works; a passive Jacobian losing one rank more than the idle DOFs
    (a type-II singularity) still raises its own SingularityError."""
    r = imported["5bar_linkage"] if EPR.is_dir() else pytest.skip(f"peer models not found at {EPR}")
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    _, Jc = closure.residual_and_jacobian(r, rd, q)
    K.passive_map(r, Jc)  # fine: only the idle spin is missing
    bad = Jc.copy()
    bad[:, r.joint_v_index("free2")] = bad[:, r.joint_v_index("free1")]  # one more direction the loops cannot lock
    with pytest.raises(pd.SingularityError, match=r"beyond its 1 idle DOF.*type-II"):
        K.passive_map(r, bad)


CASSIE = PEER / "mujoco_menagerie" / "agility_cassie" / "cassie.xml"


CASSIE_SPRINGS = ["left-shin", "left-heel-spring", "right-shin", "right-heel-spring"]


@pytest.fixture(scope="session")
def cassie():
    """Cassie with its four leaf springs locked (--lock: fully actuated, for FK, IK and ID; the sprung robot
    is tests/test_springs_underactuated.py's)."""
    from parallel_dyn.importers.mjcf import import_mjcf
    res = import_mjcf(CASSIE, lock=CASSIE_SPRINGS)
    return res, _load(res.urdf_text, "cassie")


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
def test_mjcf_cassie_imports_and_runs(cassie):
    """MuJoCo's Cassie: 10 motors (gear kept as mechanicalReduction), 4 connect equalities as spherical
    closures, the achilles ball joints in the tree, two feet as tasks, the springs kept and reported (locked here); the
    two achilles rods spin idle. Closure solve, FK o IK, FD(ID) on the imported robot."""
    res, r = cassie
    assert r.n_act == 10 and len(r.closures) == 4 and len(r.tasks) == 2
    assert sorted(r.reduction) == sorted([25, 25, 16, 16, 50] * 2)
    assert any("springs" in n and "left-shin" in n for n in res.notes) and any("locked" in n for n in res.notes)
    assert len(r.description.spherical_joints) == 2 and len(K.idle_dofs(r)) == 2
    assert {i.bodies[0] for i in K.idle_dofs(r)} == {"left-achilles-rod", "right-achilles-rod"}
    assert r.model.armature[r.joint_v_index("left-hip-pitch")] == pytest.approx(0.09344)
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    qa = q[r.idx_qa] + 1e-3
    x, q1 = K.forward_kinematics(r, rd, qa)
    np.testing.assert_allclose(K.inverse_kinematics(r, rd, x, q_guess=q)[0], qa, atol=1e-8)
    tau_a = np.linspace(-1, 1, r.n_act)
    v = K.velocity_map(r, rd, q1) @ np.linspace(0.5, -0.5, r.n_act)
    a = D.forward_dynamics(r, rd, q1, v, D.actuator_torque_vector(r, tau_a))
    np.testing.assert_allclose(D.inverse_dynamics(r, rd, q1, v, a).tau_a, tau_a, atol=1e-6)


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
def test_mjcf_import_keeps_mujoco_inertia(cassie):
    """The imported tree has MuJoCo's joint-space mass matrix (armature included) at the same qpos:
    mj_fullM of the compiled MJCF (springs locked there too) against pin.crba of the import."""
    import mujoco
    from lxml import etree
    from parallel_dyn.importers.mjcf import _strip_files
    _, r = cassie
    xml = etree.parse(str(CASSIE)).getroot()
    _strip_files(xml)
    m = mujoco.MjModel.from_xml_string(etree.tostring(xml, encoding="unicode"))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)  # qpos0
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    q = r.q_home.copy()
    for j in range(1, r.model.njoints):  # MuJoCo's qpos0, in the import's coordinates (same names)
        name, jm = r.model.names[j], r.model.joints[j]
        mj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        a = m.jnt_qposadr[mj]
        q[jm.idx_q:jm.idx_q + jm.nq] = (m.qpos0[a:a + 4][[1, 2, 3, 0]] if jm.nq == 4 else m.qpos0[a])
    Mp = pin.crba(r.model, r.create_data().data, q)
    idx = []  # MuJoCo dof of each Pinocchio velocity (a ball's angular velocity: same local frame)
    for j in range(1, r.model.njoints):
        mj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, r.model.names[j])
        idx += list(range(m.jnt_dofadr[mj], m.jnt_dofadr[mj] + r.model.nvs[j]))
    np.testing.assert_allclose(Mp, M[np.ix_(idx, idx)], atol=1e-10 * np.abs(M).max())


def test_export_import_round_trip(tmp_path):
    """export-mjcf then import mjcf gives back the robot: the same forward kinematics and actuated mass
    matrix (a shipped robot, no peer model needed)."""
    from parallel_dyn.importers.mjcf import import_mjcf
    from parallel_dyn.mjcf import export_mjcf
    r0 = pd.load("delta")
    path = export_mjcf(r0, tmp_path / "delta.xml")
    r1 = _load(import_mjcf(path, task=["task"], coordinates=[" ".join(r0.task.coordinates)]).urdf_text, "rt")
    d0, d1 = r0.create_data(), r1.create_data()
    qa = closure.solve_closure(r0, d0, r0.q_home)[r0.idx_qa] + 0.1
    x0, q0 = K.forward_kinematics(r0, d0, qa)
    x1, q1 = K.forward_kinematics(r1, d1, qa, q_guess=q0)
    np.testing.assert_allclose(x1, x0, atol=1e-9)
    va = np.zeros(r0.n_act)
    np.testing.assert_allclose(D.actuated_model(r1, d1, q1, va=va).M, D.actuated_model(r0, d0, q0, va=va).M, rtol=1e-7)


@needs_peer
def test_near_idle_spin_named_with_its_remedy():
    """disney_like without the lock: the import fails naming the joints whose motion moves the foot with
    the motors locked, the mobility, and the remedy (--lock) — not a bare 'type-II singularity'."""
    with pytest.raises(pd.DescriptionError, match=r"free_universal4.*mobility 9 for 6 motors and 2 idle.*--lock"):
        import_epr(EPR / "disney_like" / "robot.urdf", EPR / "disney_like" / "robot.yaml")


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
def test_imported_two_feet_robot_in_the_simulator(cassie):
    """The simulator on the imported Cassie (two task frames, two idle rod spins): a PD law holding home
    for 50 ms; the compiled and the Python engines log the same two-feet task pose, read from each foot."""
    from types import SimpleNamespace

    from parallel_dyn import controllers as ctl, simulation as S
    _, r = cassie
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    n = 50
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.tile(q[r.idx_qa], (n, 1)), va=np.zeros((n, r.n_act)),
                          aa=np.zeros((n, r.n_act)), q=np.tile(q, (n, 1)))
    logs = {}
    for engine in ("auto", "python"):
        c = ctl.create("pd", {"Kp": 400.0, "Kd": 20.0}, r.n_act, 1e-3)
        logs[engine] = S.simulate(r, c, ref, S.SimulationOptions(dt_control=1e-3, substeps=8, engine=engine))
    x = logs["python"].signals["x"]
    np.testing.assert_allclose(logs["auto"].signals["x"], x, atol=1e-9)
    np.testing.assert_allclose(x[0], K.task_pose(r, rd, q), atol=1e-9)  # both feet, in task order
    assert np.all(np.isfinite(x)) and np.abs(x - x[0]).max() < 0.05  # held near home under gravity


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
def test_imported_cassie_round_trips_through_export_mjcf(cassie, tmp_path):
    """import mjcf -> export-mjcf -> import mjcf: the same joints, balls, gears, armature and closures;
    the same mass matrix at home and the same feet for the same motor angles."""
    from parallel_dyn.importers.mjcf import import_mjcf
    from parallel_dyn.mjcf import export_mjcf
    _, r1 = cassie
    path = export_mjcf(r1, tmp_path / "cassie.xml")
    r2 = _load(import_mjcf(path, task=[t.link for t in r1.tasks],
                           coordinates=[" ".join(t.coordinates) for t in r1.tasks]).urdf_text, "cassie2")
    assert r2.model.names.tolist() == r1.model.names.tolist() and r2.nq == r1.nq
    np.testing.assert_allclose(r2.reduction, r1.reduction)
    np.testing.assert_allclose(r2.model.armature, r1.model.armature)
    assert len(r2.closures) == len(r1.closures)
    d1, d2 = r1.create_data(), r2.create_data()
    q1 = closure.solve_closure(r1, d1, r1.q_home)
    np.testing.assert_allclose(pin.crba(r2.model, d2.data, q1), pin.crba(r1.model, d1.data, q1), atol=1e-12)
    qa = q1[r1.idx_qa] + 1e-3
    np.testing.assert_allclose(K.forward_kinematics(r2, d2, qa, q_guess=q1)[0], K.forward_kinematics(r1, d1, qa)[0],
                               atol=1e-9)


@needs_peer
def test_import_command_writes_a_robot_folder_file(tmp_path, capsys, monkeypatch):
    """`parallel-dyn import epr ... --out F/NAME.urdf` writes a file that loads as a registered robot of
    its own folder, and prints the notes (the dummy spheres' warning among them)."""
    from parallel_dyn import registry
    from parallel_dyn.cli import main
    registry.names()
    monkeypatch.setattr(registry._REGISTRY, "entries", dict(registry._REGISTRY.entries))  # forgotten after
    out = tmp_path / "fivebar_epr" / "fivebar_epr.urdf"
    out.parent.mkdir()
    src = EPR / "5bar_linkage"
    assert main(["import", "epr", str(src / "robot.urdf"), str(src / "robot.yaml"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out}" in printed and "implausible link mass" in printed and "idle internal DOF" in printed
    assert pd.register(out.parent) == ["fivebar_epr"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        r = pd.load("fivebar_epr")
    assert r.n_act == 2 and r.task_names == ("y", "z")


@pytest.mark.skipif(not CASSIE.is_file(), reason=f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
def test_floating_base_import_says_what_moves():
    """--base floating keeps Cassie's free pelvis: nothing holds it, and the refusal names the floating
    joint and the two ways out instead of calling it a singularity."""
    from parallel_dyn.importers.mjcf import import_mjcf
    with pytest.raises(pd.DescriptionError, match=r"floating joint cassie-pelvis_free0 moves freely: fix the base"):
        import_mjcf(CASSIE, base="floating")


TWIN = """<mujoco model="twin"><worldbody>
  <body name="a" pos="0 0 0.5"><joint name="motor_a" type="hinge" axis="0 1 0"/>
    <inertial pos="0.1 0 0" mass="0.5" diaginertia="1e-3 1e-3 1e-3"/>
    <site name="sa" pos="0.2 0 0.01" quat="0.9 0.1 0.2 0.3"/><site name="effector" pos="0.3 0 0"/></body>
  <body name="b" pos="0 0 0.5" quat="0.96 0 0.28 0"><joint name="b_hinge" type="hinge" axis="0 1 0"/>
    <inertial pos="0.1 0 0.02" mass="0.5" diaginertia="1e-3 2e-3 1e-3"/>
    <site name="sb" pos="0.2 0 0.01" quat="0.9 0.1 0.2 0.3"/></body>
  <body name="c" pos="0 0.1 0"><joint name="c_hinge" type="hinge" axis="1 0 0"/>
    <inertial pos="0 0 0.1" mass="0.2" diaginertia="1e-3 1e-3 1e-3"/></body>
</worldbody><equality>{}</equality><actuator><motor joint="motor_a"/></actuator></mujoco>"""


@pytest.mark.parametrize("eq,types", [
    ('<weld body1="a" body2="b"/><weld body1="c"/>', ["weld", "weld"]),
    ('<weld site1="sa" site2="sb"/><connect body1="c" anchor="0 0 0.1"/>', ["weld", "spherical"]),
    ('<connect body1="a" body2="b" anchor="0.2 0 0"/><weld body1="c"/>', ["spherical", "weld"])],
    ids=["welds", "sites", "connect"])
def test_mjcf_connect_and_weld_between_bodies_and_sites(tmp_path, eq, types):
    """Two coaxial hinges (b turned by 32 deg about their axis at qpos0) held by a weld or a connect, between
    bodies (their qpos0 relative pose: closed there; one body to the world) or sites (closed where they
    meet: b at -32 deg): the closures MuJoCo means, closed at home, b turning with a (1 DOF), c held to the
    world by a weld or a connect off its axis."""
    from parallel_dyn.importers.mjcf import import_mjcf
    (tmp_path / "twin.xml").write_text(TWIN.replace("{}", eq))
    r = _load(import_mjcf(tmp_path / "twin.xml").urdf_text, "twin")
    rd = r.create_data()
    assert [c.spec.type for c in r.closures] == types and K.mobility(r, rd, r.q_home) == 1
    assert np.abs(closure.residual(r, rd, r.q_home)).max() < 1e-12
    dq = K.forward_kinematics(r, rd, r.q_home[r.idx_qa] + 0.3, r.q_home)[1] - r.q_home
    assert dq[[r.joint_q_index(j) for j in ("b_hinge", "c_hinge")]] == pytest.approx([0.3, 0.0], abs=1e-9)


def test_an_import_written_elsewhere_brings_its_meshes_and_loads(tmp_path):
    """The peer five-bar's STL meshes lie beside its source; imported into another folder, the loader
    (which reads no file outside a robot's folder) would refuse them: the import copies each one into
    `<stem>_meshes/` beside the output, byte for byte, and the output loads with every visual mesh. Written
    next to its source, nothing is copied."""
    from parallel_dyn.importers import import_file
    from parallel_dyn.robot import load_urdf
    src = EPR / "5bar_linkage_iso3d"
    if not src.is_dir():
        pytest.skip(f"peer model not found: {src}")
    out = tmp_path / "fb.urdf"
    res = import_file("epr", [src / "robot.urdf", src / "robot.yaml"], out=out)
    out.write_text(res.urdf_text)
    named = {Path(m).name for m in re.findall(r'<mesh filename="([^"]+)"', (src / "robot.urdf").read_text())}
    copies = sorted((tmp_path / "fb_meshes").iterdir())
    assert {p.name for p in copies} == named and any("copied into" in n for n in res.notes)
    assert all(p.read_bytes() == (src / p.name).read_bytes() for p in copies)
    r = load_urdf(out)
    assert r.visual_model.ngeoms >= len(named)
    beside = import_file("epr", [src / "robot.urdf", src / "robot.yaml"], out=src / "x.urdf")
    assert not any("copied into" in n for n in beside.notes) and not (src / "x_meshes").exists()
