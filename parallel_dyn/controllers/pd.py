"""PD and PD + gravity compensation in the actuated joints.

Error convention (spec 01 §14): e = qa_d - qa, ed = va_d - va (desired minus actual).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Controller, Reference, as_matrix, register


@dataclass
class PDParams:
    """Kp: stiffness [N*m/rad or N/m]; Kd: damping [N*m*s/rad or N*s/m]. Scalar, per-joint vector or
    symmetric PSD (n_act, n_act) matrix. Defaults equal the Table 3 L1 feedback A_m r = -6 (ed + 650 e),
    i.e. Kp = 3900, Kd = 6."""

    Kp: object = 3900.0
    Kd: object = 6.0

    def validate(self, n_act: int, dt: float) -> None:
        pd_gains(self, n_act)


def pd_gains(params, n: int):
    """(Kp, Kd) of params with gains Kp, Kd (scalar, per-joint vector or symmetric PSD matrix) as (n, n)
    matrices: the check of `validate` and the conversion of `_setup` in one place."""
    return as_matrix(params.Kp, n, "Kp"), as_matrix(params.Kd, n, "Kd")


@register
class PD(Controller):
    """tau = Kp e + Kd ed. No model."""

    name = "pd"
    Params = PDParams

    def _setup(self):
        self.Kp, self.Kd = pd_gains(self.params, self.n_act)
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
