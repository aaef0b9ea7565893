"""parallel_dyn.simulation.plant against its mutmut mutants (pyproject.toml [tool.mutmut]).

One plant period in Python is, for every substep, M a + b = S^T sat(tau_a) - friction(v) + springs +
disturbance(t) + J^T F(t) + J_c^T lam and semi-implicit Euler (v+ = v + h a, q+ = q (+) h v+): checked
against a second formulation (the dense KKT solve `dynamics.kkt_dynamics` integrated here), and each
effort against the same period with that effort given as a disturbance (friction, springs and dry
friction at the run's smoothing, a tendon's S^T tau_a, the task wrench through the world-aligned
Jacobian rebuilt from the local one), a moving base as the gravity g0 - a(t). The task coordinates are
those at the period's start; divergence is |v|_inf > v_max or a non-finite v, at its boundary. A payload
adds its spatial inertia at the task frame (the mass matrix grows by J^T Y J); a singular tree is no
plant; the projection is two minimal-norm Gauss-Newton steps on q, then v minus its row-space part."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from conftest import belt_fourbar, fourbar_variant
from parallel_dyn import closure, kinematics as K
from parallel_dyn.dynamics import ForwardDynamicsSettings, joint_spring_forces, kkt_dynamics
from parallel_dyn.errors import InputError
from parallel_dyn.simulation.options import Friction, Payload, SimulationOptions
from parallel_dyn.simulation.plant import (Plant, PythonPlantStep, add_payload, constraint_dynamics_lacks,
                                           project_state)

H = 5e-4
LOOP = '<loop_closure name="loop" type="spherical">'


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")


@pytest.fixture(scope="module")
def tip():
    """The four-bar whose task frame is a tip fixed 0.8 m along the rocker, turned 0.5 rad about y: its
    placement in the rocker joint's frame is not the identity; task x, z of that tip."""
    return fourbar_variant("tip", ('<task coordinates="" link="rocker">', '<task coordinates="x z" link="tip">'),
                           ("</robot>", '<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="rocker"/>'
                                        '<child link="tip"/><origin xyz="0.8 0 0.1" rpy="0 0.5 0"/></joint></robot>'),
                           ("<joint_coordinate", "<!--"), ('scale="1"/>', "-->"))


@pytest.fixture(scope="module")
def slotted():
    """The four-bar with its loop kept along z only (a masked point): 2 DOF, a row constraintDynamics
    has no model for."""
    return fourbar_variant("slotted", (LOOP, '<loop_closure name="loop" type="masked_point" axes="z">'))


def settings(o):
    return ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal)


def moving_state(robot, speed=0.7):
    """The assembled home and a velocity along the closures (the sum of the null space basis of J_c,
    scaled to |v|_inf = speed)."""
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    _, J = closure.residual_and_jacobian(robot, rd, q)
    _, sv, Vt = np.linalg.svd(J)
    v = Vt[int(np.sum(sv > 1e-9)):].sum(axis=0)
    return q, speed * v / np.abs(v).max()


def stepper(robot, o=None, state=None, limit=None, h=H, payload=None):
    """A PythonPlantStep on a new plant of `robot` at `state` (default: moving_state)."""
    o = o or SimulationOptions(dt_control=h)
    plant = Plant(robot, settings(o))
    if payload is not None:
        plant.add_payload(payload)
    q, v = moving_state(robot) if state is None else state
    return PythonPlantStep(plant, o, q.copy(), v.copy(), h, limit)


def euler(robot, o, q, v, tau, steps, h=H):
    """The second formulation: semi-implicit Euler on kkt_dynamics with the full efforts `tau` (nv,)."""
    rd = robot.create_data()
    for _ in range(steps):
        v = v + h * kkt_dynamics(robot, rd, q, v, tau, settings(o))
        q = pin.integrate(robot.model, q, h * v)
    return q, v


def one_period(robot, o, tau_a, state=None, t=0.0, x_out=None, limit=None):
    s = stepper(robot, o, state, limit)
    ok = s.step(np.asarray(tau_a, float), x_out, t)
    return s, ok


