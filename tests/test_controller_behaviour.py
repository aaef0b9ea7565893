"""Behaviour of every registered controller in closed loop with the simulator (issue 27, item 1):
each test compares a run with something computed independently of the law's code (a closed-form
error response, a Lyapunov identity, the plant's physics), so that a dropped term or a flipped sign
in a law, or in the simulator's sensors, payload or task wrench, fails it.

Plant: the four-bar (one actuator, task = rocker angle phi), the simplest registered closed chain,
on both engines ("python": the closed-chain plant; "auto": the compiled reduced plant). The laws get
the exact nominal model (`nominal.ClosedChainModel` of a second copy of the robot), so the designed
error dynamics hold up to the zero-order hold (relative deviation ~ wn dt / 2).
Error convention of the laws (spec 01 §14): e = desired - actual.
"""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from scipy import linalg

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, dynamics as D, kinematics as K, regressor as R
from parallel_dyn import simulation as S, trajectories as T
from parallel_dyn.controllers.extended_ctc import ExtendedCTCParams, ctc_gains
from parallel_dyn.nominal import ClosedChainModel

ENGINES = ["python", "auto"]
PHI0 = 1.95  # rocker angle of the runs [rad] (the registry's fourbar workspace centre)


@pytest.fixture(scope="module")
def fourbar():
    r = pd.load("fourbar")
    rd = r.create_data()
    qa0, q0 = K.inverse_kinematics(r, rd, [PHI0])
    return SimpleNamespace(r=r, rd=rd, qa0=qa0, q0=q0, model=ClosedChainModel(pd.load("fourbar")))


def joint_sine(qa0, amp, omega, duration, dt):
    """qa = qa0 + amp sin(omega t) on the crank [rad], sampled at dt [s]."""
    t = np.arange(int(round(duration / dt))) * dt
    s, c = np.sin(omega * t)[:, None], np.cos(omega * t)[:, None]
    return SimpleNamespace(t=t, qa=qa0 + amp * s, va=amp * omega * c, aa=-amp * omega ** 2 * s)


def task_sine(fb, amp, omega, duration, dt):
    """The rocker angle phi = PHI0 + amp sin(omega t) and its actuated reference (IK)."""
    traj = T.sinusoid([PHI0], [amp], [omega])
    return T.sample_actuated(fb.r, fb.r.create_data(), traj, np.arange(int(round(duration / dt))) * dt,
                             q_guess=fb.q0)


def start_off(fb, ref, dqa, dva=0.0):
    """(q0, v0): the plant dqa [rad] and dva [rad/s] off the reference's first sample."""
    q0 = K.complete_configuration(fb.r, fb.rd, ref.qa[0] + dqa, q_guess=fb.q0)
    return q0, K.velocity_map(fb.r, fb.rd, q0) @ (ref.va[0] + dva)


def second_order(t, wn, zeta):
    """Free response of e'' + 2 zeta wn e' + wn^2 e = 0 from e(0) = 1, e'(0) = 0 (zeta < 1)."""
    wd = wn * np.sqrt(1 - zeta ** 2)
    return np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def run(fb, name, params, ref, dt, engine, q0=None, v0=None, model=None, **options):
    c = ctl.create(name, params, 1, dt, fb.model if model is None else model)
    return S.simulate(fb.r, c, ref, S.SimulationOptions(dt_control=dt, engine=engine, **options), q0=q0, v0=v0)


# --- computed torque: the designed second-order error response ------------------------------------------

