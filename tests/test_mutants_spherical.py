"""parallel_dyn.spherical against its mutmut mutants (pyproject.toml [tool.mutmut]).

The merged model must be the same mechanism as the three revolutes it replaces: at matched
configurations (the ball's rotation = the product of the three rotations, seen in j1's frame) every
body, frame and geometry has the same world placement, and for matched velocities (the ball's angular
velocity = the relative one of the body after j3) the kinetic and potential energies, the centre of mass
and the total mass are the same; the joints it does not touch keep their limits, efforts, armature,
friction. Then the words of each refusal. Equivalent mutants: tools/equivalent_mutants.md."""
import numpy as np
import pinocchio as pin
import pytest

from parallel_dyn.description import SphericalSpec
from parallel_dyn.errors import DescriptionError
from parallel_dyn.spherical import _PER_COORDINATE, MAX_DROPPED_MASS, _axis, merge_spherical

LIM = '<limit effort="{e}" velocity="{v}" lower="{lo}" upper="{hi}"/>'


def _inertial(mass, com="0 0 0", ixx=0.01):
    return (f'<inertial><origin xyz="{com}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="0.02" izz="0.03" ixy="0.001" ixz="0" iyz="0.002"/></inertial>')


def _joint(name, parent, child, xyz, rpy, axis, type_="revolute", limit=(1, 2, -1, 1)):
    lim = LIM.format(e=limit[0], v=limit[1], lo=limit[2], hi=limit[3])
    return (f'<joint name="{name}" type="{type_}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{lim}</joint>')


def _visual(xyz):
    return f'<visual><origin xyz="{xyz}"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual>'


def urdf(d1="", d2="", j2_xyz="0 0 0", j3_xyz="0 0 0", axes=("1 0 0", "0 1 0", "0 0 1"), j3_type="revolute",
         rpy=("0.3 -0.2 0.1", "0.2 0.1 -0.3"), base=""):
    """base -r0 (revolute z)- l0 -j1- d1 -j2- d2 -j3- l3 -r4 (prismatic x)- l4, a fixed 'tool' on l3;
    j1, j2, j3 rotated origins with axes meeting at j1's origin; d1, d2 massless unless given."""
    return (f'<robot name="ballbot"><link name="base">{base}</link>'
            f'<link name="l0">{_inertial(1.0, "0.1 0 0")}{_visual("0.1 0 0")}</link>'
            f'<link name="d1">{d1}</link><link name="d2">{d2}</link>'
            f'<link name="l3">{_inertial(2.0, "0.05 0.02 0.1", 0.04)}{_visual("0 0 0.1")}</link>'
            f'<link name="l4">{_inertial(0.5, "0 0.1 0")}{_visual("0.2 0 0")}</link><link name="tool"/>'
            + _joint("r0", "base", "l0", "0 0 0.1", "0 0 0", "0 0 1", limit=(5, 6, -2, 2))
            + _joint("j1", "l0", "d1", "0.2 0 0", "0.1 0.2 0.3", axes[0])
            + _joint("j2", "d1", "d2", j2_xyz, rpy[0], axes[1])
            + _joint("j3", "d2", "l3", j3_xyz, rpy[1], axes[2], type_=j3_type)
            + _joint("r4", "l3", "l4", "0.3 0.1 0", "0 0.2 0", "1 0 0", type_="prismatic", limit=(7, 8, -0.1, 0.4))
            + '<joint name="tool_fix" type="fixed"><parent link="l3"/><child link="tool"/>'
              '<origin xyz="0 0 0.25" rpy="0.5 0 0"/></joint></robot>')


SPEC = (SphericalSpec("ball", ("j1", "j2", "j3")),)


def _models(text=None):
    """The revolute model (a payload frame with its inertia appended on l3) and its visual geometry."""
    text = text or urdf()
    m = pin.buildModelFromXML(text)
    l3 = m.getFrameId("l3")
    payload = pin.Inertia(0.3, np.array([0.0, 0.05, 0.0]), np.diag([1e-3, 2e-3, 3e-3]))
    m.addFrame(pin.Frame("payload", m.frames[l3].parentJoint, l3, m.frames[l3].placement, pin.FrameType.OP_FRAME,
                         payload), True)
    g = pin.buildGeomFromUrdfString(m, text, pin.GeometryType.VISUAL)
    return m, g


def merged(text=None, specs=SPEC):
    m, g = _models(text)
    return m, g, *merge_spherical(m, [g], specs, "ballbot.urdf")


