"""parallel_dyn.dynamics against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: the joint springs, dampers and dry friction written from the URDF's numbers;
the equations of motion M a + b = S' tau_a + tau_s + J_c' lam solved densely with numpy (Pinocchio's
crba and rnea, the closure Jacobian and drift of `closure.py`: the KKT system with its Baumgarte rows,
minimum-norm multipliers); Pinocchio's own constraintDynamics with constraint models whose gains the
test sets; the actuated model against the closed chain's energies (kinetic energy, gradient of the
potential, the odd part of c the damper's and the dry friction's efforts); the four-bar's closed-form
type-I and type-II singular configurations and the condition number from an SVD; the integrators
against their own formulas, the work of a constant torque and the energy of a passive run; the words
of every message. Robots: the four-bar and variants of it (springs, friction, a masked point, a long
base, two task coordinates, an idle disk, no loop), a geared serial arm, the Delta.
Equivalent mutants: tools/equivalent_mutants.md."""
import re
import warnings

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K
from parallel_dyn.errors import InputError, SimulationDiverged, SingularityError, UnderactuatedError
from parallel_dyn.robot import copy_rigid_constraint_models, robot_from_text

from conftest import arm_urdf, fourbar_variant

LOOP = ('<loop_closure name="loop" type="spherical">\n    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>\n'
        '    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>\n  </loop_closure>')
TASK = '<task coordinates="" link="rocker">\n    <joint_coordinate joint="rocker_joint" name="phi" scale="1"/>\n  </task>'
ROCKER = '<origin rpy="0 0 0" xyz="1.0 0 0"/>\n    <axis xyz="0 1 0"/>\n    <limit effort="0.0"'
K_S, Q0_S, D_R, FC = 3.0, 0.2, 0.05, 0.4  # coupler spring [N m/rad, rad], rocker damper [N m s/rad], crank friction [N m]
DISK = ('<link name="disk"><inertial><origin xyz="0.1 0.02 0.03"/><mass value="0.3"/><inertia ixx="0.002" iyy="0.003" '
        'izz="0.004" ixy="0.0001" ixz="0" iyz="0"/></inertial></link><joint name="spin" type="revolute"><parent '
        'link="rocker"/><child link="disk"/><origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>'
        '<limit effort="0" velocity="10" lower="-3" upper="3"/></joint>')


@pytest.fixture(scope="module")
def robots():
    b = pd.load("fourbar")
    crank, rocker = '<joint name="crank_joint" type="revolute">', '<joint name="rocker_joint" type="revolute">'
    spring = f'<spring joint="coupler_joint" stiffness="{K_S}" reference="{Q0_S}"/></robot>'
    return {
        "fourbar": b, "delta": pd.load("delta"),
        "sprung": fourbar_variant("sprung", (crank, crank + f'<dynamics friction="{FC}"/>'),
                           (rocker, rocker + f'<dynamics damping="{D_R}"/>'), ("</robot>", spring)),
        "rubbing": fourbar_variant("rubbing", (crank, crank + f'<dynamics friction="{FC}"/>')),
        "stiff": fourbar_variant("stiff", ("</robot>", spring)),
        "masked": fourbar_variant("masked", (LOOP, '<loop_closure name="loop" type="masked_point" axes="xz"><link1 '
                                               'link="coupler" xyz="1.0 0 0"/><link2 link="rocker" xyz="0.8 0 0"/>'
                                               '</loop_closure>')),
        "long": fourbar_variant("long", (ROCKER, ROCKER.replace("1.0 0 0", "1.6 0 0"))),  # base 1.6: a type-II singularity
        "two": fourbar_variant("two", (TASK, '<task coordinates="x z" link="rocker"/>')),
        "idle": fourbar_variant("idle", ("</robot>", DISK + "</robot>")),
        "sprung_idle": fourbar_variant("sprung_idle", (rocker, rocker + f'<dynamics damping="{D_R}"/>'),
                                ("</robot>", DISK + spring)),
        "open": fourbar_variant("open", (LOOP, "")),
        "arm": robot_from_text(arm_urdf(), "arm"),
        "planar_arm": robot_from_text(arm_urdf('<link name="tip"/><joint name="tool" type="fixed"><parent link="b"/>'
                                           '<child link="tip"/><origin xyz="0.25 0 0.05"/></joint>'
                                           '<task coordinates="x z" link="tip"/>' + "".join(
                                               f'<transmission name="t{j}"><type>transmission_interface/SimpleTransmission'
                                               f'</type><joint name="{j}"><hardwareInterface>hardware_interface/'
                                               f'EffortJointInterface</hardwareInterface></joint><actuator name="m{j}">'
                                               '<mechanicalReduction>1</mechanicalReduction></actuator></transmission>'
                                               for j in ("j1", "j2"))), "planar_arm"),
        "geared": robot_from_text(arm_urdf('<joint_coupling name="gear" joint="j2" with="j1" polycoef="0.1 -0.5 0.3" '
                                       'origin="0.2 0.05"/>'), "geared"),
    }


def _tau_s(q, v=None, friction=True, v_smooth=1e-3):
    """The sprung four-bar's joint efforts from the URDF's numbers (crank, coupler, rocker)."""
    tau = np.array([0.0, -K_S * (q[1] - Q0_S), 0.0])
    if v is not None:
        tau[2] -= D_R * v[2]
        if friction:
            tau[0] -= FC * np.tanh(v[0] / v_smooth)
    return tau


def _state(r, seed=0, spread=0.1, rd=None):
    """A closure-consistent (q, v, a) near home: random actuated motion, the passive one completed."""
    rng = np.random.default_rng(seed)
    rd = rd or r.create_data()
    q = K.complete_configuration(r, rd, r.q_home[r.idx_qa] + spread * rng.uniform(-1, 1, r.n_act), r.q_home)
    G = K.velocity_map(r, rd, q)
    v = G @ rng.normal(size=r.n_act)
    return q, v, K.complete_acceleration(r, rd, q, v, rng.normal(size=r.n_act), G)


