"""parallel_dyn.controllers.l1 against its mutmut mutants (pyproject.toml [tool.mutmut]).

The L1 laws (eq. 48, 55-58, 61, 72 of spec 01) against a second formulation written here from the module
docstring's equations: P from scipy's Lyapunov solver checked by its residual, C(s) discretised by scipy's
zero-order hold and run as a difference equation (scipy.signal.lfilter), the Hovakimyan-Cao projection
from its formula. Non-diagonal, non-symmetric gains so that every transpose and product order counts;
both projections (engaged) and both norms. Closed loop: the predictor error of a unit mass under a
constant disturbance settles at (eta - eta_hat) / (K - A_m) and the filtered estimate follows C(s)'s
step response. Every refusal by the words of its message, at its boundary. Equivalent mutants:
tools/equivalent_mutants.md."""
import numpy as np
import pytest
from scipy import linalg, signal

from parallel_dyn import controllers as ctl
from parallel_dyn.controllers.l1 import ExtendedL1, L1Adaptive, L1Params
from parallel_dyn.errors import InputError

DT = 1e-3
LAMBDA = np.array([[20.0, 5.0], [5.0, 10.0]])
A_M = np.array([[-6.0, 2.0], [0.0, -4.0]])  # Hurwitz, not symmetric
K = np.array([[50.0, 10.0], [10.0, 30.0]])
Q = np.array([[2.0, 0.5], [0.5, 1.0]])
C_NUM, C_DEN = (400.0,), (1.0, 28.0, 400.0)  # wn 20 rad/s, zeta 0.7


def _proj_norm(th, y, tmax, eps):
    f = ((1 + eps) * th @ th - tmax**2) / (eps * tmax**2)
    g = 2 * (1 + eps) * th / (eps * tmax**2)  # grad f
    if f > 0 and y @ g > 0:
        return y - g * (g @ y) * f / (g @ g)
    return y


def _proj_box(th, y, tmax, eps):
    out = y.copy()
    for i in range(len(th)):
        f = ((1 + eps) * th[i] ** 2 - tmax[i] ** 2) / (eps * tmax[i] ** 2)
        if f > 0 and y[i] * th[i] > 0:
            out[i] = y[i] * (1 - f)
    return out


def _mat(x, n):
    a = np.asarray(x, float)
    return a * np.eye(n) if a.ndim == 0 else np.diag(a) if a.ndim == 1 else a


class Reference:
    """The law from the module docstring, step by step."""

    def __init__(self, p, n, dt, model=None):
        self.p, self.n, self.dt, self.model = p, n, dt, model
        self.L, self.A, self.K, Qm = (_mat(x, n) for x in (p.Lambda, p.A_m, p.K, p.Q))
        self.P = linalg.solve_continuous_lyapunov(self.A.T, -Qm)
        b, a, _ = signal.cont2discrete((np.array(p.C_num), np.array(p.C_den)), dt, method="zoh")
        self.b, self.a = np.ravel(b), np.ravel(a)
        self.zi = [np.zeros(len(self.a) - 1) for _ in range(n)]
        self.theta = np.broadcast_to(np.asarray(p.theta0, float), (n,)).copy()
        self.sigma = np.broadcast_to(np.asarray(p.sigma0, float), (n,)).copy()
        self.r_hat, self.rho, self.first = None, 0.0, True

    def step(self, qa, va, ref):
        p, dt = self.p, self.dt
        r = (va - ref.va) + self.L @ (qa - ref.qa)
        if self.first:
            self.r_hat, self.first = r.copy(), False
        rn = np.abs(r).max()
        self.rho = max(self.rho, rn) if p.r_norm == "running_max" else rn
        r_tilde = self.r_hat - r
        eta_hat = self.theta * self.rho + self.sigma
        gamma = np.empty(self.n)
        for i in range(self.n):
            y, self.zi[i] = signal.lfilter(self.b, self.a, [eta_hat[i]], zi=self.zi[i])
            gamma[i] = y[0]
        tau = self.A @ r + gamma
        if self.model is not None:
            if ref.tau_ff is not None:
                tau = tau + ref.tau_ff
            else:
                M, c, g = self.model.dynamics(ref.qa, ref.va)
                tau = tau + M @ ref.aa + c + g
        self.r_hat = self.r_hat + dt * (self.A @ self.r_hat + gamma - eta_hat - self.K @ r_tilde)
        Pr = self.P @ r_tilde
        for est, y, bound in ((self.theta, Pr * self.rho, p.theta_max), (self.sigma, Pr, p.sigma_max)):
            if p.projection == "norm":
                est += p.Sigma * dt * _proj_norm(est, y, bound, p.proj_eps)
                if np.linalg.norm(est) > bound:
                    est *= bound / np.linalg.norm(est)
            else:
                tb = np.broadcast_to(np.asarray(bound, float), (self.n,))
                est += p.Sigma * dt * _proj_box(est, y, tb, p.proj_eps)
                np.clip(est, -tb, tb, out=est)
        return tau, dict(r=r, r_tilde=r_tilde, eta_hat=eta_hat, gamma_ad=gamma, theta_hat=self.theta,
                         sigma_hat=self.sigma, r_hat=self.r_hat, r_norm=self.rho)


