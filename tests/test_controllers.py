"""Controllers (parallel_dyn.controllers): filters, projection, L1 adaptation, closed-loop tracking.

Plants are simulated inside the tests with the torque held over each control period (ZOH) and the
exact double-integrator update q += v dt + a dt^2 / 2, v += a dt.
"""
import numpy as np
import pytest

from parallel_dyn import controllers as ctl
from parallel_dyn.errors import InputError, UnknownNameError

ALL = ["computed_torque", "extended_l1", "l1", "pd", "pd_gravity", "sliding_mode"]


def linear_model(M, g):
    M, g = np.asarray(M, float), np.asarray(g, float)
    c = np.zeros(len(g))
    return ctl.FunctionModel(lambda qa, va: (M, c, g))


def simulate(ctrl, M, g, dt, qd, vd, ad, q0, v0, dist=None, log=None):
    """Closed loop M qdd + g + dist = tau; returns e = qd - q at each sample (before the update)."""
    Minv = np.linalg.inv(M)
    q, v = np.array(q0, float), np.array(v0, float)
    load = g if dist is None else g + dist
    err = np.empty_like(qd)
    for k in range(len(qd)):
        err[k] = qd[k] - q
        tau = ctrl.compute(k * dt, ctl.Measurement(q, v), ctl.Reference(qd[k], vd[k], ad[k]))
        if log is not None:
            log(k, q, ctrl.signals())
        a = Minv @ (tau - load)
        q = q + v * dt + 0.5 * dt * dt * a
        v = v + dt * a
    return err


# --- 1. filter: exact ZOH discretisation of C(s) = 144 / (s^2 + 21.6 s + 144) --------------------------

WN, ZETA, DT = 12.0, 0.9, 1e-4


def table3_filter(n=3, dt=DT):
    return ctl.LowPassFilter([WN**2], [1.0, 2 * ZETA * WN, WN**2], n, dt)


def test_filter_dc_gain_and_poles():
    f = table3_filter()
    assert abs(f.dc_gain() - 1.0) < 1e-9
    wd = WN * np.sqrt(1 - ZETA**2)
    p_c = np.array([-ZETA * WN + 1j * wd, -ZETA * WN - 1j * wd])
    np.testing.assert_allclose(np.sort_complex(f.continuous_poles()), np.sort_complex(p_c), atol=1e-9)
    np.testing.assert_allclose(np.sort_complex(f.discrete_poles()), np.sort_complex(np.exp(p_c * DT)),
                               rtol=0, atol=1e-9)


def test_filter_step_response_matches_analytic():
    f = table3_filter(n=3)
    amp = np.array([1.0, -2.0, 0.5])  # three independent channels
    N = 20000  # 2 s
    y = np.array([f.step(amp).copy() for _ in range(N)])
    t = np.arange(N) * DT
    wd = WN * np.sqrt(1 - ZETA**2)
    s = 1 - np.exp(-ZETA * WN * t) / np.sqrt(1 - ZETA**2) * np.sin(wd * t + np.arccos(ZETA))
    np.testing.assert_allclose(y, np.outer(s, amp), rtol=0, atol=1e-9)
    f.reset()
    assert np.all(f.step(amp) == 0.0)  # strictly proper, zero state after reset


# --- 2. projection -------------------------------------------------------------------------------------

def test_projection_interior_leaves_update_unchanged():
    rng = np.random.default_rng(1)
    tmax, eps = 50.0, 0.1
    for _ in range(200):
        th = rng.normal(size=4)
        th *= rng.uniform(0, 0.999) * tmax / np.sqrt(1 + eps) / np.linalg.norm(th)  # f(theta) < 0
        y = rng.normal(scale=1e3, size=4)
        assert np.array_equal(ctl.proj(th, y, tmax, eps), y)
        thb = rng.uniform(-1, 1, 4) * 0.999 * tmax / np.sqrt(1 + eps)
        assert np.array_equal(ctl.proj_box(thb, y, tmax, eps), y)


def test_projection_on_bound_is_tangent():
    th = np.array([30.0, -40.0, 0.0, 0.0])  # ||th|| = 50 = theta_max -> f = 1
    y_out = 7.0 * th + np.array([0.0, 0.0, 3.0, 0.0])
    p = ctl.proj(th, y_out, 50.0, 0.1)
    assert abs(p @ th) < 1e-9 and abs(p[2] - 3.0) < 1e-12
    y_in = -th
    assert np.array_equal(ctl.proj(th, y_in, 50.0, 0.1), y_in)


