# Registry entry of the test five-bar (the robot of notebooks/04_your_own_robot.ipynb).
doc: planar five-bar, two base motors, tip position x z (a robot from outside the package)
workspace: {center: [0.15, 0.46], half_width: [0.05, 0.05]}
trajectories:
  circle:
    sinusoid: {center: [0.15, 0.46], amplitude: [0.03, 0.03], omega: [6.283185307179586, 6.283185307179586],
               phase: [0.0, 1.5707963267948966]}
    doc: a 3 cm circle of the tip in 1 s
