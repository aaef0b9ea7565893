"""The guide's Python examples (docs/guide/*.md, in the site's order of pages) run as written."""
import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def _pages():
    """The guide's pages in mkdocs.yml's order."""
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    flat = []

    def walk(items):
        for it in items:
            v = next(iter(it.values())) if isinstance(it, dict) else it
            if isinstance(v, list):
                walk(v)
            elif isinstance(v, str) and v.startswith("guide/"):
                flat.append(ROOT / "docs" / v)
    walk(nav)
    return flat


def test_guide_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples may write files
    pages = _pages()
    assert {p.name for p in pages} == {p.name for p in (ROOT / "docs" / "guide").glob("*.md")}  # each page in the nav
    ns, n = {}, 0
    for page in pages:
        for block in re.findall(r"```python\n(.*?)```", page.read_text(), re.S):
            exec(compile(block, str(page.relative_to(ROOT)), "exec"), ns)
            n += 1
    assert n >= 2
    assert ns["log"]["qa"].shape == (2000, 4)
