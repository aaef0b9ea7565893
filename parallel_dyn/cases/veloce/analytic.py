"""Veloce (LIRMM) 4-DOF Delta-like robot: the book's kinematics and simplified dynamics (spec 01).

Conventions (SI units throughout):
- Fixed frame O-xyz at the centre of the base plane, z up; the plate works below it (z < 0).
- X = [x, y, z, s]: plate position (m) in O-xyz and plate rotation s (rad).
- q = [q_1..q_4] (rad): rear-arm angles, q_i = 0 horizontal and radially outward, positive up.
- Chains i = 1..4 sit at azimuth a_i = (i-1) pi/2 (spec 01 §3).

Articulated-plate model (our documented choice; the seed gives none, spec 01 §3): Heli4-type plate.
The upper part (chains 1 and 3) is at p = (x, y, z); the lower part (chains 2 and 4) is the same
part translated vertically by h = s * lead / (2 pi), the screw that turns h into the rotation s:
    C_i(X) = [r_p cos a_i + x, r_p sin a_i + y, z + h delta_i],  delta_i = 1 for i = 2, 4 else 0.
For s = 0 this is the book's eq. 3.  The lower part translates, it does not rotate.

Parameters come as a plain dict `p` (see DEFAULT).  Everything here is plain numpy.
"""
import numpy as np

from ...errors import ClosureError, InputError, SingularityError, UnreachablePoseError  # noqa: F401  (re-exported)
from ...validate import vector as _vec

N_CHAINS = 4
ALPHA = np.arange(N_CHAINS) * np.pi / 2  # actuator azimuths a_i (rad)
LOWER = np.array([0.0, 1.0, 0.0, 1.0])  # delta_i: 1 for the chains on the lower plate part

DEFAULT = {
    "L": 0.2,  # rear-arm length (m), Table 1
    "l": 0.53,  # forearm length (m), Table 1
    "r_b": 0.135,  # base radius (m), Table 1
    "r_p": 0.048,  # plate radius (m), Table 1
    "lead": 0.05,  # plate screw lead (m/rev), placeholder: h = s * lead / (2 pi)
    "m_a": 0.541,  # one rear-arm (kg), Table 2
    "m_f": 0.08,  # one forearm (kg), Table 2
    "m_p": 0.999,  # whole plate (kg), Table 2 = m_plate_upper + m_plate_lower
    "g": 9.81,  # gravity (m/s^2), acting along -z
    "rotor_inertia": 5e-3,  # one motor's rotor about its axis (kg m^2), placeholder (params.yaml)
    "w": 0.06,  # plate width (m), placeholder, not used by this kinematic/dynamic model
    "m_plate_upper": 0.6,  # upper plate part (kg), placeholder split of m_p
    "m_plate_lower": 0.399,  # lower plate part (kg), placeholder split of m_p
    # Placeholder for a plate model whose part rotates; unused here: our lower part only translates.
    "plate_inertia_zz": 1e-3,
}

SERIAL_TOL = 1e-9  # |w_i^T s_i| below this: type-I (serial) singularity
PARALLEL_TOL = 1e-9  # sigma_min / sigma_max of the scaled J_x below this: type-II singularity
CLOSURE_TOL = 1e-6  # relative mismatch of |B_i C_i| and l accepted between q and X


def _params(p):
    return DEFAULT if p is None else p


def screw_ratio(p=None):
    """c = dh/ds = lead / (2 pi) (m/rad): vertical offset of the lower plate part per radian of s."""
    return _params(p)["lead"] / (2 * np.pi)


def actuator_axes():
    """(u, v), each (4,3): radial unit vectors u_i and actuator-axis unit vectors v_i (eqs. 4-5), O-xyz."""
    c, s = np.cos(ALPHA), np.sin(ALPHA)
    zero = np.zeros(N_CHAINS)
    return np.column_stack([c, s, zero]), np.column_stack([-s, c, zero])


def base_points(p=None):
    """A_i (4,3) in O-xyz (m): actuated-joint centres, eq. 1."""
    u, _ = actuator_axes()
    return _params(p)["r_b"] * u


