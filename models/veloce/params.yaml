# Veloce 4-DOF Delta-like robot (spec 01), with a Heli4-type articulated plate (our documented choice).
# SI units. Inertia tensors are about the body's centre of mass, in the body frame.
# Forearm i = a parallelogram of two bars (mass m_f / 2 each) spaced w apart along v_i.
# Rear arms and bars are uniform rods: CM at mid-length, transverse inertia m * length^2 / 12 (computed
# in the xacro); only their small axial inertias are numbers here.
# Plate: upper part `plate` (chains 1, 3) and lower part `plate_lower` (chains 2, 4) joined by the prismatic
# `plate_h` along z; a screw of lead `plate_lead` turns h into the tool rotation s = (2 pi / plate_lead) h.

L: {value: 0.200, unit: m, source: "spec 01 Table 1 (rear-arm length)"}
l: {value: 0.530, unit: m, source: "spec 01 Table 1 (forearm length)"}
r_b: {value: 0.135, unit: m, source: "spec 01 Table 1 (base radius)"}
r_p: {value: 0.048, unit: m, source: "spec 01 Table 1 (moving-platform radius)"}
m_a: {value: 0.541, unit: kg, source: "spec 01 Table 2 (one rear-arm)"}
m_f: {value: 0.08, unit: kg, source: "spec 01 Table 2 (one forearm = one parallelogram of 2 bars)"}
m_p: {value: 0.999, unit: kg, source: "spec 01 Table 2 (platform = plate + plate_lower)"}
g: {value: 9.81, unit: m/s^2, source: "spec 01 6.2"}

w: {value: 0.06, unit: m, source: "ours (parallelogram bar spacing)", placeholder: true}
arm_axial_inertia: {value: 1.0e-5, unit: kg*m^2, source: "ours (rear arm as a uniform rod, axial part)", placeholder: true}
# Rotor of each direct-drive motor (ETEL TMB0140-100, spec 01 11), turning with its rear arm about the
# joint axis (no gearbox: nothing multiplies it). Spec 01 6.4: I_a includes it; the book gives no value.
# Ours, from the motor's size: a rotor ring of about 1.8 kg between radii 30 and 60 mm,
# m (r_i^2 + r_o^2) / 2 = 4.1e-3 kg m^2, rounded up to 5e-3 (57 % of the arm's own 8.8e-3 about its axis).
rotor_inertia: {value: 5.0e-3, unit: kg*m^2, source: "ours (direct-drive torque motor of 140 mm frame, estimated from its size)", placeholder: true}
bar_axial_inertia: {value: 1.0e-6, unit: kg*m^2, source: "ours (bar as a uniform rod, axial part)", placeholder: true}
m_plate_upper: {value: 0.6, unit: kg, source: "ours (split of m_p: upper part A; m_plate_upper + m_plate_lower = m_p)", placeholder: true}
m_plate_lower: {value: 0.399, unit: kg, source: "ours (split of m_p: lower part B)", placeholder: true}
I_plate_upper:
  value: [[1.0e-3, 0.0, 0.0], [0.0, 1.0e-3, 0.0], [0.0, 0.0, 1.0e-3]]
  unit: kg*m^2
  source: "ours (not in the book, spec 01 6.4)"
  placeholder: true
I_plate_lower:
  value: [[1.0e-3, 0.0, 0.0], [0.0, 1.0e-3, 0.0], [0.0, 0.0, 1.0e-3]]
  unit: kg*m^2
  source: "ours (not in the book, spec 01 6.4)"
  placeholder: true
plate_lead: {value: 0.05, unit: m/rev, source: "ours (screw lead of the articulated plate, spec 01 3)", placeholder: true}

home_q: {value: 0.0, unit: rad, source: "ours (<home> guess: all arms horizontal; the platform height follows)"}

# Joint limits (URDF <limit>): wide, no mechanical stop is modelled.
revolute_limit: {value: 6.283185307179586, unit: rad, source: "ours (wide, +-2 pi)", placeholder: true}
plate_h_limit: {value: 0.03, unit: m, source: "ours (+- stroke of plate_h)", placeholder: true}
actuator_effort: {value: 127.0, unit: N*m, source: "spec 01 11 (ETEL TMB0140-100-3RBS peak torque)"}
actuator_velocity: {value: 57.59586531581288, unit: rad/s, source: "spec 01 11 (550 rpm)"}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide; m/s for plate_h)", placeholder: true}

# Visual geometry only (no effect on the dynamics).
vis_arm_radius: {value: 0.012, unit: m, source: "ours (visual)", placeholder: true}
vis_bar_radius: {value: 0.005, unit: m, source: "ours (visual)", placeholder: true}
vis_base_thickness: {value: 0.01, unit: m, source: "ours (visual)", placeholder: true}
vis_motor_radius: {value: 0.03, unit: m, source: "ours (visual)", placeholder: true}
vis_motor_length: {value: 0.05, unit: m, source: "ours (visual)", placeholder: true}
vis_plate_thickness: {value: 0.01, unit: m, source: "ours (visual)", placeholder: true}
vis_point_mass_radius: {value: 0.008, unit: m, source: "ours (visual)", placeholder: true}

# Simulation and control (read by parallel_dyn's simulate/reproduce commands, not by the xacro)
control_period: {value: 1.0e-4, unit: s, source: "spec 01 11 (10 kHz xPC target)"}
nominal_model: {value: veloce_simplified, unit: "1", source: "spec 01 6.1 Assumption 2 (the book's controller model)"}
encoder_counts_per_rev: {value: 80000, unit: "1", source: "spec 01 11: 5000 pulses/rev; x16 interpolation is ours (the book RMSJ 0.0486 deg is below one 0.072 deg pulse, so the encoder must be interpolated)", placeholder: true}
