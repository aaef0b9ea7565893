"""MJCF export of full inertia tensors (issue 11): every committed model's inertias are diagonal, so a
swap of products of inertia in the exporter went unseen. Here a Gough-Stewart with a non-diagonal
platform inertia and a leg cylinder whose principal axes are rotated (inertial origin rpy)."""
import re

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import kinematics as K, mjcf

mujoco = pytest.importorskip("mujoco", reason="MuJoCo not installed: pip install mujoco (test extra)")

PLATFORM = dict(ixx=0.08, iyy=0.05, izz=0.11, ixy=0.01, ixz=-0.02, iyz=0.005)  # [kg m^2], positive definite


@pytest.fixture(scope="module")
def skewed():
    text = (pd.registry.urdf_dir() / "gough_stewart.urdf").read_text()
    attrs = " ".join(f'{k}="{v}"' for k, v in PLATFORM.items())
    text, n1 = re.subn(r'(<link name="platform">\s*<inertial>.*?)<inertia [^>]*/>', rf"\1<inertia {attrs}/>", text,
                       count=1, flags=re.S)
    text, n2 = re.subn(r'(<link name="leg1_cyl">\s*<inertial>\s*)<origin rpy="0 0 0" xyz="0.25 0 0"/>(.*?)<inertia [^>]*/>',
                       r'\1<origin rpy="0.3 -0.4 0.9" xyz="0.25 0.01 -0.02"/>\2'
                       r'<inertia ixx="0.002" iyy="0.00625" izz="0.006" ixy="0" ixz="0" iyz="0"/>',
                       text, count=1, flags=re.S)
    assert n1 == n2 == 1
    r = pd.robot.robot_from_text(text, "skewed gough_stewart")
    m, d = mjcf.load_mujoco(r)
    return r, m, d


def test_body_inertias_are_the_pinocchio_tensors(skewed):
    """MuJoCo diagonalises a <inertial fullinertia>: R diag(body_inertia) R^T (R from body_iquat) and
    body_ipos, in the body (= joint) frame, are Pinocchio's inertia about the CoM and its lever."""
    r, m, _ = skewed
    names = mjcf._body_names(r)
    checked = []
    for j in range(1, r.model.njoints):
        I = r.model.inertias[j]
        if I.mass < 1e-6:
            continue
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names[j])
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.body_iquat[b])
        R = R.reshape(3, 3)
        np.testing.assert_allclose(R @ np.diag(m.body_inertia[b]) @ R.T, I.inertia, atol=1e-12, err_msg=names[j])
        np.testing.assert_allclose(m.body_ipos[b], I.lever, atol=1e-12)
        assert m.body_mass[b] == pytest.approx(I.mass, rel=1e-12)
        checked.append(names[j])
    platform = r.model.inertias[r.model.frames[r.frame_id("platform")].parentJoint].inertia
    np.testing.assert_allclose([platform[0, 1], platform[0, 2], platform[1, 2]], [0.01, -0.02, 0.005])
    assert {"platform", "leg1_cyl"} <= set(checked)


def test_mass_matrix_with_products_of_inertia_equals_crba(skewed):
    """mj_fullM = T^T crba T at a tilted closed pose, where the platform turns about all three axes."""
    from test_mjcf import full_mass_matrix, set_state
    r, m, d = skewed
    rd = r.create_data()
    q = K.inverse_kinematics(r, rd, [-1.45, 0.05, 1.05, 0.2, -0.15, 0.3])[1]
    set_state(r, m, d, q)
    T = mjcf.velocity_transform(r, q, m)
    M = pin.crba(r.model, rd.data, q)
    M = np.triu(M) + np.triu(M, 1).T
    Mp = T.T @ M @ T
    assert np.abs(full_mass_matrix(m, d) - Mp).max() < 1e-7 * np.abs(Mp).max()
