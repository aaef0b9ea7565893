"""One closed-loop run by names: robot, controller, trajectory (the `parallel-dyn simulate` command)."""
from __future__ import annotations

import numpy as np

from .. import controllers as ctl, kinematics, metrics, registry, simulation as S, trajectories
from ..errors import InputError
from ..nominal import ClosedChainModel, feedforward
from ..robot import load


def run(robot_name: str, controller: str, trajectory: str, duration: float | None = None,
        params: dict | None = None, options: S.SimulationOptions | None = None, progress=None,
        engine: str = "auto"):
    """Simulate `robot_name` (the plant) tracking a named trajectory with a named controller.

    The controller's model is the robot's registered nominal model (default: the robot itself), the
    control period its registered one (default 1 ms). engine: SimulationOptions.engine (when `options`
    is not given). Returns (log, summary dict).
    """
    entry = registry.get(robot_name)
    plant = entry.load()
    dt = entry.control_period or 1e-3
    traj = entry.trajectory(trajectory)
    duration = traj.duration if duration is None else float(duration)
    if not duration > 0:
        raise InputError(f"--duration must be > 0, got {duration}")
    times = np.arange(int(round(duration / dt))) * dt
    ref = trajectories.sample_actuated(plant, plant.create_data(), traj, times)
    cls = ctl.get(controller)
    model = None
    if cls.needs_model:
        model = ClosedChainModel(load(entry.nominal))
        if getattr(cls, "feedforward", False):  # depends on the reference only: compute it once
            ref.tau_ff = feedforward(model, ref)
    c = ctl.create(controller, params, plant.n_act, dt, model)
    # integrate at <= 0.125 ms whatever the control period (the step the book robots' studies
    # validated: halving it changes their IAE/RMS by < 1 %)
    opts = options or S.SimulationOptions(dt_control=dt, substeps=max(1, int(np.ceil(dt / 1.25e-4 - 1e-9))),
                                          engine=engine)
    log = S.simulate(plant, c, ref, opts, progress=progress)
    return log, summary(plant, log)


def summary(plant, log) -> dict:
    e_q = log["qa_ref"] - log["qa"]
    e_x = kinematics.task_error(plant, log["x_ref"], log["x"])
    return {"robot": plant.name, "controller": log.metadata["controller"], "duration_s": float(len(log.t) * log.metadata["options"]["log_every"] * log.metadata["options"]["dt_control"]),
            "rms_joint_error": metrics.rms(e_q).tolist(), "max_joint_error": metrics.max_abs(e_q).tolist(),
            "rms_task_error": metrics.rms(e_x).tolist(), "iae_task": metrics.iae(log.t, e_x).per_component.tolist(),
            "max_task_error": metrics.max_abs(e_x).tolist(),
            "rms_effort": metrics.control_effort(log.t, log["tau"]).rms.tolist(),
            "task_names": list(plant.task_names), "actuated_joints": list(plant.actuated_joints),
            "real_time_factor": log.metadata["real_time_factor"], "engine": log.metadata["engine"]}
