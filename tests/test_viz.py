"""Meshcat viewer, `view` command and the HTML report (the Gough-Stewart section; Veloce very short)."""
import base64
import json
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import parallel_dyn as pd
from parallel_dyn import kinematics as K, registry, report, viz
from parallel_dyn.errors import InputError, UnknownNameError
from parallel_dyn.simulation import SimulationLog

from conftest import PARAMS_VARIANTS

_BESIDE = Path(__file__).resolve().parents[2] / "shared" / "peer-models"  # shared/ beside the checkout (CI's copy)
PEER = Path(os.environ.get("PARALLEL_DYN_PEER_MODELS", _BESIDE if _BESIDE.is_dir() else "/work/shared/peer-models"))
FIVEBAR_MESHES = PEER / "example-parallel-robots" / "5bar_linkage_iso3d" / "with_meshes.urdf"


def scene_commands(html):
    """The meshcat commands embedded in a static page (base64 msgpack blobs), decoded."""
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.fixture(scope="module")
def viewers():
    vs = {n: viz.Viewer(pd.load(n)) for n in pd.robots() if n not in PARAMS_VARIANTS}
    yield vs
    for v in vs.values():
        v.close()


def fake_log(robot, n=40, dt=0.01):
    """A short log: the home configuration with the first actuator moved by a small ramp."""
    rd = robot.create_data()
    q = viz.closed_configuration(robot, rd)
    qa0 = q[robot.idx_qa].copy()
    Q, X = [], []
    for k in range(n):
        qa = qa0.copy()
        qa[0] += 0.02 * k / n
        q = K.complete_configuration(robot, rd, qa, q_guess=q)
        Q.append(q)
        X.append(K.task_pose(robot, rd, q))
    X = np.array(X)
    return SimulationLog(np.arange(n) * dt, {"q": np.array(Q), "qa": np.array(Q)[:, robot.idx_qa], "x": X,
                                             "x_ref": X + 1e-3}, {"robot": robot.name})


@pytest.mark.parametrize("name", [n for n in pd.robots() if n not in PARAMS_VARIANTS])
def test_viewer_static_page_holds_every_geometry(viewers, name):
    v = viewers[name]
    html = v.static_html()
    assert html.lstrip().startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    assert "MeshCat.Viewer" in html
    paths = {c.get("path") for c in scene_commands(html)}
    assert len(v.geometries) >= v.robot.visual_model.ngeoms  # yourdfpy's scene: a multi-part file gives several
    for link, node, *_ in v.geometries:
        assert f"/meshcat/{viz.ROBOT_NODE}/{link}/{node}" in paths, node
    # the camera was placed, the scene shifted to the robot's bounding-box centre
    cam = [c for c in scene_commands(html) if c.get("path") == "/Cameras/default/rotated/<object>"
           and c.get("type") == "set_property"]
    assert cam and np.linalg.norm(cam[-1]["value"]) > 0
    lo, hi = v.bounding_box()
    assert np.all(hi > lo) and np.allclose(v.scene_offset, -(lo + hi) / 2)


def test_home_configuration_is_closed(viewers):
    from parallel_dyn import closure
    for name, v in viewers.items():
        assert np.linalg.norm(closure.residual(v.robot, v.robot.create_data(), v.q_home)) < 1e-9, name


def test_animate_log_and_array_at_30_fps(viewers):
    v = viewers["fourbar"]
    log = fake_log(v.robot)  # 0.39 s
    assert v.animate(log) == int(0.39 * 30) + 1
    assert v.animate(log, speed=0.25) == int(0.39 / 0.25 * 30) + 1
    anim = [c for c in scene_commands(v.static_html()) if c.get("type") == "set_animation"]
    assert len(anim) == 1
    tracks = {a["path"] for a in anim[0]["animations"]}
    assert {f"/meshcat/{viz.ROBOT_NODE}/{link}" for link, *_ in v.geometries} <= tracks
    keys = anim[0]["animations"][0]["clip"]["tracks"][0]["keys"]
    assert len(keys) == int(0.39 / 0.25 * 30) + 1
    # an array of configurations, and a log without full state (closure solved from qa)
    assert v.animate(log.signals["q"], log.t) == 12
    no_q = SimulationLog(log.t, {"qa": log.signals["qa"]}, {})
    assert v.animate(no_q) == 12
    with pytest.raises(InputError):
        v.animate(log.signals["q"])  # no times
    with pytest.raises(InputError):
        v.animate(log.signals["q"][:, :2], log.t)


