"""parallel_dyn.controllers.extended_ctc against its mutmut mutants (pyproject.toml [tool.mutmut]).

`ctc_gains` against the second-order step response it designs (the overshoot and the peak time read
off the closed-form response of e'' + Kv e' + Kp e = 0); the law tau = D (qdd_c,d + Kv ed + Kp e) + C qd_c
+ G (eq 66) on a small control-coordinate model written here (two actuated joints, one sensed passive
angle, full non-diagonal gains), the DKP warm start (the last estimate advanced by its velocity), the
signals; every refusal by its words. Equivalent mutants: tools/equivalent_mutants.md."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from parallel_dyn import controllers as ctl
from parallel_dyn.controllers.extended_ctc import CTCGains, ExtendedCTCParams, ctc_gains
from parallel_dyn.errors import InputError

DT = 2e-3


def _step(g, t):
    """Unit step response of wn^2 / (s^2 + Kv s + Kp) from the gains alone."""
    wn = math.sqrt(g.Kp)
    z = g.Kv / (2 * wn)
    wd = wn * math.sqrt(1 - z * z)
    return 1 - math.exp(-z * wn * t) * (math.cos(wd * t) + z / math.sqrt(1 - z * z) * math.sin(wd * t))


@pytest.mark.parametrize("mp,tp", [(0.05, 0.05), (0.2, 0.5), (0.01, 2.0)])
def test_the_gains_give_the_overshoot_at_the_peak_time(mp, tp):
    g = ctc_gains(mp, tp)
    assert isinstance(g, CTCGains)
    assert _step(g, tp) == pytest.approx(1 + mp, rel=1e-12)
    h = 1e-6 * tp  # the peak: zero slope there, lower on both sides
    assert _step(g, tp - h) < _step(g, tp) > _step(g, tp + h)
    ts = np.linspace(0, 3 * tp, 3001)
    assert max(_step(g, t) for t in ts) == pytest.approx(1 + mp, rel=1e-9)
    assert (g.Kp, g.Kv) == pytest.approx((g.wn**2, 2 * g.zeta * g.wn), rel=1e-15)
    assert g.zeta == pytest.approx(-math.log(mp) / math.sqrt(math.pi**2 + math.log(mp) ** 2), rel=1e-15)
    assert ctc_gains() == ctc_gains(0.05, 0.05)
    p = ExtendedCTCParams()
    assert (p.config, p.Kp, p.Kv) == ("1", ctc_gains().Kp, ctc_gains().Kv)


def test_the_gain_refusals():
    for mp, tp in (("five", 0.05), (0.05, None), ([0.05], 0.05)):
        with pytest.raises(InputError, match=rf"^ctc_gains: overshoot and peak_time must be numbers, got "
                           rf"{re_escape(repr(mp))}, {re_escape(repr(tp))}$"):
            ctc_gains(mp, tp)
    for mp in (0.0, 1.0, -0.1, float("nan")):
        with pytest.raises(InputError, match=rf"^ctc_gains: overshoot must be a fraction in \(0, 1\), got {mp!r}$"):
            ctc_gains(mp, 0.05)
    for tp in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(InputError, match=rf"^ctc_gains: peak_time must be > 0 s, got {tp!r}$"):
            ctc_gains(0.05, tp)
    ctc_gains(0.999, 1e-6)


def re_escape(s):
    import re
    return re.escape(s)


# --- the law on a small control-coordinate model ---------------------------------------------------------

def _wrap_last(e):
    e = np.array(e, float)
    e[-1] = (e[-1] + np.pi) % (2 * np.pi) - np.pi  # the passive angle wraps, the actuated coordinates do not
    return e


class SmallModel:
    """Two actuated coordinates and one sensed passive angle (n_c = 3); D (2, 3), c, g depend on the
    measured state; the pose estimate x moves with q_c so that the warm start can be followed."""

    def __init__(self, n_s=1):
        self.cc = SimpleNamespace(name="A", n_c=2 + n_s, n_s=n_s, names=("qa1", "qa2", "phi")[:2 + n_s],
                                  wrap=_wrap_last if n_s else (lambda e: np.array(e, float)))
        self.x0s = []

    def configuration(self, name):
        if name not in ("A", 7):
            raise KeyError(name)
        return self.cc

    def dynamics(self, qa, va):
        return np.eye(2), np.zeros(2), np.zeros(2)

    def reference(self, cc, x, xd, xdd):
        n = cc.n_c
        return np.array(x[:n]) + 0.1, np.array(xd[:n]) * 2.0, np.array(xdd[:n]) - 1.0

    def evaluate(self, cc, qc, qdc, x0=None):
        self.x0s.append(np.array(x0, float))
        n = cc.n_c
        D = np.arange(1.0, 2 * n + 1).reshape(2, n) + np.outer([1.0, -1.0], qc)
        x = np.concatenate([qc, np.zeros(6 - n)]) + 0.01
        return SimpleNamespace(D=D, c=np.array([qdc[0] * qdc[-1], qc[1]]), g=np.array([3.0, -2.0 + qc[0]]),
                               x=x, xd=np.concatenate([qdc, np.zeros(6 - n)]), residual=np.array([3e-9, -4e-9, 0.0]))


KP = np.array([[400.0, 20.0, 0.0], [20.0, 300.0, 10.0], [0.0, 10.0, 200.0]])
KV = np.array([[40.0, 2.0, 1.0], [2.0, 30.0, 0.0], [1.0, 0.0, 20.0]])


def _ref(k):
    t = k * DT
    x = np.array([0.1 * t, -0.2, np.pi - 0.05, 0.0, 0.0, 0.0])
    return ctl.Reference(np.zeros(2), np.zeros(2), np.zeros(2), x, np.full(6, 0.3 - t), np.full(6, 2.0 * t))


def test_the_law_is_eq_66_with_the_wrapped_error_and_a_warm_started_dkp():
    model = SmallModel()
    c = ctl.create("extended_ctc", {"config": "A", "Kp": KP, "Kv": KV}, 2, DT, model)
    rng = np.random.default_rng(0)
    x_hat = xd_hat = None
    for k in range(4):
        qa, va = rng.normal(scale=0.1, size=2), rng.normal(size=2)
        qs, vs = np.array([-np.pi + 0.05 + 0.01 * k]), np.array([0.5 * k])
        ref = _ref(k)
        tau = c.compute(k * DT, ctl.Measurement(qa, va, {"qs": qs, "vs": vs}), ref)
        qc, vc = np.concatenate([qa, qs]), np.concatenate([va, vs])
        qcd, vcd, acd = model.reference(model.cc, ref.x, ref.xd, ref.xdd)
        e = qcd - qc
        e[2] -= 2 * np.pi  # pi - 0.05 + 0.1 against -pi + 0.05: the short way
        assert abs(e[2]) < 0.2
        m = model.evaluate(model.cc, qc, vc, x0=np.zeros(6))
        model.x0s.pop()
        np.testing.assert_allclose(tau, m.D @ (acd + KV @ (vcd - vc) + KP @ e) + m.c + m.g, rtol=1e-12)
        x0 = ref.x if k == 0 else x_hat + DT * xd_hat
        np.testing.assert_allclose(model.x0s[-1], x0, rtol=1e-15)
        x_hat, xd_hat = m.x, m.xd
        s = c.signals()
        np.testing.assert_allclose(s["e_qc"], e, rtol=1e-12)
        np.testing.assert_array_equal(s["x_hat"], m.x)
        assert s["dkp_residual"] == pytest.approx(5e-9, rel=1e-12)
    c.reset()
    s = c.signals()
    assert np.isnan(s["x_hat"]).all() and s["dkp_residual"] == 0.0 and np.all(s["e_qc"] == 0.0)
    c.compute(0.0, ctl.Measurement(qa, va, {"qs": qs, "vs": vs}), _ref(9))
    np.testing.assert_array_equal(model.x0s[-1], _ref(9).x)  # after a reset: the reference pose again


def test_without_sensed_joints_it_is_classical_computed_torque_and_an_int_config_is_a_name():
    model = SmallModel(n_s=0)
    c = ctl.create("extended_ctc", {"config": 7, "Kp": 100.0, "Kv": [20.0, 10.0]}, 2, DT, model)
    qa, va = np.array([0.01, -0.02]), np.array([0.3, 0.1])
    tau = c.compute(0.0, ctl.Measurement(qa, va), _ref(2))  # no extra: none needed
    qcd, vcd, acd = model.reference(model.cc, _ref(2).x, _ref(2).xd, _ref(2).xdd)
    m = model.evaluate(model.cc, qa, va)
    np.testing.assert_allclose(tau, m.D @ (acd + np.array([20.0, 10.0]) * (vcd - va) + 100.0 * (qcd - qa)) + m.c + m.g,
                               rtol=1e-12)


def test_the_refusals():
    model = SmallModel()
    name = "controller 'extended_ctc'"
    with pytest.raises(InputError, match=rf"^{name}: config must be a configuration name, got 1.5$"):
        ctl.create("extended_ctc", {"config": 1.5}, 2, DT, model)
    with pytest.raises(InputError, match=rf"^{name} needs a ControlCoordinateModel \(configuration, reference, "
                       r"evaluate\), got FunctionModel$"):
        ctl.create("extended_ctc", None, 2, DT, ctl.FunctionModel(lambda q, v: (np.eye(2), q, q)))
    with pytest.raises(InputError, match=rf"^{name}: configuration A has 2 actuated coordinates, got n_act = 3$"):
        ctl.create("extended_ctc", {"config": "A"}, 3, DT, model)
    with pytest.raises(InputError, match=r"^Kv: expected a scalar, a vector of length 3 or an \(3, 3\) matrix, "
                       r"got shape \(2,\)$"):
        ctl.create("extended_ctc", {"config": "A", "Kv": [1.0, 2.0]}, 2, DT, model)
    with pytest.raises(InputError, match=r"^Kp: expected a scalar, a vector of length 3 or an \(3, 3\) matrix, "
                       r"got shape \(2, 2\)$"):
        ctl.create("extended_ctc", {"config": "A", "Kp": np.eye(2)}, 2, DT, model)
    c = ctl.create("extended_ctc", {"config": "A"}, 2, DT, model)
    z = np.zeros(2)
    for missing in ("x", "xd", "xdd"):
        ref = _ref(0)
        setattr(ref, missing, None)
        with pytest.raises(InputError, match=rf"^{name} needs a task-space reference \(ref.x, ref.xd, ref.xdd\)$"):
            c.compute(0.0, ctl.Measurement(z, z, {"qs": [0.0], "vs": [0.0]}), ref)
    for extra, key in (({"vs": [0.0]}, "qs"), ({"qs": [0.0]}, "vs"), ({"qs": [0.0], "vs": [object()]}, "vs")):
        with pytest.raises(InputError, match=rf"^{name} \(config A\) needs meas.extra\['{key}'\]: the 1 sensed passive "
                           r"joints \['phi'\]$"):
            c.compute(0.0, ctl.Measurement(z, z, extra), _ref(0))
    for extra, key, got in (({"qs": [0.0, 1.0], "vs": [0.0]}, "qs", r"\[0.0, 1.0\]"),
                            ({"qs": [0.0], "vs": [np.inf]}, "vs", r"\[inf\]")):
        with pytest.raises(InputError, match=rf"^{name}: meas.extra\['{key}'\] must be 1 finite values \(\['phi'\]\), "
                           rf"got {got}$"):
            c.compute(0.0, ctl.Measurement(z, z, extra), _ref(0))
