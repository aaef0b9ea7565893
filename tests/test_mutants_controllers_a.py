"""Fast tests of the control laws against their mutmut mutants (pyproject.toml [tool.mutmut]):
controllers/computed_torque, pd, slotine_li, sliding_mode, task_sliding_mode, desired_compensation,
base and models.

Plant: a planar two-link arm written out by hand (its inertia M(q), Christoffel Coriolis matrix
C(q, qd) with dM/dt - 2 C skew-symmetric, gravity g(q), a linear parametrisation in five parameters,
its tip position x(q) with Jacobian J and J' qd, and the task-space model Lambda = J^-T M J^-1,
mu = J^-T C qd - Lambda J' qd, p = J^-T g): nothing here is taken from the package. Each law is
checked through what the plant does with its command at one instant: the error dynamics it is
designed for (computed torque: e'' + Kd e' + Kp e = 0, in joint and in task space; sliding mode:
M s' = -K sat(s / phi); super-twisting: s' = -k1 |s|^1/2 sgn s - z), the Lyapunov identities
(PD + gravity: V' = -qd' Kd qd; Slotine-Li: V' = -s' K_D s with the parameter error's part), the
adaptation laws p_hat' = Gamma Y' s, the inverse dynamics of the desired motion (DCAL's feed-forward),
and the exact words of every message. Equivalent mutants: tools/equivalent_mutants.md."""
import dataclasses
import re
from types import SimpleNamespace

import numpy as np
import pytest

from parallel_dyn import controllers as ctl
from parallel_dyn.controllers import base as B
from parallel_dyn.errors import InputError, UnknownNameError
from two_link_arm import L1, L2, C_of, M_of, Mdot_of, Y_of, Ysl_of, arm_parameters, g_of, qdd_of

DT = 1e-3


# --- the two-link arm, by hand (tests/two_link_arm.py) -------------------------------------------------

P = arm_parameters()
P_HAT = P * np.array([1.3, 0.8, 1.2, 0.7, 1.1])  # a wrong model's parameters


def fk(q):
    return np.array([L1 * np.cos(q[0]) + L2 * np.cos(q[0] + q[1]), L1 * np.sin(q[0]) + L2 * np.sin(q[0] + q[1])])


def jac(q):
    s1, s12, c1, c12 = np.sin(q[0]), np.sin(q[0] + q[1]), np.cos(q[0]), np.cos(q[0] + q[1])
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


def jdot_v(q, v):
    w = v[0] + v[1]
    return np.array([-L1 * np.cos(q[0]) * v[0] ** 2 - L2 * np.cos(q[0] + q[1]) * w ** 2,
                     -L1 * np.sin(q[0]) * v[0] ** 2 - L2 * np.sin(q[0] + q[1]) * w ** 2])


class ArmModel:
    """The nominal model of the controllers: dynamics and task dynamics of the arm with parameters p."""

    def __init__(self, p):
        self.p = p

    def dynamics(self, qa, va):
        return M_of(self.p, qa), C_of(self.p, qa, va) @ va, g_of(self.p, qa)

    def task_dynamics(self, qa, va):
        J = jac(qa)
        Ji = np.linalg.inv(J)
        Lam = Ji.T @ M_of(self.p, qa) @ Ji
        mu = Ji.T @ (C_of(self.p, qa, va) @ va) - Lam @ jdot_v(qa, va)
        return fk(qa), J @ va, Lam, mu, Ji.T @ g_of(self.p, qa), J

    def task_error(self, x, x_ref):
        return np.asarray(x) - np.asarray(x_ref)


def task_xdd(p, q, v, tau):
    """The plant's tip acceleration under tau."""
    return jac(q) @ qdd_of(p, q, v, tau) + jdot_v(q, v)


Q, V = np.array([0.4, 1.1]), np.array([0.7, -0.5])
REF = ctl.Reference(np.array([0.47, 1.02]), np.array([0.2, 0.3]), np.array([-1.5, 2.5]))
SPD_A = np.array([[30.0, 4.0], [4.0, 20.0]])
SPD_B = np.array([[9.0, -2.0], [-2.0, 6.0]])


