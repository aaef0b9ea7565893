"""The Gough-Stewart book model's C++ (book_model.cpp, this package's extension module `_gough_stewart`)
and the extended CTC's compiled law, registered for `extended_ctc` on this package's
ControlCoordinateModel, so `simulation.simulate` runs every control period of such a run in C++ (law,
DKP, maps, eq-65 model, the plant's substeps) when its options allow the whole compiled loop.

The definitions stay in Python: `control_coordinates` (kinematics, DKP, model), the `extended_ctc`
controller, and `simulation.simulate` with the Python law, `project=True` and the extra sensors
`control_coordinates.SensedJoints`. The compiled law reads the sensed passive joints from the plant's
state at the start of each period, exactly as `SensedJoints` does, and the closed-chain plant step
projects the state onto the closure after each period in C++ (closed_chain_plant.cpp), as the Python loop's
`project` does; tests/test_ectc_compiled.py compares each piece and whole runs with those.
"""
from __future__ import annotations


import numpy as np

from . import control_coordinates as ccm
from ... import native
from ...controllers.extended_ctc import ExtendedCTC
from ...errors import NativeBuildError
from ...native import laws

EXTENSION = native.register_extension(f"{__package__}._gough_stewart")  # CMakeLists.txt beside this file


def module():
    """The loaded extension module, or NativeBuildError with the reason it is unavailable."""
    mod = EXTENSION.load()
    if mod is None:
        raise NativeBuildError(f"the Gough-Stewart compiled model is unavailable: {EXTENSION.unavailable_reason()}")
    return mod


def hexapod(model: ccm.ControlCoordinateModel, cc: ccm.ControlCoordinates, mod=None):
    """The C++ `Hexapod` of a control-coordinate model (its geometry, Pinocchio model and layout) for
    configuration `cc`: legs(x, xd, ...), dkp(qc, x0, ...), reference(x, xd, xdd, ...), evaluate(...)."""
    mod = mod or module()
    f = lambda a: np.ascontiguousarray(a, float).ravel()  # noqa: E731
    return mod.Hexapod(model.model, f(model.p["a"]), f(model.p["d"]), [int(i) for i in model.iq],
                       [int(i) for i in model.iv], int(model.iq_f), int(model.iv_f), [int(i) for i in cc.book_idx],
                       cc.name)


def _same_joints(sensors, cc) -> bool:
    return (isinstance(sensors, ccm.SensedJoints) and np.array_equal(sensors.cc.sensed_idx_q, cc.sensed_idx_q)
            and np.array_equal(sensors.cc.sensed_idx_v, cc.sensed_idx_v))


def make_law(mod, controller: ExtendedCTC, run: laws.Run | None):
    """The C++ form of an `extended_ctc` controller (after its reset()) along the run's task reference
    (ref.x, xd, xdd: one row per period), writing the controller's own arrays (signals, output). Reads
    its public parameters and state only: Kp, Kv, dt, cc (its configuration), model, signals(copy=False),
    output."""
    if run is None:
        raise laws.Unsupported("it is built for a run (its task reference, its extra sensors)")
    cc, ref = controller.cc, run.ref
    if cc.n_s and not _same_joints(run.options.extra_sensors, cc):
        raise laws.Unsupported(f"it reads the sensed joints of configuration {cc.name} from the plant state: "
                               f"extra_sensors must be control_coordinates.SensedJoints of it, got "
                               f"{run.options.extra_sensors!r}")
    if not cc.n_s and run.options.extra_sensors is not None:
        raise laws.Unsupported(f"configuration {cc.name} senses no passive joint, but extra_sensors is set")
    if any(getattr(ref, k, None) is None for k in ("x", "xd", "xdd")):
        raise laws.Unsupported("it needs the task reference (ref.x, ref.xd, ref.xdd)")
    f = lambda a: np.ascontiguousarray(a, float)  # noqa: E731
    live = controller.signals(copy=False)  # the controller's own buffers (its logged signals)
    arrays = {"Kp": f(controller.Kp), "Kv": f(controller.Kv), "ref_x": f(ref.x), "ref_xd": f(ref.xd),
              "ref_xdd": f(ref.xdd), "x_hat": live["x_hat"], "dkp_residual": live["dkp_residual"],
              "e_qc": live["e_qc"], "tau": controller.output}
    return mod.HexapodCTCLaw(hexapod(controller.model, cc, mod), arrays, [int(i) for i in cc.sensed_idx_q],
                             [int(i) for i in cc.sensed_idx_v], float(controller.dt))


LAW = laws.register(ExtendedCTC, make_law, model=ccm.ControlCoordinateModel, extension=EXTENSION,
                    honours=("extra_sensors", "project"))
