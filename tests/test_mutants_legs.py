"""legs (closed-form leg kinematics and statics of a platform on legs) against independent references:
leg vectors summed point by point, the inverse Jacobian against finite differences of the leg lengths
along a twist, leg forces against virtual work and the pseudo-inverse, and every refusal's words."""
import numpy as np
import pinocchio as pin
import pytest

from parallel_dyn import legs
from parallel_dyn.errors import InputError, SingularityError


def _hexapod(rng=None):
    """A Gough-Stewart-like base and platform (points not on the axes, not symmetric) and a pose."""
    rng = rng or np.random.default_rng(4)
    ang_a = np.deg2rad([0, 110, 125, 235, 250, 355]) + 0.1
    ang_d = np.deg2rad([55, 65, 175, 185, 295, 305])
    a = np.column_stack([0.5 * np.cos(ang_a), 0.45 * np.sin(ang_a), 0.02 * rng.standard_normal(6)])
    d = np.column_stack([0.3 * np.cos(ang_d), 0.28 * np.sin(ang_d), -0.01 * rng.standard_normal(6)])
    p = np.array([0.03, -0.02, 0.8])
    R = pin.exp3(np.array([0.1, -0.15, 0.3]))
    return a, d, p, R


def test_leg_vectors_and_lengths_are_each_legs_closure_vector():
    a, d, p, R = _hexapod()
    l = legs.leg_vectors(a, d, p, R)
    expect = np.array([p + R @ d[i] - a[i] for i in range(6)])
    assert np.allclose(l, expect, atol=1e-15)
    assert np.allclose(legs.leg_lengths(a, d, p, R), [np.sqrt(v @ v) for v in expect], atol=1e-15)
    # lists and a flattened rotation are read the same way
    assert np.allclose(legs.leg_vectors(a.tolist(), d.tolist(), list(p), R.ravel().tolist()), expect)
    # integer points are converted (not truncated)
    li = legs.leg_vectors(np.array([[1, 0, 0]]), np.array([[0, 1, 0]]), [0, 0, 0.5], np.eye(3))
    assert np.allclose(li, [[-1.0, 1.0, 0.5]])


def test_inverse_jacobian_gives_the_leg_rates_of_a_twist():
    """ldot = J [v; omega] against a central difference of |l_i| along p + v t, exp(omega t) R."""
    a, d, p, R = _hexapod()
    J = legs.inverse_jacobian(a, d, p, R)
    assert J.shape == (6, 6)
    rng = np.random.default_rng(7)
    for _ in range(3):
        v, w = rng.standard_normal(3), rng.standard_normal(3)
        h = 1e-6
        lp = legs.leg_lengths(a, d, p + h * v, pin.exp3(h * w) @ R)
        lm = legs.leg_lengths(a, d, p - h * v, pin.exp3(-h * w) @ R)
        assert np.allclose(J @ np.r_[v, w], (lp - lm) / (2 * h), atol=1e-8)
    # the rows are unit directions then moments (R d_i) x u_i
    u = legs.leg_vectors(a, d, p, R) / legs.leg_lengths(a, d, p, R)[:, None]
    assert np.allclose(J[:, :3], u)
    assert np.allclose(J[:, 3:], np.cross(d @ R.T, u))


def test_inverse_jacobian_refuses_a_zero_length_leg_by_number():
    a, d, p, R = _hexapod()
    a = a.copy()
    a[3] = p + R @ d[3]  # leg 4 collapsed
    with pytest.raises(SingularityError) as e:
        legs.inverse_jacobian(a, d, p, R)
    assert str(e.value) == "legs: leg 4 has zero length"
    a[3] += 2e-12  # just above the threshold: still a direction
    assert np.isfinite(legs.inverse_jacobian(a, d, p, R)).all()
    a[3] -= 2e-12
    a[3] += 5e-13  # below it
    with pytest.raises(SingularityError, match="leg 4 has zero length"):
        legs.inverse_jacobian(a, d, p, R)