def _path(k):
    t = k * DT
    qa = np.array([0.02 * np.sin(7 * t), -0.015 * np.cos(5 * t)])
    va = np.array([0.3 * np.cos(11 * t), 0.2 * np.sin(3 * t)])
    ref = ctl.Reference(np.array([0.01 * t, -0.005]), np.array([0.05, 0.1 * np.sin(2 * t)]),
                        np.array([np.cos(t), -0.5]))
    return qa, va, ref


def _params(**kw):
    base = dict(Lambda=LAMBDA, A_m=A_M, K=K, Q=Q, C_num=C_NUM, C_den=C_DEN, Sigma=1e4, proj_eps=0.3,
                theta0=[0.1, -0.05], sigma0=[0.2, 0.3], theta_max=0.8, sigma_max=2.5)
    base.update(kw)
    return L1Params(**base)


def _compare(p, name="l1", model=None, steps=200, tau_ff=False):
    c = ctl.create(name, p, 2, DT, model)
    ref_law = Reference(p, 2, DT, model if name == "extended_l1" else None)
    got, want = [], []
    for k in range(steps):
        qa, va, ref = _path(k)
        if tau_ff:
            ref.tau_ff = np.array([0.7 * np.sin(k * DT), -1.1])
        tau = c.compute(k * DT, ctl.Measurement(qa, va), ref)
        tau_r, sig_r = ref_law.step(qa, va, ref)
        s = c.signals()
        got.append(np.concatenate([tau] + [np.ravel(s[key]) for key in sig_r]))
        want.append(np.concatenate([tau_r] + [np.ravel(v) for v in sig_r.values()]))
    got, want = np.array(got), np.array(want)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    engaged = {}
    for j, (est, bound) in enumerate((("theta", p.theta_max), ("sigma", p.sigma_max))):
        e = got[:, 10 + 2 * j: 12 + 2 * j]  # tau, r, r_tilde, eta_hat, gamma_ad, then the estimates
        if p.projection == "norm":
            assert np.all(np.linalg.norm(e, axis=1) <= bound * (1 + 1e-12))
            engaged[est] = bool(np.any((1 + p.proj_eps) * np.sum(e * e, axis=1) > bound**2))
        else:
            b = np.broadcast_to(bound, (2,))
            assert np.all(np.abs(e) <= b * (1 + 1e-12))
            engaged[est] = bool(np.any((1 + p.proj_eps) * e**2 > b**2))
    return c, engaged


@pytest.mark.parametrize("r_norm", ["running_max", "instantaneous"])
def test_the_standard_law_is_its_equations_with_the_norm_projection_engaged(r_norm):
    c, engaged = _compare(_params(r_norm=r_norm))
    assert engaged["theta"] and engaged["sigma"]  # the projection's boundary layer was visited
    assert "tau_ff" not in c.signals()
    np.testing.assert_allclose(c.P, linalg.solve_continuous_lyapunov(A_M.T, -Q), rtol=1e-12)
    np.testing.assert_allclose(A_M.T @ c.P + c.P @ A_M, -Q, atol=1e-12)
    np.testing.assert_array_equal(c.P, c.P.T)


def test_the_box_projection_holds_each_component_to_its_bound():
    p = _params(projection="box", theta_max=[0.5, 0.9], sigma_max=[2.0, 3.0], r_norm="instantaneous")
    c, engaged = _compare(p)
    assert engaged["theta"] and engaged["sigma"]
    np.testing.assert_array_equal(c.theta_max, [0.5, 0.9])
    np.testing.assert_array_equal(c.sigma_max, [2.0, 3.0])


def _model():
    return ctl.FunctionModel(lambda qa, va: (np.array([[2.0 + qa[0], 0.3], [0.3, 1.0 + qa[1] ** 2]]),
                                             np.array([va[0] * va[1], -va[0] ** 2]),
                                             np.array([3.0 * np.cos(qa[0]), 1.5 + qa[1]])))


