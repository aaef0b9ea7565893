"""`parallel-dyn import urdf` on the onshape-to-robot URDFs of placo-examples (planar-2dof, orbita, spm):
closure at round-off, mobility, FK o IK and FD(ID) on the actuated joints, CAD gaps closed by moving an
anchor (and wider ones refused), the masked-point closure's rows, bad input (renamed, re-rooted and gapped
variants: tests/test_import_variants.py)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from parallel_dyn import closure, dynamics as D, kinematics as K
from parallel_dyn.cli import main
from parallel_dyn.description import parse
from parallel_dyn.errors import DescriptionError, InputError
from parallel_dyn.importers import import_urdf
from parallel_dyn.robot import robot_from_text

PLACO = Path("/work/shared/peer-models/placo-examples")
pytestmark = pytest.mark.skipif(not PLACO.is_dir(), reason=f"the peer models are not here ({PLACO})")
# name: (DOF, actuated joints, --actuated needed: no joint of orbita is named like a motor)
MODELS = {"planar-2dof": (2, ["motor1", "motor2"], False), "orbita": (3, ["ring1", "ring2", "ring3"], True),
          "spm": (3, ["m1", "m2", "m3"], False)}


def _import(name, path=None, **kw):
    dof, motors, given = MODELS[name]
    res = import_urdf(path or PLACO / name / "robot.urdf", actuated=motors if given else None, **kw)
    robot = robot_from_text(res.urdf_text, name)
    return res, robot, robot.create_data()


def _variant(tmp_path, name, edit) -> Path:
    """The model's URDF with `edit(text) -> text` applied, written into tmp_path."""
    p = tmp_path / f"{name}.urdf"
    p.write_text(edit((PLACO / name / "robot.urdf").read_text()))
    return p


def _shift_origin(joint, dxyz):
    """An edit moving the <origin> xyz of `joint` by dxyz [m] (in its parent link's frame)."""
    def edit(text):
        pat = re.compile(rf'(<joint name="{joint}"[^>]*>\s*<origin xyz=")([^"]*)(")')
        xyz = np.fromstring(pat.search(text).group(2), sep=" ") + dxyz
        return pat.sub(lambda m: m.group(1) + " ".join(repr(float(v)) for v in xyz) + m.group(3), text, count=1)
    return edit


@pytest.mark.parametrize("name", list(MODELS))
def test_placo_model(name):
    """Closes at round-off, has the expected mobility and motors; FK o IK gives back the motor angles
    and FD(ID) the actuated accelerations, away from home."""
    dof, motors, _ = MODELS[name]
    res, robot, rd = _import(name)
    assert list(robot.actuated_joints) == motors and robot.n_task == dof
    q = robot.q_home
    assert np.abs(closure.residual(robot, rd, q)).max() < 1e-12
    assert K.mobility(robot, rd, q) == dof
    qa = q[robot.idx_qa] + np.array([0.1, -0.07, 0.05])[:dof]
    x, qf = K.forward_kinematics(robot, rd, qa, q)
    assert np.abs(closure.residual(robot, rd, qf)).max() < 1e-12
    qa2, _ = K.inverse_kinematics(robot, rd, x, q)
    assert np.allclose(qa2, qa, atol=1e-9)
    va, aa = np.array([0.4, -0.3, 0.2])[:dof], np.array([2.0, 1.0, -1.5])[:dof]
    idr = D.inverse_dynamics_actuated(robot, rd, qa, va, aa, qf)
    D.setup_forward_dynamics(robot, rd)
    a = D.forward_dynamics(robot, rd, idr.q, idr.v, D.actuator_torque_vector(robot, idr.tau_a))
    assert np.allclose(a[robot.idx_va], aa, atol=1e-8) and np.allclose(a, idr.a, atol=1e-8)
    assert any("closing_" in n and "axes=xy" in n for n in res.notes)  # placo's default, said
    if name != "spm":  # <limit effort velocity> only (the SPM's motors have bounds): unlimited, said
        assert np.isinf(robot.model.upperPositionLimit[robot.idx_qa]).all()
        assert any("without lower/upper limits: unlimited" in n for n in res.notes)


