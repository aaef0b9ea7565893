"""Closed-loop simulation: a plant (full closed-chain model), sensors, a controller at its own period
with zero-order hold, and Pinocchio's constrained forward dynamics integrated at a finer step.

Plant equations: M a + b = S^T sat(tau_a) - tau_friction(v) + tau_ext(t) + J_c^T lam (closures), solved
by `pin.constraintDynamics` with Baumgarte drift correction; semi-implicit Euler,
v+ = v + h a, q+ = q (+) h v+ (symplectic for the unconstrained part, one dynamics call per step).

The loop below is the definition; `SimulationOptions.engine` runs the same operations compiled
(parallel_dyn.native), which tests/test_native.py compares with it.
"""
from __future__ import annotations

import dataclasses
import json
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pinocchio as pin

from . import closure, kinematics
from .dynamics import PROXIMAL
from .controllers.base import Controller, Reference
from .errors import InputError, SimulationDiverged
from .robot import Robot, copy_rigid_constraint_models
from .validate import vector


@dataclass
class Friction:
    """Joint friction tau_f = Fv v + Fc sign(v) (spec 02 eq 68 form), per velocity coordinate.

    `viscous` [N s/m or N m s/rad] and `coulomb` [N or N m] are (nv,) arrays. sign() is smoothed as
    tanh(v / v_smooth) so the explicit integrator does not chatter around v = 0.
    """

    viscous: np.ndarray
    coulomb: np.ndarray
    v_smooth: float = 1e-3

    @classmethod
    def for_robot(cls, robot: Robot, actuated=(0.0, 0.0), passive=(0.0, 0.0), passive_joints=None, v_smooth=1e-3):
        """Friction (Fv, Fc) on the actuated joints and on the named passive 1-DOF joints (default: none)."""
        fv, fc = np.zeros(robot.nv), np.zeros(robot.nv)
        fv[robot.idx_va], fc[robot.idx_va] = actuated
        for name in passive_joints or ():
            i = robot.joint_v_index(name)
            fv[i], fc[i] = passive
        return cls(fv, fc, v_smooth)

    def __call__(self, v):
        return self.viscous * v + self.coulomb * np.tanh(v / self.v_smooth)


@dataclass
class Sensors:
    """Actuated-joint sensors.

    counts_per_rev: encoder counts per revolution (None = exact positions); prismatic joints use
    `counts_per_m`. velocity: 'exact' or 'difference' (backward difference of the measured positions
    through a first-order low-pass of `velocity_cutoff_hz`). noise_std: white noise on positions [rad or m].
    """

    counts_per_rev: float | None = None
    counts_per_m: float | None = None
    velocity: str = "exact"
    velocity_cutoff_hz: float = 500.0
    noise_std: float = 0.0


