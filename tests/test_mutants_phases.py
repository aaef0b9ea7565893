"""parallel_dyn.phases against its mutmut mutants (pyproject.toml [tool.mutmut]).

A four-bar whose rocker tip can be welded to the world at a pose given at run time (`pose="runtime"`),
with three phases. The independent check of a runtime pose: welded where forward kinematics puts the
tip (any rotation, given as a pin.SE3 or a 4x4 matrix), the closure's residual is zero; moved by d, its
position rows are d seen in the tip's frame. Then the views (what they share with the robot, what not)
and the words of every refusal. Equivalent mutants: tools/equivalent_mutants.md."""
import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, phases
from parallel_dyn.errors import InputError, UnknownNameError
from parallel_dyn.robot import robot_from_text

TIP = ('<loop_closure name="tip" type="weld" pose="runtime"><link1 link="rocker" xyz="0.8 0 0" rpy="0.1 0 0"/>'
       '<link2 link="world" xyz="1.2 0.1 0.4" rpy="0 0.3 0"/></loop_closure>')
PHASES = ('<phase name="free" closures="loop" default="true"/><phase name="held" closures="loop tip"/>'
          '<phase name="open" closures=""/><phase name="tip_only" closures="tip"/>')


@pytest.fixture(scope="module")
def robot():
    text = pd.load("fourbar").urdf_text.replace("</robot>", TIP + PHASES + "</robot>")
    return robot_from_text(text.replace('<robot name="fourbar">', '<robot name="legged">'), "legged.urdf")


def _tip_pose(r, q):
    """World placement of the tip closure's link1 anchor at q (forward kinematics)."""
    d = r.model.createData()
    pin.forwardKinematics(r.model, d, q)
    jid = r.model.getJointId("rocker_joint")
    return d.oMi[jid] * pin.SE3(pin.rpy.rpyToMatrix(0.1, 0, 0), np.array([0.8, 0, 0]))


def test_phases_and_their_closures(robot):
    r = robot
    assert phases.phase_names(r) == ("free", "held", "open", "tip_only")
    assert [c.spec.name for c in r.closures] == ["loop"] and r.nc == 3  # the default phase
    views = {p: phases.with_phase(r, p) for p in (None, "free", "held", "open", "tip_only")}
    assert {p: [c.spec.name for c in v.closures] for p, v in views.items()} == {
        None: ["loop", "tip"], "free": ["loop"], "held": ["loop", "tip"], "open": [], "tip_only": ["tip"]}
    assert {p: v.nc for p, v in views.items()} == {None: 9, "free": 3, "held": 9, "open": 0, "tip_only": 6}
    assert {p: v.phase for p, v in views.items()} == {p: p for p in views}
    for v in views.values():
        assert v.model is r.model and v is not r  # one model (one RobotData layout) for every phase
    # the robot itself is left as loaded
    assert [c.spec.name for c in r.closures] == ["loop"] and [c.name for c in r.description.closures] == ["loop"]
    # a runtime closure without a pose keeps its described world anchor
    tip = views["held"].closures[1].spec
    assert (tip.link2.link, tip.link2.xyz, tip.link2.rpy) == ("world", (1.2, 0.1, 0.4), (0.0, 0.3, 0.0))


def test_a_runtime_pose_anchors_the_closure_where_it_is_given(robot):
    r = robot
    rd0 = r.create_data()
    q = closure.solve_closure(r, rd0, r.q_home)
    M = _tip_pose(r, q)
    for given in (M, M.homogeneous):  # a pin.SE3 or a 4x4 matrix
        v = phases.with_phase(r, "held", {"tip": given})
        res = closure.residual(v, v.create_data(), q)
        assert np.abs(res).max() < 1e-12
        spec = v.closures[1].spec
        assert spec.link2.link == "world" and spec.link1 == r.description.every_closure()[1].link1
        np.testing.assert_allclose(spec.link2.xyz, M.translation, atol=1e-15)
        np.testing.assert_allclose(pin.rpy.rpyToMatrix(*spec.link2.rpy), M.rotation, atol=1e-14)
    d = np.array([0.01, -0.02, 0.03])
    moved = pin.SE3(M.rotation, M.translation + d)
    v = phases.with_phase(r, None, {"tip": moved})  # every closure: the runtime one posed too
    res = closure.residual(v, v.create_data(), q)
    np.testing.assert_allclose(res[:3], 0, atol=1e-12)  # the four-bar's own loop stays closed
    np.testing.assert_allclose(res[3:6], M.rotation.T @ d, atol=1e-12)  # anchor 2 - anchor 1, in anchor 1's frame
    np.testing.assert_allclose(res[6:], 0, atol=1e-12)


SRC = "legged.urdf: pose of closure"


@pytest.mark.parametrize("phase,poses,error,message", [
    ("hop", None, UnknownNameError, "legged.urdf: unknown phase 'hop'; phases are ['free', 'held', 'open', "
                                    "'tip_only']"),
    ("held", {"toe": np.eye(4)}, UnknownNameError, f"{SRC} 'toe' (phase 'held'): no such closure"),
    (None, {"toe": np.eye(4)}, UnknownNameError, f"{SRC} 'toe' (phase None): no such closure"),
    ("held", {"loop": np.eye(4)}, InputError,
     f"{SRC} 'loop' (phase 'held'): the closure is not declared pose=\"runtime\""),
    ("free", {"tip": np.eye(4)}, InputError, f"{SRC} 'tip' (phase 'free'): the closure is not active in this phase"),
    ("held", {"tip": np.eye(3)}, InputError,
     f"{SRC} 'tip': a pose is a pinocchio.SE3 or a 4x4 homogeneous matrix, got shape (3, 3)"),
    ("held", {"tip": np.full((4, 4), np.nan)}, InputError, f"{SRC} 'tip': non-finite pose"),
    ("held", {"tip": np.diag([1.0, 1.0, -1.0, 1.0])}, InputError, f"{SRC} 'tip': the rotation is not a proper rotation matrix"),
    ("held", {"tip": np.diag([1.0, 1.0, 1.0 + 1e-6, 1.0])}, InputError,
     f"{SRC} 'tip': the rotation is not a proper rotation matrix"),
    ("held", {"tip": np.diag([1.0, 1.0, 1.0 + 3e-9, 1.0])}, InputError,  # orthogonal to 1e-9
     f"{SRC} 'tip': the rotation is not a proper rotation matrix"),
])
def test_refusals(robot, phase, poses, error, message):
    with pytest.raises(error) as e:
        phases.with_phase(robot, phase, poses)
    assert str(e.value) == message


def test_non_finite_translations_and_rotations_are_refused(robot):
    for bad in ((0, 3), (2, 1)):
        T = np.eye(4)
        T[bad] = np.inf
        with pytest.raises(InputError, match=r"'tip': non-finite pose$"):
            phases.with_phase(robot, "held", {"tip": T})
    rng = np.random.default_rng(0)
    for _ in range(20):  # rotations written to 1e-12 (their determinants 1 to round-off, either side): accepted
        T = np.eye(4)
        T[:3, :3] = np.round(pin.exp3(rng.normal(size=3)), 12)
        assert phases.with_phase(robot, "held", {"tip": T}).nc == 9
    assert phases.with_phase(robot, "held", {"tip": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}).nc == 9
