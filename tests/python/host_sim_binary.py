"""The host_sim program the Python tests run: built through the Makefile once per session."""

from __future__ import annotations

import fcntl
import json
import signal
import subprocess
import time
from functools import cache
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"
LOCOMATA = ROOT / ".venv" / "bin" / "locomata"


@cache
def built() -> Path:
    """Build the simulator through the Makefile once per session (a no-op when up to date)."""
    subprocess.run(["make", "-s", "--no-print-directory", "sim"], cwd=ROOT, check=True)
    return HOST_SIM


def locked_make(target: str) -> None:
    """`make TARGET`, one at a time: pytest-xdist's workers may get here together (when the
    suite's make has built it already, a no-op)."""
    (ROOT / "build").mkdir(exist_ok=True)
    with (ROOT / "build" / ".test-make.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        subprocess.run(
            ["make", "-s", "--no-print-directory", target], cwd=ROOT, check=True
        )


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    """host_sim --no-progress `args`, its status and outputs, whatever they are."""
    return subprocess.run(
        [str(built()), "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )


def logged_run(log: Path, *args: str) -> tuple[Path, dict[str, Any]]:
    """Run host_sim with `args`, its candump log written to `log`; the log and the --json
    summary (the run must succeed)."""
    done = subprocess.run(
        [str(built()), "--no-progress", *args, "--log", str(log), "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    summary: dict[str, Any] = json.loads(done.stdout)
    return log, summary


def summary(*args: str, timeout: float = 300) -> dict[str, Any]:
    """Run host_sim with `args` and --json; its summary (the run must succeed)."""
    done = subprocess.run(
        [str(built()), "--no-progress", *args, "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=timeout,
    )
    assert done.returncode == 0, done.stderr
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def analyze(log: Path) -> dict[str, Any]:
    """`locomata analyze --json` of a log (it must succeed)."""
    done = subprocess.run(
        [str(LOCOMATA), "analyze", "--json", str(log)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    result: dict[str, Any] = json.loads(done.stdout)
    return result


#: the top of the STM32F042's 6 KB of RAM: the initial stack pointer of the assembled images
RAM_TOP = 0x20001800


def assemble_image(
    tmp: Path, body: str, vectors: dict[int, str] | None = None, sp: int = RAM_TOP
) -> Path:
    """Assemble ``body`` (Thumb, labels ``reset`` and the handlers named in ``vectors``:
    exception number -> label; the others 0) after a vector table at 0x08000000 with the initial
    SP `sp` (default RAM_TOP); .bss at 0x20000000."""
    table = [f".word {sp:#x}", ".word reset"]
    for n in range(2, 48):
        table.append(f".word {(vectors or {}).get(n, '0')}")
    src = "\n".join(
        [
            ".syntax unified",
            ".cpu cortex-m0",
            ".thumb",
            ".global reset",
            ".text",
            *table,
            body,
            ".ltorg",
            "",
        ]
    )
    s = tmp / "img.s"
    s.write_text(src)
    obj, elf = tmp / "img.o", tmp / "img.elf"
    subprocess.run(["arm-none-eabi-as", "-o", str(obj), str(s)], check=True)
    subprocess.run(
        ["arm-none-eabi-ld", "-e", "reset", "-Ttext=0x08000000", "-Tbss=0x20000000",
         "-o", str(elf), str(obj)],
        check=True,
    )  # fmt: skip
    return elf


def signalled_run(
    out: Path, size: int, sig: signal.Signals, *args: str
) -> tuple[int, str, str]:
    """Run host_sim with `args` (which write the file `out`), send it `sig` once its temporary
    file (OUT.tmp.XXXXXX beside OUT) has grown past `size` bytes (well into the run), and
    return its exit status, stdout and stderr."""
    p = subprocess.Popen(
        [str(built()), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        tmp = [q for q in out.parent.iterdir() if q.name.startswith(out.name + ".tmp.")]
        if tmp and tmp[0].stat().st_size > size:
            break
        time.sleep(0.02)
    p.send_signal(sig)
    stdout, stderr = p.communicate(timeout=60)
    return p.returncode, stdout, stderr