@pytest.mark.parametrize("engine", ENGINES)
def test_computed_torque_error_follows_the_designed_second_order_response(fourbar, engine):
    """Moving reference (2.5 rad/s peak), start 0.02 rad off: e(t) = e(0) s(t) with the designed wn, zeta
    within 2 % of e(0) (measured 0.65 %: the hold); without the Coriolis term 10.6 %."""
    dt, wn, zeta = 2.5e-4, 20.0, 0.7
    ref = joint_sine(fourbar.qa0, 0.4, 2 * np.pi, 0.3, dt)
    q0, v0 = start_off(fourbar, ref, 0.02)
    log = run(fourbar, "computed_torque", {"Kp": wn ** 2, "Kd": 2 * zeta * wn}, ref, dt, engine, q0, v0)
    e = (log["qa_ref"] - log["qa"])[:, 0]
    dev = np.abs(e - e[0] * second_order(log.t, wn, zeta)).max() / abs(e[0])
    print(f"\n{engine}: deviation from the designed response {dev:.3g} of e(0)")
    assert dev < 0.02, f"{engine}: deviation from the designed response {dev:.3g} of e(0)"


@pytest.mark.parametrize("engine", ENGINES)
def test_task_computed_torque_converges_from_a_pose_error_as_designed(fourbar, engine):
    """Task-space CTC, rocker reference moving, start 0.02 rad off in phi: the task error follows the
    designed response within 2 % of e(0) (measured 0.44 %; from the reference's task velocity, so
    e'(0) = 0); with the error's sign flipped the loop diverges."""
    dt, wn, zeta = 5e-4, 20.0, 0.7
    ref = task_sine(fourbar, 0.15, 2 * np.pi, 0.3, dt)
    q0 = K.inverse_kinematics(fourbar.r, fourbar.rd, ref.x[0] + 0.02, q_guess=ref.q[0])[1]
    v0 = K.task_to_joint_velocity(fourbar.r, fourbar.rd, q0, ref.xd[0])
    log = run(fourbar, "computed_torque_task", {"Kp": wn ** 2, "Kd": 2 * zeta * wn}, ref, dt, engine, q0, v0)
    e = (log["x_ref"] - log["x"])[:, 0]
    assert abs(e[0] + 0.02) < 1e-9
    dev = np.abs(e - e[0] * second_order(log.t, wn, zeta)).max() / abs(e[0])
    print(f"\n{engine}: deviation from the designed response {dev:.3g} of e(0)")
    assert dev < 0.02, f"{engine}: deviation from the designed response {dev:.3g} of e(0)"


# --- Lyapunov functions --------------------------------------------------------------------------------

def inertia_along(fb, log):
    """M(qa) [kg m^2] of the exact model at each logged sample."""
    return np.array([fb.model.dynamics(qa, va)[0][0, 0] for qa, va in zip(log["qa"], log["va"])])


def test_slotine_li_lyapunov_function_decreases_at_the_designed_rate(fourbar):
    """V = s M s / 2 + p_tilde' p_tilde / (2 Gamma) obeys V' = -K_D s^2 (Slotine-Li's identity): over a
    fast run from an error, V(T) - V(0) equals -int K_D s^2 dt within 3 % (measured 1.9 %: the hold).
    With v_r = qd - s it misses by the Coriolis power 2 s C s (measured 17.6 %)."""
    r, dt, K_D, Gamma = fourbar.r, 2e-4, 0.3, 0.05
    basis = R.identifiable_basis(r, r.create_data())
    p_true = basis.reduce(R.parameter_vector(r)[0])
    model = R.ClosedChainRegressorModel(r, basis, p=1.2 * R.parameter_vector(r)[0])
    ref = joint_sine(fourbar.qa0, 0.3, 3 * np.pi, 0.3, dt)
    q0, v0 = start_off(fourbar, ref, 0.03, 1.0)
    log = run(fourbar, "slotine_li", {"Lambda": 10.0, "K_D": K_D, "Gamma": Gamma}, ref, dt, "auto", q0, v0,
              model=model)
    s, pt = log["ctrl_s"][:, 0], log["ctrl_p_hat"] - p_true
    # p_hat is logged after its update with sample k: the estimate in force at k is the one before
    pt = np.vstack([model.p0 - p_true, pt[:-1]])
    V = 0.5 * inertia_along(fourbar, log) * s ** 2 + 0.5 * np.sum(pt ** 2, axis=1) / Gamma
    dissipated = K_D * np.sum(s[:-1] ** 2) * dt
    print(f"\nslotine_li: V(0) - V(T) = {(V[0] - V[-1]) / dissipated:.4f} of int K_D s^2 dt")
    assert abs((V[0] - V[-1]) / dissipated - 1.0) < 0.03


