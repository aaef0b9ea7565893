"""Linear-in-parameters closed-chain dynamics: tau_a = Y_a(q, v, a) p.

Parameters: Pinocchio's dynamic parameters of every joint's body (`Inertia.toDynamicParameters()`),
10 per joint in the order [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] (kg, kg m,
kg m^2; inertia about the joint frame origin, in the joint frame), stacked for joints 1..njoints-1.

Actuated regressor: with the closure velocity map G (v = G v_a, `kinematics.velocity_map`) and the tree
regressor Y = `pin.computeJointTorqueRegressor(model, data, q, v, a)` (rnea(q, v, a) = Y p),

    tau_a = G^T rnea(q, v, a) = (G^T Y) p = Y_a p        for a closure-consistent (q, v, a),

the same projection as `dynamics.inverse_dynamics` (J_c G = 0 removes the closure forces).

Slotine-Li regressor. Pinocchio has no Y(q, qd, qd_r, qdd_r), but the exact one follows by
polarisation. In actuated coordinates the closed chain is a Lagrangian system with inertia M_a(q_a) and
a Coriolis term c_a(q_a, v_a) that is a quadratic form in v_a (M a0 and b(q, G v_a) are quadratic),
c_a = sum_jk Gamma_ijk v_j v_k with the (symmetric in j, k) Christoffel symbols of M_a. A quadratic form
has one symmetric bilinear form, so with Y_a(v_a, a_a) = tau_a-regressor at the actuated motion,

    Y_SL(q, v, v_r, a_r) = Y_a(q, 0, a_r) + [Y_a(q, v + v_r, 0) - Y_a(q, v - v_r, 0)] / 4
                         = regressor of M_a a_r + C_a(q, v) v_r + g_a

with C_a the Christoffel matrix (dM_a/dt - 2 C_a skew-symmetric, checked in tests/test_regressor.py).

Identifiable (base) parameters: closed chains and zero-mass links leave many columns of Y_a zero or
linearly dependent. `identifiable_basis` stacks Y_a over random closure-consistent states, picks
independent columns by QR with column pivoting (columns normalised first), and expresses the others
as combinations: Y_a[:, dep] = Y_a[:, ind] beta. Then tau_a = (Y_a B) p_b with B the column selection
and p_b = K p = p_ind + beta p_dep.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import kinematics
from .controllers.models import FunctionRegressorModel, RegressorModel  # noqa: F401  (re-exported)
from .errors import ClosureError, InputError, SingularityError
from .robot import Robot, RobotData
from .validate import vector

PARAM_SUFFIXES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


# --- parameters -----------------------------------------------------------------------------------------

def body_names(robot: Robot) -> list[str]:
    """Name of the body moved by each joint 1..njoints-1 (its first BODY frame; the joint name if none)."""
    m = robot.model
    out = []
    for j in range(1, m.njoints):
        name = m.names[j]
        for f in m.frames:
            if f.type == pin.FrameType.BODY and f.parentJoint == j:
                name = f.name
                break
        out.append(name)
    return out


def parameter_vector(robot: Robot) -> tuple[np.ndarray, list[str]]:
    """(p (10*(njoints-1),), names): the stacked dynamic parameters, names like "leg1_cyl.m"."""
    m = robot.model
    p = np.concatenate([m.inertias[j].toDynamicParameters() for j in range(1, m.njoints)])
    names = [f"{b}.{s}" for b in body_names(robot) for s in PARAM_SUFFIXES]
    return p, names


# --- regressors at full closure-consistent states -------------------------------------------------------

def actuated_regressor(robot: Robot, rd: RobotData, q, v, a, G=None) -> np.ndarray:
    """Y_a (n_act, 10*(njoints-1)) with tau_a = Y_a p for a closure-consistent state (q, v, a).

    q (nq,), v (nv,), a (nv,): full joint vectors (e.g. v = G va, a = complete_acceleration(...)).
    G: the velocity map at q if already computed.
    """
    q = vector(q, robot.nq, "q")
    v = vector(v, robot.nv, "v")
    a = vector(a, robot.nv, "a")
    if G is None:
        G = kinematics.velocity_map(robot, rd, q)
    return G.T @ pin.computeJointTorqueRegressor(robot.model, rd.data, q, v, a)


def _actuated_part(robot, x, what):
    x = np.asarray(x, dtype=float)
    if x.shape == (robot.n_act,):
        return vector(x, robot.n_act, what)
    return vector(x, robot.nv, what)[robot.idx_va]


def _motion_regressor(robot, rd, q, G, va, aa):
    """G^T Y(q, G va, G aa + a0(q, G va)): the regressor of the actuated motion (va, aa) at q."""
    v = G @ va
    a = G @ aa
    if np.any(va):
        a += kinematics.acceleration_offset(robot, rd, q, v)
    return G.T @ pin.computeJointTorqueRegressor(robot.model, rd.data, q, v, a)


def _sl_regressor(robot, rd, q, G, va, va_r, aa_r):
    Y = _motion_regressor(robot, rd, q, G, np.zeros(robot.n_act), aa_r)
    if np.any(va_r):
        Y += 0.25 * (_motion_regressor(robot, rd, q, G, va + va_r, np.zeros(robot.n_act))
                     - _motion_regressor(robot, rd, q, G, va - va_r, np.zeros(robot.n_act)))
    return Y


def actuated_regressor_sl(robot: Robot, rd: RobotData, q, v, v_ref, a_ref, G=None) -> np.ndarray:
    """Slotine-Li regressor Y_SL (n_act, 10*(njoints-1)): Y_SL p = M_a a_r + C_a(q, v) v_r + g_a, with
    C_a the Christoffel Coriolis matrix of the actuated dynamics (exact, by polarisation; module doc).

    q: closure-consistent configuration (nq,). v, v_ref, a_ref: actuated vectors (n_act,) or full joint
    vectors (nv,); for full vectors only the actuated components are used (the closure fixes the passive
    ones: a consistent velocity is G times its actuated part). With v_ref = v and a_ref the actuated
    acceleration, Y_SL p = tau_a.
    """
    q = vector(q, robot.nq, "q")
    va = _actuated_part(robot, v, "v")
    va_r = _actuated_part(robot, v_ref, "v_ref")
    aa_r = _actuated_part(robot, a_ref, "a_ref")
    if G is None:
        G = kinematics.velocity_map(robot, rd, q)
    return _sl_regressor(robot, rd, q, G, va, va_r, aa_r)


# --- identifiable parameters -----------------------------------------------------------------------------

@dataclass
class IdentifiableBasis:
    """tau_a = (Y_a B) p_b, p_b = K p; Y_a B has full column rank on generic states.

    B (n_p, rank): selection of the independent columns `index`; K (rank, n_p): p_b = p[index] + beta p_dep.
    names: the parameter each base parameter is anchored on (it also absorbs the dependent ones, see K).
    sigma: singular values of the normalised stacked regressor (all columns), for conditioning reports.
    """

    B: np.ndarray
    K: np.ndarray
    index: np.ndarray
    names: tuple
    rank: int
    n_params: int
    n_rows: int
    sigma: np.ndarray

    def reduce(self, p) -> np.ndarray:
        """Base parameters p_b = K p of a full parameter vector p."""
        return self.K @ vector(p, self.n_params, "parameter vector p")

    def combination(self, k: int, names, tol: float = 1e-9) -> str:
        """Readable form of base parameter k, e.g. "crank.Iyy + 0.25 coupler.m"."""
        terms = []
        for j in np.flatnonzero(np.abs(self.K[k]) > tol):
            c = self.K[k, j]
            terms.append(names[j] if abs(c - 1.0) <= tol else f"{c:.6g} {names[j]}")
        return " + ".join(terms)


def random_states(robot: Robot, rd: RobotData, n: int, spread: float = 0.1, seed: int = 0):
    """n closure-consistent states (q, v, a): actuated positions qa_home + spread * U(-1, 1) (rad or m),
    va, aa ~ N(0, 1); states where the closure fails or is singular are skipped (and replaced)."""
    rng = np.random.default_rng(seed)
    qa_home = robot.q_home[robot.idx_qa]
    out, tries = [], 0
    while len(out) < n:
        tries += 1
        if tries > 20 * n + 20:
            raise ClosureError(f"{robot.name}: could not generate {n} closure-consistent states within "
                               f"+-{spread} of the home actuated positions")
        qa = qa_home + spread * rng.uniform(-1.0, 1.0, robot.n_act)
        try:
            q = kinematics.complete_configuration(robot, rd, qa, robot.q_home)
            G = kinematics.velocity_map(robot, rd, q)
        except (ClosureError, SingularityError):
            continue
        v = G @ rng.normal(size=robot.n_act)
        a = kinematics.complete_acceleration(robot, rd, q, v, rng.normal(size=robot.n_act), G)
        out.append((q, v, a))
    return out


def identifiable_basis(robot: Robot, rd: RobotData, samples=60, tol: float = 1e-8, seed: int = 0,
                       spread: float = 0.1) -> IdentifiableBasis:
    """Independent parameter combinations of the actuated dynamics.

    samples: an int (that many `random_states`, seed/spread as there) or an iterable of closure-consistent
    (q, v, a) full states. Needs at least n_p stacked rows (samples * n_act >= 10*(njoints-1)).
    tol: relative threshold on |R_kk| / |R_00| of the pivoted QR of the column-normalised stack.
    """
    if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
        states = random_states(robot, rd, int(samples), spread, seed)
    else:
        states = list(samples)
    n_p = 10 * (robot.model.njoints - 1)
    W = np.vstack([actuated_regressor(robot, rd, q, v, a) for q, v, a in states]) if states else np.zeros((0, n_p))
    if W.shape[0] < n_p:
        raise InputError(f"{robot.name}: identifiable_basis needs at least {n_p} stacked regressor rows "
                         f"({-(-n_p // robot.n_act)} states for {robot.n_act} actuators), got {W.shape[0]}")
    return basis_of(W, parameter_vector(robot)[1], tol)


ZERO_COLUMN = 1e-10  # a regressor column below this fraction of the largest one is zero (round-off)


def basis_of(W, names, tol: float = 1e-8) -> IdentifiableBasis:
    """The identifiable combinations of the parameters `names` of a stacked observation matrix W
    (rows, n_p): independent columns by QR with column pivoting of the column-normalised W (|R_kk| /
    |R_00| > tol; columns below ZERO_COLUMN of the largest are zero), the others expressed on them by
    least squares."""
    W = np.asarray(W, float)
    n_p = W.shape[1]
    norms = np.linalg.norm(W, axis=0)
    # a column of round-off only (e.g. a link's first moment along its joint's axis: 1e-16 of the others) is
    # no parameter's effect: normalised to unit length, its noise would pass for an independent column
    live = norms > ZERO_COLUMN * norms.max(initial=0.0)
    Wn = np.where(live, W / np.where(live, norms, 1.0), 0.0)
    from scipy import linalg  # scipy.linalg: 0.3 s to import, kept off every command's start
    _, R, piv = linalg.qr(Wn, mode="economic", pivoting=True)
    d = np.abs(np.diag(R))
    rank = int(np.sum(d > tol * d[0])) if d.size and d[0] > 0 else 0
    index = np.sort(piv[:rank])
    dep = np.setdiff1d(np.arange(n_p), index)
    beta = np.linalg.lstsq(W[:, index], W[:, dep], rcond=None)[0] if rank else np.zeros((0, dep.size))
    B = np.zeros((n_p, rank))
    B[index, np.arange(rank)] = 1.0
    K = np.zeros((rank, n_p))
    K[np.arange(rank), index] = 1.0
    K[:, dep] = beta
    K[np.abs(K) < 1e-12] = 0.0
    sigma = np.linalg.svd(Wn, compute_uv=False)
    return IdentifiableBasis(B, K, index, tuple(names[i] for i in index), rank, n_p, W.shape[0], sigma)


# --- regressor models for adaptive controllers ----------------------------------------------------------

class ClosedChainRegressorModel:
    """`RegressorModel` of a closed-chain robot: solves the closure from qa at each call (warm-started
    from the previous solution; the last (qa -> q, G) is cached so several regressors at one sample
    share one solve).

    basis: None (all 10*(njoints-1) parameters), an `IdentifiableBasis`, or "auto"
        (`identifiable_basis(robot, rd)`; adapting the base parameters is what the adaptive laws should do).
    p: the full parameter vector the nominal p0 is built from (default: the robot's own; pass a perturbed
        one for a wrong model); p0 = basis.K p, or p without basis.
    """

    def __init__(self, robot: Robot, basis=None, p=None):
        self.robot = robot
        self.rd = robot.create_data()
        if isinstance(basis, str):
            if basis != "auto":
                raise InputError(f"ClosedChainRegressorModel: basis must be None, 'auto' or an "
                                 f"IdentifiableBasis, got {basis!r}")
            basis = identifiable_basis(robot, robot.create_data())
        if basis is not None and not isinstance(basis, IdentifiableBasis):
            raise InputError(f"ClosedChainRegressorModel: basis must be None, 'auto' or an IdentifiableBasis, "
                             f"got {type(basis).__name__}")
        p_full, names = parameter_vector(robot)
        if p is not None:
            p_full = vector(p, p_full.size, "full parameter vector p")
        if basis is not None and basis.n_params != p_full.size:
            raise InputError(f"ClosedChainRegressorModel: basis is for {basis.n_params} parameters, "
                             f"robot has {p_full.size}")
        self.basis = basis
        self.B = None if basis is None else basis.B
        self.p_full = p_full
        self.p0 = p_full.copy() if basis is None else basis.K @ p_full
        self.names = list(names) if basis is None else list(basis.names)
        self.n_p = self.p0.size
        self._key = None
        self.q = None
        self.G = None

    def _state(self, qa):
        qa = vector(qa, self.robot.n_act, "qa")
        key = qa.tobytes()
        if key != self._key:
            self.q = kinematics.complete_configuration(self.robot, self.rd, qa)
            self.G = kinematics.velocity_map(self.robot, self.rd, self.q)
            self._key = key
        return self.q, self.G

    def _reduce(self, Y):
        return Y if self.B is None else Y[:, self.basis.index]

    def regressor(self, qa, va, aa):
        """Y (n_act, n_p): tau_a = Y p for the actuated motion (qa, va, aa)."""
        q, G = self._state(qa)
        n = self.robot.n_act
        return self._reduce(_motion_regressor(self.robot, self.rd, q, G, vector(va, n, "va"), vector(aa, n, "aa")))

    def regressor_sl(self, qa, va, va_r, aa_r):
        """Y_SL (n_act, n_p): Y_SL p = M_a aa_r + C_a(qa, va) va_r + g_a (Christoffel C_a, exact)."""
        q, G = self._state(qa)
        n = self.robot.n_act
        return self._reduce(_sl_regressor(self.robot, self.rd, q, G, vector(va, n, "va"),
                                          vector(va_r, n, "va_r"), vector(aa_r, n, "aa_r")))

    def dynamics(self, qa, va, p=None):
        """(M, c, g) of tau_a = M aa + c + g with parameters p (default p0): also a `NominalModel`."""
        p = self.p0 if p is None else vector(p, self.n_p, "p")
        n = self.robot.n_act
        Yg = self.regressor(qa, np.zeros(n), np.zeros(n))
        g = Yg @ p
        M = np.column_stack([(self.regressor(qa, np.zeros(n), e) - Yg) @ p for e in np.eye(n)])
        c = self.regressor(qa, va, np.zeros(n)) @ p - g
        return M, c, g