def _dense_kkt(r, q, v, tau, kp=0.0, kd=0.0):
    """(a, lam) of M a + b = tau + J' lam, J a = -drift - kd J v - kp r, solved with numpy's lstsq on the
    whole KKT matrix (minimum norm: lam has no part in the null space of J')."""
    d = r.model.createData()
    M, b = pin.crba(r.model, d, q), pin.rnea(r.model, d, q, v, np.zeros(r.nv))
    rd = r.create_data()
    res, J = closure.residual_and_jacobian(r, rd, q)
    gamma = closure.drift(r, rd, q, v)
    A = np.block([[M, -J.T], [J, np.zeros((len(res), len(res)))]])
    sol = np.linalg.lstsq(A, np.concatenate([tau - b, -gamma - kd * J @ v - kp * res]), rcond=None)[0]
    return sol[:r.nv], sol[r.nv:]


# --- joint springs, dampers, dry friction ------------------------------------------------------------

def test_joint_forces_are_the_described_springs_dampers_and_friction(robots):
    r = robots["sprung"]
    q, v = np.array([0.3, 0.5, -0.2]), np.array([0.002, -0.4, 0.7])  # the crank at 2 v_smooth: tanh(2)
    np.testing.assert_allclose(D.joint_spring_forces(r, q), _tau_s(q), rtol=1e-15)
    np.testing.assert_allclose(D.joint_spring_forces(r, q, v), _tau_s(q, v), rtol=1e-15)
    np.testing.assert_allclose(D.joint_spring_forces(r, q, v, friction=False), _tau_s(q, v, friction=False), rtol=1e-15)
    np.testing.assert_allclose(D.joint_spring_forces(r, q, v, v_smooth=0.01), _tau_s(q, v, v_smooth=0.01), rtol=1e-15)
    np.testing.assert_allclose(D.joint_spring_forces(r, q, v, 0.01, False), _tau_s(q, v, friction=False), rtol=1e-15)
    assert D.DRY_FRICTION_V_SMOOTH == 1e-3
    # friction only (no spring rows), spring only, neither
    np.testing.assert_allclose(D.joint_spring_forces(robots["rubbing"], q, v), [-FC * np.tanh(2.0), 0, 0], rtol=1e-15)
    np.testing.assert_array_equal(D.joint_spring_forces(robots["rubbing"], q), np.zeros(3))
    np.testing.assert_allclose(D.joint_spring_forces(robots["stiff"], q, v), _tau_s(q), rtol=1e-15)
    np.testing.assert_array_equal(D.joint_spring_forces(robots["fourbar"], q, v), np.zeros(3))
    assert [D.has_joint_forces(robots[n]) for n in ("sprung", "rubbing", "stiff", "fourbar")] == [True, True, True, False]
    assert type(D.has_joint_forces(robots["rubbing"])) is bool


def test_spring_energy_and_its_gradient(robots):
    r = robots["sprung"]
    q = np.array([0.3, 0.5, -0.2])
    assert D.spring_energy(r, q) == pytest.approx(0.5 * K_S * (0.5 - Q0_S) ** 2, rel=1e-15)
    assert D.spring_energy(robots["fourbar"], q) == 0.0
    h, e = 1e-6, np.eye(3)
    grad = [(D.spring_energy(r, q + h * e[i]) - D.spring_energy(r, q - h * e[i])) / (2 * h) for i in range(3)]
    np.testing.assert_allclose(D.joint_spring_forces(r, q), -np.array(grad), atol=1e-8)


def test_mechanical_energy_is_kinetic_plus_gravity_plus_springs(robots):
    r = robots["sprung"]
    rd = r.create_data()
    q, v, _ = _state(r)
    v = 20 * v
    d = r.model.createData()
    T = 0.5 * v @ pin.crba(r.model, d, q) @ v
    mass = sum(I.mass for I in r.model.inertias)
    V = -mass * r.model.gravity.linear @ pin.centerOfMass(r.model, d, q)
    assert D.mechanical_energy(r, rd, q, v) == pytest.approx(T + V + 0.5 * K_S * (q[1] - Q0_S) ** 2, rel=1e-13)
    assert T > 0.05 and abs(V) > 0.5 and q[1] - Q0_S > 0.1
    for bad, name in (((q[:2], v), "q"), ((q, v[:2]), "v")):
        with pytest.raises(InputError, match=f"^{name}: expected a vector of length 3, got shape \\(2,\\)$"):
            D.mechanical_energy(r, rd, *bad)
    with pytest.raises(InputError, match="rd must be a RobotData"):
        D.mechanical_energy(r, None, q, v)


def test_unactuated_dofs(robots):
    assert D.unactuated_dofs(robots["fourbar"]) == ()
    assert D.unactuated_dofs(robots["idle"]) == ()  # the disk's spin is idle, not unactuated
    assert set(D.unactuated_dofs(robots["open"])) == {"coupler_joint", "rocker_joint"}
    r = robots["open"]
    with pytest.raises(UnderactuatedError, match=r"^open: inverse dynamics needs as many actuators as DOFs; 2 DOF"):
        D.inverse_dynamics(r, r.create_data(), r.q_home, np.zeros(3), np.zeros(3))


