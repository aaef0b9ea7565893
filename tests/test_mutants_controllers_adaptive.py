"""parallel_dyn.controllers.adaptive_base and adaptive_computed_torque against their mutmut mutants
(pyproject.toml [tool.mutmut]).

On a 2-DOF planar arm in a vertical plane whose dynamics are written here in closed form (M(q), the
Christoffel C(q, qd), g(q)) and linear in five parameters: adaptive computed torque with the true
parameters makes the arm's acceleration exactly the designed u = aa_d + Kd ed + Kp e (so the error
follows e'' + Kd e' + Kp e = 0); its M_hat is the closed-form M(q, p_hat); its update is
Gamma W' M_hat^-1 (ed + Psi e) with W the regressor at the measured acceleration; the acceleration
estimate is a first-order low-pass of the differenced velocity with the time constant 1/(2 pi fc).
The shared machinery: the estimate's projected Euler update and its bounds, the Slotine-Li regressor
(the model's own or the polarisation, exact for the arm's C), every refusal by its words and at its
boundary. Equivalent mutants: tools/equivalent_mutants.md."""
import math

import numpy as np
import pytest

from parallel_dyn import controllers as ctl
from parallel_dyn.controllers import adaptive_base as AB
from parallel_dyn.errors import InputError
from two_link_arm import C_of, M_of, Y_of, arm_parameters, g_of

DT = 1e-3
P = arm_parameters()
Q0 = np.array([0.3, 0.6])


def test_the_arm_regressor_is_the_closed_form_dynamics():  # the test's own plant, checked once
    rng = np.random.default_rng(0)
    for _ in range(3):
        q, v, a = rng.normal(size=(3, 2))
        np.testing.assert_allclose(Y_of(q, v, a) @ P, M_of(P, q) @ a + C_of(P, q, v) @ v + g_of(P, q),
                                   rtol=1e-12, atol=1e-12)


def _act(params=None, p0=P, **kw):
    return ctl.create("adaptive_computed_torque", dict(params or {}, **kw), 2, DT,
                      ctl.FunctionRegressorModel(Y_of, p0))


# --- the law -------------------------------------------------------------------------------------------

def test_with_the_true_parameters_the_arm_accelerates_as_designed():
    c = _act(dict(Kp=[100.0, 400.0], Kd=[20.0, 30.0], Psi=[5.0, 10.0], Gamma=0.0))
    rng = np.random.default_rng(1)
    for k in range(3):
        q, v = Q0 + 0.1 * rng.normal(size=2), rng.normal(size=2)
        ref = ctl.Reference(q + rng.normal(scale=0.05, size=2), v + rng.normal(size=2), rng.normal(size=2))
        tau = c.compute(k * DT, ctl.Measurement(q, v, {"aa": np.zeros(2)}), ref)
        a = np.linalg.solve(M_of(P, q), tau - C_of(P, q, v) @ v - g_of(P, q))
        e, ed = ref.qa - q, ref.va - v
        u = ref.aa + np.array([20.0, 30.0]) * ed + np.array([100.0, 400.0]) * e
        np.testing.assert_allclose(a, u, rtol=1e-10, atol=1e-10)
        s = c.signals()
        np.testing.assert_allclose(s["M_hat"], M_of(P, q), rtol=1e-13)
        np.testing.assert_allclose(s["e"], e, rtol=1e-15)
    np.testing.assert_array_equal(s["p_hat"], P)  # Gamma = 0: no adaptation


