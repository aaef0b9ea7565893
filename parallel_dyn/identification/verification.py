"""Identification checked against a known truth: a `truth.TrueRobot` (the registered plant with its masses,
inertias and centres of mass changed, rotor inertias and actuator friction added) runs in closed loop on an
excitation trajectory with quantised encoders and noisy torque measurements; the identified model is then
judged on what an engineer would ask of it:

- its base parameters against the truth's: z_i = (theta_i - theta_true_i) / sigma_i, the share within 3
  sigma, and chi^2 / n_b = ||R (theta - theta_true)||^2 / n_b (R^T R = C^-1; ~1 when the sigma are right:
  an estimate 10 x too confident gives ~100, one 10 x too cautious ~0.01);
- the efforts of a second run on another trajectory, predicted from its measured positions: the RMS of
  measured minus predicted per joint against the torque noise sigma (the floor a perfect model leaves);
- a model-based law (computed torque, extended L1, ...) on the identified model, against the same law on the
  true model and on the robot's registered nominal model: RMS of the actuated tracking error [rad or m].

`Spec` is one robot's experiment (its case package fills it in); `run` does it, `section` reports it.
`draws` checks the sigma themselves: the same true robot identified from n independent noise draws
(encoder readings in the closed loop, measured efforts), each draw's base parameters against the truth.
With right sigma and no bias, 0.27 % of the z lie outside 3 sigma, chi^2 / n_b averages 1 and every z has
mean 0 and variance 1 over the draws; "all n_b within 3 sigma" then holds in a share of draws of at least
0.9973^n_b (85 % for 60; Sidak's inequality: correlated estimates only raise it), so one draw's miss is
not by itself a defect, a share of draws well under that bound, or a parameter whose mean z is
significantly off 0, is.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import batch, controllers as ctl, kinematics, metrics, registry, simulation as S
from ..errors import InputError
from ..nominal import ClosedChainModel
from ..plots import finish_figure, pyplot
from ..report import Section
from ..studies.simulate import control_periods
from .control import ParameterModel
from .data import Processing, Recording, from_log, torque_noise
from .model import IdentificationModel
from .pipeline import identify, one_blas_thread
from .truth import TrueRobot, true_robot


@dataclass
class Spec:
    """One robot's identification experiment.

    robot: the registered plant (its nominal model: the registry's `nominal`); truth: `truth.true_robot`'s
    arguments (seed, change, com_shift, rotor, viscous, coulomb, v_smooth); excitation, validation, tracking:
    registered trajectories of the robot (the excitation from `parallel-dyn excite`); controller (params):
    the law of the excitation and validation runs, on the nominal model; tracking_controller (params): the
    law compared on the three models. control_period [s] (None: the registered one); encoder_counts: per
    revolution and per metre of the actuated joints (velocities by filtered differences); torque_noise
    [N m or N]: sigma of the logged efforts; log_every: the logger's period in control periods (the efforts
    averaged over it, `data.from_log`); durations [s]: {"fast": (excitation, validation, tracking),
    "full": (...)}; coulomb_velocity [rad/s or m/s]: the model's tanh(v / V) Coulomb law; processing: the
    data chain; consistent: a physically consistent standard estimate (`consistent.py`)."""

    robot: str
    truth: dict
    excitation: str
    validation: str
    tracking: str
    controller: str
    tracking_controller: str
    torque_noise: float
    encoder_counts: tuple = (2.0 ** 20, 1e6)
    durations: dict = field(default_factory=lambda: {"fast": (10.0, 5.0, 2.0), "full": (60.0, 20.0, 8.0)})
    controller_params: dict | None = None
    tracking_params: dict | None = None
    control_period: float | None = None
    log_every: int = 1
    coulomb_velocity: float = 1e-3
    processing: Processing = field(default_factory=Processing)
    consistent: bool = False
    seed: int = 0


def sensors(spec: Spec) -> S.Sensors:
    """The runs' encoders (`Spec.encoder_counts`), velocities by filtered differences of their readings."""
    per_rev, per_m = spec.encoder_counts
    return S.Sensors(counts_per_rev=per_rev, counts_per_m=per_m, velocity="difference")


