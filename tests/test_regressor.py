"""Linear-in-parameters closed-chain dynamics (parallel_dyn.regressor).

States are closure-consistent: q from inverse kinematics near the home task pose, v = G va,
a = complete_acceleration(q, v, aa) with random va, aa.
"""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import dynamics as D, kinematics as K, regressor as R
from parallel_dyn.errors import InputError

from conftest import random_poses

ROBOTS = ["fourbar", "delta", "gough_stewart"]


def states(robot, rd, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for x in random_poses(robot.name, n, seed=seed):
        _, q = K.inverse_kinematics(robot, rd, x)
        G = K.velocity_map(robot, rd, q)
        v = G @ rng.normal(size=robot.n_act)
        a = K.complete_acceleration(robot, rd, q, v, rng.normal(size=robot.n_act), G)
        out.append((q, v, a))
    return out


@pytest.fixture(scope="module")
def setups():
    out = {}
    for name in ROBOTS:
        r = pd.load(name)
        rd = r.create_data()
        out[name] = (r, rd, R.identifiable_basis(r, r.create_data()))
    return out


def test_parameter_vector_names_and_values():
    r = pd.load("gough_stewart")
    p, names = R.parameter_vector(r)
    assert p.shape == (10 * (r.model.njoints - 1),) == (len(names),)
    assert "leg1_cyl.m" in names and "platform.Izz" in names
    assert len(set(names)) == len(names)
    k = names.index("platform.m")
    assert p[k] == pytest.approx(r.model.inertias[r.model.getJointId("platform_free")].mass)


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_reproduces_inverse_dynamics(name, setups):
    r, rd, basis = setups[name]
    p, _ = R.parameter_vector(r)
    pb = basis.reduce(p)
    for q, v, a in states(r, rd, 4, seed=3):
        tau = D.inverse_dynamics(r, rd, q, v, a).tau_a
        Ya = R.actuated_regressor(r, rd, q, v, a)
        assert Ya.shape == (r.n_act, p.size)
        scale = max(np.abs(tau).max(), 1e-12)
        assert np.abs(Ya @ p - tau).max() <= 1e-9 * scale
        assert np.abs(Ya @ basis.B @ pb - tau).max() <= 1e-9 * scale  # base parameters


@pytest.mark.parametrize("name", ROBOTS)
def test_identifiable_basis_is_full_rank_and_reported(name, setups):
    r, rd, basis = setups[name]
    n_p = 10 * (r.model.njoints - 1)
    print(f"\n{name}: {basis.rank} identifiable parameter combinations of {n_p} "
          f"({basis.n_rows} stacked rows)")
    assert 0 < basis.rank < n_p  # closures and zero-mass links always lose some
    assert basis.B.shape == (n_p, basis.rank) and basis.K.shape == (basis.rank, n_p)
    np.testing.assert_array_equal(basis.K @ basis.B, np.eye(basis.rank))
    # fresh states (IK, other seed): Y_a B keeps full column rank, and the dropped directions stay dead
    W = np.vstack([R.actuated_regressor(r, rd, *s) for s in states(r, rd, -(-2 * n_p // r.n_act) // 4, seed=9)])
    Wb = W @ basis.B
    s = np.linalg.svd(Wb / np.linalg.norm(Wb, axis=0), compute_uv=False)
    assert s[-1] > 1e-6 * s[0]
    norms = np.linalg.norm(W, axis=0)
    live = norms > 1e-10 * norms.max()  # columns of round-off only are no parameter's effect (R.ZERO_COLUMN)
    Wn = W[:, live] / norms[live]
    sn = np.linalg.svd(Wn, compute_uv=False)
    assert int(np.sum(sn > 1e-8 * sn[0])) == basis.rank
    assert np.abs(W - Wb @ basis.K).max() <= 1e-9 * np.abs(W).max()  # Y_a = (Y_a B) K on every state
    names = R.parameter_vector(r)[1]
    assert all(basis.combination(k, names).startswith(basis.names[k]) or basis.names[k] in basis.combination(k, names)
               for k in range(basis.rank))


def test_identifiable_basis_from_explicit_states_and_too_few_rows(setups):
    r, rd, basis = setups["fourbar"]
    b2 = R.identifiable_basis(r, rd, states(r, rd, 40, seed=5))
    assert b2.rank == basis.rank
    with pytest.raises(InputError, match="at least 30 stacked regressor rows"):
        R.identifiable_basis(r, rd, 5)


@pytest.mark.parametrize("name", ROBOTS)
def test_slotine_li_regressor_is_exact(name, setups):
    """Y_SL(q, v, v, a) p = tau_a, and C_a from Y_SL makes dM_a/dt - 2 C_a skew-symmetric."""
    r, rd, _ = setups[name]
    p, _ = R.parameter_vector(r)
    model = R.ClosedChainRegressorModel(r)
    n = r.n_act
    rng = np.random.default_rng(4)
    for q, v, a in states(r, rd, 2, seed=21):
        tau = D.inverse_dynamics(r, rd, q, v, a).tau_a
        Ysl = R.actuated_regressor_sl(r, rd, q, v, v, a)  # full vectors
        assert np.abs(Ysl @ p - tau).max() <= 1e-9 * np.abs(tau).max()
        qa, va, aa = q[r.idx_qa], v[r.idx_va], a[r.idx_va]
        np.testing.assert_allclose(R.actuated_regressor_sl(r, rd, q, va, va, aa), Ysl, rtol=0, atol=1e-12)
        # Christoffel C_a column by column, dM_a/dt by central differences along qa + t va
        g = model.regressor(qa, np.zeros(n), np.zeros(n)) @ p
        C = np.column_stack([model.regressor_sl(qa, va, e, np.zeros(n)) @ p - g for e in np.eye(n)])
        h = 1e-5
        Mdot = (model.dynamics(qa + h * va, va)[0] - model.dynamics(qa - h * va, va)[0]) / (2 * h)
        S = Mdot - 2 * C
        assert np.abs(S + S.T).max() <= 1e-6 * np.abs(Mdot).max()
        M, c, _ = model.dynamics(qa, va)
        np.testing.assert_allclose(C @ va, c, rtol=0, atol=1e-10 * np.abs(c).max())
        w, ar = rng.normal(size=n), rng.normal(size=n)
        np.testing.assert_allclose(model.regressor_sl(qa, va, w, ar) @ p, M @ ar + C @ w + g,
                                   rtol=0, atol=1e-9 * np.abs(M @ ar + C @ w + g).max())


@pytest.mark.parametrize("name", ["fourbar", "delta"])
def test_closed_chain_model_matches_actuated_model(name, setups):
    r, rd, basis = setups[name]
    model = R.ClosedChainRegressorModel(r, basis)
    assert model.p0.shape == (basis.rank,) and model.names == list(basis.names)
    rng = np.random.default_rng(2)
    for x in random_poses(name, 3, seed=7):
        qa, q = K.inverse_kinematics(r, rd, x)
        va, aa = rng.normal(size=r.n_act), rng.normal(size=r.n_act)
        am = D.actuated_model(r, rd, q, K.velocity_map(r, rd, q) @ va)
        M, c, g = model.dynamics(qa, va)
        for got, want in ((M, am.M), (c, am.c), (g, am.g)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * max(1.0, np.abs(want).max()))
        tau = D.inverse_dynamics_actuated(r, rd, qa, va, aa).tau_a
        np.testing.assert_allclose(model.regressor(qa, va, aa) @ model.p0, tau, rtol=0,
                                   atol=1e-9 * np.abs(tau).max())
    wrong = R.ClosedChainRegressorModel(r, basis, p=1.3 * R.parameter_vector(r)[0])
    np.testing.assert_allclose(wrong.p0, 1.3 * model.p0, rtol=1e-12, atol=1e-15)


def test_model_construction_errors():
    r = pd.load("fourbar")
    with pytest.raises(InputError, match="basis must be"):
        R.ClosedChainRegressorModel(r, basis="qr")
    with pytest.raises(InputError, match="full parameter vector p"):
        R.ClosedChainRegressorModel(r, p=np.ones(3))
    other = R.identifiable_basis(pd.load("delta"), pd.load("delta").create_data())
    with pytest.raises(InputError, match="basis is for 160 parameters"):
        R.ClosedChainRegressorModel(r, other)
    auto = R.ClosedChainRegressorModel(r, "auto")
    assert auto.n_p == auto.basis.rank
    with pytest.raises(InputError, match="callable"):
        R.FunctionRegressorModel(np.eye(2), np.ones(2))
    with pytest.raises(InputError, match="p0"):
        R.FunctionRegressorModel(lambda q, v, a: np.zeros((1, 1)), [np.nan])
    with pytest.raises(InputError, match="qa"):
        auto.regressor(np.zeros(2), np.zeros(1), np.zeros(1))