def test_the_update_is_gamma_w_transposed_m_hat_inverse_times_the_filtered_error():
    rng = np.random.default_rng(2)
    p0 = 1.3 * P
    Gamma = np.diag([0.2, 0.1, 0.05, 3.0, 1.0]) + 0.01  # symmetric, positive definite, full
    Kp, Kd, Psi = np.array([100.0, 200.0]), np.array([20.0, 25.0]), np.array([5.0, 12.0])
    c = _act(dict(Kp=Kp, Kd=Kd, Psi=Psi, Gamma=Gamma, accel="measured"), p0)
    p_hat = p0.copy()
    for k in range(4):
        q, v, aa = Q0 + 0.1 * rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
        ref = ctl.Reference(q + rng.normal(scale=0.05, size=2), v + rng.normal(size=2), rng.normal(size=2))
        e, ed = ref.qa - q, ref.va - v
        tau = c.compute(k * DT, ctl.Measurement(q, v, {"aa": aa}), ref)
        u = ref.aa + Kd * ed + Kp * e
        np.testing.assert_allclose(tau, Y_of(q, v, u) @ p_hat, rtol=1e-12)  # the estimate of sample k-1
        np.testing.assert_allclose(c.signals()["M_hat"], M_of(p_hat, q), rtol=1e-13)
        W = Y_of(q, v, aa)
        p_hat = p_hat + DT * Gamma @ W.T @ np.linalg.solve(M_of(p_hat, q), ed + Psi * e)
        np.testing.assert_allclose(c.signals()["p_hat"], p_hat, rtol=1e-12)
        np.testing.assert_array_equal(c.signals()["aa_used"], aa)
    assert c.signals()["frozen"][0] == 0
    c.reset()
    s = c.signals()
    np.testing.assert_array_equal(s["p_hat"], p0)
    for key in ("e", "aa_est", "aa_used", "M_hat", "frozen"):
        np.testing.assert_array_equal(s[key], 0.0)


def test_an_indefinite_m_hat_freezes_the_estimate_and_counts_the_samples():
    p_bad = np.array([0.1, 0.2, 0.1, 6.0, 1.5])  # M_hat(q0) indefinite
    c = _act(dict(Gamma=1.0, p_hat0=p_bad), P)
    for k in range(3):
        c.compute(k * DT, ctl.Measurement(Q0, np.zeros(2)), ctl.Reference(Q0 + 0.1, np.ones(2), np.zeros(2)))
    assert c.signals()["frozen"][0] == 3
    np.testing.assert_array_equal(c.signals()["p_hat"], p_bad)
    c.reset()
    assert c.signals()["frozen"][0] == 0


def test_the_acceleration_estimate_is_a_first_order_lag_of_one_over_two_pi_fc():
    """A velocity ramp a t from t = 0: the differenced velocity is a from the second sample on, the
    estimate a (1 - alpha^k) with alpha = exp(-2 pi fc dt), the discrete form of 1 - exp(-2 pi fc t)."""
    fc, acc = 40.0, np.array([2.0, -1.0])
    c = _act(dict(accel="estimated", accel_cutoff=fc, Gamma=0.0))
    ref = ctl.Reference(Q0, np.zeros(2), np.zeros(2))
    for k in range(30):
        c.compute(k * DT, ctl.Measurement(Q0, acc * k * DT + 0.3, {"aa": np.full(2, 99.0)}), ref)
        if k == 0:
            np.testing.assert_array_equal(c.signals()["aa_est"], 0.0)  # nothing to difference yet
    t = 29 * DT  # 29 differences
    np.testing.assert_allclose(c.signals()["aa_est"], acc * (1 - np.exp(-2 * np.pi * fc * t)), rtol=1e-9)
    np.testing.assert_allclose(c.signals()["aa_used"], c.signals()["aa_est"], rtol=0)  # extra ignored
    assert c._alpha == pytest.approx(math.exp(-2 * math.pi * fc * DT), rel=1e-15)


