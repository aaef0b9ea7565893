"""parallel_dyn.screws against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: closed forms (moment arms, the unit screws of a line, a Gough-Stewart SPS leg's
idle spin, Grübler's count of a four-bar with a spherical or a revolute closure), Pinocchio's joint
Jacobians and frame placements (every joint type the module reads, a serial R/P chain), the closure
velocity map (A v = 0 for every closure-consistent velocity), numpy's matrix_rank for the tolerance rule,
and a second formulation of the platform's twists (the reciprocal of the limbs' constraints against the
null space of the loop matrix). Robots: the four-bar and small variants of it written here (the closure
swapped, revolute, masked, to the world), a serial arm, the 2R2T robot and the Delta.

Equivalent mutants (tools/equivalent_mutants.md lists them with their reasons)."""
import types

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, kinematics as K, screws as S
from parallel_dyn.robot import robot_from_text

E = np.eye(6)
X, Y, Z = np.eye(3)


# --- unit screws, Pinocchio's order, shifting the reference point -----------------------------------------------

def test_unit_screws_of_lines_and_directions():
    # a rotation about z through (1, 0, 0): the origin moves with v = w x (0 - p) = (0, -1, 0)
    np.testing.assert_array_equal(S.revolute([0, 0, 2.0], [1, 0, 0]), [0, 0, 1, 0, -1, 0])  # axis normalised
    np.testing.assert_array_equal(S.revolute(np.array([[0.0], [3.0], [0.0]]), [0, 0, 1]), [0, 1, 0, -1, 0, 0])
    np.testing.assert_array_equal(S.prismatic([0, 0, -5]), [0, 0, 0, 0, 0, -1])
    np.testing.assert_array_equal(S.force([4, 0, 0], [0, 0, 1]), [1, 0, 0, 0, 1, 0])  # moment p x f
    np.testing.assert_array_equal(S.couple([0, 0.5, 0]), [0, 0, 0, 0, 1, 0])
    for bad in ([0, 0, 0], [np.nan, 0, 1], [np.inf, 0, 0]):
        with pytest.raises(S.ScrewError, match=r"^axis \[.*\] is not a finite non-zero direction$"):
            S.revolute(bad, [0, 0, 0])
    with pytest.raises(S.ScrewError, match=r"^chain joint axis \[0\.0, 0\.0, 0\.0\] is not a finite non-zero direction$"):
        S.ChainJoint("R", (0, 0, 0))
    with pytest.raises(S.ScrewError, match=r"^chain joint kind 'H' is not 'R' or 'P'$"):
        S.ChainJoint("H", (0, 0, 1))


def test_shift_moves_the_reference_point():
    # a rotation about z through the origin, written at p = (1, 0, 0): the body point there moves at w x p
    np.testing.assert_array_equal(S.shift([0, 0, 1, 0, 0, 0], [1, 0, 0]), [0, 0, 1, 0, 1, 0])  # integer screws
    rows = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]])
    np.testing.assert_array_equal(S.shift(rows, [1, 0, 0]), [[0, 0, 1, 0, 1, 0], [0, 0, 0, 1, 0, 0]])
    assert rows.tolist() == [[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]]  # the input is not modified


def test_from_pinocchio_orders_twists_and_keeps_wrenches():
    rng = np.random.default_rng(0)
    v, w, f, tau = rng.normal(size=(4, 3))
    m, F = pin.Motion(v, w), pin.Force(f, tau)
    np.testing.assert_array_equal(S.from_pinocchio(m), np.concatenate([w, v]))
    np.testing.assert_array_equal(S.from_pinocchio(np.concatenate([v, w])), np.concatenate([w, v]))
    np.testing.assert_array_equal(S.from_pinocchio(F), np.concatenate([f, tau]))  # Pinocchio's force is (f, m)
    # the power of a wrench on a twist is Pinocchio's Motion.dot(Force): f.v + tau.w
    assert S.reciprocal_product(S.from_pinocchio(m), S.from_pinocchio(F)) == pytest.approx(m.dot(F), rel=1e-14)
    J = rng.normal(size=(6, 4))
    np.testing.assert_array_equal(S.from_pinocchio(J), np.hstack([J[3:].T, J[:3].T]))


