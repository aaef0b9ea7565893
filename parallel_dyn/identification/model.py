"""The identification model of a closed-chain robot: tau_a = Y(q, v, a) theta, linear in the standard
parameters theta (Khalil & Dombre ch. 12; Briot & Gautier for parallel robots).

Standard parameters theta, in this order:
- the tree's: Pinocchio's 10 dynamic parameters of every joint's body (`regressor.parameter_vector`:
  m, m c, inertia about the joint origin in the joint frame), projected on the actuators through the
  closure velocity map G (v = G v_a): tau_a = G^T Y_tree(q, v, a) p (the same projection as
  `dynamics.inverse_dynamics`);
- per actuator k (names `<joint>.Ia`, `.Fv`, `.Fc`, `.off`): the rotor inertia Ia [kg m^2 or kg] (Pinocchio's
  armature on the actuated joint: tau_k += Ia aa_k), viscous friction Fv [N m s/rad or N s/m], Coulomb
  friction Fc [N m or N] (times sign(va_k), or tanh(va_k / coulomb_velocity) when that is > 0, the
  simulator's smoothed law `simulation.Friction`) and a constant offset off [N m or N] (a current-sensor
  offset, an unbalanced cable).

Described joint springs and dampers are known efforts: the model explains tau_a - tau_spring with
tau_spring = -G^T `dynamics.joint_spring_forces` (q, v) (`known_effort`). The described dry friction is
not: its step at each reversal would have to be filtered like the efforts (the Fc columns are), and on
the actuated joints it is what Fc identifies.

Base parameters (`base_parameters`): the identifiable combinations, from a column-pivoted QR of the
column-normalised observation matrix stacked over random closure-consistent states (`regressor.basis_of`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .. import closure, dynamics, kinematics, regressor
from ..errors import ClosureError, InputError
from ..robot import Robot, RobotData
from ..validate import vector

ACTUATOR_SUFFIXES = ("Ia", "Fv", "Fc", "off")
_CHUNK = 512  # samples per block of the tree regressor in `observation`


@dataclass
class TrajectoryStates:
    """Closure-consistent full states along a trajectory: q (N, nq), v, a (N, nv), and the velocity maps
    G (N, nv, n_act) they were computed with."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    G: np.ndarray