def test_auto_takes_a_measured_acceleration_when_there_is_one():
    acc = np.array([2.0, -1.0])
    c = _act(dict(accel="auto", accel_cutoff=40.0))
    ref = ctl.Reference(Q0, np.zeros(2), np.zeros(2))
    c.compute(0.0, ctl.Measurement(Q0, np.zeros(2), {"aa": acc}), ref)
    np.testing.assert_array_equal(c.signals()["aa_used"], acc)
    c.compute(DT, ctl.Measurement(Q0, acc * DT), ref)  # no sensor: the estimate
    np.testing.assert_allclose(c.signals()["aa_used"], acc * (1 - math.exp(-2 * math.pi * 40.0 * DT)), rtol=1e-12)
    c = _act(dict(accel="measured"))
    with pytest.raises(InputError, match=r"^controller 'adaptive_computed_torque': accel=\"measured\" needs the "
                       r"actuated acceleration in Measurement.extra\[\"aa\"\]$"):
        c.compute(0.0, ctl.Measurement(Q0, np.zeros(2)), ref)
    with pytest.raises(InputError, match=r"^controller 'adaptive_computed_torque': meas.extra\[\"aa\"\] must have "
                       r"shape \(2,\), got \(3,\)$"):
        c.compute(0.0, ctl.Measurement(Q0, np.zeros(2), {"aa": np.zeros(3)}), ref)


def _refused(params, match):
    with pytest.raises(InputError, match=match):
        _act(params)


def test_the_gain_refusals_at_their_boundaries():
    base = "^controller 'adaptive_computed_torque': "
    _refused(dict(Kp=0.0), base + r"Kp: must be > 0, got \[0.0, 0.0\]$")
    _refused(dict(Kd=[1.0, 0.0]), base + r"Kd: must be > 0")
    _refused(dict(Psi=-1.0), base + r"Psi: must be > 0")
    _refused(dict(Psi=[5.0, 20.0], Kd=[30.0, 20.0]),
             base + r"Psi must be < Kd on every axis \(strict positive realness of \(s \+ Psi\)/\(s\^2 \+ Kd s \+ Kp\)\); "
             r"got Psi=\[5.0, 20.0\], Kd=\[30.0, 20.0\]$")
    _act(dict(Psi=[5.0, 19.999], Kd=[30.0, 20.0]))
    _refused(dict(accel="sensor"), base + r"accel: must be one of \['auto', 'measured', 'estimated'\], got 'sensor'$")
    _refused(dict(accel_cutoff=0.0), base + r"accel_cutoff \[Hz\]: must be a finite number > 0, got 0.0$")
    _refused(dict(accel_cutoff=500.0), base + r"accel_cutoff \[Hz\] must be below the Nyquist frequency 500 Hz, got 500.0$")
    _act(dict(accel_cutoff=499.9))
    _refused(dict(Gamma=-1.0), base + r"Gamma \[adaptation gain\]: gains must be >= 0")


# --- adaptive_base: the shared checks, the estimate and its update -------------------------------------

