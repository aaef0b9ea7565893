"""The static viewer pages render in a real browser: headless Chromium (WebGL in software) takes
screenshots of two robots; the robot is drawn (the centre of the image differs from the same scene without
the robot) and two configurations give different images. Skipped, with the reason, without chromium
(`apt-get install chromium`; .ci/run installs it)."""
import os
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import kinematics as K, viz

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--window-size=800,600",
         "--virtual-time-budget=5000"]


def _chromium():
    for c in (os.environ.get("CHROMIUM"), "chromium", "/usr/bin/chromium", "chromium-browser"):
        if c and shutil.which(c):
            return shutil.which(c)
    return None


CHROMIUM = _chromium()
if CHROMIUM is None:
    REASON = "chromium not installed (apt-get install chromium): the viewer pages are not rendered in a browser"
    warnings.warn(REASON)  # shows in the warnings summary even without -rs
    pytestmark = pytest.mark.skip(reason=REASON)


def screenshot(html: str, tmp: Path, name: str) -> np.ndarray:
    """Render a page with headless chromium; the screenshot as an (600, 800, 3) float array in [0, 1]."""
    from PIL import Image
    page, png, profile = tmp / f"{name}.html", tmp / f"{name}.png", tmp / f"profile-{name}"
    page.write_text(html, encoding="utf-8")
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--screenshot={png}", page.as_uri()],
                       capture_output=True, text=True, timeout=180)
    assert png.is_file(), f"chromium wrote no screenshot (exit {r.returncode}): {r.stderr[-2000:]}"
    return np.asarray(Image.open(png).convert("RGB"), dtype=float) / 255.0


def centre(img):
    h, w, _ = img.shape
    return img[h // 4: 3 * h // 4, w // 4: 3 * w // 4]


def changed(a, b, tol=0.1):
    """Fraction of pixels whose colour differs by more than tol in some channel."""
    return float(np.mean(np.abs(a - b).max(axis=2) > tol))


@pytest.mark.parametrize("name", ["veloce", pytest.param("gough_stewart", marks=pytest.mark.slow)])
def test_robot_is_drawn_and_moves(tmp_path, name):  # (gough_stewart: 26 s, with --slow)
    robot = pd.load(name)
    rd = robot.create_data()
    with viz.Viewer(robot) as v:
        home = v.static_html()
        # another configuration: the platform moved and turned
        x = K.task_pose(robot, rd, v.q_home)
        x[:3] += [0.08, -0.06, 0.05] if name == "veloce" else [0.2, -0.15, 0.15]
        x[3:] += 0.4 if name == "veloce" else 0.15
        _, q2 = K.inverse_kinematics(robot, rd, x, q_guess=v.q_home)
        v.display(q2)
        moved = v.static_html()
        v.vis[viz.ROBOT_NODE].delete()
        empty = v.static_html()
    img_home, img_moved, img_empty = (screenshot(h, tmp_path, k) for k, h in
                                      (("home", home), ("moved", moved), ("empty", empty)))
    drawn = changed(centre(img_home), centre(img_empty))
    assert drawn > 0.03, f"{name}: only {drawn:.2%} of the centre differs from the empty scene"
    assert changed(centre(img_moved), centre(img_empty)) > 0.03
    diff = changed(img_home, img_moved)
    assert diff > 0.005, f"{name}: the two configurations give nearly the same image ({diff:.2%} differ)"
    # the empty scene is meshcat's background, grid and axes: mostly the sky gradient
    assert changed(centre(img_empty), np.median(centre(img_empty), axis=(0, 1))[None, None], tol=0.3) < 0.2


@pytest.mark.slow
def test_robot_with_meshes_is_drawn(tmp_path):  # (about 10 s, with --slow)
    """A robot whose visuals are STL meshes (example-parallel-robots' five-bar, `package:///x.stl`), through
    `parallel-dyn view --html`: the page draws it (the centre differs from the scene without the robot)."""
    from test_viz import FIVEBAR_MESHES
    if not FIVEBAR_MESHES.is_file():
        pytest.skip(f"peer model not found: {FIVEBAR_MESHES} (PARALLEL_DYN_PEER_MODELS)")
    assert viz.view_command(str(FIVEBAR_MESHES), html=tmp_path / "m.html", out=open(os.devnull, "w")) == 0
    with viz.Viewer(pd.load_urdf(FIVEBAR_MESHES)) as v:
        v.vis[viz.ROBOT_NODE].delete()
        empty = v.static_html()
    img, img_empty = (screenshot(h, tmp_path, k) for k, h in
                      (("meshes", (tmp_path / "m.html").read_text()), ("empty", empty)))
    drawn = changed(centre(img), centre(img_empty))
    assert drawn > 0.03, f"only {drawn:.2%} of the centre differs from the empty scene"
