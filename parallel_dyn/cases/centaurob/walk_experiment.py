"""Experiment `centaurob-stairs`: the nested-feet quasi-static gait planned on the five terrains
(flat, rough, obstacle, straight stairs, circular stairs) with every check of `gait`, then simulated
with the constrained dynamics (`walk`). Per terrain: completed (a plan exists and the simulated walk
tracks it within `walk.MAX_ERROR_MM`), the steps, and from the simulation the minimum stability margin
of the CoG, the peak strut force, the strut length range and the strut tracking error; the planner's
reason when it refuses a plan; the contact check of the stance welds' wrenches (`contact`, reported,
not refused) and the walk replayed in MuJoCo on contacts (`mujoco_replay`: hip deviation, foot slide;
`--no-mujoco` skips it). `parallel-dyn reproduce centaurob-stairs [--out DIR] [--json] [--cycles N]`
runs it alone, its numbers in DIR/summary.json (3.3 min of CPU for two cycles; 9.4 min wall on a 2-core
machine at load ~13); a report section with the margin, strut-force and tracking plots and a meshcat animation.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...plots import finish_figure, pyplot
from ...report import Context, Section
from ...studies.runner import json_safe, write_json
from . import draw, gait, mujoco_replay, terrain as T, walk
from .model import Centaurob

COMMAND = "reproduce"
FORCE_EVERY = 1  # strut forces resolved at every plan sample


def add_arguments(parser):
    parser.add_argument("--out", default="out/centaurob-stairs", help="output folder (summary.json)")
    parser.add_argument("--cycles", type=int, default=2, help="gait cycles per terrain (2 steps each; default 2)")
    parser.add_argument("--no-mujoco", action="store_true",
                        help="skip the MuJoCo replay of the walks on real contacts (mujoco_replay)")
    parser.add_argument("--json", action="store_true")


def _plan_summary(pl) -> dict:
    """The plan's own numbers; in double support the two force criteria differ (single support: one solution)."""
    double = np.array([len(st) == 2 for st in pl.stance]) & ~np.isnan(pl.strut_forces[:, 0])
    return {"min_margin_m": float(pl.margin.min()),
            "max_strut_force_min_norm_N": float(np.nanmax(np.abs(pl.strut_forces))),
            "max_strut_force_min_peak_N": float(np.nanmax(np.abs(pl.strut_forces_peak))),
            "double_support_peak_min_norm_N": float(np.abs(pl.strut_forces[double]).max()),
            "double_support_peak_min_peak_N": float(np.abs(pl.strut_forces_peak[double]).max())}


def _contact_summary(rep) -> dict:
    """The contact check's worst values (contact.ContactReport.minima) and its violations."""
    return dict(rep.minima(), mu=rep.mu, violations=[list(v) for v in rep.violations], lp_calls=rep.lp_calls)


def _replay_summary(rr) -> dict:
    return {"max_hip_deviation_mm": 1e3 * rr.max_hip_deviation_m, "max_slide_mm": 1e3 * rr.max_slide_m,
            "pd_rms_N": rr.pd_rms_N, "diverged": rr.diverged, "wall_s": round(rr.wall_s, 1)}


def run(cycles=2, progress=None, simulate=True, mujoco=True, plant="auto"):
    """{terrain: (summary dict, Plan or None, WalkResult or None)} for every terrain: the plan, the
    simulated walk on `plant` (walk.simulate's) with its contact check (reported, not refused: the
    summary's `contact`), and with `mujoco` (and the mujoco package) the walk replayed in MuJoCo on
    contacts (`mujoco_replay`)."""
    if mujoco:
        try:
            import mujoco as _  # noqa: F401
        except ImportError:
            mujoco = False
    c = Centaurob()
    out = {}
    for k, name in enumerate(T.NAMES):
        ter = T.get(name, c.p)
        g = gait.GaitParams.from_params(c.p, ter, cycles=cycles)
        res = None
        try:
            pl = gait.plan(ter, g, robot=c, force_every=FORCE_EVERY)
        except gait.PlanRefused as e:
            pl = None
            s = {"completed": False, "steps": 0, "min_margin_m": None, "max_strut_force_N": None,
                 "strut_length_range_m": None, "max_tracking_error_mm": None, "refused": str(e)}
        if pl is not None:
            s = {"completed": True, "steps": pl.steps, "min_margin_m": float(pl.margin.min()),
                 "max_strut_force_N": float(np.nanmax(np.abs(pl.strut_forces_peak))),
                 "strut_length_range_m": [float(pl.strut_lengths.min()), float(pl.strut_lengths.max())],
                 "max_tracking_error_mm": None, "refused": None, "duration_s": round(pl.duration, 2),
                 "plan": _plan_summary(pl)}
            if simulate:
                res = walk.simulate(pl, c, dt=c.p["control_period"], plant=plant, contact="report")
                if res.contact is not None:
                    s["contact"] = _contact_summary(res.contact)
                if mujoco and res.diverged is None:
                    s["mujoco"] = _replay_summary(mujoco_replay.replay(pl, c, res.log, c.p["control_period"]))
                res.log = None  # every period of q and v: not kept for the report
                s.update({"completed": res.completed, "min_margin_m": float(res.margin.min()),
                          "max_strut_force_N": float(np.abs(res.f).max()),
                          "strut_length_range_m": [float(res.l.min()), float(res.l.max())],
                          "max_tracking_error_mm": res.max_tracking_error_mm,
                          "max_touchdown_error_mm": float(max(res.touchdown_errors_mm, default=0.0)),
                          "diverged": res.diverged})
        out[name] = (s, pl, res)
        if progress:
            progress("centaurob terrains", k + 1, len(T.NAMES))
    return out