def test_what_constraint_dynamics_lacks_is_named():
    def robot(closures=(), couplings=()):
        return SimpleNamespace(name="R", closures=[SimpleNamespace(spec=SimpleNamespace(name=n, type=t)) for n, t in closures],
                               couplings=[SimpleNamespace(spec=SimpleNamespace(name=n)) for n in couplings])

    assert constraint_dynamics_lacks(robot([("a", "spherical"), ("b", "weld")])) is None
    assert (constraint_dynamics_lacks(robot([("a", "spherical")], ["g1", "g2"]))
            == "constraintDynamics has no model for R's joint couplings (g1, g2)")
    assert (constraint_dynamics_lacks(robot([("a", "spherical"), ("m1", "masked_point"), ("m2", "masked_point")]))
            == "constraintDynamics has no model for R's masked points (m1, m2)")
    assert (constraint_dynamics_lacks(robot([("m1", "masked_point")], ["g"]))
            == "constraintDynamics has no model for R's joint couplings (g) and masked points (m1)")


def test_a_period_is_semi_implicit_euler_on_the_constrained_dynamics(fourbar):
    o = SimulationOptions(dt_control=2 * H, substeps=2)
    q0, v0 = moving_state(fourbar)
    x = np.full(1, np.nan)
    s, ok = one_period(fourbar, o, [0.3], (q0, v0), t=0.25, x_out=x)
    q, v = euler(fourbar, o, q0, v0, np.array([0.3, 0.0, 0.0]), 2)
    assert ok and s.t_end == pytest.approx(0.25 + 2 * H, abs=1e-15)
    assert x.tolist() == [q0[2]]  # the task: the rocker's angle at the period's start
    np.testing.assert_allclose(s.v, v, rtol=0, atol=1e-8)  # constraintDynamics' proximal mu = 1e-8
    np.testing.assert_allclose(s.q, q, rtol=0, atol=1e-11)
    assert np.abs(s.v - v0).max() > 1e-2  # (the period moved it)
    assert s.tau_applied.tolist() == [0.3]


def test_rows_constraint_dynamics_lacks_are_solved_by_the_kkt_system_with_the_payload(slotted):
    o = SimulationOptions(dt_control=H, substeps=3)
    q0, v0 = moving_state(slotted)
    payload = Payload(time=0.0, mass=0.7, inertia=np.diag([1e-3, 2e-3, 2.5e-3]), com=[0.1, 0.0, 0.05])
    s = stepper(slotted, o, (q0, v0), payload=payload)
    assert s.step(np.array([0.4]), None, 0.0)
    ref = slotted.copy()  # the payload added by hand (the task frame is the rocker joint's own)
    j = ref.model.frames[ref.task_frame_id].parentJoint
    ref.model.inertias[j] = ref.model.inertias[j] + pin.Inertia(0.7, np.array([0.1, 0.0, 0.05]), payload.inertia)
    q, v = euler(ref, o, q0, v0, np.array([0.4, 0.0, 0.0]), 3)
    np.testing.assert_allclose(s.v, v, rtol=0, atol=1e-13)
    np.testing.assert_allclose(s.q, q, rtol=0, atol=1e-15)
    q_bare, v_bare = euler(slotted, o, q0, v0, np.array([0.4, 0.0, 0.0]), 3)
    assert np.abs(v_bare - v).max() > 1e-3  # the payload matters


def test_the_task_coordinates_are_those_at_the_periods_start(tip):
    o = SimulationOptions(dt_control=2 * H, substeps=2)
    q0, v0 = moving_state(tip, 2.0)
    x = np.full(2, np.nan)
    s, _ = one_period(tip, o, [0.0], (q0, v0), x_out=x)
    np.testing.assert_allclose(x, K.task_pose(tip, tip.create_data(), q0), rtol=0, atol=1e-15)
    assert np.abs(K.task_pose(tip, tip.create_data(), s.q) - x).min() > 1e-5


def test_the_torque_limit_saturates_both_ways(fourbar):
    o = SimulationOptions(dt_control=H)
    for tau, applied in ((5.0, 2.0), (-5.0, -2.0), (1.5, 1.5), (-1.5, -1.5)):
        s, _ = one_period(fourbar, o, [tau], limit=np.array([2.0]))
        free, _ = one_period(fourbar, o, [applied])
        assert s.tau_applied.tolist() == [applied]
        np.testing.assert_array_equal(s.v, free.v)


