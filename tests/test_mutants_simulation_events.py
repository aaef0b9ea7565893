"""parallel_dyn.simulation.events against its mutmut mutants (pyproject.toml [tool.mutmut]).

The moving base: a(t) is read at the run's start (a wrong one named there, with its time), once per
period for the controller's model, whose gravity becomes g0 - a(t), and back to g0 after the run; the
metadata names a(t) and whether the controller's model follows it. The phase schedule: a switch at or
within PHASE_TOL periods after the first period's start sets the initial closures; any other is due at
the first period starting at or after its time (to the tolerance), the last of several due at once
wins, the plant is rebuilt on that phase's view from the given state (with the payload), and the
metadata lists what was asked and the switches made. tests/test_simulation_events.py (also run against
these mutants) checks whole runs: a switch is a second run on the new closures, python and native."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import kinematics as K, simulation as S
from parallel_dyn.dynamics import ForwardDynamicsSettings
from parallel_dyn.errors import InputError
from parallel_dyn.nominal import ClosedChainModel
from parallel_dyn.simulation.events import BaseMotion, PhaseSchedule
from parallel_dyn.simulation.options import PHASE_TOL
from parallel_dyn.simulation.plant import PythonPlantStep

DT = 1e-3
TOL = PHASE_TOL * DT


class Setter:
    def __init__(self):
        self.calls = []

    def set_base_acceleration(self, a):
        self.calls.append(a)


def test_a_fixed_base_touches_nothing():
    model = Setter()
    b = BaseMotion(None, SimpleNamespace(model=model), 0.0)
    assert b.setter is None and b.a is None
    b.set_controller_gravity(0.1)
    b.finish()
    assert model.calls == [] and b.metadata() == {}


def test_the_base_acceleration_is_read_at_the_start_and_each_period():
    times = []

    def shake(t):
        times.append(t)
        return [1, 2, 3] if t == 0.5 else [1, 2 * t, 3]  # a list (of integers): converted to floats

    model = Setter()
    b = BaseMotion(shake, SimpleNamespace(model=model), 0.25)
    assert times == [0.25] and model.calls == []  # read (checked) at t0, not yet applied
    a = b.acceleration(0.5)
    assert a.dtype == float and a.shape == (3,) and a.tolist() == [1.0, 2.0, 3.0]
    b.set_controller_gravity(1.5)
    assert times[-1] == 1.5 and len(model.calls) == 1
    assert model.calls[0].dtype == float and model.calls[0].tolist() == [1.0, 3.0, 3.0]
    b.finish()
    assert len(model.calls) == 2 and model.calls[1].dtype == float and model.calls[1].tolist() == [0.0, 0.0, 0.0]
    assert b.metadata() == {"base_acceleration": "shake", "controller_model_gravity": "follows the base"}


def test_a_controller_without_the_setter_keeps_its_gravity():
    def acc(t):
        return np.ones(3)

    for controller in (SimpleNamespace(), SimpleNamespace(model=object())):
        b = BaseMotion(acc, controller, 0.0)
        assert b.setter is None
        b.set_controller_gravity(0.1)
        b.finish()
        assert b.metadata() == {"base_acceleration": "acc", "controller_model_gravity":
                                "fixed (the controller's model has no set_base_acceleration)"}

    class Shaker:
        def __call__(self, t):
            return np.zeros(3)

        def __repr__(self):
            return "Shaker()"

    assert BaseMotion(Shaker(), SimpleNamespace(), 0.0).metadata()["base_acceleration"] == "Shaker()"


@pytest.mark.parametrize("value,got", [([0.0, 0.0], "[0.0, 0.0]"), ([np.nan, 0.0, 0.0], "[nan, 0.0, 0.0]"),
                                       ([0.0, -np.inf, 0.0], "[0.0, -inf, 0.0]"), ([[1.0], [2.0], [3.0]],
                                                                                   "[[1.0], [2.0], [3.0]]")])
def test_a_bad_base_acceleration_names_the_time(value, got):
    with pytest.raises(InputError) as e:
        BaseMotion(lambda t: value, SimpleNamespace(), 0.1234567)
    assert str(e.value) == f"SimulationOptions.base_acceleration(0.123457) must be 3 finite numbers [m/s^2], got {got}"
    b = BaseMotion(lambda t: value if t > 1 else np.zeros(3), SimpleNamespace(model=Setter()), 0.0)
    with pytest.raises(InputError, match=r"base_acceleration\(2\) must be 3 finite numbers"):
        b.set_controller_gravity(2.0)


def test_the_controller_models_gravity_is_g0_minus_a():
    r = pd.load("fourbar")
    model = ClosedChainModel(r)
    g0 = r.model.gravity.linear.copy()
    a = np.array([0.5, -2.0, 4.0])
    b = BaseMotion(lambda t: a * (1 + t), SimpleNamespace(model=model), 0.0)
    b.set_controller_gravity(1.0)
    np.testing.assert_allclose(model.robot.model.gravity.linear, g0 - 2 * a, rtol=0, atol=1e-15)
    b.finish()
    np.testing.assert_allclose(model.robot.model.gravity.linear, g0, rtol=0, atol=0)
    np.testing.assert_array_equal(r.model.gravity.linear, g0)


def test_no_schedule(phased):
    s = PhaseSchedule(phased, (), 0.2, DT)
    assert s.initial is phased and s.pending == [] and s.done == [] and s.asked == ()
    assert s.tol == TOL and s.t0 == 0.2 and s.dt == DT
    assert not s.due(0.2) and not s.due(1e9) and s.metadata() == {}
    assert s.bind(None, None, 0.0, None, None) is None
    assert [v for _, v, _ in s.views] == [phased] and s.views[0][0] == 0.2
    assert s.view_at(0)[0] is phased and s.view_at(50)[0] is phased
    assert s.view_at(3)[1] is s.views[0][2]


def test_a_switch_at_the_start_sets_the_initial_closures(phased):
    t0 = 0.1
    s = PhaseSchedule(phased, [S.PhaseSwitch(t0 + 0.5 * TOL, "open")], t0, DT)
    assert s.initial is not phased and s.initial.phase == "open" and s.initial.nc == 0
    assert s.pending == [] and s.done == [(t0, "open")] and not s.due(t0)
    assert s.views[0][1] is s.initial and s.views[0][2] is not None
    assert s.metadata() == {"phases": [[pytest.approx(t0 + 0.5 * TOL, abs=0), "open", []]],
                            "phase_switches": [[t0, "open"]]}
    assert s.bind(None, None, 0.0, None, None) is None
    # exactly at the tolerance: still the start
    s = PhaseSchedule(phased, [S.PhaseSwitch(t0 + TOL, "open")], t0, DT)
    assert s.initial.phase == "open" and s.done == [(t0, "open")]
    # of several at the start, the last; a later one stays pending
    s = PhaseSchedule(phased, (S.PhaseSwitch(0, "open"), S.PhaseSwitch(0, "closed"), S.PhaseSwitch(0.01, "open")), 0, DT)
    assert s.initial.phase == "closed" and s.done == [(0.0, "open"), (0.0, "closed")]
    assert all(type(t) is float for t, _ in s.done) and type(s.t0) is float and type(s.dt) is float
    assert [(T, v.phase) for T, v in s.pending] == [(0.01, "open")]
    assert s.bind(1, 2, 3.0, 4, 5) is s and s._run == (1, 2, 3.0, 4, 5)
    # just outside the tolerance: not at the start
    s = PhaseSchedule(phased, [S.PhaseSwitch(t0 + 2 * TOL, "open")], t0, DT)
    assert s.initial is phased and s.done == [] and len(s.pending) == 1
    assert s.metadata() == {"phases": [[t0 + 2 * TOL, "open", []]], "phase_switches": []}


def test_a_switch_is_due_at_its_time_to_the_tolerance(phased):
    T = 0.0105
    s = PhaseSchedule(phased, [S.PhaseSwitch(T, "open")], 0.0, DT)
    assert not s.due(T - 2 * TOL) and s.due(T - TOL) and s.due(T - 0.5 * TOL) and s.due(T) and s.due(T + 1.0)
    t_ref = np.arange(20) * DT
    assert s.periods(t_ref) == [11]
    s = PhaseSchedule(phased, [S.PhaseSwitch(7 * DT + 0.5 * TOL, "open"), S.PhaseSwitch(7 * DT + 2 * TOL, "closed"),
                               S.PhaseSwitch(1.0, "open")], 0.0, DT)
    assert s.periods(t_ref) == [7, 8, 20]
    assert all(type(k) is int for k in s.periods(t_ref))


def _state(r):
    q = K.complete_configuration(r, r.create_data(), r.q_home[r.idx_qa] + 0.05, q_guess=r.q_home)
    return q, np.full(r.nv, 0.1)


def test_a_switch_rebuilds_the_plant_on_the_last_phase_due(phased):
    o = S.SimulationOptions(dt_control=DT, substeps=2)
    settings = ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal)
    q, v = _state(phased)
    s = PhaseSchedule(phased, [S.PhaseSwitch(3e-3, "closed"), S.PhaseSwitch(3.5e-3, "open"),
                               S.PhaseSwitch(8e-3, "closed")], 0.0, DT)
    lim = np.full(phased.n_act, 0.3)
    view, plant, step, data = s.switch(4e-3, o, settings, q, v, DT / 2, lim, "python step", None)
    assert view.phase == "open" and view.nc == 0 and plant.robot is view and len(plant.constraint_models) == 0
    assert isinstance(step, PythonPlantStep) and step.q is q and step.v is v and step.h == DT / 2 and step.limit is lim
    assert s.done == [(4e-3, "open")] and [T for T, _ in s.pending] == [8e-3]
    assert s.views[-1] == (4e-3, view, data) and data is not s.views[0][2] and len(s.views) == 2
    assert s.metadata() == {"phases": [[3e-3, "closed", []], [3.5e-3, "open", []], [8e-3, "closed", []]],
                            "phase_switches": [[4e-3, "open"]]}
    # which view at which period (a period starting within the tolerance of the switch is the new one)
    assert s.view_at(3)[0] is phased and s.view_at(4) == (view, data) and s.view_at(7)[0] is view
    s.views.append((5e-3 + 0.5 * TOL, "late", "data"))
    assert s.view_at(5) == ("late", "data") and s.view_at(4) == (view, data)
    s.views[-1] = (5e-3 + 2 * TOL, "later", "data")
    assert s.view_at(5) == (view, data)
    s.views[-1] = (s.t0 + 5 * s.dt + s.tol, "exact", "data")  # exactly at the tolerance
    assert s.view_at(5) == ("exact", "data")
    s.views.pop()
    # the next switch: its own view and data
    view2, _, _, data2 = s.switch(9e-3, o, settings, q, v, DT, None, None, None)
    assert view2.phase == "closed" and data2 is s.views[2][2] and data2 is not data and len(s.views) == 3
    # with a payload: the new plant carries it
    s = PhaseSchedule(phased, [S.PhaseSwitch(1e-3, "closed")], 0.0, DT)
    payload = S.Payload(0.0, 2.5, com=np.array([0.4, 0.0, 0.0]))
    _, heavy, _, _ = s.switch(1e-3, o, settings, q, v, DT, None, None, payload)
    assert pin.computeTotalMass(heavy.model) == pytest.approx(pin.computeTotalMass(phased.model) + 2.5, abs=1e-12)


def test_switch_compiled_continues_from_the_bound_step(phased):
    o = S.SimulationOptions(dt_control=DT)
    settings = ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal)
    q, v = _state(phased)
    first = SimpleNamespace(q=q, v=v)
    s = PhaseSchedule(phased, [S.PhaseSwitch(2e-3, "open"), S.PhaseSwitch(5e-3, "closed")], 0.0, DT)
    lim = np.full(phased.n_act, 0.2)
    assert s.bind(o, settings, DT, lim, first) is s
    plant, step = s.switch_compiled(2e-3, None, S.Payload(0.0, 1.0))
    assert plant.robot.phase == "open" and isinstance(step, PythonPlantStep) and step.q is q and step.v is v
    assert step.limit is lim
    assert pin.computeTotalMass(plant.model) == pytest.approx(pin.computeTotalMass(phased.model) + 1.0, abs=1e-12)
    assert s._run == (o, settings, DT, lim, step)
    step.q, step.v = q + 0.0, v * 2  # the next switch starts from this step's state
    plant2, step2 = s.switch_compiled(5e-3, plant, None)
    assert plant2.robot.phase == "closed" and step2.q is step.q and step2.v is step.v
    assert pin.computeTotalMass(plant2.model) == pytest.approx(pin.computeTotalMass(phased.model), abs=1e-12)
    assert s._run[4] is step2 and s.done == [(2e-3, "open"), (5e-3, "closed")]


def _wiggle(r, n=60):
    """A reference of n periods wiggling the crank 0.02 rad about home, and the closed configuration it
    starts from."""
    z = np.zeros((n, r.n_act))
    qa = np.tile(r.q_home[r.idx_qa], (n, 1)) + 0.02 * np.sin(np.arange(n) * 0.1)[:, None]
    ref = SimpleNamespace(t=np.arange(n) * DT, qa=qa, va=z, aa=z.copy(), q=np.tile(r.q_home, (n, 1)))
    return ref, K.complete_configuration(r, r.create_data(), qa[0], q_guess=r.q_home)


@pytest.mark.parametrize("engine", ["python", "native"])
def test_a_switch_to_the_same_closures_with_a_payload_changes_nothing(phased, engine):
    """The plant rebuilt at the switch keeps the payload added before it: a run switching to the default
    phase (the same closures) is the run without the switch."""
    if engine == "native" and not pd.native.available():
        pytest.skip(pd.native.unavailable_reason())
    r = phased
    ref, q0 = _wiggle(r)
    law = lambda: pd.controllers.create("pd", {"Kp": 50.0, "Kd": 2.0}, r.n_act, DT)
    base = dict(dt_control=DT, engine=engine, plant="closed-chain", torque_limit=0.05, payload=S.Payload(5e-3, 3.0, com=np.array([0.4, 0.0, 0.0])))
    plain = S.simulate(r, law(), ref, S.SimulationOptions(**base), q0=q0, v0=np.zeros(r.nv))
    switched = S.simulate(r, law(), ref, S.SimulationOptions(**base, phases=(S.PhaseSwitch(20.5e-3, "closed"),)),
                          q0=q0, v0=np.zeros(r.nv))
    assert switched.metadata["phase_switches"] == [[pytest.approx(21e-3), "closed"]]
    assert switched.metadata["phases"] == [[20.5e-3, "closed", []]]
    for key in ("qa", "tau", "q"):
        np.testing.assert_allclose(switched[key], plain[key], rtol=0, atol=1e-10, err_msg=key)
    assert np.abs(switched["tau"][21:]).max() == pytest.approx(0.05, abs=1e-15)  # the limit holds after it
    light = S.simulate(r, law(), ref, S.SimulationOptions(**{**base, "payload": None}), q0=q0, v0=np.zeros(r.nv))
    assert np.abs(light["q"][-1] - plain["q"][-1]).max() > 1e-6  # the payload matters


def test_poses_are_passed_to_the_phase_view(phased):
    with pytest.raises(InputError, match="the closure is not declared pose=\"runtime\""):
        PhaseSchedule(phased, [S.PhaseSwitch(1e-3, "closed", {"loop": np.eye(4)})], 0.0, DT)


def test_the_reduced_plant_is_laid_out_again_at_a_switch(phased):
    """plant='auto' (the generic reduced plant, compiled): a switch to the same closures mid-run is the
    run without it, not the closed-chain plant's (which differs by its constraint stabilisation)."""
    if not pd.native.available():
        pytest.skip(pd.native.unavailable_reason())
    r = phased
    ref, q0 = _wiggle(r)

    def run(**kw):
        law = pd.controllers.create("pd", {"Kp": 50.0, "Kd": 2.0}, r.n_act, DT)
        return S.simulate(r, law, ref, S.SimulationOptions(dt_control=DT, **kw), q0=q0, v0=np.zeros(r.nv))

    red = run(plant="auto")
    switched = run(plant="auto", phases=(S.PhaseSwitch(20.5e-3, "closed"),))
    cc = run(plant="closed-chain", engine="native")
    assert red.metadata["plant"] == switched.metadata["plant"] == "reduced"
    np.testing.assert_allclose(switched["q"], red["q"], rtol=0, atol=1e-12)
    assert np.abs(cc["q"][30:] - red["q"][30:]).max() > 1e-8  # the two plants are told apart
