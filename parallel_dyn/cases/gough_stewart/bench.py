"""The Gough-Stewart's benchmarks for `parallel-dyn bench`: inverse dynamics along Tsai trajectory 1 (sample
by sample, and all at once against the plain-numpy reference model, with its cost against the number of
samples), and the extended-CTC study runner's scaling with the number of workers."""
from __future__ import annotations

import importlib.util
import tempfile
import time
from pathlib import Path

import numpy as np

from ... import batch, dynamics, registry
from ...benchmark import per_sample_us
from ...identification import timing as identification_timing
from ...registry import load
from .ectc_protocol import run_one
from .ectc_study import run_study


def inverse_dynamics_rate(timings: dict, options) -> dict:
    """Samples per second of `id_rate`, and its summary line."""
    rate = id_rate()
    return {"samples_per_s": rate,
            "summary": f"Gough-Stewart inverse dynamics along Tsai trajectory 1: {rate:.0f} samples/s"}


def extended_ctc_scaling(timings: dict, options) -> dict | None:
    """`study_scaling(options.study_scaling)` when asked for (> 0 runs), with its summary lines."""
    if not options.study_scaling:
        return None
    sc = study_scaling(options.study_scaling)
    sc["summary"] = "\n".join(
        f"extended-CTC study, {sc['runs']} runs on {w} worker(s): {d['wall_s']:.1f} s, {d['runs_per_s']:.2f} runs/s, "
        f"speed-up {d['speedup']:.2f}, same results: {d['same_results']}" for w, d in sc["workers"].items())
    return sc


def id_rate(samples: int = 200) -> float:
    """Inverse-dynamics samples per second along the Tsai trajectory 1 (IK + maps + ID per sample)."""
    r = load("gough_stewart")
    rd = r.create_data()
    tr = registry.trajectory("gough_stewart", "tsai-constant-orientation")
    ts = tr.times(samples)
    t0 = time.perf_counter()
    for t in ts:
        dynamics.inverse_dynamics_task(r, rd, *tr(t))
    return samples / (time.perf_counter() - t0)


def study_scaling(runs: int = 4, workers=(1, 2)) -> dict:
    """Throughput of the extended-CTC study runner (Dask LocalCluster) with each number of workers:
    `runs` x levels (0, 100) x configurations (1, 4), 3.5 s runs, each in a fresh output directory.
    Also checks that every worker count gives the same numbers."""
    out, first = {"runs": 4 * runs, "workers": {}}, None
    for w in workers:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            summary = run_study(runs=runs, levels=(0, 100), configs=("1", "4"), workers=w, out=tmp, progress=False)
            wall = time.perf_counter() - t0
        out["workers"][str(w)] = {"wall_s": wall, "runs_per_s": 4 * runs / wall}
        means = {c: d["iae_pos"] + d["iae_ori"] for c, d in summary["configs"].items()}
        first = first or means
        out["workers"][str(w)]["same_results"] = means == first
    base = out["workers"][str(workers[0])]["wall_s"]
    for w in workers:
        out["workers"][str(w)]["speedup"] = base / out["workers"][str(w)]["wall_s"]
    return out


# --- whole trajectories at once (parallel_dyn.batch) against the plain-numpy reference model -------------------
REFERENCE_MODEL = "tests/reference/tsai_lagrangian.py"  # in a source checkout, next to the package


