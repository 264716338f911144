"""The same firmware on both targets (``make firmware-m0``): a test, not a measurement.

Run as ``python -m tests.m0.check_targets build/bench/bench_m0.elf build/bench/bench_firmware``
from the repository root.  Every piece of the closed-loop driver ``bench/bench_firmware.c``
runs for two gait cycles (one warm-up, one whole cycle) on the emulated Cortex-M0
(tests/m0/emulator.py, the ``-Os`` Cortex-M0 build) and on the host (the ``-O2`` x86 build,
``bench_firmware PIECE WARM 0``); both must report the same steps, events, faults and
digest of every step's outputs (bit-identical behaviour on both targets).  Exit status 1
naming each piece that differs, or the emulation or run that failed.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path
from typing import Any

from tests.m0 import emulator
from tests.m0.emulator import EmulatorError


def host_summary(host: Path, piece: str, warm: int) -> dict[str, int]:
    """The same run on the host build (``bench_firmware PIECE WARM 0``): its summary line."""
    out = subprocess.run(
        [str(host), piece, str(warm), "0"], capture_output=True, text=True, check=False
    )
    for line in out.stdout.splitlines():
        if line.startswith("summary "):
            fields = dict(kv.split("=") for kv in line.split()[1:])
            return {k: int(fields[k], 0) for k in emulator.SUMMARY}
    raise EmulatorError(
        f"{host} {piece}: no summary line (exit {out.returncode}): {out.stderr}"
    )


def check(rows: list[dict[str, Any]], host: Path, warm: int) -> int:
    """Compare each piece's run on the emulated Cortex-M0 (``rows``: piece and summary)
    with the host build's."""
    bad = 0
    for r in rows:
        m0, x86 = r["summary"], host_summary(host, r["piece"], warm)
        same = m0 == x86
        bad += not same
        print(
            f"firmware-m0: {r['piece']:13s} {'same' if same else 'DIFFERENT'}: "
            f"Cortex-M0 {fmt(m0)}; host {fmt(x86)}"
        )
    if bad:
        print(
            f"firmware-m0: {bad} piece(s) behave differently on the Cortex-M0",
            file=sys.stderr,
        )
        return 1
    print(
        f"firmware-m0: all {len(rows)} pieces give the same outputs, step by step, "
        "on both targets"
    )
    return 0


def fmt(s: dict[str, int]) -> str:
    return (
        f"{s['steps']} steps, {s['events']} events, faults 0x{s['faults']:x}, "
        f"digest 0x{s['digest']:08x}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(
        prog="python -m tests.m0.check_targets",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("elf", type=Path, help="build/bench/bench_m0.elf")
    ap.add_argument("host", type=Path, help="build/bench/bench_firmware")
    ap.add_argument(
        "--piece", action="append", choices=emulator.PIECES, help="default: all"
    )
    ap.add_argument(
        "--warm", type=int, default=1, help="gait cycles before the compared one"
    )
    args = ap.parse_args()
    try:
        image = emulator.load(args.elf)
        rows = [
            {
                "piece": p,
                "summary": emulator.run_driver(image, p, args.warm, count=False)[1],
            }
            for p in args.piece or emulator.PIECES
        ]
        return check(rows, args.host, args.warm)
    except (EmulatorError, OSError, KeyError) as exc:
        print(f"firmware-m0: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
