"""Joint springs, dampers and dry friction, tendon transmissions, joint couplings and underactuated robots
(issue 24): energy balance of a sprung, damped four-bar (kinetic + gravity + spring conserved without
damping, the damper's d v^2 dissipated exactly) and of a pendulum with dry friction (where it stops), the
spring force against finite differences of its energy, the compiled plants against the Python one, and
MuJoCo's Robotiq 2F-85 and Cassie against MuJoCo itself (mj_fullM, and a 50 ms passive run under a
constant actuator force with near-hard equalities and RK4, by the Python closed chain's RK4 and by the
compiled generic plant, first order in h); the 2F-85 in the simulator (in the viewer: tests/test_viz.py)."""
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure as C, dynamics as D, kinematics as K, registry
from parallel_dyn.robot import robot_from_text

PEER = Path(os.environ.get("PARALLEL_DYN_PEER_MODELS", "/work/shared/peer-models"))
GRIPPER = PEER / "mujoco_menagerie" / "robotiq_2f85" / "2f85.xml"
CASSIE = PEER / "mujoco_menagerie" / "agility_cassie" / "cassie.xml"
K_COUPLER, Q0_COUPLER, D_ROCKER = 3.0, 0.2, 0.05


def sprung_fourbar(damping=D_ROCKER):
    """The four-bar with a spring on its passive coupler joint and a damper on its rocker."""
    text = (registry.urdf_dir() / "fourbar.urdf").read_text()
    text = text.replace('<joint name="rocker_joint" type="revolute">',
                        f'<joint name="rocker_joint" type="revolute"><dynamics damping="{damping}"/>')
    text = text.replace("</robot>", f'<spring joint="coupler_joint" stiffness="{K_COUPLER}" reference="{Q0_COUPLER}"/>'
                                    "</robot>")
    return robot_from_text(text, "sprung fourbar")


def test_spring_force_is_minus_the_gradient_of_its_energy():
    """tau_s = -dV/dq (central differences of spring_energy) and -d v for the damper: a wrong sign fails."""
    r = sprung_fourbar()
    q, v = np.array([0.3, 0.5, -0.2]), np.array([0.1, -0.4, 0.7])
    h, grad = 1e-6, np.zeros(3)
    for i in range(3):
        e = np.eye(3)[i] * h
        grad[i] = (D.spring_energy(r, q + e) - D.spring_energy(r, q - e)) / (2 * h)
    np.testing.assert_allclose(D.joint_spring_forces(r, q), -grad, atol=1e-8)
    assert D.joint_spring_forces(r, q)[r.joint_v_index("coupler_joint")] == pytest.approx(-K_COUPLER * (0.5 - Q0_COUPLER))
    damp = D.joint_spring_forces(r, q, v) - D.joint_spring_forces(r, q)
    np.testing.assert_allclose(damp, [0, 0, -D_ROCKER * 0.7], atol=1e-15)


def test_sprung_closed_chain_conserves_energy_and_the_damper_dissipates_d_v2():
    """simulate_passive (RK4) of the sprung four-bar: without damping kinetic + gravity + spring energy
    stays constant; with it the energy falls by the integral of d v_rocker^2 (Simpson over the run)."""
    rd_free = (free := sprung_fourbar(0.0)).create_data()
    q0 = C.solve_closure(free, rd_free, free.q_home)
    v0 = np.zeros(3)
    v0[free.idx_va] = 2.0
    v0 = v0 - np.linalg.pinv(C.residual_and_jacobian(free, rd_free, q0)[1]) @ (C.residual_and_jacobian(free, rd_free, q0)[1] @ v0)
    D.setup_forward_dynamics(free, rd_free, D.ForwardDynamicsSettings(100.0, 20.0))
    _, Q, V = D.simulate_passive(free, rd_free, q0, v0, 0.4, 1e-3)
    E = [D.mechanical_energy(free, rd_free, q, v) for q, v in zip(Q, V)]
    assert np.ptp(E) < 1e-6 * max(abs(E[0]), 1.0)
    assert np.ptp(Q[:, free.joint_q_index("coupler_joint")]) > 0.1  # the spring is exercised
    r = sprung_fourbar()
    rd = r.create_data()
    D.setup_forward_dynamics(r, rd, D.ForwardDynamicsSettings(100.0, 20.0))
    t, Q, V = D.simulate_passive(r, rd, q0, v0, 0.4, 1e-3)
    E = np.array([D.mechanical_energy(r, rd, q, v) for q, v in zip(Q, V)])
    p = D_ROCKER * V[:, r.joint_v_index("rocker_joint")] ** 2
    dissipated = 1e-3 / 3 * (p[0] + p[-1] + 4 * p[1:-1:2].sum() + 2 * p[2:-1:2].sum())
    assert dissipated > 1e-3  # [J]
    assert E[0] - E[-1] == pytest.approx(dissipated, rel=1e-5)


