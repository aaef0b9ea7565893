"""Which engine runs a simulation, and what each compiled engine honours.

- "python": the loop of loop.py with `PythonPlantStep`, the definition;
- "native": the same loop with the plant's control period compiled (`CompiledPlantStep`);
- "native-loop": the whole loop compiled (`CompiledLoop`: sensors, law, plant, logs), for a controller
  whose law has a C++ form (registered in parallel_dyn.native.laws: laws.register).

The tables below list every option field and what each compiled engine does with it: HONOURED (the same
numbers as the Python loop: bitwise, or to rounding where libm's tanh or the summation order of a matrix
product differ from numpy's) or the reason it refuses the field when it is set (not None / False).
A field the compiled plant step refuses makes engine="native" raise InputError naming it and "auto" run
the Python loop; a field only the whole loop refuses makes it run the compiled plant step instead.
tests/test_engine_parity.py checks every field against these tables.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .. import closure, kinematics, native
from ..dynamics import ForwardDynamicsSettings
from ..errors import ClosureError, InputError, NativeBuildError, ReducedPlantUnavailable, SingularityError
from ..native import laws
from .options import Friction, SimulationOptions, friction_smoothing
from . import plants
from .plant import PROJECTION_ITERATIONS, Plant, constraint_dynamics_lacks

HONOURED = "honoured"
_CALLABLE_INSIDE = "a Python callable inside the control period"

# SimulationOptions fields under the compiled plant step. friction: the `Friction` law itself (a
# subclass, i.e. another law, is refused); sensors, extra_sensors, project: Python around the step.
PLANT_STEP = {
    "dt_control": HONOURED, "substeps": HONOURED, "torque_limit": HONOURED, "friction": HONOURED,
    "sensors": HONOURED, "extra_sensors": HONOURED, "payload": HONOURED, "baumgarte": HONOURED,
    "proximal": HONOURED, "project": HONOURED, "engine": HONOURED, "v_max": HONOURED, "seed": HONOURED,
    "log_every": HONOURED, "log_state": HONOURED, "plant": HONOURED, "python_law": HONOURED,
    "disturbance": _CALLABLE_INSIDE, "task_wrench": _CALLABLE_INSIDE,
    "base_acceleration": _CALLABLE_INSIDE + " (gravity set at every substep)",
    "phases": HONOURED,  # a new compiled step on the new closures, between periods
}
# ... under the whole compiled loop (what it refuses in addition falls back to the plant step)
WHOLE_LOOP = {**PLANT_STEP, "extra_sensors": "a Python callable every control period",
              "project": "the closure projection, Python between periods",
              "python_law": "the controller's Python law, asked for",
              "phases": HONOURED}  # the compiled loop continues on the new compiled step (set_stepper)
# The parts' fields, honoured by both compiled engines (the noise is drawn from the run's stream in
# the same order; a payload is added between compiled segments).
SENSORS = dict.fromkeys(("counts_per_rev", "counts_per_m", "velocity", "velocity_cutoff_hz", "noise_std"), HONOURED)
FRICTION = dict.fromkeys(("viscous", "coulomb", "v_smooth"), HONOURED)
PAYLOAD = dict.fromkeys(("time", "mass", "inertia", "com"), HONOURED)
# Controllers: the whole loop runs exactly the laws registered in parallel_dyn.native.laws (pd, l1,
# extended_l1; the feed-forward law only on a reference with a precomputed tau_ff; a case package's, such
# as its extended CTC, which may lift the extra_sensors / project refusals it reproduces in C++); every
# other law runs in Python (under the compiled plant step).


def refused(table: dict, o: SimulationOptions) -> list[tuple[str, str]]:
    """(field, reason) for every field of `o` that is set and that `table` refuses."""
    out = [(f, why) for f, why in table.items() if why != HONOURED and _is_set(getattr(o, f))]
    if table is PLANT_STEP or table is WHOLE_LOOP:
        if o.friction is not None and type(o.friction) is not Friction:
            out.append(("friction", f"{type(o.friction).__name__} is another law than the Friction it computes"))
    return out


def _is_set(value) -> bool:
    """Not None, False or an empty schedule (phases=())."""
    return not (value is None or value is False or (isinstance(value, (tuple, list)) and not value))


def describe_refused(no) -> str:
    """The (field, reason) pairs of `refused` as one phrase for a message."""
    return "; ".join(f"{f} (SimulationOptions.{f}: {why})" for f, why in no)


def resolve_plant(o: SimulationOptions, robot, q) -> tuple[str, str | None, object]:
    """(plant kind, why not 'reduced' or None, its plants.layout or None) for `o.plant` on `robot` at
    its initial configuration q: "auto" is "reduced" (the first registered family that fits; the generic
    one fits every robot) where the compiled plant step runs, else "closed-chain"; "reduced" raises
    ReducedPlantUnavailable on a robot that no family fits."""
    if o.plant == "closed-chain":
        return "closed-chain", "plant='closed-chain'", None
    if o.plant == "auto":
        no = refused(PLANT_STEP, o)
        why = ("engine='python'" if o.engine == "python" else
               f"the compiled plant step refuses {describe_refused(no)}" if no else
               f"parallel_dyn.native is unavailable: {native.unavailable_reason()}" if native.load() is None else None)
        if why is not None:
            return "closed-chain", why, None
        try:
            return "reduced", None, plants.layout(robot, q)
        except ReducedPlantUnavailable as e:
            return "closed-chain", str(e), None
    return "reduced", None, plants.layout(robot, q)


def plant_step(o: SimulationOptions, plant: Plant, q, v, h: float, limit, layout=None):
    """(the compiled plant step for this run, on q, v in place, None) or (None, why the Python one
    runs): engine="python"; under "auto" an option the compiled step refuses or the compiled code
    unavailable, which under "native" (or with the reduced plant: `layout`, from resolve_plant) raise
    InputError (naming the option) or NativeBuildError."""
    if o.engine == "python":
        return None, "engine='python'"
    why = constraint_dynamics_lacks(plant.robot) if layout is None else None
    if why is not None:  # the closed-chain plant on rows only the Python plant's KKT solve holds
        if o.engine == "native":
            raise InputError(f"engine='native' with plant='closed-chain': {why}; use plant='auto' or engine='python'")
        return None, f"{why}: the Python plant's KKT solve (dynamics.kkt_dynamics)"
    no = refused(PLANT_STEP, o)
    if no:
        if layout is not None:
            raise InputError(f"plant={o.plant!r}: the reduced plant runs whole control periods in C++ and cannot "
                             f"honour the option {describe_refused(no)}: use plant='closed-chain'")
        if o.engine == "native":
            raise InputError(f"engine='native' runs whole control periods in C++ and cannot honour the option "
                             f"{describe_refused(no)}: use engine='auto' or 'python'")
        return None, f"the compiled plant step refuses the option {describe_refused(no)}"
    mod, why = _plant_module(layout is None)
    if mod is None:
        if o.engine == "native" or layout is not None:
            what = "engine='native'" if layout is None else f"the reduced plant (plant={o.plant!r}, compiled only)"
            raise NativeBuildError(f"{what} is unavailable: {why}")
        return None, f"parallel_dyn.native is unavailable: {why}"
    return CompiledPlantStep(mod, plant, o, q, v, h, limit, layout), None


def _plant_module(closed_chain: bool):
    """(the compiled module of the plant: the closed chain's own, loaded on first use, or the core's with
    the reduced plants; None) or (None, why it is unavailable)."""
    mod = native.load()
    if mod is not None and closed_chain:
        mod = native.CLOSED_CHAIN.load()
        return mod, native.CLOSED_CHAIN.unavailable_reason()
    return mod, native.unavailable_reason()


def whole_loop_law(o: SimulationOptions, controller, step, has_tau_ff: bool, robot=None, ref=None):
    """(the controller's C++ law, None) when the whole loop can run compiled (call after
    controller.reset()), else (None, why not). robot, ref: the run's plant and reference, which a law
    registered with them needs (native/laws.py `Run`)."""
    if not isinstance(step, CompiledPlantStep):
        return None, "the plant step runs in Python"
    if step._several is not None:
        return None, "several task frames: the compiled loop logs one frame's pose"
    if robot is not None and robot.tendon_actuated:
        return None, "a tendon actuator: the compiled loop reads one joint per actuator"
    e = laws.entry(controller)
    honours = () if e is None else e.honours
    no = [(f, why) for f, why in refused(WHOLE_LOOP, o) if f not in honours]
    if no:
        return None, f"the compiled loop refuses the option {describe_refused(no)}"
    if e is None:
        return None, f"{type(controller).__name__} ({controller.name}) has no compiled law"
    try:
        law = laws.compiled_law(controller, run=laws.Run(robot, ref, o))
    except laws.Unsupported as exc:
        return None, f"{controller.name}'s compiled law: {exc}"
    if law is None:
        return None, f"{controller.name}'s compiled law is unavailable: {e.unavailable_reason()}"
    if law.needs_feedforward and not has_tau_ff:
        return None, f"{controller.name}'s compiled law needs the reference's precomputed tau_ff"
    if "project" in honours and hasattr(step.handle, "set_projection"):  # the closed chain's, in C++
        step.handle.set_projection(PROJECTION_ITERATIONS if o.project else 0)
    return law, None


def set_efforts(handle, o: SimulationOptions, limit, robot=None):
    """Give a compiled plant `handle` the torque limit (n_act,) or None, `o.friction`, and `robot`'s joint
    springs and dampers, dry friction (added to o.friction's Coulomb terms, smoothed alike:
    `options.friction_smoothing`) and tendon actuation."""
    handle.set_torque_limit(np.zeros(0) if limit is None else np.ascontiguousarray(limit, float))
    f = o.friction
    viscous, coulomb = (None, None) if f is None else (np.array(f.viscous, float), np.array(f.coulomb, float))
    if robot is not None:
        iq, iv, k, q0, d = robot.springs
        c = lambda a: np.ascontiguousarray(a, float)  # noqa: E731
        handle.set_springs(c(iq), c(iv), c(k), c(q0), c(d))
        handle.set_actuation(c(robot.S.ravel()) if robot.tendon_actuated else np.zeros(0))
        fi, fc = robot.dry_friction
        if fi.size:
            if viscous is None:
                viscous, coulomb = np.zeros(robot.nv), np.zeros(robot.nv)
            np.add.at(coulomb, fi, fc)
    if viscous is None:
        handle.set_friction(np.zeros(0), np.zeros(0), 1.0)
    else:
        handle.set_friction(np.ascontiguousarray(viscous), np.ascontiguousarray(coulomb), friction_smoothing(o))


class CompiledPlantStep:
    """The compiled plant step (parallel_dyn.native PlantStepper) on a run's plant, with
    `PythonPlantStep`'s interface: step(tau_a, x_out, t) -> ok, q, v (updated in place), set_state,
    tau_applied, t_end."""

    def __init__(self, mod, plant: Plant, o: SimulationOptions, q, v, h: float, limit, layout=None):
        """mod: the compiled module of the plant (`_plant_module`); layout: the reduced plant's
        (plants.layout's), or None for the closed-chain plant."""
        robot = plant.robot
        self.q, self.v = q, v
        self.tau_applied, self.frame_pose = np.zeros(robot.n_act), np.zeros(12)
        if layout is not None:
            self.handle = plants.compiled_plant(mod, plant, o, layout, q, v, h, self.tau_applied, self.frame_pose)
        else:
            self.handle = mod.PlantStepper(plant.model, plant.data, plant.constraint_models,
                                           plant.constraint_datas, plant.prox, q, v, self.tau_applied,
                                           self.frame_pose, [int(i) for i in robot.idx_va], h, o.substeps,
                                           int(robot.task_frame_id), o.v_max)
        set_efforts(self.handle, o, limit, robot)
        self.substeps, self.h, self._t = o.substeps, h, 0.0
        reader = kinematics.task_reader(robot)
        self._from_pose, self._from_joints = reader.from_pose, reader.from_joints
        self._joints = bool(reader.joint_out.size)
        # the compiled step records one frame's pose: several task frames are read here, from q
        self._several = (reader, plant.model, plant.model.createData()) if len(robot.task_frames) > 1 else None

    def step(self, tau_a, x_out, t: float) -> bool:
        """As PythonPlantStep.step (the task's joint coordinates read from q before the step, the
        pose ones from the placement the step records)."""
        if type(tau_a) is not np.ndarray or tau_a.dtype != np.float64 or not tau_a.flags.c_contiguous:
            tau_a = np.ascontiguousarray(tau_a, float)
        self._t = t
        if x_out is None:
            return self.handle.step(tau_a, False)
        if self._several is not None:
            reader, m, d = self._several
            pin.forwardKinematics(m, d, self.q)
            reader(m, d, self.q, x_out)
            return self.handle.step(tau_a, False)
        if self._joints:
            self._from_joints(self.q, x_out)
        ok = self.handle.step(tau_a, True)
        self._from_pose(self.frame_pose, x_out)
        return ok

    @property
    def t_end(self) -> float:
        """The end [s] of the last period stepped."""
        return self._t + self.substeps * self.h

    def set_state(self, q, v):
        """Continue from (q, v) (copied into the arrays the compiled step holds)."""
        self.q[:], self.v[:] = q, v

    def bare_step_seconds(self, repeat: int) -> float:
        """Mean wall time [s] of one constraintDynamics + integrate called from C++ at the current state
        (the floor of a plant step, free of Python's per-call cost)."""
        return self.handle.bare_step_seconds(repeat)


def bare_step_seconds(robot, q, v, h: float, settings: ForwardDynamicsSettings | None = None,
                      repeat: int = 2000, plant: str = "closed-chain") -> float | None:
    """`CompiledPlantStep.bare_step_seconds` for `robot` at the consistent state (q, v) with step h [s]
    (on copies of q, v; constrained-dynamics `settings`, default ForwardDynamicsSettings()) of the
    plant 'closed-chain' (constraintDynamics + integrate), 'reduced' (the first family that fits) or a
    family's name; None when the compiled code is unavailable or the robot does not fit that plant (the
    closed chain: rows constraintDynamics has no model for, `constraint_dynamics_lacks`)."""
    if plant == "closed-chain" and constraint_dynamics_lacks(robot):
        return None
    mod, _ = _plant_module(plant == "closed-chain")
    if mod is None:
        return None
    try:
        lay = (None if plant == "closed-chain" else
               plants.layout(robot, q, only=None if plant == "reduced" else plant))
    except ReducedPlantUnavailable:
        return None
    p = Plant(robot, settings or ForwardDynamicsSettings())
    step = CompiledPlantStep(mod, p, SimulationOptions(), np.array(q, float), np.array(v, float), h, None, lay)
    return step.bare_step_seconds(repeat)


_LAW_ERRORS = {"ClosureError": ClosureError, "SingularityError": SingularityError}


class CompiledLoop:
    """The compiled closed loop (parallel_dyn.native ClosedLoop) bound to a run's arrays: the same
    sensors, law, plant and logs as the loop of loop.py, over segments of periods (`run(k0, k1)` ->
    -1 or the period at whose end the state diverged)."""

    SNAP_EVERY = 100  # closure residual logged every SNAP_EVERY logged periods, as in the Python loop

    def __init__(self, step: CompiledPlantStep, law, robot, L: dict, controller, t_ref, ref_qa, ref_va, ref_aa,
                 tau_ff, noise, encoders, qm_prev, vm, o: SimulationOptions, n_log: int):
        c = lambda a: None if a is None else np.ascontiguousarray(a, float)  # noqa: E731
        reader = kinematics.task_reader(robot)
        live = controller.signals(copy=False)  # the law's own arrays, which the C++ law writes
        self.sig_logs = {n: np.empty((n_log,) + np.shape(a)) for n, a in live.items()}
        self.q_snap = np.empty(((n_log + self.SNAP_EVERY - 1) // self.SNAP_EVERY, robot.nq))
        self.L = L
        arrays = {"t": c(t_ref), "ref_qa": c(ref_qa), "ref_va": c(ref_va), "ref_aa": c(ref_aa), "tau_ff": c(tau_ff),
                  "noise": noise, "qa": L["qa"], "va": L["va"], "qa_meas": L["qa_meas"], "va_meas": L["va_meas"],
                  "tau": L["tau"], "x": L["x"], "q": L.get("q"), "v": L.get("v"), "q_snap": self.q_snap,
                  "resolution": c(encoders.resolution), "qm_prev": c(qm_prev).copy(), "vm": c(vm).copy(),
                  "signals": [(live[n], self.sig_logs[n]) for n in self.sig_logs]}
        scalars = {"n_task": robot.n_task, "dt": float(o.dt_control), "alpha": float(encoders.alpha),
                   "difference": bool(encoders.difference), "quantize": bool(encoders.quantize),
                   "log_every": int(o.log_every), "snap_every": self.SNAP_EVERY,
                   "idx_qa": [int(i) for i in robot.idx_qa], "idx_va": [int(i) for i in robot.idx_va],
                   "task_pos": [(int(a), int(b)) for a, b in zip(reader.pos_out, reader.pos_src)],
                   "task_rot": [(int(a), int(b)) for a, b in zip(reader.rot_out, reader.rot_src)],
                   "task_joint": [(int(a), int(b), float(s)) for a, b, s in
                                  zip(reader.joint_out, reader.joint_q, reader.joint_scale)]}
        self._arrays = arrays  # the C++ loop holds buffers of these; keep them alive with it
        self.handle = native.load().ClosedLoop(step.handle, law, arrays, scalars)
        self.step = step  # the compiled plant step being run (a phase event replaces it)
        self.run = self.handle.run
        self.k_done = 0  # periods finished before the segment being run (run_all)

    def run_all(self, t_ref, plant: Plant, payload, progress, phases=None) -> int:
        """Every period, in segments cut at each 1000th (for `progress(k, n)`, and so that Ctrl-C keeps
        the segments done: `k_done`), where the payload comes (added to the plant between segments) and
        where a phase event is due (`phases`: the run's PhaseSchedule, bound; its `switch_compiled` gives
        the new Plant and compiled step, which the loop continues on). Returns -1, or the period at whose
        end the state diverged."""
        n = len(t_ref)
        cuts = {0, n}
        cuts.update(range(1000, n, 1000))  # also what an interrupted run keeps (self.k_done)
        if payload is not None:
            cuts.add(min(int(np.searchsorted(t_ref, payload.time)), n))
        if phases is not None:
            cuts.update(phases.periods(t_ref))
        cuts = sorted(cuts)
        payload_done = payload is None
        for k0, k1 in zip(cuts, cuts[1:]):
            self.k_done = k0  # (before progress, which Ctrl-C may interrupt: the segments before k0 are done)
            if progress is not None and k0 % 1000 == 0:
                progress(k0, n)
            if not payload_done and t_ref[k0] >= payload.time:
                plant.add_payload(payload)
                payload_done = True
            if phases is not None and phases.due(t_ref[k0]):
                plant, step = phases.switch_compiled(t_ref[k0], plant, payload if payload_done else None)
                self.handle.set_stepper(step.handle)
                self.step = step
            try:
                bad = self.run(k0, k1)
            except RuntimeError as e:  # a C++ law's failure, "ClosureError: ..." (the class to raise first)
                kind, _, msg = str(e).partition(": ")
                if type(e) is not RuntimeError or kind not in _LAW_ERRORS:
                    raise
                raise _LAW_ERRORS[kind](msg) from None
            if bad >= 0:
                return bad
        return -1

    def closure_residuals(self, robot, rd, log_every: int = 1, phases=None):
        """Fill the log's closure residual from the configurations the loop kept (each on the closures
        of the phase it was taken in, with `phases`, the run's PhaseSchedule)."""
        res = self.L["closure_residual"]
        for j, q in enumerate(self.q_snap):
            i = j * self.SNAP_EVERY
            if phases is not None:
                robot, rd = phases.view_at(i * log_every)
            res[i] = np.linalg.norm(closure.residual(robot, rd, q))
