"""Study runner: many independent runs on Dask distributed, persisted as they finish, resumable.

- Runs go to a Dask cluster: a LocalCluster on this machine by default, or an existing scheduler.
- Each finished run is appended as one line to `<out>/runs.csv` (written, flushed and fsync'ed by the
  client as results arrive). A rerun with the same `out` reads the file, skips finished runs and runs
  the rest; a line cut short by a kill is discarded (and its run redone), so nothing written is lost
  and nothing is duplicated.
- Every run is seeded from its own key, never from worker order: results do not depend on the number
  of workers.
"""
from __future__ import annotations

import csv
import io
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import InputError, ParallelDynError


class StudyError(ParallelDynError, RuntimeError):
    """The study could not run (cluster unreachable, inconsistent result file, ...)."""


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


def _parse(path, raw: bytes, fields) -> dict:
    reader = csv.DictReader(io.StringIO(raw.decode()))
    rows = list(reader)
    if reader.fieldnames and set(reader.fieldnames) != set(fields):
        raise StudyError(f"{path}: columns {sorted(reader.fieldnames)} differ from this study's {sorted(fields)}; "
                         f"use another --out")
    return {r["key"]: r for r in rows}


def _read_done(path: Path, fields) -> dict:
    """{key: row} of complete rows; a trailing partial line (killed mid-write) is cut off the file."""
    if not path.exists():
        return {}
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):  # the last write was interrupted
        cut = raw.rfind(b"\n") + 1
        with open(path, "r+b") as f:
            f.truncate(cut)
        raw = raw[:cut]
    return _parse(path, raw, fields)


class ResultFile:
    """Append-only CSV of finished runs (one line per run, durable before the next is written)."""

    def __init__(self, path: Path, fields):
        self.path, self.fields = Path(path), list(fields)
        self.done = _read_done(self.path, self.fields)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._f = open(self.path, "a", newline="")
        self._w = csv.DictWriter(self._f, fieldnames=self.fields, extrasaction="ignore")
        if new:
            self._w.writeheader()
            self._sync()

    def _sync(self):
        self._f.flush()
        os.fsync(self._f.fileno())

    def append(self, row: dict):
        if row["key"] in self.done:  # a duplicate (e.g. a retried task): keep the first
            return
        self._w.writerow({k: _cell(row.get(k)) for k in self.fields})
        self._sync()
        self.done[row["key"]] = row

    def close(self):
        self._f.close()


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


def connect(workers: int | None = None, scheduler: str | None = None, timeout: float = 10.0):
    """A dask.distributed Client: to `scheduler` if given, else to a new LocalCluster of `workers`
    single-threaded processes (default: the number of cores)."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError) as e:
            raise StudyError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout:g} s: {e}") from None
    if workers is not None and int(workers) < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    n = int(workers or os.cpu_count() or 1)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=40)
    return Client(cluster)


def run_tasks(fn: Callable, tasks: list[Task], out_csv: Path, fields, client, progress: bool = True) -> dict:
    """Run the tasks not yet in `out_csv` on `client`; append each result as it completes.
    Returns {key: row} of all finished runs (old and new)."""
    from dask.distributed import as_completed
    results = ResultFile(out_csv, fields)
    todo = [t for t in tasks if t.key not in results.done]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc="runs", unit="run", dynamic_ncols=True)
    try:
        if todo:
            futures = client.map(_call, [fn] * len(todo), todo, key=[f"run-{t.key}" for t in todo], pure=False)
            for fut in as_completed(futures):
                results.append(fut.result())
                if bar is not None:
                    bar.update(1)
                fut.release()
    finally:
        results.close()
        if bar is not None:
            bar.close()
    return results.done


def write_json(path: Path, obj):
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1))
    tmp.replace(path)
