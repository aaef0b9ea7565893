# Gough-Stewart 6-UPS platform: the Tsai benchmark of spec 02 (Table 1). SI units.
# Inertia tensors are about the body's centre of mass, in the body frame.
# Leg i: cylinder (m_i1) on the base U joint, rod (m_i2) sliding in it and holding the platform S joint.

a:
  value: [[-2.12, 1.374, 0.0], [-2.38, 1.224, 0.0], [-2.38, -1.224, 0.0],
          [-2.12, -1.374, 0.0], [0.0, -0.15, 0.0], [0.0, 0.15, 0.0]]
  unit: m
  source: "spec 02 Table 1 (base U-joint centres a_1..a_6, base frame)"
d:
  value: [[0.17, 0.595, -0.4], [-0.6, 0.15, -0.4], [-0.6, -0.15, -0.4],
          [0.17, -0.595, -0.4], [0.43, -0.445, -0.4], [0.43, 0.445, -0.4]]
  unit: m
  source: "spec 02 Table 1 (platform S-joint centres d_1..d_6, platform frame)"
l_i1: {value: 0.5, unit: m, source: "spec 02 Table 1 (cylinder length)"}
l_ci1: {value: 0.25, unit: m, source: "spec 02 Table 1 (cylinder CM from the U-joint centre)"}
l_i2: {value: 0.5, unit: m, source: "spec 02 Table 1 (rod length)"}
l_ci2: {value: 0.25, unit: m, source: "spec 02 Table 1 (rod CM from the S-joint centre)"}
m_p: {value: 1.5, unit: kg, source: "spec 02 Table 1"}
m_i1: {value: 0.1, unit: kg, source: "spec 02 Table 1 (cylinder)"}
m_i2: {value: 0.1, unit: kg, source: "spec 02 Table 1 (rod)"}
I_p:
  value: [[0.08, 0.0, 0.0], [0.0, 0.08, 0.0], [0.0, 0.0, 0.08]]
  unit: kg*m^2
  source: "spec 02 Table 1 (platform, CM at the TCP = platform frame origin)"
I_i1:
  value: [[0.00625, 0.0, 0.0], [0.0, 0.00625, 0.0], [0.0, 0.0, 0.00625]]
  unit: kg*m^2
  source: "spec 02 Table 1 (cylinder)"
I_i2:
  value: [[0.00625, 0.0, 0.0], [0.0, 0.00625, 0.0], [0.0, 0.0, 0.00625]]
  unit: kg*m^2
  source: "spec 02 Table 1 (rod)"
payload_mass: {value: 0.0, unit: kg, source: "spec 02 Table 1 (m_c, validation case; at the TCP)"}
payload_inertia:
  value: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
  unit: kg*m^2
  source: "spec 02 Table 1 (I_c, validation case)"
home_position: {value: [-1.5, 0.0, 1.0], unit: m, source: "spec 02 6.1 (home pose, zero orientation; <home> guess)"}
g: {value: 9.81, unit: m/s^2, source: "spec 02 5 (not stated in the chapter)"}

# Joint limits (URDF <limit>): wide, no mechanical stop is modelled.
leg_length_min: {value: 0.3, unit: m, source: "ours (wide)", placeholder: true}
leg_length_max: {value: 3.5, unit: m, source: "ours (wide)", placeholder: true}
revolute_limit: {value: 6.283185307179586, unit: rad, source: "ours (wide, +-2 pi)", placeholder: true}
actuator_effort: {value: 1000.0, unit: N, source: "ours (not in the book)", placeholder: true}
actuator_velocity: {value: 10.0, unit: m/s, source: "ours (not in the book)", placeholder: true}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide)", placeholder: true}

# Visual geometry only (no effect on the dynamics).
vis_cylinder_radius: {value: 0.04, unit: m, source: "ours (visual)", placeholder: true}
vis_rod_radius: {value: 0.025, unit: m, source: "ours (visual)", placeholder: true}
vis_joint_radius: {value: 0.05, unit: m, source: "ours (visual)", placeholder: true}
# The legs are drawn as telescopes: a barrel from the U joint and a rod back from the S joint, overlapping
# (no gap) for leg lengths up to vis_cylinder_length + vis_rod_length = 2.2 m (the helix reaches 2.17 m),
# the barrel short of the S joint down to 0.9 m (the Tsai trajectories reach 0.92 m); below 1.3 m the rod's
# end shows behind the U joint by 1.3 m - l (hidden in the joint's sphere at the 1.26 m home length).
vis_cylinder_length: {value: 0.9, unit: m, source: "ours (visual: telescope barrel)", placeholder: true}
vis_rod_length: {value: 1.3, unit: m, source: "ours (visual: telescope rod)", placeholder: true}
vis_base_radius: {value: 1.6, unit: m, source: "ours (visual)", placeholder: true}
vis_base_thickness: {value: 0.02, unit: m, source: "ours (visual)", placeholder: true}
vis_platform_radius: {value: 0.65, unit: m, source: "ours (visual)", placeholder: true}
vis_platform_thickness: {value: 0.03, unit: m, source: "ours (visual)", placeholder: true}

# Simulation and control (read by parallel_dyn's simulate/study commands, not by the xacro)
control_period: {value: 5.0e-3, unit: s, source: "spec 02 10 (5 ms control cycle)"}
