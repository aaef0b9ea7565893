"""Experiment `wide-open-design`: does a Wide-Open geometry beat a Gough-Stewart of the same size and
stroke budget? (`parallel-dyn reproduce wide-open-design`, and its report section.)

Both robots are optimised the same way (`parallel_dyn.design`, NSGA-II, the same budget of candidates,
grid and trajectory): maximise the constant-orientation workspace volume, minimise the peak prismatic
actuator force along the fracture-reduction sequence (batch inverse dynamics), within one budget
(ours, spec 03-05 [OURS] numbers as its scale):

- base radius <= 0.30 m, platform radius <= 0.20 m, the nominal height 0.35 m (where the sequence starts);
- six actuators each; the same total prismatic stroke as the comparison Gough-Stewart (6 x 0.27 m =
  1.62 m: three Wide-Open legs of up to 0.54 m, six Gough-Stewart legs of up to 0.27 m);
- a single-stage cylinder: retracted length >= stroke + 0.01 m (the comparison Gough-Stewart's own
  0.28 m for 0.27 m), i.e. 2 stroke_min - stroke_max >= 0.01 m;
- the same joint cones and leg clearance (params.yaml), the Wide-Open's base joint elevation limits
  against the Gough-Stewart's base cone over the same range of leg tilts;
- the Wide-Open keeps its front open: opening >= 180 deg.

The Wide-Open design of largest volume is adopted as the registry variant `wide_open_design`
(models/wide_open/design.params.yaml, the `--full` run's choice), on which `reproduce wide-open-smc
--robot wide_open_design` runs the sliding-mode table.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from ... import registry, workspace as W
from ...design import objectives as O, optimize as OPT, space as S
from ...plots import finish_figure, pyplot
from ...registry import get, load
from ...report import Context, Section
from ...studies.runner import StudyError, connect, json_safe, write_json

COMMAND = "reproduce"
GS = "wide_open_gs_compare"
TOTAL_STROKE = 6 * 0.27  # m: the comparison Gough-Stewart's six legs of 0.27 m
GOALS = [("volume", "max"), ("peak_force", "min")]
WIDE_OPEN = {
    "variables": ["base_radius=0.15:0.30", "platform_radius=0.08:0.20", "leg_angles[0]=0.0:0.6",
                  "leg_angles[1]=1.0:2.14", "leg_angles[2]=2.54:3.141592653589793", "stroke_min=0.2:0.6",
                  "stroke_max=0.4:1.0", "azimuth_range=0.3:1.5", "elevation_min=0.35:1.0", "elevation_max=2.1:2.8"],
    "constraints": ["opening>=180", f"3*(stroke_max-stroke_min)<={TOTAL_STROKE!r}", "2*stroke_min-stroke_max>=0.01"],
}
GOUGH_STEWART = {
    "variables": ["base_radius=0.15:0.30", "platform_radius=0.08:0.20", "pair_half_angle=0.05:0.5",
                  "stroke_min=0.2:0.6", "stroke_max=0.4:1.0", "base_cone=0.57:1.22"],
    "constraints": [f"6*(stroke_max-stroke_min)<={TOTAL_STROKE!r}", "2*stroke_min-stroke_max>=0.01"],
}
FAST = {"budget": 48, "pop_size": 12, "resolution": 13, "samples": 26}  # the report's (about two minutes)
FULL = {"budget": 520, "pop_size": 40, "resolution": 21, "samples": 51}
CHECK_RESOLUTION = 41  # the chosen designs' volumes recomputed as `parallel-dyn workspace` does by default


def problem(robot: str, setup: dict, size: dict) -> OPT.Problem:
    spec = O.Spec(robot, GOALS, list(setup["constraints"]),
                  {"resolution": size["resolution"], "samples": size["samples"], "trajectory": "reduction"})
    return OPT.Problem(spec, [S.parse_variable(v) for v in setup["variables"]])


def add_arguments(parser):
    parser.add_argument("--out", default="out/wide-open-design", help="output folder (both runs, resumable)")
    parser.add_argument("--full", action="store_true", help=f"{FULL['budget']} candidates a robot (default "
                                                            f"{FAST['budget']})")
    parser.add_argument("--budget", type=int, help="candidates a robot (overrides --full's)")
    parser.add_argument("--workers", type=int, default=2, help="local Dask workers (default 2)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", action="store_true")


def _check(robot: str, params_file) -> dict:
    """A design recomputed as `parallel-dyn workspace ROBOT --params FILE` does (default resolution)."""
    r = load(robot) if params_file is None else get(robot).load(params=params_file)
    a = W.analyse(r, CHECK_RESOLUTION)
    return {"volume_m3": a["volume_m3"], "opening_deg": a["opening_deg"],
            "orientation_volume_rad3": a["orientation"]["volume_rad3"]}


def run(out_dir, size: dict, client, seed: int = 1, progress=None) -> dict:
    """Both optimisations into out_dir/wide_open and out_dir/gough_stewart; the comparison's numbers."""
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    results = {}
    for key, robot, setup in (("wide_open", "wide_open", WIDE_OPEN), ("gough_stewart", GS, GOUGH_STEWART)):
        cb = None if progress is None else (lambda k, n, key=key: progress(key, k, n))
        results[key] = OPT.optimize(problem(robot, setup, size), out_dir / key, size["budget"], client,
                                    pop_size=size["pop_size"], seed=seed, choose="best:volume", progress=cb)
    out = {}
    for key, res in results.items():
        if res.chosen is None:
            raise StudyError(f"wide-open-design: no feasible {key.replace('_', '-')} design among {len(res.rows)} "
                             f"candidates ({out_dir / key / 'candidates.csv'}); give a larger --budget")
        c = res.chosen
        check = _check(res.problem.spec.robot, res.params_file) if c is not None else {}
        out[key] = {"volume_m3": check.get("volume_m3"), "opening_deg": check.get("opening_deg"),
                    "orientation_volume_rad3": check.get("orientation_volume_rad3"),
                    "peak_force_N": None if c is None else c["peak_force"],
                    "params_file": None if res.params_file is None else str(res.params_file),
                    "volume_m3_search": None if c is None else c["volume"],
                    "front": [{"volume_m3": r["volume"], "peak_force_N": r["peak_force"]} for r in res.front],
                    "candidates": len(res.rows), "feasible": sum(r["status"] == "ok" and r["violation"] == 0
                                                               for r in res.rows)}
    out["book_geometry"] = _check("wide_open", None)
    out["gough_stewart_as_registered"] = _check(GS, None)
    out["evaluations"] = sum(len(r.rows) for r in results.values())  # candidates recorded, both robots
    out["evaluated_now"] = sum(r.evaluations for r in results.values())  # by this run (the rest replayed)
    out["wall_s"] = time.perf_counter() - t0
    out["claim"] = claim(out)
    out["size"] = size
    out["_results"] = results
    return out