# --- inverse dynamics ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["fourbar", "sprung", "delta", "arm"])
def test_inverse_dynamics_is_the_dense_kkt_solution(robots, name):
    """tau_a and the minimum-norm lam solve M a + b - tau_s = S' tau_a + J_c' lam (numpy's lstsq)."""
    r = robots[name]
    rd = r.create_data()
    q, v, a = _state(r, seed=1)
    res = D.inverse_dynamics(r, rd, q, v, a)
    d = r.model.createData()
    tau_s = _tau_s(q, v) if name == "sprung" else np.zeros(r.nv)
    rhs = pin.rnea(r.model, d, q, v, a) - tau_s
    _, J = closure.residual_and_jacobian(r, r.create_data(), q)
    sol = np.linalg.lstsq(np.hstack([r.S.T, J.T]), rhs, rcond=None)[0]
    # lstsq's minimum norm is over (tau_a, lam); tau_a is unique, so lam is the minimum-norm multiplier
    scale = max(1.0, np.abs(rhs).max())
    np.testing.assert_allclose(res.tau_a, sol[:r.n_act], atol=1e-10 * scale)
    np.testing.assert_allclose(res.lam, sol[r.n_act:], atol=1e-9 * scale)
    np.testing.assert_allclose(r.S.T @ res.tau_a + J.T @ res.lam, rhs, atol=1e-10 * scale)
    assert res.tau_a.shape == (r.n_act,) and res.lam.shape == (r.nc,)
    np.testing.assert_array_equal(res.q, q)
    np.testing.assert_array_equal(res.v, v)
    np.testing.assert_array_equal(res.a, a)
    assert np.abs(res.tau_a).max() > 0.1
    if r.nc:
        assert np.abs(res.lam).max() > 0.1
    forces = res.closure_forces(r)
    assert list(forces) == [c.spec.name for c in r.closures]
    for c in r.closures:
        np.testing.assert_array_equal(forces[c.spec.name], res.lam[c.rows])
    if name == "fourbar":
        assert forces == {"loop": pytest.approx(res.lam)}


@pytest.mark.parametrize("name", ["idle", "sprung_idle"])
def test_inverse_dynamics_gives_an_idle_dof_the_acceleration_that_needs_no_effort(robots, name):
    """The idle disk (spinning about the rocker): its acceleration is the one for which its joint needs no
    effort (Pinocchio's rnea, less the springs' and damper's efforts), the rest of the motion is kept, and
    forward dynamics gives it back."""
    r = robots[name]
    rd = r.create_data()
    q, v, a = _state(r, seed=2)
    spin = r.joint_v_index("spin")
    a[spin] += 5.0  # an acceleration the disk would need a torque for
    res = D.inverse_dynamics(r, rd, q, v, a)
    keep = np.arange(r.nv) != spin
    np.testing.assert_array_equal(res.a[keep], a[keep])
    assert abs(res.a[spin] - a[spin]) > 1.0
    tau_s = np.zeros(r.nv)
    if name == "sprung_idle":
        tau_s[:3] = _tau_s(q, v, friction=False)  # the disk's spin is the last velocity
    tau = pin.rnea(r.model, r.model.createData(), q, v, res.a) - tau_s
    assert abs(tau[spin]) < 1e-12
    _, J = closure.residual_and_jacobian(r, r.create_data(), q)
    sol = np.linalg.lstsq(np.hstack([r.S.T, J.T]), tau, rcond=None)[0]
    np.testing.assert_allclose(res.tau_a, sol[:1], atol=1e-10)
    np.testing.assert_allclose(r.S.T @ res.tau_a + J.T @ res.lam, tau, atol=1e-10)
    a_fd, _ = _dense_kkt(r, q, v, r.S.T @ res.tau_a + tau_s)
    np.testing.assert_allclose(a_fd, res.a, atol=1e-9)
    assert np.abs(tau_s).max() > 0.1 or name == "idle"


