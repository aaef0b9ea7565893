"""parallel_dyn.simulation.plants (the family registry, generic.py, readers.py, translating.py, ups.py)
against their mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: the layouts' numbers read from the URDF text itself (xml.etree, rpy by
Pinocchio's rpyToMatrix: joint origins, axes, closure anchors), the velocity priorities counted by
walking the parents (not `model.supports`), the closed chain's freedoms against the closure Jacobian,
and each compiled plant's tree accelerations against pin.constraintDynamics (no Baumgarte term) at
consistent states made by closure.py, on the Delta (also with its platform turned and a closure's ends
swapped), the Veloce (a prismatic platform part), the Gough-Stewart platform (also carrying a two-joint
arm), the four-bar and its masked / geared variant (dynamics.kkt_dynamics there). Every refusal is
made by a hand-edited URDF and its words checked whole. Equivalent mutants: tools/equivalent_mutants.md."""
import re
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from conftest import arm_urdf
from test_mutants_closure import GEARS, LOOP

import parallel_dyn as pd
from parallel_dyn import closure, native, simulation as S
from parallel_dyn.dynamics import ForwardDynamicsSettings, kkt_dynamics
from parallel_dyn.errors import InputError, ReducedPlantUnavailable
from parallel_dyn.robot import robot_from_text
from parallel_dyn.simulation import plants
from parallel_dyn.simulation.plants import generic, readers, translating, ups

EXACT = ForwardDynamicsSettings(0.0, 0.0, 1e-8, 1e-14, 1e-14, 50)  # no Baumgarte term, converged proximal
DT = 1e-5
LEG1 = '<link1 link="leg1_rod" rpy="0 0 0" xyz="0 0 0"/>'
BAR1A = '<link1 link="bar1a" rpy="0 0 0" xyz="0 0 -0.6"/>'
GEAR = '<joint_coupling name="gear" joint="j2" with="j1" polycoef="0.1 -0.5 0.3" origin="0.2 0.05"/>'
HOLD = '<joint_coupling name="hold" joint="j2" polycoef="0.4 1 2" origin="0.1 0"/>'  # no `with`: j2 = 0.5
EXTRA = ('<link name="extra_link"><inertial><mass value="0.1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" '
         'ixz="0" iyz="0"/></inertial></link><joint name="extra" type="{kind}"><parent link="{parent}"/>'
         '<child link="extra_link"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>'
         '<limit effort="1" velocity="1" lower="-3" upper="3"/></joint></robot>')


def variant(base, name, *edits):
    """`base` (a Robot) with each (old, new) replaced once in its URDF text, named `name`."""
    text = base.urdf_text
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return robot_from_text(text.replace(f'<robot name="{base.name}"', f'<robot name="{name}"', 1), name)


def with_extra(base, name, kind="revolute", parent="base"):
    """`base` with one more 1-DOF joint `extra` (of `kind`, on link `parent`) that no closure constrains."""
    return variant(base, name, ("</robot>", EXTRA.format(kind=kind, parent=parent)))


@pytest.fixture(scope="module")
def robots():
    out = {n: pd.load(n) for n in ("delta", "veloce", "gough_stewart", "fourbar")}
    out["masked"] = variant(out["fourbar"], "masked", ('type="spherical"', 'type="masked_point" axes="xz"'))
    for name, coupling in (("geared", GEAR), ("held", HOLD)):  # the two-joint arm of test_mutants_closure
        out[name] = robot_from_text(arm_urdf(coupling).replace('<robot name="arm">', f'<robot name="{name}">'), name)
    return out


def home(robot, q=None):
    """The closure-solved configuration near `q` (default: the robot's home)."""
    return closure.solve_closure(robot, robot.create_data(), robot.q_home if q is None else q, fixed_v=[])


def consistent_states(robot, n, seed=0, scale=0.02):
    """n consistent (q, v) near home: closure.solve_closure of a move along the closure's null space (by
    SVD of closure.py's Jacobian), and a random velocity in it."""
    rng = np.random.default_rng(seed)
    rd = robot.create_data()
    q0, out = home(robot), []
    for _ in range(n):
        q = home(robot, pin.integrate(robot.model, q0, scale * null_basis(robot, q0).T @ rng.normal(size=dof(robot, q0))))
        out.append((q, null_basis(robot, q).T @ rng.normal(size=dof(robot, q))))
        assert np.abs(closure.residual(robot, rd, q)).max() < 1e-11
    return out


def null_basis(robot, q):
    _, J = closure.residual_and_jacobian(robot, robot.create_data(), q)
    _, s, vt = np.linalg.svd(J)
    return vt[int((s > 1e-9 * s[0]).sum()):]


def dof(robot, q):
    return null_basis(robot, q).shape[0]


def handle(robot, L, q, v, options=None, frame_pose=None):
    """The compiled plant of layout L (plants.compiled_plant) on copies of (q, v), and its Plant."""
    pl = S.plant.Plant(robot, EXACT)
    o = options or S.SimulationOptions()
    q, v = np.array(q, float), np.array(v, float)
    pose = np.zeros(12) if frame_pose is None else frame_pose
    h = plants.compiled_plant(native.load(), pl, o, L, q, v, DT, np.zeros(robot.n_act), pose)
    S.engines.set_efforts(h, o, None)
    return h, pl, q, v


