"""Sliding-mode tracking in task space: a boundary-layer law and a super-twisting variant, on the
nominal model's task-space dynamics at the measured state.

Both need a task-space reference (ref.x, ref.xd, ref.xdd) and a model with
`task_dynamics(qa, va) -> (x, xd, M_x, mu, p, J)` (the task pose and velocity by forward kinematics of
the measurement and the task-space model tau_a = J^T (M_x xdd + mu + p), e.g.
`nominal.ClosedChainModel`) and `task_error(x, x_ref)` (angles wrapped).

Error convention (spec 01 §14): e = x_d - x, ed = xd_d - xd (desired minus actual), angles wrapped;
the sliding variable is s = ed + Lambda e [m/s, rad/s].

Lyapunov argument (boundary-layer law). Let the plant's task dynamics be M_x xdd + C_x xd + g_x = F + w
(F = J^-T tau_a the commanded task wrench, w the external and unmodelled wrench) with M_x symmetric
positive definite and M_x' - 2 C_x skew-symmetric. With the reference velocity xd_r = xd_d + Lambda e,
s = xd_r - xd and V = 1/2 s^T M_x s >= 0,

    V' = s^T (M_x xdd_r + C_x xd_r + g_x - F - w)
       = s^T (Delta - K sat(s / phi)),    Delta = (M_x - M̂_x) xdd_r + C_x xd_r - mû + g_x - p̂ - w,

for F = M̂_x xdd_r + mû + p̂ + K sat(s / phi) (the nominal equivalent control plus the switching term).
If every gain exceeds the bound of its component of the uncertainty, K_i >= |Delta_i| + eta_i with
eta_i > 0, then wherever every |s_i| >= phi_i (outside the boundary layer) V' <= -sum_i eta_i |s_i| < 0:
s reaches the layer |s_i| <= phi_i in finite time and stays near it, and there e = (p + Lambda)^-1 s
is bounded by phi / Lambda per coordinate (|e_i| <= phi_i / lambda_i for a diagonal Lambda, once the
transient has died). Inside the layer the law is a high-gain linear feedback K / phi on s.

Super-twisting variant: the switching term becomes M̂_x (k1 |s|^1/2 sgn(s) + z), z' = k2 sgn(s)
(componentwise, acceleration units): continuous in s, with an integral part that cancels a
slowly varying uncertainty; with a decoupled plant and |d/dt (M_x^-1 Delta)_i| <= L_i, Levant's gains
k1 = 1.5 sqrt(L), k2 = 1.1 L give s = s' = 0 in finite time.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import Controller, as_vector, register
from .sliding_mode import SlidingModeParams, boundary_layer_gains, surface_slope, switching_term


class _TaskLaw(Controller):
    """Shared part: the model check, the sliding variable and the equivalent control."""

    needs_model = True

    def _setup(self):
        if not (hasattr(self.model, "task_dynamics") and hasattr(self.model, "task_error")):
            raise InputError(f"controller {self.name!r} needs a model with task_dynamics(qa, va) and "
                             "task_error(x, x_ref) (e.g. nominal.ClosedChainModel)")
        self.Lambda = surface_slope(self.params, self.n_act)
        self._s = np.zeros(self.n_act)
        self._e = np.zeros(self.n_act)

    def _equivalent(self, qa, va, ref):
        """(M̂_x, J, nominal task wrench of the reference dynamics) and s, e in self._s, self._e."""
        if ref.x is None:
            raise InputError(f"controller {self.name!r} needs a task-space reference (x, xd, xdd)")
        x, xd, Mx, mu, p, J = self.model.task_dynamics(qa, va)
        self._e[:] = -self.model.task_error(x, ref.x)
        ed = ref.xd - xd
        self._s[:] = ed + self.Lambda @ self._e
        return Mx, J, Mx @ (ref.xdd + self.Lambda @ ed) + mu + p

    def _signals(self):
        return {"s": self._s, "e_task": self._e}


@dataclass
class TaskSlidingModeParams(SlidingModeParams):
    """s = ed + Lambda e; F = M̂_x (xdd_d + Lambda ed) + mû + p̂ + K sat(s / phi); tau = J^T F.

    Lambda [1/s]: sliding-surface slope (scalar, vector or symmetric PD matrix), per task coordinate;
    K [N or N m]: switching gain per task coordinate (scalar or vector, >= 0): above the bound of the
    uncertainty's component (module docstring);
    phi [m/s or rad/s]: boundary-layer width per task coordinate (scalar or vector, > 0).
    Inside the layer the law is a linear feedback K / phi on s: at control period dt it is stable only
    while K_i / (phi_i M_x,ii) stays well below 2 / dt (M_x,ii the task inertia of the coordinate, e.g.
    0.1 kg m^2 for a platform's roll); the defaults (K / phi = 10) are meant to be safe, not robust.
    (The checks are sliding_mode's, per task coordinate instead of per joint.)"""

    Lambda: object = 40.0
    K: object = 5.0
    phi: object = 0.5


@register
class TaskSlidingMode(_TaskLaw):
    """Task-space sliding mode with a boundary layer (saturation instead of sign)."""

    name = "task_sliding_mode"
    Params = TaskSlidingModeParams

    def _setup(self):
        super()._setup()
        self.K, self.phi = boundary_layer_gains(self.params, self.n_act)

    def reset(self):
        self._s[:] = 0.0
        self._e[:] = 0.0

    def _compute(self, t, qa, va, ref):
        Mx, J, F = self._equivalent(qa, va, ref)
        F += switching_term(self.K, self._s, self.phi)
        np.dot(J.T, F, out=self._tau)
        return self._tau


@dataclass
class TaskSuperTwistingParams:
    """s = ed + Lambda e; F = M̂_x (xdd_d + Lambda ed + k1 |s|^1/2 sgn(s) + z) + mû + p̂, z' = k2 sgn(s)
    (z integrated at the control period, from 0); tau = J^T F.

    Lambda [1/s] as in task_sliding_mode; k1 [(m/s)^1/2 / s or (rad/s)^1/2 / s] and k2 [m/s^3 or
    rad/s^3]: the super-twisting gains per task coordinate (scalar or vector, > 0)."""

    Lambda: object = 40.0
    k1: object = 30.0
    k2: object = 2000.0

    def validate(self, n_act: int, dt: float) -> None:
        surface_slope(self, n_act)
        twisting_gains(self, n_act)


def twisting_gains(params, n: int):
    """(k1, k2) of super-twisting params as (n,) vectors > 0 (the check of `validate` and the conversion
    of `_setup` in one place)."""
    return (as_vector(params.k1, n, "k1 [super-twisting gain]", positive=True),
            as_vector(params.k2, n, "k2 [super-twisting gain]", positive=True))


@register
class TaskSuperTwisting(_TaskLaw):
    """Task-space super-twisting sliding mode (second order, continuous command)."""

    name = "task_super_twisting"
    Params = TaskSuperTwistingParams

    def _setup(self):
        super()._setup()
        self.k1, self.k2 = twisting_gains(self.params, self.n_act)
        self._z = np.zeros(self.n_act)

    def reset(self):
        self._s[:] = 0.0
        self._e[:] = 0.0
        self._z[:] = 0.0

    def _compute(self, t, qa, va, ref):
        Mx, J, F = self._equivalent(qa, va, ref)
        sgn = np.sign(self._s)
        F += Mx @ (self.k1 * np.sqrt(np.abs(self._s)) * sgn + self._z)
        self._z += self.dt * self.k2 * sgn  # after use: z at step k integrates sgn(s) up to step k - 1
        np.dot(J.T, F, out=self._tau)
        return self._tau

    def _signals(self):
        return {**super()._signals(), "z": self._z}
