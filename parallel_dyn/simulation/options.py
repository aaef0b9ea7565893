"""What a simulation is asked to do: `SimulationOptions` and its parts (`Sensors`, `Friction`, `Payload`),
and their validation."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..dynamics import DRY_FRICTION_V_SMOOTH, PROXIMAL
from ..errors import InputError
from ..physics_checks import inertia_problem
from ..robot import Robot


@dataclass
class Friction:
    """Joint friction tau_f = Fv v + Fc sign(v) (spec 02 eq 68 form), per velocity coordinate.

    `viscous` [N s/m or N m s/rad] and `coulomb` [N or N m] are (nv,) arrays. sign() is smoothed as
    tanh(v / v_smooth) so the explicit integrator does not chatter around v = 0.
    """

    viscous: np.ndarray
    coulomb: np.ndarray
    v_smooth: float = 1e-3

    @classmethod
    def for_robot(cls, robot: Robot, actuated=(0.0, 0.0), passive=(0.0, 0.0), passive_joints=None, v_smooth=1e-3):
        """Friction (Fv, Fc) on the actuated joints and on the named passive 1-DOF joints (default: none)."""
        fv, fc = np.zeros(robot.nv), np.zeros(robot.nv)
        fv[robot.idx_va], fc[robot.idx_va] = actuated
        for name in passive_joints or ():
            i = robot.joint_v_index(name)
            fv[i], fc[i] = passive
        return cls(fv, fc, v_smooth)

    def __call__(self, v):
        return self.viscous * v + self.coulomb * np.tanh(v / self.v_smooth)


def friction_smoothing(o) -> float:
    """The run's v_smooth [rad/s or m/s]: that of `o.friction`, else dynamics.DRY_FRICTION_V_SMOOTH. It
    smooths the robot's described dry friction too (`Robot.dry_friction`): one smoothing per run, as the
    compiled plants hold one."""
    return float(getattr(o.friction, "v_smooth", DRY_FRICTION_V_SMOOTH))


@dataclass
class Sensors:
    """Actuated-joint sensors.

    counts_per_rev: encoder counts per revolution (None = exact positions); prismatic joints use
    `counts_per_m`. velocity: 'exact' or 'difference' (backward difference of the measured positions
    through a first-order low-pass of `velocity_cutoff_hz`). noise_std: white noise on positions [rad or m].
    """

    counts_per_rev: float | None = None
    counts_per_m: float | None = None
    velocity: str = "exact"
    velocity_cutoff_hz: float = 500.0
    noise_std: float = 0.0


@dataclass
class Payload:
    """A rigid payload added to the task link at `time` [s]: mass [kg], inertia about its CoM
    (3x3, link frame) [kg m^2], CoM in the link frame [m]."""

    time: float
    mass: float
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))


PHASE_TOL = 1e-9  # [control periods]: a period starting this close before a switch's time runs the new phase


@dataclass
class PhaseSwitch:
    """From `time` [s] on, the plant's active closures are those of `phase` (a phase of the robot's
    description, None: every described closure; `phases.with_phase`), the runtime-pose closures anchored
    at `poses` {closure name: pinocchio.SE3 or 4x4, world frame [m]}. The switch happens at the start
    of the first control period at or after `time` (to 1e-9 of a period); a switch at or before the
    reference's first time sets the run's initial closures."""

    time: float
    phase: str | None = None
    poses: dict = field(default_factory=dict)


@dataclass
class SimulationOptions:
    """How `simulate` runs: control period and integration, plant additions (limits, friction,
    disturbances, payload), sensors, constrained-dynamics settings, engine, logging."""

    dt_control: float = 1e-4  # controller period [s] (zero-order hold)
    substeps: int = 1  # integration steps per control period
    torque_limit: float | np.ndarray | None = None  # |tau_a| <= limit [N m or N]
    friction: Friction | None = None
    sensors: Sensors = field(default_factory=Sensors)
    disturbance: Callable | None = None  # t -> joint efforts (nv,) added to the plant
    task_wrench: Callable | None = None  # t -> external wrench (force [N], moment [N m]) (6,) on the task
    # link at its frame origin, world-aligned axes (a push on the platform, a tool force)
    extra_sensors: Callable | None = None  # (q, v) -> dict given to the controller as Measurement.extra
    payload: Payload | None = None
    # Closure drift correction (Kp [1/s^2], Kd [1/s]), critically damped; at dt = 1e-4 it holds the
    # closure error of a 27-velocity, 24-closure-row robot near 2e-7 m with no measurable effect on
    # tracking (compared with 1e2..1e6).
    baumgarte: tuple = (1e4, 200.0)
    # Project (q, v) back onto the closure manifold after every control period (minimal-norm
    # Gauss-Newton on q, then v -= J^+ J v): removes the integrator's closure drift that Baumgarte only
    # damps. Costs ~0.1 ms per projection: for slow control rates (5 ms), not 10 kHz.
    project: bool = False
    proximal: tuple = PROXIMAL  # constraintDynamics' proximal solver: (abs., rel. accuracy, mu, max_iter)
    # "python": the loop of `simulate` (loop.py). "native": parallel_dyn.native's C++ (the same
    # operations, compiled at pip install): the plant's control period always, and the whole loop (sensors,
    # law, logs) when the controller has a C++ law (parallel_dyn.native.laws) and no Python callable
    # runs every period (extra_sensors) and no projection is asked for. "auto": native when it can be
    # built and no Python callable acts inside a period (disturbance, task_wrench), else python. Which
    # options each compiled engine honours or refuses: engines.py. The log's metadata "engine" says
    # which ran: python, native (plant step only) or native-loop.
    engine: str = "auto"
    # True: the controller's Python law even where a compiled one is registered (native/laws.py): the
    # plant step may still be compiled. A protocol defined by its Python law (and its reproductions)
    # sets it; the compiled law equals it to rounding, not bitwise.
    python_law: bool = False
    # "auto" (the default): the exact reduced plant of the first registered family that fits
    # (simulation/plants: Delta type, U-P-S platforms, then the generic family,
    # which every robot fits), compiled; the closures hold exactly (baumgarte, proximal and project do
    # not apply). It runs the closed chain only where the compiled plant step cannot run (engine
    # "python", a Python callable inside the period, no compiled module). "reduced": the same, refused
    # instead of falling back. "closed-chain": the tree with its closures (constraintDynamics with the
    # Baumgarte terms above), the reference plant. The log's metadata "plant" says which ran,
    # "plant_family" the reduced plant's family, "plant_reason" why not the reduced one.
    plant: str = "auto"
    v_max: float = 1e3  # |v| beyond this [rad/s or m/s] is divergence
    seed: int = 0
    log_every: int = 1  # log one control step in `log_every`
    log_state: bool = True  # also log the full plant state q (nq), v (nv)
    # A moving base: t [s] -> the ground's linear acceleration (3,) [m/s^2], world frame, the ground
    # translating without rotating. The robot is simulated in the ground frame, where its dynamics are
    # the fixed robot's with gravity g - a(t): the plant's gravity is set at every substep (the compiled
    # plant step cannot: Python runs the period), the controller's model's once per period before the
    # law runs, through its `set_gravity(g)` when it has one (nominal.ClosedChainModel has; a model
    # without it keeps its gravity: metadata "controller_model_gravity" says which).
    base_acceleration: Callable | None = None
    # Phase events: PhaseSwitch entries in increasing time; at each, the plant is rebuilt on the
    # phase's view of the robot (state (q, v) kept; the reduced plant re-laid out); the controller is
    # not told (a law that depends on the phase reads its own schedule).
    phases: tuple = ()


def check_options(o: SimulationOptions):
    """Raise InputError naming the first invalid option (a NaN compares false, so every test is
    written as `not good`)."""
    def bad(what):
        raise InputError(f"SimulationOptions.{what}")
    if not (np.isfinite(o.dt_control) and o.dt_control > 0):
        bad(f"dt_control must be a finite period > 0 [s], got {o.dt_control}")
    for name in ("substeps", "log_every"):
        n = getattr(o, name)
        # a bool is an int to Python but not a count; 2.7 steps would be truncated silently
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            bad(f"{name} must be an integer >= 1, got {n!r}")
    if o.torque_limit is not None and not np.all(np.asarray(o.torque_limit, float) > 0):
        bad(f"torque_limit must be > 0, got {o.torque_limit}")
    s = o.sensors
    if not s.velocity_cutoff_hz > 0 or not (np.isfinite(s.noise_std) and s.noise_std >= 0):
        bad(f"sensors: velocity_cutoff_hz must be > 0 and noise_std finite and >= 0, got {s.velocity_cutoff_hz}, "
            f"{s.noise_std}")
    for name in ("counts_per_rev", "counts_per_m"):
        c = getattr(s, name)
        if c is not None and not (np.isfinite(c) and c > 0):
            bad(f"sensors.{name} must be finite and > 0 (or None for exact sensing), got {c}")
    if s.velocity not in ("exact", "difference"):
        bad(f"sensors.velocity must be 'exact' or 'difference', got {s.velocity!r}")
    f = o.friction
    if f is not None:
        if not f.v_smooth > 0:
            bad(f"friction.v_smooth must be > 0, got {f.v_smooth}")
        for name in ("viscous", "coulomb"):
            a = np.asarray(getattr(f, name), float)
            if not np.all(np.isfinite(a)) or np.any(a < 0):
                bad(f"friction.{name} must be finite and >= 0, got {a.tolist()}")
    if not (o.v_max > 0):  # inf allowed: no velocity bound
        bad(f"v_max must be > 0 [rad/s or m/s], got {o.v_max}")
    b = np.asarray(o.baumgarte, float)
    if b.shape != (2,) or not np.all(np.isfinite(b)) or np.any(b < 0):
        bad(f"baumgarte must be (Kp, Kd), finite and >= 0, got {o.baumgarte}")
    if o.payload is not None:
        _check_payload(o.payload, bad)
    if o.engine not in ("auto", "native", "python"):
        bad(f"engine must be 'auto', 'native' or 'python', got {o.engine!r}")
    if o.plant not in ("closed-chain", "reduced", "auto"):
        bad(f"plant must be 'closed-chain', 'reduced' or 'auto', got {o.plant!r}")
    if o.plant == "reduced" and o.engine == "python":
        bad("plant='reduced' is compiled only: use engine='auto' or 'native'")
    if o.base_acceleration is not None and not callable(o.base_acceleration):
        bad(f"base_acceleration must be a function t -> (3,) [m/s^2], got {type(o.base_acceleration).__name__}")
    _check_phases(o.phases, bad)


def _check_phases(phases, bad):
    last = -np.inf
    for i, p in enumerate(phases):
        if not isinstance(p, PhaseSwitch):
            bad(f"phases[{i}] must be a PhaseSwitch(time, phase, poses), got {type(p).__name__}")
        if not (np.isfinite(p.time) and p.time >= last):
            bad(f"phases[{i}].time must be finite and not before the previous switch ({last} s), got {p.time}")
        if not isinstance(p.poses, dict):
            bad(f"phases[{i}].poses must be a dict {{closure name: pose}}, got {type(p.poses).__name__}")
        last = p.time


def _check_payload(p: Payload, bad):
    if not np.isfinite(p.time):
        bad(f"payload.time must be finite [s], got {p.time}")
    if not (np.isfinite(p.mass) and p.mass >= 0):
        bad(f"payload.mass must be finite and >= 0 [kg], got {p.mass}")
    com = np.asarray(p.com, float)
    if com.shape != (3,) or not np.all(np.isfinite(com)):
        bad(f"payload.com must be 3 finite numbers [m], got {com.tolist()}")
    problem = inertia_problem(p.inertia, p.mass)
    if problem:
        bad(f"payload: {problem}")
