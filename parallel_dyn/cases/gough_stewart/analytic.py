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


# --- whole trajectories at once: closed-form IK, maps and inverse dynamics of N poses ------------------------
def _index_error(cls, k, msg):
    """An error of class `cls` carrying the index `k` of the failing sample (read by parallel_dyn.batch)."""
    e = cls(msg)
    e.index = int(k)
    return e


def _cross(a, b):
    """a x b over the last axis (faster than np.cross for small stacked vectors)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def _rotations(psi):
    """R (N,3,3) = Rz Ry Rx of roll-pitch-yaw rows psi (N,3), and E (N,3,3) of omega = E psid (eq 29)."""
    a, b, g = psi.T
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    z = np.zeros_like(a)
    R = np.stack([cg * cb, cg * sb * sa - sg * ca, sg * sa + cg * sb * ca,
                  sg * cb, cg * ca + sg * sb * sa, sg * sb * ca - cg * sa,
                  -sb, cb * sa, cb * ca], axis=-1).reshape(-1, 3, 3)
    E = np.stack([cg * cb, -sg, z, sg * cb, cg, z, -sb, z, z + 1.0], axis=-1).reshape(-1, 3, 3)
    return R, E


def _E_dot_psid(psi, psid):
    """dE/dt psid (N,3): the rate map's derivative along psid applied to psid."""
    _, b, g = psi.T
    _, bd, gd = psid.T
    cb, sb, cg, sg = np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    ad = psid[:, 0]
    return np.stack([(-sg * cb * gd - cg * sb * bd) * ad - cg * gd * bd,
                     (cg * cb * gd - sg * sb * bd) * ad - sg * gd * bd,
                     -cb * bd * ad], axis=-1)


def quaternions_rpy(psi):
    """Unit quaternions (N,4) as (x, y, z, w), Pinocchio's coefficient order, of R = Rz Ry Rx (psi (N,3) [rad])."""
    h = 0.5 * np.asarray(psi, float)
    ca, sa = np.cos(h[:, 0]), np.sin(h[:, 0])
    cb, sb = np.cos(h[:, 1]), np.sin(h[:, 1])
    cg, sg = np.cos(h[:, 2]), np.sin(h[:, 2])
    return np.stack([sa * cb * cg - ca * sb * sg, ca * sb * cg + sa * cb * sg,
                     ca * cb * sg - sa * sb * cg, ca * cb * cg + sa * sb * sg], axis=-1)


def leg_motion(X, Xd, Xdd, a, d):
    """Joint motion of every leg along N platform motions: X, Xd, Xdd (N,6) (pose [m, rad], rpy rates) with
    base points a (6,3) and platform points d (6,3). Returns a dict of (N,6) arrays l, theta, phi and their
    first and second time derivatives (ld, thd, phd, ldd, thdd, phdd), the unit vectors u, u_t = e_z x u,
    u_p (N,6,3), and the platform's R, omega, alpha, R d_i. Leg vector L = l u(theta, phi) (eq 18); its
    rates are projected on the orthogonal u, u_t, u_p (|u_t| = cos phi), so no 3 x 3 solve is needed.
    Raises SingularityError (carrying the sample index) where a leg is vertical."""
    R, E = _rotations(X[:, 3:])
    w = np.einsum("nij,nj->ni", E, Xd[:, 3:])
    al = np.einsum("nij,nj->ni", E, Xdd[:, 3:]) + _E_dot_psid(X[:, 3:], Xd[:, 3:])
    rho = np.einsum("ij,nkj->nik", d, R)  # R d_i (N,6,3)
    W, Al = w[:, None, :], al[:, None, :]
    L = X[:, None, :3] + rho - a
    Ld = Xd[:, None, :3] + _cross(W, rho)
    Ldd = Xdd[:, None, :3] + _cross(Al, rho) + _cross(W, _cross(W, rho))
    l = np.sqrt(_dot(L, L))
    th, ph = np.arctan2(L[..., 1], L[..., 0]), np.arctan2(L[..., 2], np.hypot(L[..., 0], L[..., 1]))
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    bad = np.argwhere(np.abs(cp) < SINGULAR_COS_PHI)
    if bad.size:
        k, i = bad[0]
        raise _index_error(SingularityError, k, f"pose {k}: leg {i + 1}: cos(phi) = {cp[k, i]:.3g}, the leg is "
                                                "vertical and its U-joint azimuth theta is undefined (det J_q_i = 0)")
    z = np.zeros_like(ct)
    u = np.stack([ct * cp, st * cp, sp], axis=-1)
    ut = np.stack([-st * cp, ct * cp, z], axis=-1)
    up = np.stack([-ct * sp, -st * sp, cp], axis=-1)
    lc2 = l * cp * cp
    ld, thd, phd = _dot(u, Ld), _dot(ut, Ld) / lc2, _dot(up, Ld) / l
    utt = np.stack([-ct * cp, -st * cp, z], axis=-1)
    utp = np.stack([st * sp, -ct * sp, z], axis=-1)
    h = (2 * ld[..., None] * (thd[..., None] * ut + phd[..., None] * up)
         + l[..., None] * (thd[..., None] ** 2 * utt + 2 * (thd * phd)[..., None] * utp - phd[..., None] ** 2 * u))
    r = Ldd - h
    return dict(l=l, theta=th, phi=ph, ld=ld, thd=thd, phd=phd, ldd=_dot(u, r), thdd=_dot(ut, r) / lc2,
                phdd=_dot(up, r) / l, u=u, ut=ut, up=up, trig=(ct, st, cp, sp), R=R, omega=w, alpha=al, rho=rho)


