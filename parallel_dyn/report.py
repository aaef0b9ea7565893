"""The results report: `parallel-dyn reproduce all --out DIR [--full]` runs every registered experiment
and writes DIR/index.html, per experiment the book's numbers next to ours, matplotlib figures and an
embedded meshcat animation. Each experiment owns DIR/<name>/ (figures, logs, CSVs, viewer pages); every
link in index.html is relative, so DIR can be moved or zipped. DIR/report.json holds the same numbers.

Adding an experiment: declare it in its robot's robot.yaml (`experiments: {my-study: {module: ...,
title: ...}}`, see `registry`) and give that module

    def section(ctx: Context) -> Section:
        ...                                  # write files into ctx.out_dir (figures: plots.finish_figure)
        return Section(html=ctx.table(...) + ctx.figure(png) + ctx.viewer_page(viewer, "anim.html"),
                       summary={...})        # summary: JSON-able numbers for report.json

ctx.full says whether to run the book-sized study; ctx.duration overrides the simulated duration [s].

An experiment may also have its own command line (`COMMAND`, `add_arguments(parser)`, `main(args,
progress_bar)`); like every one it takes `--out DIR` (its files) and `--json` (one JSON document on stdout,
progress and messages on stderr): tests/test_cli.py checks each registered experiment's parser.

After the experiments, `reproduce all` adds the robot-generic performance section (`performance_section`,
name "performance"): whole-trajectory cost against the number of samples, measured for every registered
plant, and the study wall time against runs and workers from the committed bench results.
"""
from __future__ import annotations

import html as _html
import json
import multiprocessing as mp
import os
import sys
import time
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

import numpy as np

from . import batch, native, progress as bars, registry
from .benchmark import per_sample_us
from .plots import finish_figure, pyplot
from .studies.runner import json_safe
from .version import __version__


@dataclass
class Section:
    html: str  # body of the experiment's section (tables, figures, viewer)
    summary: dict = field(default_factory=dict)  # JSON-able numbers, written to report.json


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


def log_robot(log):
    """The robot a simulation log was made with (by its registered name)."""
    return registry.load(log.metadata["robot"])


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


def write_page(path, title: str, body_html: str) -> Path:
    """A standalone HTML page (the report's style) of one section's body, e.g. `parallel-dyn optimize`'s."""
    path = Path(path)
    path.write_text(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{_html.escape(title)}</title>"
                    f"<style>{_CSS}</style></head><body>\n<h1>{_html.escape(title)}</h1>\n{body_html}</body></html>\n",
                    encoding="utf-8")
    return path