@pytest.mark.parametrize("kind", ["norm", "box"])
def test_projection_keeps_estimates_bounded_under_adversarial_updates(kind):
    rng = np.random.default_rng(2)
    tmax = 50.0 if kind == "norm" else np.array([50.0, 30.0, 10.0, 5.0])
    th = np.zeros(4)
    peak = 0.0
    for k in range(20000):
        y = rng.normal(scale=1e4, size=4)
        if k % 3 == 0:
            y = 1e5 * np.sign(th + 1e-3)  # push straight outwards
        ctl.proj_update(th, y, 100.0, tmax, 0.1, kind)  # Sigma dt = 1e6 * 1e-4
        if kind == "norm":
            nrm = np.linalg.norm(th)
            assert nrm <= tmax * (1 + 1e-12)
            peak = max(peak, nrm / tmax)
        else:
            assert np.all(np.abs(th) <= tmax * (1 + 1e-12))
            peak = max(peak, np.max(np.abs(th) / tmax))
    assert peak > 0.999  # the sequence did reach the bound


# --- 3. L1 predictor / adaptation on a unit-mass double integrator with a constant disturbance --------

def l1_disturbance_run(r_norm):
    dt, T, d = 1e-4, 2.0, np.array([1.0, -0.5])
    p = {"Lambda": 10.0, "A_m": -10.0, "r_norm": r_norm}  # Table 3 Sigma, K, C(s), bounds
    c = ctl.create("l1", p, 2, dt)
    N = int(round(T / dt))
    z = np.zeros((N, 2))
    rec = {}

    def log(k, q, s):
        if k in (10, N - 1):
            rec[k] = s
    err = simulate(c, np.eye(2), np.zeros(2), dt, z, z, z, [0, 0], [0, 0], dist=d, log=log)
    return c, d, err, rec[10], rec[N - 1]


@pytest.mark.parametrize("r_norm", ["instantaneous", "running_max"])
def test_l1_predictor_error_decays_and_estimate_converges(r_norm):
    c, d, err, early, late = l1_disturbance_run(r_norm)
    k_eff = 6000.0 + 10.0  # K - A_m
    # early (t = 1 ms): r_tilde sits at its designed quasi-steady value (eta - eta_hat) / (K - A_m),
    # eta = d - Lambda qdot for this plant (qdot = -d t)
    eta = d + 10.0 * d * 10 * 1e-4
    np.testing.assert_allclose(early["r_tilde"], (eta - early["eta_hat"]) / k_eff, rtol=2e-2)
    assert np.all(np.abs(early["r_tilde"]) > 0.5 * np.abs(d) / k_eff)  # not yet adapted
    # late (t = 2 s): predictor error gone, filtered estimate = disturbance, tracking error small
    assert np.all(np.abs(late["r_tilde"]) < 1e-5)
    np.testing.assert_allclose(late["eta_hat"], d, rtol=1e-2)
    np.testing.assert_allclose(late["gamma_ad"], d, rtol=1e-2)
    if r_norm == "instantaneous":  # ||r|| -> 0, so sigma_hat alone carries the disturbance
        np.testing.assert_allclose(late["sigma_hat"], d, rtol=1e-2)
    assert np.abs(err[-1]).max() < 1e-4


# --- 4. computed torque: analytic error response on an exact linear model --------------------------------

@pytest.mark.parametrize("Kp,Kd", [(100.0, 20.0), (100.0, 10.0)])  # zeta = 1 and 0.5, wn = 10 rad/s
def test_computed_torque_gives_analytic_error_response(Kp, Kd):
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    g = np.array([3.0, -1.0])
    dt, T = 2e-5, 0.6  # ZOH deviation from the continuous solution ~ wn dt / 2
    c = ctl.create("computed_torque", {"Kp": Kp, "Kd": Kd}, 2, dt, linear_model(M, g))
    e0 = np.array([0.1, -0.05])
    N = int(round(T / dt))
    z = np.zeros((N, 2))
    err = simulate(c, M, g, dt, z, z, z, -e0, [0, 0])  # e = qd - q = -q
    t = np.arange(N) * dt
    wn, zeta = np.sqrt(Kp), Kd / (2 * np.sqrt(Kp))
    if zeta == 1.0:
        s = (1 + wn * t) * np.exp(-wn * t)
    else:
        wd = wn * np.sqrt(1 - zeta**2)
        s = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    assert np.abs(err - np.outer(s, e0)).max() / np.abs(e0).max() < 1e-4


