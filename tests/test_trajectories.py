"""Reference trajectories: analytic derivatives, continuity, spec formulas, reachability, and the
actuated references against the book's closed forms (spec 01 eqs 6-21)."""
import numpy as np
import pytest

from parallel_dyn import InputError, UnreachablePoseError, registry, trajectories as T
from parallel_dyn.cases.gough_stewart.trajectories import helix
from parallel_dyn.cases.veloce import analytic as ve

H = 1e-6  # central-difference step [s]


def _fd(fn, t, h=H):
    """Central differences of x and xd of fn at t: (dx/dt, dxd/dt)."""
    xp, xdp, _ = fn(t + h)
    xm, xdm, _ = fn(t - h)
    return (np.asarray(xp) - xm) / (2 * h), (np.asarray(xdp) - xdm) / (2 * h)


def _away_from_breaks(pq, times):
    """Drop instants within 10 H of a segment start or end (the jerk jumps there)."""
    br = np.concatenate([pq.starts, pq.starts + pq.segment_times])
    times = np.asarray(times)
    return times[np.abs(times[:, None] - br[None, :]).min(axis=1) > 10 * H]


def _check_derivatives(fn, times, rtol=1e-6):
    for t in times:
        x, xd, xdd = fn(t)
        dx, dxd = _fd(fn, t)
        np.testing.assert_allclose(xd, dx, atol=rtol * max(1.0, np.abs(xd).max()))
        np.testing.assert_allclose(xdd, dxd, atol=rtol * max(1.0, np.abs(xdd).max()))


# --- quintic ----------------------------------------------------------------------------------------------
def test_quintic_boundary_conditions_and_profile():
    x0, x1, T_ = np.array([0.1, -0.2, 0.3]), np.array([-0.4, 0.5, 0.3]), 0.2
    q = T.quintic(x0, x1, T_)
    assert q.duration == T_
    for t, x_ref in [(0.0, x0), (T_, x1), (-1.0, x0), (5.0, x1)]:
        x, xd, xdd = q(t)
        np.testing.assert_allclose(x, x_ref, atol=1e-15)
        np.testing.assert_array_equal(xd, 0.0)
        np.testing.assert_allclose(xdd, 0.0, atol=1e-12)
    for tau in [0.1, 0.25, 0.5, 0.9]:  # s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5
        s = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5
        np.testing.assert_allclose(q(tau * T_)[0], x0 + (x1 - x0) * s, atol=1e-15)
    D = np.abs(x1 - x0)
    np.testing.assert_allclose(np.abs(q(T_ / 2)[1]), 1.875 * D / T_, rtol=1e-12)  # peak speed
    tau_a = 0.5 - np.sqrt(3) / 6  # peak acceleration
    np.testing.assert_allclose(np.abs(q(tau_a * T_)[2]), 10 / np.sqrt(3) * D / T_ ** 2, rtol=1e-12)


def test_quintic_derivatives_match_finite_differences():
    q = T.quintic([0.0, 1.0], [2.0, -1.0], 0.7)
    _check_derivatives(q, np.linspace(0.01, 0.69, 23))


def test_quintic_scalar():
    q = T.quintic(1.0, 3.0, 2.0)
    x, xd, xdd = q(1.0)
    assert isinstance(x, float) and x == pytest.approx(2.0) and xd == pytest.approx(1.875)
    assert xdd == pytest.approx(0.0, abs=1e-14)


# --- piecewise quintic ---------------------------------------------------------------------------------
WAYPOINTS = np.array([[0.0, 0.0], [1.0, 0.5], [1.0, -0.5], [-0.3, 0.2]])


