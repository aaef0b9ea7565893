"""A planar two-link arm in a vertical plane, written out by hand for the controllers' tests (nothing is
taken from the package): its inertia M(q), the Christoffel Coriolis matrix C(q, qd) (dM/dt - 2 C
skew-symmetric), gravity g(q), all linear in five parameters p (`arm_parameters`), and the regressors
tau = Y(q, qd, qdd) p and Y_SL(q, qd, vr, ar) p = M ar + C(q, qd) vr + g."""
import numpy as np

G0, L1, L2 = 9.81, 0.5, 0.4  # gravity [m/s^2], link lengths [m]


def arm_parameters(m1=1.0, m2=0.8, lc1=0.25, lc2=0.2, I1=0.02, I2=0.015):
    """M11 = a1 + 2 a3 c2, M12 = a2 + a3 c2, M22 = a2; g1 = a4 c1 + a5 c12, g2 = a5 c12."""
    return np.array([I1 + m1 * lc1 ** 2 + I2 + m2 * (L1 ** 2 + lc2 ** 2), I2 + m2 * lc2 ** 2, m2 * L1 * lc2,
                     G0 * (m1 * lc1 + m2 * L1), G0 * m2 * lc2])


def M_of(p, q):
    c2 = np.cos(q[1])
    return np.array([[p[0] + 2 * p[2] * c2, p[1] + p[2] * c2], [p[1] + p[2] * c2, p[1]]])


def C_of(p, q, v):
    return p[2] * np.sin(q[1]) * np.array([[-v[1], -(v[0] + v[1])], [v[0], 0.0]])


def Mdot_of(p, q, v):
    return -p[2] * np.sin(q[1]) * v[1] * np.array([[2.0, 1.0], [1.0, 0.0]])


def g_of(p, q):
    return np.array([p[3] * np.cos(q[0]) + p[4] * np.cos(q[0] + q[1]), p[4] * np.cos(q[0] + q[1])])


def Y_of(q, v, a):
    """tau = Y(q, qd, qdd) p."""
    c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
    return np.array([[a[0], a[1], c2 * (2 * a[0] + a[1]) - s2 * (2 * v[0] * v[1] + v[1] ** 2), c1, c12],
                     [0.0, a[0] + a[1], c2 * a[0] + s2 * v[0] ** 2, 0.0, c12]])


def Ysl_of(q, v, vr, ar):
    """Y_SL p = M ar + C(q, qd) vr + g."""
    c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
    return np.array([[ar[0], ar[1], c2 * (2 * ar[0] + ar[1]) - s2 * (v[1] * vr[0] + (v[0] + v[1]) * vr[1]), c1, c12],
                     [0.0, ar[0] + ar[1], c2 * ar[0] + s2 * v[0] * vr[0], 0.0, c12]])


def qdd_of(p, q, v, tau):
    """The arm's acceleration: M qdd + C qd + g = tau."""
    return np.linalg.solve(M_of(p, q), tau - C_of(p, q, v) @ v - g_of(p, q))
