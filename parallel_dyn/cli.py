"""Command line: `parallel-dyn COMMAND ...`. Errors print one line and exit with code 2."""
from __future__ import annotations

import argparse
import atexit
import contextlib
import csv
import json
import multiprocessing
import os
import sys
from pathlib import Path

import numpy as np

from . import batch, closure, kinematics, native, packages, progress, registry, workspace as W
from .benchmark import run_bench
from .design import objectives as design_objectives, optimize as design_optimize, space as design_space
from .errors import DescriptionError, InputError, ParallelDynError
from .identification import commands as identification_commands
from .importers import FORMATS, import_file
from .mjcf import export_mjcf
from .plots import check_figure_path, plot_efforts
from .report import reproduce_command
from .robot import load_urdf
from .studies import simulate
from .studies.runner import connect, json_safe
from .version import __version__
from .viz import view_command


def _cmd_robots(args):
    rows, broken = [], []
    for entry in registry.entries():
        try:  # one invalid robot (of a user's folder, say) does not hide the others
            r = entry.load()
            rd = r.create_data()
            q = closure.solve_closure(r, rd, r.q_home)
        except ParallelDynError as e:
            broken.append(f"{entry.name}: {e}")
            continue
        rows.append({"name": entry.name, "dof": kinematics.mobility(r, rd, q), "actuators": r.n_act,
                     "closures": len(r.closures), "nq": r.nq, "nv": r.nv, "task": list(r.task_names),
                     "trajectories": entry.trajectory_names(), "plant": entry.plant, "folder": str(entry.folder),
                     "doc": entry.doc})
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print(f"{'robot':<20}{'DOF':>4}{'actuators':>10}{'closures':>9}  {'task coordinates':<24}what")
        for row in rows:
            print(f"{row['name']:<20}{row['dof']:>4}{row['actuators']:>10}{row['closures']:>9}  "
                  f"{' '.join(row['task']):<24}{row['doc']}")
    if broken:
        raise DescriptionError(f"{len(broken)} registered robot(s) cannot be loaded: {'; '.join(broken)}")


def _cmd_build_urdf(args):
    if args.all == bool(args.name):
        raise SystemExit("error: give a robot NAME or --all")  # argparse-style usage error
    paths = registry.build_all() if args.all else registry.write_urdf(args.name)
    for p in paths:
        print(f"wrote {p.relative_to(p.parents[1])}")


def _cmd_inverse_dynamics(args):
    if args.samples > MAX_SAMPLES:
        raise ValueError(f"--samples {args.samples:.3g} is more than the limit of {MAX_SAMPLES:.0e} samples")
    if args.plot:
        check_figure_path(args.plot)  # before the computation, not after it
    entry = registry.get(args.robot)
    robot = entry.load()
    traj = entry.trajectory(args.trajectory)
    ts = traj.times(args.samples)
    tau = batch.inverse_dynamics(robot, traj, ts).tau_a  # the robot's closed forms where it has them
    if not np.all(np.isfinite(tau)):
        raise RuntimeError("non-finite actuator effort computed")  # never write NaN
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t"] + list(robot.actuated_joints))
        for t, row in zip(ts, tau):
            w.writerow([repr(float(t))] + [repr(float(v)) for v in row])
    if args.plot:
        plot_efforts(ts, tau, robot, f"{robot.name}: {traj.name}", args.plot)
    print(f"{robot.name} {traj.name}: {len(ts)} samples, efforts in [{tau.min():.4g}, {tau.max():.4g}] -> {args.csv}")


def _parse_params(items):
    out = {}
    for it in items or []:
        key, sep, val = it.partition("=")
        if not sep:
            raise ValueError(f"--param {it!r}: expected KEY=VALUE")
        try:
            out[key] = json.loads(val)
        except json.JSONDecodeError:
            out[key] = val
        if isinstance(out[key], bool) or out[key] is None:  # JSON true/null: no parameter is one
            raise ValueError(f"--param {it!r}: {val!r} is not a parameter value; give a number (or a list)")
    return out