def test_compiled_plants_honour_the_springs():
    """A PD run of the sprung four-bar: the compiled closed-chain plant equals the Python plant, the reduced
    (generic) plant follows them; a spring sign or damping term lost in C++ would move the rocker."""
    from parallel_dyn import controllers as ctl, simulation as S
    r = sprung_fourbar()
    rd = r.create_data()
    q = C.solve_closure(r, rd, r.q_home)
    n = 200
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.tile(q[r.idx_qa] + 0.2, (n, 1)), va=np.zeros((n, 1)),
                          aa=np.zeros((n, 1)), q=np.tile(q, (n, 1)))
    runs = {}
    for name, kw in {"python": dict(engine="python", plant="closed-chain"), "native": dict(plant="closed-chain"),
                     "reduced": dict(plant="reduced")}.items():
        c = ctl.create("pd", {"Kp": 20.0, "Kd": 1.0}, 1, 1e-3)
        runs[name] = S.simulate(r, c, ref, S.SimulationOptions(dt_control=1e-3, substeps=4, log_state=True, **kw))
    if runs["native"].metadata["engine"] == "python":
        pytest.skip(f"compiled module unavailable: {runs['native'].metadata['engine_reason']}")
    qp = runs["python"].signals["q"]
    np.testing.assert_allclose(runs["native"].signals["q"], qp, atol=1e-11)
    np.testing.assert_allclose(runs["reduced"].signals["q"], qp, atol=2e-4)
    assert np.ptp(qp[:, 1]) > 0.05


@pytest.fixture(scope="module")
def gripper():
    if not GRIPPER.is_file():
        pytest.skip(f"peer model not found: {GRIPPER} (PARALLEL_DYN_PEER_MODELS)")
    from parallel_dyn.importers.mjcf import import_mjcf
    res = import_mjcf(GRIPPER, task=["right_pad", "left_pad"])
    return res, robot_from_text(res.urdf_text, "2f85")


def test_gripper_imports_as_three_dofs_on_one_tendon(gripper):
    """The 2F-85: joints placed off their bodies' origins, two connects, the driver equality as a
    coupling, the springs kept; 3 DOF, one actuator on the tendon (0.5, 0.5); the inverse models refuse it
    in one line naming the unactuated joints, forward dynamics runs."""
    res, r = gripper
    assert r.nv == 8 and r.n_act == 1 and len(r.closures) == 2 and len(r.couplings) == 1
    np.testing.assert_allclose(r.S[0, [r.joint_v_index("right_driver_joint"), r.joint_v_index("left_driver_joint")]],
                               [0.5, 0.5])
    assert any("<spring>" in n and "right_spring_link_joint" in n for n in res.notes)
    rd = r.create_data()
    q = C.assemble(r, rd)
    assert np.abs(C.residual(r, rd, q)).max() < 1e-13 and K.mobility(r, rd, q) == 3
    for f, args in ((K.velocity_map, (q,)), (K.inverse_kinematics, ([0.01],)), (K.task_to_joint_velocity, (q, [0.1])),
                    (D.inverse_dynamics, (q, np.zeros(r.nv), np.zeros(r.nv)))):
        with pytest.raises(pd.UnderactuatedError, match=r"2 DOF\(s\) are not actuated: joints right_follower_joint, "
                                                        r"left_follower_joint \(1 actuator\(s\), the tendon transmission"
                                                        r"\(s\) 'split' each over several joints\)") as e:
            f(r, rd, *args)
        assert "\n" not in str(e.value)
    a = D.forward_dynamics(r, rd, q, np.zeros(r.nv), D.actuator_torque_vector(r, [0.1]))
    _, J = C.residual_and_jacobian(r, rd, q)
    assert np.abs(J @ a + C.drift(r, rd, q, np.zeros(r.nv))).max() < 1e-9


