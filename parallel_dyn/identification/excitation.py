"""Excitation trajectories: a finite Fourier series (trajectories.fourier, Swevers et al. 1997) whose
stacked base regressor is well conditioned, within the robot's limits and away from singularities.

The series is in the robot's task coordinates about its home pose (or a given centre) (what a trajectory file holds and
`simulate --trajectory-file` follows; for a fully parallel robot, n_task = n_act, the actuated motion
follows one to one through the inverse kinematics). Over a coarse grid of one period the cost is

    log cond(W_b) + w sum (violations / limit)^2

with W_b the column-normalised base regressor (`estimation.condition`), the violations those of the
actuated position, velocity and effort limits (efforts: the nominal standard parameters times the
regressor, the closed-chain inverse dynamics) and of the conditioning of the kinematics
(`kinematics.singularity_measures`, each type above `max_cond`, or above twice its value at the home pose
where that is higher: in SI units a robot's cond(J) can exceed 50 everywhere, as a tool angle's column of
8 mm/rad keeps a pick-and-place robot's above 250). Nelder-Mead from a seeded initial guess and a few random restarts
(scipy.optimize).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import batch, closure, kinematics, trajectories
from ..errors import ParallelDynError
from .estimation import condition
from .model import IdentificationModel


@dataclass
class Excitation:
    """The optimised series: center (n,), a, b (n, H), omega [rad/s]; cond and cond_initial: the condition
    number of the grid's stacked base regressor for it and for the initial guess; violation: its penalty
    (0: within every limit)."""

    center: np.ndarray
    a: np.ndarray
    b: np.ndarray
    omega: float
    cond: float
    cond_initial: float
    violation: float
    evaluations: int

    def trajectory(self, name="excite"):
        return trajectories.fourier(self.center, self.a, self.b, self.omega, name=name)

    def yaml(self, name="excite") -> str:
        def rows(m):
            return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in m) + "]"
        return (f"name: {name}\n# parallel-dyn excite: cond {self.cond:.4g} (initial guess {self.cond_initial:.4g})\n"
                f"fourier:\n  center: [{', '.join(repr(float(v)) for v in self.center)}]\n"
                f"  a: {rows(self.a)}\n  b: {rows(self.b)}\n  omega: {self.omega!r}\n")


class ExcitationCost:
    """The cost (module doc) of coefficients z = (a, b) flattened, on `grid` instants of one period."""

    def __init__(self, robot, duration: float, harmonics: int = 3, grid: int = 30, max_cond: float = 50.0,
                 weight: float = 100.0, center=None):
        self.robot, self.H, self.w = robot, int(harmonics), 2 * np.pi / float(duration)
        self.model = IdentificationModel(robot)
        self.basis = self.model.base_parameters()
        self.theta = self.model.standard()
        self.rd = robot.create_data()
        self.center = (kinematics.task_pose(robot, self.rd, robot.q_home) if center is None else
                       np.asarray(center, float).reshape(robot.n_task))
        grid = max(int(grid), -(-3 * self.basis.rank // robot.n_act))  # rows: 3 x the base parameters at least
        self.times = np.arange(grid) * float(duration) / grid
        m, ia, iv = robot.model, robot.idx_qa, robot.idx_va
        self.lo, self.hi = m.lowerPositionLimit[ia], m.upperPositionLimit[ia]
        self.vmax, self.fmax = m.velocityLimit[iv], m.effortLimit[iv]
        home = kinematics.singularity_measures(robot, self.rd, closure.solve_closure(robot, self.rd, robot.q_home))
        self.max_cond = np.maximum(max_cond, 2.0 * np.array([home["cond_passive"], home["cond_actuated_scaled"]]))
        self.weight = weight
        self.evaluations = 0

    def split(self, z):
        n = self.center.size
        z = np.asarray(z, float).reshape(2, n, self.H)
        return z[0], z[1]

    def evaluate(self, z):
        """(cond, violation) of coefficients z; (inf, inf) where the motion leaves the reachable set."""
        self.evaluations += 1
        a, b = self.split(z)
        traj = trajectories.fourier(self.center, a, b, self.w)
        try:
            ref = batch.actuated_reference(self.robot, traj, self.times)
            st = self.model.states(ref.qa, ref.va, ref.aa)
            W, _ = self.model.observation(st)
            cond = condition(W[:, self.basis.index] @ np.eye(self.basis.rank))
            sing = np.max([[s["cond_passive"], s["cond_actuated_scaled"]] for s in
                           (kinematics.singularity_measures(self.robot, self.rd, q) for q in st.q[::3])], axis=0)
        except (ParallelDynError, np.linalg.LinAlgError, ValueError):
            return np.inf, np.inf
        tau = (W @ self.theta).reshape(-1, self.robot.n_act)
        span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
        v = [np.maximum(self.lo - ref.qa, 0) / span, np.maximum(ref.qa - self.hi, 0) / span]
        if np.isfinite(self.vmax).all() and (self.vmax > 0).all():
            v.append(np.maximum(np.abs(ref.va) - self.vmax, 0) / self.vmax)
        if np.isfinite(self.fmax).all() and (self.fmax > 0).all():
            v.append(np.maximum(np.abs(tau) - self.fmax, 0) / self.fmax)
        v.append(np.maximum(sing - self.max_cond, 0.0) / self.max_cond)
        return cond, float(sum(np.sum(x ** 2) for x in v))

    def __call__(self, z):
        cond, viol = self.evaluate(z)
        return 1e6 if not np.isfinite(cond) else float(np.log(cond) + self.weight * viol)


def excite(robot, duration: float, harmonics: int = 3, amplitude=0.05, restarts: int = 2,
           max_evaluations: int = 300, seed: int = 0, grid: int = 30, center=None) -> Excitation:
    """The excitation series (module doc) of one period `duration` [s] with `harmonics` harmonics:
    amplitude [task units / s]: the scale of the initial and restart coefficients (velocity amplitudes), a
    scalar or one per task coordinate (metres and radians differ: a tool angle needs radians per second where
    a position takes centimetres); restarts: random restarts besides the seeded initial guess, each with
    max_evaluations Nelder-Mead steps; center (n_task,): the series' mean pose (default: the home pose's; the
    middle of the range the robot works in, where that is elsewhere)."""
    from scipy.optimize import minimize  # scipy: 0.3-0.6 s to import, only the identification needs it
    cost = ExcitationCost(robot, duration, harmonics, grid, center=center)
    rng = np.random.default_rng(seed)
    n = 2 * cost.center.size * cost.H
    scale = np.broadcast_to(np.asarray(amplitude, float)[..., None], (cost.center.size, cost.H))
    scale = np.concatenate([scale.ravel(), scale.ravel()])  # a's then b's, coordinate by coordinate
    z0 = scale * rng.uniform(-1, 1, n)
    cond0, _ = cost.evaluate(z0)
    best = (np.log(cond0) if np.isfinite(cond0) else 1e6, z0)
    for start in [z0] + [scale * rng.uniform(-1, 1, n) for _ in range(restarts)]:
        sol = minimize(cost, start, method="Nelder-Mead",
                       options={"maxfev": max_evaluations, "initial_simplex": None, "adaptive": True})
        if sol.fun < best[0]:
            best = (sol.fun, sol.x)
    cond, viol = cost.evaluate(best[1])
    a, b = cost.split(best[1])
    return Excitation(cost.center, a, b, cost.w, cond, cond0, viol, cost.evaluations)