def test_the_size_free_checks_of_validate_adaptation():
    ok = dict(Gamma=1.0, p_hat0=None, p_min=None, p_max=None)
    for Gamma in (0.0, [1.0, 2.0], np.eye(3)):
        AB.validate_adaptation(type("P", (), dict(ok, Gamma=Gamma))())
    for Gamma, words in (("fast", "got 'fast'"), ("1e3", "got '1e3'"), (["fast"], r"got \['fast'\]"),
                         ([[1.0, 2.0], [3.0]], r"got \[\[1.0"), (np.ones((2, 3)), "got array"),
                         (np.zeros((1, 1, 1)), "got array"),
                         (np.zeros(0), "got array")):
        with pytest.raises(InputError, match=r"^Gamma \[adaptation gain\]: expected a scalar, a vector or a square "
                           r"matrix, " + words):
            AB.validate_adaptation(type("P", (), dict(ok, Gamma=Gamma))())
    with pytest.raises(InputError, match=r"^Gamma \[adaptation gain\]: must be symmetric$"):
        AB.validate_adaptation(type("P", (), dict(ok, Gamma=[[1.0, 1.0], [0.0, 1.0]]))())
    with pytest.raises(InputError, match=r"^Gamma \[adaptation gain\]: gains must be >= 0"):
        AB.validate_adaptation(type("P", (), dict(ok, Gamma=[1.0, -1.0]))())
    for name in ("p_hat0", "p_min", "p_max"):
        with pytest.raises(InputError, match=rf"^{name}: expected None, a scalar or a vector, got 'x'$"):
            AB.validate_adaptation(type("P", (), dict(ok, **{name: "x"}))())
        with pytest.raises(InputError, match=rf"^{name}: expected None, a scalar or a vector, got shape \(2, 2\)$"):
            AB.validate_adaptation(type("P", (), dict(ok, **{name: np.eye(2)}))())
        with pytest.raises(InputError, match=rf"^{name}: expected None, a scalar or a vector, got shape \(0,\)$"):
            AB.validate_adaptation(type("P", (), dict(ok, **{name: []}))())
        with pytest.raises(InputError, match=rf"^{name}: NaN entries$"):
            AB.validate_adaptation(type("P", (), dict(ok, **{name: [1.0, np.nan]}))())
    AB.validate_adaptation(type("P", (), dict(ok, p_min=-np.inf, p_max=[1.0, np.inf], p_hat0=2.0))())
    with pytest.raises(InputError, match=r"^p_hat0: non-finite entries$"):
        AB.validate_adaptation(type("P", (), dict(ok, p_hat0=[1.0, np.inf]))())


def test_the_model_and_bound_refusals():
    name = "controller 'adaptive_computed_torque': "
    with pytest.raises(InputError, match="^" + name + r"needs a regressor model \(regressor\(qa, va, aa\) -> Y "
                       r"\(n_act, n_p\) and p0; see parallel_dyn.regressor.ClosedChainRegressorModel / "
                       r"FunctionRegressorModel\)$"):
        ctl.create("adaptive_computed_torque", None, 2, DT)
    with pytest.raises(InputError, match="^" + name + r"model must have a method regressor\(qa, va, aa\) -> Y and an "
                       r"attribute p0; got FunctionModel \(wrap functions in FunctionRegressorModel\)$"):
        ctl.create("adaptive_computed_torque", None, 2, DT, ctl.FunctionModel(lambda q, v: (np.eye(2), q, q)))
    class Raw:  # a RegressorModel without FunctionRegressorModel's own checks
        def __init__(self, p0):
            self.p0 = p0

        def regressor(self, qa, va, aa):
            return Y_of(qa, va, aa)

    for p0, shape in ((np.ones((2, 5)), r"\(2, 5\)"), (np.zeros(0), r"\(0,\)"), (np.array([1.0, np.nan]), r"\(2,\)")):
        with pytest.raises(InputError, match="^" + name + rf"model.p0 must be a non-empty finite vector, got shape {shape}$"):
            ctl.create("adaptive_computed_torque", None, 2, DT, Raw(p0))
    with pytest.raises(InputError, match="^" + name + r"Gamma \[adaptation gain, n_p = 5\]: expected a scalar, a "
                       r"vector of length 5 or an \(5, 5\) matrix, got shape \(4,\)$"):
        _act(dict(Gamma=np.ones(4)))
    with pytest.raises(InputError, match="^" + name + r"p_hat0: expected a scalar or a vector of length 5, got shape \(4,\)$"):
        _act(dict(p_hat0=np.ones(4)))
    for b in ("p_min", "p_max"):
        with pytest.raises(InputError, match="^" + name + rf"{b}: expected a scalar or a vector of length 5, got shape \(3,\)$"):
            _act({b: np.ones(3)})
    with pytest.raises(InputError, match="^" + name + r"p_min must be < p_max component-wise$"):
        _act(dict(p_min=P - 1, p_max=np.where(np.arange(5) == 2, P - 1, P + 1)))  # equal on one component
    with pytest.raises(InputError, match="^" + name + r"p_hat0 \(default model.p0\) lies outside \[p_min, p_max\]$"):
        _act(dict(p_min=np.where(np.arange(5) == 4, P + 1e-9, -np.inf)))
    with pytest.raises(InputError, match="^" + name + r"p_hat0 \(default model.p0\) lies outside \[p_min, p_max\]$"):
        _act(dict(p_max=np.where(np.arange(5) == 0, P - 1e-9, np.inf)))
    c = _act(dict(p_min=P, p_max=P + 1.0))  # p_hat0 on its lower bound: inside
    np.testing.assert_array_equal(c.p_min, P)
    c = _act(dict(p_min=P - 1.0, p_max=P))  # and on its upper one
    np.testing.assert_array_equal(c.p_max, P)
    c = _act(dict(p_min=0.0))
    np.testing.assert_array_equal(c.p_min, np.zeros(5))
    np.testing.assert_array_equal(c.p_max, np.full(5, np.inf))
    assert AB._bound([1.0, 2.0], 2, "p_min").tolist() == [1.0, 2.0]
    with pytest.raises(InputError, match=r"^p_max: NaN entries$"):
        AB._bound([1.0, np.nan], 2, "p_max")


