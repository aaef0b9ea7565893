"""parallel_dyn.simulation.engines against its mutmut mutants (pyproject.toml [tool.mutmut]).

Which engine runs: the options each compiled engine refuses, named with their reasons word for word;
the plant kind ("auto": the reduced plant where the compiled step runs, else the closed chain, with
why); the compiled plant step or why not (an error under "native" or the reduced plant); the whole
compiled loop or why not. What the compiled plant is given (torque limit, friction, springs, dry
friction added to the Coulomb terms, tendon) is checked on a recording stand-in for its handle; the
compiled plant step against the Python one (tests/test_mutants_simulation_plant.py); the compiled
loop's segments (cut at every 1000th period, the payload and the phase switches), its law errors and
closure residuals on stand-ins with known answers. tests/test_engine_parity.py compares whole runs."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

import parallel_dyn as pd
from conftest import belt_fourbar, fourbar_variant, phased_fourbar
from parallel_dyn import closure, native, simulation as S
from parallel_dyn.controllers.pd import PD
from parallel_dyn.dynamics import ForwardDynamicsSettings
from parallel_dyn.errors import ClosureError, InputError, NativeBuildError, ReducedPlantUnavailable, SingularityError
from parallel_dyn.native import laws
from parallel_dyn.simulation import engines, plants
from parallel_dyn.simulation.engines import (CompiledLoop, CompiledPlantStep, describe_refused, plant_step, refused,
                                             resolve_plant, set_efforts, whole_loop_law)
from parallel_dyn.simulation.plant import Plant, PythonPlantStep

H = 5e-4
CALLABLE = "a Python callable inside the control period"


def push(t):
    return np.zeros(3)


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")


@pytest.fixture(scope="module")
def slotted():
    return fourbar_variant("slotted", ('<loop_closure name="loop" type="spherical">',
                                       '<loop_closure name="loop" type="masked_point" axes="z">'))


def home(robot):
    return closure.solve_closure(robot, robot.create_data(), robot.q_home)


def test_the_refused_options_and_their_reasons():
    o = S.SimulationOptions
    assert refused(engines.PLANT_STEP, o()) == [] and refused(engines.WHOLE_LOOP, o()) == []
    assert refused(engines.PLANT_STEP, o(disturbance=push, task_wrench=push)) == [("disturbance", CALLABLE),
                                                                                  ("task_wrench", CALLABLE)]
    assert refused(engines.PLANT_STEP, o(base_acceleration=push)) == [
        ("base_acceleration", CALLABLE + " (gravity set at every substep)")]
    assert refused(engines.WHOLE_LOOP, o(extra_sensors=push, project=True, python_law=True, phases=(S.PhaseSwitch(1.0),))) == [
        ("extra_sensors", "a Python callable every control period"),
        ("project", "the closure projection, Python between periods"),
        ("python_law", "the controller's Python law, asked for")]
    assert refused(engines.PLANT_STEP, o(extra_sensors=push, project=True, python_law=True)) == []
    assert refused(engines.WHOLE_LOOP, o(disturbance=push))[0] == ("disturbance", CALLABLE)

    class Stiction(S.Friction):
        pass

    for table in (engines.PLANT_STEP, engines.WHOLE_LOOP):
        assert refused(table, o(friction=Stiction(np.zeros(1), np.zeros(1)))) == [
            ("friction", "Stiction is another law than the Friction it computes")]
        assert refused(table, o(friction=S.Friction(np.zeros(1), np.zeros(1)))) == []
    assert refused(engines.SENSORS, S.Sensors(counts_per_rev=10.0)) == []  # (a part's table: no friction field)
    assert refused({"a": "no", "b": "never"}, SimpleNamespace(a=0, b=0.0, friction=Stiction(0, 0))) == [
        ("a", "no"), ("b", "never")]  # zeros are set values


def test_is_set_is_not_none_false_or_an_empty_schedule():
    for value in (None, False, (), []):
        assert not engines._is_set(value)
    for value in (0, 0.0, True, (0,), [None], "", np.zeros(0), push):
        assert engines._is_set(value)


def test_describe_refused():
    assert describe_refused([("a", "why a"), ("b", "why b")]) == "a (SimulationOptions.a: why a); b (SimulationOptions.b: why b)"
    assert describe_refused([]) == ""


@pytest.fixture
def no_native(monkeypatch):
    monkeypatch.setattr(native, "load", lambda *a, **k: None)
    monkeypatch.setattr(native, "unavailable_reason", lambda: "not built")


def test_resolve_plant(fourbar, monkeypatch):
    q = home(fourbar)
    o = S.SimulationOptions
    assert resolve_plant(o(plant="closed-chain"), fourbar, q) == ("closed-chain", "plant='closed-chain'", None)
    assert resolve_plant(o(engine="python"), fourbar, q) == ("closed-chain", "engine='python'", None)
    assert resolve_plant(o(disturbance=push), fourbar, q) == (
        "closed-chain", f"the compiled plant step refuses disturbance (SimulationOptions.disturbance: {CALLABLE})", None)
    for kw in ({}, {"plant": "reduced"}, {"plant": "reduced", "disturbance": push}):
        kind, why, lay = resolve_plant(o(**kw), fourbar, q)
        assert (kind, why) == ("reduced", None) and lay.kind == plants.layout(fourbar, q).kind

    def unfit(robot, q, only=None):
        raise ReducedPlantUnavailable("fourbar: no family")

    monkeypatch.setattr(plants, "layout", unfit)
    assert resolve_plant(o(), fourbar, q) == ("closed-chain", "fourbar: no family", None)
    with pytest.raises(ReducedPlantUnavailable, match="^fourbar: no family$"):
        resolve_plant(o(plant="reduced"), fourbar, q)


def test_resolve_plant_without_the_compiled_module(fourbar, no_native):
    assert resolve_plant(S.SimulationOptions(), fourbar, home(fourbar)) == (
        "closed-chain", "parallel_dyn.native is unavailable: not built", None)


def new_plant(robot, o=None):
    o = o or S.SimulationOptions(dt_control=H)
    return Plant(robot, ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal))


def step_of(o, robot, layout=None):
    q = home(robot)
    return plant_step(o, new_plant(robot, o), q, np.zeros(robot.nv), H, None, layout)


def test_plant_step_says_why_the_python_plant_runs(fourbar, slotted):
    o = S.SimulationOptions
    assert step_of(o(engine="python"), fourbar) == (None, "engine='python'")
    lacks = "constraintDynamics has no model for slotted's masked points (loop)"
    assert step_of(o(), slotted) == (None, f"{lacks}: the Python plant's KKT solve (dynamics.kkt_dynamics)")
    with pytest.raises(InputError) as e:
        step_of(o(engine="native"), slotted)
    assert str(e.value) == f"engine='native' with plant='closed-chain': {lacks}; use plant='auto' or engine='python'"
    refusal = f"disturbance (SimulationOptions.disturbance: {CALLABLE})"
    assert step_of(o(disturbance=push), fourbar) == (None, f"the compiled plant step refuses the option {refusal}")
    with pytest.raises(InputError) as e:
        step_of(o(engine="native", disturbance=push), fourbar)
    assert str(e.value) == (f"engine='native' runs whole control periods in C++ and cannot honour the option {refusal}: "
                            f"use engine='auto' or 'python'")
    layout = plants.layout(slotted, home(slotted))  # the generic reduced plant holds the masked point
    for engine in ("auto", "native"):
        with pytest.raises(InputError) as e:
            step_of(o(engine=engine, plant="reduced", disturbance=push), slotted, layout)
        assert str(e.value) == (f"plant='reduced': the reduced plant runs whole control periods in C++ and cannot "
                                f"honour the option {refusal}: use plant='closed-chain'")
    step, why = step_of(o(engine="native"), slotted, layout)
    assert isinstance(step, CompiledPlantStep) and why is None
    step, why = step_of(o(), fourbar)
    assert isinstance(step, CompiledPlantStep) and why is None


def test_plant_step_without_the_compiled_module(fourbar, monkeypatch):
    monkeypatch.setattr(engines, "_plant_module", lambda closed_chain: (None, f"gone ({closed_chain})"))
    o = S.SimulationOptions
    assert step_of(o(), fourbar) == (None, "parallel_dyn.native is unavailable: gone (True)")
    with pytest.raises(NativeBuildError, match=r"^engine='native' is unavailable: gone \(True\)$"):
        step_of(o(engine="native"), fourbar)
    with pytest.raises(NativeBuildError, match=r"^the reduced plant \(plant='auto', compiled only\) is unavailable: "
                                               r"gone \(False\)$"):
        step_of(o(), fourbar, SimpleNamespace(kind="generic"))


def test_the_plant_module(monkeypatch):
    assert engines._plant_module(True) == (native.CLOSED_CHAIN.load(), native.CLOSED_CHAIN.unavailable_reason())
    assert engines._plant_module(False) == (native.load(), native.unavailable_reason())
    assert engines._plant_module(True)[0] is not native.load()
    monkeypatch.setattr(native, "load", lambda *a, **k: None)
    monkeypatch.setattr(native, "unavailable_reason", lambda: "not built")
    assert engines._plant_module(True) == (None, "not built")


class Handle:
    """A stand-in for a compiled plant's handle: records every set_* call's arguments."""

    def __init__(self, projection=True):
        self.calls = {}
        if projection:
            self.set_projection = lambda n: self.calls.__setitem__("set_projection", n)

    def __getattr__(self, name):
        if not name.startswith("set_") or name == "set_projection":
            raise AttributeError(name)
        return lambda *args: self.calls.__setitem__(name, args)


def fake_step(handle=None, several=None):
    s = CompiledPlantStep.__new__(CompiledPlantStep)
    s.handle, s._several = handle or Handle(), several
    return s


def assert_float_arrays(args, *expected):
    assert len(args) == len(expected)
    for a, e in zip(args, expected):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.flags.c_contiguous
        assert a.tolist() == list(e)


def test_set_efforts_gives_the_limit_and_friction():
    h = Handle()
    set_efforts(h, S.SimulationOptions(), None)
    assert_float_arrays(h.calls["set_torque_limit"], [])
    assert_float_arrays(h.calls["set_friction"][:2], [], [])
    assert h.calls["set_friction"][2] == 1.0 and set(h.calls) == {"set_torque_limit", "set_friction"}
    h = Handle()
    f = S.Friction([1, 2, 3], [4, 5, 6], v_smooth=0.25)  # integers: given as floats
    set_efforts(h, S.SimulationOptions(friction=f), np.array([1, 2])[::-1])
    assert_float_arrays(h.calls["set_torque_limit"], [2.0, 1.0])
    assert_float_arrays(h.calls["set_friction"][:2], [1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    assert h.calls["set_friction"][2] == 0.25
    assert f.coulomb == [4, 5, 6]  # (not edited)


def test_set_efforts_gives_the_robots_springs_dry_friction_and_tendon(fourbar):
    sprung = fourbar_variant("sprung", ('<joint name="rocker_joint" type="revolute">',
                                        '<joint name="rocker_joint" type="revolute"><dynamics damping="0.05" friction="0.3"/>'),
                             ("</robot>", '<spring joint="coupler_joint" stiffness="3" reference="0.2"/></robot>'))
    h = Handle()
    set_efforts(h, S.SimulationOptions(), None, sprung)
    assert_float_arrays(h.calls["set_springs"], [1, 2], [1, 2], [3.0, 0.0], [0.2, 0.0], [0.0, 0.05])
    assert_float_arrays(h.calls["set_actuation"], [])
    assert_float_arrays(h.calls["set_friction"][:2], [0.0, 0.0, 0.0], [0.0, 0.0, 0.3])
    assert h.calls["set_friction"][2] == 1e-3
    h = Handle()
    f = S.Friction(np.array([0.1, 0.2, 0.3]), np.array([0.5, 0.5, 0.5]), v_smooth=0.02)
    set_efforts(h, S.SimulationOptions(friction=f), None, sprung)
    assert_float_arrays(h.calls["set_friction"][:2], [0.1, 0.2, 0.3], [0.5, 0.5, 0.8])
    assert h.calls["set_friction"][2] == 0.02 and f.coulomb.tolist() == [0.5, 0.5, 0.5]
    h = Handle()
    set_efforts(h, S.SimulationOptions(), None, belt_fourbar())
    assert_float_arrays(h.calls["set_actuation"], [1.0, 0.5, 0.0])
    assert_float_arrays(h.calls["set_springs"], [], [], [], [], [])
    assert_float_arrays(h.calls["set_friction"][:2], [], [])
    h = Handle()
    set_efforts(h, S.SimulationOptions(), None, fourbar)
    assert_float_arrays(h.calls["set_actuation"], [])


def test_set_efforts_adds_each_dry_friction_once_per_joint():
    sprung = fourbar_variant("dry", ('<joint name="rocker_joint" type="revolute">',
                                     '<joint name="rocker_joint" type="revolute"><dynamics friction="0.3"/>'),
                             ('<joint name="coupler_joint" type="revolute">',
                              '<joint name="coupler_joint" type="revolute"><dynamics friction="0.1"/>'))
    h = Handle()
    set_efforts(h, S.SimulationOptions(friction=S.Friction(np.zeros(3), np.ones(3))), None, sprung)
    assert_float_arrays(h.calls["set_friction"][:2], [0.0, 0.0, 0.0], [1.0, 1.1, 1.3])


def test_whole_loop_law_says_why_not(fourbar, monkeypatch):
    o = S.SimulationOptions(dt_control=H)
    pd_law = PD(None, 1, H)
    python_step = PythonPlantStep(new_plant(fourbar), o, home(fourbar), np.zeros(3), H, None)
    assert whole_loop_law(o, pd_law, python_step, False) == (None, "the plant step runs in Python")
    assert whole_loop_law(o, pd_law, fake_step(several=object()), False) == (
        None, "several task frames: the compiled loop logs one frame's pose")
    assert whole_loop_law(o, pd_law, fake_step(), False, belt_fourbar()) == (
        None, "a tendon actuator: the compiled loop reads one joint per actuator")
    assert whole_loop_law(S.SimulationOptions(project=True), pd_law, fake_step(), False, fourbar) == (
        None, "the compiled loop refuses the option project (SimulationOptions.project: the closure projection, Python "
              "between periods)")

    class PlainPD(PD):
        pass

    assert whole_loop_law(o, PlainPD(None, 1, H), fake_step(), False, fourbar) == (None, "PlainPD (pd) has no compiled law")
    law, why = whole_loop_law(o, pd_law, fake_step(), False, fourbar)
    assert why is None and type(law).__name__ == "PDLaw"
    law, why = whole_loop_law(o, pd_law, fake_step(), False)  # no robot given: no tendon to refuse
    assert why is None and type(law).__name__ == "PDLaw"


def test_whole_loop_law_failures_of_the_compiled_law(fourbar, monkeypatch):
    o = S.SimulationOptions(dt_control=H)
    c = PD(None, 1, H)
    runs = []

    def unsupported(controller, run=None):
        runs.append(run)
        raise laws.Unsupported("no such gains")

    monkeypatch.setattr(laws, "compiled_law", unsupported)
    ref = object()
    assert whole_loop_law(o, c, fake_step(), False, fourbar, ref) == (None, "pd's compiled law: no such gains")
    assert runs == [laws.Run(fourbar, ref, o)]
    monkeypatch.setattr(laws, "compiled_law", lambda controller, run=None: None)
    monkeypatch.setattr(laws.CompiledLaw, "unavailable_reason", lambda self: "its module is gone")
    assert whole_loop_law(o, c, fake_step(), False, fourbar) == (None, "pd's compiled law is unavailable: its module is gone")
    ff = SimpleNamespace(needs_feedforward=True)
    monkeypatch.setattr(laws, "compiled_law", lambda controller, run=None: ff)
    assert whole_loop_law(o, c, fake_step(), False, fourbar) == (
        None, "pd's compiled law needs the reference's precomputed tau_ff")
    assert whole_loop_law(o, c, fake_step(), True, fourbar) == (ff, None)


def test_a_law_that_honours_an_option_lifts_its_refusal_and_sets_the_projection(fourbar, monkeypatch):
    law = SimpleNamespace(needs_feedforward=False)
    monkeypatch.setattr(laws, "compiled_law", lambda controller, run=None: law)
    c = PD(None, 1, H)
    for honours, o, projection in (((), S.SimulationOptions(), None),
                                   (("project",), S.SimulationOptions(), 0),
                                   (("project", "extra_sensors"), S.SimulationOptions(project=True, extra_sensors=push), 2)):
        monkeypatch.setattr(laws, "entry", lambda controller: SimpleNamespace(honours=honours))
        s = fake_step()
        assert whole_loop_law(o, c, s, False, fourbar) == (law, None)
        assert s.handle.calls.get("set_projection") == projection
        s = fake_step(Handle(projection=False))  # a plant without a compiled projection
        assert whole_loop_law(o, c, s, False, fourbar) == (law, None) and "set_projection" not in s.handle.calls
    monkeypatch.setattr(laws, "entry", lambda controller: SimpleNamespace(honours=("project",)))
    assert whole_loop_law(S.SimulationOptions(extra_sensors=push), c, fake_step(), False, fourbar) == (
        None, "the compiled loop refuses the option extra_sensors (SimulationOptions.extra_sensors: a Python callable "
              "every control period)")


def two_task_fourbar():
    return fourbar_variant("two tasks", ('<task coordinates="" link="rocker">', '<task name="tip" frame="tip" '
                                         'coordinates="x z"/><task link="rocker" coordinates="">'),
                           ("</robot>", '<frame name="tip" link="coupler" xyz="1.0 0 0"/></robot>'))


@pytest.mark.parametrize("name", ["fourbar", "two tasks", "tip"])
def test_the_compiled_plant_step_is_the_python_one(name):
    robot = {"fourbar": lambda: pd.load("fourbar"), "two tasks": two_task_fourbar,
             "tip": lambda: fourbar_variant("tip", ('<task coordinates="" link="rocker">', '<task coordinates="x z" frame="tip">'),
                                            ("</robot>", '<frame name="tip" link="coupler" xyz="1.0 0 0"/></robot>'),
                                            ("<joint_coordinate", "<!--"), ('scale="1"/>', "-->"))}[name]()
    o = S.SimulationOptions(dt_control=3 * H, substeps=3, torque_limit=0.5, v_max=50.0)
    q0 = home(robot)
    _, J = closure.residual_and_jacobian(robot, robot.create_data(), q0)
    v0 = np.linalg.svd(J)[2][-1]
    mod, _ = engines._plant_module(True)
    compiled = CompiledPlantStep(mod, new_plant(robot, o), o, q0.copy(), v0.copy(), H, np.array([0.5]))
    python = PythonPlantStep(new_plant(robot, o), o, q0.copy(), v0.copy(), H, np.array([0.5]))
    q_array = compiled.q
    for k, tau in enumerate(([1.0], np.array([-0.2]), np.array([[0.3, 9.0]])[:, 0], np.array([2], dtype=int))):
        x_c, x_p = np.full(robot.n_task, np.nan), np.full(robot.n_task, np.nan)
        t = 0.1 + k * o.dt_control
        assert compiled.step(tau, x_c, t) and python.step(np.asarray(tau, float), x_p, t)
        np.testing.assert_allclose(x_c, x_p, rtol=0, atol=1e-13)
        np.testing.assert_allclose(compiled.q, python.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(compiled.v, python.v, rtol=0, atol=1e-10)
        np.testing.assert_array_equal(compiled.tau_applied, python.tau_applied)
        assert compiled.t_end == pytest.approx(t + 3 * H, abs=1e-15) and compiled.t_end == t + 3 * H
    assert compiled.q is q_array  # updated in place
    assert compiled.step(np.zeros(1), None, 1.0) and python.step(np.zeros(1), None, 1.0)
    np.testing.assert_allclose(compiled.v, python.v, rtol=0, atol=1e-10)
    q, v = home(robot), np.zeros(robot.nv)
    compiled.set_state(q, v)
    assert compiled.q is q_array and compiled.q.tolist() == q.tolist() and compiled.v.tolist() == [0.0] * robot.nv
    assert not compiled.step(np.zeros(1), None, 0.0) or np.abs(compiled.v).max() <= 50.0
    fast = CompiledPlantStep(mod, new_plant(robot, o), S.SimulationOptions(v_max=1e-9), q0.copy(), v0.copy(), H, None)
    assert not fast.step(np.zeros(1), np.zeros(robot.n_task), 0.0)
    assert fast.bare_step_seconds(3) > 0


def test_bare_step_seconds(fourbar, slotted, monkeypatch):
    q = home(fourbar)
    v = np.zeros(3)
    for plant in ("closed-chain", "reduced", plants.layout(fourbar, q).kind):
        seconds = engines.bare_step_seconds(fourbar, q, v, H, repeat=3, plant=plant)
        assert isinstance(seconds, float) and 0 < seconds < 1
    assert engines.bare_step_seconds(slotted, home(slotted), v, H, repeat=3) is None  # rows constraintDynamics lacks
    assert engines.bare_step_seconds(slotted, home(slotted), v, H, repeat=3, plant="reduced") > 0
    assert engines.bare_step_seconds(fourbar, q, v, H, repeat=3, plant="translating") is None  # a family that does not fit
    q_before = q.copy()
    engines.bare_step_seconds(fourbar, q, v, H, ForwardDynamicsSettings(), repeat=3)
    assert q.tolist() == q_before.tolist()  # on copies
    text = fourbar.urdf_text  # an open chain: any q is consistent, given as integers
    arm = fourbar_variant("arm", (text[text.index("<loop_closure"):text.index("</loop_closure>") + 15], ""))
    assert engines.bare_step_seconds(arm, [0, 1, 0], [0, 0, 0], H, repeat=3) > 0
    delta = pd.load("delta")  # the translating family reads the platform's orientation from q
    assert engines.bare_step_seconds(delta, home(delta), np.zeros(delta.nv), H, repeat=3, plant="translating") > 0
    seen = []
    monkeypatch.setattr(engines, "_plant_module", lambda closed_chain: seen.append(closed_chain) or (None, "gone"))
    assert engines.bare_step_seconds(fourbar, q, v, H, repeat=3) is None
    assert engines.bare_step_seconds(fourbar, q, v, H, repeat=3, plant="reduced") is None
    assert seen == [True, False]


class Phases:
    """A stand-in for the run's bound PhaseSchedule: switches at the given periods."""

    def __init__(self, periods, t_ref):
        self.at, self.t_ref, self.switched = set(periods), t_ref, []

    def periods(self, t_ref):
        return sorted(self.at)

    def due(self, t):
        return int(round(t / (self.t_ref[1] - self.t_ref[0]))) in self.at

    def switch_compiled(self, t, plant, payload):
        self.switched.append((t, payload))
        return SimpleNamespace(add_payload=plant.add_payload), SimpleNamespace(handle=f"stepper at {t}")


