"""A "true" robot for identification experiments: the nominal robot with its masses and rotational
inertias changed by a random 10-30 %, its centres of mass moved, rotor inertias added (seeded), and the
friction of its actuators (`TrueRobot`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..robot import Robot
from ..simulation.options import Friction


def altered(robot: Robot, seed: int = 0, change=(0.10, 0.30), com_shift: float = 0.01, rotor=0.0) -> Robot:
    """A copy of `robot` whose every massive body has mass and inertia about its CoM scaled by
    1 +- U(change) (independent signs and sizes), its CoM moved by up to com_shift [m] per axis, and the
    actuated joints' armature set to `rotor` [kg m^2 or kg] (a scalar or (n_act,))."""
    rng = np.random.default_rng(seed)
    r = robot.copy()
    m = r.model
    for j in range(1, m.njoints):
        Y = m.inertias[j]
        if Y.mass <= 0:
            continue
        f = lambda: 1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(*change)  # noqa: E731
        m.inertias[j] = pin.Inertia(Y.mass * f(), Y.lever + rng.uniform(-com_shift, com_shift, 3), Y.inertia * f())
    m.armature[r.idx_va] = rotor
    return r


@dataclass
class TrueRobot:
    """The robot an identification experiment measures: `robot` the plant (its inertias and rotors), and per
    actuator viscous friction [N m s/rad or N s/m] and Coulomb friction [N m or N], the latter as
    Fc tanh(v / v_smooth) (the simulator's smoothed sign, `simulation.Friction`, v_smooth [rad/s or m/s])."""

    robot: Robot
    viscous: np.ndarray
    coulomb: np.ndarray
    v_smooth: float = 1e-3

    def friction(self) -> Friction:
        """The plant's friction for `SimulationOptions.friction` (actuated joints only)."""
        return Friction.for_robot(self.robot, actuated=(self.viscous, self.coulomb), v_smooth=self.v_smooth)

    def standard(self, model) -> np.ndarray:
        """The true standard parameters over `model.names` (an `IdentificationModel` of the same tree; zero
        offsets: the plant has none)."""
        return model.standard(self.robot, viscous=self.viscous, coulomb=self.coulomb, offset=0.0)


def true_robot(robot: Robot, seed: int = 0, change=(0.10, 0.30), com_shift: float = 0.01, rotor=0.0,
               viscous=(0.0, 0.0), coulomb=(0.0, 0.0), v_smooth: float = 1e-3) -> TrueRobot:
    """`altered(robot, seed, change, com_shift, rotor)` with each actuator's viscous and Coulomb friction
    drawn from U(viscous) and U(coulomb) (ranges, units as in `TrueRobot`), seeded alike."""
    rng = np.random.default_rng([seed, 1])
    na = robot.n_act
    return TrueRobot(altered(robot, seed, change, com_shift, rotor), rng.uniform(*viscous, na),
                     rng.uniform(*coulomb, na), float(v_smooth))
