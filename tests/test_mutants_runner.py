"""parallel_dyn.studies.runner against its mutmut mutants (pyproject.toml [tool.mutmut]).

The runner's contract, checked on a tiny fake study (a few runs of a trivial function) on one in-process
Dask client shared by the module: rows are written as runs end (one line each, header first), a rerun
runs only what is missing or failed, a line cut short is discarded and its run redone, malformed and
duplicate rows are removed (first ok kept, else the latest failure), a failure keeps its reason in
<name>.failures.csv, a study holds an exclusive flock on <results>.lock, and the words of every message."""
import csv
import fcntl
import io
import json
import logging
import math
import os
import socket
from pathlib import Path

import pytest

from parallel_dyn.errors import InputError
from parallel_dyn.studies import runner
from parallel_dyn.studies.runner import StudyError, Task

FIELDS = ["key", "i", "status", "reason", "value", "wall_s"]
HEADER = "key,i,status,reason,value,wall_s\n"


def triple(i):
    if i == 3:
        raise RuntimeError("diverged on purpose")
    return {"value": 3.0 * i}


def marked(i):
    return {"value": -1.0}


def tasks(n):
    return [Task(f"r{i}", {"i": i}) for i in range(n)]


@pytest.fixture(scope="module")
def client():
    from concurrent.futures import ThreadPoolExecutor

    import distributed.utils
    from dask.distributed import Client
    # mutmut forks each mutant's tests from a process that already ran them: the fork has no thread left
    # in Dask's module-level offload pool, which would then never run a job (every test a timeout)
    distributed.utils._offload_executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="Dask-Offload")
    c = Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0")
    yield c
    c.close()


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _write(path, text):
    Path(path).write_text(text)


# --- small pieces -------------------------------------------------------------------------------------
def test_failures_path_and_cells():
    assert runner.failures_path(Path("/a/b/runs.csv")) == Path("/a/b/runs.failures.csv")
    assert runner.failures_path("x/study.csv") == Path("x/study.failures.csv")
    assert runner._cell(0.1) == "0.1" and runner._cell(1 / 3) == "0.3333333333333333"
    assert runner._cell(None) == "" and runner._cell(7) == 7 and runner._cell("s") == "s"


def test_run_count_limit_and_its_message():
    assert runner.MAX_STUDY_RUNS == 100_000
    runner.check_run_count(100_000)
    with pytest.raises(InputError) as e:
        runner.check_run_count(250_000)
    assert str(e.value) == "the study has 2.5e+05 runs; the limit is 1e+05 (studies.runner.MAX_STUDY_RUNS)"
    with pytest.raises(InputError) as e:
        runner.check_run_count(100_001, "the sweep")
    assert str(e.value).startswith("the sweep has 1e+05 runs;")


def test_constants():
    assert runner.WORKER_TIMEOUT == 60.0 and runner.POLL == 0.5 and runner.ARRIVAL_POLL == 0.02


def test_call_turns_an_exception_into_a_failed_row_and_the_task_arguments_win():
    ok = runner._call(lambda i: {"value": 2.0 * i, "i": 99}, Task("k", {"i": 4}))
    assert ok["status"] == "ok" and ok["reason"] == "" and ok["value"] == 8.0 and ok["i"] == 4
    assert ok["key"] == "k" and 0.0 <= ok["wall_s"] < 1.0
    mine = runner._call(lambda i: {"status": "skipped", "reason": "why", "key": "other"}, Task("k", {"i": 1}))
    assert mine["status"] == "skipped" and mine["reason"] == "why" and mine["key"] == "k"
    bad = runner._call(triple, Task("r3", {"i": 3}))
    assert bad == {"status": "failed", "reason": "RuntimeError: diverged on purpose", "wall_s": bad["wall_s"],
                   "i": 3, "key": "r3"}
    assert bad["wall_s"] >= 0.0


