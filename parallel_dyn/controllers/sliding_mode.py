"""Sliding mode with a boundary layer, on the nominal model at the measured state.

Error convention (spec 01 §14): e = qa_d - qa, ed = va_d - va (desired minus actual).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Controller, as_matrix, as_vector, register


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
        surface_slope(self, n_act)
        boundary_layer_gains(self, n_act)


def surface_slope(params, n: int) -> np.ndarray:
    """Lambda of sliding-mode params (scalar, vector or symmetric PD matrix) as an (n, n) matrix (the
    check of `validate` and the conversion of `_setup` in one place)."""
    return as_matrix(params.Lambda, n, "Lambda", kind="pd")


def boundary_layer_gains(params, n: int):
    """(K, phi) of sliding-mode params as (n,) vectors: K >= 0 the switching gain, phi > 0 the layer width."""
    return (as_vector(params.K, n, "K [switching gain]", nonneg=True),
            as_vector(params.phi, n, "phi [boundary layer]", positive=True))


def switching_term(K, s, phi):
    """K sat(s / phi), sat clipping each entry to [-1, 1]: the boundary layer's continuous stand-in
    for K sign(s) (units of K)."""
    return K * np.clip(s / phi, -1.0, 1.0)


@register
class SlidingMode(Controller):
    """Sliding mode with boundary layer (saturation instead of sign), nominal model at the measured state."""

    name = "sliding_mode"
    Params = SlidingModeParams
    needs_model = True

    def _setup(self):
        n = self.n_act
        self.Lambda = surface_slope(self.params, n)
        self.K, self.phi = boundary_layer_gains(self.params, n)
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
        self._tau += switching_term(self.K, self._s, self.phi)
        return self._tau

    def _signals(self):
        return {"s": self._s}
