"""Copy a report run's numbers, sections and figures into results/report/, which the documentation's
chapter pages are generated from (docs/gen_pages.py): report.json, and per experiment section.html and
its PNG figures (not its logs, CSVs or animations).

    parallel-dyn reproduce all --out out/report && python tools/snapshot_report.py out/report
"""
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def snapshot(run: Path, dest: Path = ROOT / "results" / "report") -> None:
    report = json.loads((run / "report.json").read_text())
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    shutil.copy(run / "report.json", dest / "report.json")
    for name in report["experiments"]:
        (dest / name).mkdir()
        shutil.copy(run / name / "section.html", dest / name / "section.html")
        for png in (run / name).glob("*.png"):
            shutil.copy(png, dest / name / png.name)


if __name__ == "__main__":
    if len(sys.argv) != 2 or not (Path(sys.argv[1]) / "report.json").is_file():
        sys.exit("usage: python tools/snapshot_report.py REPORT_DIR (a `reproduce all --out` folder)")
    snapshot(Path(sys.argv[1]))
