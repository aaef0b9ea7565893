"""Study runner: many independent runs on Dask distributed, persisted as they finish, resumable.

- Runs go to a Dask cluster: a LocalCluster on this machine by default, or an existing scheduler.
- Each finished run is appended as one line to `<out>/runs.csv` (written, flushed and fsync'ed by the
  client as results arrive). A rerun with the same `out` reads the file, skips finished runs and runs
  the rest; a line cut short by a kill is discarded (and its run redone), so nothing written is lost
  and nothing is duplicated.
- Every run is seeded from its own key, never from worker order: results do not depend on the number
  of workers.
- A failed run (its row has status 'failed' and the reason) is retried on resume; every failed attempt
  is also appended to `<out>/<name>.failures.csv`, so a reason is kept when the retry succeeds (its ok
  row then replaces the failed one: a key is in the results file once).
- One study at a time per results file: `claim` takes an exclusive lock (`fcntl.flock` on
  `<results file>.lock`, which names the holder's PID and host); a second study on the same folder is
  refused with a message naming the holder, so no run is ever computed or written twice.
- Cluster faults end in one line, never a Dask traceback or a silent wait, and keep every row written
  so far (the next run of the same command resumes): a run whose worker process died (`KilledWorker`:
  a crash, out of memory) is a failed row, retried on resume; a lost scheduler, or a scheduler without
  a worker for `worker_timeout` seconds, raises `StudyError` naming the scheduler's address.
"""
from __future__ import annotations

import contextlib
import csv
import fcntl
import io
import json
import logging
import math
import os
import socket
import sys
import time
from concurrent.futures import CancelledError
from dataclasses import dataclass
from pathlib import Path
from typing import Callable


from .. import native, progress as bars
from ..errors import InputError, ParallelDynError


class StudyError(ParallelDynError, RuntimeError):
    """The study could not run (cluster unreachable, inconsistent result file, ...)."""


# Runs in one study at most: each is a Task and a Dask future held by the client (about 2 kB with its
# graph) and a row of the results file; 10^5 runs of about a second are a day on a 2-core machine
# already, and `--runs 10000000` (2 * 10^8 tasks of the extended-CTC study) ended in a MemoryError.
MAX_STUDY_RUNS = 100_000
WORKER_TIMEOUT = 60.0  # [s] how long a study waits for a scheduler that has no worker before giving up
POLL = 0.5  # [s] how often the client looks at the cluster while no run finishes
ARRIVAL_POLL = 0.02  # [s] how often it looks for finished runs (the workers never wait for it)


@dataclass(frozen=True)
class Task:
    key: str  # unique, stable identifier of the run
    args: dict  # keyword arguments of the run function


def read_rows(path: Path, fields) -> dict:
    """{key: row} of the complete rows of a results CSV, read only (a partial last line is ignored)."""
    path = Path(path)
    if not path.exists():
        return {}
    raw = path.read_bytes()
    return _parse(path, raw[:raw.rfind(b"\n") + 1], fields)


def check_run_count(n: int, what: str = "the study"):
    """InputError when `n` runs exceed MAX_STUDY_RUNS (checked before the tasks are built)."""
    if n > MAX_STUDY_RUNS:
        raise InputError(f"{what} has {n:.3g} runs; the limit is {MAX_STUDY_RUNS:.0e} (studies.runner.MAX_STUDY_RUNS)")


def _parse(path, raw: bytes, fields, dropped: list | None = None) -> dict:
    """{key: row} of the rows of a results file. A row with too few or too many cells (cut by hand or by a
    crash inside the file) is no result: it is left out (its run is done again); of rows sharing a key
    the first 'ok' one is kept, else the latest failure. The rows left out are appended to `dropped`."""
    reader = csv.DictReader(io.StringIO(raw.decode(errors="replace")))
    rows = list(reader)
    if reader.fieldnames and set(reader.fieldnames) != set(fields):
        raise StudyError(f"{path}: columns {sorted(reader.fieldnames)} differ from this study's {sorted(fields)}; "
                         f"use another --out")
    out = {}
    for r in rows:
        broken = None in r or any(v is None for v in r.values()) or not r.get("key")
        old = out.get(r.get("key"))
        if broken or (old is not None and old.get("status") == "ok"):
            if dropped is not None:
                dropped.append(r)
            continue
        if old is not None and dropped is not None:
            dropped.append(old)
        out[r["key"]] = r
    return out


