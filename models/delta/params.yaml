# 3-arm Delta robot with parallelogram forearms (the test mechanism of the Pinocchio notes, 1a). SI units.
# Arms and bars are uniform rods: CM at mid-length, transverse inertia m * length^2 / 12 (computed in the
# xacro); only their small axial inertias are numbers here. Bars of forearm i sit at +-w along v_i.
R: {value: 0.20, unit: m, source: "pinocchio-4.1-notes 1a (base radius)"}
L: {value: 0.25, unit: m, source: "pinocchio-4.1-notes 1a (upper-arm length)"}
l: {value: 0.60, unit: m, source: "pinocchio-4.1-notes 1a (forearm length)"}
r: {value: 0.05, unit: m, source: "pinocchio-4.1-notes 1a (platform radius)"}
w: {value: 0.04, unit: m, source: "pinocchio-4.1-notes 1a (half spacing of the parallelogram bars)"}
m_arm: {value: 0.4, unit: kg, source: "pinocchio-4.1-notes 1a (one upper arm)"}
m_bar: {value: 0.1, unit: kg, source: "pinocchio-4.1-notes 1a (one bar; a forearm has two)"}
m_platform: {value: 0.3, unit: kg, source: "pinocchio-4.1-notes 1a"}
I_platform:
  value: [[1.975e-4, 0.0, 0.0], [0.0, 1.975e-4, 0.0], [0.0, 0.0, 3.75e-4]]
  unit: kg*m^2
  source: "ours (uniform disc, radius r, thickness 0.02 m)"
  placeholder: true
arm_axial_inertia: {value: 1.0e-5, unit: kg*m^2, source: "ours (uniform rod, axial part)", placeholder: true}
bar_axial_inertia: {value: 1.0e-6, unit: kg*m^2, source: "ours (uniform rod, axial part)", placeholder: true}
g: {value: 9.81, unit: m/s^2, source: "standard gravity"}

home_q: {value: 0.0, unit: rad, source: "ours (<home> guess: all arms horizontal; the platform height follows)"}

# Joint limits (URDF <limit>): wide, no mechanical stop is modelled.
revolute_limit: {value: 6.283185307179586, unit: rad, source: "ours (wide, +-2 pi)", placeholder: true}
actuator_effort: {value: 100.0, unit: N*m, source: "ours (example)", placeholder: true}
actuator_velocity: {value: 100.0, unit: rad/s, source: "ours (example)", placeholder: true}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide)", placeholder: true}

# Visual geometry only (no effect on the dynamics).
vis_arm_radius: {value: 0.01, unit: m, source: "ours (visual)", placeholder: true}
vis_bar_radius: {value: 0.006, unit: m, source: "ours (visual)", placeholder: true}
vis_base_thickness: {value: 0.01, unit: m, source: "ours (visual)", placeholder: true}
vis_motor_radius: {value: 0.03, unit: m, source: "ours (visual)", placeholder: true}
vis_motor_length: {value: 0.05, unit: m, source: "ours (visual)", placeholder: true}
vis_platform_thickness: {value: 0.02, unit: m, source: "ours (visual)", placeholder: true}

# Simulation and control (read by parallel_dyn commands, not by the xacro)
control_period: {value: 1.0e-3, unit: s, source: "ours (small example)", placeholder: true}
