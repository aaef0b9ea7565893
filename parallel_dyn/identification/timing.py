"""Timings of the identification for `parallel-dyn bench` (a robot's registered benchmarks call these): the
base regressor of a 10,000-sample run, and `parallel-dyn identify` end to end on a 10,000-sample log."""
from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import batch, registry
from .model import IdentificationModel
from .pipeline import one_blas_thread

SAMPLES = 10_000


def _reference(robot, traj, n: int, dt: float):
    return batch.actuated_reference(robot, traj, np.arange(n) * dt)


def regressor_seconds(robot, traj, n: int = SAMPLES, dt: float = 1e-3, repeat: int = 3) -> dict:
    """Wall and CPU seconds (the best of `repeat`) of the base regressor W_b (n n_act, n_b) of n samples of
    `traj` at dt [s]: the closure-consistent states from the actuated samples (`IdentificationModel.states`)
    and the regressor's base columns (`observation`), one BLAS thread; the base parameters are computed
    before, once (`base_s`)."""
    model = IdentificationModel(robot)
    ref = _reference(robot, traj, n, dt)
    with one_blas_thread():
        t0 = time.perf_counter()
        basis = model.base_parameters()
        base_s = time.perf_counter() - t0
        wall = cpu = float("inf")
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            W, _ = model.observation(model.states(ref.qa, ref.va, ref.aa), basis.index)
            wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return {"samples": n, "rows": int(W.shape[0]), "base_parameters": int(basis.rank), "wall_s": wall, "cpu_s": cpu,
            "base_s": base_s, "per_sample_us": 1e6 * cpu / n}


def identify_end_to_end(name: str, traj, n: int = SAMPLES, dt: float = 1e-3, noise: float = 0.01) -> dict:
    """`parallel-dyn identify NAME --log RUN.npz --consistent --out identified.urdf --json` in a new process, timed
    from its start to its exit (imports, robot, base parameters, data chain, estimation, the physically
    consistent standard parameters, robot file): wall and CPU
    (user + system) seconds. RUN.npz: n samples of `traj` at dt [s], its efforts the robot's own inverse
    dynamics (through the regressor) with viscous and Coulomb friction and `noise` x their RMS of noise."""
    robot = registry.load(name)
    model = IdentificationModel(robot)
    ref = _reference(robot, traj, n, dt)
    with one_blas_thread():
        W, _ = model.observation(model.states(ref.qa, ref.va, ref.aa))
    tau = (W @ model.standard(viscous=0.05, coulomb=0.1)).reshape(n, robot.n_act)
    tau += noise * np.sqrt(np.mean(tau ** 2, axis=0)) * np.random.default_rng(0).normal(size=tau.shape)
    with tempfile.TemporaryDirectory() as tmp:
        log, out = Path(tmp) / "run.npz", Path(tmp) / "identified.urdf"
        np.savez(log, t=ref.t, qa=ref.qa, tau=tau)
        exe = Path(sys.executable).with_name("parallel-dyn")
        cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "parallel_dyn.cli"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run(cmd + ["identify", name, "--log", str(log), "--consistent", "--out", str(out), "--json"],
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode:
            raise RuntimeError(f"`parallel-dyn identify {name}` failed: {done.stderr.strip()}")
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    summary = json.loads(done.stdout)
    return {"samples": n, "wall_s": wall, "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "rows": summary["rows"], "base_parameters": summary["base_parameters"], "decimate": summary["decimate"],
            "rel_rms": max(summary["per_joint"]["rel_rms"]), "consistent": summary["consistent"]}


def benchmark(name: str, trajectory: str) -> dict:
    """Both timings on the registered robot `name` along its trajectory `trajectory` (1 kHz), with the summary
    line of `parallel-dyn bench` (targets: <= 2 s and <= 10 s on this project's 2-core machine)."""
    traj = registry.trajectory(name, trajectory)
    reg = regressor_seconds(registry.load(name), traj)
    e2e = identify_end_to_end(name, traj)
    return {"regressor": reg, "identify": e2e, "summary": (
        f"{name} identification: base regressor of {reg['samples']} samples ({reg['rows']} x {reg['base_parameters']}) "
        f"{reg['cpu_s']:.2f} s CPU ({reg['wall_s']:.2f} s wall; target <= 2); `parallel-dyn identify` end to end on a "
        f"{e2e['samples']}-sample log {e2e['wall_s']:.2f} s wall ({e2e['cpu_s']:.2f} s CPU; target <= 10)")}
