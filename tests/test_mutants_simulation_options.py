"""parallel_dyn.simulation.options against its mutmut mutants (pyproject.toml [tool.mutmut]).

Friction is tau_f = Fv v + Fc tanh(v / v_smooth) per velocity coordinate, built for a robot from its
actuated joints and the named passive ones; the run's smoothing is the friction's, else the dynamics'
default. `check_options` accepts every valid option up to its boundary (the smallest positive period,
count, limit; a zero noise, friction, Baumgarte gain or payload mass; an infinite v_max; switches at
equal times) and refuses the first invalid one with its message, checked here word for word."""
import math

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn.dynamics import DRY_FRICTION_V_SMOOTH
from parallel_dyn.errors import InputError
from parallel_dyn.simulation.options import (Friction, Payload, PhaseSwitch, Sensors, SimulationOptions,
                                             check_options, friction_smoothing)


@pytest.fixture(scope="module")
def fourbar():
    return pd.load("fourbar")  # nv = 3: crank (actuated, v index 0), coupler (1), rocker (2)


def test_friction_for_a_robot_puts_each_pair_on_its_joints(fourbar):
    f = Friction.for_robot(fourbar, actuated=(0.5, 0.2), passive=(0.1, 0.05), passive_joints=["rocker_joint"],
                           v_smooth=0.02)
    assert f.viscous.tolist() == [0.5, 0.0, 0.1] and f.coulomb.tolist() == [0.2, 0.0, 0.05]
    assert f.v_smooth == 0.02
    both = Friction.for_robot(fourbar, passive=(1.0, 2.0), passive_joints=("coupler_joint", "rocker_joint"))
    assert both.viscous.tolist() == [0.0, 1.0, 1.0] and both.coulomb.tolist() == [0.0, 2.0, 2.0]
    default = Friction.for_robot(fourbar, passive=(1.0, 2.0))  # no passive joint named: none has friction
    assert default.viscous.tolist() == [0.0] * 3 and default.coulomb.tolist() == [0.0] * 3
    assert default.v_smooth == 1e-3 and Friction(np.zeros(3), np.zeros(3)).v_smooth == 1e-3


def test_friction_is_viscous_plus_smoothed_coulomb():
    f = Friction(np.array([2.0, 3.0, 0.0]), np.array([0.5, 1.0, 4.0]), v_smooth=1e-3)
    v = np.array([2e-3, -1e-3, 0.0])
    expected = [2.0 * 2e-3 + 0.5 * math.tanh(2.0), 3.0 * -1e-3 + 1.0 * math.tanh(-1.0), 0.0]
    np.testing.assert_allclose(f(v), expected, rtol=1e-15, atol=0)
    far = Friction(np.zeros(1), np.ones(1), v_smooth=0.5)(np.array([10.0]))  # tanh(20): sign(v)
    np.testing.assert_allclose(far, [1.0], rtol=1e-15)


def test_the_runs_smoothing_is_the_frictions_else_the_default():
    assert DRY_FRICTION_V_SMOOTH == 1e-3
    none = friction_smoothing(SimulationOptions())
    assert none == DRY_FRICTION_V_SMOOTH and type(none) is float
    own = friction_smoothing(SimulationOptions(friction=Friction(np.zeros(1), np.zeros(1), np.float32(0.25))))
    assert own == 0.25 and type(own) is float


VALID = [  # each at its boundary
    {}, {"dt_control": 1e-300}, {"substeps": 1, "log_every": 1}, {"substeps": np.int64(3), "log_every": np.int32(2)},
    {"torque_limit": 1e-300}, {"torque_limit": [1.0, 1e-300]}, {"torque_limit": None},
    {"sensors": Sensors(velocity_cutoff_hz=1e-300, noise_std=0.0, counts_per_rev=1e-300, counts_per_m=1e-300,
                        velocity="difference")},
    {"friction": Friction(np.zeros(3), np.zeros(3), v_smooth=1e-300)}, {"friction": Friction([0.0, 1.0], [2.0, 0.0])},
    {"v_max": math.inf}, {"v_max": 1e-300}, {"baumgarte": (0.0, 0.0)}, {"baumgarte": [1.0, 2.0]},
    {"payload": Payload(time=0.0, mass=0.0)}, {"payload": Payload(time=-1.0, mass=1.0, inertia=np.eye(3),
                                                                  com=[0.0, 0.1, 0.2])},
    {"engine": "native", "plant": "closed-chain"}, {"engine": "python", "plant": "closed-chain"},
    {"engine": "python", "plant": "auto"}, {"engine": "auto", "plant": "reduced"}, {"engine": "native", "plant": "reduced"},
    {"base_acceleration": lambda t: np.zeros(3)},
    {"phases": (PhaseSwitch(0.5), PhaseSwitch(0.5, "b"), PhaseSwitch(0.7, poses={"c": np.eye(4)}))},
    {"phases": [PhaseSwitch(-2.0)]},
]


