"""One closed-loop run by names: robot, controller, trajectory (the `parallel-dyn simulate` command)."""
from __future__ import annotations

import numpy as np

from .. import controllers as ctl, kinematics, metrics, simulation as S, trajectories
from ..errors import InputError
from ..nominal import ClosedChainModel, feedforward
from ..params import load_params
from ..robot import load, normalize_name


def run(robot_name: str, controller: str, trajectory: str, duration: float | None = None,
        params: dict | None = None, options: S.SimulationOptions | None = None, progress=None,
        engine: str = "auto"):
    """Simulate `robot_name` (the plant) tracking a named trajectory with a named controller.

    The controller's model is the robot's `nominal_model` (params file) or the robot itself. The
    control period comes from the params file (`control_period`). engine: SimulationOptions.engine
    (when `options` is not given). Returns (log, summary dict).
    """
    plant = load(robot_name)
    p = load_params(robot_name)
    dt = float(p.get("control_period", 1e-3))
    traj = trajectories.get(robot_name, trajectory)
    duration = traj.duration if duration is None else float(duration)
    if not duration > 0:
        raise InputError(f"--duration must be > 0, got {duration}")
    times = np.arange(int(round(duration / dt))) * dt
    ref = trajectories.sample_actuated(plant, plant.create_data(), traj, times)
    cls = ctl.get(controller)
    model = None
    if cls.needs_model:
        model = ClosedChainModel(load(p.get("nominal_model", normalize_name(robot_name))))
        if getattr(cls, "feedforward", False):  # depends on the reference only: compute it once
            ref.tau_ff = feedforward(model, ref)
    c = ctl.create(controller, params, plant.n_act, dt, model)
    # integrate at <= 0.125 ms whatever the control period (the step the Veloce and Gough-Stewart
    # studies validated: halving it changes their IAE/RMS by < 1 %)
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
