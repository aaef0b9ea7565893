"""Exception types. Every error the toolkit raises on bad input derives from `ParallelDynError`."""


class ParallelDynError(Exception):
    """Base class of all parallel_dyn errors."""


class UnknownNameError(ParallelDynError, KeyError):
    """A robot, trajectory, joint, frame or controller name that does not exist."""

    def __str__(self):  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class DescriptionError(ParallelDynError, ValueError):
    """A malformed robot description: the message names the file and the element."""


class InputError(ParallelDynError, ValueError):
    """A numeric input with the wrong size or a non-finite value."""


class LogFileError(ParallelDynError, ValueError):
    """A file that is not a readable simulation log (truncated, no metadata, not an npz); names the file."""


class UnderactuatedError(InputError):
    """A function that needs an inverse model (one coordinate per actuator: task-space functions, inverse
    kinematics and dynamics) asked of a robot with fewer actuators than degrees of freedom, or whose
    actuators drive tendons; names the unactuated DOFs."""


class ReducedPlantUnavailable(InputError):
    """The robot's structure is not one a reduced plant represents (the message says where)."""


class ClosureError(ParallelDynError, RuntimeError):
    """The loop-closure equations could not be solved (names the worst loop, or joint coupling, and its residual)."""


class UnreachablePoseError(ParallelDynError, ValueError):
    """A task pose that the robot cannot reach (names the leg/chain)."""


class SingularityError(ParallelDynError, RuntimeError):
    """A configuration at (or too close to) a type-I or type-II singularity."""


class SimulationDiverged(ParallelDynError, RuntimeError):
    """A simulation produced a non-finite or exploding state."""


class NativeBuildError(ParallelDynError, RuntimeError):
    """The compiled code (parallel_dyn.native) cannot be built or loaded: no compiler, headers or
    CMake configuration missing, a compile error (the message carries the compiler's output)."""
