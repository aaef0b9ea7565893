"""The results report: `parallel-dyn reproduce all --out DIR [--full]` runs every registered experiment
and writes DIR/index.html, per experiment the book's numbers next to ours, matplotlib figures and an
embedded meshcat animation. Each experiment owns DIR/<name>/ (figures, logs, CSVs, viewer pages); every
link in index.html is relative, so DIR can be moved or zipped. DIR/report.json holds the same numbers.

Adding an experiment: declare it in its robot's robot.yaml (`experiments: {my-study: {module: ...,
title: ...}}`, see `registry`) and give that module

    def section(ctx: Context) -> Section:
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

from . import registry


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

    full: book-sized studies (whole trajectories, all plant draws) instead of the fast default.
    experiments: names to run (see `registry.experiments()`). durations: {name: simulated duration [s]}
    overrides. progress: tqdm bars on stderr. Returns the path of index.html.
    """
    from . import __version__

    chosen = (list(registry.experiments().values()) if experiments is None
              else [registry.experiment(n) for n in experiments])
    durations = {registry.normalize_name(k): v for k, v in (durations or {}).items()}
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    cb, close_bars = _progress_factory(progress)
    outer = None
    if progress:
        from tqdm import tqdm
        outer = tqdm(total=len(chosen), desc="reproduce all", unit="experiment", file=sys.stderr)
    sections, report, t_all = [], {}, time.perf_counter()
    try:
        for e in chosen:
            n = e.name
            if outer is not None:
                outer.set_postfix_str(n)
            ctx = Context(root, root / n, full, durations.get(n), cb)
            ctx.out_dir.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            s = e.load().section(ctx)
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