@pytest.mark.parametrize("kw", VALID)
def test_valid_options_pass(kw):
    assert check_options(SimulationOptions(**kw)) is None


def sensors(**kw):
    return {"sensors": Sensors(**kw)}


def friction(viscous=(0.0,), coulomb=(0.0,), v_smooth=1e-3):
    return {"friction": Friction(viscous, coulomb, v_smooth)}


INERTIA = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
REFUSED = [  # (options, the message after "SimulationOptions.")
    ({"dt_control": 0.0}, "dt_control must be a finite period > 0 [s], got 0.0"),
    ({"dt_control": -1e-3}, "dt_control must be a finite period > 0 [s], got -0.001"),
    ({"dt_control": math.nan}, "dt_control must be a finite period > 0 [s], got nan"),
    ({"dt_control": math.inf}, "dt_control must be a finite period > 0 [s], got inf"),
    ({"substeps": 0}, "substeps must be an integer >= 1, got 0"),
    ({"substeps": True}, "substeps must be an integer >= 1, got True"),
    ({"substeps": 2.0}, "substeps must be an integer >= 1, got 2.0"),
    ({"log_every": 0}, "log_every must be an integer >= 1, got 0"),
    ({"log_every": False}, "log_every must be an integer >= 1, got False"),
    ({"log_every": "3"}, "log_every must be an integer >= 1, got '3'"),
    ({"torque_limit": 0.0}, "torque_limit must be > 0, got 0.0"),
    ({"torque_limit": [1.0, 0.0]}, "torque_limit must be > 0, got [1.0, 0.0]"),
    ({"torque_limit": math.nan}, "torque_limit must be > 0, got nan"),
    (sensors(velocity_cutoff_hz=0.0), "sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got 0.0, 0.0"),
    (sensors(velocity_cutoff_hz=math.nan), "sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got nan, 0.0"),
    (sensors(noise_std=-1e-9), "sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got 500.0, -1e-09"),
    (sensors(noise_std=math.inf), "sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got 500.0, inf"),
    (sensors(noise_std=math.nan), "sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got 500.0, nan"),
    (sensors(counts_per_rev=0.0), "sensors.counts_per_rev must be finite and > 0 (or None for exact sensing), got 0.0"),
    (sensors(counts_per_rev=math.inf), "sensors.counts_per_rev must be finite and > 0 (or None for exact sensing), got inf"),
    (sensors(counts_per_rev=math.nan), "sensors.counts_per_rev must be finite and > 0 (or None for exact sensing), got nan"),
    (sensors(counts_per_m=-5.0), "sensors.counts_per_m must be finite and > 0 (or None for exact sensing), got -5.0"),
    (sensors(counts_per_m=math.inf), "sensors.counts_per_m must be finite and > 0 (or None for exact sensing), got inf"),
    (sensors(velocity="Exact"), "sensors.velocity must be 'exact' or 'difference', got 'Exact'"),
    (friction(v_smooth=0.0), "friction.v_smooth must be > 0, got 0.0"),
    (friction(v_smooth=math.nan), "friction.v_smooth must be > 0, got nan"),
    (friction(viscous=[1.0, -1e-9]), "friction.viscous must be finite and >= 0, got [1.0, -1e-09]"),
    (friction(viscous=[math.inf]), "friction.viscous must be finite and >= 0, got [inf]"),
    (friction(coulomb=[0.0, -2.0]), "friction.coulomb must be finite and >= 0, got [0.0, -2.0]"),
    (friction(coulomb=[math.nan, 1.0]), "friction.coulomb must be finite and >= 0, got [nan, 1.0]"),
    ({"v_max": 0.0}, "v_max must be > 0 [rad/s or m/s], got 0.0"),
    ({"v_max": math.nan}, "v_max must be > 0 [rad/s or m/s], got nan"),
    ({"baumgarte": (1.0, 2.0, 3.0)}, "baumgarte must be (Kp, Kd), finite and >= 0, got (1.0, 2.0, 3.0)"),
    ({"baumgarte": (1.0, -1e-9)}, "baumgarte must be (Kp, Kd), finite and >= 0, got (1.0, -1e-09)"),
    ({"baumgarte": (math.inf, 1.0)}, "baumgarte must be (Kp, Kd), finite and >= 0, got (inf, 1.0)"),
    ({"payload": Payload(time=math.nan, mass=1.0)}, "payload.time must be finite [s], got nan"),
    ({"payload": Payload(time=math.inf, mass=1.0)}, "payload.time must be finite [s], got inf"),
    ({"payload": Payload(time=0.0, mass=-1e-9)}, "payload.mass must be finite and >= 0 [kg], got -1e-09"),
    ({"payload": Payload(time=0.0, mass=math.inf)}, "payload.mass must be finite and >= 0 [kg], got inf"),
    ({"payload": Payload(time=0.0, mass=1.0, com=[0.0, 0.0])}, "payload.com must be 3 finite numbers [m], got [0.0, 0.0]"),
    ({"payload": Payload(time=0.0, mass=1.0, com=[0.0, math.nan, 0.0])},
     "payload.com must be 3 finite numbers [m], got [0.0, nan, 0.0]"),
    ({"payload": Payload(time=0.0, mass=1.0, inertia=INERTIA)},
     "payload: inertia is not symmetric: [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"),
    ({"payload": Payload(time=0.0, mass=0.0, inertia=np.eye(3))},
     "payload: mass 0 with a non-zero inertia [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] kg m^2 "
     "(a massless body has no inertia)"),
    ({"engine": "Native"}, "engine must be 'auto', 'native' or 'python', got 'Native'"),
    ({"plant": "tree"}, "plant must be 'closed-chain', 'reduced' or 'auto', got 'tree'"),
    ({"plant": "reduced", "engine": "python"}, "plant='reduced' is compiled only: use engine='auto' or 'native'"),
    ({"base_acceleration": np.zeros(3)}, "base_acceleration must be a function t -> (3,) [m/s^2], got ndarray"),
    ({"phases": ((0.5, "open"),)}, "phases[0] must be a PhaseSwitch(time, phase, poses), got tuple"),
    ({"phases": (PhaseSwitch(0.1), "open")}, "phases[1] must be a PhaseSwitch(time, phase, poses), got str"),
    ({"phases": (PhaseSwitch(math.nan),)},
     "phases[0].time must be finite and not before the previous switch (-inf s), got nan"),
    ({"phases": (PhaseSwitch(0.5), PhaseSwitch(0.25))},
     "phases[1].time must be finite and not before the previous switch (0.5 s), got 0.25"),
    ({"phases": (PhaseSwitch(0.1), PhaseSwitch(0.5), PhaseSwitch(0.4))},
     "phases[2].time must be finite and not before the previous switch (0.5 s), got 0.4"),
    ({"phases": (PhaseSwitch(0.5), PhaseSwitch(math.inf))},
     "phases[1].time must be finite and not before the previous switch (0.5 s), got inf"),
    ({"phases": (PhaseSwitch(0.1, poses=[("c", np.eye(4))]),)},
     "phases[0].poses must be a dict {closure name: pose}, got list"),
    # integers are shown as the numbers checked; a missing entry (None) is a non-finite one
    ({"torque_limit": [1.0, None]}, "torque_limit must be > 0, got [1.0, None]"),
    (friction(viscous=[-1, 2]), "friction.viscous must be finite and >= 0, got [-1.0, 2.0]"),
    (friction(coulomb=[None]), "friction.coulomb must be finite and >= 0, got [nan]"),
    ({"baumgarte": (1.0, None)}, "baumgarte must be (Kp, Kd), finite and >= 0, got (1.0, None)"),
    ({"payload": Payload(time=0.0, mass=1.0, com=[0, 1])}, "payload.com must be 3 finite numbers [m], got [0.0, 1.0]"),
    ({"payload": Payload(time=0.0, mass=1.0, com=[0, None, 1])},
     "payload.com must be 3 finite numbers [m], got [0.0, nan, 1.0]"),
    # the first invalid option is the one named
    ({"dt_control": 0.0, "substeps": 0, "engine": "x"}, "dt_control must be a finite period > 0 [s], got 0.0"),
    ({"substeps": 0, "log_every": 0}, "substeps must be an integer >= 1, got 0"),
    ({**sensors(velocity="x", counts_per_rev=0.0, counts_per_m=0.0)},
     "sensors.counts_per_rev must be finite and > 0 (or None for exact sensing), got 0.0"),
    ({**friction(viscous=[-1.0], coulomb=[-1.0])}, "friction.viscous must be finite and >= 0, got [-1.0]"),
    ({"engine": "x", "plant": "y"}, "engine must be 'auto', 'native' or 'python', got 'x'"),
]


@pytest.mark.parametrize("kw, message", REFUSED)
def test_an_invalid_option_is_refused_naming_it(kw, message):
    with pytest.raises(InputError) as e:
        check_options(SimulationOptions(**kw))
    assert str(e.value) == "SimulationOptions." + message
