"""parallel_dyn: dynamics and control of parallel (closed-chain) robots on Pinocchio 4.

    import parallel_dyn as pd
    robot = pd.load("delta")                 # a registered robot (pd.robots() lists them)
    rd = robot.create_data()
    qa, q = pd.kinematics.inverse_kinematics(robot, rd, [0.0, 0.0, -0.6])
    pd.register("path/to/my_robot")          # a robot folder of your own (see parallel_dyn.registry)
"""
from . import closure, dynamics, kinematics, registry  # noqa: F401
from .errors import (ClosureError, DescriptionError, InputError, ParallelDynError,  # noqa: F401
                     SimulationDiverged, SingularityError, UnknownNameError, UnreachablePoseError)
from .params import load_params  # noqa: F401
from .registry import register  # noqa: F401
from .robot import Robot, RobotData, load, load_urdf, robots  # noqa: F401

__version__ = "0.1.0"
