"""Whole trajectories at once: task samples -> actuated references, inverse dynamics with closure
forces, the feed-forward of a nominal model, as arrays.

Every function takes a task trajectory and instants (`traj`, `times`), or task samples already taken
(`TaskSamples`), and computes all of them in one call:
- with the robot's registered closed forms where it has them (robot.yaml `closed_forms: {batch:
  "module:function"}`; `function(robot)` returns a solver object or None, see `BatchSolver`), vectorised
  over the samples;
- else with the general solvers, sample by sample, each warm-started from the previous one
  (`trajectories.sample_actuated`, `dynamics.inverse_dynamics_task`, `nominal.feedforward`).

A closed form is used on a robot only after it has reproduced the general solver there, once per robot
object, at a probe state (the home configuration with a generic velocity and acceleration) to a
relative 1e-7 (`closed_form_status` says which was used and why not): a perturbed plant, a variant with
other masses, or a user's robot of another topology falls back to the general path by itself.
Errors are the general path's: a sample that cannot be reached (or is singular) raises the error the
general solver raises there, prefixed by its instant ("at t = 0.25 s: ..."), whichever path ran.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import closure, dynamics, kinematics, nominal
from .errors import InputError, ParallelDynError, UnreachablePoseError
from .trajectories import ActuatedReference, _actuated_loop, _sample, _times

PROBE_RTOL = 1e-7  # closed form vs general solver at the probe state, relative to max(1, |value|)
CHUNK = 10_000  # samples per closed-form call: bounded memory (a million samples would need gigabytes at once)
KINDS = ("actuated_reference", "inverse_dynamics", "actuated_dynamics")


@dataclass
class TaskSamples:
    """Task-space samples: instants t (N,) [s], poses x, velocities xd, accelerations xdd (N, n_task)."""

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray

    def __len__(self):
        return len(self.t)


def samples(robot, traj, times=None) -> TaskSamples:
    """`traj` sampled at `times` (a `trajectories.Trajectory` or any t -> (x, xd, xdd)), or `traj` itself
    when it is a TaskSamples (checked: shapes (N, n_task), finite)."""
    if isinstance(traj, TaskSamples):
        s = traj
        t = _times(s.t, "t")
    else:
        if times is None:
            raise InputError("give the instants `times` [s] at which to sample the trajectory")
        t = _times(times)
        if hasattr(traj, "sample"):
            x, xd, xdd = traj.sample(t)
        else:
            x, xd, xdd = _sample(traj, t)
        s = TaskSamples(t, x, xd, xdd)
    arrays = []
    for name in ("x", "xd", "xdd"):
        a = np.asarray(getattr(s, name), float)
        if a.shape != (len(t), robot.n_task):
            raise InputError(f"task samples {name}: expected shape ({len(t)}, {robot.n_task}) for "
                             f"{list(robot.task_names)}, got {a.shape}")
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if bad.size:
            raise InputError(f"task samples {name}: non-finite value at t = {t[bad[0]]:.6g} s (sample {bad[0]})")
        arrays.append(a)
    return TaskSamples(t, *arrays)


class BatchSolver(Protocol):
    """What a robot's `closed_forms.batch` factory returns (every method optional: absent or None = use the
    general solver). Arrays are stacked over N samples; an error for one sample carries its index as
    `error.index` (else the general path is rerun to find it).

    actuated_reference(x, xd, xdd) -> (qa, va, aa, q): actuated motion (N, n_act), full configurations
        q (N, nq) or None;
    inverse_dynamics(x, xd, xdd) -> (qa, va, aa, tau_a, lam, q): also the actuator efforts (N, n_act)
        and closure forces lam (N, nc) in `dynamics.InverseDynamicsResult`'s convention;
    actuated_dynamics(qa, va, aa, x_guess) -> tau_a: the inverse dynamics at actuated states (the
        feed-forward of this robot as a nominal model), x_guess (N, n_task) the poses near which to
        close the loops.
    """


@dataclass
class TrajectoryDynamics(ActuatedReference):
    """Inverse dynamics along task samples: the reference (t, x, xd, xdd, qa, va, aa, q; q None if the
    closed form gives no full configurations) with the actuator efforts tau_a (N, n_act) [N m or N], the
    closure forces lam (N, nc) (per closure: `closure_forces`) and the method, 'closed form' or 'general'."""

    tau_a: np.ndarray | None = None
    lam: np.ndarray | None = None
    method: str = "general"

    def closure_forces(self, robot) -> dict:
        """{closure name: (N, 3) forces or (N, 6) wrenches [N, N m]} in link1's anchor frame."""
        return {c.spec.name: self.lam[:, c.rows] for c in robot.closures}