def platform_points(X, p=None):
    """C_i (4,3) in O-xyz (m): plate-side ball-joint centres of the articulated plate (eq. 3 at s = 0)."""
    return _platform_points(_vec(X, 4, "X"), _params(p))


def _platform_points(X, p):
    """`platform_points` of X (4,) or stacked poses (N, 4): (..., 4, 3)."""
    u, _ = actuator_axes()
    C = p["r_p"] * u + X[..., None, :3]
    C[..., 2] += screw_ratio(p) * X[..., 3:4] * LOWER
    return C


def platform_points_jacobian(X, p=None):
    """dC_i/dX (4,3,4): [I3 | delta_i c e_z] per chain; constant in this plate model (X unused)."""
    _vec(X, 4, "X")
    return _platform_points_jacobian(p)


def _platform_points_jacobian(p):
    dC = np.zeros((N_CHAINS, 3, 4))
    dC[:, :, :3] = np.eye(3)
    dC[:, 2, 3] = screw_ratio(p) * LOWER
    return dC


def _dot(a, b):
    """a . b over the last axis (einsum: a reduction over 3 entries costs more than the products)."""
    return np.einsum("...k,...k->...", a, b)


def _chain_coordinates(X, p):
    """x_C, y_C, z_C (each (..., 4)) of C_i in the actuator frames A_i-u_i v_i z (m), X (4,) or (N, 4)."""
    d = _platform_points(X, p) - base_points(p)
    u, v = actuator_axes()
    return _dot(d, u), _dot(d, v), d[..., 2]


def inverse_kinematics(X, p=None):
    """q (4,) in rad for the plate pose X (4,): circle-sphere intersection, eqs. 6-12; X of shape (N, 4)
    gives q (N, 4), pose by pose.

    Uses the corrected S_i = L^2 - l^2 + x_C^2 + y_C^2 + z_C^2 (spec 01 §4) and the larger x_B root
    (elbow outward).  The line-circle form used here never divides by z_C: with rho^2 = x_C^2 + z_C^2
    and D = 4 rho^2 L^2 - S^2 (eq. 11's discriminant is z_C^2 D),
        x_B = (S x_C + |z_C| sqrt(D)) / (2 rho^2),  z_B = (S z_C - sign(z_C) x_C sqrt(D)) / (2 rho^2).
    Raises UnreachablePoseError if D < 0, or if z_C = 0 (the two roots tie, the rule is undefined).
    """
    p = _params(p)
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        return _inverse_kinematics(_vec(X, 4, "X")[None], p, None)[0]
    if X.shape[1:] != (4,) or not np.isfinite(X).all():
        raise InputError(f"X: expected finite poses of shape (N, 4), got shape {X.shape}")
    return _inverse_kinematics(X, p, "pose")


def _inverse_kinematics(X, p, label):
    L, l = p["L"], p["l"]
    xc, yc, zc = _chain_coordinates(X, p)
    S = L**2 - l**2 + xc**2 + yc**2 + zc**2
    rho2 = xc**2 + zc**2
    D = 4 * rho2 * L**2 - S**2
    where = (lambda k: "") if label is None else (lambda k: f"{label} {k}: ")
    bad = np.flatnonzero((D < 0).any(axis=1))
    if bad.size:
        k = bad[0]
        which = ", ".join(f"chain {i + 1} (discriminant 4(x_C^2+z_C^2)L^2 - S^2 = {D[k, i]:.6g} m^4 < 0)"
                          for i in np.flatnonzero(D[k] < 0))
        raise _index_error(UnreachablePoseError, k, f"{where(k)}X={X[k].tolist()} is out of reach of {which}")
    flat = np.argwhere(np.abs(zc) <= 1e-12 * L)
    if flat.size:
        k, i = flat[0]
        raise _index_error(
            UnreachablePoseError, k, f"{where(k)}chain {i + 1}: C_i lies in the actuator plane (z_C = {zc[k, i]:.3g} m); both elbow "
            "solutions have the same x_B, so the larger-root (elbow-outward) rule is undefined")
    root, sgn = np.sqrt(D), np.sign(zc)
    xb = (S * xc + sgn * zc * root) / (2 * rho2)
    zb = (S * zc - sgn * xc * root) / (2 * rho2)
    return np.arctan2(zb, xb)