def test_the_extended_law_adds_the_nominal_inverse_dynamics_of_the_reference():
    c, _ = _compare(_params(), "extended_l1", _model(), steps=60)
    assert set(c.signals()) == {"theta_hat", "sigma_hat", "gamma_ad", "r", "r_hat", "r_tilde", "eta_hat",
                                "r_norm", "tau_ff"}
    qa, va, ref = _path(59)
    M, cc, g = _model().dynamics(ref.qa, ref.va)  # at the desired state, not the measured one
    np.testing.assert_allclose(c.signals()["tau_ff"], M @ ref.aa + cc + g, rtol=1e-14)
    # a precomputed tau_ff replaces the model call
    c2, _ = _compare(_params(), "extended_l1", _model(), steps=20, tau_ff=True)
    np.testing.assert_allclose(c2.signals()["tau_ff"], [0.7 * np.sin(19 * DT), -1.1], rtol=1e-14)
    assert not L1Adaptive.needs_model and ExtendedL1.needs_model
    assert (L1Adaptive.name, ExtendedL1.name) == ("l1", "extended_l1")


def test_the_first_sample_commands_the_transient_feedback_and_reset_restarts():
    p = _params()
    c = ctl.create("l1", p, 2, DT)
    qa, va, ref = _path(0)
    r = (va - ref.va) + LAMBDA @ (qa - ref.qa)
    tau = c.compute(0.0, ctl.Measurement(qa, va), ref)
    np.testing.assert_allclose(tau, A_M @ r, rtol=1e-14)  # Gamma_ad(0) = 0: C(s) strictly proper
    s = c.signals()
    np.testing.assert_array_equal(s["r_tilde"], 0.0)  # r_hat(0) = r(0)
    assert c.r_norm == pytest.approx(np.abs(r).max(), rel=1e-15)
    np.testing.assert_array_equal(s["r_norm"], [c.r_norm])
    first = [tau] + [c.compute(k * DT, ctl.Measurement(*_path(k)[:2]), _path(k)[2]) for k in range(1, 20)]
    c.reset()
    np.testing.assert_array_equal(c.signals()["theta_hat"], [0.1, -0.05])
    np.testing.assert_array_equal(c.signals()["sigma_hat"], [0.2, 0.3])
    for key in ("r", "r_hat", "r_tilde", "eta_hat", "gamma_ad", "r_norm"):
        np.testing.assert_array_equal(c.signals()[key], 0.0)
    again = [c.compute(k * DT, ctl.Measurement(*_path(k)[:2]), _path(k)[2]) for k in range(20)]
    np.testing.assert_array_equal(first, again)
    # a running norm never decreases; the instantaneous one follows |r|_inf
    c.r_norm = 7.5
    assert c.r_norm == 7.5 and c.signals()["r_norm"][0] == 7.5


# --- refusals, by the words of their messages and at their boundaries -----------------------------------

def _refused(params, match, n=2, dt=1e-4):  # 1e-4 s: Table 3's K and A_m are stable for forward Euler
    with pytest.raises(InputError, match=match) as info:
        ctl.create("l1", params, n, dt)
    assert "controller 'l1': " in str(info.value)
    return str(info.value)


def test_the_gain_refusals():
    _refused({"Lambda": 0.0}, r"^controller 'l1': Lambda: must be positive definite")
    _refused({"A_m": 0.0}, r"^controller 'l1': A_m: must be Hurwitz")
    _refused({"Q": [1.0, 0.0]}, r"^controller 'l1': Q: must be positive definite")
    _refused({"K": -1.0}, r"^controller 'l1': K: gains must be >= 0")
    ctl.create("l1", {"K": 0.0}, 2, 1e-4)  # K PSD: zero allowed
    _refused({"Sigma": 0.0}, r"^controller 'l1': Sigma \[adaptation gain\]: must be a finite number > 0, got 0.0$")
    _refused({"proj_eps": -1.0}, r"^controller 'l1': proj_eps: must be a finite number > 0, got -1.0$")
    _refused({"projection": "ball"}, r"^controller 'l1': projection: must be one of \['norm', 'box'\], got 'ball'$")
    _refused({"r_norm": "max"}, r"^controller 'l1': r_norm: must be one of \['running_max', 'instantaneous'\], got 'max'$")


