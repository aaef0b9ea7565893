"""Reproduction of spec 01 Table 4: L1 vs extended L1 adaptive control of Veloce on a pick-and-place path.

The plant differs from the controllers' model as the real robot does:
- plant = the full model `veloce` (forearm bars with their inertia, two-part plate); the extended
  controller's feed-forward uses the book's simplified model (Assumption 2, eq 28);
- a payload on the plate unknown to the controllers, joint friction (viscous + Coulomb) on the motors
  and on the elbow U joints, incremental encoders with velocity by filtered differences;
- both controllers use the Table 3 parameters.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ... import controllers as ctl, kinematics, metrics, simulation as S, trajectories
from .feedforward import book_feedforward
from ...params import load_params
from ...robot import load

BOOK = {"l1": {"rmsj_deg": 0.1012, "rmsc_mm": 0.4634}, "extended_l1": {"rmsj_deg": 0.0486, "rmsc_mm": 0.195},
        "improvement_pct": {"rmsj": 52.0, "rmsc": 69.7}}


@dataclass
class PlantSetup:
    """Plant-vs-nominal differences [ours: the book gives none of these numbers]."""

    payload_kg: float = 0.25  # on the plate from t = 0, unknown to the controllers
    motor_friction: tuple = (0.05, 0.15)  # (viscous N m s/rad, Coulomb N m) on q1..q4
    elbow_friction: tuple = (0.002, 0.005)  # on the elbow U joints of the 8 bars
    encoder_counts_per_rev: float | None = None  # default: the robot's parameter file
    velocity_cutoff_hz: float = 500.0
    seed: int = 0
    duration: float | None = None  # default: the whole pick-and-place path


def plant_options(robot, setup: PlantSetup, dt):
    p = load_params("veloce")
    cpr = setup.encoder_counts_per_rev or p["encoder_counts_per_rev"]
    elbows = [j for j in robot.model.names if j.endswith("_u1") or j.endswith("_u2")]
    friction = S.Friction.for_robot(robot, actuated=setup.motor_friction, passive=setup.elbow_friction,
                                    passive_joints=elbows)
    return S.SimulationOptions(dt_control=dt, torque_limit=p["actuator_effort"], friction=friction,
                               sensors=S.Sensors(counts_per_rev=cpr, velocity="difference",
                                                 velocity_cutoff_hz=setup.velocity_cutoff_hz),
                               payload=S.Payload(0.0, setup.payload_kg), seed=setup.seed)


def task_errors(robot, log):
    """x_ref - x (N, 4): desired minus actual, as in spec 01 section 12."""
    return kinematics.task_error(robot, log["x_ref"], log["x"])


def run(out_dir=None, setup: PlantSetup | None = None, progress=None) -> dict:
    """Run both controllers; return the Table-4-style summary. Writes logs and figures to out_dir."""
    setup = setup or PlantSetup()
    robot = load("veloce")
    dt = load_params("veloce")["control_period"]
    traj = trajectories.get("veloce", "pick-and-place")
    duration = setup.duration or traj.duration
    times = np.arange(int(round(duration / dt))) * dt
    ref = trajectories.sample_actuated(robot, robot.create_data(), traj, times)
    ref.tau_ff = book_feedforward(ref)
    opts = plant_options(robot, setup, dt)
    logs, out = {}, {}
    for name in ("l1", "extended_l1"):
        c = ctl.create(name, None, robot.n_act, dt, NoModel() if name == "extended_l1" else None)
        cb = None if progress is None else (lambda k, n, name=name: progress(name, k, n))
        log = S.simulate(robot, c, ref, opts, progress=cb)
        logs[name] = log
        e_q = log["qa_ref"] - log["qa"]
        e_x = task_errors(robot, log)
        out[name] = {"rmsj_deg": metrics.rmsj(e_q, unit="deg"), "rmsc_mm": metrics.rmsc(e_x, s_unit="deg"),
                     "rmsc_translation_mm": metrics.rmsc_translation(e_x),
                     "max_tau_Nm": float(np.abs(log["tau"]).max()),
                     "real_time_factor": log.metadata["real_time_factor"]}
    out["improvement_pct"] = {
        k: 100.0 * (out["l1"][m] - out["extended_l1"][m]) / out["l1"][m]
        for k, m in (("rmsj", "rmsj_deg"), ("rmsc", "rmsc_mm"), ("rmsc_translation", "rmsc_translation_mm"))}
    out["setup"] = asdict(setup)
    out["book"] = BOOK
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, log in logs.items():
            log.metadata["study"] = {"name": "veloce-l1", "setup": asdict(setup)}
            log.save(out_dir / f"{name}.npz")
        (out_dir / "summary.json").write_text(json.dumps(out, indent=1))
        from .l1_plots import plot_all
        out["figures"] = [str(p) for p in plot_all(logs, out_dir)]
    return out


class NoModel:
    """Extended L1 here takes its feed-forward from ref.tau_ff (precomputed with the book's model);
    a call to the model in the loop would be a bug."""

    def dynamics(self, qa, va):
        raise RuntimeError("extended_l1 should use the precomputed feed-forward")


def table(out) -> str:
    """Table-4-style text."""
    rows = [("RMSJ [deg]", "rmsj_deg", "rmsj"), ("RMSC [mm, s in deg]", "rmsc_mm", "rmsc"),
            ("RMSC translation [mm]", "rmsc_translation_mm", "rmsc_translation")]
    lines = [f"{'':24}{'L1-AC':>10}{'Ext. L1-AC':>12}{'improvement':>13}   book (L1, ext., impr.)"]
    for label, key, imp in rows:
        book = BOOK["l1"].get(key), BOOK["extended_l1"].get(key), BOOK["improvement_pct"].get(imp)
        btxt = f"{book[0]}, {book[1]}, {book[2]} %" if book[0] is not None else "-"
        lines.append(f"{label:24}{out['l1'][key]:>10.4f}{out['extended_l1'][key]:>12.4f}"
                     f"{out['improvement_pct'][imp]:>12.1f}%   {btxt}")
    return "\n".join(lines)
