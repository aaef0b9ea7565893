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
        if not len(self.robot.springs[0]):
            return np.zeros(self.robot.n_act)
        return -G.T @ dynamics.joint_spring_forces(self.robot, q, v, friction=False)

    def observation(self, states: TrajectoryStates) -> tuple[np.ndarray, np.ndarray]:
        """(W (N n_act, n), tau_known (N n_act,)): the regressors of the N states stacked sample by sample
        (rows k n_act .. (k+1) n_act - 1 are sample k's actuators), and the known efforts."""
        N, na = len(states.q), self.robot.n_act
        W = np.empty((N * na, self.n))
        known = np.zeros(N * na)
        for k in range(N):
            q, v, G = states.q[k], states.v[k], states.G[k]
            W[k * na:(k + 1) * na] = self._row(q, v, states.a[k], G)
            known[k * na:(k + 1) * na] = self.known_effort(q, v, G)
        return W, known

    # --- states along a measured trajectory -----------------------------------------------------------
    def states(self, qa, va, aa, q_guess=None) -> TrajectoryStates:
        """Full closure-consistent states at the actuated samples qa, va, aa (N, n_act), in order: the
        closure solved by Newton from the previous sample's solution advanced by its motion (one or two
        iterations), v = G va, a = G aa + a0(q, v). Raises ClosureError naming the sample."""
        r = self.robot
        qa, va, aa = (np.atleast_2d(np.asarray(x, float)) for x in (qa, va, aa))
        N = len(qa)
        for name, x in (("qa", qa), ("va", va), ("aa", aa)):
            if x.shape != (N, r.n_act) or not np.isfinite(x).all():
                raise InputError(f"states: {name} must be finite of shape ({N}, {r.n_act}), got {x.shape}")
        Q, V, A = np.empty((N, r.nq)), np.empty((N, r.nv)), np.empty((N, r.nv))
        Gs = np.empty((N, r.nv, r.n_act))
        q = kinematics.complete_configuration(r, self.rd, qa[0], q_guess)
        guess = None
        for k in range(N):
            try:
                if self._fast:
                    q, *factors = self._close(guess if guess is not None else q, qa[k])
                    Q[k], V[k], A[k], Gs[k] = q, *self._maps(q, *factors, va[k], aa[k])
                else:
                    q = kinematics.complete_configuration(r, self.rd, qa[k], q)
                    G = kinematics.velocity_map(r, self.rd, q)
                    v = G @ va[k]
                    Q[k], V[k], A[k], Gs[k] = q, v, kinematics.complete_acceleration(r, self.rd, q, v, aa[k], G), G
            except ClosureError as e:
                raise ClosureError(f"sample {k}: {e}") from None
            if k + 1 < N:  # the next sample's guess: this one advanced by its motion over the step
                n2 = va[k] @ va[k]
                h = (qa[k + 1] - qa[k]) @ va[k] / n2 if n2 > 0 else 0.0
                guess = pin.integrate(r.model, q, V[k] * h)
        return TrajectoryStates(Q, V, A, Gs)

    def _close(self, q0, qa, tol=1e-12, max_iter=20):
        """Newton on the closure over the passive joints at actuated positions qa, from q0: (q, J_c at q,
        the QR factors of its passive block)."""
        r, rd = self.robot, self.rd
        q = q0.copy()
        q[r.idx_qa] = qa
        for _ in range(max_iter):
            res, Jc = closure.residual_and_jacobian(r, rd, q)
            Qm, R = np.linalg.qr(Jc[:, r.idx_vp])
            d = np.abs(np.diag(R))
            if d.min() <= 1e-9 * max(d.max(), 1.0):
                kinematics.passive_map(r, Jc)  # raises the library's SingularityError
            if np.abs(res).max(initial=0.0) <= tol:
                return q, Jc, Qm, R
            dv = np.zeros(r.nv)
            dv[r.idx_vp] = -np.linalg.solve(R, Qm.T @ res)
            q = pin.integrate(r.model, q, dv)
        # not converged from the extrapolated guess: the library's robust solver
        q = kinematics.complete_configuration(r, rd, qa, q0)
        Jc = closure.residual_and_jacobian(r, rd, q)[1]
        return (q, Jc, *np.linalg.qr(Jc[:, r.idx_vp]))

    def _maps(self, q, Jc, Qm, R, va, aa):
        """(v, a, G) at q from the closure Jacobian and the QR factors of its passive block."""
        r, rd = self.robot, self.rd
        G = np.zeros((r.nv, r.n_act))
        G[r.idx_va] = np.eye(r.n_act)
        G[r.idx_vp] = -np.linalg.solve(R, Qm.T @ Jc[:, r.idx_va])
        v = G @ va
        a = G @ aa
        a[r.idx_vp] -= np.linalg.solve(R, Qm.T @ closure.drift(r, rd, q, v))
        return v, a, G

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