def assert_constraint_dynamics(robot, L, n=3, seed=1):
    """The plant of L gives pin.constraintDynamics' tree accelerations (dynamics.kkt_dynamics' where
    constraintDynamics has no model for the rows) at n consistent states under random efforts."""
    states = consistent_states(robot, n, seed)
    h, pl, _, _ = handle(robot, L, *states[0])
    rng = np.random.default_rng(seed)
    kkt = S.plant.constraint_dynamics_lacks(robot) is not None
    for q, v in states:
        tau = rng.normal(0, 3.0, robot.n_act)
        a = np.zeros(robot.nv)
        h.tree_acceleration(q, v, tau, a)
        tf = robot.S.T @ tau
        ref = (kkt_dynamics(robot, robot.create_data(), q, v, tf, EXACT) if kkt else
               pin.constraintDynamics(pl.model, pl.data, q, v, tf, pl.constraint_models, pl.constraint_datas, pl.prox))
        np.testing.assert_allclose(a, ref, rtol=0, atol=1e-9 * max(1.0, np.abs(ref).max()))


def urdf_joint(robot, name):
    """(origin SE3, axis) of joint `name`, read from the URDF text."""
    j = next(e for e in ET.fromstring(robot.urdf_text).iter("joint") if e.get("name") == name)
    return se3(j.find("origin")), np.array(j.find("axis").get("xyz").split(), float)


def urdf_anchors(robot, closure_name):
    """(link1 name, its placement, link2 name, its placement) of a <loop_closure>, from the URDF text."""
    c = next(e for e in ET.fromstring(robot.urdf_text).iter("loop_closure") if e.get("name") == closure_name)
    return c.find("link1").get("link"), se3(c.find("link1")), c.find("link2").get("link"), se3(c.find("link2"))


def se3(e):
    xyz = np.array((e.get("xyz") or "0 0 0").split(), float)
    return pin.SE3(pin.rpy.rpyToMatrix(*np.array((e.get("rpy") or "0 0 0").split(), float)), xyz)


def joint_head(name, kind, parent, child):
    """The lines of a URDF <joint> up to its (zero) origin, as the registered robots' files write them."""
    return (f'<joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin rpy="0 0 0" xyz="0 0 0"/>')


def refused(fits, robot, q, words):
    """fits(robot, q) raises ReducedPlantUnavailable with exactly `words`."""
    with pytest.raises(ReducedPlantUnavailable) as e:
        fits(robot, q)
    assert str(e.value) == words


# ---------------------------------------------------------------------------------------------- registry


@pytest.fixture
def registry(monkeypatch):
    """The registry, restored after the test (register rebinds plants._FAMILIES)."""
    monkeypatch.setattr(plants, "_FAMILIES", dict(plants._FAMILIES))
    return plants


def fake(name, layout=None, why=None):
    def fits(robot, q):
        if why is not None:
            raise ReducedPlantUnavailable(f"{robot.name}: not {name}: {why}")
        return layout
    return plants.Family(name, fits, lambda *args: (name, args), f"the {name} family")


def test_the_builtin_families_in_their_order():
    assert [f.name for f in plants.families()] == ["translating", "ups", "generic"]
    for f, mod in zip(plants.families(), (translating, ups, generic)):
        assert (f.fits, f.compiled, f.doc) == (mod.fits, mod.compiled, mod.DOC)
    assert [f.doc for f in plants.families()] == ["Delta-type robots", "platforms on U-P-S legs",
                                                  "any tree with holonomic closures"]
    assert plants.get("ups") is plants.families()[1]
    assert plants.Family("x", len, len).doc == ""


def test_register_goes_before_the_generic_family_unless_last(registry):
    a = registry.register(fake("a"))
    assert a.name == "a" and [f.name for f in registry.families()] == ["translating", "ups", "a", "generic"]
    registry.register(fake("z"), last=True)
    registry.register(fake("b"))
    assert [f.name for f in registry.families()] == ["translating", "ups", "a", "generic", "z", "b"]


def test_register_replaces_a_family_in_its_place(registry):
    new = fake("translating")
    registry.register(new)
    assert [f.name for f in registry.families()] == ["translating", "ups", "generic"]
    assert registry.get("translating") is new
    registry.register(fake("generic"), last=True)
    assert [f.name for f in registry.families()] == ["translating", "ups", "generic"]


def test_register_into_an_empty_registry(monkeypatch):
    monkeypatch.setattr(plants, "_FAMILIES", {})
    plants.register(fake("a"))
    plants.register(fake("b"))
    assert [f.name for f in plants.families()] == ["a", "b"]


def test_get_names_the_registered_families():
    with pytest.raises(InputError) as e:
        plants.get("delta")
    assert str(e.value) == "unknown plant family 'delta'; registered: translating, ups, generic"


def test_layout_tries_the_families_in_order_and_gives_every_reason(registry, robots):
    registry._FAMILIES = {}
    registry.register(fake("one", why="it has: a colon"))
    registry.register(fake("two", layout="L2"))
    registry.register(fake("three", why="no"))
    r = robots["fourbar"]
    assert registry.layout(r, None) == "L2"
    assert registry.layout(r, None, only=[]) == "L2"  # no names: every family
    with pytest.raises(ReducedPlantUnavailable) as e:
        registry.layout(r, None, only="one")
    assert str(e.value) == "fourbar: no reduced plant applies: not one: it has: a colon"
    with pytest.raises(ReducedPlantUnavailable) as e:
        registry.layout(r, None, only=("three", "one"))
    assert str(e.value) == "fourbar: no reduced plant applies: not three: no; not one: it has: a colon"
    assert registry.layout(r, None, only=["three", "two"]) == "L2"


