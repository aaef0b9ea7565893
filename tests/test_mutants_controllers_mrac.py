"""parallel_dyn.controllers.mrac_adaptive_pd against its mutmut mutants (pyproject.toml [tool.mutmut]).

The law against a second formulation written here from its docstring: P solved by scipy's Lyapunov
solver for A_m = [[0, 1], [-wn^2, -2 zeta wn]] and -diag(q_e, q_ed) (per axis, different on each),
r = B' P x, the three gradient laws with leakage by forward Euler, the gains clipped to [0, K_max].
Closed loop: with the adaptation off the law is a fixed PD plus bias; the leakage alone decays a gain
offset by (1 - sigma dt)^k. Every refusal by its words and at its boundary. Equivalent mutants:
tools/equivalent_mutants.md."""
import numpy as np
import pytest
from scipy import linalg

from parallel_dyn import controllers as ctl
from parallel_dyn.errors import InputError

DT = 1e-3


def _P(wn, zeta, q_e, q_ed):
    A = np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]])
    return linalg.solve_continuous_lyapunov(A.T, -np.diag([q_e, q_ed]))


def _run(params, steps=60, seed=0):
    """The controller and the docstring's law side by side on random errors; returns both histories."""
    n = 2
    c = ctl.create("mrac_adaptive_pd", params, n, DT)
    b = lambda x: np.broadcast_to(np.asarray(x, float), (n,)).copy()  # noqa: E731
    wn, zeta, q_ed = b(params["wn"]), b(params["zeta"]), b(params.get("q_ed", 1.0))
    q_e = wn**2 if params.get("q_e") is None else b(params["q_e"])
    Ps = [_P(wn[i], zeta[i], q_e[i], q_ed[i]) for i in range(n)]
    Kp, Kd, d = b(params["Kp0"]), b(params["Kd0"]), b(params.get("d0", 0.0))
    al, be, de, sg = b(params["alpha"]), b(params["beta"]), b(params["delta"]), params.get("sigma", 0.0)
    Kp_max, Kd_max = b(params.get("Kp_max", np.inf)), b(params.get("Kd_max", np.inf))
    rng = np.random.default_rng(seed)
    got, want = [], []
    for k in range(steps):
        qa, va = rng.normal(scale=0.05, size=2), rng.normal(scale=0.5, size=2)
        ref = ctl.Reference(rng.normal(scale=0.05, size=2), rng.normal(scale=0.5, size=2), rng.normal(size=2))
        tau = c.compute(k * DT, ctl.Measurement(qa, va), ref)
        e, ed = ref.qa - qa, ref.va - va
        tau_r = Kp * e + Kd * ed + d
        r = np.array([Ps[i][0, 1] * e[i] + Ps[i][1, 1] * ed[i] for i in range(n)])  # B' P x
        d = d + DT * de * r
        Kp = np.clip(Kp + DT * (al * r * e - sg * (Kp - b(params["Kp0"]))), 0.0, Kp_max)
        Kd = np.clip(Kd + DT * (be * r * ed - sg * (Kd - b(params["Kd0"]))), 0.0, Kd_max)
        s = c.signals()
        got.append(np.concatenate([tau, s["Kp"], s["Kd"], s["d"], s["r"], s["e"]]))
        want.append(np.concatenate([tau_r, Kp, Kd, d, r, e]))
    return c, np.array(got), np.array(want), Ps


BASE = dict(wn=[15.0, 25.0], zeta=[0.8, 1.3], q_e=[2.0, 50.0], q_ed=[1.5, 0.5], Kp0=[80.0, 120.0],
            Kd0=[6.0, 9.0], d0=[0.5, -0.3], alpha=[3e5, 1e5], beta=[2e4, 5e4], delta=[2e3, 5e2], sigma=2.0)


def test_the_law_is_its_equations_with_per_axis_weights():
    c, got, want, Ps = _run(BASE)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13)
    for i in range(2):
        np.testing.assert_allclose([c.P11[i], c.P12[i], c.P22[i]], [Ps[i][0, 0], Ps[i][0, 1], Ps[i][1, 1]], rtol=1e-12)
    assert np.ptp(got[:, 2:4], axis=0).min() > 0.5  # the gains did adapt


def test_the_default_weight_gives_the_documented_weighted_error():
    """q_e = None is wn^2: r = (ed + zeta wn e) / (2 zeta wn) for q_ed = 1."""
    p = dict(BASE, q_e=None, q_ed=1.0)
    c, got, want, _ = _run(p)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13)
    wn, zeta = np.array(p["wn"]), np.array(p["zeta"])
    e, ed = c.signals()["e"], c.e  # the last sample's errors
    np.testing.assert_allclose(c.signals()["r"], (c.ed + zeta * wn * e) / (2 * zeta * wn), rtol=1e-12)
    assert ed is c.e


def test_the_gains_are_clipped_to_zero_and_to_their_bounds():
    p = dict(BASE, Kp0=[5.0, 100.0], Kd0=[0.5, 9.0], Kp_max=[1e3, 101.0], Kd_max=10.0, sigma=0.0,
             alpha=[3e7, 3e7], beta=[3e7, 3e7])
    c, got, want, _ = _run(p, steps=80)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13)
    Kp, Kd = got[:, 2:4], got[:, 4:6]
    assert Kp[:, 0].min() == 0.0 and Kp[:, 1].max() == 101.0  # both ends reached
    assert Kd.min() == 0.0 and Kd.max() == 10.0
    np.testing.assert_array_equal(c.Kp_max, [1e3, 101.0])
    np.testing.assert_array_equal(c.Kd_max, [10.0, 10.0])


