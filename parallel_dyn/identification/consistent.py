"""A physically consistent estimate of the standard parameters that reproduces identified base parameters.

Each massive body's 10 parameters are written through the log-Cholesky factor of its pseudo-inertia
(Rucker & Wensing 2022): J = [[Sigma, h], [h^T, m]] = U U^T with U = e^alpha [[e^d1, s12, s13, t1],
[0, e^d2, s23, t2], [0, 0, e^d3, t3], [0, 0, 0, 1]] (Pinocchio's `LogCholeskyParameters`), Sigma =
tr(I)/2 1 - I the second moment about the joint origin, h = m c. Every phi in R^10 gives J > 0, which is
Wensing's condition (2017) for a density: m > 0 and the inertia about the CoM positive definite within
the triangle inequalities. Rotor inertias and friction coefficients are bounded >= 0; offsets are free.

The estimate minimises, by scipy.optimize.least_squares (trust-region reflective, analytic Jacobian),

    || C^-1/2 (K theta(phi) - theta_b) ||^2 + lam || phi - phi_0 ||^2

(theta_b, C: the base parameters and their covariance; K: the base map; phi_0: the nominal's factors),
with lam decreased in steps to `lam_final`: the base fit dominates (a noise-free estimate is reproduced
to round-off), the prior only picks a point among the standard parameters that give the same base
parameters. Bodies massless in the nominal stay massless (no link appears from nothing). A base parameter
that is one rotor inertia or friction coefficient alone, estimated below zero, is aimed at zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InputError



def pseudo_inertia(p10) -> np.ndarray:
    """The 4 x 4 pseudo-inertia of Pinocchio's 10 dynamic parameters (m, m c, inertia about the origin)."""
    return np.array(pin.Inertia.FromDynamicParameters(np.asarray(p10, float)).toPseudoInertia().toMatrix())


def log_cholesky(p10, floor: float = 1e-6) -> np.ndarray:
    """phi (10,) of a body's dynamic parameters (the inverse of `LogCholeskyParameters(phi)`); the
    pseudo-inertia's eigenvalues are first floored at floor x its largest (a point mass or a thin rod has
    a singular one)."""
    J = pseudo_inertia(p10)
    w, V = np.linalg.eigh(J)
    J = (V * np.maximum(w, floor * w.max())) @ V.T
    P = np.eye(4)[::-1]
    U = P @ np.linalg.cholesky(P @ J @ P) @ P  # upper triangular, J = U U^T
    U = U * np.sign(np.diag(U))  # positive diagonal
    a = np.log(U[3, 3])
    u = U / U[3, 3]
    return np.array([a, np.log(u[0, 0]), np.log(u[1, 1]), np.log(u[2, 2]), u[0, 1], u[1, 2], u[0, 2],
                     u[0, 3], u[1, 3], u[2, 3]])


def dynamic_parameters(phi) -> tuple[np.ndarray, np.ndarray]:
    """(p10, d p10 / d phi (10, 10)) of log-Cholesky parameters phi."""
    lc = pin.LogCholeskyParameters(np.asarray(phi, float))
    return np.array(lc.toDynamicParameters()), np.array(lc.calculateJacobian())


def _min_eig(phi) -> float:
    """The smallest eigenvalue of the pseudo-inertia U U^T of log-Cholesky parameters phi, as the squared
    smallest singular value of U (accurate where the eigenvalues of U U^T lose it to round-off)."""
    a, d1, d2, d3, s12, s23, s13, t1, t2, t3 = phi
    U = np.exp(a) * np.array([[np.exp(d1), s12, s13, t1], [0, np.exp(d2), s23, t2], [0, 0, np.exp(d3), t3],
                              [0, 0, 0, 1.0]])
    return float(np.linalg.svd(U, compute_uv=False)[-1] ** 2)


@dataclass
class Consistent:
    """theta (n,): the physically consistent standard parameters; base = K theta; fit_sigma (n_b,): their
    difference from the identified base parameters in standard deviations, (K theta - theta_b) / sigma
    (base_rel: the largest relative to the largest base parameter; a noise-free run's sigma is so small
    that a few sigma can remain where base_rel is 1e-9);
    fit_chi2: the covariance-weighted squared difference; min_eig (bodies,): the smallest eigenvalue of each
    varied body's pseudo-inertia [kg m^2] (> 0: physical); bodies: their indices; nfev: function evaluations."""

    theta: np.ndarray
    base: np.ndarray
    fit_sigma: np.ndarray
    fit_chi2: float
    min_eig: np.ndarray
    bodies: np.ndarray
    nfev: int
    base_rel: float = 0.0  # max |K theta - theta_b| / max |theta_b|

    def summary(self) -> dict:
        return {"fit_chi2": float(self.fit_chi2), "max_fit_sigma": float(np.abs(self.fit_sigma).max()),
                "max_base_rel": float(self.base_rel),
                "min_pseudo_inertia_eig": float(self.min_eig.min()) if self.min_eig.size else None,
                "nfev": int(self.nfev)}


def whitener_of(C) -> np.ndarray:
    """W with W^T W = C^+ (C symmetric positive semi-definite): W r is r in units of its standard deviation."""
    C = 0.5 * (np.asarray(C, float) + np.asarray(C, float).T)
    w, V = np.linalg.eigh(C)
    keep = w > 1e-14 * max(w.max(), 1e-300)
    return (V[:, keep] / np.sqrt(w[keep])).T


