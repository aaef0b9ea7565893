"""Adaptive computed torque (Craig, Hsu & Sastry 1987; spec 01 §14.3), on a regressor model
(adaptive_base.py). Error convention: e = qa_d - qa, ed = va_d - va."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .adaptive_base import RegressorAdaptive, validate_adaptation
from .base import as_vector, choice, positive_scalar, register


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
        act_gains(self, n_act, dt)
        validate_adaptation(self)


def act_gains(p, n: int, dt: float):
    """(Kp, Kd, Psi, accel_cutoff) of p (an AdaptiveComputedTorqueParams) checked for n joints at the
    period dt: the gains as length-n vectors, the cutoff [Hz] a float. The check of `validate` and the
    conversion of `_setup` in one place (the adaptation's parameters: validate_adaptation)."""
    Kp = as_vector(p.Kp, n, "Kp", positive=True)
    Kd = as_vector(p.Kd, n, "Kd", positive=True)
    Psi = as_vector(p.Psi, n, "Psi", positive=True)
    if np.any(Psi >= Kd):
        raise InputError(f"Psi must be < Kd on every axis (strict positive realness of "
                         f"(s + Psi)/(s^2 + Kd s + Kp)); got Psi={Psi.tolist()}, Kd={Kd.tolist()}")
    choice(p.accel, ("auto", "measured", "estimated"), "accel")
    fc = positive_scalar(p.accel_cutoff, "accel_cutoff [Hz]")
    if fc >= 0.5 / dt:
        raise InputError(f"accel_cutoff [Hz] must be below the Nyquist frequency {0.5 / dt:.6g} Hz, got {fc}")
    return Kp, Kd, Psi, fc


@register
class AdaptiveComputedTorque(RegressorAdaptive):
    """Adaptive computed torque (Craig-Hsu-Sastry). Regressor calls per sample: Y(q, qd, 0), Y(q, 0, 0)
    and Y(q, 0, e_i) for each actuator (M_hat column i = (Y(q, 0, e_i) - Y(q, 0, 0)) p_hat)."""

    name = "adaptive_computed_torque"
    Params = AdaptiveComputedTorqueParams

    def _setup(self):
        p, n = self.params, self.n_act
        self.Kp, self.Kd, self.Psi, fc = act_gains(p, n, self.dt)
        self._alpha = math.exp(-2.0 * math.pi * fc * self.dt)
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
            from scipy import linalg  # scipy.linalg: 0.3 s to import, kept off every command's start (0.8 us here)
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
