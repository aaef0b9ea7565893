"""The planned walk simulated with the constrained dynamics.

Plant: the phase view of every plan segment (`Centaurob.view`: the struts' spherical closures and a
weld of each stance foot at its planned pose), `dynamics.forward_dynamics` (Pinocchio's
`constraintDynamics`, Baumgarte-stabilised) and semi-implicit Euler; a phase switch is a change of the
active closures: at touchdown the swing foot is welded at its planned foothold, at lift-off its weld
is removed. The state (q, v) runs on across the switches (one Pinocchio model for all phases).

Control, in leg space (one law per strut, the struts of a leg as a hexapod between the hip and its
foot): f = f_ff + Kp (l_ref - l) + Kd (ldot_ref - ldot), saturated at `strut_force_max`, with l_ref
the plan's strut lengths (the core's `hexapod` leg IK of the planned hip and foot poses) and f_ff the
plan's quasi-static strut forces (the computed-torque feed-forward of the planned motion). In double
support f_ff moves the load from one foot to the other along the shift (a blend of the two single-
support equilibria, itself an equilibrium), so that it is continuous at lift-off and touchdown.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ... import dynamics as D
from . import statics
from .gait import Plan
from .model import LEGS, Centaurob

BAUMGARTE = (400.0, 40.0)  # (Kp [1/s^2], Kd [1/s]) of the closure drift correction (welds and struts)
MAX_ERROR_MM = 5.0  # a walk whose strut tracking error stays below this is "completed"


@dataclass
class WalkResult:
    """Samples every `record_dt`: t (N,), q (N, nq), strut lengths l and references l_ref (N, 12) [m],
    commanded strut forces f (N, 12) [N], CoG (N, 3), the margin of the CoG's projection in the planned
    support polygon (N,) [m]; touchdown errors [mm] (foot position at the switch - planned foothold)."""

    t: np.ndarray
    q: np.ndarray
    l: np.ndarray
    l_ref: np.ndarray
    f: np.ndarray
    cog: np.ndarray
    margin: np.ndarray
    touchdown_errors_mm: list = field(default_factory=list)
    diverged: str | None = None

    @property
    def max_tracking_error_mm(self) -> float:
        return float(1e3 * np.abs(self.l - self.l_ref).max())

    @property
    def completed(self) -> bool:
        return self.diverged is None and self.max_tracking_error_mm <= MAX_ERROR_MM


def feedforward(plan: Plan, c: Centaurob) -> np.ndarray:
    """Quasi-static strut forces (N, 12) [N] along the plan: the unique ones in single support; in
    double support a blend from the previous phase's stance foot carrying the robot to the next one's."""
    F = np.empty((len(plan.t), c.robot.n_act))
    rds = {}
    for k, (t0, t1, stance, _) in enumerate(plan.segments):
        idx = np.flatnonzero((plan.t >= t0 - 1e-9) & (plan.t < t1 - 1e-9))
        if len(stance) == 1:
            ends = (stance, stance)
        else:
            prev = plan.segments[k - 1][2] if k > 0 else None
            nxt = plan.segments[k + 1][2] if k + 1 < len(plan.segments) else None
            ends = (prev, nxt)
        for j, i in enumerate(idx):
            q = plan.q[i]
            feet = {leg: c.foot_pose(q, leg) for leg in LEGS}
            w = (j + 1) / len(idx)
            f = np.zeros(c.robot.n_act)
            for st, wt in ((ends[0], 1 - w), (ends[1], w)):
                if wt == 0:
                    continue
                st = st if st is not None else stance  # the first / last shift: the minimum-norm forces
                view = c.view(st, feet)
                if st not in rds:  # one RobotData per phase: the closures' datas do not depend on the poses
                    rds[st] = view.create_data()
                rd = rds[st]
                f += wt * statics.strut_forces(view, rd, q)[0]
            F[i] = f
    return F


def simulate(plan: Plan, c: Centaurob | None = None, dt: float = 1e-3, Kp: float | None = None,
             Kd: float | None = None, record_dt: float = 0.05, duration: float | None = None,
             progress=None) -> WalkResult:
    """Simulate `plan` (optionally its first `duration` seconds) at step dt [s]; gains default to the
    params' Kp_strut [N/m], Kd_strut [N s/m]."""
    c = c or Centaurob()
    p = c.p
    Kp = p["Kp_strut"] if Kp is None else Kp
    Kd = p["Kd_strut"] if Kd is None else Kd
    fmax = p["strut_force_max"]
    r = c.robot
    F = feedforward(plan, c)
    L = plan.strut_lengths
    Ld = np.gradient(L, plan.t, axis=0)
    T_end = plan.duration if duration is None else min(duration, plan.duration)
    settings = D.ForwardDynamicsSettings(*BAUMGARTE)
    q, v = plan.q[0].copy(), np.zeros(r.nv)
    n = int(round(T_end / dt))
    every = max(1, int(round(record_dt / dt)))
    out = {k: [] for k in ("t", "q", "l", "l_ref", "f", "cog", "margin")}
    rec = r.create_data()
    touchdown = []
    seg_k, view, rd = -1, None, None
    diverged = None
    for step in range(n + 1):
        t = step * dt
        while seg_k + 1 < len(plan.segments) and t >= plan.segments[seg_k + 1][0] - 1e-12:
            seg_k += 1
            _, _, stance, poses = plan.segments[seg_k]
            new = [leg for leg in stance if view is None or leg not in view_stance]
            for leg in new if view is not None else []:
                touchdown.append(1e3 * float(np.linalg.norm(c.foot_pose(q, leg).translation - poses[leg].translation)))
            view = c.view(stance, poses)
            view_stance = stance
            rd = view.create_data()
            D.setup_forward_dynamics(view, rd, settings)
        x = min(t / plan.params.dt, len(plan.t) - 1.0)
        i0 = int(np.floor(x))
        i1 = min(i0 + 1, len(plan.t) - 1)
        s = x - i0
        l_ref = (1 - s) * L[i0] + s * L[i1]
        ld_ref = (1 - s) * Ld[i0] + s * Ld[i1]
        f = (1 - s) * F[i0] + s * F[i1] + Kp * (l_ref - q[r.idx_qa]) + Kd * (ld_ref - v[r.idx_va])
        f = np.clip(f, -fmax, fmax)
        if step % every == 0:
            cog = statics.centre_of_mass(r, rec, q)
            poly = plan.polygons[min(int(round(x)), len(plan.t) - 1)]
            for key, val in (("t", t), ("q", q.copy()), ("l", q[r.idx_qa].copy()), ("l_ref", l_ref), ("f", f),
                             ("cog", cog), ("margin", statics.margin(poly, cog[:2]))):
                out[key].append(val)
            if progress:
                progress(step, n)
        if step == n:
            break
        a = D.forward_dynamics(view, rd, q, v, r.S.T @ f)
        v = v + dt * a
        q = pin.integrate(r.model, q, v * dt)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))) or np.abs(v).max() > 1e3:
            diverged = f"non-finite or exploding state at t = {t + dt:.4f} s"
            break
    res = WalkResult(*(np.array(out[k]) for k in ("t", "q", "l", "l_ref", "f", "cog", "margin")),
                     touchdown_errors_mm=touchdown, diverged=diverged)
    return res