def test_lost_run_rows():
    from dask.distributed import KilledWorker
    t = Task("r1", {"i": 1})
    e = KilledWorker("run-r1", "tcp://10.0.0.1:4000", 2)
    row = runner._lost_run(e, t)
    assert row["status"] == "failed" and row["key"] == "r1" and row["i"] == 1 and math.isnan(row["wall_s"])
    assert row["reason"] == ("KilledWorker: the worker process died while running it (crash or out of memory?), "
                             "3 attempt(s), last on tcp://10.0.0.1:4000")

    class W:
        address = "tcp://w:1"
    assert runner._lost_run(KilledWorker("k", W(), 0), t)["reason"].endswith("1 attempt(s), last on tcp://w:1")
    assert runner._lost_run(ValueError("first\nsecond"), t)["reason"] == "ValueError: first"
    assert runner._lost_run(ValueError(""), t)["reason"] == "ValueError: "


def test_scheduler_address():
    class S:
        address = "tcp://1.2.3.4:8786"

    class C:
        scheduler = S()
    assert runner.scheduler_address(C()) == "tcp://1.2.3.4:8786"
    assert runner.scheduler_address(object()) == "?"


def test_quiet_client_logs_restores_the_level():
    log = logging.getLogger("distributed.client")
    old = log.level
    log.setLevel(logging.INFO)
    try:
        with runner._quiet_client_logs():
            assert log.level == logging.CRITICAL
        assert log.level == logging.INFO
        with pytest.raises(KeyError), runner._quiet_client_logs():
            raise KeyError
        assert log.level == logging.INFO
    finally:
        log.setLevel(old)


def test_json_safe_and_write_json(tmp_path):
    obj = {"a": float("nan"), "b": [1.5, float("inf"), (float("-inf"), 2)], "c": "s", "d": 3}
    assert runner.json_safe(obj) == {"a": None, "b": [1.5, None, [None, 2]], "c": "s", "d": 3}
    p = tmp_path / "out.json"
    runner.write_json(p, obj)
    text = p.read_text()
    assert json.loads(text) == {"a": None, "b": [1.5, None, [None, 2]], "c": "s", "d": 3}
    assert text == json.dumps(json.loads(text), indent=1)
    assert not (tmp_path / "out.json.tmp").exists()


# --- reading a results file ---------------------------------------------------------------------------
def test_read_rows_ignores_a_partial_last_line_and_a_missing_file(tmp_path):
    p = tmp_path / "runs.csv"
    assert runner.read_rows(p, FIELDS) == {}
    _write(p, HEADER + "r0,0,ok,,0.0,0.1\nr1,1,ok,,3.0,0.1\nr2,2,o")
    rows = runner.read_rows(str(p), FIELDS)
    assert list(rows) == ["r0", "r1"] and rows["r1"]["value"] == "3.0"
    assert p.read_text().endswith("r2,2,o")  # read only


def test_parse_keeps_the_first_ok_else_the_latest_failure(tmp_path):
    raw = (HEADER + "a,0,failed,first,,0\n" "a,0,failed,second,,0\n" "b,1,ok,,1.0,0\n" "b,1,ok,,2.0,0\n"
           "c,2,failed,x,,0\n" "c,2,ok,,5.0,0\n" "c,2,failed,y,,0\n" "d,3,ok\n" "e,4,ok,,1,0,extra\n"
           ",5,ok,,1,0\n").encode()
    dropped = []
    rows = runner._parse("f", raw, FIELDS, dropped)
    assert sorted(rows) == ["a", "b", "c"]
    assert rows["a"]["reason"] == "second" and rows["b"]["value"] == "1.0" and rows["c"]["value"] == "5.0"
    assert [r.get("key") for r in dropped] == ["a", "b", "c", "c", "d", "e", ""]
    assert runner._parse("f", raw, FIELDS) == rows  # without a list to fill
    assert runner._parse("f", b"", FIELDS) == {}


def test_other_columns_are_refused_with_the_file_named(tmp_path):
    with pytest.raises(StudyError) as e:
        runner._parse("some/runs.csv", b"key,i,other\nr0,0,1\n", FIELDS)
    assert str(e.value) == ("some/runs.csv: columns ['i', 'key', 'other'] differ from this study's "
                            "['i', 'key', 'reason', 'status', 'value', 'wall_s']; use another --out")
    runner._parse("f", b"wall_s,value,reason,status,i,key\n", FIELDS)  # the same set in another order