class IdentificationModel:
    """tau_a = Y theta (module doc) for one robot. `rotor`, `friction`, `offset`: which actuator terms
    the model has (all by default); coulomb_velocity [rad/s or m/s]: 0 for sign(va), > 0 for the
    smoothed tanh(va / coulomb_velocity)."""

    def __init__(self, robot: Robot, rotor: bool = True, friction: bool = True, offset: bool = True,
                 coulomb_velocity: float = 0.0):
        kinematics.require_actuated(robot, "identification")
        if not (np.isfinite(coulomb_velocity) and coulomb_velocity >= 0):
            raise InputError(f"coulomb_velocity must be finite and >= 0 [rad/s or m/s], got {coulomb_velocity}")
        self.robot = robot
        self.rd = robot.create_data()
        self.coulomb_velocity = float(coulomb_velocity)
        self.terms = tuple(s for s, on in zip(ACTUATOR_SUFFIXES, (rotor, friction, friction, offset)) if on)
        _, tree_names = regressor.parameter_vector(robot)
        self.n_tree = len(tree_names)
        self.names = list(tree_names) + [f"{j}.{s}" for s in self.terms for j in robot.actuated_joints]
        self.n = len(self.names)
        self._fast = bool(len(robot.idx_vp)) and not kinematics.idle_dofs(robot) and not robot.couplings
        self._cached_views = self._square = None  # the fast path's constraint views and square closure rows

    # --- parameters ---------------------------------------------------------------------------------------
    def standard(self, robot: Robot | None = None, viscous=0.0, coulomb=0.0, offset=0.0) -> np.ndarray:
        """theta (n,) of `robot` (default: this model's; the same tree) with its armature as rotor
        inertias, and the given per-actuator friction (scalars or (n_act,) arrays)."""
        r = self.robot if robot is None else robot
        p, _ = regressor.parameter_vector(r)
        if p.size != self.n_tree:
            raise InputError(f"{r.name}: {p.size} tree parameters, the model of {self.robot.name} has {self.n_tree}")
        na = self.robot.n_act
        values = {"Ia": r.model.armature[r.idx_va], "Fv": viscous, "Fc": coulomb, "off": offset}
        extra = [np.broadcast_to(np.asarray(values[s], float), (na,)) for s in self.terms]
        return np.concatenate([p, *extra])

    # --- regressors ---------------------------------------------------------------------------------------
    def regressor(self, q, v, a, G=None) -> np.ndarray:
        """Y (n_act, n) at a closure-consistent full state (q (nq,), v, a (nv,))."""
        r = self.robot
        q, v, a = vector(q, r.nq, "q"), vector(v, r.nv, "v"), vector(a, r.nv, "a")
        if G is None:
            G = kinematics.velocity_map(r, self.rd, q)
        return self._row(q, v, a, G)

    def _row(self, q, v, a, G):
        r = self.robot
        Yt = G.T @ pin.computeJointTorqueRegressor(r.model, self.rd.data, q, v, a)
        va, aa = r.S @ v, r.S @ a
        cols = {"Ia": aa, "Fv": va, "Fc": self.coulomb(va), "off": np.ones(r.n_act)}
        return np.hstack([Yt] + [np.diag(cols[s]) for s in self.terms])

    def coulomb(self, va):
        return np.sign(va) if self.coulomb_velocity == 0 else np.tanh(va / self.coulomb_velocity)

    def known_effort(self, q, v, G) -> np.ndarray:
        """tau_spring (n_act,): what the described springs and dampers ask of the actuators."""
        return self._known_efforts(TrajectoryStates(q[None], v[None], None, G[None]))[0]

    def observation(self, states: TrajectoryStates, columns=None) -> tuple[np.ndarray, np.ndarray]:
        """(W (N n_act, n), tau_known (N n_act,)): the regressors of the N states stacked sample by sample
        (rows k n_act .. (k+1) n_act - 1 are sample k's actuators), and the known efforts. columns: only
        these columns of W (e.g. the base parameters' `basis.index`), in that order."""
        r = self.robot
        N, na, nt = len(states.q), r.n_act, self.n_tree
        cols = np.arange(self.n) if columns is None else np.asarray(columns, int)
        tree = cols[cols < nt]
        out = np.zeros((N, na, cols.size))
        Gt = np.swapaxes(states.G, 1, 2)  # (N, n_act, nv)
        m, d = r.model, self.rd.data
        buf = np.empty((min(N, _CHUNK), r.nv, tree.size))
        at = np.flatnonzero(cols < nt)
        for s in range(0, N, _CHUNK):  # chunks: the full (N, nv, n_tree) tree regressor is 100s of MB at 10^4 samples
            e = min(N, s + _CHUNK)
            for k in range(s, e):
                buf[k - s] = pin.computeJointTorqueRegressor(m, d, states.q[k], states.v[k], states.a[k])[:, tree]
            out[s:e, :, at] = Gt[s:e] @ buf[:e - s]
        self.actuator_columns(states.v @ r.S.T, states.a @ r.S.T, cols, out)
        return out.reshape(N * na, cols.size), self._known_efforts(states).reshape(-1)

    def actuator_columns(self, va, aa, columns, out=None) -> np.ndarray:
        """The regressor's actuator-term columns among `columns` (the others left as they are in out, zero in a
        new array): out (N, n_act, len(columns)) from the actuated velocities and accelerations va, aa (N, n_act)."""
        cols = np.asarray(columns, int)
        na = self.robot.n_act
        out = np.zeros((len(va), na, cols.size)) if out is None else out
        j = np.flatnonzero(cols >= self.n_tree)
        if j.size:
            values = {"Ia": aa, "Fv": va, "Fc": self.coulomb(va), "off": np.ones_like(va)}
            stacked = np.stack([values[t] for t in self.terms])  # (terms, N, n_act)
            term, act = np.divmod(cols[j] - self.n_tree, na)
            out[:, act, j] = stacked[term, :, act].T
        return out

    def _known_efforts(self, states) -> np.ndarray:
        """tau_spring (N, n_act) along the states (`known_effort`, all samples at once)."""
        iq, iv, k, q0, damping = self.robot.springs
        N, na = len(states.q), self.robot.n_act
        if not len(iq):
            return np.zeros((N, na))
        tau = np.zeros((N, self.robot.nv))
        tau[:, iv] = -k * (states.q[:, iq] - q0) - damping * states.v[:, iv]
        return -np.einsum("nva,nv->na", states.G, tau)

    # --- states along a measured trajectory -----------------------------------------------------------
    def states(self, qa, va, aa, q_guess=None, warm: bool = False) -> TrajectoryStates:
        """Full closure-consistent states at the actuated samples qa, va, aa (N, n_act), in order: the
        closure solved by Newton from the previous samples' solutions extrapolated (one iteration), v = G va,
        a = G aa + a0(q, v). The first sample is on the assembly mode of q_guess (default: the last
        solution, `kinematics.complete_configuration`); warm: q_guess is the solution of a nearby state (the
        previous control period's), Newton starts from it. Raises ClosureError naming the sample."""
        r = self.robot
        qa, va, aa = (np.atleast_2d(np.asarray(x, float)) for x in (qa, va, aa))
        N = len(qa)
        for name, x in (("qa", qa), ("va", va), ("aa", aa)):
            if x.shape != (N, r.n_act) or not np.isfinite(x).all():
                raise InputError(f"states: {name} must be finite of shape ({N}, {r.n_act}), got {x.shape}")
        if self._fast:
            q = (np.array(q_guess, float) if warm and q_guess is not None else
                 kinematics.complete_configuration(r, self.rd, qa[0], q_guess))
            return self._states_fast(q, qa, va, aa)
        q = kinematics.complete_configuration(r, self.rd, qa[0], q_guess)
        Q, V, A = np.empty((N, r.nq)), np.empty((N, r.nv)), np.empty((N, r.nv))
        Gs = np.empty((N, r.nv, r.n_act))
        for k in range(N):
            try:
                q = kinematics.complete_configuration(r, self.rd, qa[k], q)
                G = kinematics.velocity_map(r, self.rd, q)
                v = G @ va[k]
                Q[k], V[k], A[k], Gs[k] = q, v, kinematics.complete_acceleration(r, self.rd, q, v, aa[k], G), G
            except ClosureError as e:
                raise ClosureError(f"sample {k}: {e}") from None
        return TrajectoryStates(Q, V, A, Gs)

    # The fast path (no idle DOFs, no couplings): the closure sample by sample (Newton from the previous three
    # solutions extrapolated: one step), then the linear solves of the velocity and acceleration maps for all
    # samples at once. The constraint datas' views are cached: iterating Pinocchio's StdVec and extract() cost
    # more than the calc() itself, and converting an error vector (~1 us each) is most of what remains.
    def _views(self):
        if self._cached_views is None:
            cds = self.rd.constraint_datas
            self._cached_views = ([(cm, cds[i]) for i, cm in enumerate(self.robot.constraint_models)],
                                  [cds[i].extract() for i in range(len(cds))])
        return self._cached_views

    def _calc(self):
        """calc() every constraint on rd.data's current kinematics; the cached error views."""
        m, d = self.robot.model, self.rd.data
        pairs, views = self._views()
        for cm, cd in pairs:
            cm.calc(m, d, cd)
        return views

    def _rows(self, x):
        return x if self.robot.closure_rows is None else x[self.robot.closure_rows]

    def _jacobian(self, q, residual: bool = True):
        """(closure residual or None, J_c) at q: closure.residual_and_jacobian on the cached views."""
        r = self.robot
        pin.computeJointJacobians(r.model, self.rd.data, q)
        views = self._calc()  # calc() must precede the Jacobian (closure.residual_and_jacobian)
        res = self._rows(np.concatenate([e.constraint_position_error for e in views])) if residual else None
        J = pin.getConstraintsJacobian(r.model, self.rd.data, r.constraint_models, self.rd.constraint_datas)
        return res, (J if r.closure_rows is None else J[r.closure_rows])

    def _square_rows(self, Jc) -> np.ndarray:
        """Closure rows whose passive block is square and regular (all of them when there are as many rows as
        passive joints; else the most independent by pivoted QR of its transpose): a mobile mechanism's other
        rows are combinations of these, so the square system gives the least-squares maps exactly."""
        Jp = Jc[:, self.robot.idx_vp]
        if Jp.shape[0] == Jp.shape[1]:
            return np.arange(Jp.shape[0])
        if Jp.shape[0] < Jp.shape[1]:
            kinematics.passive_map(self.robot, Jc)  # raises the library's SingularityError
        from scipy import linalg  # scipy: 0.3-0.6 s to import, only the identification needs it
        _, R, piv = linalg.qr(Jp.T, mode="economic", pivoting=True)
        d = np.abs(np.diag(R))
        if d[Jp.shape[1] - 1] <= 1e-9 * max(d[0], 1.0):
            kinematics.passive_map(self.robot, Jc)
        return np.sort(piv[:Jp.shape[1]])

    def _newton(self, q, sel, rows, diag, dgesv, tol=1e-12, max_iter=8):
        """(q, J_c at q) or None: the closure by Newton over the passive joints from q (actuated positions set)
        on the square rows (sel: their passive block's flat indices in J_c; dgesv: LAPACK's). Newton converges
        quadratically: after a step below 1e-7 [m or rad] the residual is of its square, ~1e-14, and is not
        evaluated. diag: set to the first step's LU diagonal (the singularity check)."""
        r = self.robot
        dv = np.zeros(r.nv)
        for it in range(max_iter):
            res, Jc = self._jacobian(q)
            if res @ res <= tol * tol:  # (a dot product: cheaper than np.abs().max() on a few dozen numbers)
                return q, Jc
            lu, _, step, info = dgesv(Jc.take(sel), res[rows])  # (take: one call where [rows][:, ip] are two)
            if info != 0 or not np.isfinite(step).all():
                return None
            if it == 0:
                diag[:] = lu.diagonal()
            dv[r.idx_vp] = -step
            q = pin.integrate(r.model, q, dv)
            if step @ step <= 1e-14:
                return q, self._jacobian(q, residual=False)[1]
        return None

    def _states_fast(self, q, qa, va, aa) -> TrajectoryStates:
        from scipy.linalg import lapack  # scipy: 0.3-0.6 s to import, only the identification needs it
        r = self.robot
        m = r.model
        N, ip, ia = len(qa), r.idx_vp, r.idx_va
        Q, J = np.empty((N, r.nq)), np.empty((N, r.nc, r.nv))
        if self._square is None:  # the closure's structure: one choice for every state
            self._square = self._square_rows(self._jacobian(q, residual=False)[1])
        rows = self._square
        sel = rows[:, None] * r.nv + ip[None, :]
        diag = np.full((N, len(ip)), np.nan)  # each sample's LU diagonal of its first Newton step
        start = q
        for k in range(N):
            if k >= 3:  # the previous three solutions extrapolated (quadratic: one Newton step from there)
                q = pin.integrate(m, Q[k - 1], 2.0 * pin.difference(m, Q[k - 2], Q[k - 1])
                                  - pin.difference(m, Q[k - 3], Q[k - 2]))
            elif k:
                q = pin.integrate(m, Q[k - 1], pin.difference(m, Q[k - 2], Q[k - 1])) if k == 2 else Q[0].copy()
            else:
                q = q.copy()
            q[r.idx_qa] = qa[k]
            out = self._newton(q, sel, rows, diag[k], lapack.dgesv)
            if out is None:  # not converged, or a singular square block: the library's solvers
                try:
                    q = kinematics.complete_configuration(r, self.rd, qa[k], Q[k - 1] if k else start)
                except ClosureError as e:
                    raise ClosureError(f"sample {k}: {e}") from None
                out = q, self._jacobian(q, residual=False)[1]
                diag[k] = 0.0  # checked below by the library's criterion
            Q[k], J[k] = out
        Jr = J[:, rows]
        Jp = Jr[:, :, ip]
        odd = self._near_singular(J, Jp, diag)
        Jp[odd] = np.eye(len(ip))  # their maps come from the library's solvers below
        G = np.zeros((N, r.nv, r.n_act))
        G[:, ia] = np.eye(r.n_act)
        G[:, ip] = -np.linalg.solve(Jp, Jr[:, :, ia])
        V = np.einsum("nva,na->nv", G, va)
        d, zero = self.rd.data, np.zeros(r.nv)
        gamma = np.empty((N, len(rows)))
        for k in range(N):  # the drift J_c_dot v (closure.drift)
            pin.forwardKinematics(m, d, Q[k], V[k], zero)
            gamma[k] = self._rows(np.concatenate([e.constraint_acceleration_error for e in self._calc()]))[rows]
        A = np.einsum("nva,na->nv", G, aa)
        A[:, ip] -= np.linalg.solve(Jp, gamma[:, :, None])[:, :, 0]
        states = TrajectoryStates(Q, V, A, G)
        for k in odd:  # the square rows are not regular there (the whole passive block is): the library's solvers
            self._general_sample(states, k, qa[k], va[k], aa[k])
        return states

    def _near_singular(self, J, Jp, diag) -> np.ndarray:
        """The samples whose square passive block is near-singular (|U_kk| of its LU below 1e-9 of the largest;
        a sample without a Newton step has its predecessor's: its guess was the solution) while the library's
        criterion on the whole block (`kinematics.passive_map`, which raises SingularityError) passes."""
        from scipy.linalg import lapack  # scipy: 0.3-0.6 s to import, only the identification needs it
        known = ~np.isnan(diag[:, 0])
        if not known[0]:
            diag[0] = lapack.dgetrf(Jp[0])[0].diagonal()
            known[0] = True
        d = np.abs(diag[np.maximum.accumulate(np.where(known, np.arange(len(diag)), 0))])
        odd = np.flatnonzero(~(d.min(axis=1) > 1e-9 * np.maximum(d.max(axis=1), 1.0)))
        for k in odd:
            kinematics.passive_map(self.robot, J[k])  # type II: the library's SingularityError
        return odd

    def _general_sample(self, states, k, qa, va, aa):
        """Sample k again by the library's solvers (in place)."""
        r, rd = self.robot, self.rd
        try:
            q = kinematics.complete_configuration(r, rd, qa, states.q[k])
        except ClosureError as e:
            raise ClosureError(f"sample {k}: {e}") from None
        G = kinematics.velocity_map(r, rd, q)
        v = G @ va
        states.q[k], states.G[k], states.v[k] = q, G, v
        states.a[k] = kinematics.complete_acceleration(r, rd, q, v, aa, G)

    # --- base parameters ------------------------------------------------------------------------------
    def base_parameters(self, samples=None, tol: float = 1e-8, seed: int = 0, spread: float = 0.1):
        """The identifiable combinations (`regressor.IdentifiableBasis` over this model's parameters):
        samples: states [(q, v, a), ...] or their number (random closure-consistent states, default
        max(60, 3 n / n_act))."""
        r = self.robot
        if samples is None:
            samples = max(60, -(-3 * self.n // r.n_act))
        states = regressor.random_states(r, self.rd, int(samples), spread, seed) \
            if isinstance(samples, (int, np.integer)) else list(samples)
        W = np.vstack([self.regressor(q, v, a) for q, v, a in states])
        if W.shape[0] < self.n:
            raise InputError(f"base_parameters: {W.shape[0]} rows for {self.n} parameters: give more samples")
        return regressor.basis_of(W, self.names, tol)
