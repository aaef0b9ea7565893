"""Experiment `veloce-identification` (issue 25; `parallel-dyn reproduce veloce-identification` and its report
section): the Veloce identified from closed-loop runs of a true robot, checked against it
(`identification.verification`).

The true robot is the full-mass Veloce with every body's mass and inertia changed by 10-30 % and centres of
mass moved by up to 1 cm (the arms carry the motors' rotors), and motor friction of 0.02-0.08 N m s/rad and
0.05-0.25 N m (ours). Extended L1 (Table 3) with the book's simplified model as feed-forward drives it at
10 kHz, the velocities by filtered differences (500 Hz) of 20-bit encoders (2^20 counts a revolution, a
direct-drive motor's); the logger records 1 kHz averages of the motor torques with 0.2 N m of noise (0.16 %
of the 127 N m rating), low-passed at 50 Hz.

The veloce-l1 setup's 80 000-count encoders (5000 lines x 16, a placeholder) are too coarse for it (27 s,
measured): their quantisation puts ~0.3 rad/s^2 of noise in the 50 Hz accelerations (estimated), which biases the
estimate (errors in the variables: 18 % of the base parameters outside 3 sigma, chi2 / n_b 1.7, extended L1
1.17 x the true model's error), and the controller's reaction to it, 0.1 N m above 50 Hz in the 1 kHz
averages, is torque the positions cannot show (validation 1.18 sigma). A 25 Hz cutoff removes most of the
bias (2 of 60 outside 3 sigma, tracking 1.002) but not that torque (1.19 sigma)."""
from __future__ import annotations

from ...identification import verification as V
from ...identification.data import Processing

COMMAND = "reproduce"
SPEC = V.Spec(
    robot="veloce",
    truth={"seed": 1, "change": (0.10, 0.30), "com_shift": 0.01, "rotor": 0.0, "viscous": (0.02, 0.08),
           "coulomb": (0.05, 0.25)},
    excitation="identification-excitation", validation="sine", tracking="pick-and-place",
    controller="extended_l1", tracking_controller="extended_l1", torque_noise=0.2, encoder_counts=(2.0 ** 20, 1e6),
    durations={"fast": (27.0, 2.0, 1.6), "full": (90.0, 10.0, 8.0)}, log_every=10,
    processing=Processing(cutoff_hz=50.0))


# the registered experiment's protocol: `parallel-dyn reproduce ...` and the report's section
add_arguments, main, section = V.experiment(SPEC, "out/veloce-identification")
