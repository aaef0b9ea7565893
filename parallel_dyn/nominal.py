"""Nominal models for controllers: the actuated dynamics tau_a = M qdd_a + c + g of a (possibly
different) robot description, in the `NominalModel` protocol of `controllers.base`.
"""
from __future__ import annotations

import numpy as np

from . import dynamics, kinematics
from .robot import Robot


class ClosedChainModel:
    """M, c, g of a closed-chain robot at actuated state (qa, va): closure solved from qa
    (warm-started from the previous call), then `dynamics.actuated_model`."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.rd = robot.create_data()

    def dynamics(self, qa, va):
        r, rd = self.robot, self.rd
        q = kinematics.complete_configuration(r, rd, qa)
        am = dynamics.actuated_model(r, rd, q, va=va)
        return am.M, am.c, am.g

    def task_dynamics(self, qa, va):
        """(x, xd, Lambda, mu, p, J) at (qa, va): task pose and velocity by forward kinematics and the
        task-space model tau_a = J^T (Lambda xdd + mu + p) of `dynamics.task_model`."""
        r, rd = self.robot, self.rd
        q = kinematics.complete_configuration(r, rd, qa)
        v = kinematics.velocity_map(r, rd, q) @ np.asarray(va, float)
        tm = dynamics.task_model(r, rd, q, v)
        return kinematics.task_pose(r, rd, q), tm.J @ np.asarray(va, float), tm.Lambda, tm.mu, tm.p, tm.J

    def task_error(self, x, x_ref):
        return kinematics.task_error(self.robot, x, x_ref)

    def inverse_dynamics(self, qa, va, aa):
        M, c, g = self.dynamics(qa, va)
        return M @ aa + c + g


def feedforward(model, ref) -> np.ndarray:
    """tau_ff (N, n_act) = M0(qa_d) aa_d + c0(qa_d, va_d) + g0(qa_d) along a sampled reference: the
    part of a feed-forward law that depends on the reference only, computed once before the loop."""
    out = np.empty_like(np.asarray(ref.qa, float))
    for k in range(len(out)):
        M, c, g = model.dynamics(ref.qa[k], ref.va[k])
        out[k] = M @ ref.aa[k] + c + g
    return out
