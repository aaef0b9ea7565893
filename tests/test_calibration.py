"""Kinematic calibration of U-P-S robots (parallel_dyn.identification.calibration), checked against
things it does not compute itself: the toolkit's own inverse kinematics (frames, the pose convention, the
written robot file), finite differences (the analytic Jacobian), a "true" robot it never sees (the
estimate, the pose error on other poses) and the measurement noise drawn (the noise floor)."""
import json

import numpy as np
import pytest
from lxml import etree

import parallel_dyn as pd
from parallel_dyn import kinematics as K
from parallel_dyn.cli import main
from parallel_dyn.errors import InputError
from parallel_dyn.identification import calibration as C
from parallel_dyn.robot import load_urdf, robot_from_text

NAME = "gough_stewart"
NOISE = C.Noise()  # 0.01 mm per axis, 0.005 deg per axis, exact readings


@pytest.fixture(scope="module")
def legs():
    return C.ups_legs(pd.load(NAME))


@pytest.fixture(scope="module")
def setup(legs):
    """50 planned poses, a true robot 1.5 mm off the nominal one, its measurements and the calibration."""
    plan = C.plan(legs, 50, pool=300, seed=0)
    truth = C.true_geometry(legs.nominal, 1.5e-3, seed=1)
    meas = C.synthesize(truth, plan.poses, NOISE, seed=2)
    return plan, truth, meas, C.calibrate(legs, meas, NOISE)


def _box(legs, n, seed):
    c, h = (np.asarray(v, float) for v in legs.robot.workspace_box)
    return c + h * np.random.default_rng(seed).uniform(-1, 1, (n, 6))


def test_the_closed_form_legs_are_the_toolkits_inverse_kinematics(legs):
    """The nominal geometry read off the model, the pose convention (pin.rpy, the task coordinates) and
    the platform frame (the task frame): the readings equal kinematics.inverse_kinematics' leg positions,
    also for a task frame moved and turned on the platform (d_i is then in that frame)."""
    rd = legs.robot.create_data()
    X = _box(legs, 3, seed=4)
    for x in X:
        assert np.abs(legs.nominal.readings(x)[0] - K.inverse_kinematics(legs.robot, rd, x)[0]).max() < 1e-9
    root = etree.fromstring(legs.robot.urdf_text.encode())
    task = root.find("task")
    del task.attrib["link"]
    task.set("frame", "tcp")
    etree.SubElement(root, "frame", name="tcp", link="platform", xyz="0.1 -0.05 0.2", rpy="0.1 0.2 0.3")
    tcp = robot_from_text(etree.tostring(root, encoding="unicode"), "tcp variant")
    g, rd = C.ups_legs(tcp).nominal, tcp.create_data()
    assert np.abs(g.d - legs.nominal.d).max() > 0.05  # the points are read in the new frame
    for x in X:
        assert np.abs(g.readings(x)[0] - K.inverse_kinematics(tcp, rd, x)[0]).max() < 1e-9


def test_the_analytic_jacobian_is_the_residuals_derivative(legs):
    truth = C.true_geometry(legs.nominal, 2e-3, seed=5)
    meas = C.synthesize(truth, _box(legs, 4, seed=6), NOISE, seed=7)
    theta = truth.vector()
    r, J = C.ik_residual(truth, meas)
    h = 1e-6
    fd = np.column_stack([(C.ik_residual(truth.with_vector(theta + h * e), meas)[0]
                           - C.ik_residual(truth.with_vector(theta - h * e), meas)[0]) / (2 * h)
                          for e in np.eye(len(theta))])
    assert np.abs(J - fd).max() < 1e-8
    assert np.abs(J).max() > 0.5 and np.count_nonzero(J) == len(r) * 7  # each residual sees its leg's 7


def test_noise_free_measurements_give_the_true_geometry(legs, setup):
    plan, truth, _, _ = setup
    exact = C.synthesize(truth, plan.poses, C.Noise(0.0, 0.0), seed=0)
    cal = C.calibrate(legs, exact, C.Noise(1e-9, 1e-9))
    assert np.abs(cal.geometry.vector() - truth.vector()).max() < 1e-9  # [m]