def _cmd_simulate(args):
    if args.out and Path(args.out).is_dir():  # before the run, not after it
        raise ValueError(f"--out {args.out}: is a folder; give the log a file name (e.g. {Path(args.out) / 'run.npz'})")
    params = _parse_params(args.param)
    bar = None if args.json else progress.steps(args.controller)
    try:
        log, summary = simulate.run(*identification_commands.simulate_inputs(args), args.duration, params,
                                    progress=bar, engine=args.engine, plant=args.plant,
                                    **identification_commands.simulate_options(args))
    except KeyboardInterrupt as e:
        if bar is not None:
            bar.close()
        partial = getattr(e, "partial_log", None)
        if args.out and partial is not None:
            partial.save(args.out)
            t_end = partial.metadata["periods_done"] * partial.metadata["options"]["dt_control"]
            print(f"parallel-dyn simulate: interrupted at t = {t_end:.6g} s; the partial log is in {args.out}",
                  file=sys.stderr)
        raise
    if args.out:
        log.save(args.out)  # exactly this file name, whatever its suffix
        summary["log"] = str(args.out)
    if args.json:
        print(json.dumps(json_safe(summary), allow_nan=False))  # strict JSON: an undefined number is null
        return
    print(f"{summary['robot']} / {summary['controller']} / {args.trajectory or args.trajectory_file}: {summary['duration_s']:.3g} s simulated, "
          f"real-time factor {summary['real_time_factor']:.2f} (engine {summary['engine']})")
    print(f"  {'coordinate':<12}{'RMS error':>14}{'max error':>14}")
    for name, r, m in zip(summary["actuated_joints"] + summary["task_names"],
                          summary["rms_joint_error"] + summary["rms_task_error"],
                          summary["max_joint_error"] + summary["max_task_error"]):
        print(f"  {name:<12}{r:>14.4g}{m:>14.4g}")
    if args.out:
        print(f"log: {args.out}")


def _cmd_view(args):
    if not (np.isfinite(args.speed) and args.speed > 0):  # checked even without --log: a typo is a typo
        raise ValueError(f"--speed must be a finite playback factor > 0, got {args.speed}")
    if args.allow_outside_files:  # the robot is loaded below the registry: the flag travels as its environment variable
        os.environ[packages.ALLOW_OUTSIDE_ENV] = "1"
    view_command(args.robot, log=args.log, html=args.html, speed=args.speed)


def all_parser():
    """The command line of `reproduce all`."""
    p = argparse.ArgumentParser(prog="parallel-dyn reproduce all", description="every registered experiment, as an "
                                "HTML report (DIR/index.html; the numbers in DIR/report.json)")
    _report_arguments(p, "out/report")
    return p


def _report_arguments(p, out):
    """The options of a run of report sections: `reproduce all`, an experiment with no command line of its own."""
    p.add_argument("--out", default=out, help=f"output folder (default {out}): index.html, report.json and a "
                                              "folder for each experiment")
    p.add_argument("--full", action="store_true", help="book-sized studies (e.g. whole trajectories, all plant draws)")
    p.add_argument("--json", action="store_true", help="print report.json's numbers and the paths as one JSON "
                                                       "document on stdout")


def experiment_parser(ex, command=None):
    """(module, argparse parser) of a registered experiment's command line, built without running it: its
    module's add_arguments, or, for an experiment without a main, its report section's options
    (`--out DIR [--full] [--json]`). command: the CLI command it was asked from (refused unless it is the
    module's COMMAND, default "reproduce")."""
    mod = ex.load()
    name = ex.name.replace("_", "-")
    runs_by = getattr(mod, "COMMAND", "reproduce")  # an experiment without its own command is reproduced
    if command is not None and runs_by != command:
        raise ValueError(f"{name} is run by `parallel-dyn {runs_by}`, not `{command}`")
    p = argparse.ArgumentParser(prog=f"parallel-dyn {runs_by} {name}", description=ex.title)
    if hasattr(mod, "main"):
        mod.add_arguments(p)
    else:
        _report_arguments(p, f"out/{name}")
    return mod, p


