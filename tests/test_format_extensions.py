"""The description format's issue-13 elements on the shipped four-bar (no peer model needed): closures
on joint and named frames, several task frames, joints without limits, mechanicalReduction."""
import re

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, kinematics as K, registry
from parallel_dyn.robot import robot_from_text

FOURBAR = (registry.urdf_dir() / "fourbar.urdf").read_text()


def _edit(pattern, repl, text=FOURBAR):
    new = re.sub(pattern, repl, text, count=1, flags=re.S)
    assert new != text, pattern
    return new


def test_closure_on_named_and_joint_frames_is_the_same_closure():
    """link1 on a <frame> at the coupler's tip, link2 on the rocker joint's frame: the same residual as
    the link-anchored original at any q (the joint frame of a URDF joint is its child link's frame)."""
    text = _edit(r'<link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>', '<link1 frame="tip"/>')
    text = _edit(r'<link2 link="rocker"', '<link2 frame="rocker_joint"', text)
    text = _edit(r"<home>", '<frame name="tip" link="coupler" xyz="1.0 0 0"/><home>', text)
    r0, r1 = pd.load("fourbar"), robot_from_text(text, "frames")
    d0, d1 = r0.create_data(), r1.create_data()
    for q in np.random.default_rng(0).uniform(-1, 1, (5, r0.nq)):
        np.testing.assert_allclose(closure.residual(r1, d1, q), closure.residual(r0, d0, q), atol=1e-15)
    assert r1.model.frames[r1.model.getFrameId("tip")].type == pin.FrameType.OP_FRAME


def test_several_task_frames():
    """Two <task>s (the coupler's tip x z, the rocker's angle): names prefixed, x read from each frame,
    J_x and its drift equal to finite differences of x(q) along a closed motion."""
    text = _edit(r'<task coordinates="" link="rocker">.*?</task>',
                 '<task name="tip" frame="tip" coordinates="x z"/><task link="rocker" coordinates="">'
                 '<joint_coordinate joint="rocker_joint" name="phi" scale="1"/></task>'
                 '<frame name="tip" link="coupler" xyz="1.0 0 0"/>')
    r = robot_from_text(text, "two tasks")
    assert r.task_names == ("tip.x", "tip.z", "phi") and len(r.tasks) == 2
    rd = r.create_data()
    q = closure.solve_closure(r, rd, r.q_home)
    pin.framesForwardKinematics(r.model, rd.data, q)
    tip = rd.data.oMf[r.model.getFrameId("tip")].translation
    np.testing.assert_allclose(K.task_pose(r, rd, q), [tip[0], tip[2], q[r.joint_q_index("rocker_joint")]], atol=1e-15)
    v = K.velocity_map(r, rd, q) @ [1.3]
    a = K.complete_acceleration(r, rd, q, v, [0.4])
    h = 1e-5
    x = [K.task_pose(r, rd, pin.integrate(r.model, q, s * h * v + 0.5 * (s * h) ** 2 * a)) for s in (-1, 0, 1)]
    np.testing.assert_allclose(K.task_jacobian(r, rd, q) @ v, (x[2] - x[0]) / (2 * h), atol=1e-8)
    xdd = K.task_jacobian(r, rd, q) @ a + K.task_drift(r, rd, q, v)
    np.testing.assert_allclose(xdd, (x[2] - 2 * x[1] + x[0]) / h ** 2, atol=1e-4)


def test_joint_without_limits_is_unlimited():
    """lower/upper absent: unbounded (Pinocchio's parser reads [0, 0]); IK beyond the old [0, 0] is fine."""
    text = _edit(r'(<joint name="rocker_joint".*?<limit effort="0.0") lower="[^"]*" upper="[^"]*"', r"\1")
    r = robot_from_text(text, "unlimited")
    iq = r.joint_q_index("rocker_joint")
    assert r.model.lowerPositionLimit[iq] == -np.inf and r.model.upperPositionLimit[iq] == np.inf
    rd = r.create_data()
    phi = K.forward_kinematics(r, rd, r.q_home[r.idx_qa])[0][0] + 0.05  # about 1.63 rad, outside [0, 0]
    qa, q = K.inverse_kinematics(r, rd, [phi])
    assert q[iq] == pytest.approx(phi) and phi > 1
    with pytest.raises(pd.DescriptionError, match="inverted"):  # a one-sided limit still checks the other
        robot_from_text(_edit(r'(<joint name="crank_joint".*?<limit [^>]*lower=")[^"]*', r"\g<1>7"), "bad")


def test_mechanical_reduction_in_position_and_effort(tmp_path):
    """mechanicalReduction 25: the encoder counts on the motor shaft (a joint resolution 25 times finer),
    motor efforts are tau_a / 25, and the MJCF export's motor has gear 25: MuJoCo then applies tau_a at the
    joint for ctrl = motor_efforts(tau_a)."""
    mujoco = pytest.importorskip("mujoco")
    from parallel_dyn import simulation as S
    from parallel_dyn.mjcf import to_mjcf
    from parallel_dyn.simulation.sensors import Encoders
    r = robot_from_text(_edit(r"<mechanicalReduction>1<", "<mechanicalReduction>25<"), "geared")
    assert r.reduction.tolist() == [25.0]
    enc = Encoders(S.Sensors(counts_per_rev=1000), r, r.model, 1e-3, np.random.default_rng(0))
    assert enc.resolution[0] == pytest.approx(2 * np.pi / 25000)
    np.testing.assert_allclose(r.motor_positions([0.1]), [2.5])
    m = mujoco.MjModel.from_xml_string(to_mjcf(r))
    assert m.actuator_gear[0][0] == 25.0
    d = mujoco.MjData(m)
    d.ctrl[:] = r.motor_efforts([3.0])
    mujoco.mj_forward(m, d)
    assert d.qfrc_actuator[m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "crank_joint")]] == pytest.approx(3.0)
