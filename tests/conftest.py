import os

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import registry

# Task-space boxes (centre, half-width) inside each robot's reachable workspace, in its task
# coordinates (m, rad): the registry's `workspace` of every robot that declares one.
WORKSPACE = {e.name: e.workspace for e in registry.entries() if e.workspace is not None}
# Variants that only change the numbers of another robot's params.yaml (a design adopted by `optimize`):
# the same mechanism, so the costly every-robot checks run on the robot they vary (the variant itself:
# test_mobility, the closed forms, tests/test_design.py)
PARAMS_VARIANTS = {e.name for e in registry.entries() if e.params_overrides and e.base in WORKSPACE}
CHECKED = sorted(set(WORKSPACE) - PARAMS_VARIANTS)  # the robots of the every-robot checks


def random_poses(name, n, seed=0):
    c, h = (np.asarray(v, float) for v in WORKSPACE[name])
    rng = np.random.default_rng(seed)
    return c + h * rng.uniform(-1, 1, (n, len(c)))


_PHASED = []


def phased_fourbar():
    """The four-bar with two phases: its loop closed (the default) and open (built once per process)."""
    if not _PHASED:
        import tempfile
        from pathlib import Path
        text = (registry.urdf_dir() / "fourbar.urdf").read_text().replace(
            "</robot>", '<phase name="closed" closures="loop" default="true"/><phase name="open" closures=""/></robot>')
        path = Path(tempfile.mkdtemp()) / "fourbar_phases.urdf"
        path.write_text(text)
        _PHASED.append(pd.load_urdf(path))
    return _PHASED[0]


@pytest.fixture(scope="session")
def phased():
    return phased_fourbar()


@pytest.fixture(scope="session", autouse=True)
def native_modules():
    """The compiled modules (built at `pip install`) loaded once per test process, every case package's
    registered first (tests/test_native.py fails, with the reason, if one is unavailable)."""
    from parallel_dyn import native
    registry.import_cases()  # they register their extensions
    native.load_all(verbose=True)


@pytest.fixture(scope="session")
def robots():
    return {n: pd.load(n) for n in pd.robots()}


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", default=False,
                     help="also run the tests marked slow (a whole CENTAUROB walk replayed in MuJoCo, ...)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a test of more than about 20 s, run only with --slow")
    if os.environ.get("MUTANT_UNDER_TEST"):  # under mutmut: Python's own tracebacks. pytest's long ones parse the
        config.option.tbstyle = "native"  # whole mutated module (~20,000 lines) per frame: 7 s of CPU, a "timeout"


def pytest_collection_modifyitems(config, items):
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