def _cmd_reproduce(args):
    if registry.normalize_name(args.experiment) == "all":
        sub = all_parser().parse_args(args.rest)
        reproduce_command(sub.out, full=sub.full, as_json=sub.json)
        return
    _run_experiment(registry.experiment(args.experiment), "reproduce", args.rest)


def _cmd_study(args):
    _run_experiment(registry.experiment(args.study), "study", args.rest)


def _run_experiment(ex, command, argv):
    """An experiment's own command line (its module's add_arguments / main), or, for an experiment
    that has none, its report section alone (`reproduce NAME --out DIR [--full] [--json]`)."""
    mod, p = experiment_parser(ex, command)
    sub = p.parse_args(argv)
    if hasattr(mod, "main"):
        mod.main(sub, progress_bar=progress.steps)
        return
    reproduce_command(sub.out, full=sub.full, experiments=[ex.name], as_json=sub.json)


def _cmd_experiments(args):
    rows = [{"name": e.name.replace("_", "-"), "robot": e.robot,
             "command": getattr(e.load(), "COMMAND", "reproduce"), "title": e.title}
            for e in registry.experiments().values()]
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    for r in rows:
        print(f"{r['command']:<11}{r['name']:<20}{r['robot']:<16}{r['title']}")


def _cmd_export_mjcf(args):
    print(f"wrote {export_mjcf(args.robot, args.file)}")


def _cmd_bench(args):

    # names resolved here, before the progress bar starts: an unknown name or a bad file fails first
    robots = [registry.load(name) for name in args.robot or ()]
    for f in args.urdf or ():
        robots.append(load_urdf(f))
        robots[-1].name = Path(f).stem  # the table's row: the file (an export's <robot name> is often generic)
    if args.study_scaling < 0:
        raise ValueError(f"--study-scaling must be >= 0 runs, got {args.study_scaling}")
    run_bench(robots or None, json_out=args.json, mujoco=not args.no_mujoco, scaling_runs=args.study_scaling,
              only=_names(args.benchmark))


def _cmd_native(args):
    registry.import_cases()  # they register their extensions
    rows = native.status()
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        for r in rows:
            state = (f"loads (compiled against Pinocchio {r['pinocchio']}): {r['path']}" if r["loaded"]
                     else f"unavailable: {r['reason']}")
            print(f"{r['module']}: {state}")
    return 0 if all(r["loaded"] for r in rows) else 1


MAX_SAMPLES = 1_000_000  # inverse-dynamics samples: ~1 ms each by the general solver: minutes already


def _names(values) -> list[str] | None:
    """The names of an option given comma-separated, repeated or both (action="append"), in order; None
    when it is not given."""
    if values is None:
        return None
    names = [n.strip() for v in values for n in v.split(",")]
    if not all(names):
        raise InputError(f"an empty name in {','.join(values)!r}")
    return names


def _cmd_import(args):
    out = Path(args.out)
    if out.is_dir():
        raise ValueError(f"--out {out}: is a folder; give the file to write (NAME.urdf)")
    res = import_file(args.format, args.files, out, task=args.task, coordinates=args.coordinates,
                      base=args.base, lock=args.lock, actuated=_names(args.actuated),
                      closures=args.closure, cad_tolerance=args.cad_tolerance, root_link=args.root)
    out.write_text(res.urdf_text)
    print(f"wrote {out}\n{res.report()}")
def _cmd_synthesize(args):
    _run_experiment(registry.experiment(args.target), "synthesize", args.rest)




