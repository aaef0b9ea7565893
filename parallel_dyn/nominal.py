"""Nominal models for controllers: the actuated dynamics tau_a = M qdd_a + c + g of a (possibly
different) robot description, in the `NominalModel` protocol of `controllers.base`.
"""
from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin

from . import dynamics, kinematics
from .robot import Robot


class ClosedChainModel:
    """M, c, g of a closed-chain robot at actuated state (qa, va): closure solved from qa
    (warm-started from the previous call), then `dynamics.actuated_model`."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.rd = robot.create_data()
        self._g0 = None  # the robot's own gravity, once a base acceleration has been set

    def set_base_acceleration(self, a):
        """From now on, gravity g0 - a: the model seen from a ground translating with acceleration a (3,)
        [m/s^2], world frame (zeros: the fixed base). Edits a private copy of the robot's model."""
        if self._g0 is None:  # the caller's robot keeps its gravity
            r = copy.copy(self.robot)
            r.model = pin.Model(self.robot.model)
            rd, self.robot, self.rd, self._g0 = self.rd, r, r.create_data(), r.model.gravity.linear.copy()
            self.rd.q_warm = rd.q_warm
        self.robot.model.gravity.linear = self._g0 - np.asarray(a, float)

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
