"""Model-reference adaptive PD (Nguyen et al. 1993, after Seraji 1989; spec 01 §14.1): decentralised
per axis, model-free. Error convention: e = qa_d - qa, ed = va_d - va."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import Controller, as_vector, register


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
        mrac_gains(self, n_act)


def mrac_gains(p, n: int) -> dict:
    """The parameters of p (an MRACAdaptivePDParams) converted for n axes: wn, zeta, q_e (wn^2 when
    None), q_ed, Kp0, Kd0, d0, alpha, beta, delta as length-n vectors, sigma a float, Kp_max, Kd_max
    length-n vectors (inf allowed). The check of `validate` and the conversion of `_setup` in one place."""
    g = {"wn": as_vector(p.wn, n, "wn [rad/s]", positive=True),
         "zeta": as_vector(p.zeta, n, "zeta", positive=True)}
    g["q_e"] = g["wn"] ** 2 if p.q_e is None else as_vector(p.q_e, n, "q_e", positive=True)
    g["q_ed"] = as_vector(p.q_ed, n, "q_ed", positive=True)
    g["Kp0"] = as_vector(p.Kp0, n, "Kp0", nonneg=True)
    g["Kd0"] = as_vector(p.Kd0, n, "Kd0", nonneg=True)
    g["d0"] = as_vector(p.d0, n, "d0")
    for name in ("alpha", "beta", "delta"):
        g[name] = as_vector(getattr(p, name), n, name, nonneg=True)
    try:
        g["sigma"] = float(p.sigma)
    except (TypeError, ValueError):
        raise InputError(f"sigma: expected a number >= 0, got {p.sigma!r}") from None
    if not np.isfinite(g["sigma"]) or g["sigma"] < 0:
        raise InputError(f"sigma: must be a finite number >= 0, got {p.sigma!r}")
    for name, k0 in (("Kp_max", g["Kp0"]), ("Kd_max", g["Kd0"])):
        try:
            b = np.array(getattr(p, name), dtype=float)
        except (TypeError, ValueError):
            b = np.full(0, np.nan)
        b = np.full(n, float(b)) if b.ndim == 0 else b
        if b.shape != (n,) or np.any(np.isnan(b)) or np.any(b <= 0):
            raise InputError(f"{name}: expected a scalar or a length-{n} vector of values > 0 (inf allowed)")
        if np.any(k0 > b):
            raise InputError(f"{name}: initial gain above its bound")
        g[name] = b
    return g


@register
class MRACAdaptivePD(Controller):
    """Model-reference adaptive PD (Nguyen et al. 1993 / Seraji 1989), decentralised per axis; no model."""

    name = "mrac_adaptive_pd"
    Params = MRACAdaptivePDParams

    def _setup(self):
        n = self.n_act
        g = mrac_gains(self.params, n)
        wn, zeta, q_e, q_ed = g["wn"], g["zeta"], g["q_e"], g["q_ed"]
        # closed form of A_m' P + P A_m = -diag(q_e, q_ed) (checked against scipy in the tests)
        self.P12 = q_e / (2.0 * wn**2)
        self.P22 = (2.0 * self.P12 + q_ed) / (4.0 * zeta * wn)
        self.P11 = 2.0 * zeta * wn * self.P12 + wn**2 * self.P22
        self.Kp0, self.Kd0, self.d0 = g["Kp0"], g["Kd0"], g["d0"]
        self.alpha, self.beta, self.delta, self.sigma = g["alpha"], g["beta"], g["delta"], g["sigma"]
        self.Kp_max, self.Kd_max = g["Kp_max"], g["Kd_max"]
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