def period_with(robot, o, tau_a=(0.2,), t=0.0, **kw):
    """A period of `robot` with `o` and the fields `kw` replacing its own."""
    return one_period(robot, SimulationOptions(**{**o.__dict__, **kw}), tau_a, t=t)[0]


def test_friction_and_springs_are_efforts_at_the_substeps_state():
    o = SimulationOptions(dt_control=H)
    sprung = fourbar_variant("sprung", ('<joint name="rocker_joint" type="revolute">',
                                        '<joint name="rocker_joint" type="revolute"><dynamics friction="0.3"/>'),
                             ("</robot>", '<spring joint="coupler_joint" stiffness="3" reference="0.2"/></robot>'))
    plain = pd.load("fourbar")
    q0, v0 = moving_state(plain)
    f = Friction(np.array([0.5, 0.1, 0.2]), np.array([0.2, 0.3, 0.1]), v_smooth=0.05)
    springs = joint_spring_forces(sprung, q0, v0, 0.05)
    assert np.all(springs[1:] != 0) and np.all(f(v0) != 0)  # (no spring on the crank)
    with_friction = period_with(sprung, o, friction=f)
    as_disturbance = period_with(plain, o, disturbance=lambda t: springs - f(v0))
    np.testing.assert_allclose(with_friction.v, as_disturbance.v, rtol=0, atol=1e-15)
    smooth = Friction(np.zeros(3), np.zeros(3), v_smooth=0.05)  # only its smoothing: the springs' dry friction
    np.testing.assert_array_equal(period_with(sprung, o, friction=smooth).v,
                                  period_with(plain, o, disturbance=lambda t: springs).v)


def test_the_disturbance_is_read_at_every_substep():
    robot = pd.load("fourbar")
    o = SimulationOptions(dt_control=3 * H, substeps=3)
    times = []

    def push(t):
        times.append(t)
        return np.array([0.1, 0.0, 0.0])

    s = period_with(robot, o, (0.2,), 0.25, disturbance=push)
    assert times == [0.25, 0.25 + H, 0.25 + H + H] and s.t_end == 0.25 + H + H + H
    np.testing.assert_array_equal(s.v, period_with(robot, o, (0.2 + 0.1,)).v)


def test_a_tendon_applies_s_transpose_tau(fourbar):
    belt = belt_fourbar()
    o = SimulationOptions(dt_control=H)
    s = period_with(belt, o, (0.4,))
    np.testing.assert_array_equal(s.v, period_with(belt, o, (0.0,), disturbance=lambda t: np.array([0.4, 0.2, 0.0])).v)
    assert np.abs(s.v - period_with(fourbar, o, (0.4,)).v).max() > 1e-6


def test_the_task_wrench_acts_through_the_world_aligned_jacobian(tip):
    o = SimulationOptions(dt_control=H)
    q0, v0 = moving_state(tip)
    F = np.array([1.0, -0.5, 2.0, 0.3, -0.7, 0.2])
    times = []

    def wrench(t):
        times.append(t)
        return list(F)

    s = period_with(tip, o, (0.2,), 0.5, task_wrench=wrench)
    m, d = tip.model, tip.model.createData()
    J = pin.computeFrameJacobian(m, d, q0, tip.task_frame_id, pin.ReferenceFrame.LOCAL)
    pin.framesForwardKinematics(m, d, q0)
    R = d.oMf[tip.task_frame_id].rotation.copy()
    J_world = np.vstack([R @ J[:3], R @ J[3:]])
    ref = period_with(tip, o, (0.2,), 0.5, disturbance=lambda t: J_world.T @ F)
    assert times == [0.5]
    np.testing.assert_allclose(s.v, ref.v, rtol=0, atol=1e-14)
    assert np.abs(s.v - period_with(tip, o, (0.2,)).v).max() > 1e-4