# --- closed forms: lookup and probe ---------------------------------------------------------------------
def closed_form_status(robot) -> dict:
    """{kind: 'closed form' | 'general: <reason>'} for each kind of KINDS on this robot (probing once)."""
    return {k: ("closed form" if _closed_form(robot, k) is not None else
                f"general: {robot.derived['closed_form_status'][k][1]}") for k in KINDS}


def _closed_form(robot, kind):
    """The robot's closed-form `kind` if it reproduces the general solver at the probe state, else None."""
    status = robot.derived.setdefault("closed_form_status", {})  # {kind: (method or None, reason)}
    if kind not in status:
        status[kind] = _probe(robot, kind)
    return status[kind][0]


def _solver(robot):
    factory = robot.closed_form("batch")  # the registry gave the robot its entry's (a robot file: none)
    if factory is None:
        return None, "no registered closed form"
    solver = factory(robot)
    return (solver, "") if solver is not None else (None, "its closed forms do not describe this model")


def _probe_state(robot):
    """(x, xd, xdd, qa, va, aa, q, v, a) at the home configuration with a generic motion, by the general solvers."""
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    k = np.arange(robot.n_act)
    va = 0.1 * (1 + k) * (-1.0) ** k
    aa = 0.5 * (1 + k[::-1]) * (-1.0) ** (k + 1)
    G = kinematics.velocity_map(robot, rd, q)
    v = G @ va
    a = kinematics.complete_acceleration(robot, rd, q, v, aa, G)
    Jx = kinematics.task_jacobian(robot, rd, q)
    x = kinematics.task_pose(robot, rd, q)
    xd = Jx @ v
    xdd = Jx @ a + kinematics.task_drift(robot, rd, q, v)
    return rd, x, xd, xdd, va, aa, q, v, a


def _close(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= PROBE_RTOL * max(1.0, float(np.abs(b).max(initial=0)))))


def _probe(robot, kind):
    solver, why = _solver(robot)
    fn = None if solver is None else getattr(solver, kind, None)
    if fn is None:
        return None, why or f"no closed-form {kind}"
    try:
        rd, x, xd, xdd, va, aa, q, v, a = _probe_state(robot)
        X, Xd, Xdd = x[None], xd[None], xdd[None]
        qa = q[robot.idx_qa]
        if kind == "actuated_reference":
            got = fn(X, Xd, Xdd)[:3]
            ok = all(_close(g[0], w) for g, w in zip(got, (qa, va, aa)))
        else:
            ref = dynamics.inverse_dynamics(robot, rd, q, v, a)
            if kind == "inverse_dynamics":
                got = fn(X, Xd, Xdd)
                ok = _close(got[3][0], ref.tau_a) and _close(got[4][0], ref.lam)
            else:
                ok = _close(fn(qa[None], va[None], aa[None], X)[0], ref.tau_a)
    except ParallelDynError as e:
        return None, f"the probe failed ({e})"
    return (fn, "") if ok else (None, "its closed form differs from the general solver on this model")


# --- errors ----------------------------------------------------------------------------------------------
def _reraise(robot, s, e, general_at):
    """Raise the general path's error at the sample the closed form failed at (its instant prepended)."""
    k = getattr(e, "index", None)
    if k is None:
        general_at(None)  # no index: the general path over all samples finds and raises it
        raise e
    general_at(int(k))  # raises the general solver's own error at that sample, if it fails there too
    raise type(e)(f"at t = {s.t[k]:.6g} s: {robot.name}: {e}") from e


def _from_previous(k):
    """The samples the general path reruns to find the error at sample k: k and the one before it (its
    warm start, as in a run over all samples); all of them for k None."""
    return slice(None) if k is None else slice(max(k - 1, 0), k + 1)


def _check_limits(robot, s, Q, idx_q, general_at):
    """The joint limits of the 1-DOF joints at configuration indices idx_q, whose values are Q (N, len(idx_q))."""
    m = robot.model
    lo, hi = m.lowerPositionLimit[idx_q], m.upperPositionLimit[idx_q]
    bad = np.flatnonzero(((Q < lo - 1e-12) | (Q > hi + 1e-12)).any(axis=1))
    if bad.size:
        general_at(int(bad[0]))
        raise UnreachablePoseError(f"at t = {s.t[bad[0]]:.6g} s: {robot.name}: pose {s.x[bad[0]].tolist()} needs "
                                   "joint(s) beyond their limits")