@pytest.mark.parametrize("dwell", [0.0, 0.15, [0.1, 0.0, 0.3, 0.05]])
def test_piecewise_continuity_at_the_joints(dwell):
    pq = T.piecewise_quintic(WAYPOINTS, [0.2, 0.3, 0.25], dwell)
    d = np.broadcast_to(np.asarray(dwell, float), (4,))
    assert pq.duration == pytest.approx(d.sum() + 0.75)
    # each waypoint is reached at rest and held for its dwell
    arrive = [d[0]] + list(pq.starts + pq.segment_times)
    for k in range(4):
        t_in = (pq.starts[k - 1] + pq.segment_times[k - 1]) if k else 0.0
        for t in [t_in, t_in + d[k]]:
            x, xd, xdd = pq(t)
            np.testing.assert_allclose(x, WAYPOINTS[k], atol=1e-14)
            np.testing.assert_allclose(xd, 0.0, atol=1e-13)
            np.testing.assert_allclose(xdd, 0.0, atol=1e-11)
    # x, xd, xdd continuous across every boundary (segment start and end)
    eps = 1e-9
    for tb in np.concatenate([pq.starts, pq.starts + pq.segment_times, arrive]):
        a, b = pq(tb - eps), pq(tb + eps)
        for u, w, tol in zip(a, b, (1e-12, 1e-6, 1e-3)):  # xd ~ eps xdd, xdd ~ eps jerk
            np.testing.assert_allclose(u, w, atol=tol)
    _check_derivatives(pq, _away_from_breaks(pq, np.linspace(0.003, pq.duration - 0.003, 61)))
    np.testing.assert_allclose(pq(-1.0)[0], WAYPOINTS[0])
    np.testing.assert_allclose(pq(pq.duration + 1.0)[0], WAYPOINTS[-1])


def test_piecewise_quintic_as_a_trajectory():
    pq = T.piecewise_quintic(WAYPOINTS, 0.2, 0.1)
    tr = T.Trajectory("p", pq.duration, pq)
    X, Xd, Xdd = tr.sample(tr.times(11))
    assert X.shape == Xd.shape == Xdd.shape == (11, 2)
    np.testing.assert_allclose(X[-1], WAYPOINTS[-1])


@pytest.mark.parametrize("args", [
    ([[0.0, 1.0]], 0.2, 0.0),  # one waypoint
    (WAYPOINTS, 0.0, 0.0),  # zero segment time
    (WAYPOINTS, [0.2, 0.2], 0.0),  # wrong number of segment times
    (WAYPOINTS, 0.2, -0.1),  # negative dwell
    (WAYPOINTS, 0.2, [0.1, 0.1]),  # wrong number of dwells
    ([[0.0, np.nan], [1.0, 1.0]], 0.2, 0.0),
])
def test_piecewise_quintic_rejects_bad_input(args):
    with pytest.raises(InputError):
        T.piecewise_quintic(*args)


def test_quintic_rejects_mismatched_ends():
    with pytest.raises(InputError):
        T.quintic([0.0, 1.0], [0.0, 1.0, 2.0], 0.2)


# --- sinusoid -----------------------------------------------------------------------------------------------
def test_sinusoid_factory():
    tr = T.sinusoid([1.0, 2.0], [0.5, 0.0], [3.0, 7.0], [0.2, 0.0])
    assert tr.duration == pytest.approx(2 * np.pi / 3)  # the only moving coordinate
    x, xd, xdd = tr(0.4)
    np.testing.assert_allclose(x, [1 + 0.5 * np.sin(1.4), 2.0])
    np.testing.assert_allclose(xd, [1.5 * np.cos(1.4), 0.0])
    np.testing.assert_allclose(xdd, [-4.5 * np.sin(1.4), 0.0])
    _check_derivatives(T.sinusoid([0, 0, 0], 0.3, [1.0, 2.0, 5.0], duration=1.0), np.linspace(0, 1, 7))
    assert T.sinusoid([0.0], 1.0, 2.0, duration=5.0).duration == 5.0
    for bad in [dict(center=[0, 0], amplitude=[1, 2, 3], omega=1.0),
                dict(center=[0, 0], amplitude=0.0, omega=1.0),
                dict(center=[0, 0], amplitude=1.0, omega=1.0, duration=-1.0),
                dict(center=[0, np.inf], amplitude=1.0, omega=1.0)]:
        with pytest.raises(InputError):
            T.sinusoid(**bad)


