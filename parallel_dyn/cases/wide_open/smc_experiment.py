"""Experiment `wide-open-smc`: `parallel-dyn reproduce wide-open-smc` and its report section; the
setup is smc_study's (the reduction sequence, payload, inertia error, disturbances, encoders)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...plots import finish_figure, pyplot
from ...registry import get, names as robot_names
from ...report import Context, Section, log_robot
from ...simulation import load_log
from ...studies.runner import json_safe
from ...viz import Viewer
from . import dynamics_study, smc_study

COMMAND = "reproduce"
JSON_KEYS = ("pos_rms_mm", "ori_rms_deg", "pos_max_mm", "ori_max_deg", "saturated", "command_tv")
REPORT_DURATION = 3.0  # s simulated by the fast report (the disturbance step at 2 s included)
DESIGN = "wide_open_design"  # the geometry adopted from `reproduce wide-open-design` (a registry variant)


def add_arguments(parser):
    parser.add_argument("--out", default="out/wide-open-smc", help="output folder (logs, summary.json, figures)")
    parser.add_argument("--duration", type=float, help="simulate only the first S seconds (default: the whole 25 s)")
    parser.add_argument("--controllers", default=",".join(smc_study.CONTROLLERS),
                        help=f"comma-separated subset of {','.join(smc_study.CONTROLLERS)}")
    parser.add_argument("--robot", default="wide_open", help=f"wide_open (default) or a variant of it, e.g. {DESIGN} "
                                                              "(the geometry the design experiment adopted)")
    parser.add_argument("--json", action="store_true")


def _controllers(text):
    names = [c.strip() for c in str(text).split(",") if c.strip()]
    bad = [c for c in names if c not in smc_study.CONTROLLERS]
    if bad or not names:
        raise InputError(f"wide-open-smc: --controllers: unknown {bad or text!r}; choose from "
                         f"{', '.join(smc_study.CONTROLLERS)}")
    return names


def table(out) -> str:
    """The per-controller table as text."""
    head = (f"{'controller':22s} {'pos RMS':>9s} {'pos max':>9s} {'ori RMS':>9s} {'ori max':>9s} {'peak F':>8s} "
            f"{'peak tau':>8s} {'TV F':>9s} {'TV tau':>8s} {'TV/limit':>8s} saturated")
    units = (f"{'':22s} {'[mm]':>9s} {'[mm]':>9s} {'[deg]':>9s} {'[deg]':>9s} {'[N]':>8s} {'[N m]':>8s} "
             f"{'[N]':>9s} {'[N m]':>8s} {'[-]':>8s}")
    lines = [head, units]
    for name, s in out["controllers"].items():
        lines.append(f"{name:22s} {s['pos_rms_mm']:9.4f} {s['pos_max_mm']:9.4f} {s['ori_rms_deg']:9.4f} "
                     f"{s['ori_max_deg']:9.4f} {s['peak_force_N']:8.1f} {s['peak_torque_Nm']:8.2f} "
                     f"{s['command_tv_N']:9.0f} {s['command_tv_Nm']:8.0f} {s['command_tv']:8.1f} {s['saturated']}")
    return "\n".join(lines)


def main(args, progress_bar=None):
    """Run the controllers, print the table (or the JSON of the issue)."""
    setup = smc_study.Setup(duration=args.duration)
    setup.check()
    names = _controllers(args.controllers)
    if get(args.robot).base != "wide_open":
        raise InputError(f"wide-open-smc: --robot must be wide_open or one of its variants, got {args.robot!r}")
    bars = {}
    progress = None if args.json or progress_bar is None else (
        lambda name, k, n: bars.setdefault(name, progress_bar(name))(k, n))
    out_dir = Path(args.out)
    out = smc_study.run(setup, names, out_dir, progress=progress, robot=args.robot)
    out["robot"] = get(args.robot).name
    (out_dir / "summary.json").write_text(json.dumps(out, indent=1, default=float))
    if args.json:
        print(json.dumps(json_safe({"robot": out["robot"], "controllers": {n: {k: s[k] for k in JSON_KEYS} for n, s
                                                                          in out["controllers"].items()}}),
                         default=float, allow_nan=False))  # strict JSON: an undefined number is null
        return
    print(f"robot: {out['robot']}")
    print(table(out))
    print(f"goal (task_sliding_mode): position RMS < {smc_study.GOAL['pos_rms_mm']} mm, orientation RMS < "
          f"{smc_study.GOAL['ori_rms_deg']} deg, no saturation, better than computed_torque")
    print(f"logs and summary.json in {out_dir}")


def _figure(ctx, names, plt):
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), dpi=100, sharex=True)
    for name in names:
        log = load_log(ctx.out_dir / f"{name}.npz")
        ep = np.linalg.norm(log["x"][:, :3] - log["x_ref"][:, :3], axis=1) * 1e3
        axes[0].semilogy(log.t, np.maximum(ep, 1e-5), lw=0.8, label=name)
        axes[1].semilogy(log.t, np.maximum(smc_study.orientation_error_deg(log["x"], log["x_ref"]), 1e-6), lw=0.8)
        if name == names[0]:
            for i in range(0, log["tau"].shape[1], 2):
                axes[2].plot(log.t, log["tau"][:, i + 1], lw=0.6, label=f"leg {i // 2 + 1} force [N]")
    axes[0].set_ylabel("position error [mm]")
    axes[1].set_ylabel("orientation error [deg]")
    axes[2].set_ylabel(f"{names[0]}: leg forces [N]")
    axes[2].set_xlabel("t [s]")
    axes[0].legend(fontsize=7, ncol=2)
    axes[2].legend(fontsize=7, ncol=3)
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.suptitle("Wide-Open: reduction sequence under payload, inertia and muscle-force uncertainty")
    return finish_figure(fig, ctx.out_dir / "tracking_errors.png")


def section(ctx: Context) -> Section:
    """The report's section: the table per controller, the error plot, inverse dynamics along the
    sequence and a meshcat animation of the sliding-mode run."""

    duration = ctx.duration if ctx.duration is not None else (None if ctx.full else REPORT_DURATION)
    setup = smc_study.Setup(duration=duration)
    cb = None if ctx.progress is None else (lambda name, k, n: ctx.progress(f"wide-open {name}", k, n))
    out = smc_study.run(setup, smc_study.CONTROLLERS, ctx.out_dir, progress=cb)
    rows = _rows(out)
    simulated = "the whole 25 s sequence" if duration is None else f"the first {duration:g} s (--full: all 25 s)"
    smc = out["controllers"]["task_sliding_mode"]
    met = (smc["pos_rms_mm"] < smc_study.GOAL["pos_rms_mm"] and smc["ori_rms_deg"] < smc_study.GOAL["ori_rms_deg"]
           and not smc["saturated"] and smc["pos_rms_mm"] < out["controllers"]["computed_torque"]["pos_rms_mm"])
    plt = pyplot()
    parts = [ctx.para(
        "The book's chapter 5 is known only from its preface (robust sliding-mode position tracking under "
        "fast-varying uncertain parameters and disturbances); the robot's numbers, the path, the uncertainty and "
        "the goal are the project's own (spec 03-05 [OURS]; models/wide_open/params.yaml, cases/wide_open/"
        "smc_study.py). Plant: payload 4 (1 + 0.3 sin 4πt) kg, muscle-like forces (−300 N along the bone axis from "
        "t = 2 s, 50 N sin 10πt, 5 N m sin 6πt), saturation at the actuator limits, 2^20-count azimuth encoders and "
        "1 µm leg scales with filtered-difference velocities; the controllers' model has ±30 % mass and inertia "
        f"errors and knows neither the payload nor the forces. Simulated: {simulated} at 2 kHz."),
        ctx.table(HEADER, rows, "True-state errors (position: Euclidean norm; orientation: rotation angle of R_d^T R); "
                                "TV = total variation of the applied command (chattering)"),
        ctx.para(f"Goal for task_sliding_mode (position RMS < {smc_study.GOAL['pos_rms_mm']} mm, orientation RMS < "
                 f"{smc_study.GOAL['ori_rms_deg']} deg, no saturation, better than CTC): "
                 f"{'met' if met else 'NOT met'} on this run."),
        ctx.figure(_figure(ctx, list(smc_study.CONTROLLERS), plt), "Tracking errors of every controller; leg "
                   "forces of the sliding-mode run")]
    design = None
    if ctx.full and DESIGN in robot_names():  # the same table on the geometry the design experiment adopted
        design_dir = ctx.out_dir / DESIGN
        design_dir.mkdir(parents=True, exist_ok=True)
        cb2 = None if ctx.progress is None else (lambda name, k, n: ctx.progress(f"{DESIGN} {name}", k, n))
        design = smc_study.run(setup, smc_study.CONTROLLERS, design_dir, progress=cb2, robot=DESIGN)
        parts.append(ctx.table(HEADER, _rows(design), f"The same on {DESIGN} (models/wide_open/design.params.yaml, "
                                                      "the largest-volume Wide-Open of `reproduce wide-open-design --full`)"))
    idyn = dynamics_study.run(ctx.out_dir, samples=501 if ctx.full else 126)
    parts.append(dynamics_study.html(ctx, idyn))
    log = load_log(ctx.out_dir / "task_sliding_mode.npz")
    with Viewer(log_robot(log)) as v:
        v.draw_task_paths(log)
        n = v.animate(log, speed=1.0)
        parts.append(ctx.viewer_page(v, "animation.html", f"Sliding-mode run in meshcat, real time, {n} frames; "
                                                          "green: desired platform path, red: actual"))
    return Section("".join(parts), {"controllers": out["controllers"], "goal": smc_study.GOAL, "goal_met": met,
                                    "inverse_dynamics": idyn["summary"],
                                    DESIGN: None if design is None else design["controllers"]})


HEADER = ["controller", "pos RMS [mm]", "pos max [mm]", "ori RMS [deg]", "ori max [deg]", "peak F [N]", "peak τ [N m]",
          "TV of F [N]", "TV of τ [N m]", "saturated"]


def _rows(out):
    return [(n, s["pos_rms_mm"], s["pos_max_mm"], s["ori_rms_deg"], s["ori_max_deg"], s["peak_force_N"],
             s["peak_torque_Nm"], s["command_tv_N"], s["command_tv_Nm"], "yes" if s["saturated"] else "no")
            for n, s in out["controllers"].items()]