def forward_kinematics(q, X0, p=None, tol=1e-12, max_iter=20):
    """Plate poses X (N, 4) of actuated angles q (N, 4) [rad] (or one pose of q (4,)): Newton on
    IK(X) = q from the guesses X0, X <- X + J(IK(X), X) (q - IK(X)) with J^-1 of eqs 15-21 (the pose a
    controller's online FK finds from its encoders: the solution in the assembly mode of X0). Raises
    ClosureError if |IK(X) - q| does not fall below tol [rad] in max_iter steps."""
    p = _params(p)
    single = np.ndim(q) == 1
    q, X = np.atleast_2d(np.asarray(q, float)), np.atleast_2d(np.array(X0, float))
    if q.shape != X.shape or q.shape[1:] != (4,):
        raise InputError(f"forward_kinematics: q and X0 must both be (4,) or (N, 4), got {q.shape} and {X.shape}")
    for _ in range(max_iter):
        qX = _inverse_kinematics(X, p, "pose")
        dq = q - qX
        if np.abs(dq).max() <= tol:
            return X[0] if single else X
        Jx, jq, *_ = _jx_jq(qX, X, p)
        X = X + np.linalg.solve(Jx / jq[..., None], dq[..., None])[..., 0]  # J^-1 = J_q^-1 J_x (eq 15)
    k = int(np.argmax(np.abs(dq).max(axis=1)))
    raise _index_error(ClosureError, k, f"forward kinematics, pose {k}: |IK(X) - q| = {np.abs(dq[k]).max():.3g} rad after {max_iter} "
                       f"Newton steps from X0 = {np.atleast_2d(X0)[k].tolist()} (q = {q[k].tolist()})")


def elbows(q, p=None):
    """B_i (4,3) in O-xyz (m): elbow centres, eq. 2."""
    p = _params(p)
    q = _vec(q, 4, "q")
    return base_points(p) + p["L"] * _arm_directions(q)


def _arm_directions(q):
    """t_i (..., 4, 3): unit vectors A_i -> B_i (eq. 19), q (4,) or (N, 4)."""
    c = np.cos(q)
    return np.stack([np.cos(ALPHA) * c, np.sin(ALPHA) * c, np.sin(q)], axis=-1)


def _pose_label(index):
    """"pose k: " for an entry of stacked (N, ...) arrays, "" for a single pose."""
    return f"pose {index[0]}: " if len(index) else ""


def _chain_vectors(q, X, p):
    """t, s, w (each (..., 4, 3)) and w_i^T s_i (..., 4) of q, X (4,) or stacked (N, 4); checks that q
    and X close the loops."""
    q = _vec(q, 4, "q") if np.ndim(q) == 1 else q
    t = _arm_directions(q)
    BC = _platform_points(X if np.ndim(X) != 1 else _vec(X, 4, "X"), p) - (base_points(p) + p["L"] * t)
    length = np.sqrt(_dot(BC, BC))
    bad = np.argwhere(np.abs(length - p["l"]) > CLOSURE_TOL * p["l"])
    if bad.size:
        *k, i = bad[0]
        raise InputError(f"{_pose_label(k)}chain {i + 1}: q and X are inconsistent, |B_i C_i| = "
                         f"{length[tuple(bad[0])]:.9g} m but l = {p['l']} m (pass q = inverse_kinematics(X))")
    s = BC / p["l"]
    # With B_i = A_i + L t_i, dt_i/dq_i = [-cos a sin q, -sin a sin q, cos q] = t_i x v_i, so the
    # book's w_i (eq. 18) is exactly the elbow velocity direction: dB_i/dt = L qd_i w_i.
    _, v = actuator_axes()
    w = np.cross(t, v)
    return t, s, w, _dot(w, s)


def _check_serial(ws):
    *k, i = np.unravel_index(np.argmin(np.abs(ws)), np.shape(ws))
    if abs(ws[(*k, i)]) < SERIAL_TOL:
        raise SingularityError(f"{_pose_label(k)}serial (type-I) singularity at chain {i + 1}: "
                               f"w_i^T s_i = {ws[(*k, i)]:.3g}")