def test_a_moving_base_is_gravity_g0_minus_its_acceleration(fourbar):
    o = SimulationOptions(dt_control=2 * H, substeps=2)
    times = []

    def base(t):
        times.append(t)
        return [0.5, 0.0, -3.0 + t]

    s = period_with(fourbar, o, (0.2,), 0.5, base_acceleration=base)
    g0 = fourbar.model.gravity.linear.copy()
    assert times == [0.5, 0.5 + H]
    np.testing.assert_array_equal(s.m.gravity.linear, g0 - np.array([0.5, 0.0, -3.0 + (0.5 + H)]))
    assert fourbar.model.gravity.linear.tolist() == g0.tolist()  # the plant's copy, not the robot's
    steady = period_with(fourbar, SimulationOptions(dt_control=H), (0.2,), 0.5, base_acceleration=lambda t: [0.5, 0.0, -2.0])
    ref = stepper(fourbar, SimulationOptions(dt_control=H))
    ref.m.gravity.linear = g0 - np.array([0.5, 0.0, -2.0])
    ref.step(np.array([0.2]), None, 0.5)
    np.testing.assert_array_equal(steady.v, ref.v)


def test_divergence_is_the_velocitys_max_norm_beyond_v_max(fourbar):
    o = SimulationOptions(dt_control=H)
    q0, _ = moving_state(fourbar)
    # |v|_inf above v_max but |v|_2^2 below v_max^3, resp. 2 v_max (other bounds than v_max^2)
    for v_scale, v_max, loose_bound in ((20.0, 10.0, 1e3), (0.6, 0.5, 1.0)):
        v0 = np.array([v_scale, 0.0, 0.0])
        free = one_period(fourbar, SimulationOptions(dt_control=H, v_max=np.inf), [0.0], (q0, v0))[0].v
        top = np.abs(free).max()
        assert top > v_max and free.dot(free) <= loose_bound and np.count_nonzero(free) > 1
        assert not one_period(fourbar, SimulationOptions(dt_control=H, v_max=v_max), [0.0], (q0, v0))[1]
        assert one_period(fourbar, SimulationOptions(dt_control=H, v_max=top), [0.0], (q0, v0))[1]  # |v|_inf = v_max
        assert not one_period(fourbar, SimulationOptions(dt_control=H, v_max=np.nextafter(top, 0)), [0.0], (q0, v0))[1]
    s, ok = one_period(fourbar, o, [np.nan])
    assert not ok and np.isnan(s.v).all()


def test_set_state_replaces_the_state(fourbar):
    s = stepper(fourbar)
    q, v = moving_state(fourbar, -0.3)
    s.set_state(q, v)
    assert s.q is q and s.v is v
    s.step(np.zeros(1), None, 0.0)
    np.testing.assert_allclose(s.v, euler(fourbar, SimulationOptions(dt_control=H), q, v, np.zeros(3), 1)[1],
                               rtol=0, atol=1e-8)


def spatial_inertia(p: Payload):
    """The 6x6 spatial inertia (linear rows first) of `p` about its frame's origin, written out."""
    c = np.asarray(p.com, float)
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return np.block([[p.mass * np.eye(3), -p.mass * cx], [p.mass * cx, p.inertia - p.mass * cx @ cx]])


def test_a_payload_adds_its_inertia_at_the_task_frame_of_the_plant_only(tip):
    p = Payload(time=0.0, mass=0.6, inertia=np.array([[2e-3, 1e-4, 0], [1e-4, 3e-3, 0], [0, 0, 4e-3]]),
                com=[0.05, -0.02, 0.1])
    plant = Plant(tip, ForwardDynamicsSettings())
    q, _ = moving_state(tip)
    M0 = pin.crba(tip.model, tip.model.createData(), q).copy()
    plant.add_payload(p)
    M1 = pin.crba(plant.model, plant.model.createData(), q)
    J = pin.computeFrameJacobian(tip.model, tip.model.createData(), q, tip.task_frame_id, pin.ReferenceFrame.LOCAL)
    np.testing.assert_allclose(M1 - M0, J.T @ spatial_inertia(p) @ J, rtol=0, atol=1e-14)
    assert np.abs(M1 - M0).max() > 0.1
    np.testing.assert_array_equal(pin.crba(tip.model, tip.model.createData(), q), M0)  # the robot's model untouched
    model = pin.Model(tip.model)
    add_payload(model, tip, p)
    np.testing.assert_allclose(pin.crba(model, model.createData(), q), M1, rtol=0, atol=1e-15)


