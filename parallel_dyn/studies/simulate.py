"""One closed-loop run by names: robot, controller, trajectory (the `parallel-dyn simulate` command)."""
from __future__ import annotations

import numpy as np

from .. import batch, controllers as ctl, kinematics, metrics, registry, simulation as S
from ..errors import InputError
from ..nominal import ClosedChainModel
from ..registry import load


def run(robot_name: str, controller: str, trajectory: str, duration: float | None = None,
        params: dict | None = None, options: S.SimulationOptions | None = None, progress=None,
        engine: str = "auto", plant: str = "auto"):
    """Simulate `robot_name` (the plant) tracking a named trajectory with a named controller.

    The controller's model is the robot's registered nominal model (default: the robot itself), the
    control period its registered one (default 1 ms). engine, plant: SimulationOptions.engine and .plant
    (when `options` is not given). Returns (log, summary dict).
    """
    entry = registry.get(robot_name)
    if not entry.plant:
        raise InputError(f"robot {entry.name!r} is a nominal model only (robot.yaml: plant: false): simulate the "
                         f"plant {entry.base!r}, whose controllers use it as their model")
    robot = entry.load()
    dt = entry.control_period or 1e-3
    traj = entry.trajectory(trajectory)
    duration = traj.duration if duration is None else float(duration)
    times = np.arange(control_periods(duration, dt)) * dt
    ref = batch.actuated_reference(robot, traj, times)  # the robot's closed forms where it has them
    cls = ctl.get(controller)
    model = None
    if cls.needs_model:
        model = ClosedChainModel(load(entry.nominal))
        if getattr(cls, "feedforward", False):  # depends on the reference only: compute it once
            ref.tau_ff = batch.feedforward(model, ref)
    c = ctl.create(controller, params, robot.n_act, dt, model)
    # integrate at <= 0.125 ms whatever the control period (the step the book robots' studies
    # validated: halving it changes their IAE/RMS by < 1 %)
    opts = options or S.SimulationOptions(dt_control=dt, substeps=max(1, int(np.ceil(dt / 1.25e-4 - 1e-9))),
                                          engine=engine, plant=plant)
    log = S.simulate(robot, c, ref, opts, progress=progress)
    return log, summary(robot, log)


# The log holds every period (q, v and a dozen signals): 10^7 periods are gigabytes already.
MAX_PERIODS = 10_000_000


def control_periods(duration: float, dt: float) -> int:
    """The number of control periods of `duration` [s] at period `dt` [s]; InputError unless the
    duration is finite, >= 2 periods and <= MAX_PERIODS periods."""
    if not np.isfinite(duration) or not duration > 0:
        raise InputError(f"--duration must be a finite number of seconds > 0, got {duration}")
    n = int(round(duration / dt))
    if n < 2:
        raise InputError(f"--duration {duration:g} s is shorter than two control periods of {dt:g} s")
    if n > MAX_PERIODS:
        raise InputError(f"--duration {duration:g} s is {n:.3g} control periods of {dt:g} s; the limit is "
                         f"{MAX_PERIODS:.0e} ({MAX_PERIODS * dt:g} s)")
    return n


def summary(plant, log) -> dict:
    e_q = log["qa_ref"] - log["qa"]
    e_x = kinematics.task_error(plant, log["x_ref"], log["x"])
    return {"robot": plant.name, "controller": log.metadata["controller"], "duration_s": float(len(log.t) * log.metadata["options"]["log_every"] * log.metadata["options"]["dt_control"]),
            "rms_joint_error": metrics.rms(e_q).tolist(), "max_joint_error": metrics.max_abs(e_q).tolist(),
            "rms_task_error": metrics.rms(e_x).tolist(), "iae_task": metrics.iae(log.t, e_x).per_component.tolist(),
            "max_task_error": metrics.max_abs(e_x).tolist(),
            "rms_effort": metrics.control_effort(log.t, log["tau"]).rms.tolist(),
            "task_names": list(plant.task_names), "actuated_joints": list(plant.actuated_joints),
            "real_time_factor": log.metadata["real_time_factor"], "engine": log.metadata["engine"],
            "plant": log.metadata["plant"]}
