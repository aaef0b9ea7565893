"""Matplotlib figures (Agg backend: files, no window)."""
from __future__ import annotations

import numpy as np


def pyplot():
    """matplotlib.pyplot with the Agg backend (figures go to files, never to a window)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_efforts(t, tau, robot, title, path):
    """Actuator efforts against time, one curve per actuated joint; saved to `path` (PNG)."""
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
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
