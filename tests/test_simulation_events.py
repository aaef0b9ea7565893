"""The simulator's moving base and phase events, against independent references: a constant base
acceleration is a change of gravity; a slider on an oscillating ground follows the closed form (and
the integrator's own recursion); a run with a phase switch is the run up to the switch continued by a
second run on the new closures."""
import copy
from types import SimpleNamespace

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, kinematics as K, native, simulation as S
from parallel_dyn.errors import InputError
from parallel_dyn.nominal import ClosedChainModel

DT = 1e-4

SLIDER = """<robot name="slider">
  <link name="ground"/>
  <link name="cart"><inertial><mass value="2.0"/><origin xyz="0 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="x" type="prismatic"><parent link="ground"/><child link="cart"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="100" velocity="10"/></joint>
</robot>"""


def hold(robot, q, n, dt=DT):
    z = np.zeros((n, robot.n_act))
    return SimpleNamespace(t=np.arange(n) * dt, qa=np.tile(q[robot.idx_qa], (n, 1)), va=z, aa=z.copy(),
                           q=np.tile(q, (n, 1)))


def fourbar_ctc(robot):
    return ctl.create("computed_torque", {"Kp": 900.0, "Kd": 60.0}, 1, DT, ClosedChainModel(robot))


def test_a_constant_base_acceleration_is_a_change_of_gravity():
    """The same run, bitwise, on the four-bar with gravity g - a (plant and controller's model) and on the
    fixed four-bar under a base acceleration a; the robot passed in keeps its gravity."""
    a = np.array([3.0, -1.0, 2.5])
    r = pd.load("fourbar")
    g0 = r.model.gravity.linear.copy()
    shifted = copy.copy(r)
    shifted.model = r.model.copy()
    shifted.model.gravity.linear = g0 - a
    ref = hold(r, r.q_home, 400)
    q0 = K.complete_configuration(r, r.create_data(), ref.qa[0] + 0.05)
    o = S.SimulationOptions(dt_control=DT, substeps=2, engine="python")
    moved = S.simulate(r, fourbar_ctc(r), ref, S.SimulationOptions(**{**vars(o), "base_acceleration": lambda t: a}),
                       q0=q0, v0=np.zeros(r.nv))
    fixed = S.simulate(shifted, fourbar_ctc(shifted), ref, o, q0=q0, v0=np.zeros(r.nv))
    for k in ("qa", "va", "tau", "q"):
        np.testing.assert_array_equal(moved[k], fixed[k], err_msg=k)
    # the acceleration changed the run (the controller holds against another gravity)
    plain = S.simulate(r, fourbar_ctc(r), ref, o, q0=q0, v0=np.zeros(r.nv))
    assert np.abs(plain["tau"] - moved["tau"]).max() > 0.05 * np.abs(plain["tau"]).max()
    np.testing.assert_array_equal(r.model.gravity.linear, g0)
    assert moved.metadata["controller_model_gravity"] == "follows the base"


@pytest.fixture(scope="module")
def slider(tmp_path_factory):
    path = tmp_path_factory.mktemp("slider") / "slider.urdf"
    path.write_text(SLIDER)
    return pd.load_urdf(path)


def run_slider(r, dt, substeps, n, acc, **kw):
    zero = ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, dt)
    o = S.SimulationOptions(dt_control=dt, substeps=substeps, base_acceleration=acc, **kw)
    return S.simulate(r, zero, hold(r, np.zeros(1), n, dt), o, q0=np.zeros(1), v0=np.array([0.1]))