def reaching(s, phi):
    """Index of the first sample with |s| <= phi."""
    inside = np.flatnonzero(np.abs(s) <= phi)
    assert inside.size, "s never reached the boundary layer"
    return int(inside[0])


def test_sliding_mode_reaches_the_layer_at_the_rate_the_lyapunov_argument_gives(fourbar):
    """Joint sliding mode on the exact model: M s' = -K sat(s / phi), so outside the layer V = s^2 / 2
    falls at every sample and s moves by -K int dt / M(q) (checked within 2 %); inside the layer |s|
    decays at the documented rate K / (M phi) (within 5 %)."""
    dt, K_, phi = 2e-4, 2.0, 0.05
    ref = joint_sine(fourbar.qa0, 0.2, 2 * np.pi, 0.12, dt)
    q0, v0 = start_off(fourbar, ref, 0.0, -1.0)  # s(0) = ed = 1 rad/s
    log = run(fourbar, "sliding_mode", {"Lambda": 20.0, "K": K_, "phi": phi}, ref, dt, "auto", q0, v0)
    s, M = log["ctrl_s"][:, 0], inertia_along(fourbar, log)
    k = reaching(s, phi)
    assert k > 10 and np.all(np.diff(s[:k] ** 2) < 0)
    predicted = -K_ * dt * np.sum(1.0 / M[:k - 1])
    print(f"\nsliding_mode: reaching {(s[k - 1] - s[0]) / predicted:.4f} of the prediction")
    assert abs((s[k - 1] - s[0]) / predicted - 1.0) < 0.02
    j0, j1 = k + 5, k + 25  # inside the layer: s_j ~ exp(-K / (M phi) t)
    rate = -np.log(abs(s[j1] / s[j0])) / (log.t[j1] - log.t[j0])
    print(f"sliding_mode: layer decay rate {rate / np.mean(K_ / (M[j0:j1] * phi)):.4f} of K / (M phi)")
    assert abs(rate / np.mean(K_ / (M[j0:j1] * phi)) - 1.0) < 0.05


def task_inertia_along(fb, log, n):
    """M_x(qa) [kg m^2] of the exact model at the first n logged samples."""
    return np.array([fb.model.task_dynamics(qa, va)[2][0, 0] for qa, va in zip(log["qa"][:n], log["va"][:n])])


def test_task_sliding_mode_reaches_the_layer_at_the_lyapunov_rate(fourbar):
    """Task sliding mode on the exact model: M_x s' = -K sat(s / phi) in task space, so outside the
    layer s^2 falls at every sample and s moves by -K int dt / M_x (within 2 %)."""
    dt, K_, phi = 2e-4, 6.0, 0.05
    ref = task_sine(fourbar, 0.1, 2 * np.pi, 0.12, dt)
    q0, v0 = start_off(fourbar, ref, 0.0, -1.5)
    log = run(fourbar, "task_sliding_mode", {"Lambda": 20.0, "K": K_, "phi": phi}, ref, dt, "auto", q0, v0)
    s = log["ctrl_s"][:, 0]
    k = reaching(s, phi)
    Mx = task_inertia_along(fourbar, log, k)
    assert k > 10 and np.all(np.diff(s[:k] ** 2) < 0)
    predicted = -np.sign(s[0]) * K_ * dt * np.sum(1.0 / Mx[:k - 1])
    print(f"\ntask_sliding_mode: reaching {(s[k - 1] - s[0]) / predicted:.4f} of the prediction")
    assert abs((s[k - 1] - s[0]) / predicted - 1.0) < 0.02


