"""The actuated-joint sensors of a run: encoder quantisation, white position noise from the run's
seeded stream, and the velocity (exact, or by filtered backward differences of the measured positions)."""
from __future__ import annotations

import numpy as np

from ..robot import Robot
from .options import Sensors


class Encoders:
    """`Sensors` applied to one robot at control period dt [s]. `resolution` (n_act,): one count [rad
    or m], 0 for an exact sensor; `alpha`: the first-order low-pass factor of the filtered difference."""

    def __init__(self, sensors: Sensors, robot: Robot, model, dt: float, rng: np.random.Generator):
        self.noise_std, self.dt, self.rng, self.n = sensors.noise_std, dt, rng, robot.n_act
        res = np.zeros(robot.n_act)
        for k, j in enumerate(robot.actuated_joints):
            prismatic = "P" in model.joints[model.getJointId(j)].shortname()
            cpr = sensors.counts_per_m if prismatic else sensors.counts_per_rev
            # the encoder counts on the motor shaft: n motor turns per joint turn (mechanicalReduction)
            res[k] = 0.0 if cpr is None else (1.0 if prismatic else 2 * np.pi) / (cpr * abs(robot.reduction[k]))
        self.resolution = res
        self.quantize = bool(np.any(res > 0))
        self.difference = sensors.velocity == "difference"
        self.alpha = 1.0 - np.exp(-2 * np.pi * sensors.velocity_cutoff_hz * dt)
        self._exact = res <= 0
        self._res_safe = np.where(self._exact, 1.0, res)
        self._some_exact = bool(self._exact.any())

    def measure(self, qa_true: np.ndarray) -> np.ndarray:
        """Measured actuated positions (a new array): true + noise (one draw of the stream), quantised."""
        qm = qa_true + self.rng.normal(0.0, self.noise_std, self.n) if self.noise_std > 0 else qa_true
        if self.quantize:
            qk = np.rint(qm / self._res_safe)
            qk *= self._res_safe
            qm = np.where(self._exact, qm, qk) if self._some_exact else qk
        return qm

    def noise_table(self, n_steps: int) -> np.ndarray | None:
        """The next n_steps draws of `measure`'s noise (n_steps, n_act), for a loop that runs elsewhere
        (the same numbers, in the same order); None without noise."""
        return self.rng.normal(0.0, self.noise_std, (n_steps, self.n)) if self.noise_std > 0 else None

    def velocity(self, vm: np.ndarray, qm: np.ndarray, qm_prev: np.ndarray, va_true: np.ndarray) -> np.ndarray:
        """Measured actuated velocities: vm updated in place by the filtered difference, or va_true."""
        if self.difference:
            vm += self.alpha * ((qm - qm_prev) / self.dt - vm)
            return vm
        return va_true
