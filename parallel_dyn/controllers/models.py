"""The models a controller is given, as protocols both the controllers and their providers
(`parallel_dyn.nominal`, `parallel_dyn.regressor`) use: a nominal model of the actuated dynamics
tau = M(q) qdd + c + g, and a linear parametrisation tau = Y(qa, va, aa) p for the adaptive laws.
Units: qa [rad or m], va [rad/s or m/s], aa [rad/s^2 or m/s^2], tau [N m or N].
"""
from __future__ import annotations

from typing import Callable, Protocol, runtime_checkable

import numpy as np

from ..errors import InputError


# --- nominal model -------------------------------------------------------------------------------------

@runtime_checkable
class NominalModel(Protocol):
    """The controller's (possibly wrong) model of the actuated dynamics tau = M(q) qdd + c + g.

    dynamics(qa, va) -> (M (n,n), c (n,) = C(q, qd) qd, g (n,)), all in actuated coordinates.
    Optional: set_base_acceleration(a), a (3,) [m/s^2] world frame: use gravity g0 - a from now on (the
    simulator calls it every period of a moving-base run; `nominal.ClosedChainModel` has it).
    """

    def dynamics(self, qa: np.ndarray, va: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


class FunctionModel:
    """`NominalModel` from a function fn(qa, va) returning (M, c, g) or an object with .M, .c, .g
    (e.g. `parallel_dyn.dynamics.ActuatedModel`)."""

    def __init__(self, fn: Callable):
        if not callable(fn):
            raise InputError(f"FunctionModel needs a callable fn(qa, va), got {type(fn).__name__}")
        self.fn = fn

    def dynamics(self, qa, va):
        out = self.fn(qa, va)
        if hasattr(out, "M"):
            return out.M, out.c, out.g
        M, c, g = out
        return M, c, g


# --- regressor models ----------------------------------------------------------------------------------

@runtime_checkable
class RegressorModel(Protocol):
    """The controller's linear parametrisation of the actuated dynamics, in actuated coordinates.

    regressor(qa, va, aa) -> Y (n_act, n_p) with tau_a = Y p for the motion (qa, va, aa);
    p0: nominal parameter vector (n_p,).
    Optional: regressor_sl(qa, va, va_r, aa_r) -> Y_SL (n_act, n_p), Y_SL p = M aa_r + C(qa, va) va_r + g
    (Slotine-Li form); `slotine_li` falls back on the polarisation of `regressor` when it is absent.
    Implementations: `FunctionRegressorModel` (here), `parallel_dyn.regressor.ClosedChainRegressorModel`.
    """

    p0: np.ndarray

    def regressor(self, qa: np.ndarray, va: np.ndarray, aa: np.ndarray) -> np.ndarray: ...


class FunctionRegressorModel:
    """`RegressorModel` from fn(qa, va, aa) -> Y (n_act, n_p) and nominal parameters p0; optional
    fn_sl(qa, va, va_r, aa_r) -> Y_SL."""

    def __init__(self, fn: Callable, p0, fn_sl: Callable | None = None):
        if not callable(fn):
            raise InputError(f"FunctionRegressorModel needs a callable fn(qa, va, aa), got {type(fn).__name__}")
        if fn_sl is not None and not callable(fn_sl):
            raise InputError(f"FunctionRegressorModel: fn_sl must be callable, got {type(fn_sl).__name__}")
        p0 = np.asarray(p0, dtype=float)
        if p0.ndim != 1 or p0.size == 0 or not np.all(np.isfinite(p0)):
            raise InputError(f"FunctionRegressorModel: p0 must be a non-empty finite vector, got shape {p0.shape}")
        self.fn, self.p0 = fn, p0.copy()
        if fn_sl is not None:
            self.regressor_sl = fn_sl

    def regressor(self, qa, va, aa):
        return self.fn(qa, va, aa)