def test_super_twisting_lyapunov_function_decreases(fourbar):
    """Task super-twisting on the exact model: s' = -k1 |s|^1/2 sgn s + v, v' = -k2 sgn s (v = -z).
    Moreno & Osorio's V = zeta' P zeta, zeta = (|s|^1/2 sgn s, v), P = [[4 k2 + k1^2, -k1], [-k1, 2]] / 2
    decreases at every sample until V < 5 % of V(0) (below, the sampled sign chatters: measured the
    first rise at 2.7 %), and stays below it."""
    dt, k1, k2 = 2e-4, 30.0, 2000.0
    ref = task_sine(fourbar, 0.1, 2 * np.pi, 0.1, dt)
    q0, v0 = start_off(fourbar, ref, 0.0, -1.0)
    log = run(fourbar, "task_super_twisting", {"Lambda": 20.0, "k1": k1, "k2": k2}, ref, dt, "auto", q0, v0)
    s = log["ctrl_s"][:, 0]
    v = -(log["ctrl_z"][:, 0] - dt * k2 * np.sign(s))  # z is logged after its update with sample k
    zeta = np.stack([np.sqrt(np.abs(s)) * np.sign(s), v])
    P = 0.5 * np.array([[4 * k2 + k1 ** 2, -k1], [-k1, 2.0]])
    V = np.einsum("ik,ij,jk->k", zeta, P, zeta)
    small = np.flatnonzero(V < 0.05 * V[0])
    assert small.size, f"V fell only to {V.min() / V[0]:.3g} V(0)"
    assert np.all(np.diff(V[:small[0] + 1]) < 0) and V[small[0]:].max() < 0.05 * V[0]


# --- adaptive laws: the parameter error falls on a persistently exciting path ------------------------

def multisine(qa0, duration, dt):
    """Three sines on the crank (0.6, 1.7, 3.1 Hz; +-0.35 rad): persistently exciting for the four-bar's
    identifiable parameters."""
    t = np.arange(int(round(duration / dt))) * dt
    A, w = np.array([0.15, 0.12, 0.08]), 2 * np.pi * np.array([0.6, 1.7, 3.1])
    qa = qa0 + (A * np.sin(np.outer(t, w))).sum(1, keepdims=True)
    va = (A * w * np.cos(np.outer(t, w))).sum(1, keepdims=True)
    aa = -(A * w ** 2 * np.sin(np.outer(t, w))).sum(1, keepdims=True)
    return SimpleNamespace(t=t, qa=qa, va=va, aa=aa)


# (params, g, bound): Gamma = g p_true^2 (the scaling adaptive_base's docstring advises); the weighted
# parameter error must end below `bound` of its start (measured: DCAL 0.44, 0.62 adapting on Y_d' e
# instead of Y_d' s; Slotine-Li 0.39; adaptive CTC 0.49, which diverges at g = 4: M_hat indefinite)
ADAPTIVE = {
    "desired_compensation_adaptive": (dict(Kp=100.0, Kv=10.0, lam=10.0), 20.0, 0.5),
    "slotine_li": (dict(Lambda=10.0, K_D=2.0), 20.0, 0.5),
    "adaptive_computed_torque": (dict(Kp=100.0, Kd=20.0, Psi=10.0, accel="estimated"), 2.0, 0.6),
}


@pytest.mark.parametrize("name", sorted(ADAPTIVE))
def test_regressor_laws_reduce_the_parameter_error_on_an_exciting_path(fourbar, name):
    """The weighted parameter error p_tilde' Gamma^-1 p_tilde (the adaptation part of each law's
    Lyapunov function) falls to a fraction of its start within 2 s on the multisine path."""
    r, dt = fourbar.r, 1e-3
    basis = R.identifiable_basis(r, r.create_data())
    p_true = basis.reduce(R.parameter_vector(r)[0])
    model = R.ClosedChainRegressorModel(r, basis, p=1.3 * R.parameter_vector(r)[0])
    params, g, bound = ADAPTIVE[name]
    gamma = g * np.maximum(p_true ** 2, 1e-6)
    ref = multisine(fourbar.qa0, 2.0, dt)
    log = run(fourbar, name, dict(params, Gamma=gamma), ref, dt, "auto", model=model, substeps=5)
    pt = log["ctrl_p_hat"] - p_true
    W = np.sum(pt ** 2 / gamma, axis=1)
    W0 = np.sum((model.p0 - p_true) ** 2 / gamma)
    print(f"\n{name}: weighted parameter error {W[-1] / W0:.3g} of its start")
    assert W[-1] < bound * W0


