"""The results report: `parallel-dyn reproduce all --out DIR [--full]` runs every registered experiment
and writes DIR/index.html, per experiment the book's numbers next to ours, matplotlib figures and an
embedded meshcat animation. Each experiment owns DIR/<name>/ (figures, logs, CSVs, viewer pages); every
link in index.html is relative, so DIR can be moved or zipped. DIR/report.json holds the same numbers.

Adding an experiment (later issues):

    @experiment("my_study", "Title (spec NN, Fig. M)")
    def _my_study(ctx: Context) -> Section:
        ...                                  # write files into ctx.out_dir
        return Section(html=ctx.table(...) + ctx.figure(png) + ctx.viewer_page(viewer, "anim.html"),
                       summary={...})        # summary: JSON-able numbers for report.json

ctx.full says whether to run the book-sized study; ctx.duration overrides the simulated duration [s].
"""
from __future__ import annotations

import html as _html
import json
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

import numpy as np


@dataclass
class Section:
    html: str  # body of the experiment's section (tables, figures, viewer)
    summary: dict = field(default_factory=dict)  # JSON-able numbers, written to report.json


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str
    run: Callable[["Context"], Section]


EXPERIMENTS: dict[str, Experiment] = {}


def experiment(name: str, title: str):
    """Decorator registering `fn(ctx) -> Section` as an experiment of the report (in definition order)."""
    def register(fn):
        EXPERIMENTS[name] = Experiment(name, title, fn)
        return fn
    return register


@dataclass
class Context:
    """What an experiment gets: its own output folder, the report root (for relative links), the mode."""

    root: Path
    out_dir: Path
    full: bool = False
    duration: float | None = None  # override of the simulated duration [s]
    progress: Callable | None = None  # progress(label, k, n)

    def rel(self, path) -> str:
        return Path(path).resolve().relative_to(self.root.resolve()).as_posix()

    def figure(self, path, caption="") -> str:
        src = _html.escape(self.rel(path))
        cap = f"<figcaption>{_html.escape(caption)}</figcaption>" if caption else ""
        return f'<figure><a href="{src}"><img src="{src}" alt="{_html.escape(caption or src)}"></a>{cap}</figure>\n'

    def viewer_page(self, viewer, filename, caption="") -> str:
        """Save the viewer's static page as out_dir/filename and embed it with an <iframe>."""
        p = viewer.save_html(self.out_dir / filename)
        src = _html.escape(self.rel(p))
        cap = _html.escape(caption)
        return (f'<figure class="viewer"><iframe src="{src}" title="{cap or src}" loading="lazy"></iframe>'
                f'<figcaption>{cap} (<a href="{src}">open full page</a>; menu "Open Controls" &gt; Animations: '
                f'play, pause, time scrubber, time scale)</figcaption></figure>\n')

    @staticmethod
    def table(header, rows, caption="") -> str:
        """An HTML table; cells are escaped, floats printed with 4 significant digits."""
        def cell(v, tag):
            if isinstance(v, (float, np.floating)):
                v = f"{v:.4g}"
            return f"<{tag}>{_html.escape(str(v))}</{tag}>"
        cap = f"<caption>{_html.escape(caption)}</caption>" if caption else ""
        head = "".join(cell(h, "th") for h in header)
        body = "".join("<tr>" + "".join(cell(v, "td") for v in r) + "</tr>\n" for r in rows)
        return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>\n{body}</tbody></table>\n"

    @staticmethod
    def para(text) -> str:
        return f"<p>{_html.escape(text)}</p>\n"


# --- experiments ----------------------------------------------------------------------------------------
# spec 02 §6.2 [derived] per-leg force ranges [N] (legs 1..6, Table 1 numbering); ±0.05 N is the spec's tolerance
GS_SPEC = {
    "tsai-constant-orientation": {"fig": 6, "ranges": [[4.01, 13.77], [7.23, 7.47], [1.53, 14.64], [0.32, 15.38],
                                                       [5.17, 8.03], [5.93, 10.50]], "ylim": (0, 18)},
    "tsai-constant-position": {"fig": 7, "ranges": [[4.32, 9.50]] * 6, "ylim": (4, 11)},
}
GS_T0 = 7.23  # N, every leg at t = 0 on both trajectories
GS_TOL = 0.05  # N


