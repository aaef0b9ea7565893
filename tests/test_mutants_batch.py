"""parallel_dyn.batch against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: a closed form of the four-bar written here (its crank from the rocker's angle by
the intersection of two circles, its rates by differentiating the loop equation |P(phi) - C(theta)| = 1
twice), registered on copies of the four-bar as their `closed_forms.batch`; the general solvers sample by
sample (`trajectories.sample_actuated`, `dynamics.inverse_dynamics_task`, `nominal.feedforward`); the
words of every message. Deliberately wrong closed forms (an effort 2e-7 off, a missing velocity term, a
wrong shape, a failing probe) must be refused at the probe, errors raised at a sample must be the general
path's with its instant, and chunks (batch.CHUNK set to 2) must give the samples' global index.
Equivalent mutants: tools/equivalent_mutants.md."""
import numpy as np
import pytest
from conftest import arm_urdf

import parallel_dyn as pd
from parallel_dyn import batch, dynamics as D, kinematics as K, nominal
from parallel_dyn.errors import InputError, ParallelDynError, UnreachablePoseError

B = np.array([1.0, 0.0])  # the rocker's pivot in (x, z) [m]; the crank 0.3, the coupler 1.0, the rocker 0.8


def _u(a):
    """A rotation by a about y takes x to (cos a, -sin a) in (x, z)."""
    return np.stack([np.cos(a), -np.sin(a)], axis=-1)


def _du(a):
    return np.stack([-np.sin(a), -np.cos(a)], axis=-1)


def fourbar_closed_form(phi, phid, phidd, branch=-1.0):
    """(theta, theta', theta'', psi) of the four-bar's home branch for rocker angles phi and their rates:
    the crank tip C on the circle of 0.3 about the origin, 1.0 from the rocker tip P = B + 0.8 u(phi);
    g = |P - C|^2 - 1 = 0 differentiated once and twice. NaN where the loop cannot close. branch=1: the
    mirrored assembly."""
    P = B + 0.8 * _u(phi)
    d = np.linalg.norm(P, axis=-1)
    with np.errstate(invalid="ignore"):
        theta = np.arctan2(-P[..., 1], P[..., 0]) + branch * np.arccos((0.09 + d ** 2 - 1.0) / (0.6 * d))
    C = 0.3 * _u(theta)
    w = P - C
    psi = np.arctan2(-w[..., 1], w[..., 0]) - theta
    dC, dP = 0.3 * _du(theta), 0.8 * _du(phi)
    g_t, g_p = -2 * np.sum(w * dC, -1), 2 * np.sum(w * dP, -1)
    g_tt, g_pp = 0.18 + 2 * np.sum(w * C, -1), 1.28 - 2 * np.sum(w * (P - B), -1)
    g_tp = -2 * np.sum(dP * dC, -1)
    thd = -g_p / g_t * phid
    thdd = -(g_tt * thd ** 2 + 2 * g_tp * thd * phid + g_pp * phid ** 2 + g_p * phidd) / g_t
    return theta, thd, thdd, psi


class FourbarForms:
    """The four-bar's `closed_forms.batch` solver: the closed form above, vectorised; efforts from the
    dynamics at its states. `tau_error` (relative), `drop_velocity`, `shape`, `with_q`, `methods` make
    wrong or partial ones; `calls` records the sizes it was called with."""

    def __init__(self, robot, tau_error=0.0, drop_velocity=False, with_q=True, shape=None,
                 methods=("actuated_reference", "inverse_dynamics", "actuated_dynamics"), fail=False,
                 qa_offset=0.0, aa_offset=0.0, lam_error=0.0, scale=1.0):
        self.robot, self.rd = robot, robot.create_data()
        self.tau_error, self.drop_velocity, self.with_q, self.shape, self.fail = tau_error, drop_velocity, with_q, shape, fail
        self.qa_offset, self.aa_offset, self.lam_error, self.scale = qa_offset, aa_offset, lam_error, scale
        self.calls = []
        for m in ("actuated_reference", "inverse_dynamics", "actuated_dynamics"):
            if m not in methods:
                setattr(self, m, None)

    def actuated_reference(self, X, Xd, Xdd):
        self.calls.append(("actuated_reference", len(X)))
        if self.fail:
            raise UnreachablePoseError("the probe cannot be reached")
        th, thd, thdd, psi = fourbar_closed_form(*(A[:, 0] / self.scale for A in (X, Xd, Xdd)))
        bad = np.flatnonzero(~np.isfinite(th))
        if bad.size:
            e = UnreachablePoseError(f"rocker angle {X[bad[0], 0]:.3f} out of reach")
            e.index = int(bad[0])
            raise e
        q = np.column_stack([th, psi, X[:, 0] / self.scale]) if self.with_q else None
        return th[:, None] + self.qa_offset, thd[:, None], thdd[:, None] + self.aa_offset, q

    def _tau(self, q, va, aa):
        r, rd = self.robot, self.rd
        v = K.velocity_map(r, rd, q) @ (0 * va if self.drop_velocity else va)
        res = D.inverse_dynamics(r, rd, q, v, K.complete_acceleration(r, rd, q, v, aa))
        return res.tau_a * (1 + self.tau_error), res.lam * (1 + self.lam_error)

    def inverse_dynamics(self, X, Xd, Xdd):
        qa, va, aa, q = FourbarForms.actuated_reference(self, X, Xd, Xdd)
        q = np.column_stack([qa[:, 0], fourbar_closed_form(X[:, 0] / self.scale, 0, 0)[3], X[:, 0] / self.scale])
        out = [self._tau(q[k], va[k], aa[k]) for k in range(len(X))]
        tau = np.array([o[0] for o in out])
        if self.shape:
            tau = np.zeros(self.shape)
        return qa, va, aa, tau, np.array([o[1] for o in out]), q if self.with_q else None

    def actuated_dynamics(self, qa, va, aa, x_guess):
        self.calls.append(("actuated_dynamics", len(qa)))
        psi = fourbar_closed_form(x_guess[:, 0] / self.scale, 0, 0)[3]
        return np.array([self._tau(np.array([qa[k, 0], psi[k], x_guess[k, 0] / self.scale]), va[k], aa[k])[0]
                         for k in range(len(qa))])