def test_read_done_cuts_a_partial_line_off_the_file(tmp_path):
    p = tmp_path / "runs.csv"
    assert runner._read_done(p, FIELDS) == {}
    _write(p, HEADER + "r0,0,ok,,0.0,0.1\nr1,1,o")
    rows = runner._read_done(p, FIELDS)
    assert list(rows) == ["r0"]
    assert p.read_text() == HEADER + "r0,0,ok,,0.0,0.1\n"
    _write(p, "")
    assert runner._read_done(p, FIELDS) == {} and p.read_text() == ""


def test_read_done_removes_malformed_and_duplicate_rows_with_a_note(tmp_path, capsys):
    p = tmp_path / "runs.csv"
    _write(p, HEADER + "a,0,ok,,1.0,0\na,0,ok,,2.0,0\nb,1,ok\n")
    rows = runner._read_done(p, FIELDS)
    assert sorted(rows) == ["a"] and rows["a"]["value"] == "1.0"
    assert capsys.readouterr().err == (f"{p}: 2 malformed or duplicate row(s) removed (their runs are done "
                                       f"again if needed): 'a', 'b'\n")
    assert p.read_text() == HEADER + "a,0,ok,,1.0,0\n"
    assert not (tmp_path / "runs.csv.tmp").exists()
    many = "".join(f"k{j},{j},ok\n" for j in range(6))
    _write(p, HEADER + many)
    assert runner._read_done(p, FIELDS) == {}
    assert capsys.readouterr().err.endswith("'k0', 'k1', 'k2', 'k3', 'k4' ...\n")
    assert p.read_text() == HEADER
    _write(p, HEADER + "".join(f"k{j},{j},ok\n" for j in range(5)))
    runner._read_done(p, FIELDS)
    assert capsys.readouterr().err.endswith("'k0', 'k1', 'k2', 'k3', 'k4'\n")
    _write(p, HEADER + "a,0,ok,,1.0,0\n")
    runner._read_done(p, FIELDS)
    assert capsys.readouterr().err == ""


# --- the results file ---------------------------------------------------------------------------------
def test_result_file_writes_a_header_once_and_each_row_at_once(tmp_path):
    p = tmp_path / "runs.csv"
    f = runner.ResultFile(p, FIELDS)
    assert p.read_text() == HEADER and f.done == {} and f.failed() == set()
    assert f.failures_path == tmp_path / "runs.failures.csv"
    f.append({"key": "r0", "i": 0, "status": "ok", "reason": "", "value": 0.5, "wall_s": None, "extra": 1})
    assert p.read_text() == HEADER + "r0,0,ok,,0.5,\n"  # on disk before the next row
    f.append({"key": "r0", "i": 0, "status": "ok", "reason": "", "value": 9.0, "wall_s": 0.1})  # duplicate
    f.close()
    assert p.read_text() == HEADER + "r0,0,ok,,0.5,\n"
    assert f.done["r0"]["value"] == 0.5
    g = runner.ResultFile(p, FIELDS)  # reopened: no second header
    g.append({"key": "r1", "i": 1, "status": "ok", "reason": "", "value": 1.5, "wall_s": 0.25})
    g.close()
    assert p.read_text() == HEADER + "r0,0,ok,,0.5,\nr1,1,ok,,1.5,0.25\n"
    assert not runner.failures_path(p).exists()
    _write(p, "")
    runner.ResultFile(p, FIELDS).close()  # an empty file gets its header
    assert p.read_text() == HEADER


def test_failures_are_kept_and_a_successful_retry_replaces_the_failed_row(tmp_path):
    p = tmp_path / "runs.csv"
    f = runner.ResultFile(p, FIELDS)
    f.append({"key": "a", "i": 0, "status": "ok", "reason": "", "value": 1.0, "wall_s": 0.5})
    f.append({"key": "b", "i": 1, "status": "failed", "reason": "first", "value": None, "wall_s": 0.5})
    f.append({"key": "c", "i": 2, "status": "ok", "reason": "", "value": 2.0, "wall_s": 0.5})
    assert f.failed() == {"b"}
    f.append({"key": "b", "i": 1, "status": "failed", "reason": "second", "value": None, "wall_s": 0.5})
    assert p.read_text() == HEADER + "a,0,ok,,1.0,0.5\nb,1,failed,first,,0.5\nc,2,ok,,2.0,0.5\n"
    assert f.done["b"]["reason"] == "second" and f.failed() == {"b"}
    f.append({"key": "b", "i": 1, "status": "ok", "reason": "", "value": 7.0, "wall_s": 0.5})
    f.append({"key": "d", "i": 3, "status": "ok", "reason": "", "value": 3.0, "wall_s": 0.5})  # file reopened
    f.close()
    assert p.read_text() == HEADER + "a,0,ok,,1.0,0.5\nc,2,ok,,2.0,0.5\nb,1,ok,,7.0,0.5\nd,3,ok,,3.0,0.5\n"
    assert f.failed() == set() and f.done["b"]["value"] == 7.0
    assert not (tmp_path / "runs.csv.tmp").exists()
    assert runner.failures_path(p).read_text() == HEADER + "b,1,failed,first,,0.5\nb,1,failed,second,,0.5\n"


