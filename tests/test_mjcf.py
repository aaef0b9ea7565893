"""MJCF export: the MuJoCo model of each robot has the same bodies, inertias, joints, closures and
actuators as the Pinocchio model, and simulates the same motion.

Tolerances of the simulation comparison (0.5 s, 1e-4 s steps, same zero-order-hold torques):
* MuJoCo RK4 vs our RK4: the integration errors of both are ~1e-10, so what is left is MuJoCo's soft
  closure (solimp 0.9999, solref (0.002, 1)); measured <= 1.3e-7 rad on Veloce, 2e-8 on the
  Gough-Stewart; asserted 2e-6 (actuated joints [rad or m] and task coordinates [m, rad]). The difference
  drops 25-30x from solref (0.01, 1) to (0.002, 1) (asserted: > 5x) and again 7-16x to (0.0005, 1).
* MuJoCo implicitfast vs our semi-implicit Euler: both first-order, their global errors (~1e-4 against
  RK4) differ because MuJoCo updates a free joint's position and quaternion separately where
  `pin.integrate` uses the SE(3) exponential; asserted: within 3x our Euler error against our RK4,
  and both shrink ~linearly with the timestep.
"""
from xml.sax import saxutils

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K, mjcf

from conftest import CHECKED, WORKSPACE, random_poses

mujoco = pytest.importorskip("mujoco", reason="MuJoCo not installed: pip install mujoco (test extra)")

ALL = [n for n in pd.robots() if n in CHECKED]  # robots with a task box to draw poses from
DT = 1e-4
DURATION = 0.5


def full_mass_matrix(m, d):
    M = np.zeros((m.nv, m.nv))
    try:
        mujoco.mj_fullM(m, d, M)  # MuJoCo >= 3.4 / 4.x
    except TypeError:
        mujoco.mj_fullM(m, M, d.qM)  # MuJoCo 3.2-3.3
    return M


def closed_configurations(r, n, seed=0):
    """Closed configurations at random task poses (key: the URDF file; veloce_simplified is 'veloce');
    for a robot without a task workspace, closures solved at random actuated positions near home."""
    rd = r.create_data()
    key = r.urdf_path.stem if r.urdf_path is not None else r.name  # (a params variant has no file of its own)
    if key not in WORKSPACE:
        rng = np.random.default_rng(seed)
        return [closure.solve_closure(r, rd, pin.integrate(r.model, r.q_home, 0.01 * rng.normal(size=r.nv)))
                for _ in range(n)]
    return [K.inverse_kinematics(r, rd, x)[1] for x in random_poses(key, n, seed)]


def set_state(r, m, d, q, v=None):
    d.qpos[:] = mjcf.qpos_from_pin(r, q, m)
    d.qvel[:] = 0.0 if v is None else mjcf.qvel_from_pin(r, q, v, m)
    mujoco.mj_forward(m, d)


@pytest.fixture(scope="module")
def models():
    out = {}
    for n in ALL:
        r = pd.load(n)
        m, d = mjcf.load_mujoco(r)
        out[n] = (r, m, d)
    return out


@pytest.mark.parametrize("name", ALL)
def test_exported_model_loads_with_the_same_structure(models, name, tmp_path):
    r, m, d = models[name]
    path = mjcf.export_mjcf(name, tmp_path / f"{name}.xml")
    m2 = mujoco.MjModel.from_xml_path(str(path))
    assert (m2.nq, m2.nv) == (m.nq, m.nv)
    assert m.nv == r.nv and m.nq == r.nq - sum(1 for j in r.model.joints[1:] if j.shortname().startswith("JointModelRUB"))
    assert m.nu == r.n_act and [m.actuator(k).name for k in range(m.nu)] == [f"{j}_motor" for j in r.actuated_joints]
    assert m.nbody == r.model.njoints  # world + one body per joint
    assert sum(3 if m.eq_type[k] == mujoco.mjtEq.mjEQ_CONNECT else 6 for k in range(m.neq)) == r.nc
    assert m.opt.timestep == DT and np.allclose(m.opt.gravity, [0, 0, -9.81])
    assert not m.dof_damping.any() and not m.dof_armature.any() and not m.dof_frictionloss.any()
    assert not m.jnt_limited.any() and not (m.geom_contype | m.geom_conaffinity).any()
    # XML order == lookup by name
    assert mjcf.joint_layout(r) == mjcf.joint_layout(r, m)
    # the home keyframe is closed
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq.sum() == r.nc and np.abs(d.efc_pos[eq]).max() < 1e-9


