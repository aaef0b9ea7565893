"""Meshcat viewer: a robot from its URDF visual geometry in a closed-loop configuration, simulation logs
as meshcat animations, desired and actual platform paths, live updates, self-contained HTML pages.

    from parallel_dyn import load, viz
    v = viz.Viewer(load("delta"))           # starts a meshcat server on loopback (port 7000 or next free)
    v.url()                                 # open it in a browser
    v.animate(log, speed=0.25)              # a SimulationLog (or (N, nq) configurations and times t)
    v.draw_task_paths(log)                  # desired (x_ref) and actual (x) platform paths
    v.save_html("delta.html")               # one file, three.js inlined, works offline
    v.close()

The scene is yourdfpy's: `robot.visual_text` (the URDF whose meshes the loader resolved through
`packages.filename_handler` and found readable) becomes a yourdfpy.URDF whose trimesh scene gives each
link's geometries (meshes loaded and scaled, primitives, `<origin>`, material colours); each is sent to
meshcat once, as a triangle mesh under `robot/<link>/<geometry>`, and a configuration places the link
nodes at Pinocchio's body-frame placements (closures and ball joints are Pinocchio's, not yourdfpy's).

meshcat is imported only when a Viewer is made (yourdfpy with it, or by a robot's meshes). Framing:
meshcat 0.3.2's orbit controls always turn about the scene origin, so `frame_camera` translates the
whole scene (robot, paths, grid and axes together) to put the centre of the robot's bounding box at
the origin, then places the camera at the distance where the whole box is in view. Positions of the drawn objects relative to each other (and to
the grid and axes of the world frame) are unchanged.
"""
from __future__ import annotations

import contextlib
import io
import sys
import threading
import time
import warnings
import weakref
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import closure, kinematics, packages
from .errors import InputError
from .registry import load
from .robot import Robot, load_urdf
from .simulation import load_log

ROOT = "parallel_dyn"  # meshcat node holding everything we draw (shifted by frame_camera)
ROBOT_NODE = ROOT + "/robot"
PATHS_NODE = ROOT + "/paths"
FPS = 30
_FOV_DEG = 75.0  # meshcat's default perspective camera (vertical field of view)
PATH_COLORS = {"desired": 0x22AA22, "actual": 0xDD2222}


def closed_configuration(robot: Robot, rd=None) -> np.ndarray:
    """The robot's home configuration with every loop closed (closure solved from robot.q_home)."""
    return closure.solve_closure(robot, rd or robot.create_data(), robot.q_home)


_GREY = np.array([0.6, 0.6, 0.6, 1.0])  # a geometry without colour or material


def link_geometries(robot: Robot) -> list:
    """The robot's visual geometries as yourdfpy's trimesh scene of `robot.visual_text` holds them (its
    mesh names: the files the loader resolved and allowed): a list of (link name, node name, 4x4 placement
    [m] of the geometry in the link frame, trimesh.Trimesh with the mesh's scale applied [m], rgba in [0, 1])."""
    yu = packages.yourdfpy_urdf()
    import trimesh  # (yourdfpy's mesh library, imported by it just above: only meshes need it)

    formats = set(trimesh.available_formats())

    def drawable(fname: str) -> str:
        # the names are the files the loader resolved and let through (packages.filename_handler), not
        # checked again: as absolute names, those it reached by package://PKG via a parent folder named
        # PKG would no longer count as inside.
        # assimp (the loader's) reads formats trimesh does not (.3ds, .fbx): such a visual is not drawn,
        # rather than failing the whole scene
        path = yu.filename_handler_null(fname)
        if Path(path).suffix.lower().lstrip(".") not in formats:
            warnings.warn(f"{robot.name}: mesh {fname!r}: the viewer (trimesh) cannot read {Path(path).suffix} "
                          f"files; that visual is not drawn", UserWarning, stacklevel=4)
            return ""
        return path
    urdf = yu.URDF.load(io.BytesIO(robot.visual_text.encode()), build_scene_graph=True, load_meshes=True,
                        filename_handler=drawable)
    s, out = urdf.scene, []
    for node in sorted(s.graph.nodes_geometry):
        link = s.graph.transforms.parents[node]
        T = s.graph.get(frame_to=node, frame_from=link)[0]
        mesh = s.geometry[s.graph[node][1]]
        out.append((link, node, T, mesh, _rgba(mesh)))
    return out


