"""What the regressor-based adaptive laws of spec 01 §14 share (adaptive_computed_torque.py,
desired_compensation.py, slotine_li.py; mrac_adaptive_pd.py is model-free): the regressor-model checks,
the estimate p_hat and its projected Euler update.

Error convention (as in pd.py, spec 01 §14): e = qa_d - qa, ed = va_d - va.

Model-based laws adapt the parameters of a linear parametrisation tau = Y(qa, va, aa) p supplied as the
controller's `model`: any `RegressorModel` (`parallel_dyn.regressor`: `ClosedChainRegressorModel` for a
robot, solving the closure from qa, preferably on an `identifiable_basis`; `FunctionRegressorModel` for
a function). The initial estimate is `p_hat0` (default: the model's nominal `p0`).

    from parallel_dyn import controllers as ctl, regressor
    model = regressor.ClosedChainRegressorModel(robot, basis="auto")
    c = ctl.create("slotine_li", {"Lambda": 20.0, "K_D": 5.0, "Gamma": 0.5}, robot.n_act, 1e-3, model)

Common parameters of the regressor laws:
    Gamma: adaptation gain (scalar, length-n_p vector or symmetric PSD (n_p, n_p) matrix; n_p = len(p0)).
        Gamma = 0 switches adaptation off (the law then runs with the fixed p_hat0).
    p_hat0: initial estimate (n_p,), default model.p0.
    p_min, p_max: optional box bounds (scalar or (n_p,)); the estimate is clipped to them after each
        update (parameter projection). None = unbounded.

Discretisation: forward Euler at the control period dt; the estimate used at sample k is the one
updated at k-1 (the update of sample k acts from k+1).

Observed in tests/test_adaptive_controllers.py (fourbar closed chain and a 2-DOF arm, 1 kHz control,
nominal parameters 30 % off): all four laws cut the steady RMS tracking error 6-30x against the same law
with adaptation off. Adaptive computed torque is the fragile one, as the literature warns: a scalar
Gamma that moves the small inertia parameters as fast as the gravity ones makes M_hat indefinite and
the loop diverges; scale Gamma per parameter (e.g. Gamma ~ p0^2) and bound the estimates. With the
estimated acceleration (filter lag) it tolerates ~3x less adaptation gain than with a sensor.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..errors import InputError
from .base import Controller, as_matrix, as_vector
from .models import RegressorModel


# --- shared parameter checks ----------------------------------------------------------------------------

def _any_size_gain(value, what: str, kind: str = "psd") -> None:
    """Check a gain whose size is only known with the model (scalar, vector or square matrix)."""
    try:
        a = np.asarray(value, dtype=float) if not isinstance(value, str) else None
    except (TypeError, ValueError):  # entries that are not numbers, a ragged nesting
        a = None
    if a is None or a.ndim > 2 or (a.ndim == 2 and a.shape[0] != a.shape[1]) or a.size == 0:
        raise InputError(f"{what}: expected a scalar, a vector or a square matrix, got {value!r}")
    as_matrix(a, 1 if a.ndim == 0 else a.shape[0], what, kind=kind)


def _any_size_vector(value, what: str) -> None:
    """None, a scalar or a vector without NaN (infinite entries allowed: bounds)."""
    if value is None:
        return
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected None, a scalar or a vector, got {value!r}") from None
    if a.ndim > 1 or a.size == 0:
        raise InputError(f"{what}: expected None, a scalar or a vector, got shape {a.shape}")
    if np.any(np.isnan(a)):
        raise InputError(f"{what}: NaN entries")


def validate_adaptation(p) -> None:
    """Check the common parameters Gamma, p_hat0, p_min, p_max of a regressor law's Params."""
    _any_size_gain(p.Gamma, "Gamma [adaptation gain]")
    for name in ("p_hat0", "p_min", "p_max"):
        _any_size_vector(getattr(p, name), name)
    if p.p_hat0 is not None and not np.all(np.isfinite(np.asarray(p.p_hat0, dtype=float))):
        raise InputError("p_hat0: non-finite entries")


