"""Bad input, table-driven (issue 11): one row a case, over the command line and the API.

A CLI row asserts exit code 2, one line on stderr, no traceback, and the words of the message; an API
row asserts the ParallelDynError subclass and the words. Rows that need a process of their own
(signals, pipes, two studies at once) are at the end.
"""
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import build, registry
from parallel_dyn import controllers as ctl
from parallel_dyn import simulation as S
from parallel_dyn.cli import main
from parallel_dyn.errors import DescriptionError, InputError, NativeBuildError, ParallelDynError

FOURBAR = (registry.urdf_dir() / "fourbar.urdf").read_text()


def _mutate(pattern, repl, text=FOURBAR):
    new = re.sub(pattern, repl, text, count=1, flags=re.S)
    assert new != text, pattern
    return new


def _inertia(link, values):
    """The fourbar URDF with `link`'s <inertia> attributes replaced (ixx iyy izz ixy ixz iyz)."""
    ixx, iyy, izz, ixy, ixz, iyz = values
    return _mutate(rf'(<link name="{link}">.*?)<inertia [^>]*/>',
                   rf'\1<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>')


# --- invalid physics in a URDF: (id, URDF text, words of the message) --------------------------------------
URDF_ROWS = [
    ("negative mass", _mutate(r'(<link name="coupler">.*?<mass value=")[^"]*', r"\g<1>-1.0"),
     "<link name='coupler'>: negative mass -1 kg"),
    ("nan mass", _mutate(r'(<link name="crank">.*?<mass value=")[^"]*', r"\g<1>nan"),
     "<link name='crank'>/<inertial>/<mass> value: expected finite"),
    ("inf mass", _mutate(r'(<link name="rocker">.*?<mass value=")[^"]*', r"\g<1>inf"),
     "<link name='rocker'>/<inertial>/<mass> value: expected finite"),
    ("mass not a number", _mutate(r'(<link name="rocker">.*?<mass value=")[^"]*', r"\g<1>heavy"),
     "<link name='rocker'>/<inertial>/<mass> value: expected 1 number"),
    ("inertial without mass", _mutate(r'(<link name="rocker">.*?)<mass [^>]*/>', r"\1"), "no <mass>"),
    ("zero mass with inertia", _mutate(r'(<link name="rocker">.*?<mass value=")[^"]*', r"\g<1>0"),
     "<link name='rocker'>: mass 0 with a non-zero inertia"),
    ("not PSD", _inertia("coupler", (0.1, 0.1, 0.1, 0.2, 0, 0)), "<link name='coupler'>: inertia is not positive semi-definite"),
    ("negative moment", _inertia("coupler", (-0.1, 0.1, 0.1, 0, 0, 0)), "not positive semi-definite"),
    ("triangle inequality", _inertia("crank", (0.001, 0.001, 0.01, 0, 0, 0)),
     "<link name='crank'>: inertia breaks the triangle inequality"),
    ("nan inertia", _inertia("crank", ("nan", 0.001, 0.001, 0, 0, 0)), "<inertia> ixx: expected finite"),
    ("inf inertial origin", _mutate(r'(<link name="crank">\s*<inertial>\s*<origin rpy="0 0 0" xyz=")[^"]*',
                                    r"\g<1>inf 0 0"), "<link name='crank'>/<inertial>/<origin> xyz"),
    ("nan visual origin", _mutate(r'(<link name="rocker">.*?<visual>\s*<origin rpy=")[^"]*', r"\g<1>0 nan 0"),
     "<link name='rocker'>/<visual>/<origin> rpy: expected finite"),
    ("nan joint origin", _mutate(r'(<joint name="coupler_joint".*?<origin rpy="0 0 0" xyz=")[^"]*', r"\g<1>nan 0 0"),
     "<joint name='coupler_joint'>/<origin> xyz: expected finite"),
    ("zero axis", _mutate(r'(<joint name="rocker_joint".*?<axis xyz=")[^"]*', r"\g<1>0 0 0"),
     "<joint name='rocker_joint'>: joint axis is zero"),
    ("nan axis", _mutate(r'(<joint name="rocker_joint".*?<axis xyz=")[^"]*', r"\g<1>0 nan 0"),
     "<joint name='rocker_joint'>/<axis> xyz: expected finite"),
    ("nan limit", _mutate(r'(<joint name="crank_joint".*?<limit [^>]*lower=")[^"]*', r"\g<1>nan"),
     "<joint name='crank_joint'>/<limit> lower: expected finite"),
    ("inverted limits", _mutate(r'(<joint name="crank_joint".*?<limit [^>]*lower=")[^"]*', r"\g<1>7"),
     "<joint name='crank_joint'>/<limit>: lower 7 > upper 6.28319 (inverted limits)"),
    ("negative effort", _mutate(r'(<joint name="crank_joint".*?<limit [^>]*effort=")[^"]*', r"\g<1>-5"),
     "<joint name='crank_joint'>/<limit>: effort must be >= 0"),    # issue 13: the format's new elements
    ("mimic in a closed chain", _mutate(r'(<joint name="rocker_joint"[^>]*>)', r'\1<mimic joint="crank_joint"/>'),
     "joint(s) ['rocker_joint'] have a <mimic>, which Pinocchio 4.1's constraint algorithms do not support"),
    ("independent_mimic of a plain joint", _mutate(r'(<task )', r'<independent_mimic joints="crank_joint"/>\1'),
     "<independent_mimic>: 'crank_joint' is not a joint with a <mimic>"),
    ("mimic of an unknown joint", _mutate(r'(<joint name="rocker_joint"[^>]*>)', r'\1<mimic joint="nojoint"/>'),
     "<joint name='rocker_joint'> <mimic>: joint='nojoint' is not a joint of this robot"),
    ("closure on an unknown frame", _mutate(r'<link1 link="coupler"', '<link1 frame="nosuch"'),
     "<loop_closure name='loop'>/<link1>: unknown frame 'nosuch'"),
    ("closure link and frame", _mutate(r'<link1 link="coupler"', '<link1 link="coupler" frame="crank_joint"'),
     "<loop_closure name='loop'>/<link1>: give 'link' or 'frame', not both"),
    ("ball of two joints", _mutate(r"<task ", '<spherical_joint name="b" joints="crank_joint coupler_joint"/><task '),
     "<spherical_joint name='b'>: 'joints' must name 3 revolute joints"),
    ("ball not a chain", _mutate(r"<task ", '<spherical_joint name="b" joints="crank_joint coupler_joint rocker_joint"/><task '),
     "<spherical_joint name='b'>: 'rocker_joint' does not follow 'coupler_joint'"),
    ("zero reduction", _mutate(r"<mechanicalReduction>1<", "<mechanicalReduction>0<"),
     "<transmission name='crank_transmission'>/<mechanicalReduction>: must be non-zero"),
    ("two tasks, one name", _mutate(r"<home>", '<task link="rocker" coordinates="x"/><task link="crank" coordinates="x"/><home>'),
     "<task>: duplicate coordinate names"),
    ("negative armature", _mutate(r"<home>", '<armature joint="crank_joint" value="-1"/><home>'),
     "<armature joint='crank_joint'>: value must be >= 0"),
    ("frame named like a link", _mutate(r"<home>", '<frame name="rocker" link="crank"/><home>'),
     "<frame name='rocker'>: a frame needs a name that no link, joint or other frame has"),
]

URDF_ROWS += [
    ("6000-joint chain", _mutate(r"</robot>", "".join(
        f'<link name="x{i}"/><joint name="xj{i}" type="fixed"><parent link="{f"x{i - 1}" if i else "rocker"}"/>'
        f'<child link="x{i}"/></joint>' for i in range(6000)) + "</robot>"),
     "the kinematic tree is 6001 joints deep (root to link 'x5999'); at most 500 are accepted"),
]


@pytest.mark.parametrize("text,words", [r[1:] for r in URDF_ROWS], ids=[r[0] for r in URDF_ROWS])
def test_invalid_physics_refused_at_load(tmp_path, text, words):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(DescriptionError) as e:
        pd.load_urdf(path)
    assert words in str(e.value) and str(path) in str(e.value)
    with pytest.raises(DescriptionError, match=re.escape(words)):  # the text API too
        pd.robot.robot_from_text(text, "text")


def test_massless_links_and_point_masses_load():
    """What is legitimate: no <inertial> (massless bar), mass 0 with zero inertia, a point mass."""
    no_inertial = _mutate(r'(<link name="coupler">\s*)<inertial>.*?</inertial>', r"\1")
    zero = _mutate(r'(<link name="coupler">.*?<mass value=")[^"]*', r"\g<1>0",
                   _inertia("coupler", (0, 0, 0, 0, 0, 0)))
    point = _inertia("coupler", (0, 0, 0, 0, 0, 0))
    for text in (no_inertial, zero, point):
        r = pd.robot.robot_from_text(text, "ok")
        assert r.model.inertias[r.model.getJointId("coupler_joint")].mass in (0.0, 1.0)
    assert pd.load("veloce_simplified").n_act == 4  # massless bars, fixed point-mass links


def _robot_folder(tmp_path, name, params_edit):
    """A copy of the shipped fourbar folder as robot `name` with its params.yaml edited."""
    folder = tmp_path / "robots" / name
    shutil.copytree(registry.models_dir() / "fourbar", folder)
    shutil.copy(registry.models_dir() / "common.xacro", tmp_path / "robots" / "common.xacro")
    (folder / "fourbar.urdf.xacro").rename(folder / f"{name}.urdf.xacro")
    p = folder / "params.yaml"
    p.write_text(params_edit(p.read_text()))
    return folder


