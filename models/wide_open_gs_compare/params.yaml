# A 6-UPS Gough-Stewart platform scaled to the Wide-Open robot (models/wide_open): the same base and
# platform radii, nominal height, strokes, joint cones, leg clearance and masses, for the workspace
# comparison of spec 03-05 ("larger workspace than a Gough-Stewart"). Only the joint layout is its own:
# the usual 6-6 zig-zag, joints in pairs 2 beta apart, the platform pairs turned by 60 deg.
base_radius: {value: 0.30, unit: m, source: "= wide_open base_radius (spec 03-05 [OURS])", placeholder: true}
platform_radius: {value: 0.20, unit: m, source: "= wide_open platform_radius (spec 03-05 [OURS])", placeholder: true}
home_height: {value: 0.35, unit: m, source: "= wide_open home_height (spec 03-05 [OURS])", placeholder: true}
pair_half_angle: {value: 0.2617993877991494, unit: rad, source: "ours (beta = 15 deg: each pair of joints 30 deg apart, on both circles)", placeholder: true}
stroke_min: {value: 0.28, unit: m, source: "= wide_open stroke_min", placeholder: true}
stroke_max: {value: 0.55, unit: m, source: "= wide_open stroke_max", placeholder: true}
base_cone: {value: 1.0471975511965976, unit: rad, source: "ours (U joint: leg within 60 deg of the vertical, as the wide_open elevation >= 30 deg)", placeholder: true}
spherical_cone: {value: 1.0471975511965976, unit: rad, source: "= wide_open spherical_cone", placeholder: true}
leg_clearance: {value: 0.06, unit: m, source: "= wide_open leg_clearance", placeholder: true}
m_platform: {value: 4.0, unit: kg, source: "= wide_open m_platform", placeholder: true}
I_platform:
  value: [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.09]]
  unit: kg*m^2
  source: "= wide_open I_platform"
  placeholder: true
m_cylinder: {value: 1.2, unit: kg, source: "= wide_open m_cylinder", placeholder: true}
l_cylinder: {value: 0.28, unit: m, source: "= wide_open l_cylinder", placeholder: true}
I_cylinder:
  value: [[5.4e-4, 0.0, 0.0], [0.0, 7.84e-3, 0.0], [0.0, 0.0, 7.84e-3]]
  unit: kg*m^2
  source: "= wide_open I_cylinder"
  placeholder: true
m_rod: {value: 0.6, unit: kg, source: "= wide_open m_rod", placeholder: true}
l_rod: {value: 0.28, unit: m, source: "= wide_open l_rod", placeholder: true}
I_rod:
  value: [[6.8e-5, 0.0, 0.0], [0.0, 3.92e-3, 0.0], [0.0, 0.0, 3.92e-3]]
  unit: kg*m^2
  source: "= wide_open I_rod"
  placeholder: true
actuator_force: {value: 1500.0, unit: N, source: "= wide_open prismatic_force", placeholder: true}
actuator_velocity: {value: 0.03, unit: m/s, source: "= wide_open prismatic_velocity", placeholder: true}
revolute_limit: {value: 6.283185307179586, unit: rad, source: "ours (wide: the cones above bound the U joint)", placeholder: true}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide)", placeholder: true}
g: {value: 9.81, unit: m/s^2, source: "standard gravity"}
vis_cylinder_radius: {value: 0.03, unit: m, source: "ours (visual)", placeholder: true}
vis_rod_radius: {value: 0.015, unit: m, source: "ours (visual)", placeholder: true}
vis_joint_radius: {value: 0.025, unit: m, source: "ours (visual)", placeholder: true}
control_period: {value: 5.0e-4, unit: s, source: "= wide_open control_period", placeholder: true}
