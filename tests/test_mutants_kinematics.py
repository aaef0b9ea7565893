"""parallel_dyn.kinematics against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: the four-bar's closed forms (the rocker angle of a crank angle on the home
assembly mode, as the intersection of two circles; its derivatives by finite differences of that closed
form; the dead point where crank and coupler align, type I, and the type-II configuration of a long base,
where coupler and rocker align); a three-revolute wrist whose joints compose as Rz Ry Rx, so that its
roll-pitch-yaw are its joint angles; a planar two-link arm's reach and closed-form Jacobian; the Delta's
legs' reach with a level platform; Pinocchio's placements and numpy's pseudo-inverse; task Jacobians,
drifts and the closure Jacobian by finite differences; hand-built Jacobians at the rank tolerances; the
idle spin of a disk on its own axis (no momentum along it); the words of every message. Robots: the
four-bar and variants of it (a long base, a loop that cannot close, idle disks, a sprung and a damped
disk, no loop, no actuator), the wrist, a planar arm (with tendons), free-floating plates, the Delta.
Equivalent mutants: tools/equivalent_mutants.md."""
import re
import warnings

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg  # noqa: F401  kinematics imports these on first use (0.8 s): once here, not in every
import scipy.sparse.csgraph  # noqa: F401  process mutmut forks from the one that imported this file

import parallel_dyn as pd
from parallel_dyn import closure, kinematics as K
from parallel_dyn.errors import (ClosureError, InputError, SingularityError, UnderactuatedError,
                                 UnreachablePoseError)
from parallel_dyn.robot import robot_from_text

from conftest import fd_closure_jacobian, fourbar_variant

CRANK, COUPLER, ROCKER, GROUND = 0.3, 1.0, 0.8, 1.0  # models/fourbar/params.yaml [m]
LOOP = ('<loop_closure name="loop" type="spherical">\n    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>\n'
        '    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>\n  </loop_closure>')
ROCKER_ORIGIN = '<origin rpy="0 0 0" xyz="1.0 0 0"/>\n    <axis xyz="0 1 0"/>\n    <limit effort="0.0"'
DISK = ('<link name="disk"><inertial><origin xyz="0.1 0.02 0.03"/><mass value="0.3"/><inertia ixx="0.002" iyy="0.003" '
        'izz="0.004" ixy="0.0001" ixz="0" iyz="0"/></inertial></link><joint name="spin" type="revolute"><parent '
        'link="rocker"/><child link="disk"/><origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>'
        '<limit effort="0" velocity="10" lower="-3" upper="3"/></joint>')
LIM = '<limit effort="1" velocity="1" lower="-3" upper="3"/>'
INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>'
L1, TIP = 0.3, (0.25, 0.05)  # the planar arm: second joint 0.3 along x, the tip (x, z) on the second link


def _transmission(j):
    return (f'<transmission name="t{j}"><type>transmission_interface/SimpleTransmission</type><joint name="{j}">'
            '<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>'
            f'<actuator name="m{j}"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>')


def _links(*names):
    return "".join(f'<link name="{n}">{INERTIAL}</link>' for n in names)


def _joint(name, parent, child, axis, xyz="0 0 0"):
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{LIM}</joint>')


def _planar_arm(name="arm", transmissions=("j1", "j2"), extra=""):
    """Two revolutes about y (the second 0.3 along x), the task the tip's x and z."""
    return robot_from_text(
        f'<robot name="{name}">' + _links("base", "a", "b") + _joint("j1", "base", "a", "0 1 0")
        + _joint("j2", "a", "b", "0 1 0", f"{L1} 0 0") + '<link name="tip"/><joint name="tool" type="fixed"><parent '
        f'link="b"/><child link="tip"/><origin xyz="{TIP[0]} 0 {TIP[1]}"/></joint><task coordinates="x z" link="tip"/>'
        + "".join(_transmission(j) for j in transmissions) + extra + '</robot>', name)


# The wrist: yaw about z, pitch about y, roll about x, with translations only between them: the tip's
# rotation is Rz(q0) Ry(q1) Rx(q2), its roll-pitch-yaw (q2, q1, q0). Its tasks read the coordinates in
# a mixed order on the tip, two more on link b, the third joint as a coordinate of scale 2.5, and an
# angle alone (no position) on link a.
WRIST = ('<robot name="wrist">' + _links("base", "a", "b", "c") + _joint("yaw_j", "base", "a", "0 0 1")
         + _joint("pitch_j", "a", "b", "0 1 0", "0.3 0 0") + _joint("roll_j", "b", "c", "1 0 0", "0.2 0 0.1")
         + '<link name="tip"/><joint name="tool" type="fixed"><parent link="c"/><child link="tip"/>'
           '<origin xyz="0.1 0.05 0"/></joint>'
         + '<task coordinates="yaw z x pitch" link="tip"/><task coordinates="roll y" link="b">'
           '<joint_coordinate joint="roll_j" name="s" scale="2.5"/></task><task name="a" coordinates="pitch" link="a"/>'
         + "".join(_transmission(j) for j in ("yaw_j", "pitch_j", "roll_j")) + '</robot>')


# a second idle spin after the disk's: a flag of 0.5 kg
FLAG = ('<link name="flag"><inertial><mass value="0.5"/><inertia ixx="1e-9" iyy="1e-9" izz="1e-9" ixy="0" ixz="0" '
        'iyz="0"/></inertial></link><joint name="flap" type="revolute"><parent link="disk"/><child link="flag"/>'
        '<origin xyz="0.05 0 0"/><axis xyz="1 0 0"/><limit effort="0" velocity="10" lower="-3" upper="3"/></joint>')
TENDON = ('<tendon_transmission name="tt"><joint name="j1" coefficient="1"/><joint name="j2" coefficient="0.5"/>'
          '</tendon_transmission>')


LONG = (ROCKER_ORIGIN, ROCKER_ORIGIN.replace("1.0 0 0", "1.6 0 0"))  # the rocker's pivot 1.6 from the crank's
BUILD = {  # each robot built on first use (a mutant's tests build only theirs)
    "fourbar": lambda b: b, "delta": lambda b: pd.load("delta"), "wrist": lambda b: robot_from_text(WRIST, "wrist"),
    "arm": lambda b: _planar_arm(),
    "long": lambda b: fourbar_variant("long", LONG),
    "short": lambda b: fourbar_variant("short", (LOOP, '<loop_closure name="loop" type="spherical"><link1 '
                                                          'link="coupler" xyz="0.2 0 0"/><link2 link="rocker" '
                                                          'xyz="0.1 0 0"/></loop_closure>')),
    "idle": lambda b: fourbar_variant("idle", ("</robot>", DISK + "</robot>")),
    "sprung_disk": lambda b: fourbar_variant("sprung_disk", ("</robot>", DISK + '<spring joint="spin" '
                                                                                   'stiffness="0.5" reference="0"/></robot>')),
    "damped_disk": lambda b: fourbar_variant("damped_disk", ("</robot>", DISK.replace(
        "</joint>", '<dynamics damping="0.1"/></joint>') + "</robot>")),
    "light": lambda b: fourbar_variant("light", ("</robot>", DISK + FLAG.replace('value="0.5"', 'value="1e-6"')
                                                    + "</robot>")),
    "open": lambda b: fourbar_variant("open", (LOOP, "")),
    "long_idle": lambda b: fourbar_variant("long_idle", LONG, ("</robot>", DISK + "</robot>")),
    "twin": lambda b: fourbar_variant("twin", ("</robot>", DISK + FLAG + "</robot>")),
    "idle_unactuated": lambda b: fourbar_variant("idle_unactuated", ("</robot>", DISK + "</robot>"),
                                                 (re.search(r"<transmission.*?</transmission>", b.urdf_text, re.S)[0], "")),
    "tendon": lambda b: _planar_arm("tendon", (), TENDON),
    "tendon_and_motor": lambda b: _planar_arm("tendon_and_motor", ("j2",), TENDON),
}


class _Robots(dict):
    def __missing__(self, name):
        self[name] = BUILD[name](self["fourbar"] if name != "fourbar" else pd.load("fourbar"))
        return self[name]


@pytest.fixture(scope="module")
def robots():
    return _Robots()


# --- the four-bar's closed forms --------------------------------------------------------------------------

def _ry(a, v):
    """R_y(a) v (the four-bar's joint axes are y)."""
    return np.array([np.cos(a) * v[0] + np.sin(a) * v[2], v[1], -np.sin(a) * v[0] + np.cos(a) * v[2]])


def _angle(u):
    """The angle a about y with R_y(a) x along u (u in the xz plane)."""
    return np.arctan2(-u[2], u[0])


