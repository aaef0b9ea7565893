"""Desired-compensation adaptive law (Sadegh & Horowitz 1990; spec 01 §14.4), on a regressor model
(adaptive_base.py). Error convention: e = qa_d - qa, ed = va_d - va."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .adaptive_base import RegressorAdaptive, validate_adaptation
from .base import as_matrix, register


@dataclass
class DesiredCompensationParams:
    """DCAL (spec 01 §14.4): tau = Y_d p_hat + Kp e + Kv ed + k_n ||e||^2 s,  p_hat' = Gamma Y_d^T s,
    s = ed + lam e, Y_d = Y(qa_d, va_d, aa_d) from the desired trajectory only (no acceleration
    measurement; Y_d can be precomputed).

    Kp [N*m/rad or N/m], Kv [N*m*s/rad or N*s/m]: PD gains (scalar, vector or symmetric PSD matrix).
    lam [1/s]: weight of e in s (scalar, vector or symmetric PD matrix).
    k_n [N*m*s/rad^3 or N*s/m^3]: nonlinear gain (>= 0) of the ||e||^2 s term that dominates the
        Y(q, ...) - Y_d mismatch far from the trajectory (Sadegh-Horowitz; 0 disables it).
    Gamma, p_hat0, p_min, p_max: see the module docstring.
    Sadegh-Horowitz's global result needs Kp, Kv large enough with respect to bounds of M and of the
    Lipschitz constants of Y_d p; these are not checked here.
    """

    Kp: object = 400.0
    Kv: object = 40.0
    lam: object = 10.0
    k_n: float = 0.0
    Gamma: object = 1.0
    p_hat0: object = None
    p_min: object = None
    p_max: object = None

    def validate(self, n_act: int, dt: float) -> None:
        _gains(self, n_act)
        validate_adaptation(self)


def _gains(params, n: int):
    """(Kp, Kv, lam, k_n): the (n, n) matrices and the float >= 0 (the check of `validate` and the
    conversion of `_setup` in one place)."""
    gains = as_matrix(params.Kp, n, "Kp"), as_matrix(params.Kv, n, "Kv"), as_matrix(params.lam, n, "lam", kind="pd")
    try:
        k_n = float(params.k_n)
    except (TypeError, ValueError):
        raise InputError(f"k_n: expected a number >= 0, got {params.k_n!r}") from None
    if not np.isfinite(k_n) or k_n < 0:
        raise InputError(f"k_n: gains must be >= 0, got {params.k_n!r}")
    return (*gains, k_n)


@register
class DesiredCompensationAdaptive(RegressorAdaptive):
    """Sadegh-Horowitz desired-compensation adaptive law (DCAL). One regressor call per sample, at the
    desired state (for a closed chain the closure is solved at qa_d)."""

    name = "desired_compensation_adaptive"
    Params = DesiredCompensationParams

    def _setup(self):
        n = self.n_act
        self.Kp, self.Kv, self.lam, self.k_n = _gains(self.params, n)
        self._setup_adaptation()
        self.s = np.zeros(n)

    def reset(self):
        self._reset_adaptation()
        self.s[:] = 0.0

    def _compute(self, t, qa, va, ref):
        self._errors(qa, va, ref)
        e, ed, s = self.e, self.ed, self.s
        np.dot(self.lam, e, out=s)
        s += ed
        Yd = self._Y(ref.qa, ref.va, ref.aa)
        np.dot(Yd, self.p_hat, out=self._tau)
        self._tau += self.Kp @ e
        self._tau += self.Kv @ ed
        if self.k_n:
            self._tau += (self.k_n * float(e @ e)) * s
        self._adapt(Yd.T @ s)
        return self._tau

    def _signals(self):
        return {"p_hat": self.p_hat, "e": self.e, "s": self.s}
