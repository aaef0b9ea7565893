"""Self-checks of the independent Gough-Stewart reference model (tests/reference/tsai_lagrangian.py)."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "tsai_lagrangian", Path(__file__).parent / "reference" / "tsai_lagrangian.py")
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)

TRAJ1, TRAJ2 = "tsai-constant-orientation", "tsai-constant-position"
H = 1e-30  # complex step


def _forces(name, n=201):
    ts = np.linspace(0.0, 2 * np.pi / ref.OMEGA, n)  # 3t in [0, 2 pi]
    return np.array([ref.actuator_forces(*ref.trajectory(name, t)) for t in ts])


@pytest.fixture(scope="module")
def forces1():
    return _forces(TRAJ1)


@pytest.fixture(scope="module")
def forces2():
    return _forces(TRAJ2)


@pytest.mark.parametrize("name", [TRAJ1, TRAJ2])
def test_all_legs_about_7_23_N_at_t0(name):
    np.testing.assert_allclose(ref.actuator_forces(*ref.trajectory(name, 0.0)), 7.23, atol=0.05)


def test_trajectory1_ranges_match_spec(forces1):
    # spec 02 §6.2 [derived] ranges (no-spin model; ours spins, <= 0.016 N apart)
    expected = np.array([[4.01, 13.77], [7.23, 7.47], [1.53, 14.64],
                         [0.32, 15.38], [5.17, 8.03], [5.93, 10.50]])
    got = np.column_stack([forces1.min(axis=0), forces1.max(axis=0)])
    np.testing.assert_allclose(got, expected, atol=0.05)


def test_trajectory2_ranges_match_spec(forces2):
    got = np.column_stack([forces2.min(axis=0), forces2.max(axis=0)])
    np.testing.assert_allclose(got, np.tile([4.32, 9.50], (6, 1)), atol=0.05)


def test_trajectories_are_analytic_derivatives():
    for name in (TRAJ1, TRAJ2):
        t, h = 0.37, 1e-6
        x0, xd0, xdd0 = ref.trajectory(name, t)
        xp, xdp, _ = ref.trajectory(name, t + h)
        xm, xdm, _ = ref.trajectory(name, t - h)
        np.testing.assert_allclose((xp - xm) / (2 * h), xd0, atol=1e-8)
        np.testing.assert_allclose((xdp - xdm) / (2 * h), xdd0, atol=1e-7)
    with pytest.raises(KeyError):
        ref.trajectory("no-such-trajectory", 0.0)


def _potential(x, prm):
    """Total potential energy (J) as a complex-safe function of the pose: platform + legs."""
    L = x[:3] + prm["d"] @ ref.rot(x[3:]).T - prm["a"]
    l = np.sqrt(np.sum(L * L, axis=1))
    sin_phi = L[:, 2] / l
    legs = np.sum((prm["m_2"] * (l - prm["l_c2"]) + prm["m_1"] * prm["l_c1"]) * prm["g"] * sin_phi)
    return (prm["m_p"] + prm["m_c"]) * prm["g"] * x[2] + legs


def _leg_lengths(x, prm):
    L = x[:3] + prm["d"] @ ref.rot(x[3:]).T - prm["a"]
    return np.sqrt(np.sum(L * L, axis=1))


@pytest.mark.parametrize("x", [[-1.5, 0, 1, 0, 0, 0], [-1.4, 0.1, 0.9, 0.1, -0.15, 0.3]])
def test_static_forces_equal_virtual_work(x):
    """At rest, tau = J_qa^{-T} dU/dx: virtual work of gravity, with U and l(x) differentiated directly."""
    prm, x = ref.TABLE1, np.asarray(x, float)
    grad_U = np.array([_potential(x + 1j * H * e, prm).imag / H for e in np.eye(6)])
    J_qa = np.column_stack([_leg_lengths(x + 1j * H * e, prm).imag / H for e in np.eye(6)])
    expected = np.linalg.solve(J_qa.T, grad_U)
    got = ref.actuator_forces(x, np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-12)


def test_platform_coriolis_equals_newton_euler():
    """C_x xd = T_R^T (M_v dT_R/dt xd + [0; w x I w]) for an anisotropic platform inertia."""
    prm = dict(ref.TABLE1, I_p=np.array([[0.08, 0.01, -0.02], [0.01, 0.05, 0.005], [-0.02, 0.005, 0.11]]))
    rng = np.random.default_rng(3)
    x = np.r_[-1.5, 0.0, 1.0, rng.uniform(-0.4, 0.4, 3)]
    xd = rng.normal(size=6)
    E = ref.rate_map(x[3:])
    Ed = ref.rate_map(x[3:] + 1j * H * xd[3:]).imag / H
    R = ref.rot(x[3:])
    I_w = R @ prm["I_p"] @ R.T
    w = E @ xd[3:]
    TR = np.block([[np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), E]])
    ne = TR.T @ np.r_[np.zeros(3), I_w @ (Ed @ xd[3:]) + np.cross(w, I_w @ w)]
    np.testing.assert_allclose(ref.coriolis(ref.platform_mass, x, xd, prm), ne, rtol=1e-12, atol=1e-12)


def _total_energy(x, xd, prm):
    q, qd, _ = ref.joint_motion(x, xd, np.zeros(6), prm)
    kinetic = 0.5 * xd @ ref.platform_mass(x, prm) @ xd + 0.5 * qd @ ref.legs_mass(q, prm) @ qd
    return kinetic + _potential(x, prm)


@pytest.mark.parametrize("name", [TRAJ1, TRAJ2])
def test_actuator_power_equals_energy_rate(name):
    """tau_qa . ld = d/dt (kinetic + potential energy) of the whole machine along the trajectory."""
    prm, h = ref.TABLE1, 1e-5
    for t in (0.1, 0.8, 1.7):
        x, xd, xdd = ref.trajectory(name, t)
        _, qd, _ = ref.joint_motion(x, xd, xdd, prm)
        power = ref.actuator_forces(x, xd, xdd) @ qd[:6]
        rate = (_total_energy(*ref.trajectory(name, t + h)[:2], prm)
                - _total_energy(*ref.trajectory(name, t - h)[:2], prm)) / (2 * h)
        assert power == pytest.approx(rate, rel=1e-7, abs=1e-8)


def test_joint_motion_matches_finite_differences():
    x, xd, xdd = ref.trajectory(TRAJ1, 0.5)
    h = 1e-6
    q, qd, qdd = ref.joint_motion(x, xd, xdd)
    qp, qdp, _ = ref.joint_motion(*ref.trajectory(TRAJ1, 0.5 + h))
    qm, qdm, _ = ref.joint_motion(*ref.trajectory(TRAJ1, 0.5 - h))
    np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-8)
    np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-7)