def test_layout_passes_q_and_keeps_a_reason_whole(registry):
    """q reaches the family; a reason without the robot's name (no ': ') is kept whole; the robot's name is
    cut at the first ': ' only (a name with a space)."""
    seen = []
    registry._FAMILIES = {}
    registry.register(plants.Family("plain", lambda r, q: (_ for _ in ()).throw(ReducedPlantUnavailable("plain words")),
                                    None))
    registry.register(fake("spaced", why="no"))
    registry.register(plants.Family("last", lambda r, q: seen.append(q) or "L", None))
    robot = type("R", (), {"name": "my robot"})()
    assert registry.layout(robot, "q0") == "L" and seen == ["q0"]
    with pytest.raises(ReducedPlantUnavailable) as e:
        registry.layout(robot, "q0", only=["plain", "spaced"])
    assert str(e.value) == "my robot: no reduced plant applies: plain words; not spaced: no"


def test_layout_of_registered_robots(robots):
    for name, kind in (("delta", "translating"), ("veloce", "translating"), ("gough_stewart", "ups"),
                       ("fourbar", "generic")):
        assert plants.layout(robots[name], home(robots[name])).kind == kind


def test_the_builtin_registration(monkeypatch):
    """_register_builtin (run at import) on an empty registry: the three families, generic last."""
    monkeypatch.setattr(plants, "_FAMILIES", {})
    plants._register_builtin()
    assert [(f.name, f.fits, f.compiled, f.doc) for f in plants.families()] == \
        [(mod.NAME, mod.fits, mod.compiled, mod.DOC) for mod in (translating, ups, generic)]
    plants.register(fake("mine"))
    assert [f.name for f in plants.families()] == ["translating", "ups", "mine", "generic"]


def test_compiled_plant_is_the_layouts_family(registry):
    registry.register(fake("mine"))

    class L:
        kind = "mine"
    lay = L()
    assert registry.compiled_plant("mod", "plant", "o", lay, "q", "v", 0.1, "tau", "pose") == \
        ("mine", ("mod", "plant", "o", lay, "q", "v", 0.1, "tau", "pose"))


# ----------------------------------------------------------------------------------------------- readers


@pytest.mark.parametrize("jm, axis", [
    (pin.JointModelRX(), (1, 0, 0)), (pin.JointModelRY(), (0, 1, 0)), (pin.JointModelRZ(), (0, 0, 1)),
    (pin.JointModelPX(), (1, 0, 0)), (pin.JointModelPY(), (0, 1, 0)), (pin.JointModelPZ(), (0, 0, 1)),
    (pin.JointModelRevoluteUnaligned(np.array([0.0, 0.6, -0.8])), (0, 0.6, -0.8)),
    (pin.JointModelPrismaticUnaligned(np.array([0.8, 0.0, 0.6])), (0.8, 0, 0.6))])
def test_axis_of_each_one_dof_joint(jm, axis):
    m = pin.Model()
    m.addJoint(0, jm, pin.SE3.Identity(), "j")
    a = readers.axis(m.joints[1])  # a model's joint (a variant), as the readers get it
    assert a.dtype == float and a.shape == (3,)
    np.testing.assert_array_equal(a, axis)


def test_chunk():
    assert readers.chunk(np.arange(10), 3, 0) == [0.0, 1.0, 2.0]
    assert readers.chunk(np.arange(10), 3, 2) == [6.0, 7.0, 8.0]
    assert all(type(x) is float for x in readers.chunk(np.arange(10), 4, 1))


def test_freedoms_is_the_closure_jacobians_null_space(robots):
    for name, n in (("fourbar", 1), ("delta", 3), ("gough_stewart", 6)):
        r = robots[name]
        q = home(r)
        N = readers.freedoms(r, q)
        _, J = closure.residual_and_jacobian(r, r.create_data(), q)
        assert N.shape == (n, r.nv), name
        np.testing.assert_allclose(N @ N.T, np.eye(n), atol=1e-12)
        assert np.abs(J @ N.T).max() < 1e-12


@pytest.mark.parametrize("J, n", [(np.diag([1e3, 1e-8, 0.0]), 2),  # 1e-8 < 1e-9 x 1e3: no rank
                                   (np.diag([1.0, 1e-9, 0.0]), 2),  # at the threshold: no rank
                                   (np.diag([1.0, 2e-9, 0.0]), 1),
                                   (np.diag([1e-3, 1e-10, 0.0]), 1)])  # relative to the largest
def test_freedoms_rank_threshold(monkeypatch, J, n):
    """A singular value counts when above 1e-9 times the largest (hand-built Jacobians)."""
    monkeypatch.setattr(readers.closure, "residual_and_jacobian", lambda robot, rd, q: (None, J))
    robot = type("R", (), {"create_data": lambda self: None})()
    N = readers.freedoms(robot, None)
    assert N.shape == (n, 3)
    np.testing.assert_allclose(np.abs(N), np.eye(3)[3 - n:], atol=0)


def test_refusals_before_the_joints_are_read(robots):
    """Masked points, joint couplings and rotor inertias: the specialised families refuse at once."""
    for fits, family in ((translating.fits, "a Delta-type chain"), (ups.fits, "a U-P-S platform")):
        for name in ("geared", "masked"):
            refused(fits, robots[name], None, f"{name}: not {family}: it has masked points or joint couplings")
    r = robots["delta"].copy()
    r.model.armature[5] = 1e-6
    refused(translating.fits, r, None, "delta: not a Delta-type chain: it has rotor inertias (armature)")


def test_the_platform_free_flyer(robots):
    """One free-flyer joint, on the world."""
    for fits, family in ((translating.fits, "a Delta-type chain"), (ups.fits, "a U-P-S platform")):
        refused(fits, robots["fourbar"], None,
                f"fourbar: not {family}: it needs one free-flyer joint on the world (the platform), found 0")
    two = with_extra(robots["delta"], "two", "floating")
    refused(translating.fits, two, None,
            "two: not a Delta-type chain: it needs one free-flyer joint on the world (the platform), found 2")
    carried = with_extra(robots["fourbar"], "carried", "floating", parent="crank")
    refused(ups.fits, carried, None,
            "carried: not a U-P-S platform: it needs one free-flyer joint on the world (the platform), found 1")