def test_the_calibration_recovers_the_true_geometry_within_its_predicted_sigma(setup):
    """0.01 mm / 0.005 deg pose noise, 50 planned poses: all 42 parameters within 0.05 mm of the truth
    (the issue's target), each within 4 of its own standard deviations, which are at most 0.025 mm; the
    declared noise explains the residual (noise factor near 1)."""
    _, truth, _, cal = setup
    err = np.abs(cal.geometry.vector() - truth.vector())
    assert cal.sigma.max() < 0.025e-3
    assert np.all(err < 4 * cal.sigma), (err / cal.sigma).max()
    assert err.max() < 0.05e-3, err.max()  # measured: 0.025 mm (seeds 0-4 of the truth: 0.032 mm at most)
    assert 0.8 < cal.noise_factor < 1.25
    assert np.abs(truth.vector() - cal.legs.nominal.vector()).max() > 1.4e-3  # the nominal was 1.5 mm off


def test_pose_error_after_calibration_is_the_noise_floor(legs, setup):
    """On 50 other poses in the workspace box: the pose the readings give on the calibrated geometry is
    as far from the measured pose as the measurement noise itself (RMS), the nominal's a hundred times
    farther."""
    _, truth, _, cal = setup
    X = _box(legs, 50, seed=8)
    other = C.synthesize(truth, X, NOISE, seed=9)
    floor = np.sqrt(np.mean(np.sum((other.poses[:, :3] - X[:, :3]) ** 2, axis=1)))
    v = cal.validate(other)
    assert v["pose_rms_mm_after"] < 1.25 * floor / C.MM
    assert v["pose_rms_mm_before"] > 50 * v["pose_rms_mm_after"]
    assert v["orientation_rms_deg_after"] < 1.25 * np.degrees(NOISE.orientation) * np.sqrt(3)
    assert cal.after[0] < 1.25 * floor and cal.before[0] > 50 * cal.after[0]  # the fit poses too


def test_the_calibrated_file_loads_and_its_ik_gives_the_true_robots_readings(legs, setup, tmp_path):
    _, truth, _, cal = setup
    path = C.write_calibrated(legs, cal.geometry, tmp_path / "calibrated.urdf", note="test")
    robot = load_urdf(path)
    back = C.ups_legs(robot).nominal
    assert np.abs(back.a - cal.geometry.a).max() < 1e-12 and np.abs(back.d - cal.geometry.d).max() < 1e-12
    assert np.abs(back.s - cal.geometry.offset).max() < 1e-12  # the offsets are in its S points
    rd, rd0 = robot.create_data(), legs.robot.create_data()
    for x in _box(legs, 4, seed=10):
        qa = K.inverse_kinematics(robot, rd, x)[0]
        assert np.abs(qa - truth.readings(x)[0]).max() < 0.03e-3  # what the true robot's encoders read
        assert np.abs(K.inverse_kinematics(legs.robot, rd0, x)[0] - truth.readings(x)[0]).max() > 1e-3
    exact = load_urdf(C.write_calibrated(legs, truth, tmp_path / "truth.urdf"))  # the writer itself: exact
    x = _box(legs, 1, seed=11)[0]
    assert np.abs(K.inverse_kinematics(exact, exact.create_data(), x)[0] - truth.readings(x)[0]).max() < 1e-9


def test_planned_poses_observe_more_than_random_ones(legs, setup):
    plan = setup[0]
    random = C.observability(legs, _box(legs, 50, seed=12))
    assert plan.observability.index > 1.3 * random.index  # O1, what the plan maximises
    assert plan.observability.condition < random.condition / 2 and not plan.observability.unidentifiable
    assert plan.observability.sigma.max() < 0.5 * random.sigma.max()
    assert np.abs(plan.readings - legs.nominal.readings(plan.poses)).max() < 1e-12


