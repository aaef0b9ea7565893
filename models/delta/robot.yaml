# Registry entry (see parallel_dyn/registry.py); numbers in params.yaml.
doc: 3-arm Delta with parallelogram forearms (small example)
workspace: {center: [0.0, 0.0, -0.6], half_width: [0.15, 0.15, 0.08]}
trajectories:
  sine:
    sinusoid:
      center: [0.0, 0.0, -0.6]
      amplitude: [0.08, 0.08, 0.04]
      omega: [3.141592653589793, 3.141592653589793, 6.283185307179586]
      phase: [0.0, 1.5707963267948966, 0.0]
    doc: a circle of radius 8 cm with a 4 cm vertical oscillation
