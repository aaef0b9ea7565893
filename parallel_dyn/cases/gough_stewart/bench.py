"""The Gough-Stewart's benchmarks for `parallel-dyn bench`: inverse dynamics along Tsai trajectory 1,
and the extended-CTC study runner's scaling with the number of workers."""
from __future__ import annotations

import tempfile
import time

from ... import dynamics, trajectories
from ...robot import load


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
    tr = trajectories.get("gough_stewart", "tsai-constant-orientation")
    ts = tr.times(samples)
    t0 = time.perf_counter()
    for t in ts:
        dynamics.inverse_dynamics_task(r, rd, *tr(t))
    return samples / (time.perf_counter() - t0)


def study_scaling(runs: int = 4, workers=(1, 2)) -> dict:
    """Throughput of the extended-CTC study runner (Dask LocalCluster) with each number of workers:
    `runs` x levels (0, 100) x configurations (1, 4), 3.5 s runs, each in a fresh output directory.
    Also checks that every worker count gives the same numbers."""
    from .ectc_study import run_study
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
    from .ectc_protocol import run_one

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