def _check_parallel(Jx, p):
    """Type-II test on J_x with its s column scaled by 1/c, so that all columns are dimensionless."""
    scale = np.array([1.0, 1.0, 1.0, 1.0 / screw_ratio(p)])
    U, sv, _ = np.linalg.svd(Jx * scale)
    if sv[-1] < PARALLEL_TOL * sv[0]:
        i = int(np.argmax(np.abs(U[:, -1])))  # chain most involved in the lost constraint
        raise SingularityError(f"parallel (type-II) singularity: J_x is rank deficient "
                               f"(sigma_min/sigma_max = {sv[-1] / sv[0]:.3g}), chain {i + 1} most involved")


def _jx_jq(q, X, p):
    """J_x (..., 4, 4) and the diagonal of J_q (..., 4) of J_x Xd = J_q qd (eq. 15), plus t, s, w; q, X
    (4,) or stacked (N, 4)."""
    t, s, w, ws = _chain_vectors(q, X, p)
    _check_serial(ws)
    Jx = np.einsum("...ik,ikj->...ij", s, _platform_points_jacobian(p))
    # Rear-arm length L, not the printed forearm l: d/dt |B_i C_i|^2 = 0 gives s^T Cd = L (w^T s) qd.
    return Jx, p["L"] * ws, t, s, w


def jacobian(q, X, p=None):
    """J (4,4) with Xd = J qd, J = J_x^{-1} J_q (eqs. 13-21; row i of J_x is s_i^T dC_i/dX).

    Raises SingularityError at a serial (w_i^T s_i = 0) or parallel (J_x singular) singularity.
    """
    p = _params(p)
    Jx, jq, *_ = _jx_jq(q, X, p)
    _check_parallel(Jx, p)
    return np.linalg.solve(Jx, np.diag(jq))


def jacobian_inverse(q, X, p=None):
    """J^{-1} (4,4) with qd = J^{-1} Xd: row i is s_i^T dC_i/dX / (L w_i^T s_i). Defined at type-II."""
    p = _params(p)
    Jx, jq, *_ = _jx_jq(q, X, p)
    return Jx / jq[:, None]


def jacobian_dot(q, qd, X, Xd, p=None):
    """dJ/dt (4,4), exact, from differentiating J_x J = J_q: Jd = J_x^{-1} (Jd_q - Jd_x J).

    qd (rad/s) and Xd (m/s, rad/s) must be consistent (Xd = J qd).  Uses sd_i = (Cd_i - L qd_i w_i)/l,
    wd_i = d(t_i x v_i)/dt = -qd_i t_i, and dC_i/dX constant (so Jd_x row i = sd_i^T dC_i/dX).
    """
    p = _params(p)
    qd, Xd = _vec(qd, 4, "qd"), _vec(Xd, 4, "Xd")
    Jx, jq, t, s, w = _jx_jq(q, X, p)
    _check_parallel(Jx, p)
    J = np.linalg.solve(Jx, np.diag(jq))
    dC = platform_points_jacobian(X, p)
    Cd = np.einsum("ikj,j->ik", dC, Xd)
    sd = (Cd - p["L"] * qd[:, None] * w) / p["l"]
    wd = -qd[:, None] * t
    Jxd = np.einsum("ik,ikj->ij", sd, dC)
    jqd = p["L"] * (np.sum(wd * s, axis=1) + np.sum(w * sd, axis=1))
    return np.linalg.solve(Jx, np.diag(jqd) - Jxd @ J)


def _masses(p):
    """(m_A, m_B) (kg): upper part + 2 half forearms (chains 1, 3), lower part + 2 half forearms (2, 4)."""
    m_up, m_low = p["m_plate_upper"], p["m_plate_lower"]
    if abs(m_up + m_low - p["m_p"]) > 1e-9 * max(p["m_p"], 1.0):
        raise InputError(f"m_plate_upper + m_plate_lower = {m_up + m_low} kg must equal m_p = {p['m_p']} kg")
    return m_up + p["m_f"], m_low + p["m_f"]


