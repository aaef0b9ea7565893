"""parallel_dyn.simulation.log against its mutmut mutants (pyproject.toml [tool.mutmut]).

A log saved and loaded is the same run: its time base, every signal (values and dtypes) and its
metadata, in an npz that numpy reads directly, stored uncompressed, at exactly the path given. A file
that is not a log is refused naming the file and what it is. The metadata is JSON: numpy numbers and
arrays as Python ones, callables by name, dataclasses as dicts. The log arrays of a run have one row
per logged period; the closure residual, sampled every 100th row, is interpolated between its samples."""
import dataclasses
import functools
import json
import platform
import zipfile
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn
from parallel_dyn.errors import LogFileError
from parallel_dyn.simulation import SimulationOptions
from parallel_dyn.simulation.log import (SimulationLog, _jsonable, allocate_signals, finish_signals, load_log,
                                         run_metadata, versions)


@dataclasses.dataclass
class Gains:
    kp: float
    kd: float


def wobble(t):
    return np.zeros(3)


def _log():
    t = np.arange(5) * 1e-3
    signals = {"qa": np.arange(10.0).reshape(5, 2), "n": np.arange(5, dtype=np.int32),
               "ctrl_e": np.linspace(-1.0, 1.0, 5)}
    meta = {"robot": "fourbar", "seed": 3, "gain": np.float64(2.5), "count": np.int64(7), "arr": np.array([1.0, 2.0]),
            "law": wobble, "gains": Gains(1.0, 2.0), "nested": {"a": [1, 2]}}
    return SimulationLog(t, signals, meta)


def test_getitem_is_the_time_base_or_a_signal():
    log = _log()
    assert log["t"] is log.t
    assert log["qa"] is log.signals["qa"]
    with pytest.raises(KeyError):
        log["nope"]


def test_a_saved_log_loads_as_the_same_run_at_exactly_its_path(tmp_path):
    log = _log()
    path = tmp_path / "deep" / "er" / "run.log"  # not .npz: written there, no suffix added; parents made
    out = log.save(str(path))
    assert out == path and isinstance(out, type(path))
    assert path.is_file() and sorted(p.name for p in path.parent.iterdir()) == ["run.log"]
    back = load_log(str(path))
    np.testing.assert_array_equal(back.t, log.t)
    assert sorted(back.signals) == ["ctrl_e", "n", "qa"]  # not 't' nor 'metadata'
    for k, a in log.signals.items():
        np.testing.assert_array_equal(back[k], a)
        assert back[k].dtype == a.dtype and back[k].shape == a.shape
    assert back.metadata == {"robot": "fourbar", "seed": 3, "gain": 2.5, "count": 7, "arr": [1.0, 2.0],
                             "law": "wobble", "gains": {"kp": 1.0, "kd": 2.0}, "nested": {"a": [1, 2]}}
    # numpy reads it directly, metadata as a JSON string; stored uncompressed
    with np.load(path) as z:
        assert json.loads(str(z["metadata"]))["robot"] == "fourbar"
        np.testing.assert_array_equal(z["t"], log.t)
    with zipfile.ZipFile(path) as zf:
        assert {i.compress_type for i in zf.infolist()} == {zipfile.ZIP_STORED}
    # overwritten in place
    SimulationLog(np.zeros(2), {}, {"robot": "other"}).save(path)
    assert load_log(path).metadata == {"robot": "other"} and load_log(path).signals == {}


def test_saving_into_a_folder_is_refused_naming_it(tmp_path):
    with pytest.raises(LogFileError) as e:
        _log().save(tmp_path)
    assert str(e.value) == f"{tmp_path}: is a folder; give the log a file name (e.g. {tmp_path / 'run.npz'})"


def _refusal(path, read=True):
    with pytest.raises(LogFileError) as e:
        load_log(str(path))
    assert e.value.__cause__ is None and e.value.__suppress_context__ == read  # numpy's error not chained
    return str(e.value)