@pytest.fixture
def scratch_registry(monkeypatch):
    """Robots registered by a test are forgotten after it (a bad robot would break later listings)."""
    registry.names()  # scanned once, before the snapshot
    monkeypatch.setattr(registry._REGISTRY, "entries", dict(registry._REGISTRY.entries))


def test_build_urdf_command_refuses_a_nan_mass(tmp_path, capsys, scratch_registry):
    folder = _robot_folder(tmp_path, "nanbar_cli", lambda t: t.replace("rocker_mass: {value: 0.8", "rocker_mass: {value: .nan"))
    assert pd.register(folder) == ["nanbar_cli"]
    rc, err = _cli(["build-urdf", "nanbar_cli"], capsys)
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "nanbar_cli.urdf.xacro (xacro output): <link name='rocker'>/<inertial>/<mass> value: expected finite" in err
    assert not (registry.urdf_dir() / "nanbar_cli.urdf").exists()


def test_a_nan_control_period_is_named(tmp_path, scratch_registry):
    from parallel_dyn.studies import simulate
    folder = _robot_folder(tmp_path, "nandt", lambda t: t.replace("control_period: {value: 1.0e-3", "control_period: {value: .nan"))
    pd.register(folder)
    with pytest.raises(DescriptionError, match=r"nandt/params.yaml: control_period must be a finite period > 0 \[s\], got nan"):
        simulate.run("nandt", "pd", "sine", 0.1)


def test_build_urdf_writes_no_nan_mass(tmp_path):
    folder = _robot_folder(tmp_path, "nanbar", lambda t: t.replace("crank_mass: {value: 0.5", "crank_mass: {value: .nan"))
    entry = registry.read_entry(folder, False)[0]
    with pytest.raises(DescriptionError, match=r"nanbar.urdf.xacro \(xacro output\): <link name='crank'>.*finite"):
        build.build_entry(entry)
    with pytest.raises(DescriptionError, match="negative mass"):
        neg = _robot_folder(tmp_path, "negbar", lambda t: t.replace("coupler_mass: {value: 1.0", "coupler_mass: {value: -1.0"))
        build.build_entry(registry.read_entry(neg, False)[0])


# --- API calls: (id, call, exception type, words) ------------------------------------------------------------
def _options(**kw):
    return lambda: S.check_options(S.SimulationOptions(**kw))


def _payload(**kw):
    args = {"time": 0.0, "mass": 1.0, **kw}
    return _options(payload=S.Payload(**args))


API_ROWS = [
    ("payload negative mass", _payload(mass=-1.0), InputError, "payload.mass must be finite and >= 0"),
    ("payload nan mass", _payload(mass=float("nan")), InputError, "payload.mass must be finite"),
    ("payload non-PSD inertia", _payload(inertia=np.diag([0.1, 0.1, -0.1])), InputError,
     "payload: inertia is not positive semi-definite"),
    ("payload triangle", _payload(inertia=np.diag([0.01, 0.01, 0.1])), InputError, "triangle inequality"),
    ("payload nan inertia", _payload(inertia=np.full((3, 3), np.nan)), InputError, "finite 3x3"),
    ("payload nan com", _payload(com=[0, np.nan, 0]), InputError, "payload.com must be 3 finite"),
    ("payload nan time", _payload(time=float("nan")), InputError, "payload.time must be finite"),
    ("substeps 2.7", _options(substeps=2.7), InputError, "SimulationOptions.substeps must be an integer >= 1, got 2.7"),
    ("substeps True", _options(substeps=True), InputError, "substeps must be an integer"),
    ("log_every 0", _options(log_every=0), InputError, "log_every must be an integer >= 1"),
    ("dt_control nan", _options(dt_control=float("nan")), InputError, "dt_control must be a finite period"),
    ("dt_control negative", _options(dt_control=-1e-3), InputError, "dt_control must be a finite period > 0"),
    ("v_max nan", _options(v_max=float("nan")), InputError, "v_max must be > 0"),
    ("baumgarte nan", _options(baumgarte=(float("nan"), 200.0)), InputError, "baumgarte must be (Kp, Kd), finite"),
    ("baumgarte one number", _options(baumgarte=(1.0,)), InputError, "baumgarte must be (Kp, Kd)"),
    ("noise_std nan", _options(sensors=S.Sensors(noise_std=float("nan"))), InputError, "noise_std finite and >= 0"),
    ("counts_per_rev inf", _options(sensors=S.Sensors(counts_per_rev=float("inf"))), InputError,
     "counts_per_rev must be finite"),
    ("friction nan", _options(friction=S.Friction(np.array([np.nan]), np.zeros(1))), InputError,
     "friction.viscous must be finite"),
]


def _fourbar_state():
    from parallel_dyn import closure
    r = pd.load("fourbar")
    rd = r.create_data()
    return r, rd, closure.solve_closure(r, rd, r.q_home)


def _actuated_model_nan_q():
    from parallel_dyn import dynamics as D
    r, rd, q = _fourbar_state()
    q[0] = np.nan
    D.actuated_model(r, rd, q, np.zeros(r.nv))


def _simulate_off_manifold():
    from types import SimpleNamespace
    r, rd, q = _fourbar_state()
    n, z = 10, np.zeros((10, 1))
    ref = SimpleNamespace(t=np.arange(n) * 1e-3, qa=np.tile(q[r.idx_qa], (n, 1)), va=z, aa=z)
    q0 = q.copy()
    q0[1] += 0.5
    S.simulate(r, ctl.create("pd", None, 1, 1e-3), ref, S.SimulationOptions(dt_control=1e-3), q0=q0)


def _kinematics(call):
    def run():
        from parallel_dyn import dynamics as D, kinematics as K  # noqa: F401  (used by the lambdas)
        r, rd, q = _fourbar_state()
        call(r, rd, q, K, D)
    return run


def _bad_runs_cell(tmp):
    from parallel_dyn.cases.gough_stewart import ectc_study
    path = tmp / "runs.csv"
    path.write_text(",".join(ectc_study.FIELDS) + "\n" + "p1-c1-l0-r0-s0-d3.5,1,0.0,0,0,3.5,ok,,abc,1,1,1,1\n")
    ectc_study.summarize_csv(path)


API_ROWS += [
    ("duplicate transmission", lambda: pd.robot.robot_from_text(
        _mutate(r"(<transmission .*?</transmission>)", r"\1\1"), "dup"), DescriptionError, "duplicate transmission name"),
    ("actuated_model nan q", _actuated_model_nan_q, InputError, "q: non-finite value(s) at index [0]"),
    ("simulate q0 off the closure manifold", _simulate_off_manifold, InputError,
     "q0 is off the closure manifold of fourbar: residual"),
    ("FK nan qa", _kinematics(lambda r, rd, q, K, D: K.forward_kinematics(r, rd, [np.nan])), InputError, "non-finite"),
    ("FK wrong size", _kinematics(lambda r, rd, q, K, D: K.forward_kinematics(r, rd, [0.1, 0.2])), InputError,
     "expected a vector of length 1"),
    ("IK wrong size", _kinematics(lambda r, rd, q, K, D: K.inverse_kinematics(r, rd, [0.1, 0.2])), InputError,
     "expected a vector of length 1"),
    ("task velocity nan", _kinematics(lambda r, rd, q, K, D: K.task_to_joint_velocity(r, rd, q, [np.nan])),
     InputError, "task velocity xd: non-finite"),
    ("inverse dynamics nan", _kinematics(lambda r, rd, q, K, D: D.inverse_dynamics(r, rd, q, np.zeros(r.nv),
                                                                                   np.full(r.nv, np.nan))),
     InputError, "non-finite"),
    ("unknown controller", lambda: ctl.create("nope"), pd.UnknownNameError, "nope"),
    ("load_urdf missing", lambda: pd.load_urdf("/nonexistent/x.urdf"), DescriptionError, "no such file"),
]


def _ectc_run(**kw):
    from parallel_dyn.cases.gough_stewart import ectc_protocol
    return ectc_protocol.run_one("1", 0.0, 0, 0, 0.05, **kw)


def _perturbed_fourbar(**kw):
    from parallel_dyn.perturbation import perturbed_parameters
    return perturbed_parameters(pd.load("fourbar"), 0.5, 0, **kw)


def _fourbar_at_its_dead_point():
    from test_kinematics import _fourbar_dead_point
    from parallel_dyn import kinematics as K
    r = pd.load("fourbar")
    rd = r.create_data()
    K.check_singularity(r, rd, _fourbar_dead_point(r, rd)[1])