def fake_loop(run):
    loop = CompiledLoop.__new__(CompiledLoop)
    loop.handle = SimpleNamespace(set_stepper=lambda h: segments.append(("stepper", h)))
    loop.run, loop.k_done = run, 0
    segments = []
    return loop, segments


def test_run_all_cuts_at_every_1000th_period_the_payload_and_the_switches():
    t_ref = np.arange(2500) * 1e-3
    added, progress = [], []

    def run(k0, k1):
        segments.append((k0, k1))
        return -1

    loop, segments = fake_loop(run)
    payload = SimpleNamespace(time=t_ref[1500] - 1e-9)
    plant = SimpleNamespace(add_payload=lambda p: added.append((segments[-1][1], p)))
    phases = Phases([700, 1500], t_ref)
    assert loop.run_all(t_ref, plant, payload, lambda k, n: progress.append((k, n)), phases) == -1
    assert segments == [(0, 700), ("stepper", "stepper at 0.7000000000000001"), (700, 1000), (1000, 1500),
                        ("stepper", "stepper at 1.5"), (1500, 2000), (2000, 2500)]
    assert progress == [(0, 2500), (1000, 2500), (2000, 2500)]
    assert added == [(1500, payload)]
    assert phases.switched == [(t_ref[700], None), (t_ref[1500], payload)]  # the payload added first
    assert loop.k_done == 2000