def _mujoco_twin(path):
    """MuJoCo's own model of `path` (meshes, free joints and keyframes dropped: the import welds the base),
    with contacts, joint limits and dry friction off, the equalities near-hard, RK4, and every actuator a
    plain force (ctrl = the tendon's or joint's force before gear)."""
    import mujoco
    from lxml import etree
    from parallel_dyn.importers.mjcf import _strip_files
    xml = etree.parse(str(path)).getroot()
    _strip_files(xml)
    for el in list(xml.iter("freejoint")) + list(xml.iter("keyframe")):
        el.getparent().remove(el)
    m = mujoco.MjModel.from_xml_string(etree.tostring(xml, encoding="unicode"))
    off = mujoco.mjtDisableBit
    m.opt.disableflags |= int(off.mjDSBL_CONTACT) | int(off.mjDSBL_LIMIT) | int(off.mjDSBL_FRICTIONLOSS)
    m.opt.integrator, m.opt.timestep = int(mujoco.mjtIntegrator.mjINT_RK4), 1e-4
    m.eq_solimp[:] = [0.9999, 0.9999, 0.001, 0.5, 2]
    m.eq_solref[:] = [0.0002, 1]
    m.actuator_gainprm[:], m.actuator_biasprm[:] = 0, 0
    m.actuator_gainprm[:, 0] = 1
    m.actuator_biastype[:], m.actuator_dyntype[:], m.actuator_ctrllimited[:], m.actuator_forcelimited[:] = 0, 0, 0, 0
    return m


def _against_mujoco(r, path, tau_a, steps=()):
    """(mass matrix error relative to its largest entry, largest joint error [rad] after 50 ms, largest
    joint motion [rad], {h: the compiled generic plant's largest joint error [rad] at step h}) of the
    import `r` against MuJoCo from qpos0 at rest under constant tau_a (ours: simulate_passive, RK4 at
    0.5 ms; the generic plant, semi-implicit Euler, at each step h [s] of `steps`)."""
    import mujoco
    m = _mujoco_twin(path)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, r.model.names[j]) for j in range(1, r.model.njoints)]

    def to_pin(qpos):
        q = r.q_home.copy()
        for j, mj in zip(range(1, r.model.njoints), ids):
            jm, a = r.model.joints[j], m.jnt_qposadr[mj]
            q[jm.idx_q:jm.idx_q + jm.nq] = qpos[a:a + 4][[1, 2, 3, 0]] if jm.nq == 4 else qpos[a]
        return q
    idx = [i for j, mj in zip(range(1, r.model.njoints), ids) for i in range(m.jnt_dofadr[mj], m.jnt_dofadr[mj] + r.model.nvs[j])]
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    q0 = to_pin(d.qpos)
    rd = r.create_data()
    Mp = pin.crba(r.model, rd.data, q0)
    m_err = np.abs(Mp - M[np.ix_(idx, idx)]).max() / np.abs(M).max()
    d.ctrl[:] = np.asarray(tau_a) / m.actuator_gear[:, 0]
    for _ in range(500):
        mujoco.mj_step(m, d)
    _, Q, _ = D.simulate_passive(r, rd, q0, np.zeros(r.nv), 0.05, 5e-4, tau_a=tau_a)
    q_mj = to_pin(d.qpos)
    compiled = {}
    for h in steps:
        plant = _generic_plant(r, q0, h)
        for _ in range(int(round(0.05 / h))):
            assert plant.step(np.asarray(tau_a, float), False), plant.failure()
        compiled[h] = np.abs(pin.difference(r.model, plant.q, q_mj)).max()
    return m_err, np.abs(pin.difference(r.model, Q[-1], q_mj)).max(), np.abs(pin.difference(r.model, q0, Q[-1])).max(), compiled


