"""One run of the spec 02 §10 simulation protocol: Extended CTC on the Gough-Stewart with a perturbed plant.

    run_one("4", level=0.5, run=17, seed=0) -> {"status": "ok", "iae_pos": ..., "iae_ori": ..., ...}

Protocol versions (`PROTOCOLS`; run keys carry the version, `PROTOCOL` is the current one):
- p3 (current): p2's plant, controller and reference (below) on the exact reduced plant: every control
  period runs compiled (`simulation.simulate` with the law `ectc_native` registers: law, DKP, maps,
  eq-65 model, plant substeps) on the registered U-P-S plant family that `plant="reduced"` picks (the
  platform pose and twist the state, the legs in closed form from the plant's own a_i, d_i, the closure
  forces dropping out of W^T (M a + b - tau) = 0; its tree accelerations equal constraintDynamics' to
  1e-9), so the closures hold exactly without Baumgarte terms or projection; semi-implicit Euler at the
  same h. It needs the compiled module. It differs from p2's former reduced plant (the case's
  book-coordinate plant, semi-implicit Euler on the roll-pitch-yaw pose, deleted: the U-P-S plant is
  1.7-1.8 x faster) by the integration schemes only: +0.1 to +1.0 % on the position IAE and 0.03 % on
  the orientation IAE of the committed p2 rows, a fifth to a third of what halving h changes.
- p2: the plant's parameters are `plant_p2`: exactly the parameters spec 02 §10 and Table 1
  name, drawn uniformly in [-level, +level] x their bound: the base joint points a_i and the platform
  joint points d_i (each coordinate, up to 0.1 mm), the legs' centre-of-mass distances l_ci1 (cylinder,
  from a_i) and l_ci2 (rod, from the S joint) (up to 0.1 mm), the masses m_p, m_i1, m_i2 (up to 0.01 kg)
  and the inertias I_p, I_i1, I_i2 (one factor each, isotropic as in Table 1, up to 10 %). Nothing
  else moves: the U-joint axes still intersect at a_i, the S joint stays on the rod axis (the leg-length
  reading is the base-to-S distance), the payload and friction are as below. Its committed study
  (results/extended-ctc-p2/runs.csv) ran on the book-coordinate reduced plant, which is gone: p2 now
  runs on p1's plant formulation only (`plant_model="closed-chain"`: constraintDynamics with
  `BAUMGARTE`, the simulator's default proximal settings `dynamics.PROXIMAL` (the IAE equal to p1's
  `PROXIMAL_P1` to 1e-13, one iteration fewer) and the projection, compiled too), which reproduces its
  committed closed_chain_plant_runs.csv: its compiled and Python loops agree to 1e-12 relative on the
  IAE, and it differed from the book-coordinate reduced plant by the two integration schemes, -0.7 to
  +0.8 % on the position IAE, 0.1-0.2 % on the orientation IAE (3.5 s runs), less than halving h moves
  either.
- p1: `perturbation.perturbed`: every body's mass and inertia, every joint placement (also the zero
  θ-φ-l offsets and the platform's free-flyer placement) and both anchors of every closure, each
  coordinate up to 0.1 mm; the CoM distances unperturbed. Python law (`SimulationOptions.python_law`)
  and projection (results/extended-ctc, reproduced by `run_one(..., protocol="p1")`).

Protocol (spec 02 §10):
- Plant: the perturbed robot (above; plant seed `plant_seed(seed, level, run)`), plus the payload
  m_c = 1 kg, I_c = 0.06 I3 at the TCP from t = 0, plus the friction of eq 68 (plant only): viscous
  0.83 N s/m, Coulomb 0.42 N on the six legs; 0.09 N m s/rad, 0.05 N m on the 12 U-joint angles
  (tanh-smoothed sign, v_smooth = 1e-3).
- Controller: `extended_ctc` with the sensor configuration, 5 ms control period (zero-order hold), gains
  from 5 % overshoot / 0.05 s peak time, nominal model = the unperturbed robot WITH the payload (the
  identified model of the loaded robot) and without friction. Exact (noise-free) sensors.
  Reading: spec 02 §10 says the friction is "plant only (not in the controller)" and says no such thing
  of the payload, so the payload is part of the identified model. Measured (4 runs, 3.5 s): with the
  payload known, position IAE rises from 0.95e-3 (level 0) to 1.44e-3 m s (config 1) vs 1.13e-3 (config
  4) at level 100 %, configs 2-3 between, and config 1 has the smallest actuated-joint IAE: the book's
  trends. With an unknown 1 kg payload the payload error swamps the 0.1 mm / 0.01 kg perturbations and
  IAE is flat in the level (0.0149 m s, < 0.5 % spread); `payload_in_model=False` gives that reading.
- Reference: the helix of eq 67, centred at x = -1.5 m (the workspace centre; spec 02 §9: Fig. 9's axes
  and Table 1 point to the offset lost in extraction; the literal x = 0 centre is `center_x=0`) over
  3.5 s (the time axes of Figs 12-13; the chapter gives no duration). The plant starts on the reference
  (its own closure solved for the reference leg lengths, with the reference leg velocities).
- Integration (of the closed-chain plant; p3's reduced plant: semi-implicit Euler on the pose at the
  same h): the simulator's semi-implicit Euler, `SUBSTEPS` = 40 steps per 5 ms period (h = 0.125 ms),
  closure drift corrected by Baumgarte (Kp, Kd) = `BAUMGARTE` = (1e6 s^-2, 2000 s^-1) (critically damped,
  h * 1000 rad/s = 0.125). Measured on 3.5 s runs (configs 1 and 4, levels 0 and 1): the scheme is first
  order; halving h (80 substeps) changes the position IAE by 0.75 % and the orientation IAE by 0.2 % (p1,
  as measured then), by 2.0-2.7 % and 0.2-0.35 % (measured again on the closed-chain plant at p2: the
  level-0 plant is p1's, so the 0.75 % did not hold there either), by 1.6-2.3 % and 0.3-0.4 % (p2's former
  reduced plant); the same h for every configuration. The largest closure gap is
  9e-6 m (1.8e-5 m at 20 substeps). The simulator's default Baumgarte
  (1e4, 200) leaves a 5e-5 m gap at 40 substeps: half the 0.1 mm parameter perturbation, and it makes
  the sensed joints of the plant inconsistent by that much even at level 0, hence the stiffer setting
  (its IAE limit for h -> 0 is the same), plus a projection of (q, v) onto the closure manifold after
  every control period (`SimulationOptions.project`): closure gap 1e-15 m, IAE unchanged to 4 digits
  (1 s run, config 4, level 1: 0.004198 vs 0.004197 m s), 20 % more wall time.
- Metric: IAE of the real platform pose against the reference, position (x, y, z) [m s] and orientation
  (roll, pitch, yaw) [rad s], both aggregations: `iae_pos`/`iae_ori` = sum of the per-component IAEs,
  `iae_pos_norm`/`iae_ori_norm` = integral of the Euclidean norm of the error vector.
"""
from __future__ import annotations