def reproduce_all(out_dir, full=False, progress=True, experiments=None, durations=None, jobs=None) -> Path:
    """Run the experiments (default: every registered one, in order) and write out_dir/index.html.

    full: book-sized studies (whole trajectories, all plant draws) instead of the fast default.
    experiments: names to run (see `registry.experiments()`). durations: {name: simulated duration [s]}
    overrides. progress: progress bars on stderr (`parallel_dyn.progress`). jobs: experiments run side by
    side, each in a process of its own (default: one per core; 1: one after the other in this process,
    with each experiment's own progress bars); the performance section, which times things, always runs
    alone, last. Returns the path of index.html.
    """
    names = None if experiments is None else [n for n in experiments if registry.normalize_name(n) != PERFORMANCE]
    chosen = (list(registry.experiments().values()) if names is None else [registry.experiment(n) for n in names])
    timed = experiments is None or len(names) < len(experiments)  # the performance section too
    durations = {registry.normalize_name(k): v for k, v in (durations or {}).items()}
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    for e in chosen:  # their case packages register their compiled parts
        e.load()
    native.load_all(verbose=progress)
    jobs = max(1, min(int(jobs or os.cpu_count() or 1), len(chosen)))
    done: dict[str, tuple] = {}  # name -> (section, seconds)
    outer = bars.bar(len(chosen) + timed, "reproduce all", "experiment") if progress else None
    t_all = time.perf_counter()
    try:
        if jobs == 1:
            cb = bars.Bars() if progress else None
            try:
                for e in chosen:
                    if outer is not None:
                        outer.set_postfix_str(e.name)
                    done[e.name] = _run_section(e.name, root, full, durations.get(e.name), cb)
                    if outer is not None:
                        outer.update(1)
            finally:
                if cb is not None:
                    cb.close()
        else:
            _run_side_by_side(_longest_first(chosen, root, full), root, full, durations, jobs, done, outer)
        if timed:
            if outer is not None:
                outer.set_postfix_str(PERFORMANCE)
            done[PERFORMANCE] = _run_section(PERFORMANCE, root, full, None, None)
            if outer is not None:
                outer.update(1)
    finally:
        if outer is not None:
            outer.close()
    sections, report = [], {}
    for e in chosen + ([_Performance()] if timed else []):
        s, dt = done[e.name]
        sections.append((e, s, dt))
        (root / e.name / "section.html").write_text(s.html, encoding="utf-8")  # (the docs' chapter pages read it)
        summary = dict(s.summary)
        if "seconds" in summary:  # an experiment's own timings (its parts) beside the section's wall time
            summary["timings"] = summary.pop("seconds")
        report[e.name] = {"title": e.title, **summary, "seconds": dt}
    total = time.perf_counter() - t_all
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    mode = _mode(full)
    toc = "".join(f'<li><a href="#{e.name}">{_html.escape(e.title)}</a></li>' for e, _, _ in sections)
    body = "".join(f'<section id="{e.name}"><h2>{_html.escape(e.title)}</h2>\n{s.html}'
                   f'<p class="meta">computed in {dt:.1f} s; files in <a href="{e.name}/">{e.name}/</a></p></section>\n'
                   for e, s, dt in sections)
    page = (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>parallel_dyn: reproduced results</title>"
            f"<style>{_CSS}</style></head><body>\n<h1>parallel_dyn: reproduced results</h1>\n"
            f"<p class='meta'>parallel_dyn {__version__}, {stamp}, {mode}, {total:.0f} s in all. "
            f"Numbers: <a href='report.json'>report.json</a>.</p>\n<ul>{toc}</ul>\n{body}</body></html>\n")
    (root / "report.json").write_text(json.dumps({"version": __version__, "mode": mode, "seconds": total,
                                                  "experiments": report},
                                                 indent=1, default=float))
    index = root / "index.html"
    index.write_text(page, encoding="utf-8")
    return index


def _run_section(name, root, full, duration, cb):
    """(Section, seconds) of one experiment (or the performance section), into root/<name>/."""
    e = _Performance() if name == PERFORMANCE else registry.experiment(name)
    ctx = Context(root, root / name, full, duration, cb)
    ctx.out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    s = e.load().section(ctx)
    return s, time.perf_counter() - t0


def _mode(full: bool) -> str:
    """The report's mode, as report.json states it."""
    return "full (book-sized studies)" if full else "fast default"


REPORT_SECONDS = "report/report.json"  # under results/: a fast default run's report.json (its "seconds" per experiment)


def _longest_first(chosen, root, full):
    """The experiments in the order that keeps every process busy to the end: the longest first, by the
    seconds each took in root's last report of the same mode, else in the committed default run's
    (results/report/report.json); an experiment neither knows goes first."""
    mode = _mode(full)
    seconds = {}
    for f in (registry.results_dir() / REPORT_SECONDS, Path(root) / "report.json"):  # the later one wins
        try:
            doc = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        if doc.get("mode") == mode:
            seconds.update({k: v.get("seconds") for k, v in doc.get("experiments", {}).items()
                            if isinstance(v, dict) and isinstance(v.get("seconds"), (int, float))})
    return sorted(chosen, key=lambda e: -seconds.get(e.name, float("inf")))