def test_files_that_are_not_logs_are_refused_naming_the_file(tmp_path):
    assert _refusal(tmp_path / "none.npz", False) == f"{tmp_path / 'none.npz'}: no such log file"
    assert _refusal(tmp_path, False) == f"{tmp_path}: no such log file"  # a folder is not a file
    p = tmp_path / "one.npy"
    np.save(p, np.zeros(3))
    assert _refusal(p, False) == f"{p}: not a simulation log (a single numpy array, not an npz archive)"
    p = tmp_path / "other.npz"
    np.savez(p, **{f"a{i}": np.zeros(1) for i in range(10)}, t=np.zeros(1))  # no metadata; >8 names
    assert _refusal(p, False) == (f"{p}: not a simulation log (no 't' or 'metadata' in the npz; has "
                           f"{['a0', 'a1', 'a2', 'a3', 'a4', 'a5', 'a6', 'a7']})")
    p = tmp_path / "not_t.npz"
    np.savez(p, metadata="{}", x=np.zeros(1))
    assert _refusal(p, False) == f"{p}: not a simulation log (no 't' or 'metadata' in the npz; has ['metadata', 'x'])"
    p = tmp_path / "text.npz"
    p.write_text("hello, not numpy\n" * 4)
    assert _refusal(p) == (f"{p}: not a readable simulation log (truncated or not written by parallel_dyn: "
                           "not an npz archive)")
    p = tmp_path / "empty.npz"
    p.write_bytes(b"")
    msg = _refusal(p)
    assert msg.startswith(f"{p}: not a readable simulation log (truncated or not written by parallel_dyn: EOFError: ")
    assert msg.endswith(")")
    good = tmp_path / "good.npz"
    _log().save(good)
    p = tmp_path / "cut.npz"
    p.write_bytes(good.read_bytes()[:300])
    msg = _refusal(p)
    assert msg.startswith(f"{p}: not a readable simulation log (truncated or not written by parallel_dyn: ")
    assert "pickle" not in msg and ": " in msg.split("parallel_dyn: ")[1]


def test_bad_metadata_json_is_refused(tmp_path):
    p = tmp_path / "badmeta.npz"
    np.savez(p, t=np.zeros(1), metadata="{not json")
    msg = _refusal(p)
    assert msg.startswith(f"{p}: not a readable simulation log (truncated or not written by parallel_dyn: "
                          "JSONDecodeError: ")


def test_a_corrupt_compressed_member_is_refused(tmp_path):
    p = tmp_path / "zipped.npz"
    np.savez_compressed(p, t=np.linspace(0, 1, 4000), metadata="{}")
    raw = bytearray(p.read_bytes())
    with zipfile.ZipFile(p) as zf:
        info = zf.getinfo("t.npy")
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for i in range(start + 20, start + 60):
        raw[i] ^= 0xFF
    p.write_bytes(bytes(raw))
    msg = _refusal(p)
    assert msg.startswith(f"{p}: not a readable simulation log (truncated or not written by parallel_dyn: ")


def test_jsonable():
    assert _jsonable(np.array([[1, 2], [3, 4]])) == [[1, 2], [3, 4]]
    v = _jsonable(np.float32(0.5))
    assert v == 0.5 and type(v) is float
    v = _jsonable(np.int16(-4))
    assert v == -4 and type(v) is int
    assert _jsonable(Gains(3.0, 4.0)) == {"kp": 3.0, "kd": 4.0}
    assert _jsonable(wobble) == "wobble"
    part = functools.partial(wobble)
    assert _jsonable(part) == repr(part)  # a callable without __name__
    obj = object()
    assert _jsonable(obj) == repr(obj)
    assert _jsonable(Gains) == "Gains"  # a dataclass type is a callable, named (not asdict's TypeError)
    assert _jsonable({1, 2}) == repr({1, 2})


def test_versions():
    assert versions() == {"parallel_dyn": parallel_dyn.__version__, "pinocchio": pin.__version__,
                          "numpy": np.__version__, "python": platform.python_version()}


PLANT = SimpleNamespace(name="fourbar", actuated_joints=("a1", "a2"), task_names=("x", "y"))
CTRL = SimpleNamespace(name="pd", params={"Kp": np.array([1.0, 2.0]), "Kd": np.float64(0.5)})


def test_run_metadata_lists_the_run():
    o = SimulationOptions(dt_control=2e-4, substeps=3, seed=11, disturbance=wobble, task_wrench=Gains,
                          base_acceleration=wobble, extra_sensors=wobble)
    m = run_metadata(PLANT, CTRL, o, 0.5, "python", "because", 2.0, ("reduced", "why", "tree"))
    full = {k: v for k, v in json.loads(json.dumps(dataclasses.asdict(o), default=_jsonable)).items()
            if k not in ("disturbance", "extra_sensors", "task_wrench", "base_acceleration", "phases")}
    assert m == {"robot": "fourbar", "controller": "pd", "controller_params": {"Kp": [1.0, 2.0], "Kd": 0.5},
                 "options": full, "disturbance": "wobble", "task_wrench": "Gains", "seed": 11,
                 "versions": versions(), "wall_time_s": 0.5, "engine": "python", "engine_reason": "because",
                 "plant": "reduced", "plant_reason": "why", "plant_family": "tree", "real_time_factor": 4.0,
                 "actuated_joints": ["a1", "a2"], "task_names": ["x", "y"]}
    assert full["dt_control"] == 2e-4 and full["substeps"] == 3 and "sensors" in full
    json.dumps(m)  # JSON-ready: plain types only
    assert type(m["actuated_joints"]) is list