def task_reference(dx=(0.01, -0.02), dxd=(0.1, -0.3), xdd=(0.5, 1.2)):
    """A task reference near the arm's tip at Q (with joint coordinates, unused by the task laws)."""
    return ctl.Reference(REF.qa, REF.va, REF.aa, x=fk(Q) + np.array(dx), xd=jac(Q) @ V + np.array(dxd),
                         xdd=np.array(xdd))


def meas(q=Q, v=V, extra=None):
    return ctl.Measurement(q.copy(), v.copy(), {} if extra is None else extra)


def message(exc_info):
    return str(exc_info.value)


def test_the_hand_written_arm_is_one_mechanical_system():
    """The arm's pieces agree with each other (so the checks below rest on a consistent plant):
    Y p = M a + C v + g, Y_SL(q, v, v, a) = Y(q, v, a), dM/dt by finite differences, dM/dt - 2 C skew,
    J and J' v by finite differences of x(q)."""
    rng = np.random.default_rng(0)
    h = 1e-6
    for _ in range(3):
        q, v, a, vr = (rng.normal(size=2) for _ in range(4))
        np.testing.assert_allclose(Y_of(q, v, a) @ P, M_of(P, q) @ a + C_of(P, q, v) @ v + g_of(P, q), rtol=1e-12)
        np.testing.assert_allclose(Ysl_of(q, v, v, a), Y_of(q, v, a), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(Ysl_of(q, v, vr, a) @ P, M_of(P, q) @ a + C_of(P, q, v) @ vr + g_of(P, q),
                                   rtol=1e-12)
        fd = (M_of(P, q + h * v) - M_of(P, q - h * v)) / (2 * h)
        np.testing.assert_allclose(Mdot_of(P, q, v), fd, rtol=1e-7, atol=1e-10)
        N = Mdot_of(P, q, v) - 2 * C_of(P, q, v)
        np.testing.assert_allclose(N, -N.T, atol=1e-14)
        np.testing.assert_allclose(jac(q), np.column_stack([(fk(q + h * e) - fk(q - h * e)) / (2 * h)
                                                            for e in np.eye(2)]), rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(jdot_v(q, v), (jac(q + h * v) - jac(q - h * v)) @ v / (2 * h), rtol=1e-6,
                                   atol=1e-9)


# --- computed torque ---------------------------------------------------------------------------------

def test_computed_torque_gives_the_designed_error_dynamics_at_the_measured_state():
    """On the exact model: e'' + Kd e' + Kp e = 0 for the plant's acceleration (non-diagonal gains,
    a moving reference away from the measurement, Coriolis and gravity present)."""
    c = ctl.create("computed_torque", {"Kp": SPD_A, "Kd": SPD_B}, 2, DT, ArmModel(P))
    tau = c.compute(0.0, meas(), REF)
    e, ed = REF.qa - Q, REF.va - V
    edd = REF.aa - qdd_of(P, Q, V, tau)
    np.testing.assert_allclose(edd + SPD_B @ ed + SPD_A @ e, 0.0, atol=1e-10)
    # the buffer a compiled form writes to is the one compute_trusted fills and returns
    out = c.compute_trusted(0.0, Q, V, REF)
    assert out is c.output
    np.testing.assert_allclose(out, tau, rtol=1e-15)
    assert c.compute(0.0, meas(), REF) is not c.output


def test_computed_torque_with_a_wrong_model_is_that_models_inverse_dynamics():
    """tau = M_hat (aa_d + Kd ed + Kp e) + c_hat + g_hat: the wrong model's inverse dynamics of the
    commanded acceleration (a second formulation: its regressor)."""
    c = ctl.create("computed_torque", {"Kp": 400.0, "Kd": [30.0, 50.0]}, 2, DT, ArmModel(P_HAT))
    a = REF.aa + np.diag([30.0, 50.0]) @ (REF.va - V) + 400.0 * (REF.qa - Q)
    np.testing.assert_allclose(c.compute(0.0, meas(), REF), Y_of(Q, V, a) @ P_HAT, rtol=1e-12)


def test_task_computed_torque_gives_the_designed_task_error_dynamics():
    """x_d'' - x'' + Kd (xd_d - xd) + Kp (x_d - x) = 0 for the plant's tip acceleration."""
    c = ctl.create("computed_torque_task", {"Kp": SPD_A, "Kd": SPD_B}, 2, DT, ArmModel(P))
    ref = task_reference()
    tau = c.compute(0.0, meas(), ref)
    e, ed = ref.x - fk(Q), ref.xd - jac(Q) @ V
    np.testing.assert_allclose(ref.xdd - task_xdd(P, Q, V, tau) + SPD_B @ ed + SPD_A @ e, 0.0, atol=1e-9)


def test_task_computed_torque_refuses_a_joint_reference_and_a_model_without_task_dynamics():
    c = ctl.create("computed_torque_task", None, 2, DT, ArmModel(P))
    with pytest.raises(InputError) as e:
        c.compute(0.0, meas(), REF)
    assert message(e) == "controller 'computed_torque_task' needs a task-space reference (x, xd, xdd)"

    class JointOnly:
        def dynamics(self, qa, va):
            return ArmModel(P).dynamics(qa, va)
    with pytest.raises(InputError) as e:
        ctl.create("computed_torque_task", None, 2, DT, JointOnly())
    assert message(e) == "controller 'computed_torque_task' needs a model with task_dynamics(qa, va)"


def test_computed_torque_defaults_are_critically_damped_at_50_rad_s():
    """Params() gives ë + 100 ė + 2500 e = 0 (wn = 50 rad/s, zeta = 1): a double root at -50."""
    c = ctl.create("computed_torque", None, 2, DT, ArmModel(P))
    for K in (c.Kp, c.Kd):
        assert np.array_equal(K, K[0, 0] * np.eye(2))
    assert np.allclose(np.roots([1.0, c.Kd[0, 0], c.Kp[0, 0]]), -50.0, atol=1e-6)


@pytest.mark.parametrize("name", ["computed_torque", "computed_torque_task"])
@pytest.mark.parametrize("key,value,words", [
    ("Kp", -1.0, "Kp: gains must be >= 0 (smallest eigenvalue -1)"),
    ("Kd", [[1.0, 2.0], [0.0, 1.0]], "Kd: must be symmetric"),
])
def test_computed_torque_gains_are_checked(name, key, value, words):
    with pytest.raises(InputError) as e:
        ctl.create(name, {key: value}, 2, DT, ArmModel(P))
    assert message(e) == f"controller {name!r}: {words}"


# --- PD -----------------------------------------------------------------------------------------------

def test_pd_is_a_spring_and_damper_on_the_error():
    """tau = Kp e + Kd ed: towards the reference, each matrix gain on its own error."""
    c = ctl.create("pd", {"Kp": SPD_A, "Kd": SPD_B}, 2, DT)
    np.testing.assert_allclose(c.compute(0.0, meas(), REF), SPD_A @ (REF.qa - Q) + SPD_B @ (REF.va - V), rtol=1e-14)
    at_ref = ctl.Reference(Q, V, REF.aa)
    np.testing.assert_array_equal(c.compute(0.0, meas(), at_ref), 0.0)  # no error, no effort, whatever aa


def test_pd_gravity_holds_a_pose_and_its_lyapunov_function_falls_at_the_damping_rate():
    """PD + g(q) (exact gravity at the measured state) with a fixed reference: at rest on the reference
    the effort is the arm's gravity torque; elsewhere V = qd' M qd / 2 + e' Kp e / 2 obeys
    V' = qd' (tau - g) - qd' Kp e = -qd' Kd qd (the plant's power balance, dM/dt - 2C skew)."""
    c = ctl.create("pd_gravity", {"Kp": SPD_A, "Kd": SPD_B}, 2, DT, ArmModel(P))
    hold = ctl.Reference(Q, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(c.compute(0.0, meas(v=np.zeros(2)), hold), g_of(P, Q), rtol=1e-14)
    ref = ctl.Reference(REF.qa, np.zeros(2), np.zeros(2))
    tau = c.compute(0.0, meas(), ref)
    qdd = qdd_of(P, Q, V, tau)
    e = ref.qa - Q
    Vdot = V @ M_of(P, Q) @ qdd + 0.5 * V @ Mdot_of(P, Q, V) @ V - V @ SPD_A @ e
    assert Vdot == pytest.approx(-V @ SPD_B @ V, rel=1e-12)


def test_pd_defaults_are_the_l1_feedback():
    """Kp = 3900, Kd = 6: A_m r = -6 (ed + 650 e)."""
    c = ctl.create("pd", None, 2, DT)
    np.testing.assert_array_equal(c.Kd, 6.0 * np.eye(2))
    np.testing.assert_array_equal(c.Kp, 650.0 * c.Kd)


@pytest.mark.parametrize("key,value,words", [
    ("Kp", [1.0, -2.0], "Kp: gains must be >= 0 (smallest eigenvalue -2)"),
    ("Kd", [[1.0, 2.0], [0.0, 1.0]], "Kd: must be symmetric"),
])
def test_pd_gains_are_checked(key, value, words):
    for name in ("pd", "pd_gravity"):
        with pytest.raises(InputError) as e:
            ctl.create(name, {key: value}, 2, DT, ArmModel(P))
        assert message(e) == f"controller {name!r}: {words}"


# --- joint sliding mode -------------------------------------------------------------------------------

KS, PHIS = np.array([3.0, 5.0]), np.array([0.1, 0.2])


def test_sliding_mode_gives_M_s_dot_equal_to_minus_K_sat_s_over_phi():
    """On the exact model the law leaves M s' = -K sat(s / phi): a joint outside its layer is pushed
    back with its full gain, one inside with K s / phi; s = ed + Lambda e (non-diagonal Lambda)."""
    Lam = np.array([[8.0, 1.0], [1.0, 5.0]])
    c = ctl.create("sliding_mode", {"Lambda": Lam, "K": KS, "phi": PHIS}, 2, DT, ArmModel(P))
    for ref in (REF, ctl.Reference(np.array([0.401, 1.1]), np.array([0.69, -0.49]), REF.aa)):
        tau = c.compute(0.0, meas(), ref)
        e, ed = ref.qa - Q, ref.va - V
        s = ed + Lam @ e
        np.testing.assert_allclose(c.signals()["s"], s, rtol=1e-14)
        sdot = ref.aa + Lam @ ed - qdd_of(P, Q, V, tau)
        np.testing.assert_allclose(M_of(P, Q) @ sdot, -KS * np.clip(s / PHIS, -1, 1), atol=1e-10)
    # the second reference has s inside the layer on both joints, the first outside on both
    assert np.all(np.abs(s) < PHIS)


def test_the_switching_term_saturates_at_plus_and_minus_K():
    K, phi = np.array([2.0, 3.0, 4.0, 5.0]), np.array([0.5, 0.5, 0.25, 0.25])
    s = np.array([2.0, -2.0, 0.125, -0.05])
    np.testing.assert_array_equal(ctl.sliding_mode.switching_term(K, s, phi), [2.0, -3.0, 2.0, -1.0])


def test_boundary_layer_gains_are_vectors_of_the_params():
    K, phi = ctl.sliding_mode.boundary_layer_gains(ctl.get("sliding_mode").Params(K=[1.0, 2.0], phi=0.3), 2)
    np.testing.assert_array_equal(K, [1.0, 2.0])
    np.testing.assert_array_equal(phi, [0.3, 0.3])
    for p, words in ((dict(K=-1.0), "K [switching gain]: gains must be >= 0, got [-1.0, -1.0]"),
                     (dict(phi=0.0), "phi [boundary layer]: must be > 0, got [0.0, 0.0]")):
        with pytest.raises(InputError) as e:
            ctl.sliding_mode.boundary_layer_gains(SimpleNamespace(**{"K": 1.0, "phi": 1.0, **p}), 2)
        assert message(e) == words


def test_sliding_mode_reset_and_signals():
    c = ctl.create("sliding_mode", {"K": KS, "phi": PHIS}, 2, DT, ArmModel(P))
    assert c.has_signals()
    np.testing.assert_array_equal(c.signals()["s"], 0.0)
    first = c.compute(0.0, meas(), REF)
    assert np.all(c.signals()["s"] != 0)
    c.reset()
    np.testing.assert_array_equal(c.signals()["s"], 0.0)
    np.testing.assert_array_equal(c.compute(0.0, meas(), REF), first)


@pytest.mark.parametrize("name", ["sliding_mode", "task_sliding_mode"])
@pytest.mark.parametrize("key,value,words", [
    ("Lambda", 0.0, "Lambda: must be positive definite (smallest eigenvalue 0)"),
    ("K", [1.0, -1.0], "K [switching gain]: gains must be >= 0, got [1.0, -1.0]"),
    ("phi", [0.1, 0.0], "phi [boundary layer]: must be > 0, got [0.1, 0.0]"),
])
def test_sliding_mode_params_are_checked(name, key, value, words):
    with pytest.raises(InputError) as e:
        ctl.create(name, {key: value}, 2, DT, ArmModel(P))
    assert message(e) == f"controller {name!r}: {words}"
    ctl.create(name, {"K": 0.0}, 2, DT, ArmModel(P))  # a zero switching gain is allowed


# --- task-space sliding mode and super-twisting -------------------------------------------------------

def test_task_sliding_mode_gives_Mx_s_dot_equal_to_minus_K_sat_s_over_phi():
    Lam = np.array([[8.0, 1.0], [1.0, 5.0]])
    c = ctl.create("task_sliding_mode", {"Lambda": Lam, "K": KS, "phi": PHIS}, 2, DT, ArmModel(P))
    for ref in (task_reference(), task_reference((1e-3, -2e-3), (0.02, 0.03))):
        tau = c.compute(0.0, meas(), ref)
        e, ed = ref.x - fk(Q), ref.xd - jac(Q) @ V
        s = ed + Lam @ e
        sig = c.signals()
        np.testing.assert_allclose(sig["s"], s, rtol=1e-12)
        np.testing.assert_allclose(sig["e_task"], e, rtol=1e-12)
        sdot = ref.xdd + Lam @ ed - task_xdd(P, Q, V, tau)
        Lx = ArmModel(P).task_dynamics(Q, V)[2]
        np.testing.assert_allclose(Lx @ sdot, -KS * np.clip(s / PHIS, -1, 1), atol=1e-9)
    assert np.all(np.abs(s) < PHIS)  # the second reference inside the layer, the first not
    c.reset()
    assert all(np.all(v == 0) for v in c.signals().values())
    with pytest.raises(InputError) as e:
        c.compute(0.0, meas(), REF)
    assert message(e) == "controller 'task_sliding_mode' needs a task-space reference (x, xd, xdd)"


def test_super_twisting_gives_s_dot_equal_to_minus_k1_sqrt_s_minus_z_and_integrates_sgn_s():
    """s' = -(k1 |s|^1/2 sgn s + z), z' = k2 sgn s (z used, then advanced by dt k2 sgn s)."""
    Lam = np.array([[8.0, 1.0], [1.0, 5.0]])
    k1, k2 = np.array([3.0, 7.0]), np.array([200.0, 500.0])
    c = ctl.create("task_super_twisting", {"Lambda": Lam, "k1": k1, "k2": k2}, 2, DT, ArmModel(P))
    z = np.zeros(2)
    for ref in (task_reference(), task_reference((-0.02, 0.01), (0.3, -0.1))):
        tau = c.compute(0.0, meas(), ref)
        e, ed = ref.x - fk(Q), ref.xd - jac(Q) @ V
        s = ed + Lam @ e
        sdot = ref.xdd + Lam @ ed - task_xdd(P, Q, V, tau)
        np.testing.assert_allclose(sdot, -(k1 * np.sqrt(np.abs(s)) * np.sign(s) + z), atol=1e-9)
        z = z + DT * k2 * np.sign(s)
        sig = c.signals()
        np.testing.assert_allclose(sig["z"], z, rtol=1e-15)
        np.testing.assert_allclose(sig["s"], s, rtol=1e-12)
        np.testing.assert_allclose(sig["e_task"], e, rtol=1e-12)
    c.reset()
    assert all(np.all(v == 0) for v in c.signals().values())


def test_super_twisting_z_keeps_integrating():
    k2 = np.array([200.0, 500.0])
    c = ctl.create("task_super_twisting", {"k2": k2}, 2, DT, ArmModel(P))
    ref = task_reference()
    for _ in range(3):
        c.compute(0.0, meas(), ref)
    s = c.signals()["s"]
    np.testing.assert_allclose(c.signals()["z"], 3 * DT * k2 * np.sign(s), rtol=1e-14)


def test_super_twisting_on_the_surface_is_the_equivalent_control_and_z_stays():
    """s = 0 exactly (the measurement on the reference): sgn 0 = 0, so F is the nominal equivalent
    control (the plant follows xdd_d) and z does not move."""
    c = ctl.create("task_super_twisting", None, 2, DT, ArmModel(P))
    ref = task_reference((0.0, 0.0), (0.0, 0.0))
    for _ in range(2):
        tau = c.compute(0.0, meas(), ref)
        np.testing.assert_array_equal(c.signals()["s"], 0.0)
        np.testing.assert_allclose(task_xdd(P, Q, V, tau), ref.xdd, rtol=1e-9)
        np.testing.assert_array_equal(c.signals()["z"], 0.0)


@pytest.mark.parametrize("key,value,words", [
    ("Lambda", [1.0, 0.0], "Lambda: must be positive definite (smallest eigenvalue 0)"),
    ("k1", [1.0, 0.0], "k1 [super-twisting gain]: must be > 0, got [1.0, 0.0]"),
    ("k2", -1.0, "k2 [super-twisting gain]: must be > 0, got [-1.0, -1.0]"),
])
def test_super_twisting_params_are_checked(key, value, words):
    with pytest.raises(InputError) as e:
        ctl.create("task_super_twisting", {key: value}, 2, DT, ArmModel(P))
    assert message(e) == f"controller 'task_super_twisting': {words}"


@pytest.mark.parametrize("name", ["task_sliding_mode", "task_super_twisting"])
@pytest.mark.parametrize("has", ["task_dynamics", "task_error"])
def test_task_laws_need_both_task_dynamics_and_task_error(name, has):
    class Half:
        def dynamics(self, qa, va):
            return ArmModel(P).dynamics(qa, va)
    setattr(Half, has, getattr(ArmModel, has))
    with pytest.raises(InputError) as e:
        ctl.create(name, None, 2, DT, Half())
    assert message(e) == (f"controller {name!r} needs a model with task_dynamics(qa, va) and "
                          "task_error(x, x_ref) (e.g. nominal.ClosedChainModel)")


# --- Slotine-Li -----------------------------------------------------------------------------------------

GAMMA = np.array([0.5, 0.2, 0.3, 2.0, 1.5])
LAM_SL, KD_SL = np.array([[6.0, 1.0], [1.0, 4.0]]), np.array([[3.0, 0.5], [0.5, 2.0]])


def regressor_model(p0, sl=True):
    return ctl.FunctionRegressorModel(Y_of, p0, Ysl_of if sl else None)


@pytest.mark.parametrize("sl", [True, False], ids=["regressor_sl", "polarisation"])
def test_slotine_li_lyapunov_identity_and_adaptation(sl):
    """V = s' M s / 2 + p_tilde' Gamma^-1 p_tilde / 2, s = ed + Lambda e: on the plant V' = -s' K_D s
    exactly (a wrong estimate, a moving reference), with p_hat' = Gamma Y_SL(q, qd, qd_r, qdd_r)' s."""
    c = ctl.create("slotine_li", {"Lambda": LAM_SL, "K_D": KD_SL, "Gamma": GAMMA}, 2, DT, regressor_model(P_HAT, sl))
    tau = c.compute(0.0, meas(), REF)
    e, ed = REF.qa - Q, REF.va - V
    s = ed + LAM_SL @ e
    vr, ar = REF.va + LAM_SL @ e, REF.aa + LAM_SL @ ed
    np.testing.assert_allclose(tau, M_of(P_HAT, Q) @ ar + C_of(P_HAT, Q, V) @ vr + g_of(P_HAT, Q) + KD_SL @ s,
                               rtol=1e-12)
    sig = c.signals()
    pdot = (sig["p_hat"] - P_HAT) / DT
    np.testing.assert_allclose(pdot, GAMMA * (Ysl_of(Q, V, vr, ar).T @ s), rtol=1e-9)
    sdot = ar - qdd_of(P, Q, V, tau)
    Vdot = s @ M_of(P, Q) @ sdot + 0.5 * s @ Mdot_of(P, Q, V) @ s + (P_HAT - P) @ (pdot / GAMMA)
    assert Vdot == pytest.approx(-s @ KD_SL @ s, rel=1e-7)
    np.testing.assert_allclose(sig["s"], s, rtol=1e-14)
    np.testing.assert_allclose(sig["e"], e, rtol=1e-14)
    # the estimate of sample k acts from k + 1
    tau2 = c.compute(0.0, meas(), REF)
    np.testing.assert_allclose(tau2 - tau, Ysl_of(Q, V, vr, ar) @ (sig["p_hat"] - P_HAT), rtol=1e-9)


def test_slotine_li_reset_returns_to_the_initial_estimate():
    c = ctl.create("slotine_li", {"Gamma": GAMMA}, 2, DT, regressor_model(P_HAT))
    first = c.compute(0.0, meas(), REF)
    c.compute(0.0, meas(), REF)
    c.reset()
    sig = c.signals()
    np.testing.assert_array_equal(sig["p_hat"], P_HAT)
    np.testing.assert_array_equal(sig["s"], 0.0)
    np.testing.assert_array_equal(sig["e"], 0.0)
    np.testing.assert_array_equal(c.compute(0.0, meas(), REF), first)


def test_slotine_li_defaults():
    """Lambda = 20, K_D = 20, Gamma = 1 (the docstring's defaults), p_hat0 = the model's p0."""
    c = ctl.create("slotine_li", None, 2, DT, regressor_model(P_HAT))
    np.testing.assert_array_equal(c.Lambda, 20.0 * np.eye(2))
    np.testing.assert_array_equal(c.K_D, 20.0 * np.eye(2))
    tau = c.compute(0.0, meas(), REF)
    e, ed = REF.qa - Q, REF.va - V
    s = ed + 20.0 * e
    np.testing.assert_allclose(c.signals()["p_hat"] - P_HAT,
                               DT * Ysl_of(Q, V, REF.va + 20 * e, REF.aa + 20 * ed).T @ s, rtol=1e-9)
    assert np.isfinite(tau).all()


@pytest.mark.parametrize("key,value,words", [
    ("Lambda", [1.0, 0.0], "Lambda: must be positive definite (smallest eigenvalue 0)"),
    ("K_D", [[1.0, 0.0], [0.0, 0.0]], "K_D: must be positive definite (smallest eigenvalue 0)"),
    ("Gamma", -1.0, "Gamma [adaptation gain]: gains must be >= 0 (smallest eigenvalue -1)"),
])
def test_slotine_li_params_are_checked(key, value, words):
    with pytest.raises(InputError) as e:
        ctl.create("slotine_li", {key: value}, 2, DT, regressor_model(P_HAT))
    assert message(e) == f"controller 'slotine_li': {words}"


# --- desired compensation (DCAL) ----------------------------------------------------------------------

KP_D, KV_D, LAM_D = np.array([[50.0, 5.0], [5.0, 30.0]]), np.array([[8.0, 1.0], [1.0, 6.0]]), np.array([[7.0, 2.0], [2.0, 4.0]])


@pytest.mark.parametrize("k_n", [0.0, 40.0])
def test_dcal_is_the_desired_motions_inverse_dynamics_plus_feedback_and_adapts_on_Yd_s(k_n):
    """tau = M_hat(q_d) qdd_d + C_hat(q_d, qd_d) qd_d + g_hat(q_d) + Kp e + Kv ed + k_n |e|^2 s,
    p_hat' = Gamma Y(q_d, qd_d, qdd_d)' s, s = ed + lam e."""
    c = ctl.create("desired_compensation_adaptive", {"Kp": KP_D, "Kv": KV_D, "lam": LAM_D, "k_n": k_n,
                                                      "Gamma": GAMMA}, 2, DT, regressor_model(P_HAT, sl=False))
    tau = c.compute(0.0, meas(), REF)
    e, ed = REF.qa - Q, REF.va - V
    s = ed + LAM_D @ e
    ff = M_of(P_HAT, REF.qa) @ REF.aa + C_of(P_HAT, REF.qa, REF.va) @ REF.va + g_of(P_HAT, REF.qa)
    np.testing.assert_allclose(tau, ff + KP_D @ e + KV_D @ ed + k_n * (e @ e) * s, rtol=1e-12)
    sig = c.signals()
    np.testing.assert_allclose((sig["p_hat"] - P_HAT) / DT, GAMMA * (Y_of(REF.qa, REF.va, REF.aa).T @ s), rtol=1e-9)
    np.testing.assert_allclose(sig["s"], s, rtol=1e-14)
    np.testing.assert_allclose(sig["e"], e, rtol=1e-14)
    c.reset()
    sig = c.signals()
    np.testing.assert_array_equal(sig["p_hat"], P_HAT)
    assert np.all(sig["s"] == 0) and np.all(sig["e"] == 0)
    np.testing.assert_array_equal(c.compute(0.0, meas(), REF), tau)


def test_dcal_on_the_reference_with_the_true_parameters_is_the_plants_inverse_dynamics():
    c = ctl.create("desired_compensation_adaptive", None, 2, DT, regressor_model(P, sl=False))
    tau = c.compute(0.0, meas(REF.qa, REF.va), REF)
    np.testing.assert_allclose(qdd_of(P, REF.qa, REF.va, tau), REF.aa, rtol=1e-12)
    np.testing.assert_array_equal(c.signals()["p_hat"], P)  # no error, no adaptation


def test_dcal_defaults():
    """Kp = 400, Kv = 40, lam = 10, k_n = 0, Gamma = 1."""
    c = ctl.create("desired_compensation_adaptive", None, 2, DT, regressor_model(P_HAT, sl=False))
    tau = c.compute(0.0, meas(), REF)
    e, ed = REF.qa - Q, REF.va - V
    s = ed + 10 * e
    np.testing.assert_allclose(tau, Y_of(REF.qa, REF.va, REF.aa) @ P_HAT + 400 * e + 40 * ed, rtol=1e-12)
    np.testing.assert_allclose(c.signals()["p_hat"] - P_HAT, DT * Y_of(REF.qa, REF.va, REF.aa).T @ s, rtol=1e-9)


@pytest.mark.parametrize("key,value,words", [
    ("Kp", -1.0, "Kp: gains must be >= 0 (smallest eigenvalue -1)"),
    ("Kv", [1.0, -3.0], "Kv: gains must be >= 0 (smallest eigenvalue -3)"),
    ("lam", 0.0, "lam: must be positive definite (smallest eigenvalue 0)"),
    ("k_n", "x", "k_n: expected a number >= 0, got 'x'"),
    ("k_n", None, "k_n: expected a number >= 0, got None"),
    ("k_n", -1.0, "k_n: gains must be >= 0, got -1.0"),
    ("k_n", np.inf, "k_n: gains must be >= 0, got inf"),
    ("k_n", np.nan, "k_n: gains must be >= 0, got nan"),
    ("Gamma", [[1.0, 2.0]], "Gamma [adaptation gain]: expected a scalar, a vector or a square matrix, got [[1.0, 2.0]]"),
])
def test_dcal_params_are_checked(key, value, words):
    with pytest.raises(InputError) as e:
        ctl.create("desired_compensation_adaptive", {key: value}, 2, DT, regressor_model(P_HAT, sl=False))
    assert message(e) == f"controller 'desired_compensation_adaptive': {words}"