def test_a_slider_on_an_oscillating_ground_follows_the_closed_form(slider):
    """A free horizontal slider on a ground accelerating by a(t) = A sin(w t) along x: in the ground frame
    x'' = -a(t), x(t) = v0 t + A/w^2 sin(w t) - A/w t. The run's x equals semi-implicit Euler's
    recursion at the substep times (the acceleration is read every substep, not once per period: the
    run at 4 substeps equals the run at a 4 times shorter period) and converges to the closed form."""
    A, w, v0, T = 0.5, 7.0, 0.1, 0.4

    def acc(t):
        return np.array([A * np.sin(w * t), 0.0, 3.0])  # the vertical part is along the joint's normal

    def closed(t):
        return v0 * t + A / w ** 2 * np.sin(w * t) - A / w * t

    errors = []
    for h in (2e-4, 1e-4):
        n = int(round(T / (4 * h)))
        log = run_slider(slider, 4 * h, 4, n, acc)
        assert log.metadata["engine"] == "python" and "base_acceleration" in log.metadata["engine_reason"]
        x, v = 0.0, v0  # semi-implicit Euler, by hand
        ref = [x]
        for j in range(4 * (n - 1)):
            v -= h * A * np.sin(w * j * h)
            x += h * v
            if (j + 1) % 4 == 0:
                ref.append(x)
        np.testing.assert_allclose(log["q"][:, 0], ref, rtol=0, atol=1e-13)
        fine = run_slider(slider, h, 1, 4 * (n - 1) + 1, acc)
        np.testing.assert_allclose(log["q"][:, 0], fine["q"][::4, 0], rtol=0, atol=1e-13)
        errors.append(np.abs(log["q"][:, 0] - closed(log.t)).max())
    assert errors[1] < 1e-6 * A / w ** 2  # small against the motion (A/w^2 ~ 1e-2 m)
    # x_n = v0 t_n - h^2 sum_i (n - i) a(t_i), the left Riemann sum of int_0^t (t - u) a(u) du, whose
    # first-order term h/2 (g(0) - g(t)) vanishes (g = (t - u) a(u) is 0 at both ends): second order
    assert 3.6 < errors[0] / errors[1] < 4.4  # a forcing read at the wrong times would not converge so


def test_a_bad_base_acceleration_is_refused_naming_it(slider):
    with pytest.raises(InputError, match=r"base_acceleration\(0\) must be 3 finite numbers"):
        run_slider(slider, DT, 1, 5, lambda t: np.zeros(2))
    with pytest.raises(InputError, match="SimulationOptions.base_acceleration must be a function"):
        run_slider(slider, DT, 1, 5, np.zeros(3))
    with pytest.raises(InputError, match="cannot honour the option base_acceleration"):
        run_slider(slider, DT, 1, 5, lambda t: np.zeros(3), engine="native")


def pd_law(r):
    return ctl.create("pd", {"Kp": 50.0, "Kd": 2.0}, r.n_act, DT)


@pytest.mark.parametrize("engine", ["python", "native"])
def test_a_phase_switch_is_a_second_run_on_the_new_closures(phased, engine):
    """The loop opened at t = 12.05 ms (taking effect at the period starting at 12.1 ms): the log equals
    the run up to that period followed by a run on the open view from the state it reached."""
    if engine == "native" and not native.available():
        pytest.skip(native.unavailable_reason())
    r, n, k = phased, 300, 121
    ref = hold(r, r.q_home, n)
    ref.qa = ref.qa + 0.02 * np.sin(np.arange(n) * 0.05)[:, None]
    q0 = K.complete_configuration(r, r.create_data(), ref.qa[0], q_guess=r.q_home)
    base = dict(dt_control=DT, substeps=2, engine=engine, plant="closed-chain")
    o = S.SimulationOptions(**base, phases=(S.PhaseSwitch(12.05e-3, "open"),))
    log = S.simulate(r, pd_law(r), ref, o, q0=q0, v0=np.zeros(r.nv))
    assert log.metadata["phase_switches"] == [[pytest.approx(k * DT), "open"]]
    # native: the whole loop in C++, continued on the new plant between its segments
    assert log.metadata["engine"] == {"native": "native-loop"}.get(engine, engine)
    part = lambda a, s: SimpleNamespace(**{f: getattr(ref, f)[s] for f in ("t", "qa", "va", "aa", "q")})  # noqa: E731
    first = S.simulate(r, pd_law(r), part(ref, slice(0, k + 1)), S.SimulationOptions(**base), q0=q0,
                       v0=np.zeros(r.nv))
    opened = pd.phases.with_phase(r, "open")
    assert opened.nc == 0 and r.nc > 0
    second = S.simulate(opened, pd_law(r), part(ref, slice(k, n)), S.SimulationOptions(**base),
                        q0=first["q"][k], v0=first["v"][k])
    for key in ("qa", "tau", "q", "v"):
        np.testing.assert_array_equal(log[key][:k], first[key][:k], err_msg=key)
        np.testing.assert_allclose(log[key][k:], second[key], rtol=0, atol=1e-12, err_msg=key)
    # it made a difference: the closed loop would not have gone there
    closed = S.simulate(r, pd_law(r), ref, S.SimulationOptions(**base), q0=q0, v0=np.zeros(r.nv))
    assert np.abs(closed["q"][-1] - log["q"][-1]).max() > 1e-3


