"""Numerical refusals at one stated bound (issue 27, item 3): the task-space model, IK and FK refuse
(SingularityError) or, when the caller asks, warn when the condition number exceeds
kinematics.MAX_CONDITION; the message names the robot, the condition number and the joint.

Near a type-I singularity the four-bar's 1 x 1 actuated Jacobian vanishes linearly with the crank's
distance d from its dead point, so its scale-aware condition is ~0.94 / d: 9.4e5 at d = 1e-6 rad,
1.9e8 at 5e-9 rad; the Wide-Open's leg 1 above its base point likewise (6.8e5 at 1e-5 m).
"""
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K

sys.path.insert(0, str(Path(__file__).parent))
from test_kinematics import _fourbar_dead_point  # noqa: E402


@pytest.fixture(scope="module")
def dead_point():
    r = pd.load("fourbar")
    rd = r.create_data()
    theta, q, _ = _fourbar_dead_point(r, rd)
    return r, rd, theta, q


def near(dead_point, d):
    """The four-bar's configuration d [rad] of crank from its dead point, and its scaled condition."""
    r, rd, theta, q = dead_point
    _, qn = K.forward_kinematics(r, rd, [theta + d], q_guess=q)
    return qn, K.singularity_measures(r, rd, qn)["cond_actuated_scaled"]


def test_the_bound_is_one_constant():
    assert K.MAX_CONDITION == 1e6
    assert D.TASK_MODEL_MAX_COND == K.MAX_CONDITION
    assert K.check_singularity.__defaults__ == (K.WARN_CONDITION, K.MAX_CONDITION)


@pytest.mark.parametrize("d", [5e-9, -5e-9])
def test_task_model_refuses_the_four_bar_5e_9_from_its_dead_point(dead_point, d):
    r, rd, _, _ = dead_point
    q, cond = near(dead_point, d)
    assert cond > 1e7
    with pytest.raises(pd.SingularityError, match=r"fourbar: task-space model: serial \(type-I\) singularity, "
                                                  r"scale-aware condition number .* > 1e\+06 .* at joint 'crank_joint'"):
        D.task_model(r, rd, q, np.zeros(r.nv))


def test_task_model_ik_and_check_singularity_at_the_boundary(dead_point):
    """10 % inside the bound everything answers (check_singularity warns); 10 % beyond it all refuse."""
    r, rd, _, q_dead = dead_point
    q_in, c_in = near(dead_point, 1.1e-6)
    q_out, c_out = near(dead_point, 0.9e-6)
    assert 0.8e6 < c_in < K.MAX_CONDITION < c_out < 1.2e6
    D.task_model(r, rd, q_in, np.zeros(r.nv))
    x_in = K.task_pose(r, rd, q_in)
    K.inverse_kinematics(r, rd, x_in, q_guess=q_in)
    with pytest.warns(K.SingularityWarning, match="near a serial"):
        K.check_singularity(r, rd, q_in)
    with pytest.raises(pd.SingularityError, match="task-space model"):
        D.task_model(r, rd, q_out, np.zeros(r.nv))
    with pytest.raises(pd.SingularityError, match=r"fourbar: serial \(type-I\) singularity: condition number "
                                                  r".* at joint 'crank_joint'"):
        K.check_singularity(r, rd, q_out)


def test_ik_refuses_or_warns_naming_the_leg_joint_that_locks():
    """The Wide-Open with leg 1's platform point 1e-6 m from above its base point: its azimuth motor
    is idle (condition 6.8e6); 1e-5 m away (6.8e5) IK answers."""
    from parallel_dyn.cases.wide_open import analytic as A
    r = pd.load("wide_open")
    rd = r.create_data()
    g = A.geometry()
    x1 = np.array([g.B[0, 0] - g.P[0, 0], 0.0, 0.35, 0.0, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        K.inverse_kinematics(r, rd, x1 - [1e-5, 0, 0, 0, 0, 0])
    x = x1 - [1e-6, 0, 0, 0, 0, 0]
    with pytest.raises(pd.SingularityError, match=r"wide_open: inverse kinematics of pose .*: serial \(type-I\) "
                                                  r"singularity, condition number 6\.\d+e\+06 > 1e\+06 .* "
                                                  r"at joint 'leg1_azimuth'"):
        K.inverse_kinematics(r, rd, x)
    with pytest.warns(K.SingularityWarning, match="leg1_azimuth"):
        qa, q = K.inverse_kinematics(r, rd, x, singular="warn")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        qa2, _ = K.inverse_kinematics(r, rd, x, q_guess=q, singular="ignore")
    np.testing.assert_allclose(qa2, qa, atol=1e-9)
    with pytest.raises(pd.InputError, match="singular must be"):
        K.inverse_kinematics(r, rd, x, singular="maybe")


def test_fk_refuses_a_type_ii_singularity():
    """The Wide-Open at its parallel singular yaw (its passive Jacobian loses rank): FK refuses it,
    naming a passive joint; away from it FK answers."""
    from parallel_dyn.cases.wide_open import analytic as A
    from parallel_dyn.cases.wide_open.workspace_experiment import parallel_singular_yaw_deg
    r = pd.load("wide_open")
    rd = r.create_data()
    y2 = np.radians(parallel_singular_yaw_deg())
    q_far = K.inverse_kinematics(r, rd, [0, 0, 0.35, 0, 0, 0.9 * y2])[1]
    qa = A.inverse_kinematics(np.array([0, 0, 0.35, 0, 0, y2]), check_limits=False)
    passive = {K.velocity_names(r)[i].split("[")[0] for i in r.idx_vp}
    with pytest.raises(pd.SingularityError, match=r"wide_open: forward kinematics of qa = .*: parallel \(type-II\) "
                                                  r"singularity, condition number .* at joint '([\w\[\]]+)'") as info:
        K.forward_kinematics(r, rd, qa, q_guess=q_far)
    assert str(info.value).rsplit("'", 2)[1].split("[")[0] in passive
    K.forward_kinematics(r, rd, q_far[r.idx_qa], q_guess=q_far)