@pytest.mark.parametrize("name", ALL)
def test_state_conversions_and_body_velocities(models, name):
    """Round trips; every body's pose and spatial velocity in MuJoCo equals Pinocchio's (checks the
    quaternion order and the free-joint velocity frames); mj_integratePos agrees with pin.integrate."""
    r, m, d = models[name]
    rd = r.create_data()
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = pin.integrate(r.model, r.q_home, rng.uniform(-0.5, 0.5, r.nv))  # any q, not closed
        v = rng.uniform(-1, 1, r.nv)
        set_state(r, m, d, q, v)
        np.testing.assert_allclose(pin.difference(r.model, q, mjcf.q_from_mujoco(r, d.qpos, m)), 0, atol=1e-14)
        np.testing.assert_allclose(mjcf.v_from_mujoco(r, d.qpos, d.qvel, m), v, atol=1e-14)
        pin.forwardKinematics(r.model, rd.data, q, v)
        res = np.zeros(6)
        for j in range(1, r.model.njoints):
            np.testing.assert_allclose(d.xpos[j], rd.data.oMi[j].translation, atol=1e-12)
            np.testing.assert_allclose(d.xmat[j].reshape(3, 3), rd.data.oMi[j].rotation, atol=1e-12)
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, j, res, 1)  # local: (rot, lin)
            np.testing.assert_allclose(res, np.r_[rd.data.v[j].angular, rd.data.v[j].linear], atol=1e-12)
        h = 1e-6
        qpos = d.qpos.copy()
        mujoco.mj_integratePos(m, qpos, d.qvel, h)
        dq = pin.difference(r.model, pin.integrate(r.model, q, v * h), mjcf.q_from_mujoco(r, qpos, m))
        assert np.abs(dq).max() < 1e-11  # O(h^2)


@pytest.mark.parametrize("name", ALL)
def test_mass_matrix_equals_crba(models, name):
    """mj_fullM = T^T crba T (T: MuJoCo -> Pinocchio velocity) at closed configurations. Exact with the
    tiny masses of massless bodies added on the Pinocchio side; their effect on M is < 1e-7 relative."""
    r, m, d = models[name]
    rd = r.create_data()
    m2 = r.model.copy()
    for j, (mass, lever, C) in enumerate(mjcf.mujoco_inertias(r), start=1):
        m2.inertias[j] = pin.Inertia(mass, lever, C)
    d2 = m2.createData()
    for q in closed_configurations(r, 3):
        set_state(r, m, d, q)
        Mmj = full_mass_matrix(m, d)
        T = mjcf.velocity_transform(r, q, m)
        sym = lambda A: np.triu(A) + np.triu(A, 1).T
        Mp = T.T @ sym(pin.crba(r.model, rd.data, q)) @ T
        Mp2 = T.T @ sym(pin.crba(m2, d2, q)) @ T
        scale = np.abs(Mp).max()
        assert np.abs(Mmj - Mp2).max() < 1e-12 * scale
        assert np.abs(Mmj - Mp).max() < 1e-7 * scale


@pytest.mark.parametrize("name", ALL)
def test_closures_actuators_and_bias_forces(models, name):
    """At Pinocchio-closed states (q, v) the equality rows have zero violation and zero velocity and the
    task site is the task frame. Dynamics terms: M_mj qacc + qfrc_bias = T^T rnea(q, v, a) (Coriolis,
    gravity and the free-joint acceleration frame), qfrc_actuator = T^T S^T tau_a."""
    r, m, d = models[name]
    rd = r.create_data()
    rng = np.random.default_rng(2)
    for q in closed_configurations(r, 3, seed=3):
        G = K.velocity_map(r, rd, q)
        v = G @ rng.uniform(-1, 1, r.n_act)
        a = K.complete_acceleration(r, rd, q, v, rng.uniform(-1, 1, r.n_act), G)
        tau = D.inverse_dynamics(r, rd, q, v, a).tau_a
        set_state(r, m, d, q, v)
        eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.abs(d.efc_pos[eq]).max() < 1e-10
        assert np.abs(d.efc_vel[eq]).max() < 1e-10
        pin.framesForwardKinematics(r.model, rd.data, q)
        M = rd.data.oMf[r.task_frame_id]
        np.testing.assert_allclose(d.site("task").xpos, M.translation, atol=1e-12)
        np.testing.assert_allclose(d.site("task").xmat.reshape(3, 3), M.rotation, atol=1e-12)
        T = mjcf.velocity_transform(r, q, m)
        f_pin = T.T @ pin.rnea(r.model, rd.data, q, v, a)
        f_mj = full_mass_matrix(m, d) @ mjcf.qacc_from_pin(r, q, v, a, m) + d.qfrc_bias
        np.testing.assert_allclose(f_mj, f_pin, atol=1e-10 * max(1.0, np.abs(f_pin).max()))
        d.ctrl[:] = tau
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.qfrc_actuator, T.T @ (r.S.T @ tau), atol=1e-12)
        # ... hence MuJoCo's closed-chain inverse dynamics (null-space projection) is ours
        np.testing.assert_allclose((np.linalg.solve(T, G)).T @ f_mj, tau, atol=1e-9 * max(1.0, np.abs(tau).max()))