def _with(base, **kw):
    """A copy of the four-bar whose registered batch closed form is FourbarForms(**kw) (or kw['factory'])."""
    r = base.copy()
    factory = kw.pop("factory", None) or (lambda robot: FourbarForms(robot, **kw))
    r.closed_form = lambda kind: factory if kind == "batch" else None
    return r


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")


def _motion(n=6, lo=1.8, hi=2.1, t0=0.0):
    """Rocker angles between lo and hi (inside its reach, away from the dead points) with velocities and
    accelerations of both signs, at instants 0.05 s apart."""
    s = np.linspace(0, 1, n)
    return batch.TaskSamples(t0 + 0.05 * np.arange(n), (lo + (hi - lo) * s)[:, None], (0.6 - 1.1 * s)[:, None],
                             (-2.0 + 3.5 * s)[:, None])


def _close(a, b, tol):
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * max(1.0, np.abs(b).max()))


# --- samples ----------------------------------------------------------------------------------------

def test_samples_of_a_trajectory_of_a_function_and_of_samples(fourbar):
    tr = pd.trajectory("fourbar", "sine")
    t = [0.1, 0.4, 0.9]
    s = batch.samples(fourbar, tr, t)
    assert len(s) == 3
    want = np.array([tr(tk) for tk in t])  # (3, 3, n_task): x, xd, xdd at each instant
    for k, name in enumerate(("x", "xd", "xdd")):
        np.testing.assert_allclose(getattr(s, name), want[:, k], rtol=1e-15)
    np.testing.assert_array_equal(s.t, t)
    f = batch.samples(fourbar, lambda tk: tr(tk), t)  # a plain function: sampled instant by instant

    class OnlySample:  # a trajectory known by its vectorised sample() alone
        def sample(self, tt):
            return tr.sample(tt)
    o = batch.samples(fourbar, OnlySample(), t)
    for name in ("x", "xd", "xdd"):
        np.testing.assert_array_equal(getattr(f, name), getattr(s, name))
        np.testing.assert_allclose(getattr(o, name), getattr(s, name), rtol=1e-15)
    again = batch.samples(fourbar, batch.TaskSamples([0, 1, 2], [[1], [2], [3]], [[0], [0], [0]], [[0], [0], [1]]))
    assert again.x.dtype == float and again.t.dtype == float
    np.testing.assert_array_equal(again.xdd, [[0.0], [0.0], [1.0]])
    with pytest.raises(InputError, match=r"^give the instants `times` \[s\] at which to sample the trajectory$"):
        batch.samples(fourbar, tr)
    with pytest.raises(InputError, match=r"^times: expected a non-empty 1-D array"):
        batch.samples(fourbar, tr, [])
    with pytest.raises(InputError, match=r"^t: expected a non-empty 1-D array"):
        batch.samples(fourbar, batch.TaskSamples([], np.zeros((0, 1)), np.zeros((0, 1)), np.zeros((0, 1))))
    bad = batch.TaskSamples([0.0, 0.5], [[1.9], [2.0]], [[0.0, 1.0], [0.0, 1.0]], [[0.0], [0.0]])
    with pytest.raises(InputError, match=r"^task samples xd: expected shape \(2, 1\) for \['phi'\], got \(2, 2\)$"):
        batch.samples(fourbar, bad)
    bad = batch.TaskSamples([0.0, 0.5, 0.75], [[1.9], [2.0], [2.0]], [[0.0], [0.0], [0.0]], [[0.0], [np.nan], [np.inf]])
    with pytest.raises(InputError, match=r"^task samples xdd: non-finite value at t = 0.5 s \(sample 1\)$"):
        batch.samples(fourbar, bad)


