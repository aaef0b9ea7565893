# Planar four-bar linkage in the xz plane (joint axes along y), a small closed-chain example. SI units.
# Bars are uniform rods along their local +x: CM at mid-length, transverse inertia m * length^2 / 12
# (computed in the xacro); only the small axial inertia is a number here.
ground_length: {value: 1.0, unit: m, source: "ours (example; rocker pivot at (ground_length, 0, 0))"}
crank_length: {value: 0.3, unit: m, source: "ours (example)"}
coupler_length: {value: 1.0, unit: m, source: "ours (example)"}
rocker_length: {value: 0.8, unit: m, source: "ours (example)"}
crank_mass: {value: 0.5, unit: kg, source: "ours (example)"}
coupler_mass: {value: 1.0, unit: kg, source: "ours (example)"}
rocker_mass: {value: 0.8, unit: kg, source: "ours (example)"}
bar_axial_inertia: {value: 1.0e-6, unit: kg*m^2, source: "ours (uniform rod, axial part)", placeholder: true}
g: {value: 9.81, unit: m/s^2, source: "standard gravity"}

home_crank: {value: 0.3, unit: rad, source: "ours (<home> guess; the assembly of pinocchio-4.1-notes 1c)"}

# Joint limits (URDF <limit>): wide, no mechanical stop is modelled.
revolute_limit: {value: 6.283185307179586, unit: rad, source: "ours (wide, +-2 pi)", placeholder: true}
actuator_effort: {value: 100.0, unit: N*m, source: "ours (example)", placeholder: true}
actuator_velocity: {value: 100.0, unit: rad/s, source: "ours (example)", placeholder: true}
passive_effort: {value: 0.0, unit: N*m, source: "passive joint (no actuator)"}
passive_velocity: {value: 100.0, unit: rad/s, source: "ours (wide)", placeholder: true}

# Visual geometry only (no effect on the dynamics).
vis_bar_radius: {value: 0.01, unit: m, source: "ours (visual)", placeholder: true}

# Simulation and control (read by parallel_dyn commands, not by the xacro)
control_period: {value: 1.0e-3, unit: s, source: "ours (small example)", placeholder: true}
