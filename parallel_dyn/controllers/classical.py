"""Classical joint-space laws: PD, PD + gravity, computed torque, sliding mode.

Error convention here (spec 01 §14): e = qa_d - qa, ed = va_d - va (desired minus actual).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import Controller, Reference, as_matrix, as_vector, register


@dataclass
class PDParams:
    """Kp: stiffness [N*m/rad or N/m]; Kd: damping [N*m*s/rad or N*s/m]. Scalar, per-joint vector or
    symmetric PSD (n_act, n_act) matrix. Defaults equal the Table 3 L1 feedback A_m r = -6 (ed + 650 e),
    i.e. Kp = 3900, Kd = 6."""

    Kp: object = 3900.0
    Kd: object = 6.0

    def validate(self, n_act: int, dt: float) -> None:
        as_matrix(self.Kp, n_act, "Kp")
        as_matrix(self.Kd, n_act, "Kd")


@register
class PD(Controller):
    """tau = Kp e + Kd ed. No model."""

    name = "pd"
    Params = PDParams

    def _setup(self):
        self.Kp = as_matrix(self.params.Kp, self.n_act, "Kp")
        self.Kd = as_matrix(self.params.Kd, self.n_act, "Kd")
        self._e = np.zeros(self.n_act)
        self._ed = np.zeros(self.n_act)

    def reset(self):
        pass

    def _errors(self, qa, va, ref: Reference):
        np.subtract(ref.qa, qa, out=self._e)
        np.subtract(ref.va, va, out=self._ed)

    def _compute(self, t, qa, va, ref):
        self._errors(qa, va, ref)
        np.dot(self.Kp, self._e, out=self._tau)
        self._tau += self.Kd @ self._ed
        return self._tau


@register
class PDGravity(PD):
    """tau = Kp e + Kd ed + g(qa) with g from the nominal model at the measured state."""

    name = "pd_gravity"
    needs_model = True

    def _compute(self, t, qa, va, ref):
        super()._compute(t, qa, va, ref)
        self._tau += self._model(qa, va)[2]
        return self._tau


@dataclass
class ComputedTorqueParams:
    """Kp [1/s^2], Kd [1/s]: gains of the desired error dynamics ë + Kd ė + Kp e = 0 (scalar,
    per-joint vector or symmetric PSD matrix). Default: critically damped, wn = 50 rad/s."""

    Kp: object = 2500.0
    Kd: object = 100.0

    def validate(self, n_act: int, dt: float) -> None:
        as_matrix(self.Kp, n_act, "Kp")
        as_matrix(self.Kd, n_act, "Kd")


@register
class ComputedTorque(Controller):
    """tau = M(qa) (aa_d + Kd ed + Kp e) + c(qa, va) + g(qa), nominal model at the measured state."""

    name = "computed_torque"
    Params = ComputedTorqueParams
    needs_model = True

    def _setup(self):
        self.Kp = as_matrix(self.params.Kp, self.n_act, "Kp")
        self.Kd = as_matrix(self.params.Kd, self.n_act, "Kd")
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


@dataclass
class SlidingModeParams:
    """s = ed + Lambda e, tau = M (aa_d + Lambda ed) + c + g + K sat(s / phi).

    Lambda [1/s]: sliding-surface slope (scalar, vector or symmetric PD matrix);
    K [N*m or N]: switching gain per joint (scalar or vector, >= 0);
    phi [rad/s or m/s]: boundary-layer width per joint (scalar or vector, > 0).
    With an exact model, |s_i| decays at rate K_i / (M_ii phi_i) inside the layer."""

    Lambda: object = 50.0
    K: object = 5.0
    phi: object = 0.1

    def validate(self, n_act: int, dt: float) -> None:
        as_matrix(self.Lambda, n_act, "Lambda", kind="pd")
        as_vector(self.K, n_act, "K [switching gain]", nonneg=True)
        as_vector(self.phi, n_act, "phi [boundary layer]", positive=True)


@register
class SlidingMode(Controller):
    """Sliding mode with boundary layer (saturation instead of sign), nominal model at the measured state."""

    name = "sliding_mode"
    Params = SlidingModeParams
    needs_model = True

    def _setup(self):
        n = self.n_act
        self.Lambda = as_matrix(self.params.Lambda, n, "Lambda", kind="pd")
        self.K = as_vector(self.params.K, n, "K", nonneg=True)
        self.phi = as_vector(self.params.phi, n, "phi", positive=True)
        self._s = np.zeros(n)
        self._a = np.zeros(n)

    def reset(self):
        self._s[:] = 0.0

    def _compute(self, t, qa, va, ref):
        M, c, g = self._model(qa, va)
        ed = ref.va - va
        np.dot(self.Lambda, ref.qa - qa, out=self._s)
        self._s += ed
        np.dot(self.Lambda, ed, out=self._a)
        self._a += ref.aa
        np.dot(M, self._a, out=self._tau)
        self._tau += c
        self._tau += g
        self._tau += self.K * np.clip(self._s / self.phi, -1.0, 1.0)
        return self._tau

    def _signals(self):
        return {"s": self._s}