def platform_mass_matrix(p=None):
    """M_p (4,4) in X coordinates (kg, kg m, kg m^2), constant.

    T_p = 1/2 m_A |pd|^2 + 1/2 m_B |pd + c sd e_z|^2 (both parts translate, c = lead/2pi) gives
    M_p = [[(m_A + m_B) I3, m_B c e_z], [m_B c e_z^T, m_B c^2]].
    """
    p = _params(p)
    m_A, m_B = _masses(p)
    c = screw_ratio(p)
    Mp = np.zeros((4, 4))
    Mp[:3, :3] = (m_A + m_B) * np.eye(3)
    Mp[2, 3] = Mp[3, 2] = m_B * c
    Mp[3, 3] = m_B * c**2
    return Mp


def arm_inertia(p=None, I_a=None):
    """I_a (4,4) (kg m^2): uniform rear-arm about its axis (m_a L^2/3) + half forearm at the elbow +
    the motor's rotor (p["rotor_inertia"], spec 01 6.4: I_a includes it; 0 when p has none).

    `I_a` overrides it: a scalar, a (4,) diagonal or a (4,4) matrix.
    """
    p = _params(p)
    if I_a is None:
        I_a = p["m_a"] * p["L"] ** 2 / 3 + p["m_f"] / 2 * p["L"] ** 2 + p.get("rotor_inertia", 0.0)
    I_a = np.asarray(I_a, dtype=float)
    if I_a.ndim == 0 or I_a.shape == (4,):
        return np.eye(4) * I_a
    if I_a.shape != (4, 4):
        raise InputError(f"I_a: expected a scalar, (4,) or (4,4), got shape {I_a.shape}")
    return I_a


def arm_mass_moment(p=None, r_Ga=None):
    """m r_Ga (kg m) of one lumped arm: m_a L/2 + m_f/2 L, or (m_a + m_f/2) r_Ga if r_Ga (m) is given."""
    p = _params(p)
    if r_Ga is None:
        return p["m_a"] * p["L"] / 2 + p["m_f"] / 2 * p["L"]
    return (p["m_a"] + p["m_f"] / 2) * r_Ga


def potential_energy(q, X, p=None, r_Ga=None):
    """U (J) with z up: g (m_A z + m_B (z + h) + sum_i m r_Ga sin q_i); the A_i lie at z = 0."""
    p = _params(p)
    q, X = _vec(q, 4, "q"), _vec(X, 4, "X")
    m_A, m_B = _masses(p)
    h = screw_ratio(p) * X[3]
    return p["g"] * (m_A * X[2] + m_B * (X[2] + h) + arm_mass_moment(p, r_Ga) * np.sum(np.sin(q)))


def simplified_model(q, qd, p=None, r_Ga=None, I_a=None, *, X):
    """(M (4,4), C (4,4), G (4,)) of the book's eq. 28/29: M qdd + C qd + G = Gamma (N m).

    Assumption 2 (spec 01 §6.1): forearm inertia neglected, half of each forearm mass at its elbow
    (lumped arm: I_a, m r_Ga) and half at its plate point (m_f/2 on the upper part for chains 1, 3,
    on the lower part for chains 2, 4; see platform_mass_matrix).  X is the plate pose matching q
    (the caller solves the forward kinematics).  Derivation, with Xd = J qd and M_p constant:
      T = 1/2 qd^T I_a qd + 1/2 Xd^T M_p Xd  ->  M = I_a + J^T M_p J,  C = J^T M_p Jd
      (then Md - 2C = Jd^T M_p J - J^T M_p Jd is skew-symmetric),
      G = dU/dq = J^T dU/dX + m r_Ga g cos q,  with dU/dX = M_p [0, 0, g, 0] (z up).
    The last term is the book's Gamma_Ga with the sign that z up requires (spec 01 §6.4).
    """
    p = _params(p)
    q, qd = _vec(q, 4, "q"), _vec(qd, 4, "qd")
    J = jacobian(q, X, p)
    Jd = jacobian_dot(q, qd, X, J @ qd, p)
    Mp = platform_mass_matrix(p)
    M = arm_inertia(p, I_a) + J.T @ Mp @ J
    C = J.T @ Mp @ Jd
    G = J.T @ (Mp @ np.array([0.0, 0.0, p["g"], 0.0])) + arm_mass_moment(p, r_Ga) * p["g"] * np.cos(q)
    return M, C, G


