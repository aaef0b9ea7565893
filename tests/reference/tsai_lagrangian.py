"""Independent reference: Gough-Stewart actuator forces from the book's subsystem Lagrangian model.

Spec 02 eqs. 43-65, written from scratch in plain numpy; it imports nothing from parallel_dyn.
- Platform subsystem in task coordinates x = [p (m), roll, pitch, yaw (rad)], R = Rz Ry Rx:
  T = 1/2 xd^T D_x(x) xd with D_x = T_R^T diag(m I3, R I_p R^T) T_R (eq. 45), U = m g z (eq. 46).
- Legs subsystem in q = [l_1..6, theta_1..6, phi_1..6]: cylinder (CM at l_c1 from a_i) and rod (CM at
  l - l_c2), both with the angular velocity of eq. 49, i.e. a U joint whose first axis is vertical
  (theta about z, then phi) and cylinder frame R_z(theta) R_y(-phi), body x along the leg.  So the leg
  DOES spin about its axis at thetad sin(phi) (the spec's leg-spin remark, spec 02 §6.2).
- Coriolis vectors C v = Dd v - 1/2 d(v^T D v)/dq, both terms by complex-step differentiation of the
  mass matrices (exact to rounding, no step-size error).
- Multipliers eliminated as in eqs. 61-63: lambda from the platform equation, tau_r for the 18 joints,
  tau_qa = T^T tau_r.
Joint rates and accelerations come from explicit spherical-coordinate derivatives of the leg vector
(a different route from the Jacobian formulas of the package).
"""
import numpy as np

TABLE1 = {
    "a": np.array([[-2.12, 1.374, 0.0], [-2.38, 1.224, 0.0], [-2.38, -1.224, 0.0],
                   [-2.12, -1.374, 0.0], [0.0, -0.15, 0.0], [0.0, 0.15, 0.0]]),
    "d": np.array([[0.17, 0.595, -0.4], [-0.6, 0.15, -0.4], [-0.6, -0.15, -0.4],
                   [0.17, -0.595, -0.4], [0.43, -0.445, -0.4], [0.43, 0.445, -0.4]]),
    "m_p": 1.5, "m_c": 0.0,
    "m_1": 0.1, "m_2": 0.1,
    "l_c1": 0.25, "l_c2": 0.25,
    "I_p": 0.08, "I_c": 0.0,
    "I_1": 0.00625, "I_2": 0.00625,
    "g": 9.81,
}

N = 6
CSTEP = 1e-30  # complex step: error O(h^2) is far below rounding


# --- rotations (complex-safe) -------------------------------------------------------------------------

def rot(psi):
    """R = Rz(gamma) Ry(beta) Rx(alpha)."""
    a, b, g = psi
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    Rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rate_map(psi):
    """E with omega_world = E psid: R [[1,0,-sb],[0,ca,cb sa],[0,-sa,cb ca]] (eq. 29)."""
    a, b, _ = psi
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    Eb = np.array([[1, 0, -sb], [0, ca, cb * sa], [0, -sa, cb * ca]])
    return rot(psi) @ Eb


def _iso(I):
    I = np.asarray(I)
    return I * np.eye(3) if I.ndim == 0 else I


# --- kinematics: IK, rates, accelerations ------------------------------------------------------------

def leg_state(x, xd, xdd, prm):
    """Leg vectors L (6,3) and their first and second time derivatives (O-xyz)."""
    p, psi = x[:3], x[3:]
    R = rot(psi)
    r = prm["d"] @ R.T  # R d_i
    E = rate_map(psi)
    w = E @ xd[3:]
    # alpha = d(E psid)/dt; dE/dt psid by complex step along psid (exact)
    Ed_psid = (rate_map(psi + 1j * CSTEP * xd[3:]).imag / CSTEP) @ xd[3:]
    al = E @ xdd[3:] + Ed_psid
    L = p + r - prm["a"]
    Ld = xd[:3] + np.cross(w, r)
    Ldd = xdd[:3] + np.cross(al, r) + np.cross(w, np.cross(w, r))
    return L, Ld, Ldd


