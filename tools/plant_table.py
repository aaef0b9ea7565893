"""The performance guide's plant table (docs/guide/performance.md) from one bench run's JSON.

    .venv/bin/python tools/plant_table.py [results/performance/bench-plants.json]

Rows: the registered robots, then the peer models, each by closure rows; one step called from C++ on
each plant [us] and against mj_step of the robot's own export-mjcf, timed in the same interleaved rounds.
"""
import json
import sys
from pathlib import Path


def cell(x, fmt):
    return "-" if x is None else format(x, fmt)


def main():
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "results/performance/bench-plants.json")
    rows = sorted(json.loads(path.read_text())["robots"], key=lambda r: (not r["registered"], r["nc"], r["robot"]))
    print("| model (closure rows) | closed chain [µs] | generic [µs] | family auto runs | its step [µs] | "
          "generic / family | mj_step [µs] | closed chain / mj_step | generic / mj_step | **auto / mj_step** |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        name = r["robot"] + ("" if r["registered"] else " (peer)")
        print(f"| {name} ({r['nc']}) | {cell(r['bare_cpp_us'], '.1f')} | {cell(r['generic_cpp_us'], '.1f')} | "
              f"{r['family']} | {cell(r['reduced_cpp_us'], '.1f')} | {cell(r['family_speedup'], '.2f')} | "
              f"{cell(r['mujoco_step_us'], '.1f')} | {cell(r['closed_chain_over_mujoco'], '.2f')} | "
              f"{cell(r['generic_over_mujoco'], '.2f')} | **{cell(r['ours_over_mujoco'], '.2f')}** |")


if __name__ == "__main__":
    main()