def actuated_reference(X, Xd, Xdd, p=None):
    """Actuated position, velocity, acceleration (each (4,)) for a task sample, in closed form:
    q = IK(X) (eqs 6-12), qd = J^-1 Xd, qdd = J^-1 (Xdd - Jd qd)."""
    p = _params(p)
    q = inverse_kinematics(X, p)
    Jinv = jacobian_inverse(q, X, p)
    qd = Jinv @ np.asarray(Xd, float)
    qdd = Jinv @ (np.asarray(Xdd, float) - jacobian_dot(q, qd, X, Xd, p) @ qd)
    return q, qd, qdd


# --- whole trajectories at once (stacked (N, 4) arrays) ---------------------------------------------------
def _index_error(cls, k, msg):
    """An error of class `cls` carrying the index `k` of the failing sample (read by parallel_dyn.batch)."""
    e = cls(msg)
    e.index = int(k)
    return e


def _stacked_maps(q, X, p):
    """J_x (N,4,4), J_q's diagonal (N,4) and the chain vectors t, s, w (N,4,3) of stacked (q, X); a serial
    singularity raises SingularityError carrying the pose's index."""
    t, s, w, ws = _chain_vectors(q, X, p)
    bad = np.flatnonzero((np.abs(ws) < SERIAL_TOL).any(axis=1))
    if bad.size:
        k = bad[0]
        i = int(np.argmin(np.abs(ws[k])))
        raise _index_error(SingularityError, k, f"pose {k}: serial (type-I) singularity at chain {i + 1}: "
                                                f"w_i^T s_i = {ws[k, i]:.3g}")
    return _rows_times_dC(s, p), p["L"] * ws, t, s, w


def _rows_times_dC(s, p):
    """Rows s_i^T dC_i/dX (..., 4, 4) of (..., 4, 3) vectors s_i: [s_i, delta_i c s_iz] (dC_i/dX = [I3 | delta_i c e_z])."""
    out = np.empty(s.shape[:-1] + (4,))
    out[..., :3] = s
    out[..., 3] = screw_ratio(p) * LOWER * s[..., 2]
    return out


def _stacked_rates(q, qd, Xd, t, s, w, p):
    """The time derivatives of J_x's rows and of J_q's diagonal, (N,4,4) and (N,4), along (qd, Xd)."""
    Cd = np.repeat(Xd[:, None, :3], N_CHAINS, axis=1)  # dC_i/dX Xd
    Cd[..., 2] += screw_ratio(p) * LOWER * Xd[:, 3:4]
    sd = (Cd - p["L"] * qd[..., None] * w) / p["l"]
    wd = -qd[..., None] * t
    jqd = p["L"] * (_dot(wd, s) + _dot(w, sd))
    return _rows_times_dC(sd, p), jqd


def _check_parallel_stacked(Jx, p):
    """`_check_parallel` of stacked J_x (N,4,4), with an SVD only where it can fail: the scaled rows have
    norms in [1, sqrt 2] (s_i unit), so sigma_max <= sqrt 6 and |det| / prod |row_i| <= 36 sigma_min/sigma_max;
    a ratio below PARALLEL_TOL needs |det| / prod |row_i| below 36 PARALLEL_TOL."""
    Js = Jx * np.array([1.0, 1.0, 1.0, 1.0 / screw_ratio(p)])
    hadamard = np.abs(np.linalg.det(Js)) / np.sqrt(np.prod(_dot(Js, Js), axis=-1))
    for k in np.flatnonzero(hadamard < 36 * PARALLEL_TOL * 10):
        sv = np.linalg.svd(Js[k], compute_uv=False)
        if sv[-1] < PARALLEL_TOL * sv[0]:
            raise _index_error(SingularityError, k, f"pose {k}: parallel (type-II) singularity: J_x is rank "
                                                    f"deficient (sigma_min/sigma_max = {sv[-1] / sv[0]:.3g})")


