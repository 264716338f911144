"""A real Dask cluster on localhost for tests and benchmarks: ``dask scheduler`` and N
``dask worker`` processes (the venv's dask CLI, one thread each, random free ports), stopped
when the context ends -- also when what runs inside fails.  Used by
tests/python/test_sweep_dask.py and bench/sweep_throughput.py."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parents[1]
DASK = ROOT / ".venv" / "bin" / "dask"


def _stop(procs: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM each process group started here (a worker's nanny and its worker process),
    workers first, then SIGKILL what is left after 20 s."""
    for p in reversed(procs):
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in reversed(procs):
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=20)


@contextlib.contextmanager
def local_processes(workers: int, directory: Path) -> Iterator[tuple[str, list[str]]]:
    """Start a scheduler and ``workers`` workers (logs in ``directory``); yield the
    scheduler's address and the workers' addresses once every worker has joined."""
    directory.mkdir(parents=True, exist_ok=True)
    sched_file = directory / "scheduler.json"
    sched_file.unlink(missing_ok=True)
    procs: list[subprocess.Popen[bytes]] = []
    logs: list[IO[bytes]] = []

    def start(name: str, *args: str) -> None:
        log = (directory / f"{name}.log").open("wb")
        logs.append(log)
        procs.append(
            subprocess.Popen(
                [str(DASK), *args],
                stdout=log,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
                cwd=directory,
            )
        )

    try:
        start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", "0",
              "--no-dashboard", "--scheduler-file", str(sched_file))  # fmt: skip
        deadline = time.monotonic() + 60
        while True:
            text = sched_file.read_text() if sched_file.exists() else ""
            if text.strip():
                try:
                    address = str(json.loads(text)["address"])
                    break
                except ValueError:
                    pass  # being written
            if procs[0].poll() is not None:
                raise RuntimeError((directory / "scheduler.log").read_text())
            if time.monotonic() > deadline:
                raise RuntimeError("the scheduler did not start within 60 s")
            time.sleep(0.1)
        for n in range(1, workers + 1):
            start(f"worker{n}", "worker", address, "--nthreads", "1", "--nworkers", "1",
                  "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{n}",
                  "--local-directory", str(directory / f"w{n}"))  # fmt: skip
        from distributed import Client

        client = Client(address, timeout="30s")
        try:
            client.wait_for_workers(workers, timeout=90)
            joined = sorted(client.scheduler_info()["workers"])
        finally:
            client.close()
        yield address, joined
    finally:
        _stop(procs)
        for log in logs:
            log.close()
