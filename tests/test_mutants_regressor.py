"""parallel_dyn.regressor against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: the dynamic parameters written from the URDF's inertial numbers (parallel-axis
theorem), the inverse dynamics of a robot whose inertias are replaced by another parameter vector (so
every column of Y_a is checked against the parameter it multiplies), the actuated model (M, c, g of
`dynamics.actuated_model`) for the Slotine-Li regressor's polarisation, the closure for the random
states, and synthetic observation matrices with known dependent columns for the identifiable basis.
Robots: the four-bar, a serial arm with a tool, the Delta. Equivalent mutants: tools/equivalent_mutants.md."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure, dynamics as D, kinematics as K, regressor as R
from parallel_dyn.errors import ClosureError, InputError
from parallel_dyn.robot import robot_from_text

COM, MASS, IC = np.array([0.1, -0.05, 0.2]), 1.5, np.array([[0.02, 0.001, 0.002], [0.001, 0.03, 0.003],
                                                            [0.002, 0.003, 0.04]])


def _arm():
    lim = '<limit effort="1" velocity="1" lower="-3" upper="3"/>'
    i = IC
    heavy = (f'<inertial><origin xyz="{" ".join(map(str, COM))}"/><mass value="{MASS}"/>'
             f'<inertia ixx="{i[0, 0]}" ixy="{i[0, 1]}" ixz="{i[0, 2]}" iyy="{i[1, 1]}" iyz="{i[1, 2]}" izz="{i[2, 2]}"/>'
             '</inertial>')
    light = '<inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
    return ('<robot name="arm"><link name="base"/>'
            f'<link name="upper">{light}</link><link name="fore">{heavy}</link><link name="tool"/>'
            f'<joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>{lim}</joint>'
            f'<joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.3 0 0"/>'
            f'<axis xyz="0 1 0"/>{lim}</joint>'
            '<joint name="fix" type="fixed"><parent link="fore"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>'
            '</robot>')


@pytest.fixture(scope="module")
def robots():
    return {"fourbar": pd.load("fourbar"), "delta": pd.load("delta"), "arm": robot_from_text(_arm(), "arm")}


def _state(r, seed=0, spread=0.05):
    """A closure-consistent (q, v, a) near home."""
    rng = np.random.default_rng(seed)
    rd = r.create_data()
    q = K.complete_configuration(r, rd, r.q_home[r.idx_qa] + spread * rng.uniform(-1, 1, r.n_act), r.q_home)
    G = K.velocity_map(r, rd, q)
    v = G @ rng.normal(size=r.n_act)
    return q, v, K.complete_acceleration(r, rd, q, v, rng.normal(size=r.n_act), G)


# --- parameters ----------------------------------------------------------------------------------------------

def test_body_names_and_the_parameters_from_the_urdf(robots):
    r = robots["arm"]
    assert R.body_names(r) == ["upper", "fore"]  # fore carries the tool's BODY frame too: its first
    p, names = R.parameter_vector(r)
    assert names == [f"{b}.{s}" for b in ("upper", "fore") for s in R.PARAM_SUFFIXES]
    # fore: m, m c, and the inertia about the joint's origin (parallel axes) in Pinocchio's order
    I0 = IC + MASS * (COM @ COM * np.eye(3) - np.outer(COM, COM))
    want = np.concatenate([[MASS], MASS * COM, [I0[0, 0], I0[0, 1], I0[1, 1], I0[0, 2], I0[1, 2], I0[2, 2]]])
    np.testing.assert_allclose(p[10:], want, rtol=1e-14, atol=1e-16)
    assert p[0] == 0.5
    m = pin.Model()  # a joint without a BODY frame is named after itself
    m.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "bare")
    assert R.body_names(SimpleNamespace(model=m)) == ["bare"]


# --- regressors --------------------------------------------------------------------------------------------

def _with_parameters(r, p):
    """A copy of r whose bodies have the dynamic parameters p."""
    import copy
    r2 = copy.copy(r)
    r2.model = pin.Model(r.model)
    for j in range(1, r.model.njoints):
        r2.model.inertias[j] = pin.Inertia.FromDynamicParameters(p[10 * (j - 1):10 * j])
    return r2


def test_each_column_multiplies_its_parameter(robots):
    """Y_a p' is the inverse dynamics of the robot with parameters p' (p' a random change of p)."""
    rng = np.random.default_rng(1)
    for name in ("fourbar", "delta", "arm"):
        r = robots[name]
        rd = r.create_data()
        p = R.parameter_vector(r)[0]
        p2 = p * (1 + 0.3 * rng.uniform(-1, 1, p.size)) + 0.01 * rng.uniform(0, 1, p.size) * (p == 0)
        r2 = _with_parameters(r, p2)
        q, v, a = _state(r) if r.nc else (np.array([0.3, -0.2]), np.array([0.5, 1.0]), np.array([-1.0, 2.0]))
        Y = R.actuated_regressor(r, rd, q, v, a)
        assert Y.shape == (r.n_act, p.size)
        np.testing.assert_allclose(Y @ p, D.inverse_dynamics(r, rd, q, v, a).tau_a, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(Y @ p2, D.inverse_dynamics(r2, r2.create_data(), q, v, a).tau_a, rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(R.actuated_regressor(r, rd, list(q), list(v), list(a), G=K.velocity_map(r, rd, q)),
                                   Y, rtol=1e-15, atol=1e-15)


def test_the_slotine_li_regressor_is_the_polarised_coriolis_term(robots):
    """Y_SL(v, w, a) p = M a + g + [c(v + w) - c(v - w)] / 4 (c of the actuated model), symmetric in v, w."""
    r = robots["delta"]
    rd = r.create_data()
    p = R.parameter_vector(r)[0]
    q, v, a = _state(r, 2)
    G = K.velocity_map(r, rd, q)
    rng = np.random.default_rng(3)
    va, w, ar = v[r.idx_va], rng.normal(size=3), rng.normal(size=3)
    c = lambda u: D.actuated_model(r, rd, q, va=u).c  # noqa: E731
    am = D.actuated_model(r, rd, q, va=np.zeros(3))
    want = am.M @ ar + am.g + (c(va + w) - c(va - w)) / 4
    Y = R.actuated_regressor_sl(r, rd, q, va, w, ar)
    np.testing.assert_allclose(Y @ p, want, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(R.actuated_regressor_sl(r, rd, q, w, va, ar) @ p, want, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(R.actuated_regressor_sl(r, rd, q, va, np.zeros(3), ar) @ p, am.M @ ar + am.g,
                               rtol=1e-9, atol=1e-12)
    # full joint vectors: their actuated parts; with v_r = v and a_r = a, the inverse dynamics
    full = lambda x: G @ x  # noqa: E731
    np.testing.assert_allclose(R.actuated_regressor_sl(r, rd, q, full(va), full(w), full(ar), G=G), Y, rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(R.actuated_regressor_sl(r, rd, q, v, v, a) @ p, D.inverse_dynamics(r, rd, q, v, a).tau_a,
                               rtol=1e-9, atol=1e-12)
    with pytest.raises(InputError, match=r"^v_ref: expected a vector of length 21, got shape \(2,\)$"):
        R.actuated_regressor_sl(r, rd, q, va, [1.0, 2.0], ar)


def test_the_inputs_are_named(robots):
    r = robots["delta"]
    rd = r.create_data()
    q, v, a = _state(r)
    va = v[r.idx_va]
    bad = [0.0, 1.0]
    for call, name in ((lambda: R.actuated_regressor(r, rd, bad, v, a), "q: expected a vector of length 22"),
                       (lambda: R.actuated_regressor(r, rd, q, bad, a), "v: expected a vector of length 21"),
                       (lambda: R.actuated_regressor(r, rd, q, v, bad), "a: expected a vector of length 21"),
                       (lambda: R.actuated_regressor_sl(r, rd, bad, va, va, va), "q: expected a vector of length 22"),
                       (lambda: R.actuated_regressor_sl(r, rd, q, bad, va, va), "v: expected a vector of length 21"),
                       (lambda: R.actuated_regressor_sl(r, rd, q, va, va, bad), "a_ref: expected a vector of length 21"),
                       (lambda: R.actuated_regressor_sl(r, rd, q, [np.nan, 0, 0], va, va), "v: non-finite value(s) at index [0]")):
        with pytest.raises(InputError) as e:
            call()
        assert str(e.value).startswith(name), name


# --- random states, identifiable parameters ------------------------------------------------------------------

def test_random_states_are_closure_consistent(robots):
    r = robots["delta"]
    rd = r.create_data()
    states = R.random_states(r, rd, 4, spread=0.2, seed=5)
    assert len(states) == 4
    home = r.q_home[r.idx_qa]
    for q, v, a in states:
        res, J = closure.residual_and_jacobian(r, rd, q)
        assert np.abs(res).max() < 1e-10 and np.abs(J @ v).max() < 1e-10
        assert np.abs(J @ a + closure.drift(r, rd, q, v)).max() < 1e-8
        assert np.abs(q[r.idx_qa] - home).max() <= 0.2 and np.abs(q[r.idx_qa] - home).max() > 0.05
    for q, _, _ in R.random_states(r, rd, 6):  # default spread 0.1, seed 0
        assert np.abs(q[r.idx_qa] - home).max() <= 0.1
    np.testing.assert_array_equal(R.random_states(r, rd, 1)[0][0], R.random_states(r, rd, 1, seed=0)[0][0])
    again = R.random_states(r, rd, 4, spread=0.2, seed=5)
    assert all(np.array_equal(x, y) for s, t in zip(states, again) for x, y in zip(s, t))  # seeded
    assert not np.array_equal(R.random_states(r, rd, 1, spread=0.2, seed=6)[0][0], states[0][0])


def test_random_states_of_a_robot_that_cannot_close():
    fb = pd.load("fourbar")
    loop = ('<loop_closure name="loop" type="spherical">\n    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>\n'
            '    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>\n  </loop_closure>')
    r = robot_from_text(fb.urdf_text.replace(loop, '<loop_closure name="loop" type="spherical"><link1 link="coupler" '
                                                   'xyz="0.2 0 0"/><link2 link="rocker" xyz="0.1 0 0"/></loop_closure>'),
                        "short")
    with pytest.raises(ClosureError) as e:
        R.random_states(r, r.create_data(), 1, spread=0.3)
    assert str(e.value) == ("fourbar: could not generate 1 closure-consistent states within +-0.3 of the home "
                            "actuated positions")


def _synthetic(rng, rows=40):
    """W (rows, 6): columns 0, 1, 3 independent, 2 = 2 c0 - c1, 4 = 0, 5 = 0.5 c3 + c0."""
    W = np.zeros((rows, 6))
    W[:, [0, 1, 3]] = rng.normal(size=(rows, 3))
    W[:, 2] = 2 * W[:, 0] - W[:, 1]
    W[:, 5] = 0.5 * W[:, 3] + W[:, 0]
    return W


def test_basis_of_known_dependent_columns():
    rng = np.random.default_rng(7)
    W = _synthetic(rng)
    names = ["a", "b", "c", "d", "e", "f"]
    b = R.basis_of(W, names)
    assert (b.rank, b.n_params, b.n_rows) == (3, 6, 40) and len(b.index) == 3
    assert 4 not in b.index and list(b.index) == sorted(b.index)
    assert b.names == tuple(names[i] for i in b.index)
    np.testing.assert_array_equal(b.B[b.index, np.arange(3)], 1.0)
    assert b.B.sum() == 3.0
    np.testing.assert_allclose(W @ b.B @ b.K, W, atol=1e-12)  # Y = (Y B) K
    np.testing.assert_allclose(b.K @ b.B, np.eye(3), atol=1e-12)
    assert np.all(b.K[:, 4] == 0)  # a dead column is in no combination
    Wn = W / np.where(np.linalg.norm(W, axis=0) > 0, np.linalg.norm(W, axis=0), 1.0)
    np.testing.assert_allclose(b.sigma, np.linalg.svd(Wn, compute_uv=False), rtol=1e-12)
    p = rng.normal(size=6)
    np.testing.assert_allclose(W @ p, (W @ b.B) @ b.reduce(p), rtol=1e-10, atol=1e-12)  # tau = (Y B) p_b
    with pytest.raises(InputError, match=r"^parameter vector p: expected a vector of length 6, got shape \(5,\)$"):
        b.reduce(np.ones(5))
    # a column dependent to 1e-9 counts as independent at tol 1e-12, as dependent at the default 1e-8
    W2 = W.copy()
    W2[:, 4] = W[:, 0] + 1e-9 * rng.normal(size=40)
    assert R.basis_of(W2, names).rank == 3 and R.basis_of(W2, names, tol=1e-12).rank == 4
    zero = R.basis_of(np.zeros((10, 3)), ["x", "y", "z"])
    assert zero.rank == 0 and zero.B.shape == (3, 0) and zero.K.shape == (0, 3)
    assert R.basis_of(np.zeros((0, 3)), ["x", "y", "z"]).rank == 0  # no observation yet
    assert R.basis_of(np.ones((4, 1)), ["x"]).rank == 1
    np.testing.assert_array_equal(b.K[:, b.index], np.eye(3))  # p_b = p[index] + beta p_dep, exactly


def test_basis_of_is_blind_to_the_units_and_relative_to_the_strongest_column():
    rng = np.random.default_rng(8)
    W = _synthetic(rng)
    names = list("abcdef")
    b = R.basis_of(W, names)
    for s in (np.array([1e-3, 5.0, 0.2, 1e3, 1.0, 0.01]), np.array([0.5, 0.9, 0.1, 0.3, 1.0, 0.7])):
        bs = R.basis_of(W * s, names)  # columns in other units: the same conditioning
        assert bs.rank == b.rank
        np.testing.assert_allclose(bs.sigma[:3], b.sigma[:3], rtol=1e-12)
        np.testing.assert_allclose(W * s, W * s @ bs.B @ bs.K, atol=1e-9 * np.abs(W * s).max())
    # |R_kk| against |R_00|, not against the next one: a column 1e-10 off another stays dependent even
    # when a third is 1e-6 off the first
    W = np.zeros((30, 3))
    W[:, 0] = rng.normal(size=30)
    W[:, 1] = W[:, 0] + 1e-6 * rng.normal(size=30)
    W[:, 2] = W[:, 0] + 1e-10 * rng.normal(size=30)
    assert R.basis_of(W, list("abc")).rank == 2


def test_combination_reads_like_its_formula():
    K = np.array([[1.0, 0.25, 0.0, -1.0, 1.0 + 1e-12, 3e-10]])
    b = R.IdentifiableBasis(np.zeros((6, 1)), K, np.array([0]), ("a",), 1, 6, 1, np.ones(6))
    assert b.combination(0, ["a", "b", "c", "d", "e", "f"]) == "a + 0.25 b + -1 d + e"
    assert b.combination(0, ["a", "b", "c", "d", "e", "f"], tol=1e-9 / 4) == "a + 0.25 b + -1 d + e + 3e-10 f"
    # within tol of 1: the name alone; at most tol: left out (exact binary numbers at the boundary)
    b = R.IdentifiableBasis(np.zeros((4, 1)), np.array([[1.0, 1.25, 0.25, 0.5]]), np.array([0]), ("a",), 1, 4, 1,
                            np.ones(4))
    assert b.combination(0, ["a", "b", "c", "d"], tol=0.25) == "a + b + 0.5 d"


def test_identifiable_basis_of_the_four_bar(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    b = R.identifiable_basis(r, rd, samples=40, seed=1)
    assert b.n_params == 30 and b.n_rows == 40 and 0 < b.rank < 30
    states = R.random_states(r, rd, 40, seed=1)
    for same in (R.identifiable_basis(r, rd, states), R.identifiable_basis(r, rd, np.int64(40), seed=1)):
        assert list(same.index) == list(b.index)  # the same states given explicitly, or counted by a numpy int
        np.testing.assert_array_equal(same.sigma, b.sigma)
    default = R.identifiable_basis(r, rd)  # 60 states, seed 0, spread 0.1
    assert default.n_rows == 60
    np.testing.assert_array_equal(default.sigma, R.identifiable_basis(r, rd, R.random_states(r, rd, 60, 0.1, 0)).sigma)
    assert R.identifiable_basis(r, rd, 30).n_rows == 30  # exactly n_p rows are enough
    assert R.identifiable_basis(r, rd, 40, seed=1, tol=0.3).rank < b.rank
    W = np.vstack([R.actuated_regressor(r, rd, *s) for s in R.random_states(r, rd, 35, seed=8)])
    np.testing.assert_allclose(W @ b.B @ b.K, W, atol=1e-9 * np.abs(W).max())  # on other states too
    for samples, got in ((5, 5), ([], 0)):
        with pytest.raises(InputError) as e:
            R.identifiable_basis(r, rd, samples)
        assert str(e.value) == (f"fourbar: identifiable_basis needs at least 30 stacked regressor rows (30 states for "
                                f"1 actuators), got {got}")
    with pytest.raises(InputError, match=r"needs at least 160 stacked regressor rows \(54 states for 3 actuators\), got 3"):
        R.identifiable_basis(robots["delta"], robots["delta"].create_data(), 1)


# --- the regressor model ----------------------------------------------------------------------------------

def test_the_regressor_model_is_the_actuated_model(robots):
    r = robots["delta"]
    rd = r.create_data()
    basis = R.identifiable_basis(r, rd, samples=60, seed=2)
    for b in (None, basis):
        model = R.ClosedChainRegressorModel(r, b)
        assert model.n_p == (160 if b is None else basis.rank) and len(model.names) == model.n_p
        p0 = R.parameter_vector(r)[0] if b is None else basis.K @ R.parameter_vector(r)[0]
        np.testing.assert_allclose(model.p0, p0, rtol=1e-15)
        assert model.names == (R.parameter_vector(r)[1] if b is None else list(basis.names))
        for seed in (3, 4, 3):  # back to the first configuration: not the cached one
            q, v, a = _state(r, seed)
            qa, va, aa = q[r.idx_qa], v[r.idx_va], a[r.idx_va]
            am = D.actuated_model(r, rd, q, va=va)
            M, c, g = model.dynamics(qa, va)
            for got, want in ((M, am.M), (c, am.c), (g, am.g)):
                np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-10)
            np.testing.assert_allclose(model.regressor(qa, va, aa) @ model.p0, am.M @ aa + am.c + am.g, rtol=1e-8,
                                       atol=1e-10)
            w = np.array([0.3, -0.1, 0.2])
            np.testing.assert_allclose(model.regressor_sl(qa, va, w, aa) @ model.p0,
                                       (R.actuated_regressor_sl(r, rd, q, va, w, aa) @ R.parameter_vector(r)[0]),
                                       rtol=1e-8, atol=1e-10)
        assert np.array_equal(model.p_full, R.parameter_vector(r)[0])
        # a wrong model: other parameters in p, and p given to dynamics
        wrong = R.ClosedChainRegressorModel(r, b, p=1.3 * R.parameter_vector(r)[0])
        np.testing.assert_allclose(wrong.p0, 1.3 * model.p0, rtol=1e-12)
        np.testing.assert_allclose(model.dynamics(qa, va, p=wrong.p0)[0], 1.3 * M, rtol=1e-8)


def test_the_regressor_models_refusals(robots):
    r = robots["fourbar"]
    for basis, message in (("qr", "basis must be None, 'auto' or an IdentifiableBasis, got 'qr'"),
                           (np.eye(3), "basis must be None, 'auto' or an IdentifiableBasis, got ndarray")):
        with pytest.raises(InputError) as e:
            R.ClosedChainRegressorModel(r, basis)
        assert str(e.value) == "ClosedChainRegressorModel: " + message
    with pytest.raises(InputError, match=r"^full parameter vector p: expected a vector of length 30, got shape \(3,\)$"):
        R.ClosedChainRegressorModel(r, p=np.ones(3))
    other = R.basis_of(np.eye(40, 20), [str(k) for k in range(20)])
    with pytest.raises(InputError) as e:
        R.ClosedChainRegressorModel(r, other)
    assert str(e.value) == "ClosedChainRegressorModel: basis is for 20 parameters, robot has 30"
    auto = R.ClosedChainRegressorModel(r, "auto")
    assert auto.basis.rank == R.identifiable_basis(r, r.create_data()).rank == auto.n_p
    for call, name in ((lambda: auto.regressor(np.zeros(2), [0.0], [0.0]), "qa"),
                       (lambda: auto.regressor([0.3], [0.0, 1.0], [0.0]), "va"),
                       (lambda: auto.regressor([0.3], [0.0], [0.0, 1.0]), "aa"),
                       (lambda: auto.regressor_sl([0.3], [0.0], [0.0, 1.0], [0.0]), "va_r"),
                       (lambda: auto.regressor_sl([0.3], [0.0], [0.0], [0.0, 1.0]), "aa_r"),
                       (lambda: auto.regressor_sl([0.3], [0.0, 1.0], [0.0], [0.0]), "va"),
                       (lambda: auto.dynamics([0.3], [0.0], p=np.ones(3)), "p")):
        with pytest.raises(InputError) as e:
            call()
        assert str(e.value).startswith(f"{name}: expected a vector of length"), name


def test_one_closure_solve_serves_every_regressor_at_a_sample(robots, monkeypatch):
    r = robots["delta"]
    model = R.ClosedChainRegressorModel(r)
    assert model.q is None and model.G is None  # nothing solved yet
    solves = []
    inner = K.complete_configuration
    monkeypatch.setattr(R.kinematics, "complete_configuration", lambda *a, **k: solves.append(1) or inner(*a, **k))
    qa, va = r.q_home[r.idx_qa] + 0.01, np.array([0.1, 0.2, 0.3])
    model.regressor(qa, va, va)
    model.regressor_sl(qa, va, va, va)
    model.dynamics(qa, va)
    assert len(solves) == 1
    model.regressor(qa + 0.01, va, va)
    assert len(solves) == 2
