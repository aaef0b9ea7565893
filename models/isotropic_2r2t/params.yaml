# Fully-isotropic 2R2T parallel robot (book ch. 3 known only from its preface; the design is the project's
# own, spec 03-05 "Chapter 3 mechanisms", re-derived and checked by `parallel-dyn synthesize 2r2t`). SI units.
# Outputs (x, y, alpha, beta): O' = (x, y, z0) the platform point where the U joints of limbs 1-2 meet,
# platform orientation R = Rx(alpha) Ry(beta). Limbs (base -> platform): 1 P_x-P_y-U at O' (actuated P_x),
# 2 P_y-P_x-U at O' (actuated P_y), 3 R_x-P_x-P_y-P_z-R_y (actuated base R_x), 4 R_x-R_y-P_x-P_y-P_z
# (actuated R_y, its motor carried by the passive R_x link).
z0: {value: 0.40, unit: m, source: "spec 03-05 ch. 3 design (z0 = 0.40 m)", placeholder: true}
rail_offset: {value: 0.35, unit: m, source: "ours (horizontal distance of each limb's base joint from the z axis)", placeholder: true}
m_platform: {value: 2.5, unit: kg, source: "spec 03-05 ch. 3 design (platform 2.5 kg)", placeholder: true}
platform_size: {value: [0.24, 0.24, 0.03], unit: m, source: "ours (a plate; box inertia about its centre O')", placeholder: true}
m_slide: {value: 1.5, unit: kg, source: "spec 03-05 ch. 3 design (slides 1.5 kg)", placeholder: true}
slide_size: {value: [0.10, 0.10, 0.06], unit: m, source: "ours (a carriage; box inertia)", placeholder: true}
m_rotary: {value: 0.8, unit: kg, source: "spec 03-05 ch. 3 design (rotary links 0.8 kg)", placeholder: true}
rotary_size: {value: [0.12, 0.06, 0.06], unit: m, source: "ours (box inertia)", placeholder: true}
m_small: {value: 0.2, unit: kg, source: "ours (U-joint crosses and limb end flanges)", placeholder: true}
small_size: {value: [0.04, 0.04, 0.04], unit: m, source: "ours (box inertia)", placeholder: true}
g: {value: 9.81, unit: m/s^2, source: "standard gravity"}

# Joint limits (URDF <limit>): the task box is |x|, |y| <= 0.15 m, |alpha|, |beta| <= 30 deg (spec 03-05)
prismatic_limit: {value: 0.6, unit: m, source: "ours (slides +-0.6 m: the whole box is reachable)", placeholder: true}
revolute_limit: {value: 1.2, unit: rad, source: "ours (+-69 deg)", placeholder: true}
prismatic_effort: {value: 500.0, unit: N, source: "ours", placeholder: true}
revolute_effort: {value: 100.0, unit: N*m, source: "ours", placeholder: true}
prismatic_velocity: {value: 2.0, unit: m/s, source: "ours", placeholder: true}
revolute_velocity: {value: 6.0, unit: rad/s, source: "ours", placeholder: true}
passive_effort: {value: 0.0, unit: N, source: "passive joint (no actuator)"}

# Visual geometry only (no effect on the dynamics).
vis_radius: {value: 0.012, unit: m, source: "ours (visual)", placeholder: true}

# Simulation and control (read by parallel_dyn commands, not by the xacro)
control_period: {value: 1.0e-3, unit: s, source: "ours (1 kHz)", placeholder: true}