API_ROWS += [
    ("one-actuator type-I singularity", _fourbar_at_its_dead_point, pd.SingularityError,
     "fourbar: serial (type-I) singularity: condition number"),
    ("serial task_link unknown", lambda: pd.robot.robot_from_text(
        '<robot name="s"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
        '<child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>', "s.urdf",
        task_link="nope"), DescriptionError, "s.urdf: <task>: unknown link/frame 'nope'"),
    ("serial transmission of an unknown joint", lambda: pd.robot.robot_from_text(
        '<robot name="s"><link name="a"/><link name="b"/><joint name="w" type="continuous"><parent link="a"/>'
        '<child link="b"/></joint><transmission name="t"><joint name="v"/></transmission></robot>', "s.urdf"),
     DescriptionError, "s.urdf: <transmission name='t'>: unknown joint 'v'"),
    ("serial URDF with two roots", lambda: pd.robot.robot_from_text(
        '<robot name="s"><link name="a"/><link name="b"/><link name="c"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>',
        "s.urdf"), DescriptionError, "s.urdf: 2 root links ['a', 'c']; a robot tree has one"),
    ("serial transmission of a mimic joint", lambda: pd.robot.robot_from_text(
        '<robot name="s"><link name="a"/><link name="b"/><link name="c"/><joint name="j" type="prismatic">'
        '<parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="k" type="prismatic"><parent link="a"/><child link="c"/><mimic joint="j"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint><transmission name="t"><joint name="k"/>'
        '</transmission></robot>', "s.urdf"),
     DescriptionError, "s.urdf: <transmission> of joint 'k': it mimics 'j' (<mimic>) and has no coordinate"),
    ("task_link on a robot with closures", lambda: pd.robot.robot_from_text(
        (registry.urdf_dir() / "fourbar.urdf").read_text(), "fourbar.urdf", task_link="crank"), DescriptionError,
     "fourbar.urdf: task_link / task_coordinates are for a serial URDF"),
    ("package not installed", lambda: __import__("parallel_dyn.packages").packages.require_share_dir("no-such-pkg"),
     DescriptionError, "package 'no-such-pkg' is not installed (pip install no-such-pkg)"),
    ("macro-mini unknown mode", lambda: __import__("parallel_dyn.cases.hexapod_panda.experiment").cases
     .hexapod_panda.experiment.run(0.01, "legs"), InputError, "macro-mini: mode must be one of ('hexapod', 'arm'), got 'legs'"),
]



def _batch(call):
    def run():
        from parallel_dyn import batch
        r = pd.load("fourbar")
        call(r, batch, pd.trajectory("fourbar", "sine"))
    return run


API_ROWS += [
    ("batch samples wrong shape", _batch(lambda r, B, tr: B.actuated_reference(
        r, B.TaskSamples(np.arange(3.0), np.zeros((3, 2)), np.zeros((3, 1)), np.zeros((3, 1))))), InputError,
     "task samples x: expected shape (3, 1)"),
    ("batch samples nan", _batch(lambda r, B, tr: B.inverse_dynamics(
        r, B.TaskSamples(np.arange(3.0), np.full((3, 1), 1.9), np.array([[0.0], [np.nan], [0.0]]), np.zeros((3, 1))))),
     InputError, "task samples xd: non-finite value at t = 1 s (sample 1)"),
    ("batch without instants", _batch(lambda r, B, tr: B.inverse_dynamics(r, tr)), InputError, "give the instants"),
    ("batch unknown method", _batch(lambda r, B, tr: B.actuated_reference(r, tr, [0.0, 0.5], method="fast")), InputError,
     "method must be 'auto' or 'general', got 'fast'"),
]

def _screw_zero_axis():
    from parallel_dyn import screws
    screws.revolute([0, 0, 0], [0, 0, 1])


def _screw_chain_kind():
    from parallel_dyn import screws
    screws.ChainJoint("H", (0, 0, 1))


def _screw_limbs_of_parallelograms():
    from parallel_dyn import closure, screws
    r = pd.load("delta")
    rd = r.create_data()
    screws.robot_limbs(r, rd, closure.solve_closure(r, rd, r.q_home))


def _synthesize_max_joints():
    from parallel_dyn.cases.isotropic_2r2t import synthesis
    synthesis.synthesize(max_joints=7)


API_ROWS += [
    ("screw zero axis", _screw_zero_axis, ParallelDynError, "axis [0.0, 0.0, 0.0] is not a finite non-zero direction"),
    ("screw chain joint kind", _screw_chain_kind, ParallelDynError, "chain joint kind 'H' is not 'R' or 'P'"),
    ("screw limbs of a non-parallel structure", _screw_limbs_of_parallelograms, ParallelDynError,
     "not disjoint limbs (use closure_mobility)"),
    ("synthesize max_joints 7", _synthesize_max_joints, InputError, "synthesize: max_joints must be 4, 5 or 6, got 7"),
]


def _wide_open_ik(x):
    from parallel_dyn.cases.wide_open import analytic
    return lambda: analytic.inverse_kinematics(x)


API_ROWS += [
    ("wide_open IK out of the stroke", _wide_open_ik([0, 0, 0.7, 0, 0, 0]), pd.UnreachablePoseError,
     "out of reach of leg 1: d = 0.7071 m (stroke [0.28, 0.55])"),
    ("wide_open IK NaN pose", _wide_open_ik([0, 0, float("nan"), 0, 0, 0]), pd.InputError,
     "wide_open: x has non-finite entries"),
    ("wide_open IK wrong size", _wide_open_ik([0, 0, 0.35]), pd.InputError, "must be a pose (6,) or a stack (N, 6)"),
]


def _phase(phase, poses=None):
    from parallel_dyn import phases
    return lambda: phases.with_phase(pd.load("centaurob"), phase, poses)


def _gait(**over):
    from parallel_dyn.cases.centaurob import gait
    return lambda: gait.GaitParams.from_params(pd.load_params("centaurob"), **over)


API_ROWS += [
    ("unknown phase", _phase("hop"), pd.UnknownNameError, "unknown phase 'hop'; phases are ['double'"),
    ("pose to a fixed closure", _phase("stance_A", {"A1_S": np.eye(4)}), InputError, "'A1_S' (phase 'stance_A'): the closure is not declared pose=\"runtime\""),
    ("pose to an inactive closure", _phase("stance_A", {"footB_ground": np.eye(4)}), InputError, "not active in this phase"),
    ("pose not a rotation", _phase("stance_A", {"footA_ground": np.diag([1.0, 1.0, -1.0, 1.0])}), InputError,
     "the rotation is not a proper rotation matrix"),
    ("gait nan step", _gait(step_length=float("nan")), InputError, "gait parameter step_length = nan: must be a positive number"),
    ("gait unknown parameter", _gait(stride=0.3), InputError, "gait parameter 'stride' unknown"),
    ("walk unknown law", lambda: __import__("parallel_dyn.cases.centaurob.walk", fromlist=["simulate"]).simulate(
        None, law="pid"), InputError, "walk.simulate: law 'pid'; use 'leg_ctc' or 'strut_pd'"),
    ("walk nan dt", lambda: __import__("parallel_dyn.cases.centaurob.walk", fromlist=["simulate"]).simulate(
        None, dt=float("nan")), InputError, "walk.simulate: dt = nan must be a positive number of seconds"),
    ("extended-CTC run of an unknown protocol", lambda: _ectc_run(protocol="p4"), InputError,
     "unknown protocol 'p4'; available: p1, p2, p3"),
    ("extended-CTC p2 on its deleted reduced plant", lambda: _ectc_run(protocol="p2", plant_model="reduced"), InputError,
     "protocol p2's reduced plant (the book-coordinate plant) is gone"),
    ("perturbed_parameters unknown joint", lambda: _perturbed_fourbar(points=["nope"]), InputError,
     "points: no joint 'nope' in fourbar"),
    ("perturbed_parameters unknown closure", lambda: _perturbed_fourbar(anchors=[("nope", 2)]), InputError,
     "anchors: no closure 'nope' side 2 in fourbar"),
    ("extended-CTC reduced plant on the Python engine", lambda: _ectc_run(engine="python", plant_model="reduced"),
     InputError, "plant_model must be 'closed-chain' or 'reduced' (compiled p3 only), got 'reduced' with engine 'python'"),
    ("extended-CTC unknown engine", lambda: _ectc_run(engine="gpu"), InputError,
     "engine must be 'auto', 'native' or 'python', got 'gpu'"),
]


def test_a_bad_cell_of_runs_csv_names_file_and_run(tmp_path):
    with pytest.raises(InputError, match=r"runs.csv: run 'p1-c1-l0-r0-s0-d3.5': column 'iae_pos' holds 'abc', not a number"):
        _bad_runs_cell(tmp_path)


@pytest.mark.parametrize("call,exc,words", [r[1:] for r in API_ROWS], ids=[r[0] for r in API_ROWS])
def test_api_bad_input(call, exc, words):
    with pytest.raises(exc) as e:
        call()
    assert isinstance(e.value, ParallelDynError)
    assert words in str(e.value), str(e.value)


def test_valid_payload_and_options_pass():
    S.check_options(S.SimulationOptions(substeps=np.int64(3), v_max=float("inf"),
                                        payload=S.Payload(0.0, 1.0, 0.06 * np.eye(3))))


# --- the command line: (id, argv (a function of the temporary folder), words of the last stderr line) ------
def _npz_without_metadata(tmp):
    np.savez(tmp / "nometa.npz", t=np.arange(3.0))
    return tmp / "nometa.npz"


