"""Run Unity test binaries built for the Cortex-M0 on the emulated core (``make unit-m0``).

Run as ``python -m tests.m0.run_unity build/m0/test_*.elf`` from the repository root.
Each ``build/m0/test_*.elf`` is a test file of tests/unit/ with the firmware, the test
support, Unity and newlib-nano, compiled for ``-mcpu=cortex-m0 -mthumb`` and linked with
``tests/m0/m0_emu.ld``.  It runs in unicorn (the machine of ``tests/m0/emulator.py``: flash at
0, RAM at 0x20000000) from ``m0_start`` (tests/m0/m0_runtime.c), which calls the test's
``main``; Unity's characters arrive as writes to one memory-mapped word and ``main``'s
status as a write to the next.  The output and the verdict are those of
``scripts/run-unity.sh``: a binary fails when its status is not 0, when Unity's summary line
is missing, or when it does not finish within ``--timeout`` seconds.  The binaries run in
``--jobs`` processes at once (default: one per CPU); the report keeps the order given.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from unicorn import arm_const

from tests.m0 import emulator

SUMMARY = re.compile(r"^(\d+) Tests (\d+) Failures (\d+) Ignored", re.MULTILINE)


def run(elf: Path, timeout_s: float) -> tuple[int | None, str]:
    """(exit status or None if it never finished, Unity's output) of one binary."""
    code, ram, syms = emulator.load(elf)
    out = bytearray()
    status: list[int] = []

    def on_mmio(uc: object, address: int, value: int) -> None:
        if address == emulator.MMIO[0]:
            out.append(value & 0xFF)
        elif address == emulator.MMIO[0] + 4:
            status.append(value)
            uc.emu_stop()  # type: ignore[attr-defined]

    top = emulator.RAM[0] + emulator.RAM[1] - 16
    regs = {arm_const.UC_ARM_REG_SP: top, arm_const.UC_ARM_REG_LR: emulator.RETURN | 1}
    emulator.emulate(
        code, syms["m0_start"], emulator.RETURN, set(), ram, regs, on_mmio, timeout_s
    )
    return (status[0] if status else None), out.decode("utf-8", errors="replace")


def attempt(elf: Path, timeout_s: float) -> tuple[int | None, str] | str:
    """run(), or the message of the error that stopped it (raised in a worker process)."""
    try:
        return run(elf, timeout_s)
    except (emulator.EmulatorError, OSError, KeyError) as exc:
        return str(exc)


def main() -> int:
    ap = argparse.ArgumentParser(
        prog="python -m tests.m0.run_unity",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("elf", type=Path, nargs="+", help="build/m0/test_*.elf")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per binary")
    ap.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="binaries run at once, each in its own process (default: the CPUs, %(default)s)",
    )
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error(f"--jobs: {args.jobs} is not a positive number of processes")
    tests = failures = ignored = bad = 0
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = [pool.submit(attempt, elf, args.timeout) for elf in args.elf]
        outcomes = [r.result() for r in results]
    for elf, outcome in zip(args.elf, outcomes, strict=True):
        name = elf.stem
        if isinstance(outcome, str):
            print(f"FAIL {name} (Cortex-M0): {outcome}")
            bad += 1
            continue
        status, text = outcome
        m = None
        for m in SUMMARY.finditer(text):
            pass
        if m is not None:
            tests += int(m.group(1))
            failures += int(m.group(2))
            ignored += int(m.group(3))
        if status != 0 or m is None:
            print(text)
            why = "did not finish" if status is None else f"exit {status}"
            print(f"FAIL {name} (Cortex-M0, {why})")
            bad += 1
        else:
            print(f"ok   {name} (Cortex-M0): {m.group(0)}")
    print(
        f"unity on the Cortex-M0: {tests} tests, {failures} failures, {ignored} ignored "
        f"in {len(args.elf)} binaries"
    )
    return 1 if bad or failures else 0


if __name__ == "__main__":
    sys.exit(main())
