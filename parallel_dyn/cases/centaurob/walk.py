"""The planned walk simulated with the constrained dynamics.

Plant: the phase view of every plan segment (`Centaurob.view`: the struts' spherical closures and a
weld of each stance foot at its planned pose), `dynamics.forward_dynamics` (Pinocchio's
`constraintDynamics`, Baumgarte-stabilised) and semi-implicit Euler; a phase switch is a change of the
active closures: at touchdown the swing foot is welded at its planned foothold, at lift-off its weld
is removed. The state (q, v) runs on across the switches (one Pinocchio model for all phases).

Control, per leg in leg space (law "leg_ctc", the default): each leg is a hexapod whose base is the
hip and whose platform is its foot (the core's `hexapod`: leg IK, inverse Jacobian J, statics). The
pose error e of the foot in the hip frame (planned minus measured: position, rotation vector) and its
rate J^-1 (ldot_ref - ldot) give the leg's task-space computed torque
    F = Lambda (omega^2 e + 2 zeta omega edot),     f_leg = f_ff,leg + J^-T F,
with Lambda the composite rigid-body inertia (Pinocchio) of the bodies the leg moves, about its foot's
origin in the hip-aligned frame (the swing foot with its six rods; for a stance leg every body but the
stance feet and their rods, halved in double support where both legs carry the hip), and
f_ff the plan's quasi-static strut forces (the model's gravity and load terms: at the gait's speeds the
acceleration terms are below 0.1 % of them). Law "strut_pd": f = f_ff + Kp (l_ref - l) + Kd (ldot_ref - ldot)
per strut. Forces are saturated at `strut_force_max`. In double support f_ff moves the load from one
foot to the other along the shift (a blend of the two single-support equilibria, itself an
equilibrium), so that it is continuous at lift-off and touchdown.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ... import dynamics as D, hexapod
from ...errors import InputError
from . import statics
from .gait import Plan
from .model import LEGS, Centaurob

BAUMGARTE = (400.0, 40.0)  # (Kp [1/s^2], Kd [1/s]) of the closure drift correction (welds and struts)
N_RODS = 6  # struts per leg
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
        views = {}  # the stance feet stand still through a segment: one view per stance set
        for j, i in enumerate(idx):
            q = plan.q[i]
            feet = {leg: c.foot_pose(q, leg) for leg in LEGS}
            w = j / max(len(idx) - 1, 1)  # 0 at touchdown, 1 at lift-off: continuous at both
            f = np.zeros(c.robot.n_act)
            for st, wt in ((ends[0], 1 - w), (ends[1], w)):
                if wt == 0:
                    continue
                st = st if st is not None else stance  # the first / last shift: the minimum-norm forces
                if st not in views:
                    views[st] = c.view(st, feet)
                view = views[st]
                if st not in rds:  # one RobotData per phase: the closures' datas do not depend on the poses
                    rds[st] = view.create_data()
                rd = rds[st]
                f += wt * statics.strut_forces(view, rd, q)[0]
            F[i] = f
    return F


class LegCTC:
    """The per-leg task-space computed-torque law (module docstring), with the leg's inertia Lambda
    the composite rigid-body inertia (Pinocchio) of the bodies the leg moves, about its foot's origin
    in the hip-aligned frame: the plan's samples, updated at each sample."""

    def __init__(self, plan: Plan, c: Centaurob, omega: float, zeta: float):
        self.c = c
        self.kp, self.kd = omega ** 2, 2 * zeta * omega
        m = c.robot.model
        self.rd = c.robot.create_data()
        jid = lambda name: m.getJointId(name)  # noqa: E731
        self.foot_joint = {leg: jid(f"foot{leg}_free") for leg in LEGS}
        self.rods = {leg: [jid(f"{leg}{i}_l") for i in range(1, N_RODS + 1)] for leg in LEGS}
        self.rel = {leg: [c.hip_pose(q).actInv(c.foot_pose(q, leg)) for q in plan.q] for leg in LEGS}
        self.cache = {}

    def inertia(self, q, leg, stance):
        """6x6 [linear; angular] inertia moved by `leg`: its foot and rods when it swings; when it stands,
        every body but the stance feet and their rods (the hip, the cylinders, a swinging leg)."""
        c, m, d = self.c, self.c.robot.model, self.rd.data
        pin.forwardKinematics(m, d, q)
        group = lambda legs: {j for lg in legs for j in (self.foot_joint[lg], *self.rods[lg])}  # noqa: E731
        swing = leg not in stance
        F = pin.SE3(c.hip_pose(q).rotation, c.foot_pose(q, leg).translation)
        Y = pin.Inertia.Zero()
        for j in range(1, m.njoints):
            if (j in group([leg])) if swing else (j not in group(stance)):
                Y += F.actInv(d.oMi[j]).act(m.inertias[j])
        return Y.matrix()

    def __call__(self, q, l_err_rate, i0, i1, s, stance):
        c = self.c
        hip = c.hip_pose(q)
        out = np.zeros(c.robot.n_act)
        for leg in LEGS:
            swing = leg not in stance
            key = (i0, leg, swing, len(stance))
            if key not in self.cache:  # the inertia changes slowly: once per plan sample
                self.cache = {k: v for k, v in self.cache.items() if k[0] >= i0 - 1}
                self.cache[key] = self.inertia(q, leg, stance) / (1 if swing else len(stance))
            rel = hip.actInv(c.foot_pose(q, leg))
            R0, R1 = self.rel[leg][i0], self.rel[leg][i1]
            p_d = (1 - s) * R0.translation + s * R1.translation
            R_d = R0.rotation @ pin.exp3(s * pin.log3(R0.rotation.T @ R1.rotation))
            J = hexapod.inverse_jacobian(c.hip_points[leg], c.foot_points[leg], rel.translation, rel.rotation)
            idx = c.strut_index[leg]
            e = np.r_[p_d - rel.translation, pin.log3(R_d @ rel.rotation.T)]
            edot = np.linalg.solve(J, l_err_rate[idx])
            out[idx] = hexapod.leg_forces(J, self.cache[key] @ (self.kp * e + self.kd * edot))
        return out


