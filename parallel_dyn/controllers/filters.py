"""Discrete filters and projection operators used by the adaptive controllers.

- `LowPassFilter`: a SISO transfer function num(s)/den(s), discretised exactly by zero-order hold
  (`zoh_state_space`, once at construction) and applied independently to n channels.
- `proj`, `proj_box`: the Hovakimyan-Cao projection operator (spec 01 §8) and its per-component form;
  `proj_update` is the forward-Euler estimate update used by the L1 controllers.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError


def zoh_state_space(num, den, dt):
    """(Ad, Bd, Cd, Dd) of num(s)/den(s) in controllable canonical form, discretised by zero-order hold
    at period dt [s]: scipy.signal.tf2ss then cont2discrete(method="zoh"), the same arithmetic (a test
    checks they are bitwise equal) with scipy.linalg.expm only, whose import costs a fraction of
    scipy.signal's (about 1 s of CPU at every command's start here)."""
    from scipy.linalg import expm  # scipy.linalg: 0.3 s to import, only a filter's construction needs it
    num, den = np.divide(num, den[0]), np.divide(den, den[0])  # float arrays, den monic
    K = len(den)
    num = np.concatenate([np.zeros(K - len(num)), num])
    D = np.array([[num[0]]])
    if K == 1:  # a pure gain: one idle state, as tf2ss gives
        A, B, C = np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1))
    else:
        A = np.vstack([-den[None, 1:], np.eye(K - 2, K - 1)])
        B = np.eye(K - 1, 1)
        C = num[None, 1:] - np.outer(num[:1], den[1:])
    n = A.shape[0]
    em = np.vstack([np.hstack([A, B]), np.zeros((1, n + 1))])
    ms = expm(dt * em)[:n, :]
    return ms[:, :n], ms[:, n:], C, D


class LowPassFilter:
    """y = C(s) u on each of `n` channels, C(s) = num(s)/den(s) (coefficients in descending powers of s).

    Exact ZOH discretisation at period dt [s]: x[k+1] = Ad x[k] + Bd u[k], y[k] = Cd x[k] + Dd u[k],
    so that for an input held constant over each period the outputs equal the continuous response at
    the sampling instants. The state starts at zero. C(s) must be proper with all poles in the open
    left half plane.

        f = LowPassFilter([144.0], [1.0, 21.6, 144.0], n=4, dt=1e-4)   # wn = 12 rad/s, zeta = 0.9
        y = f.step(u)
    """

    def __init__(self, num, den, n: int, dt: float):
        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        den = np.trim_zeros(den, "f")
        num = np.trim_zeros(num, "f")
        if den.size == 0 or num.size == 0 or not (np.isfinite(num).all() and np.isfinite(den).all()):
            raise InputError(f"filter: invalid transfer function num={num.tolist()}, den={den.tolist()}")
        if num.size > den.size:
            raise InputError(f"filter: improper transfer function (numerator degree {num.size - 1} > "
                             f"denominator degree {den.size - 1})")
        poles = np.roots(den)
        if poles.size and poles.real.max() >= 0:
            raise InputError(f"filter: unstable or marginally stable continuous poles {poles.tolist()}")
        if dt <= 0 or not np.isfinite(dt):
            raise InputError(f"filter: dt must be > 0, got {dt!r}")
        self.num, self.den, self.n, self.dt = num, den, int(n), float(dt)
        self.poles = poles
        Ad, Bd, Cd, Dd = zoh_state_space(num, den, dt)
        self.Ad = np.ascontiguousarray(Ad)
        self.Bd = np.ascontiguousarray(Bd[:, 0])
        self.Cd = np.ascontiguousarray(Cd[0, :])
        self.Dd = float(Dd[0, 0])
        nx = self.Ad.shape[0]
        self.x = np.zeros((nx, self.n))  # one column per channel
        self._tmp = np.zeros((nx, self.n))
        self.y = np.zeros(self.n)

    @property
    def order(self) -> int:
        return self.Ad.shape[0]

    def reset(self) -> None:
        """Zero the filter state."""
        self.x[:] = 0.0
        self.y[:] = 0.0

    def output(self) -> np.ndarray:
        """Current output Cd x (valid before `step` for a strictly proper filter: Dd = 0)."""
        np.dot(self.Cd, self.x, out=self.y)
        return self.y

    def step(self, u) -> np.ndarray:
        """Feed u[k] (n,), return y[k] = Cd x[k] + Dd u[k] and advance the state to x[k+1].

        The returned array is an internal buffer, overwritten by the next call."""
        np.dot(self.Cd, self.x, out=self.y)
        if self.Dd:
            self.y += self.Dd * u
        np.dot(self.Ad, self.x, out=self._tmp)
        np.multiply.outer(self.Bd, u, out=self.x)
        self.x += self._tmp
        return self.y

    def dc_gain(self) -> float:
        """Discrete DC gain Cd (I - Ad)^-1 Bd + Dd (equals C(0) for an exact ZOH discretisation)."""
        if self.den.size == 1:  # a pure gain: its idle state (Ad = 1, Bd = Cd = 0) makes I - Ad singular
            return self.Dd
        return float(self.Cd @ np.linalg.solve(np.eye(self.order) - self.Ad, self.Bd) + self.Dd)

    def continuous_poles(self) -> np.ndarray:
        """Roots of den(s) [rad/s]."""
        return self.poles.copy()

    def discrete_poles(self) -> np.ndarray:
        """Eigenvalues of Ad (= exp(continuous poles * dt) for ZOH)."""
        return np.linalg.eigvals(self.Ad)


# --- projection operators -------------------------------------------------------------------------------

def proj(theta: np.ndarray, y: np.ndarray, theta_max: float, eps: float = 0.1) -> np.ndarray:
    """Hovakimyan-Cao projection Proj(theta, y) for the ball ||theta||_2 <= theta_max.

    Convex function f(theta) = ((eps + 1) ||theta||^2 - theta_max^2) / (eps theta_max^2): f <= 0 on the
    inner ball of radius theta_max / sqrt(1 + eps), f = 1 on the bound ||theta|| = theta_max. Returns y
    unchanged when f <= 0 or y points inward (y . grad f <= 0); otherwise removes the fraction f of
    the component of y along grad f (so the update is tangent at the bound). Returns a new array.
    """
    tmax2 = theta_max * theta_max
    nt2 = float(theta @ theta)
    f = ((eps + 1.0) * nt2 - tmax2) / (eps * tmax2)
    if f <= 0.0:
        return y.copy()
    # grad f is parallel to theta: the projection only needs the direction theta / ||theta||
    ty = float(theta @ y)
    if ty <= 0.0:
        return y.copy()
    return y - (f * ty / nt2) * theta


def proj_box(theta: np.ndarray, y: np.ndarray, theta_max, eps: float = 0.1) -> np.ndarray:
    """Per-component projection for the box |theta_i| <= theta_max_i (scalar or vector bound).

    The same operator as `proj` applied to each component as a 1-D estimate:
    f_i = ((eps + 1) theta_i^2 - theta_max_i^2) / (eps theta_max_i^2); y_i -> y_i (1 - f_i) where
    f_i > 0 and y_i theta_i > 0. Returns a new array.
    """
    tmax2 = np.square(theta_max)
    f = ((eps + 1.0) * theta * theta - tmax2) / (eps * tmax2)
    out = y.copy()
    mask = (f > 0.0) & (theta * y > 0.0)
    out[mask] *= 1.0 - f[mask]
    return out


def proj_update(theta: np.ndarray, y: np.ndarray, gain_dt: float, theta_max, eps: float = 0.1,
                kind: str = "norm") -> None:
    """In place: theta += gain_dt * Proj(theta, y), then clip theta to the bound.

    Forward Euler of d theta/dt = gain Proj(theta, y). The continuous-time operator keeps
    ||theta|| <= theta_max; a finite step with a large gain (Sigma dt = 100 at Table 3 values) can step
    past it, so the result is radially (kind="norm") or per component (kind="box") clipped back onto
    the bound set {f <= 1}.
    """
    if kind == "norm":
        theta += gain_dt * proj(theta, y, theta_max, eps)
        nt = float(np.sqrt(theta @ theta))
        if nt > theta_max:
            theta *= theta_max / nt
    else:
        theta += gain_dt * proj_box(theta, y, theta_max, eps)
        np.clip(theta, -theta_max, theta_max, out=theta)
