import contextlib

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import registry
from parallel_dyn.errors import NativeBuildError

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


@pytest.fixture(scope="session", autouse=True)
def native_plant_step():
    """Compile every C++ module once, before the first simulation needs it: the core module, the
    closed-chain plant's and the case packages' (one compiler per core, sources taken as they come), so
    that no test waits for a compile in its middle and no core idles while the other compiles
    (tests/test_native.py fails, with the reason, if they cannot be built)."""
    from parallel_dyn import native
    registry.import_cases()  # they register their extensions
    with contextlib.suppress(NativeBuildError, OSError):
        native.build_all(exts=(native.CLOSED_CHAIN, native.CORE, *(e for e in native.extensions()
                                                                    if e is not native.CLOSED_CHAIN)))
    native.available()


@pytest.fixture(scope="session")
def robots():
    return {n: pd.load(n) for n in pd.robots()}


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", default=False,
                     help="also run the tests marked slow (a whole CENTAUROB walk replayed in MuJoCo, ...)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a test of more than about 20 s, run only with --slow")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