def claim(out) -> dict:
    """Where the claim 'a larger workspace than a Gough-Stewart' holds: the best volumes, and for each
    Wide-Open front point whether some Gough-Stewart design of no larger peak force has a larger volume."""
    wo, gs = out["wide_open"]["front"], out["gough_stewart"]["front"]
    beaten = [p for p in wo if not any(q["peak_force_N"] <= p["peak_force_N"] and q["volume_m3"] >= p["volume_m3"]
                                       for q in gs)]
    v_wo, v_gs = out["wide_open"]["volume_m3"], out["gough_stewart"]["volume_m3"]
    o_wo, o_gs = out["wide_open"]["orientation_volume_rad3"], out["gough_stewart"]["orientation_volume_rad3"]
    return {"best_volume_ratio": None if not (v_wo and v_gs) else v_wo / v_gs,
            "orientation_volume_ratio": None if not (o_wo and o_gs) else o_wo / o_gs,
            "holds_at_best_volume": bool(v_wo and v_gs and v_wo > v_gs),
            "wide_open_front_points_not_dominated_by_gough_stewart": len(beaten), "wide_open_front_points": len(wo)}


def public(out) -> dict:
    keys = ("volume_m3", "opening_deg", "peak_force_N", "params_file")
    return {"wide_open": {k: out["wide_open"][k] for k in keys}, "gough_stewart": {k: out["gough_stewart"][k] for k in keys},
            "book_geometry": out["book_geometry"], "evaluations": out["evaluations"],
            "evaluated_now": out["evaluated_now"], "wall_s": out["wall_s"]}