# --- the rank rule and screw systems ----------------------------------------------------------------------------

def test_rank_counts_singular_values_above_tol_times_the_largest_at_least_one():
    """The module's rule is numpy's matrix_rank (singular values strictly above the threshold) with the
    threshold tol * max(sigma_max, 1)."""
    rng = np.random.default_rng(1)
    cases = [(np.diag([1.0, 0.5]), 0.5), (np.diag([1.5, 1.8e-9]), 1e-9), (np.diag([1.5, 1.2e-9]), 1e-9),
             (np.diag([0.5, 0.4e-9]), 1e-9), (np.diag([4.0, 3e-9]), 1e-9), (rng.normal(size=(3, 6)), 0.3)]
    for M, tol in cases:
        M6 = np.hstack([M, np.zeros((len(M), 6 - M.shape[1]))])
        ref = np.linalg.matrix_rank(M6, tol=tol * max(np.linalg.svd(M6, compute_uv=False)[0], 1.0))
        assert S.rank(M6, tol) == S.rank_matrix(M6, tol) == len(S.basis(M6, tol)) == ref, (M, tol)
    assert [S.rank(np.diag([1.5, s, 0, 0, 0, 0])) for s in (1.8e-9, 1.2e-9)] == [2, 1]
    # relative: a change of units (scale) keeps the rank of a dependent-within-tolerance system
    A = rng.normal(size=(3, 6))
    A[2] = A[0] + A[1] + 1e-13 * rng.normal(size=6)
    assert [S.rank(s * A) for s in (1.0, 1e4)] == [2, 2]
    assert S.rank_matrix(np.array([[2.0]])) == 1 and S.rank_matrix(np.zeros((0, 3))) == 0
    assert S.rank(np.zeros((0, 6))) == 0 and S.basis(np.zeros((0, 6))).shape == (0, 6)
    np.testing.assert_array_equal(S.reciprocal(np.zeros((0, 6))), np.eye(6))


def test_union_stacks_rows():
    assert S.union().shape == (0, 6)
    assert S.union(np.zeros((0, 6)), np.zeros((0, 6))).shape == (0, 6)
    np.testing.assert_array_equal(S.union(np.zeros((0, 6)), E[0], [E[1], E[2]]), E[:3])


def test_contains_judges_each_screw_on_its_own_norm():
    assert S.contains([E[0]], [E[0]], tol=0)  # an exact member, zero residual
    assert not S.contains([S.revolute(Z, [0, 0, 0])], [S.revolute(X, [0, 0, 0])])
    assert S.contains(np.zeros((0, 6)), np.zeros((0, 6))) and not S.contains(np.zeros((0, 6)), E[0])
    # each row within the tolerance (their residuals together are not)
    assert S.contains([E[0]], [E[0] + 0.8e-7 * E[1], E[0] + 0.8e-7 * E[2]])
    # relative to the screw's norm above 1: 1e-6 off a 1000-long screw is 1e-9
    assert S.contains([E[0]], [1000 * E[0] + 1e-6 * E[1]])
    # absolute below 1, and a long screw in the span does not loosen a short one that is not
    assert not S.contains([E[0]], [0.5 * E[0] + 1.5e-7 * E[1]])
    assert not S.contains([E[0]], [1.5e-7 * E[1], 100 * E[0]])
    assert S.contains([E[0]], [0.5 * E[0] + 1.5e-7 * E[1]], tol=2e-7)


def test_same_system_needs_both_inclusions():
    assert S.same_system([E[0], E[1]], [E[0] + E[1], E[0] - E[1]])
    assert not S.same_system([E[0]], [E[1]])                  # same order, other screw
    assert not S.same_system([E[0]], [E[0], E[1]]) and not S.same_system([E[0], E[1]], [E[0]])
    rng = np.random.default_rng(2)
    a = rng.normal(size=(3, 6))
    b = a + 1e-5 * rng.normal(size=(3, 6))
    assert not S.same_system(a, b) and S.same_system(a, b, tol=1e-3)
    assert S.same_system(b, a, tol=1e-3)