def test_run_metadata_defaults():
    o = SimulationOptions()
    m = run_metadata(PLANT, CTRL, o, 0.0, "native-loop", None, 1.0)
    assert m["disturbance"] is None and m["task_wrench"] is None
    assert m["plant"] == "closed-chain" and m["plant_reason"] is None and m["plant_family"] is None
    assert m["real_time_factor"] == float("inf") and m["engine_reason"] is None and m["engine"] == "native-loop"
    assert m["seed"] == o.seed
    m = run_metadata(PLANT, CTRL, o, 4.0, "python", None, 1.0, ("closed-chain", "asked"))
    assert m["real_time_factor"] == 0.25 and m["plant_reason"] == "asked" and m["plant_family"] is None
    m = run_metadata(PLANT, CTRL, o, -1.0, "python", None, 1.0)
    assert m["real_time_factor"] == float("inf")


def test_allocate_signals():
    robot = SimpleNamespace(n_act=2, n_task=3, nq=5, nv=4)
    L = allocate_signals(robot, 7, False)
    assert sorted(L) == sorted(["qa", "va", "qa_meas", "va_meas", "tau", "x", "closure_residual"])
    assert {k: a.shape for k, a in L.items()} == {"qa": (7, 2), "va": (7, 2), "qa_meas": (7, 2), "va_meas": (7, 2),
                                                  "tau": (7, 2), "x": (7, 3), "closure_residual": (7,)}
    assert np.all(np.isnan(L["closure_residual"]))
    assert all(a.dtype == float for a in L.values())
    assert len({id(a) for a in L.values()}) == len(L)
    L = allocate_signals(robot, 6, True)
    assert L["q"].shape == (6, 5) and L["v"].shape == (6, 4) and L["q"].dtype == float and L["v"].dtype == float
    assert len(L) == 9


def test_finish_signals():
    res = np.full(7, np.nan)
    res[[1, 4]] = [1.0, 4.0]
    L = {"qa": np.zeros((3, 1)), "closure_residual": res}
    ref_qa = np.arange(14.0).reshape(7, 2)
    ref_va = -ref_qa
    ref_x = [[float(i)] for i in range(7)]
    out = finish_signals(L, {"e": np.ones(2), "s": np.zeros(1)}, ref_qa, ref_va, ref_x, 3)
    np.testing.assert_array_equal(out["closure_residual"], [1.0, 1.0, 2.0, 3.0, 4.0, 4.0, 4.0])
    np.testing.assert_array_equal(out["qa_ref"], ref_qa[[0, 3, 6]])
    np.testing.assert_array_equal(out["va_ref"], ref_va[[0, 3, 6]])
    np.testing.assert_array_equal(out["x_ref"], [[0.0], [3.0], [6.0]])
    assert sorted(out) == sorted(["qa", "closure_residual", "qa_ref", "va_ref", "x_ref", "ctrl_e", "ctrl_s"])
    np.testing.assert_array_equal(out["ctrl_e"], np.ones(2))
    # copies: the references may be reused
    ref_qa[0, 0] = ref_va[0, 0] = 99.0
    assert out["qa_ref"][0, 0] == 0.0 and out["va_ref"][0, 0] == 0.0
    rx = np.arange(3.0)
    out = finish_signals({"closure_residual": np.full(3, np.nan)}, None, ref_qa[:3], ref_va[:3], rx, 1)
    rx[0] = 5.0
    assert out["x_ref"][0] == 0.0
    assert np.all(np.isnan(out["closure_residual"])) and "ctrl_e" not in out
    out = finish_signals({"closure_residual": np.array([2.0, np.nan])}, {}, ref_qa[:2], ref_va[:2], None, 1)
    assert "x_ref" not in out and sorted(out) == ["closure_residual", "qa_ref", "va_ref"]
    np.testing.assert_array_equal(out["closure_residual"], [2.0, 2.0])