# --- the closed form and its probe ------------------------------------------------------------------

def test_the_closed_form_here_is_the_four_bar(fourbar):
    """The circle intersection closes the loop of Pinocchio's model at the home branch."""
    from parallel_dyn import closure
    rd = fourbar.create_data()
    s = _motion()
    th, thd, thdd, psi = fourbar_closed_form(s.x[:, 0], s.xd[:, 0], s.xdd[:, 0])
    ref = batch.actuated_reference(fourbar, s, method="general")
    for k in range(len(s)):
        q = np.array([th[k], psi[k], s.x[k, 0]])
        np.testing.assert_allclose(closure.residual(fourbar, rd, q), 0, atol=1e-14)
    _close(ref.qa[:, 0], th, 1e-12)
    _close(ref.va[:, 0], thd, 1e-11)
    _close(ref.aa[:, 0], thdd, 1e-10)


def test_closed_form_status_says_why_each_kind_is_or_is_not_used(fourbar):
    assert batch.closed_form_status(fourbar) == {k: "general: no registered closed form" for k in batch.KINDS}
    assert batch.KINDS == ("actuated_reference", "inverse_dynamics", "actuated_dynamics")
    assert batch.closed_form_status(_with(fourbar)) == {k: "closed form" for k in batch.KINDS}
    assert batch.closed_form_status(_with(fourbar, factory=lambda robot: None)) == \
        {k: "general: its closed forms do not describe this model" for k in batch.KINDS}
    class OnlyID:  # a solver object without the other attributes at all
        def __init__(self, robot):
            self.inverse_dynamics = FourbarForms(robot).inverse_dynamics
    assert batch.closed_form_status(_with(fourbar, factory=OnlyID)) == {
        "actuated_reference": "general: no closed-form actuated_reference", "inverse_dynamics": "closed form",
        "actuated_dynamics": "general: no closed-form actuated_dynamics"}
    st = batch.closed_form_status(_with(fourbar, methods=("inverse_dynamics",)))
    assert st == {"actuated_reference": "general: no closed-form actuated_reference", "inverse_dynamics": "closed form",
                  "actuated_dynamics": "general: no closed-form actuated_dynamics"}
    differs = "general: its closed form differs from the general solver on this model"
    for kw in (dict(tau_error=2e-7), dict(drop_velocity=True), dict(shape=(1, 2))):
        st = batch.closed_form_status(_with(fourbar, **kw))
        assert st["inverse_dynamics"] == st["actuated_dynamics" if "shape" not in kw else "inverse_dynamics"] == differs
    st = batch.closed_form_status(_with(fourbar, tau_error=5e-8))  # within PROBE_RTOL = 1e-7
    assert st == {k: "closed form" for k in batch.KINDS}
    # relative to max(1, |value|): the probe's crank angle (0.3 rad) and acceleration (-0.5) against 1e-7
    for kw in (dict(qa_offset=1.5e-7), dict(aa_offset=-1.5e-7)):
        assert batch.closed_form_status(_with(fourbar, **kw))["actuated_reference"] == differs
    for kw in (dict(qa_offset=0.8e-7), dict(aa_offset=-0.8e-7)):
        assert batch.closed_form_status(_with(fourbar, **kw))["actuated_reference"] == "closed form"
    st = batch.closed_form_status(_with(fourbar, lam_error=2e-7))  # the closure forces are compared too
    assert st["inverse_dynamics"] == differs and st["actuated_dynamics"] == "closed form"
    assert batch.PROBE_RTOL == 1e-7
    st = batch.closed_form_status(_with(fourbar, fail=True))
    assert st["actuated_reference"] == "general: the probe failed (the probe cannot be reached)"
    assert st["inverse_dynamics"] == "general: the probe failed (the probe cannot be reached)"