def test_motion_type_of_rotations_and_translations():
    assert S.motion_type(np.zeros((0, 6))) == (0, 0)
    assert S.motion_type([S.prismatic(X), S.prismatic(Y), S.prismatic(Z)]) == (0, 3)
    # a rotation about z through (1, 0, 0) and one through the origin: one rotation, one translation (along y)
    assert S.motion_type([S.revolute(Z, [1, 0, 0]), S.revolute(Z, [0, 0, 0])]) == (1, 1)
    assert S.motion_type(E) == (3, 3)


# --- serial chains and joint twists against Pinocchio -----------------------------------------------------------

def _stub(model, name="stub"):
    """What the joint-twist functions read of a robot: its model and name, and a data."""
    return types.SimpleNamespace(model=model, name=name), types.SimpleNamespace(data=model.createData())


def test_chain_twists_are_pinocchios_joint_jacobians():
    """A serial R/P chain with offsets from a rotated, displaced base, and from the world: the twists are
    the WORLD joint Jacobian columns, the last placement is Pinocchio's."""
    chain = [S.ChainJoint("R", (1, 2, 0.5), (0.1, 0.0, 0.2)), S.ChainJoint("P", (0, 1, 1), (0.0, 0.3, 0.0)),
             S.ChainJoint("R", (0, 0, 1), (0.2, 0.1, 0.0)), S.ChainJoint("P", (1, 0, 0)),
             S.ChainJoint("R", (0, 1, 0), (0.0, 0.0, 0.15))]
    q = np.array([0.4, 0.25, -0.7, 0.1, 0.0])
    for R0, p0 in ((pin.exp3(np.array([0.3, -0.2, 0.5])), np.array([0.1, 0.2, 0.3])), (None, None)):
        m = pin.Model()
        parent = 0
        for k, j in enumerate(chain):
            M = pin.SE3(np.eye(3), np.array(j.offset, float))
            if k == 0 and R0 is not None:
                M = pin.SE3(R0, p0) * M
            u = np.array(j.axis, float) / np.linalg.norm(j.axis)
            jm = pin.JointModelRevoluteUnaligned(u) if j.kind == "R" else pin.JointModelPrismaticUnaligned(u)
            parent = m.addJoint(parent, jm, M, f"j{k}")
        d = m.createData()
        pin.computeJointJacobians(m, d, q)
        T, (R, p) = S.chain_twists(chain, q, R0, p0)
        np.testing.assert_allclose(T, S.from_pinocchio(pin.getJointJacobian(m, d, parent, pin.ReferenceFrame.WORLD)),
                                   atol=1e-14)
        np.testing.assert_allclose(R, d.oMi[parent].rotation, atol=1e-14)
        np.testing.assert_allclose(p, d.oMi[parent].translation, atol=1e-14)


def test_joint_twists_of_every_joint_type_read():
    rng = np.random.default_rng(4)
    joints = [pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ(), pin.JointModelRUBX(), pin.JointModelRUBY(),
              pin.JointModelRUBZ(), pin.JointModelRevoluteUnaligned(np.array([0.6, 0.0, 0.8])), pin.JointModelPX(),
              pin.JointModelPY(), pin.JointModelPZ(), pin.JointModelPrismaticUnaligned(np.array([0.48, 0.6, 0.64])),
              pin.JointModelSpherical(), pin.JointModelFreeFlyer()]
    # a URDF continuous joint about an unaligned axis (its Python binding takes no axis), then the others
    m = pin.buildModelFromXML('<robot name="r"><link name="a"/><link name="b"/><joint name="c" type="continuous">'
                              '<parent link="a"/><child link="b"/><origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/>'
                              '<axis xyz="0 0.8 -0.6"/></joint></robot>')
    assert m.joints[1].shortname() == "JointModelRevoluteUnboundedUnaligned"
    parent = 1
    for k, jm in enumerate(joints):
        parent = m.addJoint(parent, jm, pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3)), f"j{k}")
    robot, rd = _stub(m)
    q = pin.integrate(m, pin.neutral(m), rng.normal(size=m.nv))
    T = S.joint_twists(robot, rd, q)
    pin.computeJointJacobians(m, rd.data, q)
    for j in range(1, m.njoints):
        jm = m.joints[j]
        cols = pin.getJointJacobian(m, rd.data, j, pin.ReferenceFrame.WORLD)[:, jm.idx_v:jm.idx_v + jm.nv]
        np.testing.assert_allclose(T[jm.idx_v:jm.idx_v + jm.nv], S.from_pinocchio(cols), atol=1e-12, err_msg=m.names[j])