def joint_motion(x, xd, xdd, prm=TABLE1):
    """q, qd, qdd (18,) each, ordered [l, theta, phi], from explicit spherical-coordinate derivatives."""
    L, Ld, Ldd = leg_state(np.asarray(x, float), np.asarray(xd, float), np.asarray(xdd, float), prm)
    X, Y, Z = L.T
    Xd, Yd, Zd = Ld.T
    Xdd, Ydd, Zdd = Ldd.T
    l = np.sqrt(X**2 + Y**2 + Z**2)
    ld = (X * Xd + Y * Yd + Z * Zd) / l
    ldd = (Xd**2 + Yd**2 + Zd**2 + X * Xdd + Y * Ydd + Z * Zdd - ld**2) / l
    P = X**2 + Y**2
    rho = np.sqrt(P)
    th = np.arctan2(Y, X)
    Nn = X * Yd - Y * Xd
    thd = Nn / P
    thdd = (X * Ydd - Y * Xdd) / P - Nn * 2 * (X * Xd + Y * Yd) / P**2
    ph = np.arctan2(Z, rho)
    rhod = (X * Xd + Y * Yd) / rho
    rhodd = (Xd**2 + Yd**2 + X * Xdd + Y * Ydd - rhod**2) / rho
    phd = (rho * Zd - Z * rhod) / l**2
    phdd = (rho * Zdd - Z * rhodd) / l**2 - 2 * phd * ld / l
    cat = np.concatenate
    return cat([l, th, ph]), cat([ld, thd, phd]), cat([ldd, thdd, phdd])


def velocity_jacobian(x, prm=TABLE1):
    """J_q (18,6) with qd = J_q xd, column by column from the (linear) rate map."""
    zero = np.zeros(6)
    return np.column_stack([joint_motion(x, e, zero, prm)[1] for e in np.eye(6)])


# --- subsystem models ---------------------------------------------------------------------------------

def platform_mass(x, prm=TABLE1):
    """D_x(x) (6,6), complex-safe: T_R^T diag((m_p+m_c) I3, R (I_p+I_c) R^T) T_R."""
    psi = x[3:]
    R, E = rot(psi), rate_map(psi)
    I = R @ (_iso(prm["I_p"]) + _iso(prm["I_c"])) @ R.T
    D = np.zeros((6, 6), dtype=np.result_type(x, float))
    D[:3, :3] = (prm["m_p"] + prm["m_c"]) * np.eye(3)
    D[3:, 3:] = E.T @ I @ E
    return D


def legs_mass(q, prm=TABLE1):
    """D_s(q) (18,18), complex-safe, from eqs. 47-57 (body inertias in the cylinder frame)."""
    D = np.zeros((18, 18), dtype=np.result_type(q, float))
    I1, I2 = _iso(prm["I_1"]), _iso(prm["I_2"])
    for i in range(N):
        l, th, ph = q[i], q[N + i], q[2 * N + i]
        ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
        u = np.array([ct * cp, st * cp, sp])
        u_t = np.array([-st * cp, ct * cp, 0 * ct])
        u_p = np.array([-ct * sp, -st * sp, cp])
        Ev1 = prm["l_c1"] * np.column_stack([0 * u, u_t, u_p])  # eq. 48
        Ev2 = np.column_stack([u, (l - prm["l_c2"]) * u_t, (l - prm["l_c2"]) * u_p])  # eq. 53
        Ew = np.array([[0 * sp, sp, 0 * sp], [0 * sp, 0 * sp, -1 + 0 * sp], [0 * sp, cp, 0 * sp]])  # eq. 49
        Mi = (prm["m_1"] * Ev1.T @ Ev1 + Ew.T @ I1 @ Ew + prm["m_2"] * Ev2.T @ Ev2 + Ew.T @ I2 @ Ew)
        idx = [i, N + i, 2 * N + i]
        D[np.ix_(idx, idx)] = Mi
    return D


