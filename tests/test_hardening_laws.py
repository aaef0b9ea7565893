"""Control laws and friction, in Python and compiled (issue 11): the L1 projection held at its bound by
both forms of the law, and behaviour (not only equality) checked on both engines."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, dynamics as D, kinematics as K, native, simulation as S
from parallel_dyn.controllers import Measurement, Reference
from parallel_dyn.native import laws

DT = 1e-4


def _python_step(c):
    return lambda t, qa, va, ref: c.compute(t, Measurement(qa, va), ref)


def _compiled_step(c):
    law = laws.compiled_law(c)

    def step(t, qa, va, ref):
        law.step(qa, va, ref.qa, ref.va, None)
        return c.output
    return step


@pytest.mark.parametrize("form", ["python", "compiled"])
@pytest.mark.parametrize("projection", ["norm", "box"])
def test_l1_estimates_stay_inside_their_bounds_at_every_period(form, projection):
    """Measurements that jump by up to 0.5 rad and 50 rad/s drive the adaptation (Sigma dt = 100, Table
    3) hard outwards: the estimates reach their bounds and never step past them, in either form."""
    n = 4
    theta_max = 2.0 if projection == "norm" else np.array([2.0, 1.0, 0.5, 3.0])
    sigma_max = 1.5 if projection == "norm" else np.array([1.5, 0.2, 1.0, 0.7])
    c = ctl.create("l1", {"projection": projection, "theta_max": theta_max, "sigma_max": sigma_max}, n, DT)
    c.reset()
    step = (_python_step if form == "python" else _compiled_step)(c)
    z = np.zeros(n)
    ref = Reference(z, z, z)
    rng = np.random.default_rng(5)
    size = (lambda a: np.linalg.norm(a)) if projection == "norm" else (lambda a: np.abs(a))  # noqa: E731
    peak = {"theta": 0.0, "sigma": 0.0}
    for k in range(400):
        qa, va = rng.uniform(-0.5, 0.5, n), rng.uniform(-50.0, 50.0, n)
        step(k * DT, qa, va, ref)
        for name, est, bound in (("theta", c.theta_hat, theta_max), ("sigma", c.sigma_hat, sigma_max)):
            ratio = np.max(size(est) / bound)
            assert ratio <= 1.0 + 1e-12, f"period {k}: ||{name}_hat|| / bound = {ratio!r}"
            peak[name] = max(peak[name], ratio)
    assert min(peak.values()) > 0.999, peak  # the bounds were reached: the test steps at them


# --- behaviour on both engines: the Python loop (Python laws, Python plant step) and the compiled one -----
ENGINES = ["python", "auto"]  # auto: the whole compiled loop for these laws (metadata "native-loop")


def _hold(r, duration):
    from types import SimpleNamespace
    qa, q = K.inverse_kinematics(r, r.create_data(), [1.95])
    n = int(round(duration / DT))
    z = np.zeros((n, r.n_act))
    return SimpleNamespace(t=np.arange(n) * DT, qa=np.tile(qa, (n, 1)), va=z, aa=z.copy(), q=np.tile(q, (n, 1)))


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")


@pytest.mark.parametrize("engine", ENGINES)
def test_free_swing_energy_balance_with_and_without_friction(fourbar, engine):
    """Zero torque from rest at 1.95 rad: without friction the mechanical energy is kept (semi-implicit
    Euler: 3.6e-3 J at most); with viscous + Coulomb friction on every joint the energy lost (0.73 J) is
    the friction work, integrated from the logged velocities with the formula written out here
    (Fv v + Fc tanh(v / v_s), spec 02 eq 68 form): 1.4e-3 relative measured."""
    r = fourbar
    # Coulomb-dominated, smoothed over 3 rad/s: tanh and sign differ by 7 % of the work
    fv, fc, vs = np.full(3, 0.01), np.array([0.1, 0.08, 0.08]), 3.0
    fr = S.Friction(fv.copy(), fc.copy(), vs)
    ref = _hold(r, 0.4)
    rd = r.create_data()
    for friction in (None, fr):
        zero = ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, DT)
        log = S.simulate(r, zero, ref, S.SimulationOptions(dt_control=DT, friction=friction, engine=engine,
                                                           plant="closed-chain"))  # (the generic plant's own
        assert log.metadata["engine"] == {"python": "python"}.get(engine, "native-loop")  # test_generic_plant)
        E = np.array([D.mechanical_energy(r, rd, q, v) for q, v in zip(log["q"], log["v"])])
        assert np.abs(log["v"]).max() > 5.0  # it swung
        if friction is None:
            assert np.abs(E - E[0]).max() < 5e-3  # 3.6e-3 J measured
        else:
            power = np.einsum("ij,ij->i", log["v"], fv * log["v"] + fc * np.tanh(log["v"] / vs))
            work = np.sum(0.5 * (power[1:] + power[:-1])) * DT
            assert work > 0.5
            assert abs((E[0] - E[-1]) - work) < 5e-3 * work  # 1.4e-3 measured


@pytest.mark.parametrize("engine", ENGINES)
def test_l1_rejects_a_payload_that_pd_does_not(fourbar, engine):
    """The rocker carries an unmodelled 0.5 kg at its tip from t = 0 while the crank follows
    0.3 + 0.5 sin(pi t) rad: after the 0.1 s start-up the L1 law's tracking RMS is below a tenth of PD's
    (measured 0.04x), on both engines."""
    from types import SimpleNamespace
    r = fourbar
    t = np.arange(3000) * DT
    w = np.pi
    ref = SimpleNamespace(t=t, qa=(0.3 + 0.5 * np.sin(w * t))[:, None], va=(0.5 * w * np.cos(w * t))[:, None],
                          aa=(-0.5 * w * w * np.sin(w * t))[:, None])
    payload = S.Payload(0.0, 0.5, com=np.array([0.8, 0.0, 0.0]))
    rms = {}
    for name, params in (("pd", {"Kp": 400.0, "Kd": 4.0}), ("l1", {})):
        c = ctl.create(name, params, 1, DT)
        log = S.simulate(r, c, ref, S.SimulationOptions(dt_control=DT, engine=engine, payload=payload))
        assert log.metadata["engine"] == {"python": "python"}.get(engine, "native-loop")
        rms[name] = float(np.sqrt(np.mean((log["qa"] - log["qa_ref"])[1000:] ** 2)))
    assert rms["l1"] < 0.1 * rms["pd"], rms