# --- Gough-Stewart helix (spec 02 eq 67) -------------------------------------------------------------------
def test_helix_matches_eq67_literally_at_center_zero():
    tr = helix(center_x=0.0)
    a = 10 * np.pi / 180
    for t in np.linspace(0, 3.5, 15):
        eq67 = [0.4 * np.cos(10 * t), 0.4 * np.sin(10 * t), 1.2 + 0.1592 * t,
                a * np.sin(12 * t), a * np.cos(12 * t), a * np.sin(12 * t)]
        np.testing.assert_allclose(tr(t)[0], eq67, rtol=0, atol=1e-15)
    _check_derivatives(tr, np.linspace(0, 3.5, 15))


def test_helix_default_is_registered_and_centred_at_minus_1_5():
    tr = registry.trajectory("gough_stewart", "helix")
    assert "helix" in registry.trajectory_names("gough_stewart") and tr.duration == 3.5
    for t in [0.0, 0.3, 2.9]:
        shifted = helix(0.0)(t)[0] + [-1.5, 0, 0, 0, 0, 0]
        np.testing.assert_allclose(tr(t)[0], shifted, atol=1e-15)
    assert helix(-1.2, duration=2.0).duration == 2.0
    with pytest.raises(InputError):
        helix(duration=0.0)


# --- registry ------------------------------------------------------------------------------------------------
def test_registry_keeps_existing_entries():
    assert {"tsai-constant-orientation", "tsai-constant-position", "helix"} <= set(registry.trajectory_names("gough_stewart"))
    assert {"sine", "pick-and-place"} <= set(registry.trajectory_names("veloce"))
    assert registry.trajectory_names("veloce_simplified") == registry.trajectory_names("veloce")
    assert registry.trajectory("veloce", "pick_and_place").name == "pick-and-place"
    assert registry.trajectory_names("delta") == ["sine"] and registry.trajectory_names("fourbar") == ["sine"]


# --- Veloce pick-and-place -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pnp():
    return registry.trajectory("veloce", "pick-and-place")


def test_pick_and_place_is_reachable_everywhere_and_within_limits(pnp):
    assert 7.5 <= pnp.duration <= 8.5
    X, Xd, Xdd = pnp.sample(np.linspace(0, pnp.duration, 2000))
    # inside the box the brief allows
    assert np.abs(X[:, :2]).max() <= 0.12 and X[:, 2].min() >= -0.58 and X[:, 2].max() <= -0.42
    assert np.abs(X[:, 3]).max() <= 1.0
    for x in X:  # analytic IK (spec 01 eqs 6-12): raises if any chain cannot reach
        q = ve.inverse_kinematics(x)
        assert np.all(np.isfinite(q))
    speed, acc = np.linalg.norm(Xd[:, :3], axis=1), np.linalg.norm(Xdd[:, :3], axis=1)
    assert speed.max() < 10.0 and acc.max() < 200.0  # spec 01 §11 robot limits
    # the docstring's numbers
    assert speed.max() == pytest.approx(2.10, abs=0.01) and acc.max() == pytest.approx(32.3, abs=0.2)
    # it moves in x, y, z and s, and starts and ends at rest at the pick point
    assert np.ptp(X, axis=0) == pytest.approx([0.2, 0.1, 0.1, 1.0])
    for t in [0.0, pnp.duration]:
        x, xd, xdd = pnp(t)
        np.testing.assert_allclose(x, [-0.1, 0.05, -0.55, 0.0])
        assert np.abs(xd).max() == 0.0 and np.abs(xdd).max() < 1e-9


def test_pick_and_place_derivatives(pnp):
    _check_derivatives(pnp, _away_from_breaks(pnp.fn, np.linspace(0.01, pnp.duration - 0.01, 97)))


def test_pick_and_place_segments_last_0_2_s(pnp):
    np.testing.assert_array_equal(pnp.fn.segment_times, 0.2)


# --- actuated references -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def veloce_refs(robots, pnp):
    r = robots["veloce"]
    rd = r.create_data()
    # a transfer with rotation, a vertical move and a dwell, plus the 'sine' trajectory
    times = np.concatenate([np.linspace(5.0, 5.6, 121), [0.0, 0.05]])
    return r, rd, [(pnp, T.sample_actuated(r, rd, pnp, times)),
                   (registry.trajectory("veloce", "sine"), T.sample_actuated(r, rd, registry.trajectory("veloce", "sine"), np.linspace(0, 2, 41)))]


