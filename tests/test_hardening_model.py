"""Model loading hardened (issue 11): gravity from the robot's params (one source), the URDF depth check,
and a compiled module verified before it is imported."""
import shutil

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, registry
from parallel_dyn.description import MAX_TREE_DEPTH, tree_depth
from parallel_dyn.errors import DescriptionError

from reference import tsai_lagrangian as tsai


# --- gravity ----------------------------------------------------------------------------------------------
def test_gough_stewart_static_forces_are_the_closed_form_under_standard_gravity():
    """Static leg forces against the book's Lagrangian (tests/reference, its own g = 9.81 m/s^2 down): a
    flipped or changed `g` in models/gough_stewart/params.yaml changes the model's and fails here."""
    robot = pd.load("gough_stewart")
    assert robot.gravity == pd.load_params("gough_stewart")["g"]
    rd = robot.create_data()
    for x in ([-1.5, 0.0, 1.0, 0.0, 0.0, 0.0], [-1.4, 0.1, 1.1, 0.05, -0.1, 0.2]):
        tau = D.inverse_dynamics_task(robot, rd, x, np.zeros(6), np.zeros(6)).tau_a
        np.testing.assert_allclose(tau, tsai.actuator_forces(np.array(x), np.zeros(6), np.zeros(6)), rtol=1e-9)
    assert tau.mean() > 0  # legs push the platform up


def _fourbar_with_params(tmp_path, name, edit):
    folder = tmp_path / "robots" / name
    shutil.copytree(registry.models_dir() / "fourbar", folder)
    shutil.copy(registry.models_dir() / "common.xacro", tmp_path / "robots" / "common.xacro")
    (folder / "fourbar.urdf.xacro").rename(folder / f"{name}.urdf.xacro")
    p = folder / "params.yaml"
    text = p.read_text()
    assert "\ng: {value: 9.81," in text
    p.write_text(edit(text))
    return folder


@pytest.fixture
def scratch_registry(monkeypatch):
    registry.names()
    monkeypatch.setattr(registry._REGISTRY, "entries", dict(registry._REGISTRY.entries))


def test_gravity_is_read_from_params_and_kept_by_copies(tmp_path, scratch_registry):
    """A four-bar on the Moon: its static torque is the Earth one times 1.62 / 9.81, the same for a copy
    of the robot (perturbed plants are copies)."""
    pd.register(_fourbar_with_params(tmp_path, "moonbar", lambda t: t.replace("\ng: {value: 9.81,", "\ng: {value: 1.62,")))
    earth, moon = pd.load("fourbar"), pd.load("moonbar")
    assert moon.gravity == 1.62 and moon.copy().gravity == 1.62
    np.testing.assert_array_equal(moon.model.gravity.linear, [0.0, 0.0, -1.62])
    q = closure.solve_closure(earth, earth.create_data(), earth.q_home)
    g_earth = D.actuated_model(earth, earth.create_data(), q, va=[0.0]).g
    assert np.abs(g_earth).max() > 0.1
    for r in (moon, moon.copy()):
        np.testing.assert_allclose(D.actuated_model(r, r.create_data(), q, va=[0.0]).g, g_earth * 1.62 / 9.81, rtol=1e-12)


@pytest.mark.parametrize("value", ["-9.81", ".nan", "heavy"])
def test_a_gravity_that_is_not_a_magnitude_is_refused(tmp_path, scratch_registry, value):
    pd.register(_fourbar_with_params(tmp_path, "upbar", lambda t: t.replace("\ng: {value: 9.81,", f"\ng: {{value: {value},")))
    with pytest.raises(DescriptionError, match=r"upbar/params.yaml: (g must be a finite magnitude >= 0 \[m/s\^2\] "
                                               r"\(gravity acts along -z\)|entry 'g': value)"):
        pd.load("upbar")


# --- URDF depth ---------------------------------------------------------------------------------------------
def test_tree_depth_counts_joints_from_the_root():
    from lxml import etree
    root = etree.fromstring((registry.urdf_dir() / "fourbar.urdf").read_bytes())
    assert tree_depth(root) == (2, "coupler")  # base -> crank -> coupler
    chain = "".join(f'<link name="l{i}"/>' for i in range(MAX_TREE_DEPTH + 2)) + "".join(
        f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
        for i in range(MAX_TREE_DEPTH + 1))
    assert tree_depth(etree.fromstring(f"<robot>{chain}</robot>")) == (MAX_TREE_DEPTH + 1, f"l{MAX_TREE_DEPTH + 1}")


