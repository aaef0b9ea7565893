"""Timing of the core algorithms (benchmarks measure; tests assert correctness)."""
from __future__ import annotations

import json
import time
import timeit
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from . import closure, controllers as ctl, dynamics, kinematics, progress, registry, simulation as S
from .errors import InputError, SimulationDiverged, UnderactuatedError
from .mjcf import mujoco_stepper
from .registry import load
from .robot import Robot
from .simulation import bare_step_seconds, plants as families
from .studies.runner import json_safe


def _robot(robot) -> Robot:
    return robot if isinstance(robot, Robot) else load(robot)


def _median_us(fn, repeat, number=None):
    number = number or max(1, repeat // 10)
    times = timeit.repeat(fn, number=number, repeat=max(5, repeat // number))
    return 1e6 * float(np.median(times)) / number


def per_sample_us(fn, n: int, repeat: int = 1) -> tuple[float, float]:
    """(wall, CPU) time of fn() per sample [us], fn processing n samples; the best of `repeat` calls each.
    The CPU time (this process's, time.process_time) does not count what other processes take from the
    machine's cores; the wall time does."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return 1e6 * wall / n, 1e6 * cpu / n


def core_timings(robot, repeat: int = 200, seed: int = 0) -> dict:
    """Median wall times [us] for one robot (a Robot, or a registered name) at its home configuration; the
    plant steps from C++: the closed chain, the generic reduced plant, and the family `plant="auto"` runs.
    An underactuated robot (no inverse model: the 2F-85, Cassie with its springs) is timed at a velocity of
    the mechanism, its forward dynamics' acceleration and zero efforts, without inverse dynamics."""
    r = _robot(robot)
    name = r.name
    rd = r.create_data()
    rng = np.random.default_rng(seed)
    q = closure.solve_closure(r, rd, r.q_home)
    try:
        v = kinematics.velocity_map(r, rd, q) @ rng.uniform(-0.2, 0.2, r.n_act)
        a = kinematics.complete_acceleration(r, rd, q, v, rng.uniform(-1, 1, r.n_act))
        tau = dynamics.inverse_dynamics(r, rd, q, v, a).tau_a
        inverse = lambda: dynamics.inverse_dynamics(r, rd, q, v, a)  # noqa: E731
    except UnderactuatedError:
        _, J = closure.residual_and_jacobian(r, rd, q)
        _, s, vt = np.linalg.svd(J)
        free = vt[int((s > 1e-9 * s[0]).sum()):].T  # the closed chain's velocities
        v, tau, inverse = free @ rng.uniform(-0.2, 0.2, free.shape[1]), np.zeros(r.n_act), None
        a = dynamics.forward_dynamics(r, rd, q, v, np.zeros(r.nv))
    qa = q[r.idx_qa]

    def solve():  # warm-started closure solve after a 1 mrad / 1 mm actuator step
        q0 = q.copy()
        q0[r.idx_qa] = qa + 1e-3
        closure.solve_closure(r, rd, q0)

    dynamics.setup_forward_dynamics(r, rd, dynamics.ForwardDynamicsSettings(100.0, 20.0))
    tau_full, dt = r.S.T @ tau, 1e-4

    def fd_step():
        acc = dynamics.forward_dynamics(r, rd, q, v, tau_full)
        pin.integrate(r.model, q, (v + dt * acc) * dt)

    # lcaba: the same KKT solution through the constrained articulated-body algorithm
    cms, cds = rd.rigid_constraint_models, rd.rigid_constraint_datas
    pin.computeJointMinimalOrdering(r.model, rd.data, cms)

    def lcaba():
        pin.lcaba(r.model, rd.data, q, v, tau_full, cms, cds, rd.prox)

    return {"robot": name, "nq": r.nq, "nv": r.nv, "nc": r.nc, "aba_us": _median_us(lambda: pin.aba(r.model, rd.data, q, v, tau_full), repeat),
            "bare_cpp_us": _bare_cpp_us(r, rd, q, v, dt),
            "reduced_cpp_us": _bare_cpp_us(r, rd, q, v, dt, plant="reduced"),
            "generic_cpp_us": _bare_cpp_us(r, rd, q, v, dt, plant="generic"),
            "family": _family(r, q),
            "lcaba_us": _median_us(lcaba, repeat),
            "integrate_us": _median_us(lambda: pin.integrate(r.model, q, v * dt), repeat),
            "closure_solve_us": _median_us(solve, repeat // 4 or 1),
            "inverse_dynamics_us": None if inverse is None else _median_us(inverse, repeat),
            "fd_step_us": _median_us(fd_step, repeat),
            "constraintDynamics_us": _median_us(lambda: dynamics.forward_dynamics(r, rd, q, v, tau_full), repeat),
            "rnea_us": _median_us(lambda: pin.rnea(r.model, rd.data, q, v, a), repeat)}


def _bare_cpp_us(r, rd, q, v, dt, repeat=2000, plant="closed-chain"):
    """One plant step called from C++ (parallel_dyn.native) [us], None without it: constraintDynamics +
    integrate (rd's forward-dynamics settings), with plant='reduced' the reduced-coordinate step of the
    first family that fits, or a family's own (plant='generic'); the floor of one step, free of Python's
    per-call cost (the best of 8 repetitions: a shared machine's noise only adds)."""
    times = [bare_step_seconds(r, q, v, dt, rd.fd_settings, repeat, plant) for _ in range(8)]
    return None if times[0] is None else 1e6 * min(times)


def _against_mujoco(r, mj_time, rounds: int = 8) -> dict:
    """mj_step and our plant steps from C++ [us] (closed chain, generic, the family auto runs), timed in
    `rounds` interleaved rounds, each the best of its rounds: a shared machine's slow spells (seen here:
    the same step 1.5-2 x slower for seconds) then hit every column of a row alike, so the ratios hold."""
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    v = np.zeros(r.nv)
    plants = {"bare_cpp_us": "closed-chain", "generic_cpp_us": "generic", "reduced_cpp_us": "reduced"}
    best = dict.fromkeys([*plants, "mujoco_step_us"], float("inf"))
    for _ in range(rounds):
        best["mujoco_step_us"] = min(best["mujoco_step_us"], mj_time(25, 100))
        for key, plant in plants.items():
            t = bare_step_seconds(r, q, v, 1e-4, dynamics.ForwardDynamicsSettings(100.0, 20.0), 1000, plant)
            best[key] = None if t is None else min(best[key] or float("inf"), 1e6 * t)
    return best


def _family(r, q) -> str | None:
    """The reduced plant's family that plant='auto' runs on `r` (None: none fits)."""
    try:
        return families.layout(r, q).kind
    except families.ReducedPlantUnavailable:
        return None


def bare_step_us(timings: dict) -> float:
    """The Pinocchio calls of one simulation step: constraintDynamics + integrate [us]."""
    return timings["constraintDynamics_us"] + timings["integrate_us"]


def full_step_timings(robot, controller: str = "pd", steps: int = 1000, repeat: int = 5,
                      bare_calls_us: float | None = None, engine: str = "auto", plant: str = "closed-chain") -> dict:
    """One full simulation step (controller + constrained dynamics + integration + logging) against
    the bare Pinocchio calls it makes (constraintDynamics + integrate), both medians measured in this
    process (bare_calls_us: already measured by `core_timings`). engine, plant: SimulationOptions'."""
    r = _robot(robot)
    name = r.name
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    dt = 1e-4
    z = np.zeros((steps, r.n_act))
    ref = SimpleNamespace(t=np.arange(steps) * dt, qa=np.tile(q[r.idx_qa], (steps, 1)), va=z, aa=z.copy())
    c = ctl.create(controller, None, r.n_act, dt)
    opts = S.SimulationOptions(dt_control=dt, log_state=False, engine=engine, plant=plant)
    per_step = []
    for _ in range(repeat):
        log = S.simulate(r, c, ref, opts, q0=q, v0=np.zeros(r.nv))
        per_step.append(1e6 * log.metadata["wall_time_s"] / steps)
    bare = bare_calls_us or bare_step_us(core_timings(r))
    step_us = float(np.median(per_step))
    return {"robot": name, "controller": controller, "full_step_us": step_us, "bare_calls_us": bare,
            "ratio": step_us / bare, "engine": log.metadata["engine"]}


def run_bench(names=None, json_out=False, mujoco=True, scaling_runs=0, only=None):
    """`parallel-dyn bench`: the per-robot table (bare Pinocchio calls, closure solve, inverse
    dynamics, full step and its ratio to the bare calls, the plant steps from C++: closed chain, generic
    reduced plant and the family auto runs, and MuJoCo's step of the robot's own export), then each
    benched registered robot's benchmarks (robot.yaml `benchmarks`: fn(timings, options) -> dict with a
    'summary' line, or None to skip; options.study_scaling = scaling_runs, the runs per configuration
    of a study-scaling measurement, 0 = none). names: registered names or Robots (a robot file's); only:
    the registered benchmarks to run (their names; default all)."""
    names = names or registry.names()
    rows = []
    registered = set(registry.names())
    for n in progress.iterate(names, "bench", "robot", leave=False):
        n = _robot(n)
        row = core_timings(n)
        row["registered"] = n.name in registered
        try:
            py = full_step_timings(n, bare_calls_us=bare_step_us(row), engine="python")
            row.update(full_step_timings(n, bare_calls_us=bare_step_us(row)))
            row.update(full_step_us_python=py["full_step_us"], ratio_python=py["ratio"],
                       ratio_cpp=None if row["bare_cpp_us"] is None else row["full_step_us"] / row["bare_cpp_us"])
        except (InputError, SimulationDiverged) as e:  # a nominal-only model (singular tree mass matrix), or
            # default PD gains that do not hold an imported robot: no full step
            row.update(full_step_us=None, ratio=None, full_step_us_python=None, ratio_python=None, ratio_cpp=None,
                       full_step_skipped=str(e))
        if mujoco:
            try:
                row.update(_against_mujoco(n, mujoco_stepper(n)))
                # like for like: mj_step(m, d, nstep) runs its steps in C, so ours is the step called
                # from C++ when the compiled module is there (the Python call adds ~1-5 us a step), of
                # the plant that `plant='auto'` runs (the reduced one of the first family that fits)
                cpp = row["reduced_cpp_us"] if row["reduced_cpp_us"] is not None else row["bare_cpp_us"]
                ours = cpp if cpp is not None else row["fd_step_us"]
                row["ours_over_mujoco"] = ours / row["mujoco_step_us"]
                row["ours_over_mujoco_from"] = ("Python" if cpp is None else
                                                f"C++, {row['family']} plant" if row["reduced_cpp_us"] is not None
                                                else "C++")
                row["closed_chain_over_mujoco"] = (None if row["bare_cpp_us"] is None else
                                                   row["bare_cpp_us"] / row["mujoco_step_us"])
                row["generic_over_mujoco"] = (None if row["generic_cpp_us"] is None else
                                              row["generic_cpp_us"] / row["mujoco_step_us"])
                row["fd_step_over_mujoco"] = row["fd_step_us"] / row["mujoco_step_us"]
            except ImportError:
                row["mujoco_step_us"] = row["ours_over_mujoco"] = row["fd_step_over_mujoco"] = None
                row["closed_chain_over_mujoco"] = row["generic_over_mujoco"] = None
        # a specialised family earns its place where it beats the generic plant by >= 1.5 x (same run)
        row["family_speedup"] = (row["generic_cpp_us"] / row["reduced_cpp_us"]
                                 if row["family"] not in (None, "generic") and row["generic_cpp_us"] else None)
        rows.append(row)
    options = SimpleNamespace(study_scaling=scaling_runs)
    extra = {}
    for row in rows:
        if not row["registered"]:
            continue
        for key, fn in registry.get(row["robot"]).benchmarks().items():
            if only is not None and registry.normalize_name(key) not in {registry.normalize_name(k) for k in only}:
                continue
            result = fn(row, options)
            if result is not None:
                extra[registry.normalize_name(key)] = result
    if json_out:
        print(json.dumps(json_safe({"robots": rows, **extra}), indent=1, allow_nan=False))  # strict: null, not NaN
        return rows, extra
    cols = [("nc", "nc", "d"), ("rnea_us", "rnea", ".1f"), ("aba_us", "aba", ".1f"),
            ("constraintDynamics_us", "constrDyn", ".1f"), ("lcaba_us", "lcaba", ".1f"),
            ("closure_solve_us", "closure", ".0f"), ("inverse_dynamics_us", "ID", ".0f"),
            ("bare_cpp_us", "bare C++", ".1f"), ("generic_cpp_us", "generic", ".1f"),
            ("reduced_cpp_us", "auto", ".1f"), ("family_speedup", "gen/fam", ".2f"),
            ("full_step_us_python", "step (py)", ".1f"),
            ("full_step_us", "full step", ".1f"), ("ratio", "full/bare", ".2f"), ("ratio_cpp", "/bare C++", ".2f"),
            ("mujoco_step_us", "mj_step", ".1f"), ("generic_over_mujoco", "gen/mj", ".2f"),
            ("ours_over_mujoco", "auto/mj", ".2f")]
    print(f"{'robot':<18}" + "".join(f"{h:>11}" for _, h, _ in cols))
    print("(median us; full step = PD + dynamics + integration + log, compiled loop; step (py) = the same with "
          "engine='python'; bare = constraintDynamics + integrate called from Python, bare C++ = from C++, "
          "generic = the generic reduced plant's step from C++, auto = the step of the family plant='auto' "
          "runs (gen/fam: how much faster than the generic one); auto/mj = auto's step, else bare C++ "
          "(else the Python call), over mj_step of the robot's own MJCF export)")
    for row in sorted(rows, key=lambda r: r["nc"]):  # by number of closure rows: how cost grows with closures
        cells = "".join(f"{'-':>11}" if row.get(k) is None else f"{row[k]:>11{f}}" for k, _, f in cols)
        print(f"{row['robot'][:18]:<18}{cells}")
    for result in extra.values():
        print(result["summary"])
    return rows, extra