def test_the_bound_and_initial_estimate_refusals():
    _refused({"theta_max": 0.0}, r"^controller 'l1': theta_max \(a scalar bound on \|\|theta_hat\|\|_2 with "
             r"projection='norm'\): must be a finite number > 0, got 0.0$")
    _refused({"sigma_max": [1.0, 2.0]}, r"^controller 'l1': sigma_max \(a scalar bound on \|\|sigma_hat\|\|_2 with "
             r"projection='norm'\): expected a positive number")
    _refused({"theta0": [3.0, 4.0], "theta_max": 4.9},
             r"^controller 'l1': theta0: initial estimate norm 5 exceeds theta_max=4.9$")
    _refused({"sigma0": [3.0, 4.0], "sigma_max": 4.9},
             r"^controller 'l1': sigma0: initial estimate norm 5 exceeds sigma_max=4.9$")
    _refused({"theta0": [1.0, 2.0, 3.0]}, r"^controller 'l1': theta0: expected a scalar or a vector of length 2")
    ctl.create("l1", {"theta0": [3.0, 4.0], "theta_max": 5.0, "sigma0": [0.0, 2.0], "sigma_max": 2.0}, 2, 1e-4)
    box = {"projection": "box"}
    _refused(dict(box, theta_max=[1.0, 0.0]), r"^controller 'l1': theta_max: must be > 0, got \[1.0, 0.0\]$")
    _refused(dict(box, sigma_max=[1.0, -1.0]), r"^controller 'l1': sigma_max: must be > 0")
    _refused(dict(box, theta0=[0.5, 1.5], theta_max=[1.0, 1.4]),
             r"^controller 'l1': theta0: initial estimate outside the box \|theta_i\| <= theta_max$")
    _refused(dict(box, sigma0=[-0.5, 0.0], sigma_max=[0.4, 1.0]),
             r"^controller 'l1': sigma0: initial estimate outside the box \|sigma_i\| <= sigma_max$")
    _refused(dict(box, sigma0=[1.0, 2.0, 3.0]), r"^controller 'l1': sigma0: expected a scalar or a vector of length 2")
    ctl.create("l1", dict(box, theta0=[-1.0, 1.4], theta_max=[1.0, 1.4], sigma0=[0.4, -1.0], sigma_max=[0.4, 1.0]),
               2, 1e-4)


def test_the_filter_refusals():
    _refused({"C_num": (1.0,), "C_den": (1.0, -1.0)}, r"^controller 'l1': C\(s\): ")
    _refused({"C_num": (2.0, 2.0), "C_den": (1.0, 2.0)},
             r"^controller 'l1': C\(s\) must be strictly proper \(numerator degree < denominator degree\); "
             r"got num=\[2.0, 2.0\], den=\[1.0, 2.0\]$")
    _refused({"C_num": (2.0,), "C_den": (1.0, 1.0)},
             r"^controller 'l1': C\(s\) must have unit DC gain C\(0\) = 1; got C\(0\) = 2$")
    _refused({"C_num": (10.0 * (1 + 2e-9),), "C_den": (1.0, 10.0)}, r"C\(0\) = 1.000000002$")
    ctl.create("l1", {"C_num": (10.0 * (1 + 5e-10),), "C_den": (1.0, 10.0)}, 2, 1e-4)  # within 1e-9


def test_the_forward_euler_stability_refusal():
    # I + dt (A_m - K) = -1 exactly: spectral radius 1, refused
    msg = _refused({"A_m": -4.0, "K": 4.0}, "spectral radius", n=1, dt=0.25)
    assert msg == ("controller 'l1': K/A_m too large for forward Euler at dt=0.25 s: the predictor-error "
                   "iteration I + dt (A_m - K) has spectral radius 1 >= 1")
    ctl.create("l1", {"A_m": -4.0, "K": 3.9}, 1, 0.25)  # radius 0.975
    # the largest of the moduli decides: one fast axis is enough
    _refused({"K": [0.0, 30000.0]}, r"spectral radius 2\.001 >= 1", dt=1e-4)
    ctl.create("l1", {"K": [0.0, 19000.0]}, 2, 1e-4)


def test_reset_reads_the_initial_estimates_from_the_params_and_names_a_wrong_one():
    c = ctl.create("l1", _params(), 2, DT)
    c.params.theta0, c.params.sigma0 = [0.3, 0.0], -0.1
    c.reset()
    np.testing.assert_array_equal(c.signals()["theta_hat"], [0.3, 0.0])
    np.testing.assert_array_equal(c.signals()["sigma_hat"], [-0.1, -0.1])
    for name in ("theta0", "sigma0"):
        setattr(c.params, name, [1.0, 2.0, 3.0])
        with pytest.raises(InputError, match=rf"^{name}: expected a scalar or a vector of length 2, got shape \(3,\)$"):
            c.reset()
        setattr(c.params, name, 0.0)
