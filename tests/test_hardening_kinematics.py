"""Forward kinematics keeps its assembly mode, and closures honour both anchors' rpy (issue 11)."""
import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, kinematics as K

GROUND, CRANK, COUPLER, ROCKER = 1.0, 0.3, 1.0, 0.8  # models/fourbar/params.yaml [m]


def _ry(a, v):
    """R_y(a) v in the xz plane (the four-bar's joint axes are y)."""
    return np.array([np.cos(a) * v[0] + np.sin(a) * v[2], v[1], -np.sin(a) * v[0] + np.cos(a) * v[2]])


def _side(A, D, P):
    """+1 / -1: the side of the line crank tip A -> rocker pivot D on which the joint P lies: the assembly mode."""
    return np.sign(np.cross(D - A, P - A)[1])


def _closed_form_joint(theta, side):
    """The coupler-rocker joint P at crank angle theta on assembly mode `side` (intersection of two circles)."""
    A, D = _ry(theta, [CRANK, 0, 0]), np.array([GROUND, 0.0, 0.0])
    d = np.linalg.norm(D - A)
    a = (COUPLER ** 2 - ROCKER ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(COUPLER ** 2 - a ** 2)
    u = (D - A) / d
    n = np.array([-u[2], 0.0, u[0]])  # u turned by 90 degrees in the xz plane
    for P in (A + a * u + h * n, A + a * u - h * n):
        if _side(A, D, P) == side:
            return A, D, P


def _joint_from_model(r, rd, q):
    pin.forwardKinematics(r.model, rd.data, q)
    return rd.data.oMi[r.model.getJointId("rocker_joint")].act(np.array([ROCKER, 0.0, 0.0]))


def test_forward_kinematics_from_a_new_data_stays_on_the_home_assembly_mode():
    """Crank angles all around, each from a new RobotData: the rocker is the closed form's on the home
    configuration's side (before: a crank 2 rad from home landed on the mirrored mode)."""
    r = pd.load("fourbar")
    rd = r.create_data()
    home = closure.solve_closure(r, rd, r.q_home)
    A, D = _ry(home[r.idx_qa[0]], [CRANK, 0, 0]), np.array([GROUND, 0.0, 0.0])
    side = _side(A, D, _joint_from_model(r, rd, home))
    for theta in np.linspace(-np.pi, np.pi, 13):
        rd = r.create_data()
        x, q = K.forward_kinematics(r, rd, [theta])
        assert np.abs(closure.residual(r, rd, q)).max() < 1e-10
        _, _, P = _closed_form_joint(theta, side)
        np.testing.assert_allclose(_joint_from_model(r, rd, q), P, atol=1e-9, err_msg=f"crank {theta:.3f} rad")
        np.testing.assert_allclose(rd.q_warm, q)  # the next solve starts from here


def test_forward_kinematics_keeps_the_assembly_mode_of_its_start():
    """Started on the other mode (q_guess), FK stays on it: the branch is the start's, not the home's."""
    r = pd.load("fourbar")
    rd = r.create_data()
    home = closure.solve_closure(r, rd, r.q_home)
    A, D = _ry(home[r.idx_qa[0]], [CRANK, 0, 0]), np.array([GROUND, 0.0, 0.0])
    side = _side(A, D, _joint_from_model(r, rd, home))
    mirrored = home.copy()
    _, _, P = _closed_form_joint(home[r.idx_qa[0]], -side)
    # the mirrored configuration from its closure point: the rocker angle of P, the coupler angle of P - A
    phi = np.arctan2(-(P - D)[2], (P - D)[0])
    theta = home[r.idx_qa[0]]
    psi = np.arctan2(-(P - A)[2], (P - A)[0]) - theta
    mirrored[r.joint_q_index("rocker_joint")], mirrored[r.joint_q_index("coupler_joint")] = phi, psi
    assert np.abs(closure.residual(r, rd, mirrored)).max() < 1e-12
    for target in (theta + 1.5, theta - 2.5):
        _, q = K.forward_kinematics(r, r.create_data(), [target], q_guess=mirrored)
        np.testing.assert_allclose(_joint_from_model(r, rd, q), _closed_form_joint(target, -side)[2], atol=1e-9)


# --- closures with rotated anchors ----------------------------------------------------------------------------
FOURBAR = (pd.registry.urdf_dir() / "fourbar.urdf").read_text()


def _with_closure(ctype, rpy1, xyz1, rpy2, xyz2):
    import re
    num = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
    closure_el = (f'<loop_closure name="loop" type="{ctype}">'
                  f'<link1 link="coupler" rpy="{num(rpy1)}" xyz="{num(xyz1)}"/>'
                  f'<link2 link="rocker" rpy="{num(rpy2)}" xyz="{num(xyz2)}"/></loop_closure>')
    text, n = re.subn(r"<loop_closure .*?</loop_closure>", closure_el, FOURBAR, flags=re.S)
    assert n == 1
    return pd.robot.robot_from_text(text, f"fourbar with a rotated {ctype} closure")


@pytest.mark.parametrize("ctype", ["weld", "revolute"])
def test_closure_anchors_use_their_own_rpy(ctype):
    """At a configuration q chosen freely, the anchor of link2 is made to coincide with a rotated anchor
    of link1 by tree kinematics alone (Pinocchio's placements of the two links; no closure code): the
    closure residual is zero there, and not when link2 is given link1's rpy."""
    model = pin.buildModelFromXML(FOURBAR)
    data = model.createData()
    q = np.array([0.4, -0.7, 1.9])  # crank, coupler, rocker [rad]: not closed as a four-bar, nor needed
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    frame = lambda link: data.oMf[model.getFrameId(link, pin.FrameType.BODY)]  # noqa: E731
    rpy1, xyz1 = (0.3, -0.5, 1.1), (0.9, 0.05, -0.02)
    world = frame("coupler") * pin.SE3(pin.rpy.rpyToMatrix(*rpy1), np.array(xyz1))
    local2 = frame("rocker").inverse() * world
    rpy2, xyz2 = tuple(pin.rpy.matrixToRpy(local2.rotation)), tuple(local2.translation)
    assert np.abs(np.subtract(rpy2, rpy1)).max() > 0.3  # the two anchors' rpy differ
    r = _with_closure(ctype, rpy1, xyz1, rpy2, xyz2)
    rd = r.create_data()
    assert np.abs(closure.residual(r, rd, q)).max() < 1e-12
    swapped = _with_closure(ctype, rpy1, xyz1, rpy1, xyz2)  # link2 with link1's rpy
    assert np.abs(closure.residual(swapped, swapped.create_data(), q)).max() > 1e-2
