"""L1 adaptive control for parallel manipulators (spec 01 §8-10): standard (eq. 72) and extended (eq. 61).

Notation (actuated joints, n = n_act; error convention here: actual minus desired, as in eq. 48):
    r      = (va - va_d) + Lambda (qa - qa_d)                                         (48)
    tau    = [M0(qd) qdd_d + C0(qd, qd_dot) qd_dot + G0(qd)] + A_m r + Gamma_ad     (61; 72 without [.])
    closed loop written as  r_dot = A_m r + Gamma_ad - eta,  eta = theta ||r_t|| + sigma    (51, 53)
    predictor   r_hat_dot = A_m r_hat + Gamma_ad - (theta_hat ||r_t|| + sigma_hat) - K r_tilde  (55/68)
    adaptation  theta_hat_dot = Sigma Proj(theta_hat, P r_tilde ||r_t||)                   (56/69)
                sigma_hat_dot = Sigma Proj(sigma_hat, P r_tilde)                           (57/70)
    filter      Gamma_ad = C(s) eta_hat,  eta_hat = theta_hat ||r_t|| + sigma_hat          (58/71)
with r_tilde = r_hat - r, r_hat(0) = r(0), A_m^T P + P A_m = -Q and ||r_t|| = ||r_t||_Loo.

Signs: A_m is Hurwitz, so A_m r = A_m (e_dot + Lambda e) is a negative (stabilising) feedback on
e = qa - qa_d; Gamma_ad enters tau with a + sign and cancels eta in (51). In the predictor, a positive
r_tilde raises sigma_hat (Sigma P > 0), which lowers r_hat_dot: the estimate loop is stable
(Lyapunov V = r_tilde' P r_tilde + |theta_tilde|^2 / Sigma + |sigma_tilde|^2 / Sigma).

Discretisation at the control period dt: C(s) exactly by ZOH (`LowPassFilter`), predictor and
adaptation by forward Euler; estimates are clipped to their bounds after each Euler step.

Limits of the Table 3 gains (our analysis, not in the chapter):
- The theta channel adapts with gain Sigma P ||r_t||^2; its Euler iteration is stable only while
  Sigma lambda(P) ||r_t||^2 dt < lambda(K - A_m), i.e. ||r_t|| < ~27 rad/s at Table 3 values and
  dt = 1e-4 s (|q - qd| < ~0.04 rad with Lambda = 650). Beyond that theta_hat chatters between its
  bounds; with r_norm="running_max" this persists once the bound was exceeded.
- A_m r is added to a torque without an inertia: the loop relies on Gamma_ad to cancel the
  (I - M^-1)(A_m r + Gamma_ad) part of eta (eq. 63). A linearised check on a decoupled plant
  M = m I (theta_hat ||r_t|| with the norm frozen) is stable for m below ~0.27 kg m^2 (the actuated
  inertia of spec 01's robot is 0.02-0.08 kg m^2) and unstable above ~1.4 kg m^2 even without the
  theta channel.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import Controller, as_matrix, as_vector, choice, positive_scalar, register
from .filters import LowPassFilter, proj_update


@dataclass
class L1Params:
    """Parameters of the L1 controllers; defaults are Table 3 of spec 01 §10.

    Lambda [1/s]: position-error weight in r (scalar, vector or symmetric PD matrix). Table 3 prints
        "10 x diag(65, 65, 65, 65)", read as a plain factor 10: Lambda = 650 I (spec 01 §10 note;
        65 I or 6.5 I cannot be excluded).
    A_m [N*m*s/rad]: desired transient matrix, Hurwitz (scalar, vector or matrix); Table 3: -6 I.
        A_m r is added directly to the torque (the L1 form absorbs the inertia into eta).
    theta_max [N*m/(rad/s)], sigma_max [N*m]: bounds on theta_hat, sigma_hat (Table 3: 50, 30). With
        projection="norm" they bound the Euclidean norm of the vector (scalar); with "box" each
        component (scalar or per-joint vector).
    Sigma [-]: adaptation gain, scalar > 0 (Table 3 "106" read as 1e6).
    K [1/s]: predictor noise-rejection gain, symmetric PSD (Table 3 "103 x diag(6,..)" read as 6000 I).
    C_num, C_den: low-pass C(s) = C_num(s)/C_den(s), descending powers of s, applied per joint;
        strictly proper, stable, C(0) = 1. Table 3: 144 / (s^2 + 21.6 s + 144) (wn 12 rad/s, zeta 0.9).
    Q: symmetric PD weight of the Lyapunov equation for P (spec: not given; I -> P = I/12).
    projection: "norm" (Hovakimyan-Cao, per estimate vector) or "box" (per component).
    proj_eps: projection tolerance eps > 0 (not given in the chapter; 0.1).
    r_norm: ||r_t||_Loo as "running_max" (literal truncated norm max_{tau<=t} ||r(tau)||_inf, never
        decreases; default) or "instantaneous" (||r(t)||_inf).
    theta0, sigma0: initial estimates (scalar or vector; Table 3 / §11: zero), inside the bounds.
    """

    Lambda: object = 650.0
    A_m: object = -6.0
    theta_max: object = 50.0
    sigma_max: object = 30.0
    Sigma: float = 1e6
    K: object = 6000.0
    C_num: tuple = (144.0,)
    C_den: tuple = (1.0, 21.6, 144.0)
    Q: object = 1.0
    projection: str = "norm"
    proj_eps: float = 0.1
    r_norm: str = "running_max"
    theta0: object = 0.0
    sigma0: object = 0.0

    def validate(self, n_act: int, dt: float) -> None:
        l1_gains(self, n_act, dt)


def l1_gains(p, n: int, dt: float) -> dict:
    """The parameters of p (an L1Params) checked and converted for n joints at the period dt: Lambda,
    A_m, Q, K as (n, n) matrices, Sigma a float, theta_max and sigma_max (a float with
    projection="norm", a length-n vector with "box") and the filter C(s) (a LowPassFilter). The check
    of `validate` and the conversion of `_setup` in one place."""
    g = {"Lambda": as_matrix(p.Lambda, n, "Lambda", kind="pd")}
    g["A_m"] = A_m = as_matrix(p.A_m, n, "A_m", kind="hurwitz")
    g["Q"] = as_matrix(p.Q, n, "Q", kind="pd")
    g["K"] = K = as_matrix(p.K, n, "K", kind="psd")
    g["Sigma"] = positive_scalar(p.Sigma, "Sigma [adaptation gain]")
    positive_scalar(p.proj_eps, "proj_eps")
    choice(p.projection, ("norm", "box"), "projection")
    choice(p.r_norm, ("running_max", "instantaneous"), "r_norm")
    for bound, x0, label in ((p.theta_max, p.theta0, "theta"), (p.sigma_max, p.sigma0, "sigma")):
        what = f"{label}_max"
        if p.projection == "norm":
            b = positive_scalar(bound, f"{what} (a scalar bound on ||{label}_hat||_2 with projection='norm')")
            v = as_vector(x0, n, f"{label}0")
            if np.linalg.norm(v) > b:
                raise InputError(f"{label}0: initial estimate norm {np.linalg.norm(v):.6g} exceeds {what}={b}")
        else:
            b = as_vector(bound, n, what, positive=True)
            v = as_vector(x0, n, f"{label}0")
            if np.any(np.abs(v) > b):
                raise InputError(f"{label}0: initial estimate outside the box |{label}_i| <= {what}")
        g[what] = b
    try:
        g["filter"] = f = LowPassFilter(p.C_num, p.C_den, n, dt)
    except InputError as exc:
        raise InputError(f"C(s): {exc}") from None
    if f.num.size >= f.den.size:
        raise InputError(f"C(s) must be strictly proper (numerator degree < denominator degree); "
                         f"got num={f.num.tolist()}, den={f.den.tolist()}")
    dc = f.num[-1] / f.den[-1]
    if abs(dc - 1.0) > 1e-9:
        raise InputError(f"C(s) must have unit DC gain C(0) = 1; got C(0) = {dc:.12g}")
    rho = np.abs(np.linalg.eigvals(np.eye(n) + dt * (A_m - K))).max()
    if rho >= 1.0:
        raise InputError(f"K/A_m too large for forward Euler at dt={dt} s: the predictor-error "
                         f"iteration I + dt (A_m - K) has spectral radius {rho:.4g} >= 1")
    return g


@register
class L1Adaptive(Controller):
    """Standard L1 adaptive controller (eq. 72): tau = A_m r + Gamma_ad. No model needed."""

    name = "l1"
    Params = L1Params
    feedforward = False

    def _setup(self):
        p, n = self.params, self.n_act
        g = l1_gains(p, n, self.dt)
        self.Lambda, self.A_m, self.K = g["Lambda"], g["A_m"], g["K"]
        from scipy import linalg  # scipy.linalg: 0.3 s to import, only a law's construction needs it
        self.P = linalg.solve_continuous_lyapunov(self.A_m.T, -g["Q"])  # A_m^T P + P A_m = -Q
        self.P = 0.5 * (self.P + self.P.T)
        self.filter = g["filter"]
        self.theta_max, self.sigma_max = g["theta_max"], g["sigma_max"]
        self.gain_dt = g["Sigma"] * self.dt  # adaptation gain times the period
        self.running_norm = p.r_norm == "running_max"
        z = lambda: np.zeros(n)  # noqa: E731
        self.theta_hat, self.sigma_hat, self.eta_hat = z(), z(), z()
        self.r, self.r_hat, self.r_tilde, self.gamma_ad, self.tau_ff = z(), z(), z(), z(), z()
        self._Pr, self._y, self._dr, self._Kr = z(), z(), z(), z()
        self.r_norm_array = np.zeros(1)  # ||r_t|| as a (1,) array: logged, and written by a compiled form

    @property
    def r_norm(self) -> float:
        """||r_t||_Loo used by the last period [rad/s]."""
        return float(self.r_norm_array[0])

    @r_norm.setter
    def r_norm(self, value):
        self.r_norm_array[0] = value

    def reset(self):
        p, n = self.params, self.n_act
        self.theta_hat[:] = as_vector(p.theta0, n, "theta0")
        self.sigma_hat[:] = as_vector(p.sigma0, n, "sigma0")
        for a in (self.eta_hat, self.r, self.r_hat, self.r_tilde, self.gamma_ad, self.tau_ff):
            a[:] = 0.0
        self.filter.reset()
        self.r_norm = 0.0
        self._first = True

    def _feedforward(self, ref):
        if ref.tau_ff is not None:  # precomputed from the same nominal model on the same reference
            self.tau_ff[:] = ref.tau_ff
            return
        M0, c0, g0 = self._model(ref.qa, ref.va)  # desired quantities only (eq. 61)
        np.dot(M0, ref.aa, out=self.tau_ff)
        self.tau_ff += c0
        self.tau_ff += g0

    def _compute(self, t, qa, va, ref):
        r, r_hat, r_tilde = self.r, self.r_hat, self.r_tilde
        # r = (va - va_d) + Lambda (qa - qa_d)
        np.dot(self.Lambda, qa - ref.qa, out=r)
        r += va
        r -= ref.va
        if self._first:
            r_hat[:] = r
            self._first = False
        rn = float(np.abs(r).max())
        self.r_norm = max(self.r_norm, rn) if self.running_norm else rn
        rho = self.r_norm
        np.subtract(r_hat, r, out=r_tilde)
        # eta_hat and its filtered version; C(s) strictly proper -> Gamma_ad[k] = Cd x[k]
        np.multiply(self.theta_hat, rho, out=self.eta_hat)
        self.eta_hat += self.sigma_hat
        self.gamma_ad[:] = self.filter.step(self.eta_hat)
        # control
        tau = self._tau
        np.dot(self.A_m, r, out=tau)
        tau += self.gamma_ad
        if self.feedforward:
            self._feedforward(ref)
            tau += self.tau_ff
        # predictor (forward Euler)
        dr = self._dr
        np.dot(self.A_m, r_hat, out=dr)
        dr += self.gamma_ad
        dr -= self.eta_hat
        np.dot(self.K, r_tilde, out=self._Kr)
        dr -= self._Kr
        dr *= self.dt
        r_hat += dr
        # adaptation with projection (forward Euler + clip to the bound)
        np.dot(self.P, r_tilde, out=self._Pr)
        np.multiply(self._Pr, rho, out=self._y)
        kind, eps = self.params.projection, self.params.proj_eps
        proj_update(self.theta_hat, self._y, self.gain_dt, self.theta_max, eps, kind)
        proj_update(self.sigma_hat, self._Pr, self.gain_dt, self.sigma_max, eps, kind)
        return tau

    def _signals(self):
        out = {"theta_hat": self.theta_hat, "sigma_hat": self.sigma_hat, "gamma_ad": self.gamma_ad,
               "r": self.r, "r_hat": self.r_hat, "r_tilde": self.r_tilde, "eta_hat": self.eta_hat,
               "r_norm": self.r_norm_array}
        if self.feedforward:
            out["tau_ff"] = self.tau_ff
        return out


@register
class ExtendedL1(L1Adaptive):
    """Extended L1 adaptive controller (eq. 61): nominal inverse dynamics on the desired trajectory,
    M0(qd) qdd_d + C0(qd, qd_dot) qd_dot + G0(qd), plus the standard L1 law."""

    name = "extended_l1"
    needs_model = True
    feedforward = True
