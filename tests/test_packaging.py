"""The binary wheel: `pip wheel .` compiles the C++ part (CMake, scikit-build-core) and ships it with the
robots; installed (not editable) in a fresh venv, with no compiler on the PATH, and run from an unrelated
folder, its compiled modules load, it lists the robots and reproduces a short Veloce run from its
packaged data. Slow (the wheel's build compiles every module again, a few minutes on 2 cores): CI's
install already builds them once."""
import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _run(cmd, cwd, env=None, timeout=900):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}:\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"
    return r.stdout


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv bin folder, wheel path): the wheel built from this checkout, installed in a new venv."""
    tmp = tmp_path_factory.mktemp("wheel")
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", tmp / "dist", REPO], cwd=tmp, timeout=1800)
    wheel = next((tmp / "dist").glob("parallel_dyn-*.whl"))
    _run([sys.executable, "-m", "venv", "--without-pip", tmp / "venv"], cwd=tmp)
    python = tmp / "venv" / "bin" / "python"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], cwd=tmp).strip())
    # The dependencies (and pip) come from this test's environment: installing pin and the rest again takes
    # most of a minute, and the suite's own install already proves pyproject's list. They are appended
    # after the new venv's own site-packages, so the wheel's copy of parallel_dyn is found first.
    # Their .pth files are processed too (cmeel's puts Pinocchio's Python package on the path), except this
    # checkout's editable hook, which would import parallel_dyn from here instead of from the wheel.
    (site / "zz_test_dependencies.py").write_text(
        f"import os, site, sys\nd = {sysconfig.get_path('purelib')!r}\nsys.path.append(d)\n"
        "for f in sorted(os.listdir(d)):\n"
        "    if f.endswith('.pth') and 'parallel_dyn' not in f:\n"
        "        site.addpackage(d, f, set())\n")
    (site / "zz_test_dependencies.pth").write_text("import zz_test_dependencies\n")
    # run by the new venv's python, so the console script points at it; --ignore-installed leaves this
    # environment's editable install alone
    _run([python, "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed", "--prefix", tmp / "venv", wheel],
         cwd=tmp)
    return tmp / "venv" / "bin", wheel


def test_wheel_ships_models_urdf_and_results(installed):
    _, wheel = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    for f in ("parallel_dyn/models/veloce/veloce.urdf.xacro", "parallel_dyn/models/veloce/params.yaml",
              "parallel_dyn/models/veloce/robot.yaml", "parallel_dyn/models/common.xacro",
              "parallel_dyn/urdf/veloce_simplified.urdf", "parallel_dyn/results/extended-ctc/runs.csv",
              "parallel_dyn/native/closed_chain_plant.cpp", "parallel_dyn/native/law.hpp",
              "parallel_dyn/cases/gough_stewart/book_model.cpp", "parallel_dyn/cases/veloce/l1_study.py"):
        assert f in names, f


def test_wheel_holds_the_compiled_modules_and_their_records(installed):
    _, wheel = installed
    names = zipfile.ZipFile(wheel).namelist()
    for stem in ("parallel_dyn/native/_native", "parallel_dyn/native/_closed_chain",
                 "parallel_dyn/cases/gough_stewart/_gough_stewart", "parallel_dyn/cases/centaurob/_centaurob"):
        assert any(n.startswith(stem + ".cpython-") and n.endswith(".so") for n in names), stem
        assert stem + ".build.json" in names, stem
    assert "parallel_dyn/cmake/parallel_dynConfig.cmake" in names


def test_installed_wheel_runs_from_an_unrelated_folder(installed, tmp_path):
    bin_dir, _ = installed
    env = {k: v for k, v in os.environ.items() if not k.startswith("PARALLEL_DYN")}
    env.update(PYTHONNOUSERSITE="1", CXX="false", PATH=f"{bin_dir}:/usr/local/bin/none")  # no compiler to be found
    where = _run([bin_dir / "python", "-c", "import parallel_dyn, sys; print(parallel_dyn.__file__)"], tmp_path, env)
    assert str(REPO) not in where and "site-packages" in where  # the installed copy, not this checkout
    status = json.loads(_run([bin_dir / "parallel-dyn", "native", "--json"], tmp_path, env))
    assert all(r["loaded"] and "site-packages" in r["path"] for r in status), status  # the wheel's own modules
    rows = json.loads(_run([bin_dir / "parallel-dyn", "robots", "--json"], tmp_path, env))
    assert {r["name"] for r in rows} >= {"delta", "fourbar", "gough_stewart", "veloce", "veloce_simplified"}
    out = json.loads(_run([bin_dir / "parallel-dyn", "reproduce", "veloce-l1", "--duration", "0.2", "--out", "vl1",
                           "--json"], tmp_path, env))
    assert out["extended_l1"]["rmsj_deg"] < out["l1"]["rmsj_deg"]
    assert (tmp_path / "vl1" / "summary.json").is_file()


def test_a_users_package_builds_its_own_compiled_law_against_the_wheel(installed, tmp_path):
    """tests/data/ext_package: a package of its own with C++ (a Law subclass), its CMakeLists.txt using
    `find_package(parallel_dyn CONFIG)` and `parallel_dyn_add_extension`, built by its own scikit-build-core
    build against parallel_dyn's wheel (found through the `cmake.prefix` entry point), then installed: its
    module loads after the core's, its law is a core `Law`, and it computes what it says."""
    bin_dir, wheel = installed
    src = REPO / "tests" / "data" / "ext_package"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", tmp_path / "dist", "--find-links",
          wheel.parent, src], cwd=tmp_path, timeout=1800)
    ext = next((tmp_path / "dist").glob("pd_ext_example-*.whl"))
    _run([bin_dir / "python", "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed", "--prefix",
          bin_dir.parent, ext], cwd=tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PARALLEL_DYN")}
    code = ("import pd_ext_example\nfrom parallel_dyn import native\n"
            "law = pd_ext_example.gain_law(2.0, 3)\n"
            "assert isinstance(law, native.load().Law)\n"
            "print(law.step([0.0, 1.0, 2.0], [1.0, 1.0, 0.0]))\n")
    out = _run([bin_dir / "python", "-c", code], tmp_path, env)
    assert out.strip() == "[2.0, 0.0, -4.0]"
