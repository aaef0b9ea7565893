"""Control coordinates of the Gough-Stewart (spec 02 §2, §4, §5): Table 2 configurations, redundant DKP,
the maps J_qc, J_p, T_q and derivatives, and the eq-65 model against the core's inverse dynamics."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K
from parallel_dyn.cases.gough_stewart import control_coordinates as CC
from parallel_dyn.cases.gough_stewart import analytic as gs
from parallel_dyn.errors import InputError, UnknownNameError
from parallel_dyn.perturbation import perturbed

from conftest import random_poses

CONFIGS = ("1", "2", "3", "4")


@pytest.fixture(scope="module")
def robot():
    return pd.load("gough_stewart")


@pytest.fixture(scope="module")
def model(robot):
    return CC.ControlCoordinateModel(robot)


def _motion(seed):
    rng = np.random.default_rng(seed)
    x = random_poses("gough_stewart", 1, seed)[0]
    return x, rng.uniform(-0.5, 0.5, 6), rng.uniform(-3, 3, 6)


def _book_v(robot, v):
    return CC.book_state(np.zeros(robot.nq), v)[1]


# --- configurations ------------------------------------------------------------------------------------
def test_table2_configurations(robot):
    expect = {"1": [], "2": ["theta1", "theta3", "phi1", "phi3"], "3": [f"phi{i}" for i in range(1, 7)],
              "4": [f"theta{i}" for i in range(1, 7)] + [f"phi{i}" for i in range(1, 7)]}
    for name, sensed in expect.items():
        cc = CC.configuration(name)
        assert list(cc.names) == [f"l{i}" for i in range(1, 7)] + sensed
        assert cc.n_c == 6 + len(sensed) and cc.n_s == len(sensed)
        assert list(cc.book_idx) == sorted(cc.book_idx)  # book order
        assert set(cc.book_idx) | set(cc.passive_idx) == set(range(18))
        # Pinocchio indices point at the joints of the same name
        for k, iq, iv in zip(cc.book_idx, cc.idx_q, cc.idx_v):
            jn = CC.pin_joint_name(k)
            assert robot.joint_q_index(jn) == iq and robot.joint_v_index(jn) == iv
    assert [CC.configuration(n).n_c for n in CONFIGS] == [6, 10, 12, 18]
    assert CC.configuration(4) is CC.configuration("4")


def test_bad_configuration_names():
    for bad in ("5", "0", "config1", ""):
        with pytest.raises(UnknownNameError, match="available: 1, 2, 3, 4"):
            CC.configuration(bad)
    with pytest.raises(UnknownNameError, match="unknown Gough-Stewart joint"):
        CC.control_coordinates(["theta7"])
    with pytest.raises(InputError):
        CC.control_coordinates([18])


def test_custom_selection_is_in_book_order():
    cc = CC.control_coordinates(["leg3_phi", "theta2", 6, "l4"])  # names, joint names, indices; l4 is implied
    assert cc.names == ("l1", "l2", "l3", "l4", "l5", "l6", "theta1", "theta2", "phi3")


def test_sensed_reads_the_plant_state(robot):
    rng = np.random.default_rng(3)
    q, v = rng.normal(size=robot.nq), rng.normal(size=robot.nv)
    cc = CC.configuration("2")
    s = CC.sensed(q, v, cc)
    names = ["leg1_theta", "leg3_theta", "leg1_phi", "leg3_phi"]
    np.testing.assert_array_equal(s["qs"], [q[robot.joint_q_index(n)] for n in names])
    np.testing.assert_array_equal(s["vs"], [v[robot.joint_v_index(n)] for n in names])
    assert CC.sensed(q, v, CC.configuration("1"))["qs"].shape == (0,)


def test_geometry_is_table1_and_perturbed_models_are_refused(robot):
    g = CC.geometry(robot)
    np.testing.assert_allclose(g["a"], gs.TABLE1["a"], atol=1e-15)
    np.testing.assert_allclose(g["d"], gs.TABLE1["d"], atol=1e-15)
    with pytest.raises(InputError, match="not representable"):
        CC.geometry(perturbed(robot, 1.0, seed=1))


# --- kinematics ----------------------------------------------------------------------------------------
def test_leg_maps_equal_the_analytic_module():
    for seed in range(5):
        x, xd, _ = _motion(seed)
        lm = CC.leg_maps(x, xd)
        l, th, ph = gs.inverse_kinematics(x)
        np.testing.assert_allclose(lm.q, np.concatenate([l, th, ph]), atol=1e-14)
        np.testing.assert_allclose(lm.J_q, gs.leg_jacobians(x)[1], atol=1e-13)
        np.testing.assert_allclose(lm.J_q_dot, gs.J_q_dot(x, xd), atol=1e-12)


@pytest.mark.parametrize("name", CONFIGS)
def test_redundant_dkp_recovers_the_pose_from_exact_qc(name):
    cc = CC.configuration(name)
    for x in random_poses("gough_stewart", 8, seed=11):
        qc = cc.select(CC.leg_maps(x).q)
        res = CC.redundant_dkp(cc, qc)  # from the home pose
        np.testing.assert_allclose(res.x, x, atol=1e-11)
        assert res.residual.shape == (cc.n_c,) and np.abs(res.residual).max() < 1e-12


def test_redundant_dkp_uses_the_redundancy_against_noise():
    """Noisy q_c (0.1 mm, 0.1 mrad): the least-squares pose error shrinks as sensors are added (nested
    configurations) and matches the Gauss-Markov covariance sigma^2 (J_qc^T J_qc)^-1."""
    x = np.array([-1.45, 0.1, 1.1, 0.05, -0.08, 0.12])
    q = CC.leg_maps(x).q
    sigma, n = 1e-4, 300
    rms = {}
    for name in CONFIGS:
        cc = CC.configuration(name)
        rng = np.random.default_rng(42)
        e = np.array([CC.redundant_dkp(cc, cc.select(q) + rng.normal(0, sigma, cc.n_c), x).x - x for _ in range(n)])
        rms[name] = np.sqrt((e[:, :3] ** 2).sum(1).mean()), np.sqrt((e[:, 3:] ** 2).sum(1).mean())
        J = CC.maps(cc, x).J_qc
        cov = sigma ** 2 * np.linalg.inv(J.T @ J)
        np.testing.assert_allclose(rms[name], [np.sqrt(np.trace(cov[:3, :3])), np.sqrt(np.trace(cov[3:, 3:]))],
                                   rtol=0.1)
    for small, big in (("1", "2"), ("1", "3"), ("2", "4"), ("3", "4")):  # q_c(small) is a subset of q_c(big)
        assert rms[big][0] < rms[small][0] and rms[big][1] < rms[small][1], (small, big, rms)


def test_redundant_dkp_residual_form_is_free_of_tan_singularities():
    """theta_i near +-90 deg: the sin/cos residual still solves (the tan form of eq 22 would blow up)."""
    # a pose where leg 2 lies in the y-z plane (theta_2 = -90 deg): its platform point straight south of a_2
    x = np.array([-1.5, 0.0, 1.0, 0.0, 0.0, 0.0])
    a2, d2 = gs.TABLE1["a"][1], gs.TABLE1["d"][1]
    x[0] = a2[0] - d2[0]
    lm = CC.leg_maps(x)
    assert abs(np.degrees(lm.q[7]) + 90.0) < 1e-9
    cc = CC.configuration("4")
    res = CC.redundant_dkp(cc, cc.select(lm.q), x + 0.01)
    np.testing.assert_allclose(res.x, x, atol=1e-11)


# --- maps vs Pinocchio and finite differences -------------------------------------------------------------
@pytest.mark.parametrize("name", CONFIGS)
def test_maps_agree_with_pinocchio(robot, name):
    cc = CC.configuration(name)
    rd = robot.create_data()
    for seed in range(3):
        x, xd, xdd = _motion(seed)
        _, q = K.inverse_kinematics(robot, rd, x)
        v = K.task_to_joint_velocity(robot, rd, q, xd)
        a = K.task_to_joint_acceleration(robot, rd, q, v, xdd)
        qd, qdd = _book_v(robot, v), _book_v(robot, a)
        mp = CC.maps(cc, x, xd)
        qdc, qddc = cc.select(qd), cc.select(qdd)
        dq = CC.book_state(q) - CC.leg_maps(x).q  # IK (eqs 17, 19); angles agree modulo 2 pi
        np.testing.assert_allclose(np.angle(np.exp(1j * dq)), 0.0, atol=1e-10)
        np.testing.assert_allclose(mp.J_qc @ xd, qdc, atol=1e-10)  # eq 35
        np.testing.assert_allclose(mp.J_p @ qdc, xd, atol=1e-10)  # eq 35, pseudo-inverse
        np.testing.assert_allclose(mp.T_q @ qdc, qd, atol=1e-10)  # eq 38
        np.testing.assert_allclose(mp.J_p @ qddc + mp.J_p_dot @ qdc, xdd, atol=1e-9)  # eq 41
        np.testing.assert_allclose(mp.T_q @ qddc + mp.T_q_dot @ qdc, qdd, atol=1e-9)  # eq 42
        # eq 37 / configuration 1: T and J_qa^-1 are the core's velocity map and actuated Jacobian
        G = K.velocity_map(robot, rd, q)
        np.testing.assert_allclose(mp.T, CC.book_state(np.zeros(robot.nq), G)[1], atol=1e-10)
        np.testing.assert_allclose(mp.Jqa_inv, K.actuated_jacobian(robot, rd, q), atol=1e-10)


@pytest.mark.parametrize("name", CONFIGS)
def test_map_derivatives_match_finite_differences(name):
    cc = CC.configuration(name)
    x, xd, _ = _motion(7)
    h = 1e-6
    mp = CC.maps(cc, x, xd)
    mpp, mpm = CC.maps(cc, x + h * xd), CC.maps(cc, x - h * xd)
    fd = lambda attr: (getattr(mpp, attr) - getattr(mpm, attr)) / (2 * h)  # noqa: E731
    np.testing.assert_allclose(mp.J_qc_dot, fd("J_qc"), atol=1e-7)
    np.testing.assert_allclose(mp.legs.J_q_dot, (mpp.legs.J_q - mpm.legs.J_q) / (2 * h), atol=1e-7)
    # J_p_dot = -J_p J_qc_dot J_p and T_q_dot are the time derivatives along consistent qd_c = J_qc xd
    # (spec 02 §4.6 note: not the full derivative of the pseudo-inverse off the consistent subspace)
    qdc = mp.J_qc @ xd
    np.testing.assert_allclose(mp.J_p_dot @ qdc, fd("J_p") @ qdc, atol=1e-7)
    np.testing.assert_allclose(mp.T_q_dot @ qdc, fd("T_q") @ qdc, atol=1e-7)


# --- eq 65 model -------------------------------------------------------------------------------------------
def _tsai_samples(n=9):
    out = []
    for name in ("tsai-constant-orientation", "tsai-constant-position"):
        traj = pd.trajectory("gough_stewart", name)
        out += [(name, t, *traj(t)) for t in np.linspace(0.0, traj.duration, n)]
    return out


def test_eq65_forces_are_the_same_for_every_qc_and_equal_core_inverse_dynamics(robot, model):
    """Tsai validation trajectories (spec 02 §6.2): tau_a = D qdd_c + C qd_c + G for q_c = q_a, the Table 2
    selections and q (and a custom one) all equal `dynamics.inverse_dynamics_task`."""
    rd = robot.create_data()
    ccs = [CC.configuration(n) for n in CONFIGS] + [CC.control_coordinates(["theta2", "phi5", "phi6"])]
    worst = 0.0
    for name, t, x, xd, xdd in _tsai_samples():
        core = D.inverse_dynamics_task(robot, rd, x, xd, xdd).tau_a
        lm = CC.leg_maps(x, xd)
        qdd = lm.J_q @ xdd + lm.J_q_dot @ xd
        taus = []
        for cc in ccs:
            cm = model.evaluate_motion(cc, x, xd, matrices=True)
            assert cm.D.shape == (6, cc.n_c) and cm.C.shape == (6, cc.n_c)
            np.testing.assert_allclose(cm.C @ cc.select(lm.J_q @ xd), cm.c, atol=1e-10)
            taus.append(cm.tau(cc.select(qdd)))
        taus = np.array(taus)
        worst = max(worst, np.abs(taus - core).max())
        np.testing.assert_allclose(taus, np.tile(core, (len(ccs), 1)), atol=1e-9, err_msg=f"{name} t={t}")
        if t == 0.0:  # spec 02 §6.2: every leg about 7.23 N at t = 0
            np.testing.assert_allclose(core, 7.23, atol=0.05)
    assert worst < 1e-9


@pytest.mark.parametrize("name", CONFIGS)
def test_eq65_from_measurements_via_the_dkp(robot, model, name):
    """`evaluate` from measured (q_c, qd_c) only (DKP, J_p, T_q) gives the same forces."""
    cc = CC.configuration(name)
    rd = robot.create_data()
    for seed in range(3):
        x, xd, xdd = _motion(seed)
        lm = CC.leg_maps(x, xd)
        cm = model.evaluate(cc, cc.select(lm.q), cc.select(lm.J_q @ xd))
        np.testing.assert_allclose(cm.x, x, atol=1e-10)
        np.testing.assert_allclose(cm.xd, xd, atol=1e-10)
        qddc = cc.select(lm.J_q @ xdd + lm.J_q_dot @ xd)
        np.testing.assert_allclose(cm.tau(qddc), D.inverse_dynamics_task(robot, rd, x, xd, xdd).tau_a, atol=1e-9)


def test_configuration1_model_is_the_core_actuated_model(robot, model):
    rd = robot.create_data()
    x, xd, _ = _motion(5)
    _, q = K.inverse_kinematics(robot, rd, x)
    v = K.task_to_joint_velocity(robot, rd, q, xd)
    am = D.actuated_model(robot, rd, q, v)
    M, c, g = model.dynamics(q[robot.idx_qa], v[robot.idx_va])
    np.testing.assert_allclose(M, am.M, atol=1e-10)
    np.testing.assert_allclose(c, am.c, atol=1e-10)
    np.testing.assert_allclose(g, am.g, atol=1e-10)