# --- forward simulation ------------------------------------------------------------------------------
CASES = {  # start pose near home, actuated velocities, torque amplitude on top of gravity compensation
    "veloce": ([0.03, -0.02, -0.5, 0.2], [0.1, -0.1, 0.2, -0.15], 0.1),
    "gough_stewart": ([-1.45, 0.03, 1.02, 0.05, -0.04, 0.1], [0.05, -0.04, 0.03, 0.02, -0.05, 0.04], 1.0),
}


def _case(name):
    r = pd.load(name)
    rd = r.create_data()
    x0, va, amp = CASES[name]
    _, q0 = K.inverse_kinematics(r, rd, x0)
    v0 = K.velocity_map(r, rd, q0) @ np.array(va)
    g = D.inverse_dynamics(r, rd, q0, np.zeros(r.nv), np.zeros(r.nv)).tau_a
    k = np.arange(r.n_act)
    n = int(round(DURATION / DT))
    taus = g + amp * np.sin(2 * np.pi * (1 + 0.5 * k) * (np.arange(n)[:, None] * DT) + k)  # ZOH at DT
    return r, rd, q0, v0, taus


def simulate_ours(r, rd, q0, v0, taus, method):
    """Our closed chain: forward_dynamics with Baumgarte (1e4, 200), as the simulator."""
    D.setup_forward_dynamics(r, rd, D.ForwardDynamicsSettings(1e4, 200.0))
    m, q, v = r.model, q0.copy(), v0.copy()
    Q = [q]
    for tau_a in taus:
        tau = r.S.T @ tau_a
        f = lambda q_, v_: D.forward_dynamics(r, rd, q_, v_, tau)
        if method == "euler":
            v = v + DT * f(q, v)
            q = pin.integrate(m, q, v * DT)
        else:
            k1 = f(q, v)
            q2, v2 = pin.integrate(m, q, 0.5 * DT * v), v + 0.5 * DT * k1
            k2 = f(q2, v2)
            q3, v3 = pin.integrate(m, q, 0.5 * DT * v2), v + 0.5 * DT * k2
            k3 = f(q3, v3)
            q4, v4 = pin.integrate(m, q, DT * v3), v + DT * k3
            k4 = f(q4, v4)
            q = pin.integrate(m, q, DT / 6 * (v + 2 * v2 + 2 * v3 + v4))
            v = v + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        Q.append(q)
    return np.array(Q)


def simulate_mujoco(r, q0, v0, taus, substeps=1, **kw):
    """mj_step with the same torques (held over each DT); returns Pinocchio q at every DT and the
    largest equality violation seen."""
    m, d = mjcf.load_mujoco(r, timestep=DT / substeps, **kw)
    set_state(r, m, d, q0, v0)
    qpos, worst = [d.qpos.copy()], 0.0
    eq = None
    for tau in taus:
        d.ctrl[:] = tau
        mujoco.mj_step(m, d, substeps)
        qpos.append(d.qpos.copy())
        eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY if eq is None else eq
        worst = max(worst, np.abs(d.efc_pos[eq]).max())
    return np.array([mjcf.q_from_mujoco(r, p, m) for p in qpos]), worst


def differences(r, rd, QA, QB, stride=10):
    """max |qa_A - qa_B| and max |x_A - x_B| per task coordinate (every stride-th sample)."""
    dqa = np.abs(QA[:, r.idx_qa] - QB[:, r.idx_qa]).max()
    xa = np.array([K.task_pose(r, rd, q) for q in QA[::stride]])
    xb = np.array([K.task_pose(r, rd, q) for q in QB[::stride]])
    return dqa, np.abs(K.task_error(r, xa, xb)).max(axis=0)


# both with --slow (17 s each on the 2-core CI); MuJoCo's forward runs are matched in the default run on the
# 2F-85 and Cassie imports (tests/test_springs_underactuated.py), its mass matrix and bias forces here
@pytest.mark.parametrize("name", [pytest.param("veloce", marks=pytest.mark.slow),
                                  pytest.param("gough_stewart", marks=pytest.mark.slow)])