# --- the claim ----------------------------------------------------------------------------------------
def test_claim_is_exclusive_re_entrant_and_names_its_holder(tmp_path):
    p = tmp_path / "sub" / "runs.csv"
    lock = (tmp_path / "sub" / "runs.csv.lock")
    with runner.claim(p) as got:
        assert got == lock.resolve()
        text = lock.read_text()
        assert text.startswith(f"pid {os.getpid()} on {socket.gethostname()} since ") and text.endswith("\n")
        with runner.claim(p) as again:  # re-entrant in this process
            assert again == got and runner._HELD[got][1] == 2
        assert runner._HELD[got][1] == 1
        other = open(lock, "a+")  # another open file: flock refuses it as it would another process
        with pytest.raises(BlockingIOError):
            fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)
        other.close()
    assert got not in runner._HELD
    other = open(lock, "r+")
    fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)  # released
    other.seek(0)
    other.truncate()
    other.write("pid 12 on elsewhere since then\n")
    other.flush()
    with pytest.raises(StudyError) as e, runner.claim(p):
        pass
    assert str(e.value) == (f"{p} is in use by another study (pid 12 on elsewhere since then); wait for it to "
                            f"end or use another --out (remove runs.csv.lock only if that process is gone)")
    assert e.value.__cause__ is None and e.value.__suppress_context__
    other.seek(0)
    other.truncate()
    other.flush()
    with pytest.raises(StudyError, match=r"in use by another study \(another process\);"), runner.claim(p):
        pass
    fcntl.flock(other, fcntl.LOCK_UN)
    other.close()
    assert lock.resolve() not in runner._HELD
    with runner.claim(p):
        assert lock.read_text().startswith(f"pid {os.getpid()} ")
    assert lock.exists()  # the file stays, only the lock is released


# --- run_tasks on a Dask client -----------------------------------------------------------------------
def test_a_study_writes_every_run_and_a_rerun_retries_only_the_failed(tmp_path, client, capsys):
    p = tmp_path / "runs.csv"
    done = runner.run_tasks(triple, tasks(5), p, FIELDS, client, progress=False)
    assert sorted(done) == ["r0", "r1", "r2", "r3", "r4"]
    rows = {r["key"]: r for r in _rows(p)}
    assert len(_rows(p)) == 5 and {k: r["status"] for k, r in rows.items()} == {
        "r0": "ok", "r1": "ok", "r2": "ok", "r3": "failed", "r4": "ok"}
    assert rows["r4"]["value"] == "12.0" and rows["r3"]["reason"] == "RuntimeError: diverged on purpose"
    assert capsys.readouterr().err == ""
    assert not runner._HELD and (tmp_path / "runs.csv.lock").exists()  # the claim was on this file's lock

    done = runner.run_tasks(marked, tasks(7), p, FIELDS, client, progress=True)
    assert sorted(k for k, r in done.items() if r["value"] in (-1.0, "-1.0")) == ["r3", "r5", "r6"]  # only those ran
    err = capsys.readouterr().err
    assert err.startswith(f"retrying 1 failed run(s); earlier reasons in {tmp_path / 'runs.failures.csv'}\n")
    assert "runs: 4/7 " not in err and "runs: 7/7 (100.0%)" in err
    assert done["r3"]["status"] == "ok" and done["r0"]["value"] == "0.0" and len(_rows(p)) == 7

    before = p.read_text()
    runner.run_tasks(marked, tasks(7), p, FIELDS, client, progress=True)
    assert p.read_text() == before and capsys.readouterr().err == ""  # nothing to do: the bar never moved


