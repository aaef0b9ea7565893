"""Study runner under cluster faults and the runner's bookkeeping counted by executions (issue 11).

Faults: a run that kills its worker process (`KilledWorker`), a scheduler killed mid-study, a scheduler
without workers. Each ends in one line naming the scheduler's address (or in a failed row), never a
Dask traceback or a silent wait, and keeps the rows written so far. Bookkeeping: every execution of a
run is logged to a file by the run itself, so a finished run run again, or a result written twice, is
seen even when the CSV would look right.
"""
import csv
import logging
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import dask
import pytest
from dask.distributed import Client, LocalCluster

from parallel_dyn.studies.runner import ResultFile, StudyError, Task, run_tasks

FIELDS = ["key", "i", "status", "reason", "value", "wall_s", "log", "sleep", "die_unless"]


def counted_run(i, log, sleep=0.0, die_unless=""):
    """Appends one line per execution to `log`; kills its own process (as a segfault or the OOM killer
    would) while the file `die_unless` does not exist."""
    with open(log, "a") as f:
        f.write(f"r{i}\n")
    if i == 1 and die_unless and not os.path.exists(die_unless):
        os._exit(3)
    time.sleep(sleep)
    return {"value": 10.0 * i}


def tasks(n, log, **kw):
    return [Task(f"r{i}", {"i": i, "log": str(log), **kw}) for i in range(n)]


def executions(log):
    return Path(log).read_text().split() if Path(log).exists() else []


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def threads2():
    """An in-process cluster of two single-threaded workers (fast to start)."""
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0",
                           silence_logs=logging.CRITICAL)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_finished_runs_are_never_executed_again_and_each_row_is_written_once(tmp_path, threads2):
    path, log = tmp_path / "runs.csv", tmp_path / "exec.log"
    run_tasks(counted_run, tasks(6, log), path, FIELDS, threads2, progress=False)
    assert sorted(executions(log)) == sorted(f"r{i}" for i in range(6))
    run_tasks(counted_run, tasks(6, log), path, FIELDS, threads2, progress=False)  # nothing left to do
    assert len(executions(log)) == 6
    done = run_tasks(counted_run, tasks(9, log), path, FIELDS, threads2, progress=False)  # three more
    assert sorted(executions(log)) == sorted([f"r{i}" for i in range(6)] + ["r6", "r7", "r8"])
    lines = path.read_text().splitlines()[1:]
    assert sorted(ln.split(",")[0] for ln in lines) == sorted(f"r{i}" for i in range(9))  # one line a run
    assert {k: float(r["value"]) for k, r in done.items()} == {f"r{i}": 10.0 * i for i in range(9)}


def test_a_result_delivered_twice_is_written_once(tmp_path):
    """Dask may deliver a task's result twice (a retried task); the file keeps the first."""
    path = tmp_path / "runs.csv"
    f = ResultFile(path, FIELDS)
    row = {"key": "r0", "i": 0, "status": "ok", "reason": "", "value": 1.0}
    f.append(row)
    f.append({**row, "value": 2.0})
    f.close()
    assert [(r["key"], r["value"]) for r in rows(path)] == [("r0", "1.0")]
    assert ResultFile(path, FIELDS).done["r0"]["value"] == "1.0"


def test_a_run_that_kills_its_worker_is_a_failed_row_retried_on_resume(tmp_path):
    path, log, fixed = tmp_path / "runs.csv", tmp_path / "exec.log", tmp_path / "fixed"
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # the scheduler reads it at start
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.CRITICAL)
    client = Client(cluster)
    try:
        first = run_tasks(counted_run, tasks(4, log, die_unless=str(fixed)), path, FIELDS, client, progress=False)
        assert first["r1"]["status"] == "failed"
        for r in first.values():  # (runs queued on the dying worker die with it: which ones depends on timing)
            assert r["status"] == "ok" or r["reason"].startswith("KilledWorker: the worker process died while "
                                                                 "running it (crash or out of memory?), 1 attempt(s), last on tcp://")
            assert "\n" not in r["reason"]
        assert any(r["status"] == "ok" for r in first.values())  # the study went on
        fixed.touch()
        n_before = len(executions(log))
        # a resume is a new command with a fresh cluster: restart the workers (and wait for them) rather than
        # race the nanny still replacing the dead one, whose queued runs would be KilledWorker again
        client.restart()
        second = run_tasks(counted_run, tasks(4, log, die_unless=str(fixed)), path, FIELDS, client, progress=False)
    finally:
        client.close()
        cluster.close()
    assert all(r["status"] == "ok" for r in second.values()) and len(rows(path)) == 4
    retried = executions(log)[n_before:]
    assert "r1" in retried and len(retried) == sum(r["status"] == "failed" for r in first.values())


def test_a_scheduler_without_workers_times_out_naming_it(tmp_path, threads2):
    path, log = tmp_path / "runs.csv", tmp_path / "exec.log"
    run_tasks(counted_run, tasks(2, log), path, FIELDS, threads2, progress=False)
    cluster = LocalCluster(n_workers=0, processes=False, dashboard_address=":0", silence_logs=logging.CRITICAL)
    client = Client(cluster)
    t0 = time.monotonic()
    try:
        with pytest.raises(StudyError, match=rf"the Dask scheduler at {cluster.scheduler_address} has had no "
                                             rf"worker for 1 s \(3 runs waiting; the finished ones are kept in "
                                             rf".*runs.csv\); start workers with `dask worker "):
            run_tasks(counted_run, tasks(5, log), path, FIELDS, client, progress=False, worker_timeout=1.0)
    finally:
        client.close()
        cluster.close()
    assert time.monotonic() - t0 < 10
    assert sorted(r["key"] for r in rows(path)) == ["r0", "r1"]  # kept


SCHEDULER = """
import logging, sys, time
sys.path.insert(0, {tests!r})
from dask.distributed import LocalCluster
c = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", dashboard_address=None,
                 silence_logs=logging.CRITICAL)
print(c.scheduler_address, flush=True)
time.sleep(300)
"""


def test_a_killed_scheduler_is_named_and_the_finished_runs_are_kept(tmp_path):
    path, log = tmp_path / "runs.csv", tmp_path / "exec.log"
    p = subprocess.Popen([sys.executable, "-c", SCHEDULER.format(tests=str(Path(__file__).parent))],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    try:
        address = p.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        client = Client(address, timeout=10)

        def kill_after_three_rows():
            t0 = time.monotonic()
            while time.monotonic() - t0 < 60 and (not path.exists() or len(path.read_text().splitlines()) < 4):
                time.sleep(0.02)
            os.killpg(p.pid, signal.SIGKILL)
        killer = threading.Thread(target=kill_after_three_rows)
        killer.start()
        t0 = time.monotonic()
        with pytest.raises(StudyError, match=rf"lost the Dask scheduler at {address}; the runs finished so far "
                                             rf"are kept in .*runs.csv: run the same command again to resume"):
            run_tasks(counted_run, tasks(30, log, sleep=0.1), path, FIELDS, client, progress=False)
        killer.join()
        assert time.monotonic() - t0 < 30
        client.close()
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    kept = [r["key"] for r in rows(path)]
    assert 3 <= len(kept) < 30 and len(kept) == len(set(kept))
    assert all(r["status"] == "ok" for r in rows(path))
