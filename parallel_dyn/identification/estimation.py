"""Least-squares estimation of the base parameters (IDIM-OLS and IDIM-WLS, Gautier), their statistics,
and validation on another run.

Stacked over the processed samples of every run, y = tau - tau_known = W_b theta_b + e with W_b the base
regressor. WLS (Gautier 1997): each joint's error variance from the OLS residual,
sigma_j^2 = ||e_j||^2 / (N_j - n_b / n_act) (its share of the degrees of freedom), rows weighted by
1 / sigma_j, then ordinary LS on the weighted system; the covariance of the estimate is
C = (W_w^T W_w)^-1 (the weighted errors have unit variance), with each row's information divided by its
run's kappa: the low-pass leaves the noise correlated from one kept sample to the next
(`data.noise_correlation`; without it, one sample in five of a 50 Hz low-pass at 1 kHz, kappa 2.2, understates
sigma by 1.5 and puts 17 % of a noisy run's base parameters outside 3 sigma of the truth). The relative
standard deviation of base parameter i is 100 sqrt(C_ii) / |theta_i| [%].
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from . import data as D
from .model import IdentificationModel


@dataclass
class Observations:
    """The stacked base system y = W theta_b of one or more processed runs: W (rows, n_b), y (rows,),
    joint (rows,) the actuator of each row; tau_raw (rows,) the measured efforts minus the known ones;
    kappa (rows,): the noise correlation of each row's run (`data.noise_correlation`, 1: independent rows)."""

    W: np.ndarray
    y: np.ndarray
    joint: np.ndarray
    tau_raw: np.ndarray
    kappa: np.ndarray | None = None

    @staticmethod
    def stack(parts):
        parts = [o if o.kappa is not None else Observations(o.W, o.y, o.joint, o.tau_raw, np.ones(len(o.y)))
                 for o in parts]
        return Observations(*(np.concatenate([getattr(o, f) for o in parts])
                              for f in ("W", "y", "joint", "tau_raw", "kappa")))


def observations(model: IdentificationModel, basis, processed: D.Processed, min_speed: float = 0.0) -> Observations:
    """The base system of one processed run (regressor columns of the base parameters' anchors, their
    dependent columns folded in by basis.K: W_b = W B exactly reproduces W theta = W_b K theta); the
    rows of a joint slower than min_speed x its peak speed are left out (`Processing.min_speed`)."""
    st = model.states(processed.qa, processed.va, processed.aa)
    W, known = model.observation(st, basis.index)
    na = model.robot.n_act
    if processed.coulomb is not None and "Fc" in model.terms:  # the parallel-filtered Coulomb column
        c0 = model.n_tree + model.terms.index("Fc") * na
        for i in range(na):
            col = np.flatnonzero(basis.index == c0 + i)
            if col.size:
                W[i::na, col[0]] = processed.coulomb[:, i]
    joint = np.tile(np.arange(na), len(processed.t))
    va = np.abs(processed.va)
    keep = (va >= min_speed * va.max(axis=0)).reshape(-1) if min_speed > 0 else slice(None)
    y = (processed.tau.reshape(-1) - known)[keep]
    return Observations(W[keep], y, joint[keep], (processed.tau_raw.reshape(-1) - known)[keep],
                        np.full(len(y), processed.kappa))


@dataclass
class Estimate:
    """Base parameters theta (n_b,) with standard deviations sigma and covariance C; per joint: the error
    standard deviation sigma_e, the residual RMS and its ratio to the effort's RMS; condition: of the
    column-normalised stacked base regressor; rows: equations used; method 'ols' or 'wls'; whitener: the
    triangular factor of the information matrix C^-1 (accurate where C, its pseudo-inverse, spans more
    decades than double precision resolves, as a noise-free run's does)."""

    theta: np.ndarray
    sigma: np.ndarray
    C: np.ndarray
    sigma_e: np.ndarray
    rms: np.ndarray
    rel_rms: np.ndarray
    condition: float
    rows: int
    method: str
    names: tuple = field(default_factory=tuple)
    whitener: np.ndarray | None = None  # R (n_b, n_b), R^T R = C^-1: R d is d in standard deviations

    @property
    def rel_std(self) -> np.ndarray:
        """Relative standard deviation of each base parameter [%] (inf for a parameter estimated as 0)."""
        with np.errstate(divide="ignore"):
            return 100.0 * self.sigma / np.abs(self.theta)