def _cmd_workspace(args):
    if args.plot:
        check_figure_path(args.plot)
    robot = args.robot if args.params is None else registry.load(args.robot, params=args.params)
    if args.compare:
        res = W.compare(robot, args.compare, args.resolution)
        results = [res[k] for k in res if k != "volume_ratio"]
    else:
        results, res = [W.analyse(robot, args.resolution)], None
    if args.plot:
        W.plot(results, args.plot)
    if args.json:
        out = W.public(results[0])
        if res is not None:
            out["compare"] = {**W.public(results[1]), "volume_ratio": res["volume_ratio"]}
        print(json.dumps(out))
        return
    for r in results:
        vol = r["volume_m3"]
        print(f"{r['robot']}: {r['measure']['axes']} measure {r['measure']['value']:.6g} {r['measure']['unit']}"
              + (f" (volume {vol * 1e6:.0f} cm^3)" if vol is not None else "") + f", {r['method']}, "
              f"{r['resolution']} points per axis" + (f", access opening {r['opening_deg']:.0f} deg" if "opening_deg" in r else ""))
        for s in r["slices"]:
            size = s.get("area", s.get("length"))
            print(f"  slice {s['level'] or '-'}: {size:.6g}, extent {s['extent']}, dexterity mean {s['dexterity_mean']:.3g}")
        if "orientation" in r:
            print(f"  orientation at the centre: ranges [deg] {r['orientation']['ranges_deg']}")
    if res is not None and res["volume_ratio"] is not None:
        print(f"volume ratio {results[0]['robot']} / {results[1]['robot']}: {res['volume_ratio']:.3f}")


def _cmd_optimize(args):
    goals = [design_space.parse_goal(t, design_objectives.METRICS) for t in args.objective or ()]
    for c in args.constraint or ():
        design_space.parse_constraint(c)
    settings = design_objectives.Settings(args.resolution, args.kappa, args.orientations, args.trajectory, args.samples)
    settings.check()
    entry = registry.get(args.robot)
    spec = design_objectives.Spec(entry.name, [(g.name, g.sense) for g in goals], list(args.constraint or ()),
                                  vars(settings), None if entry.shipped else str(entry.folder))
    problem = design_optimize.Problem(spec, [design_space.parse_variable(t) for t in args.vary or ()])
    problem.check()
    bar = None if args.json else progress.steps("candidates")
    client = connect(args.workers, args.scheduler)
    try:
        res = design_optimize.optimize(problem, args.out, args.budget, client, args.algorithm, args.pop_size, args.seed,
                                       args.choose, progress=bar)
    finally:
        client.close()
        if bar is not None:
            bar.close()
    s = design_optimize.summary(res)
    if args.json:
        print(json.dumps(json_safe(s), allow_nan=False))
        return
    print(f"{s['robot']}: {s['candidates']} candidates ({s['evaluations']} evaluated now, {s['wall_s']:.1f} s, "
          f"{s['algorithm']}), {s['feasible']} feasible, {s['infeasible']} infeasible, {s['failed']} failed")
    cols = [v.name for v in problem.variables] + spec.metric_names()
    print("  front: " + "  ".join(f"{c:>14s}" for c in cols))
    for r in s["front"][:15]:
        print("         " + "  ".join(f"{r[c]:14.6g}" for c in cols))
    if s["chosen"] is not None:
        print(f"chosen {s['chosen']['key']}: " + ", ".join(f"{c} = {s['chosen'][c]:.6g}" for c in cols))
        print(f"params file: {s['params_file']} (parallel_dyn.load({s['robot']!r}, params=...); "
              f"parallel-dyn workspace {s['robot']} --params ...)")
    print(f"Pareto front, figure and report in {args.out}")