def test_a_truncated_row_is_run_again(tmp_path, client, capsys):
    p = tmp_path / "runs.csv"
    _write(p, HEADER + "r0,0,ok,,0.0,0.1\nr1,1,ok,,3.0,0.1\nr2,2,o")
    done = runner.run_tasks(marked, tasks(3), p, FIELDS, client, progress=False)
    assert sorted(done) == ["r0", "r1", "r2"] and done["r2"]["value"] == -1.0
    assert [r["key"] for r in _rows(p)] == ["r0", "r1", "r2"] and _rows(p)[2]["value"] == "-1.0"
    assert _rows(p)[1]["value"] == "3.0"


def test_a_key_asked_for_twice_is_refused(tmp_path, client):
    ts = [Task("x", {"i": 9}), Task("a", {"i": 0}), Task("b", {"i": 1}), Task("b", {"i": 2}), Task("a", {"i": 3})]
    with pytest.raises(InputError) as e:
        runner.run_tasks(triple, ts, tmp_path / "runs.csv", FIELDS, client, progress=False)
    assert str(e.value) == "run 'a' is asked for twice; every run of a study needs its own key"
    assert not (tmp_path / "runs.csv").exists()


def test_a_run_function_that_cannot_run_is_a_failed_row(tmp_path, client):
    def needs_j(j):  # called with i: TypeError inside _call
        return {"value": j}
    done = runner.run_tasks(needs_j, tasks(2), tmp_path / "runs.csv", FIELDS, client, progress=False)
    assert {r["status"] for r in done.values()} == {"failed"}
    assert done["r0"]["reason"].startswith("TypeError: ")


def test_connect_refuses_zero_workers_and_an_unreachable_scheduler():
    with pytest.raises(InputError) as e:
        runner.connect(workers=0)
    assert str(e.value) == "--workers must be >= 1, got 0"
    with pytest.raises(StudyError) as e:
        runner.connect(scheduler="not an address", timeout=0.5)
    assert str(e.value).startswith("cannot reach the Dask scheduler at 'not an address' within 0.5 s: ")
    assert e.value.__cause__ is None


# --- more edges ---------------------------------------------------------------------------------------
def test_the_file_is_named_when_its_columns_differ(tmp_path):
    p = tmp_path / "runs.csv"
    _write(p, "key,other\nr0,1\n")
    for read in (runner.read_rows, runner._read_done):
        with pytest.raises(StudyError, match=rf"^{p}: columns \['key', 'other'\] differ"):
            read(p, FIELDS)


def test_a_partial_line_is_cut_without_removing_a_row(tmp_path, capsys):
    p = tmp_path / "runs.csv"
    _write(p, HEADER + "r0,0,ok,,0.0,0.1\nr1,1,o")
    assert runner._read_done(p, FIELDS)["r0"] == {"key": "r0", "i": "0", "status": "ok", "reason": "",
                                                   "value": "0.0", "wall_s": "0.1"}
    assert capsys.readouterr().err == "" and p.read_text() == HEADER + "r0,0,ok,,0.0,0.1\n"
    _write(p, HEADER + "r0,0,ok,,0.0,0.1\nr1,1,o")
    assert runner.read_rows(p, FIELDS)["r0"]["wall_s"] == "0.1"


def test_bytes_that_are_not_utf8_are_replaced_not_fatal(tmp_path):
    rows = runner._parse("f", HEADER.encode() + b"r0,0,failed,bad \xff byte,,0\n", FIELDS)
    assert rows["r0"]["reason"] == "bad \ufffd byte"


def test_a_successful_retry_of_the_first_row_replaces_it(tmp_path):
    p = tmp_path / "runs.csv"
    f = runner.ResultFile(p, FIELDS)
    f.append({"key": "a", "i": 0, "status": "failed", "reason": "x", "value": None, "wall_s": 0.5})
    f.append({"key": "b", "i": 1, "status": "ok", "reason": "", "value": 1.0, "wall_s": 0.5})
    f.append({"key": "a", "i": 0, "status": "ok", "reason": "", "value": 2.0, "wall_s": 0.5})
    f.close()
    assert p.read_text() == HEADER + "b,1,ok,,1.0,0.5\na,0,ok,,2.0,0.5\n"


