"""Importers of peer formats (parallel_dyn.importers) and what those robots need of the format: frames as
anchors, ball joints in the tree, unlimited joints, idle internal DOFs, assembly from far away, mass
warnings. The peer models are read from PARALLEL_DYN_PEER_MODELS (default /work/shared/peer-models),
never copied into the repository; the tests that need them skip, saying so, when the folder is absent."""
import os
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K
from parallel_dyn.importers.epr import import_epr
from parallel_dyn.physics_checks import PhysicsWarning
from parallel_dyn.robot import robot_from_text

PEER = Path(os.environ.get("PARALLEL_DYN_PEER_MODELS", "/work/shared/peer-models"))
EPR = PEER / "example-parallel-robots"
needs_peer = pytest.mark.skipif(not EPR.is_dir(), reason=f"peer models not found at {EPR} "
                                "(set PARALLEL_DYN_PEER_MODELS to the folder holding example-parallel-robots/)")
EPR_MODELS = sorted(p.name for p in EPR.iterdir() if (p / "robot.yaml").is_file()) if EPR.is_dir() else []
# Published as they are, these two do not make a rigid mechanism with their motors locked (see README)
NOT_YET = {"disney_like": "mobility 9 for 6 motors and 2 idle DOFs: one passive DOF moves the foot",
           "kangaroo_like": "loop 7 (a 6d weld) does not close from q = 0 or 30 restarts"}


def _load(text, source):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        return robot_from_text(text, source)


@pytest.fixture(scope="session")
def imported():
    """{name: Robot} of every example-parallel-robots model, imported once."""
    out = {}
    for n in EPR_MODELS:
        if n not in NOT_YET:
            r = import_epr(EPR / n / "robot.urdf", EPR / n / "robot.yaml")
            out[n] = _load(r.urdf_text, n)
    return out


@needs_peer
@pytest.mark.parametrize("name", EPR_MODELS)
def test_epr_model_loads_solves_and_simulates(imported, name):
    """Closure solve, FK o IK, FD(ID) = identity and a short simulation conserving energy, per model."""
    if name in NOT_YET:
        pytest.xfail(NOT_YET[name])
    r = imported[name]
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)  # <home> is assembled: the passive joints stay
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-10
    assert np.all(np.isinf(r.model.upperPositionLimit[r.idx_qa]))  # no lower/upper: unlimited
    # FK o IK: a task pose near home back to the same actuated positions
    qa = q[r.idx_qa] + 1e-3 * np.cos(np.arange(r.n_act))  # digit_like: its assembled home has cond_passive 2e3
    x, q1 = K.forward_kinematics(r, rd, qa)
    qa2, q2 = K.inverse_kinematics(r, rd, x, q_guess=q)
    np.testing.assert_allclose(qa2, qa, atol=1e-8)
    # FD(ID) = identity: random actuator efforts -> accelerations -> the same efforts
    rng = np.random.default_rng(1)
    G = K.velocity_map(r, rd, q1)
    v = G @ rng.normal(size=r.n_act)
    tau_a = rng.normal(size=r.n_act)
    a = D.forward_dynamics(r, rd, q1, v, D.actuator_torque_vector(r, tau_a))
    res = D.inverse_dynamics(r, rd, q1, v, a)
    np.testing.assert_allclose(res.tau_a, tau_a, atol=1e-6 * max(1.0, np.abs(tau_a).max()))
    np.testing.assert_allclose(res.a, a, atol=1e-6 * max(1.0, np.abs(a).max()))  # idle DOFs already effort-free
    # short passive simulation from rest: closed loops, energy kept (RK4)
    E0 = D.mechanical_energy(r, rd, q1, 0 * v)
    _, Q, V = D.simulate_passive(r, rd, q1, 0 * v, 0.02, 1e-3)
    E1 = D.mechanical_energy(r, rd, Q[-1], V[-1])
    assert np.linalg.norm(closure.residual(r, rd, Q[-1])) < 1e-6
    assert abs(E1 - E0) < 1e-4 * max(1.0, abs(E0), D.mechanical_energy(r, rd, Q[-1], 0 * V[-1]) - E0 + 1)


@needs_peer
def test_fivebar_dummy_spheres_warned_and_spin_idle():
    """The 654-tonne spheres at the five-bar's closure load with a warning naming them; welding the two
    spheres leaves one idle DOF (they spin about the closure joints' common axis), found and named, and
    the velocity map, the dynamics and mobility agree with it."""
    r = import_epr(EPR / "5bar_linkage" / "robot.urdf", EPR / "5bar_linkage" / "robot.yaml")
    with pytest.warns(PhysicsWarning, match=r"'sphere' 6\.545e\+05 kg, 'sphere_2'"):
        robot = robot_from_text(r.urdf_text, "fivebar")
    assert any("sphere" in n and "idle" in n for n in r.notes)
    idle = K.idle_dofs(robot)
    assert len(idle) == 1 and set(idle[0].bodies[:2]) == {"sphere", "sphere_2"}
    assert set(idle[0].joints) == {"closedloop1_A", "closedloop1_B"}
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    pin.forwardKinematics(robot.model, rd.data, q)
    jz = rd.data.oMi[robot.model.getJointId("closedloop1_A")].rotation[:, 2]  # the joint's axis (z) in world
    assert abs(abs(np.dot(jz, idle[0].axis)) - 1) < 1e-9
    assert K.mobility(robot, rd, q) == robot.n_act + 1
    _, Jc = closure.residual_and_jacobian(robot, rd, q)
    assert np.abs(Jc @ K.velocity_map(robot, rd, q, Jc)).max() < 1e-10


@needs_peer
def test_ball_joints_match_three_revolutes():
    """The same robot with its three-revolute balls merged into spherical joints and without: the same
    forward kinematics (two formulations of the same mechanism)."""
    import re
    text = import_epr(EPR / "talos_like" / "robot.urdf", EPR / "talos_like" / "robot.yaml").urdf_text
    text = re.sub(r'<joint name="ball_[^"]*" value="[^"]*"/>', "", text)  # both start at zero rotation
    ball = _load(text, "ball")
    rev = _load(re.sub(r"<spherical_joint [^>]*/>", "", text), "rev")
    assert len(ball.description.spherical_joints) == 2 and not rev.description.spherical_joints
    assert ball.nv == rev.nv and ball.nq == rev.nq + 2  # a quaternion (4) for three angles, twice
    rb, rr = ball.create_data(), rev.create_data()
    qa = ball.q_home[ball.idx_qa]
    np.testing.assert_allclose(K.forward_kinematics(ball, rb, qa)[0], K.forward_kinematics(rev, rr, qa)[0], atol=1e-9)


def test_assembly_from_far_away():
    """A four-bar whose q = 0 is far from closed: with the crank held at 0 the loop cannot close from
    there in one solve for every robot, but `closure.assemble` (every joint free) finds a closed
    configuration."""
    r = pd.load("fourbar")
    rd = r.create_data()
    q = closure.assemble(r, rd, np.zeros(r.nq) + 2.5)
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-10