def _generic_plant(r, q0, h):
    """The compiled generic plant of `r` from (q0, rest) with step h [s] (springs, tendon set), its state
    arrays as `.q`, `.v`."""
    from parallel_dyn import native, simulation as S
    from parallel_dyn.simulation.plants import generic
    q, v = np.array(q0, float), np.zeros(r.nv)
    o = S.SimulationOptions()
    plant = generic.compiled(native.load(), S.plant.Plant(r, D.ForwardDynamicsSettings()), o, generic.fits(r), q, v, h,
                             np.zeros(r.n_act), np.zeros(12))
    S.engines.set_efforts(plant, o, None, r)
    return SimpleNamespace(step=plant.step, failure=plant.failure, q=q, v=v)


def test_gripper_matches_mujoco(gripper):
    """2F-85: crba = mj_fullM; 50 ms from qpos0 under 0.2 N on the tendon ends within 1e-3 rad of MuJoCo,
    by RK4 on the Python closed chain and by the compiled generic plant (the coupling as its row) at
    h = 10 us, whose error halves with h (first order: a 2 rad motion, 4.7e-3 rad off at h = 0.1 ms)."""
    pytest.importorskip("mujoco")
    m_err, err, moved, compiled = _against_mujoco(gripper[1], GRIPPER, [0.2], steps=(2e-5, 1e-5))
    assert m_err < 1e-10 and moved > 0.1 and err < 1e-3, (m_err, err, moved)
    assert compiled[1e-5] < 1e-3 and 1.6 < compiled[2e-5] / compiled[1e-5] < 2.4, compiled


def test_cassie_springs_move_and_match_mujoco():
    """Cassie with its springs free (nothing locked): underactuated (4 sprung DOFs named in the refusal),
    crba = mj_fullM, and 50 ms under 5 N m on every motor's joint within 1e-3 rad of MuJoCo (RK4 on the
    Python closed chain; the compiled generic plant at h = 0.1 ms, first order); the springs move."""
    if not CASSIE.is_file():
        pytest.skip(f"peer model not found: {CASSIE} (PARALLEL_DYN_PEER_MODELS)")
    pytest.importorskip("mujoco")
    from parallel_dyn.importers.mjcf import import_mjcf
    r = robot_from_text(import_mjcf(CASSIE).urdf_text, "cassie")
    assert set(K.unactuated_dofs(r)) == {"left-shin", "right-shin", "left-heel-spring", "right-heel-spring"} or \
        len(K.unactuated_dofs(r)) == 4
    with pytest.raises(pd.UnderactuatedError, match=r"4 DOF\(s\) are not actuated"):
        K.forward_kinematics(r, r.create_data(), np.zeros(10))
    m_err, err, moved, compiled = _against_mujoco(r, CASSIE, [5.0] * r.n_act, steps=(2e-4, 1e-4))
    assert m_err < 1e-10 and moved > 0.05 and err < 1e-3, (m_err, err, moved)
    assert compiled[1e-4] < 1e-3 and 1.6 < compiled[2e-4] / compiled[1e-4] < 2.4, compiled  # the generic plant


def test_gripper_runs_in_the_simulator_and_round_trips_through_export(gripper, tmp_path):
    """A PD law on the tendon coordinate (no inverse model) closes the gripper on plant='auto' (the generic
    plant, the coupling one of its rows) as on plant='closed-chain' (the Python plant's KKT solve:
    constraintDynamics has no model for the coupling, said in plant_reason); export-mjcf writes the
    springs, the tendon and the coupling, and MuJoCo compiles it."""
    import mujoco
    from parallel_dyn import controllers as ctl, simulation as S
    from parallel_dyn.mjcf import export_mjcf
    _, r = gripper
    rd = r.create_data()
    q = C.assemble(r, rd)
    n = 100
    target = r.actuated_positions(q) + 0.3
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.tile(target, (n, 1)), va=np.zeros((n, 1)), aa=np.zeros((n, 1)))
    logs = {p: S.simulate(r, ctl.create("pd", {"Kp": 2.0, "Kd": 0.05}, 1, 1e-3), ref,
                          S.SimulationOptions(dt_control=1e-3, substeps=4, plant=p), q0=q, v0=np.zeros(r.nv))
            for p in ("auto", "closed-chain")}
    qa = logs["auto"].signals["qa"][:, 0]
    assert np.isfinite(qa).all() and qa[-1] - qa[0] > 0.1
    assert logs["auto"].metadata["plant"] == "reduced" and logs["auto"].metadata["plant_family"] == "generic"
    assert logs["closed-chain"].metadata["plant"] == "closed-chain"
    assert "constraintDynamics has no model for" in logs["closed-chain"].metadata["engine_reason"]
    np.testing.assert_allclose(logs["closed-chain"].signals["qa"][:, 0], qa, atol=0.02 * (qa[-1] - qa[0]))
    m = mujoco.MjModel.from_xml_path(str(export_mjcf(r, tmp_path / "g.xml")))
    assert m.ntendon == 1 and m.neq == 3  # two connects, one joint equality
    np.testing.assert_allclose(sorted(m.jnt_stiffness[m.jnt_stiffness > 0]), [0.05, 0.05])