def legs_gravity(q, prm=TABLE1):
    """G_s = dU_s/dq (18,), U_s = sum_i [m_2 (l_i - l_c2) + m_1 l_c1] g sin phi_i (eq. 57)."""
    l, ph = q[:N], q[2 * N:]
    G = np.zeros(18)
    G[:N] = prm["m_2"] * prm["g"] * np.sin(ph)
    G[2 * N:] = (prm["m_2"] * (l - prm["l_c2"]) + prm["m_1"] * prm["l_c1"]) * prm["g"] * np.cos(ph)
    return G


def coriolis(mass, q, v, prm=TABLE1):
    """C(q, v) v = Dd v - 1/2 d(v^T D v)/dq for T = 1/2 v^T D(q) v, by complex-step differentiation."""
    Dd = mass(q + 1j * CSTEP * v, prm).imag / CSTEP  # dD/dt along v
    grad = np.array([(v @ mass(q + 1j * CSTEP * e, prm) @ v).imag / CSTEP for e in np.eye(len(q))])
    return Dd @ v - 0.5 * grad


def constraint_jacobians(x, q, prm=TABLE1):
    """dGamma/dx (18,6) and dGamma/dq (18,18) of Gamma_i = a_i + l_i u_i - p - R d_i (eq. 12).

    Rows are grouped by leg (3 per leg); the residual is linear in p and smooth in psi, q, so the
    complex step gives both Jacobians exactly.
    """
    def gamma(xx, qq):
        l, th, ph = qq[:N], qq[N:2 * N], qq[2 * N:]
        u = np.stack([np.cos(th) * np.cos(ph), np.sin(th) * np.cos(ph), np.sin(ph)], axis=1)
        return (prm["a"] + l[:, None] * u - xx[:3] - prm["d"] @ rot(xx[3:]).T).ravel()

    Gx = np.column_stack([gamma(x + 1j * CSTEP * e, q).imag / CSTEP for e in np.eye(6)])
    Gq = np.column_stack([gamma(x, q + 1j * CSTEP * e).imag / CSTEP for e in np.eye(18)])
    return Gx, Gq


# --- the model ----------------------------------------------------------------------------------------

def actuator_forces(x, xd, xdd, params=TABLE1):
    """tau_qa (6,) in N: actuator forces for the task motion (x, xd, xdd), eqs. 58-63."""
    x, xd, xdd = (np.asarray(a, dtype=float) for a in (x, xd, xdd))
    q, qd, qdd = joint_motion(x, xd, xdd, params)
    Fx = (platform_mass(x, params) @ xdd + coriolis(platform_mass, x, xd, params)
          + np.array([0, 0, (params["m_p"] + params["m_c"]) * params["g"], 0, 0, 0]))
    Fq = legs_mass(q, params) @ qdd + coriolis(legs_mass, q, qd, params) + legs_gravity(q, params)
    Gx, Gq = constraint_jacobians(x, q, params)
    lam = np.linalg.pinv(Gx.T) @ Fx  # eq. 61: platform equation D_x xdd + C_x xd + G_x = Gx^T lambda
    tau_r = Fq - Gq.T @ lam  # virtual joint forces, all 18 joints
    Jq = velocity_jacobian(x, params)
    T = np.vstack([np.eye(N), Jq[N:] @ np.linalg.inv(Jq[:N])])  # eq. 37: qd = T ld
    return T.T @ tau_r  # eq. 63


# --- validation trajectories (spec 02 §6.2) -----------------------------------------------------------

OMEGA = 3.0  # rad/s


def trajectory(name, t):
    """(x, xd, xdd), each (6,), of a validation trajectory at time t (s), analytically."""
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    x, xd, xdd = np.zeros(6), np.zeros(6), np.zeros(6)
    if name == "tsai-constant-orientation":
        x[:3] = [-1.5 + 0.2 * s, 0.2 * s, 1 + 0.2 * s]
        xd[:3] = 0.2 * OMEGA * c
        xdd[:3] = -0.2 * OMEGA**2 * s
    elif name == "tsai-constant-position":
        x[:3] = [-1.5, 0.0, 1.0]
        x[5], xd[5], xdd[5] = 0.35 * s, 0.35 * OMEGA * c, -0.35 * OMEGA**2 * s
    else:
        raise KeyError(f"unknown trajectory {name!r}; known: tsai-constant-orientation, tsai-constant-position")
    return x, xd, xdd
