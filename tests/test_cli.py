"""The command line: outputs, CSV format, and clear one-line errors with exit code 2; the conventions of
every command (--out, --json, progress on stderr, --version)."""
import csv
import io
import json
import re
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from parallel_dyn import native, progress, registry, report
from parallel_dyn.cli import all_parser, experiment_parser, main
from parallel_dyn.version import __version__

from reference import tsai_lagrangian as tsai


def test_robots_lists_dof_and_actuators(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split()[1:3] for line in out.splitlines()[1:]}
    assert rows["gough_stewart"] == ["6", "6"] and rows["veloce"] == ["4", "4"] and rows["fourbar"] == ["1", "1"]


@pytest.mark.parametrize("traj", ["tsai-constant-orientation", "tsai_constant_position"])
def test_inverse_dynamics_csv(tmp_path, traj, capsys):
    f, png = tmp_path / "f.csv", tmp_path / "f.png"
    assert main(["inverse-dynamics", "gough-stewart", "--trajectory", traj, "--samples", "7",
                 "--csv", str(f), "--plot", str(png)]) == 0
    rows = list(csv.reader(f.open()))
    assert rows[0] == ["t"] + [f"leg{i}_l" for i in range(1, 7)]
    data = np.array(rows[1:], float)
    assert data.shape == (7, 7)
    np.testing.assert_allclose(data[:, 0], np.linspace(0, 2 * np.pi / 3, 7), rtol=0, atol=1e-15)
    for t, *tau in data:  # same forces as the book's model, in legs 1..6 order
        np.testing.assert_allclose(tau, tsai.actuator_forces(*tsai.trajectory(traj.replace("_", "-"), t)), rtol=1e-6)
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("argv,msg", [
    (["inverse-dynamics", "nobot", "--trajectory", "x", "--csv", "f.csv"], "unknown robot 'nobot'"),
    (["inverse-dynamics", "gough_stewart", "--trajectory", "nope", "--csv", "f.csv"], "unknown trajectory 'nope'"),
    (["inverse-dynamics", "gough_stewart", "--trajectory", "tsai-constant-position", "--samples", "1",
      "--csv", "f.csv"], "at least 2 samples"),
    (["build-urdf", "nobot"], "unknown robot 'nobot'"),
    (["build-urdf"], "give a robot NAME or --all"),
])
def test_bad_input_gives_one_line_and_exit_2(tmp_path, monkeypatch, capsys, argv, msg):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "f.csv").exists()


