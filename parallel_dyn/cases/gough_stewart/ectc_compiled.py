"""Protocol p2's run with every control period compiled: the extended-CTC law (reference in control
coordinates, redundant DKP, maps, eq-65 model; parallel_dyn/native/hexapod_ctc.cpp) and the plant's
substeps, in one C++ loop. The plant is either the closed-chain one (constraintDynamics, with the
closure projection after each period: simulation_loop.cpp) or, with reduced=True, the same dynamics
in reduced coordinates (`ReducedPlantStep`, hexapod_ctc.cpp HexapodPlant), protocol p2's.

    log = simulate(plant, controller, ref, options)   # as simulation.simulate, the same log

The definitions stay in Python: `control_coordinates` (kinematics, DKP, model), the `extended_ctc`
controller, `simulation.simulate` with `project=True` and the extra sensors of `ccm.sensed`. The compiled
law reads the sensed passive joints from the plant's state at the start of each period, exactly as
`ccm.sensed` does; tests/test_ectc_compiled.py compares each piece and whole runs with those.
"""
from __future__ import annotations

import time

import numpy as np

from . import control_coordinates as ccm
from ... import kinematics, native
from ...dynamics import ForwardDynamicsSettings
from ...errors import ClosureError, InputError, NativeBuildError, SimulationDiverged, SingularityError
from ...simulation import engines
from ...simulation.log import SimulationLog, allocate_signals, finish_signals, run_metadata
from ...simulation.options import SimulationOptions, check_options
from ...simulation.plant import Plant
from ...simulation.sensors import Encoders

PROJECTION_ITERATIONS = 2  # as simulation.plant.project_state
_ERRORS = {"ClosureError": ClosureError, "SingularityError": SingularityError}


def module():
    """The compiled module, or NativeBuildError with the reason it is unavailable."""
    mod = native.load()
    if mod is None:
        raise NativeBuildError(f"the compiled extended-CTC loop is unavailable: {native.unavailable_reason()}")
    return mod


def hexapod(model: ccm.ControlCoordinateModel, cc: ccm.ControlCoordinates, mod=None):
    """The C++ `Hexapod` of a control-coordinate model (its geometry, Pinocchio model and layout) for
    configuration `cc`: legs(x, xd, ...), dkp(qc, x0, ...), reference(x, xd, xdd, ...), evaluate(...)."""
    mod = mod or module()
    f = lambda a: np.ascontiguousarray(a, float).ravel()  # noqa: E731
    return mod.Hexapod(model.model, f(model.p["a"]), f(model.p["d"]), [int(i) for i in model.iq],
                       [int(i) for i in model.iv], int(model.iq_f), int(model.iv_f), [int(i) for i in cc.book_idx],
                       cc.name)


def compiled_law(controller, ref, mod=None):
    """The C++ form of an `extended_ctc` controller (after its reset()) along the task reference
    `ref` (x, xd, xdd: one row per period), writing the controller's own arrays (signals, output)."""
    mod = mod or module()
    cc = controller.cc
    f = lambda a: np.ascontiguousarray(a, float)  # noqa: E731
    live = controller.signals(copy=False)  # the controller's own buffers (public: its logged signals, output)
    arrays = {"Kp": f(controller.Kp), "Kv": f(controller.Kv), "ref_x": f(ref.x), "ref_xd": f(ref.xd),
              "ref_xdd": f(ref.xdd), "x_hat": live["x_hat"], "dkp_residual": live["dkp_residual"],
              "e_qc": live["e_qc"], "tau": controller.output}
    return mod.HexapodCTCLaw(hexapod(controller.model, cc, mod), arrays, [int(i) for i in cc.sensed_idx_q],
                             [int(i) for i in cc.sensed_idx_v], float(controller.dt))


class ReducedPlantStep:
    """The C++ `HexapodPlant` (reduced coordinates: the platform pose is the state, the legs follow by
    IK) on a run's plant, with the `handle`, `q`, `v` that `engines.CompiledLoop` uses."""

    def __init__(self, mod, plant: Plant, o: SimulationOptions, q, v, h: float, limit):
        robot = plant.robot
        self.q, self.v = q, v
        self.tau_applied, self.frame_pose = np.zeros(robot.n_act), np.zeros(12)
        layout = ccm.pin_layout(None)  # (every Gough-Stewart plant has the nominal robot's joint layout)
        all18 = ccm.configuration("4")  # q_c = q: all 18 joints
        self.hexapod = mod.Hexapod(plant.model, *(np.ascontiguousarray(ccm.geometry(robot)[k], float).ravel()
                                                  for k in ("a", "d")),
                                   [int(i) for i in layout[0]], [int(i) for i in layout[1]], int(layout[2]),
                                   int(layout[3]), [int(i) for i in all18.book_idx], "plant")
        self.handle = mod.HexapodPlant(self.hexapod, q, v, self.tau_applied, self.frame_pose,
                                       [int(i) for i in robot.idx_va], h, o.substeps, o.v_max)
        engines.set_efforts(self.handle, o, limit)


