"""CENTAUROB in meshcat: the terrain (boxes, a heightfield mesh), the support polygons of the planned
phases, the CoG's ground projection (path and an animated marker) and the robot's walk.

    from parallel_dyn.cases.centaurob import draw
    v = draw.walk_viewer(plan, result)      # a parallel_dyn.viz.Viewer; v.save_html("walk.html")
"""
from __future__ import annotations

import warnings

import numpy as np

from ...viz import ROOT, Viewer
from .gait import Plan
from .model import Centaurob
from .terrain import Terrain

NODE = ROOT + "/centaurob"


def _mg():
    with warnings.catch_warnings():  # meshcat's server module warns about pyzmq's old ioloop on import
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.geometry as mg  # meshcat: 0.4 s, only a viewer needs it
    return mg


def draw_terrain(v: Viewer, terrain: Terrain, extent=((-0.6, 1.6), (-0.8, 0.8)), n=49) -> None:
    """The terrain under NODE/terrain: its boxes, and the height function as a grey mesh."""
    mg = _mg()
    node = v.vis[NODE + "/terrain"]
    node.delete()
    xs, ys = np.linspace(*extent[0], n), np.linspace(*extent[1], n)
    X, Y = np.meshgrid(xs, ys)
    Z = terrain.height(X, Y)
    if not terrain.boxes:  # a heightfield (flat, rough): a triangle mesh
        verts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel() - 1e-3])
        idx = np.arange(n * n).reshape(n, n)
        a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
        faces = np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
        node["mesh"].set_object(mg.TriangularMeshGeometry(verts, faces), mg.MeshLambertMaterial(color=0x999999))
        return
    node["floor"].set_object(mg.Box([extent[0][1] - extent[0][0], extent[1][1] - extent[1][0], 0.002]),
                             mg.MeshLambertMaterial(color=0xAAAAAA))
    node["floor"].set_transform(_T([np.mean(extent[0]), np.mean(extent[1]), -0.001]))
    for k, (centre, size, yaw) in enumerate(terrain.boxes):
        node[f"box{k}"].set_object(mg.Box(list(size)), mg.MeshLambertMaterial(color=0x8888AA))
        node[f"box{k}"].set_transform(_T(centre, yaw))


def _T(p, yaw=0.0):
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = p
    return T


def draw_support(v: Viewer, plan: Plan) -> None:
    """The support polygon of every phase segment (at the ground, green) and the CoG's planned ground path."""
    mg = _mg()
    node = v.vis[NODE + "/support"]
    node.delete()
    for k, (t0, t1, stance, poses) in enumerate(plan.segments):
        i = min(int(np.searchsorted(plan.t, 0.5 * (t0 + t1))), len(plan.t) - 1)
        P = plan.polygons[i]
        z = max(poses[leg].translation[2] for leg in stance) + 0.003  # just above the stance soles
        pts = np.column_stack([np.vstack([P, P[:1]]), np.full(len(P) + 1, z)])
        node[f"polygon{k}"].set_object(mg.Line(mg.PointsGeometry(pts.T), mg.LineBasicMaterial(
            color=0x22AA22 if len(stance) == 1 else 0x88CC88, linewidth=2)))
    cog = np.column_stack([plan.cog[:, :2], np.full(len(plan.t), 0.004)])
    node["cog_path"].set_object(mg.Line(mg.PointsGeometry(cog.T), mg.LineBasicMaterial(color=0xDD2222)))


def walk_viewer(plan: Plan, result=None, speed: float = 5.0, fps: int = 10, viewer: Viewer | None = None) -> Viewer:
    """A viewer with the terrain, the support polygons, the CoG path and an animation of the walk (the
    simulated one when `result` is given, else the plan) with a CoG ground marker."""
    mg = _mg()
    import meshcat.animation as ma  # meshcat: 0.4 s, only a viewer needs it
    v = viewer or Viewer(Centaurob().robot)
    draw_terrain(v, plan.terrain)
    draw_support(v, plan)
    t, Q, C = (result.t, result.q, result.cog) if result is not None else (plan.t, plan.q, plan.cog)
    marker = v.vis[NODE + "/cog"]
    marker.set_object(mg.Sphere(0.015), mg.MeshLambertMaterial(color=0xDD2222))
    n = int(np.floor((t[-1] - t[0]) / speed * fps)) + 1
    idx = np.clip(np.searchsorted(t, t[0] + np.arange(n) * speed / fps), 0, len(t) - 1)
    anim = ma.Animation(default_framerate=fps)
    for k, i in enumerate(idx):
        with anim.at_frame(v.vis, k) as frame:
            v.place(Q[i], frame)
            ground = float(plan.terrain.height(C[i, 0], C[i, 1]))
            frame[NODE + "/cog"].set_transform(_T([C[i, 0], C[i, 1], ground + 0.005]))
    v.vis.set_animation(anim, play=True, repetitions=10 ** 6)
    return v
