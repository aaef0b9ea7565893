"""parallel_dyn.simulation.loop against its mutmut mutants (pyproject.toml [tool.mutmut]).

The Python loop is checked against a second loop written here from `simulate`'s docstring: each period
the sensors read the state at its start, the law gets them with the period's reference row (task rows
and tau_ff when given) and the extra sensors, its efforts are held over the plant's period
(`PythonPlantStep`, tests/test_mutants_simulation_plant.py), the state at the start is logged (one
period in `log_every`), a payload joins the plant from the first period at or after its time, the
projection follows each period. The run starts on the reference (its closure guess kept) or on q0, v0;
the first difference velocity sees the initial velocity. A divergence or Ctrl-C hands back the periods
done; every refusal is checked word for word."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

import parallel_dyn as pd
from conftest import belt_fourbar, fourbar_variant
from parallel_dyn import closure, kinematics as K, simulation as S
from parallel_dyn.controllers.base import Controller, Reference
from parallel_dyn.dynamics import ForwardDynamicsSettings
from parallel_dyn.errors import InputError, SimulationDiverged
from parallel_dyn.simulation.loop import Q0_CLOSURE_TOL
from parallel_dyn.simulation.plant import Plant, PythonPlantStep, project_state
from parallel_dyn.simulation.sensors import Encoders

DT = 1e-3


@dataclasses.dataclass
class Gains:
    kp: float = 40.0
    kd: float = 2.0
    stop_at: int = -1  # the call that raises `stop` (-1: none)
    stop: type = KeyboardInterrupt
    nan_at: int = -1  # the call that returns NaN efforts

    def validate(self, n_act, dt):
        pass


class Recorder(Controller):
    """A PD law on the reference (plus its tau_ff) that records what it is given, with a signal."""

    name = "recorder"
    Params = Gains

    def reset(self):
        self.calls, self.resets = [], getattr(self, "resets", 0) + 1
        self.e = np.zeros(self.n_act)

    def _compute(self, t, qa, va, ref):
        self.calls.append(SimpleNamespace(t=t, qa=qa.copy(), va=va.copy(), ref=ref, extra=self._extra))
        k = len(self.calls) - 1
        if k == self.params.stop_at:
            raise self.params.stop("stop")
        self.e[:] = ref.qa - qa
        self._tau[:] = self.params.kp * self.e + self.params.kd * (ref.va - va)
        if ref.tau_ff is not None:
            self._tau += ref.tau_ff
        if k == self.params.nan_at:
            self._tau[:] = np.nan
        return self._tau

    def _signals(self):
        return {"e": self.e}


def wobble(robot, steps, dt=DT, amp=0.05, task=False, tau_ff=False):
    """A sine reference about the assembled home, its closure guesses (q) and, optionally, task rows."""
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    t = np.arange(steps) * dt
    qa = robot.actuated_positions(q) + amp * np.sin(30 * t)[:, None]
    va = amp * 30 * np.cos(30 * t)[:, None] * np.ones(robot.n_act)
    ref = SimpleNamespace(t=t, qa=qa, va=va, aa=-amp * 900 * np.sin(30 * t)[:, None] * np.ones(robot.n_act),
                          q=np.tile(q, (steps, 1)))
    if task:
        ref.x, ref.xd, ref.xdd = (np.outer(np.sin(t + c), np.ones(robot.n_task)) for c in (0.0, 1.0, 2.0))
    if tau_ff:
        ref.tau_ff = 0.1 * np.cos(t)[:, None] * np.ones(robot.n_act)
    return ref


def reference_loop(robot, controller, ref, o, q0, v0, payload_at=None):
    """The closed loop written from simulate's docstring, every period logged: (rows of qa, va, qa_meas,
    va_meas, tau, x, q, v, ctrl e)."""
    plant = Plant(robot, ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal))
    h = o.dt_control / o.substeps
    limit = None if o.torque_limit is None else np.broadcast_to(np.asarray(o.torque_limit, float), (robot.n_act,))
    step = PythonPlantStep(plant, o, np.array(q0, float), np.array(v0, float), h, limit)
    enc = Encoders(o.sensors, robot, plant.model, o.dt_control, np.random.default_rng(o.seed))
    rd = robot.create_data()
    controller.reset()
    q, v = step.q, step.v
    vm = robot.S @ v
    qm_prev = enc.measure(robot.actuated_positions(q) - vm * o.dt_control)
    rows = []
    for k, t in enumerate(ref.t):
        if payload_at == k:
            plant.add_payload(o.payload)
        qa, va = robot.Sq @ q, robot.S @ v
        qm = enc.measure(qa)
        vm = enc.velocity(vm, qm, qm_prev, va)
        qm_prev = qm
        task = [a[k] for a in (ref.x, ref.xd, ref.xdd)] if hasattr(ref, "xdd") else []
        r = Reference(ref.qa[k], ref.va[k], ref.aa[k], *task)
        if getattr(ref, "tau_ff", None) is not None:
            r.tau_ff = ref.tau_ff[k]
        extra = None if o.extra_sensors is None else o.extra_sensors(q.copy(), v.copy())
        tau = controller.compute_trusted(t, qm, vm, r, extra)
        e = controller.e.copy()
        x = np.empty(robot.n_task)
        step.step(tau, x, t)
        rows.append([np.array(a) for a in (qa, va, qm, vm, step.tau_applied, x, q, v, e)])  # (copies of buffers)
        q, v = step.q, step.v
        if o.project:
            q, v = project_state(robot, rd, q, v)
            step.set_state(q, v)
    return [np.array(c) for c in zip(*rows)]


NAMES = ("qa", "va", "qa_meas", "va_meas", "tau", "x", "q", "v", "ctrl_e")


def assert_log_is(log, rows, every=1):
    for name, a in zip(NAMES, rows):
        np.testing.assert_array_equal(log[name], a[::every], err_msg=name)


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")


def start(robot, ref):
    q0 = K.complete_configuration(robot, robot.create_data(), ref.qa[0], q_guess=ref.q[0])
    return q0, K.velocity_map(robot, robot.create_data(), q0) @ ref.va[0]


def python_options(**kw):
    return S.SimulationOptions(**{"dt_control": DT, "engine": "python", **kw})


@pytest.mark.parametrize("kw", [{}, {"substeps": 2, "torque_limit": 0.5, "friction": S.Friction(np.full(3, 0.1), np.full(3, 0.05)),
                                     "sensors": S.Sensors(counts_per_rev=4096, velocity="difference", noise_std=1e-4),
                                     "seed": 4},
                                {"project": True, "baumgarte": (0.0, 0.0), "substeps": 3}])
def test_the_python_loop_is_sensors_law_plant_in_that_order(fourbar, kw):
    ref = wobble(fourbar, 30, task=True, tau_ff=True)
    o = python_options(**kw)
    c = Recorder(None, 1, DT)
    log = S.simulate(fourbar, c, ref, o)
    calls = c.calls
    rows = reference_loop(fourbar, Recorder(None, 1, DT), ref, o, *start(fourbar, ref))
    assert_log_is(log, rows)
    np.testing.assert_array_equal(log.t, ref.t)
    assert [k.t for k in calls] == list(ref.t) and c.resets == 2  # built, then reset by the run
    for k, call in enumerate(calls):
        r = call.ref
        for name in ("qa", "va", "aa", "tau_ff"):
            np.testing.assert_array_equal(getattr(r, name), getattr(ref, name)[k])
        for name, a in (("x", ref.x), ("xd", ref.xd), ("xdd", ref.xdd)):
            np.testing.assert_array_equal(getattr(r, name), a[k])
        assert call.extra == {}
    assert log.metadata["engine"] == "python" and log.metadata["engine_reason"] == "engine='python'"
    assert log.metadata["plant"] == "closed-chain"
    wall = log.metadata["wall_time_s"]  # the run's own wall time, and the real-time factor of its 30 ms
    assert 0 < wall < 60 and log.metadata["real_time_factor"] == pytest.approx(30 * DT / wall, rel=1e-12)
    if not kw:  # exact sensors: the law sees the true state; the reference is logged
        np.testing.assert_array_equal(log["qa_meas"], log["qa"])
        np.testing.assert_array_equal(log["qa_ref"], ref.qa)
        np.testing.assert_array_equal(log["x_ref"], ref.x)


def test_log_every_keeps_every_nth_period_and_the_closure_residual_every_100th_row(fourbar):
    ref = wobble(fourbar, 205)
    o = python_options(log_every=2)
    log = S.simulate(fourbar, Recorder(None, 1, DT), ref, o)
    rows = reference_loop(fourbar, Recorder(None, 1, DT), ref, o, *start(fourbar, ref))
    assert len(log.t) == 103
    assert_log_is(log, rows, 2)
    np.testing.assert_array_equal(log.t, ref.t[::2])
    rd = fourbar.create_data()
    for i in (0, 100):
        assert log["closure_residual"][i] == np.linalg.norm(closure.residual(fourbar, rd, log["q"][i]))
    assert log["closure_residual"][100] != log["closure_residual"][0]
    log3 = S.simulate(fourbar, Recorder(None, 1, DT), wobble(fourbar, 7), python_options(log_every=3, log_state=False))
    assert len(log3.t) == 3 and "q" not in log3.signals and log3["qa"].shape == (3, 1)


def test_a_reference_without_task_rows_or_tau_ff_reaches_the_law_as_none(fourbar):
    for rows in (("x",), ("x", "xd"), ("xdd",), ("xd", "xdd")):  # task rows without all of x, xd, xdd: not given
        ref = wobble(fourbar, 5)
        for name in rows:
            setattr(ref, name, np.zeros((5, 1)))
        c = Recorder(None, 1, DT)
        S.simulate(fourbar, c, ref, python_options())
        assert all(k.ref.x is None and k.ref.xd is None and k.ref.tau_ff is None for k in c.calls)


def test_a_reference_of_integers_reaches_the_law_and_the_log_as_floats(fourbar):
    n = 4
    ints = np.zeros((n, 1), dtype=int)
    ref = SimpleNamespace(t=np.arange(n) * DT, qa=ints, va=ints, aa=ints, tau_ff=ints, x=ints, xd=ints, xdd=ints)
    c = Recorder(None, 1, DT)
    log = S.simulate(fourbar, c, ref, python_options())
    for k in c.calls:
        for name in ("qa", "va", "aa", "tau_ff", "x", "xd", "xdd"):
            assert getattr(k.ref, name).dtype == np.float64, name
    assert log["qa_ref"].dtype == log["va_ref"].dtype == np.float64


def test_auto_runs_the_reduced_plant_and_the_whole_compiled_loop_where_it_can(fourbar):
    from parallel_dyn.controllers.pd import PD
    from parallel_dyn.simulation import plants
    ref = wobble(fourbar, 5)
    log = S.simulate(fourbar, PD(None, 1, DT), ref, S.SimulationOptions(dt_control=DT))
    m = log.metadata
    assert (m["engine"], m["engine_reason"], m["plant"], m["plant_reason"]) == ("native-loop", None, "reduced", None)
    assert m["plant_family"] == plants.layout(fourbar, start(fourbar, ref)[0]).kind
    belt = belt_fourbar()
    ref = wobble(belt, 5)
    log = S.simulate(belt, PD(None, 1, DT), ref, S.SimulationOptions(dt_control=DT, plant="closed-chain"), q0=ref.q[0],
                     v0=np.zeros(3))
    assert log.metadata["engine"] == "native"
    assert log.metadata["engine_reason"] == "a tendon actuator: the compiled loop reads one joint per actuator"


def test_the_run_starts_on_the_reference_or_on_q0_v0(fourbar):
    ref = wobble(fourbar, 4)
    rd = fourbar.create_data()
    other = K.complete_configuration(fourbar, rd, ref.qa[0], q_guess=np.array([ref.qa[0, 0], -1.0, -1.0]))
    assert np.abs(other - ref.q[0]).max() > 0.5  # the other assembly mode
    for guess in (ref.q[0], other):
        ref.q = np.array([guess, ref.q[0] + other - guess, guess, guess])  # the first row is the guess
        log = S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options())
        q0 = K.complete_configuration(fourbar, rd, ref.qa[0], q_guess=guess)
        np.testing.assert_array_equal(log["q"][0], q0)
        np.testing.assert_array_equal(log["v"][0], K.velocity_map(fourbar, rd, q0) @ ref.va[0])
    del ref.q
    log = S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options())
    np.testing.assert_array_equal(log["q"][0], K.complete_configuration(fourbar, fourbar.create_data(), ref.qa[0]))
    q0, v0 = other, K.velocity_map(fourbar, rd, other) @ np.array([0.3])
    log = S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options(), q0=list(q0), v0=list(v0))
    np.testing.assert_array_equal(log["q"][0], q0)
    np.testing.assert_array_equal(log["v"][0], v0)


def test_the_first_difference_velocity_sees_the_initial_velocity(fourbar):
    ref = wobble(fourbar, 3)
    o = python_options(sensors=S.Sensors(velocity="difference", velocity_cutoff_hz=1e6))
    log = S.simulate(fourbar, Recorder(None, 1, DT), ref, o)
    assert abs(log["va"][0, 0]) > 1.0
    np.testing.assert_allclose(log["va_meas"][0], log["va"][0], rtol=1e-9)


def test_a_tendon_is_sensed_and_driven_through_s():
    belt = belt_fourbar()
    ref = wobble(belt, 6)
    rd = belt.create_data()
    q0 = ref.q[0]
    _, J = closure.residual_and_jacobian(belt, rd, q0)
    v0 = np.linalg.svd(J)[2][-1]  # along the loop
    o = python_options(sensors=S.Sensors(velocity="difference", velocity_cutoff_hz=1e6))
    c = Recorder(None, 1, DT)
    log = S.simulate(belt, c, ref, o, q0=q0, v0=v0)
    rows = reference_loop(belt, Recorder(None, 1, DT), ref, o, q0, v0)
    assert_log_is(log, rows)
    np.testing.assert_allclose(log["qa"][:, 0], log["q"][:, 0] + 0.5 * log["q"][:, 1], rtol=1e-15)
    np.testing.assert_allclose(log["va"][:, 0], log["v"][:, 0] + 0.5 * log["v"][:, 1], rtol=1e-15)
    np.testing.assert_allclose(log["va_meas"][0], belt.S @ v0, rtol=1e-9)


def test_the_extra_sensors_see_copies_of_the_state(fourbar):
    seen = []

    def extra(q, v):
        seen.append((q.copy(), v.copy()))
        q[:], v[:] = np.nan, np.nan  # copies: the run goes on
        return {"k": len(seen)}

    ref = wobble(fourbar, 5)
    c = Recorder(None, 1, DT)
    log = S.simulate(fourbar, c, ref, python_options(extra_sensors=extra))
    assert [k.extra for k in c.calls] == [{"k": i} for i in range(1, 6)]
    np.testing.assert_array_equal(np.array([s[0] for s in seen]), log["q"])
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), log["v"])


def test_the_payload_joins_from_the_first_period_at_its_time(fourbar):
    ref = wobble(fourbar, 8)
    for time, k in ((ref.t[3], 3), (ref.t[3] + 1e-9, 4), (-1.0, 0)):
        o = python_options(payload=S.Payload(time=time, mass=2.0, com=[0.3, 0.0, 0.0]))
        log = S.simulate(fourbar, Recorder(None, 1, DT), ref, o)
        assert_log_is(log, reference_loop(fourbar, Recorder(None, 1, DT), ref, o, *start(fourbar, ref), payload_at=k))


def test_progress_every_1000_periods_and_at_the_end(fourbar):
    calls = []
    ref = wobble(fourbar, 2001)
    S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options(log_every=500, log_state=False),
               progress=lambda k, n: calls.append((k, n)))
    assert calls == [(0, 2001), (1000, 2001), (2000, 2001), (2001, 2001)]


def test_default_options_run_every_100_us(fourbar):
    ref = wobble(fourbar, 3, dt=1e-4)
    log = S.simulate(fourbar, Recorder(None, 1, 1e-4), ref)
    assert log.metadata["options"]["dt_control"] == 1e-4
    with pytest.raises(InputError, match=r"^reference must be sampled at the control period 0.0001 s$"):
        S.simulate(fourbar, Recorder(None, 1, 1e-4), wobble(fourbar, 3))
    with pytest.raises(InputError, match=r"^SimulationOptions.substeps must be an integer >= 1, got 0$"):
        S.simulate(fourbar, Recorder(None, 1, DT), wobble(fourbar, 3), python_options(substeps=0))


def refusal(robot, ref, controller=None, o=None, **kw):
    with pytest.raises(InputError) as e:
        S.simulate(robot, controller or Recorder(None, robot.n_act, DT), ref, o or python_options(), **kw)
    return str(e.value)


def test_bad_runs_are_refused_naming_what_is_wrong(fourbar):
    assert refusal(fourbar, wobble(fourbar, 1)) == ("reference has 1 sample(s); a simulation needs at least 2 control "
                                                   "periods")
    assert len(S.simulate(fourbar, Recorder(None, 1, DT), wobble(fourbar, 2), python_options()).t) == 2
    ref = wobble(fourbar, 4)
    ref.t = [0.0, 1e-3, None, 3e-3]  # a missing time is not a sample
    assert refusal(fourbar, ref) == "reference must be sampled at the control period 0.001 s"
    ref = wobble(fourbar, 4)
    ref.t = ref.t * (1 + 2e-6)
    assert refusal(fourbar, ref) == "reference must be sampled at the control period 0.001 s"
    ref.t = np.arange(4) * DT * (1 + 5e-7)  # within rtol 1e-6
    S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options())
    assert refusal(fourbar, wobble(fourbar, 4), Recorder(None, 2, DT)) == \
        "controller has 2 actuators, plant 'fourbar' has 1"
    assert refusal(fourbar, wobble(fourbar, 4), Recorder(None, 1, DT * (1 + 2e-9))) == \
        ("controller 'recorder' was built for dt = 0.001000000002 s but runs every 0.001 s (its filters and "
         "adaptation laws depend on dt)")
    S.simulate(fourbar, Recorder(None, 1, DT * (1 + 5e-10)), wobble(fourbar, 4), python_options())
    ref = wobble(fourbar, 4, dt=1e-7)  # (a relative tolerance: numpy's default atol 1e-8 s would pass 1e-7 s as 1.05e-7 s)
    assert refusal(fourbar, ref, Recorder(None, 1, 1.05e-7), python_options(dt_control=1e-7)) == \
        ("controller 'recorder' was built for dt = 1.05e-07 s but runs every 1e-07 s (its filters and adaptation laws "
         "depend on dt)")
    for name in ("qa", "va", "aa", "tau_ff"):
        ref = wobble(fourbar, 4, tau_ff=True)
        setattr(ref, name, np.zeros((4, 2)))
        assert refusal(fourbar, ref) == f"reference {name}: expected shape (4, 1), got (4, 2)"
        setattr(ref, name, np.zeros(4))
        assert refusal(fourbar, ref) == f"reference {name}: expected shape (4, 1), got (4,)"
        a = np.zeros((4, 1))
        a[2, 0] = np.inf
        setattr(ref, name, a)
        assert refusal(fourbar, ref) == f"reference {name}: non-finite value at sample 2 (t = 0.002 s)"
        setattr(ref, name, [[0.0], [0.0], [0.0], [None]])  # a missing value: not a number
        assert refusal(fourbar, ref) == f"reference {name}: non-finite value at sample 3 (t = 0.003 s)"


def test_a_start_off_the_closure_manifold_is_refused(fourbar):
    ref = wobble(fourbar, 3)
    q, rd = ref.q[0], fourbar.create_data()
    r1 = np.abs(closure.residual(fourbar, rd, q + np.array([0.0, 1e-3, 0.0]))).max()  # linear in a small offset
    for scale, refused in ((0.9, False), (1.1, True)):
        q0 = q + np.array([0.0, 1e-3 * scale * Q0_CLOSURE_TOL / r1, 0.0])
        r = np.abs(closure.residual(fourbar, rd, q0)).max()
        if refused:
            assert refusal(fourbar, ref, q0=q0) == (f"q0 is off the closure manifold of fourbar: residual {r:.3g} at "
                                                    f"closure 'loop' (> 1e-06); close it first (closure.solve_closure)")
        else:
            S.simulate(fourbar, Recorder(None, 1, DT), ref, python_options(), q0=q0)
    delta = pd.load("delta")  # six closures: the worst one is named
    ref3, rd3 = wobble(delta, 3), delta.create_data()
    q0 = ref3.q[0].copy()
    q0[delta.joint_q_index("bar2a_u1")] += 1e-3
    per_closure = {c.spec.name: np.abs(closure.residual(delta, rd3, q0)[c.rows]).max() for c in delta.closures}
    worst = max(per_closure, key=per_closure.get)
    assert worst != delta.closures[0].spec.name and per_closure[worst] > 2 * Q0_CLOSURE_TOL
    assert refusal(delta, ref3, Recorder(None, 3, DT), q0=q0) == (
        f"q0 is off the closure manifold of delta: residual {per_closure[worst]:.3g} at closure {worst!r} (> 1e-06); "
        f"close it first (closure.solve_closure)")
    assert refusal(fourbar, ref, q0=q[:2]) == "q0: expected a vector of length 3, got shape (2,)"
    assert refusal(fourbar, ref, v0=np.zeros(2)) == "v0: expected a vector of length 3, got shape (2,)"


def test_an_open_chain_start_is_never_off_a_manifold(fourbar):
    text = fourbar.urdf_text
    arm = fourbar_variant("arm", (text[text.index("<loop_closure"):text.index("</loop_closure>") + 15], ""))
    ref = wobble(arm, 3)
    log = S.simulate(arm, Recorder(None, 1, DT), ref, python_options(), q0=np.array([0.3, 2.0, 1.0]), v0=np.zeros(3))
    assert log["q"][0].tolist() == [0.3, 2.0, 1.0]


def run_stopped(robot, ref, o, **gains):
    c = Recorder(Gains(**gains), robot.n_act, o.dt_control)
    with pytest.raises((SimulationDiverged, KeyboardInterrupt)) as e:
        S.simulate(robot, c, ref, o)
    return e.value


@pytest.mark.parametrize("engine", ["python", "native"])
def test_a_divergence_names_the_time_and_keeps_the_periods_done(fourbar, engine):
    ref = wobble(fourbar, 12, task=True)
    o = python_options(engine=engine, log_every=2)
    e = run_stopped(fourbar, ref, o, nan_at=4)
    full = S.simulate(fourbar, Recorder(None, 1, DT), ref, o)
    assert str(e) == (f"fourbar with recorder: non-finite state at t = 0.005 s; last logged actuated positions "
                      f"{full['qa'][2].tolist()}")
    p = e.partial_log
    assert p.metadata["interrupted"] is True and p.metadata["periods_done"] == 5 and len(p.t) == 3
    np.testing.assert_array_equal(p.t, ref.t[:5:2])
    assert set(p.signals) == set(full.signals)  # the reference and the law's signals too
    for name in ("qa", "qa_ref", "va_ref", "x_ref", "ctrl_e"):
        np.testing.assert_array_equal(p[name], full[name][:3], err_msg=name)
    np.testing.assert_array_equal(p["tau"][:2], full["tau"][:2])
    assert np.isnan(p["tau"][2]).all()  # the efforts of the period that diverged
    for key in ("engine", "engine_reason", "plant", "plant_reason", "plant_family"):
        assert p.metadata[key] == full.metadata[key], key
    assert p.metadata["engine"] == ("python" if engine == "python" else "native")
    assert p.metadata["engine_reason"] == ("engine='python'" if engine == "python" else
                                           "Recorder (recorder) has no compiled law")
    # the run's duration is that of the periods done: 5 ms
    assert p.metadata["real_time_factor"] == pytest.approx(5 * DT / p.metadata["wall_time_s"], rel=1e-9)


@pytest.mark.parametrize("engine", ["python", "native"])
def test_a_velocity_beyond_v_max_is_a_divergence(fourbar, engine):
    ref = wobble(fourbar, 10)
    free = S.simulate(fourbar, Recorder(Gains(kp=3000.0), 1, DT), ref, python_options(engine=engine))
    top = np.abs(free["v"]).max(axis=1)
    k = int(np.argmax(top[1:]))  # the period at whose end |v|_inf is largest (the start state is not checked)
    v_max = float(top[k + 1]) * (1 - 1e-9)
    assert k > 2 and top[1:k + 1].max() < v_max
    e = run_stopped(fourbar, ref, python_options(engine=engine, v_max=v_max), kp=3000.0)
    assert str(e) == (f"fourbar with recorder: |v| = {top[k + 1]:.3g} > v_max = {v_max:g} at "
                      f"t = {(k + 1) * DT:.6g} s; last logged actuated positions {free['qa'][k].tolist()}")
    assert e.partial_log.metadata["periods_done"] == k + 1


def test_an_interrupt_hands_back_the_periods_done(fourbar):  # (not named ctrl_c: pyproject deselects those)
    ref = wobble(fourbar, 10)
    e = run_stopped(fourbar, ref, python_options(), stop_at=6)
    assert e.partial_log.metadata["periods_done"] == 6 and len(e.partial_log.t) == 6
    assert e.partial_log.metadata["interrupted"] is True
    assert run_stopped(fourbar, ref, python_options(), stop_at=0).partial_log is None


def test_an_interrupt_of_the_compiled_loop_keeps_its_finished_segments(fourbar):
    ref = wobble(fourbar, 2500)
    calls = []

    def progress(k, n):
        calls.append(k)
        if k == 2000:
            raise KeyboardInterrupt

    o = S.SimulationOptions(dt_control=DT, plant="closed-chain", log_every=100, log_state=False)
    with pytest.raises(KeyboardInterrupt) as e:
        S.simulate(fourbar, pd.controllers.create("pd", {"Kp": 5.0, "Kd": 0.5}, 1, DT), ref, o, progress=progress)
    assert calls == [0, 1000, 2000]
    p = e.value.partial_log
    assert p.metadata["engine"] == "native-loop" and p.metadata["periods_done"] == 2000 and len(p.t) == 20


def test_the_compiled_loop_logs_the_closure_residual(fourbar):
    ref = wobble(fourbar, 101)  # the 101st row: a second configuration kept
    o = S.SimulationOptions(dt_control=DT, plant="closed-chain", log_every=1)
    log = S.simulate(fourbar, pd.controllers.create("pd", {"Kp": 5.0, "Kd": 0.5}, 1, DT), ref, o)
    assert log.metadata["engine"] == "native-loop"
    rd = fourbar.create_data()
    for i in (0, 100):
        assert log["closure_residual"][i] == np.linalg.norm(closure.residual(fourbar, rd, log["q"][i]))
