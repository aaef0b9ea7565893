# Macro-mini manipulator: example-robot-data's Panda on the Gough-Stewart platform. SI units.
# The hexapod's numbers are models/gough_stewart/params.yaml (spec 02 Table 1); the arm's are in the
# installed example-robot-data panda.urdf (Franka Emika's published inertial model there). Only the
# assembly and the experiment are ours.

mount_xyz:
  value: [0.25, 0.0, -0.385]
  unit: m
  source: "ours: on the top of the platform plate (d_z + plate half thickness, models/gough_stewart), off the TCP post"
  placeholder: true
mount_rpy: {value: [0.0, 0.0, 0.0], unit: rad, source: "ours (arm base axes = platform axes)", placeholder: true}
arm_home:
  value: [0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398]
  unit: rad
  source: "example-robot-data panda.srdf, group_state 'default' (panda_joint1..7)"
finger_home: {value: 0.02, unit: m, source: "ours (half open; the srdf's 0.001 sits on the 0 m limit)", placeholder: true}

# Redundancy resolution and the experiment (read by parallel_dyn.cases.hexapod_panda)
platform_weight:
  value: 1.0
  unit: "1"
  source: "ours: Gauss-Newton gain of the platform-pose task (1 = full step: the platform pose is met exactly)"
  placeholder: true
posture_weight:
  value: 1.0
  unit: "1"
  source: "ours: gain of the posture task (1: the closest actuated posture to home that tasks 1-2 allow)"
  placeholder: true
control_period: {value: 1.0e-3, unit: s, source: "ours (1 kHz, a typical arm controller rate)", placeholder: true}