def test_draw_paths(viewers):
    v = viewers["veloce"]
    log = fake_log(v.robot, n=10)
    assert v.draw_task_paths(log) == ["desired", "actual"]
    v.draw_path(np.array([[0, 0, -0.5], [0.1, 0, -0.5], [0.1, 0.1, -0.5]]), "extra", color=0x0000FF)
    objs = {c["path"]: c for c in scene_commands(v.static_html()) if c.get("type") == "set_object"}
    for name in ("desired", "actual", "extra"):
        o = objs[f"/meshcat/{viz.PATHS_NODE}/{name}"]["object"]
        assert o["object"]["type"] == "Line"
    with pytest.raises(InputError):
        v.draw_path(np.zeros((5, 2)))
    # a task without x, y, z (four-bar rocker angle): the actual path comes from the task frame along q
    fb = viewers["fourbar"]
    assert fb.draw_task_paths(fake_log(fb.robot, n=5)) == ["actual"]


def test_live_update_is_rate_limited(viewers):
    v = viewers["delta"]
    q = v.q_home
    v._last_update = -np.inf
    assert v.update(q) is True
    assert v.update(q, min_interval=3600.0) is False  # within the interval (1/30 s by default: a loaded
    # machine's display alone may take longer, so the test's interval is an hour)
    assert v.update(q, min_interval=0.0) is True
    hook = v.simulation_hook(every=2, chain=lambda q, v: {"a": 1})
    assert hook(q, None) == {"a": 1}
    with pytest.raises(InputError):
        v.display(np.full(v.robot.nq, np.nan))


def test_view_command_html_and_serve(tmp_path, monkeypatch, capsys):
    log = fake_log(pd.load("fourbar"))
    log.save(tmp_path / "fb.npz")
    assert viz.view_command("fourbar", log=tmp_path / "fb.npz", html=tmp_path / "fb.html") == 0
    html = (tmp_path / "fb.html").read_text()
    assert any(c.get("type") == "set_animation" for c in scene_commands(html))
    assert "wrote" in capsys.readouterr().out
    with pytest.raises(InputError, match="not 'delta'"):
        viz.view_command("delta", log=tmp_path / "fb.npz", html=tmp_path / "x.html")
    with pytest.raises(UnknownNameError):
        viz.view_command("nope", html=tmp_path / "x.html")

    def interrupt(_):
        raise KeyboardInterrupt
    monkeypatch.setattr(viz.time, "sleep", interrupt)
    assert viz.view_command("fourbar") == 0  # serves until Ctrl-C, then exits cleanly
    out = capsys.readouterr().out
    assert "http://127.0.0.1:" in out and "stopped" in out


def test_view_an_underactuated_import_with_its_simulation(tmp_path, capsys):
    """`view ROBOT.urdf --log RUN.npz --html` of the Robotiq 2F-85's import (3 DOF, one actuator on a tendon:
    no inverse model) with 30 ms of a PD run on it: a page drawing its pads where the assembled home puts
    them, and the run's animation."""
    from types import SimpleNamespace

    import pinocchio as pin
    from parallel_dyn import closure, controllers as ctl, simulation as S
    from parallel_dyn.importers.mjcf import import_mjcf
    from parallel_dyn.robot import load_urdf
    src = PEER / "mujoco_menagerie" / "robotiq_2f85" / "2f85.xml"
    if not src.is_file():
        pytest.skip(f"peer model not found: {src} (PARALLEL_DYN_PEER_MODELS)")
    pytest.importorskip("mujoco")
    f = tmp_path / "2f85.urdf"
    f.write_text(import_mjcf(src, task=["right_pad", "left_pad"]).urdf_text)
    r = load_urdf(f)
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    n = 30
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.tile(r.actuated_positions(q) + 0.3, (n, 1)),
                          va=np.zeros((n, 1)), aa=np.zeros((n, 1)))
    S.simulate(r, ctl.create("pd", {"Kp": 2.0, "Kd": 0.05}, 1, 1e-3), ref, S.SimulationOptions(dt_control=1e-3),
               q0=q, v0=np.zeros(r.nv)).save(tmp_path / "run.npz")
    assert viz.view_command(str(f), log=tmp_path / "run.npz", html=tmp_path / "v.html") == 0
    assert "wrote" in capsys.readouterr().out
    cmds = scene_commands((tmp_path / "v.html").read_text())
    assert sum(c.get("type") == "set_animation" for c in cmds) == 1
    node = f"/meshcat/{viz.ROBOT_NODE}/"
    at = {c["path"][len(node):]: np.array(c["matrix"]).reshape(4, 4).T for c in cmds  # the last of each link
          if c.get("type") == "set_transform" and c.get("path", "").startswith(node)
          and "/" not in c["path"][len(node):]}
    pin.forwardKinematics(r.model, rd.data, q)
    for pad in ("right_pad", "left_pad"):  # the link nodes, where the assembled home puts them
        f = r.model.getFrameId(pad, pin.FrameType.BODY)
        np.testing.assert_allclose(at[pad], pin.updateFramePlacement(r.model, rd.data, f).homogeneous, atol=1e-9)


