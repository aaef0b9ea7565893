"""Adaptive controllers (parallel_dyn.controllers: adaptive_computed_torque, desired_compensation, slotine_li, mrac_adaptive_pd) on simulated plants.

Plants, simulated here with the torque held over each control period (ZOH, 1 kHz) and semi-implicit
Euler at 1e-4 s:
- `fourbar` (closed chain): `dynamics.forward_dynamics` (Baumgarte-stabilised) from a closure-consistent
  state; controllers get a `ClosedChainRegressorModel` on the identifiable basis (8 parameters).
- a 2-DOF planar serial arm (vertical plane) with the classical 5-parameter linear parametrisation.
The nominal parameters are 30 % too large; each adaptive law must beat itself with adaptation off.
Reference: q_d = q0 + 0.1 sin(2 pi t) on every actuated joint; RMS error over the second half.
"""
import numpy as np
import pinocchio as pin
import pytest
from scipy import linalg

import parallel_dyn as pd
from parallel_dyn import controllers as ctl
from parallel_dyn import closure, dynamics as D, kinematics as K, regressor as R
from parallel_dyn.errors import InputError
from two_link_arm import C_of, M_of, Y_of, arm_parameters, g_of, qdd_of

NAMES = ["adaptive_computed_torque", "desired_compensation_adaptive", "mrac_adaptive_pd", "slotine_li"]
DT_PLANT, DT_CTRL, WRONG = 1e-4, 1e-3, 1.3
W = 2 * np.pi


def reference(q0, t):
    n = len(q0)
    return ctl.Reference(q0 + 0.1 * np.sin(W * t), np.full(n, 0.1 * W * np.cos(W * t)),
                         np.full(n, -0.1 * W * W * np.sin(W * t)))


def adaptation_off(name, params):
    off = dict(params)
    if name == "mrac_adaptive_pd":
        off.update(alpha=0.0, beta=0.0, delta=0.0)
    else:
        off["Gamma"] = 0.0
    return off


# --- plant 1: fourbar (closed chain, Pinocchio) ----------------------------------------------------------

@pytest.fixture(scope="module")
def fourbar():
    r = pd.load("fourbar")
    rd = r.create_data()
    D.setup_forward_dynamics(r, rd, D.ForwardDynamicsSettings(baumgarte_kp=400.0, baumgarte_kd=40.0))
    qa0, q0 = K.inverse_kinematics(r, rd, [1.95])
    basis = R.identifiable_basis(r, r.create_data())
    return r, rd, q0, basis