def test_without_adaptation_it_is_a_fixed_pd_and_the_leakage_decays_a_gain_offset():
    p = dict(BASE, alpha=0.0, beta=0.0, delta=0.0, sigma=0.0)
    c, got, want, _ = _run(p)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13)
    np.testing.assert_array_equal(got[:, 2:8], np.tile([80.0, 120.0, 6.0, 9.0, 0.5, -0.3], (len(got), 1)))
    # leakage only: Kp - Kp0 decays by (1 - sigma dt) a sample from a raised gain
    c = ctl.create("mrac_adaptive_pd", dict(p, sigma=5.0), 2, DT)
    c.Kp[:] = [90.0, 130.0]
    c.Kd[:] = [7.0, 9.5]
    z = np.zeros(2)
    for k in range(100):
        c.compute(k * DT, ctl.Measurement(z, z), ctl.Reference(z, z, z))
    f = (1 - 5.0 * DT) ** 100
    np.testing.assert_allclose(c.signals()["Kp"] - [80.0, 120.0], np.array([10.0, 10.0]) * f, rtol=1e-12)
    np.testing.assert_allclose(c.signals()["Kd"] - [6.0, 9.0], np.array([1.0, 0.5]) * f, rtol=1e-12)
    c.reset()
    s = c.signals()
    np.testing.assert_array_equal(np.concatenate([s["Kp"], s["Kd"], s["d"], s["r"], s["e"]]),
                                  [80.0, 120.0, 6.0, 9.0, 0.5, -0.3, 0, 0, 0, 0])


def test_reset_reproduces_a_run():
    c = ctl.create("mrac_adaptive_pd", BASE, 2, DT)
    rng = np.random.default_rng(4)
    inputs = [(rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)) for _ in range(30)]

    def go():
        return np.array([c.compute(k * DT, ctl.Measurement(a, b), ctl.Reference(r, a, b))
                         for k, (a, b, r) in enumerate(inputs)])

    first = go()
    c.reset()
    np.testing.assert_array_equal(go(), first)


def _refused(params, match):
    with pytest.raises(InputError, match="^controller 'mrac_adaptive_pd': " + match):
        ctl.create("mrac_adaptive_pd", params, 2, DT)


def test_the_refusals_at_their_boundaries():
    _refused(dict(wn=0.0), r"wn \[rad/s\]: must be > 0, got \[0.0, 0.0\]$")
    _refused(dict(zeta=[1.0, 0.0]), r"zeta: must be > 0")
    _refused(dict(q_e=0.0), r"q_e: must be > 0")
    _refused(dict(q_ed=-1.0), r"q_ed: must be > 0")
    _refused(dict(Kp0=-1.0), r"Kp0: gains must be >= 0")
    _refused(dict(Kd0=[1.0, -1.0]), r"Kd0: gains must be >= 0")
    _refused(dict(d0=[1.0, 2.0, 3.0]), r"d0: expected a scalar or a vector of length 2")
    for name in ("alpha", "beta", "delta"):
        _refused({name: -1.0}, rf"{name}: gains must be >= 0, got \[-1.0, -1.0\]$")
    ctl.create("mrac_adaptive_pd", dict(Kp0=0.0, Kd0=0.0, d0=-5.0, alpha=0.0, beta=0.0, delta=0.0, sigma=0.0), 2, DT)
    _refused(dict(sigma="slow"), r"sigma: expected a number >= 0, got 'slow'$")
    _refused(dict(sigma=None), r"sigma: expected a number >= 0, got None$")
    _refused(dict(sigma=-0.1), r"sigma: must be a finite number >= 0, got -0.1$")
    _refused(dict(sigma=np.inf), r"sigma: must be a finite number >= 0, got inf$")
    for name in ("Kp_max", "Kd_max"):
        words = rf"{name}: expected a scalar or a length-2 vector of values > 0 \(inf allowed\)$"
        for bad in (0.0, [1e3, -1.0], [1e3, np.nan], [1e3, 1e3, 1e3], "big", np.ones((2, 2))):
            _refused({name: bad}, words)
    _refused(dict(Kp_max=[200.0, 99.0], Kp0=100.0), r"Kp_max: initial gain above its bound$")
    _refused(dict(Kd_max=9.9, Kd0=[1.0, 10.0]), r"Kd_max: initial gain above its bound$")
    c = ctl.create("mrac_adaptive_pd", dict(Kp_max=[100.0, np.inf], Kd_max=10.0, Kp0=100.0, Kd0=10.0), 2, DT)
    np.testing.assert_array_equal(c.Kp_max, [100.0, np.inf])
    c = ctl.create("mrac_adaptive_pd", dict(Kp_max=0.5, Kd_max=[1.0, 0.01], Kp0=0.5, Kd0=0.01), 2, DT)  # small bounds
    np.testing.assert_array_equal(c.Kd_max, [1.0, 0.01])