def _run_side_by_side(chosen, root, full, durations, jobs, done, outer):
    """Run the experiments `chosen` in `jobs` processes (forked from this one, which has imported and loaded
    everything they use), filling done[name]; the first failure stops the others and is raised. An
    experiment's own progress bars are off there (lines of several processes would interleave)."""
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    running: dict = {}
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        try:
            for e in chosen:
                running[pool.submit(_run_section, e.name, root, full, durations.get(e.name), None)] = e.name
            pending = set(running)
            while pending:
                if outer is not None:  # the pool takes them in order: the first `jobs` not done are running
                    outer.set_postfix_str(", ".join([running[f] for f in running if not f.done()][:jobs]))
                finished, pending = wait(pending, timeout=1.0, return_when=FIRST_EXCEPTION)
                for f in finished:
                    done[running[f]] = f.result()  # raises the experiment's error, named below
                    if outer is not None:
                        outer.update(1)
        except BaseException as exc:
            pool.shutdown(wait=False, cancel_futures=True)
            failed = [running[f] for f in running if f.done() and not f.cancelled() and f.exception() is not None]
            if failed and isinstance(exc, Exception):
                exc.add_note(f"reproduce all: in experiment {failed[0]}")  # (its own class and message kept)
            raise


# --- the performance section ---------------------------------------------------------------------------------
PERFORMANCE = "performance"
BENCH_RESULTS = "performance/bench.json"  # under results/: `parallel-dyn bench --json --study-scaling R` output


class _Performance:
    """The performance section in the place of a registered experiment."""

    name = PERFORMANCE
    title = "Performance: whole trajectories at once, and how the cost grows"

    def load(self):
        return self

    @staticmethod
    def section(ctx):
        return performance_section(ctx)


def trajectory_cost(robot, traj, sizes, general_samples=20) -> dict:
    """CPU time per sample [us] of `batch.actuated_reference` and `batch.inverse_dynamics` along `traj`
    sampled at each of `sizes` instants over its duration, where the robot's closed form applies (else at
    `general_samples` only: the general path's cost per sample does not depend on the count), and of the
    general path at `general_samples`: {kind: {"method", "sizes": {n: us}, "general_us"}}."""
    fns = {"actuated_reference": batch.actuated_reference, "inverse_dynamics": batch.inverse_dynamics}
    status = batch.closed_form_status(robot)
    out = {}
    for kind, fn in fns.items():
        ts = np.linspace(0.0, traj.duration, general_samples)
        row = {"method": status[kind], "general_us": per_sample_us(lambda: fn(robot, traj, ts, method="general"),
                                                                   general_samples)[1], "sizes": {}}
        if status[kind] == "closed form":
            for n in sizes:
                ts = np.linspace(0.0, traj.duration, n)
                row["sizes"][str(n)] = per_sample_us(lambda: fn(robot, traj, ts), n, 3 if n <= 10_000 else 1)[1]
        out[kind] = row
    return out


def _study_points(bench: dict) -> dict:
    """{workers: [(runs, wall s)]} from any entries of a bench result shaped {"runs", "workers": {w: {"wall_s"}}}
    (also nested under "by_runs")."""
    points = {}

    def visit(d):
        if isinstance(d, dict) and "runs" in d and isinstance(d.get("workers"), dict):
            for w, v in d["workers"].items():
                points.setdefault(int(w), []).append((int(d["runs"]), float(v["wall_s"])))
        elif isinstance(d, dict):
            for v in d.values():
                visit(v)
    visit(bench)
    return {w: sorted(p) for w, p in sorted(points.items())}