def run_fourbar(fourbar, name, params, T=1.5, accel_sensor=False):
    r, rd, q0, basis = fourbar
    p_true, _ = R.parameter_vector(r)
    model = None if name == "mrac_adaptive_pd" else R.ClosedChainRegressorModel(r, basis, p=WRONG * p_true)
    c = ctl.create(name, params, r.n_act, DT_CTRL, model)
    q, v, a = q0.copy(), np.zeros(r.nv), np.zeros(r.nv)
    qa0 = q0[r.idx_qa]
    n_sub, N = int(round(DT_CTRL / DT_PLANT)), int(round(T / DT_CTRL))
    err, est = np.empty(N), []
    for k in range(N):
        ref = reference(qa0, k * DT_CTRL)
        qa, va = q[r.idx_qa], v[r.idx_va]
        err[k] = (ref.qa - qa)[0]
        extra = {"aa": a[r.idx_va]} if accel_sensor else {}
        tau = r.S.T @ c.compute(k * DT_CTRL, ctl.Measurement(qa, va, extra), ref)
        for _ in range(n_sub):
            a = D.forward_dynamics(r, rd, q, v, tau)
            v = v + DT_PLANT * a
            q = pin.integrate(r.model, q, v * DT_PLANT)
        sig = c.signals()
        est.append(sig["p_hat"] if "p_hat" in sig else np.concatenate([sig["Kp"], sig["Kd"], sig["d"]]))
    drift = np.linalg.norm(closure.residual(r, rd, q))
    return np.sqrt(np.mean(err[N // 2:] ** 2)), np.array(est), basis.reduce(p_true), drift


FOURBAR = {
    "slotine_li": dict(Lambda=20.0, K_D=2.0, Gamma=5.0),
    "desired_compensation_adaptive": dict(Kp=100.0, Kv=10.0, lam=10.0, k_n=10.0, Gamma=5.0),
    "adaptive_computed_torque": dict(Kp=100.0, Kd=20.0, Psi=10.0, Gamma=2.0, accel="estimated"),
    "mrac_adaptive_pd": dict(Kp0=40.0, Kd0=2.0, alpha=1e4, beta=1e3, delta=1e3),
}


# slotine_li in the default run; the other three with --slow (8 s each on the 2-core CI): their adaptation is
# checked in the default run by tests/test_controller_behaviour.py (the parameter error falls on an exciting
# path; MRAC: its leakage rate and its learnt gravity torque)
@pytest.mark.parametrize("name", [n if n == "slotine_li" else pytest.param(n, marks=pytest.mark.slow) for n in NAMES])
def test_adaptation_improves_tracking_on_fourbar(name, fourbar):
    prm = FOURBAR[name]
    rms_on, est, p_true_b, drift = run_fourbar(fourbar, name, prm)
    rms_off, _, _, _ = run_fourbar(fourbar, name, adaptation_off(name, prm))
    print(f"\nfourbar {name}: RMS e (t > 0.75 s) adaptive {rms_on:.3e} rad, adaptation off {rms_off:.3e} rad")
    assert drift < 1e-6
    assert rms_on < 0.5 * rms_off
    assert np.all(np.isfinite(est))
    if name == "mrac_adaptive_pd":
        n = est.shape[1] // 3
        assert np.all(est[:, :2 * n] >= 0.0)  # Kp, Kd >= 0 (the bias d may have any sign)
        assert np.abs(est).max() < 1e3
    else:
        assert np.abs(est).max() < 5.0 * np.abs(p_true_b).max()  # bounded estimates


def test_adaptive_computed_torque_with_acceleration_sensor(fourbar):
    prm = dict(FOURBAR["adaptive_computed_torque"], accel="measured")
    rms_on, _, _, _ = run_fourbar(fourbar, "adaptive_computed_torque", prm, T=1.0, accel_sensor=True)
    rms_off, _, _, _ = run_fourbar(fourbar, "adaptive_computed_torque", adaptation_off("act", prm), T=1.0,
                                   accel_sensor=True)
    assert rms_on < 0.5 * rms_off


# --- plant 2: 2-DOF planar arm with a known linear parametrisation --------------------------------------

P_ARM, Q0_ARM = arm_parameters(), np.array([0.3, 0.6])
P0_ARM = WRONG * P_ARM


def run_arm(name, params, T=2.0, accel_sensor=False):
    model = None if name == "mrac_adaptive_pd" else ctl.FunctionRegressorModel(Y_of, P0_ARM)
    c = ctl.create(name, params, 2, DT_CTRL, model)
    q, v, a = Q0_ARM.copy(), np.zeros(2), np.zeros(2)
    n_sub, N = int(round(DT_CTRL / DT_PLANT)), int(round(T / DT_CTRL))
    err, est = np.empty((N, 2)), []
    for k in range(N):
        ref = reference(Q0_ARM, k * DT_CTRL)
        err[k] = ref.qa - q
        tau = c.compute(k * DT_CTRL, ctl.Measurement(q, v, {"aa": a} if accel_sensor else {}), ref)
        for _ in range(n_sub):
            a = qdd_of(P_ARM, q, v, tau)
            v = v + DT_PLANT * a
            q = q + DT_PLANT * v
        est.append(c.signals().get("p_hat", np.zeros(5)))
    return np.sqrt(np.mean(err[N // 2:] ** 2)), np.array(est)


ARM = {
    # Gamma scaled by p0^2: relative adaptation rates of comparable size for all five parameters
    "slotine_li": dict(Lambda=20.0, K_D=5.0, Gamma=5.0 * P0_ARM**2),
    "desired_compensation_adaptive": dict(Kp=100.0, Kv=10.0, lam=10.0, k_n=10.0, Gamma=5.0 * P0_ARM**2),
    # bounds keep M_hat positive definite (spec 01 §14.3: M_hat^-1 must stay bounded)
    "adaptive_computed_torque": dict(Kp=100.0, Kd=20.0, Psi=10.0, Gamma=0.3 * P0_ARM**2, accel="estimated",
                                     p_min=0.5 * P0_ARM, p_max=2.0 * P0_ARM),
    "mrac_adaptive_pd": dict(Kp0=40.0, Kd0=2.0, alpha=1e4, beta=1e3, delta=1e3),
}


@pytest.mark.parametrize("name", NAMES)
def test_adaptation_improves_tracking_on_2dof_arm(name):
    prm = ARM[name]
    rms_on, est = run_arm(name, prm)
    rms_off, _ = run_arm(name, adaptation_off(name, prm))
    print(f"\n2-DOF arm {name}: RMS e (t > 1 s) adaptive {rms_on:.3e} rad, adaptation off {rms_off:.3e} rad")
    assert rms_on < 0.5 * rms_off
    assert np.all(np.isfinite(est)) and np.abs(est).max() < 5 * np.abs(P_ARM).max()
    if "p_min" in prm:
        assert np.all(est >= prm["p_min"]) and np.all(est <= prm["p_max"])


# --- details --------------------------------------------------------------------------------------------

def test_slotine_li_polarisation_fallback_equals_model_regressor_sl(fourbar):
    r, rd, q0, basis = fourbar
    exact = R.ClosedChainRegressorModel(r, basis)
    fallback = ctl.FunctionRegressorModel(R.ClosedChainRegressorModel(r, basis).regressor, exact.p0)
    assert not hasattr(fallback, "regressor_sl")
    prm = dict(Lambda=20.0, K_D=2.0, Gamma=1.0)
    c1 = ctl.create("slotine_li", prm, 1, DT_CTRL, exact)
    c2 = ctl.create("slotine_li", prm, 1, DT_CTRL, fallback)
    qa0 = q0[r.idx_qa]
    for k, (dq, dv) in enumerate([(0.01, 0.3), (-0.02, -0.5), (0.03, 1.0)]):
        meas, ref = ctl.Measurement(qa0 + dq, np.array([dv])), reference(qa0, 0.1 * k)
        np.testing.assert_allclose(c2.compute(0.0, meas, ref), c1.compute(0.0, meas, ref), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(c2.signals()["p_hat"], c1.signals()["p_hat"], rtol=1e-9, atol=1e-12)


def test_arm_polarisation_gives_the_christoffel_slotine_li_regressor():
    """For the arm the textbook C (h = a3 s2): C qd_r = a3 s2 [[-qd2, -(qd1 + qd2)], [qd1, 0]] qd_r."""
    rng = np.random.default_rng(0)
    c = ctl.create("slotine_li", {"Gamma": 0.0}, 2, DT_CTRL, ctl.FunctionRegressorModel(Y_of, P_ARM))
    for _ in range(5):
        q, v, vr, ar = (rng.normal(size=2) for _ in range(4))
        Y = c._Y_sl(q, v, vr, ar)
        p = P_ARM
        np.testing.assert_allclose(Y @ p, M_of(p, q) @ ar + C_of(p, q, v) @ vr + g_of(p, q), rtol=1e-12, atol=1e-12)


def test_acceleration_sources():
    model = ctl.FunctionRegressorModel(Y_of, P_ARM)
    c = ctl.create("adaptive_computed_torque", {"accel": "estimated", "accel_cutoff": 200.0}, 2, 1e-3, model)
    ref = ctl.Reference(Q0_ARM, np.zeros(2), np.zeros(2))
    acc = np.array([2.0, -1.0])
    for k in range(100):  # constant acceleration: the filtered difference converges to it
        t = k * 1e-3
        c.compute(t, ctl.Measurement(Q0_ARM + 0.5 * acc * t * t, acc * t, {"aa": np.zeros(2)}), ref)
    np.testing.assert_allclose(c.signals()["aa_est"], acc, rtol=1e-9)
    np.testing.assert_allclose(c.signals()["aa_used"], acc, rtol=1e-9)  # "estimated" ignores extra
    c = ctl.create("adaptive_computed_torque", {"accel": "auto"}, 2, 1e-3, model)
    c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2), {"aa": acc}), ref)
    np.testing.assert_array_equal(c.signals()["aa_used"], acc)
    c = ctl.create("adaptive_computed_torque", {"accel": "measured"}, 2, 1e-3, model)
    with pytest.raises(InputError, match=r'extra\["aa"\]'):
        c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2)), ref)
    with pytest.raises(InputError, match=r'extra\["aa"\] must have shape \(2,\)'):
        c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2), {"aa": np.zeros(3)}), ref)