@experiment("gough_stewart_id", "Gough-Stewart inverse dynamics on the Tsai benchmark (spec 02 §6.2, Figs. 6-7)")
def _gough_stewart_id(ctx: Context) -> Section:
    from . import dynamics, trajectories
    from .plots import _plt
    from .robot import load

    robot = load("gough_stewart")
    rd = robot.create_data()
    samples = 421 if ctx.full else 211
    parts = [ctx.para(
        "Actuator (leg) forces of the 6-UPS Tsai benchmark along the two validation trajectories, from "
        "dynamics.inverse_dynamics_task (null-space projection of Pinocchio's RNEA on the cut tree). The book's "
        "Figs. 6-7 give only curves on 0-18 N and 4-11 N axes; the reference numbers are the spec's derived "
        f"per-leg ranges (an independent Newton-Euler + virtual-work model), tolerance ±{GS_TOL} N.")]
    summary, motion = {}, None
    plt = _plt()
    for k_traj, (tname, spec) in enumerate(GS_SPEC.items()):
        traj = trajectories.get("gough_stewart", tname)
        ts = traj.times(samples)
        tau, Q, q = np.empty((len(ts), robot.n_act)), np.empty((len(ts), robot.nq)), None
        for k, t in enumerate(ts):
            res = dynamics.inverse_dynamics_task(robot, rd, *traj(t), q_guess=q)
            tau[k], Q[k], q = res.tau_a, res.q, res.q
            if ctx.progress and (k % 50 == 0 or k == len(ts) - 1):
                ctx.progress(f"gough-stewart {tname}", k + 1, len(ts))
        if motion is None:
            motion = (ts, Q, np.array([traj(t)[0][:3] for t in ts]))
        np.savetxt(ctx.out_dir / f"forces_{tname}.csv", np.column_stack([ts, tau]), delimiter=",",
                   header="t [s]," + ",".join(f"{j} [N]" for j in robot.actuated_joints), comments="")
        lo, hi, t0 = tau.min(0), tau.max(0), tau[0]
        ref = np.array(spec["ranges"])
        err = np.maximum(np.abs(lo - ref[:, 0]), np.abs(hi - ref[:, 1]))
        ok = (err <= GS_TOL) & (np.abs(t0 - GS_T0) <= GS_TOL)
        rows = [(f"leg {i + 1}", f"[{ref[i, 0]:.2f}, {ref[i, 1]:.2f}]", f"[{lo[i]:.3f}, {hi[i]:.3f}]",
                 f"{err[i]:.3f}", f"≈ {GS_T0}", f"{t0[i]:.3f}", "yes" if ok[i] else "NO") for i in range(robot.n_act)]
        what = traj.doc.split(": ", 1)[-1]  # "p = [...], zero orientation"
        parts.append(f"<h3>Trajectory {k_traj + 1} (cf. Fig. {spec['fig']}): {_html.escape(what)}</h3>\n")
        parts.append(ctx.table(["leg", "spec range [N]", "ours [N]", "max |Δ| [N]", "spec t = 0 [N]", "ours t = 0 [N]",
                                f"within ±{GS_TOL} N"], rows))
        # figure: our curves, the spec's ranges as bars at the right, the book's axis range
        fig, ax = plt.subplots(figsize=(8, 4.2), dpi=100)
        T = ts[-1]
        for i in range(robot.n_act):
            line, = ax.plot(ts, tau[:, i], lw=1.2, label=f"leg {i + 1} (ours)")
            xb = T * (1.03 + 0.018 * i)
            ax.plot([xb, xb], ref[i], color=line.get_color(), lw=3, alpha=0.6,
                    label="spec [derived] min-max per leg" if i == 0 else None)
        ax.set_xlim(0, T * 1.15)
        ax.set_ylim(*spec["ylim"])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("leg force τ_i [N]")
        ax.set_title(f"Gough-Stewart leg forces, trajectory {k_traj + 1} ({tname}) (cf. Fig. {spec['fig']})")
        ax.grid(True, alpha=0.3)
        ax.legend(ncol=4, fontsize=7, loc="upper left")
        fig.tight_layout()
        png = ctx.out_dir / f"fig{spec['fig']}_leg_forces_{tname}.png"
        fig.savefig(png)
        plt.close(fig)
        parts.append(ctx.figure(png, f"Leg forces along trajectory {k_traj + 1}; bars at the right: the spec's "
                                     f"derived ranges; axis range as in the book's Fig. {spec['fig']}."))
        summary[tname] = {"min_N": lo.tolist(), "max_N": hi.tolist(), "t0_N": t0.tolist(),
                          "spec_ranges_N": ref.tolist(), "max_abs_diff_N": float(err.max()), "pass": bool(ok.all())}

    from .viz import Viewer
    ts, Q, P = motion
    with Viewer(robot) as v:
        v.draw_path(P, "desired")
        n = v.animate(Q, ts, speed=1.0)
        parts.append(ctx.viewer_page(v, "animation_trajectory1.html",
                                     f"Trajectory 1 in meshcat, real time, {n} frames; green: platform path"))
    return Section("".join(parts), summary)


