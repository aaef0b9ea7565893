"""The closed loop, the definition of the simulator: sensors, a controller at its own period with
zero-order hold, the plant (plant.py) integrated at a finer step, logs. engines.py runs the same
operations compiled; tests/test_native.py and tests/test_engine_parity.py compare them with this loop.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from .. import closure, kinematics
from ..controllers.base import Controller, Reference
from ..dynamics import ForwardDynamicsSettings
from ..errors import InputError, SimulationDiverged
from ..robot import Robot
from ..validate import vector
from . import engines
from .events import BaseMotion, PhaseSchedule
from .log import SimulationLog, allocate_signals, finish_signals, run_metadata
from .options import SimulationOptions, check_options
from .plant import Plant, PythonPlantStep, project_state
from .sensors import Encoders


def simulate(plant: Robot, controller: Controller, ref, options: SimulationOptions | None = None,
             q0=None, v0=None, progress: Callable | None = None) -> SimulationLog:
    """Run the closed loop along a sampled reference.

    ref: an object with arrays t (N,) [s], qa, va, aa (N, n_act), optionally x (N, n_task), q (N, nq)
    (full configurations of the reference, used as closure guesses) and tau_ff (N, n_act) [N m or N];
    one sample per control period. The plant starts on the reference (closure solved with the plant's
    own geometry) unless q0, v0 are given. `progress(k, n)` is called every 1000 control steps.
    A moving base (`options.base_acceleration`) sets the plant's gravity every substep and the
    controller's model's every period; phase events (`options.phases`) rebuild the plant on another
    set of active closures between periods (see SimulationOptions).
    Raises SimulationDiverged with the time, the quantity and the last finite state (and the log of
    the periods up to it as its `partial_log`).
    """
    o = options or SimulationOptions()
    check_options(o)
    t_ref = np.asarray(ref.t, float)
    n_steps = len(t_ref)
    _check_run(plant, controller, ref, o, t_ref)
    switches = PhaseSchedule(plant, o.phases, t_ref[0], o.dt_control)
    robot, rng = switches.initial, np.random.default_rng(o.seed)
    settings = ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal)
    plant = Plant(robot, settings)
    rd = robot.create_data()
    if q0 is None:
        guess = ref.q[0] if getattr(ref, "q", None) is not None else None
        q0 = kinematics.complete_configuration(robot, rd, ref.qa[0], q_guess=guess)
    q = np.array(vector(q0, robot.nq, "q0"), float)  # own arrays: the compiled plant step updates them in place
    _check_on_manifold(robot, rd, q)
    v = np.array(kinematics.velocity_map(robot, rd, q) @ ref.va[0] if v0 is None else vector(v0, robot.nv, "v0"), float)
    plant.check_mass_matrix(q)
    h = o.dt_control / o.substeps
    ia, iqa, na = robot.idx_va, robot.idx_qa, robot.n_act
    limit = None if o.torque_limit is None else np.broadcast_to(np.asarray(o.torque_limit, float), (na,))
    encoders = Encoders(o.sensors, robot, plant.model, o.dt_control, rng)

    n_log = (n_steps + o.log_every - 1) // o.log_every
    L = allocate_signals(robot, n_log, o.log_state)
    # The hot loop below reads everything through locals; it allocates only what numpy returns.
    log_qa, log_va, log_qm, log_vm, log_tau, log_x = (L[k] for k in ("qa", "va", "qa_meas", "va_meas", "tau", "x"))
    log_q, log_v = L.get("q"), L.get("v")
    log_every = o.log_every
    ref_qa, ref_va, ref_aa = (np.asarray(a, float) for a in (ref.qa, ref.va, ref.aa))
    has_x = getattr(ref, "x", None) is not None
    has_xd = has_x and getattr(ref, "xd", None) is not None and getattr(ref, "xdd", None) is not None
    ref_task = (np.asarray(ref.x, float), np.asarray(ref.xd, float), np.asarray(ref.xdd, float)) if has_xd else None
    tau_ff = None if getattr(ref, "tau_ff", None) is None else np.asarray(ref.tau_ff, float)
    extra_sensors, project = o.extra_sensors, o.project and (robot.nc or o.phases)
    compute, measure, velocity = controller.compute_trusted, encoders.measure, encoders.velocity
    has_signals = controller.has_signals()
    sig_logs = None
    # the actuators' coordinates: the actuated joints', or a tendon's (robot.actuated_positions)
    tendon = robot.S if robot.tendon_actuated else None
    vm = (v[ia] if tendon is None else tendon @ v).copy()
    qm_prev = measure(robot.actuated_positions(q) - vm * o.dt_control)  # so the first difference sees the initial velocity

    plant_kind, plant_why, layout = engines.resolve_plant(o, robot, q)
    family = None if layout is None else layout.kind
    project = project and plant_kind == "closed-chain"  # the reduced plant's closures hold exactly
    step, why = engines.plant_step(o, plant, q, v, h, limit, layout)
    engine = "python" if step is None else "native"
    if step is None:
        step = PythonPlantStep(plant, o, q, v, h, limit)
    controller.reset()  # a controller object can be reused: every run starts from its initial state
    law, why_not_loop = engines.whole_loop_law(o, controller, step, tau_ff is not None, robot, ref)
    base = BaseMotion(o.base_acceleration, controller, t_ref[0])
    if law is not None:
        engine = "native-loop"
        loop = engines.CompiledLoop(step, law, robot, L, controller, t_ref, ref_qa, ref_va, ref_aa, tau_ff,
                                    encoders.noise_table(n_steps), encoders, qm_prev, vm, o, n_log)
        sig_logs = loop.sig_logs
    payload_done = o.payload is None
    wall0 = time.perf_counter()
    python_periods = range(n_steps)
    k = 0  # the period being run (read on Ctrl-C)
    try:
        if law is not None:  # the whole loop in C++ instead
            python_periods = range(0)
            bad = loop.run_all(t_ref, plant, o.payload, progress, switches.bind(o, settings, h, limit, step))
            if bad >= 0:
                k = bad
                _diverged(robot, controller, v, t_ref[bad] + o.substeps * h, o.v_max, log_qa[bad // log_every])
            loop.closure_residuals(robot, rd, log_every, switches if o.phases else None)

        plant_step = step.step
        for k in python_periods:
            t = t_ref[k]
            if progress is not None and k % 1000 == 0:
                progress(k, n_steps)
            if not payload_done and t >= o.payload.time:
                plant.add_payload(o.payload)
                payload_done = True
            if switches.due(t):  # new active closures: a new plant from the same state
                robot, plant, step, rd = switches.switch(t, o, settings, q, v, h, limit, step,
                                                         o.payload if payload_done else None)
                q, v = step.q, step.v
                plant_step = step.step
            if base.a is not None:
                base.set_controller_gravity(t)
            # --- sensors
            qa_true, va_true = (q[iqa], v[ia]) if tendon is None else (robot.Sq @ q, tendon @ v)
            qm = measure(qa_true)
            vm = velocity(vm, qm, qm_prev, va_true)
            qm_prev = qm
            # --- controller (zero-order hold over the control period); inputs are finite arrays of the
            # right size (reference checked once above, state every step below)
            r = (Reference(ref_qa[k], ref_va[k], ref_aa[k], ref_task[0][k], ref_task[1][k], ref_task[2][k])
                 if ref_task is not None else Reference(ref_qa[k], ref_va[k], ref_aa[k]))
            if tau_ff is not None:
                r.tau_ff = tau_ff[k]
            tau_a = compute(t, qm, vm, r, None if extra_sensors is None else extra_sensors(q.copy(), v.copy()))
            # --- log (state at the start of the period)
            logging = k % log_every == 0
            if logging:
                i = k // log_every
                log_qa[i], log_va[i], log_qm[i], log_vm[i] = qa_true, va_true, qm, vm
                if log_q is not None:
                    log_q[i], log_v[i] = q, v
                if i % 100 == 0:
                    L["closure_residual"][i] = np.linalg.norm(closure.residual(robot, rd, q))
                sig = controller.signals(copy=False) if has_signals else None
                if sig:
                    if sig_logs is None:
                        sig_logs = {n: np.empty((n_log,) + np.shape(s)) for n, s in sig.items()}
                    for n, s in sig.items():
                        sig_logs[n][i] = s
            # --- plant
            ok = plant_step(tau_a, log_x[i] if logging else None, t)
            q, v = step.q, step.v
            if logging:
                log_tau[i] = step.tau_applied
            if not ok:
                _diverged(robot, controller, v, step.t_end, o.v_max, log_qa[k // log_every])
            if project and robot.nc:
                q, v = project_state(robot, rd, q, v)
                step.set_state(q, v)
                q, v = step.q, step.v
    except (KeyboardInterrupt, SimulationDiverged) as e:
        # Ctrl-C: hand the periods already run to the caller (it may save them), as e.partial_log; a
        # divergence: the periods up to the one that diverged (its start state logged)
        done = k + 1 if isinstance(e, SimulationDiverged) else loop.k_done if law is not None else max(k, 0)
        e.partial_log = _partial_log(robot, controller, o, L, sig_logs, ref, t_ref, done, engine, why or why_not_loop,
                                     time.perf_counter() - wall0, (plant_kind, plant_why, family))
        if e.partial_log is not None:
            e.partial_log.metadata.update(base.metadata(), **switches.metadata())
        raise
    finally:
        base.finish()
    wall = time.perf_counter() - wall0
    if progress is not None:
        progress(n_steps, n_steps)
    signals = finish_signals(L, sig_logs, ref_qa, ref_va, ref.x if has_x else None, log_every)
    meta = run_metadata(robot, controller, o, wall, engine, why or why_not_loop, n_steps * o.dt_control,
                        (plant_kind, plant_why, family))
    meta.update(base.metadata(), **switches.metadata())
    return SimulationLog(t_ref[::log_every].copy(), signals, meta)


def _partial_log(robot, controller, o, L, sig_logs, ref, t_ref, done, engine, reason, wall, plant_kind):
    """The log of the first `done` periods of an interrupted run (None if none has finished); its metadata
    says `interrupted` and how many periods ran."""
    n_rows = (done + o.log_every - 1) // o.log_every
    if n_rows == 0:
        return None
    has_x = getattr(ref, "x", None) is not None
    signals = finish_signals(L, sig_logs, np.asarray(ref.qa, float), np.asarray(ref.va, float),
                             ref.x if has_x else None, o.log_every)
    meta = run_metadata(robot, controller, o, wall, engine, reason, done * o.dt_control, plant_kind)
    meta["interrupted"], meta["periods_done"] = True, int(done)
    return SimulationLog(t_ref[::o.log_every][:n_rows].copy(), {n: a[:n_rows] for n, a in signals.items()}, meta)


# A start this far off the closure manifold [m, rad] is a wrong q0, not drift for Baumgarte to remove
# (a solved closure is within 1e-10; an integrator's drift over a run within 1e-5).
Q0_CLOSURE_TOL = 1e-6


def _check_on_manifold(robot, rd, q):
    r = closure.residual(robot, rd, q)
    if robot.nc and np.abs(r).max() > Q0_CLOSURE_TOL:
        c = max(robot.closures, key=lambda c: np.abs(r[c.rows]).max())
        raise InputError(f"q0 is off the closure manifold of {robot.name}: residual {np.abs(r).max():.3g} at closure "
                         f"{c.spec.name!r} (> {Q0_CLOSURE_TOL:g}); close it first (closure.solve_closure)")


def _check_run(plant, controller, ref, o, t_ref):
    n = len(t_ref)
    if n < 2:
        raise InputError(f"reference has {n} sample(s); a simulation needs at least 2 control periods")
    if not np.allclose(np.diff(t_ref), o.dt_control, rtol=1e-6, atol=1e-12):
        raise InputError(f"reference must be sampled at the control period {o.dt_control} s")
    if controller.n_act != plant.n_act:
        raise InputError(f"controller has {controller.n_act} actuators, plant {plant.name!r} has {plant.n_act}")
    if not np.isclose(controller.dt, o.dt_control, rtol=1e-9, atol=0.0):  # (numpy's default atol is 1e-8 s)
        raise InputError(f"controller {controller.name!r} was built for dt = {controller.dt} s but runs every "
                         f"{o.dt_control} s (its filters and adaptation laws depend on dt)")
    for name in ("qa", "va", "aa", "tau_ff"):
        a = getattr(ref, name, None)
        if a is None and name == "tau_ff":
            continue
        a = np.asarray(a, float)
        if a.shape != (n, plant.n_act):
            raise InputError(f"reference {name}: expected shape ({n}, {plant.n_act}), got {a.shape}")
        if not np.isfinite(a).all():
            k = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
            raise InputError(f"reference {name}: non-finite value at sample {k} (t = {ref.t[k]:.6g} s)")


def _diverged(plant, controller, v, t, v_max, qa_logged):
    bad = "non-finite state" if not np.isfinite(v).all() else f"|v| = {np.abs(v).max():.3g} > v_max = {v_max:g}"
    raise SimulationDiverged(f"{plant.name} with {controller.name}: {bad} at t = {t:.6g} s; "
                             f"last logged actuated positions {qa_logged.tolist()}")