def performance_section(ctx: Context) -> Section:
    """Per-sample cost of whole-trajectory references and inverse dynamics against the number of samples,
    for every registered plant along its first registered trajectory (closed forms where they apply,
    parallel_dyn.batch; the general path for comparison), and the study wall time against runs and
    workers from the committed `parallel-dyn bench` results (results/performance/bench.json)."""
    sizes = (100, 1_000, 10_000, 100_000) if ctx.full else (100, 1_000, 10_000)
    costs = {}
    for entry in registry.entries():
        if not entry.plant or not entry.trajectory_names():
            continue
        name = entry.trajectory_names()[0]
        costs[entry.name] = {"trajectory": name, **trajectory_cost(entry.load(), entry.trajectory(name), sizes)}
        if ctx.progress:
            ctx.progress("performance", len(costs), len(costs))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.6), dpi=100)
    rows = []
    for k, (robot, c) in enumerate(costs.items()):
        color = f"C{k}"
        for kind, style in (("actuated_reference", "-"), ("inverse_dynamics", "--")):
            row = c[kind]
            label = f"{robot} {kind.replace('_', ' ')}"
            if row["sizes"]:
                n = [int(v) for v in row["sizes"]]
                ax.loglog(n, list(row["sizes"].values()), style, marker="o", color=color, label=f"{label} (closed form)")
            ax.loglog([sizes[0], sizes[-1]], [row["general_us"]] * 2, style, color=color, alpha=0.35, lw=1,
                      label=f"{label} (general)" if not row["sizes"] else None)
            rows.append((robot, c["trajectory"], kind.replace("_", " "), row["method"], f"{row['general_us']:.0f}",
                         *[f"{row['sizes'][str(n)]:.2f}" if str(n) in row["sizes"] else "-" for n in sizes]))
    ax.set_xlabel("samples along the trajectory")
    ax.set_ylabel("CPU time per sample [µs]")
    ax.set_title("Whole trajectories at once: cost per sample (faint: the general solver, sample by sample)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    png = finish_figure(fig, ctx.out_dir / "cost_per_sample.png")
    parts = [ctx.para("parallel_dyn.batch computes references (IK, velocity and acceleration maps) and inverse dynamics "
                      "with closure forces for a whole trajectory at once: with a robot's registered closed forms, "
                      "vectorised over the samples, where they reproduce the general solver on that robot; else with "
                      "the general solver sample by sample. CPU time per sample, measured now on this machine."),
             ctx.table(["robot", "trajectory", "what", "method", "general [µs]", *[f"{n:.0e} samples [µs]" for n in sizes]],
                       rows, "CPU time per sample"),
             ctx.figure(png, "Cost per sample against the number of samples (log-log).")]
    summary = {"cost_per_sample_us": costs}
    bench_file = registry.results_dir() / BENCH_RESULTS
    if bench_file.is_file():
        points = _study_points(json.loads(bench_file.read_text()))
        if points:
            fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
            for w, pts in points.items():
                ax.plot([r for r, _ in pts], [s for _, s in pts], marker="o", label=f"{w} worker(s)")
            ax.set_xlabel("runs")
            ax.set_ylabel("wall time [s]")
            ax.set_title("Study wall time against runs and workers (committed bench)")
            ax.grid(True, alpha=0.3)
            ax.legend()
            png = finish_figure(fig, ctx.out_dir / "study_wall_time.png")
            parts.append(ctx.figure(png, f"From {BENCH_RESULTS} (`parallel-dyn bench --json --study-scaling R`), "
                                         "including each Dask cluster's start-up."))
            summary["study_wall_s"] = {str(w): pts for w, pts in points.items()}
    return Section("".join(parts), summary)


def reproduce_command(out="out/report", full=False, progress=True, out_stream=None, experiments=None,
                      as_json=False) -> int:
    """`parallel-dyn reproduce all --out DIR [--full] [--json]` (and `reproduce NAME` of an experiment with no
    command line of its own: experiments=[NAME]): run them, print where the page is, or with as_json one JSON
    document: report.json's numbers (strict JSON: an undefined number is null) and the paths."""
    t0 = time.perf_counter()
    index = reproduce_all(out, full=full, progress=progress, experiments=experiments)
    stream = out_stream or sys.stdout
    if as_json:
        numbers = index.with_name("report.json")
        doc = {"index": str(index), "report_json": str(numbers), **json.loads(numbers.read_text())}
        print(json.dumps(json_safe(doc), allow_nan=False), file=stream)
    else:
        print(f"report: {index} ({time.perf_counter() - t0:.0f} s)", file=stream)
    return 0