class RegressorAdaptive(Controller):
    """Shared machinery: regressor-model checks, the estimate p_hat and its projected Euler update."""

    needs_regressor: ClassVar[bool] = True

    def _fail(self, msg):
        raise InputError(f"controller {self.name!r}: {msg}")

    def _setup_adaptation(self):
        m, p = self.model, self.params
        if m is None:
            self._fail("needs a regressor model (regressor(qa, va, aa) -> Y (n_act, n_p) and p0; see "
                       "parallel_dyn.regressor.ClosedChainRegressorModel / FunctionRegressorModel)")
        if not isinstance(m, RegressorModel):
            self._fail(f"model must have a method regressor(qa, va, aa) -> Y and an attribute p0; got "
                       f"{type(m).__name__} (wrap functions in FunctionRegressorModel)")
        p0 = np.asarray(m.p0, dtype=float)
        if p0.ndim != 1 or p0.size == 0 or not np.all(np.isfinite(p0)):
            self._fail(f"model.p0 must be a non-empty finite vector, got shape {p0.shape}")
        n_p = self.n_p = p0.size
        try:
            self.Gamma = as_matrix(p.Gamma, n_p, f"Gamma [adaptation gain, n_p = {n_p}]", kind="psd")
            self.p_hat0 = p0.copy() if p.p_hat0 is None else as_vector(p.p_hat0, n_p, "p_hat0")
            self.p_min = np.full(n_p, -np.inf) if p.p_min is None else _bound(p.p_min, n_p, "p_min")
            self.p_max = np.full(n_p, np.inf) if p.p_max is None else _bound(p.p_max, n_p, "p_max")
        except InputError as exc:
            self._fail(str(exc))
        if np.any(self.p_min >= self.p_max):
            self._fail("p_min must be < p_max component-wise")
        if np.any(self.p_hat0 < self.p_min) or np.any(self.p_hat0 > self.p_max):
            self._fail("p_hat0 (default model.p0) lies outside [p_min, p_max]")
        self._bounded = bool(np.isfinite(self.p_min).any() or np.isfinite(self.p_max).any())
        self._adaptive = bool(np.any(self.Gamma))
        self._sl = getattr(m, "regressor_sl", None)
        self.p_hat = self.p_hat0.copy()
        self._zero = np.zeros(self.n_act)
        self._eye = np.eye(self.n_act)
        self.e = np.zeros(self.n_act)
        self.ed = np.zeros(self.n_act)

    def _reset_adaptation(self):
        self.p_hat[:] = self.p_hat0
        self.e[:] = 0.0
        self.ed[:] = 0.0

    def _Y(self, qa, va, aa, fn=None):
        Y = np.asarray((fn or self.model.regressor)(qa, va, aa), dtype=float)
        if Y.shape != (self.n_act, self.n_p):
            self._fail(f"regressor model returned shape {Y.shape}; expected ({self.n_act}, {self.n_p})")
        if not np.isfinite(Y).all():
            self._fail("regressor model returned non-finite values")
        return Y

    def _Y_sl(self, qa, va, va_r, aa_r):
        """Slotine-Li regressor: the model's regressor_sl, else the polarisation of regressor
        (exact for a Lagrangian model; parallel_dyn.regressor module doc)."""
        if self._sl is not None:
            Y = np.asarray(self._sl(qa, va, va_r, aa_r), dtype=float)
            if Y.shape != (self.n_act, self.n_p) or not np.isfinite(Y).all():
                self._fail(f"regressor_sl returned shape {Y.shape} or non-finite values; expected "
                           f"finite ({self.n_act}, {self.n_p})")
            return Y
        Y = self._Y(qa, self._zero, aa_r)
        Y += 0.25 * (self._Y(qa, va + va_r, self._zero) - self._Y(qa, va - va_r, self._zero))
        return Y

    def _adapt(self, Yt_s):
        """p_hat += dt Gamma Yt_s, then clip to [p_min, p_max]."""
        if not self._adaptive:
            return
        self.p_hat += self.dt * (self.Gamma @ Yt_s)
        if self._bounded:
            np.clip(self.p_hat, self.p_min, self.p_max, out=self.p_hat)

    def _errors(self, qa, va, ref):
        np.subtract(ref.qa, qa, out=self.e)
        np.subtract(ref.va, va, out=self.ed)


def _bound(value, n, what):
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise InputError(f"{what}: expected a scalar or a vector of length {n}, got shape {a.shape}")
    if np.any(np.isnan(a)):
        raise InputError(f"{what}: NaN entries")
    return a.copy()