def _matched(m, mb, rng):
    """(q, v) of the revolute model and (qb, vb) of the merged one describing the same motion."""
    q = rng.uniform(-1, 1, m.nq)
    v = rng.normal(size=m.nv)
    d = m.createData()
    pin.forwardKinematics(m, d, q, v)
    j0, j1, j3 = (m.getJointId(n) for n in ("r0", "j1", "j3"))
    ball = d.oMi[j0] * m.jointPlacements[j1]  # the ball's frame at zero rotation
    offset3 = m.jointPlacements[m.getJointId("j2")] * m.jointPlacements[j3]
    R = ball.rotation.T @ (d.oMi[j3] * offset3.inverse()).rotation
    w_rel = d.oMi[j3].rotation @ d.v[j3].angular - d.oMi[j0].rotation @ d.v[j0].angular  # world
    qb, vb = np.zeros(mb.nq), np.zeros(mb.nv)
    for name in ("r0", "r4"):
        a, b = m.joints[m.getJointId(name)], mb.joints[mb.getJointId(name)]
        qb[b.idx_q], vb[b.idx_v] = q[a.idx_q], v[a.idx_v]
    jb = mb.joints[mb.getJointId("ball")]
    qb[jb.idx_q:jb.idx_q + 4] = pin.Quaternion(R).coeffs()
    vb[jb.idx_v:jb.idx_v + 3] = (ball.rotation @ R).T @ w_rel  # the ball's velocity: in its child frame
    return q, v, qb, vb


def test_the_ball_is_the_same_mechanism():
    m, g, mb, (gb,) = merged()
    assert mb.name == m.name == "ballbot" and mb.nq == m.nq + 1 and mb.nv == m.nv
    assert [mb.names[j] for j in range(mb.njoints)] == ["universe", "r0", "ball", "r4"]
    assert mb.joints[mb.getJointId("ball")].shortname() == "JointModelSpherical"
    rng = np.random.default_rng(0)
    for _ in range(3):
        q, v, qb, vb = _matched(m, mb, rng)
        d, db = m.createData(), mb.createData()
        for model, data, qq, vv in ((m, d, q, v), (mb, db, qb, vb)):
            pin.forwardKinematics(model, data, qq, vv)
            pin.updateFramePlacements(model, data)
        names = [mb.frames[f].name for f in range(len(mb.frames))]
        assert sorted(names) == sorted({m.frames[f].name for f in range(len(m.frames))} - {"j1", "j2", "j3"} | {"ball"})
        renamed = {"j1": "ball", "j2": "ball", "j3": "ball"}  # what hung on j2, j3 hangs on the ball
        ball_f = mb.frames[mb.getFrameId("ball")]
        assert mb.frames[ball_f.parentFrame].name == m.frames[m.frames[m.getFrameId("j1")].parentFrame].name == "l0"
        for f in range(1, len(m.frames)):
            fr = m.frames[f]
            if fr.name in ("j1", "j2", "j3"):
                continue
            fb = mb.getFrameId(fr.name)
            assert mb.frames[fb].type == fr.type, fr.name
            if fr.name not in ("d1", "d2"):  # the massless links inside the ball turn with it
                np.testing.assert_allclose(db.oMf[fb].homogeneous, d.oMf[f].homogeneous, atol=1e-12, err_msg=fr.name)
            parent = m.frames[fr.parentFrame].name
            assert mb.frames[mb.frames[fb].parentFrame].name == renamed.get(parent, parent), fr.name
            assert mb.frames[fb].inertia == fr.inertia, fr.name
        assert m.frames[m.getFrameId("payload")].inertia.mass == 0.3
        jb = mb.joints[mb.getJointId("ball")]  # the ball's frame: j1's, turned by the ball's rotation
        ball = (d.oMi[m.getJointId("r0")] * m.jointPlacements[m.getJointId("j1")]
                * pin.SE3(pin.Quaternion(qb[jb.idx_q:jb.idx_q + 4]).matrix(), np.zeros(3)))
        np.testing.assert_allclose(db.oMf[mb.getFrameId("ball")].homogeneous, ball.homogeneous, atol=1e-12)
        # the same bodies: mass, centre of mass, kinetic and potential energy
        assert pin.computeTotalMass(mb) == pytest.approx(pin.computeTotalMass(m), rel=1e-15)
        np.testing.assert_allclose(pin.centerOfMass(mb, db, qb), pin.centerOfMass(m, d, q), atol=1e-12)
        assert pin.computeKineticEnergy(mb, db, qb, vb) == pytest.approx(pin.computeKineticEnergy(m, d, q, v), rel=1e-12)
        assert pin.computePotentialEnergy(mb, db, qb) == pytest.approx(pin.computePotentialEnergy(m, d, q), rel=1e-12)
        # the geometry follows its bodies
        gd, gdb = pin.GeometryData(g), pin.GeometryData(gb)
        pin.updateGeometryPlacements(m, d, g, gd)
        pin.updateGeometryPlacements(mb, db, gb, gdb)
        assert [o.name for o in gb.geometryObjects] == [o.name for o in g.geometryObjects]
        for k, o in enumerate(g.geometryObjects):
            np.testing.assert_allclose(gdb.oMg[k].homogeneous, gd.oMg[k].homogeneous, atol=1e-12, err_msg=o.name)
            assert mb.frames[gb.geometryObjects[k].parentFrame].name == m.frames[o.parentFrame].name