def test_six_leg_forces_balance_the_wrench_by_virtual_work():
    a, d, p, R = _hexapod()
    J = legs.inverse_jacobian(a, d, p, R)
    w = np.array([3.0, -2.0, 400.0, 5.0, -7.0, 1.5])
    f = legs.leg_forces(J, w)
    assert np.allclose(J.T @ f, w, atol=1e-9)
    # virtual work: any twist's power from the legs equals the wrench's
    tw = np.random.default_rng(1).standard_normal(6)
    assert np.isclose(f @ (J @ tw), w @ tw)
    # a list wrench and a (6, 1) wrench are read the same way
    assert np.allclose(legs.leg_forces(J.tolist(), w.reshape(6, 1)), f)


def test_redundant_legs_give_the_minimum_norm_forces():
    a, d, p, R = _hexapod()
    a8 = np.vstack([a, [[0.1, 0.6, 0.0], [-0.6, -0.1, 0.01]]])
    d8 = np.vstack([d, [[0.05, 0.3, 0.0], [-0.3, 0.02, 0.0]]])
    J = legs.inverse_jacobian(a8, d8, p, R)
    w = np.array([1.0, 2.0, 300.0, -4.0, 3.0, 0.5])
    f = legs.leg_forces(J, w)
    assert np.allclose(f, np.linalg.pinv(J.T) @ w, atol=1e-9)
    assert np.allclose(J.T @ f, w, atol=1e-9)


def test_leg_forces_refuse_a_singular_jacobian_with_the_condition():
    a, d, p, R = _hexapod()
    J = legs.inverse_jacobian(a, d, p, R)
    w = np.ones(6)
    Js = J.copy()
    Js[5] = Js[4]  # two legs along one line: rank 5, an exactly singular LU
    with pytest.raises(SingularityError) as e:
        legs.leg_forces(Js, w)
    assert str(e.value) == "legs: leg Jacobian singular (6 legs, condition above 1e+08)"
    # nearly singular: the LU succeeds but the 1-norm condition is above the bound
    Jn = J.copy()
    Jn[5] = Jn[4] + 1e-10 * np.random.default_rng(2).standard_normal(6)
    cond = np.linalg.norm(Jn, 1) * np.linalg.norm(np.linalg.inv(Jn), 1)
    assert 1e8 < cond < 1e14
    with pytest.raises(SingularityError, match=r"condition above 1e\+08"):
        legs.leg_forces(Jn, w)
    assert np.allclose(Jn.T @ legs.leg_forces(Jn, w, max_cond=1e15), w, rtol=1e-3)
    # the bound is the caller's: a well-conditioned J refused under a bound below its condition
    c = np.linalg.norm(J, 1) * np.linalg.norm(np.linalg.inv(J), 1)
    with pytest.raises(SingularityError) as e:
        legs.leg_forces(J, w, max_cond=c / 2)
    assert str(e.value).endswith(f"condition above {c / 2:g})")
    assert np.allclose(J.T @ legs.leg_forces(J, w, max_cond=c * 1.01), w)


def test_redundant_leg_forces_refuse_rank_below_six_with_the_condition():
    a, d, p, R = _hexapod()
    J = legs.inverse_jacobian(a, d, p, R)
    J7 = np.vstack([J, J[0]])
    J7[:, 5] = 0.0  # no leg resists a moment about z: rank 5
    with pytest.raises(SingularityError) as e:
        legs.leg_forces(J7, np.ones(6))
    msg = str(e.value)
    assert msg.startswith("legs: leg Jacobian singular (condition ") and msg.endswith(")")
    assert float(msg.split("condition ")[1][:-1]) > 1e8
    # at the bound: a rank-6 J7 whose condition is just above max_cond is refused, just below accepted
    J7 = np.vstack([J, J[0]])
    s = np.linalg.svd(J7, compute_uv=False)
    cond = s[0] / s[-1]
    with pytest.raises(SingularityError, match=f"condition {cond:.3g}"):
        legs.leg_forces(J7, np.ones(6), max_cond=cond * 0.999)
    f = legs.leg_forces(J7, np.ones(6), max_cond=cond * 1.001)
    assert np.allclose(J7.T @ f, np.ones(6))
    # a zero Jacobian: condition printed against the smallest positive number, not a division by zero
    with pytest.raises(SingularityError, match="condition 0"):
        legs.leg_forces(np.zeros((7, 6)), np.ones(6))


