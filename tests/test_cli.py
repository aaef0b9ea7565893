"""The command line: outputs, CSV format, and clear one-line errors with exit code 2."""
import csv

import numpy as np
import pytest

from parallel_dyn.cli import main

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


def test_build_native_and_bench_run(capsys):
    """`build-native` reports the cached modules (the core's and the registered robots' case packages');
    `bench --json` on one robot gives the table's
    quantities, timed on the compiled loop and the Python one (the numbers are measured, not checked)."""
    import json
    assert main(["build-native"]) == 0
    out = capsys.readouterr().out
    assert "native module _native: " in out and "native module _gough_stewart: " in out  # a case's extension too
    assert main(["bench", "--robot", "fourbar", "--no-mujoco", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["robots"][0]
    assert row["robot"] == "fourbar" and row["engine"] == "native-loop"
    for k in ("constraintDynamics_us", "bare_cpp_us", "full_step_us", "full_step_us_python", "ratio", "ratio_cpp"):
        assert row[k] > 0, k


def test_bench_takes_a_robot_file(tmp_path, capsys):
    """`bench --urdf FILE` benches a robot file (here the four-bar's built URDF under another name): its row
    is named after the file, runs on the generic plant (no specialised family fits a four-bar) and has the
    generic plant's step; a registered robot beside it keeps its registered benchmarks."""
    import json
    from parallel_dyn import registry
    f = tmp_path / "my_linkage.urdf"
    f.write_text((registry.urdf_dir() / "fourbar.urdf").read_text())
    assert main(["bench", "--urdf", str(f), "--no-mujoco", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["robots"][0]
    assert row["robot"] == "my_linkage" and not row["registered"]
    assert row["family"] == "generic" and row["generic_cpp_us"] > 0 and row["family_speedup"] is None