def test_closure_ends(robots):
    """A spherical closure from a leg to the platform, its ends either way round; others refused."""
    r = robots["delta"]
    swapped = variant(r, "swapped", (BAR1A, BAR1A.replace("link1", "link2")),
                      ('<link2 link="platform" rpy="0 0 0" xyz="0.05 0.04 0.0"/>',
                       '<link1 link="platform" rpy="0 0 0" xyz="0.05 0.04 0.0"/>'))
    assert swapped.rigid_constraint_models[0].joint1_id == 1  # the platform first
    q = home(r)
    assert vars(translating.fits(swapped, q)) == vars(translating.fits(r, q))
    weld = variant(r, "weld", ('<loop_closure name="bar1a_S" type="spherical">', '<loop_closure name="bar1a_S" type="weld">'))
    refused(translating.fits, weld, q, "weld: not a Delta-type chain: closure 0 (bar1a_u2 - platform_free) is not spherical")
    bars = variant(r, "bars", ('<link2 link="platform" rpy="0 0 0" xyz="0.05 0.04 0.0"/>', '<link2 link="bar1b"/>'))
    refused(translating.fits, bars, q,
            "bars: not a Delta-type chain: closure 0 (bar1a_u2 - bar1b_u2) does not join a leg to the platform")


# ------------------------------------------------------------------------------------------- translating


def platform_turned(r, angle):
    """The Delta with its platform frame turned by `angle` about z: the platform anchors and the home
    orientation turned back, the same mechanism."""
    Rz = pin.rpy.rpyToMatrix(0, 0, angle)
    text = re.sub(r'<link2 link="platform" rpy="0 0 0" xyz="([^"]+)"/>',
                  lambda m: '<link2 link="platform" rpy="0 0 0" xyz="{} {} {}"/>'.format(
                      *(Rz.T @ np.array(m.group(1).split(), float))), r.urdf_text)
    quat = pin.Quaternion(Rz).coeffs()
    text = text.replace('value="0 0 -0.44721359549995787 0 0 0 1"',
                        'value="0 0 -0.44721359549995787 {} {} {} {}"'.format(*quat))
    return robot_from_text(text.replace('<robot name="delta"', '<robot name="turned"'), "turned")


def expected_translating(r, q):
    """The TranslatingLayout's geometry written from the URDF text: per arm its origin, rotation and
    axis; per bar the elbow (u1's origin), u1's rotation, the tip offset (the platform anchor, turned to
    the world, through the part it is on) and the bar length (-z of its anchor)."""
    m = r.model
    d = m.createData()
    pin.forwardKinematics(m, d, q)
    ff = next(i for i in range(1, m.njoints) if m.joints[i].shortname() == "JointModelFreeFlyer")
    R_p = d.oMi[ff].rotation
    arms, bars, parts = [], [], []
    for i in range(1, m.njoints):
        if m.parents[i] == ff:
            M, ax = urdf_joint(r, m.names[i])
            parts.append((i, M, R_p @ M.rotation @ ax))
    for cm in r.rigid_constraint_models:
        _, tip, part_link, anchor = urdf_anchors(r, cm.name)
        u2 = cm.joint1_id
        u1 = m.parents[u2]
        arm = m.parents[u1]
        if m.names[arm] not in [a[0] for a in arms]:
            M, ax = urdf_joint(r, m.names[arm])
            arms.append((m.names[arm], [*M.translation, *M.rotation.ravel(), *ax]))
        part = m.frames[m.getFrameId(part_link)].parentJoint
        M_part = pin.SE3.Identity() if part == ff else urdf_joint(r, m.names[part])[0]
        M1, _ = urdf_joint(r, m.names[u1])
        bars.append((u1, [*M1.translation, *M1.rotation.ravel(), *(R_p @ M_part.act(anchor.translation)),
                          -tip.translation[2]], -1 if part == ff else [p[0] for p in parts].index(part)))
    return ff, parts, arms, bars


def translating_robot(robots, name):
    """delta, veloce; turned: the Delta's platform frame turned 0.4 rad; late: its free flyer after two arms
    (q[10:17]); two_parts: the Veloce with a second prismatic part on its plate (carrying no bar)."""
    if name == "turned":
        return platform_turned(robots["delta"], 0.4)
    if name == "late":
        return variant(robots["delta"], "late", *[(f'<joint name="platform_free" {w}', f'<joint name="q2_platform" {w}')
                                                  for w in ("type", "value")])
    if name == "two_parts":
        return with_extra(robots["veloce"], "two_parts", "prismatic", parent="plate")
    return robots[name]


TRANSLATING = ["delta", "veloce", "turned", "late", "two_parts"]


