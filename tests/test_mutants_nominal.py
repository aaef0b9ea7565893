"""parallel_dyn.nominal against its mutmut mutants (pyproject.toml [tool.mutmut]).

The actuated model tau_a = M aa + c + g of the closed chain against its energies (Pinocchio's kinetic and
potential energy of the closed configuration, by finite differences in the actuated coordinates):
T = va' M va / 2, g = dV/dqa, va' c = va' dM/dt va / 2; a base accelerating with a is gravity g0 - a
(free fall: weightless); the task-space model tau_a = J' (Lambda xdd + mu + p) against the joint-space
one, with J the derivative of forward kinematics. Robots: the four-bar (two assembly branches) and the
Delta. Equivalent mutants: tools/equivalent_mutants.md."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K
from parallel_dyn.nominal import ClosedChainModel, feedforward

H = 1e-6


def _energies(r, qa, va, gravity=None):
    """(T, V) of the closed configuration with actuated (qa, va), optionally under another gravity."""
    m = pin.Model(r.model)
    if gravity is not None:
        m.gravity.linear = np.asarray(gravity, float)
    rd = r.create_data()
    q = K.complete_configuration(r, rd, qa, q_guess=r.q_home)
    v = K.velocity_map(r, rd, q) @ va
    d = m.createData()
    return pin.computeKineticEnergy(m, d, q, v), pin.computePotentialEnergy(m, d, q)


def _grad_V(r, qa, gravity=None):
    e = np.eye(len(qa))
    return np.array([(_energies(r, qa + H * e[k], 0 * qa, gravity)[1] - _energies(r, qa - H * e[k], 0 * qa, gravity)[1])
                     / (2 * H) for k in range(len(qa))])


@pytest.fixture(scope="module")
def delta():
    r = pd.load("delta")
    return r, r.q_home[r.idx_qa] + np.array([0.05, -0.03, 0.02])


def test_the_actuated_model_is_the_closed_chains_energy(delta):
    r, qa = delta
    model = ClosedChainModel(r)
    rng = np.random.default_rng(0)
    va = rng.normal(size=3)
    M, c, g = model.dynamics(qa, va)
    assert M.shape == (3, 3) and c.shape == g.shape == (3,)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert va @ M @ va / 2 == pytest.approx(_energies(r, qa, va)[0], rel=1e-12)
    np.testing.assert_allclose(g, _grad_V(r, qa), rtol=1e-7, atol=1e-9)
    Mdot = (model.dynamics(qa + H * va, va)[0] - model.dynamics(qa - H * va, va)[0]) / (2 * H)
    assert va @ c == pytest.approx(va @ Mdot @ va / 2, rel=1e-6)
    np.testing.assert_allclose(model.dynamics(qa, 2 * va)[1], 4 * c, rtol=1e-12)  # quadratic in va
    np.testing.assert_allclose(model.dynamics(qa, np.zeros(3))[1], 0, atol=1e-15)
    # inverse dynamics: the same model, and the projected RNEA of the full state (a second formulation)
    aa = rng.normal(size=3)
    tau = model.inverse_dynamics(qa, va, aa)
    np.testing.assert_allclose(tau, M @ aa + c + g, rtol=1e-13)
    rd = r.create_data()
    q = K.complete_configuration(r, rd, qa, q_guess=r.q_home)
    G = K.velocity_map(r, rd, q)
    a = K.complete_acceleration(r, rd, q, G @ va, aa, G)
    np.testing.assert_allclose(tau, D.inverse_dynamics(r, rd, q, G @ va, a).tau_a, rtol=1e-9, atol=1e-12)


def test_a_base_acceleration_is_a_change_of_gravity(delta):
    r, qa = delta
    g0 = r.model.gravity.linear.copy()
    model = ClosedChainModel(r)
    va = np.array([0.3, -0.2, 0.1])
    M0, c0, gr0 = model.dynamics(qa, va)
    model.set_base_acceleration(g0)  # the ground falls freely: weightless
    M, c, g = model.dynamics(qa, va)
    np.testing.assert_allclose(g, 0, atol=1e-15)
    np.testing.assert_allclose(M, M0, rtol=1e-14)
    np.testing.assert_allclose(c, c0, rtol=1e-12, atol=1e-15)
    a = np.array([2.0, -1.0, 3.0])  # from the first gravity, not from the last one
    model.set_base_acceleration(a)
    np.testing.assert_allclose(model.dynamics(qa, va)[2], _grad_V(r, qa, g0 - a), rtol=1e-7, atol=1e-9)
    model.set_base_acceleration(-g0)  # accelerating upwards at g: twice the weight
    np.testing.assert_allclose(model.dynamics(qa, va)[2], 2 * gr0, rtol=1e-12)
    model.set_base_acceleration(np.zeros(3))
    np.testing.assert_allclose(model.dynamics(qa, va)[2], gr0, rtol=1e-12)
    np.testing.assert_array_equal(r.model.gravity.linear, g0)  # the caller's robot keeps its gravity
    assert model.robot is not r and model.robot.model is not r.model


def test_the_warm_start_survives_a_base_acceleration():
    """A model on the four-bar's other assembly branch stays there when its gravity is changed."""
    r = pd.load("fourbar")
    model = ClosedChainModel(r)
    home = model.dynamics([0.35], [0.0])[0]
    K.complete_configuration(r, model.rd, [0.3], q_guess=[0.3, -1.5, -1.0])  # the mirrored branch
    other = model.dynamics([0.35], [0.0])[0]
    assert abs(other[0, 0] - home[0, 0]) > 1e-3 * abs(home[0, 0])
    model.set_base_acceleration([0.0, 0.0, 1.0])
    np.testing.assert_allclose(model.dynamics([0.35], [0.0])[0], other, rtol=1e-12)