def test_joint_twists_refuse_a_joint_without_a_screw_description():
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "spin")
    m.addJoint(j, pin.JointModelPlanar(), pin.SE3.Identity(), "slide")
    with pytest.raises(S.ScrewError, match=r"^stub: joint 'slide': joint type JointModelPlanar has no screw "
                                           r"description here \(revolute, prismatic, spherical, free flyer\)$"):
        S.joint_twists(*_stub(m), np.zeros(m.nq))
    # a mimic joint moves its child with its primary's velocity: refused, not left out of the twists
    r = robot_from_text(_serial_arm(mimic=True), "arm")
    with pytest.raises(S.ScrewError, match=r"^arm: joint 'j2': joint type JointModelMimic has no screw description"):
        S.joint_twists(r, r.create_data(), np.zeros(r.nq))


# --- robots: the four-bar and its variants ----------------------------------------------------------------------

LOOP = ('<loop_closure name="loop" type="spherical">\n    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>\n'
        '    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>\n  </loop_closure>')
ROCKER_ON_BASE = '<parent link="base"/>\n    <child link="rocker"/>\n    <origin rpy="0 0 0" xyz="1.0 0 0"/>'
UP = 'rpy="-1.5707963267948966 0 0"'  # the anchor's z axis along the joints' y axes
VARIANTS = {  # name: (closure, rocker joint's parent element or None)
    "swapped": ('<loop_closure name="loop" type="spherical"><link1 link="rocker" xyz="0.8 0 0"/>'
                '<link2 link="coupler" xyz="1.0 0 0"/></loop_closure>', None),
    "revolute": (f'<loop_closure name="loop" type="revolute"><link1 link="coupler" xyz="1.0 0 0" {UP}/>'
                 f'<link2 link="rocker" xyz="0.8 0 0" {UP}/></loop_closure>', None),
    "masked": ('<loop_closure name="loop" type="masked_point" axes="xz"><link1 link="coupler" xyz="1.0 0 0"/>'
               '<link2 link="rocker" xyz="0.8 0 0"/></loop_closure>', None),
    # the rocker on the coupler and its end pinned to the world at the rocker's pivot: the same four-bar
    "world": ('<loop_closure name="loop" type="spherical"><link1 link="rocker" xyz="0.8 0 0"/>'
              '<link2 link="world" xyz="1.0 0 0"/></loop_closure>', "coupler"),
    # a closure back onto the platform's own chain (not limbs in parallel)
    "branch": ('<loop_closure name="loop" type="spherical"><link1 link="rocker" xyz="0.8 0 0"/>'
               '<link2 link="crank" xyz="0.1 0 0"/></loop_closure>', "coupler"),
}


def _serial_arm(mimic=False):
    lim = '<limit effort="1" velocity="1" lower="-3" upper="3"/>'
    inertial = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'

    def joint(name, parent, child, xyz, axis, extra=""):
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{lim}{extra}</joint>')
    return ('<robot name="arm">' + "".join(f'<link name="{n}">{inertial}</link>' for n in ("base", "a", "b", "c"))
            + joint("j1", "base", "a", "0 0 0", "0 1 0")
            + joint("j2", "a", "b", "0.3 0 0", "0 1 0", '<mimic joint="j1" multiplier="2"/>' if mimic else "")
            + joint("j3", "b", "c", "0.5 0 0.1", "0 0 1") + '</robot>')


