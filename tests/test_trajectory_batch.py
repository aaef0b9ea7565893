"""Whole trajectories at once (parallel_dyn.batch): every closed-form path against the general solvers,
sample by sample (same numbers to a stated tolerance, the same error on an unreachable sample)."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import batch, trajectories as T
from parallel_dyn.cases.gough_stewart import analytic as gs
from parallel_dyn.cases.veloce import analytic as vb
from parallel_dyn.cases.veloce.feedforward import book_feedforward, book_feedforward_by_sample
from parallel_dyn.errors import SingularityError, UnreachablePoseError
from parallel_dyn.nominal import ClosedChainModel

# Tolerances: closed form vs general solver. Positions and efforts agree to round-off; accelerations carry
# the general path's least-squares solve (relative 1e-12 of its largest entry, measured 1e-13 and below).
TOL = dict(q=1e-12, v=1e-11, a=1e-10, tau=1e-10)


@pytest.fixture(scope="module")
def gs_robot():
    return pd.load("gough_stewart")


@pytest.fixture(scope="module")
def veloce():
    return pd.load("veloce")


def _gs_motion(n=12, seed=3):
    """Tsai trajectory 1 with random offsets in all six coordinates (rotations exercised too)."""
    tr = pd.trajectory("gough_stewart", "tsai-constant-orientation")
    t = np.linspace(0.0, tr.duration, n)
    x, xd, xdd = tr.sample(t)
    rng = np.random.default_rng(seed)
    return batch.TaskSamples(t, x + rng.uniform(-0.1, 0.1, x.shape), xd + rng.uniform(-0.5, 0.5, x.shape),
                             xdd + rng.uniform(-3, 3, x.shape))


def _close(a, b, tol):
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * max(1.0, np.abs(b).max()))


def test_gough_stewart_inverse_dynamics_closed_form_equals_general(gs_robot):
    s = _gs_motion()
    fast = batch.inverse_dynamics(gs_robot, s)
    slow = batch.inverse_dynamics(gs_robot, s, method="general")
    assert (fast.method, slow.method) == ("closed form", "general")
    for k, tol in (("qa", TOL["q"]), ("va", TOL["v"]), ("aa", TOL["a"]), ("tau_a", TOL["tau"]), ("lam", TOL["tau"])):
        _close(getattr(fast, k), getattr(slow, k), tol)
    # full configurations: the same joints, and the same platform rotation (a quaternion's sign is free)
    iq = gs_robot.model.joints[gs_robot.model.getJointId("platform_free")].idx_q
    legs = np.setdiff1d(np.arange(gs_robot.nq), np.arange(iq + 3, iq + 7))
    _close(fast.q[:, legs], slow.q[:, legs], TOL["q"])
    dots = np.abs(np.sum(fast.q[:, iq + 3:iq + 7] * slow.q[:, iq + 3:iq + 7], axis=1))
    np.testing.assert_allclose(dots, 1.0, atol=1e-12)
    assert set(fast.closure_forces(gs_robot)) == {f"leg{i}_S" for i in range(1, 7)}
    assert np.abs(fast.tau_a).max() > 1.0 and np.abs(fast.lam).max() > 1.0  # not trivially zero


def test_gough_stewart_closed_form_reads_the_model_it_is_given(gs_robot):
    """Masses and inertias come from the Pinocchio model: a heavier platform and rods still match the
    general solver; a leg joint placed off its axis makes the closed form step aside (general path)."""
    heavy = gs_robot.copy()
    jp = heavy.model.getJointId("platform_free")
    heavy.model.inertias[jp] = pd.robot.pin.Inertia(3.2, np.array([0.01, -0.02, 0.03]), np.diag([0.1, 0.2, 0.15]))
    jr = heavy.model.getJointId("leg3_l")
    heavy.model.inertias[jr] = pd.robot.pin.Inertia(0.4, np.array([-0.2, 0.01, 0.0]), np.diag([0.01, 0.02, 0.02]))
    s = _gs_motion(n=5)
    fast, slow = batch.inverse_dynamics(heavy, s), batch.inverse_dynamics(heavy, s, method="general")
    assert fast.method == "closed form"
    _close(fast.tau_a, slow.tau_a, TOL["tau"])
    assert np.abs(fast.tau_a - batch.inverse_dynamics(gs_robot, s).tau_a).max() > 1.0
    tilted = gs_robot.copy()
    j = tilted.model.getJointId("leg2_phi")
    tilted.model.jointPlacements[j] = pd.robot.pin.SE3(pd.robot.pin.rpy.rpyToMatrix(0.01, 0, 0), np.zeros(3))
    assert gs.LegModel.from_robot(tilted) is None
    assert batch.inverse_dynamics(tilted, s).method == "general"


def test_gough_stewart_actuated_reference_closed_form_equals_general(gs_robot):
    s = _gs_motion(n=6, seed=5)
    fast, slow = batch.actuated_reference(gs_robot, s), T.sample_actuated(
        gs_robot, gs_robot.create_data(), lambda t: (s.x[list(s.t).index(t)], s.xd[list(s.t).index(t)],
                                                     s.xdd[list(s.t).index(t)]), s.t)
    for k, tol in (("qa", TOL["q"]), ("va", TOL["v"]), ("aa", TOL["a"])):
        _close(getattr(fast, k), getattr(slow, k), tol)


def test_gough_stewart_quaternions_are_pinocchios():
    rng = np.random.default_rng(0)
    psi = rng.uniform(-1, 1, (5, 3))
    for p, q in zip(psi, gs.quaternions_rpy(psi)):
        np.testing.assert_allclose(pd.robot.pin.Quaternion(q).matrix(), pd.robot.pin.rpy.rpyToMatrix(p), atol=1e-15)


def test_veloce_actuated_reference_and_feedforward_closed_form_equal_general(veloce):
    tr = pd.trajectory("veloce", "pick-and-place")
    ts = np.linspace(0.12, 1.55, 15)  # inside moves, not only dwells
    fast = batch.actuated_reference(veloce, tr, ts)
    slow = batch.actuated_reference(veloce, tr, ts, method="general")
    assert fast.q is None and slow.q is not None
    assert np.abs(fast.va).max() > 1.0
    for k, tol in (("qa", TOL["q"]), ("va", TOL["v"]), ("aa", TOL["a"])):
        _close(getattr(fast, k), getattr(slow, k), tol)
    model = ClosedChainModel(pd.load("veloce_simplified"))
    _close(batch.feedforward(model, fast), batch.feedforward(model, slow, method="general"), TOL["tau"])
    # the full-mass plant is not Assumption 2's model: its feed-forward stays with the general solver
    status = batch.closed_form_status(veloce)
    assert status["actuated_reference"] == "closed form"
    assert status["actuated_dynamics"].startswith("general: its closed form differs")
    full = ClosedChainModel(veloce)
    _close(batch.feedforward(full, fast), batch.feedforward(full, fast, method="general"), 1e-12)  # warm starts differ


def test_veloce_stacked_closed_forms_equal_the_per_sample_ones():
    tr = pd.trajectory("veloce", "pick-and-place")
    ts = np.linspace(0.0, tr.duration, 41)
    X, Xd, Xdd = tr.sample(ts)
    q, qd, qdd = vb.actuated_references(X, Xd, Xdd)
    for k in range(len(ts)):
        for got, want in zip((q[k], qd[k], qdd[k]), vb.actuated_reference(X[k], Xd[k], Xdd[k])):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1, np.abs(want).max()))
    ref = T.ActuatedReference(ts, X, Xd, Xdd, q, qd, qdd)
    np.testing.assert_allclose(book_feedforward(ref), book_feedforward_by_sample(ref), rtol=0, atol=1e-12)


def test_vectorised_sampling_equals_a_call_per_instant():
    for robot, name in (("veloce", "pick-and-place"), ("gough_stewart", "tsai-constant-position"), ("delta", "sine")):
        tr = pd.trajectory(robot, name)
        ts = np.linspace(-0.2, tr.duration + 0.2, 301)
        for a, b in zip(tr.sample(ts), (np.array([tr(t)[k] for t in ts]) for k in range(3))):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-15 * max(1, np.abs(b).max()))


def test_robot_without_closed_forms_takes_the_general_path(robots):
    r = robots["fourbar"]
    tr = pd.trajectory("fourbar", "sine")
    ts = np.linspace(0, 1, 5)
    ref = batch.actuated_reference(r, tr, ts)
    want = T.sample_actuated(r, r.create_data(), tr, ts)
    np.testing.assert_array_equal(ref.qa, want.qa)
    np.testing.assert_array_equal(ref.aa, want.aa)
    assert batch.inverse_dynamics(r, tr, ts).method == "general"
    assert set(batch.closed_form_status(r).values()) == {"general: no registered closed form"}


def _error_of(fn):
    with pytest.raises(pd.ParallelDynError) as e:
        fn()
    return e.value


def test_unreachable_sample_same_error_on_both_paths(veloce, gs_robot):
    far = T.quintic([0, 0, -0.5, 0], [0, 0, -0.95, 0], 1.0)  # the plate beyond the arms' reach at t = 1 s
    for method in ("auto", "general"):
        e = _error_of(lambda: batch.actuated_reference(veloce, far, [0.0, 0.25, 1.0], method=method))
        assert isinstance(e, UnreachablePoseError) and str(e).startswith("at t = 1 s: ")
    fast = _error_of(lambda: batch.actuated_reference(veloce, far, [0.0, 0.25, 1.0]))
    slow = _error_of(lambda: batch.actuated_reference(veloce, far, [0.0, 0.25, 1.0], method="general"))
    assert type(fast) is type(slow) and str(fast) == str(slow)
    # Gough-Stewart: legs longer than their 3.5 m stroke at t = 1 s (a joint limit of the general IK)
    up = T.quintic([-1.5, 0, 1.0, 0, 0, 0], [-1.5, 0, 4.5, 0, 0, 0], 1.0)
    errors = [_error_of(lambda: batch.inverse_dynamics(gs_robot, up, [0.0, 0.25, 1.0], method=m)) for m in ("auto", "general")]
    assert all(isinstance(e, UnreachablePoseError) for e in errors)
    assert str(errors[0]) == str(errors[1]) and str(errors[0]).startswith("at t = 1 s: ")


def test_gough_stewart_vertical_leg_is_a_singularity_on_the_closed_form():
    a, d = gs.TABLE1["a"], gs.TABLE1["d"]
    x = np.zeros((3, 6))
    x[:, :3] = [-1.5, 0.0, 1.0]
    x[2, :3] = a[0] - d[0] + [0.0, 0.0, 1.0]  # leg 1 straight up
    z = np.zeros_like(x)
    with pytest.raises(SingularityError, match="pose 2: leg 1") as e:
        gs.leg_motion(x, z, z, a, d)
    assert e.value.index == 2


def test_zoh_discretisation_is_scipy_signals():
    from scipy import signal
    from parallel_dyn.controllers.filters import zoh_state_space
    for num, den, dt in (([144.0], [1.0, 21.6, 144.0], 1e-4), ([2.0, 1.0], [3.0, 2.0, 5.0, 1.0], 1e-3), ([5.0], [2.0], 0.01)):
        want = signal.cont2discrete(signal.tf2ss(num, den), dt, method="zoh")[:4]
        for got, w in zip(zoh_state_space(np.array(num), np.array(den), dt), want):
            np.testing.assert_array_equal(got, w)


def test_performance_section_helpers(gs_robot, robots):
    from parallel_dyn import report
    tr = pd.trajectory("gough_stewart", "tsai-constant-orientation")
    c = report.trajectory_cost(gs_robot, tr, sizes=(10, 30), general_samples=2)
    assert c["inverse_dynamics"]["method"] == "closed form" and set(c["inverse_dynamics"]["sizes"]) == {"10", "30"}
    assert c["inverse_dynamics"]["general_us"] > 0 and all(v > 0 for v in c["actuated_reference"]["sizes"].values())
    general = report.trajectory_cost(robots["fourbar"], pd.trajectory("fourbar", "sine"), sizes=(10,), general_samples=20)
    assert general["inverse_dynamics"]["sizes"] == {}  # no closed form: the general path only
    bench = {"a": {"runs": 8, "workers": {"1": {"wall_s": 10.0}, "2": {"wall_s": 6.0}}},
             "b": {"by_runs": {"4": {"runs": 4, "workers": {"1": {"wall_s": 5.0}}}}}, "c": [1, 2]}
    assert report._study_points(bench) == {1: [(4, 5.0), (8, 10.0)], 2: [(8, 6.0)]}


@pytest.mark.parametrize("name", ["veloce", "gough_stewart"])
def test_actuated_maps_closed_form_equal_general(robots, name):
    r = robots[name]
    tr = pd.trajectory(name, "pick-and-place" if name == "veloce" else "tsai-constant-orientation")
    s = _gs_motion(n=5) if name == "gough_stewart" else batch.samples(r, tr, np.linspace(0.12, 1.55, 6))
    fast, slow = batch.actuated_maps(r, s), batch.actuated_maps(r, s, method="general")
    assert (fast.method, slow.method) == ("closed form", "general")
    for k in ("J", "J_inv", "Jd_va"):
        _close(getattr(fast, k), getattr(slow, k), 1e-10)
    # the maps reproduce the task motion: xd = J va and xdd = J aa + Jd va
    ref = batch.actuated_reference(r, s)
    _close(np.einsum("nij,nj->ni", fast.J, ref.va), s.xd, 1e-12)
    _close(np.einsum("nij,nj->ni", fast.J, ref.aa) + fast.Jd_va, s.xdd, 1e-10)


def test_study_runs_scaling_only_when_asked(monkeypatch):
    from types import SimpleNamespace
    from parallel_dyn.cases.gough_stewart import bench
    monkeypatch.setattr(bench, "study_scaling", lambda n: {"runs": 4 * n, "workers": {"1": {"wall_s": 1.0 * n}}})
    assert bench.study_runs_scaling({}, SimpleNamespace(study_scaling=0)) is None
    assert bench.study_runs_scaling({}, SimpleNamespace(study_scaling=1)) is None  # extended_ctc_scaling's own count
    assert set(bench.study_runs_scaling({}, SimpleNamespace(study_scaling=8))["by_runs"]) == {"4", "16"}


def test_closed_forms_run_in_chunks(veloce, monkeypatch):
    """Long trajectories go through the closed forms CHUNK samples at a time: the same numbers, and an
    error in a later chunk names its own instant."""
    tr = pd.trajectory("veloce", "pick-and-place")
    ts = np.linspace(0.0, 1.6, 23)
    whole = batch.actuated_reference(veloce, tr, ts)
    monkeypatch.setattr(batch, "CHUNK", 5)
    parts = batch.actuated_reference(veloce, tr, ts)
    for k in ("qa", "va", "aa"):
        np.testing.assert_array_equal(getattr(parts, k), getattr(whole, k))
    far = T.quintic([0, 0, -0.5, 0], [0, 0, -0.95, 0], 1.0)
    with pytest.raises(UnreachablePoseError, match=r"^at t = 1 s: "):
        batch.actuated_reference(veloce, far, [0.0] * 7 + [1.0])