def feedforward(model, ref, dt: float) -> np.ndarray:
    """The inverse dynamics tau_ff (N, n_act) of `model` along a reference sampled at dt [s]: all samples at
    once (`ParameterModel.along`, its rigid-body part at 1 kHz; or the model robot's closed forms in
    `batch.feedforward`)."""
    if hasattr(model, "along"):
        return model.along(ref.qa, ref.va, ref.aa, every=max(1, int(round(1e-3 / dt))))
    return batch.feedforward(model, ref)


def closed_loop(true: TrueRobot, controller: str, model, traj, duration: float, dt: float, sensors: S.Sensors,
                seed: int = 0, params: dict | None = None) -> S.SimulationLog:
    """`controller` (with `params`, on `model`) driving the true robot along `traj` for `duration` [s] at
    control period dt [s]: friction on its actuators, `sensors`, integration at <= 0.125 ms, the plant
    started on the reference."""
    r = true.robot
    ref = batch.actuated_reference(r, traj, np.arange(control_periods(duration, dt)) * dt)
    c = ctl.create(controller, params, r.n_act, dt, model)
    if getattr(type(c), "feedforward", False):  # depends on the reference only: once, all samples at once
        ref.tau_ff = feedforward(model, ref, dt)
    opts = S.SimulationOptions(dt_control=dt, substeps=max(1, int(np.ceil(dt / 1.25e-4 - 1e-9))),
                               friction=true.friction(), sensors=sensors, seed=seed)
    return S.simulate(r, c, ref, opts)


def recording(log, sigma: float, seed: int, every: int = 1, name: str = "run") -> Recording:
    """What the robot's logger records of a run: encoder readings and the efforts averaged over `every`
    control periods (`data.from_log`), plus N(0, sigma^2) [N m or N] measurement noise at that rate."""
    rec = from_log(log, name, every)
    rec.tau = rec.tau + torque_noise(rec.tau.shape, sigma, seed)
    return rec


def nominal_model(model: IdentificationModel, robot):
    """The controllers' model of the nominal `robot`: its standard parameters in `model`'s regressor
    (`ParameterModel`, half the cost of `nominal.ClosedChainModel` a call, the same dynamics) when it has
    model's tree, else ClosedChainModel(robot)."""
    try:
        return ParameterModel(model, model.standard(robot))
    except InputError:  # another tree: its own closed-chain model
        return ClosedChainModel(robot)


def base_check(estimate, truth) -> dict:
    """The base parameters of an `estimation.Estimate` against the true ones (n_b,): z, the share within 3 sigma,
    the largest |z|, chi^2 / n_b (module doc)."""
    d = estimate.theta - truth
    z = d / estimate.sigma
    w = estimate.whitener @ d
    return {"z": z, "within_3sigma": float(np.mean(np.abs(z) <= 3.0)), "max_abs_z": float(np.abs(z).max()),
            "chi2_per_dof": float(w @ w / d.size), "n": int(d.size)}


def tracking_rms(log) -> float:
    """RMS over time and actuators of the plant's actuated tracking error qa_ref - qa [rad or m]."""
    return float(np.sqrt(np.mean((log["qa_ref"] - log["qa"]) ** 2)))


def setup(spec: Spec):
    """(registry entry, true robot, control period [s], identification model, the controllers' nominal
    model) of `spec`'s experiment."""
    entry = registry.get(spec.robot)
    nominal_robot = registry.load(entry.nominal)
    true = true_robot(entry.load(), **spec.truth)
    dt = spec.control_period or entry.control_period or 1e-3
    model = IdentificationModel(entry.load(), coulomb_velocity=spec.coulomb_velocity)
    return entry, true, dt, model, nominal_model(model, nominal_robot)