@experiment("veloce_l1", "Veloce: L1 vs extended L1 adaptive control (spec 01 Table 4, Figs. 12-16)")
def _veloce_l1(ctx: Context) -> Section:
    from .simulation import load_log
    from .studies import veloce_l1
    from .viz import Viewer

    duration = ctx.duration if ctx.duration is not None else (None if ctx.full else 1.6)
    cb = None if ctx.progress is None else (lambda name, k, n: ctx.progress(f"veloce {name}", k, n))
    out = veloce_l1.run(ctx.out_dir, veloce_l1.PlantSetup(duration=duration), progress=cb)
    B = veloce_l1.BOOK
    ours_l1, ours_ext, imp = out["l1"], out["extended_l1"], out["improvement_pct"]
    rows = [("RMSJ [deg]", B["l1"]["rmsj_deg"], B["extended_l1"]["rmsj_deg"], f"{B['improvement_pct']['rmsj']} %",
             ours_l1["rmsj_deg"], ours_ext["rmsj_deg"], f"{imp['rmsj']:.1f} %"),
            ("RMSC [mm, s in deg]", B["l1"]["rmsc_mm"], B["extended_l1"]["rmsc_mm"], f"{B['improvement_pct']['rmsc']} %",
             ours_l1["rmsc_mm"], ours_ext["rmsc_mm"], f"{imp['rmsc']:.1f} %"),
            ("RMSC translation [mm]", "-", "-", "68.8 % (text)", ours_l1["rmsc_translation_mm"],
             ours_ext["rmsc_translation_mm"], f"{imp['rmsc_translation']:.1f} %"),
            ("max |Γ| [N m]", "≈ 10 (Fig. 15)", "slightly smaller", "-", ours_l1["max_tau_Nm"], ours_ext["max_tau_Nm"],
             "-")]
    simulated = "the whole 8.0 s pick-and-place path" if duration is None else f"the first {duration:g} s"
    parts = [
        ctx.para("Both controllers (Table 3 parameters) track the pick-and-place path on the full Veloce model "
                 "(plant: forearm bars with inertia, two-part plate), with a 0.25 kg payload unknown to them, joint "
                 "friction, 80 000-count encoders (5000 lines x 16) and filtered-difference velocities; the extended controller's "
                 "feed-forward uses the book's simplified model (Assumption 2, eq. 28). Simulated: "
                 f"{simulated} at 10 kHz "
                 "(--full runs the whole path). The book's path waypoints are not given: ours are stated in "
                 "trajectories.pick_and_place, so the numbers compare in order of magnitude and in the ranking, "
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
    summary = {k: out[k] for k in ("l1", "extended_l1", "improvement_pct", "book", "setup")}
    return Section("".join(parts), summary)


RESULTS_DIR = Path(__file__).resolve().parents[1] / "results"  # committed study results (a source checkout)
BOOK_TRENDS = {  # spec 02 §11, qualitative statements (the figures' digits are unreadable)
    "rises_with_level": "IAE grows with the parameter-error percentage for every configuration",
    "below_config1": "configurations 2-4 (redundant sensors) below configuration 1 (classical CTC)",
    "lower_growth_than_1": "relative growth much lower with redundant data (2, 3, 4) than with 1",
    "c2_vs_c3": "configurations 2 and 3 perform very similarly",
}


@experiment("extended_ctc", "Gough-Stewart: Extended CTC with redundant sensors under parameter uncertainty "
                            "(spec 02 §10-11, Figs. 10-11)")
def _extended_ctc(ctx: Context) -> Section:
    from .studies import extended_ctc as E, extended_ctc_study as st
    from .viz import Viewer

    levels = (0, 25, 50, 75, 100) if ctx.full else (0, 100)
    runs = 350 if ctx.full else 2
    duration = ctx.duration or 3.5  # s, the helix of eq. 67
    fresh = st.run_study(runs=runs, levels=levels, out=ctx.out_dir, duration=duration, progress=ctx.progress is not None)
    studies = [("this report's run", fresh, ctx.out_dir / "fig10_11_iae.png")]
    committed = RESULTS_DIR / "extended-ctc" / "runs.csv"
    if not ctx.full and committed.exists():
        full = st.summarize_csv(committed)
        if full["rows"]:
            png = ctx.out_dir / "fig10_11_iae_committed.png"
            st.plot(full, png)
            size = 350 * len(full["levels"]) * len(full["configs"])
            studies.insert(0, (f"committed full-size study ({full['rows']} of {size} runs, results/extended-ctc)",
                               full, png))
    parts = [ctx.para(
        "Extended computed-torque control (eq. 66) of the Gough-Stewart platform along the helix of eq. 67, with "
        "the sensor configurations of Table 2 (1 = actuated joints only, classical CTC). Plant: friction of eq. 68, "
        "a 1 kg payload, geometry, masses and inertias perturbed by up to 0.1 mm, 0.01 kg and 10 % at each level; "
        "IAE of the task-space position error (sum of x, y, z) [m s]. Our fresh run here: "
        f"{runs} plant draw(s) x levels {', '.join(map(str, levels))} % x configurations 1-4 "
        "(--full: the book's 350 draws).")]
    for label, summ, png in studies:
        growth = st.trends(summ)["growth"]
        rows = [(f"config {c}", *(f"{m:.4g}" for m in d["iae_pos"]), f"{growth[c] * 100:.1f} %")
                for c, d in summ["configs"].items()]
        parts.append(ctx.table(["", *(f"{v:g} %" for v in summ["levels"]), "growth"], rows,
                               f"Mean position IAE [m s], {label}"))
        parts.append(ctx.figure(png, f"Mean IAE against uncertainty level, ± one standard deviation, {label} "
                                     "(cf. Figs. 10-11)"))
    ref_label, ref_summary, _ = studies[0]
    tr = st.trends(ref_summary)

    def verdict(key):
        v = tr.get(key)
        if key == "c2_vs_c3":
            return f"max |IAE2 - IAE3| / IAE1 = {v:.3f}"
        return ", ".join(f"{c}: {'yes' if ok else 'NO'}" for c, ok in v.items())
    parts.append(ctx.table(["the book's claim (spec 02 §11)", f"ours ({ref_label})"],
                           [(text, verdict(k)) for k, text in BOOK_TRENDS.items() if k in tr],
                           "Trends: the book's statements against our numbers"))

    out = E.run_one("4", 1.0, 0, 0, duration=duration, return_log=True)
    log = out.pop("log")
    with Viewer(log_robot(log)) as v:
        v.draw_task_paths(log)
        n = v.animate(log, speed=1.0)
        parts.append(ctx.viewer_page(v, "animation_config4_level100.html",
                                     f"Configuration 4, 100 % parameter error, plant draw 0, real time, {n} frames; "
                                     "green: desired platform path, red: actual"))
    summary = {"fresh": fresh, "trends": tr, "trends_of": ref_label}
    return Section("".join(parts), summary)


def log_robot(log):
    from .robot import load
    return load(log.metadata["robot"])


# --- the page ----------------------------------------------------------------------------------------------
_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
caption { font-weight: bold; text-align: left; padding-bottom: 0.3em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figure.viewer iframe { width: 100%; height: 480px; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; color: #555; }
.meta { color: #666; font-size: 0.85em; }
"""


def _progress_factory(enabled):
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm
    bars = {}

    def progress(label, k, n):
        if label not in bars:
            bars[label] = tqdm(total=n, desc=label, unit="step", unit_scale=True, leave=False, file=sys.stderr)
        bars[label].n = k
        bars[label].refresh()
        if k >= n:
            bars.pop(label).close()

    def close():
        for b in bars.values():
            b.close()
    return progress, close


def reproduce_all(out_dir, full=False, progress=True, experiments=None, durations=None) -> Path:
    """Run the experiments (default: every registered one, in order) and write out_dir/index.html.

    full: book-sized studies (e.g. the whole Veloce path) instead of the fast default.
    experiments: names to run (see EXPERIMENTS). durations: {name: simulated duration [s]} overrides.
    progress: tqdm bars on stderr. Returns the path of index.html.
    """
    from . import __version__
    from .errors import UnknownNameError
    from .robot import normalize_name

    names = list(EXPERIMENTS) if experiments is None else [normalize_name(n) for n in experiments]
    for n in names:
        if n not in EXPERIMENTS:
            raise UnknownNameError(f"unknown experiment {n!r}; available: {', '.join(EXPERIMENTS)}")
    durations = {normalize_name(k): v for k, v in (durations or {}).items()}
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    cb, close_bars = _progress_factory(progress)
    outer = None
    if progress:
        from tqdm import tqdm
        outer = tqdm(total=len(names), desc="reproduce all", unit="experiment", file=sys.stderr)
    sections, report, t_all = [], {}, time.perf_counter()
    try:
        for n in names:
            e = EXPERIMENTS[n]
            if outer is not None:
                outer.set_postfix_str(n)
            ctx = Context(root, root / n, full, durations.get(n), cb)
            ctx.out_dir.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            s = e.run(ctx)
            dt = time.perf_counter() - t0
            sections.append((e, s, dt))
            report[n] = {"title": e.title, "seconds": dt, **s.summary}
            if outer is not None:
                outer.update(1)
    finally:
        close_bars()
        if outer is not None:
            outer.close()
    total = time.perf_counter() - t_all
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    mode = "full (book-sized studies)" if full else "fast default"
    toc = "".join(f'<li><a href="#{e.name}">{_html.escape(e.title)}</a></li>' for e, _, _ in sections)
    body = "".join(f'<section id="{e.name}"><h2>{_html.escape(e.title)}</h2>\n{s.html}'
                   f'<p class="meta">computed in {dt:.1f} s; files in <a href="{e.name}/">{e.name}/</a></p></section>\n'
                   for e, s, dt in sections)
    page = (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>parallel_dyn: reproduced results</title>"
            f"<style>{_CSS}</style></head><body>\n<h1>parallel_dyn: reproduced results</h1>\n"
            f"<p class='meta'>parallel_dyn {__version__}, {stamp}, {mode}, {total:.0f} s in all. "
            f"Numbers: <a href='report.json'>report.json</a>.</p>\n<ul>{toc}</ul>\n{body}</body></html>\n")
    (root / "report.json").write_text(json.dumps({"mode": mode, "seconds": total, "experiments": report},
                                                 indent=1, default=float))
    index = root / "index.html"
    index.write_text(page, encoding="utf-8")
    return index


def reproduce_command(out="out/report", full=False, progress=True, out_stream=None) -> int:
    """`parallel-dyn reproduce all --out DIR [--full]`: run everything, print where the page is."""
    t0 = time.perf_counter()
    index = reproduce_all(out, full=full, progress=progress)
    print(f"report: {index} ({time.perf_counter() - t0:.0f} s)", file=out_stream or sys.stdout)
    return 0