def test_poses_at_one_point_leave_the_parameters_unidentified(legs, tmp_path, capsys):
    """Twenty measurements of one pose (noise only between them): the Jacobian is rank-deficient to within
    the noise, and calibration names the parameters it cannot find instead of returning them."""
    c = np.asarray(legs.robot.workspace_box[0], float)
    meas = C.synthesize(legs.nominal, np.repeat(c[None], 20, axis=0), NOISE, seed=13)
    obs = C.observability(legs, meas.poses)
    assert len(obs.unidentifiable) == 42 and obs.condition > 1e5
    with pytest.raises(InputError, match=r"42 of 42 parameters are not identifiable .* a1\.x"):
        C.calibrate(legs, meas)
    path = C.write_poses(tmp_path / "one.csv", meas.poses, meas.legs)
    assert main(["calibrate", NAME, "--measurements", str(path), "--out", str(tmp_path / "x.urdf")]) == 2
    err = capsys.readouterr().err
    assert "not identifiable" in err and "offset6" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.urdf").exists()


def test_calibrate_command_json_and_plan(legs, setup, tmp_path, capsys):
    plan, _, meas, cal = setup
    path = C.write_poses(tmp_path / "m.csv", meas.poses, meas.legs)
    out = tmp_path / "cal.urdf"
    assert main(["calibrate", NAME, "--measurements", str(path), "--out", str(out), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert {"a", "d", "leg_offset", "pose_rms_mm_before", "pose_rms_mm_after", "condition", "singular_values",
            "observability_index", "unidentifiable", "sigma_mm"} <= set(j)
    assert np.shape(j["a"]) == (6, 3) and np.shape(j["d"]) == (6, 3) and np.shape(j["leg_offset"]) == (6,)
    assert np.abs(np.array(j["a"]) - cal.geometry.a).max() < 1e-12
    assert np.abs(np.array(j["leg_offset"]) - cal.geometry.offset).max() < 1e-12
    assert j["pose_rms_mm_after"] < 0.03 < 1 < j["pose_rms_mm_before"] and len(j["singular_values"]) == 42
    assert load_urdf(out).name == NAME
    poses = tmp_path / "poses.csv"
    assert main(["calibrate", NAME, "--plan", "12", "--pool", "60", "--out", str(poses), "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["poses"] == 12 and p["observability_index"] > 0
    back = C.read_measurements(poses, 6)
    assert len(back) == 12 and np.abs(back.legs - legs.nominal.readings(back.poses)).max() < 1e-12


BAD = [
    ("missing", lambda rows: [r[:-1] for r in rows], "missing column(s) yaw"),
    ("nan", lambda rows: rows[:3] + [rows[3][:8] + ["nan"] + rows[3][9:]] + rows[4:], "line 4, column z: 'nan' is not a finite number"),
    ("few", lambda rows: rows[:5], "4 poses; calibration needs at least 8"),
    ("stroke", lambda rows: rows[:2] + [["9.0"] + rows[2][1:]] + rows[3:], "line 3, column l1: the reading 9 m"),
    ("degrees", lambda rows: rows[:6] + [rows[6][:11] + ["20.0"]] + rows[7:], "line 7: the pose needs leg"),
]


@pytest.mark.parametrize("kind, edit, message", BAD, ids=[b[0] for b in BAD])
def test_bad_measurement_files_are_refused_in_one_line(legs, setup, tmp_path, capsys, kind, edit, message):
    meas = setup[2]
    path = C.write_poses(tmp_path / "m.csv", meas.poses[:20], meas.legs[:20])
    rows = [line.split(",") for line in path.read_text().splitlines()]
    path.write_text("\n".join(",".join(r) for r in edit(rows)) + "\n")
    assert main(["calibrate", NAME, "--measurements", str(path), "--out", str(tmp_path / "x.urdf")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and str(path) in err and len(err.splitlines()) == 1, err


def test_a_robot_that_is_not_ups_is_refused(tmp_path, capsys):
    assert main(["calibrate", "delta", "--plan", "10", "--out", str(tmp_path / "p.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("parallel-dyn calibrate: error: delta: not a U-P-S platform") and len(err.splitlines()) == 1
