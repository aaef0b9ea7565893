"""Experiment `wide-open-workspace` (a report section; `parallel-dyn reproduce wide-open-workspace --out
DIR` writes it alone): the Wide-Open robot's workspace against the Gough-Stewart scaled to it, the
slices, the orientation workspace, the front opening, the singularity loci, and a meshcat view of the
workspace boundary with the robot."""
from __future__ import annotations

import copy

import numpy as np

from ... import workspace as W
from ...plots import finish_figure, pyplot
from ...registry import load
from ...report import Context, Section
from ...viz import Viewer
from . import analytic
from .workspace_checks import wide_open_workspace_check

OTHER = "wide_open_gs_compare"


def azimuth_sensitivity(ranges_deg=(45, 60, 90), resolution=31) -> dict:
    """{range [deg]: Wide-Open constant-orientation volume [m^3]} with the azimuth range changed (the
    rest of params.yaml kept): how much of the comparison the [OURS] +-45 deg decides."""

    out = {}
    for r in ranges_deg:
        geo = copy.copy(analytic.geometry())
        geo.azimuth_range = np.radians(r)
        reach = W.Reachability("wide_open")
        reach.check = lambda X, geo=geo: wide_open_workspace_check(X, geo)
        g, _, _ = W.volume_grid(reach, resolution)
        out[float(r)] = float(g.reachable.sum() * g.cell)
    return out


def parallel_singular_yaw_deg(max_deg=120.0) -> float | None:
    """The smallest pure yaw [deg] of the platform at the home position where det A vanishes (type II),
    None below max_deg: the singularity-free yaw range at the centre is +- that."""
    from scipy.optimize import brentq  # scipy.optimize: 0.3 s to import, only this search needs it
    h = analytic.geometry().home_height
    det = lambda y: analytic.singularity_measures([0, 0, h, 0, 0, y])["det_parallel"][0]  # noqa: E731
    ys = np.radians(np.linspace(0.0, max_deg, 241))
    d = np.array([det(y) for y in ys])
    k = np.flatnonzero(np.sign(d[1:]) != np.sign(d[:-1]))
    return None if not len(k) else float(np.degrees(brentq(det, ys[k[0]], ys[k[0] + 1], xtol=1e-12)))


def singular_loci(n=121) -> dict:
    """On the constant-orientation slice z = home height, R = I: the points where a leg is vertical (type I,
    rho_min < 1 mm) and where det A changes sign (type II), within the reachable slice."""
    g = analytic.geometry()
    xs = np.linspace(-0.15, 0.15, n)
    X = np.zeros((n * n, 6))
    X[:, 0], X[:, 1] = (m.ravel() for m in np.meshgrid(xs, xs, indexing="ij"))
    X[:, 2] = g.home_height
    s = analytic.singularity_measures(X)
    det = s["det_parallel"].reshape(n, n)
    flip = np.zeros((n, n), bool)
    flip[:-1] |= np.sign(det[:-1]) != np.sign(det[1:])
    flip[:, :-1] |= np.sign(det[:, :-1]) != np.sign(det[:, 1:])
    ok = wide_open_workspace_check(X).reshape(n, n)
    return {"xs": xs, "reachable": ok, "type1": (s["rho_min"].reshape(n, n) < 1e-3), "type2": flip,
            "det": det}


def section(ctx: Context) -> Section:

    res = 41 if ctx.full else 25
    cmp = W.compare("wide_open", OTHER, res)
    a, b = cmp["wide_open"], cmp[OTHER]
    png = ctx.out_dir / "workspace_slices.png"
    W.plot([a, b], png)
    loci = singular_loci()
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 4.5), dpi=100)
    xs = loci["xs"]
    ax.contourf(xs, xs, loci["reachable"].T.astype(float), [0.5, 1.5], colors=["#cde"])
    ax.contour(xs, xs, loci["det"].T, [0.0], colors="red")
    ty1 = np.argwhere(loci["type1"])
    ax.plot(xs[ty1[:, 0]], xs[ty1[:, 1]], "k.", ms=2, label="type I (a leg vertical)")
    ax.plot([], [], "r-", label="type II (det A = 0)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Singularity loci on z = 0.35 m, R = I (blue: reachable)", fontsize=9)
    ax.legend(fontsize=7)
    ax.set_aspect("equal")
    png2 = finish_figure(fig, ctx.out_dir / "singularity_loci.png")
    sens = azimuth_sensitivity(resolution=25 if not ctx.full else 41)
    yaw2 = parallel_singular_yaw_deg()
    rows = [(r["robot"], r["volume_m3"] * 1e6, r["orientation"]["volume_rad3"],
             str(r["orientation"]["ranges_deg"]), r["opening_deg"]) for r in (a, b)]
    parts = [ctx.para(
        "The claim of the chapter's robot family (spec 03-05): a larger workspace than a Gough-Stewart of the same "
        "footprint and stroke, with the front half open. Measured against wide_open_gs_compare (6-UPS, the same "
        "radii, height, strokes, joint cones and leg clearance), every limit checked in closed form "
        f"(cases/wide_open/workspace_checks.py), {res} grid points per axis."),
        ctx.table(["robot", "constant-orientation volume [cm³]", "orientation volume at the centre [rad³]",
                   "roll / pitch / yaw ranges at the centre [deg]", "front opening [deg]"], rows),
        ctx.para(f"Volume ratio Wide-Open / Gough-Stewart: {cmp['volume_ratio']:.3f}. With our numbers the opening "
                 "holds (180° free) and the volume claim does not: the ±45° azimuth range (ours) with the 0.1 m "
                 "radial offset of the semicircles bounds the sideways motion to about ±0.09 m. Wide-Open volume "
                 "against its azimuth range [deg: cm³]: "
                 + ", ".join(f"{k:g}: {v * 1e6:.0f}" for k, v in sens.items())
                 + f" (Gough-Stewart: {b['volume_m3'] * 1e6:.0f})."),
        ctx.figure(png, "Constant-orientation slices (colour: Wide-Open dexterity 1/cond J; red: the Gough-Stewart's boundary)"),
        ctx.para(f"Parallel (type-II) singularity at the home position: a pure yaw of {yaw2:.1f}° (inside the "
                 "reachable yaw range), so the singularity-free yaw range at the centre is ± that."
                 if yaw2 is not None else "No parallel singularity along a pure yaw at the home position below 120°."),
        ctx.figure(png2, "Where the two singularity types lie on the home-height slice")]
    robot = load("wide_open")
    with Viewer(robot) as v:
        v.draw_points(W.boundary_points(a), "wide_open_workspace", 0x3366CC)
        parts.append(ctx.viewer_page(v, "workspace_boundary.html", "The constant-orientation workspace boundary "
                                                                   "(blue points) with the robot at home"))
    return Section("".join(parts), {"wide_open": W.public(a), OTHER: W.public(b), "volume_ratio": cmp["volume_ratio"],
                                    "azimuth_sensitivity_m3": {str(k): v for k, v in sens.items()},
                                    "type2_yaw_deg": yaw2})