import dataclasses
import functools
import time

import numpy as np
import pinocchio as pin

from . import control_coordinates as ccm, ectc_native
from ... import controllers as ctl, kinematics, metrics, simulation as S, trajectories
from ...dynamics import PROXIMAL
from ...errors import InputError, NativeBuildError, ParallelDynError
from ...perturbation import perturbed, perturbed_parameters
from ...registry import load
from .trajectories import HELIX_CENTER_X, helix

DT_CONTROL = 5e-3  # s, spec 02 §10
SUBSTEPS = 40  # integration steps per control period (h = 0.125 ms), see the module docstring
# Bump when anything that changes a run's numbers changes (plant, controller, integration): study
# keys include it, so a resumed study never mixes runs of two protocols.
PROTOCOL = "p3"
PROTOCOLS = ("p1", "p2", "p3")
PLANT_MODEL = {"p1": "closed-chain", "p2": "closed-chain", "p3": "reduced"}  # the plant's formulation (run_one's plant_model)
BAUMGARTE = (1e6, 2000.0)  # closure-drift correction (Kp [1/s^2], Kd [1/s]), see the module docstring
# constraintDynamics' proximal settings of protocol p1 (the simulator's default PROXIMAL stops one
# iteration earlier on this robot, which moves the last digits of a run)
PROXIMAL_P1 = (1e-12, 1e-12, 1e-8, 20)
PAYLOAD_MASS = 1.0  # kg
PAYLOAD_INERTIA = 0.06  # kg m^2 (times I3)
FRICTION_ACTUATED = (0.83, 0.42)  # (viscous N s/m, Coulomb N), eq 68
FRICTION_PASSIVE = (0.09, 0.05)  # (viscous N m s/rad, Coulomb N m), eq 68
U_JOINTS = tuple(f"leg{i}_{s}" for i in range(1, 7) for s in ("theta", "phi"))