# --- 5. every controller tracks on a decoupled 4-DOF plant ------------------------------------------------

M4, G4 = 0.05 * np.eye(4), np.full(4, 2.0)  # Veloce-like actuated inertia [kg m^2] and gravity [N m]
# RMS of e = qd - q over 4 joints x 1 s [rad]; measured values in the comments
RMS_BOUND = {
    "pd": 1e-3,               # 5.1e-4: steady gravity droop g / Kp = 2 / 3900
    "pd_gravity": 1e-4,       # 3.6e-5
    "computed_torque": 2e-6,  # 3.3e-7: ZOH lag, jerk dt / (2 Kp)
    "sliding_mode": 1e-6,     # 1.7e-8
    "l1": 3e-4,               # 1.6e-4: start-up transient while Gamma_ad learns g (C(s) at 12 rad/s)
    "extended_l1": 1e-6,      # 7.6e-9: exact feed-forward
}


def sine_reference(T=1.0, dt=1e-4, n=4, amp=0.1, f=1.0):
    t = np.arange(int(round(T / dt))) * dt
    w = 2 * np.pi * f
    one = np.ones(n)
    return (np.outer(amp * np.sin(w * t), one), np.outer(amp * w * np.cos(w * t), one),
            np.outer(-amp * w * w * np.sin(w * t), one))


def track(name, params=None, model=None, dt=1e-4):
    qd, vd, ad = sine_reference(dt=dt)
    c = ctl.create(name, params, 4, dt, model or linear_model(M4, G4))
    return simulate(c, M4, G4, dt, qd, vd, ad, qd[0], vd[0])


@pytest.mark.parametrize("name", ALL)
def test_controller_tracks_sine_on_4dof_plant(name):
    err = track(name)
    rms = np.sqrt(np.mean(err**2))
    assert np.isfinite(rms) and rms < RMS_BOUND[name], f"{name}: RMS {rms:.3g} rad"


def test_l1_beats_pd_after_transient_and_extended_l1_helps_with_a_wrong_model():
    half = slice(5000, None)
    pd_late = np.sqrt(np.mean(track("pd")[half] ** 2))
    l1 = track("l1")
    assert np.sqrt(np.mean(l1[half] ** 2)) < 0.3 * pd_late
    wrong = linear_model(2 * M4, 0.5 * G4)  # nominal inertia x2, gravity x0.5
    ext = track("extended_l1", model=wrong)
    assert np.sqrt(np.mean(ext**2)) < 0.7 * np.sqrt(np.mean(l1**2))


# --- 6. interface: registry, params, validation, reset -----------------------------------------------

def test_registry_lists_all_controllers():
    assert set(ALL) <= set(ctl.names())
    for name in ALL:
        assert ctl.get(name).name == name
    with pytest.raises(UnknownNameError, match="unknown controller 'lqr'.*extended_l1.*sliding_mode"):
        ctl.get("lqr")
    with pytest.raises(UnknownNameError, match="available"):
        ctl.create("nope", None, 4, 1e-4)


