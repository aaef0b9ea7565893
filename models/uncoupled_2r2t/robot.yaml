# Registry entry (see parallel_dyn/registry.py); numbers in params.yaml.
doc: uncoupled 2R2T parallel robot (triangular J, every motor on the base), book ch. 3 method step 1
case: parallel_dyn.cases.isotropic_2r2t
# task box (x, y [m], alpha, beta [rad]): +-0.15 m, +-30 deg as the isotropic robot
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
  inverse_kinematics: "parallel_dyn.cases.isotropic_2r2t.analytic:uncoupled_inverse_kinematics"
  forward_kinematics: "parallel_dyn.cases.isotropic_2r2t.analytic:uncoupled_forward_kinematics"