def test_inverse_dynamics_names_a_wrong_input(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q, v, a = _state(r)
    for args, name in (((q[:2], v, a), "q"), ((q, v[:2], a), "v"), ((q, v, a[:2]), "a")):
        with pytest.raises(InputError, match=f"^{name}: expected a vector of length 3, got shape \\(2,\\)$"):
            D.inverse_dynamics(r, rd, *args)
    with pytest.raises(InputError, match="rd must be a RobotData"):
        D.inverse_dynamics(r, None, q, v, a)


def _long_singular(r, rd):
    """The long-base four-bar where coupler and rocker are in line: crank tip 1.8 from the rocker's pivot,
    (1.6 - 0.3 cos t)^2 + (0.3 sin t)^2 = 1.8^2."""
    t = np.arccos((1.6 ** 2 + 0.3 ** 2 - 1.8 ** 2) / (2 * 1.6 * 0.3))
    q = K.complete_configuration(r, rd, [2.0], r.q_home)
    return t, (lambda d: K.complete_configuration(r, rd, [t - d], q))


def _cond_passive(r, rd, q):
    s = np.linalg.svd(closure.residual_and_jacobian(r, rd, q)[1][:, r.idx_vp], compute_uv=False)
    return s[0] / s[1]  # two passive joints, rank 2 away from the singularity


def test_inverse_dynamics_near_a_parallel_singularity(robots):
    r = robots["long"]
    rd = r.create_data()
    _, at = _long_singular(r, rd)
    v0 = np.zeros(3)
    q_far, q_near, q_sing = at(1.0), at(1e-9), at(0.0)
    assert _cond_passive(r, rd, q_far) < 10 and 1e4 < _cond_passive(r, rd, q_near) < 1e6
    _, Jc = closure.residual_and_jacobian(r, rd, q_far)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert D.check_parallel_singularity(r, rd, q_far, Jc, "x") == pytest.approx(_cond_passive(r, rd, q_far), rel=1e-12)
        assert np.isnan(D.check_parallel_singularity(r, rd, q_far, Jc, "x", "ignore"))
        D.inverse_dynamics(r, rd, q_far, v0, v0)
        D.inverse_dynamics(r, rd, q_far, v0, v0, singular="warn")
    with pytest.raises(InputError, match=r"^long: inverse dynamics: singular must be 'refuse', 'warn' or 'ignore', "
                                         r"got 'maybe'$"):
        D.inverse_dynamics(r, rd, q_far, v0, v0, singular="maybe")
    cond = _cond_passive(r, rd, q_near)
    want = (f"long: inverse dynamics: near a parallel (type-II) singularity, condition number {cond:.3g} > 10000 "
            "(kinematics.WARN_CONDITION): efforts and closure forces grow like it")
    with pytest.warns(K.SingularityWarning) as rec:
        res = D.inverse_dynamics(r, rd, q_near, v0, v0)
    assert [str(w.message) for w in rec] == [want]
    assert np.isfinite(res.tau_a).all()
    _, Jc = closure.residual_and_jacobian(r, rd, q_near)
    with pytest.warns(K.SingularityWarning):
        assert D.check_parallel_singularity(r, rd, q_near, Jc, "x") == pytest.approx(cond, rel=1e-9)
    with pytest.warns(K.SingularityWarning) as rec:  # "warn" too: below MAX_CONDITION the same warning
        D.inverse_dynamics(r, rd, q_near, v0, v0, singular="warn")
    assert [str(w.message) for w in rec] == [want]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        D.inverse_dynamics(r, rd, q_near, v0, v0, singular="ignore")
        assert np.isnan(D.check_parallel_singularity(r, rd, q_near, Jc, "x", "ignore"))
    # beyond MAX_CONDITION: refused by default, warned on request (naming a passive joint), silent on "ignore"
    refusal = (r"^long: inverse dynamics: parallel \(type-II\) singularity, condition number \S+ > 1e\+06 "
               r"\(kinematics.MAX_CONDITION\) at joint '(coupler|rocker)_joint'$")
    with pytest.raises(SingularityError, match=refusal):
        D.inverse_dynamics(r, rd, q_sing, v0, v0)
    with pytest.warns(K.SingularityWarning, match=refusal):
        D.inverse_dynamics(r, rd, q_sing, v0, v0, singular="warn")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        D.inverse_dynamics(r, rd, q_sing, v0, v0, singular="ignore")


def test_inverse_dynamics_of_an_actuated_and_of_a_task_motion(robots):
    """The four-bar's two assembly branches: the guess picks one; the motion completed closes the loop and
    keeps the given actuated (or task: the rocker's angle) motion; the efforts are the state's."""
    r = robots["fourbar"]
    rd = r.create_data()
    qa, va, aa = [0.35], [0.8], [-1.5]
    home = K.complete_configuration(r, r.create_data(), [0.35], q_guess=r.q_home)
    other = K.complete_configuration(r, r.create_data(), [0.35], q_guess=[0.3, -1.5, -1.0])  # the mirrored branch
    assert abs(home[2] - other[2]) > 0.1
    for guess, want in ((None, home), (other, other)):
        res = D.inverse_dynamics_actuated(r, rd, qa, va, aa, q_guess=guess)  # None: rd's warm start, home
        np.testing.assert_allclose(res.q, want, atol=1e-9)
        rr, J = closure.residual_and_jacobian(r, rd, res.q)
        np.testing.assert_allclose(rr, 0, atol=1e-12)
        np.testing.assert_allclose(J @ res.v, 0, atol=1e-12)
        np.testing.assert_allclose(J @ res.a + closure.drift(r, rd, res.q, res.v), 0, atol=1e-10)
        np.testing.assert_allclose([res.q[0], res.v[0], res.a[0]], [0.35, 0.8, -1.5], atol=1e-12)
        np.testing.assert_allclose(res.tau_a, D.inverse_dynamics(r, r.create_data(), res.q, res.v, res.a).tau_a,
                                   rtol=1e-12)
        # the task motion of that state (phi = the rocker's angle) gives the same state back
        task = D.inverse_dynamics_task(r, r.create_data(), [res.q[2]], [res.v[2]], [res.a[2]], q_guess=res.q + 0.01)
        np.testing.assert_allclose(task.q, res.q, atol=1e-9)
        np.testing.assert_allclose(task.v, res.v, atol=1e-9)
        np.testing.assert_allclose(task.a, res.a, atol=1e-8)
        np.testing.assert_allclose(task.tau_a, res.tau_a, rtol=1e-8)
    with pytest.raises(InputError, match=r"^va: expected a vector of length 1, got shape \(2,\)$"):
        D.inverse_dynamics_actuated(r, rd, qa, [1.0, 2.0], aa)


# --- the actuated and task-space models --------------------------------------------------------------

def _closed(r, qa, va=None):
    rd = r.create_data()
    q = K.complete_configuration(r, rd, qa, q_guess=r.q_home)
    return rd, q, (None if va is None else K.velocity_map(r, rd, q) @ va)


def _potential(r, q):
    return pin.computePotentialEnergy(r.model, r.model.createData(), q) + D.spring_energy(r, q)


@pytest.mark.parametrize("name", ["sprung", "delta", "idle"])
def test_the_actuated_model_is_the_closed_chains_energy(robots, name):
    """M from the kinetic energy, g the derivative of gravity's and the springs' energy along each actuator's
    motion (central differences), the even part of c its dM/dt term, the odd part the damper and the dry
    friction; M aa + c + g is the inverse dynamics. The idle disk: the actuators' motion gives it no
    momentum."""
    r = robots[name]
    rng = np.random.default_rng(3)
    qa = r.q_home[r.idx_qa] + 0.05 * rng.uniform(-1, 1, r.n_act)
    va = rng.normal(size=r.n_act)
    rd, q, v = _closed(r, qa, va)
    am = D.actuated_model(r, rd, q, va=va)
    same = D.actuated_model(r, rd, q, v)
    for f in ("M", "c", "g", "G", "a0"):
        np.testing.assert_allclose(getattr(same, f), getattr(am, f), rtol=1e-13, atol=1e-15)
    d = r.model.createData()
    assert va @ am.M @ va / 2 == pytest.approx(pin.computeKineticEnergy(r.model, d, q, v), rel=1e-12)
    np.testing.assert_allclose(am.M, am.M.T, atol=1e-14)
    h = 1e-6
    along = lambda t, w: pin.integrate(r.model, q, t * w)  # noqa: E731  (off the loops by O(t^2): cancels)
    grad = [(_potential(r, along(h, g)) - _potential(r, along(-h, g))) / (2 * h) for g in am.G.T]
    np.testing.assert_allclose(am.g, grad, rtol=1e-6, atol=1e-8)
    if name == "idle":
        spin = np.eye(r.nv)[r.joint_v_index("spin")]
        np.testing.assert_allclose(spin @ pin.crba(r.model, d, q) @ am.G, 0, atol=1e-14)
        assert np.abs(am.G[r.joint_v_index("spin")]).max() > 0.1
    # G and a0: the closure kept at first and second order, the actuated part the identity and zero
    _, J = closure.residual_and_jacobian(r, rd, q)
    np.testing.assert_allclose(J @ am.G, 0, atol=1e-12)
    np.testing.assert_allclose(am.G[r.idx_va], np.eye(r.n_act), atol=1e-15)
    np.testing.assert_allclose(J @ am.a0 + closure.drift(r, rd, q, v), 0, atol=1e-10)
    np.testing.assert_allclose(am.a0[r.idx_va], 0, atol=1e-15)
    assert np.abs(am.a0).max() > 1e-3
    # c = c2(va) + c1(va): quadratic (va' c2 = va' dM/dt va / 2) and odd (damping, friction)
    back = D.actuated_model(r, rd, q, -v)
    c2, c1 = (am.c + back.c) / 2, (am.c - back.c) / 2
    Mp = D.actuated_model(r, rd, along(h, v), np.zeros(r.nv)).M
    Mm = D.actuated_model(r, rd, along(-h, v), np.zeros(r.nv)).M
    assert va @ c2 == pytest.approx(va @ (Mp - Mm) @ va / (4 * h), rel=1e-6)
    tau_odd = -(_tau_s(q, v) - _tau_s(q)) if name == "sprung" else np.zeros(r.nv)
    np.testing.assert_allclose(c1, am.G.T @ tau_odd, atol=1e-12)
    np.testing.assert_allclose(D.actuated_model(r, rd, q, np.zeros(r.nv)).c, 0, atol=1e-13)
    aa = rng.normal(size=r.n_act)
    a = K.complete_acceleration(r, rd, q, v, aa)
    np.testing.assert_allclose(am.M @ aa + am.c + am.g, D.inverse_dynamics(r, rd, q, v, a).tau_a, rtol=1e-10, atol=1e-12)
    with pytest.raises(InputError, match=f"^va: expected a vector of length {r.n_act}"):
        D.actuated_model(r, rd, q, va=np.zeros(r.n_act + 1))
    with pytest.raises(InputError, match=f"^v: expected a vector of length {r.nv}"):
        D.actuated_model(r, rd, q, np.zeros(r.nv + 1))
    with pytest.raises(InputError, match=f"^q: non-finite value\\(s\\) at index \\[0\\]"):
        D.actuated_model(r, rd, np.r_[np.nan, q[1:]], v)


@pytest.mark.parametrize("name", ["delta", "planar_arm"])
def test_the_task_model_is_the_actuated_model_seen_through_the_task_jacobian(robots, name):
    """The Delta (closures: the offset a0 acts) and a planar arm (a tool point: the task drift acts): J is
    the derivative of the task pose along the actuated motion (central differences), and tau_a = J' (Lambda
    xdd + mu + p) with xdd the task acceleration of the motion (second differences)."""
    r = robots[name]
    n = r.n_act
    rng = np.random.default_rng(4)
    qa = r.q_home[r.idx_qa] + 0.05 * rng.uniform(-1, 1, n) + (0.4 if name == "planar_arm" else 0.0)
    va, aa = rng.normal(size=n), rng.normal(size=n)
    rd, q, v = _closed(r, qa, va)
    tm = D.task_model(r, rd, q, v)
    am = D.actuated_model(r, rd, q, v)
    h = 1e-4

    def x_at(t):  # the task pose along qa(t) = qa + va t + aa t^2 / 2
        rd_, q_, _ = _closed(r, qa + va * t + aa * t ** 2 / 2)
        return K.task_pose(r, rd_, q_)
    Jfd = np.column_stack([(K.task_pose(r, *_closed(r, qa + 1e-6 * e)[:2]) - K.task_pose(r, *_closed(r, qa - 1e-6 * e)[:2]))
                           / 2e-6 for e in np.eye(n)])
    np.testing.assert_allclose(tm.J, Jfd, rtol=1e-6, atol=1e-8)
    xdd = (x_at(h) - 2 * x_at(0.0) + x_at(-h)) / h ** 2
    assert np.abs(xdd - tm.J @ aa).max() > 0.1  # the velocity terms count
    a = K.complete_acceleration(r, rd, q, v, aa)
    tau = D.inverse_dynamics(r, rd, q, v, a).tau_a
    np.testing.assert_allclose(tm.J.T @ (tm.Lambda @ xdd + tm.mu + tm.p), tau, rtol=1e-5, atol=1e-5 * np.abs(tau).max())
    np.testing.assert_allclose(tm.J.T @ tm.Lambda @ tm.J, am.M, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(tm.J.T @ tm.p, am.g, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(tm.Lambda, tm.Lambda.T, atol=1e-10 * np.abs(tm.Lambda).max())
    # at rest the velocity term vanishes
    np.testing.assert_allclose(D.task_model(r, rd, q, np.zeros(r.nv)).mu, 0, atol=1e-12)


def test_the_task_model_refuses_other_task_sizes_and_a_dead_point(robots):
    r = robots["two"]
    with pytest.raises(InputError, match=r"^two: task-space model needs as many task coordinates \(2\) as "
                                         r"actuators \(1\)$"):
        D.task_model(r, r.create_data(), r.q_home, np.zeros(3))
    # the four-bar's dead point: crank and coupler in line (coupler joint 0), the tip 1.3 from the crank's
    # pivot and 0.8 from the rocker's: 1.3^2 - 2.6 cos t + 1 = 0.8^2
    r = robots["fourbar"]
    rd = r.create_data()
    t = np.arccos((1.3 ** 2 + 1.0 - 0.8 ** 2) / 2.6)
    tip = 1.3 * np.array([np.cos(t), -np.sin(t)])  # rotation about y: x -> (cos, -sin) in (x, z)
    phi = np.arctan2(-tip[1], tip[0] - 1.0)
    q = np.array([t, 0.0, phi])
    np.testing.assert_allclose(closure.residual(r, rd, q), 0, atol=1e-14)
    with pytest.raises(SingularityError, match=r"^fourbar: task-space model: serial \(type-I\) singularity, "
                                               r"scale-aware condition number \S+ > 1e\+06 "
                                               r"\(kinematics.MAX_CONDITION\) at joint 'crank_joint'$"):
        D.task_model(r, rd, q, np.zeros(3))
    q_off = K.complete_configuration(r, rd, [t + 1e-3], q_guess=q)
    tm = D.task_model(r, rd, q_off, np.zeros(3))  # 1e-3 rad away: answered, J small
    assert 0 < abs(tm.J[0, 0]) < 1e-2


# --- forward dynamics ------------------------------------------------------------------------------

def test_settings_from_tuples_and_their_defaults():
    s = D.ForwardDynamicsSettings.from_tuples((100.0, 20.0), (1e-11, 1e-5, 1e-7, 7))
    assert (s.baumgarte_kp, s.baumgarte_kd, s.accuracy, s.relative_accuracy, s.mu, s.max_iter) == \
        (100.0, 20.0, 1e-11, 1e-5, 1e-7, 7)
    d = D.ForwardDynamicsSettings()
    assert (d.baumgarte_kp, d.baumgarte_kd, d.accuracy, d.relative_accuracy, d.mu, d.max_iter) == \
        (0.0, 0.0) + D.PROXIMAL[:2] + D.PROXIMAL[2:]


def test_setup_sets_rds_own_gains_and_proximal_settings(robots):
    """The gains land on rd's constraint models only (the robot's and another data's keep theirs), the
    proximal settings on rd.prox; forward dynamics is then Pinocchio's constraintDynamics with those gains
    (off the closure manifold, so that the Baumgarte terms act)."""
    r = robots["delta"]
    rd, other = r.create_data(), r.create_data()
    s = D.ForwardDynamicsSettings(baumgarte_kp=400.0, baumgarte_kd=30.0, mu=1e-7, accuracy=1e-11,
                                  relative_accuracy=1e-7, max_iter=15)
    D.setup_forward_dynamics(r, other)
    D.setup_forward_dynamics(r, rd, s)
    assert rd.fd_settings is s and other.fd_settings == D.ForwardDynamicsSettings()
    assert len(rd.rigid_constraint_datas) == len(rd.rigid_constraint_models) == len(r.rigid_constraint_models)
    for cms, gains in ((rd.rigid_constraint_models, (400.0, 30.0)), (other.rigid_constraint_models, (0.0, 0.0)),
                       (r.rigid_constraint_models, (0.0, 0.0))):
        for cm in cms:
            assert (cm.m_baumgarte_parameters.Kp, cm.m_baumgarte_parameters.Kd) == gains
    p = rd.prox
    assert (p.absolute_accuracy, p.relative_accuracy, p.mu, p.max_iter) == (1e-11, 1e-7, 1e-7, 15)
    p = other.prox
    assert (p.absolute_accuracy, p.relative_accuracy, p.mu, p.max_iter) == D.PROXIMAL
    rng = np.random.default_rng(5)
    q = pin.integrate(r.model, closure.solve_closure(r, rd, r.q_home), 1e-3 * rng.normal(size=r.nv))
    v, tau = rng.uniform(-0.5, 0.5, r.nv), rng.uniform(-1, 1, r.nv)
    cms, cds = copy_rigid_constraint_models(r), pin.StdVec_RigidConstraintData()
    for cm in cms:
        cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(400.0, 30.0))
        cds.append(cm.createData())
    d = r.model.createData()
    pin.initConstraintDynamics(r.model, d, cms, cds)
    a_ref = pin.constraintDynamics(r.model, d, q, v, tau, cms, cds, pin.ProximalSettings(1e-14, 1e-14, 1e-8, 200))
    a = D.forward_dynamics(r, rd, q, v, tau)
    np.testing.assert_allclose(a, a_ref, atol=1e-8 * np.abs(a_ref).max())
    assert np.abs(D.forward_dynamics(r, other, q, v, tau) - a_ref).max() > 1.0  # no gains: another answer
    # init_constraint_dynamics on any Pinocchio data: its datas, its proximal settings
    cds2, prox = D.init_constraint_dynamics(r.model, r.model.createData(), cms, s)
    assert len(cds2) == len(cms) and (prox.absolute_accuracy, prox.relative_accuracy, prox.mu, prox.max_iter) == \
        (1e-11, 1e-7, 1e-7, 15)


def test_forward_dynamics_on_a_fresh_data_and_with_springs(robots):
    """A data never set up gets the default settings; the springs, damper and friction act (the dense KKT
    solution with tau + tau_s from the URDF's numbers), and the legacy multipliers are -lam."""
    for name in ("fourbar", "sprung"):
        r = robots[name]
        rd = r.create_data()
        q, v, _ = _state(r, seed=6)
        v[0] = 0.0015  # the crank inside the friction's smoothing
        v = K.velocity_map(r, rd, q) @ v[r.idx_va]
        tau = np.array([0.7, 0.0, 0.0])
        a = D.forward_dynamics(r, rd, q, v, tau).copy()
        assert rd.fd_settings == D.ForwardDynamicsSettings()
        tau_s = _tau_s(q, v) if name == "sprung" else np.zeros(3)
        a_ref, lam = _dense_kkt(r, q, v, tau + tau_s)
        np.testing.assert_allclose(a, a_ref, atol=1e-9 * np.abs(a_ref).max())
        np.testing.assert_allclose(-rd.rigid_constraint_datas[0].contact_force.linear, lam, atol=1e-8)
    assert np.abs(a - D.forward_dynamics(robots["fourbar"], robots["fourbar"].create_data(), q, v, tau)).max() > 0.1


@pytest.mark.parametrize("name", ["masked", "geared"])
def test_kkt_dynamics_is_the_dense_kkt_solution(robots, name):
    """What pin.constraintDynamics has no model for (a masked point, a joint coupling): the KKT system over
    closure.py's rows, with rd's Baumgarte gains, or the ones passed, or none on a fresh data."""
    r = robots[name]
    rng = np.random.default_rng(7)
    q = pin.integrate(r.model, r.q_home, 0.05 * rng.normal(size=r.nv))  # off the manifold
    v, tau = rng.normal(size=r.nv), rng.normal(size=r.nv)
    assert np.abs(closure.residual(r, r.create_data(), q)).max() > 1e-3
    fresh = r.create_data()
    a_ref, lam = _dense_kkt(r, q, v, tau)
    np.testing.assert_allclose(D.kkt_dynamics(r, fresh, q, v, tau), a_ref, atol=1e-9 * np.abs(a_ref).max())
    np.testing.assert_allclose(fresh.lam, lam, atol=1e-9 * np.abs(lam).max())
    rd = r.create_data()
    D.setup_forward_dynamics(r, rd, D.ForwardDynamicsSettings(50.0, 7.0))
    a_ref, lam = _dense_kkt(r, q, v, tau, 50.0, 7.0)
    a = D.forward_dynamics(r, rd, q, v, tau)
    np.testing.assert_allclose(a, a_ref, atol=1e-9 * np.abs(a_ref).max())
    np.testing.assert_allclose(rd.lam, lam, atol=1e-9 * np.abs(lam).max())
    M, b = pin.crba(r.model, r.model.createData(), q), pin.rnea(r.model, r.model.createData(), q, v, np.zeros(r.nv))
    _, J = closure.residual_and_jacobian(r, rd, q)
    np.testing.assert_allclose(M @ a + b, tau + J.T @ rd.lam, atol=1e-9 * np.abs(M @ a).max())
    a_ref, _ = _dense_kkt(r, q, v, tau, 3.0, 900.0)
    np.testing.assert_allclose(D.kkt_dynamics(r, rd, q, v, tau, D.ForwardDynamicsSettings(3.0, 900.0)), a_ref,
                               atol=1e-9 * np.abs(a_ref).max())
    assert rd.fd_settings.baumgarte_kd == 7.0  # the settings passed are for that call only


def test_redundant_rows_get_the_minimum_norm_multipliers(robots):
    """The geared arm with its coupling repeated (two equal rows): lam is split evenly between them."""
    r = robots["geared"]
    twice = robot_from_text(arm_urdf('<joint_coupling name="gear" joint="j2" with="j1" polycoef="0.1 -0.5 0.3" '
                                 'origin="0.2 0.05"/><joint_coupling name="again" joint="j2" with="j1" '
                                 'polycoef="0.1 -0.5 0.3" origin="0.2 0.05"/>'), "twice")
    rng = np.random.default_rng(8)
    q, v, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    rd1, rd2 = r.create_data(), twice.create_data()
    a1, a2 = D.forward_dynamics(r, rd1, q, v, tau), D.forward_dynamics(twice, rd2, q, v, tau)
    np.testing.assert_allclose(a2, a1, rtol=1e-10)
    np.testing.assert_allclose(rd2.lam, [rd1.lam[0] / 2] * 2, rtol=1e-10)
    assert abs(rd1.lam[0]) > 0.1
    # the second coupling's slope 1e-6 off: the Delassus matrix' condition, 2.5e13, is beyond the solve's
    # 1e-12 cutoff: the two rows act as one (bounded multipliers), not as two that lock the arm (1e6 N m)
    near = robot_from_text(arm_urdf('<joint_coupling name="gear" joint="j2" with="j1" polycoef="0.1 -0.5 0.3" '
                                'origin="0.2 0.05"/><joint_coupling name="again" joint="j2" with="j1" '
                                'polycoef="0.1 -0.500001 0.3" origin="0.2 0.05"/>'), "near")
    rd3 = near.create_data()
    a3 = D.forward_dynamics(near, rd3, q, v, tau)
    np.testing.assert_allclose(a3, a1, atol=1e-5 * np.abs(a1).max())
    assert rd3.lam.sum() == pytest.approx(rd1.lam[0], rel=1e-5)
    assert np.abs(rd3.lam).max() < 2 * abs(rd1.lam[0])


def test_forward_dynamics_names_a_non_finite_input(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q, v = r.q_home, np.zeros(3)
    for args, msg in (((np.r_[np.nan, q[1:]], v, v), "q"), ((q, np.r_[0, np.inf, 0], v), "v"),
                      ((q, v, np.r_[0, 0, np.nan]), "joint efforts tau")):
        with pytest.raises(InputError, match=f"^{msg}: non-finite value"):
            D.forward_dynamics(r, rd, *args)


def test_actuator_torque_vector(robots):
    r = robots["delta"]
    tau = D.actuator_torque_vector(r, [1.0, -2.0, 3.0])
    want = np.zeros(r.nv)
    want[r.idx_va] = [1.0, -2.0, 3.0]
    np.testing.assert_array_equal(tau, want)
    with pytest.raises(InputError, match=r"^actuator efforts tau_a: expected a vector of length 3, got shape \(2,\)$"):
        D.actuator_torque_vector(r, [1.0, 2.0])


# --- passive simulation ------------------------------------------------------------------------------

def _accel(r, q, v, tau):
    """Pinocchio's constraintDynamics on its own data, no Baumgarte gains, converged."""
    cms, cds = copy_rigid_constraint_models(r), pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    d = r.model.createData()
    pin.initConstraintDynamics(r.model, d, cms, cds)
    return pin.constraintDynamics(r.model, d, q, v, tau, cms, cds, pin.ProximalSettings(1e-14, 1e-14, 1e-8, 200))


def test_simulate_passive_steps_are_the_integrators_formulas(robots):
    """One and two steps of semi-implicit Euler and of RK4 from their formulas (accelerations from the
    dense KKT system), the instants, the callback."""
    r = robots["fourbar"]
    rd = r.create_data()
    q0, v0, _ = _state(r, seed=9)
    dt, tau = 0.004, np.array([0.5, 0.0, 0.0])
    seen = []
    t, Q, V = D.simulate_passive(r, rd, q0, v0, 0.0105, dt, tau_a=[0.5], method="euler",
                                 callback=lambda k, q, v: seen.append((k, q.copy(), v.copy())))
    np.testing.assert_allclose(t, [0.0, dt, 2 * dt, 3 * dt], rtol=0, atol=1e-18)  # round(2.625) = 3 steps
    assert Q.shape == (4, 3) and V.shape == (4, 3) and len(seen) == 3
    q, v = q0, v0
    for k in range(3):
        v = v + dt * _accel(r, q, v, tau)
        q = pin.integrate(r.model, q, v * dt)
        np.testing.assert_allclose(Q[k + 1], q, atol=1e-12)
        np.testing.assert_allclose(V[k + 1], v, atol=1e-9)
        assert seen[k][0] == k + 1
        np.testing.assert_array_equal(seen[k][1], Q[k + 1])
        np.testing.assert_array_equal(seen[k][2], V[k + 1])
    np.testing.assert_array_equal(Q[0], q0)
    np.testing.assert_array_equal(V[0], v0)
    f = lambda q_, v_: _accel(r, q_, v_, tau)  # noqa: E731

    def rk4(q, v):
        k1v, k1q = f(q, v), v
        q2, v2 = pin.integrate(r.model, q, 0.5 * dt * k1q), v + 0.5 * dt * k1v
        k2v, k2q = f(q2, v2), v2
        q3, v3 = pin.integrate(r.model, q, 0.5 * dt * k2q), v + 0.5 * dt * k2v
        k3v, k3q = f(q3, v3), v3
        q4, v4 = pin.integrate(r.model, q, dt * k3q), v + dt * k3v
        k4v, k4q = f(q4, v4), v4
        return (pin.integrate(r.model, q, dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)),
                v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))
    t, Q, V = D.simulate_passive(r, rd, q0, v0, 2 * dt, dt, tau_a=[0.5])
    assert len(t) == 3
    q, v = q0, v0
    for k in range(2):
        q, v = rk4(q, v)
        np.testing.assert_allclose(Q[k + 1], q, atol=1e-12)
        np.testing.assert_allclose(V[k + 1], v, atol=1e-9)
    # one step exactly (duration == dt), without actuator efforts
    tau = np.zeros(3)
    t, Q, V = D.simulate_passive(r, rd, q0, v0, dt, dt)
    assert len(t) == 2
    q, v = rk4(q0, v0)
    np.testing.assert_allclose(Q[1], q, atol=1e-12)
    np.testing.assert_allclose(V[1], v, atol=1e-9)


def test_a_passive_run_keeps_its_energy_and_the_work_of_a_constant_torque(robots):
    """RK4 at 5 ms for 0.3 s: without efforts the energy is kept (4th order); with a constant crank torque
    the energy grows by its work, the torque times the crank's rotation."""
    r = robots["fourbar"]
    rd = r.create_data()
    q0, v0, _ = _state(r, seed=10)
    for tau_a in (None, [0.8]):
        t, Q, V = D.simulate_passive(r, rd, q0, v0, 0.3, 0.005, tau_a=tau_a)
        E = np.array([D.mechanical_energy(r, rd, q, v) for q, v in zip(Q, V)])
        work = 0.0 if tau_a is None else 0.8 * (Q[:, 0] - Q[0, 0])
        np.testing.assert_allclose(E - E[0], work, atol=2e-6)
        assert np.ptp(Q[:, 0]) > 0.2
    assert np.abs(work).max() > 0.1


def test_simulate_passive_refuses_bad_settings_and_reports_divergence(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q0, v0 = r.q_home, np.zeros(3)
    with pytest.raises(InputError, match=r"^unknown integration method 'rk2'; use 'rk4' or 'euler'$"):
        D.simulate_passive(r, rd, q0, v0, 1.0, 0.1, method="rk2")
    for dt, duration in ((0.0, 1.0), (-0.1, 1.0), (0.2, 0.1)):
        with pytest.raises(InputError, match=re.escape(f"need dt > 0 and duration >= dt, got dt = {dt}, "
                                                       f"duration = {duration}")):
            D.simulate_passive(r, rd, q0, v0, duration, dt)
    for args, name in (((q0[:2], v0), "q0"), ((q0, v0[:2]), "v0")):
        with pytest.raises(InputError, match=f"^{name}: expected a vector of length 3"):
            D.simulate_passive(r, rd, *args, 0.1, 0.01)
    for method in ("rk4", "euler"):
        with pytest.raises(SimulationDiverged, match=re.escape(f"fourbar: non-finite state at t = 0.001 s; last finite "
                                                               f"q = {q0.tolist()}")):
            D.simulate_passive(r, rd, q0, v0, 0.01, 0.001, tau_a=[1e308], method=method)
