"""Computed torque, in joint space and in task space, on the nominal model at the measured state.

Error convention (spec 01 §14): e = qa_d - qa, ed = va_d - va (desired minus actual).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import Controller, register
from .pd import pd_gains


@dataclass
class ComputedTorqueParams:
    """Kp [1/s^2], Kd [1/s]: gains of the desired error dynamics ë + Kd ė + Kp e = 0 (scalar,
    per-joint vector or symmetric PSD matrix). Default: critically damped, wn = 50 rad/s."""

    Kp: object = 2500.0
    Kd: object = 100.0

    def validate(self, n_act: int, dt: float) -> None:
        pd_gains(self, n_act)


@register
class ComputedTorque(Controller):
    """tau = M(qa) (aa_d + Kd ed + Kp e) + c(qa, va) + g(qa), nominal model at the measured state."""

    name = "computed_torque"
    Params = ComputedTorqueParams
    needs_model = True

    def _setup(self):
        self.Kp, self.Kd = pd_gains(self.params, self.n_act)
        self._a = np.zeros(self.n_act)

    def reset(self):
        pass

    def _compute(self, t, qa, va, ref):
        M, c, g = self._model(qa, va)
        a = self._a
        np.dot(self.Kp, ref.qa - qa, out=a)
        a += self.Kd @ (ref.va - va)
        a += ref.aa
        np.dot(M, a, out=self._tau)
        self._tau += c
        self._tau += g
        return self._tau


@register
class ComputedTorqueTask(ComputedTorque):
    """Task-space computed torque: tau = J^T (Lambda_x (xdd_d + Kd (xd_d - xd) + Kp (x_d - x)) + mu + p),
    with x, xd the nominal model's forward kinematics of the measured (qa, va) and (Lambda_x, mu, p, J)
    its task-space dynamics (`dynamics.task_model`). Kp [1/s^2], Kd [1/s] act on the task error
    (angles wrapped). Needs the reference in task space (ref.x, ref.xd, ref.xdd) and a model with
    `task_dynamics(qa, va) -> (x, xd, Lambda, mu, p, J)` and `task_error(x, x_ref)`."""

    name = "computed_torque_task"

    def _setup(self):
        if not hasattr(self.model, "task_dynamics"):
            raise InputError(f"controller {self.name!r} needs a model with task_dynamics(qa, va)")
        super()._setup()

    def _compute(self, t, qa, va, ref):
        if ref.x is None:
            raise InputError(f"controller {self.name!r} needs a task-space reference (x, xd, xdd)")
        x, xd, Lam, mu, p, J = self.model.task_dynamics(qa, va)
        # task_model requires n_task == n_act, so the (n_act, n_act) gains act on the task error
        a = ref.xdd + self.Kd @ (ref.xd - xd) + self.Kp @ (-self.model.task_error(x, ref.x))
        return J.T @ (Lam @ a + mu + p)