def plot(out, path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=100)
    for key, colour in (("wide_open", "tab:red"), ("gough_stewart", "tab:blue")):
        res = out["_results"][key]
        ok = [r for r in res.rows if r["status"] == "ok" and r["violation"] == 0]
        ax.plot([r["peak_force"] for r in ok], [r["volume"] * 1e6 for r in ok], ".", color=colour, alpha=0.25, ms=3)
        ax.plot([r["peak_force"] for r in res.front], [r["volume"] * 1e6 for r in res.front], "o-", color=colour, ms=4,
                label=f"{key.replace('_', '-')}: front of {len(ok)} feasible of {len(res.rows)}")
        b = res.baseline.get("metrics", {})
        if "volume" in b and "peak_force" in b:
            ax.plot(b["peak_force"], b["volume"] * 1e6, "*", color=colour, mec="k", ms=13,
                    label=f"{res.problem.spec.robot} as registered")
    ax.set_yscale("log")
    ax.set_xlabel("peak leg force along the reduction sequence [N] (min)")
    ax.set_ylabel(f"constant-orientation volume [cm³] (max, grid {out['size']['resolution']})")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title("Wide-Open vs Gough-Stewart, same size and stroke budget", fontsize=9)
    return finish_figure(fig, path)


def _print(out):
    p = public(out)
    for k in ("wide_open", "gough_stewart"):
        d = p[k]
        print(f"{k:14s} volume {d['volume_m3'] * 1e6:9.0f} cm^3, opening {d['opening_deg']:5.0f} deg, peak force "
              f"{d['peak_force_N']:7.2f} N  ({d['params_file']})")
    b = p["book_geometry"]
    print(f"{'book geometry':14s} volume {b['volume_m3'] * 1e6:9.0f} cm^3, opening {b['opening_deg']:5.0f} deg")
    c = out["claim"]
    print(f"claim (larger workspace than a Gough-Stewart of the same budget): {'holds' if c['holds_at_best_volume'] else 'fails'}"
          f" at the best volumes (ratio {c['best_volume_ratio']:.3f}); {c['wide_open_front_points_not_dominated_by_gough_stewart']}"
          f" of {c['wide_open_front_points']} Wide-Open front points not dominated by a Gough-Stewart design")
    print(f"orientation volume at the centre, Wide-Open / Gough-Stewart: {c['orientation_volume_ratio']:.2f}")
    print(f"{p['evaluations']} candidates recorded, {p['evaluated_now']} evaluated by this run in {p['wall_s']:.0f} s")


def main(args, progress_bar=None):
    size = dict(FULL if args.full else FAST)
    if args.budget is not None:
        size["budget"] = int(args.budget)
    bars = {}
    progress = None if args.json or progress_bar is None else (
        lambda name, k, n: bars.setdefault(name, progress_bar(name))(k, n))
    client = connect(args.workers, args.scheduler)
    try:
        out = run(args.out, size, client, args.seed, progress)
    finally:
        client.close()
    plot(out, Path(args.out) / "fronts.png")
    write_json(Path(args.out) / "summary.json", {k: v for k, v in out.items() if not k.startswith("_")})
    if args.json:
        print(json.dumps(json_safe(public(out)), default=float, allow_nan=False))  # strict: NaN is null
        return
    _print(out)


COMMITTED = "wide-open-design"  # results/<this>: the --full study (summary.json, fronts.png, the chosen designs)


def committed_section(ctx: Context) -> Section:
    """The fast report's section: the committed --full study (results/wide-open-design), its chosen designs
    recomputed now on the `parallel-dyn workspace --params` grid (they must give the committed volumes)."""
    folder = registry.results_dir() / COMMITTED
    out = json.loads((folder / "summary.json").read_text())
    png = ctx.out_dir / "fronts_committed.png"
    png.write_bytes((folder / "fronts.png").read_bytes())
    rows = []
    for key, robot in (("wide_open", "wide_open"), ("gough_stewart", GS)):
        d, now = out[key], _check(robot, folder / out[key]["params_file"])
        rows.append((key.replace("_", "-") + " (largest volume)", d["volume_m3"] * 1e6, now["volume_m3"] * 1e6,
                     d["orientation_volume_rad3"], d["opening_deg"], d["peak_force_N"], d["candidates"], d["feasible"]))
    c = out["claim"]
    parts = [ctx.para(
        "Is there a Wide-Open geometry within the same size and stroke budget that beats a Gough-Stewart optimised "
        f"the same way (the chapter's claim)? The committed study (results/{COMMITTED}, `parallel-dyn reproduce "
        f"wide-open-design --full`: NSGA-II, {out['size']['budget']} candidates a robot, about 6 min on 2 workers; "
        "the report's --full runs it again); its chosen designs recomputed now on the "
        f"{CHECK_RESOLUTION}-point grid of `parallel-dyn workspace --params`."),
        ctx.table(["design", "volume [cm³] (committed)", "volume [cm³] (now)", "orientation volume [rad³]",
                   "front opening [deg]", "peak leg force [N]", "candidates", "feasible"], rows),
        ctx.para(f"Verdict: the claim {'holds' if c['holds_at_best_volume'] else 'fails'} at the best volumes "
                 f"(Wide-Open / Gough-Stewart = {c['best_volume_ratio']:.3f}); "
                 f"{c['wide_open_front_points_not_dominated_by_gough_stewart']} of {c['wide_open_front_points']} "
                 "Wide-Open front points are not dominated by a Gough-Stewart design; orientation volume at the "
                 f"centre, Wide-Open / Gough-Stewart: {c['orientation_volume_ratio']:.2f}."),
        ctx.figure(png, "Pareto fronts of the committed study: volume against peak leg force along the reduction "
                        "sequence")]
    return Section("".join(parts), {"committed": out, "recomputed": [r[2] for r in rows]})


