"""The Veloce's benchmark for `parallel-dyn bench`: the 10 kHz extended-L1 closed loop's real-time factor."""
from __future__ import annotations

import json
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ... import batch, benchmark, closure, controllers as ctl, registry, simulation as S
from ...identification import timing as identification_timing
from ...nominal import ClosedChainModel
from ...registry import load
from . import l1_study
from .feedforward import book_feedforward


def extended_l1_rtf(timings: dict, options) -> dict:
    """`rtf` with the bare plant steps of this bench run's timings, and its summary line."""
    v = rtf(bare_calls_us=timings.get("reduced_cpp_us"), bare_closed_chain_us=benchmark.bare_step_us(timings))
    v["summary"] = (f"Veloce 10 kHz extended L1 (veloce-l1 setup): real-time factor {v['rtf']:.2f} on the {v['plant']} "
                    f"plant ({v['step_us']:.1f} us per control step = {v['ratio']:.2f} x its bare plant step "
                    f"{v['bare_calls_us']:.1f} us from C++; bound with everything else free: {v['rtf_bound']:.1f}; engine "
                    f"{v['engine']}); closed-chain plant (constraintDynamics): {v['rtf_closed_chain']:.2f} "
                    f"({v['step_us_closed_chain']:.1f} us); engine='python': {v['rtf_python']:.2f} "
                    f"({v['step_us_python']:.1f} us)")
    return v


def rtf(duration: float = 1.0, bare_calls_us: float | None = None, bare_closed_chain_us: float | None = None,
        repeat: int = 3) -> dict:
    """Real-time factor (simulated s per wall s) of the 10 kHz Veloce closed loop with extended L1,
    in the veloce-l1 reproduction setup (full plant, friction, payload, encoders); reference sampling
    and feed-forward precomputation excluded (they are done once per trajectory). Best of `repeat`
    runs per configuration (the machine's load only ever slows a run down): the setup's plant ('auto':
    the reduced-coordinate one, compiled loop), the closed-chain plant (constraintDynamics) in the
    compiled loop, and engine='python' with the Python law and the closed-chain plant, i.e. the code
    before parallel_dyn.native. bare_calls_us: the reduced plant's bare step [us] (measured if None)."""
    robot = load("veloce")
    dt = 1e-4
    times = np.arange(int(round(duration / dt))) * dt
    ref = batch.actuated_reference(robot, registry.trajectory("veloce", "pick-and-place"), times)
    ref.tau_ff = book_feedforward(ref)
    opts = l1_study.plant_options(robot, l1_study.PlantSetup(), dt)
    out = {}
    for suffix, engine, plant in (("_python", "python", "closed-chain"), ("_closed_chain", "auto", "closed-chain"),
                                  ("", "auto", opts.plant)):
        opts.engine, opts.plant = engine, plant
        for log_state in (True, False):
            opts.log_state = log_state
            c = ctl.create("extended_l1", None, 4, dt, l1_study.NoModel())  # engine python: Python law too
            rtf = []
            for _ in range(repeat):
                log = S.simulate(robot, c, ref, opts)
                rtf.append(log.metadata["real_time_factor"])
            out[("rtf_log_state" if log_state else "rtf") + suffix] = max(rtf)
        if suffix == "":
            out["engine"], out["plant"] = log.metadata["engine"], log.metadata["plant"]
    for suffix in ("", "_closed_chain", "_python"):
        out["step_us" + suffix] = 1e6 * dt / out["rtf" + suffix]
    bare_cc = bare_closed_chain_us or benchmark.bare_step_us(benchmark.core_timings("veloce"))
    bare = bare_calls_us if out["plant"] == "reduced" else bare_cc
    if bare is None:  # one step of the plant that ran, from C++
        q0 = closure.solve_closure(robot, robot.create_data(), robot.q_home)
        bare = 1e6 * S.bare_step_seconds(robot, q0, np.zeros(robot.nv), dt, plant=out["plant"])
    out["bare_calls_us"], out["bare_closed_chain_us"] = bare, bare_cc
    out["ratio"] = out["step_us"] / bare
    out["rtf_bound"] = 1e6 * dt / bare  # if everything but the plant cost nothing
    return out


# --- reference preparation (actuated reference + feed-forward) and the simulate command end to end ---------------
SIMULATE = ["simulate", "veloce", "--controller", "extended_l1", "--trajectory", "pick-and-place", "--json"]


def _prepare(robot, model, traj, times, method="auto"):
    """What `parallel-dyn simulate` prepares before its loop: the actuated reference and the feed-forward."""
    ref = batch.actuated_reference(robot, traj, times, method=method)
    ref.tau_ff = batch.feedforward(model, ref, method=method)
    return ref


