"""The compiled plant step, loop and laws (parallel_dyn.native) against their Python definitions:
same trajectories (bitwise where the operations are the same), same errors, same options."""
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from parallel_dyn import closure, controllers as ctl, load, native, simulation as S
from parallel_dyn.errors import InputError, NativeBuildError, SimulationDiverged
from parallel_dyn.native import laws

DT = 1e-4
PYTHON_LOOP = {"extra_sensors": lambda q, v: {}}  # a Python callable every period keeps the loop in Python


@pytest.fixture(scope="module", autouse=True)
def built():
    """The project installs what the build needs (g++ is on the machine): not building is a failure."""
    assert native.available(), native.unavailable_reason()


def wobble_reference(robot, steps, amp=0.01):
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    k = np.arange(steps)[:, None]
    qa = q[robot.idx_qa] + amp * np.sin(2e-2 * k + np.arange(robot.n_act))
    va = np.gradient(qa, DT, axis=0)
    return q, SimpleNamespace(t=np.arange(steps) * DT, qa=qa, va=va, aa=np.gradient(va, DT, axis=0))


def run_both(robot, ref, q0, compiled="native", controller="pd", **opts):
    """The Python loop and a compiled one: compiled="native" = plant step in C++, the law in Python;
    "native-loop" = the whole loop in C++."""
    logs = {}
    for engine in ("python", compiled):
        c = ctl.create(controller, None, robot.n_act, DT)
        o = S.SimulationOptions(dt_control=DT, engine="python" if engine == "python" else "native",
                                plant="closed-chain",  # the engines compared on one plant
                                **({**opts, **PYTHON_LOOP} if engine == "native" else opts))
        logs[engine] = S.simulate(robot, c, ref, o, q0=q0, v0=np.zeros(robot.nv))
        assert logs[engine].metadata["engine"] == engine
    return logs["python"], logs[compiled]


@pytest.mark.parametrize("name", ["fourbar", "delta", "gough_stewart", "veloce"])
def test_native_plant_step_equals_python_bitwise_without_friction(name):
    """Substeps, saturation, payload mid-run and logging: the same operations in the same order give
    the same floating-point numbers."""
    r = load(name)
    q0, ref = wobble_reference(r, 120)
    py, nat = run_both(r, ref, q0, substeps=3, torque_limit=2.0, log_every=2,
                       payload=S.Payload(time=0.006, mass=0.3, inertia=1e-3 * np.eye(3)))
    assert py.signals.keys() == nat.signals.keys()
    for k in py.signals:
        np.testing.assert_array_equal(nat[k], py[k], err_msg=k)
    assert np.abs(py["tau"]).max() == pytest.approx(2.0)  # the limit was active


@pytest.mark.parametrize("name", ["fourbar", "gough_stewart", "veloce"])
def test_compiled_loop_equals_python_bitwise(name):
    """The whole loop in C++ with a PD law: encoders (quantisation, noise drawn from the same seeded
    stream), filtered-difference velocities, saturation, substeps, a payload mid-run, every 3rd period
    logged, task coordinates (Gough-Stewart: roll-pitch-yaw; Veloce: the screw joint). The PD law's
    two products are the only operations that may round differently (BLAS order): here they do not."""
    r = load(name)
    q0, ref = wobble_reference(r, 400)
    sensors = S.Sensors(counts_per_rev=2 ** 16, counts_per_m=1e6, velocity="difference", noise_std=1e-5)
    py, nat = run_both(r, ref, q0, compiled="native-loop", substeps=2, torque_limit=3.0, log_every=3,
                       payload=S.Payload(time=0.02, mass=0.3, inertia=1e-3 * np.eye(3)), sensors=sensors)
    assert py.signals.keys() == nat.signals.keys()
    for k in py.signals:
        np.testing.assert_array_equal(nat[k], py[k], err_msg=k)
    assert np.abs(py["qa_meas"] - py["qa"]).max() > 0  # the sensors did something
    assert np.isfinite(py["closure_residual"]).all()


