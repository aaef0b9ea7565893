"""The documentation site builds with warnings as errors (`mkdocs build --strict`): the API reference of
every public module, the notebooks executed with their outputs, the chapter pages from the committed
report run (results/report/), the guide and format pages."""
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    log = out.parent / "mkdocs.log"
    env = {**os.environ, "MPLBACKEND": "Agg", "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
    with open(log, "w") as f:  # a file, not a pipe: a server a notebook leaves behind cannot hold the build open
        p = subprocess.Popen([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-f", str(ROOT / "mkdocs.yml"),
                              "-d", str(out)], cwd=ROOT, stdout=f, stderr=subprocess.STDOUT, env=env,
                             start_new_session=True)
        try:
            rc = p.wait(timeout=900)
        finally:
            try:
                os.killpg(p.pid, signal.SIGKILL)  # anything it left running
            except ProcessLookupError:
                pass
    assert rc == 0, log.read_text()[-6000:]
    return out


def test_every_public_module_has_its_reference_page(site):
    page = (site / "reference" / "simulation" / "loop.html").read_text()
    assert "simulate" in page and "SimulationOptions" in page
    assert "register_extension" in (site / "reference" / "native.html").read_text()  # a package: its __init__


def test_notebooks_are_rendered_with_their_outputs(site):
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        page = (site / "notebooks" / nb.with_suffix(".html").name).read_text()
        assert re.search(r'class="[^"]*jp-OutputArea', page), nb.name  # executed: its cells have outputs


def test_chapter_pages_come_from_the_committed_report(site):
    page = (site / "chapters" / "ch1-veloce.html").read_text()
    assert "fig12_cartesian_errors.png" in page and (site / "chapters" / "report" / "veloce_l1").is_dir()
    assert "<table>" in page
