"""Offline identification of closed-chain robots: dynamic parameters from logged motion and efforts
(IDIM-LS / IDIM-WLS on the closed-chain model, base parameters by pivoted QR, physically consistent
estimates), excitation trajectories, and kinematic calibration of U-P-S robots from external pose
measurements.

    model = IdentificationModel(robot)              # tau_a = Y(q, v, a) theta (model.py)
    result = identify(robot, [recording, ...])      # processing (data.py), estimation (estimation.py)
    result = identify(robot, recs, consistent=True) # physically consistent standard parameters (consistent.py)
    result.validate(other_recording)                # measured vs predicted efforts
    write_robot(robot, result.model, result.standard, "identified.urdf")   # robot_file.py

    legs = ups_legs(robot)                          # calibration.py: a U-P-S robot's nominal geometry
    cal = calibrate(legs, read_measurements("M.csv", legs))   # a_i, d_i, leg offsets from readings + poses
    write_calibrated(legs, cal.geometry, "calibrated.urdf")
    p = plan(legs, 50)                              # measurement poses chosen by observability (O1)

    ParameterModel(model, result.estimate.theta, result.basis.index)  # a controllers' model of them (control.py)

`parallel-dyn identify`, `excite` (excitation.py) and `calibrate` are the commands (commands.py); `simulate`
has the identification workflow's options. verification.py checks the whole chain against a known truth
(truth.py: a perturbed robot with friction) in closed loop, for the case packages' experiments; timing.py
times it for their `parallel-dyn bench` benchmarks.
"""
from __future__ import annotations

from .calibration import (Calibration, Geometry, Measurements, Noise, Observability, Plan, UpsLegs, calibrate,
                          ik_residual, observability, plan, read_measurements, synthesize, true_geometry, ups_legs,
                          write_calibrated, write_poses)
from .consistent import Consistent, consistent_standard
from .data import Processed, Processing, Recording, from_log, process, read, with_torque_noise
from .estimation import Estimate, Validation, least_squares, observations, validate
from .model import IdentificationModel, TrajectoryStates
from .pipeline import Identification, changeable, identify, nearest_standard, one_blas_thread
from .robot_file import write_robot

__all__ = ["IdentificationModel", "TrajectoryStates", "Recording", "Processing", "Processed", "Estimate",
           "Validation", "Identification", "identify", "process", "read", "from_log", "with_torque_noise",
           "least_squares", "observations", "validate", "nearest_standard", "one_blas_thread", "changeable",
           "write_robot", "Consistent", "consistent_standard", "Calibration", "Geometry", "Measurements", "Noise",
           "Observability", "Plan", "UpsLegs", "calibrate", "ik_residual", "observability", "plan",
           "read_measurements", "synthesize", "true_geometry", "ups_legs", "write_calibrated", "write_poses"]