def test_the_probe_runs_once_per_robot_at_a_generic_home_motion(fourbar):
    made = []

    def factory(robot):
        made.append(FourbarForms(robot))
        return made[-1]
    r = _with(fourbar, factory=factory)
    batch.closed_form_status(r)
    batch.closed_form_status(r)
    batch.actuated_reference(r, _motion())
    assert len(made) == 3 and [m.calls for m in made] == [[("actuated_reference", 1), ("actuated_reference", 6)],
                                                          [("actuated_reference", 1)], [("actuated_dynamics", 1)]]
    assert set(r.derived["closed_form_status"]) == set(batch.KINDS)
    assert batch._probe_state.__doc__.startswith("(x, xd, xdd, qa, va, aa, q, v, a) at the home configuration")
    rd, x, xd, xdd, va, aa, q, v, a = batch._probe_state(fourbar)
    np.testing.assert_allclose(q, fourbar.q_home, atol=1e-12)  # home closes: it is the probe's configuration
    assert va[0] != 0 and aa[0] != 0 and xd[0] != 0 and xdd[0] != 0
    np.testing.assert_allclose(x, [q[2]], atol=0)
    np.testing.assert_allclose([xd[0], xdd[0]], [v[2], a[2]], atol=1e-12)  # the rocker's angle is the task
    np.testing.assert_allclose([v[0], a[0]], [va[0], aa[0]], atol=0)


