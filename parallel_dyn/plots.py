"""Matplotlib figures (Agg backend: files, no window)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import InputError


def pyplot():
    """matplotlib.pyplot with the Agg backend (figures go to files, never to a window)."""
    import matplotlib  # matplotlib: 0.3 s to import, only a figure needs it
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # (matplotlib: only a figure)
    return plt


def check_figure_path(path):
    """Raise InputError unless `path` can take a figure: not a folder; its suffix (if any) an image
    format matplotlib writes (png, pdf, svg, ...)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # (matplotlib: only a figure)
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: is a folder; give the figure a file name (e.g. {path / 'efforts.png'})")
    fmt = path.suffix[1:].lower()
    if fmt and fmt not in FigureCanvasAgg.get_supported_filetypes():
        raise InputError(f"{path}: unknown image format {fmt!r}; use .png, .pdf or .svg")


def save_figure(fig, path):
    """Save `fig` to exactly `path` (matplotlib would append .png to a name without a suffix): the format
    is the suffix's, PNG without one."""
    check_figure_path(path)
    fmt = Path(path).suffix[1:].lower() or "png"
    Path(path).parent.mkdir(parents=True, exist_ok=True)  # as the CSV and the log do
    with open(path, "wb") as f:
        fig.savefig(f, format=fmt)


def finish_figure(fig, path):
    """Lay out `fig`, save it to exactly `path` (`save_figure`) and close it, even if saving fails; returns `path`."""
    import matplotlib.pyplot as plt  # (matplotlib: only a figure; closing needs no backend choice)
    try:
        fig.tight_layout()
        save_figure(fig, path)
    finally:
        plt.close(fig)
    return path


def plot_efforts(t, tau, robot, title, path):
    """Actuator efforts [N or N m] against time [s], one curve per actuated joint; saved to exactly `path`
    (PNG unless its suffix says otherwise)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    prismatic = {robot.model.joints[robot.model.getJointId(j)].shortname() for j in robot.actuated_joints}
    unit = "N" if all("P" in s for s in prismatic) else "N m"
    for k, name in enumerate(robot.actuated_joints):
        ax.plot(t, np.asarray(tau)[:, k], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"actuator effort [{unit}]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(ncol=3, fontsize=8)
    finish_figure(fig, path)
