"""Tracking-performance metrics: RMS, RMSJ / RMSC (spec 01 eqs 73-74), IAE (spec 02 §10), peak error,
control effort.

Conventions:
- An error signal `e` is an array of shape (N,) (one component) or (N, n) (n components), one row per
  sample, in SI units (m, rad, N, N m). Errors are desired minus actual (spec 01 §12); every metric
  here is sign-blind. Compute angle errors with `kinematics.task_error` (wraps roll-pitch-yaw angles).
- Time `t` is (N,) [s], strictly increasing (any spacing).
- `rms` is the standard root-mean-square over the samples, sqrt(mean(e^2)), or, given `t`, the
  time-weighted one sqrt(integral e^2 dt / (t_N - t_1)) (trapezoidal rule).
- Bad shapes, sizes, non-finite values and unknown unit names raise `errors.InputError`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError

_ANGLE = {"rad": 1.0, "deg": 180.0 / np.pi}
_LENGTH = {"m": 1.0, "mm": 1e3}


def _signal(e, name, n=None, min_n=None):
    """e as a finite float array (N,) or (N, n), N >= 1; `n`: required number of columns."""
    a = np.asarray(e, dtype=float)
    if a.ndim not in (1, 2) or a.shape[0] == 0 or (a.ndim == 2 and a.shape[1] == 0):
        raise InputError(f"{name}: expected samples as an (N,) or (N, n) array with N >= 1, got shape {a.shape}")
    cols = 1 if a.ndim == 1 else a.shape[1]
    if n is not None and (a.ndim != 2 or cols != n):
        raise InputError(f"{name}: expected an (N, {n}) array, got shape {a.shape}")
    if min_n is not None and cols < min_n:
        raise InputError(f"{name}: expected at least {min_n} columns, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.unique(np.argwhere(~np.isfinite(a))[:, 0]).tolist()
        raise InputError(f"{name}: non-finite value(s) in sample(s) {bad[:10]}")
    return a


def _time(t, N, name):
    a = np.asarray(t, dtype=float)
    if a.ndim != 1 or a.shape[0] != N:
        raise InputError(f"{name}: expected a vector of {N} instants (one per sample), got shape {a.shape}")
    if N < 2:
        raise InputError(f"{name}: need at least 2 samples to integrate over time, got {N}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: non-finite instant(s) at index {np.flatnonzero(~np.isfinite(a)).tolist()}")
    if np.any(np.diff(a) <= 0):
        raise InputError(f"{name}: instants must be strictly increasing (first offence at index "
                         f"{int(np.flatnonzero(np.diff(a) <= 0)[0]) + 1})")
    return a


def _unit(table, unit, name):
    try:
        return table[unit]
    except (KeyError, TypeError):
        raise InputError(f"{name}: unknown unit {unit!r}; use one of {', '.join(table)}") from None


def _trapz(t, y):
    """Trapezoidal integral over axis 0 of y (N,) or (N, n)."""
    dt = np.diff(t)
    if y.ndim == 2:
        dt = dt[:, None]
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt, axis=0)


def _out(a, was_1d):
    return float(a[0]) if was_1d else a


# --- RMS family ----------------------------------------------------------------------------------------
def rms(e, t=None):
    """Per-component RMS of e, in e's units: a float for e (N,), an (n,) array for e (N, n).

    Without t: sqrt(mean(e^2)) over the samples. With t (N,) [s]: time-weighted,
    sqrt(integral e^2 dt / (t_N - t_1)) by the trapezoidal rule (for non-uniform sampling)."""
    a = _signal(e, "rms: e")
    a2 = a if a.ndim == 2 else a[:, None]
    if t is None:
        r = np.sqrt(np.mean(a2 ** 2, axis=0))
    else:
        tt = _time(t, a.shape[0], "rms: t")
        r = np.sqrt(_trapz(tt, a2 ** 2) / (tt[-1] - tt[0]))
    return _out(r, a.ndim == 1)


def rmsj(e_q, unit="deg", t=None) -> float:
    """RMSJ = sqrt(sum_i RMS^2(e_qi)) (spec 01 eq 73) of joint errors e_q (N, n) [rad] (or (N,) for one
    joint), reported in `unit`: "deg" (Table 4) or "rad". t: optional time-weighted RMS, see `rms`."""
    scale = _unit(_ANGLE, unit, "rmsj")
    r = np.atleast_1d(rms(_signal(e_q, "rmsj: e_q"), t))
    return float(scale * np.sqrt(np.sum(r ** 2)))


def rmsc(e_x, s_unit="deg", t=None, length_unit="mm") -> float:
    """RMSC = sqrt(RMS^2(e_x) + RMS^2(e_y) + RMS^2(e_z) + RMS^2(e_s)) (spec 01 eq 74) of (x, y, z, s) task
    errors e_x (N, 4) = [x, y, z in m, s in rad]. Translations are reported in `length_unit` ("mm", as
    Table 4, or "m") and the rotation s in `s_unit` ("deg" or "rad"), then combined: the book does not
    say which unit s enters with (spec 01 §12), so the result is "mm with s in deg" by default.
    See also `rmsc_translation`. t: optional time-weighted RMS, see `rms`."""
    a = _signal(e_x, "rmsc: e_x", n=4)
    ks, kl = _unit(_ANGLE, s_unit, "rmsc s_unit"), _unit(_LENGTH, length_unit, "rmsc length_unit")
    r = rms(a, t) * np.array([kl, kl, kl, ks])
    return float(np.sqrt(np.sum(r ** 2)))


def rmsc_translation(e_x, t=None, length_unit="mm") -> float:
    """sqrt(RMS^2(e_x) + RMS^2(e_y) + RMS^2(e_z)) of the first three columns of e_x (N, >= 3) [m],
    in `length_unit` ("mm" or "m"): the RMSC without the rotation."""
    a = _signal(e_x, "rmsc_translation: e_x", min_n=3)
    kl = _unit(_LENGTH, length_unit, "rmsc_translation length_unit")
    r = rms(a[:, :3], t) * kl
    return float(np.sqrt(np.sum(r ** 2)))


def max_abs(e):
    """Peak |e| per component, in e's units: a float for e (N,), an (n,) array for e (N, n)."""
    a = _signal(e, "max_abs: e")
    return _out(np.atleast_1d(np.abs(a).max(axis=0)), a.ndim == 1)