def test_report_gough_stewart_section(tmp_path):
    index = report.reproduce_all(tmp_path, experiments=["gough-stewart-id"], progress=False)
    html = index.read_text()
    assert html.count("<table>") == 2 and "spec range [N]" in html and "cf. Fig. 6" in html
    imgs = re.findall(r'<img src="([^"]+)"', html)
    frames = re.findall(r'<iframe src="([^"]+)"', html)
    assert len(imgs) == 2 and len(frames) == 1
    for src in imgs + frames:
        assert not src.startswith("/") and (tmp_path / src).stat().st_size > 1000, src
    rep = json.loads((tmp_path / "report.json").read_text())["experiments"]["gough_stewart_id"]
    assert rep["tsai-constant-orientation"]["pass"] and rep["tsai-constant-position"]["pass"]
    assert rep["tsai-constant-orientation"]["max_abs_diff_N"] < 0.05


def test_report_veloce_section_short(tmp_path):
    index = report.reproduce_all(tmp_path, experiments=["veloce_l1"], durations={"veloce_l1": 0.05}, progress=False)
    html = index.read_text()
    assert "Table 4" in html and "0.1012" in html
    assert len(re.findall(r'<img src="veloce_l1/fig1[2-6]_', html)) == 5
    frames = re.findall(r'<iframe src="([^"]+)"', html)
    assert frames == ["veloce_l1/animation_realtime.html", "veloce_l1/animation_slow.html"]
    assert any(c.get("type") == "set_animation" for c in scene_commands((tmp_path / frames[1]).read_text()))


@pytest.mark.slow  # (7 s; the other report sections' tests run)
def test_report_extended_ctc_section_short(tmp_path):
    """A 0.05 s study (2 draws x 2 levels x 4 configurations) runs on Dask; the committed full-size
    results, when present, are summarised next to it with the book's trend statements."""
    index = report.reproduce_all(tmp_path, experiments=["extended_ctc"], durations={"extended_ctc": 0.05},
                                 progress=False)
    html = index.read_text()
    rep = json.loads((tmp_path / "report.json").read_text())["experiments"]["extended_ctc"]
    fresh = rep["fresh"]
    assert fresh["levels"] == [0.0, 100.0] and sorted(fresh["configs"]) == ["1", "2", "3", "4"]
    assert all(d["n_ok"] == [2, 2] for d in fresh["configs"].values())
    assert "claim (spec 02 §11)" in html and "cf. Figs. 10-11" in html
    frames = re.findall(r'<iframe src="([^"]+)"', html)
    assert frames == ["extended_ctc/animation_config4_level100.html"]
    committed = [registry.results_dir() / f / "runs.csv" for f in ("extended-ctc", "extended-ctc-p2", "extended-ctc-p3")]
    assert html.count("<img src=") == 1 + sum(c.exists() for c in committed)
    assert len((tmp_path / "extended_ctc" / "runs.csv").read_text().splitlines()) == 1 + 16


def test_report_unknown_experiment(tmp_path):
    from parallel_dyn import registry
    names = [n.replace("_", "-") for n in registry.experiments()]
    assert {"gough-stewart-id", "extended-ctc", "veloce-l1", "wide-open-smc", "centaurob-stairs"} <= set(names)
    with pytest.raises(UnknownNameError, match="unknown experiment 'nope'; available: " + ", ".join(names) + "$"):
        report.reproduce_all(tmp_path, experiments=["nope"], progress=False)