def simulate(plan: Plan, c: Centaurob | None = None, dt: float = 1e-3, law: str = "leg_ctc",
             Kp: float | None = None, Kd: float | None = None, record_dt: float = 0.05,
             duration: float | None = None, progress=None) -> WalkResult:
    """Simulate `plan` (optionally its first `duration` seconds) at step dt [s] with the control law
    `law` ("leg_ctc": omega, zeta = the params' ctc_omega [rad/s], ctc_zeta; "strut_pd": Kp [N/m],
    Kd [N s/m], default the params' Kp_strut, Kd_strut)."""
    if law not in ("leg_ctc", "strut_pd"):
        raise InputError(f"walk.simulate: law {law!r}; use 'leg_ctc' or 'strut_pd'")
    for name, val in (("dt", dt), ("duration", duration), ("record_dt", record_dt)):
        if val is not None and not (np.isfinite(val) and val > 0):
            raise InputError(f"walk.simulate: {name} = {val!r} must be a positive number of seconds")
    c = c or Centaurob()
    p = c.p
    Kp = p["Kp_strut"] if Kp is None else Kp
    Kd = p["Kd_strut"] if Kd is None else Kd
    ctc = LegCTC(plan, c, p["ctc_omega"], p["ctc_zeta"]) if law == "leg_ctc" else None
    fmax = p["strut_force_max"]
    r = c.robot
    F = feedforward(plan, c)
    seg_of = np.searchsorted([sg[0] for sg in plan.segments], plan.t + 1e-9, side="right") - 1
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
    seg_k, view, view_stance, rd = -1, None, (), None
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
        # the feed-forward holds within a phase: a swing foot takes no load before its weld is on
        f = F[i0] if seg_of[i1] != seg_of[i0] else (1 - s) * F[i0] + s * F[i1]
        if ctc is None:
            f = f + Kp * (l_ref - q[r.idx_qa]) + Kd * (ld_ref - v[r.idx_va])
        else:
            f = f + ctc(q, ld_ref - v[r.idx_va], i0, i1, s, view_stance)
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