@pytest.mark.parametrize("name", TRANSLATING)
def test_translating_layout_is_the_urdfs_geometry(robots, name):
    r = translating_robot(robots, name)
    q = home(r) if name != "two_parts" else np.r_[home(robots["veloce"]), 0.0]
    L = translating.fits(r, q)
    m = r.model
    ff, parts, arms, bars = expected_translating(r, q)
    assert (L.kind, L.ff_joint, L.ff_iq, L.ff_iv) == ("translating", ff, m.joints[ff].idx_q, m.joints[ff].idx_v)
    assert L.part_joint == [p[0] for p in parts] and L.n_x == 3 + len(parts)
    assert L.part_iq == [m.joints[p[0]].idx_q for p in parts] and L.part_iv == [m.joints[p[0]].idx_v for p in parts]
    np.testing.assert_allclose(L.part_axis, np.ravel([p[2] for p in parts]), atol=1e-12)
    np.testing.assert_allclose(L.part_geo, np.ravel([[*p[1].translation, *p[1].rotation.ravel()] for p in parts]),
                               atol=1e-12)
    assert [m.names[j] for j in L.arm_joint] == [a[0] for a in arms]
    assert L.arm_iq == [m.joints[j].idx_q for j in L.arm_joint] and L.arm_iv == [m.joints[j].idx_v for j in L.arm_joint]
    np.testing.assert_allclose(L.arm_geo, np.ravel([a[1] for a in arms]), atol=1e-12)
    assert L.bar_joint == [b[0] for b in bars]
    assert L.bar_iq == [m.joints[j].idx_q for j in L.bar_joint] and L.bar_iv == [m.joints[j].idx_v for j in L.bar_joint]
    assert L.bar_arm == [L.arm_joint.index(m.parents[j]) for j in L.bar_joint]
    assert L.bar_part == [b[2] for b in bars]
    np.testing.assert_allclose(L.bar_geo, np.ravel([b[1] for b in bars]), atol=1e-12)


@pytest.mark.parametrize("name", TRANSLATING)
def test_translating_plant_is_constraint_dynamics(robots, name):
    r = translating_robot(robots, name)
    assert_constraint_dynamics(r, translating.fits(r, home(r)))


def test_a_period_of_the_translating_plant(robots):
    """One period from rest: the task frame recorded at its start (position, rotation row-major), the
    velocity h times constraintDynamics' acceleration (to O(h)); beyond v_max, a divergence."""
    r = robots["delta"]
    q0 = home(r)
    L = translating.fits(r, q0)
    for o in (S.SimulationOptions(), S.SimulationOptions(substeps=2)):
        pose = np.zeros(12)
        h, pl, _, v = handle(r, L, q0, np.zeros(r.nv), o, pose)
        tau = np.array([0.5, -0.3, 0.2])
        assert h.step(tau, True)
        d = r.model.createData()
        pin.framesForwardKinematics(r.model, d, q0)
        M = d.oMf[r.task_frame_id]
        np.testing.assert_allclose(pose, [*M.translation, *M.rotation.ravel()], atol=1e-12)
        a = pin.constraintDynamics(pl.model, pl.data, q0, np.zeros(r.nv), r.S.T @ tau, pl.constraint_models,
                                   pl.constraint_datas, pl.prox)
        np.testing.assert_allclose(v, o.substeps * DT * a, rtol=0, atol=1e-3 * DT * np.abs(a).max())
    h, _, _, v = handle(r, L, q0, np.zeros(r.nv), S.SimulationOptions(v_max=1e-6))
    assert not h.step(np.full(r.n_act, 5.0), False)
    assert np.isfinite(v).all() and np.abs(v).max() > 1e-6  # a finite state, beyond v_max


def test_translating_refusals(robots):
    r = robots["delta"]
    q = home(r)
    pre = "{}: not a Delta-type chain: closure 0 (bar1a_u2 - platform_free)"
    u2 = joint_head("bar1a_u2", "revolute", "bar1a_cross", "bar1a") + '\n    <axis xyz="1 0 0"/>'
    u1 = '<child link="bar1a_cross"/>\n    <origin rpy="0 0 0" xyz="0.25 0.04 0.0"/>\n    <axis xyz="0 1 0"/>'
    cases = {
        "u2y": ((u2, u2.replace('<axis xyz="1 0 0"/>', '<axis xyz="0 1 0"/>')),
                ": the bar 'bar1a_u2' is not on a U joint (RY then RX)"),
        "u1x": ((u1, u1.replace('<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>')),
                ": the bar 'bar1a_u2' is not on a U joint (RY then RX)"),
        "moved": ((u2, u2.replace('xyz="0 0 0"', 'xyz="0 0 1e-11"')),
                  ": the U joint's RX joint 'bar1a_u2' has an offset from its RY joint"),
        "turned": ((u2, u2.replace('rpy="0 0 0"', 'rpy="1e-11 0 0"')),
                   ": the U joint's RX joint 'bar1a_u2' has an offset from its RY joint"),
        "slider": (('<joint name="q1" type="revolute">', '<joint name="q1" type="prismatic">'),
                   ": the bar's U joint is not on a revolute arm on the world"),
        "up": ((BAR1A, BAR1A.replace("-0.6", "0.6")), ": the bar's anchor [0.0, 0.0, 0.6] is not on its -z axis"),
        "flat": ((BAR1A, BAR1A.replace("-0.6", "0")), ": the bar's anchor [0.0, 0.0, 0.0] is not on its -z axis"),
        "x": ((BAR1A, BAR1A.replace("0 0 -0.6", "1e-11 0 -0.6")),
              ": the bar's anchor [1e-11, 0.0, -0.6] is not on its -z axis"),
        "y": ((BAR1A, BAR1A.replace("0 0 -0.6", "0 -1e-11 -0.6")),
              ": the bar's anchor [0.0, -1e-11, -0.6] is not on its -z axis"),
    }
    for name, (edit, why) in cases.items():
        refused(translating.fits, variant(r, name, edit), q, pre.format(name) + why)
    for name, edit in (("small_x", (BAR1A, BAR1A.replace("0 0 -0.6", "1e-12 0 -0.6"))),
                       ("small_y", (BAR1A, BAR1A.replace("0 0 -0.6", "0 -1e-12 -0.6"))),
                       ("small_offset", (u2, u2.replace('xyz="0 0 0"', 'xyz="1e-13 0 0"')))):
        translating.fits(variant(r, name, edit), q)  # at readers.TOL or below: none
    for name, parent in (("idle", "base"), ("spun", "platform")):  # a revolute joint on the world, on the platform
        refused(translating.fits, with_extra(r, name, parent=parent), np.r_[q, 0.0],
                f"{name}: not a Delta-type chain: joints ['extra'] are not platform parts, arms or bars")


