"""The closed-loop simulator: energy, designed error dynamics, sensors, payload, divergence, logs."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, dynamics as D, kinematics as K, simulation as S
from parallel_dyn.nominal import ClosedChainModel

DT = 1e-4


def hold_reference(robot, x, duration, dt=DT):
    rd = robot.create_data()
    qa, q = K.inverse_kinematics(robot, rd, x)
    n = int(round(duration / dt))
    z = np.zeros((n, robot.n_act))
    return SimpleNamespace(t=np.arange(n) * dt, qa=np.tile(qa, (n, 1)), va=z, aa=z.copy(), q=np.tile(q, (n, 1)))


def _energy_drift(r, substeps):
    ref = hold_reference(r, [1.95], 1.0)
    zero = ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, DT)
    log = S.simulate(r, zero, ref, S.SimulationOptions(dt_control=DT, substeps=substeps))
    rd = r.create_data()
    E, Ek = [], []
    for qa, va in zip(log["qa"][::100], log["va"][::100]):  # full states rebuilt from the actuated ones
        q = K.complete_configuration(r, rd, qa)
        v = K.velocity_map(r, rd, q) @ va
        E.append(D.mechanical_energy(r, rd, q, v))
        Ek.append(pin.computeKineticEnergy(r.model, rd.data, q, v))
    return np.abs(np.array(E) - E[0]).max(), max(Ek)


def test_zero_command_without_friction_conserves_energy():
    """Released four-bar, no control, no friction. Semi-implicit Euler is first order: the energy error
    must halve with the step (measured 4.2e-3 J -> 2.1e-3 J for h = 0.1 -> 0.05 ms) and stay small
    (1.1e-3 of the peak kinetic energy at h = 0.1 ms; bound 2e-3). A modelling error would not converge."""
    r = pd.load("fourbar")
    d1, ek = _energy_drift(r, 1)
    d2, _ = _energy_drift(r, 2)
    assert ek > 1.0  # it fell
    assert d1 < 2e-3 * ek
    assert 1.8 < d1 / d2 < 2.2


def test_computed_torque_on_exact_model_gives_designed_error_dynamics():
    """Four-bar, exact nominal model, initial error e0, constant reference: e(t) follows
    e'' + 2 zeta wn e' + wn^2 e = 0 (here critically damped: e = e0 (1 + wn t) exp(-wn t))."""
    r = pd.load("fourbar")
    ref = hold_reference(r, [1.95], 0.4)
    wn, e0 = 30.0, 0.02
    c = ctl.create("computed_torque", {"Kp": wn ** 2, "Kd": 2 * wn}, 1, DT, ClosedChainModel(pd.load("fourbar")))
    rd = r.create_data()
    q0 = K.complete_configuration(r, rd, ref.qa[0] + e0, q_guess=ref.q[0])  # start 0.02 rad off
    log = S.simulate(r, c, ref, S.SimulationOptions(dt_control=DT), q0=q0, v0=np.zeros(r.nv))
    e = (log["qa"] - log["qa_ref"])[:, 0]
    t = log.t
    analytic = e0 * (1 + wn * t) * np.exp(-wn * t)
    # zero-order hold over 0.1 ms lags the continuous law by ~dt/2: error ~ wn dt e0
    assert np.abs(e - analytic).max() < 5 * wn * DT * e0


def test_encoder_quantisation_and_seeded_noise():
    r = pd.load("veloce")
    ref = hold_reference(r, [0, 0, -0.5, 0], 0.02)
    opts = S.SimulationOptions(dt_control=DT, sensors=S.Sensors(counts_per_rev=5000, velocity="difference"))
    log = S.simulate(r, ctl.create("pd", None, 4, DT), ref, opts)
    res = 2 * np.pi / 5000
    np.testing.assert_allclose(log["qa_meas"] / res, np.round(log["qa_meas"] / res), atol=1e-9)
    noisy = [S.simulate(r, ctl.create("pd", None, 4, DT), ref,
                        S.SimulationOptions(dt_control=DT, sensors=S.Sensors(noise_std=1e-4), seed=s))["qa_meas"]
             for s in (1, 1, 2)]
    np.testing.assert_array_equal(noisy[0], noisy[1])
    assert np.abs(noisy[0] - noisy[2]).max() > 1e-5


def test_payload_change_is_felt_by_the_plant():
    """A controller with a payload-free model holds the pose; a 2 kg payload at t = 0.05 s sags it."""
    r = pd.load("veloce")
    ref = hold_reference(r, [0, 0, -0.5, 0], 0.15)
    model = ClosedChainModel(pd.load("veloce"))
    opts = S.SimulationOptions(dt_control=DT, payload=S.Payload(time=0.05, mass=2.0))
    log = S.simulate(r, ctl.create("pd_gravity", None, 4, DT, model), ref, opts)
    z_err = log["x"][:, 2] - log["x"][0, 2]
    before, after = np.abs(z_err[log.t < 0.05]).max(), np.abs(z_err[log.t > 0.12]).min()
    assert before < 1e-6 and after > 1e-4  # PD sag ~ m g / stiffness