def section(ctx: Context) -> Section:
    if not ctx.full and (registry.results_dir() / COMMITTED / "summary.json").is_file():
        return committed_section(ctx)  # the optimisation itself (minutes) with --full
    size = FULL if ctx.full else FAST
    client = connect(2)
    try:
        out = run(ctx.out_dir, size, client)
    finally:
        client.close()
    png = plot(out, ctx.out_dir / "fronts.png")
    p, c = public(out), out["claim"]
    rows = [(k.replace("_", "-") + " (largest volume)", p[k]["volume_m3"] * 1e6, out[k]["orientation_volume_rad3"],
             p[k]["opening_deg"], p[k]["peak_force_N"], out[k]["candidates"], out[k]["feasible"])
            for k in ("wide_open", "gough_stewart")]
    for name, key, res in (("Wide-Open as registered (spec 03-05 [OURS])", "book_geometry", "wide_open"),
                           ("Gough-Stewart as registered", "gough_stewart_as_registered", "gough_stewart")):
        b = out[key]
        rows.append((name, b["volume_m3"] * 1e6, b["orientation_volume_rad3"], b["opening_deg"],
                     out["_results"][res].baseline["metrics"].get("peak_force", ""), "", ""))
    verdict = ("holds" if c["holds_at_best_volume"] else "fails")
    parts = [ctx.para(
        "The chapter's claim (a larger workspace than a Gough-Stewart, JMR 2017) fails with our guessed geometry. "
        "Is there a Wide-Open geometry within the same size and stroke budget that beats a Gough-Stewart optimised the "
        "same way? Budget (ours): base radius ≤ 0.30 m, platform ≤ 0.20 m, height 0.35 m, six actuators, the same "
        f"total prismatic stroke ({TOTAL_STROKE:.2f} m: three Wide-Open legs or six Gough-Stewart legs), retracted "
        "length ≥ stroke + 0.01 m, the same joint cones and leg clearance, the Wide-Open's opening ≥ 180°. "
        f"NSGA-II, {size['budget']} candidates a robot ({'--full' if ctx.full else 'the fast report; --full: ' + str(FULL['budget'])}), "
        f"volume on a {size['resolution']}-point grid, peak leg force along the reduction sequence at "
        f"{size['samples']} instants; the chosen (largest-volume) designs recomputed on the {CHECK_RESOLUTION}-point "
        "grid of `parallel-dyn workspace --params`."),
        ctx.table(["design", "volume [cm³]", "orientation volume at the centre [rad³]", "front opening [deg]",
                   "peak leg force [N]", "candidates", "feasible"], rows),
        ctx.para(f"Verdict on this run: the claim {verdict} at the best volumes (Wide-Open / Gough-Stewart = "
                 f"{c['best_volume_ratio']:.3f}); {c['wide_open_front_points_not_dominated_by_gough_stewart']} of "
                 f"{c['wide_open_front_points']} Wide-Open front points are not dominated by a Gough-Stewart design "
                 "(a larger volume at no larger peak force); orientation volume at the centre, Wide-Open / "
                 f"Gough-Stewart: {c['orientation_volume_ratio']:.2f}. The opening of 180° or more is what the "
                 "Wide-Open buys; the Gough-Stewart's is 30-40°."),
        ctx.figure(png, "Pareto fronts: volume against peak leg force along the reduction sequence")]
    for key in ("wide_open", "gough_stewart"):
        parts.append(OPT.section(ctx, out["_results"][key], figure=Path(ctx.out_dir / key / "pareto.png"),
                                 title=key.replace("_", "-")).html)
    return Section("".join(parts), {k: v for k, v in out.items() if not k.startswith("_")})

