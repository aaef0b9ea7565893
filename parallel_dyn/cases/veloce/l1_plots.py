"""Figures like spec 01 Figs 12-16 (t in [5, 7] s): Cartesian errors, theta_hat, sigma_hat, torques, Gamma_ad."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...plots import finish_figure, pyplot

LABELS = {"l1": "L1-AC", "extended_l1": "Extended L1-AC"}
WINDOW = (5.0, 7.0)


def _window(log):
    t = log.t
    m = (t >= WINDOW[0]) & (t <= WINDOW[1])
    if not m.any():  # short runs: show the last 2 s
        m = t >= t[-1] - 2.0
    return m


def _grid(plt, title, ylabels):
    fig, axes = plt.subplots(len(ylabels), 1, figsize=(8, 1.9 * len(ylabels)), sharex=True, dpi=100)
    for ax, yl in zip(axes, ylabels):
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    return fig, axes


def plot_all(logs: dict, out_dir) -> list[Path]:
    plt = pyplot()
    out_dir = Path(out_dir)
    paths = []

    def finish(fig, axes, name):
        axes[0].legend(loc="upper right", fontsize=8)
        paths.append(finish_figure(fig, out_dir / name))

    # Fig 12: Cartesian errors (desired - actual), x y z in mm, s in deg
    fig, axes = _grid(plt, "Cartesian tracking errors (cf. Fig. 12)", ["e_x [mm]", "e_y [mm]", "e_z [mm]", "e_s [deg]"])
    for name, log in logs.items():
        m = _window(log)
        e = (log["x_ref"] - log["x"])[m]
        scale = np.array([1e3, 1e3, 1e3, np.degrees(1.0)])
        for k, ax in enumerate(axes):
            ax.plot(log.t[m], e[:, k] * scale[k], label=LABELS[name], lw=0.8)
    finish(fig, axes, "fig12_cartesian_errors.png")

    for sig, title, fname, sym, unit in (
            ("ctrl_theta_hat", "Adaptive estimate theta_hat (cf. Fig. 13)", "fig13_theta_hat.png", "θ̂", ""),
            ("ctrl_sigma_hat", "Adaptive estimate sigma_hat (cf. Fig. 14)", "fig14_sigma_hat.png", "σ̂", ""),
            ("tau", "Motor torques Gamma (cf. Fig. 15)", "fig15_torques.png", "Γ", " [N m]"),
            ("ctrl_gamma_ad", "Adaptive term Gamma_ad (cf. Fig. 16)", "fig16_gamma_ad.png", "Γ_ad,", " [N m]")):
        fig, axes = _grid(plt, title, [f"{sym}{i + 1}{unit}" for i in range(4)])
        for name, log in logs.items():
            m = _window(log)
            for k, ax in enumerate(axes):
                ax.plot(log.t[m], log[sig][m][:, k], label=LABELS[name], lw=0.8)
        finish(fig, axes, fname)
    return paths
