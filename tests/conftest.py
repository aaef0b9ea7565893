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


def arm_urdf(extra=""):
    """A two-link arm's URDF text (revolutes j1, j2 about y, links base-a-b, 0.3 m apart) with `extra` inside
    <robot>."""
    lim = '<limit effort="1" velocity="1" lower="-3" upper="3"/>'
    inertial = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>'
    return ('<robot name="arm">' + "".join(f'<link name="{n}">{inertial}</link>' for n in ("base", "a", "b"))
            + f'<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>{lim}</joint>'
            + f'<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/>'
              f'<axis xyz="0 1 0"/>{lim}</joint>{extra}</robot>')


def fd_closure_jacobian(r, q, h=1e-7):
    """dr/dv of the closure residual at q by central differences along Pinocchio's integrate."""
    from pinocchio import integrate
    from parallel_dyn import closure
    rd = r.create_data()
    e = np.eye(r.nv)
    return np.column_stack([(closure.residual(r, rd, integrate(r.model, q, h * e[i]))
                             - closure.residual(r, rd, integrate(r.model, q, -h * e[i]))) / (2 * h)
                            for i in range(r.nv)])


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


def fourbar_variant(name, *edits):
    """The four-bar's URDF with each (old, new) text edit made (each old must be there), as robot `name`."""
    from parallel_dyn.robot import robot_from_text
    text = (registry.urdf_dir() / "fourbar.urdf").read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return robot_from_text(text.replace('name="fourbar"', f'name="{name}"', 1), name)


def belt_fourbar():
    """The four-bar driven by a tendon over the crank (coefficient 1) and the coupler joint (0.5)."""
    text = (registry.urdf_dir() / "fourbar.urdf").read_text()
    a, b = text.index("<transmission"), text.index("</transmission>") + len("</transmission>")
    return fourbar_variant("belt", (text[a:b], '<tendon_transmission name="belt"><joint name="crank_joint" '
                                               'coefficient="1"/><joint name="coupler_joint" coefficient="0.5"/>'
                                               '</tendon_transmission>'))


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


def pytest_collection_modifyitems(config, items):
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