def test_the_default_estimate_is_a_copy_of_the_models_p0():
    p0 = P.copy()
    c = _act(dict(Gamma=1.0), p0)
    c.compute(0.0, ctl.Measurement(Q0, np.zeros(2), {"aa": np.zeros(2)}), ctl.Reference(Q0 + 0.01, np.ones(2), np.ones(2)))
    assert not np.array_equal(c.signals()["p_hat"], P)  # it adapted
    np.testing.assert_array_equal(p0, P)  # the model's p0 untouched
    np.testing.assert_array_equal(c.p_hat0, P)


def test_the_regressors_output_is_checked():
    name = "controller 'adaptive_computed_torque': "
    ref = ctl.Reference(Q0, np.zeros(2), np.zeros(2))
    for Y, words in ((np.zeros((2, 4)), r"regressor model returned shape \(2, 4\); expected \(2, 5\)$"),
                     (np.zeros((5, 2)), r"regressor model returned shape \(5, 2\); expected \(2, 5\)$"),
                     (np.full((2, 5), np.inf), r"regressor model returned non-finite values$")):
        c = ctl.create("adaptive_computed_torque", None, 2, DT, ctl.FunctionRegressorModel(lambda q, v, a, Y=Y: Y, P))
        with pytest.raises(InputError, match="^" + name + words):
            c.compute(0.0, ctl.Measurement(Q0, np.zeros(2), {"aa": np.zeros(2)}), ref)


def test_the_update_is_clipped_to_the_bounds_and_one_sided_bounds_hold():
    """p_hat += dt Gamma Y's, then clipped: a bound reached stays; the free side is not clipped."""
    for p_min, p_max in ((None, 1.02), (0.98, None), (0.98, 1.02)):
        model = ctl.FunctionRegressorModel(lambda qa, va, aa: np.array([[aa[0] + 1.0]]), [1.0])
        c = ctl.create("slotine_li", dict(Lambda=1.0, K_D=1.0, Gamma=5e2, p_min=p_min, p_max=p_max), 1, DT, model)
        z = np.zeros(1)
        for side in (1.0, -1.0):
            c.reset()
            for k in range(40):
                c.compute(k * DT, ctl.Measurement(z, z), ctl.Reference(np.full(1, side), z, z))
            p = c.signals()["p_hat"][0]
            bound = p_max if side > 0 else p_min
            if bound is None:
                assert abs(p - 1.0) > 0.05  # unbounded side: it went past
            else:
                assert p == bound
    # unbounded and Gamma = 0: no update at all
    c = ctl.create("slotine_li", dict(Gamma=0.0), 1, DT, model)
    c.compute(0.0, ctl.Measurement(z, z), ctl.Reference(np.ones(1), z, z))
    assert c.signals()["p_hat"][0] == 1.0 and not c._adaptive and not c._bounded
    c = ctl.create("slotine_li", dict(Gamma=[[0.0]], p_max=np.inf), 1, DT, model)
    assert not c._adaptive and not c._bounded