@pytest.mark.parametrize("bound", ["p_min", "p_max"])
@pytest.mark.parametrize("name", sorted(ADAPTIVE))
def test_a_one_sided_bound_alone_holds_the_estimate(name, bound):
    """tau = p a (one parameter, a pure inertia): an error that drives p_hat across a lone p_min (or
    p_max) leaves it on that bound."""
    model = ctl.FunctionRegressorModel(lambda qa, va, aa: np.array([[aa[0] + 1.0]]), [1.0])
    side = -1.0 if bound == "p_min" else 1.0  # e = qa_d - qa of this sign moves p_hat this way
    params = dict(ADAPTIVE[name][0], Gamma=1e3, **{bound: 1.0 + 0.1 * side})
    c = ctl.create(name, params, 1, 1e-3, model)
    z = np.zeros(1)
    for k in range(50):
        c.compute(k * 1e-3, ctl.Measurement(z, z, {"aa": z}), ctl.Reference(np.full(1, side), z, z))
    p = c.signals()["p_hat"][0]
    assert p == pytest.approx(1.0 + 0.1 * side, abs=1e-12), f"{name}: p_hat = {p} past {bound}"


def test_mrac_leakage_pulls_the_gains_back_at_rate_sigma():
    """MRAC adaptive PD with sigma = 5 /s: a held error of 0.05 rad (and 0.5 rad/s) raises Kp and Kd for
    0.1 s; once the error is zero only the leakage acts and Kp - Kp0, Kd - Kd0 decay as exp(-sigma t)
    (within 1 %: forward Euler at 1 ms)."""
    dt, sigma, n = 1e-3, 5.0, 2
    c = ctl.create("mrac_adaptive_pd", dict(Kp0=100.0, Kd0=5.0, sigma=sigma), n, dt)
    z = np.zeros(n)
    for k in range(400):
        e, ed = (np.full(n, 0.05), np.full(n, 0.5)) if k < 100 else (z, z)
        c.compute(k * dt, ctl.Measurement(z, z), ctl.Reference(e, ed, z))
        if k == 199:
            start = {g: c.signals()[g] - k0 for g, k0 in (("Kp", 100.0), ("Kd", 5.0))}
    for g, k0 in (("Kp", 100.0), ("Kd", 5.0)):
        assert np.all(start[g] > 0.01 * k0)  # adaptation had raised it
        np.testing.assert_allclose((c.signals()[g] - k0) / start[g], np.exp(-sigma * 0.2), rtol=0.01)


# --- extended CTC: the control-coordinate error wrapped at +-pi, the documented default gains ----------

class RotorModel:
    """A ControlCoordinateModel of a free rotor of unit inertia [kg m^2], its one control coordinate the
    angle [rad], references straight from the task (x = the angle)."""

    cc = SimpleNamespace(name="1", n_c=1, n_s=0, names=("angle",),
                         wrap=lambda e: (np.asarray(e, float) + np.pi) % (2 * np.pi) - np.pi)

    def configuration(self, name):
        return self.cc

    def dynamics(self, qa, va):
        return np.eye(1), np.zeros(1), np.zeros(1)

    def reference(self, cc, x, xd, xdd):
        return np.array(x, float), np.array(xd, float), np.array(xdd, float)

    def evaluate(self, cc, qc, qdc, x0=None):
        return SimpleNamespace(D=np.eye(1), c=np.zeros(1), g=np.zeros(1), x=np.zeros(6), xd=np.zeros(6),
                               residual=np.zeros(1))