def test_translating_refuses_a_platform_that_turns(robots):
    """The b bars' platform anchors moved in: no parallelograms, the platform turns with the arms."""
    r = robots["delta"]
    edits = [(f'xyz="{a}"', f'xyz="{b}"') for a, b in (
        ("0.05 -0.04 0.0", "0.05 -0.02 0.0"),)]
    tilt = variant(r, "tilt", *edits)
    q = home(tilt)
    refused(translating.fits, tilt, q, "tilt: not a Delta-type chain: at this configuration the closed chain has "
                                       f"{dof(tilt, q)} freedoms (the reduced plant: 3) or lets the platform rotate")


# --------------------------------------------------------------------------------------------------- ups


def expected_ups(r):
    """Per leg, from the URDF text: B (3), R1 (9), a1 (3), R2 (9), a2 (3), R3 (9), a_p (3), s (the closure
    point along the prismatic axis), and the platform anchor."""
    m = r.model
    geo, anchors = [], []
    for cm in r.rigid_constraint_models:
        _, tip, _, anchor = urdf_anchors(r, cm.name)
        j3 = cm.joint1_id
        (P1, a1), (P2, a2), (P3, a3) = (urdf_joint(r, m.names[j]) for j in (j3 - 2, j3 - 1, j3))
        geo += [*P1.translation, *P1.rotation.ravel(), *a1, *P2.rotation.ravel(), *a2, *P3.rotation.ravel(), *a3,
                tip.translation @ a3]
        anchors += list(anchor.translation)
    return geo, anchors


def arm_on(r, name):
    """The Gough-Stewart platform carrying a revolute and, on it, a prismatic joint (a serial arm)."""
    link = ('<link name="{0}_link"><inertial><origin xyz="0.05 0.02 0.01"/><mass value="0.3"/>'
            '<inertia ixx="1e-3" iyy="2e-3" izz="3e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    joint = ('<joint name="{0}" type="{1}"><parent link="{2}"/><child link="{0}_link"/><origin xyz="0.1 0 0.05" '
             'rpy="0.3 0 0"/><axis xyz="{3}"/><limit effort="1" velocity="1" lower="-3" upper="3"/></joint>')
    return variant(r, name, ("</robot>", link.format("wrist") + joint.format("wrist", "revolute", "platform", "0 0 1")
                             + link.format("slide") + joint.format("slide", "prismatic", "wrist_link", "0.6 0 0.8")
                             + "</robot>"))


@pytest.mark.parametrize("name", ["gough_stewart", "arm"])
def test_ups_layout_is_the_urdfs_geometry(robots, name):
    r = arm_on(robots["gough_stewart"], "arm") if name == "arm" else robots[name]
    q = home(r)
    L = ups.fits(r, q)
    m = r.model
    ff = m.getJointId("platform_free")
    assert (L.kind, L.ff_joint, L.ff_iq, L.ff_iv) == ("ups", ff, m.joints[ff].idx_q, m.joints[ff].idx_v)
    assert [m.names[j] for j in L.leg_joint] == [f"leg{k}_theta" for k in range(1, 7)]
    assert L.leg_iq == [m.joints[j].idx_q for j in L.leg_joint] and L.leg_iv == [m.joints[j].idx_v for j in L.leg_joint]
    geo, anchors = expected_ups(r)
    np.testing.assert_allclose(L.leg_geo, geo, atol=1e-12)
    np.testing.assert_allclose(L.leg_anchor, anchors, atol=1e-12)
    free = ["wrist", "slide"] if name == "arm" else []
    assert [m.names[j] for j in L.free_joints] == free and L.n_x == 7 + len(free)
    assert L.free_iq == [m.joints[j].idx_q for j in L.free_joints]
    assert L.free_iv == [m.joints[j].idx_v for j in L.free_joints]
    if free:  # the platform's subtree alone: the free flyer and the arm
        pm = L.platform_model
        assert list(pm.names)[1:] == ["platform_free", "wrist", "slide"] and pm.nv == 8
        assert pm.inertias[1].mass == pytest.approx(m.inertias[ff].mass)
    else:
        assert L.platform_model is None


@pytest.mark.parametrize("name", ["gough_stewart", "arm", "wide_open"])
def test_ups_plant_is_constraint_dynamics(robots, name):
    r = {"arm": lambda: arm_on(robots["gough_stewart"], "arm"), "wide_open": lambda: pd.load("wide_open")}.get(
        name, lambda: robots[name])()
    assert_constraint_dynamics(r, ups.fits(r, home(r)))