def test_add_payload_edits_the_given_model_only():
    """S.add_payload adds the payload's mass, first moment and inertia to the joint carrying the task
    frame, in the model it is given (a copy here: the robot's own model is untouched)."""
    r = pd.load("fourbar")
    m = pin.Model(r.model)
    j = r.model.frames[r.task_frame_id].parentJoint
    before = r.model.inertias[j].mass
    S.add_payload(m, r, S.Payload(0.0, 0.7, 1e-3 * np.eye(3), np.array([0.0, 0.0, 0.1])))
    assert m.inertias[j].mass == pytest.approx(before + 0.7)
    assert r.model.inertias[j].mass == before
    others = [k for k in range(1, m.njoints) if k != j]
    assert all(m.inertias[k] == r.model.inertias[k] for k in others)


def test_friction_dissipates():
    r = pd.load("fourbar")
    ref = hold_reference(r, [1.95], 0.5)
    zero = ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, DT)
    fr = S.Friction.for_robot(r, actuated=(0.5, 0.2), passive=(0.5, 0.2), passive_joints=["coupler_joint", "rocker_joint"])
    free = S.simulate(r, zero, ref, S.SimulationOptions(dt_control=DT))
    damped = S.simulate(r, zero, ref, S.SimulationOptions(dt_control=DT, friction=fr))
    assert np.abs(damped["va"]).max() < 0.8 * np.abs(free["va"]).max()


def test_diverging_simulation_stops_with_a_clear_error():
    r = pd.load("fourbar")
    ref = hold_reference(r, [1.95], 0.2)
    kick = lambda t: np.full(r.nv, 1e9)  # noqa: E731
    with pytest.raises(pd.SimulationDiverged, match=r"at t = .* s; last logged actuated positions"):
        S.simulate(r, ctl.create("pd", None, 1, DT), ref, S.SimulationOptions(dt_control=DT, disturbance=kick))


def test_bad_simulation_inputs():
    r = pd.load("fourbar")
    ref = hold_reference(r, [1.95], 0.01)
    with pytest.raises(pd.InputError, match="control period"):
        S.simulate(r, ctl.create("pd", None, 1, DT), ref, S.SimulationOptions(dt_control=2 * DT))
    with pytest.raises(pd.InputError, match="actuators"):
        S.simulate(r, ctl.create("pd", None, 2, DT), ref, S.SimulationOptions(dt_control=DT))


def test_log_round_trip(tmp_path):
    r = pd.load("fourbar")
    ref = hold_reference(r, [1.95], 0.01)
    log = S.simulate(r, ctl.create("l1", {"Lambda": 50.0}, 1, DT), ref, S.SimulationOptions(dt_control=DT, seed=7))
    back = S.load_log(log.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back["qa"], log["qa"])
    assert {"ctrl_theta_hat", "ctrl_sigma_hat", "ctrl_gamma_ad", "tau", "x"} <= set(back.signals)
    assert back.metadata["controller"] == "l1" and back.metadata["seed"] == 7
    assert back.metadata["controller_params"]["Lambda"] == 50.0
    assert "pinocchio" in back.metadata["versions"]
    z = np.load(tmp_path / "run.npz")  # plain numpy reads it
    assert z["tau"].shape == (len(ref.t), 1)


def test_projection_keeps_the_loops_closed():
    r = pd.load("delta")
    ref = hold_reference(r, [0.0, 0.0, -0.6], 0.2, dt=1e-3)
    zero = ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 3, 1e-3)
    cc = {"dt_control": 1e-3, "substeps": 2, "baumgarte": (0.0, 0.0), "plant": "closed-chain"}  # (the reduced plant
    free = S.simulate(r, zero, ref, S.SimulationOptions(**cc))                            # has no drift to correct)
    proj = S.simulate(r, zero, ref, S.SimulationOptions(**cc, project=True))
    assert free["closure_residual"].max() > 1e-6  # the falling Delta drifts off its loops without correction
    assert proj["closure_residual"].max() < 1e-12


def test_task_wrench_equals_the_weight_of_a_payload():
    """A downward force m g on the plate sags a PD-held Veloce exactly as a point payload of mass m
    at the plate origin does (two independent routes: J^T F versus the plant's inertia)."""
    r = pd.load("veloce")
    # 0.3 s: the sag has settled (the payload's own inertia makes the first ~0.2 s differ: 4e-7 rad in s
    # at 0.15 s, with the rotor inertia; 1e-11 at 0.3 s)
    ref = hold_reference(r, [0, 0, -0.5, 0], 0.3)
    m = 0.5
    sag = {}
    for kind, opts in (("force", S.SimulationOptions(dt_control=DT, task_wrench=lambda t: [0, 0, -m * 9.81, 0, 0, 0])),
                       ("payload", S.SimulationOptions(dt_control=DT, payload=S.Payload(0.0, m)))):
        log = S.simulate(r, ctl.create("pd", None, 4, DT), ref, opts)
        sag[kind] = log["x"][-1] - log["x"][0]
    assert abs(sag["payload"][2]) > 1e-4  # it sagged
    np.testing.assert_allclose(sag["force"], sag["payload"], atol=2e-3 * abs(sag["payload"][2]))