def _fourbar_q(theta, ground=GROUND, side=-1):
    """The closed configuration (crank, coupler, rocker) at crank angle theta on the assembly mode `side`
    (+1 / -1: the side of the line crank tip -> rocker pivot where the coupler-rocker joint lies; default
    the home configuration's, as checked below)."""
    A, D = _ry(theta, [CRANK, 0, 0]), np.array([ground, 0.0, 0.0])
    d = np.linalg.norm(D - A)
    a = (COUPLER ** 2 - ROCKER ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(max(COUPLER ** 2 - a ** 2, 0.0))  # 0 where coupler and rocker align
    u = (D - A) / d
    P = A + a * u + side * h * np.array([-u[2], 0.0, u[0]])
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    return np.array([theta, wrap(_angle(P - A) - theta), wrap(_angle(P - D))])


def _phi(theta, ground=GROUND):
    return _fourbar_q(theta, ground)[2]


def _assert_q(q, ref, atol):
    """q == ref to atol, revolute angles compared modulo 2 pi."""
    np.testing.assert_allclose((np.asarray(q) - ref + np.pi) % (2 * np.pi) - np.pi, 0.0, atol=atol)


def _dphi(theta, h=1e-6):
    return (_phi(theta + h) - _phi(theta - h)) / (2 * h)


# the dead point (type I): crank and coupler aligned, the coupler's end 1.3 from the crank pivot and 0.8
# from the rocker's: cos(theta) = (1.3^2 + 1 - 0.8^2) / (2 1.3), on the home mode at theta > 0
DEAD = np.arccos(((CRANK + COUPLER) ** 2 + GROUND ** 2 - ROCKER ** 2) / (2 * (CRANK + COUPLER) * GROUND))


def test_the_closed_form_is_the_home_configuration(robots):
    r = robots["fourbar"]
    np.testing.assert_allclose(r.q_home, _fourbar_q(r.q_home[0]), atol=1e-12)
    assert abs(_fourbar_q(DEAD)[1]) < 1e-7  # coupler along the crank at the dead point
    assert abs(_dphi(DEAD)) < 1e-6


# --- task coordinates --------------------------------------------------------------------------------

def _rpy(R):
    """roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll) (|pitch| < 90 deg)."""
    return np.array([np.arctan2(R[2, 1], R[2, 2]), -np.arcsin(R[2, 0]), np.arctan2(R[1, 0], R[0, 0])])


def _wrist_x(r, q):
    """The wrist's task coordinates from Pinocchio's placements of its three frames."""
    d = r.model.createData()
    pin.forwardKinematics(r.model, d, q)
    pin.updateFramePlacements(r.model, d)
    tip = d.oMf[r.model.getFrameId("tip", pin.FrameType.BODY)]
    b = d.oMf[r.model.getFrameId("b", pin.FrameType.BODY)]
    rt, rb = _rpy(tip.rotation), _rpy(b.rotation)
    ra = _rpy(d.oMf[r.model.getFrameId("a", pin.FrameType.BODY)].rotation)
    return np.array([rt[2], tip.translation[2], tip.translation[0], rt[1], rb[0], b.translation[1], 2.5 * q[2], ra[1]])


WRIST_Q = np.array([0.4, -0.7, 1.1])


def test_task_pose_reads_each_frames_coordinates_in_their_order(robots):
    r = robots["wrist"]
    assert r.task_names == ("yaw", "z", "x", "pitch", "roll", "y", "s", "a.pitch")
    rd = r.create_data()
    x = K.task_pose(r, rd, WRIST_Q)
    np.testing.assert_allclose(x, _wrist_x(r, WRIST_Q), atol=1e-15)
    np.testing.assert_allclose(x[[4, 3, 0, 7]], [0.0, -0.7, 0.4, 0.0], atol=1e-15)  # link b: Rz(q0) Ry(q1), no roll; a: no pitch
    np.testing.assert_allclose(_rpy(rd.data.oMf[r.task_frame_id].rotation), WRIST_Q[::-1], atol=1e-15)  # updated
    for bad, msg in ((WRIST_Q[:2], r"^q: expected a vector of length 3, got shape \(2,\)$"),
                     ([0, np.nan, 0], r"^q: non-finite value\(s\) at index \[1\]: \[nan\]$")):
        with pytest.raises(InputError, match=msg):
            K.task_pose(r, rd, bad)
    with pytest.raises(InputError, match="rd must be a RobotData"):
        K.task_pose(r, None, WRIST_Q)
    f = robots["fourbar"]  # a joint coordinate only
    np.testing.assert_array_equal(K.task_pose(f, f.create_data(), [0.1, 0.2, 0.3]), [0.3])


def test_the_task_reader_is_built_once_and_reads_a_recorded_pose(robots):
    r = robots["wrist"]
    reader = K.task_reader(r)
    assert K.task_reader(r) is reader and r.__dict__["_task_reader"] is reader
    assert reader.frame_id == r.task_frame_id and reader.n == 8
    rd = r.create_data()
    pin.forwardKinematics(r.model, rd.data, WRIST_Q)
    out = np.full(8, 9.0)
    assert reader(r.model, rd.data, WRIST_Q, out) is out
    np.testing.assert_allclose(out, _wrist_x(r, WRIST_Q), atol=1e-15)
    np.testing.assert_allclose(reader(r.model, rd.data, WRIST_Q), out, atol=0)
    # the first frame's pose as 12 numbers (translation, rotation row-major): its four coordinates only
    M = rd.data.oMf[r.task_frame_id]
    out = np.full(8, 9.0)
    assert reader.from_pose(np.concatenate([M.translation, M.rotation.ravel()]), out) is out
    np.testing.assert_allclose(out, np.r_[_wrist_x(r, WRIST_Q)[:4], 9, 9, 9, 9], atol=1e-15)
    out = np.zeros(8)
    assert reader.from_joints(np.array([1.0, 2.0, 3.0]), out) is out
    np.testing.assert_array_equal(out, [0, 0, 0, 0, 0, 0, 7.5, 0])
    f = K.task_reader(robots["arm"])  # no joint coordinate, no angle
    out = np.zeros(2)
    assert f.from_joints(np.array([1.0, 2.0]), out) is out and not out.any()
    np.testing.assert_array_equal(f.from_pose(np.r_[1.0, 2.0, 3.0, np.eye(3).ravel()], out), [1.0, 3.0])


def _fd_task_jacobian(r, q, h=1e-6):
    rd = r.create_data()
    e = np.eye(r.nv)
    return np.column_stack([K.task_error(r, K.task_pose(r, rd, pin.integrate(r.model, q, h * e[i])),
                                         K.task_pose(r, rd, pin.integrate(r.model, q, -h * e[i]))) / (2 * h)
                            for i in range(r.nv)])


@pytest.mark.parametrize("name", ["wrist", "arm", "fourbar"])
def test_task_jacobian_and_drift_are_derivatives_of_the_task_pose(robots, name):
    r = robots[name]
    rd = r.create_data()
    q = WRIST_Q if name == "wrist" else r.q_home + 0.1
    v = np.array([0.3, -0.8, 1.3])[:r.nv]
    J = K.task_jacobian(r, rd, q)
    assert J.shape == (r.n_task, r.nv)
    np.testing.assert_allclose(J, _fd_task_jacobian(r, q), atol=1e-8)
    pin.computeJointJacobians(r.model, rd.data, q)
    np.testing.assert_array_equal(K.task_jacobian(r, rd, [9.0] * r.nq, kinematics_done=True), J)
    h = 1e-6
    Jdot_v = (K.task_jacobian(r, rd, pin.integrate(r.model, q, h * v))
              - K.task_jacobian(r, rd, pin.integrate(r.model, q, -h * v))) @ v / (2 * h)
    np.testing.assert_allclose(K.task_drift(r, rd, q, v), Jdot_v, atol=1e-7)
    with pytest.raises(InputError, match=r"^v: expected a vector of length \d, got shape \(4,\)$"):
        K.task_drift(r, rd, q, np.zeros(4))
    with pytest.raises(InputError, match=r"^q: expected a vector of length \d, got shape \(4,\)$"):
        K.task_drift(r, rd, np.zeros(4), v)
    with pytest.raises(InputError, match=r"^q: expected a vector"):
        K.task_jacobian(r, rd, np.zeros(4))


def test_the_wrist_jacobians_angular_rows_are_the_joint_rates(robots):
    """rpy = (q2, q1, q0): d(rpy)/dt = the joint rates, exactly, and no drift on those rows."""
    r = robots["wrist"]
    rd = r.create_data()
    J = K.task_jacobian(r, rd, WRIST_Q)
    np.testing.assert_allclose(J[[0, 3]], [[1, 0, 0], [0, 1, 0]], atol=1e-14)
    np.testing.assert_allclose(J[4], [0, 0, 0], atol=1e-14)  # link b does not roll
    np.testing.assert_array_equal(J[6], [0, 0, 2.5])
    np.testing.assert_allclose(J[7], [0, 0, 0], atol=1e-14)
    drift = K.task_drift(r, rd, WRIST_Q, [0.3, -0.8, 1.3])
    np.testing.assert_allclose(drift[[0, 3, 4, 6, 7]], 0.0, atol=1e-13)


def test_the_roll_pitch_yaw_rates_are_refused_at_pitch_90_degrees(robots):
    r = robots["wrist"]
    rd = r.create_data()
    q = np.array([0.4, np.pi / 2 - 2e-6, 1.1])  # cos(pitch) = 2e-6: still inverted
    assert np.isfinite(K.task_jacobian(r, rd, q)).all()
    for pitch, shown in ((np.pi / 2 - 5e-7, "90.0000"), (-np.pi / 2, "-90.0000")):
        q = np.array([0.4, pitch, 1.1])
        msg = f"^roll-pitch-yaw representation singular at pitch = {shown} deg$"
        with pytest.raises(SingularityError, match=msg):
            K.task_jacobian(r, rd, q)
        with pytest.raises(SingularityError, match=msg):
            K.task_drift(r, rd, q, np.zeros(3))


def test_task_error_wraps_the_angles_only(robots):
    r = robots["wrist"]
    x = np.array([0.5, 7.0, -7.0, 0.0, 3 * np.pi / 2, 7.0, 7.0, 4.0])
    e = K.task_error(r, x, np.zeros(8))
    np.testing.assert_allclose(e, [0.5, 7.0, -7.0, 0.0, -np.pi / 2, 7.0, 7.0, 4.0 - 2 * np.pi], atol=1e-15)
    assert K.task_error(r, np.r_[np.pi, np.zeros(7)], np.zeros(8))[0] == -np.pi  # [-pi, pi)
    assert K.task_error(r, np.r_[-np.pi, np.zeros(7)], np.zeros(8))[0] == -np.pi
    X = np.array([x, -x])
    np.testing.assert_allclose(K.task_error(r, X, [0.0] * 8),
                               [e, [-0.5, -7.0, 7.0, 0.0, np.pi / 2, -7.0, -7.0, 2 * np.pi - 4.0]], atol=1e-15)
    assert K.task_error(r, [1, 2, 3, 4, 5, 6, 7, 8], [0, 0, 0, 0, 0, 0, 0, 0]).dtype == float


# --- forward / inverse kinematics --------------------------------------------------------------------

def test_fk_follows_the_crank_on_the_home_assembly_mode(robots):
    """From a new RobotData (home), crank angles near and far: the closed form's configuration; a far
    one is reached by continuation (a direct Newton solve from home lands on the other mode)."""
    r = robots["fourbar"]
    assert K.FK_STEP == 0.1 and K.MAX_FK_STEPS == 1000
    for theta in (0.35, 0.3 + K.FK_STEP, 1.1, 2.6, -2.0):
        rd = r.create_data()
        x, q = K.forward_kinematics(r, rd, [theta])
        _assert_q(q, _fourbar_q(theta), 1e-10)
        _assert_q(x, [_phi(theta)], 1e-10)
        np.testing.assert_array_equal(rd.q_warm, q)
        assert rd.q_warm is not q
    rd = r.create_data()
    q0 = r.q_home.copy()
    q0[0] = 2.6
    mirrored = closure.solve_closure(r, rd, q0)
    _assert_q(mirrored, _fourbar_q(2.6, side=1), 1e-9)  # the direct solve's mode
    # the start is q_guess when given: the mirrored mode is kept
    _, q = K.forward_kinematics(r, r.create_data(), [1.1], q_guess=mirrored)
    _assert_q(q, _fourbar_q(1.1, side=1), 1e-10)
    q = K.complete_configuration(r, r.create_data(), [2.65], q_guess=_fourbar_q(2.6, side=1))
    _assert_q(q, _fourbar_q(2.65, side=1), 1e-10)


def test_complete_configuration_refuses_a_target_beyond_its_travel(robots):
    r = robots["arm"]
    rd = r.create_data()
    tail = ("the closure is followed at most 100 rad or m (kinematics.MAX_FK_STEPS): give a q_guess near the "
            "target")
    with pytest.raises(UnreachablePoseError, match=re.escape(
            f"arm: actuated joint 'j2' = -120 is 120 from the start configuration's 0; {tail}")):
        K.complete_configuration(r, rd, [0.5, -120.0])
    with pytest.raises(UnreachablePoseError, match=re.escape(
            f"arm: actuated joint 'j1' = 100.6 is 100 from the start configuration's 0.5; {tail}")):
        K.complete_configuration(r, rd, [100.6, 0.0], q_guess=[0.5, 0.0])
    np.testing.assert_array_equal(K.complete_configuration(r, rd, [100.0, 3.0], q_guess=[0.0, 0.0]), [100.0, 3.0])
    np.testing.assert_array_equal(rd.q_warm, [100.0, 3.0])
    for bad, msg in (([0.1], r"^actuated positions qa: expected a vector of length 2, got shape \(1,\)$"),
                     ([0.1, np.inf], r"^actuated positions qa: non-finite")):
        with pytest.raises(InputError, match=msg):
            K.complete_configuration(r, rd, bad)
    with pytest.raises(InputError, match=r"^q_guess: expected a vector of length 2, got shape \(3,\)$"):
        K.complete_configuration(r, rd, [0.1, 0.1], q_guess=[0, 0, 0])
    with pytest.raises(InputError, match="rd must be a RobotData"):
        K.complete_configuration(r, None, [0.1, 0.1])
    with pytest.raises(UnderactuatedError, match="^open: completing q from the actuated positions needs"):
        K.complete_configuration(robots["open"], robots["open"].create_data(), [0.3])


def test_a_loop_that_cannot_close_is_the_solvers_error(robots):
    r = robots["short"]
    for qa in ([0.35], [1.3]):  # near the start (one solve), far (direct and continued: both fail)
        with pytest.raises(ClosureError, match=r"^short: loop closure did not converge after 60 iterations: "
                                               r"\|\|r\|\| = [\d.]+; worst loop 'loop' residual [\d.]+ m$"):
            K.complete_configuration(r, r.create_data(), qa)


def test_forward_kinematics_checks_in_order_and_names_the_limits(robots):
    r = robots["arm"]
    rd = r.create_data()
    with pytest.raises(InputError, match=r"^actuated positions qa: expected a vector of length 2"):
        K.forward_kinematics(r, rd, [0.1])
    with pytest.raises(UnderactuatedError, match=re.escape(
            "open: forward kinematics needs as many actuators as DOFs; 2 DOF(s) are not actuated: joints "
            "coupler_joint, rocker_joint (1 actuator(s)) (forward dynamics, simulate_passive and the simulator with "
            "a controller without an inverse model work)")):
        K.forward_kinematics(robots["open"], robots["open"].create_data(), [9.0])  # before the limits
    with pytest.raises(UnreachablePoseError, match=re.escape(
            "arm: forward kinematics: actuated joint(s) beyond their limits: j1 = 3.5 outside [-3, 3]; "
            "j2 = -3.2 outside [-3, 3]")):
        K.forward_kinematics(r, rd, [3.5, -3.2])
    x, q = K.forward_kinematics(r, rd, [0.4, -0.7])
    np.testing.assert_array_equal(q, [0.4, -0.7])
    c1, s1, c12, s12 = np.cos(0.4), np.sin(0.4), np.cos(-0.3), np.sin(-0.3)  # R_y: x = c, z = -s
    np.testing.assert_allclose(x, [L1 * c1 + TIP[0] * c12 + TIP[1] * s12, -L1 * s1 - TIP[0] * s12 + TIP[1] * c12],
                               atol=1e-15)


def test_fk_refuses_warns_or_ignores_a_type_ii_singularity(robots):
    """The long base (1.6): the crank at pi puts the crank tip 1.9 from the rocker's pivot, and the crank
    angle where that distance is coupler + rocker (1.8) aligns them: the loop no longer locks the rocker,
    which moves most (1 / 0.8 rad per unit of the joint's motion, the coupler 1 / 1.0)."""
    r = robots["long"]
    # |A - D|^2 = 0.09 + 2.56 - 0.96 cos(theta) = 1.8^2
    theta = np.arccos((CRANK ** 2 + 1.6 ** 2 - (COUPLER + ROCKER) ** 2) / (2 * CRANK * 1.6))
    q0 = _fourbar_q(theta - 0.02, ground=1.6)
    what = f"long: forward kinematics of qa = [{np.round(theta, 9)}]: "
    with pytest.raises(SingularityError, match=re.escape(what + "parallel (type-II) singularity, condition number ")
                       + r"[\d.e+]+ > 1e\+06 \(kinematics\.MAX_CONDITION\) at joint 'rocker_joint'$"):
        K.forward_kinematics(r, r.create_data(), [theta], q_guess=q0)
    with pytest.warns(K.SingularityWarning, match=re.escape(what + "parallel (type-II) singularity")):
        x, q = K.forward_kinematics(r, r.create_data(), [theta], q_guess=q0, singular="warn")
    _assert_q(q, _fourbar_q(theta, ground=1.6), 1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        x2, q2 = K.forward_kinematics(r, r.create_data(), [theta], q_guess=q0, singular="ignore")
        np.testing.assert_array_equal(q2, q)
        np.testing.assert_array_equal(x2, x)
        K.forward_kinematics(r, r.create_data(), [theta - 0.3], q_guess=q0)  # away from it: nothing
    with pytest.raises(InputError, match=re.escape(what + "singular must be 'refuse', 'warn' or 'ignore', got 'no'")):
        K.forward_kinematics(r, r.create_data(), [theta], q_guess=q0, singular="no")


def test_inverse_kinematics_of_the_fourbar_is_the_closed_form(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    for theta in (0.2, 1.5, 2.4):
        qa, q = K.inverse_kinematics(r, rd, [_phi(theta)], q_guess=_fourbar_q(theta + 0.05))
        _assert_q(q, _fourbar_q(theta), 1e-10)
        np.testing.assert_array_equal(qa, q[r.idx_qa])
        np.testing.assert_array_equal(rd.q_warm, q)
        assert rd.q_warm is not q
        q[0] = 9.0
        assert qa[0] != 9.0  # a copy
    # 0.6 rad of rocker from home in 4 iterations: the direct solve does not make it, the continuation does
    qa, q = K.inverse_kinematics(r, r.create_data(), [r.q_home[2] + 0.6], max_iter=4)
    _assert_q(q, _fourbar_q(qa[0]), 1e-9)
    assert abs(q[2] - r.q_home[2] - 0.6) < 1e-12
    with pytest.raises(UnreachablePoseError, match=r"^fourbar: pose \[2\.183903\] not reachable \(\|\|r\|\| = [\d.]+\): "
                                                   "the loops cannot close at this pose$"):
        K.inverse_kinematics(r, r.create_data(), [r.q_home[2] + 0.6], max_iter=1)  # one step: not even on the way
    for bad, msg in (([0.1, 0.2], r"^task pose \['phi'\]: expected a vector of length 1, got shape \(2,\)$"),
                     ([np.nan], r"^task pose \['phi'\]: non-finite")):
        with pytest.raises(InputError, match=msg):
            K.inverse_kinematics(r, rd, bad)
    with pytest.raises(InputError, match=r"^q_guess: expected a vector of length 3"):
        K.inverse_kinematics(r, rd, [1.6], q_guess=[0.0])
    with pytest.raises(InputError, match="rd must be a RobotData"):
        K.inverse_kinematics(r, None, [1.6])
    with pytest.raises(UnderactuatedError, match="^open: inverse kinematics needs"):
        K.inverse_kinematics(robots["open"], robots["open"].create_data(), [1.6])


def test_ik_refuses_warns_or_ignores_the_dead_point(robots):
    """Started at the dead point, on its pose: the solve stays there (from elsewhere it stops about 5e-7
    rad short of this double root, condition 8e5)."""
    r = robots["fourbar"]
    guess = _fourbar_q(DEAD)
    x = K.task_pose(r, r.create_data(), guess)
    what = f"fourbar: inverse kinematics of pose [{np.round(x[0], 9)}]: "
    with pytest.raises(SingularityError, match=re.escape(what + "serial (type-I) singularity, condition number ")
                       + r"[\d.e+]+ > 1e\+06 \(kinematics\.MAX_CONDITION\) at joint 'crank_joint'$"):
        K.inverse_kinematics(r, r.create_data(), x, q_guess=guess)
    with pytest.warns(K.SingularityWarning, match=re.escape(what + "serial (type-I)")):
        _, q = K.inverse_kinematics(r, r.create_data(), x, q_guess=guess, singular="warn")
    _assert_q(q, _fourbar_q(DEAD), 1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        K.inverse_kinematics(r, r.create_data(), x, q_guess=guess, singular="ignore")
    with pytest.raises(InputError, match=re.escape(what + "singular must be")):
        K.inverse_kinematics(r, r.create_data(), x, q_guess=guess, singular="Refuse")


ARM_REACH = L1 + np.hypot(*TIP)


def test_ik_names_what_cannot_reach(robots):
    """The arm (no loop) 1.2345678 m out: it misses by that minus its reach 0.3 + |tip|, the residual
    reported (the pose to 6 decimals). The Delta 2 m below its base: every leg alone fails."""
    r = robots["arm"]
    for out in (1.0, 1.2345678):
        head = f"arm: pose [{round(out, 6)}, 0.0] not reachable (||r|| = {out - ARM_REACH:.3g})"
        with pytest.raises(UnreachablePoseError, match=re.escape(head) + "$"):
            K.inverse_kinematics(r, r.create_data(), [out, 0.0], diagnose=False)
        with pytest.raises(UnreachablePoseError, match=re.escape(head + ": the loops cannot close at this pose") + "$"):
            K.inverse_kinematics(r, r.create_data(), [out, 0.0])
    d = robots["delta"]
    legs = " and ".join(f"the leg of joint 'q{i}' (loops bar{i}a_S, bar{i}b_S)" for i in (1, 2, 3))
    with pytest.raises(UnreachablePoseError, match=r"^delta: pose \[0\.0, 0\.0, -2\.0\] not reachable \(\|\|r\|\| = "
                                                   r"[\d.e-]+\): " + re.escape(legs + " cannot reach") + "$"):
        K.inverse_kinematics(d, d.create_data(), [0, 0, -2.0])
    with pytest.raises(UnreachablePoseError, match=r"^arm: pose \[0\.05, 0\.0\] needs joint\(s\) beyond their limits"):
        K.inverse_kinematics(r, r.create_data(), [0.0500004, 0.0])


def test_joint_limits_are_checked_to_1e_12(robots):
    r = robots["arm"]
    K.check_actuated_limits(r, [3 + 5e-13, -3 - 5e-13], "w")
    K.check_joint_limits(r, np.array([3 + 5e-13, -3 - 5e-13]), "w")
    K.check_actuated_limits(r, [3 + 1e-12, -3 - 1e-12], "w")  # inclusive
    K.check_actuated_limits(r, [-3 - 1e-12, 3 + 1e-12], "w")
    K.check_joint_limits(r, np.array([3 + 1e-12, -3 - 1e-12]), "w")
    K.check_joint_limits(r, np.array([-3 - 1e-12, 3 + 1e-12]), "w")
    with pytest.raises(UnreachablePoseError, match=re.escape(
            "arm: w: actuated joint(s) beyond their limits: j2 = -3 outside [-3, 3]") + "$"):
        K.check_actuated_limits(r, [3.0, -3 - 2e-12], "w")
    with pytest.raises(UnreachablePoseError, match=re.escape(
            "arm: w: actuated joint(s) beyond their limits: j1 = 3 outside [-3, 3]") + "$"):
        K.check_actuated_limits(r, [3 + 2e-12, 0.0], "w")
    with pytest.raises(UnreachablePoseError, match=re.escape(
            "arm: w needs joint(s) beyond their limits: j1 = -3.5 outside [-3, 3]; j2 = 3.25 outside [-3, 3]") + "$"):
        K.check_joint_limits(r, np.array([-3.5, 3.25]), "w")
    with pytest.raises(UnreachablePoseError, match=re.escape("arm: w needs joint(s) beyond their limits: j2 = 3 "
                                                             "outside [-3, 3]") + "$"):
        K.check_joint_limits(r, np.array([-3.0, 3 + 2e-12]), "w")
    with pytest.raises(InputError, match=r"^arm: v needs joint\(s\) beyond their limits: j1 = -3\.1"):
        K.check_joint_limits(r, np.array([-3.1, 0.0]), "v", InputError)
    # the Delta: a floating platform (nq 7) and the revolutes; only the revolutes have a scalar limit
    d = robots["delta"]
    q = d.q_home.copy()
    q[:7] = [50, -50, 50, 0, 0, 0, 1]
    K.check_joint_limits(d, q, "w")
    k = d.joint_q_index("bar2a_u1")
    q[k] = d.model.upperPositionLimit[k] + 0.5
    with pytest.raises(UnreachablePoseError, match=r"^delta: w needs joint\(s\) beyond their limits: bar2a_u1 = "):
        K.check_joint_limits(d, q, "w")


def test_closure_branches_group_the_loops_by_leg(robots):
    d = robots["delta"]
    assert K.closure_branches(d) == {"q1": [0, 1], "q2": [2, 3], "q3": [4, 5]}  # bar<i>a_S, bar<i>b_S on leg q<i>
    assert [c.spec.name for c in d.closures] == [f"bar{i}{s}_S" for i in (1, 2, 3) for s in "ab"]
    assert K.closure_branches(robots["fourbar"]) == {"crank_joint": [0]}  # link1 the coupler, on the crank
    assert K.closure_branches(robots["arm"]) == {}


DELTA_R, DELTA_L, DELTA_BAR, DELTA_PLATFORM = 0.20, 0.25, 0.60, 0.05  # models/delta/params.yaml [m]


def _delta_leg_reaches(i, p):
    """Leg q<i> (pivot at radius R, angle 120 (i - 1) deg; its arm L turns in the vertical plane through
    the pivot) reaches the platform at p when its forearm's length lies between the nearest and farthest
    distances from the elbow's circle to the platform's joint (p + r u_i)."""
    a = np.radians(120 * (i - 1))
    u = np.array([np.cos(a), np.sin(a), 0.0])
    c = np.asarray(p) + (DELTA_PLATFORM - DELTA_R) * u  # from the pivot
    along, off = np.hypot(c @ u, c[2]), c @ np.cross([0, 0, 1.0], u)
    return np.hypot(along - DELTA_L, off) <= DELTA_BAR <= np.hypot(along + DELTA_L, off)


@pytest.mark.parametrize("x, legs, join", [([-0.6, 0.0, -0.5], (1,), " and "), ([0.6, 0.0, -0.5], (2, 3), " and "),
                                           ([0.52, 0.0, -0.5], (2, 3), " or ")])
def test_the_delta_names_the_legs_that_cannot_reach(robots, x, legs, join):
    """Those the closed form's level platform says cannot reach. Far out, they cannot even alone (a leg
    alone may tilt the platform): "and"; just beyond the boundary each can alone, and the others reach
    without it: "or"."""
    d = robots["delta"]
    assert [i for i in (1, 2, 3) if not _delta_leg_reaches(i, x)] == list(legs)
    names = join.join(f"the leg of joint 'q{i}' (loops bar{i}a_S, bar{i}b_S)" for i in legs)
    with pytest.raises(UnreachablePoseError, match=re.escape(f"delta: pose {x} not reachable (||r|| = ")
                       + r"[\d.]+\): " + re.escape(names + " cannot reach") + "$"):
        K.inverse_kinematics(d, d.create_data(), x)
    # the diagnosis solves with the iterations given: one closes no leg
    every = " and ".join(f"the leg of joint 'q{i}' (loops bar{i}a_S, bar{i}b_S)" for i in (1, 2, 3))
    with pytest.raises(UnreachablePoseError, match=re.escape(every + " cannot reach") + "$"):
        K.inverse_kinematics(d, d.create_data(), x, max_iter=1)


def test_the_task_frame_on_a_free_joint_is_seeded_at_the_target(robots):
    d = robots["delta"]
    q = d.q_home.copy()
    seeded = K._seed_task_frame(d, q, np.array([0.1, -0.2, -0.4]))
    np.testing.assert_array_equal(seeded[:3], [0.1, -0.2, -0.4])  # the free joint's position
    np.testing.assert_array_equal(seeded[3:], q[3:])  # its rotation (no angle is a task coordinate) and the rest
    np.testing.assert_array_equal(q, d.q_home)  # a copy
    f = robots["fourbar"]
    assert K._seed_task_frame(f, f.q_home, np.array([9.0])) is f.q_home  # not on a free joint


SIX_DOF_PLATFORM = ('<robot name="float">' + _links("base", "plate") + '<joint name="free" type="floating"><parent '
                    'link="base"/><child link="plate"/></joint><task coordinates="pitch x yaw" link="plate"/></robot>')


def test_no_seed_off_a_free_joint_of_the_base():
    """The task frame offset from the free body, or the free joint on a moving link: the guess is kept."""
    tool = '<link name="tool"/><joint name="t" type="fixed"><parent link="plate"/><child link="tool"/><origin ' \
           'xyz="0 0 0.1"/></joint>'
    offset = robot_from_text(SIX_DOF_PLATFORM.replace('link="plate"/></robot>', 'link="tool"/>' + tool + '</robot>'),
                             "offset")
    on_arm = robot_from_text(SIX_DOF_PLATFORM.replace(
        '<joint name="free" type="floating"><parent link="base"/>', _links("arm") + _joint("j", "base", "arm", "0 0 1")
        + '<joint name="free" type="floating"><parent link="arm"/>'), "on_arm")
    for r in (offset, on_arm):
        q = pin.neutral(r.model)
        assert K._seed_task_frame(r, q, np.array([-0.5, 2.0, 1.2])) is q


def test_the_seed_sets_the_free_joints_angles_of_the_task_too():
    """The free joint's quaternion q[3:7], a flap on the plate after it (q[7]) kept."""
    r = robot_from_text(SIX_DOF_PLATFORM.replace("</robot>", _links("flap") + _joint("fj", "plate", "flap", "1 0 0")
                                                 + "</robot>"), "float")
    q = pin.neutral(r.model)
    q[7] = 0.25
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.3, 0.2, 0.1)).coeffs()
    seeded = K._seed_task_frame(r, q, np.array([-0.5, 2.0, 1.2]))
    np.testing.assert_array_equal(seeded[[0, 1, 2, 7]], [2.0, 0.0, 0.0, 0.25])
    np.testing.assert_allclose(_rpy(pin.Quaternion(seeded[3:7]).matrix()), [0.3, -0.5, 1.2], atol=1e-15)
    assert abs(np.linalg.norm(seeded[3:7]) - 1) < 1e-15
    q[3:7] *= 2.0  # not normalised: read as its rotation
    np.testing.assert_allclose(_rpy(pin.Quaternion(K._seed_task_frame(r, q, np.array([-0.5, 2.0, 1.2]))[3:7])
                                    .matrix()), [0.3, -0.5, 1.2], atol=1e-15)


# --- velocity and acceleration maps ------------------------------------------------------------------

def _fourbar_state(theta=1.1, omega=0.7, alpha=-0.4, h=1e-4):
    """(q, v, a) of the four-bar with the crank at theta, omega, alpha, by differences of the closed form."""
    qs = [_fourbar_q(theta + omega * t + 0.5 * alpha * t * t) for t in (-h, 0.0, h)]
    return qs[1], (qs[2] - qs[0]) / (2 * h), (qs[2] - 2 * qs[1] + qs[0]) / h ** 2


def test_the_fourbars_velocity_and_acceleration_maps_are_the_closed_forms(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q, v, a = _fourbar_state()
    G = K.velocity_map(r, rd, q)
    np.testing.assert_allclose(G[:, 0], v / 0.7, atol=1e-7)
    np.testing.assert_allclose(K.complete_velocity(r, rd, q, [0.7]), v, atol=1e-7)
    np.testing.assert_allclose(K.complete_acceleration(r, rd, q, v, [-0.4]), a, atol=1e-5)
    np.testing.assert_allclose(K.complete_acceleration(r, rd, q, v, [-0.4], G=2 * G), a + G[:, 0] * -0.4, atol=1e-5)
    a0 = K.acceleration_offset(r, rd, q, v)
    np.testing.assert_allclose(a0, a + 0.4 * G[:, 0], atol=1e-5)
    assert a0[0] == 0.0
    np.testing.assert_allclose(K.acceleration_offset(r, rd, q, v, Jc=fd_closure_jacobian(r, q)), a0, atol=1e-7)
    np.testing.assert_allclose(K.actuated_jacobian(r, rd, q), [[_dphi(1.1)]], atol=1e-8)
    np.testing.assert_allclose(K.task_to_joint_velocity(r, rd, q, [v[2]]), v, atol=1e-7)
    np.testing.assert_allclose(K.task_to_joint_acceleration(r, rd, q, v, [a[2]]), a, atol=1e-5)
    for f, args, msg in ((K.complete_velocity, (q, [0.1, 0.2]), "actuated velocities va"),
                         (K.complete_acceleration, (q, v, [0.1, 0.2]), "actuated accelerations aa"),
                         (K.task_to_joint_velocity, (q, [0.1, 0.2]), "task velocity xd"),
                         (K.task_to_joint_acceleration, (q, v, [0.1, 0.2]), "task acceleration xdd"),
                         (K.task_to_joint_acceleration, (q, v[:2], [0.1]), "v"),
                         (K.task_to_joint_acceleration, (q[:2], v, [0.1]), "q"),
                         (K.task_to_joint_velocity, (q[:2], [0.1]), "q"),
                         (K.velocity_map, (q[:2],), "q")):
        with pytest.raises(InputError, match=f"^{re.escape(msg)}: expected a vector of length"):
            f(r, rd, *args)


def test_the_arms_maps_without_a_loop(robots):
    r = robots["arm"]
    rd = r.create_data()
    np.testing.assert_array_equal(K.velocity_map(r, rd, [0.2, 0.3]), np.eye(2))
    np.testing.assert_array_equal(K.acceleration_offset(r, rd, [0.2, 0.3], [1.0, -2.0]), [0.0, 0.0])
    assert K.passive_map(r, np.zeros((0, 2))).shape == (0, 2)


def test_the_inverse_task_maps_refuse_the_dead_point(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q = _fourbar_q(DEAD)
    for f, args, what in ((K.task_to_joint_velocity, ([1.0],), "velocity"),
                          (K.task_to_joint_acceleration, (np.zeros(3), [1.0]), "acceleration")):
        with pytest.raises(SingularityError, match=rf"^fourbar: task {what} not realisable at this configuration "
                                                   r"\(residual 0\.\d+\): singular configuration$"):
            f(r, rd, q, *args)
    np.testing.assert_allclose(K.task_to_joint_velocity(r, rd, q, [0.0]), 0.0, atol=1e-15)
    with pytest.raises(UnderactuatedError, match="^open: the task-to-joint velocity map needs"):
        K.task_to_joint_velocity(robots["open"], robots["open"].create_data(), robots["open"].q_home, [0.0])
    with pytest.raises(UnderactuatedError, match="^open: the task-to-joint acceleration map needs"):
        K.task_to_joint_acceleration(robots["open"], robots["open"].create_data(), robots["open"].q_home, np.zeros(3),
                                     [0.0])
    with pytest.raises(UnderactuatedError, match="^open: the velocity map v = G v_a needs"):
        K.velocity_map(robots["open"], robots["open"].create_data(), robots["open"].q_home)


def test_passive_map_is_minus_the_pseudo_inverse(robots):
    for name in ("fourbar", "idle", "delta"):
        r = robots[name]
        q = closure.solve_closure(r, r.create_data(), r.q_home)
        Jc = fd_closure_jacobian(r, q)
        Kp = K.passive_map(r, Jc)
        np.testing.assert_allclose(Kp, -np.linalg.pinv(Jc[:, r.idx_vp], rcond=1e-6) @ Jc[:, r.idx_va], atol=1e-6)


def _long_type_ii(ground=1.6):
    """The crank angle of the long four-bar where coupler and rocker align: |A - D| = coupler + rocker."""
    return np.arccos((CRANK ** 2 + ground ** 2 - (COUPLER + ROCKER) ** 2) / (2 * CRANK * ground))


def test_passive_map_names_the_parallel_singularity(robots):
    r = robots["long"]
    q = _fourbar_q(_long_type_ii(), ground=1.6)
    _, Jc = closure.residual_and_jacobian(r, r.create_data(), q)
    with pytest.raises(SingularityError, match=r"^long: passive-joint Jacobian rank-deficient \(min/max \|R_ii\| = "
                                               r"[\d.]+e-1\d\): parallel \(type-II\) singularity$"):
        K.passive_map(r, Jc)
    with pytest.raises(SingularityError, match=r"^long: passive-joint Jacobian rank-deficient"):
        K.velocity_map(r, r.create_data(), q)
    r = robots["long_idle"]
    q = np.r_[q, 0.2]
    _, Jc = closure.residual_and_jacobian(r, r.create_data(), q)
    with pytest.raises(SingularityError, match=r"^long_idle: passive-joint Jacobian rank-deficient beyond its 1 idle "
                                               r"DOF\(s\) \(sigma = [\d.]+e-1\d\): parallel \(type-II\) singularity; "
                                               r"mobility 2 for 1 actuators \(1 idle internal DOF\(s\) at home: "
                                               r"`kinematics\.idle_dofs`\)$"):
        K.passive_map(r, Jc)
    r = robots["open"]
    with pytest.raises(SingularityError, match=re.escape(
            "open: 0 closure rows cannot lock 2 passive joints: the passive joints move with the actuators locked; "
            "mobility 3 for 1 actuators (0 idle internal DOF(s) at home: `kinematics.idle_dofs`)") + "$"):
        K.passive_map(r, np.zeros((0, 3)))


# --- singularities -----------------------------------------------------------------------------------

def _arm_jacobian(q):
    """d(x, z) / d(q1, q2) of the planar arm (R_y: x = cos, z = -sin)."""
    c1, s1, c12, s12 = np.cos(q[0]), np.sin(q[0]), np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
    return np.array([[-L1 * s1 - TIP[0] * s12 + TIP[1] * c12, -TIP[0] * s12 + TIP[1] * c12],
                     [-L1 * c1 - TIP[0] * c12 - TIP[1] * s12, -TIP[0] * c12 - TIP[1] * s12]])


def test_jacobian_scale_is_the_largest_singular_value_at_home(robots):
    assert K.jacobian_scale(robots["fourbar"]) == pytest.approx(abs(_dphi(0.3)), rel=1e-9)
    sv = np.linalg.svd(_arm_jacobian([0.0, 0.0]), compute_uv=False)
    assert K.jacobian_scale(robots["arm"]) == pytest.approx(sv[0], rel=1e-14)
    assert robots["arm"].derived["jacobian_scale"] == K.jacobian_scale(robots["arm"])
    assert K.jacobian_scale(robots["short"]) == 0.0  # home cannot be closed
    np.testing.assert_allclose(K.actuated_jacobian(robots["arm"], robots["arm"].create_data(), [0.2, 0.3]),
                               _arm_jacobian([0.2, 0.3]), atol=1e-15)


def test_actuated_conditioning_compares_with_the_scale_at_home(robots):
    r = robots["arm"]
    scale = K.jacobian_scale(r)
    assert K.actuated_conditioning(r, np.diag([2 * scale, 0.5])) == pytest.approx(4 * scale, rel=1e-15)
    assert K.actuated_conditioning(r, np.diag([0.5 * scale, 0.1])) == pytest.approx(scale / 0.1, rel=1e-15)
    assert K.actuated_conditioning(r, [[0.25 * scale]]) == pytest.approx(4.0, rel=1e-15)  # 1 x 1, 2-D
    assert K.actuated_conditioning(r, np.array([0.0])) == np.inf
    assert K.actuated_conditioning(r, [[1.0, 0.0], [2.0, 0.0]]) == np.inf


def test_singular_joint_is_the_largest_entry_of_a_right_singular_vector():
    names = ["a", "b", "c"]
    J = np.array([[3.0, 0.0, 0.0], [0.0, 0.0, 1e-3]])
    assert K.singular_joint(names, J) == "c"  # the smallest singular value (index 1 of 2)
    assert K.singular_joint(names, J, 0) == "a"
    assert K.singular_joint(names, J, 2) == "b"  # the null space
    assert K.singular_joint(names[:1], np.array([0.5])) == "a"
    assert K.singular_joint(["a", "b"], np.array([[0.0, 2.0], [1e-4, 0.0]]).T) == "b"  # J's second column: 1e-4


def test_velocity_names_suffix_the_multi_dof_joints(robots):
    assert K.velocity_names(robots["arm"]) == ["j1", "j2"]
    names = K.velocity_names(robots["delta"])
    assert names[:7] == [f"platform_free[{i}]" for i in range(6)] + ["q1"]
    assert names[7:11] == ["bar1a_u1", "bar1a_u2", "bar1b_u1", "bar1b_u2"] and len(names) == 21


def test_singularity_measures_of_the_fourbar_and_the_arm(robots):
    r = robots["fourbar"]
    q = _fourbar_q(1.1)
    s = K.singularity_measures(r, r.create_data(), q)
    sp = np.linalg.svd(fd_closure_jacobian(r, q)[:, 1:], compute_uv=False)[:2]
    assert s.keys() == {"sigma_min_passive", "cond_passive", "sigma_min_actuated", "cond_actuated",
                        "cond_actuated_scaled"}
    assert s["sigma_min_passive"] == pytest.approx(sp[1], rel=1e-7)
    assert s["cond_passive"] == pytest.approx(sp[0] / sp[1], rel=1e-7)
    assert s["sigma_min_actuated"] == pytest.approx(abs(_dphi(1.1)), rel=1e-8)
    assert s["cond_actuated"] == 1.0
    assert s["cond_actuated_scaled"] == pytest.approx(max(abs(_dphi(1.1)), abs(_dphi(0.3))) / abs(_dphi(1.1)), rel=1e-8)
    assert s["cond_actuated_scaled"] > 1.1
    assert K.passive_conditioning(r, fd_closure_jacobian(r, q)) == pytest.approx(sp[0] / sp[1], rel=1e-7)
    # the idle disk's spin (a zero column) is left out: the four-bar's number
    assert K.passive_conditioning(robots["idle"], fd_closure_jacobian(robots["idle"], np.r_[q, 0.3])) == \
        pytest.approx(sp[0] / sp[1], rel=1e-7)
    a = robots["arm"]
    s = K.singularity_measures(a, a.create_data(), [0.2, 0.3])
    sa = np.linalg.svd(_arm_jacobian([0.2, 0.3]), compute_uv=False)
    assert (s["sigma_min_passive"], s["cond_passive"]) == (1.0, 1.0)
    assert s["sigma_min_actuated"] == pytest.approx(sa[1], rel=1e-12)
    assert s["cond_actuated"] == pytest.approx(sa[0] / sa[1], rel=1e-12)
    assert s["cond_actuated_scaled"] == pytest.approx(max(sa[0], K.jacobian_scale(a)) / sa[1], rel=1e-12)
    assert K.passive_conditioning(a, np.zeros((0, 2))) == 1.0
    with pytest.raises(InputError, match=r"^q: expected a vector of length 2"):
        K.singularity_measures(a, a.create_data(), [0.2])


def test_singularity_measures_at_the_type_ii_singularity(robots):
    r = robots["long"]
    q = _fourbar_q(_long_type_ii(), ground=1.6)
    s = K.singularity_measures(r, r.create_data(), q)
    assert s["sigma_min_passive"] < 1e-12 and s["cond_passive"] > 1e12
    assert (s["sigma_min_actuated"], s["cond_actuated"], s["cond_actuated_scaled"]) == (0.0, np.inf, np.inf)
    Jc = fd_closure_jacobian(r, q)
    Jc[:, 1:] = [[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]  # rank 1: a zero singular value
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inf, not a division by zero
        assert K.passive_conditioning(r, Jc) == np.inf


def test_refuse_singular(robots):
    a = robots["arm"]
    q = [0.2, 0.3]
    sa = np.linalg.svd(_arm_jacobian(q), compute_uv=False)
    cond = max(sa[0], K.jacobian_scale(a)) / sa[1]
    vt = np.linalg.svd(_arm_jacobian(q))[2]
    joint = ["j1", "j2"][int(np.argmax(np.abs(vt[1])))]
    assert K.refuse_singular(a, a.create_data(), q, "I", "w") == pytest.approx(cond, rel=1e-12)
    c = K.refuse_singular(a, a.create_data(), q, "I", "w")
    assert K.refuse_singular(a, a.create_data(), q, "I", "w", limit=c) == c  # refused strictly above
    msg = re.escape(f"arm: w: serial (type-I) singularity, condition number {cond:.3g} > 40 "
                    f"(kinematics.MAX_CONDITION) at joint '{joint}'") + "$"
    with pytest.raises(SingularityError, match=msg):
        K.refuse_singular(a, a.create_data(), q, "I", "w", limit=40.0)
    with pytest.warns(K.SingularityWarning, match=msg):
        assert K.refuse_singular(a, a.create_data(), q, "I", "w", on="warn", limit=40.0) == pytest.approx(cond)
    assert np.isnan(K.refuse_singular(a, a.create_data(), q, "I", "w", on="ignore", limit=1.0))
    with pytest.raises(InputError, match=re.escape("arm: w: singular must be 'refuse', 'warn' or 'ignore', got None")):
        K.refuse_singular(a, a.create_data(), q, "I", "w", on=None)
    # no passive joint: type II is 1, the joint unnamed
    assert K.refuse_singular(a, a.create_data(), q, "II", "w") == 1.0
    with pytest.raises(SingularityError, match=re.escape("arm: w: parallel (type-II) singularity, condition number 1 > "
                                                         "0.5 (kinematics.MAX_CONDITION) at joint ''") + "$"):
        K.refuse_singular(a, a.create_data(), q, "II", "w", limit=0.5)
    # type I asked at a type-II singularity: the passive map fails first, its joint is named
    r = robots["long"]
    qs = _fourbar_q(_long_type_ii(), ground=1.6)
    with pytest.raises(SingularityError, match=re.escape("long: w: serial (type-I) singularity, condition number inf > "
                                                         "1e+06 (kinematics.MAX_CONDITION) at joint 'rocker_joint'")):
        K.refuse_singular(r, r.create_data(), qs, "I", "w")
    with pytest.raises(SingularityError, match=re.escape("long: w: parallel (type-II) singularity, condition number ")
                       + r"[\d.]+e\+1\d > 1e\+06 \(kinematics\.MAX_CONDITION\) at joint 'rocker_joint'$"):
        K.refuse_singular(r, r.create_data(), qs, "II", "w")
    assert K.MAX_CONDITION == 1e6 and K.WARN_CONDITION == 1e4


def test_check_singularity_warns_then_refuses(robots):
    a = robots["arm"]
    q = [0.2, 0.3]
    s = K.singularity_measures(a, a.create_data(), q)
    cond, smin = s["cond_actuated_scaled"], s["sigma_min_actuated"]
    assert 40 < cond < 50
    vt = np.linalg.svd(_arm_jacobian(q))[2]
    joint = ["j1", "j2"][int(np.argmax(np.abs(vt[1])))]
    what = (f"condition number {cond:.3g} (sigma_min of the actuated Jacobian {smin:.3g} against its scale "
            f"{K.jacobian_scale(a):.3g} at home)")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert K.check_singularity(a, a.create_data(), q) == s
        K.check_singularity(a, a.create_data(), q, warn_cond=cond, fail_cond=cond)  # strictly above
    with pytest.warns(K.SingularityWarning, match=re.escape(f"arm: near a serial (type-I) singularity: {what} at joint "
                                                            f"'{joint}'") + "$"):
        K.check_singularity(a, a.create_data(), q, warn_cond=40)
    with pytest.raises(SingularityError, match=re.escape(f"arm: serial (type-I) singularity: {what} at joint "
                                                         f"'{joint}'") + "$"):
        K.check_singularity(a, a.create_data(), q, warn_cond=40, fail_cond=45)
    with pytest.raises(SingularityError, match=re.escape(f"arm: serial (type-I) singularity: {what}") + "$"):
        K.check_singularity(a, a.create_data(), q, warn_cond=1e9, fail_cond=45)  # the joint only above warn_cond
    r = robots["long"]
    q = _fourbar_q(_long_type_ii() - 4e-10, ground=1.6)  # the condition grows as 1 / sqrt(distance)
    cp = K.singularity_measures(r, r.create_data(), q)["cond_passive"]
    assert 1e4 < cp < 1e6
    with pytest.warns(K.SingularityWarning, match=re.escape(f"long: near a parallel (type-II) singularity: condition "
                                                            f"number {cp:.3g} at joint 'rocker_joint'") + "$"):
        K.check_singularity(r, r.create_data(), q, warn_cond=1e4)
    with pytest.raises(SingularityError, match=re.escape(f"long: parallel (type-II) singularity: condition number "
                                                         f"{cp:.3g} at joint 'rocker_joint'") + "$"):
        K.check_singularity(r, r.create_data(), q, fail_cond=1e4)


def test_mobility(robots):
    f = robots["fourbar"]
    assert K.mobility(f, f.create_data(), f.q_home) == 1
    assert K.mobility(f, f.create_data(), f.q_home, tol=10.0) == 3  # no singular value above 10 max(s0, 1)
    s = np.linalg.svd(fd_closure_jacobian(f, f.q_home), compute_uv=False)
    assert s[0] > 1.0 and s[2] < 1e-9
    for tol in (0.9 * s[1] / s[0], 1.1 * s[1] / s[0], 0.5, 1.1 * s[0] / max(s[0], 1.0)):
        assert K.mobility(f, f.create_data(), f.q_home, tol=tol) == 3 - np.sum(s > tol * s[0]), tol
    assert K.mobility(robots["arm"], robots["arm"].create_data(), [0.1, 0.2]) == 2
    assert K.mobility(robots["idle"], robots["idle"].create_data(), np.r_[f.q_home, 0.0]) == 2
    with pytest.raises(InputError, match=r"^q: expected a vector of length 3"):
        K.mobility(f, f.create_data(), [0.1])


# --- underactuation, idle DOFs -------------------------------------------------------------------------

def test_unactuated_dofs(robots):
    assert set(K.unactuated_dofs(robots["open"])) == {"coupler_joint", "rocker_joint"}
    assert len(K.unactuated_dofs(robots["open"])) == 2
    assert robots["open"].derived["unactuated"] is K.unactuated_dofs(robots["open"])
    for name in ("fourbar", "idle", "arm", "delta", "short"):
        assert K.unactuated_dofs(robots[name]) == (), name
    assert K.unactuated_dofs(robots["sprung_disk"]) == ("spin",)  # a spring acts on the spin: not idle
    assert K.unactuated_dofs(robots["tendon"]) == ("j2",) or K.unactuated_dofs(robots["tendon"]) == ("j1",)


def test_require_actuated_names_the_dofs_and_the_tendons(robots):
    tail = "(forward dynamics, simulate_passive and the simulator with a controller without an inverse model work)"
    with pytest.raises(UnderactuatedError, match=re.escape(
            f"open: X needs as many actuators as DOFs; 2 DOF(s) are not actuated: joints coupler_joint, rocker_joint "
            f"(1 actuator(s)) {tail}") + "$"):
        K.require_actuated(robots["open"], "X")
    j = K.unactuated_dofs(robots["tendon"])[0]
    with pytest.raises(UnderactuatedError, match=re.escape(
            f"tendon: X needs as many actuators as DOFs, each on one joint; 1 DOF(s) are not actuated: joints {j} "
            f"(1 actuator(s), the tendon transmission(s) 'tt' each over several joints) {tail}") + "$"):
        K.require_actuated(robots["tendon"], "X")
    with pytest.raises(UnderactuatedError, match=re.escape(
            f"tendon_and_motor: X needs as many actuators as DOFs, each on one joint; the tendon transmission(s) 'tt' "
            f"each over several joints {tail}") + "$"):
        K.require_actuated(robots["tendon_and_motor"], "X")
    assert K.require_actuated(robots["idle"], "X") is None


def test_an_idle_dof_in_words():
    d = K.IdleDof(("a", "b"), ("l1", "l2"), (0.0, 0.6, 0.8), (0.123456, -2.0, 0.0))
    assert str(d) == "l1, l2 turn(s) about the axis [0.0, 0.6, 0.8] through [0.1235, -2.0, 0.0] m (joints a, b)"


def _disk_axis(q):
    """The spin's axis (the rocker's x, R_y(phi) x) and its joint's origin, 0.4 along it from the pivot."""
    u = _ry(q[2], [1.0, 0, 0])
    return u, np.array([GROUND, 0.0, 0.0]) + 0.4 * u


def test_the_idle_disk_spins_about_its_own_axis(robots):
    r = robots["idle"]
    (idle,) = K.idle_dofs(r)
    assert K.idle_dofs(r) is r.derived["idle_dofs"]
    u, p = _disk_axis(r.q_home)
    assert idle.joints == ("spin",) and idle.bodies == ("disk",)
    np.testing.assert_allclose(np.abs(np.asarray(idle.axis) @ u), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(np.asarray(idle.point) - p, u), 0.0, atol=1e-12)  # on the axis
    assert str(idle) == (f"disk turn(s) about the axis {np.round(idle.axis, 4).tolist()} through "
                         f"{np.round(idle.point, 4).tolist()} m (joints spin)")
    for name in ("fourbar", "arm", "sprung_disk", "short", "delta"):
        assert K.idle_dofs(robots[name]) == (), name
    assert [d.joints for d in K.idle_dofs(robots["damped_disk"])] == [("spin",)]  # a damper: still idle
    q = np.r_[_fourbar_q(1.1), 0.3]
    rd = r.create_data()
    N = K.idle_basis(r, rd, q)
    np.testing.assert_allclose(np.abs(N), [[0], [0], [0], [1]], atol=1e-12)
    np.testing.assert_allclose(K.idle_basis(r, rd, q, fd_closure_jacobian(r, q)), N, atol=1e-12)
    assert K.idle_basis(robots["arm"], robots["arm"].create_data(), [0.1, 0.2]).shape == (2, 0)
    assert K.describe_idle(r, rd, q, np.zeros((4, 0))) == ()
    (moved,) = K.describe_idle(r, rd, q, N)
    u, p = _disk_axis(q)
    np.testing.assert_allclose(np.abs(np.asarray(moved.axis) @ u), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(np.asarray(moved.point) - p, u), 0.0, atol=1e-12)


def test_the_idle_spin_gets_no_momentum(robots):
    """G and a0 keep the loop closed, and their motion has no momentum along the spin: N^T M G = 0."""
    r = robots["idle"]
    rd = r.create_data()
    q = np.r_[_fourbar_q(1.1), 0.3]
    _, v, a = _fourbar_state()
    v, a = np.r_[v, 0.0], np.r_[a, 0.0]
    M = pin.crba(r.model, r.model.createData(), q)
    N = np.array([0.0, 0, 0, 1])
    G = K.velocity_map(r, rd, q)
    np.testing.assert_allclose(fd_closure_jacobian(r, q) @ G, 0.0, atol=1e-8)
    np.testing.assert_allclose(N @ M @ G, 0.0, atol=1e-15)
    np.testing.assert_allclose(G[:3, 0], v[:3] / 0.7, atol=1e-7)  # the four-bar's part
    assert abs(G[3, 0]) > 1e-3  # the disk turns with the rocker's inertia coupling
    a0 = K.acceleration_offset(r, rd, q, v)
    np.testing.assert_allclose(N @ M @ a0, 0.0, atol=1e-14)
    np.testing.assert_allclose(a0[:3], (a + 0.4 * v / 0.7)[:3], atol=1e-5)
    # the full acceleration: the crank's -0.4, the loop's acceleration closed, no momentum along the spin
    a_full = K.complete_acceleration(r, rd, q, v, [-0.4])
    assert a_full[0] == -0.4
    np.testing.assert_allclose(fd_closure_jacobian(r, q) @ a_full, -closure.drift(r, rd, q, v), atol=1e-7)
    np.testing.assert_allclose(N @ M @ a_full, 0.0, atol=1e-14)
    np.testing.assert_allclose(a_full[:3], a[:3], atol=1e-5)


def test_a_list_q_is_read_and_a_wrong_one_named(robots):
    """(Before: a q given as a list reached Pinocchio as one: Boost.Python.ArgumentError from
    acceleration_offset, complete_acceleration, refuse_singular, idle_basis, and from check_singularity
    once above warn_cond, where it names the joint.)"""
    a = robots["arm"]
    rd = a.create_data()
    np.testing.assert_array_equal(K.acceleration_offset(a, rd, [0.2, 0.3], [1.0, -2.0]), [0.0, 0.0])
    np.testing.assert_array_equal(K.complete_acceleration(a, rd, [0.2, 0.3], [1.0, -2.0], [0.5, 0.25]), [0.5, 0.25])
    assert K.refuse_singular(a, rd, [0.2, 0.3], "I", "w") > 40
    with pytest.warns(K.SingularityWarning, match="at joint"):
        K.check_singularity(a, rd, [0.2, 0.3], warn_cond=40)
    i = robots["idle"]
    assert K.idle_basis(i, i.create_data(), list(np.r_[_fourbar_q(1.1), 0.3])).shape == (4, 1)
    for f, args in ((K.acceleration_offset, ([0.1], [1.0, 2.0])), (K.complete_acceleration, ([0.1], [1.0, 2.0], [0, 0])),
                    (K.refuse_singular, ([0.1], "I", "w")), (K.check_singularity, ([0.1],)), (K.idle_basis, ([0.1],))):
        with pytest.raises(InputError, match=r"^q: expected a vector of length 2, got shape \(1,\)$"):
            f(a, rd, *args)


def test_two_idle_spins_in_series_are_two_groups(robots):
    """The disk's spin moves the disk and the flag (named heaviest first: the flag of 0.5 kg, the disk of
    0.3), the flap the flag only; both about the rocker's axis. A flag of 1e-6 kg is massless for the
    names (more than 1e-6 kg is named), unless nothing heavier moves."""
    spin, flap = K.idle_dofs(robots["light"])
    assert (spin.joints, spin.bodies, flap.joints, flap.bodies) == (("spin",), ("disk",), ("flap",), ("flag",))
    r = robots["twin"]
    spin, flap = K.idle_dofs(r)
    assert (spin.joints, spin.bodies, flap.joints, flap.bodies) == (("spin",), ("flag", "disk"), ("flap",), ("flag",))
    u, p = _disk_axis(r.q_home)
    for d in (spin, flap):
        np.testing.assert_allclose(np.abs(np.asarray(d.axis) @ u), 1.0, atol=1e-12)
        np.testing.assert_allclose(np.cross(np.asarray(d.point) - p, u), 0.0, atol=1e-12)
        assert abs(np.linalg.norm(d.axis) - 1) < 1e-15


def test_the_free_dof_beside_an_idle_one(robots):
    """No actuator on the idle four-bar: its one DOF is unactuated, the disk's spin is not (idle), named by
    the joint that moves most in it (the closed form's velocities)."""
    r = robots["idle_unactuated"]
    assert r.n_act == 0 and len(K.idle_dofs(r)) == 1
    _, v, _ = _fourbar_state(0.3)
    assert K.unactuated_dofs(r) == (("crank_joint", "coupler_joint", "rocker_joint")[int(np.argmax(np.abs(v)))],)
    with pytest.raises(UnderactuatedError, match=re.escape(
            f"idle_unactuated: Y needs as many actuators as DOFs; 1 DOF(s) are not actuated: joints "
            f"{K.unactuated_dofs(r)[0]} (0 actuator(s))")):
        K.require_actuated(r, "Y")


def test_the_arms_task_maps_invert_its_closed_form_jacobian(robots):
    """xd = J v and xdd = J a + Jdot v with the planar arm's J, Jdot v by differences of J along v."""
    r = robots["arm"]
    rd = r.create_data()
    q, v, xd, xdd = np.array([0.2, 0.9]), np.array([1.5, -2.0]), np.array([0.3, -0.1]), np.array([-0.4, 0.6])
    J = _arm_jacobian(q)
    h = 1e-6
    jdot_v = (_arm_jacobian(q + h * v) - _arm_jacobian(q - h * v)) @ v / (2 * h)
    np.testing.assert_allclose(K.task_drift(r, rd, q, v), jdot_v, atol=1e-8)
    np.testing.assert_allclose(K.task_to_joint_velocity(r, rd, q, xd), np.linalg.solve(J, xd), atol=1e-13)
    # the residual's tolerance is relative to |xd| (1e-8 of it): round-off of 1e7 m/s is not a singularity
    np.testing.assert_allclose(K.task_to_joint_velocity(r, rd, q, 1e7 * xd), np.linalg.solve(J, 1e7 * xd), rtol=1e-12)
    np.testing.assert_allclose(K.task_to_joint_acceleration(r, rd, q, v, xdd), np.linalg.solve(J, xdd - jdot_v),
                               atol=1e-7)


def test_an_idle_dof_is_no_parallel_singularity(robots):
    """(Before: singularity_measures counted the disk's spin, a zero column of the passive Jacobian, so
    check_singularity refused every configuration of a robot with an idle DOF as a type-II singularity.)"""
    r, f = robots["idle"], robots["fourbar"]
    q = _fourbar_q(1.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = K.check_singularity(r, r.create_data(), np.r_[q, 0.3])
    sf = K.singularity_measures(f, f.create_data(), q)
    for key in ("sigma_min_passive", "cond_passive"):
        assert s[key] == pytest.approx(sf[key], rel=1e-9), key
    assert s["cond_passive"] == pytest.approx(K.passive_conditioning(r, fd_closure_jacobian(r, np.r_[q, 0.3])),
                                              rel=1e-7)


def test_the_per_robot_results_are_computed_once(robots):
    r = fourbar_variant("cached", ("</robot>", DISK + "</robot>"))
    for f, key in ((K.jacobian_scale, "jacobian_scale"), (K.idle_dofs, "idle_dofs"),
                   (K.unactuated_dofs, "unactuated")):
        f(r)
        r.derived[key] = "kept"
        assert f(r) == "kept", key


def _passive_jacobian(r, Jp):
    """A closure Jacobian (3, nv) with passive block Jp and the actuated column (1, 0, 0)."""
    Jc = np.zeros((3, r.nv))
    Jc[:, r.idx_va] = [[1.0], [0.0], [0.0]]
    Jc[:, r.idx_vp] = Jp
    return Jc


def test_passive_maps_rank_test_is_relative_to_max_of_1_and_the_largest(robots):
    """Hand-built passive Jacobians, |R_ii| (or sigma) of 4 and 4e-9: refused at 1e-9 of 4 (inclusive);
    of 1.5 and 1.8e-9: kept (1e-9 of max(1.5, 1)); of 0.5 and 1.1e-9: kept (1e-9 of max(0.5, 1))."""
    f, i = robots["fourbar"], robots["idle"]  # passive: coupler, rocker (and the idle spin)
    for big, small, refused in ((4.0, 4e-9, True), (1.5, 1.8e-9, False), (0.5, 1.1e-9, False), (0.5, 1e-10, True)):
        Jp = np.array([[big, 0.0], [0.0, small], [0.0, 0.0]])
        for r, J in ((f, Jp), (i, np.c_[Jp, np.zeros(3)])):
            Jc = _passive_jacobian(r, J)
            if refused:
                with pytest.raises(SingularityError):
                    K.passive_map(r, Jc)
            else:
                Kp = K.passive_map(r, Jc)
                np.testing.assert_allclose(Kp[:2, 0], [-1.0 / big, 0.0], atol=1e-15)
    # J_c's singular values: about 4.1 and 2e-9 (below 1e-9 of 4.1): rank 1, mobility 2
    with pytest.raises(SingularityError, match=re.escape("fourbar: passive-joint Jacobian rank-deficient (min/max |R_ii| "
                                                         "= 5.00e-10): parallel (type-II) singularity; mobility 2 for 1 "
                                                         "actuators (0 idle internal DOF(s) at home: "
                                                         "`kinematics.idle_dofs`)") + "$"):
        K.passive_map(f, _passive_jacobian(f, [[4.0, 0.0], [0.0, 2e-9], [0.0, 0.0]]))
    with pytest.raises(SingularityError, match=re.escape("(min/max |R_ii| = 2.00e-10)")):
        K.passive_map(f, _passive_jacobian(f, [[0.5, 0.0], [0.0, 1e-10], [0.0, 0.0]]))
    with pytest.raises(SingularityError, match=re.escape("idle: passive-joint Jacobian rank-deficient beyond its 1 idle "
                                                         "DOF(s) (sigma = 2.00e-09): parallel (type-II) singularity")):
        K.passive_map(i, _passive_jacobian(i, [[4.0, 0.0, 0.0], [0.0, 2e-9, 0.0], [0.0, 0.0, 0.0]]))


def test_the_conditions_of_a_robot_with_an_idle_dof(robots):
    """Type I: the disk's spin moves no task coordinate, the actuated Jacobian is the four-bar's. Type II at
    the long base's singularity: named the rocker (the spin's zero column left out)."""
    r, f = robots["idle"], robots["fourbar"]
    q = _fourbar_q(1.1)
    assert K.refuse_singular(r, r.create_data(), np.r_[q, 0.3], "I", "w") == \
        pytest.approx(K.refuse_singular(f, f.create_data(), q, "I", "w"), rel=1e-12)
    r = robots["long_idle"]
    qs = np.r_[_fourbar_q(_long_type_ii(), ground=1.6), 0.3]
    with pytest.raises(SingularityError, match=re.escape("long_idle: w: parallel (type-II) singularity, condition "
                                                         "number ") + r"[\d.]+e\+1\d > 1e\+06 \(kinematics\.MAX_"
                                                                      r"CONDITION\) at joint 'rocker_joint'$"):
        K.refuse_singular(r, r.create_data(), qs, "II", "w")
