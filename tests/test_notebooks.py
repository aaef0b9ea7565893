"""Every notebook's code cells run top to bottom (executed without Jupyter, Agg backend), in a temporary
working directory (files the notebooks write with `tempfile` land there too). In the default run the
documentation build executes every notebook in a Jupyter kernel, failing on any error
(tests/test_docs.py): this in-process run, easier to debug, is with --slow."""
import json
import tempfile
from pathlib import Path

import matplotlib
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    ns = {"__name__": "__main__"}
    try:
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "code":
                exec(compile("".join(cell["source"]), f"{path.name}", "exec"), ns)
    finally:
        plt.close("all")
        for v in ns.values():  # a viewer left open stops its meshcat server
            if type(v).__name__ == "Viewer" and hasattr(v, "close"):
                v.close()


def test_notebooks_exist():
    names = [p.name[:2] for p in NOTEBOOKS]
    assert names[:4] == ["01", "02", "03", "04"]
    for path in NOTEBOOKS:  # committed without outputs (the docs build renders them with theirs)
        cells = json.loads(path.read_text())["cells"]
        assert not any(c.get("outputs") for c in cells if c["cell_type"] == "code"), f"{path.name}: commit it without outputs"