def test_spm_cad_rounding_closed_and_logged():
    """The SPM's loops are open by 0.58 and 0.85 um at its CAD pose: each anchor is moved and logged."""
    res, robot, rd = _import("spm")
    moved = [n for n in res.notes if n.startswith("CAD tolerance 1 um")]
    assert len(moved) == 2 and "closing_m1_p2" in moved[0] and "0.577 um" in moved[0] and "0.851 um" in moved[1]
    assert np.abs(closure.residual(robot, rd, robot.q_home)).max() < 1e-15


def test_masked_point_drift_by_finite_differences():
    """The masked rows' drift is the second derivative of their residual along a motion on the manifold
    (the SPM: its masked points move along their free axis there)."""
    _, robot, rd = _import("spm")
    q = K.forward_kinematics(robot, rd, robot.q_home[robot.idx_qa] + 0.2, robot.q_home)[1]
    v = K.velocity_map(robot, rd, q) @ np.array([0.5, -0.4, 0.3])
    a = K.complete_acceleration(robot, rd, q, v, np.zeros(3))
    h = 1e-4
    r = [closure.residual(robot, rd, pin.integrate(robot.model, q, s * h * v + 0.5 * (s * h) ** 2 * a)) for s in (-1, 0, 1)]
    assert np.abs(r[0] + r[2] - 2 * r[1]).max() / h ** 2 < 1e-6  # J a + J_dot v = 0
    assert robot.closure_rows is not None and robot.nc == 4  # 2 rows of each masked point


def test_gap_beyond_tolerance_refused(tmp_path):
    """A ball closure 1 mm out of the planar robot's plane cannot close: refused, naming the loop and gap;
    the masked default (the point free along the loop's axis) accepts the same file."""
    path = _variant(tmp_path, "planar-2dof", _shift_origin("closing_effector_2_frame", np.array([0, 0, 1e-3])))
    with pytest.raises(DescriptionError, match=r"1 of 1 loops cannot close, open beyond the CAD tolerance \(1 um\) at "
                                               r"the best assembly with every joint free: 'closing_effector' "
                                               r"\(spherical\) open by 1 mm"):
        import_urdf(path, closures=["closing_effector_1:closing_effector_2:ball"])
    _, robot, rd = _import("planar-2dof", path)
    assert K.mobility(robot, rd, robot.q_home) == 2


def test_closure_types(tmp_path):
    """A --closure on a closing_ pair replaces its type; revolute and ball on the planar loop keep 2 DOF, a
    weld holds the two links' relative turn too (1 DOF for 2 motors: warned)."""
    for kind, ctype, rows, dof in (("ball", "spherical", 3, 2), ("revolute", "revolute", 6, 2),
                                   ("axes=yx", "masked_point", 2, 2), ("weld", "weld", 6, 1)):
        res, robot, rd = _import("planar-2dof", closures=[f"closing_effector_1:closing_effector_2:{kind}"])
        c, = robot.closures
        assert (c.spec.type, robot.nc) == (ctype, rows) and K.mobility(robot, rd, robot.q_home) == dof
        assert any("warning: mobility 1 for 2 motors" in n for n in res.notes) == (dof == 1)
        if kind.startswith("axes"):
            assert c.spec.axes == "xy"


def test_a_masked_point_robot_simulates_on_the_generic_plant():
    """plant='auto' runs a masked-point robot on the compiled generic plant (its rows: the point's kept axes),
    the loop closed at round-off on its two axes; plant='closed-chain' on the Python plant's KKT solve over
    the closure rows (dynamics.kkt_dynamics: Pinocchio's constraint models have no masked point), which
    says so, and follows it."""
    from types import SimpleNamespace
    from parallel_dyn import controllers as ctl, simulation as S
    _, robot, _ = _import("planar-2dof")
    rd = robot.create_data()
    n, dt = 100, 2e-3
    qa0 = robot.q_home[robot.idx_qa]
    t = np.arange(n) * dt
    ref = SimpleNamespace(t=t, qa=qa0 + 0.05 * np.sin(10 * t)[:, None], va=0.5 * np.cos(10 * t)[:, None] * np.ones(2),
                          aa=np.zeros((n, 2)))
    logs = {p: S.simulate(robot, ctl.create("pd", {"Kp": 20.0, "Kd": 1.0}, robot.n_act, dt), ref,
                          S.SimulationOptions(dt_control=dt, substeps=4, plant=p), q0=robot.q_home, v0=np.zeros(robot.nv))
            for p in ("auto", "closed-chain")}
    auto, kkt = logs["auto"], logs["closed-chain"]
    assert auto.metadata["plant"] == "reduced" and auto.metadata["plant_family"] == "generic"
    assert np.abs(auto["qa"] - qa0).max() > 1e-3  # it moved
    assert max(np.abs(closure.residual(robot, rd, q)).max() for q in auto["q"]) < 1e-12
    assert kkt.metadata["plant"] == "closed-chain" and "masked points (closing_effector)" in kkt.metadata["engine_reason"]
    assert max(np.abs(closure.residual(robot, rd, q)).max() for q in kkt["q"]) < 1e-6
    assert np.abs(kkt["qa"] - auto["qa"]).max() < 0.02 * np.abs(auto["qa"] - qa0).max()