def _read_done(path: Path, fields) -> dict:
    """{key: row} of complete rows; a trailing partial line (killed mid-write) is cut off the file, and
    malformed or duplicate rows (`_parse`) are removed from it, with a note on stderr."""
    if not path.exists():
        return {}
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):  # the last write was interrupted
        cut = raw.rfind(b"\n") + 1
        with open(path, "r+b") as f:
            f.truncate(cut)
        raw = raw[:cut]
    dropped = []
    rows = _parse(path, raw, fields, dropped)
    if dropped:
        print(f"{path}: {len(dropped)} malformed or duplicate row(s) removed (their runs are done again if "
              f"needed): {', '.join(repr(r.get('key')) for r in dropped[:5])}{' ...' if len(dropped) > 5 else ''}",
              file=sys.stderr)
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(fields), extrasaction="ignore")
            w.writeheader()
            for r in rows.values():
                w.writerow(r)
            f.flush()
            os.fsync(f.fileno())
        tmp.replace(path)
    return rows


class ResultFile:
    """Append-only CSV of finished runs (one line per run, durable before the next is written). A failed
    run's row is replaced by its successful retry (the file rewritten atomically, under the study's
    claim); every failed attempt is also kept in `failures_path`."""

    def __init__(self, path: Path, fields):
        self.path, self.fields = Path(path), list(fields)
        self.failures_path = failures_path(self.path)
        self.done = _read_done(self.path, self.fields)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._open()
        if new:
            self._w.writeheader()
            self._sync(self._f)

    def _open(self):
        self._f = open(self.path, "a", newline="")
        self._w = csv.DictWriter(self._f, fieldnames=self.fields, extrasaction="ignore")

    @staticmethod
    def _sync(f):
        f.flush()
        os.fsync(f.fileno())

    def failed(self) -> set:
        """Keys whose recorded row is a failure (to retry)."""
        return {k for k, r in self.done.items() if r.get("status") == "failed"}

    def append(self, row: dict):
        old = self.done.get(row["key"])
        if row.get("status") == "failed":
            self._record_failure(row)
            if old is not None:  # failed again: its first row stays, the new reason is in the failures file
                self.done[row["key"]] = row
                return
        elif old is not None:
            if old.get("status") != "failed":  # a duplicate (e.g. a retried task): keep the first
                return
            self._drop(row["key"])  # a successful retry replaces the failed row
        self._w.writerow({k: _cell(row.get(k)) for k in self.fields})
        self._sync(self._f)
        self.done[row["key"]] = row

    def _record_failure(self, row):
        new = not self.failures_path.exists()
        with open(self.failures_path, "a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.fields, extrasaction="ignore")
            if new:
                w.writeheader()
            w.writerow({k: _cell(row.get(k)) for k in self.fields})
            self._sync(f)

    def _drop(self, key):
        """Rewrite the file without `key`'s row (tmp file, fsync, rename: a kill leaves one or the other)."""
        self._f.close()
        lines = self.path.read_bytes().decode().splitlines(keepends=True)
        keep = [ln for k, ln in enumerate(lines) if k == 0 or next(csv.reader([ln]), [""])[0] != key]
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            f.write("".join(keep))
            self._sync(f)
        tmp.replace(self.path)
        self._open()

    def close(self):
        self._f.close()


def failures_path(path: Path) -> Path:
    """The side file of every failed attempt of a results file: runs.csv -> runs.failures.csv."""
    path = Path(path)
    return path.with_name(path.stem + ".failures" + path.suffix)


# --- one study per folder ---------------------------------------------------------------------------
_HELD: dict = {}  # lock path -> (open file, depth) held by this process (a claim is re-entrant)


@contextlib.contextmanager
def claim(path: Path):
    """Exclusive claim on a results file for this process: `<path>.lock`, flock'ed, holding the PID and
    host. Raises StudyError naming the holder when another process has it. Re-entrant in a process."""
    lock = Path(str(path) + ".lock").resolve()
    if lock in _HELD:
        f, depth = _HELD[lock]
        _HELD[lock] = (f, depth + 1)
        try:
            yield lock
        finally:
            _HELD[lock] = (f, _HELD[lock][1] - 1)
        return
    lock.parent.mkdir(parents=True, exist_ok=True)
    f = open(lock, "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read().strip() or "another process"
        f.close()
        raise StudyError(f"{path} is in use by another study ({holder}); wait for it to end or use another "
                         f"--out (remove {lock.name} only if that process is gone)") from None
    f.seek(0)
    f.truncate()
    f.write(f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
    f.flush()
    _HELD[lock] = (f, 1)
    try:
        yield lock
    finally:
        # the file stays (unlinking a flock'ed file races with a process about to lock it); only the
        # lock is released
        _HELD.pop(lock, None)
        fcntl.flock(f, fcntl.LOCK_UN)
        f.close()


def _cell(v):
    if isinstance(v, float):
        return repr(v)
    return "" if v is None else v


def _call(fn, task: Task) -> dict:
    """Run one task on a worker; never raises: failures become rows with status 'failed'."""
    t0 = time.perf_counter()
    try:
        out = dict(fn(**task.args))
    except Exception as e:  # a bug or an unexpected error in one run must not kill the study
        out = {"status": "failed", "reason": f"{type(e).__name__}: {e}"}
    out.setdefault("status", "ok")
    out.setdefault("reason", "")
    out["wall_s"] = time.perf_counter() - t0
    return {**out, **task.args, "key": task.key}  # the task's own arguments win over echoed ones


def connect(workers: int | None = None, scheduler: str | None = None, timeout: float = 10.0, native_also=()):
    """A dask.distributed Client: to `scheduler` if given, else to a new LocalCluster of `workers`
    single-threaded processes (default: the number of cores), the compiled modules built first (with the
    on-demand ones the study needs, `native_also`: native.Extension objects)."""
    from dask.distributed import Client, LocalCluster  # dask: about 1 s to import, only a study needs it
    if scheduler:
        try:
            return Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError, TypeError) as e:  # ValueError, TypeError: a malformed address
            raise StudyError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout:g} s: {e}") from None
    if workers is not None and int(workers) < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    n = int(workers or os.cpu_count() or 1)
    # The compiled modules loaded here first, so one that is unavailable is reported once, before the study
    # starts (the case packages imported so far registered theirs: the study's own case among them).
    native.load_all(verbose=True, also=native_also)
    # Dask's own logs only when critical: a run's failure is recorded in its row (and runs.failures.csv),
    # and on Ctrl-C the workers' heartbeats to the stopped scheduler would each print a traceback.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=logging.CRITICAL)
    client = Client(cluster)
    client.run(_load_native, [e.module for e in native_also])  # each worker imports them before its first run
    return client


def _load_native(also=()):
    native.load()
    for e in native.extensions():
        if e.module in also:
            e.load()


def run_tasks(fn: Callable, tasks: list[Task], out_csv: Path, fields, client, progress: bool = True,
              worker_timeout: float = WORKER_TIMEOUT) -> dict:
    """Run the tasks not yet in `out_csv` (and retry the failed ones) on `client`; append each result as
    it completes, under an exclusive claim on `out_csv` (`claim`). Returns {key: row} of all recorded
    runs (old and new; a failed run's row is its latest attempt). A run whose worker died is a failed
    row; StudyError (rows so far kept) when the scheduler is lost or has had no worker for
    `worker_timeout` [s]."""
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):  # Dask would take two futures of one key for a lost scheduler
        dup = next(k for k in keys if keys.count(k) > 1)
        raise InputError(f"run {dup!r} is asked for twice; every run of a study needs its own key")
    with claim(out_csv):
        results = ResultFile(out_csv, fields)
        retry = results.failed()
        todo = [t for t in tasks if t.key not in results.done or t.key in retry]
        n_retry = sum(t.key in retry for t in todo)
        if n_retry and progress:
            print(f"retrying {n_retry} failed run(s); earlier reasons in {results.failures_path}", file=sys.stderr)
        bar = None
        if progress:
            bar = bars.bar(len(tasks), "runs", "run", initial=len(tasks) - len(todo))
        try:
            if todo:
                with _quiet_client_logs():
                    _collect(fn, todo, results, client, bar, worker_timeout, out_csv)
        finally:
            results.close()
            if bar is not None:
                bar.close()
        return results.done