def actuated_references(X, Xd, Xdd, p=None):
    """`actuated_reference` of N task samples at once: X, Xd, Xdd (N, 4) -> q, qd, qdd (N, 4) [rad, rad/s,
    rad/s^2]. From J_x Xd = J_q qd (J_q diagonal) and its time derivative,
    qdd = (J_x Xdd + Jd_x Xd - Jd_q qd) / J_q (no inverse of J_x is formed). Errors (out of reach, serial or
    parallel singularity) name the first failing pose and carry its index (`error.index`)."""
    p = _params(p)
    X, Xd, Xdd = (np.asarray(a, float) for a in (X, Xd, Xdd))
    q = _inverse_kinematics(X, p, "pose")
    Jx, jq, t, s, w = _stacked_maps(q, X, p)
    _check_parallel_stacked(Jx, p)
    qd = np.einsum("nij,nj->ni", Jx, Xd) / jq
    Jxd, jqd = _stacked_rates(q, qd, Xd, t, s, w, p)
    qdd = (np.einsum("nij,nj->ni", Jx, Xdd) + np.einsum("nij,nj->ni", Jxd, Xd) - jqd * qd) / jq
    return q, qd, qdd


def simplified_inverse_dynamics(q, qd, qdd, X, p=None, r_Ga=None, I_a=None):
    """The book's simplified model (eq 28, `simplified_model`) along N samples at once: Gamma (N, 4) [N m] =
    M qdd + C qd + G, q, qd, qdd (N, 4) the actuated motion and X (N, 4) the matching plate poses. Written as
    Gamma = I_a qdd + J^T (M_p (Xdd + g e_z)) + m r_Ga g cos q, with Xdd = J qdd + Jd qd =
    J_x^-1 (J_q qdd + Jd_q qd - Jd_x Xd) and J^T = J_q J_x^-T: one 4 x 4 inverse a sample, no J or Jd formed."""
    p = _params(p)
    q, qd, qdd, X = (np.asarray(a, float) for a in (q, qd, qdd, X))
    Jx, jq, t, s, w = _stacked_maps(q, X, p)
    _check_parallel_stacked(Jx, p)
    Jx_inv = np.linalg.inv(Jx)  # one inverse for the three solves below
    Xd = np.einsum("nij,nj->ni", Jx_inv, jq * qd)
    Jxd, jqd = _stacked_rates(q, qd, Xd, t, s, w, p)
    Xdd = np.einsum("nij,nj->ni", Jx_inv, jq * qdd + jqd * qd - np.einsum("nij,nj->ni", Jxd, Xd))
    Xdd[:, 2] += p["g"]
    y = Xdd @ platform_mass_matrix(p)  # M_p symmetric
    Jt_y = jq * np.einsum("nji,nj->ni", Jx_inv, y)
    return np.einsum("ij,nj->ni", arm_inertia(p, I_a), qdd) + Jt_y + arm_mass_moment(p, r_Ga) * p["g"] * np.cos(q)


class BatchSolver:
    """The registered closed forms of whole trajectories (robot.yaml `closed_forms.batch`, protocol
    `parallel_dyn.batch.BatchSolver`): the actuated reference (eqs 6-21) and, for a model of the book's
    Assumption 2, its inverse dynamics (eq 28) at actuated states, plate poses by `forward_kinematics`.
    parallel_dyn.batch uses each only where it reproduces the general solver on the robot at hand (the
    full-mass plant is not Assumption 2's model: its dynamics stay with the general solver)."""

    def __init__(self, p=None):
        self.p = _params(p)

    def actuated_reference(self, X, Xd, Xdd):
        return (*actuated_references(X, Xd, Xdd, self.p), None)

    def actuated_dynamics(self, qa, va, aa, X_guess):
        X = forward_kinematics(qa, X_guess, self.p)
        return simplified_inverse_dynamics(qa, va, aa, X, self.p)


def batch_solver(robot):
    """`BatchSolver` with the book's parameters for a robot with the Veloce's four actuators and task
    coordinates x, y, z, s; else None."""
    return BatchSolver() if (robot.n_act, robot.n_task) == (4, 4) else None
