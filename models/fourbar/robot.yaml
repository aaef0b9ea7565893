# Registry entry (see parallel_dyn/registry.py); numbers in params.yaml.
doc: planar four-bar (small example)
workspace: {center: [1.95], half_width: [0.35]}
trajectories:
  sine:
    sinusoid: {center: [1.95], amplitude: [0.3], omega: [3.141592653589793]}
    doc: rocker angle 1.95 + 0.3 sin(pi t) rad