@dataclass
class Payload:
    """A rigid payload added to the task link at `time` [s]: mass [kg], inertia about its CoM
    (3x3, link frame) [kg m^2], CoM in the link frame [m]."""

    time: float
    mass: float
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class SimulationOptions:
    dt_control: float = 1e-4  # controller period [s] (zero-order hold)
    substeps: int = 1  # integration steps per control period
    torque_limit: float | np.ndarray | None = None  # |tau_a| <= limit [N m or N]
    friction: Friction | None = None
    sensors: Sensors = field(default_factory=Sensors)
    disturbance: Callable | None = None  # t -> joint efforts (nv,) added to the plant
    task_wrench: Callable | None = None  # t -> external wrench (force [N], moment [N m]) (6,) on the task
    # link at its frame origin, world-aligned axes (a push on the platform, a tool force)
    extra_sensors: Callable | None = None  # (q, v) -> dict given to the controller as Measurement.extra
    payload: Payload | None = None
    # Closure drift correction (Kp [1/s^2], Kd [1/s]), critically damped; at dt = 1e-4 it holds the
    # Veloce closure error near 2e-7 m with no measurable effect on tracking (compared with 1e2..1e6).
    baumgarte: tuple = (1e4, 200.0)
    # Project (q, v) back onto the closure manifold after every control period (minimal-norm
    # Gauss-Newton on q, then v -= J^+ J v): removes the integrator's closure drift that Baumgarte only
    # damps. Costs ~0.1 ms per projection: for slow control rates (Gough-Stewart 5 ms), not 10 kHz.
    project: bool = False
    proximal: tuple = PROXIMAL  # constraintDynamics' proximal solver: (abs., rel. accuracy, mu, max_iter)
    # "python": the loop of `simulate`. "native": parallel_dyn.native's C++ (the same operations, built
    # on first use): the plant's control period always, and the whole loop (sensors, law, logs) when
    # the controller has a C++ law (`Controller.native_law`) and no Python callable runs every period
    # (extra_sensors) and no projection is asked for. "auto": native when it can be built and no
    # Python callable acts inside a period (disturbance, task_wrench), else python. The log's
    # metadata "engine" says which ran: python, native (plant step only) or native-loop.
    engine: str = "auto"
    v_max: float = 1e3  # |v| beyond this [rad/s or m/s] is divergence
    seed: int = 0
    log_every: int = 1  # log one control step in `log_every`
    log_state: bool = True  # also log the full plant state q (nq), v (nv)


@dataclass
class SimulationLog:
    """Every logged signal, one row per logged control step, plus metadata. `save()` writes an npz
    that numpy reads directly (`np.load(path)`; metadata as a JSON string in 'metadata')."""

    t: np.ndarray
    signals: dict
    metadata: dict

    def __getitem__(self, key):
        return self.t if key == "t" else self.signals[key]

    def save(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, t=self.t, metadata=json.dumps(self.metadata, default=_jsonable), **self.signals)
        return path


def load_log(path) -> SimulationLog:
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["metadata"]))
        return SimulationLog(z["t"], {k: z[k] for k in z.files if k not in ("t", "metadata")}, meta)


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if dataclasses.is_dataclass(o):
        return dataclasses.asdict(o)
    if callable(o):
        return getattr(o, "__name__", repr(o))
    return repr(o)


def versions() -> dict:
    from . import __version__
    return {"parallel_dyn": __version__, "pinocchio": pin.__version__, "numpy": np.__version__,
            "python": platform.python_version()}