def _one_dof_q(robot):
    m = robot.model
    return np.array([m.joints[j].idx_q for j in range(1, m.njoints) if m.joints[j].nq == 1], int)


def _check_closed_form_limits(robot, s, qa, q, general_at):
    if q is not None:
        idx = _one_dof_q(robot)
        _check_limits(robot, s, q[:, idx], idx, general_at)
        return
    _check_limits(robot, s, qa, robot.idx_qa, general_at)
    reader_joints = [(iq, scale, row) for iq, _, scale, row in robot.task_joint_indices]
    if reader_joints:  # joints read as task coordinates (e.g. a screw): their values follow from x
        idx = np.array([iq for iq, _, _ in reader_joints], int)
        vals = np.column_stack([s.x[:, col] / scale for _, scale, col in reader_joints])
        _check_limits(robot, s, vals, idx, general_at)


# --- the API ----------------------------------------------------------------------------------------------
def actuated_reference(robot, traj, times=None, *, rd=None, q_guess=None, method="auto") -> ActuatedReference:
    """Actuated references (qa, va, aa) of a task trajectory at `times` (or of TaskSamples `traj`), with
    the task samples and, when known, the full configurations q: `trajectories.sample_actuated`'s result,
    all samples at once. method: 'auto' (closed form where it applies), 'general' (sample by sample)."""
    s = samples(robot, traj, times)
    fn = _pick(robot, "actuated_reference", method)

    def general_at(k):
        sel = _from_previous(k)
        t, x, xd, xdd = s.t[sel], s.x[sel], s.xd[sel], s.xdd[sel]
        return _actuated_loop(robot, robot.create_data() if rd is None else rd, t, lambda j: (x[j], xd[j], xdd[j]),
                              q_guess)

    if fn is None:
        return general_at(None)
    try:
        qa, va, aa, q = _chunked(fn, s.x, s.xd, s.xdd)
    except ParallelDynError as e:
        _reraise(robot, s, e, general_at)
    _check_closed_form_limits(robot, s, qa, q, general_at)
    return ActuatedReference(s.t, s.x, s.xd, s.xdd, qa, va, aa, q)


def inverse_dynamics(robot, traj, times=None, *, rd=None, q_guess=None, method="auto") -> TrajectoryDynamics:
    """Inverse dynamics with closure forces along a task trajectory at `times` (or TaskSamples `traj`):
    `dynamics.inverse_dynamics_task` at every sample, all at once (closed form) or sample by sample
    warm-started from the previous solution (general). method: 'auto' or 'general'."""
    s = samples(robot, traj, times)
    fn = _pick(robot, "inverse_dynamics", method)

    def general_at(k):
        data = robot.create_data() if rd is None else rd
        sel = _from_previous(k)
        ks = range(len(s))[sel]
        n = len(ks)
        out = [np.empty((n, robot.n_act)) for _ in range(4)] + [np.empty((n, robot.nc)), np.empty((n, robot.nq))]
        guess = q_guess
        for j, i in enumerate(ks):
            try:
                res = dynamics.inverse_dynamics_task(robot, data, s.x[i], s.xd[i], s.xdd[i], q_guess=guess)
            except ParallelDynError as e:
                raise type(e)(f"at t = {s.t[i]:.6g} s: {e}") from e
            guess = res.q
            for arr, val in zip(out, (res.q[robot.idx_qa], res.v[robot.idx_va], res.a[robot.idx_va], res.tau_a,
                                      res.lam, res.q)):
                arr[j] = val
        qa, va, aa, tau, lam, q = out
        return TrajectoryDynamics(s.t[sel], s.x[sel], s.xd[sel], s.xdd[sel], qa, va, aa, q, tau_a=tau, lam=lam)

    if fn is None:
        return general_at(None)
    try:
        qa, va, aa, tau, lam, q = _chunked(fn, s.x, s.xd, s.xdd)
    except ParallelDynError as e:
        _reraise(robot, s, e, general_at)
    _check_closed_form_limits(robot, s, qa, q, general_at)
    return TrajectoryDynamics(s.t, s.x, s.xd, s.xdd, qa, va, aa, q, tau_a=tau, lam=lam, method="closed form")


