"""Running a study's runs on Dask distributed.

Without a scheduler address: an in-process ``distributed.LocalCluster`` of N worker
processes (default: the machine's cores) of one thread each.  A task only waits for its
host_sim subprocess, so threads would do too; processes are used because they are what a
real cluster has (every task, its arguments and the task module are serialised exactly as for
remote workers, so a study that runs locally runs on a cluster) and one thread per worker
makes N the number of host_sim runs at once.  With ``tcp://HOST:PORT``: a
``distributed.Client`` of that scheduler (``dask scheduler`` / ``dask worker``); each worker
must have host_sim at the study's path.

Each finished run is appended to ``runs.jsonl`` at once; runs whose hash is already recorded
as ok or failed are skipped (resume).  Progress: a tqdm bar on stderr when it is a terminal.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import socket
import sys
import time
import types
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from locomata.sweep import SweepError
from locomata.sweep import results as res
from locomata.sweep.expand import Run
from locomata.sweep.spec import Study


@dataclass
class Outcome:
    """What a sweep did."""

    runs: int
    unique: int
    skipped: int
    ran: int = 0
    ok: int = 0
    failed: int = 0
    errors: int = 0
    wall_s: float = 0.0
    workers: int = 0
    scheduler: str | None = None
    interrupted: bool = False
    error_messages: list[str] = field(default_factory=list)


def _reachable(address: str) -> None:
    """A tcp:// address must accept a connection (distributed itself would retry a refused
    one until its timeout)."""
    m = re.fullmatch(r"tcp://\[?([^\]]+?)\]?:(\d+)", address.strip())
    if m is None:
        if "://" not in address:
            raise SweepError(f"--scheduler {address!r}: give an address such as tcp://HOST:8786")
        return  # another protocol (tls://, ucx://, ...): distributed's own connection
    try:
        with socket.create_connection((m.group(1), int(m.group(2))), timeout=10):
            pass
    except OSError as exc:
        raise SweepError(
            f"cannot connect to the scheduler {address}: {exc.strerror or exc}"
        ) from None


@contextlib.contextmanager
def client_for(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """A distributed.Client of ``scheduler``, or of a LocalCluster of ``workers`` processes."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        _reachable(scheduler)
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise SweepError(f"cannot connect to the scheduler {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _by_value(fn: Any) -> Any:
    """A copy of ``fn`` that plain pickle cannot find by its name: distributed then
    serialises the task with cloudpickle, which sends the code of a module registered by value
    (locomata.sweep.task and what it uses) instead of a reference the worker would have to
    import."""
    return types.FunctionType(fn.__code__, fn.__globals__, fn.__name__, fn.__defaults__)


def _end_line(path: Path) -> None:
    """End a last line cut short (a killed sweep) so that the next record starts a line."""
    if path.exists() and path.stat().st_size:
        with path.open("rb+") as f:
            f.seek(-1, os.SEEK_END)
            if f.read(1) != b"\n":
                f.write(b"\n")


def _progress(total: int, show: bool) -> Any:
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True)


def run_study(
    study: Study,
    runs: list[Run],
    out_dir: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = True,
    progress: bool = False,
) -> Outcome:
    """Run what is not done yet; records appended to ``out_dir/runs.jsonl``."""
    records_path = out_dir / res.RECORDS
    if not resume and records_path.exists():
        records_path.unlink()
    records = res.load_records(records_path)
    unique: dict[str, Run] = {}
    for r in runs:
        unique.setdefault(r.hash, r)
    todo = [
        r for h, r in unique.items() if records.get(h, {}).get("status") not in res.DONE_STATUSES
    ]
    outcome = Outcome(runs=len(runs), unique=len(unique), skipped=len(unique) - len(todo))
    if not todo:
        return outcome
    from distributed import as_completed

    host_sim = str(study.host_sim)
    bar = _progress(len(todo), progress)
    with client_for(scheduler, workers) as client:
        import cloudpickle

        from locomata.sweep import task

        cloudpickle.register_pickle_by_value(task)
        run_host_sim = _by_value(task.run_host_sim)
        outcome.scheduler = str(client.scheduler.address)
        outcome.workers = len(client.scheduler_info().get("workers", {}))
        token = uuid.uuid4().hex[:8]
        # the sweep's time: from the first task submitted to the last row (the cluster's
        # start and the connection are not counted)
        start = time.monotonic()
        # one map: the graph goes to the scheduler in one message, the task's code in it once
        submitted = client.map(
            run_host_sim,
            [host_sim] * len(todo),
            [list(r.argv) for r in todo],
            [r.files for r in todo],
            [study.timeout_s] * len(todo),
            key=[f"host_sim-{r.hash}-{token}" for r in todo],
            pure=False,
        )
        # a future is dropped once its row is written, so that neither the workers nor this
        # process keep the results of a long study
        futures = dict(zip(submitted, todo, strict=True))
        del submitted
        _end_line(records_path)
        with records_path.open("a") as f:
            try:
                for fut in as_completed(futures):
                    run = futures.pop(fut)
                    try:
                        got = fut.result()
                    except Exception as exc:  # the task itself raised (a worker died, ...)
                        got = {
                            "status": "error",
                            "exit_status": None,
                            "error": f"task failed: {type(exc).__name__}: {exc}",
                            "summary": None,
                        }
                    rec = res.make_record(run, got, study.name)
                    res.append(f, rec)
                    del fut, got
                    outcome.ran += 1
                    status = rec["status"]
                    if status == "ok":
                        outcome.ok += 1
                    elif status == "failed":
                        outcome.failed += 1
                    else:
                        outcome.errors += 1
                        if len(outcome.error_messages) < 5:
                            outcome.error_messages.append(f"run {run.index}: {rec['error']}")
                    if bar is not None:
                        bar.update(1)
            except KeyboardInterrupt:
                outcome.interrupted = True
                for fut in futures:
                    fut.cancel()
            finally:
                if bar is not None:
                    bar.close()
    outcome.wall_s = time.monotonic() - start
    return outcome
