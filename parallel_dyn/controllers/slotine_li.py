"""Slotine-Li passivity-based adaptive control (Slotine & Li 1987; spec 01 §14.5), on a regressor
model (adaptive_base.py). Error convention: e = qa_d - qa, ed = va_d - va."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .adaptive_base import RegressorAdaptive, validate_adaptation
from .base import as_matrix, register


@dataclass
class SlotineLiParams:
    """tau = Y(q, qd, qd_r, qdd_r) p_hat + K_D (qd_r - qd),  qd_r = va_d + Lambda (qa_d - qa),
    qdd_r = aa_d + Lambda (va_d - va),  p_hat' = Gamma Y^T (qd_r - qd)  (spec 01 §14.5).

    Y is the exact Slotine-Li regressor, Y p = M qdd_r + C(q, qd) qd_r + g with the Christoffel C
    (dM/dt - 2C skew-symmetric): the model's regressor_sl when it has one (ClosedChainRegressorModel),
    else the polarisation Y(q, 0, qdd_r) + [Y(q, qd + qd_r, 0) - Y(q, qd - qd_r, 0)] / 4 of its
    regressor (exact for a Lagrangian model; parallel_dyn.regressor module doc).
    With V = s'Ms/2 + p_tilde' Gamma^-1 p_tilde / 2, s = qd_r - qd: V' = -s' K_D s.

    Lambda [1/s]: scalar, vector or symmetric PD matrix. K_D [N*m*s/rad or N*s/m]: symmetric PD.
    Gamma, p_hat0, p_min, p_max: see the module docstring.
    """

    Lambda: object = 20.0
    K_D: object = 20.0
    Gamma: object = 1.0
    p_hat0: object = None
    p_min: object = None
    p_max: object = None

    def validate(self, n_act: int, dt: float) -> None:
        _gains(self, n_act)
        validate_adaptation(self)


def _gains(params, n: int):
    """(Lambda, K_D) as (n, n) symmetric PD matrices (the check of `validate` and the conversion of
    `_setup` in one place)."""
    return as_matrix(params.Lambda, n, "Lambda", kind="pd"), as_matrix(params.K_D, n, "K_D", kind="pd")


@register
class SlotineLi(RegressorAdaptive):
    """Slotine-Li passivity-based adaptive control (exact regressor; no acceleration measurement)."""

    name = "slotine_li"
    Params = SlotineLiParams

    def _setup(self):
        n = self.n_act
        self.Lambda, self.K_D = _gains(self.params, n)
        self._setup_adaptation()
        self.s = np.zeros(n)
        self.v_r = np.zeros(n)
        self.a_r = np.zeros(n)

    def reset(self):
        self._reset_adaptation()
        self.s[:] = 0.0

    def _compute(self, t, qa, va, ref):
        self._errors(qa, va, ref)
        np.dot(self.Lambda, self.e, out=self.s)  # s = qd_r - qd = ed + Lambda e
        self.s += self.ed
        np.add(va, self.s, out=self.v_r)
        np.dot(self.Lambda, self.ed, out=self.a_r)
        self.a_r += ref.aa
        Y = self._Y_sl(qa, va, self.v_r, self.a_r)
        np.dot(Y, self.p_hat, out=self._tau)
        self._tau += self.K_D @ self.s
        self._adapt(Y.T @ self.s)
        return self._tau

    def _signals(self):
        return {"p_hat": self.p_hat, "e": self.e, "s": self.s}