class LegModel:
    """The Newton-Euler inverse dynamics of the 6-UPS platform over N samples at once, with every number
    read from a Pinocchio model of the same topology (`from_robot`: base points a_i, platform points d_i,
    the masses, centres of mass and inertias of the yaw link, cylinder, rod and platform, gravity), so it
    holds for any such model, not only Table 1's.

    Per leg (U joint theta about z then phi about -y, prismatic l along the leg, S joint at the rod's
    origin): the generalised inertial forces Q_theta = e_z . M_a, Q_phi = e_phi . M_a (moments about the
    base point a_i of the bodies each joint carries), Q_l = u . F_rod. With f_i the S-joint force of the
    platform on rod i, the two U-joint equations fix its part normal to the leg,
    f_perp = (Q_phi u_p + Q_theta u_t / cos^2 phi) / l; the platform's six Newton-Euler equations then give
    the six axial parts f_par (one 6 x 6 solve a sample, columns the legs' Plücker lines), and the leg
    force is tau_i = Q_l - f_par."""

    def __init__(self, a, d, bodies, platform, gravity):
        self.a, self.d = np.asarray(a, float), np.asarray(d, float)
        self.bodies = bodies  # {"yaw"|"cyl"|"rod": (m (6,), lever (6,3), I (6,3,3))}
        self.platform = platform  # (m, lever (3,), I (3,3))
        self.g = np.asarray(gravity, float)

    @classmethod
    def from_robot(cls, robot):
        """The model of `robot` if it has this platform's topology (joints leg{i}_theta (about z, on the base),
        leg{i}_phi (about -y), leg{i}_l (along x), closures leg{i}_S at the rod's origin, a floating platform
        carrying the task frame, pose task coordinates); else None."""
        m = robot.model
        eye = np.eye(3)
        try:
            if (tuple(robot.task.coordinates) != ("x", "y", "z", "roll", "pitch", "yaw") or robot.task_joint_indices
                    or list(robot.actuated_joints) != [f"leg{i}_l" for i in range(1, 7)] or m.njoints != 20
                    or len(robot.closures) != N_LEGS):
                return None
            jp = m.frames[robot.task_frame_id].parentJoint
            if (m.joints[jp].shortname() != "JointModelFreeFlyer" or m.parents[jp] != 0
                    or not m.frames[robot.task_frame_id].placement.isIdentity()
                    or not m.jointPlacements[jp].isIdentity()):
                return None
            a, d, bodies = [], [], {"yaw": [], "cyl": [], "rod": []}
            for i in range(1, 7):
                jt, jph, jl = (m.getJointId(f"leg{i}_{s}") for s in ("theta", "phi", "l"))
                ok = (m.joints[jt].shortname() == "JointModelRZ" and m.parents[jt] == 0
                      and np.allclose(m.jointPlacements[jt].rotation, eye, atol=0)
                      and m.joints[jph].shortname() == "JointModelRevoluteUnaligned" and m.parents[jph] == jt
                      and np.array_equal(m.joints[jph].extract().axis, [0.0, -1.0, 0.0])
                      and m.jointPlacements[jph].isIdentity()
                      and m.joints[jl].shortname() == "JointModelPX" and m.parents[jl] == jph
                      and m.jointPlacements[jl].isIdentity())
                cl = robot.closures[i - 1]
                rcm = robot.rigid_constraint_models[i - 1]
                ok = ok and (cl.spec.name == f"leg{i}_S" and cl.spec.type == "spherical" and rcm.joint1_id == jl
                             and rcm.joint2_id == jp and rcm.joint1_placement.isIdentity()
                             and cl.rows == slice(3 * (i - 1), 3 * i))
                if not ok:
                    return None
                a.append(m.jointPlacements[jt].translation.copy())
                d.append(rcm.joint2_placement.translation.copy())
                for key, j in (("yaw", jt), ("cyl", jph), ("rod", jl)):
                    I = m.inertias[j]
                    bodies[key].append((I.mass, I.lever.copy(), I.inertia.copy()))
        except (IndexError, AttributeError, RuntimeError, ValueError):
            return None
        bodies = {k: tuple(np.array([b[n] for b in v]) for n in range(3)) for k, v in bodies.items()}
        P = m.inertias[jp]
        return cls(a, d, bodies, (P.mass, P.lever.copy(), P.inertia.copy()), m.gravity.linear.copy())

    def motion(self, X, Xd, Xdd):
        return leg_motion(X, Xd, Xdd, self.a, self.d)

    def inverse_dynamics(self, X, Xd, Xdd, motion=None):
        """(tau (N,6) [N] along the legs, f (N,6,3) [N] the S-joint force of the platform on each rod, world
        frame) for N platform motions (N,6); `motion`: `self.motion(X, Xd, Xdd)` if already computed."""
        k = self.motion(X, Xd, Xdd) if motion is None else motion
        u, ut, up = k["u"], k["ut"], k["up"]
        ct, st, cp, sp = k["trig"]
        z, one = np.zeros_like(ct), np.ones_like(ct)
        ez = np.stack([z, z, one], axis=-1)
        ephi = np.stack([st, -ct, z], axis=-1)
        thd, phd, thdd, phdd = (k[n][..., None] for n in ("thd", "phd", "thdd", "phdd"))
        w_yaw, al_yaw = thd * ez, thdd * ez
        w_leg = w_yaw + phd * ephi
        al_leg = al_yaw + phdd * ephi + phd * thd * np.stack([ct, st, z], axis=-1)
        R_yaw = np.stack([ct, -st, z, st, ct, z, z, z, one], axis=-1).reshape(ct.shape + (3, 3))
        R_leg = np.stack([u, -ephi, up], axis=-1)  # Rz(theta) Ry(-phi): columns u, -e_phi, u_p
        zero3 = np.zeros_like(u)
        _, M_yaw = self._wrench("yaw", R_yaw, w_yaw, al_yaw, zero3, zero3)
        _, M_cyl = self._wrench("cyl", R_leg, w_leg, al_leg, zero3, zero3)
        l, ld, ldd = k["l"][..., None], k["ld"][..., None], k["ldd"][..., None]
        rod_origin = l * u
        acc_rod = ldd * u + 2 * ld * _cross(w_leg, u) + _cross(al_leg, rod_origin) + _cross(w_leg, _cross(w_leg, rod_origin))
        F_rod, M_rod = self._wrench("rod", R_leg, w_leg, al_leg, acc_rod, rod_origin)
        M_leg = M_cyl + M_rod
        Q_th = _dot(ez, M_leg + M_yaw)
        Q_ph = _dot(ephi, M_leg)
        Q_l = _dot(u, F_rod)
        f_perp = (Q_ph[..., None] * up + (Q_th / (cp * cp))[..., None] * ut) / l
        # the platform: F_p = -sum f_i, N_p = -sum (rho_i - r_c) x f_i about its centre of mass
        mp, lever, Ip = self.platform
        R, w, al = k["R"], k["omega"], k["alpha"]
        rc = R @ lever
        acc_c = Xdd[:, :3] + _cross(al, rc) + _cross(w, _cross(w, rc))
        Fp = mp * (acc_c - self.g)
        Iw = R @ Ip @ np.swapaxes(R, -1, -2)
        Np = np.einsum("nij,nj->ni", Iw, al) + _cross(w, np.einsum("nij,nj->ni", Iw, w))
        arm = k["rho"] - rc[:, None, :]
        A = np.concatenate([u, _cross(arm, u)], axis=-1)  # (N, 6 legs, 6)
        rhs = -np.concatenate([Fp + f_perp.sum(axis=1), Np + _cross(arm, f_perp).sum(axis=1)], axis=-1)
        f_par = np.linalg.solve(np.swapaxes(A, -1, -2), rhs[..., None])[..., 0]
        return Q_l - f_par, f_perp + f_par[..., None] * u, R_leg

    def _wrench(self, key, Rb, w, al, acc_origin, r_origin):
        """Inertial force F = m (a_c - g) and moment about the leg's base point, r_c x F + I_w alpha + w x I_w w,
        of body `key` of every leg (rotation Rb, angular velocity and acceleration w, al; its frame origin at
        r_origin from the base point, accelerating at acc_origin apart from the rotation's part)."""
        m, lever, I = self.bodies[key]
        rc_local = (Rb @ lever[:, :, None])[..., 0]
        rc = r_origin + rc_local
        ac = acc_origin + _cross(al, rc_local) + _cross(w, _cross(w, rc_local))
        F = m[:, None] * (ac - self.g)
        Iw = Rb @ I @ np.swapaxes(Rb, -1, -2)
        return F, _cross(rc, F) + (Iw @ al[..., None])[..., 0] + _cross(w, (Iw @ w[..., None])[..., 0])