def _whole(text):
    """An argparse type: a whole number, written 201 or 2e3."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (np.isfinite(x) and x == int(x)):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
    return int(x)


def build_parser():
    p = argparse.ArgumentParser(prog="parallel-dyn", description="Dynamics and control of parallel robots",
                                epilog="Conventions: results on stdout (--json: one JSON document), progress and "
                                       "messages on stderr; an experiment writes its files under --out DIR.")
    p.add_argument("--version", action="version", version=f"parallel-dyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("robots", help="list robots with DOF and number of actuators")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_robots)

    s = sub.add_parser("build-urdf", help="regenerate urdf/NAME.urdf from models/NAME (xacro + params)")
    s.add_argument("name", nargs="?")
    s.add_argument("--all", action="store_true")
    s.set_defaults(func=_cmd_build_urdf)

    s = sub.add_parser("inverse-dynamics", help="actuator efforts along a named trajectory")
    s.add_argument("robot")
    s.add_argument("--trajectory", required=True)
    s.add_argument("--samples", type=_whole, default=201, help=f"2 .. {MAX_SAMPLES}")
    s.add_argument("--csv", required=True)
    s.add_argument("--plot", help="figure file, written under exactly this name (format from the suffix: "
                                  ".png, .pdf, .svg; PNG without one); a folder is refused")
    s.set_defaults(func=_cmd_inverse_dynamics)

    s = sub.add_parser("simulate", help="closed-loop simulation of a robot with a controller along a trajectory")
    s.add_argument("robot")
    s.add_argument("--controller", required=True)
    s.add_argument("--trajectory", help="a registered trajectory of the robot")
    s.add_argument("--duration", type=float)
    identification_commands.add_simulate_options(s)
    s.add_argument("--param", action="append", metavar="KEY=VALUE", help="controller parameter (JSON value)")
    s.add_argument("--out", help="log file, written under exactly this name (an npz archive whatever the suffix; "
                                 "a folder is refused); on Ctrl-C it holds the periods run so far")
    s.add_argument("--engine", choices=("auto", "native", "python"), default="auto",
                   help="auto: compiled C++ where it applies (default); python: the Python loop")
    s.add_argument("--plant", choices=("auto", "closed-chain", "reduced"), default="auto",
                   help="auto: the reduced-coordinate plant where the robot fits it and the compiled engine runs "
                        "(default); closed-chain: the tree with its closures (constraintDynamics)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_simulate)

    s = sub.add_parser("reproduce", help="reproduce the book's results: all (HTML report) or one experiment",
                       description="`reproduce all [--out DIR] [--full] [--json]`, or `reproduce EXPERIMENT [its "
                                   "options]` (`reproduce EXPERIMENT --help`; every one takes --out DIR and --json); "
                                   "experiments: `parallel-dyn experiments`")
    s.add_argument("experiment", help="all | an experiment name")
    s.add_argument("rest", nargs=argparse.REMAINDER, help="the experiment's options")
    s.set_defaults(func=_cmd_reproduce)

    s = sub.add_parser("study", help="a registered Monte Carlo study (e.g. extended-ctc, on Dask)",
                       description="`study NAME [its options]` (`study NAME --help`)")
    s.add_argument("study")
    s.add_argument("rest", nargs=argparse.REMAINDER, help="the study's options")
    s.set_defaults(func=_cmd_study)

    s = sub.add_parser("experiments", help="list the registered experiments (robot, command, title)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_experiments)

    s = sub.add_parser("view", help="show a robot (and a simulation log) in meshcat; --html writes a static page")
    s.add_argument("robot", help="robot name or .urdf file")
    s.add_argument("--log", help="simulation log (.npz) of that robot to animate, with its desired and actual paths")
    s.add_argument("--html", help="write a self-contained HTML page and exit (default: serve until Ctrl-C)")
    s.add_argument("--speed", type=float, default=1.0, help="animation playback speed (0.25 = 4 times slower)")
    s.add_argument("--allow-outside-files", action="store_true",
                   help="read (and embed in --html) meshes outside the robot's folder and package roots")
    s.set_defaults(func=_cmd_view)

    s = sub.add_parser("export-mjcf", help="write a MuJoCo model (MJCF) of a robot: bodies, inertias, joints, "
                                           "closures as equality constraints, motors")
    s.add_argument("robot")
    s.add_argument("file")
    s.set_defaults(func=_cmd_export_mjcf)

    s = sub.add_parser("bench", help="benchmark table: bare Pinocchio calls, closure solve, ID, full step and its "
                                     "ratio to the bare calls, MuJoCo step, and each robot's registered benchmarks")
    s.add_argument("--robot", action="append", help="only this robot (repeatable; default: all)")
    s.add_argument("--urdf", action="append", metavar="FILE",
                   help="a robot file (a URDF with parallel_dyn's extension elements, e.g. written by "
                        "`parallel-dyn import`; repeatable), benched beside the --robot ones")
    s.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo step timing")
    s.add_argument("--benchmark", action="append", metavar="NAME",
                   help="only this registered benchmark of the robots (robot.yaml `benchmarks`; repeatable or "
                        "comma-separated; default all)")
    s.add_argument("--study-scaling", type=int, default=0, metavar="RUNS",
                   help="also time the extended-CTC study runner on 1 and 2 workers (4 x RUNS runs each)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_bench)

    s = sub.add_parser("native", help="the compiled modules (built at pip install): whether each loads, its file and "
                                      "the Pinocchio it was compiled against, or why it is unavailable; "
                                      "exit 1 when one is unavailable")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_native)

    s = sub.add_parser("import", help="convert a peer robot format to this toolkit's description (a URDF with "
                                      "closures, actuation, task and home): epr ROBOT.urdf ROBOT.yaml | mjcf MODEL.xml | "
                                      "urdf ROBOT.urdf (docs/importing.md)")
    s.add_argument("format", choices=tuple(FORMATS))
    s.add_argument("files", nargs="+", help="epr: ROBOT.urdf ROBOT.yaml; mjcf: MODEL.xml; urdf: ROBOT.urdf")
    s.add_argument("--out", required=True, help="the URDF to write (exactly this name)")
    s.add_argument("--task", action="append", help="task frame (repeatable: one <task> each; default: the "
                                                   "effector / foot link, or the MJCF's feet)")
    s.add_argument("--coordinates", action="append", help="pose coordinates of each --task, e.g. 'x y z' "
                                                          "(default: the best conditioned, as many as motors)")
    s.add_argument("--base", choices=("fixed", "floating"), default="fixed",
                   help="mjcf: a free joint becomes a weld to the world at its pose (default) or a floating joint")
    s.add_argument("--actuated", action="append", metavar="J1,J2,...", help="the actuated joints, in order "
                   "(comma-separated or repeated). urdf: default the joints named like motors; mjcf: keep only the "
                   "motors of these joints (or actuators of these names), the others' joints passive (a file that "
                   "actuates every joint, as onshape-to-robot's does)")
    s.add_argument("--closure", action="append", metavar="FRAME1:FRAME2[:TYPE]",
                   help="urdf: a loop closed on two frames (repeatable), TYPE ball (default), revolute (about FRAME1's "
                        "z), weld or axes=xz (a point masked to those axes of FRAME1); closing_<name>_1 / _2 pairs "
                        "need none (axes=xy)")
    s.add_argument("--cad-tolerance", type=float, metavar="M",
                   help="urdf, mjcf: the largest loop gap [m] closed by moving an anchor (default 1e-6, or 1e-6 of the "
                        "model's size)")
    s.add_argument("--root", metavar="LINK", help="urdf: re-root the tree at this link, the one fixed to the world "
                                                  "(the joints up to the file's root reversed)")
    s.add_argument("--lock", action="append", metavar="JOINT", help="make this joint fixed (repeatable): a spin "
                                                                    "meant idle that the CAD rounding couples to the task")
    s.set_defaults(func=_cmd_import)
    s = sub.add_parser("synthesize", help="structure synthesis of a registered target motion: ranked mechanisms",
                       description="`synthesize TARGET [its options]` (`synthesize TARGET --help`); targets: the "
                                   "experiments run by `synthesize` in `parallel-dyn experiments`")
    s.add_argument("target")
    s.add_argument("rest", nargs=argparse.REMAINDER, help="the synthesis' options")
    s.set_defaults(func=_cmd_synthesize)
    s = sub.add_parser("optimize", help="dimensional synthesis: params.yaml entries as design variables, workspace, "
                                        "dexterity and force objectives, NSGA-II / CMA-ES on Dask, resumable")
    s.add_argument("robot")
    s.add_argument("--vary", action="append", metavar="PARAM=LO:HI", help="a design variable: a params.yaml entry or "
                   "one component (leg_angles[1]) within bounds, SI (repeatable)")
    s.add_argument("--objective", action="append", metavar="NAME[:max|min]",
                   help=f"repeatable; metrics: {', '.join(sorted(design_objectives.METRICS))}")
    s.add_argument("--constraint", action="append", metavar="A<=B", help="A<=B or A>=B of metrics, parameters and "
                   "numbers, e.g. opening>=180 or '3*(stroke_max-stroke_min)<=1.62' (repeatable)")
    s.add_argument("--budget", type=_whole, default=100, help="candidate evaluations (whole generations)")
    s.add_argument("--pop-size", type=_whole, help="candidates a generation (default: NSGA-II budget/5 in [8, 40], "
                                                   "CMA-ES 4 + 3 ln n)")
    s.add_argument("--algorithm", choices=("auto", "nsga2", "cma"), default="auto",
                   help="auto: NSGA-II for several objectives, CMA-ES for one")
    s.add_argument("--seed", type=_whole, default=1)
    s.add_argument("--choose", default="knee", help="knee (the front's point nearest the ideal) or best:METRIC")
    s.add_argument("--trajectory", help="registered trajectory of peak_force, peak_torque, singularity_margin")
    s.add_argument("--samples", type=_whole, default=51, help="instants along it")
    s.add_argument("--resolution", type=_whole, help="workspace grid points per axis (default 25 with closed forms, else 7)")
    s.add_argument("--kappa", type=float, default=100.0, help="regular workspace: the bound on cond(J)")
    s.add_argument("--orientations", help="regular workspace: 'corners:a,b,c' (the centre and the corners of "
                                          "+-a, b, c about it; default the centre orientation alone)")
    s.add_argument("--workers", type=int, help="local Dask worker processes (default: the number of cores)")
    s.add_argument("--scheduler", help="address of a running Dask scheduler (instead of local workers)")
    s.add_argument("--out", required=True, help="folder: candidates.csv (resumable), pareto.csv/json/png, "
                                                "chosen.params.yaml, summary.json, report.html")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_optimize)
    s = sub.add_parser("workspace", help="reachable workspace: constant-orientation slices, volume, orientation "
                                         "workspace, dexterity; --compare another robot")
    s.add_argument("robot")
    s.add_argument("--compare", metavar="ROBOT", help="a second robot, on the same search box")
    s.add_argument("--params", metavar="FILE", help="the robot with these params.yaml values (e.g. a design "
                                                    "`parallel-dyn optimize` chose: DIR/chosen.params.yaml)")
    s.add_argument("--resolution", type=_whole, help="grid points per axis (default 41 with a closed-form check, else 7)")
    s.add_argument("--plot", help="figure file of the slices, written under exactly this name (format from the "
                                  "suffix: .png, .pdf, .svg; PNG without one); a folder is refused")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_workspace)
    identification_commands.add_identify(sub)
    identification_commands.add_excite(sub)
    identification_commands.add_calibrate(sub)

    return p


def _stop_local_clusters():
    """After Ctrl-C: stop the study's local Dask cluster here, quietly. Left to Dask's own exit hook, a
    cluster interrupted while starting (or slow to close on a loaded machine) prints a traceback."""
    spec = sys.modules.get("distributed.deploy.spec")
    if spec is None:
        return
    atexit.unregister(spec.close_clusters)
    for cluster in list(getattr(spec.SpecCluster, "_instances", ())):
        with contextlib.suppress(BaseException):
            cluster.close(timeout=5)
    for child in multiprocessing.active_children():  # workers the interrupted close left behind
        child.terminate()


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        code = args.func(args)  # a command may return its exit code (`native`: 1 when a module is unavailable)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
    except KeyboardInterrupt:
        _stop_local_clusters()
        print(f"parallel-dyn {args.command}: interrupted", file=sys.stderr)
        return 130  # 128 + SIGINT, as a shell reports it
    except BrokenPipeError:  # `parallel-dyn robots --json | head`: the reader has gone, nothing to report
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python's flush at exit would raise again
        return 141  # 128 + SIGPIPE
    except (ParallelDynError, OSError, ValueError, RuntimeError) as e:
        where = "".join(f" ({n})" for n in getattr(e, "__notes__", ()))  # e.g. which experiment of `reproduce all`
        print(f"parallel-dyn {args.command}: error: {e}{where}", file=sys.stderr)
        return 2
    except SystemExit as e:
        if isinstance(e.code, str):
            print(f"parallel-dyn {args.command}: {e.code}", file=sys.stderr)
            return 2
        raise
    return code if type(code) is int else 0


if __name__ == "__main__":
    sys.exit(main())
