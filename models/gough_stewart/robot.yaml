# Registry entry of the Gough-Stewart platform (see parallel_dyn/registry.py); numbers in params.yaml.
doc: 6-UPS Tsai benchmark, spec 02 Table 1 (legs 1..6 as in the book)
case: parallel_dyn.cases.gough_stewart
# a task box inside the reachable workspace (x, y, z [m], roll, pitch, yaw [rad])
workspace: {center: [-1.5, 0.0, 1.0, 0.0, 0.0, 0.0], half_width: [0.25, 0.25, 0.2, 0.25, 0.25, 0.4]}
trajectories:
  tsai-constant-orientation:
    sinusoid: {center: [-1.5, 0.0, 1.0, 0.0, 0.0, 0.0], amplitude: [0.2, 0.2, 0.2, 0.0, 0.0, 0.0], omega: 3.0}
    doc: "spec 02 6.2 trajectory 1: p = [-1.5 + 0.2 sin 3t, 0.2 sin 3t, 1 + 0.2 sin 3t], zero orientation"
  tsai-constant-position:
    sinusoid: {center: [-1.5, 0.0, 1.0, 0.0, 0.0, 0.0], amplitude: [0.0, 0.0, 0.0, 0.0, 0.0, 0.35], omega: 3.0}
    doc: "spec 02 6.2 trajectory 2: p = [-1.5, 0, 1], yaw = 0.35 sin 3t"
  helix: {factory: "parallel_dyn.cases.gough_stewart.trajectories:helix"}
  # `parallel-dyn excite gough_stewart --duration 5 --harmonics 3 --restarts 1 --evaluations 400 --amplitude 0.5`
  identification-excitation: {file: identification_excitation.yaml}
closed_forms:
  inverse_kinematics: "parallel_dyn.cases.gough_stewart.analytic:leg_lengths"
  batch: "parallel_dyn.cases.gough_stewart.analytic:batch_solver"  # whole trajectories at once (parallel_dyn.batch)
experiments:
  gough-stewart-id:
    module: parallel_dyn.cases.gough_stewart.id_experiment
    title: "Gough-Stewart inverse dynamics on the Tsai benchmark (spec 02 §6.2, Figs. 6-7)"
  extended-ctc:
    module: parallel_dyn.cases.gough_stewart.ectc_experiment
    title: "Gough-Stewart: Extended CTC with redundant sensors under parameter uncertainty (spec 02 §10-11, Figs. 10-11)"
  gough-stewart-identification:
    module: parallel_dyn.cases.gough_stewart.identification_experiment
    title: "Gough-Stewart: dynamic identification against a true robot (issue 25): 3 sigma, validation, computed torque"
benchmarks:
  gough-stewart-id: "parallel_dyn.cases.gough_stewart.bench:inverse_dynamics_rate"
  extended-ctc-scaling: "parallel_dyn.cases.gough_stewart.bench:extended_ctc_scaling"
  batch-inverse-dynamics: "parallel_dyn.cases.gough_stewart.bench:batch_inverse_dynamics"
  inverse-dynamics-growth: "parallel_dyn.cases.gough_stewart.bench:inverse_dynamics_growth"
  study-runs-scaling: "parallel_dyn.cases.gough_stewart.bench:study_runs_scaling"
  extended-ctc-run: "parallel_dyn.cases.gough_stewart.bench:extended_ctc_run"
  identification: "parallel_dyn.cases.gough_stewart.bench:identification"  # issue 25: <= 2 s regressor, <= 10 s identify
