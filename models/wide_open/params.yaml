# The 3-legged Wide-Open 6-DOF parallel robot (book chapter 5; spec 03-05 "Chapter 5 robot"). SI units.
# The book's chapter is not in the seed: only the architecture is public (a 3-RRPS robot, legs on
# semicircles leaving the front half y < 0 open, two actuators a leg). Every number below is the
# project's own choice (spec 03-05 [OURS]) or derived from one, to replace if the chapter turns up.
# Leg i (i = 1, 2, 3 at angle alpha_i): base revolute about z at B_i (actuated azimuth theta1), passive
# revolute perpendicular to the leg plane (elevation theta2), actuated prismatic d along the leg,
# spherical joint at the platform point P_i (a loop closure). Inertias about each body's CM, body frame.

leg_angles: {value: [0.0, 1.5707963267948966, 3.141592653589793], unit: rad,
             source: "spec 03-05 [OURS] (legs at 0, 90, 180 deg on both semicircles)", placeholder: true}
base_radius: {value: 0.30, unit: m, source: "spec 03-05 [OURS] (base semicircle)", placeholder: true}
platform_radius: {value: 0.20, unit: m, source: "spec 03-05 [OURS] (platform semicircle)", placeholder: true}
home_height: {value: 0.35, unit: m, source: "spec 03-05 [OURS] (nominal platform height)", placeholder: true}

# Limits
stroke_min: {value: 0.28, unit: m, source: "spec 03-05 [OURS] (d range)", placeholder: true}
stroke_max: {value: 0.55, unit: m, source: "spec 03-05 [OURS] (d range)", placeholder: true}
prismatic_velocity: {value: 0.03, unit: m/s, source: "spec 03-05 [OURS] (|d'|)", placeholder: true}
prismatic_force: {value: 1500.0, unit: N, source: "spec 03-05 [OURS] (|F|)", placeholder: true}
azimuth_range: {value: 0.7853981633974483, unit: rad, source: "spec 03-05 [OURS] (theta1 within +-45 deg of nominal)", placeholder: true}
azimuth_torque: {value: 60.0, unit: N*m, source: "spec 03-05 [OURS] (|tau|)", placeholder: true}
azimuth_velocity: {value: 1.0, unit: rad/s, source: "ours (not in the spec; far above what the reduction needs)", placeholder: true}
elevation_min: {value: 0.5235987755982988, unit: rad, source: "ours (theta2 >= 30 deg: the leg within 60 deg of the vertical)", placeholder: true}
elevation_max: {value: 2.6179938779914944, unit: rad, source: "ours (theta2 <= 150 deg)", placeholder: true}
spherical_cone: {value: 1.0471975511965976, unit: rad, source: "ours (S joint: leg within 60 deg of the platform normal; workspace maps only)", placeholder: true}
leg_clearance: {value: 0.06, unit: m, source: "ours (two cylinder radii: legs interfere when their axes come closer; workspace maps only)", placeholder: true}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide)", placeholder: true}

# Masses and inertias
m_platform: {value: 4.0, unit: kg, source: "spec 03-05 [OURS] (ring + bone clamp)", placeholder: true}
I_platform:
  value: [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.09]]
  unit: kg*m^2
  source: "spec 03-05 [OURS] (about the CM, taken at the platform frame origin: the clamp balances the ring)"
  placeholder: true
m_stage: {value: 0.8, unit: kg, source: "spec 03-05 [OURS] (rotary stage)", placeholder: true}
I_stage:
  value: [[8.3e-4, 0.0, 0.0], [0.0, 8.3e-4, 0.0], [0.0, 0.0, 1.44e-3]]
  unit: kg*m^2
  source: "ours (a disc of radius 0.06 m, 0.04 m high: m r^2/2 axial, m (3 r^2 + h^2)/12 transverse)"
  placeholder: true
m_cylinder: {value: 1.2, unit: kg, source: "spec 03-05 [OURS] (cylinder)", placeholder: true}
l_cylinder: {value: 0.28, unit: m, source: "ours (cylinder length from the elevation axis; CM at half)", placeholder: true}
I_cylinder:
  value: [[5.4e-4, 0.0, 0.0], [0.0, 7.84e-3, 0.0], [0.0, 0.0, 7.84e-3]]
  unit: kg*m^2
  source: "ours (slender tube, radius 0.03 m: m r^2/2 axial (x), m l^2/12 transverse)"
  placeholder: true
m_rod: {value: 0.6, unit: kg, source: "spec 03-05 [OURS] (rod)", placeholder: true}
l_rod: {value: 0.28, unit: m, source: "ours (rod length back from the S joint; CM at half)", placeholder: true}
I_rod:
  value: [[6.8e-5, 0.0, 0.0], [0.0, 3.92e-3, 0.0], [0.0, 0.0, 3.92e-3]]
  unit: kg*m^2
  source: "ours (slender rod, radius 0.015 m: m r^2/2 axial (x), m l^2/12 transverse)"
  placeholder: true
g: {value: 9.81, unit: m/s^2, source: "standard gravity"}

# Visual geometry only (no effect on the dynamics).
vis_cylinder_radius: {value: 0.03, unit: m, source: "ours (visual)", placeholder: true}
vis_rod_radius: {value: 0.015, unit: m, source: "ours (visual)", placeholder: true}
vis_joint_radius: {value: 0.025, unit: m, source: "ours (visual)", placeholder: true}
vis_ring_width: {value: 0.04, unit: m, source: "ours (visual: the half rings are drawn as boxes)", placeholder: true}

# Simulation and control (read by parallel_dyn's commands, not by the xacro)
control_period: {value: 5.0e-4, unit: s, source: "ours (2 kHz servo rate; the book's rate is unknown)", placeholder: true}
