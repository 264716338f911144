"""The task a Dask worker runs: one host_sim run as a subprocess, in a temporary directory
holding the run's files.  Standard library only: the sweep sends this module to the workers
by value (``cloudpickle.register_pickle_by_value``), so a remote worker needs Python, Dask
and host_sim at the study's path, not locomata.

Outcome of a run (``status``):

* ``ok``      exit 0 and a JSON summary;
* ``failed``  exit 2 (a usage error: a gait the controller refuses, a bad option value) or
              3 (a firmware assertion): a result of the arguments, the same wherever it runs;
              the message is host_sim's ``{"error": ...}``;
* ``error``   the run could not be made or did not finish: host_sim missing, a timeout, exit
              1 (a runtime error), a signal, output that is not a summary.  A resumed sweep
              runs these again.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

#: host_sim's exit statuses that are results of the arguments (docs/simulator.md).
FAILED_STATUSES = (2, 3)


def _worker() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def _message(stdout: str, stderr: str) -> str:
    try:
        doc = json.loads(stdout)
        if isinstance(doc, dict) and isinstance(doc.get("error"), str):
            return str(doc["error"])
    except ValueError:
        pass
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    return lines[-1] if lines else "(no message)"


def run_host_sim(
    host_sim: str, argv: list[str], files: dict[str, str], timeout_s: float
) -> dict[str, Any]:
    """Run ``host_sim argv`` with ``files`` written in its working directory; the outcome:
    ``status``, ``exit_status``, ``error``, ``summary`` (the --json object, or None),
    ``worker`` (the Dask worker's address) and ``elapsed_s`` (wall time of the run)."""
    start = time.monotonic()
    out: dict[str, Any] = {
        "status": "error",
        "exit_status": None,
        "error": None,
        "summary": None,
        "worker": _worker(),
    }
    with tempfile.TemporaryDirectory(prefix="locomata-sweep-") as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text)
        try:
            done = subprocess.run(
                [host_sim, *argv],
                cwd=tmp,
                stdin=subprocess.DEVNULL,
                capture_output=True,
                text=True,
                timeout=timeout_s,
                check=False,
            )
        except FileNotFoundError:
            out["error"] = f"host_sim not found at {host_sim} on {out['worker']}"
        except PermissionError:
            out["error"] = f"host_sim at {host_sim} is not executable on {out['worker']}"
        except OSError as exc:
            out["error"] = f"cannot run {host_sim} on {out['worker']}: {exc.strerror}"
        except subprocess.TimeoutExpired:
            out["error"] = f"timed out after {timeout_s:g} s"
        else:
            code = done.returncode
            out["exit_status"] = code
            if code == 0:
                try:
                    summary = json.loads(done.stdout)
                    if not isinstance(summary, dict):
                        raise ValueError
                except ValueError:
                    out["error"] = "exit 0 but the output is not a JSON summary"
                else:
                    out["status"] = "ok"
                    out["summary"] = summary
            else:
                out["status"] = "failed" if code in FAILED_STATUSES else "error"
                msg = _message(done.stdout, done.stderr)
                out["error"] = msg if code > 0 else f"killed by signal {-code}"
    out["elapsed_s"] = time.monotonic() - start
    return out