def test_native_with_friction_and_projection_matches_to_rounding():
    """tanh comes from libm in C++ and from numpy in Python: the trajectories agree to rounding."""
    r = load("veloce")
    q0, ref = wobble_reference(r, 100)
    fr = S.Friction.for_robot(r, actuated=(0.2, 0.3))
    py, nat = run_both(r, ref, q0, friction=fr, project=True, substeps=2)
    for k in ("q", "v", "tau", "x", "qa_meas", "va_meas"):
        scale = max(1.0, np.abs(py[k]).max())
        assert np.abs(nat[k] - py[k]).max() <= 1e-12 * scale, k
    assert np.abs(py["q"] - q0).max() > 1e-3  # it moved


def test_caller_state_is_not_modified():
    r = load("fourbar")
    q0, ref = wobble_reference(r, 20)
    keep = q0.copy()
    S.simulate(r, ctl.create("pd", None, 1, DT), ref, S.SimulationOptions(engine="native"), q0=q0)
    np.testing.assert_array_equal(q0, keep)


@pytest.mark.parametrize("per_period", [True, False])
def test_native_divergence_raises_with_time_and_quantity(per_period):
    r = load("fourbar")
    q0, ref = wobble_reference(r, 200, amp=0.5)
    msgs = []
    for engine in ("python", "native"):
        wild = ctl.create("pd", {"Kp": 1e9, "Kd": 0.0}, 1, DT)
        with pytest.raises(SimulationDiverged, match=r"fourbar with pd: (\|v\| = .* > v_max = 1000|non-finite state) at t = ") as e:
            S.simulate(r, wild, ref, S.SimulationOptions(engine=engine, plant="closed-chain",
                                                         **(PYTHON_LOOP if per_period else {})), q0=q0)
        msgs.append(str(e.value))
    assert msgs[0] == msgs[1]


def test_engine_choice_and_its_errors():
    r = load("fourbar")
    q0, ref = wobble_reference(r, 10)
    c = ctl.create("pd", None, 1, DT)
    push = lambda t: np.zeros(r.nv)  # noqa: E731
    log = S.simulate(r, c, ref, S.SimulationOptions(disturbance=push), q0=q0)
    assert log.metadata["engine"] == "python"  # auto: a Python callable inside the period
    assert "disturbance" in log.metadata["engine_reason"]
    full = S.simulate(r, c, ref, S.SimulationOptions(), q0=q0).metadata
    assert (full["engine"], full["engine_reason"]) == ("native-loop", None)
    extra = S.SimulationOptions(extra_sensors=lambda q, v: {})  # a Python callable every period
    meta = S.simulate(r, c, ref, extra, q0=q0).metadata
    assert meta["engine"] == "native" and "refuses the option extra_sensors" in meta["engine_reason"]
    pdg = ctl.create("pd_gravity", None, 1, DT, model=ctl.FunctionModel(lambda qa, va: (np.eye(1), np.zeros(1), np.zeros(1))))
    assert laws.has_compiled_form(c) and not laws.has_compiled_form(pdg)  # a subclass of PD adds a term
    meta = S.simulate(r, pdg, ref, S.SimulationOptions(), q0=q0).metadata
    assert meta["engine"] == "native" and meta["engine_reason"] == "PDGravity (pd_gravity) has no compiled law"
    with pytest.raises(InputError, match="engine='native' .* disturbance"):
        S.simulate(r, c, ref, S.SimulationOptions(engine="native", disturbance=push), q0=q0)
    with pytest.raises(InputError, match="engine must be 'auto', 'native' or 'python', got 'fast'"):
        S.simulate(r, c, ref, S.SimulationOptions(engine="fast"), q0=q0)


