"""Every option field of the simulator and every controller with a compiled form, on the compiled
engines: honoured (the same log as the Python loop, bitwise, or to 1e-12 where libm's tanh or a
summation order differs) or refused (engine='native' raises an InputError naming the option, 'auto'
falls back), as simulation/engines.py lists them. A field added later fails here until it is listed
there and given a variant below."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import phased_fourbar
from parallel_dyn import closure, controllers as ctl, load, native, simulation as S
from parallel_dyn.controllers.pd import PD
from parallel_dyn.errors import InputError, SimulationDiverged
from parallel_dyn.native import laws
from parallel_dyn.simulation import engines

DT = 1e-4
STEPS = 60
TABLES = [(S.SimulationOptions, engines.PLANT_STEP), (S.SimulationOptions, engines.WHOLE_LOOP),
          (S.Sensors, engines.SENSORS), (S.Friction, engines.FRICTION), (S.Payload, engines.PAYLOAD)]


@pytest.fixture(scope="module", autouse=True)
def built():
    assert native.available(), native.unavailable_reason()


class PythonPD(PD):
    """PD's law without a compiled form (the table is keyed by exact class): runs in Python under the
    compiled plant step."""


def wobble(robot, steps=STEPS, dt=DT, amp=0.02):
    q = closure.solve_closure(robot, robot.create_data(), robot.q_home)
    k = np.arange(steps)[:, None]
    qa = q[robot.idx_qa] + amp * np.sin(40 * dt * k + np.arange(robot.n_act))
    va = np.gradient(qa, dt, axis=0)
    return q, SimpleNamespace(t=np.arange(steps) * dt, qa=qa, va=va, aa=np.gradient(va, dt, axis=0))


class RobotFriction:
    """A Friction on the actuated joints of the robot the variant runs on (its arrays have the robot's
    size), with `kw` replaced."""

    def __init__(self, **kw):
        self.kw = kw

    def __call__(self, robot):
        return dataclasses.replace(S.Friction.for_robot(robot, actuated=(0.5, 0.2)), **self.kw)


def pay(**kw):
    return dataclasses.replace(S.Payload(time=0.003, mass=0.5, inertia=1e-3 * np.eye(3)), **kw)


# field -> (robot name or a function returning the robot, options of the context, the field's
# non-default value(s) on top of them)
VARIANTS = {
    "dt_control": ("fourbar", {}, {"dt_control": 2e-4}),
    "substeps": ("fourbar", {}, {"substeps": 3}),
    "torque_limit": ("fourbar", {}, {"torque_limit": 1e-3}),
    "friction": ("fourbar", {}, {"friction": RobotFriction()}),
    "sensors": ("fourbar", {}, {"sensors": S.Sensors(counts_per_rev=4096)}),
    "disturbance": ("fourbar", {}, {"disturbance": lambda t: np.full(3, 0.01)}),
    "task_wrench": ("fourbar", {}, {"task_wrench": lambda t: [1.0, 0.0, -1.0, 0.0, 0.1, 0.0]}),
    "extra_sensors": ("fourbar", {}, {"extra_sensors": lambda q, v: {"q": q}}),
    "payload": ("fourbar", {}, {"payload": pay()}),
    "baumgarte": ("fourbar", {}, {"baumgarte": (1e2, 20.0)}),
    "proximal": ("fourbar", {}, {"proximal": (1e-10, 1e-3, 1e-4, 1)}),
    "project": ("fourbar", {"baumgarte": (0.0, 0.0)}, {"project": True}),
    "engine": None,  # the engine field is what this file varies
    "python_law": ("fourbar", {}, {"python_law": True}),
    "plant": None,  # the Python loop has the closed-chain plant only: tests/test_reduced_plant.py compares them
    "v_max": ("fourbar", {}, {"v_max": 1e-3}),
    "seed": ("fourbar", {"sensors": S.Sensors(noise_std=1e-4)}, {"seed": 3}),
    "log_every": ("fourbar", {}, {"log_every": 7}),
    "log_state": ("fourbar", {}, {"log_state": False}),
    "Sensors.counts_per_rev": ("fourbar", {}, {"sensors": S.Sensors(counts_per_rev=4096)}),
    "Sensors.counts_per_m": ("gough_stewart", {}, {"sensors": S.Sensors(counts_per_m=2e4)}),
    "Sensors.velocity": ("fourbar", {}, {"sensors": S.Sensors(velocity="difference")}),
    "Sensors.velocity_cutoff_hz": ("fourbar", {"sensors": S.Sensors(velocity="difference")},
                                   {"sensors": S.Sensors(velocity="difference", velocity_cutoff_hz=80.0)}),
    "Sensors.noise_std": ("fourbar", {}, {"sensors": S.Sensors(noise_std=1e-4)}),
    "Friction.viscous": ("fourbar", {"friction": RobotFriction()},
                         {"friction": RobotFriction(viscous=2.0 * np.ones(3))}),
    "Friction.coulomb": ("fourbar", {"friction": RobotFriction()},
                         {"friction": RobotFriction(coulomb=np.ones(3))}),
    "Friction.v_smooth": ("fourbar", {"friction": RobotFriction()},
                          {"friction": RobotFriction(v_smooth=0.1)}),
    "Payload.time": ("fourbar", {"payload": pay()}, {"payload": pay(time=0.0)}),
    "Payload.mass": ("fourbar", {"payload": pay()}, {"payload": pay(mass=2.0)}),
    "Payload.inertia": ("fourbar", {"payload": pay()}, {"payload": pay(inertia=0.5 * np.eye(3))}),
    "Payload.com": ("fourbar", {"payload": pay()}, {"payload": pay(com=np.array([0.0, 0.0, 0.3]))}),
    "base_acceleration": ("fourbar", {}, {"base_acceleration": lambda t: np.array([1.0, 0.0, -2.0 * t])}),
    "phases": (phased_fourbar, {}, {"phases": (S.PhaseSwitch(0.003, "open"),)}),
}
NO_EFFECT_ON_PD = {"extra_sensors", "python_law"}  # the PD law ignores the extra sensors; its two forms agree


def options(robot, kwargs, engine):
    """SimulationOptions from the variant's kwargs (a RobotFriction made for the robot)."""
    kw = {k: v(robot) if isinstance(v, RobotFriction) else v for k, v in kwargs.items()}
    kw.setdefault("dt_control", DT)
    return S.SimulationOptions(engine=engine, **{"plant": "closed-chain", **kw})  # the engines' parity: one plant