def test_ups_refusals(robots):
    r = robots["gough_stewart"]
    q = home(r)
    pre = "{}: not a U-P-S platform: closure 0 (leg1_l - platform_free)"
    phi, slide = joint_head("leg1_phi", "revolute", "leg1_yaw", "leg1_cyl"), joint_head("leg1_l", "prismatic", "leg1_cyl",
                                                                                       "leg1_rod")
    not_leg = ": the leg 'leg1_l' is not a prismatic joint on two revolute joints on the world"
    offset = ": the leg's second revolute or prismatic joint is offset from the first joint's centre"
    cases = {
        "turning": ((slide, slide.replace("prismatic", "revolute")), not_leg),
        "sliding": ((phi, phi.replace("revolute", "prismatic")), not_leg),
        "phi": ((phi, phi.replace('xyz="0 0 0"', 'xyz="0 1e-11 0"')), offset),
        "rod": ((slide, slide.replace('xyz="0 0 0"', 'xyz="0 0 -1e-11"')), offset),
        "off": ((LEG1, LEG1.replace('xyz="0 0 0"', 'xyz="0.1 1e-11 0"')),
                ": the closure point [0.1, 1e-11, 0.0] is off the prismatic axis of 'leg1_l'"),
    }
    for name, (edit, why) in cases.items():
        refused(ups.fits, variant(r, name, edit), q, pre.format(name) + why)
    first = variant(r, "first", ('<joint name="leg1_theta" type="revolute">', '<joint name="leg1_theta" type="prismatic">'))
    refused(ups.fits, first, q, pre.format("first") + not_leg)
    for name, edit in (("near", (LEG1, LEG1.replace('xyz="0 0 0"', 'xyz="0.1 1e-12 -1e-13"'))),
                       ("tiny", (phi, phi.replace('xyz="0 0 0"', 'xyz="1e-12 0 0"'))),
                       ("short", (slide, slide.replace('xyz="0 0 0"', 'xyz="0 -1e-12 0"')))):
        ups.fits(variant(r, name, edit), q)  # at readers.TOL: none
    lifted = variant(r, "lifted", ("</robot>", EXTRA.format(kind="revolute", parent="base")),
                     ('<joint name="leg1_theta" type="revolute">\n    <parent link="base"/>',
                      '<joint name="leg1_theta" type="revolute">\n    <parent link="extra_link"/>'))
    assert lifted.model.parents[lifted.model.getJointId("leg1_theta")] == lifted.model.getJointId("extra")
    refused(ups.fits, lifted, np.r_[0.0, q], pre.format("lifted") + not_leg)  # its first revolute not on the world
    weld = variant(r, "weld", ('<loop_closure name="leg1_S" type="spherical">', '<loop_closure name="leg1_S" type="weld">'))
    refused(ups.fits, weld, q, pre.format("weld") + " is not spherical")
    legs = variant(r, "legs", ('<link2 link="platform" rpy="0 0 0" xyz="0.17 0.595 -0.4"/>', '<link2 link="leg2_rod"/>'))
    refused(ups.fits, legs, q, "legs: not a U-P-S platform: closure 0 (leg1_l - leg2_l) does not join a leg to the platform")
    spin = with_extra(r, "spin", "continuous")  # on the world: not carried by the platform
    refused(ups.fits, spin, np.r_[q, 1.0, 0.0],
            "spin: not a U-P-S platform: joints ['extra'] are not the platform, legs or 1-DOF joints carried by the platform")


def test_a_leg_needs_a_positive_length_and_the_platforms_freedoms(robots):
    """The closure point 0.25 behind the prismatic joint: a leg coordinate of 0.25 is no length (refused,
    as 0.1 is), 0.26 is. Legs 1 and 2 on one vertical line (leg 2's base 0.3 below leg 1's, both closed at
    leg 1's anchor), both along their first axes (theta = 0, phi = 90 deg): the platform's vertical
    line of that anchor no leg's closure sees to first order, a seventh freedom."""
    r = robots["gough_stewart"]
    q = home(r)
    m = r.model
    back = variant(r, "back", (LEG1, LEG1.replace('xyz="0 0 0"', 'xyz="-0.25 0 0"')))
    iq = m.joints[m.getJointId("leg1_l")].idx_q
    for length in (0.1, 0.25, 0.26):
        q2 = q.copy()
        q2[iq] = length
        if length < 0.26:
            refused(ups.fits, back, q2,
                    "back: not a U-P-S platform: the leg 'leg1_l' has no positive length at this configuration")
        else:
            assert ups.fits(back, q2).leg_geo[39] == -0.25
    pair = variant(r, "pair", ('<link2 link="platform" rpy="0 0 0" xyz="-0.6 0.15 -0.4"/>',
                               '<link2 link="platform" rpy="0 0 0" xyz="0.17 0.595 -0.4"/>'),
                   ('<origin rpy="0 0 0" xyz="-2.38 1.224 0.0"/>', '<origin rpy="0 0 0" xyz="-2.12 1.374 -0.3"/>'))
    fixed = [m.joints[m.getJointId(n)].idx_v for n in ("leg1_theta", "leg2_theta", "leg1_phi", "leg2_phi")]
    up = q.copy()
    up[[m.joints[m.getJointId(n)].idx_q for n in ("leg1_phi", "leg2_phi")]] = np.pi / 2
    up[[m.joints[m.getJointId(n)].idx_q for n in ("leg1_theta", "leg2_theta")]] = 0.0
    up = closure.solve_closure(pair, pair.create_data(), up, fixed_v=fixed)
    assert dof(pair, up) == 7
    refused(ups.fits, pair, up, "pair: not a U-P-S platform: at this configuration the closed chain has 7 "
                                "freedoms (the platform and the joints it carries: 6)")
    refused(ups.fits, arm_on(pair, "pair_arm"), np.r_[up, 0.0, 0.0], "pair_arm: not a U-P-S platform: at this "
            "configuration the closed chain has 9 freedoms (the platform and the joints it carries: 8)")


@pytest.mark.parametrize("family", [translating, ups])
def test_typed_layout(robots, family):
    """The layout as its family's bound struct (the plants built from it: the constraintDynamics tests)."""
    r = robots["veloce"] if family is translating else arm_on(robots["gough_stewart"], "arm")
    L = family.fits(r, home(r))
    t = family.typed(native.load(), L)
    assert type(t).__name__ == type(L).__name__ and t.ff_joint == L.ff_joint



