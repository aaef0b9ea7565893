"""`parallel-dyn identify` (and the other identification commands: excite, calibrate): arguments and output."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import registry
from ..robot import load_urdf
from ..simulation import Sensors
from . import calibration as C
from .data import Processing, read
from .excitation import excite
from .model import IdentificationModel
from .pipeline import identify, one_blas_thread
from .robot_file import write_robot


def robot_arg(text: str):
    """A robot by registered name, or a robot file (a path to an existing .urdf)."""
    p = Path(text)
    if p.suffix.lower() in (".urdf", ".xml") or p.is_file():
        if not p.is_file():
            raise FileNotFoundError(f"{p}: no such robot file")
        return load_urdf(p)
    return registry.load(text)


def add_simulate_options(s):
    """The `simulate` options of the identification workflow."""
    s.add_argument("--trajectory-file", metavar="TRAJ.yaml", help="a trajectory file (e.g. `excite --out`)")
    s.add_argument("--nominal", metavar="NAME|FILE", help="the controllers' model (default: the robot's nominal)")
    s.add_argument("--control-period", type=float, metavar="S", help="default: the robot's registered one (or 1 ms)")
    s.add_argument("--encoder-counts", type=float, metavar="N",
                   help="encoder counts per revolution (per metre for prismatic joints) on the actuated joints")
    s.add_argument("--torque-noise", type=float, default=0.0, metavar="SIGMA",
                   help="standard deviation [N m or N] of the logged measured effort tau_meas (not the applied one)")
    s.add_argument("--friction", type=float, nargs=2, metavar=("FV", "FC"),
                   help="viscous [N m s/rad or N s/m] and Coulomb [N m or N] friction on the actuated joints")


def simulate_inputs(args):
    """(robot, trajectory) of a `simulate` command: a name or a robot file; a registered trajectory or a file."""
    if (args.trajectory is None) == (args.trajectory_file is None):
        raise ValueError("give one of --trajectory NAME and --trajectory-file FILE")
    is_file = Path(args.robot).suffix.lower() in (".urdf", ".xml") or Path(args.robot).is_file()
    robot = robot_arg(args.robot) if is_file else args.robot
    traj = registry.trajectory_file(args.trajectory_file) if args.trajectory_file else args.trajectory
    return robot, args.controller, traj


def simulate_options(args) -> dict:
    if args.torque_noise is not None and not (np.isfinite(args.torque_noise) and args.torque_noise >= 0):
        raise ValueError(f"--torque-noise must be finite and >= 0, got {args.torque_noise}")
    n = args.encoder_counts
    sensors = None if n is None else Sensors(counts_per_rev=n, counts_per_m=n)
    nominal = None if args.nominal is None else (robot_arg(args.nominal) if Path(args.nominal).suffix or
                                                 Path(args.nominal).is_file() else args.nominal)
    return {"nominal": nominal, "sensors": sensors, "friction": args.friction, "control_period": args.control_period,
            "torque_noise": args.torque_noise}


def add_identify(sub):
    s = sub.add_parser("identify", help="dynamic identification (IDIM-WLS) of a robot from logged positions "
                                        "and efforts; writes the robot file with the identified parameters")
    s.add_argument("robot", help="robot name or robot file (.urdf): the nominal model")
    s.add_argument("--log", action="append", required=True, metavar="RUN.npz",
                   help="a run (a simulate --out log, or an npz with t, qa, tau); repeatable")
    s.add_argument("--validate", metavar="RUN2.npz", help="a run kept out of the estimation, to predict")
    s.add_argument("--method", choices=("wls", "ols"), default="wls")
    s.add_argument("--cutoff", type=float, metavar="HZ", help="low-pass cutoff (default: sampling rate / 20)")
    s.add_argument("--decimate", type=int, metavar="N", help="keep one sample in N after filtering")
    s.add_argument("--coulomb-velocity", type=float, default=0.0, metavar="V",
                   help="Coulomb friction as tanh(v / V) (default 0: sign(v))")
    s.add_argument("--no-zoh", action="store_true",
                   help="the efforts are sampled with the positions (synthetic data), not held over the period")
    s.add_argument("--min-speed", type=float, default=Processing.min_speed, metavar="F",
                   help="leave out a joint's rows below this fraction of its peak speed (default %(default)s)")
    s.add_argument("--consistent", action="store_true",
                   help="write a physically consistent estimate (masses > 0, inertias positive definite at the "
                        "CoM) that reproduces the base parameters, by log-Cholesky least squares")
    s.add_argument("--out", required=True, help="the robot file to write (.urdf)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_identify)


def cmd_identify(args):
    out = Path(args.out)
    if out.is_dir():
        raise ValueError(f"--out {out}: is a folder; give the robot file to write (NAME.urdf)")
    robot = robot_arg(args.robot)
    recs = [read(p) for p in args.log]
    model = IdentificationModel(robot, coulomb_velocity=args.coulomb_velocity)
    res = identify(robot, recs, Processing(cutoff_hz=args.cutoff, decimate=args.decimate, zoh=not args.no_zoh,
                                            min_speed=args.min_speed), args.method, model,
                   consistent=args.consistent)
    note = f"{args.method.upper()}{' consistent' if args.consistent else ''} from {', '.join(args.log)}"
    write_robot(robot, model, res.standard, out, note=note)
    summary = res.summary()
    summary["robot_file"] = str(out)
    if args.validate:
        summary["validation"] = res.validate(read(args.validate)).summary()
    if args.json:
        print(json.dumps(summary, allow_nan=False, default=lambda x: None))
        return
    e = res.estimate
    print(f"{robot.name}: {summary['base_parameters']} base parameters of {model.n}, {e.rows} equations, "
          f"condition {e.condition:.4g}, {e.method.upper()} (cutoff {summary['cutoff_hz']:.3g} Hz, one sample in "
          f"{summary['decimate']})")
    print(f"  {'base parameter':<58}{'value':>13}{'+-2 sigma':>12}{'sigma %':>9}")
    for row in summary["base"]:
        print(f"  {row['combination'][:56]:<58}{row['value']:>13.6g}{row['two_sigma']:>12.3g}{row['rel_std_pct']:>9.3g}")
    print("  joint residuals [N m or N]: sigma " + " ".join(f"{x:.4g}" for x in e.sigma_e)
          + "; relative RMS " + " ".join(f"{x:.3g}" for x in e.rel_rms))
    if res.consistent is not None:
        c = summary["consistent"]
        print(f"  consistent estimate: base parameters within {c['max_fit_sigma']:.3g} sigma of the fit, smallest "
              f"pseudo-inertia eigenvalue {c['min_pseudo_inertia_eig']:.3g} kg m^2")
    if args.validate:
        v = summary["validation"]
        print(f"  validation on {args.validate}: relative RMS {v['torque_rms_rel']:.4g}; per joint "
              + " ".join(f"{x:.4g}" for x in v["per_joint_rms"]) + "; noise floor "
              + " ".join(f"{x:.4g}" for x in v["noise_floor"]))
    print(f"wrote {out}")



def add_excite(sub):
    s = sub.add_parser("excite", help="an excitation trajectory (finite Fourier series) minimising the condition "
                                      "number of the base regressor within the robot's limits")
    s.add_argument("robot", help="robot name or robot file (.urdf)")
    s.add_argument("--duration", type=float, required=True, metavar="S", help="one period [s]")
    s.add_argument("--harmonics", type=int, default=3, metavar="N")
    s.add_argument("--amplitude", type=float, nargs="+", default=[0.05], metavar="A",
                   help="velocity amplitude of the initial guesses [task units / s]: one, or one per task coordinate "
                        "(default %(default)s)")
    s.add_argument("--center", type=float, nargs="+", metavar="X",
                   help="the series' mean pose in task coordinates (default: the home pose)")
    s.add_argument("--restarts", type=int, default=2)
    s.add_argument("--evaluations", type=int, default=300, metavar="N", help="Nelder-Mead evaluations per start")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--out", required=True, metavar="TRAJ.yaml")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_excite)


def cmd_excite(args):
    robot = robot_arg(args.robot)
    with one_blas_thread():
        amplitude = args.amplitude[0] if len(args.amplitude) == 1 else np.array(args.amplitude)
        if np.size(amplitude) not in (1, robot.n_task):
            raise ValueError(f"--amplitude: give one value or {robot.n_task} (one per task coordinate "
                             f"{', '.join(robot.task_names)}), got {len(args.amplitude)}")
        e = excite(robot, args.duration, args.harmonics, amplitude=amplitude, restarts=args.restarts,
                   max_evaluations=args.evaluations, seed=args.seed, center=args.center)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(e.yaml(out.stem))
    summary = {"cond": e.cond, "cond_initial": e.cond_initial, "violation": e.violation,
               "evaluations": e.evaluations, "trajectory_file": str(out)}
    if args.json:
        print(json.dumps(summary))
        return
    print(f"{robot.name}: cond {e.cond:.4g} (initial guess {e.cond_initial:.4g}), limit violation {e.violation:.3g}, "
          f"{e.evaluations} evaluations; wrote {out}")


def add_calibrate(sub):
    s = sub.add_parser("calibrate", help="kinematic calibration of a U-P-S robot (joint centres, leg offsets) "
                                         "from leg readings and measured platform poses; or --plan the poses")
    s.add_argument("robot", help="robot name or robot file (.urdf): the nominal model")
    s.add_argument("--measurements", metavar="M.csv",
                   help="columns l1..ln (the legs' readings [m], actuator order), x, y, z [m], roll, pitch, yaw "
                        "[rad] (R = Rz(yaw) Ry(pitch) Rx(roll)), the pose of the task frame in the base frame")
    s.add_argument("--plan", type=int, metavar="N", help="instead: write N measurement poses chosen by observability")
    s.add_argument("--pool", type=int, default=1000, metavar="K", help="--plan: random candidates in the workspace box")
    s.add_argument("--spread", type=float, default=C.SPREAD, metavar="F",
                   help=f"--plan: the robot's workspace box widened F times about its centre (default {C.SPREAD:g}), "
                        "the reachable poses in it")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--validate", metavar="V.csv", help="other measurements, for the pose RMS out of the fit")
    s.add_argument("--position-noise", type=float, default=0.01, metavar="MM", help="per axis (default %(default)s)")
    s.add_argument("--orientation-noise", type=float, default=0.005, metavar="DEG", help="per axis (default %(default)s)")
    s.add_argument("--leg-noise", type=float, default=0.0, metavar="MM", help="of the readings (a quantum q: q / sqrt(12))")
    s.add_argument("--out", required=True, help="the calibrated robot file (.urdf), or with --plan the poses (.csv)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_calibrate)


def cmd_calibrate(args):
    if (args.plan is None) == (args.measurements is None):
        raise ValueError("give one of --measurements M.csv and --plan N")
    out = Path(args.out)
    if out.is_dir():
        raise ValueError(f"--out {out}: is a folder; give the file to write")
    legs = C.ups_legs(robot_arg(args.robot))
    noise = C.Noise(args.position_noise * C.MM, float(np.radians(args.orientation_noise)), args.leg_noise * C.MM).check()
    if args.plan is not None:
        p = C.plan(legs, args.plan, pool=args.pool, seed=args.seed, noise=noise, spread=args.spread)
        C.write_poses(out, p.poses, p.readings)
        summary = {"poses": len(p.poses), "candidates": p.candidates, "refused": p.refused, "file": str(out),
                   "max_sigma_mm": float(p.observability.sigma.max() / C.MM), **p.observability.summary()}
        if args.json:
            print(json.dumps(summary))
            return
        print(f"{legs.robot.name}: {len(p.poses)} poses of {p.candidates} candidates, O1 {p.observability.index:.4g}, "
              f"condition {p.observability.condition:.4g}, predicted sigma <= {summary['max_sigma_mm']:.3g} mm; "
              f"wrote {out} (the readings l1..ln reach each pose on the nominal robot)")
        return
    cal = C.calibrate(legs, C.read_measurements(args.measurements, legs), noise)
    C.write_calibrated(legs, cal.geometry, out, note=f"from {args.measurements}")
    summary = cal.summary()
    summary["robot_file"] = str(out)
    if args.validate:
        val = C.read_measurements(args.validate, legs, min_poses=1)
        C.check_measurements(legs, val)
        summary["validation"] = cal.validate(val)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
        return
    sig = summary["sigma_mm"]
    print(f"{legs.robot.name}: {cal.poses} poses, {7 * legs.n} parameters, condition {cal.observability.condition:.4g}, "
          f"O1 {cal.observability.index:.4g}, noise factor {cal.noise_factor:.3g}")
    print(f"  pose RMS {summary['pose_rms_mm_before']:.4g} mm -> {summary['pose_rms_mm_after']:.4g} mm (noise floor "
          f"{summary['noise_floor_mm']:.3g}), orientation {summary['orientation_rms_deg_before']:.4g} -> "
          f"{summary['orientation_rms_deg_after']:.4g} deg")
    print(f"  {'leg':<6}{'a - nominal [mm]':>27}{'d - nominal [mm]':>27}{'offset [mm]':>13}{'max sigma [mm]':>16}")
    ch = summary["change_mm"]
    for i in range(legs.n):
        worst = max(max(sig["a"][i]), max(sig["d"][i]), sig["leg_offset"][i])
        print(f"  {i + 1:<6}" + "".join(f"{v:9.4f}" for v in ch["a"][i]) + "".join(f"{v:9.4f}" for v in ch["d"][i])
              + f"{ch['leg_offset'][i]:13.4f}{worst:16.3g}")
    if args.validate:
        v = summary["validation"]
        print(f"  validation on {args.validate} ({v['poses']} poses): pose RMS {v['pose_rms_mm_before']:.4g} -> "
              f"{v['pose_rms_mm_after']:.4g} mm, orientation {v['orientation_rms_deg_before']:.4g} -> "
              f"{v['orientation_rms_deg_after']:.4g} deg")
    print(f"wrote {out} (leg offsets folded into the S points: its leg coordinates are the readings)")