def _rgba(mesh) -> np.ndarray:
    """The main colour of a trimesh geometry (its URDF material's, applied by yourdfpy, or its file's)."""
    try:
        v = mesh.visual
        c = v.main_color if v.kind != "texture" else v.material.main_color
        return np.asarray(c, float) / 255.0
    except Exception:  # noqa: BLE001 (a visual without colour information)
        return _GREY


def _stop(proc) -> None:
    """Stop a meshcat server process (None: none was started)."""
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.wait()


class Viewer:
    """A robot in meshcat: yourdfpy's scene of its visual geometry (`link_geometries`), the links placed by
    Pinocchio's kinematics.

    robot: a parallel_dyn Robot. open: also open the page in the default browser. zmq_url: connect to a
    running `meshcat-server` instead of starting one (the server we start is stopped by `close()`).
    The robot is shown in its closed home configuration and the camera framed on it.
    """

    def __init__(self, robot: Robot, open: bool = False, zmq_url: str | None = None):
        with warnings.catch_warnings():  # lazy: only viewers need meshcat; its server module warns
            warnings.simplefilter("ignore", DeprecationWarning)  # about pyzmq's old ioloop on import
            import meshcat  # meshcat: 0.5-3 s to import, only a viewer needs it

        self.robot = robot
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; url() returns it
            self.vis = meshcat.Visualizer(zmq_url=zmq_url)
        # the server we started stops with this viewer, or at the latest when Python exits (a kernel shut
        # down, a script's end): else it outlives the process
        self._stop_server = weakref.finalize(self, _stop, getattr(self.vis.window, "server_proc", None))
        self._drain_server_pipes()
        self.geometries = link_geometries(robot)
        self._load_geometries()
        self.q_home = closed_configuration(robot)
        self.q = self.q_home.copy()
        self._last_update = -np.inf
        self.display(self.q_home)
        self.frame_camera()
        if open:
            self.vis.open()

    # --- basics --------------------------------------------------------------------------------------
    def url(self) -> str:
        """The page of the live viewer (http://127.0.0.1:PORT/static/)."""
        return self.vis.url()

    def display(self, q) -> None:
        """Place every body at configuration q (nq,)."""
        q = np.asarray(q, float)
        if q.shape != (self.robot.nq,) or not np.all(np.isfinite(q)):
            raise InputError(f"{self.robot.name}: display needs a finite configuration of size {self.robot.nq}, "
                             f"got shape {q.shape}")
        self.place(q, self.vis)
        self.q = q.copy()

    def place(self, q, target) -> None:
        """Set every link node's transform at configuration q (nq,) on `target`: the viewer (`self.vis`) or
        a frame of a meshcat animation (`meshcat.animation.Animation.at_frame`)."""
        for link, M in self._link_placements(q).items():
            target[f"{ROBOT_NODE}/{link}"].set_transform(M)

    def _link_placements(self, q) -> dict:
        """{link: 4x4 placement [m] in the world frame} of the links holding a geometry, at q."""
        m, d = self.robot.model, self._data
        pin.forwardKinematics(m, d, np.asarray(q, float))
        return {link: pin.updateFramePlacement(m, d, f).homogeneous if f is not None else np.eye(4)
                for link, f in self._link_frames.items()}

    def _load_geometries(self) -> None:
        """Send each geometry to meshcat once, as a triangle mesh at its place in its link's node."""
        import meshcat.geometry as g  # (meshcat: only a viewer)

        m = self.robot.model
        self._data = m.createData()
        self._link_frames = {}  # a link Pinocchio does not know (none should be) stays at the world origin
        for link, node, T, mesh, rgba in self.geometries:
            self._link_frames[link] = m.getFrameId(link, pin.FrameType.BODY) if m.existFrame(
                link, pin.FrameType.BODY) else None
            obj = self.vis[f"{ROBOT_NODE}/{link}/{node}"]
            obj.set_object(g.TriangularMeshGeometry(np.asarray(mesh.vertices, np.float32),
                                                    np.asarray(mesh.faces, np.uint32)),
                           g.MeshLambertMaterial(color=_hex(rgba), opacity=float(rgba[3]),
                                                 transparent=bool(rgba[3] < 1)))
            obj.set_transform(T)

    def close(self) -> None:
        """Stop the meshcat server this viewer started (no-op when connected to an external one)."""
        self._stop_server()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return f"Viewer({self.robot.name!r} at {self.url()})"

    def _repr_html_(self):
        """In Jupyter, the live viewer in the cell (an iframe on the local server)."""
        return (f'<div style="height: 400px; width: 100%; resize: both; overflow: hidden">'
                f'<iframe src="{self.url()}" style="width: 100%; height: 100%; border: none"></iframe></div>')

    def _drain_server_pipes(self):
        """The server subprocess writes to pipes nobody reads (one line per browser connection); drain
        them so a long-running server never blocks on a full pipe."""
        proc = getattr(self.vis.window, "server_proc", None)
        if proc is None:
            return
        for pipe in (proc.stdout, proc.stderr):
            if pipe is not None:
                threading.Thread(target=_drain, args=(pipe,), daemon=True).start()

    # --- camera ------------------------------------------------------------------------------------------
    def bounding_box(self, q=None) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners [m] of the world-aligned box holding every visual geometry at q
        (default: the closed home configuration); the origin alone for a robot without geometry."""
        M = self._link_placements(self.q_home if q is None else q)
        pts = [np.zeros(3)] if not self.geometries else []
        for link, _, T, mesh, _ in self.geometries:
            corners = np.array(np.meshgrid(*mesh.bounds.T)).T.reshape(-1, 3)
            H = M[link] @ T
            pts.extend(corners @ H[:3, :3].T + H[:3, 3])
        pts = np.array(pts)
        return pts.min(axis=0), pts.max(axis=0)

    def frame_camera(self, q=None, direction=(1.0, 0.7, 0.55), margin=1.0, aspect=4 / 3) -> None:
        """Frame the robot: scene centre at its bounding box's centre (q default: the closed home
        configuration), camera looking from `direction` (world frame, z up) at the distance where every
        corner of the box is inside the view of a `aspect` (width / height) window, times `margin`."""
        import meshcat.transformations as tf  # (meshcat: only a viewer)

        lo, hi = self.bounding_box(q)
        centre = (lo + hi) / 2
        self.scene_offset = -centre
        T = tf.translation_matrix(self.scene_offset)
        for node in (ROOT, "/Grid", "/Axes"):
            self.vis[node].set_transform(T)
        u = np.asarray(direction, float)
        u = u / np.linalg.norm(u)  # from the target towards the camera
        right = np.cross(-u, [0.0, 0.0, 1.0])
        right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([1.0, 0.0, 0.0])
        up = np.cross(right, -u)
        tv = np.tan(np.radians(_FOV_DEG / 2))
        corners = np.array(np.meshgrid(*zip(lo - centre, hi - centre))).T.reshape(-1, 3)
        # a corner c is in view from p = d u when |c.right| <= (d - c.u) aspect tv and |c.up| <= (d - c.u) tv
        d = max(np.max(corners @ u + np.abs(corners @ right) / (aspect * tv)),
                np.max(corners @ u + np.abs(corners @ up) / tv))
        p = u * margin * max(d, 1e-2)
        # the camera lives in meshcat's y-up frame under /Cameras/default/rotated: (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [p[0], p[2], -p[1]])

    # --- paths ---------------------------------------------------------------------------------------------
    def draw_path(self, points, name="desired", color=None, linewidth=2.0) -> None:
        """Draw a polyline through points (N, 3) [m, world frame] as node `paths/<name>`; extra columns
        (e.g. orientation task coordinates) are ignored. Colour 0xRRGGBB (default green for 'desired',
        red for 'actual', blue otherwise)."""
        import meshcat.geometry as g  # (meshcat: only a viewer)

        P = np.asarray(points, float)
        if P.ndim != 2 or P.shape[1] < 3 or len(P) < 2:
            raise InputError(f"draw_path: need an (N >= 2, 3) array of positions, got shape {P.shape}")
        P = P[:, :3][np.all(np.isfinite(P[:, :3]), axis=1)]
        if len(P) < 2:
            raise InputError("draw_path: fewer than 2 finite points")
        color = PATH_COLORS.get(name, 0x2255DD) if color is None else int(color)
        self.vis[f"{PATHS_NODE}/{name}"].set_object(
            g.Line(g.PointsGeometry(np.ascontiguousarray(P.T, dtype=np.float32)),
                   g.LineBasicMaterial(color=color, linewidth=linewidth)))

    def draw_points(self, points, name="points", color=0x3366CC, size=0.006) -> None:
        """Draw points (N, 3) [m, world frame] as a point cloud, node `points/<name>` (e.g. a workspace
        boundary, `workspace.boundary_points`); colour 0xRRGGBB, point size [m]."""
        import meshcat.geometry as g  # (meshcat: only a viewer)

        P = np.asarray(points, float)
        if P.ndim != 2 or P.shape[1] != 3 or not len(P) or not np.all(np.isfinite(P)):
            raise InputError(f"draw_points: need a non-empty, finite (N, 3) array of positions, got shape {P.shape}")
        rgb = np.tile(np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255], np.float32) / 255, (len(P), 1))
        self.vis[f"points/{name}"].set_object(
            g.PointCloud(np.ascontiguousarray(P.T, dtype=np.float32), np.ascontiguousarray(rgb.T), size=size))

    def task_positions(self, X) -> np.ndarray | None:
        """The (N, 3) platform positions [m] in task coordinates X (N, n_task); position coordinates the
        task lacks (a planar x z task) are the task frame's at the home configuration. None when the task
        has fewer than two of x, y, z."""
        coords = list(self.robot.task.coordinates)
        have = [c for c in "xyz" if c in coords]
        if len(have) < 2:
            return None
        X = np.asarray(X, float)
        P = np.tile(self.frame_positions(self.q_home[None])[0], (len(X), 1))
        for c in have:
            P[:, "xyz".index(c)] = X[:, coords.index(c)]
        return P

    def frame_positions(self, Q) -> np.ndarray:
        """Task-frame origins (N, 3) [m] at the configurations Q (N, nq)."""
        m, d, fid = self.robot.model, self.robot.model.createData(), self.robot.task_frame_id
        out = np.empty((len(Q), 3))
        for k, q in enumerate(np.asarray(Q, float)):
            pin.forwardKinematics(m, d, q)
            out[k] = pin.updateFramePlacement(m, d, fid).translation
        return out

    def draw_task_paths(self, log, every=None) -> list[str]:
        """Draw the desired (log 'x_ref') and actual (log 'x', else the task frame along log 'q') paths of
        the platform; returns the names drawn. `every`: keep one sample in `every` (default: ~2000 points)."""
        n = len(log.t)
        every = every or max(1, n // 2000)
        drawn = []
        for name, key in (("desired", "x_ref"), ("actual", "x")):
            P = self.task_positions(log.signals[key][::every]) if key in log.signals else None
            if P is None and name == "actual" and "q" in log.signals:
                P = self.frame_positions(log.signals["q"][::every])
            if P is not None:
                self.draw_path(P, name)
                drawn.append(name)
        return drawn

    # --- animation -------------------------------------------------------------------------------------------
    def animate(self, log_or_Q, t=None, speed=1.0, fps=FPS, play=True, loop=True) -> int:
        """Load a meshcat animation of a motion; returns the number of frames.

        log_or_Q: a SimulationLog (uses its 'q' full configurations, or completes its 'qa' by closure
        solves when the log has no full state) or an (N, nq) array of configurations at times t (N,) [s].
        speed: playback speed (1 = real time, 0.25 = four times slower). The log is subsampled to `fps`
        frames per second of playback (nearest logged sample). Playback controls are in the page's
        'Animations' menu (play, pause, time scrubber, time scale).
        """
        import meshcat.animation as ma  # (meshcat: only a viewer)

        Q, t = self._motion(log_or_Q, t)
        if not (np.isfinite(speed) and speed > 0):
            raise InputError(f"animate: speed must be positive, got {speed}")
        n_frames = int(np.floor((t[-1] - t[0]) / speed * fps + 1e-9)) + 1
        t_frames = t[0] + np.arange(n_frames) * speed / fps
        idx = np.clip(np.searchsorted(t, t_frames), 0, len(t) - 1)
        idx = np.where((idx > 0) & (np.abs(t[idx - 1] - t_frames) < np.abs(t[idx] - t_frames)), idx - 1, idx)
        anim = ma.Animation(default_framerate=fps)
        for k, i in enumerate(idx):
            with anim.at_frame(self.vis, k) as frame:
                self.place(Q[i], frame)
        self.vis.set_animation(anim, play=play, repetitions=10 ** 6 if loop else 1)
        return n_frames

    def _motion(self, log_or_Q, t):
        if hasattr(log_or_Q, "signals"):
            log = log_or_Q
            t = np.asarray(log.t, float)
            if "q" in log.signals:
                Q = np.asarray(log.signals["q"], float)
            elif "qa" in log.signals:
                Q = self._complete(np.asarray(log.signals["qa"], float))
            else:
                raise InputError("animate: the log has neither full configurations 'q' nor actuated 'qa'")
        else:
            Q = np.asarray(log_or_Q, float)
            if t is None:
                raise InputError("animate: give the times t (N,) [s] of the configurations")
            t = np.asarray(t, float)
        if Q.ndim != 2 or Q.shape[1] != self.robot.nq:
            raise InputError(f"animate: configurations must be (N, {self.robot.nq}) for {self.robot.name}, "
                             f"got shape {Q.shape}")
        if t.shape != (len(Q),) or len(t) < 1 or np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)):
            raise InputError(f"animate: t must be {len(Q)} non-decreasing finite times, got shape {t.shape}")
        return Q, t

    def _complete(self, QA):
        rd = self.robot.create_data()
        Q, guess = np.empty((len(QA), self.robot.nq)), self.q_home
        for k, qa in enumerate(QA):
            guess = Q[k] = kinematics.complete_configuration(self.robot, rd, qa, q_guess=guess)
        return Q

    # --- live ----------------------------------------------------------------------------------------------
    def update(self, q, min_interval=1.0 / FPS) -> bool:
        """Display q unless the last update was less than `min_interval` [s, wall clock] ago; returns
        whether it was displayed. Cheap enough to call every simulation step."""
        now = time.perf_counter()
        if now - self._last_update < min_interval:
            return False
        self._last_update = now
        self.display(q)
        return True

    def simulation_hook(self, every=100, chain=None):
        """A `SimulationOptions.extra_sensors` callable that shows the plant every `every` control steps
        (rate-limited to ~30 Hz) and returns `chain(q, v)` (or {}):

            opts = SimulationOptions(extra_sensors=viewer.simulation_hook(every=200))
        """
        count = [0]

        def hook(q, v):
            if count[0] % every == 0:
                self.update(q)
            count[0] += 1
            return chain(q, v) if chain is not None else {}
        return hook

    # --- export --------------------------------------------------------------------------------------------
    def static_html(self) -> str:
        """A self-contained HTML page of the current scene (and animation, if any), ~1 MB."""
        return self.vis.static_html()

    def save_html(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(), encoding="utf-8")
        return path


def _hex(rgba) -> int:
    """0xRRGGBB of an rgba colour in [0, 1]."""
    r, g, b = (int(round(255 * float(np.clip(c, 0, 1)))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _drain(pipe):
    for _ in iter(pipe.readline, b""):
        pass


def _load_robot(name_or_path):
    p = Path(str(name_or_path))
    return load_urdf(p) if p.suffix == ".urdf" and p.is_file() else load(str(name_or_path))


def view_command(robot_name, log=None, html=None, speed=1.0, out=None) -> int:
    """`parallel-dyn view ROBOT [--log FILE] [--html FILE]`.

    ROBOT: a shipped robot name or a .urdf file. --log: a simulation log (.npz) of that robot, animated
    with its desired and actual paths. Without --html: start the meshcat server, print the URL and serve
    until Ctrl-C (clean exit); with --html: write the self-contained page and exit. Returns 0.
    """
    out = out or sys.stdout
    robot = _load_robot(robot_name)
    L = None
    if log is not None:
        L = load_log(log)
        logged = L.metadata.get("robot")
        if logged is not None and logged != robot.name:
            raise InputError(f"{log}: the log is of robot {logged!r}, not {robot.name!r}")
    viewer = Viewer(robot)
    try:
        if L is not None:
            viewer.draw_task_paths(L)
            n = viewer.animate(L, speed=speed)
            print(f"{robot.name}: {n} animation frames from {log} ({L.t[-1] - L.t[0]:.3g} s at speed {speed:g})",
                  file=out)
        if html is not None:
            p = viewer.save_html(html)
            print(f"wrote {p}", file=out)
            return 0
        print(f"meshcat viewer of {robot.name}: {viewer.url()}", file=out)
        print("serving; press Ctrl-C to stop", file=out, flush=True)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            print("stopped", file=out)
        return 0
    finally:
        viewer.close()