class BatchSolver:
    """The registered closed forms of whole trajectories (robot.yaml `closed_forms.batch`, protocol
    `parallel_dyn.batch.BatchSolver`) of a robot with this platform's topology: leg IK and joint rates in
    closed form, inverse dynamics by `LegModel`, full Pinocchio configurations."""

    def __init__(self, robot, legs: LegModel):
        self.legs, self.nq = legs, robot.nq
        self.iq = {s: np.array([robot.joint_q_index(f"leg{i}_{s}") for i in range(1, 7)]) for s in ("theta", "phi", "l")}
        jp = robot.model.frames[robot.task_frame_id].parentJoint
        self.iq_platform = robot.model.joints[jp].idx_q

    def _configurations(self, X, k):
        q = np.empty((len(X), self.nq))
        for s, key in (("theta", "theta"), ("phi", "phi"), ("l", "l")):
            q[:, self.iq[s]] = k[key]
        i = self.iq_platform
        q[:, i:i + 3] = X[:, :3]
        q[:, i + 3:i + 7] = quaternions_rpy(X[:, 3:])
        return q

    def actuated_reference(self, X, Xd, Xdd):
        k = self.legs.motion(X, Xd, Xdd)
        return k["l"], k["ld"], k["ldd"], self._configurations(X, k)

    def inverse_dynamics(self, X, Xd, Xdd):
        k = self.legs.motion(X, Xd, Xdd)
        tau, f, R_leg = self.legs.inverse_dynamics(X, Xd, Xdd, motion=k)
        # lam: the closure's force on the platform (-f), in the rod's anchor frame (R_leg)
        lam = -np.einsum("nlji,nlj->nli", R_leg, f).reshape(len(X), 3 * N_LEGS)
        return k["l"], k["ld"], k["ldd"], tau, lam, self._configurations(X, k)


def batch_solver(robot):
    """`BatchSolver` of `robot`, or None when it is not a 6-UPS platform of this topology (`LegModel.from_robot`)."""
    legs = LegModel.from_robot(robot)
    return None if legs is None else BatchSolver(robot, legs)