def test_native_status_and_bench_run(capsys):
    """`native` reports each compiled module (the core's and the registered robots' case packages'), and
    exits 1 naming the reason when one is unavailable; `bench --json` on one robot gives the table's
    quantities, timed on the compiled loop and the Python one (the numbers are measured, not checked)."""
    import pinocchio as pin
    assert main(["native"]) == 0
    out = capsys.readouterr().out
    for m in ("parallel_dyn.native._native", "parallel_dyn.native._closed_chain",
              "parallel_dyn.cases.gough_stewart._gough_stewart"):  # a case's extension too
        assert f"{m}: loads (compiled against Pinocchio {pin.__version__}): " in out, out
    ext = native.register_extension("parallel_dyn.native._nowhere_cli")
    try:
        assert main(["native", "--json"]) == 1
        rows = {r["module"]: r for r in json.loads(capsys.readouterr().out)}
        assert rows[ext.module]["loaded"] is False and "is not installed" in rows[ext.module]["reason"]
        assert rows["parallel_dyn.native._native"]["loaded"] is True
    finally:
        native._EXTENSIONS.pop(ext.module, None)
    assert main(["bench", "--robot", "fourbar", "--no-mujoco", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["robots"][0]
    assert row["robot"] == "fourbar" and row["engine"] == "native-loop"
    for k in ("constraintDynamics_us", "bare_cpp_us", "full_step_us", "full_step_us_python", "ratio", "ratio_cpp"):
        assert row[k] > 0, k


def test_bench_takes_a_robot_file(tmp_path, capsys):
    """`bench --urdf FILE` benches a robot file (here the four-bar's built URDF under another name): its row
    is named after the file, runs on the generic plant (no specialised family fits a four-bar) and has the
    generic plant's step; a registered robot beside it keeps its registered benchmarks."""
    f = tmp_path / "my_linkage.urdf"
    f.write_text((registry.urdf_dir() / "fourbar.urdf").read_text())
    assert main(["bench", "--urdf", str(f), "--no-mujoco", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["robots"][0]
    assert row["robot"] == "my_linkage" and not row["registered"]
    assert row["family"] == "generic" and row["generic_cpp_us"] > 0 and row["family_speedup"] is None


# --- the conventions of every command: --out and --json, progress on stderr, --version ----------------------
EXPERIMENTS = list(registry.experiments())  # every registered one: reproduce, study and synthesize alike


@pytest.mark.parametrize("name", ["all", *EXPERIMENTS])
def test_every_experiment_takes_out_and_json(tmp_path, name):
    """`reproduce all` and each registered experiment's command line take --out DIR and --json (parsed
    from its parser, not run)."""
    p = all_parser() if name == "all" else experiment_parser(registry.experiment(name))[1]
    args = p.parse_args(["--out", str(tmp_path / "o"), "--json"])
    assert args.out == str(tmp_path / "o") and args.json is True


def test_json_of_report_sections_is_one_document(tmp_path, monkeypatch, capsys):
    """`reproduce all --json` and `reproduce NAME --json` of an experiment without a command line of its own
    print report.json's numbers (strict JSON: NaN is null) and the paths; the messages stay on stderr."""
    asked = []

    def fake_reproduce_all(out, full=False, progress=True, experiments=None, durations=None):
        asked.append(experiments)
        root = Path(out)
        root.mkdir(parents=True, exist_ok=True)
        (root / "report.json").write_text(json.dumps({"version": __version__, "mode": "fast default", "seconds": 1.0,
                                                      "experiments": {"gough_stewart_id": {"x": float("nan")}}}))
        print("parallel_dyn.native: a message", file=sys.stderr)
        return root / "index.html"
    monkeypatch.setattr(report, "reproduce_all", fake_reproduce_all)
    for argv in (["reproduce", "all"], ["reproduce", "gough-stewart-id"]):
        assert main([*argv, "--out", str(tmp_path), "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["index"] == str(tmp_path / "index.html") and doc["report_json"] == str(tmp_path / "report.json")
        assert doc["version"] == __version__ and doc["experiments"] == {"gough_stewart_id": {"x": None}}
    assert asked == [None, ["gough_stewart_id"]]


def test_centaurob_stairs_writes_its_summary_under_out(tmp_path, monkeypatch, capsys):
    walk_experiment = registry.experiment("centaurob-stairs").load()
    s = {"completed": True, "steps": 4, "min_margin_m": 0.05, "max_strut_force_N": 10.0, "refused": None,
         "strut_length_range_m": [0.3, 0.4], "max_tracking_error_mm": float("nan")}
    monkeypatch.setattr(walk_experiment, "run", lambda cycles, progress=None, mujoco=True: {"flat": (s, None, None)})
    assert main(["reproduce", "centaurob-stairs", "--cycles", "1", "--out", str(tmp_path / "c"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["terrains"]["flat"]["max_tracking_error_mm"] is None
    assert json.loads((tmp_path / "c" / "summary.json").read_text()) == doc


def test_progress_off_a_terminal_is_plain_lines(monkeypatch):
    """Not on a terminal, a bar writes whole lines (no carriage return, no escape code) each time it has moved
    a tenth of its total or PLAIN_EVERY_S seconds have passed, and its last line says 100 %; on a terminal it
    is tqdm's."""
    clock = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = progress.bar(7000, "runs", "run", stream=out)
    for _ in range(7000):
        clock[0] += 1 / 64  # 109 s in all (exact binary steps): a tenth takes 10.9 s, so a line every 10 s
        bar.update(1)
    bar.close()
    text = out.getvalue()
    assert "\r" not in text and "\x1b" not in text
    lines = text.splitlines()
    assert lines[0] == "runs: 640/7000 (9.1%) 00:10 elapsed" and lines[-1] == "runs: 7000/7000 (100.0%) 01:49 elapsed"
    assert len(lines) == 11 and all(re.fullmatch(r"runs: \d+/7000 \([\d.]+%\) \d\d:\d\d elapsed", li) for li in lines)

    out = io.StringIO()
    cb = progress.steps("pd", stream=out)  # a simulation's callback: every 1000 periods, then the last
    for k in [*range(0, 100_000, 1000), 100_000]:
        cb(k, 100_000)
    lines = out.getvalue().splitlines()
    assert len(lines) == 10 and lines[-1].startswith("pd: 100000/100000 (100.0%) ")

    class Terminal(io.StringIO):
        def isatty(self):
            return True
    tty = Terminal()
    cb = progress.steps("pd", stream=tty)
    cb(50, 100)
    cb.close()
    assert "\r" in tty.getvalue() and "50.0/100" in tty.getvalue()  # tqdm's bar


def test_version(capsys):
    """`parallel-dyn --version` prints the version of parallel_dyn/version.py, the one place it is written
    (pyproject.toml reads it: dynamic)."""
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out == f"parallel-dyn {__version__}\n"
    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    assert "version" not in pyproject["project"] and pyproject["project"]["dynamic"] == ["version"]
    assert pyproject["tool"]["scikit-build"]["metadata"]["version"] == {
        "provider": "scikit_build_core.metadata.regex", "input": "parallel_dyn/version.py"}
    from importlib.metadata import version
    assert version("parallel_dyn") == __version__  # what the build read there


def test_side_by_side_report_runs_the_longest_experiments_first(tmp_path, monkeypatch):
    """`reproduce all` side by side takes the experiments longest first, by the seconds of the last report of
    the same mode in its folder (else the committed default run's): an unknown one first, a report of the
    other mode ignored; an experiment's own timings do not hide the section's seconds."""
    from types import SimpleNamespace as NS
    monkeypatch.setattr(registry, "results_dir", lambda: tmp_path / "none")
    exps = [NS(name=n) for n in ("a", "b", "c", "d")]
    doc = {"mode": "fast default", "experiments": {"a": {"seconds": 1.0}, "b": {"seconds": 30.0},
                                                    "c": {"seconds": 5.0, "timings": {"total_s": 99.0}}}}
    (tmp_path / "report.json").write_text(json.dumps(doc))
    assert [e.name for e in report._longest_first(exps, tmp_path, full=False)] == ["d", "b", "c", "a"]
    assert [e.name for e in report._longest_first(exps, tmp_path, full=True)] == ["a", "b", "c", "d"]


def test_side_by_side_report_raises_a_failing_experiments_own_error_naming_it(tmp_path, monkeypatch):
    """An experiment that fails in its process stops `reproduce all`: its own error class and message, with a
    note naming the experiment; the other's result is not waited for."""
    from types import SimpleNamespace as NS

    def section(ctx):
        if ctx.out_dir.name == "bad":
            raise ValueError("leg 3 out of stroke")
        return report.Section("<p>ok</p>", {"x": 1})
    fake = {n: NS(name=n, title=n, load=lambda: NS(section=section)) for n in ("good", "bad")}
    monkeypatch.setattr(registry, "experiment", lambda n: fake[n])
    with pytest.raises(ValueError) as info:
        report.reproduce_all(tmp_path, experiments=["good", "bad"], progress=False, jobs=2)
    assert str(info.value) == "leg 3 out of stroke" and info.value.__notes__ == ["reproduce all: in experiment bad"]
    index = report.reproduce_all(tmp_path, experiments=["good"], progress=False, jobs=2)
    assert json.loads(index.with_name("report.json").read_text())["experiments"]["good"]["x"] == 1
