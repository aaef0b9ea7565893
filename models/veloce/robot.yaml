# Registry entry of the Veloce (see parallel_dyn/registry.py); the numbers are in params.yaml.
doc: 4-DOF Delta-like pick-and-place robot, spec 01 Tables 1-2, full masses (the plant)
case: parallel_dyn.cases.veloce
# a task box inside the reachable workspace (x, y, z [m], s [rad]); J is full rank over it
workspace: {center: [0.0, 0.0, -0.5, 0.0], half_width: [0.15, 0.15, 0.08, 1.5]}
trajectories:
  sine:
    sinusoid:
      center: [0.0, 0.0, -0.5, 0.0]
      amplitude: [0.05, 0.05, 0.03, 0.3]
      omega: [3.141592653589793, 3.141592653589793, 6.283185307179586, 3.141592653589793]
      phase: [0.0, 1.5707963267948966, 0.0, 0.0]
    doc: a circle of radius 5 cm with a 3 cm vertical oscillation and +-0.3 rad of s
  pick-and-place: {factory: "parallel_dyn.cases.veloce.trajectories:pick_and_place"}
  # `parallel-dyn excite veloce --duration 3 --harmonics 4 --restarts 1 --evaluations 400 --amplitude 0.3 0.3 0.15 2.0 --center 0 0 -0.5 0`
  identification-excitation: {file: identification_excitation.yaml}
closed_forms:
  inverse_kinematics: "parallel_dyn.cases.veloce.analytic:inverse_kinematics"
  forward_kinematics: "parallel_dyn.cases.veloce.analytic:forward_kinematics"
  batch: "parallel_dyn.cases.veloce.analytic:batch_solver"  # whole trajectories at once (parallel_dyn.batch)
  workspace_check: "parallel_dyn.cases.veloce.workspace:workspace_check"  # parallel_dyn.workspace, design
  inverse_jacobian: "parallel_dyn.cases.veloce.workspace:inverse_jacobian"
experiments:
  veloce-l1:
    module: parallel_dyn.cases.veloce.l1_experiment
    title: "Veloce: L1 vs extended L1 adaptive control (spec 01 Table 4, Figs. 12-16)"
  veloce-regular-box:
    module: parallel_dyn.cases.veloce.design_experiment
    title: "Veloce: the regular workspace of the pick-and-place tool angles, book geometry against an optimised one"
  veloce-identification:
    module: parallel_dyn.cases.veloce.identification_experiment
    title: "Veloce: dynamic identification against a true robot (issue 25): 3 sigma, validation, extended L1"
benchmarks:
  veloce-extended-l1: "parallel_dyn.cases.veloce.bench:extended_l1_rtf"
  reference-preparation: "parallel_dyn.cases.veloce.bench:reference_preparation"
  reference-growth: "parallel_dyn.cases.veloce.bench:reference_growth"
  identification: "parallel_dyn.cases.veloce.bench:identification"  # issue 25: <= 2 s regressor, <= 10 s identify
variants:
  # the book's Assumption 2 (massless bars, forearm masses lumped at the bar ends): a nominal model
  veloce_simplified:
    xacro_args: {simplified: "true"}
    doc: the same robot under the book's Assumption 2 (massless forearms, masses lumped) - a nominal model
    plant: false