def _reference_model():
    """The independent plain-numpy model of the test suite (spec 02 eqs 43-65), or None outside a checkout."""
    path = Path(__file__).resolve().parents[3] / REFERENCE_MODEL
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("tsai_lagrangian", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def batch_inverse_dynamics(timings: dict, options) -> dict:
    """Inverse dynamics along Tsai trajectory 1 (pose -> leg forces, 201 samples), per sample, in one run:
    `batch.inverse_dynamics` (all samples at once, the registered closed form), the same with
    method='general' (one `dynamics.inverse_dynamics_task` a sample: the path before), and the plain-numpy
    model of tests/reference evaluated sample by sample; the ratios, and the largest force difference."""
    r = load("gough_stewart")
    tr = registry.trajectory("gough_stewart", "tsai-constant-orientation")
    ts = tr.times(201)
    fast = batch.inverse_dynamics(r, tr, ts)
    (fw, fc), (gw, gc) = (per_sample_us(lambda: batch.inverse_dynamics(r, tr, ts), len(ts), 20),
                          per_sample_us(lambda: batch.inverse_dynamics(r, tr, ts, method="general"), len(ts), 2))
    out = {"samples": len(ts), "method": fast.method, "closed_form_us": fw, "closed_form_cpu_us": fc,
           "general_us": gw, "general_cpu_us": gc, "general_over_closed_form": gc / fc}
    ref = _reference_model()
    line = (f"Gough-Stewart inverse dynamics, Tsai trajectory 1 ({len(ts)} samples), per sample, CPU (wall): "
            f"{fc:.1f} ({fw:.1f}) us {fast.method} all at once, {gc:.0f} ({gw:.0f}) us general sample by sample "
            f"(x{gc / fc:.0f})")
    if ref is None:
        out["reference_us"] = out["reference_over_closed_form"] = None
        return {**out, "summary": line + f"; no {REFERENCE_MODEL} here (not a source checkout): no reference ratio"}
    forces = []
    rw, rc = per_sample_us(
        lambda: forces.append([ref.actuator_forces(*ref.trajectory("tsai-constant-orientation", t)) for t in ts]), len(ts))
    out.update(reference_us=rw, reference_cpu_us=rc, reference_over_closed_form=rc / fc,
               reference_over_closed_form_wall=rw / fw, max_abs_diff_N=float(np.abs(np.array(forces[0]) - fast.tau_a).max()))
    line += (f"; plain-numpy reference model {rc:.0f} ({rw:.0f}) us: the closed form is x{rc / fc:.0f} (wall x{rw / fw:.0f}) "
             f"faster (target >= 50), forces within {out['max_abs_diff_N']:.1e} N")
    return {**out, "summary": line}


def inverse_dynamics_scaling(sizes=(100, 1_000, 10_000, 100_000), general_samples=100) -> dict:
    """Per-sample CPU time [us] of `batch.inverse_dynamics` (closed form) along Tsai trajectory 1 sampled at
    each of `sizes` (over one period), and of the general path at `general_samples` (its cost per sample
    does not depend on the count)."""
    r = load("gough_stewart")
    tr = registry.trajectory("gough_stewart", "tsai-constant-orientation")
    rows = {}
    for n in sizes:
        ts = tr.times(n)
        rows[str(n)] = per_sample_us(lambda: batch.inverse_dynamics(r, tr, ts), n, 3 if n <= 10_000 else 1)[1]
    ts = tr.times(general_samples)
    return {"closed_form_us": rows, "clock": "CPU",
            "general_us": per_sample_us(lambda: batch.inverse_dynamics(r, tr, ts, method="general"), len(ts))[1]}


def inverse_dynamics_growth(timings: dict, options) -> dict:
    """`inverse_dynamics_scaling` with its summary line: how the per-sample cost grows with the samples."""
    sc = inverse_dynamics_scaling()
    rows = ", ".join(f"{int(n):.0e}: {us:.1f}" for n, us in sc["closed_form_us"].items())
    return {**sc, "summary": f"Gough-Stewart inverse dynamics per sample [us] against the number of samples, all at once: "
                             f"{rows}; general (sample by sample): {sc['general_us']:.0f}"}


def study_runs_scaling(timings: dict, options) -> dict | None:
    """With --study-scaling R: `study_scaling` at the smaller run counts 1 and R // 2 (R itself is
    `extended_ctc_scaling`'s), so that the bench gives the study's wall time against runs and workers."""
    R = int(options.study_scaling or 0)
    counts = sorted({1, R // 2} - {0, R}) if R > 0 else []
    if not counts:
        return None
    out = {"by_runs": {str(4 * n): study_scaling(n) for n in counts}}
    out["summary"] = "\n".join(
        f"extended-CTC study, {sc['runs']} runs on {w} worker(s): {d['wall_s']:.1f} s" for sc in out["by_runs"].values()
        for w, d in sc["workers"].items())
    return out
def extended_ctc_run(timings: dict, options) -> dict:
    """`study_run_time()`: one extended-CTC study run under each protocol (p2 on both plants), and the
    full study's extrapolated wall time on 2 cores, with its summary line."""
    r = study_run_time()
    r["summary"] = (f"extended-CTC study run (config 4, 100 %, 3.5 s): p1 {r['p1_s']:.3f} s, p2 closed-chain plant "
                    f"{r['p2_closed_chain_s']:.3f} s, p2 {r['p2_s']:.3f} s ({r['speedup']:.1f} x); 7000 runs on 2 "
                    f"cores: p1 {r['study_p1_min']:.0f} min, p2 {r['study_p2_min']:.0f} min")
    return r


def study_run_time(config: str = "4", level: float = 1.0, repeat: int = 2) -> dict:
    """Wall time [s] of one 3.5 s run of the extended-CTC protocol under p1 (Python law and projection),
    p2 on the closed-chain plant and p2 (its reduced plant), best of `repeat` (1 for p1), and 7000 such
    runs on 2 workers [min] (perfect scaling assumed: the runs are independent)."""

    def best(n, **kw):
        out = float("inf")
        for _ in range(n):
            t0 = time.perf_counter()
            run_one(config, level, 0, 0, **kw)
            out = min(out, time.perf_counter() - t0)
        return out
    run_one(config, level, 0, 0, duration=0.05)  # warm-up: caches, the compiled module
    p1, p2cc, p2 = best(1, protocol="p1"), best(repeat, plant_model="closed-chain"), best(repeat)
    return {"p1_s": p1, "p2_closed_chain_s": p2cc, "p2_s": p2, "speedup": p1 / p2,
            "study_p1_min": 7000 * p1 / 2 / 60, "study_p2_min": 7000 * p2 / 2 / 60}


def identification(timings: dict, options) -> dict:
    """The base regressor of a 10,000-sample run and `parallel-dyn identify` end to end on a 10,000-sample log,
    along the registered excitation (`identification.timing`)."""
    return identification_timing.benchmark("gough_stewart", "identification-excitation")