def run(spec: Spec, full: bool = False, out_dir=None) -> dict:
    """The experiment (module doc); with out_dir, its summary.json and the runs' logs there. Returns the
    summary (JSON-able) with the arrays the report plots under "_arrays"."""
    t_start = time.perf_counter()
    entry, true, dt, model, nominal = setup(spec)
    d_exc, d_val, d_track = spec.durations["full" if full else "fast"]
    sens, sigma = sensors(spec), float(spec.torque_noise)
    times = {}

    def lap(key, t0):
        times[key] = time.perf_counter() - t0

    t0 = time.perf_counter()
    logs = {name: closed_loop(true, spec.controller, nominal, entry.trajectory(traj), d, dt, sens, spec.seed + k,
                              spec.controller_params)
            for k, (name, traj, d) in enumerate((("excitation", spec.excitation, d_exc),
                                                 ("validation", spec.validation, d_val)))}
    recs = {name: recording(log, sigma, spec.seed + k, spec.log_every, name) for k, (name, log) in enumerate(logs.items())}
    lap("simulate_s", t0)
    t0 = time.perf_counter()
    res = identify(entry.load(), [recs["excitation"]], spec.processing, model=model, consistent=spec.consistent)
    lap("identify_s", t0)
    truth_b = res.basis.K @ true.standard(model)
    check = base_check(res.estimate, truth_b)
    val = res.validate(recs["validation"])
    ratio = val.per_joint_rms / sigma
    t0 = time.perf_counter()
    models = {"identified": ParameterModel(model, res.estimate.theta, res.basis.index),
              "true": ParameterModel(model, true.standard(model)), "nominal": nominal}
    track = {}
    with one_blas_thread():
        for name, m in models.items():
            log = closed_loop(true, spec.tracking_controller, m, entry.trajectory(spec.tracking), d_track, dt, sens,
                              spec.seed + 2, spec.tracking_params)
            track[name] = {"rms": tracking_rms(log),
                           "rms_task": metrics.rms(kinematics.task_error(true.robot, log["x_ref"], log["x"])).tolist()}
    lap("tracking_s", t0)
    for row in track.values():
        row["over_true"] = row["rms"] / track["true"]["rms"]
    base_rows = [{**row, "true": float(t), "z": float(z)} for row, t, z in zip(res.base_table(), truth_b, check["z"])]
    out = {"robot": spec.robot, "nominal": entry.nominal, "control_period_s": dt,
           "durations_s": {"excitation": d_exc, "validation": d_val, "tracking": d_track},
           "truth": {"viscous": true.viscous.tolist(), "coulomb": true.coulomb.tolist(),
                     **{k: v for k, v in spec.truth.items() if k not in ("viscous", "coulomb")}},
           "torque_noise": sigma, "encoder_counts": list(spec.encoder_counts),
           "identification": {k: v for k, v in res.summary().items() if k not in ("parameters", "base")},
           "base": {k: v for k, v in check.items() if k != "z"}, "base_parameters": base_rows,
           "validation": {"per_joint_rms": val.per_joint_rms.tolist(), "rms_over_sigma": ratio.tolist(),
                          "max_rms_over_sigma": float(ratio.max()), "torque_rms_rel": val.torque_rms_rel},
           "tracking": track, "tracking_ratio": track["identified"]["over_true"],
           "nominal_ratio": track["nominal"]["over_true"], "seconds": {**times, "total_s": time.perf_counter() - t_start},
           "spec": {k: v for k, v in asdict(spec).items() if k != "processing"}}
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, log in logs.items():
            log.save(out_dir / f"{name}.npz")
        (out_dir / "summary.json").write_text(json.dumps(out, indent=1, default=float))
    m = true.robot.model
    units = ["N" if "P" in m.joints[m.getJointId(j)].shortname() else "N m" for j in true.robot.actuated_joints]
    out["_arrays"] = {"validation": val, "joints": [f"{j} [{u}]" for j, u in zip(true.robot.actuated_joints, units)]}
    return out



def _excitation_estimate(prepared, spec: Spec, full: bool, seed: int) -> dict:
    """One noise draw of `spec`'s excitation run (closed loop, encoders, measured efforts, all seeded by
    `seed`) on its `setup(spec)`, identified and checked against the truth (`base_check`)."""
    entry, true, dt, model, nominal = prepared
    log = closed_loop(true, spec.controller, nominal, entry.trajectory(spec.excitation),
                      spec.durations["full" if full else "fast"][0], dt, sensors(spec), seed, spec.controller_params)
    res = identify(entry.load(), [recording(log, float(spec.torque_noise), seed, spec.log_every)], spec.processing,
                   model=model)
    check = base_check(res.estimate, res.basis.K @ true.standard(model))
    return {"seed": seed, **{k: v for k, v in check.items() if k != "z"}, "z": check["z"].tolist(),
            "names": [r["combination"] for r in res.base_table()]}