def plant_seed(seed: int, level: float, run: int) -> int:
    """The plant's RNG seed, derived deterministically from (seed, level, run) and nothing else, so every
    configuration of a (level, run) sees the same plant and results do not depend on scheduling.
    The level enters in units of 0.01 % (basis points)."""
    ss = np.random.SeedSequence([int(seed), int(round(float(level) * 1e4)), int(run)])
    return int(ss.generate_state(1, dtype=np.uint64)[0])


@functools.lru_cache(maxsize=4)
def helix_reference(center_x: float = HELIX_CENTER_X, duration: float = 3.5,
                    dt: float = DT_CONTROL) -> trajectories.ActuatedReference:
    """The eq-67 helix sampled at the control period with the nominal (Table 1) geometry: x, xd, xdd;
    leg lengths qa = IK (eq 17), va = J_qa xd, aa = J_qa xdd + J_qa_dot xd (book maps); full Pinocchio
    configurations q (closure guesses). Cached: treat as read-only."""
    traj = helix(center_x, duration)
    n = int(round(duration / dt))
    t = np.arange(n) * dt
    X, Xd, Xdd = traj.sample(t)
    robot = _nominal_robot()
    iq, _, iqf, _ = ccm.pin_layout(None)
    Qa, Va, Aa = (np.empty((n, 6)) for _ in range(3))
    Q = np.zeros((n, robot.nq))
    for k in range(n):
        lm = ccm.leg_maps(X[k], Xd[k])
        Qa[k], Va[k] = lm.q[:6], lm.J_q[:6] @ Xd[k]
        Aa[k] = lm.J_q[:6] @ Xdd[k] + lm.J_q_dot[:6] @ Xd[k]
        Q[k, iq] = lm.q
        Q[k, iqf:iqf + 3] = X[k, :3]
        Q[k, iqf + 3:iqf + 7] = pin.Quaternion(lm.R).coeffs()
    return trajectories.ActuatedReference(t, X, Xd, Xdd, Qa, Va, Aa, Q)


@functools.lru_cache(maxsize=2)
def _nominal_robot(with_payload: bool = False):
    """The Table 1 robot; with the payload added to the platform (treat as read-only: cached)."""
    robot = load("gough_stewart")
    if with_payload:
        robot = robot.copy()
        S.add_payload(robot.model, robot, _payload())
    return robot


def _payload():
    return S.Payload(0.0, PAYLOAD_MASS, PAYLOAD_INERTIA * np.eye(3))


def _check_args(config, level, run, duration):
    cc = ccm.configuration(config)  # UnknownNameError naming the available configurations
    try:
        level = float(level)
    except (TypeError, ValueError):
        raise InputError(f"level must be a number in [0, 1], got {level!r}") from None
    if not 0.0 <= level <= 1.0:
        raise InputError(f"level must be in [0, 1] (fraction of the maximum perturbation), got {level}")
    if isinstance(run, bool) or not isinstance(run, (int, np.integer)) or run < 0:
        raise InputError(f"run must be an integer >= 0, got {run!r}")
    check_duration(duration)
    return cc, level