def test_adaptive_computed_torque_freezes_adaptation_when_M_hat_is_not_positive_definite():
    model = ctl.FunctionRegressorModel(Y_of, P_ARM)
    c = ctl.create("adaptive_computed_torque", {"p_hat0": np.array([0.1, 0.2, 0.1, 6.0, 1.5])}, 2, 1e-3, model)
    c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2)), ctl.Reference(Q0_ARM + 0.1, np.ones(2), np.zeros(2)))
    assert c.signals()["frozen"][0] == 1
    np.testing.assert_array_equal(c.signals()["p_hat"], [0.1, 0.2, 0.1, 6.0, 1.5])


def test_mrac_lyapunov_weights_match_scipy():
    c = ctl.create("mrac_adaptive_pd", {"wn": [10.0, 30.0], "zeta": [0.7, 1.2], "q_e": [2.0, 5.0],
                                        "q_ed": [1.0, 0.5]}, 2, 1e-3)
    for i, (wn, z, qe, qed) in enumerate([(10.0, 0.7, 2.0, 1.0), (30.0, 1.2, 5.0, 0.5)]):
        A = np.array([[0.0, 1.0], [-wn**2, -2 * z * wn]])
        P = linalg.solve_continuous_lyapunov(A.T, -np.diag([qe, qed]))
        np.testing.assert_allclose([c.P11[i], c.P12[i], c.P22[i]], [P[0, 0], P[0, 1], P[1, 1]], rtol=1e-12)


