"""Closed-loop simulation: a plant (the full closed-chain model), sensors, a controller at its own period
with zero-order hold, and Pinocchio's constrained forward dynamics integrated at a finer step.

    from parallel_dyn import simulation as S
    log = S.simulate(robot, controller, ref, S.SimulationOptions(sensors=S.Sensors(counts_per_rev=2**16)))

The parts: options.py (what a run is asked to do), plant.py (the plant and its step), sensors.py,
loop.py (the loop, the definition), engines.py (the compiled engines and what they honour), log.py.
"""
from .engines import bare_step_seconds  # noqa: F401
from .log import SimulationLog, load_log, versions  # noqa: F401
from .loop import simulate  # noqa: F401
from .options import Friction, Payload, PhaseSwitch, Sensors, SimulationOptions, check_options  # noqa: F401
from .plant import add_payload, project_state  # noqa: F401