# --- integrals over time --------------------------------------------------------------------------------
@dataclass(frozen=True)
class IAE:
    """Integral of the absolute error, in (units of e) x s.

    per_component (n,): integral |e_i| dt; sum: sum_i of those; norm: integral ||e(t)||_2 dt (the error
    vector's Euclidean length integrated). sum >= norm; equal for one component."""

    per_component: np.ndarray
    sum: float
    norm: float


def iae(t, e) -> IAE:
    """IAE = integral |e(t)| dt (spec 02 §10) over [t_1, t_N] by the trapezoidal rule, for e (N,) or
    (N, n) sampled at t (N,) [s]; both aggregations of spec 02 §10 (sum and Euclidean norm). Pass the
    position columns and the orientation columns separately (Figs. 10 and 11)."""
    a = _signal(e, "iae: e")
    tt = _time(t, a.shape[0], "iae: t")
    a2 = a if a.ndim == 2 else a[:, None]
    per = _trapz(tt, np.abs(a2))
    return IAE(per, float(per.sum()), float(_trapz(tt, np.linalg.norm(a2, axis=1))))


@dataclass(frozen=True)
class ControlEffort:
    """Actuator effort over a run. integral_sq (n,): integral tau_i^2 dt [N^2 m^2 s or N^2 s];
    rms (n,): sqrt(integral_sq / duration) [N m or N]; total: sum of integral_sq;
    rms_total: sqrt(sum_i rms_i^2); duration: t_N - t_1 [s]."""

    integral_sq: np.ndarray
    rms: np.ndarray
    total: float
    rms_total: float
    duration: float


def control_effort(t, tau) -> ControlEffort:
    """Integral of tau^2 dt (trapezoidal) and time-weighted RMS of actuator efforts tau (N, n_act) or
    (N,) [N m or N] sampled at t (N,) [s]."""
    a = _signal(tau, "control_effort: tau")
    tt = _time(t, a.shape[0], "control_effort: t")
    a2 = a if a.ndim == 2 else a[:, None]
    isq = _trapz(tt, a2 ** 2)
    T = float(tt[-1] - tt[0])
    r = np.sqrt(isq / T)
    return ControlEffort(isq, r, float(isq.sum()), float(np.sqrt(np.sum(r ** 2))), T)