def test_registry_signals_and_reset_reproduce_the_run():
    assert set(NAMES) <= set(ctl.names())
    model = ctl.FunctionRegressorModel(Y_of, P0_ARM)
    for name in NAMES:
        c = ctl.create(name, ARM[name], 2, DT_CTRL, None if name == "mrac_adaptive_pd" else model)

        def go():
            out = []
            for k in range(50):
                out.append(c.compute(k * DT_CTRL, ctl.Measurement(Q0_ARM + 0.01 * k, np.full(2, 0.1)),
                                     reference(Q0_ARM, k * DT_CTRL)))
            return np.array(out), c.signals()

        tau1, s1 = go()
        c.reset()
        tau2, s2 = go()
        np.testing.assert_array_equal(tau1, tau2)
        for key in s1:
            np.testing.assert_array_equal(s1[key], s2[key])


ARM_MODEL = ctl.FunctionRegressorModel(Y_of, P_ARM)


@pytest.mark.parametrize("name,params,match", [
    ("slotine_li", {"K_D": -1.0}, "K_D: must be positive definite"),
    ("slotine_li", {"Lambda": [1.0, 2.0, 3.0]}, "Lambda: expected a scalar, a vector of length 2"),
    ("slotine_li", {"Gamma": -1.0}, "Gamma .*>= 0"),
    ("slotine_li", {"Gamma": np.ones(3)}, r"Gamma \[adaptation gain, n_p = 5\]: expected a scalar, a vector of len"),
    ("slotine_li", {"Gamma": np.ones((2, 3))}, "Gamma .*square matrix"),
    ("slotine_li", {"p_hat0": np.ones(4)}, "p_hat0: expected a scalar or a vector of length 5"),
    ("slotine_li", {"p_min": 1.0, "p_max": 0.5}, "p_min must be < p_max"),
    ("slotine_li", {"p_max": 0.1}, "p_hat0 .* outside"),
    ("slotine_li", {"gamma": 1.0}, "unknown parameter 'gamma'"),
    ("desired_compensation_adaptive", {"Kv": -2.0}, "Kv: gains must be >= 0"),
    ("desired_compensation_adaptive", {"k_n": -1.0}, "k_n: gains must be >= 0"),
    ("desired_compensation_adaptive", {"lam": 0.0}, "lam: must be positive definite"),
    ("adaptive_computed_torque", {"Kp": -1.0}, "Kp: must be > 0"),
    ("adaptive_computed_torque", {"Kp": np.eye(2)}, "Kp: expected a scalar or a vector of length 2"),
    ("adaptive_computed_torque", {"Psi": 200.0}, "Psi must be < Kd"),
    ("adaptive_computed_torque", {"accel": "guess"}, "accel: must be one of"),
    ("adaptive_computed_torque", {"accel_cutoff": 600.0}, "Nyquist"),
    ("mrac_adaptive_pd", {"alpha": -1.0}, "alpha: gains must be >= 0"),
    ("mrac_adaptive_pd", {"wn": 0.0}, r"wn \[rad/s\]: must be > 0"),
    ("mrac_adaptive_pd", {"Kp0": [1.0, 2.0, 3.0]}, "Kp0: expected a scalar or a vector of length 2"),
    ("mrac_adaptive_pd", {"sigma": -0.1}, "sigma: must be"),
    ("mrac_adaptive_pd", {"Kp_max": 10.0, "Kp0": 20.0}, "Kp_max: initial gain above its bound"),
])
def test_bad_parameters_are_rejected(name, params, match):
    with pytest.raises(InputError, match=match) as info:
        ctl.create(name, params, 2, 1e-3, None if name == "mrac_adaptive_pd" else ARM_MODEL)
    assert name in str(info.value)