def test_the_probe_states_task_acceleration_is_the_motions():
    """A planar arm's tool point (its task drift is not zero): the probe's xdd is the second derivative of
    the task pose along q(t) = q + v t + a t^2 / 2 (central differences)."""
    from parallel_dyn.robot import pin, robot_from_text
    tr = "".join(f'<transmission name="t{j}"><type>transmission_interface/SimpleTransmission</type><joint name="{j}">'
                 '<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint><actuator '
                 f'name="m{j}"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>' for j in ("j1", "j2"))
    r = robot_from_text(arm_urdf('<link name="tip"/><joint name="tool" type="fixed"><parent link="b"/><child link="tip"/>'
                                 f'<origin xyz="0.25 0 0.05"/></joint><task coordinates="x z" link="tip"/>{tr}'), "arm")
    rd, x, xd, xdd, va, aa, q, v, a = batch._probe_state(r)
    h = 1e-4
    X = [K.task_pose(r, rd, pin.integrate(r.model, q, v * t + a * t ** 2 / 2)) for t in (-h, 0.0, h)]
    np.testing.assert_allclose(x, X[1], atol=0)
    np.testing.assert_allclose(xd, (X[2] - X[0]) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(xdd, (X[2] - 2 * X[1] + X[0]) / h ** 2, rtol=1e-5, atol=1e-6)
    assert np.abs(xdd - K.task_jacobian(r, rd, q) @ a).max() > 1e-3  # the drift counts


def test_the_probe_tells_each_actuators_velocity_and_acceleration_terms():
    """On the Delta (three actuators) a closed form that drops one actuator's velocity or acceleration is
    refused: the probe's motion moves every actuator."""
    r = pd.load("delta")
    rd, x, xd, xdd, va, aa, q, v, a = batch._probe_state(r)
    assert np.all(va != 0) and np.all(aa != 0) and len(set(np.abs(va))) == 3 and len(set(np.abs(aa))) == 3
    assert not np.allclose(np.abs(va), np.abs(aa) / np.abs(aa).max() * np.abs(va).max())
    from parallel_dyn import closure
    np.testing.assert_allclose(closure.residual(r, rd, q), 0, atol=1e-12)
    np.testing.assert_allclose(q, closure.solve_closure(r, r.create_data(), r.q_home), atol=1e-12)
    np.testing.assert_allclose(x, K.task_pose(r, rd, q), atol=1e-15)
    np.testing.assert_allclose(v[r.idx_va], va, atol=0)
    np.testing.assert_allclose(xd, K.task_jacobian(r, rd, q) @ v, atol=1e-14)
    np.testing.assert_allclose(xdd, K.task_jacobian(r, rd, q) @ a + K.task_drift(r, rd, q, v), atol=1e-12)


# --- the API: closed form against general, errors, chunks --------------------------------------------

def test_actuated_reference_and_inverse_dynamics_closed_form_equal_general(fourbar):
    r = _with(fourbar)
    s = _motion()
    fast, slow = batch.actuated_reference(r, s), batch.actuated_reference(r, s, method="general")
    for k, tol in (("qa", 1e-12), ("va", 1e-11), ("aa", 1e-10), ("q", 1e-12), ("x", 0), ("xd", 0), ("xdd", 0)):
        _close(getattr(fast, k), getattr(slow, k), tol)
    np.testing.assert_array_equal(fast.t, s.t)
    assert type(fast) is type(slow) is pd.trajectories.ActuatedReference
    fast, slow = batch.inverse_dynamics(r, s), batch.inverse_dynamics(r, s, method="general")
    assert (fast.method, slow.method) == ("closed form", "general")
    for res in (fast, slow):
        for k in ("t", "x", "xd", "xdd"):
            np.testing.assert_array_equal(getattr(res, k), getattr(s, k))
    for k, tol in (("qa", 1e-12), ("va", 1e-11), ("aa", 1e-10), ("q", 1e-12), ("tau_a", 1e-9), ("lam", 1e-9)):
        _close(getattr(fast, k), getattr(slow, k), tol)
    np.testing.assert_array_equal(slow.t, s.t)
    np.testing.assert_array_equal(slow.xdd, s.xdd)
    assert np.abs(slow.tau_a).max() > 0.1 and np.abs(slow.lam).max() > 0.1
    # the general path: dynamics.inverse_dynamics_task at every sample
    rd = fourbar.create_data()
    for k in range(len(s)):
        res = D.inverse_dynamics_task(fourbar, rd, s.x[k], s.xd[k], s.xdd[k], q_guess=slow.q[k])
        _close(slow.tau_a[k], res.tau_a, 1e-9)
        _close(slow.lam[k], res.lam, 1e-9)
        _close(slow.q[k], res.q, 1e-12)
    forces = slow.closure_forces(fourbar)
    assert list(forces) == ["loop"] and forces["loop"].shape == (len(s), 3)
    np.testing.assert_array_equal(forces["loop"], slow.lam[:, 0:3])
    # a closed form without configurations: q None
    fast = batch.actuated_reference(_with(fourbar, with_q=False), s)
    assert fast.q is None
    _close(fast.va, slow.va, 1e-11)
    with pytest.raises(InputError, match=r"^method must be 'auto' or 'general', got 'fast'$"):
        batch.inverse_dynamics(r, s, method="fast")
    with pytest.raises(InputError, match=r"^method must be 'auto' or 'general', got 'fast'$"):
        batch.actuated_reference(r, s, method="fast")


def test_a_given_data_and_guess_are_used(fourbar):
    """The general path warm-starts from q_guess: the mirrored assembly branch gives the mirrored crank."""
    s = _motion(n=3)
    th, _, _, psi = fourbar_closed_form(s.x[0, 0], 0, 0, branch=1.0)
    other = np.array([th, psi, s.x[0, 0]])
    home = batch.inverse_dynamics(fourbar, s)
    for fn in (batch.inverse_dynamics, batch.actuated_reference):
        ref = fn(fourbar, s, q_guess=other)
        _close(ref.qa[:, 0], fourbar_closed_form(s.x[:, 0], 0, 0, branch=1.0)[0], 1e-12)
        assert np.abs(ref.qa - home.qa).min() > 0.1
        rd = fourbar.create_data()
        rd.q_warm = ref.q[0].copy()
        again = fn(fourbar, s, rd=rd)  # no guess: rd's warm start
        _close(again.qa, ref.qa, 1e-12)


def _raises_the_general_error(r, s, fns, start):
    """fns[0] with method="general" raises an UnreachablePoseError starting with `start`; each of `fns` with
    its default method raises that same error."""
    with pytest.raises(UnreachablePoseError) as general:
        fns[0](r, s, method="general")
    assert str(general.value).startswith(start)
    for fn in fns:
        with pytest.raises(UnreachablePoseError) as info:
            fn(r, s)
        assert str(info.value) == str(general.value)


def test_errors_are_the_general_paths_at_their_instant(fourbar):
    """A sample out of the rocker's reach: the closed form's error points at it; the general solver's
    own error at that sample is raised, its instant prepended."""
    r = _with(fourbar)
    s = _motion(n=5)
    s.x[3, 0] = 2.6
    _raises_the_general_error(r, s, (batch.inverse_dynamics, batch.actuated_reference),
                              "at t = 0.15 s: fourbar: pose [2.6] not reachable")
    # the closed form fails where the general solver does not: its own error with the instant
    s = _motion(n=4)
    forms = _with(fourbar, factory=lambda robot: Refuses(robot, at=2))
    for fn in (batch.inverse_dynamics, batch.actuated_reference):
        with pytest.raises(UnreachablePoseError, match=r"^at t = 0.1 s: fourbar: refused sample 2$") as info:
            fn(forms, s)
        assert isinstance(info.value.__cause__, UnreachablePoseError)
    # the general solver fails at an earlier sample (1) than the closed form (3): only the samples 2 and 3 are
    # rerun, so the closed form's error is raised
    early = _motion(n=5)
    early.x[1, 0] = 2.6
    forms3 = _with(fourbar, factory=lambda robot: Refuses(robot, at=3))
    for fn in (batch.inverse_dynamics, batch.actuated_reference):
        with pytest.raises(UnreachablePoseError, match=r"^at t = 0.15 s: fourbar: refused sample 3$"):
            fn(forms3, early)
    forms = _with(fourbar, factory=lambda robot: Refuses(robot, at=None))  # no index: the general path is rerun
    for fn in (batch.inverse_dynamics, batch.actuated_reference):
        with pytest.raises(UnreachablePoseError, match=r"^refused sample None$"):
            fn(forms, s)


class Refuses(FourbarForms):
    """Raises at sample `at` (its index given, or none) where the general solver answers."""

    def __init__(self, robot, at):
        super().__init__(robot)
        self.at = at

    def _check(self, n):
        if n > 1:  # not at the probe
            e = UnreachablePoseError(f"refused sample {self.at}")
            if self.at is not None:
                e.index = self.at
            raise e

    def actuated_reference(self, X, Xd, Xdd):
        self._check(len(X))
        return super().actuated_reference(X, Xd, Xdd)

    def inverse_dynamics(self, X, Xd, Xdd):
        self._check(len(X))
        return super().inverse_dynamics(X, Xd, Xdd)

    def actuated_dynamics(self, qa, va, aa, x_guess):
        self._check(len(qa))
        return super().actuated_dynamics(qa, va, aa, x_guess)


def test_the_general_path_reruns_the_failing_sample_from_the_one_before(fourbar):
    assert batch._from_previous(None) == slice(None)
    assert batch._from_previous(0) == slice(0, 1)
    assert batch._from_previous(3) == slice(2, 4)


def test_joint_limits_are_checked_on_closed_form_results(fourbar):
    """A four-bar whose crank is limited to -0.45 rad below (or -0.5 above, or its rocker to 2.0 above): a closed form
    that gives a crank (or a rocker, read as the task coordinate) beyond is refused at the first such
    sample, with the general solver's words."""
    s = _motion(n=6)
    th = fourbar_closed_form(s.x[:, 0], 0, 0)[0]  # -0.03 ... -0.8 along it
    ks = []
    for joint, side, bound, beyond in ((0, "lower", -0.45, th < -0.45), (0, "upper", -0.5, th > -0.5),
                                       (2, "upper", 2.0, s.x[:, 0] > 2.0)):
        k = int(np.flatnonzero(beyond)[0])
        ks.append(k)
        for with_q in (True, False):
            r = _with(fourbar, with_q=with_q)
            getattr(r.model, f"{side}PositionLimit")[joint] = bound
            with pytest.raises(UnreachablePoseError) as general:
                batch.actuated_reference(r, s, method="general")
            assert str(general.value).startswith(f"at t = {s.t[k]:.6g} s: fourbar: pose {np.round(s.x[k], 6).tolist()} needs "
                                                 "joint(s) beyond their limits")
            with pytest.raises(UnreachablePoseError) as info:
                batch.actuated_reference(r, s)
            assert str(info.value) == str(general.value)
            with pytest.raises(UnreachablePoseError) as info:
                batch.inverse_dynamics(r, s)
            assert str(info.value) == str(general.value)
    assert ks == [2, 0, 4]
    # a task coordinate scaled (x = 2 phi): the rocker's value read from x is x / 2
    scaled = pd.robot.robot_from_text(fourbar.urdf_text.replace('name="phi" scale="1"', 'name="phi" scale="2"'),
                                      "fourbar")
    s2 = batch.TaskSamples(s.t, 2 * s.x, 2 * s.xd, 2 * s.xdd)
    r = _with(scaled, with_q=False, scale=2.0)
    ok = batch.actuated_reference(r, s2)
    _close(ok.qa[:, 0], th, 1e-12)
    r.model.upperPositionLimit[2] = 2.0
    with pytest.raises(UnreachablePoseError) as general:
        batch.actuated_reference(r, s2, method="general")
    assert str(general.value).startswith(f"at t = {s.t[4]:.6g} s: fourbar: pose {np.round(s2.x[4], 6).tolist()} needs")
    with pytest.raises(UnreachablePoseError) as info:
        batch.actuated_reference(r, s2)
    assert str(info.value) == str(general.value)
    ok = batch.actuated_reference(_with(fourbar), s)
    _close(ok.qa[:, 0], th, 1e-12)
    np.testing.assert_array_equal(batch._one_dof_q(fourbar), [0, 1, 2])
    # the coupler (passive, psi 1.25 ... 2.01 along it) limited to [1.2, 2.05]: answered, each joint against
    # its own limits (the crank's values are negative, the rocker's up to 2.1); to 1.5 above: refused from
    # sample 2 when the closed form gives configurations
    for with_q in (True, False):
        r = _with(fourbar, with_q=with_q)
        r.model.lowerPositionLimit[1], r.model.upperPositionLimit[1] = 1.2, 2.05
        for fn in (batch.actuated_reference, batch.inverse_dynamics):
            _close(fn(r, s).qa[:, 0], th, 1e-12)
    r = _with(fourbar)
    r.model.upperPositionLimit[1] = 1.5
    _raises_the_general_error(r, s, (batch.actuated_reference, batch.inverse_dynamics),
                              "at t = 0.1 s: fourbar: pose [1.92] needs joint(s) beyond their limits")
    # the crank limited to [0.5, 3]: the closed form's (home) branch is beyond, the general solver warm-started
    # on the mirrored branch is not: the closed form's refusal, in batch's words
    th_m, _, _, psi_m = fourbar_closed_form(s.x[0, 0], 0, 0, branch=1.0)
    for with_q in (True, False):
        r = _with(fourbar, with_q=with_q)
        r.model.lowerPositionLimit[0], r.model.upperPositionLimit[0] = 0.5, 3.0
        for fn in (batch.actuated_reference, batch.inverse_dynamics):
            with pytest.raises(UnreachablePoseError, match=r"^at t = 0 s: fourbar: pose \[1.8\] needs joint\(s\) beyond "
                                                           r"their limits$"):
                fn(r, s, q_guess=[th_m, psi_m, s.x[0, 0]])


def test_limits_at_their_bound_are_kept():
    m = pd.load("fourbar").model
    robot = type("R", (), {"model": m, "name": "x"})()
    s = batch.TaskSamples(np.array([0.0, 1.0]), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((2, 1)))
    hit = []
    Q = np.array([[m.upperPositionLimit[0] + 1e-12], [m.lowerPositionLimit[0] - 1e-12]])
    batch._check_limits(robot, s, Q, np.array([0]), hit.append)  # within 1e-12: accepted
    assert hit == []
    for Q, k in ((np.array([[0.0], [m.upperPositionLimit[0] + 3e-12]]), 1),
                 (np.array([[m.lowerPositionLimit[0] - 3e-12], [0.0]]), 0)):
        with pytest.raises(UnreachablePoseError, match=rf"^at t = {s.t[k]:g} s: x: pose \[0.0\] needs joint\(s\) beyond "
                                                       r"their limits$"):
            batch._check_limits(robot, s, Q, np.array([0]), hit.append)
        assert hit[-1] == k


def test_chunks_give_the_same_samples_and_the_global_index(fourbar, monkeypatch):
    r = _with(fourbar)
    s = _motion(n=5)
    whole = batch.inverse_dynamics(r, s)
    ref = batch.actuated_reference(_with(fourbar, with_q=False), s)
    monkeypatch.setattr(batch, "CHUNK", 2)
    parts = batch.inverse_dynamics(r, s)
    for k in ("qa", "va", "aa", "tau_a", "lam", "q"):
        np.testing.assert_array_equal(getattr(parts, k), getattr(whole, k))
    no_q = batch.actuated_reference(_with(fourbar, with_q=False), s)
    assert no_q.q is None
    np.testing.assert_array_equal(no_q.aa, ref.aa)
    tau = batch.feedforward(nominal.ClosedChainModel(r), whole)
    np.testing.assert_allclose(tau, whole.tau_a, rtol=1e-9)
    s.x[3, 0] = 2.6  # in the second chunk, at its index 1
    errs = []

    def raising(*arrays):
        try:
            return FourbarForms.actuated_reference(FourbarForms(fourbar), *arrays)
        except UnreachablePoseError as e:
            errs.append(e.index)
            raise
    with pytest.raises(UnreachablePoseError) as info:
        batch._chunked(raising, s.x, s.xd, s.xdd)
    assert errs == [1] and info.value.index == 3
    with pytest.raises(ValueError) as info:  # an error without an index keeps none
        batch._chunked(lambda *a: (_ for _ in ()).throw(UnreachablePoseError("no index")), s.x)
    assert getattr(info.value, "index", None) is None
    two = batch._chunked(lambda x, y: (x * 2, None, y), np.arange(4.0), np.arange(4.0) + 1)  # two chunks of 2
    np.testing.assert_array_equal(two[0], [0.0, 2.0, 4.0, 6.0])
    assert two[1] is None
    np.testing.assert_array_equal(two[2], [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(batch._chunked(lambda x: x + 1, np.arange(4.0)), [1.0, 2.0, 3.0, 4.0])
    one = batch._chunked(lambda x: x * 2, np.arange(2.0))
    np.testing.assert_array_equal(one, [0.0, 2.0])
    many = batch._chunked(lambda x: x * 2, np.arange(5.0))
    np.testing.assert_array_equal(many, [0.0, 2.0, 4.0, 6.0, 8.0])


def test_feedforward_closed_form_equals_the_nominal_models(fourbar):
    r = _with(fourbar)
    s = _motion()
    ref = batch.actuated_reference(r, s)
    model = nominal.ClosedChainModel(r)
    slow = nominal.feedforward(model, ref)
    fast = batch.feedforward(model, ref)
    _close(fast, slow, 1e-9)
    np.testing.assert_allclose(batch.feedforward(model, ref, method="general"), slow, rtol=1e-12)
    assert np.abs(slow).max() > 0.1
    # without poses x, or a model without a robot: the nominal model's own loop
    from types import SimpleNamespace
    bare = SimpleNamespace(qa=ref.qa, va=ref.va, aa=ref.aa)
    np.testing.assert_allclose(batch.feedforward(model, bare), slow, rtol=1e-12)
    calls = []

    class Plain:
        def dynamics(self, qa, va):
            calls.append(1)
            return model.dynamics(qa, va)
    np.testing.assert_allclose(batch.feedforward(Plain(), ref), slow, rtol=1e-12)
    assert len(calls) == len(s)
    with pytest.raises(InputError, match=r"^method must be 'auto' or 'general', got 'fast'$"):
        batch.feedforward(model, ref, method="fast")
    # an error: with its index and instants, the instant and the robot's name; else the nominal model's
    forms = _with(fourbar, factory=lambda robot: Refuses(robot, at=2))
    model = nominal.ClosedChainModel(forms)
    with pytest.raises(UnreachablePoseError, match=r"^at t = 0.1 s: fourbar: refused sample 2$"):
        batch.feedforward(model, ref)
    no_t = SimpleNamespace(qa=ref.qa, va=ref.va, aa=ref.aa, x=ref.x)
    np.testing.assert_allclose(batch.feedforward(model, no_t), slow, rtol=1e-12)  # the nominal loop answers
    model = nominal.ClosedChainModel(_with(fourbar, factory=lambda robot: Refuses(robot, at=None)))
    np.testing.assert_allclose(batch.feedforward(model, ref), slow, rtol=1e-12)


def test_actuated_maps_closed_form_equal_general_and_the_closed_forms_derivative(fourbar):
    """J = dphi/dtheta (the inverse of the closed form's dtheta/dphi), Jd va such that xdd = J aa + Jd va."""
    r = _with(fourbar)
    s = _motion()
    fast, slow = batch.actuated_maps(r, s), batch.actuated_maps(r, s, method="general")
    assert (fast.method, slow.method) == ("closed form", "general")
    th, thd, thdd, _ = fourbar_closed_form(s.x[:, 0], s.xd[:, 0], s.xdd[:, 0])
    dth = fourbar_closed_form(s.x[:, 0], 1.0, 0.0)[1]  # dtheta/dphi
    for m in (fast, slow):
        _close(m.J[:, 0, 0], 1 / dth, 1e-10)
        _close(m.J_inv[:, 0, 0], dth, 1e-10)
        _close(m.J[:, 0, 0] * thdd + m.Jd_va[:, 0], s.xdd[:, 0], 1e-9)
        _close(m.qa[:, 0], th, 1e-12)
        _close(m.va[:, 0], thd, 1e-11)
        np.testing.assert_array_equal(m.t, s.t)
        np.testing.assert_array_equal(m.x, s.x)
        np.testing.assert_array_equal(m.xd, s.xd)
        assert m.J.shape == (len(s), 1, 1) and m.J_inv.shape == (len(s), 1, 1) and m.Jd_va.shape == (len(s), 1)
    assert np.abs(slow.Jd_va).max() > 0.1
    _close(batch.actuated_maps(_with(fourbar, with_q=False), s, method="general").J, slow.J, 0)  # general: its own q
    tr = pd.trajectory("fourbar", "sine")  # a trajectory and instants
    m = batch.actuated_maps(fourbar, tr, [0.1, 0.3])
    _close(m.J, batch.actuated_maps(fourbar, batch.samples(fourbar, tr, [0.1, 0.3])).J, 0)
    # the general path warm-starts from q_guess, else from rd: the mirrored branch
    th_m, _, _, psi_m = fourbar_closed_form(s.x[0, 0], 0, 0, branch=1.0)
    rd = fourbar.create_data()
    rd.q_warm = np.array([th_m, psi_m, s.x[0, 0]])
    for m in (batch.actuated_maps(fourbar, s, q_guess=rd.q_warm.copy()), batch.actuated_maps(fourbar, s, rd=rd)):
        _close(m.qa[:, 0], fourbar_closed_form(s.x[:, 0], 0, 0, branch=1.0)[0], 1e-12)
    s.x[2, 0] = 2.6
    with pytest.raises(UnreachablePoseError, match=r"^at t = 0.1 s: fourbar: pose \[2.6\] not reachable"):
        batch.actuated_maps(r, s)