def check_duration(duration):
    """Raise InputError unless `duration` [s] is finite and holds at least two control periods."""
    try:
        ok = np.isfinite(float(duration)) and float(duration) >= 2 * DT_CONTROL
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InputError(f"duration must be a finite number of seconds >= {2 * DT_CONTROL:g} (two control "
                         f"periods), got {duration}")


def plant_p2(level: float, seed: int):
    """Protocol p2's plant: the Table 1 robot with a_i, d_i, l_ci1, l_ci2 (up to level x 0.1 mm), the
    masses (level x 0.01 kg) and the inertias (level x 10 %) perturbed, nothing else (module docstring)."""
    legs = range(1, 7)
    return perturbed_parameters(load("gough_stewart"), level, seed, points=[f"leg{i}_theta" for i in legs],
                                anchors=[(f"leg{i}_S", 2) for i in legs],
                                com_distances=[f"leg{i}_{b}" for i in legs for b in ("phi", "l")])


def _check_protocol(protocol):
    if protocol not in PROTOCOLS:
        raise InputError(f"unknown protocol {protocol!r}; available: {', '.join(PROTOCOLS)}")
    return protocol


def build(config, level, run, seed, duration=3.5, center_x=HELIX_CENTER_X, substeps=SUBSTEPS,
          controller_params=None, payload_in_model=True, protocol=PROTOCOL):
    """(plant, controller, reference, options) of one run, without running it."""
    cc, level = _check_args(config, level, run, duration)
    if _check_protocol(protocol) == "p1":
        plant = perturbed(load("gough_stewart"), level, seed=plant_seed(seed, level, run))
    else:
        plant = plant_p2(level, plant_seed(seed, level, run))
    model = ccm.ControlCoordinateModel(_nominal_robot(bool(payload_in_model)))
    params = {**(controller_params or {}), "config": cc.name}
    controller = ctl.create("extended_ctc", params, n_act=6, dt=DT_CONTROL, model=model)
    ref = helix_reference(float(center_x), float(duration))
    friction = S.Friction.for_robot(plant, actuated=FRICTION_ACTUATED, passive=FRICTION_PASSIVE,
                                    passive_joints=U_JOINTS)
    options = S.SimulationOptions(
        dt_control=DT_CONTROL, substeps=int(substeps), friction=friction,
        payload=_payload(),
        extra_sensors=ccm.SensedJoints(cc) if cc.n_s else None,
        baumgarte=BAUMGARTE, proximal=PROXIMAL_P1 if protocol == "p1" else PROXIMAL, project=True, log_state=False,
        plant="closed-chain", python_law=True)  # p1's: the Python law (on the compiled plant step); run_one's
    return plant, controller, ref, options          # compiled p2, p3 set plant_model's plant and the compiled law


