# Registry entry (see parallel_dyn/registry.py); numbers in params.yaml.
doc: fully-isotropic 2R2T parallel robot (J = I4), book ch. 3 method, the project's design
case: parallel_dyn.cases.isotropic_2r2t
# task box (x, y [m], alpha, beta [rad]) of spec 03-05: +-0.15 m, +-30 deg
workspace: {center: [0.0, 0.0, 0.0, 0.0], half_width: [0.15, 0.15, 0.5235987755982988, 0.5235987755982988]}
trajectories:
  sine:
    sinusoid:
      center: [0.0, 0.0, 0.0, 0.0]
      amplitude: [0.1, 0.1, 0.3, 0.3]
      omega: [3.141592653589793, 3.141592653589793, 6.283185307179586, 3.141592653589793]
      phase: [0.0, 1.5707963267948966, 0.0, 0.0]
    doc: a 10 cm circle of O' with +-0.3 rad of alpha and beta
closed_forms:
  inverse_kinematics: "parallel_dyn.cases.isotropic_2r2t.analytic:isotropic_inverse_kinematics"
experiments:
  2r2t:
    module: parallel_dyn.cases.isotropic_2r2t.synthesis_experiment
    title: "Structure synthesis of uncoupled and fully-isotropic 2R2T parallel robots (book ch. 3, screw theory)"
  isotropic-2r2t:
    module: parallel_dyn.cases.isotropic_2r2t.experiment
    title: "Fully-isotropic 2R2T robot: J = I4 over the workspace, dynamics and decoupled computed-torque control (book ch. 3)"