def run(name, kwargs, engine, law=PD, tau_ff=False):
    """The log (or the divergence message) of a short run of `law` on robot `name`."""
    r = name() if callable(name) else load(name)
    o = options(r, kwargs, engine)
    q0, ref = wobble(r, dt=o.dt_control)
    if tau_ff:
        ref.tau_ff = np.full_like(ref.qa, 0.01)
    c = law(None, r.n_act, o.dt_control, ZERO_MODEL)
    try:
        return S.simulate(r, c, ref, o, q0=q0, v0=np.zeros(r.nv))
    except SimulationDiverged as e:
        return str(e)


def assert_same(a, b, tol):
    if isinstance(a, str) or isinstance(b, str):
        assert a == b
        return
    assert a.signals.keys() == b.signals.keys()
    for k in a.signals:
        if tol == 0:
            np.testing.assert_array_equal(b[k], a[k], err_msg=k)
        else:
            assert np.abs(b[k] - a[k]).max() <= tol * max(1.0, np.abs(a[k]).max()), k


def differs(a, b):
    if isinstance(a, str) or isinstance(b, str):
        return a != b
    return a.signals.keys() != b.signals.keys() or any(
        a[k].shape != b[k].shape or not np.array_equal(a[k], b[k]) for k in a.signals)


class _ZeroModel:
    def dynamics(self, qa, va):
        n = len(qa)
        return np.eye(n), np.zeros(n), np.zeros(n)


ZERO_MODEL = _ZeroModel()


def test_every_field_is_listed_by_the_engines_and_has_a_variant():
    for cls, table in TABLES:
        fields = {f.name for f in dataclasses.fields(cls)}
        assert fields == set(table), f"{cls.__name__}: listed neither honoured nor refused: {fields - set(table)}; " \
                                     f"listed but gone: {set(table) - fields}"
        assert all(why == engines.HONOURED or (isinstance(why, str) and why) for why in table.values())
    prefixed = {f"{cls.__name__}.{f.name}" for cls, _ in TABLES[2:] for f in dataclasses.fields(cls)}
    assert set(VARIANTS) == {f.name for f in dataclasses.fields(S.SimulationOptions)} | prefixed