def test_unavailable_native_falls_back_or_says_why(monkeypatch):
    r = load("fourbar")
    q0, ref = wobble_reference(r, 10)
    c = ctl.create("pd", None, 1, DT)
    monkeypatch.setattr(native, "load", lambda *a, **k: None)
    monkeypatch.setitem(native._failures, native.CORE.module, "no C++ compiler (test)")
    meta = S.simulate(r, c, ref, S.SimulationOptions(), q0=q0).metadata
    assert meta["engine"] == "python"
    assert meta["engine_reason"] == "parallel_dyn.native is unavailable: no C++ compiler (test)"
    with pytest.raises(NativeBuildError, match=r"engine='native' is unavailable: no C\+\+ compiler \(test\)"):
        S.simulate(r, c, ref, S.SimulationOptions(engine="native"), q0=q0)


def test_stepper_rejects_wrong_buffers():
    """Mis-sized or mistyped arrays are refused by name, not read out of bounds."""
    import pinocchio as pin
    r = load("fourbar")
    rd = r.create_data()
    mod = native.CLOSED_CHAIN.load()  # the closed-chain plant's own module
    args = lambda q: (r.model, rd.data, rd.rigid_constraint_models, rd.rigid_constraint_datas,  # noqa: E731
                      pin.ProximalSettings(1e-12, 1e-6, 1e-8, 20), q, np.zeros(r.nv), np.zeros(1),
                      np.zeros(12), [0], DT, 1, int(r.task_frame_id), 1e3)
    with pytest.raises(ValueError, match="q: expected a float64 array of length 3"):
        mod.PlantStepper(*args(np.zeros(r.nq + 1)))
    with pytest.raises(ValueError, match="q: expected a float64 array"):
        mod.PlantStepper(*args(np.zeros(r.nq, dtype=np.float32)))
    st = mod.PlantStepper(*args(closure.solve_closure(r, rd, r.q_home)))
    with pytest.raises(ValueError, match="tau_a: expected a float64 array of length 1"):
        st.step(np.zeros(2))
    assert st.step(np.zeros(1))


class _UnusedModel:
    def dynamics(self, qa, va):
        raise AssertionError("the feed-forward is precomputed")


UNUSED_MODEL = _UnusedModel()


def compiled_law_in_python_loop(c):
    """`c` whose every period runs its compiled law, called from the Python loop (a new law at each
    reset, as the compiled loop builds one per run)."""
    reset = c.reset

    def bind():
        reset()
        c.compiled = laws.compiled_law(c)

    def compute(t, qa, va, ref, extra=None):
        c.compiled.step(qa, va, ref.qa, ref.va, ref.tau_ff if c.feedforward else None)
        return c.output
    c.reset, c.compute_trusted = bind, compute
    return c


@pytest.mark.parametrize("name,params", [("extended_l1", {}), ("l1", {"projection": "box", "r_norm": "instantaneous"})])
def test_compiled_l1_law_matches_the_python_law(name, params):
    """The compiled L1 law against its Python definition over 0.3 s on a 27-velocity, 24-closure-row
    robot (encoders, friction, payload, saturation): every logged signal agrees to
    rounding (matrix products are summed in another order than BLAS, so not bitwise); the compiled
    loop and the Python loop that call the same compiled law agree bitwise."""
    robot = load("veloce")
    q0, ref = wobble_reference(robot, 3000)
    ref.tau_ff = np.zeros_like(ref.qa) + [0.1, -0.2, 0.3, 0.0]  # a precomputed feed-forward, as a study's
    opts = S.SimulationOptions(dt_control=DT, torque_limit=20.0, friction=S.Friction.for_robot(robot, (0.05, 0.15)),
                               sensors=S.Sensors(counts_per_rev=2 ** 16, velocity="difference"),
                               payload=S.Payload(0.0, 0.25), plant="closed-chain")
    logs = {}
    for engine in ("native-loop", "native", "python"):
        c = ctl.create(name, params, 4, DT, UNUSED_MODEL)
        if engine == "native":
            compiled_law_in_python_loop(c)
        o = S.SimulationOptions(**{**vars(opts), **(PYTHON_LOOP if engine != "native-loop" else {})})
        logs[engine] = S.simulate(robot, c, ref, o, q0=q0)
        assert logs[engine].metadata["engine"] == {"python": "native"}.get(engine, engine)  # (the plant step)
    py = logs["python"]
    assert any(k.startswith("ctrl_") for k in py.signals)
    for k in py.signals:
        scale = max(1.0, np.abs(py[k]).max())
        assert np.abs(logs["native"][k] - py[k]).max() <= 1e-11 * scale, k
        np.testing.assert_array_equal(logs["native-loop"][k], logs["native"][k], err_msg=k)  # same law
    assert np.abs(py["ctrl_theta_hat"]).max() > 0.1  # it adapted