def test_bad_models_are_rejected():
    with pytest.raises(InputError, match="needs a regressor model"):
        ctl.create("slotine_li", None, 2, 1e-3)
    with pytest.raises(InputError, match="regressor"):
        ctl.create("slotine_li", None, 2, 1e-3, ctl.FunctionModel(lambda q, v: (np.eye(2), q, q)))
    bad = ctl.FunctionRegressorModel(lambda q, v, a: np.zeros((2, 4)), np.ones(5))
    c = ctl.create("desired_compensation_adaptive", None, 2, 1e-3, bad)
    with pytest.raises(InputError, match=r"regressor model returned shape \(2, 4\); expected \(2, 5\)"):
        c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2)), reference(Q0_ARM, 0.0))
    nan = ctl.FunctionRegressorModel(lambda q, v, a: np.full((2, 5), np.nan), np.ones(5))
    c = ctl.create("slotine_li", None, 2, 1e-3, nan)
    with pytest.raises(InputError, match="non-finite"):
        c.compute(0.0, ctl.Measurement(Q0_ARM, np.zeros(2)), reference(Q0_ARM, 0.0))
    c = ctl.create("slotine_li", None, 2, 1e-3, ARM_MODEL)
    with pytest.raises(InputError, match=r"meas.qa must have shape \(2,\)"):
        c.compute(0.0, ctl.Measurement(np.zeros(3), np.zeros(2)), reference(Q0_ARM, 0.0))