def draws(spec: Spec, n: int, full: bool = False, out_dir=None, progress=None) -> dict:
    """The sigma checked over n independent noise draws of the excitation run on the same true robot
    (module doc): per draw the share within 3 sigma, chi^2 / n_b and max |z|; pooled, the z outside 3 sigma
    against the 0.27 % expected, the draws with every base parameter inside against the 0.9973^n_b bound,
    the mean chi^2 / n_b, the variance of z, and each parameter's mean z over the draws times sqrt(n) (a
    standard normal each without bias: the largest named, against the 95 % bound of the largest of n_b).
    With out_dir, each draw is appended to draws.jsonl as it ends and a rerun resumes from it (draws of
    another spec or duration are refused). progress(k, n): after each draw."""
    if not 1 <= int(n) <= 1000:
        raise InputError(f"draws: n must be 1-1000 noise draws, got {n}")
    seeds = [spec.seed + 1000 * (k + 1) for k in range(int(n))]  # apart from the experiment's own seeds
    key = {"spec": asdict(spec), "full": bool(full)}  # every setting: a draw of another one is not this check's
    done = {}
    path = None
    if out_dir is not None:
        path = Path(out_dir) / "draws.jsonl"
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists():
            for line in path.read_text().splitlines():
                row = json.loads(line)
                if row.get("key") != json.loads(json.dumps(key, default=float)):
                    raise InputError(f"{path}: draws of another experiment (its robot, truth, runs, noise or "
                                     "processing differ); use another --out")
                done[row["seed"]] = row
    prepared = setup(spec) if any(seed not in done for seed in seeds) else None
    for k, seed in enumerate(seeds):
        if seed not in done:
            row = {"key": key, **_excitation_estimate(prepared, spec, full, seed)}
            done[seed] = json.loads(json.dumps(row, default=float))
            if path is not None:
                with path.open("a") as f:
                    f.write(json.dumps(row, default=float) + "\n")
        if progress is not None:
            progress(k + 1, len(seeds))
    rows = [done[s] for s in seeds]
    Z = np.array([r["z"] for r in rows])
    nb = Z.shape[1]
    mean_z = Z.mean(axis=0)
    from scipy.stats import norm  # scipy: only the identification needs it
    t = mean_z * np.sqrt(len(rows))  # N(0, 1) each without bias (z has unit variance)
    worst = int(np.argmax(np.abs(t)))
    return {"robot": spec.robot, "full": bool(full), "draws": len(rows), "base_parameters": nb,
            "per_draw": [{k: r[k] for k in ("seed", "within_3sigma", "max_abs_z", "chi2_per_dof")} for r in rows],
            "outside_3sigma": int((np.abs(Z) > 3.0).sum()), "z_count": int(Z.size),
            "outside_expected": float(Z.size * 0.0026998), "all_inside_draws": int((np.abs(Z) <= 3.0).all(axis=1).sum()),
            "all_inside_bound": float(0.9973002 ** nb), "mean_chi2_per_dof": float(np.mean([r["chi2_per_dof"] for r in rows])),
            "z_variance": float(Z.var()), "max_abs_t": float(abs(t[worst])), "max_abs_t_parameter": rows[0]["names"][worst],
            "max_abs_t_bound": float(norm.ppf((1 + 0.95 ** (1 / nb)) / 2)),
            "mean_z": mean_z.tolist()}


# --- command line and report ------------------------------------------------------------------------------
TARGETS = {"within_3sigma": 1.0, "validation": 1.1, "tracking": 1.1}  # issue 25's targets (module doc)