def _without_closing_2(text):
    return text.replace('<link name="closing_effector_2">', '<link name="closing_effector_b">').replace(
        '<child link="closing_effector_2" />', '<child link="closing_effector_b" />')


BAD = [  # (id, edit of planar-2dof's URDF or None, extra argv, words of the one-line error)
    ("unknown closure frame", None, ["--closure", "closing_effector_1:nosuch"],
     "--closure 'closing_effector_1:nosuch': no link or joint named 'nosuch'"),
    ("unknown closure type", None, ["--closure", "closing_effector_1:effector:hinge"],
     "type 'hinge' is not ball, revolute, weld or axes=AXES"),
    ("masked axes twice", None, ["--closure", "closing_effector_1:effector:axes=xx"], "type 'axes=xx' is not"),
    ("unknown actuated joint", None, ["--actuated", "motor1,nojoint"],
     "--actuated 'nojoint': no such joint; the moving joints are passive1, motor1, passive2, motor2"),
    ("fixed actuated joint", None, ["--actuated", "effector_frame"], "--actuated 'effector_frame': a fixed joint"),
    ("closing pair with a frame missing", _without_closing_2, [],
     "closing frame 'closing_effector_1' has no partner 'closing_effector_2'"),
    ("no motor named", lambda t: t.replace('"motor1"', '"j1"').replace('"motor2"', '"j2"'), [],
     "no joint is named like a motor; give --actuated J1,J2,... among the moving joints passive1, j1, passive2, j2 "
     "(on the base: j1,j2)"),
    ("unknown task frame", None, ["--task", "nolink"], "task frame 'nolink' is not a link or joint"),
    ("gap beyond tolerance", _shift_origin("closing_effector_2_frame", np.array([0, 0, 1e-3])),
     ["--closure", "closing_effector_1:closing_effector_2:ball"], "'closing_effector' (spherical) open by 1 mm"),
]


@pytest.mark.parametrize("edit,argv,words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_cli_bad_input(tmp_path, capsys, edit, argv, words):
    src = _variant(tmp_path, "planar-2dof", edit) if edit else PLACO / "planar-2dof" / "robot.urdf"
    rc = main(["import", "urdf", str(src), "--out", str(tmp_path / "o.urdf"), *argv])
    err = capsys.readouterr().err
    assert rc == 2 and words in err and str(src) in err and len(err.strip().splitlines()) == 1, err


def test_cli_writes_a_loadable_file(tmp_path, capsys):
    out = tmp_path / "orbita.urdf"
    main(["import", "urdf", str(PLACO / "orbita" / "robot.urdf"), "--out", str(out), "--actuated", "ring1,ring2,ring3"])
    assert "wrote" in capsys.readouterr().out
    robot = robot_from_text(out.read_text(), str(out))
    assert robot.n_act == 3 and np.abs(closure.residual(robot, robot.create_data(), robot.q_home)).max() < 1e-12


@pytest.mark.parametrize("attrs,words", [('type="masked_point"', "a masked_point needs 'axes'"),
                                         ('type="masked_point" axes="xw"', "axes='xw': give each of x, y, z"),
                                         ('type="spherical" axes="xy"', "'axes' is for type 'masked_point'")])
def test_format_masked_point_refusals(attrs, words):
    res, _, _ = _import("planar-2dof")
    text = re.sub(r'type="masked_point" axes="xy"', attrs, res.urdf_text)
    with pytest.raises(DescriptionError, match=re.escape(words)):
        parse(text, "f.urdf")