@pytest.fixture(scope="module")
def robots():
    """{name: (robot, data, closed q)}: the four-bar, its variants, a serial arm, the 2R2T robot, the Delta."""
    base = pd.load("fourbar")
    assert LOOP in base.urdf_text and ROCKER_ON_BASE in base.urdf_text
    out = {}
    for name, (loop, rocker_parent) in VARIANTS.items():
        text = base.urdf_text.replace(LOOP, loop).replace('<robot name="fourbar">', f'<robot name="{name}">')
        if rocker_parent:
            text = text.replace(ROCKER_ON_BASE, ROCKER_ON_BASE.replace("base", rocker_parent))
        out[name] = robot_from_text(text, name)
    out["fourbar"], out["arm"] = base, robot_from_text(_serial_arm(), "arm")
    out["isotropic_2r2t"], out["delta"] = pd.load("isotropic_2r2t"), pd.load("delta")
    for name, r in out.items():
        rd = r.create_data()
        q = r.q_home if name in ("masked", "branch", "arm") else closure.assemble(r, rd, r.q_home)
        out[name] = (r, rd, np.array([0.3, -0.4, 0.2]) if name == "arm" else q)
    return out


CLOSED = ("fourbar", "swapped", "revolute", "world", "isotropic_2r2t", "delta")
# (rows of the screw loop matrix, mobility, redundant): 3 forces of a spherical closure, 5 wrenches of a
# revolute one, 6 of a weld; a four-bar in space: Grübler 6 (4 - 1 - 4) + 3 + 3 = 0 with a spherical
# closure (1 redundant, mobility 1), 6 (4 - 1 - 4) + 4 = -2 with a revolute one (3 redundant)
COUNTS = {"fourbar": (3, 1, 1), "swapped": (3, 1, 1), "revolute": (5, 1, 3), "world": (3, 1, 1), "arm": (0, 2, 0)}


def test_the_loop_matrix_annihilates_every_closure_consistent_velocity(robots):
    """A v = 0 is J_c v = 0: the loop matrix has the closure Jacobian's rank and null space (the velocity map)."""
    for name in CLOSED:
        r, rd, q = robots[name]
        A = S.loop_matrix(r, rd, q)
        _, Jc = closure.residual_and_jacobian(r, rd, q)
        G = K.velocity_map(r, rd, q)
        assert np.abs(A @ G).max() < 1e-12, name
        ra = np.linalg.matrix_rank(A, tol=1e-9 * np.linalg.norm(A, 2))
        assert ra == np.linalg.matrix_rank(Jc, tol=1e-9 * np.linalg.norm(Jc, 2)) == r.nv - G.shape[1], name
        both = np.vstack([A / np.linalg.norm(A, 2), Jc / np.linalg.norm(Jc, 2)])
        assert np.linalg.matrix_rank(both, tol=1e-9) == ra, name  # the same row space
        cc = S.closure_mobility(r, rd, q)
        assert (cc.nv, cc.rows, cc.rank, cc.mobility, cc.redundant) == (r.nv, len(A), ra, r.nv - ra, len(A) - ra), name
        if name in COUNTS:
            assert (cc.rows, cc.mobility, cc.redundant) == COUNTS[name], name


def test_a_serial_robot_has_no_loop_rows(robots):
    r, rd, q = robots["arm"]
    assert S.loop_matrix(r, rd, q).shape == (0, 3)
    assert S.closure_mobility(r, rd, q) == S.ClosureCount(3, 0, 0, 3, 0)
    Tp = S.platform_twist_system(r, rd, q)
    pin.computeJointJacobians(r.model, rd.data, q)
    Jf = pin.getFrameJacobian(r.model, rd.data, r.task_frame_id, pin.ReferenceFrame.WORLD)
    assert len(Tp) == 3 and S.same_system(Tp, S.from_pinocchio(Jf))
    limbs = S.robot_limbs(r, rd, q)
    assert [(lb.name, lb.joints, lb.n) for lb in limbs] == [("tree path to c", ("j1", "j2", "j3"), 3)]


def test_a_tolerance_no_singular_value_exceeds_drops_every_row(robots):
    """tol = 1: no singular value is above tol * max(sigma_max, 1), so no loop row and no twist counts."""
    r, rd, q = robots["fourbar"]
    assert S.closure_mobility(r, rd, q, tol=1.0) == S.ClosureCount(3, 3, 0, 3, 3)
    assert S.platform_twist_system(r, rd, q, tol=1.0).shape == (0, 6)
    assert len(S.platform_twist_system(r, rd, q)) == 1