def test_compiled_l1_law_steps_like_the_python_law_and_refuses_bad_input():
    """Period by period on the controller's arrays, after every reset; a refused input (a strided
    view) leaves the law as it was (its first period still initialises the predictor)."""
    from parallel_dyn.controllers import Measurement, Reference
    a, b = (ctl.create("l1", None, 4, DT) for _ in range(2))
    qa = (np.arange(8.0) * 1e-3)[::2]  # a strided view
    z = np.zeros(4)
    ref = Reference(z, z, z)
    for _ in range(2):
        for c in (a, b):
            c.reset()
        law = laws.compiled_law(a)
        with pytest.raises(ValueError, match="qa: expected a contiguous float64 array"):
            law.step(qa, np.array([0.1, 0, 0, 0]), z, z, None)
        assert not a.r.any() and not a.r_hat.any()
        for k in range(5):
            law.step(np.ascontiguousarray(qa), np.array([0.1, 0, 0, 0]), z, z, None)
            tb = b.compute(k * DT, Measurement(qa, [0.1, 0, 0, 0]), ref)
            np.testing.assert_allclose(a.output, tb, rtol=1e-13, atol=1e-13)
    assert a.r_norm == b.r_norm > 0


def test_compiled_loop_answers_ctrl_c():
    """A long run in the compiled loop stops on SIGINT (KeyboardInterrupt) within a fraction of a
    second, not at its end (~6 s here on the closed-chain plant; the exact reduced one would end
    it in about as long as the test waits before sending the signal)."""
    import signal
    import subprocess
    import sys
    import time
    script = (
        "import numpy as np\n"
        "from types import SimpleNamespace\n"
        "from parallel_dyn import load, closure, controllers as ctl, simulation as S\n"
        "r = load('veloce'); q = closure.solve_closure(r, r.create_data(), r.q_home)\n"
        "n = 300000; z = np.zeros((n, 4))\n"
        "ref = SimpleNamespace(t=np.arange(n) * 1e-4, qa=np.tile(q[r.idx_qa], (n, 1)), va=z, aa=z)\n"
        "print('start', flush=True)\n"
        "S.simulate(r, ctl.create('pd', None, 4, 1e-4), ref, S.SimulationOptions(log_state=False, plant='closed-chain'), q0=q)\n"
        "print('finished', flush=True)\n")
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # (not ignored as in a
    # shell's background job, where Python would never raise KeyboardInterrupt)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.5)  # setup done, inside the C++ loop
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert "KeyboardInterrupt" in err and "finished" not in out
    assert time.perf_counter() - t0 < 2.0


def test_each_module_records_the_pinocchio_and_the_sources_it_was_built_from():
    """CMake's record beside each installed module: the Pinocchio it was compiled against (the one Python
    imports) and the hash of its sources and headers, which `sources_hash` recomputes from the files."""
    import pinocchio as pin
    from parallel_dyn import registry
    registry.import_cases()
    for ext in (native.CORE, *native.extensions()):
        info = native.build_record(ext)
        assert info["pinocchio"] == pin.__version__ and Path(info["path"]).is_file()
        assert any(f.endswith(".cpp") for f in info["files"]) and any(f.endswith("law.hpp") for f in info["files"])
        pkg = Path(__import__(ext.module.rpartition(".")[0], fromlist=["_"]).__file__).parent
        assert native.sources_hash(pkg, info["files"]) == info["sources_sha256"], ext.module
        assert native.stale_reason(ext, info) is None