def consistent_standard(model, basis, theta_b, C, theta_nominal, whitener=None, lam_final: float = 1e-12,
                        steps=(1e-4, 1e-8)) -> Consistent:
    """The physically consistent standard parameters (module doc) of `model` (an IdentificationModel)
    closest to theta_nominal that reproduce base parameters theta_b of covariance C (whitener: R with
    R^T R = C^-1, `Estimate.whitener`; default from C)."""
    from scipy.optimize import least_squares  # scipy: 0.3-0.6 s to import, only the identification needs it
    theta_nominal = np.asarray(theta_nominal, float)
    theta_b = np.asarray(theta_b, float)
    K = basis.K
    if theta_nominal.shape != (model.n,) or theta_b.shape != (K.shape[0],):
        raise InputError(f"consistent_standard: theta_nominal ({model.n},) and theta_b ({K.shape[0]},) expected, "
                         f"got {theta_nominal.shape} and {theta_b.shape}")
    nt = model.n_tree
    P = theta_nominal[:nt].reshape(-1, 10)
    bodies = np.flatnonzero(P[:, 0] > 0)
    if not bodies.size:
        raise InputError("consistent_standard: the nominal model has no massive body")
    act_cols = np.arange(nt, model.n)
    nonneg = np.array([model.names[i].rsplit(".", 1)[1] in ("Ia", "Fv", "Fc") for i in act_cols], bool)
    Wh = whitener_of(C) if whitener is None else np.asarray(whitener, float)
    phi0 = np.concatenate([log_cholesky(P[b]) for b in bodies])
    act0 = theta_nominal[act_cols]
    nphi = phi0.size
    logs = (10 * np.arange(bodies.size)[:, None] + np.arange(4)).reshape(-1)  # alpha, d1..d3: logarithms
    # x = (phi of each varied body, u of each actuator term): Ia, Fv, Fc = u^2 >= 0, offsets = u

    def unpack(x):
        theta = theta_nominal.copy()
        Jt = np.zeros((model.n, x.size))
        phi = x[:nphi].copy()
        phi[logs] = np.clip(phi[logs], -40.0, 20.0)  # off exp's overflow; e^-40 m is far below any body
        for i, b in enumerate(bodies):
            p, dp = dynamic_parameters(phi[10 * i:10 * i + 10])
            theta[10 * b:10 * b + 10] = p
            Jt[10 * b:10 * b + 10, 10 * i:10 * i + 10] = dp
        u = x[nphi:]
        theta[act_cols] = np.where(nonneg, u * u, u)
        Jt[act_cols, nphi + np.arange(act_cols.size)] = np.where(nonneg, 2 * u, 1.0)
        return theta, Jt

    u0 = np.where(nonneg, np.sqrt(np.maximum(act0, 0.0)) + 1e-3, act0)  # off u = 0, where u^2 is flat
    x = np.concatenate([phi0, u0])
    target = x.copy()
    prior_w = np.concatenate([np.ones(nphi), 1.0 / np.maximum(np.abs(u0), 1.0)])
    # a base parameter that is one rotor inertia or friction coefficient alone, estimated below zero, is met at
    # zero (a run with its viscous friction as a described damper estimates Fv at -1e-5): no consistent
    # parameters reach it, and aiming at it stalls the solver's progress on every other one
    big = np.abs(K) > 1e-9 * np.abs(K).max(axis=1, keepdims=True)  # (K's round-off left out)
    lone = (big.sum(axis=1) == 1) & np.isin(np.abs(K).argmax(axis=1), act_cols[nonneg])
    target_b = np.where(lone & (theta_b < 0), 0.0, theta_b)
    # first the base parameters relative to their size (well scaled whatever the noise level: a noise-free
    # estimate's covariance spans many decades), then weighted by their covariance from there
    rel = 1.0 / np.maximum(np.abs(theta_b), 1e-6 * np.abs(theta_b).max())
    stages = [(rel[:, None] * K, rel * target_b, lam) for lam in (*[s for s in steps if s > lam_final], lam_final)]
    scale = np.linalg.norm(rel[:, None] * K, 2) / np.linalg.norm(Wh @ K, 2)  # the first stages' scale
    stages.append((scale * Wh @ K, scale * Wh @ target_b, lam_final, 200))
    stages[:-1] = [(*st, 40) for st in stages[:-1]]
    nfev = 0
    for A, y, lam, most in stages:
        sl = np.sqrt(lam)

        def fun(x):
            theta, _ = unpack(x)
            return np.concatenate([A @ theta - y, sl * prior_w * (x - target)])

        def jac(x):
            _, Jt = unpack(x)
            return np.vstack([A @ Jt, np.diag(sl * prior_w)])

        # the fit converges in a few steps; the prior's pull along the base map's null space (tiny, by
        # design) would take hundreds: the evaluations are capped (the last, covariance-weighted stage less)
        sol = least_squares(fun, x, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=most)
        x, nfev = sol.x, nfev + sol.nfev
    theta, _ = unpack(x)
    base = K @ theta
    sigma = np.sqrt(np.clip(np.diag(C), 0, None))
    d = base - theta_b
    fit_sigma = d / np.where(sigma > 0, sigma, 1.0)
    r = Wh @ d
    min_eig = np.array([_min_eig(x[10 * i:10 * i + 10]) for i in range(bodies.size)])
    return Consistent(theta, base, fit_sigma, float(r @ r), min_eig, bodies, int(nfev),
                      float(np.abs(d).max() / max(np.abs(theta_b).max(), 1e-300)))