def main(args, progress_bar=None):
    if args.cycles is None or args.cycles < 1:
        raise InputError(f"--cycles {args.cycles}: must be a positive integer")
    out = Path(args.out)
    if out.is_file():  # before the minutes of the run, not after them
        raise InputError(f"--out {out}: is a file; give the output folder")
    t0 = time.time()
    bars = {}
    progress = None if args.json or progress_bar is None else (
        lambda name, k, n: bars.setdefault(name, progress_bar(name))(k, n))
    res = run(args.cycles, progress, mujoco=not args.no_mujoco)
    summary = {"terrains": {k: v[0] for k, v in res.items()}, "runtime_s": round(time.time() - t0, 1)}
    summary = json_safe(json.loads(json.dumps(summary)))  # plain JSON types; strict: an undefined number is null
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", summary)
    if args.json:
        print(json.dumps(summary, indent=1, allow_nan=False))
    else:
        for name, (s, _, _) in res.items():
            if s["refused"]:
                print(f"{name:16s} refused: {s['refused']}")
            else:
                print(f"{name:16s} {'completed' if s['completed'] else 'NOT completed'}, {s['steps']} steps, "
                      f"min margin {s['min_margin_m']:.4f} m, max strut force {s['max_strut_force_N']:.1f} N, "
                      f"struts [{s['strut_length_range_m'][0]:.3f}, {s['strut_length_range_m'][1]:.3f}] m, "
                      f"tracking error {s['max_tracking_error_mm']:.3f} mm")
                if "contact" in s:
                    k = s["contact"]
                    print(f"{'':16s} contact (mu {k['mu']}): min fz {k['fz_N']:.2f} N, min CoP margin {k['cop_margin_m']:.4f} m, "
                          f"min friction margin {k['friction_margin_N']:.2f} N, needs mu {k['required_mu']:.3f}; "
                          f"{'ok' if not k['violations'] else 'FAILS: ' + str(k['violations'][0])}")
                if "mujoco" in s:
                    k = s["mujoco"]
                    print(f"{'':16s} MuJoCo on contacts: hip within {k['max_hip_deviation_mm']:.2f} mm, "
                          f"max foot slide {k['max_slide_mm']:.3f} mm, PD share {k['pd_rms_N']:.2f} N rms"
                          + (f"; {k['diverged']}" if k["diverged"] else ""))
        print(f"runtime {summary['runtime_s']} s; summary.json in {out}")
    return 0


def c_mu(res) -> str:
    mus = {s["contact"]["mu"] for s, _, _ in res.values() if "contact" in s}
    return ", ".join(f"{m:g}" for m in sorted(mus)) or "-"


