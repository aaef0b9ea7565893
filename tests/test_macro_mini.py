"""The macro-mini robot (example-robot-data's Panda on the Gough-Stewart): composition from the
installed package, redundancy resolution, the arm's reaction in the leg forces, the experiment."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K, packages, registry
from parallel_dyn.cases.hexapod_panda import experiment as E, reaction, redundancy as R


@pytest.fixture(scope="module")
def hybrid():
    r = pd.load("hexapod_panda")
    rd = r.create_data()
    q0 = closure.solve_closure(r, rd, r.q_home)
    return r, rd, q0


def test_composed_from_the_installed_package_not_copied(hybrid):
    r, _, _ = hybrid
    entry = registry.get("hexapod_panda")
    assert entry.urdf is None and entry.packages == ("example-robot-data",)
    assert not (registry.urdf_dir() / "hexapod_panda.urdf").exists()
    text = entry.xacro.read_text()
    assert "panda_link1" not in text and "$(arg example_robot_data)/robots/panda_description" in text
    assert r.n_act == 15 and r.nc == 18 and r.task.link == "panda_hand_tcp"
    erd = str(packages.share_dir("example-robot-data"))
    meshes = [g.meshPath for g in r.visual_model.geometryObjects if g.meshPath.endswith(".dae")]
    assert len(meshes) == 11 and all(m.startswith(erd) for m in meshes)  # the arm's meshes, from the package


def test_redundancy_meets_both_tasks_and_keeps_posture(hybrid):
    r, rd, q0 = hybrid
    x0, p0 = K.task_pose(r, rd, q0), R.platform_pose(r, rd, q0)
    dx, dp = np.array([0.04, -0.02, 0.03, 0.05, -0.03, 0.1]), np.array([0.03, 0.02, -0.04, 0.02, 0.03, -0.05])
    q = R.resolve(r, rd, x0 + dx, p0 + dp, q0)
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-9
    assert np.abs(K.task_error(r, K.task_pose(r, rd, q), x0 + dx)).max() < 1e-9
    assert np.abs(R.platform_pose(r, rd, q) - (p0 + dp)).max() < 1e-8
    assert np.abs(q[r.idx_qa[13:]] - q0[r.idx_qa[13:]]).max() < 1e-9  # fingers: only the posture task moves them
    x_fk, _ = K.forward_kinematics(r, rd, q[r.idx_qa], q_guess=q0)  # the core's FK of the 15 actuators
    assert np.abs(K.task_error(r, x_fk, x0 + dx)).max() < 1e-9
    # the remaining self-motion of the arm is at a minimum of the posture error: a null-space step
    # along the self-motion direction cannot reduce it
    _, Jc = closure.residual_and_jacobian(r, rd, q)
    A = np.vstack([Jc, K.task_jacobian(r, rd, q, kinematics_done=True),
                   R._pose_error_and_jacobian(r, rd, r.frame_id("platform"), p0 + dp)[1]])
    N = np.linalg.svd(A)[2][np.linalg.matrix_rank(A, 1e-8):]
    e3 = (q[r.idx_qa] - r.q_home[r.idx_qa])
    grad = N[:, r.idx_va] @ e3
    assert np.abs(grad).max() < 1e-6


def test_leg_forces_carry_the_arm_reaction(hybrid):
    """Combined closed-chain ID against: RNEA of the arm alone on a free-flyer base (its base wrench
    and joint torques) + ID of the Gough-Stewart alone with that wrench mapped by J_V^T."""
    r, rd, q0 = hybrid
    x0, p0 = K.task_pose(r, rd, q0), R.platform_pose(r, rd, q0)
    q = R.resolve(r, rd, x0 + [0.05, 0.02, 0, 0, 0, 0], p0 + [0.03, 0, -0.05, 0.05, 0, 0.1], q0)
    rng = np.random.default_rng(0)
    v = K.velocity_map(r, rd, q) @ rng.normal(size=r.n_act)
    a = K.complete_acceleration(r, rd, q, v, rng.normal(size=r.n_act))
    tau = D.inverse_dynamics(r, rd, q, v, a).tau_a
    split = reaction.Split(r)
    assert np.abs(tau - split.inverse_dynamics(q, v, a)).max() < 1e-9 * np.abs(tau).max()
    # the arm's reaction matters: the hexapod alone (no wrench) is far off
    w, _ = split.arm_base_wrench(q, v, a)
    assert np.abs(tau[:6] - split.leg_forces(q, v, a, np.zeros(6))).max() > 10.0
    assert abs(w[2] - 9.81 * sum(I.mass for I in split.arm.inertias)) < 100.0  # about the arm's weight, plus dynamics


def test_macro_mini_tracks_the_tool_while_the_hexapod_compensates(hybrid):
    """40 ms of a fast 3 Hz base motion (56 mm by the end): the tool stays on its world path either way; the
    platform holds still in the world only when the hexapod compensates, and the arm then moves less."""
    r, _, _ = hybrid
    s = E.Setup(base_amplitude=(0.06, 0.04, 0.04), base_frequency=3.0, substeps=2)
    res = {m: E.run(0.04, m, s, robot=r)["metrics"] for m in E.MODES}
    hx, arm = res["hexapod"], res["arm"]
    moved = np.linalg.norm(E.base_motion(s, 0.04)[0]) * 1e3
    assert moved > 50  # the ground moved that much [mm]
    assert hx["tool_error_max_mm"] < 0.05 * moved and arm["tool_error_max_mm"] < 0.05 * moved
    assert hx["platform_world_motion_max_mm"] < 0.05 * moved < 0.9 * moved < arm["platform_world_motion_max_mm"]
    assert arm["arm_joint_range_rad"] > 2 * hx["arm_joint_range_rad"]


def test_report_section_with_the_arms_meshes(tmp_path):
    from parallel_dyn import report
    index = report.reproduce_all(tmp_path, experiments=["macro-mini"], durations={"macro-mini": 0.02}, progress=False)
    html = index.read_text()
    assert "compensated by" in html and "macro_mini/macro_mini.png" in html
    page = (tmp_path / "macro_mini" / "animation_macro_mini.html").read_text()
    assert "panda_link7" in page or len(page) > 5_000_000  # the arm's meshes are inlined in the page
    import json
    data = json.loads((tmp_path / "report.json").read_text())["experiments"]["macro_mini"]
    assert data["hexapod"]["duration_s"] == 0.02 and data["arm"]["tool_error_max_mm"] < 0.05
