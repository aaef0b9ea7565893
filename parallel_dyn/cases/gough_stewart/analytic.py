"""6-UPS Gough-Stewart platform kinematics of the book's Chapter 2 (spec 02 §2-4).

Conventions (SI units):
- Fixed frame O-xyz, z up; base U joints a_i at z = 0.
- x = [p_x, p_y, p_z, alpha, beta, gamma]: platform CM / TCP position (m) and roll-pitch-yaw (rad),
  R = R_z(gamma) R_y(beta) R_x(alpha) (eq. 15).
- Leg vector l_i = p + R d_i - a_i = l_i [c theta c phi, s theta c phi, s phi] (eqs. 13, 18):
  theta_i is the U joint's azimuth about z, phi_i its elevation.
- q = [l_1..6, theta_1..6, phi_1..6] (eq. 9 ordering); legs are numbered 1..6 as in Table 1.
Everything here is plain numpy.
"""
import numpy as np

from ...errors import SingularityError, UnreachablePoseError  # noqa: F401  (re-exported)
from ...validate import vector as _vec

N_LEGS = 6

TABLE1 = {
    "a": np.array([[-2.12, 1.374, 0.0], [-2.38, 1.224, 0.0], [-2.38, -1.224, 0.0],
                   [-2.12, -1.374, 0.0], [0.0, -0.15, 0.0], [0.0, 0.15, 0.0]]),  # base U joints (m), O-xyz
    "d": np.array([[0.17, 0.595, -0.4], [-0.6, 0.15, -0.4], [-0.6, -0.15, -0.4],
                   [0.17, -0.595, -0.4], [0.43, -0.445, -0.4], [0.43, 0.445, -0.4]]),  # S joints (m), platform frame
    "m_p": 1.5,  # platform (kg)
    "m_1": 0.1,  # cylinder (kg)
    "m_2": 0.1,  # rod (kg)
    "l_c1": 0.25,  # cylinder CM from a_i (m)
    "l_c2": 0.25,  # rod CM from the S joint (m)
    "I_p": 0.08,  # platform centroidal inertia, isotropic (kg m^2)
    "I_1": 0.00625,  # cylinder inertia, isotropic (kg m^2)
    "I_2": 0.00625,  # rod inertia, isotropic (kg m^2)
}  # no gravity here: nothing in this module uses it; the model's is params.yaml's `g` (Robot.gravity)

SINGULAR_COS_PHI = 1e-9  # |cos phi_i| below this: the U joint azimuth is undefined (leg vertical)


def _params(p):
    return TABLE1 if p is None else p