def section(ctx: Context) -> Section:
    """The report's section: the table of the five terrains, the margin, strut-force and tracking
    plots of the simulated walks, a meshcat animation of the straight stairs."""

    cycles = 2 if ctx.full else 1  # one cycle (2 steps) a terrain in the fast report
    res = run(cycles, ctx.progress, mujoco=ctx.full)  # the MuJoCo replays (minutes a terrain) with --full
    rows = []
    for name, (s, _, _) in res.items():
        fmt = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731
        rng = s["strut_length_range_m"]
        rows.append((name, "yes" if s["completed"] else "no", s["steps"], fmt(s["min_margin_m"], ".4f"),
                     fmt(s["max_strut_force_N"], ".1f"), "-" if rng is None else f"[{rng[0]:.3f}, {rng[1]:.3f}]",
                     fmt(s["max_tracking_error_mm"], ".3f"), s["refused"] or ""))
    crow = []
    for name, (s, _, _) in res.items():
        k, mj = s.get("contact"), s.get("mujoco")
        if k is None:
            continue
        crow.append((name, f"{k['fz_N']:.2f}", f"{k['cop_margin_m']:.4f}", f"{k['friction_margin_N']:.2f}",
                     f"{k['required_mu']:.3f}", "yes" if not k["violations"] else "no: " + str(k["violations"][0]),
                     "-" if mj is None else f"{mj['max_hip_deviation_mm']:.2f}" + (f" ({mj['diverged']})" if mj["diverged"] else ""),
                     "-" if mj is None else f"{mj['max_slide_mm']:.3f}"))
    parts = [ctx.para(f"CENTAUROB (book ch. 4; every number is the project's own, spec 03-05): the nested-feet "
                      f"quasi-static gait ({cycles} gait cycle(s) of 2 steps a terrain; --full: 2) planned with the "
                      "stability margin, strut length, speed, force and terrain-clearance checks at every 0.1 s sample, then simulated with the constrained dynamics "
                      "(a weld per stance foot, switched at touchdown and lift-off; per leg, a task-space computed-torque "
                      "law through the core's hexapod Jacobian with the legs' composite inertias, plus the planned "
                      "quasi-static strut forces as feed-forward). Margins, forces, lengths and tracking errors "
                      "below are those of the simulation."),
             ctx.table(["terrain", "completed", "steps", "min margin [m]", "max |strut force| [N]", "strut lengths [m]",
                        "max tracking error [mm]", "refused because"], rows),
             ctx.para("On contact (issue 27): the stance welds' reaction wrenches at every control period, checked "
                      f"against a rigid flat sole on its contact points, mu = {c_mu(res)}: min normal force (every stance "
                      "period), and over the loaded ones (above 5 % of the weight; below it a foot is handing its load "
                      "over, module contact) the centre of pressure's distance inside its sole's polygon and the "
                      "tangential force to spare (closed-form sufficient test, an LP where it is not enough), the friction "
                      "coefficient the tangential force needs; then the walk replayed in MuJoCo with sphere-sole contacts "
                      "(the export with the feet's welds removed) under our logged strut forces plus a strut PD on our "
                      "logged strut lengths: the hip's largest distance from ours and the largest stance-foot slide "
                      "(the issue's bounds: 5 mm, 1 mm)" + ("." if ctx.full else "; the replays run with --full, or "
                      "`parallel-dyn reproduce centaurob-stairs`: see the README's CENTAUROB table for their numbers.")),
             ctx.table(["terrain", "min fz [N]", "min CoP margin [m]", "min friction margin [N]", "needed mu",
                        "contact ok", "MuJoCo: max hip deviation [mm]", "MuJoCo: max foot slide [mm]"], crow)]
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), dpi=100)
    for name, (s, pl, wr) in res.items():
        if wr is None:
            continue
        axes[0].plot(wr.t, wr.margin, lw=1, label=name)
        axes[1].plot(wr.t, np.abs(wr.f).max(1), lw=1, label=name)
        axes[2].plot(wr.t, 1e3 * np.abs(wr.l - wr.l_ref).max(1), lw=1, label=name)
    axes[0].axhline(0.04, color="k", ls="--", lw=0.8, label="required 0.04 m")
    for ax, lab in zip(axes, ("stability margin [m]", "max |strut force| [N]", "max strut error [mm]")):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    axes[2].set_xlabel("t [s]")
    png = finish_figure(fig, ctx.out_dir / "centaurob_margin_forces.png")
    parts.append(ctx.figure(png, "Simulated walks: stability margin of the CoG, peak strut force, strut tracking error"))
    s, pl, wr = res["straight_stairs"]
    if pl is not None:
        v = draw.walk_viewer(pl, wr)
        try:
            parts.append(ctx.viewer_page(v, "centaurob_stairs.html", "CENTAUROB on the straight stairs (5x speed; "
                                         "red: CoG projection, green: support polygons)"))
        finally:
            v.close()
    summary = json.loads(json.dumps({"terrains": {k: v[0] for k, v in res.items()}}))
    return Section(html="".join(parts), summary=summary)
