"""The Veloce's benchmark for `parallel-dyn bench`: the 10 kHz extended-L1 closed loop's real-time factor."""
from __future__ import annotations

import numpy as np

from ... import batch, benchmark, controllers as ctl, simulation as S, trajectories
from ...robot import load
from . import l1_study
from .feedforward import book_feedforward


def extended_l1_rtf(timings: dict, options) -> dict:
    """`rtf` with the bare calls of this bench run's timings, and its summary line."""
    v = rtf(bare_calls_us=benchmark.bare_step_us(timings))
    v["summary"] = (f"Veloce 10 kHz extended L1 (veloce-l1 setup): real-time factor {v['rtf']:.2f} ({v['step_us']:.1f} us "
                    f"per control step = {v['ratio']:.2f} x its bare Pinocchio calls {v['bare_calls_us']:.1f} us; bound "
                    f"with everything else free: {v['rtf_bound']:.1f}; engine {v['engine']}); engine='python': "
                    f"{v['rtf_python']:.2f} ({v['step_us_python']:.1f} us)")
    return v


def rtf(duration: float = 1.0, bare_calls_us: float | None = None, repeat: int = 3) -> dict:
    """Real-time factor (simulated s per wall s) of the 10 kHz Veloce closed loop with extended L1,
    in the veloce-l1 reproduction setup (full plant, friction, payload, encoders); reference sampling
    and feed-forward precomputation excluded (they are done once per trajectory). Best of `repeat`
    runs per configuration (the machine's load only ever slows a run down); engine 'auto' (the
    compiled loop) and engine='python' with the Python law, i.e. the code before parallel_dyn.native."""
    robot = load("veloce")
    dt = 1e-4
    times = np.arange(int(round(duration / dt))) * dt
    ref = batch.actuated_reference(robot, trajectories.get("veloce", "pick-and-place"), times)
    ref.tau_ff = book_feedforward(ref)
    opts = l1_study.plant_options(robot, l1_study.PlantSetup(), dt)
    out = {}
    for engine in ("python", "auto"):
        opts.engine = engine
        for log_state in (True, False):
            opts.log_state = log_state
            c = ctl.create("extended_l1", None, 4, dt, l1_study.NoModel())  # engine python: Python law too
            rtf = []
            for _ in range(repeat):
                log = S.simulate(robot, c, ref, opts)
                rtf.append(log.metadata["real_time_factor"])
            key = ("rtf_log_state" if log_state else "rtf") + ("_python" if engine == "python" else "")
            out[key] = max(rtf)
        if engine == "auto":
            out["engine"] = log.metadata["engine"]
    out["step_us"] = 1e6 * dt / out["rtf"]
    out["step_us_python"] = 1e6 * dt / out["rtf_python"]
    out["bare_calls_us"] = bare_calls_us or benchmark.bare_step_us(benchmark.core_timings("veloce"))  # one of each per control step
    out["ratio"] = out["step_us"] / out["bare_calls_us"]
    out["rtf_bound"] = 1e6 * dt / out["bare_calls_us"]  # if everything but Pinocchio cost nothing
    return out
