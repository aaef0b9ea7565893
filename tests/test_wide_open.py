"""The Wide-Open 3-RRPS robot (cases/wide_open): closed forms against the general solvers, the
Jacobian against finite differences, both singularity types against the core's measures, inverse
dynamics against an energy balance, and the sliding-mode laws on the closed loop."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K
from parallel_dyn.cases.wide_open import analytic as A
from conftest import random_poses

NAME = "wide_open"


@pytest.fixture(scope="module")
def robot():
    return pd.load(NAME)


@pytest.fixture(scope="module")
def poses():
    return random_poses(NAME, 1000, seed=3)


def test_mobility_is_six(robot, poses):
    rd = robot.create_data()
    for x in poses[:5]:
        _, q = K.inverse_kinematics(robot, rd, x)
        assert K.mobility(robot, rd, q) == 6


def test_closed_form_ik_fk_on_1000_poses_and_the_general_solver_on_a_subset(robot, poses):
    qa = A.inverse_kinematics(poses)
    assert qa.shape == (1000, 6)
    np.testing.assert_allclose(A.forward_kinematics(qa), poses, atol=1e-11)  # FK o IK = identity
    rd = robot.create_data()
    for k in range(0, 1000, 100):
        qa_num, q = K.inverse_kinematics(robot, rd, poses[k])
        np.testing.assert_allclose(qa_num, qa[k], atol=1e-10)
        x_num, _ = K.forward_kinematics(robot, rd, qa[k], q_guess=q)
        np.testing.assert_allclose(A.forward_kinematics(qa[k], poses[k]), x_num, atol=1e-10)


def test_ik_refuses_a_pose_out_of_reach_naming_the_leg():
    x = np.array([0.0, 0.0, 0.7, 0.0, 0.0, 0.0])  # legs longer than the 0.55 m stroke
    with pytest.raises(pd.UnreachablePoseError, match="leg 1: d = 0.70"):
        A.inverse_kinematics(x)


def test_jacobian_against_finite_differences_and_the_core(robot, poses):
    X = poses
    Jinv = A.inverse_jacobian(X)
    h = 1e-6
    fd = np.stack([(A.inverse_kinematics(X + h * e) - A.inverse_kinematics(X - h * e)) / (2 * h)
                   for e in np.eye(6)], axis=-1)
    np.testing.assert_allclose(Jinv, fd, atol=2e-8 * np.abs(fd).max())
    J = A.jacobian(X[:3])
    rd = robot.create_data()
    for k in range(3):
        _, q = K.inverse_kinematics(robot, rd, X[k])
        np.testing.assert_allclose(K.actuated_jacobian(robot, rd, q), J[k], atol=1e-10)


def test_both_singularity_types_agree_with_the_core(robot):
    rd = robot.create_data()
    # type I (serial): leg 1's platform point above its base point (x = rb - rp): the azimuth motor is idle
    g = A.geometry()
    x1 = np.array([g.B[0, 0] - g.P[0, 0], 0.0, 0.35, 0.0, 0.0, 0.0])
    assert A.singularity_measures(x1)["rho_min"][0] < 1e-12
    far = K.singularity_measures(robot, rd, K.inverse_kinematics(robot, rd, [0, 0, 0.35, 0, 0, 0])[1])
    near = [K.singularity_measures(robot, rd, K.inverse_kinematics(robot, rd, x1 - [h, 0, 0, 0, 0, 0])[1])
            for h in (1e-4, 1e-5)]
    # the core's sigma_min of the actuated Jacobian vanishes like the leg's horizontal length
    assert near[0]["sigma_min_actuated"] < 3e-3 * far["sigma_min_actuated"]
    assert near[1]["sigma_min_actuated"] == pytest.approx(0.1 * near[0]["sigma_min_actuated"], rel=1e-2)
    assert near[1]["cond_passive"] < 10 * far["cond_passive"]  # not a parallel singularity
    # type II (parallel): det A changes sign along a pure yaw of the platform (48.2 deg); at the root the core's
    # passive Jacobian (the legs' elevations and the platform, actuators locked) loses rank
    from parallel_dyn.cases.wide_open.workspace_experiment import parallel_singular_yaw_deg
    y2 = np.radians(parallel_singular_yaw_deg())
    assert abs(A.singularity_measures([0, 0, 0.35, 0, 0, y2])["det_parallel"][0]) < 1e-12
    rd2 = robot.create_data()
    x2 = np.array([0, 0, 0.35, 0, 0, y2])
    q2 = K.complete_configuration(robot, rd2, A.inverse_kinematics(x2, check_limits=False),
                                  q_guess=K.inverse_kinematics(robot, rd2, [0, 0, 0.35, 0, 0, 0.9 * y2])[1])
    assert K.singularity_measures(robot, rd2, q2)["cond_passive"] > 1e6 * far["cond_passive"]


def test_inverse_dynamics_balances_the_mechanical_energy(robot):
    """int tau_a . qa' dt = Delta(kinetic + potential) over the reduction's first two steps sped up to 0.4 s
    each (with 20 mm more and a 0.1 rad roll at the middle waypoint, so that every joint moves)."""
    from parallel_dyn.cases.wide_open.trajectories import waypoints
    from parallel_dyn.trajectories import piecewise_quintic
    traj = piecewise_quintic(waypoints()[:3] + [[0] * 6, [0, 0, 0.02, 0.1, 0, 0], [0] * 6], 0.4)
    ts = np.linspace(0.0, traj.duration, 201)
    rd = robot.create_data()
    power, energy, q = [], [], None
    for t in ts:
        x, xd, xdd = traj(t)
        res = D.inverse_dynamics_task(robot, rd, x, xd, xdd, q_guess=q)
        q = res.q
        power.append(res.tau_a @ res.v[robot.idx_va])
        energy.append(D.mechanical_energy(robot, rd, res.q, res.v))
    from scipy.integrate import simpson
    work = simpson(np.array(power), x=ts)
    ke_peak = max(e - energy[0] for e in energy)
    assert abs(work - (energy[-1] - energy[0])) < 1e-5 * ke_peak
    # and along the path (a check that cannot pass by the rest-to-rest ends alone)
    mid = len(ts) // 2
    work_mid = simpson(np.array(power[:mid + 1]), x=ts[:mid + 1])
    assert abs(work_mid - (energy[mid] - energy[0])) < 1e-4 * ke_peak


def test_sliding_mode_reaching_condition_on_the_logged_run(robot):
    """V = 1/2 s^T M_x s with the plant's true task inertia (payload included) decreases wherever s is outside
    the boundary layer, on a run started 10 mm / 0.05 rad off the path under the experiment's uncertainty;
    then s stays in the layer."""
    from parallel_dyn import controllers as ctl
    from parallel_dyn.cases.wide_open import dynamics_study, smc_study as S
    from parallel_dyn.nominal import ClosedChainModel
    from parallel_dyn.simulation import Payload, SimulationOptions, simulate
    from parallel_dyn.registry import trajectory as get
    setup, dt = S.Setup(), 5e-4
    ref = S.reference(get(NAME, "reduction"), np.arange(141) * dt)
    gains = S.GAINS["task_sliding_mode"]
    c = ctl.create("task_sliding_mode", gains, 6, dt, ClosedChainModel(S.scaled_model(robot, 0.3, setup.seed)))
    rd = robot.create_data()
    _, q0 = K.inverse_kinematics(robot, rd, ref.x[0] + [0.01, -0.01, 0.01, 0.05, -0.05, 0.05])
    o = SimulationOptions(dt_control=dt, substeps=4, torque_limit=S.limits(robot),
                          task_wrench=S.task_wrench(setup, 9.81), payload=Payload(0.0, setup.payload_mass))
    log = simulate(robot, c, ref, o, q0=q0, v0=np.zeros(robot.nv))
    true = dynamics_study.loaded(robot, setup.payload_mass)
    trd = true.create_data()
    Lam, phi = np.broadcast_to(gains["Lambda"], 6), np.asarray(gains["phi"])
    s = np.empty((len(log.t), 6))
    V = np.empty(len(log.t))
    for k, (q, v) in enumerate(zip(log["q"], log["v"])):
        s[k] = ref.xd[k] - K.task_jacobian(true, trd, q) @ v - Lam * K.task_error(true, log["x"][k], ref.x[k])
        V[k] = 0.5 * s[k] @ D.task_model(true, trd, q, v).Lambda @ s[k]
    Vdot = np.gradient(V, log.t)
    outside = np.any(np.abs(s) > phi, axis=1)
    assert np.all(np.abs(s[0]) > 10 * phi) and outside.sum() >= 30
    assert np.all(Vdot[outside] < 0)
    assert np.all(np.abs(s[-30:]) <= phi)  # reached and held
    np.testing.assert_allclose(log["ctrl_s"][0], s[0], rtol=1e-3)  # the law's s (encoders) is this one


@pytest.fixture(scope="module")
def comparison():
    from parallel_dyn import workspace as W
    return W.compare(NAME, "wide_open_gs_compare", resolution=9)


def test_workspace_volume_against_monte_carlo_and_the_general_solver(comparison):
    from parallel_dyn import workspace as W
    a = comparison[NAME]
    box = np.array(list(a["box"].values()))
    reach = W.Reachability(NAME)
    rng = np.random.default_rng(5)
    X = np.tile(reach.center, (40000, 1))
    X[:, :3] = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.uniform(size=(40000, 3))
    ok, dex = reach(X)
    mc = ok.mean() * np.prod(box[:, 1] - box[:, 0])
    assert a["volume_m3"] == pytest.approx(mc, rel=0.25)  # the coarse 11-point grid of the fixture
    g, _, _ = W.volume_grid(reach, 31)
    assert g.reachable.sum() * g.cell == pytest.approx(mc, rel=0.03)
    assert 0 < dex[ok].min() and dex[ok].max() < 1
    # the closed-form check is stricter than the URDF limits the general solver sees (cones, interference)
    robot = pd.load(NAME)
    rd = robot.create_data()
    for x in X[ok][:5]:
        K.inverse_kinematics(robot, rd, x)  # reachable for the general solver too


def test_workspace_json_of_both_robots_and_the_front_opening(comparison, capsys):
    import json
    from parallel_dyn.cli import main
    a, b = comparison[NAME], comparison["wide_open_gs_compare"]
    assert a["opening_deg"] == pytest.approx(180.0) and b["opening_deg"] == pytest.approx(30.0, abs=1e-6)
    assert comparison["volume_ratio"] == pytest.approx(a["volume_m3"] / b["volume_m3"])
    assert len(a["slices"]) == 5 and a["orientation"]["ranges_deg"]["yaw"][0] < -10
    assert main(["workspace", NAME, "--compare", "wide_open_gs_compare", "--resolution", "7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["volume_m3"] > 0 and out["compare"]["volume_m3"] > 0 and len(out["slices"]) == 5


def test_reproduce_wide_open_smc_json(tmp_path, capsys):
    import json
    from parallel_dyn.cli import main
    assert main(["reproduce", "wide-open-smc", "--duration", "0.05", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["controllers"]
    assert set(out) == {"task_sliding_mode", "task_super_twisting", "computed_torque", "pd"}
    for s in out.values():
        assert set(s) == {"pos_rms_mm", "ori_rms_deg", "pos_max_mm", "ori_max_deg", "saturated", "command_tv"}
        assert 0 < s["pos_rms_mm"] < 1 and s["saturated"] is False


@pytest.mark.parametrize("name", ["task_sliding_mode", "task_super_twisting"])
def test_task_laws_with_an_exact_model_track_to_round_off(robot, name):
    """No uncertainty: the equivalent control alone is exact and s stays ~0 (the switching terms idle)."""
    from parallel_dyn import controllers as ctl
    from parallel_dyn.cases.wide_open import smc_study as S
    from parallel_dyn.nominal import ClosedChainModel
    from parallel_dyn.simulation import SimulationOptions, simulate
    from parallel_dyn.registry import trajectory as get
    dt = 5e-4
    ref = S.reference(get(NAME, "reduction"), 2.0 + np.arange(200) * dt)  # mid-distraction, moving
    log = simulate(robot, ctl.create(name, None, 6, dt, ClosedChainModel(robot)), ref,
                   SimulationOptions(dt_control=dt, substeps=4))
    e = K.task_error(robot, log["x"], log["x_ref"])
    assert np.abs(e).max() < (1e-7 if name == "task_sliding_mode" else 2e-6)  # zero-order hold; super-twisting: z chatters