CASES = [k for k, v in VARIANTS.items() if v is not None]


@pytest.mark.parametrize("field", CASES)
def test_each_option_is_honoured_or_refused(field):
    name, context, change = VARIANTS[field]
    part, _, _ = field.partition(".")
    top = {"Sensors": "sensors", "Friction": "friction", "Payload": "payload"}.get(part, field)  # its option
    kwargs = {**context, **change}
    tol = 1e-12 if "friction" in kwargs else 0  # libm's tanh against numpy's
    py = run(name, kwargs, "python")
    if field not in NO_EFFECT_ON_PD:
        assert differs(py, run(name, context, "python")), f"the variant of {field} changes nothing"
    step_why, loop_why = engines.PLANT_STEP[top], engines.WHOLE_LOOP[top]
    for law, table_why, engine_name in ((PythonPD, step_why, "native"), (PD, loop_why, "native-loop")):
        if step_why != engines.HONOURED:  # refused by the plant step: an error, or Python under auto
            with pytest.raises(InputError, match=rf"cannot honour the option {top} "):
                run(name, kwargs, "native", law)
            auto = run(name, kwargs, "auto", law)
            assert auto.metadata["engine"] == "python" and f"option {top} " in auto.metadata["engine_reason"]
            assert_same(py, auto, 0)
            continue
        compiled = run(name, kwargs, "native", law)
        if not isinstance(compiled, str):
            expected = engine_name if table_why == engines.HONOURED else "native"  # the loop falls back
            assert compiled.metadata["engine"] == expected, (field, law.__name__)
            if law is PD and table_why != engines.HONOURED:
                assert f"compiled loop refuses the option {top} " in compiled.metadata["engine_reason"]
        assert_same(py, compiled, tol)


def test_another_friction_law_is_refused():
    class Stiction(S.Friction):
        def __call__(self, v):
            return super().__call__(v) + 0.01

    r = load("fourbar")
    kwargs = {"friction": Stiction(np.zeros(r.nv), np.zeros(r.nv))}
    with pytest.raises(InputError, match="cannot honour the option friction .*Stiction"):
        run("fourbar", kwargs, "native")
    assert run("fourbar", kwargs, "auto").metadata["engine"] == "python"


@pytest.mark.parametrize("cls", [e.controller for e in laws.registered() if e.extension is None and e.model is None],
                         ids=lambda c: c.name)
def test_each_compiled_law_equals_its_python_law(cls):
    """The whole compiled loop against the Python loop for every core law with a C++ form (registered
    under its name; a case's law, for its own model, is compared in its case's tests); a law that needs a
    precomputed feed-forward falls back to the compiled plant step without one, with the Python law."""
    assert ctl.get(cls.name) is cls
    opts = {"sensors": S.Sensors(counts_per_rev=4096, velocity="difference", noise_std=1e-5), "substeps": 2}
    needs_ff = laws.compiled_law(cls(None, 1, DT, ZERO_MODEL)).needs_feedforward
    for tau_ff in (True, False):
        py = run("fourbar", opts, "python", cls, tau_ff)
        compiled = run("fourbar", opts, "native", cls, tau_ff)
        assert compiled.metadata["engine"] == ("native" if needs_ff and not tau_ff else "native-loop")
        assert (compiled.metadata["engine_reason"] is None) == (compiled.metadata["engine"] == "native-loop")
        assert_same(py, compiled, 1e-12)  # (matrix products in another order than BLAS)
        if cls.has_signals():
            assert any(k.startswith("ctrl_") for k in compiled.signals)


def test_laws_without_compiled_form_run_in_python_under_the_compiled_plant_step():
    for name in ("pd_gravity", "computed_torque", "sliding_mode"):
        cls = ctl.get(name)
        assert not laws.has_compiled_form(cls(None, 1, DT, ZERO_MODEL))
        py, compiled = run("fourbar", {}, "python", cls), run("fourbar", {}, "native", cls)
        assert compiled.metadata["engine"] == "native"
        assert_same(py, compiled, 0)