@pytest.mark.parametrize("args, message", [
    ((np.zeros((6, 2)), np.zeros((6, 3))), "base points a_i: expected a finite (n, 3) array of points [m], got shape (6, 2)"),
    ((np.zeros(3), np.zeros((1, 3))), "base points a_i: expected a finite (n, 3) array of points [m], got shape (3,)"),
    ((np.zeros((6, 3)), np.full((6, 3), np.nan)),
     "platform points d_i: expected a finite (n, 3) array of points [m], got shape (6, 3)"),
    ((np.zeros((6, 3)), np.zeros((5, 3))), "legs: 6 base points but 5 platform points"),
])
def test_malformed_points_are_named(args, message):
    with pytest.raises(InputError) as e:
        legs.leg_vectors(*args, np.zeros(3), np.eye(3))
    assert str(e.value) == message


@pytest.mark.parametrize("position, rotation", [([0, 0, np.nan], np.eye(3)), ([0, 0, 1], np.full((3, 3), np.inf))])
def test_non_finite_pose_is_named(position, rotation):
    with pytest.raises(InputError) as e:
        legs.leg_lengths(np.zeros((6, 3)), np.zeros((6, 3)), position, rotation)
    assert str(e.value) == "platform pose: non-finite position or rotation"


def test_column_position_and_length_threshold_edges():
    a, d, p, R = _hexapod()
    assert np.allclose(legs.leg_vectors(a, d, p.reshape(3, 1), R), legs.leg_vectors(a, d, p, R))
    # a leg of exactly 1e-12 m still has a direction (the refusal is below it)
    J = legs.inverse_jacobian([[1e-12, 0, 0]], [[0, 0, 0]], [0, 0, 0], np.eye(3))
    assert np.allclose(J, [[-1, 0, 0, 0, 0, 0]])


def test_six_leg_condition_is_the_one_norm_one_at_its_bound():
    """The six-leg refusal compares cond_1(J) = |J|_1 |J^-1|_1 with max_cond, strictly."""
    w = np.ones(6)
    J = np.diag([1.0, 1, 1, 1, 1, 0.5])  # cond_1 = 2 exactly
    with pytest.raises(SingularityError):
        legs.leg_forces(J, w, max_cond=2.0)
    assert np.allclose(legs.leg_forces(J, w, max_cond=2.0 + 1e-12), [1, 1, 1, 1, 1, 2])
    Jd = np.diag([1.0, 1, 1, 1, 1, 1e-8])  # cond_1 = 1e8, the default bound: refused
    with pytest.raises(SingularityError):
        legs.leg_forces(Jd, w)
    # a J whose inverse has a 2-norm far above its 1-norm (one full row): the 1-norm decides
    Minv = np.eye(6)
    Minv[0, 1:] = 1.0
    Jr = np.linalg.inv(Minv)
    c1 = np.linalg.norm(Jr, 1) * np.linalg.norm(Minv, 1)
    assert np.linalg.norm(Jr, 1) * np.linalg.norm(Minv, 2) > 1.1 * c1
    assert np.allclose(Jr.T @ legs.leg_forces(Jr, w, max_cond=1.05 * c1), w)
    # an exactly singular LU (a zero row) is refused as singular, not numpy's LinAlgError
    Jz = np.eye(6)
    Jz[5] = 0.0
    with pytest.raises(SingularityError, match="6 legs, condition above"):
        legs.leg_forces(Jz, w)
