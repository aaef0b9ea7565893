"""Adaptive joint-space laws of spec 01 §14 (reference forms, non-seed): adaptive computed torque,
desired-compensation adaptive (Sadegh-Horowitz), Slotine-Li, and MRAC with adaptive PD gains.

Error convention (as in classical.py, spec 01 §14): e = qa_d - qa, ed = va_d - va.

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

import math
from dataclasses import dataclass
from typing import Callable, ClassVar, Protocol, runtime_checkable

import numpy as np
from scipy import linalg

from ..errors import InputError
from .base import Controller, as_matrix, as_vector, choice, positive_scalar, register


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


# --- shared parameter checks ----------------------------------------------------------------------------

def _any_size_gain(value, what: str, kind: str = "psd") -> None:
    """Check a gain whose size is only known with the model (scalar, vector or square matrix)."""
    a = np.asarray(value, dtype=float) if not isinstance(value, str) else None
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


def _validate_adaptation(p) -> None:
    _any_size_gain(p.Gamma, "Gamma [adaptation gain]")
    for name in ("p_hat0", "p_min", "p_max"):
        _any_size_vector(getattr(p, name), name)
    if p.p_hat0 is not None and not np.all(np.isfinite(np.asarray(p.p_hat0, dtype=float))):
        raise InputError("p_hat0: non-finite entries")


class _RegressorAdaptive(Controller):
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


# --- adaptive computed torque (Craig, Hsu & Sastry 1987) ------------------------------------------------

@dataclass
class AdaptiveComputedTorqueParams:
    """tau = M_hat(q)(aa_d + Kd ed + Kp e) + N_hat(q, qd) = Y(q, qd, u) p_hat,  u = aa_d + Kd ed + Kp e;
    p_hat' = Gamma W^T(q, qd, qdd) M_hat^{-1}(q) (ed + Psi e)  (spec 01 §14.3), W = Y at the measured
    acceleration.

    Kp [1/s^2], Kd [1/s], Psi [1/s]: per-joint (scalar or vector, > 0) gains of the error dynamics
        ë + Kd ė + Kp e = M_hat^{-1} W p_tilde. Psi must satisfy 0 < Psi < Kd on every axis: then
        (s + Psi)/(s^2 + Kd s + Kp) is strictly positive real and the law follows from
        V = x'Px + p_tilde' Gamma^-1 p_tilde. (Matrices are not accepted: the SPR check is per axis.)
    Gamma, p_hat0, p_min, p_max: see the module docstring.
    accel: where the measured actuated acceleration comes from: "measured" (Measurement.extra["aa"],
        required), "estimated" (first-order low-pass of the finite difference of va, cutoff
        accel_cutoff [Hz], inside the controller) or "auto" (extra["aa"] when present, else estimated).
        The estimate lags by ~1/(2 pi accel_cutoff) s; the lag biases W and the adaptation.
    accel_cutoff [Hz]: cutoff of that filter (> 0, below the Nyquist frequency 1/(2 dt)).
    The adaptation is skipped on samples where M_hat is not positive definite (counted in
    signals()["frozen"]); p_min/p_max bounds keep M_hat away from that.
    """

    Kp: object = 2500.0
    Kd: object = 100.0
    Psi: object = 20.0
    Gamma: object = 1.0
    accel: str = "auto"
    accel_cutoff: float = 100.0
    p_hat0: object = None
    p_min: object = None
    p_max: object = None

    def validate(self, n_act: int, dt: float) -> None:
        as_vector(self.Kp, n_act, "Kp", positive=True)
        Kd = as_vector(self.Kd, n_act, "Kd", positive=True)
        Psi = as_vector(self.Psi, n_act, "Psi", positive=True)
        if np.any(Psi >= Kd):
            raise InputError(f"Psi must be < Kd on every axis (strict positive realness of "
                             f"(s + Psi)/(s^2 + Kd s + Kp)); got Psi={Psi.tolist()}, Kd={Kd.tolist()}")
        choice(self.accel, ("auto", "measured", "estimated"), "accel")
        fc = positive_scalar(self.accel_cutoff, "accel_cutoff [Hz]")
        if fc >= 0.5 / dt:
            raise InputError(f"accel_cutoff [Hz] must be below the Nyquist frequency {0.5 / dt:.6g} Hz, got {fc}")
        _validate_adaptation(self)


@register
class AdaptiveComputedTorque(_RegressorAdaptive):
    """Adaptive computed torque (Craig-Hsu-Sastry). Regressor calls per sample: Y(q, qd, 0), Y(q, 0, 0)
    and Y(q, 0, e_i) for each actuator (M_hat column i = (Y(q, 0, e_i) - Y(q, 0, 0)) p_hat)."""

    name = "adaptive_computed_torque"
    Params = AdaptiveComputedTorqueParams

    def _setup(self):
        p, n = self.params, self.n_act
        self.Kp = as_vector(p.Kp, n, "Kp")
        self.Kd = as_vector(p.Kd, n, "Kd")
        self.Psi = as_vector(p.Psi, n, "Psi")
        self._alpha = math.exp(-2.0 * math.pi * float(p.accel_cutoff) * self.dt)
        self._setup_adaptation()
        self.aa_est = np.zeros(n)
        self.aa_used = np.zeros(n)
        self.M_hat = np.zeros((n, n))
        self._va_prev = np.zeros(n)

    def reset(self):
        self._reset_adaptation()
        self.aa_est[:] = 0.0
        self.aa_used[:] = 0.0
        self.M_hat[:] = 0.0
        self._first = True
        self.frozen = 0


    def _acceleration(self, va):
        if self._first:
            self._va_prev[:] = va
            self._first = False
        else:
            d = (va - self._va_prev) / self.dt
            self.aa_est *= self._alpha
            self.aa_est += (1.0 - self._alpha) * d
            self._va_prev[:] = va
        mode = self.params.accel
        if mode != "estimated" and "aa" in self._extra:
            return self._check(self._extra["aa"], 'meas.extra["aa"]')
        if mode == "measured":
            self._fail('accel="measured" needs the actuated acceleration in Measurement.extra["aa"]')
        return self.aa_est

    def _compute(self, t, qa, va, ref):
        self._errors(qa, va, ref)
        e, ed, z = self.e, self.ed, self._zero
        aa = self._acceleration(va)
        self.aa_used[:] = aa
        Yv = self._Y(qa, va, z)  # Coriolis + gravity regressor
        Y0 = self._Y(qa, z, z)  # gravity regressor
        R = [self._Y(qa, z, ei) - Y0 for ei in self._eye]  # inertia regressor, column by column
        ph = self.p_hat
        for i, Ri in enumerate(R):
            self.M_hat[:, i] = Ri @ ph
        u = ref.aa + self.Kd * ed + self.Kp * e
        np.dot(Yv, ph, out=self._tau)
        self._tau += self.M_hat @ u
        if self._adaptive:
            W = Yv.copy()
            for ai, Ri in zip(aa, R):
                W += ai * Ri
            try:
                c = linalg.cho_factor(self.M_hat)
            except linalg.LinAlgError:
                self.frozen += 1
            else:
                self._adapt(W.T @ linalg.cho_solve(c, ed + self.Psi * e))
        return self._tau

    def _signals(self):
        return {"p_hat": self.p_hat, "e": self.e, "aa_est": self.aa_est,
                "aa_used": self.aa_used, "M_hat": self.M_hat, "frozen": np.array([self.frozen])}


# --- desired-compensation adaptive law (Sadegh & Horowitz 1990) -----------------------------------------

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
        as_matrix(self.Kp, n_act, "Kp")
        as_matrix(self.Kv, n_act, "Kv")
        as_matrix(self.lam, n_act, "lam", kind="pd")
        try:
            k_n = float(self.k_n)
        except (TypeError, ValueError):
            raise InputError(f"k_n: expected a number >= 0, got {self.k_n!r}") from None
        if not np.isfinite(k_n) or k_n < 0:
            raise InputError(f"k_n: gains must be >= 0, got {self.k_n!r}")
        _validate_adaptation(self)


@register
class DesiredCompensationAdaptive(_RegressorAdaptive):
    """Sadegh-Horowitz desired-compensation adaptive law (DCAL). One regressor call per sample, at the
    desired state (for a closed chain the closure is solved at qa_d)."""

    name = "desired_compensation_adaptive"
    Params = DesiredCompensationParams

    def _setup(self):
        p, n = self.params, self.n_act
        self.Kp = as_matrix(p.Kp, n, "Kp")
        self.Kv = as_matrix(p.Kv, n, "Kv")
        self.lam = as_matrix(p.lam, n, "lam", kind="pd")
        self.k_n = float(p.k_n)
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


# --- Slotine & Li 1987 ---------------------------------------------------------------------------------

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
        as_matrix(self.Lambda, n_act, "Lambda", kind="pd")
        as_matrix(self.K_D, n_act, "K_D", kind="pd")
        _validate_adaptation(self)


@register
class SlotineLi(_RegressorAdaptive):
    """Slotine-Li passivity-based adaptive control (exact regressor; no acceleration measurement)."""

    name = "slotine_li"
    Params = SlotineLiParams

    def _setup(self):
        p, n = self.params, self.n_act
        self.Lambda = as_matrix(p.Lambda, n, "Lambda", kind="pd")
        self.K_D = as_matrix(p.K_D, n, "K_D", kind="pd")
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


# --- MRAC with adaptive PD gains (Nguyen et al. 1993, after Seraji 1989) -------------------------------

@dataclass
class MRACAdaptivePDParams:
    """tau_i = Kp_i(t) e_i + Kd_i(t) ed_i + d_i(t) per axis (spec 01 §14.1), model-free.

    Reference model of each axis' error: ë + 2 zeta wn ė + wn^2 e = 0, A_m = [[0, 1], [-wn^2, -2 zeta wn]].
    Lyapunov weighting (Seraji 1989, the scheme of Nguyen et al.): P from A_m' P + P A_m =
    -diag(q_e, q_ed), weighted error r_i = P12 e_i + P22 ed_i = B' P x (B = [0, 1]'), and

        d_i' = delta r_i,  Kp_i' = alpha r_i e_i - sigma (Kp_i - Kp0_i),  Kd_i' = beta r_i ed_i - sigma (Kd_i - Kd0_i)

    (gradient of V = x'Px + adaptation errors^2 / gains under Seraji's slowly-varying-plant assumption;
    no global proof for the coupled nonlinear plant). d_i is an adaptive bias (gravity, friction).
    Gains are clipped to [0, Kp_max], [0, Kd_max] after each Euler step; sigma is a leakage.

    wn [rad/s] (> 0), zeta [-] (> 0): reference model, scalar or per-joint vector.
    q_e, q_ed: Lyapunov weights (> 0, scalar or vector); q_e default None = wn^2, which gives
        r = (ed + zeta wn e) / (2 zeta wn) for q_ed = 1.
    Kp0 [N*m/rad or N/m], Kd0 [N*m*s/rad or N*s/m], d0 [N*m or N]: initial gains/bias (>= 0 for gains).
    alpha, beta, delta: adaptation gains (>= 0, scalar or vector); all zero = fixed PD.
    sigma [1/s] (>= 0): leakage toward Kp0, Kd0. Kp_max, Kd_max: upper gain bounds (> 0, may be inf).
    """

    wn: object = 20.0
    zeta: object = 1.0
    q_e: object = None
    q_ed: object = 1.0
    Kp0: object = 100.0
    Kd0: object = 10.0
    d0: object = 0.0
    alpha: object = 1e5
    beta: object = 1e4
    delta: object = 1e3
    sigma: float = 0.0
    Kp_max: object = np.inf
    Kd_max: object = np.inf

    def validate(self, n_act: int, dt: float) -> None:
        n = n_act
        as_vector(self.wn, n, "wn [rad/s]", positive=True)
        as_vector(self.zeta, n, "zeta", positive=True)
        if self.q_e is not None:
            as_vector(self.q_e, n, "q_e", positive=True)
        as_vector(self.q_ed, n, "q_ed", positive=True)
        as_vector(self.Kp0, n, "Kp0", nonneg=True)
        as_vector(self.Kd0, n, "Kd0", nonneg=True)
        as_vector(self.d0, n, "d0")
        for name in ("alpha", "beta", "delta"):
            as_vector(getattr(self, name), n, name, nonneg=True)
        try:
            sig = float(self.sigma)
        except (TypeError, ValueError):
            raise InputError(f"sigma: expected a number >= 0, got {self.sigma!r}") from None
        if not np.isfinite(sig) or sig < 0:
            raise InputError(f"sigma: must be a finite number >= 0, got {self.sigma!r}")
        for name, k0 in (("Kp_max", self.Kp0), ("Kd_max", self.Kd0)):
            try:
                b = np.asarray(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                b = np.full(0, np.nan)
            b = np.full(n, float(b)) if b.ndim == 0 else b
            if b.shape != (n,) or np.any(np.isnan(b)) or np.any(b <= 0):
                raise InputError(f"{name}: expected a scalar or a length-{n} vector of values > 0 (inf allowed)")
            if np.any(as_vector(k0, n, "initial gain") > b):
                raise InputError(f"{name}: initial gain above its bound")


@register
class MRACAdaptivePD(Controller):
    """Model-reference adaptive PD (Nguyen et al. 1993 / Seraji 1989), decentralised per axis; no model."""

    name = "mrac_adaptive_pd"
    Params = MRACAdaptivePDParams

    def _setup(self):
        p, n = self.params, self.n_act
        wn = as_vector(p.wn, n, "wn", positive=True)
        zeta = as_vector(p.zeta, n, "zeta", positive=True)
        q_e = wn**2 if p.q_e is None else as_vector(p.q_e, n, "q_e", positive=True)
        q_ed = as_vector(p.q_ed, n, "q_ed", positive=True)
        # closed form of A_m' P + P A_m = -diag(q_e, q_ed) (checked against scipy in the tests)
        self.P12 = q_e / (2.0 * wn**2)
        self.P22 = (2.0 * self.P12 + q_ed) / (4.0 * zeta * wn)
        self.P11 = 2.0 * zeta * wn * self.P12 + wn**2 * self.P22
        self.Kp0 = as_vector(p.Kp0, n, "Kp0")
        self.Kd0 = as_vector(p.Kd0, n, "Kd0")
        self.d0 = as_vector(p.d0, n, "d0")
        self.alpha = as_vector(p.alpha, n, "alpha")
        self.beta = as_vector(p.beta, n, "beta")
        self.delta = as_vector(p.delta, n, "delta")
        self.sigma = float(p.sigma)
        self.Kp_max = np.broadcast_to(np.asarray(p.Kp_max, dtype=float), (n,)).copy()
        self.Kd_max = np.broadcast_to(np.asarray(p.Kd_max, dtype=float), (n,)).copy()
        z = lambda: np.zeros(n)  # noqa: E731
        self.Kp, self.Kd, self.d, self.e, self.ed, self.r = z(), z(), z(), z(), z(), z()

    def reset(self):
        self.Kp[:] = self.Kp0
        self.Kd[:] = self.Kd0
        self.d[:] = self.d0
        for a in (self.e, self.ed, self.r):
            a[:] = 0.0

    def _compute(self, t, qa, va, ref):
        e, ed, r = self.e, self.ed, self.r
        np.subtract(ref.qa, qa, out=e)
        np.subtract(ref.va, va, out=ed)
        np.multiply(self.Kp, e, out=self._tau)
        self._tau += self.Kd * ed
        self._tau += self.d
        # adaptation (forward Euler), then gain bounds
        np.multiply(self.P12, e, out=r)
        r += self.P22 * ed
        dt = self.dt
        self.d += dt * self.delta * r
        self.Kp += dt * (self.alpha * r * e - self.sigma * (self.Kp - self.Kp0))
        self.Kd += dt * (self.beta * r * ed - self.sigma * (self.Kd - self.Kd0))
        np.clip(self.Kp, 0.0, self.Kp_max, out=self.Kp)
        np.clip(self.Kd, 0.0, self.Kd_max, out=self.Kd)
        return self._tau

    def _signals(self):
        return {"Kp": self.Kp, "Kd": self.Kd, "d": self.d, "r": self.r, "e": self.e}