def targets(out: dict) -> list[tuple]:
    """(what, measured, target, met) of the issue's three targets."""
    b, v = out["base"], out["validation"]
    inside = round(b["within_3sigma"] * b["n"])
    return [(f"base parameters within 3 sigma of the truth (chi2/n_b {b['chi2_per_dof']:.3g}, max |z| "
             f"{b['max_abs_z']:.3g})", f"{inside}/{b['n']}", "all", inside == b["n"]),
            (f"validation on {out['spec']['validation']}: RMS(measured - predicted) / sigma, worst joint",
             v["max_rms_over_sigma"], f"<= {TARGETS['validation']}", v["max_rms_over_sigma"] <= TARGETS["validation"]),
            (f"{out['spec']['tracking_controller']} on {out['spec']['tracking']}: RMS error identified / true model",
             out["tracking_ratio"], f"<= {TARGETS['tracking']}", out["tracking_ratio"] <= TARGETS["tracking"])]


def add_arguments(parser, default_out: str):
    parser.add_argument("--out", default=default_out, help="output folder (logs, summary.json)")
    parser.add_argument("--full", action="store_true", help="the book-sized runs (longer excitation and validation)")
    parser.add_argument("--seed", type=int, help="another true robot and noise draw (default: the experiment's)")
    parser.add_argument("--draws", type=int, metavar="N",
                        help="instead: check the sigma over N independent noise draws of the excitation run on the "
                             "same true robot (resumable: OUT/draws.jsonl)")
    parser.add_argument("--json", action="store_true")


def print_draws(out: dict, as_json: bool = False):
    """`draws`' summary, as JSON or as lines."""
    if as_json:
        print(json.dumps({k: v for k, v in out.items() if k != "mean_z"}, default=float, allow_nan=False))
        return
    n, nb = out["draws"], out["base_parameters"]
    print(f"{out['robot']}: {n} noise draws of the {'full' if out['full'] else 'default'} excitation run, "
          f"{nb} base parameters each")
    for r in out["per_draw"]:
        print(f"  seed {r['seed']}: {round(r['within_3sigma'] * nb)}/{nb} within 3 sigma, max |z| "
              f"{r['max_abs_z']:.3g}, chi2/n_b {r['chi2_per_dof']:.3g}")
    print(f"  z outside 3 sigma: {out['outside_3sigma']} of {out['z_count']} (expected {out['outside_expected']:.2g}); "
          f"draws with all inside: {out['all_inside_draws']}/{n} (at least {100 * out['all_inside_bound']:.0f} % "
          f"expected); mean chi2/n_b {out['mean_chi2_per_dof']:.3g}; var(z) {out['z_variance']:.3g}; largest |mean z| "
          f"sqrt(n) {out['max_abs_t']:.3g} ({out['max_abs_t_parameter'][:60]}; 95 % bound without bias "
          f"{out['max_abs_t_bound']:.3g})")


def main(spec: Spec, args, progress_bar=None):
    """An experiment's command: run it (`run`), print the targets' table or (--json) the summary; with
    --draws, `draws` instead."""
    if args.seed is not None:
        spec = replace(spec, seed=args.seed, truth={**spec.truth, "seed": args.seed})
    if args.draws is not None:
        bar = progress_bar(f"{spec.robot} noise draws", unit="draw") if progress_bar else None
        try:
            out = draws(spec, args.draws, args.full, args.out, bar)
        finally:
            if bar is not None:
                bar.close()
        return print_draws(out, args.json)
    out = run(spec, args.full, args.out)
    out.pop("_arrays")
    if args.json:
        print(json.dumps(out, default=float, allow_nan=False))
        return
    i = out["identification"]
    print(f"{spec.robot}: {i['base_parameters']} base parameters from {out['durations_s']['excitation']:g} s of "
          f"{spec.excitation} (condition {i['condition']:.3g}, cutoff {i['cutoff_hz']:.3g} Hz), "
          f"{out['seconds']['total_s']:.0f} s")
    for what, value, target, met in targets(out):
        print(f"  {what}: {value if isinstance(value, str) else f'{value:.3g}'} (target {target}): "
              f"{'met' if met else 'NOT met'}")
    rows = " ".join(f"{k} {v['rms']:.3g}" for k, v in out["tracking"].items())
    print(f"  RMS actuated tracking error [rad or m]: {rows}; nominal / true {out['nominal_ratio']:.3g}")
    print(f"summary.json and logs in {args.out}")