def test_run_all_without_payload_or_phases_stops_at_a_divergence():
    t_ref = np.arange(2200) * 1e-3

    def run(k0, k1):
        segments.append((k0, k1))
        return 1234 if k1 == 2000 else -1

    loop, segments = fake_loop(run)
    assert loop.run_all(t_ref, None, None, None) == 1234
    assert segments == [(0, 1000), (1000, 2000)] and loop.k_done == 1000
    loop, segments = fake_loop(run)
    payload = SimpleNamespace(time=10.0)  # after the run: never added, no cut
    assert loop.run_all(t_ref[:900], SimpleNamespace(), payload, None) == -1 and segments == [(0, 900)]
    loop, segments = fake_loop(run)
    assert loop.run_all(t_ref[:900], SimpleNamespace(add_payload=lambda p: segments.append("payload")),
                        SimpleNamespace(time=-1.0), None) == -1
    assert segments == ["payload", (0, 900)]


@pytest.mark.parametrize("error, raised", [(RuntimeError("ClosureError: the loop opened"), ClosureError("the loop opened")),
                                           (RuntimeError("SingularityError: J is singular: here"),
                                            SingularityError("J is singular: here")),
                                           (RuntimeError("ValueError: other"), RuntimeError("ValueError: other")),
                                           (RuntimeError("no kind"), RuntimeError("no kind"))])