def test_extended_ctc_takes_the_short_way_across_pi_with_the_documented_overshoot_and_peak_time():
    """Reference pi - 0.05 rad, rotor at -pi + 0.05: the wrapped error is -0.1 rad, so the rotor turns
    0.1 rad backwards (not 2 pi - 0.1 forwards), and with the default gains (5 % overshoot, 0.05 s peak
    time) the error overshoots zero by 5 % of e(0) at 0.05 s (within 0.5 %, 1 ms: the hold)."""
    dt = 1e-5
    c = ctl.create("extended_ctc", None, 1, dt, RotorModel())
    x_ref, z = np.array([np.pi - 0.05]), np.zeros(1)
    q, v, path = np.array([-np.pi + 0.05]), np.zeros(1), []
    for k in range(int(0.1 / dt)):
        a = c.compute(k * dt, ctl.Measurement(q, v), ctl.Reference(z, z, z, x_ref, z, z))  # D = 1
        path.append(q[0])
        q, v = q + v * dt + 0.5 * a * dt * dt, v + a * dt
    e = RotorModel.cc.wrap(x_ref[0] - np.array(path))
    assert e[0] == pytest.approx(-0.1) and np.ptp(path) < 0.11
    k = int(np.argmax(e))  # the overshoot, of the sign opposite to e(0)
    assert e[k] / -e[0] == pytest.approx(0.05, abs=0.005)
    assert k * dt == pytest.approx(0.05, abs=1e-3)
    gains = ctc_gains(0.05, 0.05)
    assert (ExtendedCTCParams().Kp, ExtendedCTCParams().Kv) == (gains.Kp, gains.Kv)


def test_the_book_robots_control_coordinates_wrap_angles_only():
    from parallel_dyn.cases.gough_stewart import control_coordinates as cc_mod
    cc = cc_mod.configuration("4")
    e = np.full(cc.n_c, 2 * np.pi - 0.1)
    w = cc.wrap(e)
    np.testing.assert_allclose(w[cc.angle_mask], -0.1)
    np.testing.assert_array_equal(w[~cc.angle_mask], e[~cc.angle_mask])
    assert cc.angle_mask.any() and (~cc.angle_mask).any()


# --- L1, PD and CTC defaults (the laws with a compiled form run it under "auto") -----------------------

@pytest.mark.parametrize("engine", ENGINES)
def test_l1_learns_the_gravity_torque_at_a_hold(fourbar, engine):
    """Standard L1 with the Table 3 defaults holding the four-bar from 0.01 rad off: at rest
    tau = A_m r + Gamma_ad with r -> 0, so the filtered estimate Gamma_ad must become the gravity torque
    g(qa) of the exact model (within 1 %, measured 0.2 % at 2.5 s; it starts at 0, its estimates have
    overshot to +3.3 N m at 0.3 s and C(s) is at 12 rad/s: a slow settling)."""
    dt = 1e-4
    ref = joint_sine(fourbar.qa0, 0.0, 0.0, 2.5, dt)
    q0, v0 = start_off(fourbar, ref, 0.01)
    log = run(fourbar, "l1", None, ref, dt, engine, q0, v0)
    g = fourbar.model.dynamics(fourbar.qa0, np.zeros(1))[2][0]
    assert log["ctrl_gamma_ad"][0, 0] == 0.0
    assert log["ctrl_gamma_ad"][-1, 0] == pytest.approx(g, rel=0.01)
    assert abs(log["qa"][-1, 0] - fourbar.qa0[0]) < 1e-5


