"""Offline identification of closed-chain robots: dynamic parameters from logged motion and efforts
(IDIM-LS / IDIM-WLS on the closed-chain model, base parameters by pivoted QR, physically consistent
estimates), excitation trajectories, and kinematic calibration of U-P-S robots from external pose
measurements.

    model = IdentificationModel(robot)              # tau_a = Y(q, v, a) theta (model.py)
    result = identify(robot, [recording, ...])      # processing (data.py), estimation (estimation.py)
    result = identify(robot, recs, consistent=True) # physically consistent standard parameters (consistent.py)
    result.validate(other_recording)                # measured vs predicted efforts
    write_robot(robot, result.model, result.standard, "identified.urdf")   # robot_file.py

    ParameterModel(model, result.estimate.theta, result.basis.index)  # a controllers' model of them (control.py)

`parallel-dyn identify` is the command (commands.py); `simulate` has the workflow's options; `parallel-dyn
excite` the excitation (excitation.py). verification.py checks the whole chain against a known truth
(truth.py: a perturbed robot with friction) in closed loop, for the case packages' experiments; timing.py
times it for their `parallel-dyn bench` benchmarks.
"""
from __future__ import annotations

from .consistent import Consistent, consistent_standard
from .data import Processed, Processing, Recording, from_log, process, read, with_torque_noise
from .estimation import Estimate, Validation, least_squares, observations, validate
from .model import IdentificationModel, TrajectoryStates
from .pipeline import Identification, changeable, identify, nearest_standard, one_blas_thread
from .robot_file import write_robot

__all__ = ["IdentificationModel", "TrajectoryStates", "Recording", "Processing", "Processed", "Estimate",
           "Validation", "Identification", "identify", "process", "read", "from_log", "with_torque_noise",
           "least_squares", "observations", "validate", "nearest_standard", "one_blas_thread", "changeable",
           "write_robot", "Consistent", "consistent_standard"]
