import numpy as np
import pytest

import parallel_dyn as pd

# Task-space boxes (centre, half-width) that lie inside each robot's reachable workspace, in the
# robot's task coordinates (m, rad).
WORKSPACE = {
    "gough_stewart": ([-1.5, 0.0, 1.0, 0.0, 0.0, 0.0], [0.25, 0.25, 0.2, 0.25, 0.25, 0.4]),
    "veloce": ([0.0, 0.0, -0.5, 0.0], [0.15, 0.15, 0.08, 1.5]),
    "veloce_simplified": ([0.0, 0.0, -0.5, 0.0], [0.15, 0.15, 0.08, 1.5]),
    "delta": ([0.0, 0.0, -0.6], [0.15, 0.15, 0.08]),
    "fourbar": ([1.95], [0.35]),
}


def random_poses(name, n, seed=0):
    c, h = (np.asarray(v, float) for v in WORKSPACE[name])
    rng = np.random.default_rng(seed)
    return c + h * rng.uniform(-1, 1, (n, len(c)))


@pytest.fixture(scope="session", autouse=True)
def native_plant_step():
    """Compile the C++ plant step once, before the first simulation needs it (about a minute on a
    fresh machine; tests/test_native.py fails, with the reason, if it cannot be built)."""
    from parallel_dyn import native
    native.available()


@pytest.fixture(scope="session")
def robots():
    return {n: pd.load(n) for n in pd.robots()}