def scheduler_address(client) -> str:
    """The address of the scheduler `client` talks to (for messages)."""
    return str(getattr(getattr(client, "scheduler", None), "address", None) or "?")


def _collect(fn, todo, results, client, bar, worker_timeout, out_csv):
    """Submit `todo` and append each result as it arrives (the loop of `run_tasks`)."""
    from dask.distributed import KilledWorker, as_completed  # (dask: only a study)
    address = scheduler_address(client)
    lost = (f"lost the Dask scheduler at {address}; the runs finished so far are kept in {out_csv}: run the "
            f"same command again to resume")
    try:
        futures = client.map(_call, [fn] * len(todo), todo, key=[f"run-{t.key}" for t in todo], pure=False)
    except (OSError, CancelledError) as e:  # (the scheduler went away before the runs were submitted)
        raise StudyError(f"{lost} ({type(e).__name__})") from None
    task_of = {f.key: t for f, t in zip(futures, todo)}
    # as_completed hands over each future as it ends, at a constant cost (wait() on the pending set
    # costs its size per call: with 7000 runs the client took 40 % of a core from the workers)
    arrivals, idle_since, quiet_since = as_completed(futures), None, time.monotonic()
    waiting = set(task_of)  # the keys not handed over yet
    while not arrivals.is_empty():
        done = arrivals.next_batch(block=False)
        for fut in done:
            task = task_of[fut.key]
            if fut.status == "cancelled":  # as every future is when the client loses its scheduler
                raise StudyError(lost)
            if fut.status not in ("finished", "error"):  # "lost": finished on a worker that died since
                arrivals.add(fut)  # (recomputed, or KilledWorker): it arrives again when it settles
                continue
            try:
                row = fut.result() if fut.status == "finished" else _lost_run(fut.exception(), task)
            except KilledWorker as e:  # finished, but the worker holding the result died: recomputed, died again
                row = _lost_run(e, task)
            except (CancelledError, OSError):  # cancelled, or not fetchable: the scheduler is gone
                raise StudyError(lost) from None
            results.append(row)
            waiting.discard(fut.key)
            if bar is not None:
                bar.update(1)
            fut.release()
        if done:
            idle_since, quiet_since = None, time.monotonic()
            continue
        time.sleep(ARRIVAL_POLL)
        if time.monotonic() - quiet_since < POLL:
            continue
        quiet_since = time.monotonic()
        if client.status not in ("running", "newly-created"):
            raise StudyError(lost)
        try:
            n_workers = len(client.nthreads())
        except (OSError, CancelledError, TimeoutError):
            raise StudyError(lost) from None
        if n_workers:
            idle_since = None
        elif idle_since is None:
            idle_since = time.monotonic()
        elif time.monotonic() - idle_since > worker_timeout:
            with contextlib.suppress(Exception):
                client.cancel([f for f in futures if f.key in waiting])
            raise StudyError(f"the Dask scheduler at {address} has had no worker for {worker_timeout:g} s "
                             f"({len(waiting)} runs waiting; the finished ones are kept in {out_csv}); start "
                             f"workers with `dask worker {address}`, then run the same command again")


def _lost_run(e: BaseException, task: Task) -> dict:
    """The failed row of a run whose future ended in error `e` outside `_call` (its worker died, or the
    worker could not unpickle the run function)."""
    from dask.distributed import KilledWorker  # (dask: only a study)
    if isinstance(e, KilledWorker):
        worker = getattr(e.last_worker, "address", e.last_worker)
        reason = (f"KilledWorker: the worker process died while running it (crash or out of memory?), "
                  f"{e.allowed_failures + 1} attempt(s), last on {worker}")
    else:
        reason = f"{type(e).__name__}: {(str(e).splitlines() or [''])[0]}"
    return {"status": "failed", "reason": reason, "wall_s": float("nan"), **task.args, "key": task.key}


@contextlib.contextmanager
def _quiet_client_logs():
    """Dask's client logs a traceback-like ERROR when it loses the scheduler; the StudyError says it in
    one line instead."""
    log = logging.getLogger("distributed.client")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        log.setLevel(level)


def json_safe(obj):
    """`obj` with every non-finite float (NaN: no data; inf) replaced by None, for strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    return obj


def write_json(path: Path, obj):
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(json_safe(obj), indent=1, allow_nan=False))  # strict JSON: null, never NaN
    tmp.replace(path)