def test_the_slotine_li_regressor_is_the_models_or_the_polarisation():
    rng = np.random.default_rng(3)
    c = ctl.create("slotine_li", {"Gamma": 0.0}, 2, DT, ctl.FunctionRegressorModel(Y_of, P))
    assert c._sl is None
    for _ in range(3):
        q, v, vr, ar = rng.normal(size=(4, 2))
        np.testing.assert_allclose(c._Y_sl(q, v, vr, ar) @ P, M_of(P, q) @ ar + C_of(P, q, v) @ vr + g_of(P, q),
                                   rtol=1e-12, atol=1e-12)

    class WithSL(ctl.FunctionRegressorModel):
        def regressor_sl(self, qa, va, va_r, aa_r):
            return np.full((2, 5), qa[0] + 2 * va[1] + 3 * va_r[0] + 4 * aa_r[1])

    c = ctl.create("slotine_li", {"Gamma": 0.0}, 2, DT, WithSL(Y_of, P))
    Y = c._Y_sl(np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    np.testing.assert_array_equal(Y, np.full((2, 5), 10.0))

    class BadSL(ctl.FunctionRegressorModel):
        def __init__(self, Y):
            super().__init__(Y_of, P)
            self.Y = Y

        def regressor_sl(self, qa, va, va_r, aa_r):
            return self.Y

    for Y, shape in ((np.zeros((2, 4)), r"\(2, 4\)"), (np.zeros((5, 2)), r"\(5, 2\)"), (np.full((2, 5), np.nan), r"\(2, 5\)")):
        c = ctl.create("slotine_li", {"Gamma": 0.0}, 2, DT, BadSL(Y))
        with pytest.raises(InputError, match=rf"^controller 'slotine_li': regressor_sl returned shape {shape} or "
                           r"non-finite values; expected finite \(2, 5\)$"):
            c._Y_sl(Q0, Q0, Q0, Q0)


class IntegerModel:
    """A RegressorModel of tau = (aa + 1) p per joint whose regressor and p0 are integers (a constant
    regressor written without a decimal point): the estimate and the products must still be floats."""

    p0 = [2, 3]

    def regressor(self, qa, va, aa):
        return np.diag(np.rint(aa).astype(int) + 1)


def test_integer_regressors_and_parameters_are_taken_as_floats():
    c = ctl.create("adaptive_computed_torque", dict(Kp=100.0, Kd=20.0, Psi=10.0, Gamma=0.5, accel="measured"), 2, DT,
                   IntegerModel())
    qa, va, aa = np.zeros(2), np.zeros(2), np.array([1.0, 0.0])
    ref = ctl.Reference(np.array([0.01, -0.02]), np.array([0.1, 0.0]), np.zeros(2))
    tau = c.compute(0.0, ctl.Measurement(qa, va, {"aa": aa}), ref)
    e, ed = ref.qa - qa, ref.va - va
    u = 20.0 * ed + 100.0 * e
    np.testing.assert_allclose(tau, (u + 1.0) * [2.0, 3.0], rtol=1e-14)  # M_hat = diag(p), N_hat = p
    W = np.diag(aa + 1.0)  # the regressor at the measured acceleration
    p_hat = np.array([2.0, 3.0]) + DT * 0.5 * W.T @ ((ed + 10.0 * e) / [2.0, 3.0])
    np.testing.assert_allclose(c.signals()["p_hat"], p_hat, rtol=1e-14)
    c = ctl.create("slotine_li", dict(Lambda=5.0, K_D=1.0, Gamma=0.5), 2, DT, IntegerModel())  # the polarisation
    c.compute(0.0, ctl.Measurement(qa, va), ref)
    assert c.signals()["p_hat"].dtype == float and not np.array_equal(c.signals()["p_hat"], [2.0, 3.0])
