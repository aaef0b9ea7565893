"""Checks of the plain-numpy analytic models: Veloce (spec 01) and Gough-Stewart kinematics (spec 02)."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from parallel_dyn.cases.gough_stewart import analytic as gs
from parallel_dyn.cases.veloce import analytic as ve

_spec = importlib.util.spec_from_file_location(
    "tsai_lagrangian", Path(__file__).parent / "reference" / "tsai_lagrangian.py")
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)

P = ve.DEFAULT
POSES = [(0, 0, -0.5, 0), (0.1, -0.05, -0.55, 0), (0.05, 0.08, -0.45, 0.9), (-0.12, 0.03, -0.6, -1.5)]


# --- Veloce: kinematics -------------------------------------------------------------------------------

@pytest.mark.parametrize("X, q_deg", [
    ((0, 0, -0.5, 0), [-14.581] * 4),
    ((0, 0, -0.4, 0), [14.335] * 4),
    ((0.1, -0.05, -0.55, 0), [-15.627, -37.477, -44.014, -23.174]),
])
def test_veloce_ik_checkpoints(X, q_deg):
    np.testing.assert_allclose(np.degrees(ve.inverse_kinematics(X)), q_deg, atol=1e-3)


@pytest.mark.parametrize("X", POSES)
def test_veloce_ik_closes_the_loops(X):
    q = ve.inverse_kinematics(X)
    lengths = np.linalg.norm(ve.platform_points(X) - ve.elbows(q), axis=1)
    np.testing.assert_allclose(lengths, P["l"], atol=1e-12)
    # elbow outward: B_i is farther from the axis than the other circle-sphere intersection
    assert np.all(np.cos(q) > 0)


def test_veloce_platform_model():
    X = np.array([0.01, 0.02, -0.5, 2 * np.pi])
    C = ve.platform_points(X)
    np.testing.assert_allclose(C[[1, 3], 2] - C[[0, 2], 2], P["lead"])  # one turn = one lead
    h, dC = 1e-6, ve.platform_points_jacobian(X)
    for k in range(4):
        e = np.eye(4)[k] * h
        np.testing.assert_allclose((ve.platform_points(X + e) - ve.platform_points(X - e)) / (2 * h),
                                   dC[:, :, k], atol=1e-9)


def test_veloce_unreachable_names_chain():
    with pytest.raises(ve.UnreachablePoseError, match=r"reach of chain 1 \(discriminant .*chain 4 \(") as err:
        ve.inverse_kinematics((0, 0.45, -0.5, 0))
    assert "chain 2" not in str(err.value)  # chain 2 (towards +y) still reaches
    with pytest.raises(ve.UnreachablePoseError, match="actuator plane"):
        ve.inverse_kinematics((0.5, 0, 0, 0))
    with pytest.raises(ValueError, match="length 4"):
        ve.inverse_kinematics((0, 0, -0.5))


@pytest.mark.parametrize("X", POSES)
def test_veloce_jacobian_inverse_is_ik_derivative(X):
    X = np.asarray(X, float)
    q = ve.inverse_kinematics(X)
    h = 1e-6
    fd = np.column_stack([(ve.inverse_kinematics(X + h * e) - ve.inverse_kinematics(X - h * e)) / (2 * h)
                          for e in np.eye(4)])
    Jinv = ve.jacobian_inverse(q, X)
    np.testing.assert_allclose(Jinv, fd, rtol=1e-6, atol=1e-7 * np.abs(fd).max())
    np.testing.assert_allclose(ve.jacobian(q, X) @ Jinv, np.eye(4), atol=1e-10)


def _veloce_motion(t):
    """A smooth test motion X(t) near the workspace centre, with analytic Xd, Xdd."""
    X0 = np.array([0.02, -0.01, -0.5, 0.2])
    amp = np.array([0.05, 0.04, 0.05, 0.8])
    w = np.array([3.0, 5.0, 4.0, 7.0])
    ph = np.array([0.1, 0.7, 1.3, 2.0])
    s, c = np.sin(w * t + ph), np.cos(w * t + ph)
    return X0 + amp * s, amp * w * c, -amp * w**2 * s


def _veloce_state(t):
    X, Xd, Xdd = _veloce_motion(t)
    q = ve.inverse_kinematics(X)
    qd = ve.jacobian_inverse(q, X) @ Xd
    Jd = ve.jacobian_dot(q, qd, X, Xd)
    qdd = ve.jacobian_inverse(q, X) @ (Xdd - Jd @ qd)
    return X, Xd, q, qd, qdd


@pytest.mark.parametrize("t", [0.0, 0.4, 1.1])
def test_veloce_jacobian_dot_matches_finite_differences(t):
    h = 1e-6
    X, Xd, q, qd, _ = _veloce_state(t)
    J = {}
    for sgn in (-1, 1):
        Xs = _veloce_motion(t + sgn * h)[0]
        J[sgn] = ve.jacobian(ve.inverse_kinematics(Xs), Xs)
    fd = (J[1] - J[-1]) / (2 * h)
    np.testing.assert_allclose(ve.jacobian_dot(q, qd, X, Xd), fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())


def test_veloce_serial_singularity_names_chain():
    # forearms in line with the rear arms (arm fully stretched): w_i^T s_i = 0
    xc = P["r_p"] - P["r_b"]
    z = -np.sqrt((P["L"] + P["l"]) ** 2 - xc**2)
    X = np.array([0.0, 0.0, z, 0.0])
    q = np.full(4, np.arctan2(z, xc))
    with pytest.raises(ve.SingularityError, match="serial .*chain 1"):
        ve.jacobian(q, X)


def test_veloce_inconsistent_state_is_rejected():
    X = np.array([0.0, 0.0, -0.5, 0.0])
    with pytest.raises(ValueError, match="chain 1: q and X are inconsistent"):
        ve.jacobian(ve.inverse_kinematics(X) + 0.01, X)


# --- Veloce: simplified dynamic model -----------------------------------------------------------------

def test_veloce_placeholder_arm_values():
    # spec 01 6.4: 8.81e-3 kg m^2 "plus the (unknown) rotor inertia", a parameter of ours
    assert ve.arm_inertia({**P, "rotor_inertia": 0.0})[0, 0] == pytest.approx(8.81e-3, rel=2e-3)
    assert P["rotor_inertia"] > 0
    assert ve.arm_inertia()[0, 0] - ve.arm_inertia({**P, "rotor_inertia": 0.0})[0, 0] == pytest.approx(P["rotor_inertia"])
    assert ve.arm_mass_moment() / (P["m_a"] + P["m_f"] / 2) == pytest.approx(0.1069, abs=1e-4)
    Mp = ve.platform_mass_matrix()
    assert Mp[0, 0] == pytest.approx(P["m_p"] + 2 * P["m_f"])  # 1.159 kg (spec 01 §6.4)


@pytest.mark.parametrize("t", [0.0, 0.3, 0.9])
def test_veloce_mass_matrix_spd(t):
    X, _, q, qd, _ = _veloce_state(t)
    M, _, _ = ve.simplified_model(q, qd, X=X)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("X", POSES)
def test_veloce_gravity_is_potential_gradient(X):
    """G = dU/dq, checked as J^T dU/dX with U(X) = U(IK(X), X) (static hold by virtual work)."""
    X = np.asarray(X, float)
    q = ve.inverse_kinematics(X)
    _, _, G = ve.simplified_model(q, np.zeros(4), X=X)
    h = 1e-6

    def U(Xs):
        return ve.potential_energy(ve.inverse_kinematics(Xs), Xs)

    dU_dX = np.array([(U(X + h * e) - U(X - h * e)) / (2 * h) for e in np.eye(4)])
    np.testing.assert_allclose(G, ve.jacobian(q, X).T @ dU_dX, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("t", [0.1, 0.5, 1.3])
def test_veloce_energy_balance_and_skew_symmetry(t):
    h = 1e-5
    X, Xd, q, qd, qdd = _veloce_state(t)
    M, C, G = ve.simplified_model(q, qd, X=X)
    tau = M @ qdd + C @ qd + G

    def kinetic_and_M(ts):
        Xs, _, qs, qds, _ = _veloce_state(ts)
        Ms = ve.simplified_model(qs, qds, X=Xs)[0]
        return 0.5 * qds @ Ms @ qds, Ms

    (Tp, Mplus), (Tm, Mminus) = kinetic_and_M(t + h), kinetic_and_M(t - h)
    assert (Tp - Tm) / (2 * h) == pytest.approx(qd @ (tau - G), rel=1e-7)
    N = (Mplus - Mminus) / (2 * h) - 2 * C
    assert abs(qd @ N @ qd) < 1e-7 * abs(qd @ (Mplus - Mminus) / (2 * h) @ qd) + 1e-12
    np.testing.assert_allclose(N + N.T, 0, atol=1e-7 * np.abs(N).max())


def test_veloce_model_overrides():
    X = np.array([0.0, 0.0, -0.5, 0.0])
    q = ve.inverse_kinematics(X)
    M1, _, G1 = ve.simplified_model(q, np.zeros(4), r_Ga=0.0, I_a=0.0, X=X)
    J = ve.jacobian(q, X)
    np.testing.assert_allclose(M1, J.T @ ve.platform_mass_matrix() @ J)
    np.testing.assert_allclose(G1, J.T @ ve.platform_mass_matrix() @ [0, 0, P["g"], 0])


# --- Gough-Stewart kinematics -------------------------------------------------------------------------

HOME = np.array([-1.5, 0.0, 1.0, 0.0, 0.0, 0.0])
GS_POSES = [HOME, np.array([-1.4, 0.1, 0.9, 0.1, -0.15, 0.3]), np.array([-1.6, -0.12, 1.15, -0.2, 0.1, -0.25])]


def test_gs_home_pose():
    l, theta, phi = gs.inverse_kinematics(HOME)
    np.testing.assert_allclose(l, [1.26133, 1.26170, 1.26170, 1.26133, 1.26172, 1.26172], atol=1e-5)
    np.testing.assert_allclose(np.degrees(phi), 28.40, atol=0.01)
    np.testing.assert_allclose(np.degrees(theta), [-44.60, -75.39, 75.39, 44.60, -164.59, 164.59], atol=0.01)


def test_gs_rotation_and_rate_map():
    psi, psid = np.array([0.3, -0.4, 1.1]), np.array([0.7, -1.2, 0.5])
    a, b, g = psi
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    Rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
    R = gs.rotation_rpy(psi)
    np.testing.assert_allclose(R, Rz @ Ry @ Rx, atol=1e-15)
    h = 1e-6
    Rdot = (gs.rotation_rpy(psi + h * psid) - gs.rotation_rpy(psi - h * psid)) / (2 * h)
    np.testing.assert_allclose(Rdot @ R.T, gs.skew(gs.E_matrix(psi) @ psid), atol=1e-9)
    Eb = np.array([[1, 0, -np.sin(b)], [0, np.cos(a), np.cos(b) * np.sin(a)],
                   [0, -np.sin(a), np.cos(b) * np.cos(a)]])
    np.testing.assert_allclose(gs.E_matrix(psi), R @ Eb, atol=1e-15)  # eq. 29 as printed
    Edot = (gs.E_matrix(psi + h * psid) - gs.E_matrix(psi - h * psid)) / (2 * h)
    np.testing.assert_allclose(gs.E_matrix_dot(psi, psid), Edot, atol=1e-9)


def _gs_q(x):
    return np.concatenate(gs.inverse_kinematics(x))


@pytest.mark.parametrize("x", GS_POSES)
def test_gs_jacobians_match_finite_differences(x):
    h = 1e-6
    fd = np.column_stack([(_gs_q(x + h * e) - _gs_q(x - h * e)) / (2 * h) for e in np.eye(6)])
    J_qa, J_q = gs.leg_jacobians(x)
    np.testing.assert_allclose(J_q, fd, atol=1e-8)
    np.testing.assert_allclose(J_qa, fd[:6], atol=1e-8)
    np.testing.assert_allclose(J_q, ref.velocity_jacobian(x), atol=1e-12)  # independent route


@pytest.mark.parametrize("x", GS_POSES)
def test_gs_J_q_dot_matches_finite_differences(x):
    xd = np.array([0.3, -0.2, 0.25, 0.8, -0.5, 1.1])
    h = 1e-6
    fd = (gs.leg_jacobians(x + h * xd)[1] - gs.leg_jacobians(x - h * xd)[1]) / (2 * h)
    Jd = gs.J_q_dot(x, xd)
    np.testing.assert_allclose(Jd, fd, atol=1e-7)
    xdd = np.array([-1.0, 0.4, 0.2, 2.0, 1.5, -0.7])
    _, _, qdd = ref.joint_motion(x, xd, xdd)
    np.testing.assert_allclose(gs.leg_jacobians(x)[1] @ xdd + Jd @ xd, qdd, atol=1e-11)


def test_gs_errors_name_the_leg():
    with pytest.raises(gs.UnreachablePoseError, match="leg 1: length"):
        gs.inverse_kinematics(HOME, limits=(1.2615, 2.0))
    p = gs.TABLE1
    vertical = np.r_[p["a"][0] - p["d"][0] + [0.0, 0.0, 1.0], 0.0, 0.0, 0.0]
    with pytest.raises(gs.SingularityError, match="leg 1"):
        gs.leg_jacobians(vertical)
    with pytest.raises(ValueError, match="length 6"):
        gs.leg_jacobians(HOME[:5])