def test_a_compiled_laws_failure_is_raised_as_its_class(error, raised):
    def run(k0, k1):
        raise error

    loop, _ = fake_loop(run)
    with pytest.raises(type(raised)) as e:
        loop.run_all(np.arange(5) * 1e-3, None, None, None)
    assert type(e.value) is type(raised) and str(e.value) == str(raised)
    assert e.value.__cause__ is None and (e.value.__suppress_context__ or e.value is error)


def test_a_runtime_error_subclass_is_not_a_law_failure():
    class Other(RuntimeError):
        pass

    def run(k0, k1):
        raise Other("ClosureError: not the law's")

    loop, _ = fake_loop(run)
    with pytest.raises(Other):
        loop.run_all(np.arange(5) * 1e-3, None, None, None)


def test_closure_residuals_of_the_kept_configurations(fourbar):
    loop = CompiledLoop.__new__(CompiledLoop)
    q_closed = home(fourbar)
    loop.q_snap = np.array([q_closed, q_closed + 0.01, q_closed - 0.02])
    loop.L = {"closure_residual": np.full(250, np.nan)}
    rd = fourbar.create_data()
    loop.closure_residuals(fourbar, rd)
    res = loop.L["closure_residual"]
    for j, i in enumerate((0, 100, 200)):
        assert res[i] == np.linalg.norm(closure.residual(fourbar, rd, loop.q_snap[j]))
    assert np.isnan(res[1]) and np.isnan(res[199]) and res[100] > 1e-3
    views = []  # with phases: each on the view of the period it was kept at (row i: period i log_every)
    phases = SimpleNamespace(view_at=lambda k: views.append(k) or (fourbar, rd))
    loop.L["closure_residual"][:] = np.nan
    loop.closure_residuals(phased_fourbar(), None, 3, phases)
    assert views == [0, 300, 600]
    np.testing.assert_array_equal(loop.L["closure_residual"], res)
    loop.closure_residuals(phased_fourbar(), None, phases=phases)  # one logged row a period by default
    assert views[3:] == [0, 100, 200]