def simulate(plant, controller, ref, options: SimulationOptions, reduced: bool = False) -> SimulationLog:
    """`simulation.simulate(plant, controller, ref, options)` for an `extended_ctc` controller on this
    robot, every period in C++ (see the module docstring). Takes the options the compiled loop honours
    (simulation/engines.py WHOLE_LOOP; extra_sensors must be the `ccm.sensed` of the controller's
    configuration or None, and `project` is done in C++). Raises SimulationDiverged, or the DKP's
    ClosureError / SingularityError, as the Python loop does. reduced=True: the plant in reduced
    coordinates (`ReducedPlantStep`: exact closures by IK, so no Baumgarte term and no projection)
    instead of constraintDynamics."""
    o = options
    check_options(o)
    if controller.name != "extended_ctc" or not isinstance(controller.model, ccm.ControlCoordinateModel):
        raise InputError(f"ectc_compiled.simulate runs the extended_ctc controller on a ControlCoordinateModel, "
                         f"got {controller.name}")
    no = [(k, why) for k, why in engines.refused(engines.WHOLE_LOOP, o) if k not in ("extra_sensors", "project")]
    if no:
        raise InputError(f"the compiled extended-CTC loop cannot honour {engines.describe_refused(no)}")
    mod = module()
    t_ref = np.asarray(ref.t, float)
    n = len(t_ref)
    plant_ = Plant(plant, ForwardDynamicsSettings.from_tuples(o.baumgarte, o.proximal))
    rd = plant.create_data()
    q = np.array(kinematics.complete_configuration(plant, rd, ref.qa[0], q_guess=ref.q[0]), float)
    v = np.array(kinematics.velocity_map(plant, rd, q) @ ref.va[0], float)
    limit = None if o.torque_limit is None else np.broadcast_to(np.asarray(o.torque_limit, float), (plant.n_act,))
    encoders = Encoders(o.sensors, plant, plant_.model, o.dt_control, np.random.default_rng(o.seed))
    n_log = (n + o.log_every - 1) // o.log_every
    L = allocate_signals(plant, n_log, o.log_state)
    vm = v[plant.idx_va].copy()
    qm_prev = encoders.measure(q[plant.idx_qa] - vm * o.dt_control)
    if reduced:
        step = ReducedPlantStep(mod, plant_, o, q, v, o.dt_control / o.substeps, limit)
    else:
        step = engines.CompiledPlantStep(mod, plant_, o, q, v, o.dt_control / o.substeps, limit)
        step.handle.set_projection(PROJECTION_ITERATIONS if o.project else 0)
    controller.reset()
    law = compiled_law(controller, ref, mod)
    loop = engines.CompiledLoop(step, law, plant, L, controller, t_ref, ref.qa, ref.va, ref.aa, None,
                                encoders.noise_table(n), encoders, qm_prev, vm, o, n_log)
    wall0 = time.perf_counter()
    try:
        bad = loop.run_all(t_ref, plant_, o.payload, None)
    except RuntimeError as e:  # the law's failures: "ClosureError: ..." (hexapod_ctc.cpp)
        kind, _, msg = str(e).partition(": ")
        raise _ERRORS.get(kind, ClosureError)(msg or str(e)) from None
    if bad >= 0:
        vv = step.v
        what = "non-finite state" if not np.isfinite(vv).all() else f"|v| = {np.abs(vv).max():.3g} > v_max = {o.v_max:g}"
        raise SimulationDiverged(f"{plant.name} with {controller.name}: {what} at t = "
                                 f"{t_ref[bad] + o.dt_control:.6g} s; last logged actuated positions "
                                 f"{L['qa'][bad // o.log_every].tolist()}")
    loop.closure_residuals(plant, rd)
    wall = time.perf_counter() - wall0
    signals = finish_signals(L, loop.sig_logs, np.asarray(ref.qa, float), np.asarray(ref.va, float), ref.x,
                             o.log_every)
    meta = run_metadata(plant, controller, o, wall, "native-loop", None, n * o.dt_control,
                        ("reduced", None) if reduced else ("closed-chain", "reduced=False"))
    meta["law"] = "compiled (parallel_dyn/native/hexapod_ctc.cpp)"
    return SimulationLog(t_ref[::o.log_every].copy(), signals, meta)
