"""Pages generated at `mkdocs build` (mkdocs-gen-files): the API reference (one page per public module, from
the docstrings and signatures), the notebooks (copied from notebooks/, executed by mkdocs-jupyter), the
front page (README.md), and one page per book chapter from the committed report run in results/report/
(report.json's numbers and each experiment's section: tables and figures as the report shows them)."""
from __future__ import annotations

import html
import json
import re
from pathlib import Path

import mkdocs_gen_files
import yaml

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "parallel_dyn"
REPORT = ROOT / "results" / "report"
SKIP = {"__main__"}  # modules that are not API


def public_modules():
    """parallel_dyn's modules and packages, dotted, without private ones (a part starting with '_')."""
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or parts[-1] in SKIP:
            continue
        yield ".".join(parts)


def api_reference():
    nav = mkdocs_gen_files.Nav()
    for mod in public_modules():
        doc = Path("reference", *mod.split(".")[1:] or ["parallel_dyn"]).with_suffix(".md")
        nav[mod.split(".")[1:] or ["parallel_dyn"]] = doc.relative_to("reference").as_posix()
        with mkdocs_gen_files.open(doc, "w") as f:
            f.write(f"# `{mod}`\n\n::: {mod}\n")
    with mkdocs_gen_files.open("reference/SUMMARY.md", "w") as f:
        f.writelines(nav.build_literate_nav())


def notebooks():
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        with mkdocs_gen_files.open(f"notebooks/{nb.name}", "w") as f:
            f.write(nb.read_text())


def front_page():
    """README.md as the site's front page (its links into docs/ made relative to the site), the changelog,
    and the committed figures the pages show (results/**/*.png under results/ on the site)."""
    text = (ROOT / "README.md").read_text().replace("](docs/", "](").replace("](CHANGELOG.md)", "](changelog.md)")
    with mkdocs_gen_files.open("index.md", "w") as f:
        f.write(text)
    with mkdocs_gen_files.open("changelog.md", "w") as f:
        f.write((ROOT / "CHANGELOG.md").read_text())
    for png in sorted((ROOT / "results").rglob("*.png")):
        with mkdocs_gen_files.open(png.relative_to(ROOT).as_posix(), "wb") as f:
            f.write(png.read_bytes())


_VIEWER = re.compile(r'<figure class="viewer">.*?</figure>\n?', re.S)  # live animations: the report's, not the site's


def chapters():
    report = json.loads((REPORT / "report.json").read_text())
    for chapter in yaml.safe_load((ROOT / "docs" / "chapters.yaml").read_text()):
        out = [f"# {chapter['title']}\n",
               f"Generated from the report of `parallel-dyn reproduce all` ({report['mode']}, parallel_dyn "
               f"{report['version']}; `results/report/`): each experiment's section as the report shows it. "
               f"`reproduce all --full` gives the book-sized runs.\n"]
        for name in chapter["experiments"]:
            numbers = report["experiments"][name]  # a KeyError names an experiment the report lacks
            section = (REPORT / name / "section.html").read_text()
            for png in sorted((REPORT / name).glob("*.png")):
                with mkdocs_gen_files.open(f"chapters/report/{name}/{png.name}", "wb") as f:
                    f.write(png.read_bytes())
            section = _VIEWER.sub("", section)
            # the figures, copied beside the page; links to the report's other files (logs, CSVs) keep their text
            section = re.sub(r'(src|href)="(?!https?:|#)([^"]+\.png)"', lambda m: f'{m[1]}="report/{m[2]}"', section)
            section = re.sub(r'<a href="(?!https?:|#|report/)[^"]*">(.*?)</a>', r"\1", section, flags=re.S)
            out.append(f"## {html.escape(numbers['title'])}\n\n<div class=\"report-section\" markdown=\"0\">\n"
                       f"{section}\n</div>\n\n*Computed in {numbers['seconds']:.1f} s.*\n")
        with mkdocs_gen_files.open(f"chapters/{chapter['page']}.md", "w") as f:
            f.write("\n".join(out))


api_reference()
notebooks()
front_page()
chapters()