def test_a_stale_or_foreign_module_is_refused_with_the_reason_and_the_simulator_falls_back(tmp_path, monkeypatch,
                                                                                             capsys):
    """An edited source (an editable install not rebuilt) or a module compiled against another Pinocchio
    is not loaded: the reason names the file and the fix, is printed once, and the run goes on in Python
    (engine='native' raises it)."""
    info = native.build_record(native.CORE)
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "a.cpp").write_text("// one\n")
    h = native.sources_hash(pkg, ["a.cpp"])
    (pkg / "a.cpp").write_text("// two\n")
    assert native.sources_hash(pkg, ["a.cpp"]) != h and native.sources_hash(pkg, ["none.cpp"]) is None
    edited = {**info, "sources_sha256": "0" * 64}
    assert "edited since it was installed" in native.stale_reason(native.CORE, edited)
    assert "pip install -e ." in native.stale_reason(native.CORE, edited)
    foreign = {**info, "pinocchio": "3.0.0"}
    assert "compiled against Pinocchio 3.0.0" in native.stale_reason(native.CORE, foreign)

    monkeypatch.setattr(native, "build_record", lambda ext: edited)
    monkeypatch.setattr(native, "_modules", {})
    monkeypatch.setattr(native, "_failures", {})
    monkeypatch.setattr(native, "_said", set())
    assert not native.available() and capsys.readouterr().err == ""  # a quiet look first
    assert native.load() is None and native.load() is None  # then said, at the first verbose call only
    err = capsys.readouterr().err
    assert err.count("_native is unavailable, the simulation runs in Python") == 1, err
    r = load("fourbar")
    q0, ref = wobble_reference(r, 10)
    c = ctl.create("pd", None, 1, DT)
    assert S.simulate(r, c, ref, S.SimulationOptions(), q0=q0).metadata["engine"] == "python"
    with pytest.raises(NativeBuildError, match="engine='native' is unavailable: .*edited since it was installed"):
        S.simulate(r, c, ref, S.SimulationOptions(engine="native"), q0=q0)


def test_a_module_that_is_not_installed_is_reported_not_raised(monkeypatch):
    ext = native.Extension("parallel_dyn.native._nowhere")
    monkeypatch.setattr(native, "_failures", {})
    assert native.load(False, ext) is None
    assert "parallel_dyn.native._nowhere is not installed" in ext.unavailable_reason()


# --- extensions: a package's own C++ -------------------------------------------------------------------
def test_an_extension_is_registered_once_and_bad_registrations_are_refused():
    for bad in ("x", "_x", "pkg.x", "pkg._x-y", native.CORE.module):
        with pytest.raises(InputError, match="must be a dotted import name"):
            native.register_extension(bad)
    try:
        e = native.register_extension("pkg._x_test")
        assert native.register_extension("pkg._x_test") == e and e in native.extensions() and e.name == "_x_test"
        with pytest.raises(InputError, match="'pkg._x_test' is already registered"):
            native.register_extension("pkg._x_test", on_demand=True)
    finally:
        native._EXTENSIONS.pop("pkg._x_test", None)