def stl_vertices(path) -> np.ndarray:
    """The (3 n, 3) vertices of a binary STL file, read by hand (not by trimesh, which the viewer uses)."""
    raw = Path(path).read_bytes()
    n = int(np.frombuffer(raw, "<u4", 1, 80)[0])
    rec = np.frombuffer(raw, np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), n, 84)
    return rec["v"].reshape(-1, 3).astype(float)


def test_static_page_embeds_every_mesh_of_the_urdf_at_its_scale(tmp_path):
    """A robot with STL meshes (example-parallel-robots' five-bar, `package:///x.stl`): the page written
    by `view --html` holds one triangle mesh per <visual> mesh of the URDF, each with the file's
    vertices times the URDF's scale, in its link's node, placed at the visual's <origin>, in its colour."""
    if not FIVEBAR_MESHES.is_file():
        pytest.skip(f"peer model not found: {FIVEBAR_MESHES} (PARALLEL_DYN_PEER_MODELS)")
    import pinocchio as pin
    from lxml import etree
    root = etree.parse(str(FIVEBAR_MESHES)).getroot()
    want = []  # the URDF's visual meshes, read here from the XML
    for lk in root.findall("link"):
        for vis in lk.findall("visual"):
            m, o = vis.find("geometry/mesh"), vis.find("origin")
            rpy, xyz = (np.fromstring(o.get(k), sep=" ") for k in ("rpy", "xyz"))
            M = pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
            rgba = np.fromstring(vis.find("material/color").get("rgba"), sep=" ")
            want.append((lk.get("name"), m.get("filename").split("/")[-1],
                         np.fromstring(m.get("scale", "1 1 1"), sep=" "), M.homogeneous, rgba))
    assert len(want) >= 5
    assert viz.view_command(str(FIVEBAR_MESHES), html=tmp_path / "p.html", out=open(os.devnull, "w")) == 0
    node = f"/meshcat/{viz.ROBOT_NODE}/"
    cmds = scene_commands((tmp_path / "p.html").read_text())
    placed = {c["path"]: np.array(c["matrix"], float).reshape(4, 4).T for c in cmds if c.get("type") == "set_transform"}
    objs = [c for c in cmds if c.get("type") == "set_object" and c["path"].startswith(node)]
    assert len(objs) == len(want)
    got = {}
    for c in objs:
        pos = c["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
        V = np.frombuffer(pos.data if hasattr(pos, "data") else pos, np.float32).reshape(-1, 3)
        got.setdefault(c["path"][len(node):].split("/")[0], []).append(
            (V.min(axis=0), V.max(axis=0), placed[c["path"]], c["object"]["materials"][0]["color"]))
    for link, fn, scale, H, rgba in want:
        S = stl_vertices(FIVEBAR_MESHES.parent / fn) * scale
        colour = int(round(255 * rgba[0])) << 16 | int(round(255 * rgba[1])) << 8 | int(round(255 * rgba[2]))
        assert any(np.allclose(lo, S.min(axis=0), atol=1e-6) and np.allclose(hi, S.max(axis=0), atol=1e-6)
                   and np.allclose(T, H, atol=1e-9) and col == colour for lo, hi, T, col in got[link]), (link, fn)


def test_a_mesh_format_the_viewer_cannot_read_is_left_out_with_a_warning(monkeypatch):
    """A mesh the loader (assimp) read but trimesh cannot (a .3ds, say: here trimesh told it reads no STL):
    the viewer warns, naming the file, and draws the rest."""
    if not FIVEBAR_MESHES.is_file():
        pytest.skip(f"peer model not found: {FIVEBAR_MESHES} (PARALLEL_DYN_PEER_MODELS)")
    import trimesh
    robot = pd.load_urdf(FIVEBAR_MESHES)
    monkeypatch.setattr(trimesh, "available_formats", lambda: ["obj"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert viz.link_geometries(robot) == []
    msgs = [str(w.message) for w in caught]
    assert len(msgs) == robot.visual_model.ngeoms and all(
        re.search(r"mesh '.*part_\d\.stl': the viewer \(trimesh\) cannot read \.stl files", m) for m in msgs), msgs