def test_closure_wrenches_are_the_reciprocal_of_the_closing_joint(robots):
    for name, closing, rank in (("fourbar", "spherical", 3), ("revolute", "revolute", 5),
                                ("isotropic_2r2t", "weld", 6)):
        r, rd, q = robots[name]
        S.joint_twists(r, rd, q)  # the placements
        c = r.closures[0]
        W = S.closure_wrenches(r, rd, c)
        np.testing.assert_array_equal(W, S.closure_wrenches(r, rd, c.spec))  # a closure or its spec
        assert S.rank(W) == len(W) == rank, name
        j1, M1 = r.anchor_pairs(c.spec)[0][:2]  # link1's anchor: the closing joint sits there
        Ma = (rd.data.oMi[j1] if j1 else pin.SE3.Identity()) * M1
        p, R = Ma.translation, Ma.rotation
        free = {"spherical": [S.revolute(R[:, k], p) for k in range(3)], "revolute": [S.revolute(R[:, 2], p)],
                "weld": np.zeros((0, 6))}[closing]
        assert S.same_system(S.reciprocal(W), free), name
    r, rd, q = robots["masked"]
    S.joint_twists(r, rd, q)
    with pytest.raises(S.ScrewError, match=r"^masked: closure 'loop': type 'masked_point' has no screw description$"):
        S.closure_wrenches(r, rd, r.closures[0])


# --- limbs ---------------------------------------------------------------------------------------------------

def test_limbs_of_the_four_bars(robots):
    expect = {
        "fourbar": [("tree path to rocker", ("rocker_joint",), 1),
                    ("loop", ("crank_joint", "coupler_joint", "loop (spherical)"), 5)],
        "swapped": [("tree path to rocker", ("rocker_joint",), 1),
                    ("loop", ("crank_joint", "coupler_joint", "loop (spherical)"), 5)],
        "revolute": [("tree path to rocker", ("rocker_joint",), 1),
                     ("loop", ("crank_joint", "coupler_joint", "loop (revolute)"), 3)],
        "world": [("tree path to rocker", ("crank_joint", "coupler_joint", "rocker_joint"), 3),
                  ("loop", ("loop (spherical)",), 3)],
    }
    for name, want in expect.items():
        r, rd, q = robots[name]
        limbs = S.robot_limbs(r, rd, q)
        assert [(lb.name, lb.joints, lb.n) for lb in limbs] == want, name
        lm = S.limb_mobility(limbs)
        assert (lm.platform_dof, lm.mobility, lm.rotations, lm.translations) == (1, 1, 1, 0), name
        assert S.same_system(S.platform_twists(limbs), S.platform_twist_system(r, rd, q)), name
    # a link on the world: its limbs are the loops closed on the world
    r, rd, q = robots["world"]
    limbs = S.robot_limbs(r, rd, q, link="base")
    assert [(lb.name, lb.joints) for lb in limbs] == [("loop", ("crank_joint", "coupler_joint", "rocker_joint",
                                                                "loop (spherical)"))]
    r, rd, q = robots["isotropic_2r2t"]
    limbs = S.robot_limbs(r, rd, q)
    assert all(not any("(" in j for j in lb.joints) for lb in limbs)  # a weld adds no closing freedom
    assert [lb.name for lb in limbs[1:]] == [c.spec.name for c in r.closures]


def test_limbs_refusals_name_the_closures(robots):
    r, rd, q = robots["fourbar"]
    with pytest.raises(S.ScrewError, match=r"^fourbar: closure 'loop' does not attach to the platform 'crank': "
                                           r"not limbs in parallel \(use closure_mobility\)$"):
        S.robot_limbs(r, rd, q, link="crank")
    r, rd, q = robots["branch"]
    with pytest.raises(S.ScrewError, match=r"^branch: closure 'loop' branches off the platform's own chain: "
                                           r"not disjoint limbs \(use closure_mobility\)$"):
        S.robot_limbs(r, rd, q)
    r, rd, q = robots["delta"]
    with pytest.raises(S.ScrewError, match=r"^delta: closure '(\w+)' and '(?!\1)\w+' share a joint: "
                                           r"not disjoint limbs \(use closure_mobility\)$"):
        S.robot_limbs(r, rd, q)


