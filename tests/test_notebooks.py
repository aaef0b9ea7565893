"""Every notebook's code cells run top to bottom (executed without Jupyter, Agg backend), in a temporary
working directory (files the notebooks write with `tempfile` land there too)."""
import json
import tempfile
from pathlib import Path

import matplotlib
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
# notebooks whose run is beyond the default run's budget: with --slow
SLOW = {"10_identification.ipynb": "five closed-loop runs of the 6-UPS platform under computed torque, ~10 s"}


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW else p for p in NOTEBOOKS],
                         ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    ns = {"__name__": "__main__"}
    try:
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "code":
                assert not cell.get("outputs"), f"{path.name}: commit notebooks without outputs"
                exec(compile("".join(cell["source"]), f"{path.name}", "exec"), ns)
    finally:
        plt.close("all")
        for v in ns.values():  # a viewer left open stops its meshcat server
            if type(v).__name__ == "Viewer" and hasattr(v, "close"):
                v.close()


def test_notebooks_exist():
    names = [p.name[:2] for p in NOTEBOOKS]
    assert names[:4] == ["01", "02", "03", "04"]
    assert set(SLOW) <= {p.name for p in NOTEBOOKS}
    for name in SLOW:  # committed without outputs (test_notebook_runs checks the others' in the default run)
        cells = json.loads((NOTEBOOKS[0].parent / name).read_text())["cells"]
        assert not any(c.get("outputs") for c in cells if c["cell_type"] == "code"), name