def test_gravity_and_the_other_joints_data_are_kept():
    m, g = _models()
    m.gravity.linear = np.array([0.1, -0.2, -3.7])
    attrs = [a for a in _PER_COORDINATE if hasattr(m, a)]
    assert len(attrs) >= 10  # this Pinocchio's per-coordinate arrays
    for k, attr in enumerate(attrs):
        setattr(m, attr, np.arange(1.0, len(getattr(m, attr)) + 1) * (k + 2))
    mb, _ = merge_spherical(m, [g], SPEC, "ballbot.urdf")
    np.testing.assert_array_equal(mb.gravity.linear, [0.1, -0.2, -3.7])
    assert m.nq == m.nv and mb.nq == mb.nv + 1  # the revolute model's indices serve both sizes
    for name in ("r0", "r4"):
        a, b = m.joints[m.getJointId(name)], mb.joints[mb.getJointId(name)]
        for attr in attrs:
            dst = getattr(mb, attr)
            assert dst[b.idx_q if len(dst) == mb.nq else b.idx_v] == getattr(m, attr)[a.idx_q], (name, attr)
    m, g = _models()  # the URDF's own numbers
    mb, _ = merge_spherical(m, [g], SPEC, "ballbot.urdf")
    r4 = mb.joints[mb.getJointId("r4")]
    assert (mb.lowerPositionLimit[r4.idx_q], mb.upperPositionLimit[r4.idx_q], mb.effortLimit[r4.idx_v],
            mb.velocityLimit[r4.idx_v]) == (-0.1, 0.4, 7.0, 8.0)


def test_no_ball_leaves_the_model_alone():
    m, g = _models()
    assert merge_spherical(m, [g], (), "x") == (m, [g])


def test_a_dummy_link_up_to_the_dropped_mass_is_accepted():
    mb = merged(urdf(d1=_inertial(MAX_DROPPED_MASS), d2=_inertial(MAX_DROPPED_MASS)))[2]
    assert mb.njoints == 4


ERR = "ballbot.urdf: <spherical_joint name='ball'>: "


@pytest.mark.parametrize("text,message", [
    (urdf(j2_xyz="0 0.001 0"), "the axes must meet at the origin of 'j1', but the origin of 'j2' is 0.001 m away"),
    (urdf(j3_xyz="0 0 -0.02"), "the axes must meet at the origin of 'j1', but the origin of 'j3' is 0.02 m away"),
    (urdf(d1=_inertial(1.5e-6)), "the link carried by 'j1' has mass 1.5e-06 kg; the links inside a ball joint must be massless"),
    (urdf(d2=_inertial(0.25)), "the link carried by 'j2' has mass 0.25 kg; the links inside a ball joint must be massless"),
    (urdf(j3_type="continuous"), "the three joints must be revolute joints with one coordinate"),
    (urdf(axes=("1 0 0", "0 1 0", "0 1 0"), rpy=("0 0 0", "0 0 0")), "the three axes are not independent at q = 0 (a ball needs three "
                                             "independent rotation axes)"),
])
def test_refusals(text, message):
    with pytest.raises(DescriptionError) as e:
        merged(text)
    assert str(e.value) == ERR + message


def test_the_universe_keeps_a_fixed_base_links_inertia():
    m, g = _models(urdf(base=_inertial(3.0, "0.1 0.2 0.3")))
    assert m.inertias[0].mass == 3.0
    mb, _ = merge_spherical(m, [g], SPEC, "ballbot.urdf")
    np.testing.assert_allclose(mb.inertias[0].matrix(), m.inertias[0].matrix(), rtol=1e-15)


def test_the_axis_of_each_revolute_joint_model():
    """_axis is the unit axis: the joint's rotation by 1 rad is exp3(axis)."""
    for jm in (pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ(),
               pin.JointModelRevoluteUnaligned(np.array([0.48, -0.6, 0.64]))):
        m = pin.Model()
        m.addJoint(0, jm, pin.SE3.Identity(), "j")
        d = m.createData()
        pin.forwardKinematics(m, d, np.array([1.0]))
        np.testing.assert_allclose(_axis(m.joints[1]), pin.log3(d.oMi[1].rotation), atol=1e-15, err_msg=jm.shortname())


def test_the_axes_meet_within_a_nanometre():
    assert merged(urdf(j2_xyz="1e-9 0 0", j3_xyz="0 0 -1e-9"))[2].njoints == 4
