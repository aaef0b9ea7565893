"""Command line: `parallel-dyn COMMAND ...`. Errors print one line and exit with code 2."""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np


def _cmd_robots(args):
    from . import closure, kinematics
    from .robot import load, robots
    rows = []
    for name in robots():
        r = load(name)
        rd = r.create_data()
        q = closure.solve_closure(r, rd, r.q_home)
        rows.append({"name": name, "dof": kinematics.mobility(r, rd, q), "actuators": r.n_act,
                     "closures": len(r.closures), "nq": r.nq, "nv": r.nv, "task": list(r.task_names)})
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"{'robot':<20}{'DOF':>4}{'actuators':>10}{'closures':>9}  task coordinates")
    for row in rows:
        print(f"{row['name']:<20}{row['dof']:>4}{row['actuators']:>10}{row['closures']:>9}  {' '.join(row['task'])}")


def _cmd_build_urdf(args):
    from .build import build_all, write_urdf
    from .robot import normalize_name
    if args.all == bool(args.name):
        raise SystemExit("error: give a robot NAME or --all")  # argparse-style usage error
    paths = build_all() if args.all else write_urdf(normalize_name(args.name))
    for p in paths:
        print(f"wrote {p.relative_to(p.parents[1])}")


def _cmd_inverse_dynamics(args):
    from . import dynamics, trajectories
    from .robot import load
    robot = load(args.robot)
    traj = trajectories.get(args.robot, args.trajectory)
    rd = robot.create_data()
    ts = traj.times(args.samples)
    tau = np.empty((len(ts), robot.n_act))
    for k, t in enumerate(ts):
        x, xd, xdd = traj(t)
        tau[k] = dynamics.inverse_dynamics_task(robot, rd, x, xd, xdd).tau_a
    if not np.all(np.isfinite(tau)):
        raise RuntimeError("non-finite actuator effort computed")  # never write NaN
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t"] + list(robot.actuated_joints))
        for t, row in zip(ts, tau):
            w.writerow([repr(float(t))] + [repr(float(v)) for v in row])
    if args.plot:
        from .plots import plot_efforts
        plot_efforts(ts, tau, robot, f"{robot.name}: {traj.name}", args.plot)
    print(f"{robot.name} {traj.name}: {len(ts)} samples, efforts in [{tau.min():.4g}, {tau.max():.4g}] -> {args.csv}")


def _cmd_benchmark(args):
    from .benchmark import run_core_benchmark
    run_core_benchmark(args.robots or None, json_out=args.json, repeat=args.repeat)


def _cmd_demo(args):
    """The quick-start job: list robots, regenerate nothing, run the Tsai benchmark inverse dynamics."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _cmd_robots(argparse.Namespace(json=False))
    for traj in ("tsai-constant-orientation", "tsai-constant-position"):
        _cmd_inverse_dynamics(argparse.Namespace(robot="gough_stewart", trajectory=traj, samples=201,
                                                 csv=str(out / f"{traj}.csv"), plot=str(out / f"{traj}.png")))


def build_parser():
    p = argparse.ArgumentParser(prog="parallel-dyn", description="Dynamics and control of parallel robots")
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
    s.add_argument("--samples", type=int, default=201)
    s.add_argument("--csv", required=True)
    s.add_argument("--plot")
    s.set_defaults(func=_cmd_inverse_dynamics)

    s = sub.add_parser("benchmark", help="median times of closure solve, inverse dynamics, forward-dynamics step")
    s.add_argument("robots", nargs="*")
    s.add_argument("--repeat", type=int, default=200)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_benchmark)

    s = sub.add_parser("demo", help="quick-start job: robots table + Tsai benchmark inverse dynamics")
    s.add_argument("--out", default="out")
    s.set_defaults(func=_cmd_demo)
    return p


def main(argv=None):
    from .errors import ParallelDynError
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (ParallelDynError, OSError, ValueError, RuntimeError) as e:
        print(f"parallel-dyn {args.command}: error: {e}", file=sys.stderr)
        return 2
    except SystemExit as e:
        if isinstance(e.code, str):
            print(f"parallel-dyn {args.command}: {e.code}", file=sys.stderr)
            return 2
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main())