def test_pd_defaults_are_the_l1_feedback_and_ctc_defaults_critically_damped_at_50_rad_s():
    """pd's documented defaults equal the Table 3 L1 feedback A_m r (its first output, Gamma_ad = 0);
    computed_torque's give e'' + Kd e' + Kp e = 0 a double pole at -50 rad/s."""
    rng = np.random.default_rng(0)
    z = np.zeros(4)
    for _ in range(5):
        qa, va = rng.normal(size=4), rng.normal(size=4)
        m, r = ctl.Measurement(qa, va), ctl.Reference(z, z, z)
        np.testing.assert_allclose(ctl.create("pd", None, 4, 1e-4).compute(0.0, m, r),
                                   ctl.create("l1", None, 4, 1e-4).compute(0.0, m, r), rtol=1e-12)
    p = ctl.get("computed_torque").Params()
    np.testing.assert_allclose(np.roots([1.0, p.Kd, p.Kp]), [-50.0, -50.0], atol=1e-6)


# --- the simulator's sensors, payload and task wrench ----------------------------------------------------

@pytest.mark.parametrize("engine", ENGINES)
def test_the_first_differenced_velocity_is_the_initial_velocity(fourbar, engine):
    """Encoder velocity by filtered differences, the plant started on a moving reference: the first
    measured velocity is the true one (the difference before the first sample sees it)."""
    dt = 1e-4
    ref = joint_sine(fourbar.qa0, 0.2, 2 * np.pi, 0.002, dt)
    log = run(fourbar, "pd", None, ref, dt, engine, sensors=S.Sensors(velocity="difference"))
    assert abs(log["va"][0, 0]) > 1.0
    assert log["va_meas"][0, 0] == pytest.approx(log["va"][0, 0], rel=1e-9)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_velocity_filter_lags_by_one_over_two_pi_fc(fourbar, engine):
    """The four-bar released (zero command): the differenced velocity through the first-order filter of
    cutoff fc [Hz] lags the true one by tau = 1 / (2 pi fc) (plus dt / 2 of the backward difference):
    the best-fitting delay is within 10 % of it."""
    dt, fc = 1e-3, 10.0
    ref = joint_sine(fourbar.qa0, 0.0, 0.0, 0.25, dt)
    log = run(fourbar, "pd", {"Kp": 0.0, "Kd": 0.0}, ref, dt, engine, v0=np.zeros(fourbar.r.nv), substeps=10,
              sensors=S.Sensors(velocity="difference", velocity_cutoff_hz=fc))
    t, va, vm = log.t, log["va"][:, 0], log["va_meas"][:, 0]
    tau = 1.0 / (2 * np.pi * fc) + dt / 2
    late = t > 5 * tau
    delays = np.linspace(0.2 * tau, 3 * tau, 281)
    misfit = [np.sum((vm[late] - np.interp(t[late] - d, t, va)) ** 2) for d in delays]
    assert delays[int(np.argmin(misfit))] == pytest.approx(tau, rel=0.1)


def offset_task_frame(offset=0.2):
    """The four-bar with its task frame moved `offset` [m] along the rocker (+x of rocker_joint), so
    that the task frame's placement in its joint is not the identity; the task (phi) is unchanged."""
    r = pd.load("fourbar")
    r.model.frames[r.task_frame_id].placement = pin.SE3(np.eye(3), np.array([offset, 0.0, 0.0]))
    return r


def point_jacobian(r, rd, qa, point):
    """d p / d qa (3, n_act) of the world position p of `point` [m] given in the task frame, by central
    differences of the assembled configuration (independent of Pinocchio's Jacobians)."""
    def p(x):
        q = K.complete_configuration(r, rd, x, q_guess=rd.q_warm)
        pin.framesForwardKinematics(r.model, rd.data, q)
        return rd.data.oMf[r.task_frame_id].act(np.asarray(point, float))
    h = 1e-6
    return np.stack([(p(qa + h * e) - p(qa - h * e)) / (2 * h) for e in np.eye(r.n_act)], axis=1)


