"""Description format: parsing, bad input, staleness of the committed URDFs, loading in other tools."""
import re

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import parallel_dyn as pd
from parallel_dyn import registry
from parallel_dyn.registry import urdf_dir

FOURBAR = (urdf_dir() / "fourbar.urdf").read_text()


def test_every_model_has_a_committed_up_to_date_urdf():
    # variants included; a robot composed from an installed package (robot.yaml `packages`) is built at load
    assert registry.model_names() == [e.name for e in registry.entries() if e.shipped and not e.packages]
    for name in registry.model_names():
        path = urdf_dir() / f"{name}.urdf"
        assert path.is_file(), f"{path} missing: run `parallel-dyn build-urdf --all`"
        assert path.read_text() == registry.build(name), \
            f"{path} is stale: run `parallel-dyn build-urdf {name}` and commit"


def test_generated_urdf_has_no_machine_paths():
    for path in urdf_dir().glob("*.urdf"):
        text = path.read_text()
        assert "/work/" not in text and "/home/" not in text and "/tmp/" not in text, path


@pytest.mark.parametrize("name", pd.robots())
def test_urdf_loads_unchanged_in_pinocchio_and_yourdfpy(name, tmp_path):
    path = registry.get(name).urdf
    if path is None:  # composed from an installed package at load time: its xacro's output
        path = tmp_path / f"{name}.urdf"
        path.write_text(registry.build(name))
    robot = pd.load(name)
    model = pin.buildModelFromUrdf(str(path), mimic=robot.mimic_honoured)  # an honoured <mimic>: no coordinate
    assert model.nq == robot.nq and model.nv == robot.nv
    u = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    assert u.validate()
    assert {j.name for j in u.robot.joints} >= set(robot.actuated_joints)


@pytest.mark.parametrize("name", pd.robots())
def test_loaded_robot_has_what_the_description_says(name):
    r = pd.load(name)
    assert r.n_act == len(r.idx_va) == len(r.idx_qa) > 0
    assert len(r.closures) > 0 and r.nc == sum(c.rows.stop - c.rows.start for c in r.closures)
    assert r.visual_model.ngeoms > 0
    assert r.model.frames[r.task_frame_id].name == r.task.link
    assert set(r.idx_va).isdisjoint(r.idx_vp) and len(r.idx_va) + len(r.idx_vp) == r.nv


def test_names_with_hyphens_and_unknown_names():
    assert pd.load("gough-stewart").name == pd.load("gough_stewart").name
    with pytest.raises(pd.UnknownNameError, match="unknown robot 'nope'.*available"):
        pd.load("nope")


def _mutate(pattern, repl, text=FOURBAR):
    new = re.sub(pattern, repl, text, count=1, flags=re.S)
    assert new != text, pattern
    return new


@pytest.mark.parametrize("pattern,repl,msg", [
    (r"<robot", "<robt", "not well-formed"),
    (r'(<loop_closure[^>]*type=")spherical', r"\1ball", "type 'ball' is not one of"),
    (r'(<loop_closure.*?<link1 link=")[a-z_]+', r"\1nolink", "link1>: unknown link 'nolink'"),
    (r"<link2[^>]*/>", "", "missing <link2>"),
    (r'(<link1[^>]*xyz=")[^"]*', r"\g<1>1 2", "expected 3 finite numbers"),
    (r'(<transmission.*?<joint name=")[a-z_]+', r"\1ghost", "unknown joint 'ghost'"),
    (r"<task[^>]*>.*?</task>|<task[^>]*/>", "", "no <task> element"),
    (r'(<task[^>]*link=")[a-z_]+', r"\1nolink", "unknown link"),
    (r'(<joint_coordinate[^>]*scale=")[^"]*', r"\1nan", "finite"),
])
def test_malformed_description_names_file_and_element(tmp_path, pattern, repl, msg):
    path = tmp_path / "bad.urdf"
    path.write_text(_mutate(pattern, repl))
    with pytest.raises(pd.DescriptionError) as e:
        pd.load_urdf(path)
    assert msg in str(e.value) and str(path) in str(e.value)


def test_closure_on_a_single_body_is_rejected(tmp_path):
    bad = _mutate(r'(<link2 link=")[a-z_]+', r"\1coupler")
    (tmp_path / "b.urdf").write_text(bad)
    with pytest.raises(pd.DescriptionError, match="same rigid body"):
        pd.load_urdf(tmp_path / "b.urdf")


def test_missing_file():
    with pytest.raises(pd.DescriptionError, match="no such file"):
        pd.load_urdf("/nonexistent/robot.urdf")


def test_params_have_units_and_sources():
    for name in registry.model_names():
        for key, e in pd.load_params(name, with_meta=True).items():
            assert e.get("source"), f"{name}.{key} has no source"
    p = pd.load_params("veloce")
    assert p["L"] == pytest.approx(0.2) and p["l"] == pytest.approx(0.53)


def test_analytic_defaults_agree_with_the_parameter_files():
    """The book's closed forms and the URDF models read the same numbers."""
    from parallel_dyn.cases.gough_stewart import analytic as gs
    from parallel_dyn.cases.veloce import analytic as ve
    p = pd.load_params("veloce")
    for k in ("L", "l", "r_b", "r_p", "m_a", "m_f", "m_p", "g", "m_plate_upper", "m_plate_lower", "rotor_inertia"):
        assert ve.DEFAULT[k] == p[k], k
    assert ve.DEFAULT["lead"] == p["plate_lead"]
    g = pd.load_params("gough_stewart")
    np.testing.assert_array_equal(gs.TABLE1["a"], g["a"])
    np.testing.assert_array_equal(gs.TABLE1["d"], g["d"])
    for k_book, k_file in (("m_p", "m_p"), ("m_1", "m_i1"), ("m_2", "m_i2"), ("l_c1", "l_ci1"), ("l_c2", "l_ci2")):
        assert gs.TABLE1[k_book] == g[k_file], k_book
    for k_book, k_file in (("I_p", "I_p"), ("I_1", "I_i1"), ("I_2", "I_i2")):
        np.testing.assert_array_equal(gs.TABLE1[k_book] * np.eye(3), g[k_file])


def test_a_parameter_file_is_read_again_when_it_changes(tmp_path):
    """params are parsed once per process (a study loads its robot every run), yet an edit is seen, and
    a caller's change to what it got does not leak into the next read."""
    import os

    from parallel_dyn.params import read_params
    f = tmp_path / "params.yaml"
    f.write_text("m: {value: 1.5, unit: kg, source: test}\nr: {value: [1, 2], unit: m, source: test}\n")
    a = read_params(f, with_meta=True)
    a["m"]["value"] = 99.0
    assert read_params(f) == {"m": 1.5, "r": pytest.approx([1.0, 2.0])}
    st = f.stat()
    f.write_text("m: {value: 2.5, unit: kg, source: test}\nr: {value: [1, 2], unit: m, source: test}\n")
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))  # the same size and time stamp: still a different file
    assert read_params(f)["m"] == 2.5