def test_phase_switch_on_the_reduced_plant_is_re_laid_out(phased):
    """plant='auto': the generic reduced plant before the switch (a closed loop) and after (a free tree),
    each equal to the closed-chain plant where both are exact (the open tree: no closure to stabilise)."""
    if not native.available():
        pytest.skip(native.unavailable_reason())
    r, n = phased, 200
    ref = hold(r, r.q_home, n)
    q0 = K.complete_configuration(r, r.create_data(), ref.qa[0], q_guess=r.q_home)
    o = S.SimulationOptions(dt_control=DT, phases=(S.PhaseSwitch(0.0, "open"),))
    red = S.simulate(r, pd_law(r), ref, o, q0=q0, v0=np.zeros(r.nv))
    cc = S.simulate(r, pd_law(r), ref, S.SimulationOptions(**{**vars(o), "plant": "closed-chain"}), q0=q0,
                    v0=np.zeros(r.nv))
    assert red.metadata["plant"] == "reduced" and red.metadata["phase_switches"] == [[0.0, "open"]]
    assert np.abs(red["q"][-1] - q0).max() > 1e-3  # the open bars moved
    np.testing.assert_allclose(red["q"], cc["q"], rtol=0, atol=1e-9)
    o = S.SimulationOptions(dt_control=DT, phases=(S.PhaseSwitch(5e-3, "open"),))
    mid = S.simulate(r, pd_law(r), ref, o, q0=q0, v0=np.zeros(r.nv))
    assert mid.metadata["plant"] == "reduced" and mid.metadata["phase_switches"] == [[pytest.approx(5e-3), "open"]]


@pytest.mark.parametrize("phases,msg", [
    ((0.1,), r"phases\[0\] must be a PhaseSwitch"),
    ((S.PhaseSwitch(0.2, "open"), S.PhaseSwitch(0.1, "closed")), r"phases\[1\].time must be finite and not before"),
    ((S.PhaseSwitch(float("nan"), "open"),), r"phases\[0\].time must be finite"),
])
def test_a_bad_phase_schedule_is_refused_naming_the_entry(phased, phases, msg):
    ref = hold(phased, phased.q_home, 5)
    with pytest.raises(InputError, match=msg):
        S.simulate(phased, pd_law(phased), ref, S.SimulationOptions(dt_control=DT, phases=phases))


def test_an_unknown_phase_is_refused_before_the_run(phased):
    ref = hold(phased, phased.q_home, 20)
    q0 = K.complete_configuration(phased, phased.create_data(), ref.qa[0], q_guess=phased.q_home)
    with pytest.raises(pd.errors.UnknownNameError, match="unknown phase 'flying'"):
        S.simulate(phased, pd_law(phased), ref, S.SimulationOptions(dt_control=DT, engine="python",
                   phases=(S.PhaseSwitch(1e-3, "flying"),)), q0=q0)


@pytest.mark.parametrize("engine", ["python", "native"])
def test_a_diverged_run_hands_back_the_periods_before_it(phased, engine):
    """v_max = 1e-3 rad/s is exceeded within a few periods: the error carries the log up to the period
    that diverged, whose start state is its last row (the one the message quotes)."""
    if engine == "native" and not native.available():
        pytest.skip(native.unavailable_reason())
    r = pd.load("fourbar")
    ref = hold(r, r.q_home, 100)
    q0 = K.complete_configuration(r, r.create_data(), ref.qa[0] + 0.05)
    with pytest.raises(pd.errors.SimulationDiverged) as e:
        S.simulate(r, pd_law(r), ref, S.SimulationOptions(dt_control=DT, v_max=1e-3, engine=engine), q0=q0)
    log = e.value.partial_log
    assert 1 <= len(log.t) < 100 and log.metadata["periods_done"] == len(log.t)
    assert str(log["qa"][-1].tolist()) in str(e.value)
    t_end = float(str(e.value).split("at t = ")[1].split(" s")[0])
    assert t_end == pytest.approx(log.t[-1] + DT, rel=1e-5)
