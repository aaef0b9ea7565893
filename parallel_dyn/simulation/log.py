"""A simulation's record: `SimulationLog` (signals and metadata; saved as an npz numpy reads), `load_log`,
and the metadata it carries."""
from __future__ import annotations

import dataclasses
import json
import platform
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import LogFileError
from ..version import __version__


@dataclass
class SimulationLog:
    """Every logged signal, one row per logged control step, plus metadata. `save()` writes an npz
    that numpy reads directly (`np.load(path)`; metadata as a JSON string in 'metadata')."""

    t: np.ndarray
    signals: dict
    metadata: dict

    def __getitem__(self, key):
        return self.t if key == "t" else self.signals[key]

    def save(self, path) -> Path:
        """Write the log to exactly `path` (an npz whatever the suffix: numpy would append .npz to a
        name, so it writes through a file object); refuses a folder. Returns the path. Uncompressed:
        a log's floats deflate by only a quarter (80 -> 60 MB for 8 s of a 4-actuator robot at 10 kHz),
        which took 2.8 s of a 6.6 s `simulate`; stored, it takes 0.1 s."""
        path = Path(path)
        if path.is_dir():
            raise LogFileError(f"{path}: is a folder; give the log a file name (e.g. {path / 'run.npz'})")
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "wb") as f:
            np.savez(f, t=self.t, metadata=json.dumps(self.metadata, default=_jsonable), **self.signals)
        return path


def load_log(path) -> SimulationLog:
    """The log that `SimulationLog.save` wrote to `path`; LogFileError naming the file if it is not one."""
    path = Path(path)
    if not path.is_file():
        raise LogFileError(f"{path}: no such log file")
    try:
        z = np.load(path, allow_pickle=False)
        if isinstance(z, np.ndarray):
            raise LogFileError(f"{path}: not a simulation log (a single numpy array, not an npz archive)")
        with z:
            if "metadata" not in z.files or "t" not in z.files:
                raise LogFileError(f"{path}: not a simulation log (no 't' or 'metadata' in the npz; has "
                                   f"{sorted(z.files)[:8]})")
            meta = json.loads(str(z["metadata"]))
            return SimulationLog(z["t"], {k: z[k] for k in z.files if k not in ("t", "metadata")}, meta)
    except LogFileError:
        raise
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as e:
        # np.load says "pickled data ... allow_pickle" of any file it does not recognise
        what = "not an npz archive" if "pickle" in str(e) else f"{type(e).__name__}: {e}"
        raise LogFileError(f"{path}: not a readable simulation log (truncated or not written by parallel_dyn: "
                           f"{what})") from None


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if dataclasses.is_dataclass(o) and not isinstance(o, type):  # an instance; a dataclass type is callable
        return dataclasses.asdict(o)
    if callable(o):
        return getattr(o, "__name__", repr(o))
    return repr(o)


def versions() -> dict:
    """Versions of the packages a result depends on, for a log's metadata."""
    return {"parallel_dyn": __version__, "pinocchio": pin.__version__, "numpy": np.__version__,
            "python": platform.python_version()}


def run_metadata(plant, controller, o, wall: float, engine: str, engine_reason: str | None,
                 duration: float, plant_kind: tuple = ("closed-chain", None)) -> dict:
    """A run's metadata (JSON-ready): robot, controller and parameters, options (callables by name),
    seed, versions, wall time [s], engine and why it is not the whole compiled loop (None when it is),
    the plant that ran, why not the reduced one and the reduced plant's family (`plant_kind`:
    engines.resolve_plant's kind and reason, the layout's family or None), real-time
    factor, joint and task names."""
    meta = {"robot": plant.name, "controller": controller.name, "controller_params": controller.params,
            "options": {k: v for k, v in dataclasses.asdict(o).items()
                        if k not in ("disturbance", "extra_sensors", "task_wrench", "base_acceleration", "phases")},
            "disturbance": _jsonable(o.disturbance) if o.disturbance else None,
            "task_wrench": _jsonable(o.task_wrench) if o.task_wrench else None,
            "seed": o.seed, "versions": versions(), "wall_time_s": wall, "engine": engine,
            "engine_reason": engine_reason, "plant": plant_kind[0], "plant_reason": plant_kind[1],
            "plant_family": plant_kind[2] if len(plant_kind) > 2 else None,
            "real_time_factor": duration / wall if wall > 0 else float("inf"),
            "actuated_joints": list(plant.actuated_joints), "task_names": list(plant.task_names)}
    return json.loads(json.dumps(meta, default=_jsonable))


def allocate_signals(robot, n_log: int, log_state: bool) -> dict:
    """The log arrays of a run, one row per logged period: actuated qa, va, their measurements,
    applied tau, task x, closure residual (every 100th row, NaN elsewhere) and, with log_state, q, v."""
    na = robot.n_act
    L = {"qa": np.empty((n_log, na)), "va": np.empty((n_log, na)), "qa_meas": np.empty((n_log, na)),
         "va_meas": np.empty((n_log, na)), "tau": np.empty((n_log, na)), "x": np.empty((n_log, robot.n_task)),
         "closure_residual": np.full(n_log, np.nan)}
    if log_state:
        L["q"], L["v"] = np.empty((n_log, robot.nq)), np.empty((n_log, robot.nv))
    return L


def finish_signals(L: dict, controller_signals: dict | None, ref_qa, ref_va, ref_x, log_every: int) -> dict:
    """A run's signals: `L` with the closure residual interpolated between its samples, the reference
    of the logged periods (qa_ref, va_ref, x_ref when given) and the controller's signals as ctrl_<name>."""
    L["closure_residual"] = _fill_nan(L["closure_residual"])
    L["qa_ref"], L["va_ref"] = ref_qa[::log_every].copy(), ref_va[::log_every].copy()
    if ref_x is not None:
        L["x_ref"] = np.asarray(ref_x)[::log_every].copy()
    return {**L, **{f"ctrl_{n}": a for n, a in (controller_signals or {}).items()}}


def _fill_nan(a):
    idx = np.flatnonzero(~np.isnan(a))
    return np.interp(np.arange(len(a)), idx, a[idx]) if len(idx) else a