def reference_preparation(timings: dict, options) -> dict:
    """Reference preparation per sample (actuated reference + feed-forward of the controllers' nominal
    model, as `parallel-dyn simulate` does it) along the whole pick-and-place path at 10 kHz (80,000
    samples) with `parallel_dyn.batch` (closed forms), and with method='general' on its first 200 samples
    (the path before: its cost per sample does not depend on the count); then `parallel-dyn simulate veloce
    --controller extended_l1 --trajectory pick-and-place` end to end (`simulate_end_to_end`)."""
    robot, model = load("veloce"), ClosedChainModel(load("veloce_simplified"))
    traj = registry.trajectory("veloce", "pick-and-place")
    dt = 1e-4
    times = np.arange(int(round(traj.duration / dt))) * dt
    out = {"samples": len(times), "status": batch.closed_form_status(robot),
           "feedforward_status": batch.closed_form_status(model.robot)["actuated_dynamics"],
           }
    (bw, bc), (gw, gc) = (benchmark.per_sample_us(lambda: _prepare(robot, model, traj, times), len(times), 3),
                          benchmark.per_sample_us(lambda: _prepare(robot, model, traj, times[:200], "general"), 200))
    out.update(prep_us=bw, prep_cpu_us=bc, prep_general_us=gw, prep_general_cpu_us=gc, general_over_batch=gc / bc)
    out.update(simulate_end_to_end())
    out["summary"] = (
        f"Veloce reference preparation (actuated reference + feed-forward, {len(times)} samples at 10 kHz), per sample, "
        f"CPU (wall): {bc:.2f} ({bw:.2f}) us all at once (target <= 10) vs {gc:.0f} ({gw:.0f}) us general "
        f"(x{gc / bc:.0f}); `parallel-dyn {' '.join(SIMULATE[:-1])}` end to end: "
        f"{out['e2e_wall_s']:.2f} s wall ({out['e2e_cpu_s']:.2f} s CPU) for {out['simulated_s']:g} s simulated: "
        f"end-to-end real-time factor {out['e2e_rtf']:.2f} (CPU {out['e2e_rtf_cpu']:.2f}), loop {out['loop_rtf']:.2f}")
    return out


def simulate_end_to_end() -> dict:
    """`parallel-dyn simulate veloce --controller extended_l1 --trajectory pick-and-place` in a new process,
    timed from its start to its exit (imports, robot loading, reference, loop, summary): wall and CPU
    (user + system) seconds, the simulated seconds over each (end-to-end real-time factors), and the loop's
    own real-time factor from its --json output. The wall time includes whatever else runs on the machine;
    the CPU time does not."""
    exe = Path(sys.executable).with_name("parallel-dyn")
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "parallel_dyn.cli"]
    if shutil.which(cmd[0]) is None and not Path(cmd[0]).is_file():
        cmd = [sys.executable, "-m", "parallel_dyn.cli"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd + SIMULATE, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = json.loads(done.stdout)
    sim = summary["duration_s"]
    return {"e2e_wall_s": wall, "e2e_cpu_s": cpu, "simulated_s": sim, "e2e_rtf": sim / wall, "e2e_rtf_cpu": sim / cpu,
            "loop_rtf": summary["real_time_factor"], "engine": summary["engine"]}


def reference_scaling(sizes=(100, 1_000, 10_000, 100_000)) -> dict:
    """Per-sample CPU time [us] of the reference preparation (`reference_preparation`) with `parallel_dyn.batch`
    over the pick-and-place path sampled at each of `sizes`, and of the general path at 100 samples."""
    robot, model = load("veloce"), ClosedChainModel(load("veloce_simplified"))
    traj = registry.trajectory("veloce", "pick-and-place")
    rows = {str(n): benchmark.per_sample_us(lambda: _prepare(robot, model, traj, np.linspace(0, traj.duration, n)), n,
                                            3 if n <= 10_000 else 1)[1] for n in sizes}
    times = np.linspace(0, traj.duration, 100)
    return {"batch_us": rows, "clock": "CPU",
            "general_us": benchmark.per_sample_us(lambda: _prepare(robot, model, traj, times, "general"), 100)[1]}


def reference_growth(timings: dict, options) -> dict:
    """`reference_scaling` with its summary line: how the per-sample cost grows with the samples."""
    sc = reference_scaling()
    rows = ", ".join(f"{int(n):.0e}: {us:.2f}" for n, us in sc["batch_us"].items())
    return {**sc, "summary": f"Veloce reference preparation per sample [us] against the number of samples, all at once: "
                             f"{rows}; general (sample by sample): {sc['general_us']:.0f}"}


def identification(timings: dict, options) -> dict:
    """The base regressor of a 10,000-sample run and `parallel-dyn identify` end to end on a 10,000-sample log,
    along the registered excitation (`identification.timing`)."""
    return identification_timing.benchmark("veloce", "identification-excitation")