def feedforward(model, ref, method="auto") -> np.ndarray:
    """tau_ff (N, n_act) = M0(qa) aa + c0(qa, va) + g0(qa) of a nominal model along a sampled reference
    (`nominal.feedforward`, all samples at once where the model's robot has a closed form). model: a
    `nominal.ClosedChainModel` or anything with `dynamics(qa, va)`; ref: qa, va, aa (N, n_act) and, for the
    closed form, x (N, n_task) (the poses near which its loops close)."""
    robot = getattr(model, "robot", None)
    x = getattr(ref, "x", None)
    fn = None if robot is None or x is None else _pick(robot, "actuated_dynamics", method)
    if fn is None:
        return nominal.feedforward(model, ref)
    qa, va, aa = (np.asarray(getattr(ref, k), float) for k in ("qa", "va", "aa"))
    try:
        return _chunked(fn, qa, va, aa, np.asarray(x, float))
    except ParallelDynError as e:
        t = getattr(ref, "t", None)
        k = getattr(e, "index", None)
        if k is None or t is None:
            return nominal.feedforward(model, ref)  # raises the general path's error, if any
        raise type(e)(f"at t = {t[k]:.6g} s: {robot.name}: {e}") from e


@dataclass
class ActuatedMaps:
    """Velocity and acceleration maps along task samples: t (N,) [s], x, xd (N, n_task), qa, va (N, n_act);
    J (N, n_task, n_act) with xd = J va (spec 01 eq 13), J_inv (N, n_act, n_task) its inverse (pseudo-inverse
    when not square), and Jd_va (N, n_task) = dJ/dt va, so that xdd = J aa + Jd_va; method as in
    TrajectoryDynamics."""

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    qa: np.ndarray
    va: np.ndarray
    J: np.ndarray
    J_inv: np.ndarray
    Jd_va: np.ndarray
    method: str = "general"


def actuated_maps(robot, traj, times=None, *, rd=None, q_guess=None, method="auto") -> ActuatedMaps:
    """The velocity and acceleration maps (`ActuatedMaps`) along a task trajectory at `times` (or TaskSamples
    `traj`; their xdd is not used). Closed form: J^-1 column by column from the closed-form reference (va is
    linear in xd), Jd va = -J aa0 with aa0 the actuated acceleration for xdd = 0. General: J = J_x G per
    sample (`kinematics.actuated_jacobian`) at the configurations of the general reference."""
    s = samples(robot, traj, times)
    zero = TaskSamples(s.t, s.x, s.xd, np.zeros_like(s.xdd))
    fn = _pick(robot, "actuated_reference", method)
    ref = actuated_reference(robot, zero, rd=rd, q_guess=q_guess, method=method)  # the errors, the limits
    if fn is not None:
        n, m = robot.n_task, robot.n_act
        J_inv = np.empty((len(s), m, n))
        for k in range(n):
            e = np.zeros_like(s.xd)
            e[:, k] = 1.0
            J_inv[:, :, k] = _chunked(fn, s.x, e, zero.xdd)[1]
        J = np.linalg.inv(J_inv) if m == n else np.linalg.pinv(J_inv)
        how = "closed form"
    else:
        data = robot.create_data() if rd is None else rd
        J = np.array([kinematics.actuated_jacobian(robot, data, q) for q in ref.q])
        J_inv = np.linalg.inv(J) if robot.n_act == robot.n_task else np.linalg.pinv(J)
        how = "general"
    return ActuatedMaps(s.t, s.x, s.xd, ref.qa, ref.va, J, J_inv, -np.einsum("nij,nj->ni", J, ref.aa), how)


def _chunked(fn, *arrays):
    """fn over the samples CHUNK at a time, results concatenated (None stays None); an error's sample
    index is made global."""
    n = len(arrays[0])
    parts = []
    for start in range(0, n, CHUNK):
        try:
            parts.append(fn(*(a[start:start + CHUNK] for a in arrays)))
        except ParallelDynError as e:
            if getattr(e, "index", None) is not None:
                e.index += start
            raise
    if len(parts) == 1:
        return parts[0]
    if isinstance(parts[0], tuple):
        return tuple(None if p[0] is None else np.concatenate(p) for p in zip(*parts))
    return np.concatenate(parts)


def _pick(robot, kind, method):
    if method not in ("auto", "general"):
        raise InputError(f"method must be 'auto' or 'general', got {method!r}")
    return None if method == "general" else _closed_form(robot, kind)