def condition(W) -> float:
    """Condition number of W with its columns normalised (independent of the parameters' units)."""
    n = np.linalg.norm(W, axis=0)
    s = np.linalg.svd(W / np.where(n > 0, n, 1.0), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def _covariance(R) -> np.ndarray:
    """C = R^-1 R^-T from the triangular factor of the (weighted) regressor: accurate to the conditioning of
    R, where the pseudo-inverse of the normal matrix R^T R squares it (and drops the directions a
    noise-free run determines to round-off, underestimating their sigma)."""
    d = np.abs(np.diag(R))
    if d.size and d.min() > 1e-300:  # triangular solves stay accurate to R's conditioning
        Ri = np.linalg.solve(R, np.eye(len(R)))
        return Ri @ Ri.T
    return np.linalg.pinv(R.T @ R)


def least_squares(obs: Observations, n_act: int, method: str = "wls", names=()) -> Estimate:
    """IDIM-OLS or IDIM-WLS (module doc) on the stacked base system."""
    if method not in ("ols", "wls"):
        raise InputError(f"method must be 'ols' or 'wls', got {method!r}")
    W, y, j = obs.W, obs.y, obs.joint
    n_b = W.shape[1]
    if len(y) <= n_b:
        raise InputError(f"{len(y)} equations for {n_b} base parameters: record longer runs or decimate less")
    # a row of a filtered run carries 1 / kappa of an independent equation's information (data.noise_correlation)
    share = 1.0 / np.sqrt(obs.kappa) if obs.kappa is not None else np.ones(len(y))
    theta = np.linalg.lstsq(W, y, rcond=None)[0]
    e = y - W @ theta
    dof = np.array([max(np.sum(j == i) - n_b / n_act, 1.0) for i in range(n_act)])
    sigma_e = np.sqrt(np.array([np.sum(e[j == i] ** 2) for i in range(n_act)]) / dof)
    if method == "wls":
        w = 1.0 / np.where(sigma_e > 0, sigma_e, 1.0)[j]
        Ww = W * w[:, None]
        theta = np.linalg.lstsq(Ww, y * w, rcond=None)[0]
        e = y - W @ theta
        R = np.linalg.qr(Ww * share[:, None], mode="r")
    else:
        s2 = np.sum(e ** 2) / max(len(y) - n_b, 1)
        R = np.linalg.qr(W * share[:, None], mode="r") / np.sqrt(s2 if s2 > 0 else 1.0)
    C = _covariance(R)
    rms = np.array([np.sqrt(np.mean(e[j == i] ** 2)) for i in range(n_act)])
    ref = np.array([np.sqrt(np.mean(y[j == i] ** 2)) for i in range(n_act)])
    return Estimate(theta, np.sqrt(np.clip(np.diag(C), 0, None)), C, sigma_e, rms,
                    rms / np.where(ref > 0, ref, 1.0), condition(W), len(y), method, tuple(names), R)


@dataclass
class Validation:
    """Measured against predicted efforts on a run not used for estimation: t (M,), tau (M, n_act)
    measured, tau_pred predicted; per_joint_rms [N m or N] of the difference; torque_rms_rel = ||tau -
    tau_pred|| / ||tau|| over every joint; noise_floor (n_act,): the measured effort's RMS above the
    filter's cutoff, scaled to the whole band (the white-noise level a perfect model leaves)."""

    t: np.ndarray
    tau: np.ndarray
    tau_pred: np.ndarray
    per_joint_rms: np.ndarray
    torque_rms_rel: float
    noise_floor: np.ndarray

    def summary(self) -> dict:
        return {"torque_rms_rel": float(self.torque_rms_rel), "per_joint_rms": self.per_joint_rms.tolist(),
                "noise_floor": self.noise_floor.tolist()}


def validate(model: IdentificationModel, basis, theta_b, rec: D.Recording, p: D.Processing) -> Validation:
    """Predict the measured efforts of run `rec` from its measured positions (processed as `p`, decimated
    alike) with base parameters theta_b; compare with the measured (unfiltered) efforts."""
    pr = D.process(rec, p, model.coulomb)
    obs = observations(model, basis, pr)  # every row: the whole run is predicted
    na = model.robot.n_act
    pred = (obs.W @ theta_b).reshape(-1, na)
    meas = obs.tau_raw.reshape(-1, na)
    known = (pr.tau_raw - meas)
    err = meas - pred
    return Validation(pr.t, pr.tau_raw, pred + known, np.sqrt(np.mean(err ** 2, axis=0)),
                      float(np.linalg.norm(err) / np.linalg.norm(meas)), noise_floor(rec, pr.cutoff_hz))


def noise_floor(rec: D.Recording, cutoff_hz: float) -> np.ndarray:
    """Per joint: the RMS of the measured effort above twice the cutoff (a zero-phase high-pass; at most
    0.8 x the Nyquist frequency), scaled by sqrt(Nyquist / (Nyquist - f_hp)) to the whole band: the
    standard deviation of white measurement noise."""
    from scipy import signal  # scipy: 0.3-0.6 s to import, only the identification needs it
    fs = 1.0 / rec.dt
    nyq = fs / 2
    f_hp = min(2.0 * cutoff_hz, 0.8 * nyq)
    sos = signal.butter(4, f_hp, btype="highpass", fs=fs, output="sos")
    hp = signal.sosfiltfilt(sos, np.asarray(rec.tau, float), axis=0)
    return np.sqrt(np.mean(hp ** 2, axis=0) * nyq / (nyq - f_hp))