def test_sample_actuated_shapes(veloce_refs):
    r, _, refs = veloce_refs
    ref = refs[0][1]
    N = len(ref)
    assert N == 123
    assert ref.x.shape == ref.xd.shape == ref.xdd.shape == (N, 4)
    assert ref.qa.shape == ref.va.shape == ref.aa.shape == (N, r.n_act) and ref.q.shape == (N, r.nq)
    np.testing.assert_array_equal(ref.qa, ref.q[:, r.idx_qa])


def test_sample_actuated_equals_the_book_ik_and_jacobian(veloce_refs):
    _, _, refs = veloce_refs
    for tr, ref in refs:
        X, Xd, Xdd = tr.sample(ref.t)
        np.testing.assert_array_equal(ref.x, X)
        np.testing.assert_array_equal(ref.xd, Xd)
        for k in range(len(ref)):
            q = ve.inverse_kinematics(ref.x[k])
            np.testing.assert_allclose(ref.qa[k], q, atol=1e-9, rtol=0)
            np.testing.assert_allclose(ref.va[k], ve.jacobian_inverse(q, ref.x[k]) @ ref.xd[k],
                                       atol=1e-9 * max(1.0, np.abs(ref.va[k]).max()), rtol=0)
            # and the exact acceleration: xdd = J aa + Jd va
            J = ve.jacobian(q, ref.x[k])
            Jd = ve.jacobian_dot(q, ref.va[k], ref.x[k], ref.xd[k])
            np.testing.assert_allclose(J @ ref.aa[k] + Jd @ ref.va[k], ref.xdd[k],
                                       atol=1e-8 * max(1.0, np.abs(ref.xdd[k]).max()), rtol=0)


def test_sample_actuated_acceleration_matches_finite_differences_of_velocity(veloce_refs, pnp):
    r, rd, _ = veloce_refs
    h = 1e-5
    for t in [5.05, 5.13, 5.31, 5.52]:
        ref = T.sample_actuated(r, rd, pnp, [t - h, t, t + h])
        fd = (ref.va[2] - ref.va[0]) / (2 * h)
        np.testing.assert_allclose(ref.aa[1], fd, atol=1e-6 * max(1.0, np.abs(ref.aa[1]).max()), rtol=0)
        fd_q = (ref.qa[2] - ref.qa[0]) / (2 * h)
        np.testing.assert_allclose(ref.va[1], fd_q, atol=1e-6 * max(1.0, np.abs(ref.va[1]).max()), rtol=0)


def test_sample_actuated_names_the_failing_instant(robots):
    r = robots["veloce"]
    rd = r.create_data()
    far = T.quintic([0, 0, -0.5, 0], [0, 0, -0.95, 0], 1.0)
    with pytest.raises(UnreachablePoseError, match=r"at t = 1 s"):
        T.sample_actuated(r, rd, far, [0.0, 1.0])
    with pytest.raises(InputError):
        T.sample_actuated(r, rd, far, [[0.0, 1.0]])
    with pytest.raises(InputError):
        T.sample_actuated(r, rd, far, [0.0, np.nan])


def test_veloce_closed_form_actuated_reference_equals_sampled():
    import parallel_dyn as pd
    from parallel_dyn import trajectories as T
    from parallel_dyn.cases.veloce import analytic as vb
    r = pd.load("veloce")
    tr = registry.trajectory("veloce", "pick-and-place")
    ts = np.linspace(0.12, 1.55, 23)  # inside moves, not only dwells
    ref = T.sample_actuated(r, r.create_data(), tr, ts)
    assert np.abs(ref.va).max() > 1.0
    for k, t in enumerate(ts):
        q, qd, qdd = vb.actuated_reference(*tr(t))
        np.testing.assert_allclose(q, ref.qa[k], atol=1e-9)
        np.testing.assert_allclose(qd, ref.va[k], atol=1e-8)
        np.testing.assert_allclose(qdd, ref.aa[k], atol=1e-6 * max(1, np.abs(qdd).max()))