def test_connect_starts_single_threaded_worker_processes_with_the_modules_loaded(monkeypatch):
    import dask.distributed as dd
    seen = {}

    class Cluster:
        def __init__(self, **kw):
            seen["cluster"] = kw

    class Client:
        def __init__(self, cluster):
            seen["client"] = cluster

        def run(self, fn, *args):
            seen["run"] = (fn, args)

    class Ext:
        module = "parallel_dyn.x._x"
    monkeypatch.setattr(dd, "LocalCluster", Cluster)
    monkeypatch.setattr(dd, "Client", Client)
    monkeypatch.setattr(runner.native, "load_all", lambda **kw: seen.setdefault("load_all", kw))
    c = runner.connect(workers=3, native_also=(Ext,))
    assert isinstance(c, Client) and isinstance(seen["client"], Cluster)
    assert seen["cluster"] == {"n_workers": 3, "threads_per_worker": 1, "processes": True,
                               "dashboard_address": ":0", "silence_logs": logging.CRITICAL}
    assert seen["load_all"] == {"verbose": True, "also": (Ext,)}
    assert seen["run"] == (runner._load_native, (["parallel_dyn.x._x"],))
    runner.connect(workers=1)
    assert seen["cluster"]["n_workers"] == 1
    runner.connect(workers="2")
    assert seen["cluster"]["n_workers"] == 2
    monkeypatch.setattr(runner.os, "cpu_count", lambda: 5)
    runner.connect()
    assert seen["cluster"]["n_workers"] == 5
    monkeypatch.setattr(runner.os, "cpu_count", lambda: None)
    runner.connect()
    assert seen["cluster"]["n_workers"] == 1


def test_connect_to_a_scheduler_passes_its_timeout(monkeypatch):
    import dask.distributed as dd
    seen = []

    class Client:
        def __init__(self, address, timeout):
            seen.append((address, timeout))
            if address == "down":
                raise OSError("refused")
    monkeypatch.setattr(dd, "Client", Client)
    assert isinstance(runner.connect(scheduler="tcp://h:1", timeout=3.0), Client)
    assert seen == [("tcp://h:1", 3.0)]
    for exc in (OSError, TimeoutError, ValueError, TypeError):
        def failing(address, timeout, exc=exc):
            raise exc("no")
        monkeypatch.setattr(dd, "Client", failing)
        with pytest.raises(StudyError) as e:
            runner.connect(scheduler="down", timeout=2.5)
        assert str(e.value) == "cannot reach the Dask scheduler at 'down' within 2.5 s: no"


def test_load_native_loads_the_core_and_the_extensions_asked_for(monkeypatch):
    loaded = []

    class Ext:
        def __init__(self, module):
            self.module = module

        def load(self):
            loaded.append(self.module)
    monkeypatch.setattr(runner.native, "load", lambda: loaded.append("core"))
    monkeypatch.setattr(runner.native, "extensions", lambda: [Ext("a"), Ext("b"), Ext("c")])
    runner._load_native(["c", "a"])
    assert loaded == ["core", "a", "c"]
    loaded.clear()
    runner._load_native()
    assert loaded == ["core"]


# --- the collecting loop's faults, on a fake client (no cluster can be made to fail on cue) -------------
class FakeFuture:
    def __init__(self, key, statuses, value=None, exc=None):
        self.key, self._statuses, self.value, self.exc, self.released = key, list(statuses), value, exc, False

    @property
    def status(self):
        return self._statuses[0] if len(self._statuses) == 1 else self._statuses.pop(0)

    def result(self):
        if self.exc is not None:
            raise self.exc
        return self.value

    def exception(self):
        return self.exc

    def release(self):
        self.released = True


class FakeArrivals:
    def __init__(self, futures, quiet=0):
        self.queue, self.quiet = list(futures), quiet

    def is_empty(self):
        return not self.queue

    def next_batch(self, block=True):
        assert block is False
        if self.quiet:
            self.quiet -= 1
            return []
        out, self.queue = self.queue, []
        return out

    def add(self, f):
        self.queue.append(f)