def slider_plant(*masses):
    """A Plant (only what check_mass_matrix reads) on a chain of prismatic joints along x, y, z carrying
    point masses: M = the masses carried by each joint, diagonal."""
    m = pin.Model()
    parent = 0
    for i, mass in enumerate(masses):
        joint = (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ)[i]()
        parent = m.addJoint(parent, joint, pin.SE3.Identity(), f"j{i}")
        m.appendBodyToJoint(parent, pin.Inertia(mass, np.zeros(3), np.zeros((3, 3))), pin.SE3.Identity())
    plant = Plant.__new__(Plant)
    plant.model, plant.data, plant.robot = m, m.createData(), SimpleNamespace(name="slider")
    return plant, np.zeros(m.nq)


def test_a_singular_mass_matrix_is_no_plant():
    for masses in ((1e-12,), (1.0, 0.0), (0.0, 1.0, 1e-13)):  # smallest eigenvalue 1e-12 or below
        plant, q = slider_plant(*masses)
        with pytest.raises(InputError) as e:
            plant.check_mass_matrix(q)
        assert str(e.value) == ("slider: the tree's mass matrix is singular (massless bodies such as the simplified "
                                "forearms); this model can serve as a controller's nominal model, not as a plant")
    for masses in ((2e-12,), (1.0, 2e-12)):
        plant, q = slider_plant(*masses)
        assert plant.check_mass_matrix(q) is None


def gauss_newton(robot, q, v, iterations):
    """The projection written from its docstring: q -= J^+ r (minimal norm) `iterations` times, then
    v -= J^+ J v."""
    rd = robot.create_data()
    for _ in range(iterations):
        r, J = closure.residual_and_jacobian(robot, rd, q)
        q = pin.integrate(robot.model, q, -np.linalg.pinv(J) @ r)
    _, J = closure.residual_and_jacobian(robot, rd, q)
    return q, v - np.linalg.pinv(J) @ (J @ v)


def test_the_projection_is_minimal_norm_gauss_newton(fourbar):
    q_closed, _ = moving_state(fourbar)
    q = q_closed + np.array([0.0, 0.15, -0.1])  # far enough that a third iteration still moves q
    v = np.array([0.3, -0.2, 0.5])
    rd = fourbar.create_data()
    for iterations in (0, 1, 2, 3):
        qp, vp = project_state(fourbar, rd, q, v, iterations)
        q_ref, v_ref = gauss_newton(fourbar, q, v, iterations)
        np.testing.assert_allclose(qp, q_ref, rtol=0, atol=1e-13)
        np.testing.assert_allclose(vp, v_ref, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(project_state(fourbar, rd, q, v)[0], project_state(fourbar, rd, q, v, 2)[0])
    two, three = gauss_newton(fourbar, q, v, 2)[0], gauss_newton(fourbar, q, v, 3)[0]
    assert np.abs(two - three).max() > 1e-9
    qp, vp = project_state(fourbar, rd, q_closed + 1e-3, v)  # from a small drift: closed to round-off
    r, J = closure.residual_and_jacobian(fourbar, rd, qp)
    assert np.abs(r).max() < 1e-10 and np.abs(J @ vp).max() < 1e-12  # quadratic: 1e-3, 1e-6, 1e-12


def test_the_projection_drops_directions_below_1e_10_of_the_largest(monkeypatch):
    """On a hand-built residual r = (1, 1, 1) with J = diag(1, 0.5, 1e-12) (three sliders: q (+) dq = q + dq),
    the minimal-norm corrections ignore the third direction (rcond 1e-10), which machine precision would
    keep (a correction of 1e12)."""
    m = pin.Model()
    parent = 0
    for i, joint in enumerate((pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ)):
        parent = m.addJoint(parent, joint(), pin.SE3.Identity(), f"j{i}")
    J = np.diag([1.0, 0.5, 1e-12])
    monkeypatch.setattr(closure, "residual_and_jacobian", lambda robot, rd, q: (np.ones(3), J))
    q, v = project_state(SimpleNamespace(model=m), None, np.zeros(3), np.ones(3), iterations=1)
    assert q.tolist() == [-1.0, -2.0, 0.0] and v.tolist() == [0.0, 0.0, 1.0]