def simulate(plant: Robot, controller: Controller, ref, options: SimulationOptions | None = None,
             q0=None, v0=None, progress: Callable | None = None) -> SimulationLog:
    """Run the closed loop along a sampled reference.

    ref: an object with arrays t (N,), qa, va, aa (N, n_act), optionally x (N, n_task), q (N, nq)
    (full configurations of the reference, used as closure guesses) and tau_ff (N, n_act); one sample
    per control period. The plant starts on the reference (closure solved with the plant's own geometry)
    unless q0, v0 are given. `progress(k, n)` is called every 1000 control steps.
    Raises SimulationDiverged with the time, the quantity and the last finite state.
    """
    o = options or SimulationOptions()
    _check_options(o)
    t_ref = np.asarray(ref.t, float)
    n_steps = len(t_ref)
    if n_steps < 2:
        raise InputError(f"reference has {n_steps} sample(s); a simulation needs at least 2 control periods")
    if not np.allclose(np.diff(t_ref), o.dt_control, rtol=1e-6, atol=1e-12):
        raise InputError(f"reference must be sampled at the control period {o.dt_control} s")
    if controller.n_act != plant.n_act:
        raise InputError(f"controller has {controller.n_act} actuators, plant {plant.name!r} has {plant.n_act}")
    if not np.isclose(controller.dt, o.dt_control, rtol=1e-9):
        raise InputError(f"controller {controller.name!r} was built for dt = {controller.dt} s but runs every "
                         f"{o.dt_control} s (its filters and adaptation laws depend on dt)")
    _check_reference(ref, n_steps, plant)
    rng = np.random.default_rng(o.seed)
    m = pin.Model(plant.model)  # private copy: a payload change edits its inertias
    d = m.createData()
    cms = copy_rigid_constraint_models(plant)
    cds = pin.StdVec_RigidConstraintData()
    bp = pin.BaumgarteCorrectorParameters(*o.baumgarte)
    for cm in cms:
        cm.setBaumgarteCorrectorParameters(bp)
        cds.append(cm.createData())
    pin.initConstraintDynamics(m, d, cms, cds)
    prox = pin.ProximalSettings(*o.proximal)

    rd = plant.create_data()
    if q0 is None:
        guess = ref.q[0] if getattr(ref, "q", None) is not None else None
        q0 = kinematics.complete_configuration(plant, rd, ref.qa[0], q_guess=guess)
    q = np.array(vector(q0, m.nq, "q0"), float)  # own arrays: the native engine updates them in place
    v = np.array(kinematics.velocity_map(plant, rd, q) @ ref.va[0] if v0 is None else vector(v0, m.nv, "v0"), float)

    if np.linalg.eigvalsh(pin.crba(m, d, q)).min() <= 1e-12:
        raise InputError(f"{plant.name}: the tree's mass matrix is singular (massless bodies such as the "
                         f"simplified forearms); this model can serve as a controller's nominal model, not as a plant")
    h = o.dt_control / o.substeps
    ia, na = plant.idx_va, plant.n_act
    iqa = plant.idx_qa
    limit = None if o.torque_limit is None else np.broadcast_to(np.asarray(o.torque_limit, float), (na,))
    neg_limit = None if limit is None else -limit
    tau_ff = getattr(ref, "tau_ff", None)
    has_x = getattr(ref, "x", None) is not None
    has_xd = has_x and getattr(ref, "xd", None) is not None and getattr(ref, "xdd", None) is not None

    # sensors
    sens = o.sensors
    res = np.zeros(na)
    for k, j in enumerate(plant.actuated_joints):
        prismatic = "P" in m.joints[m.getJointId(j)].shortname()
        cpr = sens.counts_per_m if prismatic else sens.counts_per_rev
        res[k] = 0.0 if cpr is None else (1.0 if prismatic else 2 * np.pi) / cpr
    quantize = bool(np.any(res > 0))
    alpha = 1.0 - np.exp(-2 * np.pi * sens.velocity_cutoff_hz * o.dt_control)
    if sens.velocity not in ("exact", "difference"):
        raise InputError(f"sensors.velocity must be 'exact' or 'difference', got {sens.velocity!r}")

    exact = res <= 0
    res_safe = np.where(exact, 1.0, res)
    some_exact = bool(exact.any())

    def measure_q(qa_true):
        qm = qa_true + rng.normal(0.0, sens.noise_std, na) if sens.noise_std > 0 else qa_true  # a fresh array
        if quantize:
            qk = np.rint(qm / res_safe)
            qk *= res_safe
            qm = np.where(exact, qm, qk) if some_exact else qk
        return qm

    n_log = (n_steps + o.log_every - 1) // o.log_every
    L = {"qa": np.empty((n_log, na)), "va": np.empty((n_log, na)), "qa_meas": np.empty((n_log, na)),
         "va_meas": np.empty((n_log, na)), "tau": np.empty((n_log, na)), "x": np.empty((n_log, plant.n_task)),
         "closure_residual": np.full(n_log, np.nan)}
    if o.log_state:
        L["q"], L["v"] = np.empty((n_log, m.nq)), np.empty((n_log, m.nv))
    # The hot loop below reads everything through locals; it allocates only what numpy returns.
    log_qa, log_va, log_qm, log_vm, log_tau, log_x = (L[k] for k in ("qa", "va", "qa_meas", "va_meas", "tau", "x"))
    log_q, log_v = L.get("q"), L.get("v")
    log_every, substeps, v_max2 = o.log_every, o.substeps, o.v_max ** 2
    ref_qa, ref_va, ref_aa = (np.asarray(a, float) for a in (ref.qa, ref.va, ref.aa))
    ref_task = ((np.asarray(ref.x, float), np.asarray(ref.xd, float), np.asarray(ref.xdd, float))
                if has_xd else None)
    tau_ff = None if tau_ff is None else np.asarray(tau_ff, float)
    difference = sens.velocity == "difference"
    extra_sensors, disturbance, task_wrench = o.extra_sensors, o.disturbance, o.task_wrench
    constraint_dynamics, integrate = pin.constraintDynamics, pin.integrate
    read_task = kinematics.task_reader(plant)
    compute = controller.compute_trusted
    has_signals = type(controller)._signals is not Controller._signals
    sig_logs = None
    tau_full = np.zeros(m.nv)
    friction = o.friction
    vm = v[ia].copy()
    qm_prev = measure_q(q[iqa] - vm * o.dt_control)  # so the first difference sees the initial velocity
    payload_done = o.payload is None
    stepper = _native_stepper(o, plant, m, d, cms, cds, prox, q, v, h, limit, friction)
    if stepper is not None:
        step, tau_applied, frame_pose = stepper.step, stepper.tau_applied, stepper.frame_pose
        read_task_pose, read_task_joints = read_task.from_pose, read_task.from_joints
        ndarray, f64 = np.ndarray, np.dtype(float)
    controller.reset()  # a controller object can be reused: every run starts from its initial state
    loop = None
    if stepper is not None and extra_sensors is None and not o.project:
        law = controller.native_law()
        if law is not None and not (law.needs_feedforward and tau_ff is None):
            noise = rng.normal(0.0, sens.noise_std, (n_steps, na)) if sens.noise_std > 0 else None
            loop = _NativeLoop(stepper, law, plant, L, controller, t_ref, ref_qa, ref_va, ref_aa, tau_ff, noise,
                               res, qm_prev, vm, alpha, o, difference, quantize, n_log)
            sig_logs = loop.sig_logs
    wall0 = time.perf_counter()

    if loop is not None:  # the whole loop in C++, in segments for the progress and the payload
        cuts = {0, n_steps}
        if progress is not None:
            cuts.update(range(1000, n_steps, 1000))
        if o.payload is not None:
            cuts.add(min(int(np.searchsorted(t_ref, o.payload.time)), n_steps))
        cuts = sorted(cuts)
        for k0, k1 in zip(cuts, cuts[1:]):
            if progress is not None and k0 % 1000 == 0:
                progress(k0, n_steps)
            if not payload_done and t_ref[k0] >= o.payload.time:
                _add_payload(m, plant, o.payload)
                payload_done = True
            bad = loop.run(k0, k1)
            if bad >= 0:
                _diverged(plant, controller, v, t_ref[bad] + substeps * h, o.v_max, log_qa[bad // log_every])
        loop.closure_residuals(plant, rd)
    for k in range(0 if loop is None else n_steps, n_steps):
        t = t_ref[k]
        if progress is not None and k % 1000 == 0:
            progress(k, n_steps)
        if not payload_done and t >= o.payload.time:
            _add_payload(m, plant, o.payload)
            payload_done = True
        # --- sensors
        qa_true, va_true = q[iqa], v[ia]
        qm = measure_q(qa_true)
        if difference:
            vm += alpha * ((qm - qm_prev) / o.dt_control - vm)
        else:
            vm = va_true
        qm_prev = qm
        # --- controller (zero-order hold over the control period); inputs are finite arrays of the
        # right size (reference checked once above, state every step below)
        r = (Reference(ref_qa[k], ref_va[k], ref_aa[k], ref_task[0][k], ref_task[1][k], ref_task[2][k])
             if ref_task is not None else Reference(ref_qa[k], ref_va[k], ref_aa[k]))
        if tau_ff is not None:
            r.tau_ff = tau_ff[k]
        tau_a = compute(t, qm, vm, r, None if extra_sensors is None else extra_sensors(q.copy(), v.copy()))
        if stepper is None:
            if limit is not None:  # (np.clip costs several times more on short vectors)
                tau_a = np.minimum(np.maximum(tau_a, neg_limit), limit)
            tau_full[ia] = tau_a
        elif type(tau_a) is not ndarray or tau_a.dtype != f64 or not tau_a.flags.c_contiguous:
            tau_a = np.ascontiguousarray(tau_a, float)
        # --- log (state at the start of the period)
        logging = k % log_every == 0
        if logging:
            i = k // log_every
            log_qa[i], log_va[i], log_qm[i], log_vm[i] = qa_true, va_true, qm, vm
            if stepper is None:
                log_tau[i] = tau_a
            elif read_task.joint_out.size:
                read_task_joints(q, log_x[i])
            if log_q is not None:
                log_q[i], log_v[i] = q, v
            if i % 100 == 0:
                L["closure_residual"][i] = np.linalg.norm(closure.residual(plant, rd, q))
            sig = controller.signals(copy=False) if has_signals else None
            if sig:
                if sig_logs is None:
                    sig_logs = {n: np.empty((n_log,) + np.shape(s)) for n, s in sig.items()}
                for n, s in sig.items():
                    sig_logs[n][i] = s
        # --- plant
        if stepper is not None:
            ok = step(tau_a, logging)  # q, v updated in place
            if logging:
                log_tau[i] = tau_applied
                read_task_pose(frame_pose, log_x[i])
            if not ok:
                _diverged(plant, controller, v, t + substeps * h, o.v_max, log_qa[k // log_every])
            if o.project and plant.nc:
                q[:], v[:] = project_state(plant, rd, q, v)
            continue
        for sub in range(substeps):
            tau = tau_full
            if friction is not None:
                tau = tau - friction(v)
            if disturbance is not None:
                tau = tau + disturbance(t)
            if task_wrench is not None:  # tau_ext = J^T F, J the task frame's world-aligned Jacobian
                Jf = pin.computeFrameJacobian(m, d, q, plant.task_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                tau = tau + Jf.T @ np.asarray(task_wrench(t), float)
            a = constraint_dynamics(m, d, q, v, tau, cms, cds, prox)
            if logging and sub == 0:  # constraintDynamics left the placements of q in d
                read_task(m, d, q, log_x[i])
            v = v + h * a
            q = integrate(m, q, h * v)
            t += h
        # |v|_inf <= |v|_2: one dot product clears the common case; NaN fails the comparison
        if not v.dot(v) <= v_max2 and not (np.isfinite(v).all() and np.abs(v).max() <= o.v_max):
            _diverged(plant, controller, v, t, o.v_max, log_qa[k // log_every])
        if o.project and plant.nc:
            q, v = project_state(plant, rd, q, v)
    wall = time.perf_counter() - wall0
    if progress is not None:
        progress(n_steps, n_steps)
    L["closure_residual"] = _fill_nan(L["closure_residual"])
    L["qa_ref"], L["va_ref"] = ref_qa[::log_every].copy(), ref_va[::log_every].copy()
    if has_x:
        L["x_ref"] = np.asarray(ref.x)[::log_every].copy()
    signals = {**L, **{f"ctrl_{n}": a for n, a in (sig_logs or {}).items()}}
    duration = n_steps * o.dt_control
    meta = {"robot": plant.name, "controller": controller.name, "controller_params": controller.params,
            "options": {k: v for k, v in dataclasses.asdict(o).items()
                        if k not in ("disturbance", "extra_sensors", "task_wrench")},
            "disturbance": _jsonable(o.disturbance) if o.disturbance else None,
            "task_wrench": _jsonable(o.task_wrench) if o.task_wrench else None,
            "seed": o.seed, "versions": versions(), "wall_time_s": wall,
            "engine": "python" if stepper is None else "native" if loop is None else "native-loop",
            "real_time_factor": duration / wall if wall > 0 else float("inf"),
            "actuated_joints": list(plant.actuated_joints), "task_names": list(plant.task_names)}
    return SimulationLog(t_ref[::o.log_every].copy(), signals, json.loads(json.dumps(meta, default=_jsonable)))


def _diverged(plant, controller, v, t, v_max, qa_logged):
    bad = "non-finite state" if not np.isfinite(v).all() else f"|v| = {np.abs(v).max():.3g} > v_max = {v_max:g}"
    raise SimulationDiverged(f"{plant.name} with {controller.name}: {bad} at t = {t:.6g} s; "
                             f"last logged actuated positions {qa_logged.tolist()}")


class _NativeStepper:
    """The compiled plant step bound to this run's model, data, constraints and state arrays."""

    def __init__(self, mod, plant, m, d, cms, cds, prox, q, v, h, substeps, v_max, limit, friction):
        self.tau_applied, self.frame_pose = np.zeros(plant.n_act), np.zeros(12)
        self._c = mod.PlantStepper(m, d, cms, cds, prox, q, v, self.tau_applied, self.frame_pose,
                                   [int(i) for i in plant.idx_va], h, substeps, int(plant.task_frame_id), v_max)
        self._c.set_torque_limit(np.zeros(0) if limit is None else np.ascontiguousarray(limit, float))
        if friction is None:
            self._c.set_friction(np.zeros(0), np.zeros(0), 1.0)
        else:
            self._c.set_friction(np.ascontiguousarray(friction.viscous, float),
                                 np.ascontiguousarray(friction.coulomb, float), float(friction.v_smooth))
        self.step = self._c.step


class _NativeLoop:
    """The compiled closed loop (parallel_dyn.native ClosedLoop) bound to this run's arrays: the
    same sensors, law, plant and logs as the Python loop of `simulate`."""

    SNAP_EVERY = 100  # closure residual logged every SNAP_EVERY logged periods, as in the Python loop

    def __init__(self, stepper, law, plant, L, controller, t_ref, ref_qa, ref_va, ref_aa, tau_ff, noise,
                 res, qm_prev, vm, alpha, o, difference, quantize, n_log):
        from . import native
        c = lambda a: None if a is None else np.ascontiguousarray(a, float)  # noqa: E731
        reader = kinematics.task_reader(plant)
        live = controller.signals(copy=False)  # the law's own arrays, which the C++ law writes
        self.sig_logs = {n: np.empty((n_log,) + np.shape(a)) for n, a in live.items()}
        self.q_snap = np.empty(((n_log + self.SNAP_EVERY - 1) // self.SNAP_EVERY, plant.nq))
        self.L = L
        arrays = {"t": c(t_ref), "ref_qa": c(ref_qa), "ref_va": c(ref_va), "ref_aa": c(ref_aa), "tau_ff": c(tau_ff),
                  "noise": noise, "qa": L["qa"], "va": L["va"], "qa_meas": L["qa_meas"], "va_meas": L["va_meas"],
                  "tau": L["tau"], "x": L["x"], "q": L.get("q"), "v": L.get("v"), "q_snap": self.q_snap,
                  "resolution": c(res), "qm_prev": c(qm_prev).copy(), "vm": c(vm).copy(),
                  "signals": [(live[n], self.sig_logs[n]) for n in self.sig_logs]}
        scalars = {"n_task": plant.n_task, "dt": float(o.dt_control), "alpha": float(alpha),
                   "difference": bool(difference), "quantize": bool(quantize), "log_every": int(o.log_every),
                   "snap_every": self.SNAP_EVERY, "idx_qa": [int(i) for i in plant.idx_qa],
                   "idx_va": [int(i) for i in plant.idx_va],
                   "task_pos": [(int(a), int(b)) for a, b in zip(reader.pos_out, reader.pos_src)],
                   "task_rot": [(int(a), int(b)) for a, b in zip(reader.rot_out, reader.rot_src)],
                   "task_joint": [(int(a), int(b), float(s)) for a, b, s in
                                  zip(reader.joint_out, reader.joint_q, reader.joint_scale)]}
        self._arrays = arrays  # the C++ loop holds buffers of these; keep them alive with it
        self._c = native.load().ClosedLoop(stepper._c, law, arrays, scalars)
        self.run = self._c.run

    def closure_residuals(self, plant, rd):
        res = self.L["closure_residual"]
        for j, q in enumerate(self.q_snap):
            res[j * self.SNAP_EVERY] = np.linalg.norm(closure.residual(plant, rd, q))


def _native_stepper(o, plant, m, d, cms, cds, prox, q, v, h, limit, friction):
    """The native plant step for these options, or None for the Python loop."""
    callables = [n for n in ("disturbance", "task_wrench") if getattr(o, n) is not None]
    if o.engine == "python" or (o.engine == "auto" and callables):
        return None
    if callables:
        raise InputError(f"engine='native' runs whole control periods in C++ and cannot call the Python "
                         f"{' and '.join(callables)} inside them; use engine='auto' or 'python'")
    if type(friction) is not Friction and friction is not None:
        if o.engine == "native":
            raise InputError(f"engine='native' computes the Friction law itself; {type(friction).__name__} "
                             f"is a different one: use engine='auto' or 'python'")
        return None
    from . import native
    mod = native.load()
    if mod is None:
        if o.engine == "native":
            raise InputError(f"engine='native' is unavailable: {native.unavailable_reason()}")
        return None
    return _NativeStepper(mod, plant, m, d, cms, cds, prox, q, v, h, o.substeps, o.v_max, limit, friction)


def _check_options(o: SimulationOptions):
    def bad(what):
        raise InputError(f"SimulationOptions.{what}")
    if not o.dt_control > 0:
        bad(f"dt_control must be > 0, got {o.dt_control}")
    if int(o.substeps) < 1 or int(o.log_every) < 1:
        bad(f"substeps and log_every must be >= 1, got {o.substeps}, {o.log_every}")
    if o.torque_limit is not None and not np.all(np.asarray(o.torque_limit, float) > 0):
        bad(f"torque_limit must be > 0, got {o.torque_limit}")
    s = o.sensors
    if not s.velocity_cutoff_hz > 0 or s.noise_std < 0:
        bad(f"sensors: velocity_cutoff_hz must be > 0 and noise_std >= 0, got {s.velocity_cutoff_hz}, {s.noise_std}")
    for name in ("counts_per_rev", "counts_per_m"):
        c = getattr(s, name)
        if c is not None and not c > 0:
            bad(f"sensors.{name} must be > 0 (or None for exact sensing), got {c}")
    if o.friction is not None and not o.friction.v_smooth > 0:
        bad(f"friction.v_smooth must be > 0, got {o.friction.v_smooth}")
    if o.engine not in ("auto", "native", "python"):
        bad(f"engine must be 'auto', 'native' or 'python', got {o.engine!r}")


def _check_reference(ref, n, plant):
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


def project_state(robot: Robot, rd, q, v, iterations: int = 2):
    """(q, v) moved to the nearest closure-consistent state (minimal-norm corrections)."""
    for _ in range(iterations):
        r, J = closure.residual_and_jacobian(robot, rd, q)
        q = pin.integrate(robot.model, q, -np.linalg.lstsq(J, r, rcond=1e-10)[0])
    _, J = closure.residual_and_jacobian(robot, rd, q)
    v = v - np.linalg.lstsq(J, J @ v, rcond=1e-10)[0]
    return q, v


def _fill_nan(a):
    idx = np.flatnonzero(~np.isnan(a))
    return np.interp(np.arange(len(a)), idx, a[idx]) if len(idx) else a


def _add_payload(m: pin.Model, plant: Robot, p: Payload):
    f = plant.model.frames[plant.task_frame_id]
    Y = pin.Inertia(p.mass, np.asarray(p.com, float), np.asarray(p.inertia, float))
    m.inertias[f.parentJoint] = m.inertias[f.parentJoint] + f.placement.act(Y)