def test_limb_mobility_of_the_2r2t_robot_follows_reciprocity(robots):
    """independent constraints = 6 - platform dof (the platform's twists are their reciprocal)."""
    r, rd, q = robots["isotropic_2r2t"]
    limbs = S.robot_limbs(r, rd, q)
    lm = S.limb_mobility(limbs)
    n_c = sum(len(S.constraint_system(lb)) for lb in limbs)
    assert (lm.constraints, lm.independent, lm.redundant) == (n_c, 6 - lm.platform_dof, n_c - 6 + lm.platform_dof)
    assert (lm.platform_dof, lm.idle, lm.mobility, lm.rotations, lm.translations) == (4, 0, 4, 2, 2)
    assert lm.constraints == 6 and lm.redundant == 4


def test_sps_legs_spin_idly():
    """Six S-P-S legs (a Gough-Stewart platform with balls at both ends): 7 freedoms of rank 6 a leg, so
    6 idle spins about the legs' axes; no constraint; mobility 6 + 6 = 12 (Grübler 6 (14 - 1 - 18) + 42)."""
    rng = np.random.default_rng(5)
    limbs = []
    for k in range(6):
        a, b = rng.normal(size=3), rng.normal(size=3) + [0, 0, 2]
        limbs.append(S.Limb(f"leg{k}", np.array([S.revolute(e, a) for e in np.eye(3)] + [S.prismatic(b - a)]
                                                + [S.revolute(e, b) for e in np.eye(3)])))
    lm = S.limb_mobility(limbs)
    assert lm == S.Mobility(6, 6, 12, 0, 0, 0, 3, 3)


def _ppu(height, extra=()):
    chain = list(extra) + [S.ChainJoint("P", X), S.ChainJoint("P", Y), S.ChainJoint("R", X), S.ChainJoint("R", Y)]
    return S.chain_twists(chain, [0.0] * len(extra) + [0.1, -0.2, 0.3, -0.1], base_position=[0, 0, height])[0]


def test_every_count_honours_the_tolerance():
    """Limbs 1e-7 away from a special configuration, counted with tol 1e-5, count as that configuration
    (counted exactly); with the default 1e-9 they count as generic. Two P-P-U limbs with parallel U axes
    (2 constraints each: a force along z through the U centre, a couple normal to the U's axes; both
    limbs the same, so 2 redundant) and a third with a second P along x (one idle freedom)."""
    exact = [S.Limb("a", _ppu(0.4)), S.Limb("b", _ppu(0.7)), S.Limb("c", _ppu(0.2, [S.ChainJoint("P", X)]))]
    rng = np.random.default_rng(6)
    noisy = [S.Limb(lb.name, lb.twists + 1e-7 * rng.normal(size=lb.twists.shape)) for lb in exact]
    want = S.Mobility(platform_dof=4, idle=1, mobility=5, constraints=6, independent=2, redundant=4,
                      rotations=2, translations=2)
    assert S.limb_mobility(exact) == want
    assert S.limb_mobility(noisy, tol=1e-5) == want
    assert S.limb_mobility(noisy) == S.Mobility(1, 0, 1, 5, 5, 0, 1, 0)  # generic: 5 independent wrenches
    assert S.same_system(S.platform_twists(noisy, tol=1e-5), S.platform_twists(exact), tol=1e-5)
    assert S.platform_twists(noisy).shape == (1, 6)
    assert len(S.constraint_system(noisy[2], tol=1e-5)) == 2 and len(S.constraint_system(noisy[2])) == 1
    Tp = S.platform_twists(exact)
    Tp_noisy = Tp + 1e-7 * rng.normal(size=Tp.shape)
    assert S.motion_type(Tp_noisy, tol=1e-5) == (2, 2) and S.motion_type(Tp_noisy) == (3, 1)
    # a fifth twist dependent within the tolerance adds no freedom
    extra = Tp_noisy[0] + Tp_noisy[1] + 1e-7 * rng.normal(size=6)
    assert S.motion_type(np.vstack([Tp_noisy, extra]), tol=1e-5) == (2, 2)
    assert len(S.platform_twists(noisy[2:], tol=1e-5)) == 4  # one P-P-U limb: 2 constraints, 4 freedoms
