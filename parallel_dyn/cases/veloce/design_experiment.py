"""Experiment `veloce-regular-box` (`parallel-dyn reproduce veloce-regular-box`, and its
report section): the largest box in which every tool angle of the pick-and-place cycle (s = -0.5, 0,
+0.5 rad) is reachable with cond(J) <= KAPPA, for the book's geometry (spec 01 Table 1) and for the
geometry that maximises it (CMA-ES over the rear-arm and forearm lengths and the two radii, the arms'
total length at most the book's 0.73 m, `parallel_dyn.design`).

cond(J) is taken as the toolkit defines it (SI units as they are: x, y, z in m, s in rad): the s column
(dq/ds = c / (L w.s), c = lead / 2 pi = 8 mm/rad) keeps it above about 250 everywhere, so KAPPA = 400
(ours) bounds the conditioning to 1.6 times its best value."""
from __future__ import annotations

import json
import time
from pathlib import Path

from ... import registry, workspace as W
from ...design import objectives as O, optimize as OPT, space as S
from ...registry import get, load
from ...report import Context, Section
from ...studies.runner import connect, json_safe, write_json

COMMAND = "reproduce"
KAPPA = 400.0
ORIENTATIONS = "corners:0.5"  # s in {-0.5, 0, 0.5} rad: the pick-and-place cycle's tool angles
VARIABLES = ["L=0.15:0.30", "l=0.40:0.65", "r_b=0.10:0.18", "r_p=0.03:0.07"]
CONSTRAINTS = ["L+l<=0.73"]  # the book's arms: 0.20 + 0.53 m
FAST = {"budget": 32, "pop_size": 8, "resolution": 15}
FULL = {"budget": 200, "pop_size": 10, "resolution": 21}
CHECK_RESOLUTION = 25
PATH_BOX = {"x": [-0.10, 0.10], "y": [-0.05, 0.05], "z": [-0.55, -0.45]}  # the pick-and-place path's extent


def problem(size) -> OPT.Problem:
    spec = O.Spec("veloce", [("regular_box", "max")], CONSTRAINTS,
                  {"resolution": size["resolution"], "kappa": KAPPA, "orientations": ORIENTATIONS})
    return OPT.Problem(spec, [S.parse_variable(v) for v in VARIABLES])


def add_arguments(parser):
    parser.add_argument("--out", default="out/veloce-regular-box")
    parser.add_argument("--full", action="store_true", help=f"{FULL['budget']} candidates (default {FAST['budget']})")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler")
    parser.add_argument("--json", action="store_true")


def regular_box(params_file=None) -> dict:
    """The regular box of the book's geometry (or of a params file's), on the CHECK_RESOLUTION grid."""
    r = load("veloce") if params_file is None else get("veloce").load(params=params_file)
    out = W.regular_workspace(r, KAPPA, ORIENTATIONS, "box", CHECK_RESOLUTION)
    box = out["box"] or {}
    out["holds_the_path"] = bool(box) and all(box[a][0] <= PATH_BOX[a][0] and PATH_BOX[a][1] <= box[a][1] for a in PATH_BOX)
    return out


def run(out_dir, size, client) -> dict:
    t0 = time.perf_counter()
    res = OPT.optimize(problem(size), Path(out_dir) / "veloce", size["budget"], client, pop_size=size["pop_size"])
    book, best = regular_box(), regular_box(res.params_file) if res.params_file else None
    return {"book": book, "optimised": best, "chosen": OPT.summary(res)["chosen"], "params_file": str(res.params_file),
            "evaluations": res.evaluations, "candidates": len(res.rows), "wall_s": time.perf_counter() - t0,
            "_result": res}


def main(args, progress_bar=None):
    client = connect(args.workers, args.scheduler)
    try:
        out = run(args.out, FULL if args.full else FAST, client)
    finally:
        client.close()
    write_json(Path(args.out) / "summary.json", {k: v for k, v in out.items() if not k.startswith("_")})
    if args.json:
        print(json.dumps(json_safe({k: v for k, v in out.items() if not k.startswith("_")}), default=float,
                         allow_nan=False))  # strict JSON: an undefined number is null
        return
    for name in ("book", "optimised"):
        b = out[name]
        print(f"{name:10s} regular box {b['value'] * 1e6:8.0f} cm^3 {b['box']} (path inside: {b['holds_the_path']})")
    print(f"chosen {out['chosen']}; {out['evaluations']} evaluations in {out['wall_s']:.0f} s")


COMMITTED = "veloce-regular-box"  # results/<this>: the --full run (summary.json, chosen.params.yaml)


def committed_section(ctx: Context) -> Section:
    """The fast report's section: the committed --full run's boxes, both recomputed now (they must match)."""
    folder = registry.results_dir() / COMMITTED
    out = json.loads((folder / "summary.json").read_text())
    now = {"book": regular_box(), "optimised": regular_box(folder / "chosen.params.yaml")}
    rows = [(name, out[name]["value"] * 1e6, now[name]["value"] * 1e6,
             str({k: [round(v, 3) for v in x] for k, x in (now[name]["box"] or {}).items()}),
             "yes" if now[name]["holds_the_path"] else "no") for name in ("book", "optimised")]
    parts = [ctx.para(
        f"The regular workspace of the Veloce: the largest box where s = -0.5, 0 and +0.5 rad (the pick-and-place "
        f"cycle's tool angles) are all reachable with cond(J) <= {KAPPA:g} ({CHECK_RESOLUTION}-point grid). The "
        f"committed CMA-ES run (results/{COMMITTED}, `parallel-dyn reproduce veloce-regular-box --full`, "
        f"{out['candidates']} candidates, {out['wall_s']:.0f} s on 2 workers; the report's --full runs it again); "
        "both boxes recomputed now."),
        ctx.table(["geometry", "regular box [cm³] (committed)", "regular box [cm³] (now)", "box [m]",
                   "holds the pick-and-place path"], rows)]
    return Section("".join(parts), {"committed": out, "now": {k: v["value"] for k, v in now.items()}})


def section(ctx: Context) -> Section:
    if not ctx.full and (registry.results_dir() / COMMITTED / "summary.json").is_file():
        return committed_section(ctx)  # the optimisation itself (minutes) with --full
    client = connect(2)
    try:
        out = run(ctx.out_dir, FULL if ctx.full else FAST, client)
    finally:
        client.close()
    res = out["_result"]
    rows = [(name, out[name]["value"] * 1e6, str({k: [round(v, 3) for v in x] for k, x in (out[name]["box"] or {}).items()}),
             "yes" if out[name]["holds_the_path"] else "no") for name in ("book", "optimised")]
    parts = [ctx.para(
        f"The regular workspace of the Veloce: the largest box where s = -0.5, 0 and +0.5 rad (the pick-and-place "
        f"cycle's tool angles) are all reachable with cond(J) <= {KAPPA:g} ({CHECK_RESOLUTION}-point grid; cond in SI "
        "units, whose s column keeps it above about 250). CMA-ES over L, l, r_b, r_p with L + l <= 0.73 m (the book's "
        f"arms), {out['candidates']} candidates."),
        ctx.table(["geometry", "regular box [cm³]", "box [m]", "holds the pick-and-place path"], rows),
        OPT.section(ctx, res, figure=ctx.out_dir / "veloce" / "pareto.png").html]
    return Section("".join(parts), {k: v for k, v in out.items() if not k.startswith("_")})