def test_forward_simulation_agrees_with_mujoco(name):  # (veloce: 45 s, with --slow)
    r, rd, q0, v0, taus = _case(name)
    ours_rk4 = simulate_ours(r, rd, q0, v0, taus, "rk4")
    assert np.ptp(ours_rk4[:, r.idx_qa], axis=0).max() > 0.05  # it moves

    mj_rk4, viol = simulate_mujoco(r, q0, v0, taus, integrator="RK4")
    dqa, dx = differences(r, rd, ours_rk4, mj_rk4)
    print(f"\n{name}: MuJoCo RK4 vs ours RK4: max |dqa| = {dqa:.2e}, max |dx| = {np.array2string(dx, precision=2)}, "
          f"max closure violation {viol:.1e} m")
    assert dqa < 2e-6 and dx.max() < 2e-6 and viol < 1e-7

    # softer closure: larger difference (the agreement is limited by the soft constraint)
    mj_soft, _ = simulate_mujoco(r, q0, v0, taus, integrator="RK4", solref=(0.01, 1.0))
    dqa_soft = differences(r, rd, ours_rk4, mj_soft)[0]
    print(f"{name}: with solref (0.01, 1): max |dqa| = {dqa_soft:.2e}")
    assert dqa_soft > 5 * dqa

    # first-order schemes: MuJoCo implicitfast (default) vs our semi-implicit Euler (the simulator's)
    ours_eu = simulate_ours(r, rd, q0, v0, taus, "euler")
    mj_if, _ = simulate_mujoco(r, q0, v0, taus)
    e_ours = differences(r, rd, ours_rk4, ours_eu)[0]
    e_mj = differences(r, rd, ours_rk4, mj_if)[0]
    dqa_if, dx_if = differences(r, rd, ours_eu, mj_if)
    mj_if4, _ = simulate_mujoco(r, q0, v0, taus, substeps=4)
    e_mj4 = differences(r, rd, ours_rk4, mj_if4)[0]
    print(f"{name}: MuJoCo implicitfast vs ours Euler: max |dqa| = {dqa_if:.2e}, max |dx| = "
          f"{np.array2string(dx_if, precision=2)}; against RK4: ours {e_ours:.2e}, MuJoCo {e_mj:.2e}, "
          f"MuJoCo at dt/4 {e_mj4:.2e}")
    assert dqa_if < 3 * e_ours and dx_if.max() < 3 * e_ours
    assert e_mj < 3 * e_ours and e_mj4 < 0.4 * e_mj


def test_mujoco_step_time():
    assert 0 < mjcf.mujoco_step_us("fourbar", repeat=5, steps=10) < 1e4


def _fourbar_with_closure(tmp_path, ctype, rpy="0 0 0", xyz2="0.8 0 0"):
    import re
    from parallel_dyn.registry import urdf_dir
    text = (urdf_dir() / "fourbar.urdf").read_text()
    text = re.sub(r"<loop_closure.*?</loop_closure>",
                  f'<loop_closure name="loop" type="{ctype}"><link1 link="coupler" xyz="1 0 0" rpy="{rpy}"/>'
                  f'<link2 link="rocker" xyz="{xyz2}" rpy="{rpy}"/></loop_closure>', text, flags=re.S)
    path = tmp_path / f"fourbar_{ctype}.urdf"
    path.write_text(text)
    return pd.load_urdf(path)


def test_weld_and_revolute_closures(tmp_path):
    """weld -> one <weld> (6 rows), revolute -> two <connect> on the axis; zero violation at closed
    configurations; the revolute four-bar simulates as ours (RK4, 0.2 s)."""
    r = _fourbar_with_closure(tmp_path, "weld", xyz2="0.2 0 0")
    m, d = mjcf.load_mujoco(r)
    assert m.neq == 1 and m.eq_type[0] == mujoco.mjtEq.mjEQ_WELD
    q = closure.solve_closure(r, r.create_data(), r.q_home, fixed_v=[])
    set_state(r, m, d, q)
    assert d.nefc == 6 and np.abs(d.efc_pos).max() < 1e-10

    r = _fourbar_with_closure(tmp_path, "revolute", rpy="-1.5707963267948966 0 0")
    m, d = mjcf.load_mujoco(r)
    assert m.neq == 2 and all(m.eq_type[k] == mujoco.mjtEq.mjEQ_CONNECT for k in range(2))
    rd = r.create_data()
    q0 = K.forward_kinematics(r, rd, [0.3])[1]
    set_state(r, m, d, q0)
    assert d.nefc == 6 and np.abs(d.efc_pos).max() < 1e-10
    v0 = K.velocity_map(r, rd, q0) @ [0.5]
    taus = np.full((2000, 1), 0.3)
    ours = simulate_ours(r, rd, q0, v0, taus, "rk4")
    mj, viol = simulate_mujoco(r, q0, v0, taus, integrator="RK4")
    assert np.ptp(ours[:, r.idx_qa]) > 0.05
    assert np.abs(ours[:, r.idx_qa] - mj[:, r.idx_qa]).max() < 2e-6 and viol < 1e-7


def test_quoteattr_is_saxutils():
    """The export's own attribute quoting (saxutils costs 20 ms at start-up) gives xml.sax.saxutils'."""
    for text in ["", "plain", "a<b>&c", "say \"hi\"", "it's", "both ' and \"", "tab\tnew\nline\rret", "&amp;"]:
        assert mjcf.quoteattr(text) == saxutils.quoteattr(text), text
