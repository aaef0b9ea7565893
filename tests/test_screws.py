"""parallel_dyn.screws against closed forms (moment arms, known reciprocal pairs) and against Pinocchio's
Jacobians of the toolkit's robots: joint twists, the loop matrix's rank against the closure Jacobian's,
the platform twist system against the frame Jacobian times the velocity map."""
import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, kinematics as K, screws as S

# robot: (mobility, (rotations, translations) of the task link's twist system)
KNOWN = {"fourbar": (1, (1, 0)), "delta": (3, (0, 3)), "gough_stewart": (6, (3, 3)), "veloce": (4, (0, 3)),
         "isotropic_2r2t": (4, (2, 2)), "uncoupled_2r2t": (4, (2, 2))}


@pytest.fixture(scope="session")
def configurations():
    """Two closed configurations of each robot: home, and a forward-kinematics solve with the actuators moved."""
    out = {}
    for name in KNOWN:
        r = pd.load(name)
        rd = r.create_data()
        q0 = closure.solve_closure(r, rd, r.q_home)
        qa = q0[r.idx_qa] + 0.03 * np.sin(np.arange(1, r.n_act + 1))
        out[name] = (r, rd, [q0, K.complete_configuration(r, rd, qa, q_guess=q0)])
    return out


def test_reciprocal_product_is_power_and_moment_arm():
    rng = np.random.default_rng(0)
    # a rotation about y through the origin against a force along x at height h: moment arm h
    assert S.reciprocal_product(S.revolute([0, 1, 0], [0, 0, 0]), S.force([1, 0, 0], [0, 0, 0.7])) == pytest.approx(0.7)
    # intersecting and parallel lines are reciprocal; a couple is reciprocal to every translation
    assert S.reciprocal_product(S.revolute([1, 2, 3], [0.1, 0.2, 0.3]), S.force([-1, 0, 4], [0.1, 0.2, 0.3])) == pytest.approx(0)
    assert S.reciprocal_product(S.revolute([0, 0, 1], [1, 2, 0]), S.force([0, 0, 1], [-3, 0, 5])) == pytest.approx(0)
    assert S.reciprocal_product(S.prismatic(rng.normal(size=3)), S.couple(rng.normal(size=3))) == 0
    # power f.v + m.w of a random twist and wrench, the same at every reference point
    t, w, p = rng.normal(size=6), rng.normal(size=6), rng.normal(size=3)
    assert S.reciprocal_product(t, w) == pytest.approx(w[:3] @ t[3:] + w[3:] @ t[:3])
    assert S.reciprocal_product(S.shift(t, p), S.shift(w, p)) == pytest.approx(S.reciprocal_product(t, w))
    # shift gives the velocity of the body point at p: v + w x p
    assert np.allclose(S.shift(t, p)[3:], t[3:] + np.cross(t[:3], p))


def test_reciprocal_system_order_and_tolerance():
    rng = np.random.default_rng(1)
    for k in range(7):
        A = rng.normal(size=(k, 6))
        R = S.reciprocal(A)
        assert R.shape == (6 - k if k <= 6 else 0, 6)
        assert np.abs(S.reciprocal_product(A[:, None], R[None])).max(initial=0) < 1e-12
        assert S.same_system(S.reciprocal(R), A) if k else len(S.reciprocal(R)) == 0
    A = rng.normal(size=(3, 6))
    A[2] = A[0] + A[1] + 1e-13 * rng.normal(size=6)  # dependent within the tolerance
    assert S.rank(A) == 2 and len(S.reciprocal(A)) == 4
    A[2] += 1e-6 * rng.normal(size=6)  # independent beyond it
    assert S.rank(A) == 3