def initial_acceleration(log, dt):
    """qdd_a(0) from the first logged samples: from rest, semi-implicit Euler (v += a h, q += h v) moves
    q by a h^2 n (n + 1) / 2 in n steps (the change of a over 4 steps neglected)."""
    return (log["qa"][4] - log["qa"][0]) / (10 * dt ** 2)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_payload_sits_at_its_com_in_the_task_frame(engine):
    """A 0.5 kg point payload 0.05 m along the task frame (itself 0.2 m along the rocker), from rest with
    zero command: qdd_a = -(M + m J'J)^-1 (g + m J' g0), J = d p / d qa of the payload's world position
    by finite differences (within 1 %)."""
    r, dt, m, com = offset_task_frame(), 1e-4, 0.5, np.array([0.05, 0.0, 0.0])
    rd = r.create_data()
    qa0, q0 = K.inverse_kinematics(r, rd, [PHI0])
    ref = joint_sine(qa0, 0.0, 0.0, 5 * dt, dt)
    log = S.simulate(r, ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, dt), ref,
                     S.SimulationOptions(dt_control=dt, engine=engine, payload=S.Payload(0.0, m, com=com)),
                     q0=q0, v0=np.zeros(r.nv))
    am = D.actuated_model(r, rd, q0, va=np.zeros(1))
    J = point_jacobian(r, rd, qa0, com)
    a = -np.linalg.solve(am.M + m * J.T @ J, am.g + m * J.T @ -r.model.gravity.linear)
    np.testing.assert_allclose(initial_acceleration(log, dt), a, rtol=0.01)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_task_wrench_acts_at_the_task_frame_in_world_axes(engine):
    """A 20 N world-x force on the task frame's origin, from rest with zero command (under "auto" the
    Python loop runs it: a callable inside the period): qdd_a = M^-1 (J' F - g), J = d p / d qa by finite
    differences (within 1 %)."""
    r, dt, F = offset_task_frame(), 1e-4, np.array([20.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    rd = r.create_data()
    qa0, q0 = K.inverse_kinematics(r, rd, [PHI0])
    ref = joint_sine(qa0, 0.0, 0.0, 5 * dt, dt)
    log = S.simulate(r, ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, dt), ref,
                     S.SimulationOptions(dt_control=dt, engine=engine, task_wrench=lambda t: F),
                     q0=q0, v0=np.zeros(r.nv))
    am = D.actuated_model(r, rd, q0, va=np.zeros(1))
    J = point_jacobian(r, rd, qa0, np.zeros(3))
    a = np.linalg.solve(am.M, J.T @ F[:3] - am.g)
    np.testing.assert_allclose(initial_acceleration(log, dt), a, rtol=0.01)


def test_mrac_bias_learns_the_gravity_torque_and_its_weighted_error_is_the_documented_one(fourbar):
    """MRAC adaptive PD holding the four-bar from 0.02 rad off with d0 = 0: e -> 0 needs d = g(qa), so the
    adaptive bias must become the exact model's gravity torque (within 1 %). With the default q_e = wn^2,
    q_ed = 1 the weighted error is r = (ed + zeta wn e) / (2 zeta wn) (the Params docstring)."""
    dt = 1e-3
    ref = joint_sine(fourbar.qa0, 0.0, 0.0, 1.5, dt)
    q0, v0 = start_off(fourbar, ref, 0.02)
    params = dict(Kp0=400.0, Kd0=16.0, alpha=0.0, beta=0.0, delta=5e3)
    log = run(fourbar, "mrac_adaptive_pd", params, ref, dt, "auto", q0, v0, substeps=5)
    g = fourbar.model.dynamics(fourbar.qa0, np.zeros(1))[2][0]
    assert log["ctrl_d"][-1, 0] == pytest.approx(g, rel=0.01)
    wn, zeta = ctl.get("mrac_adaptive_pd").Params().wn, ctl.get("mrac_adaptive_pd").Params().zeta
    e, ed = fourbar.qa0 - log["qa"], -log["va"]
    np.testing.assert_allclose(log["ctrl_r"], (ed + zeta * wn * e) / (2 * zeta * wn), rtol=1e-9, atol=1e-12)
