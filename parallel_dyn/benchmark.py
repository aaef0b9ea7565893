"""Timing of the core algorithms (benchmarks measure; tests assert correctness)."""
from __future__ import annotations

import json
import timeit

import numpy as np
import pinocchio as pin

from . import closure, dynamics, kinematics
from .robot import load, robots


def _median_us(fn, repeat, number=None):
    number = number or max(1, repeat // 10)
    times = timeit.repeat(fn, number=number, repeat=max(5, repeat // number))
    return 1e6 * float(np.median(times)) / number


def core_timings(name: str, repeat: int = 200, seed: int = 0) -> dict:
    """Median wall times [us] for one robot at its home configuration."""
    r = load(name)
    rd = r.create_data()
    rng = np.random.default_rng(seed)
    q = closure.solve_closure(r, rd, r.q_home)
    v = kinematics.velocity_map(r, rd, q) @ rng.uniform(-0.2, 0.2, r.n_act)
    a = kinematics.complete_acceleration(r, rd, q, v, rng.uniform(-1, 1, r.n_act))
    qa = q[r.idx_qa]

    def solve():  # warm-started closure solve after a 1 mrad / 1 mm actuator step
        q0 = q.copy()
        q0[r.idx_qa] = qa + 1e-3
        closure.solve_closure(r, rd, q0)

    tau = dynamics.inverse_dynamics(r, rd, q, v, a).tau_a
    dynamics.setup_forward_dynamics(r, rd, dynamics.ForwardDynamicsSettings(100.0, 20.0))
    tau_full, dt = r.S.T @ tau, 1e-4

    def fd_step():
        acc = dynamics.forward_dynamics(r, rd, q, v, tau_full)
        pin.integrate(r.model, q, (v + dt * acc) * dt)

    return {"robot": name, "nq": r.nq, "nv": r.nv, "nc": r.nc,
            "closure_solve_us": _median_us(solve, repeat // 4 or 1),
            "inverse_dynamics_us": _median_us(lambda: dynamics.inverse_dynamics(r, rd, q, v, a), repeat),
            "fd_step_us": _median_us(fd_step, repeat),
            "constraintDynamics_us": _median_us(lambda: dynamics.forward_dynamics(r, rd, q, v, tau_full), repeat),
            "rnea_us": _median_us(lambda: pin.rnea(r.model, rd.data, q, v, a), repeat)}


def run_core_benchmark(names=None, json_out=False, repeat=200):
    rows = [core_timings(n, repeat) for n in (names or robots())]
    if json_out:
        print(json.dumps(rows, indent=1))
        return rows
    print(f"{'robot':<20}{'nq/nv/nc':>12}{'closure solve':>15}{'inverse dyn':>13}{'FD step':>10}"
          f"{'constraintDyn':>15}{'rnea':>8}   (median, us)")
    for x in rows:
        print(f"{x['robot']:<20}{str(x['nq']) + '/' + str(x['nv']) + '/' + str(x['nc']):>12}"
              f"{x['closure_solve_us']:>15.1f}{x['inverse_dynamics_us']:>13.1f}{x['fd_step_us']:>10.1f}"
              f"{x['constraintDynamics_us']:>15.1f}{x['rnea_us']:>8.1f}")
    return rows


def veloce_extended_l1_rtf(duration: float = 1.0) -> dict:
    """Real-time factor (simulated s per wall s) of the 10 kHz Veloce closed loop with extended L1,
    in the veloce-l1 reproduction setup (full plant, friction, payload, encoders); reference sampling
    and feed-forward precomputation excluded (they are done once per trajectory)."""
    from . import controllers as ctl, simulation as S, trajectories
    from .nominal import veloce_book_feedforward
    from .studies import veloce_l1
    robot = load("veloce")
    dt = 1e-4
    times = np.arange(int(round(duration / dt))) * dt
    ref = trajectories.sample_actuated(robot, robot.create_data(), trajectories.get("veloce", "pick-and-place"), times)
    ref.tau_ff = veloce_book_feedforward(ref)
    opts = veloce_l1.plant_options(robot, veloce_l1.PlantSetup(), dt)
    out = {}
    for log_state in (True, False):
        opts.log_state = log_state
        log = S.simulate(robot, ctl.create("extended_l1", None, 4, dt, veloce_l1._NoModel()), ref, opts)
        out["rtf_log_state" if log_state else "rtf"] = log.metadata["real_time_factor"]
    out["step_us"] = 1e6 * dt / out["rtf"]
    return out
