"""Experiment `veloce-l1` (spec 01 Table 4): `parallel-dyn reproduce veloce-l1` and its report section."""
from __future__ import annotations

import json
from pathlib import Path

from ...report import Context, Section, log_robot
from ...simulation import load_log
from ...studies.runner import json_safe
from ...viz import Viewer
from . import l1_study

COMMAND = "reproduce"


def add_arguments(parser):
    parser.add_argument("--out", default="out/veloce-l1", help="output folder (logs, summary.json, figures)")
    parser.add_argument("--duration", type=float, help="shorter run for a quick look (default: the whole path)")
    parser.add_argument("--rotor-inertia", type=float, metavar="KG_M2",
                        help="each motor's rotor inertia, in the plant and the model alike (default: params.yaml)")
    parser.add_argument("--plant", choices=("auto", "closed-chain", "reduced"), default="auto",
                        help="the plant's formulation (SimulationOptions.plant; default auto: reduced coordinates "
                             "where the compiled engine runs)")
    parser.add_argument("--json", action="store_true")


def main(args, progress_bar=None):
    """Run both controllers, print Table 4 (or JSON); `progress_bar(label)` gives a progress callback."""
    setup = l1_study.PlantSetup(duration=args.duration, rotor_inertia=args.rotor_inertia, plant=args.plant)
    bars = {}
    progress = None if args.json or progress_bar is None else (
        lambda name, k, n: bars.setdefault(name, progress_bar(name))(k, n))
    out = l1_study.run(args.out, setup, progress=progress)
    if args.json:
        print(json.dumps(json_safe({k: out[k] for k in ("l1", "extended_l1", "improvement_pct",
                                                        "improvement_pct_as_measured", "rotor_inertia")}),
                         allow_nan=False, default=float))  # strict JSON: an undefined number is null
        return
    print(l1_study.table(out))
    print(f"logs, summary.json and figures in {args.out}")


def section(ctx: Context) -> Section:
    """The report's section: Table 4 next to ours, Figs. 12-16, meshcat animations."""

    duration = ctx.duration if ctx.duration is not None else (None if ctx.full else 1.6)
    cb = None if ctx.progress is None else (lambda name, k, n: ctx.progress(f"veloce {name}", k, n))
    out = l1_study.run(ctx.out_dir, l1_study.PlantSetup(duration=duration), progress=cb)
    B = l1_study.BOOK
    rows = []
    for how, l1, ext, imp in (("encoders + FK", out["l1"]["as_measured"], out["extended_l1"]["as_measured"],
                               out["improvement_pct_as_measured"]),
                              ("true state", out["l1"], out["extended_l1"], out["improvement_pct"])):
        rows += [(f"RMSJ [deg], {how}", B["l1"]["rmsj_deg"], B["extended_l1"]["rmsj_deg"],
                  f"{B['improvement_pct']['rmsj']} %", l1["rmsj_deg"], ext["rmsj_deg"], f"{imp['rmsj']:.1f} %"),
                 (f"RMSC [mm, s in deg], {how}", B["l1"]["rmsc_mm"], B["extended_l1"]["rmsc_mm"],
                  f"{B['improvement_pct']['rmsc']} %", l1["rmsc_mm"], ext["rmsc_mm"], f"{imp['rmsc']:.1f} %"),
                 (f"RMSC translation [mm], {how}", "-", "-", "68.8 % (text)", l1["rmsc_translation_mm"],
                  ext["rmsc_translation_mm"], f"{imp['rmsc_translation']:.1f} %")]
    ours_l1, ours_ext = out["l1"], out["extended_l1"]
    rows.append(("max |Γ| [N m]", "≈ 10 (Fig. 15)", "slightly smaller", "-", ours_l1["max_tau_Nm"],
                 ours_ext["max_tau_Nm"], "-"))
    simulated = "the whole 8.0 s pick-and-place path" if duration is None else f"the first {duration:g} s"
    parts = [
        ctx.para("Both controllers (Table 3 parameters) track the pick-and-place path on the full Veloce model "
                 "(plant: forearm bars with inertia, two-part plate), with a 0.25 kg payload unknown to them, joint "
                 "friction, 80 000-count encoders (5000 lines x 16) and filtered-difference velocities; the extended controller's "
                 "feed-forward uses the book's simplified model (Assumption 2, eq. 28); each motor's rotor inertia "
                 f"({out['rotor_inertia']:g} kg m², ours) is in both. The errors are given as the book measured them "
                 "(encoder readings, the plate pose by forward kinematics of the encoder angles) and from the "
                 "plant's true state. Simulated: "
                 f"{simulated} at 10 kHz "
                 "(--full runs the whole path). The book's path waypoints are not given: ours are stated in "
                 "cases.veloce.trajectories.pick_and_place, so the numbers compare in order of magnitude and in the ranking, "
                 "not digit by digit."),
        ctx.table(["", "book L1-AC", "book ext. L1-AC", "book improvement", "ours L1-AC", "ours ext. L1-AC",
                   "ours improvement"], rows, "Table 4: the book's numbers next to ours"),
        ctx.para("Book RMSC: (0.4634 - 0.195) / 0.4634 = 57.9 %, not the printed 69.7 %; a baseline of 0.6434 mm "
                 "would give 69.7 % (spec 01 §13.1). Real-time factor of our simulation: "
                 f"{ours_l1['real_time_factor']:.2f} (L1), {ours_ext['real_time_factor']:.2f} (extended)."),
    ]
    captions = {"fig12": "Cartesian errors (desired - actual), cf. Fig. 12", "fig13": "θ̂, cf. Fig. 13",
                "fig14": "σ̂, cf. Fig. 14", "fig15": "motor torques Γ, cf. Fig. 15",
                "fig16": "adaptive term Γ_ad, cf. Fig. 16"}
    for f in out.get("figures", []):
        parts.append(ctx.figure(f, captions.get(Path(f).name[:5], Path(f).stem)))

    log = load_log(ctx.out_dir / "extended_l1.npz")
    with Viewer(log_robot(log)) as v:
        v.draw_task_paths(log)
        for speed, fname, what in ((1.0, "animation_realtime.html", "real time"),
                                   (0.25, "animation_slow.html", "4 times slower")):
            n = v.animate(log, speed=speed)
            parts.append(ctx.viewer_page(v, fname, f"Extended L1-AC run in meshcat, {what}, {n} frames; "
                                                   "green: desired plate path, red: actual"))
    summary = {k: out[k] for k in ("l1", "extended_l1", "improvement_pct", "improvement_pct_as_measured",
                                   "rotor_inertia", "book", "setup")}
    return Section("".join(parts), summary)