def experiment(spec: Spec, default_out: str):
    """(add_arguments(parser), main(args, progress_bar=None), section(ctx)) of a registered experiment module
    that runs `spec` (the registry's experiment protocol, `report.py`)."""
    def add(parser):
        add_arguments(parser, default_out)

    def run_main(args, progress_bar=None):
        main(spec, args, progress_bar)

    def report_section(ctx):
        return section(ctx, spec)
    return add, run_main, report_section


def plot_validation(val, joints, path, seconds: float = 2.0):
    """Measured against predicted efforts of a validation run (its first `seconds`), one panel per joint,
    with their difference."""
    plt = pyplot()
    n = len(joints)
    keep = val.t <= val.t[0] + seconds
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.6 * n + 0.6), dpi=100, sharex=True, squeeze=False)
    for k, ax in enumerate(axes[:, 0]):
        t = val.t[keep]
        ax.plot(t, val.tau[keep, k], lw=0.6, color="0.55", label="measured")
        ax.plot(t, val.tau_pred[keep, k], lw=1.0, color="C0", label="predicted")
        ax.plot(t, val.tau[keep, k] - val.tau_pred[keep, k], lw=0.6, color="C3", label="difference")
        ax.set_ylabel(joints[k], fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1, 0].set_xlabel("t [s]")
    return finish_figure(fig, path)


def section(ctx, spec: Spec):
    """The report's section of one robot's experiment: the targets, the validation run measured against
    predicted (a figure), the tracking of the three models, the base parameters with 2 sigma."""
    out = run(spec, ctx.full, ctx.out_dir)
    arrays = out.pop("_arrays")
    fig = plot_validation(arrays["validation"], arrays["joints"], ctx.out_dir / "validation.png")
    d, t = out["durations_s"], out["truth"]
    parts = [ctx.para(
        f"The true robot: the registered {spec.robot} with every body's mass and inertia changed by "
        f"{100 * t['change'][0]:.0f}-{100 * t['change'][1]:.0f} %, its centre of mass moved by up to "
        f"{1000 * t['com_shift']:.0f} mm a axis, rotor inertias {t['rotor']:g} and actuator friction (viscous "
        f"{min(t['viscous']):.3g}-{max(t['viscous']):.3g}, Coulomb {min(t['coulomb']):.3g}-{max(t['coulomb']):.3g}) "
        f"added (seed {t['seed']}). {spec.controller} on the nominal model ({out['nominal']}) moves it at "
        f"{1000 * out['control_period_s']:g} ms along {spec.excitation} ({d['excitation']:g} s, identification) and "
        f"{spec.validation} ({d['validation']:g} s, validation), encoders of {spec.encoder_counts[0]:.6g} counts a "
        f"revolution ({spec.encoder_counts[1]:.6g} a metre), measured efforts with noise sigma {out['torque_noise']:g} "
        f"(logged every {spec.log_every} control periods, averaged). IDIM-WLS on the closed-chain model, "
        f"{out['identification']['base_parameters']} base parameters, cutoff {out['identification']['cutoff_hz']:.3g} "
        f"Hz; --full: longer runs."),
        ctx.table(["target", "measured", "target", "met"],
                  [(w, v, tg, "yes" if m else "NO") for w, v, tg, m in targets(out)], "Issue 25's targets"),
        ctx.figure(fig, f"Validation on {spec.validation}: measured and predicted efforts, and their difference"),
        ctx.table(["controllers' model", "RMS actuated error [rad or m]", "over the true model's", "RMS task error"],
                  [(k, v["rms"], v["over_true"], ", ".join(f"{x:.3g}" for x in v["rms_task"]))
                   for k, v in out["tracking"].items()],
                  f"{spec.tracking_controller} on {spec.tracking} ({d['tracking']:g} s), the same plant and sensors"),
        ctx.table(["base parameter", "true", "identified", "± 2 sigma", "z"],
                  [(r["combination"][:70], r["true"], r["value"], r["two_sigma"], r["z"]) for r in out["base_parameters"]],
                  "Base parameters: the truth, the estimate with 2 sigma, z = (identified - true) / sigma")]
    return Section("".join(parts), out)