class FakeClient:
    class scheduler:
        address = "tcp://s:1"

    def __init__(self, script, status="running", nthreads=lambda: {"w": 1}, map_error=None):
        self.script, self.status, self._nthreads, self.map_error = script, status, nthreads, map_error
        self.cancelled, self.mapped = None, None

    def map(self, fn, fns, todo, key, pure):
        if self.map_error:
            raise self.map_error
        self.mapped = (fn, fns, todo, key, pure)
        self.futures = [FakeFuture(k, *self.script(t)) for k, t in zip(key, todo)]
        return self.futures

    def nthreads(self):
        return self._nthreads()

    def cancel(self, futures):
        self.cancelled = [f.key for f in futures]
        raise OSError("the scheduler is gone too")  # ignored: the StudyError says what to do


def _collect(tmp_path, monkeypatch, client, n=3, quiet=0, worker_timeout=60.0, bar=None):
    import dask.distributed as dd
    monkeypatch.setattr(dd, "as_completed", lambda fs: FakeArrivals(fs, quiet))
    monkeypatch.setattr(runner, "POLL", 0.0)
    results = runner.ResultFile(tmp_path / "runs.csv", FIELDS)
    try:
        runner._collect(triple, tasks(n), results, client, bar, worker_timeout, tmp_path / "runs.csv")
    finally:
        results.close()
    return results.done


def _lost(tmp_path):
    return (f"lost the Dask scheduler at tcp://s:1; the runs finished so far are kept in {tmp_path / 'runs.csv'}: "
            f"run the same command again to resume")


def _ok(t):
    return ["finished"], {"key": t.key, "i": t.args["i"], "status": "ok", "reason": "", "value": 1.0, "wall_s": 0.0}


def test_collect_submits_each_run_once_and_records_each_arrival(tmp_path, monkeypatch):
    class Bar:
        n = 0

        def update(self, k):
            self.n += k
    c, bar = FakeClient(_ok), Bar()
    done = _collect(tmp_path, monkeypatch, c, bar=bar, quiet=2)
    fn, fns, todo, key, pure = c.mapped
    assert fn is runner._call and fns == [triple] * 3 and todo == tasks(3) and pure is False
    assert key == ["run-r0", "run-r1", "run-r2"]
    assert sorted(done) == ["r0", "r1", "r2"] and bar.n == 3 and all(f.released for f in c.futures)
    assert len(_rows(tmp_path / "runs.csv")) == 3


def test_a_lost_result_waits_for_its_recomputation(tmp_path, monkeypatch):
    def script(t):
        st, row = _ok(t)
        return (["lost", "lost", "finished"] if t.key == "r1" else st), row
    done = _collect(tmp_path, monkeypatch, FakeClient(script))
    assert sorted(done) == ["r0", "r1", "r2"] and len(_rows(tmp_path / "runs.csv")) == 3


def test_a_dead_worker_is_a_failed_row(tmp_path, monkeypatch):
    from dask.distributed import KilledWorker

    def script(t):
        st, row = _ok(t)
        if t.key == "r0":
            return ["error"], None, KilledWorker("run-r0", "tcp://w:2", 1)
        if t.key == "r1":  # finished, but its worker died before the result was fetched
            return ["finished"], None, KilledWorker("run-r1", "tcp://w:3", 0)
        if t.key == "r2":
            return ["error"], None, EOFError("cannot unpickle\nmore")
        return st, row
    done = _collect(tmp_path, monkeypatch, FakeClient(script), n=4)
    assert done["r0"]["reason"].endswith("2 attempt(s), last on tcp://w:2") and done["r0"]["status"] == "failed"
    assert done["r1"]["reason"].endswith("1 attempt(s), last on tcp://w:3")
    assert done["r2"]["reason"] == "EOFError: cannot unpickle" and done["r3"]["status"] == "ok"
    assert runner.ResultFile(tmp_path / "runs.csv", FIELDS).failed() == {"r0", "r1", "r2"}