def pose_tip_fourbar():
    """The four-bar whose task is the coupler tip's x, z and pitch (position and rotation coordinates)."""
    return fourbar_variant("pose tip", ('<task coordinates="" link="rocker">', '<task coordinates="x z pitch" frame="tip">'),
                           ("</robot>", '<frame name="tip" link="coupler" xyz="1.0 0 0"/></robot>'),
                           ("<joint_coordinate", "<!--"), ('scale="1"/>', "-->"))


CORE_LAWS = [e.controller for e in laws.registered() if e.extension is None and e.model is None]


@pytest.mark.parametrize("robot_name, law", [("fourbar", cls) for cls in CORE_LAWS] + [("pose tip", PD)],
                         ids=lambda x: getattr(x, "name", x))
def test_the_compiled_loop_is_the_python_loop(robot_name, law):
    """Each core compiled law (its signals logged, the reference's tau_ff given) on the four-bar, and PD on
    a task of positions and a rotation, with noisy, quantised, differenced sensors, two substeps, a torque
    limit, friction, a payload and log_every: the whole compiled loop against the Python loop."""
    from parallel_dyn.nominal import ClosedChainModel
    robot = pd.load("fourbar") if robot_name == "fourbar" else pose_tip_fourbar()
    steps, dt = 150, 1e-4
    q = home(robot)
    t = np.arange(steps) * dt
    qa = q[robot.idx_qa] + 0.05 * np.sin(200 * t)[:, None]
    ref = SimpleNamespace(t=t, qa=qa, va=np.gradient(qa, dt, axis=0), aa=np.zeros_like(qa),
                          tau_ff=0.05 * np.cos(100 * t)[:, None])
    opts = dict(dt_control=dt, substeps=2, torque_limit=1.0, plant="closed-chain", log_every=3,
                sensors=S.Sensors(counts_per_rev=4096, velocity="difference", velocity_cutoff_hz=200.0, noise_std=1e-4),
                friction=S.Friction.for_robot(robot, actuated=(0.05, 0.02)), seed=5,
                payload=S.Payload(time=0.005, mass=0.3))
    logs = {e: S.simulate(robot, law({"Kp": 300.0, "Kd": 10.0} if law is PD else None, 1, dt, ClosedChainModel(robot)),
                          ref, S.SimulationOptions(engine=e, **opts),
                          q0=q, v0=np.zeros(3)) for e in ("python", "native")}
    assert logs["native"].metadata["engine"] == "native-loop"
    assert logs["native"].signals.keys() == logs["python"].signals.keys()
    assert law.has_signals() == any(k.startswith("ctrl_") for k in logs["python"].signals)
    for k, a in logs["python"].signals.items():
        np.testing.assert_allclose(logs["native"][k], a, rtol=0, atol=1e-10 * max(1.0, np.abs(a).max()), err_msg=k)
    assert np.ptp(logs["python"]["x"], axis=0).min() > 1e-6  # every task coordinate moves
    assert np.abs(logs["python"]["tau"]).max() == 1.0 or law is not PD  # the limit is reached
    assert dataclasses.asdict(opts["sensors"])["noise_std"] > 0