def _truncated_npz(tmp):
    np.savez(tmp / "full.npz", t=np.arange(1000.0), metadata="{}")
    data = (tmp / "full.npz").read_bytes()
    (tmp / "cut.npz").write_bytes(data[:len(data) // 2])
    return tmp / "cut.npz"


def _random_bytes(tmp):
    (tmp / "noise.npz").write_bytes(np.random.default_rng(0).bytes(4096))
    return tmp / "noise.npz"


def _npy(tmp):
    np.save(tmp / "array.npy", np.zeros(3))
    return tmp / "array.npy"


def _negative_mass_urdf(tmp):
    (tmp / "neg.urdf").write_text(URDF_ROWS[0][1])
    return tmp / "neg.urdf"


def _write(path, text):
    path.write_text(text)
    return path


def _epr(tmp, type_="3d", motor="crank_joint", frame="coupler"):
    """An example-parallel-robots pair (ROBOT.urdf: the four-bar's tree; ROBOT.yaml) in tmp."""
    tree = re.sub(r"<(loop_closure|transmission|task|home)\b.*?</\1>", "", FOURBAR, flags=re.S)
    (tmp / "robot.urdf").write_text(tree)
    (tmp / "robot.yaml").write_text(f"closed_loop: [['{frame}', 'rocker']]\ntype: ['{type_}']\nname_mot: ['{motor}']\n")
    return tmp / "robot.urdf", tmp / "robot.yaml"


SIM = ["simulate", "fourbar", "--controller", "pd", "--trajectory", "sine"]
ID = ["inverse-dynamics", "fourbar", "--trajectory", "sine"]
STUDY = ["study", "extended-ctc", "--runs", "1", "--levels", "0", "--configs", "1", "--workers", "1"]

CLI_ROWS = [
    ("simulate duration inf", lambda tmp: SIM + ["--duration", "inf"], "--duration must be a finite number of seconds > 0, got inf"),
    ("simulate duration nan", lambda tmp: SIM + ["--duration", "nan"], "--duration must be a finite number of seconds > 0, got nan"),
    ("simulate duration 1e12", lambda tmp: SIM + ["--duration", "1e12"], "control periods of 0.001 s; the limit is 1e+07"),
    ("simulate duration 0", lambda tmp: SIM + ["--duration", "0"], "--duration must be a finite number of seconds > 0, got 0"),
    ("simulate duration too short", lambda tmp: SIM + ["--duration", "0.001"], "shorter than two control periods"),
    ("simulate param bool", lambda tmp: SIM + ["--param", "Kp=true"], "--param 'Kp=true': 'true' is not a parameter value"),
    ("simulate param null", lambda tmp: SIM + ["--param", "Kp=null"], "is not a parameter value"),
    ("simulate param without =", lambda tmp: SIM + ["--param", "Kp"], "--param 'Kp': expected KEY=VALUE"),
    ("simulate unknown param", lambda tmp: SIM + ["--param", "Kq=3"], "Kq"),
    ("simulate param inf", lambda tmp: SIM + ["--param", "Kp=1e400"], "controller 'pd': Kp: non-finite entries"),
    ("simulate param negative", lambda tmp: SIM + ["--param", "Kp=-5"], "Kp: gains must be >= 0"),
    ("simulate param wrong size", lambda tmp: SIM + ["--param", "Kp=[1,2]"], "Kp: expected a scalar, a vector of length 1"),
    ("simulate param text", lambda tmp: SIM + ["--param", "Kp=abc"], "Kp: expected numbers, got 'abc'"),
    ("simulate out folder", lambda tmp: SIM + ["--duration", "0.01", "--out", str(tmp)], "is a folder; give the log a file name"),
    ("simulate unknown trajectory", lambda tmp: ["simulate", "fourbar", "--controller", "pd", "--trajectory", "x"],
     "unknown trajectory 'x' for robot 'fourbar'; available: sine"),
    ("simulate unknown controller", lambda tmp: ["simulate", "fourbar", "--controller", "nope", "--trajectory", "sine"], "nope"),
    ("id samples 1e12", lambda tmp: ID + ["--samples", "1e12", "--csv", str(tmp / "f.csv")], "--samples 1e+12 is more than the limit of 1e+06 samples"),
    ("id samples 2.5", lambda tmp: ID + ["--samples", "2.5", "--csv", str(tmp / "f.csv")], "'2.5' is not a whole number"),
    ("id samples 1", lambda tmp: ID + ["--samples", "1", "--csv", str(tmp / "f.csv")], "need at least 2 samples, got 1"),
    ("id plot folder", lambda tmp: ID + ["--samples", "3", "--csv", str(tmp / "f.csv"), "--plot", str(tmp)],
     "is a folder; give the figure a file name"),
    ("id plot format", lambda tmp: ID + ["--samples", "3", "--csv", str(tmp / "f.csv"), "--plot", str(tmp / "f.txt")],
     "unknown image format 'txt'"),
    ("id csv folder", lambda tmp: ID + ["--samples", "3", "--csv", str(tmp)], "Is a directory"),
    ("view truncated log", lambda tmp: ["view", "fourbar", "--log", str(_truncated_npz(tmp)), "--html", str(tmp / "v.html")],
     "cut.npz: not a readable simulation log (truncated or not written by parallel_dyn"),
    ("view log without metadata", lambda tmp: ["view", "fourbar", "--log", str(_npz_without_metadata(tmp)), "--html",
                                               str(tmp / "v.html")], "nometa.npz: not a simulation log (no 't' or 'metadata'"),
    ("view random bytes", lambda tmp: ["view", "fourbar", "--log", str(_random_bytes(tmp)), "--html", str(tmp / "v.html")],
     "noise.npz: not a readable simulation log (truncated or not written by parallel_dyn: not an npz archive)"),
    ("view npy", lambda tmp: ["view", "fourbar", "--log", str(_npy(tmp)), "--html", str(tmp / "v.html")],
     "array.npy: not a simulation log (a single numpy array"),
    ("view missing log", lambda tmp: ["view", "fourbar", "--log", str(tmp / "none.npz"), "--html", str(tmp / "v.html")],
     "none.npz: no such log file"),
    ("study duration 0", lambda tmp: STUDY + ["--duration", "0", "--out", str(tmp)], "--duration must be a finite number of seconds >= 0.01"),
    ("study duration inf", lambda tmp: STUDY + ["--duration", "inf", "--out", str(tmp)], "got inf"),
    ("study duration nan", lambda tmp: STUDY + ["--duration", "nan", "--out", str(tmp)], "got nan"),
    ("study duration too short", lambda tmp: STUDY + ["--duration", "0.001", "--out", str(tmp)], "(two control periods), got 0.001"),
    ("study seed -1", lambda tmp: STUDY + ["--seed", "-1", "--out", str(tmp)], "--seed must be an integer >= 0, got -1"),
    ("study runs 0", lambda tmp: STUDY[:2] + ["--runs", "0", "--out", str(tmp)], "--runs must be >= 1"),
    ("study bad level", lambda tmp: STUDY[:2] + ["--levels", "0,x", "--out", str(tmp)], "--levels: 'x' is not a number"),
    ("study workers and scheduler", lambda tmp: STUDY + ["--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp)],
     "give --workers or --scheduler, not both"),
    ("unknown robot", lambda tmp: ["simulate", "nobot", "--controller", "pd", "--trajectory", "sine"], "unknown robot 'nobot'"),
    ("view speed 0", lambda tmp: ["view", "fourbar", "--speed", "0", "--html", str(tmp / "v.html")],
     "--speed must be a finite playback factor > 0, got 0.0"),
    ("view speed nan", lambda tmp: ["view", "fourbar", "--speed", "nan", "--html", str(tmp / "v.html")], "got nan"),
    ("view a URDF with a negative mass", lambda tmp: ["view", str(_negative_mass_urdf(tmp)), "--html", str(tmp / "v.html")],
     "neg.urdf: <link name='coupler'>: negative mass -1 kg"),
    ("view unknown robot", lambda tmp: ["view", "nobot", "--html", str(tmp / "v.html")], "nobot"),
    ("export-mjcf to a folder", lambda tmp: ["export-mjcf", "fourbar", str(tmp)], "Is a directory"),
    ("bench unknown robot", lambda tmp: ["bench", "--robot", "nobot", "--no-mujoco"], "unknown robot 'nobot'"),
    ("bench negative scaling", lambda tmp: ["bench", "--study-scaling", "-1"], "--study-scaling must be >= 0"),
    ("reproduce unknown", lambda tmp: ["reproduce", "nope"], "unknown experiment 'nope'; available:"),
    ("veloce-l1 of zero duration", lambda tmp: ["reproduce", "veloce-l1", "--duration", "0", "--out", str(tmp / "o")],
     "duration must be at least two control periods"),
    ("study unknown", lambda tmp: ["study", "nope"], "unknown experiment 'nope'; available:"),
    ("study of a reproduce experiment", lambda tmp: ["study", "gough-stewart-id"],
     "gough-stewart-id is run by `parallel-dyn reproduce`, not `study`"),
    ("reproduce of a study", lambda tmp: ["reproduce", "extended-ctc"], "extended-ctc is run by `parallel-dyn study`, not `reproduce`"),
    ("identification noise draws 0", lambda tmp: ["reproduce", "veloce-identification", "--draws", "0", "--out", str(tmp)],
     "draws: n must be 1-1000 noise draws, got 0"),
    ("study empty levels", lambda tmp: STUDY[:2] + ["--levels", "", "--out", str(tmp)], "--levels: empty list"),
    ("study unknown config", lambda tmp: STUDY[:2] + ["--configs", "9", "--out", str(tmp)],
     "--configs: unknown sensor configuration '9'; available: 1, 2, 3, 4"),
    ("build-urdf without a name", lambda tmp: ["build-urdf"], "give a robot NAME or --all"),
    ("build-urdf unknown", lambda tmp: ["build-urdf", "nobot"], "unknown robot 'nobot'"),    # issue 13: importers
    ("build-urdf of a composed robot", lambda tmp: ["build-urdf", "hexapod_panda"],
     "robot 'hexapod_panda' is composed from the installed example-robot-data and built at load time"),
    ("import epr missing yaml", lambda tmp: ["import", "epr", str(_epr(tmp)[0]), str(tmp / "no.yaml"), "--out",
                                             str(tmp / "o.urdf")], "no.yaml: no such file"),
    ("import epr unknown type", lambda tmp: ["import", "epr", *map(str, _epr(tmp, type_="9d")), "--out", str(tmp / "o.urdf")],
     "type[0] = '9d' is not one of ['3d', '6d']"),
    ("import epr unknown motor", lambda tmp: ["import", "epr", *map(str, _epr(tmp, motor="nomotor")), "--out",
                                              str(tmp / "o.urdf")], "name_mot: 'nomotor' is not a joint"),
    ("import epr unknown frame", lambda tmp: ["import", "epr", *map(str, _epr(tmp, frame="nosuch")), "--out",
                                              str(tmp / "o.urdf")], "closed_loop[0]: 'nosuch' is not a link or joint"),
    ("import epr lock unknown", lambda tmp: ["import", "epr", *map(str, _epr(tmp)), "--out", str(tmp / "o.urdf"),
                                             "--lock", "nosuch"], "--lock 'nosuch': no such joint"),
    ("import epr one file", lambda tmp: ["import", "epr", str(_epr(tmp)[0]), "--out", str(tmp / "o.urdf")],
     "import epr: give ROBOT.urdf ROBOT.yaml, got 1 file(s)"),
    ("import mjcf missing", lambda tmp: ["import", "mjcf", str(tmp / "no.xml"), "--out", str(tmp / "o.urdf")],
     "no.xml: no such file"),
    ("import mjcf bad joint", lambda tmp: ["import", "mjcf", str(_write(tmp / "m.xml", '<mujoco><worldbody><body><joint '
                                                                         'type="nope"/></body></worldbody></mujoco>')),
                                           "--out", str(tmp / "o.urdf")], "m.xml: MuJoCo cannot compile the model"),
    ("import out folder", lambda tmp: ["import", "epr", *map(str, _epr(tmp)), "--out", str(tmp)], "is a folder"),
    # issue 27: MJCF imports
    ("import mjcf negative armature", lambda tmp: ["import", "mjcf", str(_mjcf(tmp, joint_attrs='armature="-0.1"')),
                                                   "--out", str(tmp / "o.urdf")], "joint 'j': negative armature -0.1"),
    ("import mjcf include from the model's folder", lambda tmp: ["import", "mjcf", str(_mjcf_include(tmp)), "--out",
                                                                 str(tmp / "o.urdf")], "no such file next to the model"),
    ("import mjcf quote in a joint name, unknown motor", lambda tmp: ["import", "mjcf", str(_mjcf(tmp, name="it's")),
                                                                      "--actuated", "no'pe", "--out", str(tmp / "o.urdf")],
     "--actuated \"no'pe\": no motor on such a joint"),
    ("import mjcf without <equality> nor motor", lambda tmp: ["import", "mjcf", str(_mjcf(tmp, motor=False)), "--out",
                                                              str(tmp / "o.urdf")], "no motor imported"),
]


def _mjcf(tmp, name="j", joint_attrs="", motor=True):
    """A one-link MJCF without <equality> (a hinge named `name`, a site 'task'), with or without a motor."""
    act = f'<actuator><motor joint="{name}"/></actuator>' if motor else ""
    return _write(tmp / "m.xml", f'<mujoco><worldbody><body name="b"><joint name="{name}" type="hinge" axis="0 1 0" '
                                 f'{joint_attrs}/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.01" mass="0.5"/>'
                                 f'<site name="task" pos="0.3 0 0"/></body></worldbody>{act}</mujoco>')


def _mjcf_include(tmp):
    """A model in tmp/model/ including m.xml, which is only in tmp (not the model's folder): refused."""
    (tmp / "model").mkdir(exist_ok=True)
    _mjcf(tmp)
    return _write(tmp / "model" / "main.xml", '<mujoco><include file="m.xml"/></mujoco>')
CLI_ROWS += [
    ("study, scheduler address without a port", lambda tmp: [*STUDY[:-2], "--scheduler", "nonsense", "--out", str(tmp)],
     "cannot reach the Dask scheduler at 'nonsense'"),
    ("study, scheduler address of an unknown scheme", lambda tmp: [*STUDY[:-2], "--scheduler", "bogus://x", "--out", str(tmp)],
     "unknown address scheme 'bogus'"),
    ("synthesize unknown target", lambda tmp: ["synthesize", "3r1t"], "3r1t"),
    ("synthesize of a reproduce experiment", lambda tmp: ["synthesize", "gough-stewart-id"],
     "gough-stewart-id is run by `parallel-dyn reproduce`, not `synthesize`"),
    ("synthesize poses 1", lambda tmp: ["synthesize", "2r2t", "--poses", "1", "--out", str(tmp)],
     "synthesize: poses must be a whole number in [2, 1000], got 1"),
    ("synthesize max-joints 3", lambda tmp: ["synthesize", "2r2t", "--max-joints", "3", "--out", str(tmp)],
     "synthesize: max_joints must be 4, 5 or 6, got 3"),
    ("synthesize out a file", lambda tmp: ["synthesize", "2r2t", "--out", str(Path(__file__))], "is a file, not a folder"),
    ("synthesize top negative", lambda tmp: ["synthesize", "2r2t", "--top", "-1", "--out", str(tmp)], "--top must be >= 0"),
    ("workspace unknown robot", lambda tmp: ["workspace", "nobot"], "unknown robot 'nobot'"),
    ("workspace unknown comparison", lambda tmp: ["workspace", "wide_open", "--compare", "nobot"], "unknown robot 'nobot'"),
    ("workspace resolution 2", lambda tmp: ["workspace", "wide_open", "--resolution", "2"],
     "resolution must be at least 3 grid points per axis, got 2"),
    ("workspace plot into a folder", lambda tmp: ["workspace", "wide_open", "--plot", str(tmp)], "is a folder"),
    ("wide-open-smc duration 0", lambda tmp: ["reproduce", "wide-open-smc", "--duration", "0", "--out", str(tmp)],
     "--duration must be a finite number of seconds > 0, got 0.0"),
    ("wide-open-smc unknown controller", lambda tmp: ["reproduce", "wide-open-smc", "--controllers", "pd,nope",
                                                       "--out", str(tmp)], "--controllers: unknown ['nope']"),
    ("centaurob cycles 0", lambda tmp: ["reproduce", "centaurob-stairs", "--cycles", "0"], "--cycles 0: must be a positive integer"),
    ("study unknown protocol", lambda tmp: STUDY[:2] + ["--protocol", "p9", "--out", str(tmp)],
     "argument --protocol: invalid choice: 'p9'"),
    ("import epr, a loop that cannot close", lambda tmp: ["import", "epr", *map(str, _epr(tmp, type_="6d")), "--out",
                                                          str(tmp / "o.urdf"), "--task", "coupler"],
     "1 of 1 loops cannot close even alone, with every joint free (from q = 0 and 6 seeded starts): "
     "'loop1_coupler_rocker' (weld: its frames stay 700 mm"),
]


def _cli(argv, capsys):
    """main(argv) in this process: (exit code, stderr); an exception escaping main fails the row."""
    try:
        rc = main(argv)
    except SystemExit as e:  # argparse's usage errors
        rc = e.code
    return rc, capsys.readouterr().err


@pytest.mark.parametrize("argv,words", [r[1:] for r in CLI_ROWS], ids=[r[0] for r in CLI_ROWS])
def test_cli_bad_input(tmp_path, capsys, argv, words):
    rc, err = _cli(argv(tmp_path), capsys)
    assert rc == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert words in lines[-1], err
    assert len(lines) == 1 or lines[0].startswith("usage:"), err  # one line (argparse adds its usage)


def test_mjcf_imports_that_used_to_fail(tmp_path, monkeypatch):
    """Issue 27: a quote in a joint name, a file without <equality>, a spring on the motor's joint (1
    actuator, the spring kept), an include resolved against the model's folder and not the current one."""
    from parallel_dyn.importers.mjcf import import_mjcf
    r = pd.robot.robot_from_text(import_mjcf(_mjcf(tmp_path, name="it's", joint_attrs='stiffness="2" springref="0.1"')).urdf_text, "q")
    assert r.n_act == 1 and r.actuated_joints == ("it's",) and r.springs[2].tolist() == [2.0]
    (tmp_path / "model").mkdir()
    _mjcf(tmp_path / "model")
    (tmp_path / "model" / "main.xml").write_text('<mujoco><include file="m.xml"/></mujoco>')
    _write(tmp_path / "m.xml", '<mujoco><worldbody><body name="wrong"><joint name="k" type="slide"/><geom type="sphere" '
                               'size="0.01" mass="1"/><site name="task"/></body></worldbody><actuator><motor joint="k"/>'
                               '</actuator></mujoco>')
    monkeypatch.chdir(tmp_path)
    assert pd.robot.robot_from_text(import_mjcf(tmp_path / "model" / "main.xml").urdf_text, "i").actuated_joints == ("j",)


# --- output where it is said to be ---------------------------------------------------------------------------
def test_log_and_figure_go_exactly_where_asked(tmp_path, capsys):
    log = S.SimulationLog(np.arange(3.0), {"qa": np.zeros((3, 1))}, {"robot": "fourbar"})
    assert log.save(tmp_path / "run.txt") == tmp_path / "run.txt"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.txt"]  # not run.txt.npz
    assert S.load_log(tmp_path / "run.txt").metadata == {"robot": "fourbar"}
    with pytest.raises(ParallelDynError, match="is a folder"):
        log.save(tmp_path)
    assert main(ID + ["--samples", "3", "--csv", str(tmp_path / "f.csv"), "--plot", str(tmp_path / "plot")]) == 0
    assert (tmp_path / "plot").read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "plot.png").exists()
    assert main(ID + ["--samples", "3", "--csv", str(tmp_path / "f.csv"), "--plot", str(tmp_path / "new" / "p.svg")]) == 0
    assert (tmp_path / "new" / "p.svg").read_text().lstrip().startswith("<?xml")
    assert main(["workspace", "wide_open", "--resolution", "6", "--plot", str(tmp_path / "slices")]) == 0
    assert (tmp_path / "slices").read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "slices.png").exists()


# --- rows that need a process of their own -------------------------------------------------------------------
CLI = [sys.executable, "-m", "parallel_dyn.cli"]


def default_sigint():
    """A child's SIGINT back to its default (a shell's background job inherits it ignored, and Python
    then never raises KeyboardInterrupt): the Ctrl-C tests hold wherever the suite is started from."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for(p, cond, what, timeout=120):
    t0 = time.time()
    while not cond():
        if p.poll() is not None:
            pytest.fail(f"the process ended before {what}: {p.communicate()[1][-2000:]}")
        if time.time() - t0 > timeout:
            p.kill()
            pytest.fail(f"no {what} within {timeout} s")
        time.sleep(0.05)


def _stderr_reader(p):
    """Collect a process's stderr in a thread, character by character as it comes; returns the buffer."""
    import threading
    buf = []

    def read():
        for ch in iter(lambda: p.stderr.read(1), ""):
            buf.append(ch)
    threading.Thread(target=read, daemon=True).start()
    return buf


def test_ctrl_c_of_simulate_saves_the_partial_log(tmp_path):
    p = subprocess.Popen(CLI + ["simulate", "fourbar", "--controller", "pd", "--trajectory", "sine",
                                "--duration", "10", "--engine", "python", "--param", "Kp=100", "--param", "Kd=20",
                                "--out", "run.txt"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=default_sigint)
    err = _stderr_reader(p)
    # the progress bar's first line: stderr is a pipe, so plain lines, one each tenth (of 10,000 periods)
    _wait_for(p, lambda: "pd: 1000/10000 (10.0%)" in "".join(err), "1000 periods simulated")
    p.send_signal(signal.SIGINT)
    assert p.wait(timeout=60) == 130
    time.sleep(0.2)
    assert "\r" not in "".join(err) and "\x1b" not in "".join(err)  # no terminal codes in a pipe
    lines = "".join(err).strip().splitlines()
    assert "Traceback" not in "".join(err)
    assert lines[-1] == "parallel-dyn simulate: interrupted"
    assert re.fullmatch(r"parallel-dyn simulate: interrupted at t = [\d.]+ s; the partial log is in run.txt", lines[-2])
    log = S.load_log(tmp_path / "run.txt")
    assert log.metadata["interrupted"] and 1000 <= log.metadata["periods_done"] < 100_000
    assert len(log.t) == log.metadata["periods_done"] and np.isfinite(log["qa"]).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.txt"]


def test_ctrl_c_of_a_study_is_one_line(tmp_path):
    # protocol p1 (about 1.5 s a run in Python): the study is still running when Ctrl-C comes (p2 would
    # have finished its four runs)
    p = subprocess.Popen(CLI + STUDY[:2] + ["--runs", "3", "--levels", "0", "--configs", "1,2,3,4", "--workers", "1",
                                            "--duration", "3.5", "--protocol", "p1", "--out", str(tmp_path)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    lock = tmp_path / "runs.csv.lock"
    _wait_for(p, lambda: lock.exists() and lock.read_text().strip(), "the study's claim")
    time.sleep(3)  # the cluster is up, runs under way
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == "parallel-dyn study: interrupted"


def test_a_closed_pipe_is_not_an_error():
    """`parallel-dyn robots --json | head`: the reader is gone before the output is written."""
    p = subprocess.Popen(CLI + ["robots", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.communicate(timeout=120)[1].decode()
    assert p.returncode == 141 and err == "", err


def test_two_studies_into_one_folder(tmp_path):
    """Two `study` commands on one --out at once: the second is refused in one line naming the first's
    PID; the first writes every run once."""
    args = STUDY[:2] + ["--runs", "1", "--levels", "0", "--configs", "1,2,3,4", "--workers", "1",
                        "--duration", "0.3", "--out", str(tmp_path)]
    first = subprocess.Popen(CLI + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = tmp_path / "runs.csv.lock"
    _wait_for(first, lambda: lock.exists() and lock.read_text().strip(), "the first study's claim")
    second = subprocess.run(CLI + args, capture_output=True, text=True, timeout=120)
    assert second.returncode == 2 and "Traceback" not in second.stderr
    assert re.fullmatch(rf"parallel-dyn study: error: {re.escape(str(tmp_path))}/runs.csv is in use by another study "
                        rf"\(pid {first.pid} on .*\); wait for it to end or use another --out .*\n", second.stderr)
    assert first.wait(timeout=300) == 0, first.stderr.read()[-2000:]
    keys = [ln.split(",")[0] for ln in (tmp_path / "runs.csv").read_text().splitlines()[1:]]
    assert len(keys) == 4 == len(set(keys))


def test_a_study_whose_runs_all_fail_exits_2_with_strict_json(tmp_path, monkeypatch, capsys):
    """Every run fails (here: run_one patched on an in-process cluster): exit 2 naming the first
    failure; summary.json strict JSON with null means; the next invocation retries them."""
    import json
    from dask.distributed import LocalCluster
    from parallel_dyn.cases.gough_stewart import ectc_protocol

    def failing(*args, **kwargs):
        raise pd.SimulationDiverged("diverged on purpose")
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        argv = STUDY[:2] + ["--runs", "1", "--levels", "0", "--configs", "1", "--duration", "0.05",
                            "--scheduler", cluster.scheduler_address, "--out", str(tmp_path), "--json"]
        monkeypatch.setattr(ectc_protocol, "run_one", failing)
        rc, err = _cli(argv, capsys)
        assert rc == 2 and "Traceback" not in err
        assert "all 1 runs failed" in err and "SimulationDiverged: diverged on purpose" in err
        assert "runs.failures.csv" in err and len(err.strip().splitlines()) == 1
        strict = json.loads((tmp_path / "summary.json").read_text(),
                            parse_constant=lambda c: pytest.fail(f"summary.json holds {c}"))
        assert strict["configs"]["1"]["iae_pos"] == [None] and strict["n_failed"] == 1
        monkeypatch.undo()
        assert main(argv) == 0  # the failed run is retried, and succeeds
        out = capsys.readouterr().out
        data = json.loads(out, parse_constant=lambda c: pytest.fail(f"--json holds {c}"))
        assert data["n_failed"] == 0 and data["configs"]["1"]["iae_pos"][0] > 0
    assert len((tmp_path / "runs.failures.csv").read_text().splitlines()) == 2  # header + the first failure


def test_json_outputs_are_strict(capsys):
    import json
    from parallel_dyn.studies.runner import json_safe
    assert json_safe({"a": [float("nan"), np.float64("inf"), 1.0], "b": (2, "x")}) == {"a": [None, None, 1.0], "b": [2, "x"]}
    assert main(SIM + ["--duration", "0.05", "--json"]) == 0
    json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"simulate --json holds {c}"))


# --- issue 27 item 5: a second adversarial pass ------------------------------------------------------------
DATA = Path(__file__).parent / "data"


def _robot_yaml(text, params=None, name="bot27"):
    """A fresh robot folder (the fourbar's committed URDF as <name>.urdf) with this robot.yaml (and params.yaml)."""
    import tempfile
    folder = Path(tempfile.mkdtemp()) / name
    folder.mkdir()
    (folder / f"{name}.urdf").write_text(FOURBAR)
    (folder / "robot.yaml").write_text(text)
    if params is not None:
        (folder / "params.yaml").write_text(params)
    return folder


def _entry(text, params=None):
    return registry.read_entry(_robot_yaml(text, params))[0]


LAUGHS = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n" for p, c in zip("abcdefgh", "bcdefghi"))

CODE_ROWS = [  # (id, robot.yaml, what is then asked of the entry, words)
    ("factory sys:exit", "trajectories: {c: {factory: 'sys:exit'}}\n", None,
     "robot.yaml: trajectories.c.factory: 'sys:exit' is outside the robot's own package"),
    ("closed form os:abort", "closed_forms: {inverse_kinematics: 'os:abort'}\n", None,
     "robot.yaml: closed_forms.inverse_kinematics: 'os:abort' is outside the robot's own package"),
    ("benchmark code:interact", "benchmarks: {b: 'code:interact'}\n", None, "benchmarks.b: 'code:interact' is outside"),
    ("experiment module os", "experiments: {e: {module: os}}\n", None, "experiments.e.module: 'os' is outside"),
    ("case a standard-library module", "case: os\ntrajectories: {c: {factory: 'os:fork'}}\n", None,
     "robot.yaml: case: case 'os' is a standard-library module, not the robot's own package"),
    ("case not a name", "case: [1, 2]\n", None, "case: case must be a package name"),
    ("through a module attribute", "trajectories: {c: {factory: 'parallel_dyn.cli:os.abort'}}\n",
     lambda e: e.trajectory("c"), "'parallel_dyn.cli:os.abort' reaches module 'os', outside the robot's own package"),
    ("factory of a wrong signature", "trajectories: {c: {factory: 'parallel_dyn.trajectories:sinusoid'}}\n",
     lambda e: e.trajectory("c"), "trajectories.c: 'parallel_dyn.trajectories:sinusoid' must accept ()"),
    ("factory of a wrong result", "trajectories: {c: {factory: 'parallel_dyn.cases.wide_open.analytic:geometry'}}\n",
     lambda e: e.trajectory("c"), "returned Geometry, not a Trajectory"),
    ("factory of a wrong type", "trajectories: {c: {factory: 42}}\n", None,
     "trajectories.c.factory: expected a string 'package.module:attribute', got 42"),
    ("closed form not a function", "closed_forms: {inverse_kinematics: 'parallel_dyn.kinematics:MAX_CONDITION'}\n",
     lambda e: e.closed_form("inverse_kinematics"), "is not a function or class of 'parallel_dyn' (it is float)"),
    ("closed form of an unknown kind", "closed_forms: {teleport: 'parallel_dyn.kinematics:task_pose'}\n", None,
     "closed_forms.teleport: unknown kind"),
    ("benchmark of a wrong result", "benchmarks: {b: 'parallel_dyn.cases.wide_open.workspace_checks:segment_distances'}\n",
     lambda e: e.benchmarks(), "benchmarks.b: 'parallel_dyn.cases.wide_open.workspace_checks:segment_distances' must "
                               "accept (timings, options)"),
    ("workspace box of the wrong length", "workspace: {center: [0, 0, 0], half_width: [1, 1, 1]}\n",
     lambda e: e.load(), "robot.yaml: workspace has 3 coordinates; robot 'bot27' has 1 task coordinates ['phi']"),
    ("billion laughs in robot.yaml", LAUGHS, None, "robot.yaml: YAML alias *a (line 2): aliases are not accepted"),
]


@pytest.mark.parametrize("text,then,words", [r[1:] for r in CODE_ROWS], ids=[r[0] for r in CODE_ROWS])
def test_robot_yaml_names_only_its_own_code(text, then, words):
    """A robot.yaml's references are checked when its folder is read (nothing imported or called), then
    their signatures and results when used; every refusal names the file and the key."""
    with pytest.raises(DescriptionError) as e:
        entry = _entry(text)
        then(entry)
    assert words in str(e.value), str(e.value)
    assert len(str(e.value).splitlines()) == 1


def test_billion_laughs_in_params_yaml_is_refused_quickly():
    t0 = time.perf_counter()
    with pytest.raises(DescriptionError, match=r"params.yaml: YAML alias \*a \(line 2\): aliases are not accepted"):
        _entry("doc: x\n", params=LAUGHS).params()
    assert time.perf_counter() - t0 < 1.0


def test_a_factory_calling_sys_exit_does_not_end_simulate_with_0(tmp_path):
    """`simulate` of a robot whose factory is sys:exit exited 0 having done nothing: now exit 2, one line."""
    folder = _robot_yaml("trajectories: {c: {factory: 'sys:exit'}}\n")
    p = subprocess.run(CLI + ["simulate", "bot27", "--controller", "pd", "--trajectory", "c"], capture_output=True,
                       text=True, timeout=120, env={**__import__("os").environ, "PARALLEL_DYN_PATH": str(folder)})
    assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "robot.yaml: trajectories.c.factory: 'sys:exit' is outside the robot's own package" in p.stderr


def _mesh_robot(tmp, filename):
    """A fourbar URDF in tmp/robot/ whose coupler visual is the mesh `filename`; a secret file beside it."""
    (tmp / "secret").mkdir(exist_ok=True)
    (tmp / "secret" / "key.stl").write_text("solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                            "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n")
    (tmp / "robot").mkdir(exist_ok=True)
    link = tmp / "robot" / "link.stl"
    if not link.is_symlink():
        link.symlink_to(tmp / "secret" / "key.stl")
    (tmp / "robot" / "bad.stl").write_text("not a mesh")
    text = _mutate(r'(<link name="coupler">.*?<visual>.*?<geometry>).*?(</geometry>)', rf'\1<mesh filename="{filename}"/>\2')
    (tmp / "robot" / "r.urdf").write_text(text)
    return tmp / "robot" / "r.urdf"


@pytest.mark.parametrize("filename", ["../secret/key.stl", "link.stl", "package://secret/key.stl"])
def test_a_mesh_outside_the_robot_is_refused_unless_allowed(tmp_path, filename):
    path = _mesh_robot(tmp_path, filename)
    with pytest.raises(DescriptionError, match=rf"r.urdf: link 'coupler': mesh '{re.escape(filename)}' is "
                                               rf".*secret/key.stl, outside the robot's folder and package roots"):
        pd.load_urdf(path)
    robot = pd.load_urdf(path, allow_outside_files=True)
    assert any("key.stl" in g.meshPath for g in robot.visual_model.geometryObjects)


def test_an_unreadable_mesh_leaves_out_its_visual_in_one_line(tmp_path):
    with pytest.warns(pd.robot.UnreadableMeshWarning) as w:
        robot = pd.load_urdf(_mesh_robot(tmp_path, "bad.stl"))
    msg = str(w[0].message)
    assert "link 'coupler': mesh" in msg and "cannot be read" in msg and "\n" not in msg
    assert robot.n_act == 1 and not any("bad.stl" in g.meshPath for g in robot.visual_model.geometryObjects)


def _wide_urdf(n):
    return _mutate(r"</robot>", "".join(f'<link name="w{i}"/><joint name="wj{i}" type="fixed"><parent link="rocker"/>'
                                        f'<child link="w{i}"/></joint>' for i in range(n)) + "</robot>")


def _with_rd(call, other=True):
    """call(robot, rd, q) on the fourbar with a RobotData of the Gough-Stewart (or None)."""
    def run():
        r, _, q = _fourbar_state()
        call(r, pd.load("gough_stewart").create_data() if other else None, q)
    return run


def _wide_open_near_type_ii(dyaw_deg):
    """Inverse dynamics of the Wide-Open robot at rest, `dyaw_deg` from its singular yaw at the home height."""
    from parallel_dyn import dynamics as D
    from parallel_dyn.cases.wide_open import analytic
    r = pd.load("wide_open")
    x = [0, 0, analytic.geometry().home_height, 0, 0, np.radians(48.189685104220565 - dyaw_deg)]
    return D.inverse_dynamics_task(r, r.create_data(), x, np.zeros(6), np.zeros(6))


def _nan(call):
    def run():
        from parallel_dyn import closure, dynamics as D, kinematics as K  # noqa: F401  (used by the lambdas)
        r, rd, q = _fourbar_state()
        qn = q.copy()
        qn[1] = np.nan
        call(r, rd, q, qn, np.zeros(r.nv), K, D, closure)
    return run


API_ROWS_27 = [
    ("FK to legs of 1e6 m", lambda: __import__("parallel_dyn.kinematics").kinematics.forward_kinematics(
        pd.load("gough_stewart"), pd.load("gough_stewart").create_data(), [1e6] * 6), pd.UnreachablePoseError,
     "gough_stewart: forward kinematics: actuated joint(s) beyond their limits: leg1_l = 1e+06 outside [0.3, 3.5]"),
    ("FK to a crank of 1e4 rad", _kinematics(lambda r, rd, q, K, D: K.forward_kinematics(r, rd, [1e4])),
     pd.UnreachablePoseError, "crank_joint = 10000 outside [-6.28319, 6.28319]"),
    ("FK continuation beyond MAX_FK_STEPS", _kinematics(lambda r, rd, q, K, D: K.complete_configuration(r, rd, [1e4])),
     pd.UnreachablePoseError, "actuated joint 'crank_joint' = 10000 is 1e+04 from the start configuration's 0.3; the "
                              "closure is followed at most 100 rad or m (kinematics.MAX_FK_STEPS)"),
    ("300,000-link URDF (10,001 here)", lambda: pd.robot.robot_from_text(_wide_urdf(10_001), "wide.urdf"),
     DescriptionError, "wide.urdf: 10005 links; at most 10000 are accepted (description.MAX_LINKS"),
    ("<home> crank of 1e9 rad", lambda: pd.robot.robot_from_text(_mutate(r'(<home>\s*<joint name="crank_joint" value=")[^"]*',
                                                                         r"\g<1>1e9"), "home.urdf"),
     DescriptionError, "home.urdf: <home>/<joint name='crank_joint'>: value 1e+09 is far outside its limits"),
    ("RobotData of another robot", _with_rd(lambda r, rd, q: pd.dynamics.inverse_dynamics(r, rd, q, q * 0, q * 0)),
     InputError, "fourbar: rd is a RobotData of robot 'gough_stewart', not of this one"),
    ("RobotData None", _with_rd(lambda r, rd, q: pd.kinematics.forward_kinematics(r, rd, [0.5]), other=False),
     InputError, "fourbar: rd must be a RobotData of this robot (fourbar.create_data()), got NoneType"),
    ("RobotData of another robot to FD", _with_rd(lambda r, rd, q: pd.dynamics.forward_dynamics(r, rd, q, q * 0, q * 0)),
     InputError, "rd is a RobotData of robot 'gough_stewart'"),
    ("task_pose NaN q", _nan(lambda r, rd, q, qn, z, K, D, C: K.task_pose(r, rd, qn)), InputError,
     "q: non-finite value(s) at index [1]"),
    ("velocity_map NaN q", _nan(lambda r, rd, q, qn, z, K, D, C: K.velocity_map(r, rd, qn)), InputError, "q: non-finite"),
    ("forward dynamics NaN tau", _nan(lambda r, rd, q, qn, z, K, D, C: D.forward_dynamics(r, rd, q, z, z * np.nan)),
     InputError, "joint efforts tau: non-finite value(s) at index [0, 1, 2]"),
    ("closure residual NaN q", _nan(lambda r, rd, q, qn, z, K, D, C: C.residual(r, rd, qn)), InputError, "q: non-finite"),
    ("closure drift NaN v", _nan(lambda r, rd, q, qn, z, K, D, C: C.drift(r, rd, q, z * np.nan)), InputError,
     "v: non-finite"),
    ("Wide-Open inverse dynamics at its type-II singularity", lambda: _wide_open_near_type_ii(3e-4), pd.SingularityError,
     "wide_open: inverse dynamics: parallel (type-II) singularity, condition number 1.68e+06 > 1e+06"),
    ("workspace resolution beyond the limit", lambda: __import__("parallel_dyn.workspace").workspace.analyse(
        "wide_open", 1_000_000), InputError, "resolution 1000000 is more than the limit of 100 grid points per axis"),
]


@pytest.mark.parametrize("call,exc,words", [r[1:] for r in API_ROWS_27], ids=[r[0] for r in API_ROWS_27])
def test_api_bad_input_27(call, exc, words):
    test_api_bad_input(call, exc, words)


def test_near_a_type_ii_singularity_inverse_dynamics_warns():
    with pytest.warns(pd.kinematics.SingularityWarning, match=r"wide_open: inverse dynamics: near a parallel "
                                                               r"\(type-II\) singularity, condition number 5.03e\+04"):
        res = _wide_open_near_type_ii(0.01)
    assert np.abs(res.tau_a).max() > 1e4  # what the warning is about


def _epr_yaml(tmp, text, tree=None):
    urdf, yml = _epr(tmp)
    yml.write_text(text)
    if tree is not None:
        urdf.write_text(tree(urdf.read_text()))
    return [str(urdf), str(yml)]


IMPORT = ["import", "epr"]
CLI_ROWS_27 = [
    ("study runs 1e7", lambda tmp: STUDY[:2] + ["--runs", "10000000", "--out", str(tmp)],
     "--runs 10000000 x 5 levels x 4 configurations has 2e+08 runs; the limit is 1e+05 (studies.runner.MAX_STUDY_RUNS)"),
    ("study levels 0,0", lambda tmp: STUDY[:2] + ["--levels", "0,0", "--out", str(tmp)], "--levels: 0 given twice"),
    ("workspace resolution 2000", lambda tmp: ["workspace", "wide_open", "--resolution", "2000"],
     "resolution 2000 is more than the limit of 100 grid points per axis (workspace.MAX_WORKSPACE_RESOLUTION"),
    ("workspace resolution 0", lambda tmp: ["workspace", "wide_open", "--resolution", "0"],
     "resolution must be at least 3 grid points per axis, got 0"),
    ("workspace compared with itself", lambda tmp: ["workspace", "wide_open", "--compare", "wide-open"],
     "--compare 'wide-open' is the robot itself"),
    ("workspace rad against m^3", lambda tmp: ["workspace", "fourbar", "--compare", "wide_open"],
     "cannot compare 'fourbar' with 'wide_open': their workspaces are measured over different coordinates, "
     "['phi'] [task units] and ['x', 'y', 'z'] [m^3]"),
    ("veloce-l1 duration 1e9", lambda tmp: ["reproduce", "veloce-l1", "--duration", "1e9", "--out", str(tmp)],
     "veloce-l1: --duration 1e+09 s is 1e+13 control periods of 0.0001 s; the limit is 1e+07"),
    ("import epr name_mot a mapping", lambda tmp: IMPORT + _epr_yaml(
        tmp, "closed_loop: [[coupler, rocker]]\ntype: ['3d']\nname_mot: {crank_joint: 1}\n") + ["--out", str(tmp / "o.urdf")],
     "robot.yaml: 'name_mot' must be a list, got {'crank_joint': 1}"),
    ("import epr name_mot nested", lambda tmp: IMPORT + _epr_yaml(
        tmp, "closed_loop: [[coupler, rocker]]\ntype: ['3d']\nname_mot: [[crank_joint]]\n") + ["--out", str(tmp / "o.urdf")],
     "robot.yaml: name_mot[0] must be a string, got ['crank_joint']"),
    ("import epr type a mapping inside", lambda tmp: IMPORT + _epr_yaml(
        tmp, "closed_loop: [[coupler, rocker]]\ntype: [{a: 1}]\nname_mot: [crank_joint]\n") + ["--out", str(tmp / "o.urdf")],
     "robot.yaml: type[0] must be a string, got {'a': 1}"),
    ("import epr billion laughs", lambda tmp: IMPORT + _epr_yaml(tmp, LAUGHS) + ["--out", str(tmp / "o.urdf")],
     "robot.yaml: YAML alias *a (line 2): aliases are not accepted"),
    ("import epr joint without parent", lambda tmp: IMPORT + _epr_yaml(
        tmp, "closed_loop: [[coupler, rocker]]\ntype: ['3d']\nname_mot: [crank_joint]\n",
        lambda t: re.sub(r'(<joint name="rocker_joint".*?)<parent [^>]*/>', r"\1", t, count=1, flags=re.S))
     + ["--out", str(tmp / "o.urdf")], "robot.urdf: <joint name='rocker_joint'>: no <parent link=...>"),
    ("import --out the input", lambda tmp: IMPORT + [*map(str, _epr(tmp)), "--out", str(tmp / "robot.urdf")],
     "robot.urdf: is the input file"),
    ("import empty --coordinates", lambda tmp: IMPORT + [*map(str, _epr(tmp)), "--out", str(tmp / "o.urdf"),
                                                          "--coordinates", " "], "--coordinates #1: ' ' names no task coordinate"),
    ("view --html of a mesh outside the robot", lambda tmp: ["view", str(_mesh_robot(tmp, "package://secret/key.stl")),
                                                              "--html", str(tmp / "v.html")],
     "mesh 'package://secret/key.stl' is"),
]


@pytest.mark.parametrize("argv,words", [r[1:] for r in CLI_ROWS_27], ids=[r[0] for r in CLI_ROWS_27])
def test_cli_bad_input_27(tmp_path, capsys, argv, words):
    test_cli_bad_input(tmp_path, capsys, argv, words)
    assert not (tmp_path / "v.html").exists()


def test_runs_csv_cut_and_duplicate_rows_are_dropped_and_redone(tmp_path, capsys):
    """A row cut to 4 fields is no result (was: failed forever, never retried); of two rows of one key the
    first ok one stays; the file is rewritten without them."""
    from parallel_dyn.cases.gough_stewart import ectc_study
    from parallel_dyn.studies import runner
    path = tmp_path / "runs.csv"
    ok = "p1-c1-l0-r0-s0-d3.5,1,0.0,0,0,3.5,ok,,1.5,1,1,1,1\n"
    path.write_text(",".join(ectc_study.FIELDS) + "\n" + "p1-c1-l0-r1-s0-d3.5,1,0.0,1\n" + ok
                    + ok.replace("1.5", "2.5"))
    results = runner.ResultFile(path, ectc_study.FIELDS)
    results.close()
    assert list(results.done) == ["p1-c1-l0-r0-s0-d3.5"] and results.done["p1-c1-l0-r0-s0-d3.5"]["iae_pos"] == "1.5"
    assert path.read_text().splitlines()[1:] == [ok.strip()]
    assert "2 malformed or duplicate row(s) removed" in capsys.readouterr().err
    with pytest.raises(InputError, match="run 'a' is asked for twice"):
        runner.run_tasks(None, [runner.Task("a", {}), runner.Task("a", {})], path, ectc_study.FIELDS, None)


def test_an_unavailable_module_says_why_once_and_that_the_run_goes_on_in_python(capsys, monkeypatch):
    from parallel_dyn import native
    ext = native.Extension("parallel_dyn.native._nowhere27")
    monkeypatch.setattr(native, "_failures", {})
    monkeypatch.setattr(native, "_said", set())
    assert native.load(ext=ext) is None and native.load(ext=ext) is None
    assert capsys.readouterr().err == ("parallel_dyn.native: _nowhere27 is unavailable, the simulation runs in Python: "
                                       "parallel_dyn.native._nowhere27 is not installed (the build at `pip install` "
                                       "did not make it: reinstall, and read the build's output)\n")
