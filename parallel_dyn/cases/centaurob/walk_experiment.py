"""Experiment `centaurob-stairs`: the nested-feet quasi-static gait planned on the five terrains
(flat, rough, obstacle, straight stairs, circular stairs) with every check of `gait`; per terrain
whether a plan exists (or the planner's reason for refusing it), the steps, the minimum stability
margin, the strut force peak and the strut length range; a report section with the margin and strut
force plots. `parallel-dyn reproduce centaurob-stairs [--json] [--cycles N]` runs it alone (about
1 min for two cycles on this machine's 2 cores).

Not done yet: the walk simulated with the constrained dynamics (phase switches as closure changes);
`max_tracking_error_mm` is therefore null.
"""
from __future__ import annotations

import json
import time

import numpy as np

from ...report import Context, Section
from . import gait, terrain as T
from .model import Centaurob

COMMAND = "reproduce"
FORCE_EVERY = 1  # strut forces resolved at every plan sample


def add_arguments(parser):
    parser.add_argument("--cycles", type=int, default=2, help="gait cycles per terrain (2 steps each; default 2)")
    parser.add_argument("--json", action="store_true")


def run(cycles=2, progress=None):
    """{terrain: (summary dict, Plan or None)} for every terrain."""
    c = Centaurob()
    out = {}
    for k, name in enumerate(T.NAMES):
        ter = T.get(name, c.p)
        g = gait.GaitParams.from_params(c.p, ter, cycles=cycles)
        try:
            pl = gait.plan(ter, g, robot=c, force_every=FORCE_EVERY)
            s = {"completed": True, "steps": pl.steps, "min_margin_m": float(pl.margin.min()),
                 "max_strut_force_N": float(np.nanmax(np.abs(pl.strut_forces_peak))),
                 "strut_length_range_m": [float(pl.strut_lengths.min()), float(pl.strut_lengths.max())],
                 "max_tracking_error_mm": None, "duration_s": pl.duration, "refused": None}
        except gait.PlanRefused as e:
            pl = None
            s = {"completed": False, "steps": 0, "min_margin_m": None, "max_strut_force_N": None,
                 "strut_length_range_m": None, "max_tracking_error_mm": None, "duration_s": None, "refused": str(e)}
        out[name] = (s, pl)
        if progress:
            progress("centaurob terrains", k + 1, len(T.NAMES))
    return out


def main(args, progress_bar=None):
    if args.cycles is None or args.cycles < 1:
        from ...errors import InputError
        raise InputError(f"--cycles {args.cycles}: must be a positive integer")
    t0 = time.time()
    res = run(args.cycles)
    summary = {"terrains": {k: v[0] for k, v in res.items()}, "runtime_s": round(time.time() - t0, 1)}
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        for name, (s, _) in res.items():
            if s["completed"]:
                print(f"{name:16s} completed, {s['steps']} steps, min margin {s['min_margin_m']:.4f} m, "
                      f"max strut force {s['max_strut_force_N']:.1f} N, struts "
                      f"[{s['strut_length_range_m'][0]:.3f}, {s['strut_length_range_m'][1]:.3f}] m")
            else:
                print(f"{name:16s} refused: {s['refused']}")
    return 0


def section(ctx: Context) -> Section:
    """The report's section: the table of the five terrains, the margin and strut-force plots."""
    from ...plots import pyplot

    res = run(2, ctx.progress)
    rows = []
    for name, (s, _) in res.items():
        rows.append((name, "yes" if s["completed"] else "no", s["steps"],
                     "-" if s["min_margin_m"] is None else f"{s['min_margin_m']:.4f}",
                     "-" if s["max_strut_force_N"] is None else f"{s['max_strut_force_N']:.1f}",
                     "-" if s["strut_length_range_m"] is None else "[{:.3f}, {:.3f}]".format(*s["strut_length_range_m"]),
                     s["refused"] or ""))
    parts = [ctx.para("Quasi-static nested-feet gait of CENTAUROB (book ch. 4; every number is the project's own, "
                      "spec 03-05): plans with the stability margin, strut length, speed, force and terrain-clearance "
                      "checks at every 0.1 s sample. The walking simulation with the constrained dynamics is not done yet."),
             ctx.table(["terrain", "plan", "steps", "min margin [m]", "max |strut force| [N]", "strut lengths [m]",
                        "refused because"], rows)]
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), dpi=100, sharex=False)
    for name, (s, pl) in res.items():
        if pl is None:
            continue
        axes[0].plot(pl.t, pl.margin, lw=1, label=name)
        ok = ~np.isnan(pl.strut_forces_peak[:, 0])
        axes[1].plot(pl.t[ok], np.abs(pl.strut_forces_peak[ok]).max(1), ".-", lw=1, label=name)
    axes[0].axhline(0.04, color="k", ls="--", lw=0.8, label="required 0.04 m")
    axes[0].set_ylabel("stability margin [m]")
    axes[1].set_ylabel("max |strut force| [N]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    png = ctx.out_dir / "centaurob_margin_forces.png"
    fig.savefig(png)
    plt.close(fig)
    parts.append(ctx.figure(png, "Stability margin and peak strut force along the planned walks"))
    return Section(html="".join(parts), summary={"terrains": {k: v[0] for k, v in res.items()}})