@pytest.mark.parametrize("name,params,n,match", [
    ("l1", {"A_m": 1.0}, 4, "A_m: must be Hurwitz"),
    ("l1", {"A_m": np.array([[-1.0, 5.0], [0.0, 0.5]])}, 2, "A_m: must be Hurwitz"),
    ("pd", {"Kp": -1.0}, 4, "Kp: gains must be >= 0"),
    ("pd", {"Kd": [1.0, 2.0, -3.0, 1.0]}, 4, "Kd: gains must be >= 0"),
    ("sliding_mode", {"K": -1.0}, 4, "K .*>= 0"),
    ("pd", {"Kp": [1.0, 2.0, 3.0]}, 4, "Kp: expected a scalar, a vector of length 4"),
    ("l1", {"Lambda": np.eye(3)}, 4, "Lambda: expected"),
    ("l1", {"theta_max": 0.0}, 4, "theta_max.*> 0"),
    ("l1", {"sigma_max": -30.0}, 4, "sigma_max.*> 0"),
    ("l1", {"projection": "box", "theta_max": [1.0, 0.0, 1.0, 1.0]}, 4, "theta_max: must be > 0"),
    ("l1", {"Sigma": 0.0}, 4, "Sigma"),
    ("l1", {"C_num": [100.0]}, 4, "unit DC gain"),
    ("l1", {"C_den": [1.0, -1.0, 144.0]}, 4, "unstable"),
    ("l1", {"C_num": [1.0, 144.0], "C_den": [1.0, 144.0]}, 4, "strictly proper"),
    ("l1", {"K": 1e5}, 4, "forward Euler"),
    ("l1", {"r_norm": "max"}, 4, "r_norm: must be one of"),
    ("l1", {"theta0": 60.0}, 1, "theta0"),
    ("sliding_mode", {"phi": 0.0}, 4, "phi.*> 0"),
    ("l1", {"gamma": 1.0}, 4, "unknown parameter 'gamma'"),
])
def test_bad_parameters_are_rejected(name, params, n, match):
    with pytest.raises(InputError, match=match) as info:
        ctl.create(name, params, n, 1e-4, linear_model(np.eye(n), np.zeros(n)))
    assert repr(name) in str(info.value)  # the message names the controller


def test_bad_construction_and_inputs_are_rejected():
    with pytest.raises(InputError, match="needs a nominal model"):
        ctl.create("computed_torque", None, 4, 1e-4)
    with pytest.raises(InputError, match="dynamics"):
        ctl.create("extended_l1", None, 4, 1e-4, model=lambda qa, va: None)
    with pytest.raises(InputError, match="dt"):
        ctl.create("pd", None, 4, 0.0)
    with pytest.raises(InputError, match="params must be"):
        ctl.create("l1", ctl.get("pd").Params(), 4, 1e-4)
    c = ctl.create("pd", None, 4, 1e-4)
    z = np.zeros(4)
    with pytest.raises(InputError, match=r"meas.qa must have shape \(4,\)"):
        c.compute(0.0, ctl.Measurement(np.zeros(3), z), ctl.Reference(z, z, z))
    with pytest.raises(InputError, match="ref.va has non-finite"):
        c.compute(0.0, ctl.Measurement(z, z), ctl.Reference(z, np.array([0, np.nan, 0, 0]), z))
    bad = ctl.create("computed_torque", None, 4, 1e-4, linear_model(np.eye(3), np.zeros(3)))
    with pytest.raises(InputError, match="nominal model returned shapes"):
        bad.compute(0.0, ctl.Measurement(z, z), ctl.Reference(z, z, z))


def test_params_accept_dataclass_dict_scalar_vector_matrix():
    P = ctl.get("pd").Params
    z, e = np.zeros(4), np.array([0.1, 0.2, 0.3, 0.4])
    m, r = ctl.Measurement(z, z), ctl.Reference(e, z, z)
    t1 = ctl.create("pd", P(Kp=10.0, Kd=1.0), 4, 1e-4).compute(0, m, r)
    t2 = ctl.create("pd", {"Kp": np.full(4, 10.0)}, 4, 1e-4).compute(0, m, r)
    t3 = ctl.create("pd", {"Kp": 10 * np.eye(4)}, 4, 1e-4).compute(0, m, r)
    np.testing.assert_allclose(t1, 10 * e)
    np.testing.assert_allclose(t2, t1)
    np.testing.assert_allclose(t3, t1)


def test_l1_signals_and_reset_reproduce_the_run():
    c = ctl.create("extended_l1", None, 4, 1e-4, linear_model(M4, G4))
    qd, vd, ad = sine_reference(T=0.05)

    def run():
        return simulate(c, M4, G4, 1e-4, qd, vd, ad, qd[0] + 1e-3, vd[0])
    e1 = run()
    s = c.signals()
    assert {"theta_hat", "sigma_hat", "gamma_ad", "r", "r_hat", "eta_hat"} <= set(s)
    assert all(v.shape == (4,) for k, v in s.items() if k != "r_norm")
    assert np.abs(s["theta_hat"]).max() > 0  # the estimates moved
    c.reset()
    assert np.all(c.signals()["theta_hat"] == 0) and c.signals()["r_norm"][0] == 0
    np.testing.assert_array_equal(run(), e1)