def test_serial_chain_twists_of_a_ppu_limb():
    """P_x-P_y-U at (0, 0, 0.4): the constraints are a force along z through the U centre and the couple
    about the normal of the U's axes, in every configuration (closed form)."""
    chain = [S.ChainJoint("P", (1, 0, 0)), S.ChainJoint("P", (0, 1, 0)), S.ChainJoint("R", (1, 0, 0)),
             S.ChainJoint("R", (0, 1, 0))]
    for q in ([0, 0, 0, 0], [0.1, -0.2, 0.4, -0.3]):
        T, (R, p) = S.chain_twists(chain, q, base_position=[0, 0, 0.4])
        assert np.allclose(p, [q[0], q[1], 0.4]) and np.allclose(R, pin.exp3(np.array([q[2], 0, 0])) @ pin.exp3(np.array([0, q[3], 0])))
        C = S.constraint_system(T)
        assert len(C) == 2 and np.abs(S.reciprocal_product(T[:, None], C[None])).max() < 1e-12
        n = pin.exp3(np.array([q[2], 0, 0])) @ [0, 0, 1]
        assert S.same_system(C, [S.force([0, 0, 1], p), S.couple(n)])
        lm = S.limb_mobility([S.Limb("ppu", T)])
        assert (lm.platform_dof, lm.rotations, lm.translations, lm.redundant) == (4, 2, 2, 0)


def test_joint_twists_are_pinocchios_joint_jacobians(configurations):
    """The twists built from joint placements and axes equal Pinocchio's WORLD joint Jacobians."""
    for name, (r, rd, qs) in configurations.items():
        for q in qs:
            T = S.joint_twists(r, rd, q)
            pin.computeJointJacobians(r.model, rd.data, q)
            for j in range(1, r.model.njoints):
                jm = r.model.joints[j]
                cols = pin.getJointJacobian(r.model, rd.data, j, pin.ReferenceFrame.WORLD)[:, jm.idx_v:jm.idx_v + jm.nv]
                assert np.allclose(S.from_pinocchio(cols), T[jm.idx_v:jm.idx_v + jm.nv], atol=1e-12), (name, r.model.names[j])


def test_mobility_from_screws_is_the_closure_jacobian_rank(configurations):
    """Four-bar 1, Delta 3 (3T), Gough-Stewart 6, Veloce 4, the 2R2T robots 4 (2R2T): the screw loop
    matrix has the rank of Pinocchio's closure Jacobian, and the task link's twist system is the span of
    its frame Jacobian times the velocity map."""
    for name, (r, rd, qs) in configurations.items():
        mob, mtype = KNOWN[name]
        for q in qs:
            cc = S.closure_mobility(r, rd, q)
            _, Jc = closure.residual_and_jacobian(r, rd, q)
            rank_jc = np.linalg.matrix_rank(Jc, tol=1e-9 * np.linalg.norm(Jc, 2))
            assert cc.mobility == mob == r.nv - rank_jc == K.mobility(r, rd, q), name
            assert cc.rank == rank_jc, name
            Tp = S.platform_twist_system(r, rd, q)
            assert S.motion_type(Tp) == mtype, name
            G = K.velocity_map(r, rd, q)
            pin.computeJointJacobians(r.model, rd.data, q)
            Jf = pin.getFrameJacobian(r.model, rd.data, r.task_frame_id, pin.ReferenceFrame.WORLD)
            assert S.same_system(Tp, S.from_pinocchio(Jf @ G)), name


def test_limbs_of_parallel_robots_reciprocity_and_count(configurations):
    """robot_limbs: every constraint wrench reciprocal to every twist of its limb; the limbs' count
    equals the loop count; the Gough-Stewart's UPS legs constrain nothing; the Delta's parallelograms
    are refused (shared arm joints)."""
    for name in ("gough_stewart", "fourbar", "isotropic_2r2t", "uncoupled_2r2t"):
        r, rd, qs = configurations[name]
        for q in qs:
            limbs = S.robot_limbs(r, rd, q)
            for lb in limbs:
                C = S.constraint_system(lb)
                if len(C):
                    assert np.abs(S.reciprocal_product(lb.twists[:, None], C[None])).max() < 1e-10, (name, lb.name)
            lm, cc = S.limb_mobility(limbs), S.closure_mobility(r, rd, q)
            assert lm.mobility == cc.mobility == KNOWN[name][0], name
            assert (lm.rotations, lm.translations) == KNOWN[name][1] if name != "fourbar" else True
    r, rd, qs = configurations["gough_stewart"]
    limbs = S.robot_limbs(r, rd, qs[1])
    assert len(limbs) == 6 and all(lb.n == 6 and len(S.constraint_system(lb)) == 0 for lb in limbs)
    r, rd, qs = configurations["delta"]
    with pytest.raises(S.ScrewError, match="share a joint"):
        S.robot_limbs(r, rd, qs[0])