def test_a_case_registers_its_compiled_law_whatever_is_imported_first():
    """A fresh process that imports only the case's model finds the extended CTC's compiled law and its
    extension (registered by the case package's __init__), builds nothing until the law is asked for,
    and a controller on another model class has no compiled law."""
    import subprocess
    import sys
    code = ("from parallel_dyn import controllers as ctl, native\n"
            "from parallel_dyn.native import laws\n"
            "from parallel_dyn.cases.gough_stewart.control_coordinates import ControlCoordinateModel, configuration\n"
            "c = ctl.create('extended_ctc', {'config': '4'}, n_act=6, dt=5e-3, model=ControlCoordinateModel())\n"
            "class Other:  # another control-coordinate model: the Python law only\n"
            "    configuration = staticmethod(configuration)\n"
            "    reference = evaluate = dynamics = staticmethod(lambda *a, **k: None)\n"
            "o = ctl.create('extended_ctc', {'config': '4'}, n_act=6, dt=5e-3, model=Other())\n"
            "assert native._modules == {}  # nothing loaded yet\n"
            "print(laws.has_compiled_form(c), laws.has_compiled_form(o), [e.name for e in native.extensions()], "
            "laws.entry(c).honours)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[-2] == "True False ['_closed_chain', '_gough_stewart'] ('extra_sensors', 'project')"


def test_a_compiled_laws_failure_raises_the_error_class_its_message_names():
    """C++ laws throw std::runtime_error("ClosureError: ...") (Python sees RuntimeError): the loop raises
    that class with the rest of the message; any other RuntimeError passes unchanged."""
    from parallel_dyn.errors import ClosureError, SingularityError
    from parallel_dyn.simulation import engines
    loop = engines.CompiledLoop.__new__(engines.CompiledLoop)  # only run_all's segmenting is used here

    def failing(message):
        def run(k0, k1):
            raise RuntimeError(message)
        return run
    for message, cls in (("ClosureError: DKP did not converge", ClosureError),
                         ("SingularityError: leg 3 vertical", SingularityError)):
        loop.run = failing(message)
        with pytest.raises(cls, match=f"^{message.split(': ', 1)[1]}$"):
            loop.run_all(np.arange(5) * DT, None, None, None)
    loop.run = failing("GenericPlant: Newton failed")
    with pytest.raises(RuntimeError, match="^GenericPlant: Newton failed$") as info:
        loop.run_all(np.arange(5) * DT, None, None, None)
    assert type(info.value) is RuntimeError


def test_load_all_loads_every_registered_extension():
    """A job's first step (report.reproduce_all): the core and every registered extension loaded (the
    on-demand closed chain's only when asked), so an unavailable one is reported there."""
    from parallel_dyn import registry
    registry.import_cases()
    assert native.extensions(), "no case registered an extension"
    native.load_all(verbose=False, also=(native.CLOSED_CHAIN,))
    for ext in (native.CORE, *native.extensions()):
        assert native.load(False, ext) is not None, ext.unavailable_reason()


def test_parallel_dyn_native_0_selects_the_python_engine():
    """PARALLEL_DYN_NATIVE=0: nothing compiled is loaded, a run says it ran in Python and why, silently
    (no 'unavailable' message: it was asked for), and `engine='native'` is refused naming the variable."""
    import os
    import subprocess
    import sys
    code = ("from types import SimpleNamespace\n"
            "import numpy as np\n"
            "from parallel_dyn import closure, controllers as ctl, load, native, simulation as S\n"
            "from parallel_dyn.errors import NativeBuildError\n"
            "r = load('fourbar')\n"
            "q0 = closure.solve_closure(r, r.create_data(), r.q_home)\n"
            "qa = np.repeat(q0[r.idx_qa][None], 10, axis=0)\n"
            "ref = SimpleNamespace(t=np.arange(10) * 1e-4, qa=qa, va=0 * qa, aa=0 * qa)\n"
            "run = lambda **o: S.simulate(r, ctl.create('pd', None, 1, 1e-4), ref,\n"
            "                             S.SimulationOptions(dt_control=1e-4, **o), q0=q0)\n"
            "meta = run().metadata\n"
            "print(meta['engine'], '|', meta['engine_reason'], '|', native.load() is None)\n"
            "try:\n"
            "    run(engine='native')\n"
            "except NativeBuildError as e:\n"
            "    print('refused:', e)\n")
    env = {**os.environ, "PARALLEL_DYN_NATIVE": "0"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    first, refused = r.stdout.strip().splitlines()
    assert first.startswith("python | ") and "disabled by PARALLEL_DYN_NATIVE=0" in first and first.endswith("| True")
    assert "PARALLEL_DYN_NATIVE=0" in refused and "unavailable" not in r.stderr