def skew(v):
    """[v]x (3,3) with [v]x w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation_rpy(psi):
    """R (3,3), platform -> fixed frame, R = R_z(gamma) R_y(beta) R_x(alpha) (eq. 15); psi in rad."""
    a, b, g = _vec(psi, 3, "psi")
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    return np.array([[cg * cb, cg * sb * sa - sg * ca, sg * sa + cg * sb * ca],
                     [sg * cb, cg * ca + sg * sb * sa, sg * sb * ca - cg * sa],
                     [-sb, cb * sa, cb * ca]])


def E_matrix(psi):
    """E (3,3) with omega (fixed frame, rad/s) = E psid (eq. 29).

    Columns are the rate axes in O-xyz: R_z R_y e_x (alpha), R_z e_y (beta), e_z (gamma); this equals
    R [[1, 0, -s beta], [0, c alpha, c beta s alpha], [0, -s alpha, c beta c alpha]].
    """
    _, b, g = _vec(psi, 3, "psi")
    cb, sb, cg, sg = np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    return np.array([[cg * cb, -sg, 0.0], [sg * cb, cg, 0.0], [-sb, 0.0, 1.0]])


def E_matrix_dot(psi, psid):
    """dE/dt (3,3) in 1/s along the rpy rates psid (rad/s)."""
    _, b, g = _vec(psi, 3, "psi")
    _, bd, gd = _vec(psid, 3, "psid")
    cb, sb, cg, sg = np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    return np.array([[-sg * cb * gd - cg * sb * bd, -cg * gd, 0.0],
                     [cg * cb * gd - sg * sb * bd, -sg * gd, 0.0],
                     [-cb * bd, 0.0, 0.0]])


def leg_vectors(x, p=None):
    """l_i (6,3) in O-xyz (m): p + R d_i - a_i (eq. 18)."""
    p = _params(p)
    x = _vec(x, 6, "x")
    return x[:3] + p["d"] @ rotation_rpy(x[3:]).T - p["a"]


def inverse_kinematics(x, p=None, limits=None):
    """(l (6,) m, theta (6,) rad, phi (6,) rad) for the pose x (eqs. 17-19).

    `limits` = (l_min, l_max) in m, optional: raises UnreachablePoseError naming the leg outside it.
    """
    Lv = leg_vectors(x, p)
    l = np.linalg.norm(Lv, axis=1)
    for i in range(N_LEGS):
        if l[i] == 0.0:
            raise UnreachablePoseError(f"leg {i + 1}: zero length, the platform joint sits on the base joint")
        if limits is not None and not limits[0] <= l[i] <= limits[1]:
            raise UnreachablePoseError(f"leg {i + 1}: length {l[i]:.6g} m outside [{limits[0]}, {limits[1]}] m")
    theta = np.arctan2(Lv[:, 1], Lv[:, 0])
    phi = np.arctan2(Lv[:, 2], np.hypot(Lv[:, 0], Lv[:, 1]))
    return l, theta, phi


def leg_lengths(x, p=None) -> np.ndarray:
    """The actuated coordinates l (6,) [m] of the pose x (eq 17): the registered closed-form IK."""
    return np.linalg.norm(leg_vectors(x, p), axis=1)


def _leg_frames(l, theta, phi):
    """u, u_theta, u_phi (each (6,3)): the leg direction and its partials in theta, phi."""
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    u = np.column_stack([ct * cp, st * cp, sp])
    u_t = np.column_stack([-st * cp, ct * cp, np.zeros_like(ct)])
    u_p = np.column_stack([-ct * sp, -st * sp, cp])
    return u, u_t, u_p


def _check_singular(phi):
    for i in range(N_LEGS):
        if abs(np.cos(phi[i])) < SINGULAR_COS_PHI:
            raise SingularityError(f"leg {i + 1}: cos(phi) = {np.cos(phi[i]):.3g}, the leg is vertical "
                                   "and its U-joint azimuth theta is undefined (det J_q_i = 0)")


def _per_leg(x, p):
    """Per-leg pieces: q_i, A_i = dl_i/dq_i (6,3,3) = -J_q_i, J_x_i (6,3,6), J_i (6,3,6), R d_i."""
    p = _params(p)
    x = _vec(x, 6, "x")
    l, theta, phi = inverse_kinematics(x, p)
    _check_singular(phi)
    u, u_t, u_p = _leg_frames(l, theta, phi)
    A = np.stack([u, l[:, None] * u_t, l[:, None] * u_p], axis=2)  # columns d l_i / d(l, theta, phi)
    Rd = p["d"] @ rotation_rpy(x[3:]).T
    E = E_matrix(x[3:])
    Jx = np.empty((N_LEGS, 3, 6))
    for i in range(N_LEGS):
        Jx[i, :, :3] = np.eye(3)
        Jx[i, :, 3:] = -skew(Rd[i]) @ E  # eq. 26-30: ld = pd + omega x R d_i
    Ji = np.linalg.solve(A, Jx)  # eq. 32: qd_i = -J_q_i^{-1} J_x_i xd
    return (l, theta, phi), A, Jx, Ji, Rd


def _stack(Ji):
    """Rows of the per-leg (6,3,k) blocks reordered as [l_1..6, theta_1..6, phi_1..6] (eq. 33-34)."""
    return np.concatenate([Ji[:, 0], Ji[:, 1], Ji[:, 2]], axis=0)


def leg_jacobians(x, p=None):
    """(J_qa (6,6), J_q (18,6)): ld = J_qa xd and qd = J_q xd, xd = [pd (m/s), psid (rad/s)] (eqs. 30-34).

    Raises SingularityError if a leg is vertical (cos phi_i = 0).
    """
    _, _, _, Ji, _ = _per_leg(x, p)
    Jq = _stack(Ji)
    return Jq[:N_LEGS], Jq


def J_q_dot(x, xd, p=None):
    """dJ_q/dt (18,6), exact, with qdd = J_q xdd + J_q_dot xd (eqs. 39-40).

    From A_i qd_i = J_x_i xd (A_i = dl_i/dq_i = -J_q_i): Jd_i = A_i^{-1} (Jd_x_i - Ad_i J_i).
    """
    p = _params(p)
    x, xd = _vec(x, 6, "x"), _vec(xd, 6, "xd")
    (l, theta, phi), A, Jx, Ji, Rd = _per_leg(x, p)
    qd = Ji @ xd  # (6,3): [ld, thetad, phid] per leg
    ld, td, pd = qd[:, 0], qd[:, 1], qd[:, 2]
    u, u_t, u_p = _leg_frames(l, theta, phi)
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    u_tt = np.column_stack([-ct * cp, -st * cp, np.zeros_like(ct)])
    u_tp = np.column_stack([st * sp, -ct * sp, np.zeros_like(ct)])
    u_pp = -u
    ud = u_t * td[:, None] + u_p * pd[:, None]
    ud_t = u_tt * td[:, None] + u_tp * pd[:, None]
    ud_p = u_tp * td[:, None] + u_pp * pd[:, None]
    Ad = np.stack([ud, ld[:, None] * u_t + l[:, None] * ud_t, ld[:, None] * u_p + l[:, None] * ud_p], axis=2)
    E = E_matrix(x[3:])
    Ed = E_matrix_dot(x[3:], xd[3:])
    omega = E @ xd[3:]
    Jxd = np.zeros((N_LEGS, 3, 6))
    for i in range(N_LEGS):
        Rd_dot = np.cross(omega, Rd[i])
        Jxd[i, :, 3:] = -skew(Rd_dot) @ E - skew(Rd[i]) @ Ed
    Jid = np.linalg.solve(A, Jxd - Ad @ Ji)
    return _stack(Jid)