def test_the_task_model_is_the_joint_model_seen_through_the_task_jacobian(delta):
    r, qa = delta
    model = ClosedChainModel(r)
    rng = np.random.default_rng(1)
    va, aa = rng.normal(size=3), rng.normal(size=3)
    x, xd, Lam, mu, p, J = model.task_dynamics(qa, va)
    rd = r.create_data()
    fk = lambda qq: K.forward_kinematics(r, rd, qq, q_guess=r.q_home)[0]  # noqa: E731
    np.testing.assert_allclose(x, fk(qa), atol=1e-12)
    Jfd = np.column_stack([(fk(qa + H * e) - fk(qa - H * e)) / (2 * H) for e in np.eye(3)])
    np.testing.assert_allclose(J, Jfd, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(xd, J @ va, rtol=1e-14)
    M, c, g = model.dynamics(qa, va)
    np.testing.assert_allclose(J.T @ p, g, rtol=1e-9, atol=1e-12)      # gravity
    np.testing.assert_allclose(J.T @ Lam @ J, M, rtol=1e-9, atol=1e-12)
    Jdot_va = (model.task_dynamics(qa + H * va, va)[5] - model.task_dynamics(qa - H * va, va)[5]) @ va / (2 * H)
    np.testing.assert_allclose(J.T @ (mu + Lam @ Jdot_va), c, rtol=1e-6, atol=1e-9)  # velocity terms
    xdd = J @ aa + Jdot_va
    np.testing.assert_allclose(J.T @ (Lam @ xdd + mu + p), model.inverse_dynamics(qa, va, aa), rtol=1e-6)
    d = np.array([1e-3, -2e-3, 5e-4])
    np.testing.assert_allclose(model.task_error(x + d, x), d, atol=1e-15)
    np.testing.assert_allclose(model.task_error(x, x), 0, atol=0)


def test_feedforward_is_the_inverse_dynamics_along_the_reference(delta):
    r, qa = delta
    model = ClosedChainModel(r)
    t = np.linspace(0, 0.2, 5)[:, None]
    ref = SimpleNamespace(qa=qa + 0.02 * np.sin(t * [1, 2, 3]), va=0.02 * np.cos(t * [1, 2, 3]) * [1, 2, 3],
                          aa=-0.02 * np.sin(t * [1, 2, 3]) * [1, 4, 9])
    tau = feedforward(model, ref)
    assert tau.shape == (5, 3)
    for k in range(5):
        np.testing.assert_allclose(tau[k], model.inverse_dynamics(ref.qa[k], ref.va[k], ref.aa[k]), rtol=1e-13)


def test_feedforward_of_an_integer_reference_is_not_rounded():
    """A crank held at 0 rad written as integers: the torques are floats all the same."""
    r = pd.load("fourbar")
    model = ClosedChainModel(r)
    ref = SimpleNamespace(qa=np.zeros((2, 1), int), va=np.array([[0.0], [0.5]]), aa=np.array([[1.5], [-0.5]]))
    tau = feedforward(model, ref)
    for k in range(2):
        np.testing.assert_allclose(tau[k], model.inverse_dynamics([0.0], ref.va[k], ref.aa[k]), rtol=1e-14)
    assert np.abs(tau - np.round(tau)).max() > 1e-3