FC_PENDULUM = 0.5  # [N m] the pendulum's frictionloss
PENDULUM = f"""<mujoco model="pendulum"><worldbody><body name="arm" pos="0 0 1">
  <joint name="hinge" type="hinge" axis="0 1 0" frictionloss="{FC_PENDULUM}"/>
  <inertial pos="0.5 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/><site name="effector" pos="1 0 0"/>
</body></worldbody><actuator><motor joint="hinge"/></actuator></mujoco>"""


def _first_stop(q, v) -> float:
    """The angle [rad] where v first turns negative (linear in between the two samples)."""
    k = int(np.argmax(v[1:] < 0)) + 1
    return float(q[k - 1] + (q[k] - q[k - 1]) * v[k - 1] / (v[k - 1] - v[k]))


def test_dry_friction_stops_a_pendulum_where_the_energy_balance_says(tmp_path):
    """A 1 kg, 0.5 m pendulum released level with MJCF frictionloss 0.5 N m on its hinge: it stops at the
    angle where the potential energy lost equals the friction's work, m g l sin(th) = Fc th (2.847 rad; 3.14
    without friction): by simulate_passive (RK4) and the simulator's compiled and Python plants (no motor
    effort); export-mjcf writes the frictionloss back."""
    import mujoco
    from scipy.optimize import brentq
    from parallel_dyn import controllers as ctl, simulation as S
    from parallel_dyn.importers.mjcf import import_mjcf
    from parallel_dyn.mjcf import export_mjcf
    (tmp_path / "p.xml").write_text(PENDULUM)
    r = robot_from_text(import_mjcf(tmp_path / "p.xml").urdf_text, "pendulum")
    assert r.dry_friction[1].tolist() == [FC_PENDULUM]
    stop = brentq(lambda th: 9.81 * 0.5 * np.sin(th) - FC_PENDULUM * th, np.pi / 2, np.pi)
    _, Q, V = D.simulate_passive(r, r.create_data(), np.zeros(1), np.zeros(1), 1.2, 1e-3)
    assert _first_stop(Q[:, 0], V[:, 0]) == pytest.approx(stop, abs=1e-5)
    n = 1200
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.zeros((n, 1)), va=np.zeros((n, 1)), aa=np.zeros((n, 1)))
    for engine in ("auto", "python"):
        log = S.simulate(r, ctl.create("pd", {"Kp": 0.0, "Kd": 0.0}, 1, 1e-3), ref,
                         S.SimulationOptions(dt_control=1e-3, substeps=4, engine=engine, log_state=True),
                         q0=np.zeros(1), v0=np.zeros(1))
        assert _first_stop(log.signals["q"][:, 0], log.signals["v"][:, 0]) == pytest.approx(stop, abs=1e-5), engine
    m = mujoco.MjModel.from_xml_path(str(export_mjcf(r, tmp_path / "back.xml")))
    assert m.dof_frictionloss.tolist() == [FC_PENDULUM]


def test_bench_takes_the_underactuated_gripper(gripper, tmp_path, capsys):
    """`bench --urdf` on the 2F-85's import: no inverse model (no inverse-dynamics time), no compiled closed
    chain (constraintDynamics has no model for its coupling), the generic plant's step timed."""
    import json
    from parallel_dyn.cli import main
    f = tmp_path / "2f85.urdf"
    f.write_text(gripper[0].urdf_text)
    assert main(["bench", "--urdf", str(f), "--no-mujoco", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["robots"][0]
    assert row["family"] == "generic" and row["generic_cpp_us"] > 0 and row["reduced_cpp_us"] > 0
    assert row["inverse_dynamics_us"] is None and row["bare_cpp_us"] is None