def run_one(config: str, level: float, run: int, seed: int, duration: float = 3.5,
            center_x: float = HELIX_CENTER_X, substeps: int = SUBSTEPS, controller_params=None,
            return_log: bool = False, payload_in_model: bool = True, protocol: str = PROTOCOL,
            engine: str = "auto", plant_model: str | None = None) -> dict:
    """One simulation of the spec 02 §10 protocol (see the module docstring).

    config: "1".."4" (Table 2); level: fraction 0..1 of the maximum parameter errors; run: repetition
    index; seed: study seed. Returns {"status": "ok", "iae_pos", "iae_pos_norm" [m s], "iae_ori",
    "iae_ori_norm" [rad s], "iae_qa" [m s] (sum over legs), "max_pos_err" [m], "max_ori_err" [rad],
    "plant_seed", "sim_wall_s", ...} or, when the simulation diverges or a solver fails,
    {"status": "failed", "reason": ...}. Bad arguments (unknown config, level outside [0, 1], ...) raise
    UnknownNameError / InputError. controller_params: extra `extended_ctc` parameters (Kp, Kv; default the
    5 % / 0.05 s gains). return_log=True adds the SimulationLog under "log". protocol: "p3" (default), "p2"
    or "p1" (see the module docstring); engine (p2, p3): "auto" (compiled when available), "native" (compiled
    or NativeBuildError) or "python" (the Python loop, the definition). plant_model: "closed-chain"
    (constraintDynamics with Baumgarte and projection) or "reduced" (the platform pose as the state, the
    legs by IK: compiled only); default `PLANT_MODEL[protocol]`."""
    cc, level = _check_args(config, level, run, duration)
    _check_protocol(protocol)
    if engine not in ("auto", "native", "python"):
        raise InputError(f"engine must be 'auto', 'native' or 'python', got {engine!r}")
    plant_model = PLANT_MODEL[protocol] if plant_model is None else plant_model
    if plant_model == "reduced" and protocol == "p2":
        raise InputError("protocol p2's reduced plant (the book-coordinate plant) is gone: p2 runs on "
                         "plant_model='closed-chain'; p3 is p2 on the exact reduced plant")
    compiled_only = plant_model == "reduced" and (engine == "python" or protocol == "p1")
    if plant_model not in ("closed-chain", "reduced") or compiled_only:
        raise InputError(f"plant_model must be 'closed-chain' or 'reduced' (compiled p3 only), got "
                         f"{plant_model!r} with engine {engine!r}")
    compiled = protocol in ("p2", "p3") and engine != "python" and (engine == "native" or ectc_native.LAW.module() is not None)
    base = {"config": cc.name, "level": level, "run": int(run), "seed": int(seed),
            "plant_seed": plant_seed(seed, level, run), "duration": float(duration), "center_x": float(center_x),
            "protocol": protocol, "engine": "compiled" if compiled else "python", "plant_model": plant_model}
    t0 = time.perf_counter()
    try:
        plant, controller, ref, options = build(cc.name, level, run, seed, duration, center_x, substeps,
                                                controller_params, payload_in_model, protocol)
        if compiled:  # the whole loop in C++: the registered law (ectc_native) on the plant_model's plant
            options = dataclasses.replace(options, engine="native", python_law=False,
                                          plant="reduced" if plant_model == "reduced" else "closed-chain")
        elif plant_model == "reduced":
            raise NativeBuildError(f"the reduced plant runs compiled only: {ectc_native.EXTENSION.unavailable_reason()}")
        log = S.simulate(plant, controller, ref, options)
        if compiled and log.metadata["engine"] != "native-loop":
            raise NativeBuildError(f"{protocol}'s compiled loop did not run: {log.metadata['engine_reason']}")
        e = kinematics.task_error(plant, log["x"], log["x_ref"])
        if not np.isfinite(e).all():
            raise ParallelDynError("non-finite task error")
        ip, io = metrics.iae(log.t, e[:, :3]), metrics.iae(log.t, e[:, 3:])
        out = {**base, "status": "ok", "reason": "",
               "iae_pos": ip.sum, "iae_pos_norm": ip.norm, "iae_ori": io.sum, "iae_ori_norm": io.norm,
               "iae_qa": metrics.iae(log.t, log["qa_ref"] - log["qa"]).sum,
               "max_pos_err": float(np.abs(e[:, :3]).max()), "max_ori_err": float(np.abs(e[:, 3:]).max()),
               "sim_wall_s": time.perf_counter() - t0}
        if return_log:
            out["log"] = log
        return out
    except (ParallelDynError, np.linalg.LinAlgError, FloatingPointError, OverflowError) as exc:
        return {**base, "status": "failed", "reason": f"{type(exc).__name__}: {exc}",
                "sim_wall_s": time.perf_counter() - t0}