# ----------------------------------------------------------------------------------------------- generic


def priority_by_parents(robot):
    """2 x (closures and couplings moving with each velocity) + 1 if actuated, the columns found by walking
    each closure joint's parents to the world (a column shared by both ends counted once)."""
    m = robot.model
    count = np.zeros(m.nv, int)
    for cm in robot.rigid_constraint_models:
        cols = set()
        for j in (cm.joint1_id, cm.joint2_id):
            while j:
                cols |= set(range(m.joints[j].idx_v, m.joints[j].idx_v + m.joints[j].nv))
                j = m.parents[j]
        for c in cols:
            count[c] += 1
    for c in robot.couplings:
        for i in (c.iv, c.iv_with):
            if i >= 0:
                count[i] += 1
    return 2 * count + np.isin(np.arange(m.nv), robot.idx_va)


@pytest.mark.parametrize("name", ["delta", "fourbar", "geared", "held", "gough_stewart", "overgeared"])
def test_priority(robots, name):
    """`overgeared`: the four-bar's loop and two couplings (no assembly: priority reads the structure)."""
    r = robot_from_text(robots["fourbar"].urdf_text.replace(LOOP, LOOP + GEARS), name) if name == "overgeared" else \
        robots[name]
    p = generic.priority(r)
    np.testing.assert_array_equal(p, priority_by_parents(r))
    assert generic.fits(r).priority == tuple(int(x) for x in p)


def test_priority_by_hand(robots):
    """The four-bar: the crank (actuated) and coupler on the loop's first side, the rocker on its second;
    the geared arm (both joints actuated) one coupling of j2 with j1, the held one of j2 alone."""
    m = robots["fourbar"].model
    assert [m.names[j] for j in range(1, m.njoints)] == ["crank_joint", "coupler_joint", "rocker_joint"]
    assert robots["fourbar"].idx_va.tolist() == [0]
    assert generic.priority(robots["fourbar"]).tolist() == [3, 2, 2]
    assert generic.priority(robots["geared"]).tolist() == [3, 3]
    assert generic.priority(robots["held"]).tolist() == [1, 3]
    over = robot_from_text(robots["fourbar"].urdf_text.replace(LOOP, LOOP + GEARS), "overgeared")
    assert generic.priority(over).tolist() == [5, 4, 4]  # crank: loop, gear (+1); coupler: loop, hold; rocker: loop, gear


def test_generic_layout(robots):
    f = robots["fourbar"]
    m = f.model
    ((rows, j1, M1, j2, M2, name, axes),) = generic.fits(f).closures
    assert (generic.fits(f).kind, rows, name, axes) == ("generic", 3, "loop", "")
    assert (j1, j2) == (m.getJointId("coupler_joint"), m.getJointId("rocker_joint"))
    assert isinstance(M1, pin.SE3) and isinstance(M2, pin.SE3)
    np.testing.assert_allclose(M1.translation, [1.0, 0, 0])
    np.testing.assert_allclose(M2.translation, [0.8, 0, 0])
    assert generic.fits(f).couplings == ()
    ((gear,), (hold,)) = (generic.fits(robots[n]).couplings for n in ("geared", "held"))
    assert gear == (1, 1, 0, 0, (0.1, -0.5, 0.3, 0.0, 0.0), 0.2, 0.05, "gear")  # polycoef: the spec's 5 terms
    assert hold == (1, 1, -1, -1, (0.4, 1.0, 2.0, 0.0, 0.0), 0.1, 0.0, "hold")
    assert all(type(x) is float for x in (*gear[4], gear[5], gear[6])) and generic.fits(robots["geared"]).closures == ()


def test_generic_layout_of_masked_points_revolutes_and_welds(robots):
    masked = robots["masked"]
    assert [(c[0], *c[5:]) for c in generic.fits(masked).closures] == [(3, "loop", "xz")]
    weld = pd.load("isotropic_2r2t")
    L = generic.fits(weld)
    assert [c[0] for c in L.closures] == [6] * len(weld.rigid_constraint_models)
    assert [c[5] for c in L.closures] == [cm.name for cm in weld.rigid_constraint_models]
    for c, cm in zip(L.closures, weld.rigid_constraint_models):
        assert (c[1], c[3], c[6]) == (cm.joint1_id, cm.joint2_id, "")
        assert c[2].isApprox(cm.joint1_placement, 1e-15) and c[4].isApprox(cm.joint2_placement, 1e-15)


def test_generic_priority_of(robots):
    r = robots["fourbar"]
    assert generic.fits(r, priority_of=[7.0, 1, 2]).priority == (7, 1, 2)
    with pytest.raises(ValueError) as e:
        generic.fits(r, priority_of=[1, 2])
    assert str(e.value) == "fourbar: priority_of needs 3 entries (one per velocity), got (2,)"


@pytest.mark.parametrize("name", ["fourbar", "masked", "geared", "held", "delta"])
def test_generic_plant_is_constraint_dynamics(robots, name):
    r = robots[name]
    assert_constraint_dynamics(r, generic.fits(r, home(r)))


def test_generic_partition_follows_the_priority(robots):
    """The Delta: by default the bars, then the arms (5) before the platform (12) are dependent, so the
    platform's translations are independent; with the arms last, the arms are."""
    r = robots["delta"]
    q0 = home(r)
    for pri, independent in ((None, [0, 1, 2]), (np.where(np.isin(np.arange(r.nv), r.idx_va), 99, 0), r.idx_va.tolist())):
        h = handle(r, generic.fits(r, priority_of=pri), q0, np.zeros(r.nv))[0]
        assert h.step(np.zeros(r.n_act), False)
        assert sorted(h.independent()) == independent
