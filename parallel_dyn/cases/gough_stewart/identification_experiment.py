"""Experiment `gough-stewart-identification` (issue 25; `parallel-dyn reproduce gough-stewart-identification`
and its report section): the Gough-Stewart platform identified from closed-loop runs of a true robot, checked
against it (`identification.verification`).

The true robot is the registered one with every body's mass and inertia changed by 10-30 %, centres of mass
moved by up to 1 cm, 0.5 kg of rotor inertia on each leg (a ball screw's, reflected) and leg friction of
2-8 N s/m and 1-3 N (ours: the book gives none). Computed torque on the nominal model drives it at the
book's 5 ms control period; the legs' encoders read 1 um, the logged forces carry 0.5 N of noise (0.05 % of
the 1000 N rating). The data chain's cutoff is 40 Hz, a fifth of the sampling rate: at a twentieth (10 Hz)
the closed loop's own content, above 10 Hz, is lost from the forces but not from the model's motion, which
biases the estimate (chi2 / n_b 2.7 on 30 s, 14 % of the base parameters outside 3 sigma); 1 um encoders
leave ~0.02 m/s^2 of acceleration noise at 40 Hz."""
from __future__ import annotations

from ...identification import verification as V
from ...identification.data import Processing

COMMAND = "reproduce"
SPEC = V.Spec(
    robot="gough_stewart",
    truth={"seed": 1, "change": (0.10, 0.30), "com_shift": 0.01, "rotor": 0.5, "viscous": (2.0, 8.0),
           "coulomb": (1.0, 3.0)},
    excitation="identification-excitation", validation="tsai-constant-orientation", tracking="helix",
    controller="computed_torque", tracking_controller="computed_torque", torque_noise=0.5,
    encoder_counts=(2.0 ** 20, 1e6), durations={"fast": (20.0, 5.0, 2.0), "full": (60.0, 20.0, 3.5)},
    processing=Processing(cutoff_hz=40.0))


# the registered experiment's protocol: `parallel-dyn reproduce ...` and the report's section
add_arguments, main, section = V.experiment(SPEC, "out/gough-stewart-identification")