@pytest.mark.parametrize("how", ["cancelled", "oserror", "cancelerror"])
def test_a_lost_scheduler_ends_in_one_line_and_keeps_the_rows(tmp_path, monkeypatch, how):
    from concurrent.futures import CancelledError

    def script(t):
        st, row = _ok(t)
        if t.key != "r2":
            return st, row
        return {"cancelled": (["cancelled"], row), "oserror": (["finished"], None, OSError("gone")),
                "cancelerror": (["finished"], None, CancelledError())}[how]
    with pytest.raises(StudyError) as e:
        _collect(tmp_path, monkeypatch, FakeClient(script))
    assert str(e.value) == _lost(tmp_path) and e.value.__cause__ is None
    assert [r["key"] for r in _rows(tmp_path / "runs.csv")] == ["r0", "r1"]


@pytest.mark.parametrize("error", [OSError("down"), __import__("concurrent.futures").futures.CancelledError()])
def test_a_scheduler_lost_before_the_runs_are_submitted(tmp_path, monkeypatch, error):
    with pytest.raises(StudyError) as e:
        _collect(tmp_path, monkeypatch, FakeClient(_ok, map_error=error))
    assert str(e.value) == f"{_lost(tmp_path)} ({type(error).__name__})" and e.value.__cause__ is None


@pytest.mark.parametrize("status", ["closed", "closing", "connecting"])
def test_a_client_no_longer_running_while_waiting(tmp_path, monkeypatch, status):
    c = FakeClient(_ok, status=status)
    with pytest.raises(StudyError) as e:
        _collect(tmp_path, monkeypatch, c, quiet=3)
    assert str(e.value) == _lost(tmp_path)


@pytest.mark.parametrize("status", ["running", "newly-created"])
def test_a_running_client_is_waited_for(tmp_path, monkeypatch, status):
    assert len(_collect(tmp_path, monkeypatch, FakeClient(_ok, status=status), quiet=3)) == 3


@pytest.mark.parametrize("error", [OSError, TimeoutError, __import__("concurrent.futures").futures.CancelledError])
def test_a_scheduler_that_does_not_answer_while_waiting(tmp_path, monkeypatch, error):
    def nthreads():
        raise error()
    with pytest.raises(StudyError) as e:
        _collect(tmp_path, monkeypatch, FakeClient(_ok, nthreads=nthreads), quiet=3)
    assert str(e.value) == _lost(tmp_path) and e.value.__cause__ is None


def test_no_worker_for_the_timeout_ends_naming_the_address_and_the_runs_waiting(tmp_path, monkeypatch):
    def script(t):
        st, row = _ok(t)
        return (["pending"] if t.key == "r0" else st), row
    c = FakeClient(script, nthreads=lambda: {})

    class Arrivals(FakeArrivals):  # r1 and r2 arrive, then nothing
        def next_batch(self, block=True):
            out = [f for f in self.queue if f.key != "run-r0"]
            self.queue = [f for f in self.queue if f.key == "run-r0"]
            return out if out else []
    import dask.distributed as dd
    monkeypatch.setattr(dd, "as_completed", lambda fs: Arrivals(fs))
    monkeypatch.setattr(runner, "POLL", 0.0)
    results = runner.ResultFile(tmp_path / "runs.csv", FIELDS)
    t0 = __import__("time").monotonic()
    with pytest.raises(StudyError) as e:
        runner._collect(triple, tasks(3), results, c, None, 0.2, tmp_path / "runs.csv")
    assert __import__("time").monotonic() - t0 >= 0.2
    results.close()
    assert str(e.value) == (f"the Dask scheduler at tcp://s:1 has had no worker for 0.2 s (1 runs waiting; the "
                            f"finished ones are kept in {tmp_path / 'runs.csv'}); start workers with `dask worker "
                            f"tcp://s:1`, then run the same command again")
    assert c.cancelled == ["run-r0"] and len(_rows(tmp_path / "runs.csv")) == 2


def test_a_worker_back_in_time_resets_the_wait(tmp_path, monkeypatch):
    seen = iter([{}, {}, {"w": 1}, {}, {}, {"w": 1}] * 20)
    c = FakeClient(_ok, nthreads=lambda: next(seen))
    import time as _time
    real = _time.monotonic
    clock = [real()]

    def fake_sleep(s):
        clock[0] += 0.1
    monkeypatch.setattr(runner.time, "sleep", fake_sleep)
    monkeypatch.setattr(runner.time, "monotonic", lambda: clock[0])
    assert len(_collect(tmp_path, monkeypatch, c, quiet=30, worker_timeout=0.25)) == 3
