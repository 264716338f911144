#!/usr/bin/env python3
"""Benchmark of ``locomata analyze`` on a 1,000,000-frame candump log (``make bench-analyze``).

The log is a Fig. 1 crawl (1.2 s cycles) with the frame mix of the real bus: LEG_FB of 4
legs on change and every 40 ms, ACT_CMD every 40 ms, CTRL_STATUS on change and every 100 ms,
HEARTBEAT of 5 nodes every 100 ms; data encoded with the DBC (cantools) and written with
python-can's candump writer.  It is generated once into build/bench/ and reused.

Measured, in one process, ``--repeat`` runs each, reporting the median (and the range) of
both the CPU time of this process (``time.process_time``) and the wall time:
  read    iterating the file with python-can's ``can.LogReader`` (no decoding at all)
  fast    the whole analysis (fast reader with the compiled scanner locomata._candump, DBC
          decoding of LEG_FB, reconstruction, theory)
  numpy   the same with the numpy scanner (the fallback when the C scanner is not built)
  slow    the whole analysis through python-can's LogReader + cantools (``--reader python-can``)
and the wall time of the ``locomata analyze`` command itself (interpreter start included),
and the peak memory of that command with each reader.
This is a measurement, not a test: nothing fails on a slow machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import can
import numpy as np
from locomata import dbc, pipeline, reconstruct, report
from locomata.readers import candump
from locomata.reconstruct import measure as measure_mod

from tests.fuzz import candump_numpy

ROOT = Path(__file__).resolve().parent.parent
CRAWL = ("0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000")
CRAWL_T = (0.2, 0.1, 0.2, 0.1, 0.2, 0.1, 0.2, 0.1)


def generate(path: Path, frames_wanted: int) -> int:
    """Write the crawl log; returns the number of frames written."""
    # Frames per second of simulated time: 4*25 LEG_FB + 2 changes*4 legs/1.2 s + 4*25
    # ACT_CMD + 10 CTRL_STATUS + 8/1.2 changes + 5*10 HEARTBEAT ~= 273.
    duration = (
        frames_wanted / 273.0 * 1.05
    )  # a little more, then cut to the exact count
    cycle = sum(CRAWL_T)
    n_cycles = int(duration / cycle) + 2
    starts = np.concatenate(([0.0], np.cumsum(CRAWL_T)))[:-1]
    frames: list[tuple[int, int, bytes]] = []  # (t_us, id, data)
    enc: dict[tuple[int, ...], bytes] = {}

    def leg_fb(leg: int, contact: int, level: int, seq: int) -> bytes:
        key = (leg, contact, level, seq)
        if key not in enc:
            _, data = dbc.encode_frame(
                f"LEG_FB_{leg}",
                {
                    "h1": int(level >= 1),
                    "h2": int(level >= 2),
                    "h3": int(level >= 3),
                    "knee_raised": 1 - contact,
                    "knee_lowered": contact,
                    "contact": contact,
                    "hip_state": 2 if contact else 1,
                    "knee_state": 0,
                    "holding": 0,
                    "hip_mrad": 0,
                    "knee_mrad": 0,
                    "seq": seq,
                },
            )
            enc[key] = data
        return enc[key]

    end_us = int(duration * 1e6)
    for leg in range(1, 5):
        lift = next(i for i in range(8) if CRAWL[i][leg - 1] == "1")
        ups = np.array([c * cycle + starts[lift] for c in range(n_cycles)])
        downs = ups + CRAWL_T[lift]
        change = np.round(np.sort(np.concatenate((ups, downs))) * 1e6).astype(np.int64)
        refresh = np.arange(0, end_us, 40_000, dtype=np.int64)
        t = np.unique(np.concatenate((change[change < end_us], refresh)))
        up_us = np.round(ups * 1e6).astype(np.int64)
        down_us = np.round(downs * 1e6).astype(np.int64)
        i = np.searchsorted(up_us, t, side="right") - 1
        raised = (i >= 0) & (t < down_us[np.maximum(i, 0)])
        for j, (tt, r) in enumerate(zip(t.tolist(), raised.tolist(), strict=True)):
            frames.append(
                (tt, 0x180 + leg, leg_fb(leg, 0 if r else 1, 0 if r else 2, j % 256))
            )
    for j, tt in enumerate(range(200, end_us, 40_000)):
        for leg in range(1, 5):
            frames.append((tt, 0x200 + leg, bytes([0x02, j % 256])))
    for j, tt in enumerate(range(300, end_us, 100_000)):
        frames.append((tt, 0x180, bytes([1, 0, 0, 0, 0, 0, 0, j % 256])))
        for node in range(5):
            frames.append((tt + 100, 0x700 + node, bytes([1, j % 256, 0, 0])))
    frames.sort()
    frames = frames[:frames_wanted]
    t0 = 1_700_000_000.0
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.log")
    with can.Logger(str(tmp)) as w:
        for tt, fid, data in frames:
            w.on_message_received(
                can.Message(
                    timestamp=t0 + tt / 1e6,
                    arbitration_id=fid,
                    is_extended_id=False,
                    data=data,
                    channel="vcan0",
                )
            )
    tmp.replace(path)
    return len(frames)


@dataclass
class Timing:
    """CPU and wall seconds of every run."""

    cpu: list[float]
    wall: list[float]

    @property
    def cpu_med(self) -> float:
        return statistics.median(self.cpu)

    @property
    def wall_med(self) -> float:
        return statistics.median(self.wall)

    def spread(self) -> str:
        return (
            f"cpu {min(self.cpu):.3f}-{max(self.cpu):.3f}, "
            f"wall {min(self.wall):.3f}-{max(self.wall):.3f}"
        )


def measure(fn: Callable[[], object], repeat: int) -> tuple[Timing, object]:
    """CPU time (this process) and wall time of ``repeat`` runs, and the last result.
    The per-gait theory cache is cleared before every run, so each run pays for it."""
    walls = []
    cpus = []
    out: object = None
    for _ in range(repeat):
        measure_mod.matrix_properties.cache_clear()
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    return Timing(cpus, walls), out


#: Runs the CLI, then reports the process's peak resident memory (VmHWM: the peak of this
#: program alone; ru_maxrss would include the benchmark process the child was forked from).
PEAK = """
import sys
from locomata import cli
try:
    status = cli.main(sys.argv[2:])
except SystemExit as exc:
    status = exc.code
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        open(sys.argv[1], "w").write(line.split()[1])
sys.exit(status)
"""


def cli(argv: list[str]) -> tuple[float, float]:
    """Wall seconds and peak resident memory (MB) of one ``locomata`` command."""
    with tempfile.NamedTemporaryFile("r") as peak:
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", PEAK, peak.name, *argv],
            check=True,
            stdout=subprocess.DEVNULL,
            env={**os.environ},
        )
        wall = time.perf_counter() - t
        return wall, int(peak.read()) / 1024


def analyze(path: Path, reader: str) -> dict[str, object]:
    return report.report_json(
        pipeline.analyze_file(str(path), reconstruct.Options(), reader=reader)
    )


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--out", type=Path, default=ROOT / "build" / "bench" / "crawl-1M.log"
    )
    args = ap.parse_args()
    if not args.out.exists():
        t = time.perf_counter()
        n = generate(args.out, args.frames)
        print(f"generated {args.out} ({n} frames) in {time.perf_counter() - t:.1f} s")
    size = args.out.stat().st_size

    def read() -> int:
        k = 0
        for _ in can.LogReader(str(args.out)):
            k += 1
        return k

    # Interleaved: each round reads with python-can and then analyzes with the fast path, so
    # a burst of load from other jobs on this shared machine hits both alike.
    reads = Timing([], [])
    fasts = Timing([], [])
    n = 0
    r_fast: object = None
    for _ in range(args.repeat):
        tr, n_ = measure(read, 1)
        tf, r_fast = measure(lambda: analyze(args.out, "fast"), 1)
        assert isinstance(n_, int)
        n = n_
        reads.cpu += tr.cpu
        reads.wall += tr.wall
        fasts.cpu += tf.cpu
        fasts.wall += tf.wall
    candump.scan = candump_numpy.scan
    nump, r_numpy = measure(lambda: analyze(args.out, "fast"), args.repeat)
    candump.scan = candump.scan_c
    slow, r_slow = measure(lambda: analyze(args.out, "python-can"), 1)
    same = r_fast == r_numpy == {**r_slow, "reader": "fast"}  # type: ignore[dict-item]
    t_cli, rss_fast = cli(["analyze", "--json", str(args.out)])
    _, rss_slow = cli(["analyze", "--json", "--reader", "python-can", str(args.out)])
    _, rss_base = cli(["--version"])
    ratio_cpu = [r / f for r, f in zip(reads.cpu, fasts.cpu, strict=True)]
    ratio_wall = [r / f for r, f in zip(reads.wall, fasts.wall, strict=True)]
    print(
        f"log: {n} frames, {size / 1e6:.1f} MB ({args.out}); median of {args.repeat} runs, "
        f"cpu (wall) seconds"
    )
    print(
        f"python-can LogReader, read only : {reads.cpu_med:6.3f} ({reads.wall_med:6.3f}) s "
        f"{n / reads.cpu_med:11,.0f} frames/s cpu  [{reads.spread()}]"
    )
    print(
        f"analyze, fast reader            : {fasts.cpu_med:6.3f} ({fasts.wall_med:6.3f}) s "
        f"{n / fasts.cpu_med:11,.0f} frames/s cpu  [{fasts.spread()}]"
    )
    print(
        f"  speedup over the read         : cpu {reads.cpu_med / fasts.cpu_med:5.1f}x "
        f"(per round {min(ratio_cpu):.1f}-{max(ratio_cpu):.1f}x), "
        f"wall {reads.wall_med / fasts.wall_med:5.1f}x "
        f"(per round {min(ratio_wall):.1f}-{max(ratio_wall):.1f}x)"
    )
    print(
        f"analyze, numpy scanner          : {nump.cpu_med:6.3f} ({nump.wall_med:6.3f}) s "
        f"{n / nump.cpu_med:11,.0f} frames/s cpu  "
        f"{reads.cpu_med / nump.cpu_med:5.1f}x the read  [{nump.spread()}]"
    )
    print(
        f"analyze, python-can + cantools  : {slow.cpu_med:6.3f} ({slow.wall_med:6.3f}) s "
        f"{n / slow.cpu_med:11,.0f} frames/s cpu  "
        f"{reads.cpu_med / slow.cpu_med:5.2f}x the read"
    )
    print(
        f"locomata analyze --json (CLI)   : {t_cli:6.3f} s wall, interpreter start included"
    )
    print(
        f"peak memory (RSS) of the CLI    : {rss_fast:.0f} MB fast reader, "
        f"{rss_slow:.0f} MB python-can reader, {rss_base:.0f} MB `locomata --version` "
        f"(peak VmHWM; the mapped log counts while it is read)"
    )
    print(f"same result from all three      : {'yes' if same else 'NO'}")
    r = r_fast
    assert isinstance(r, dict)
    print(
        f"gait: {r['name']} {','.join(r['matrix'])} tau {r['tau_s']} s over {r['cycles']} cycles"
    )
    print(
        json.dumps(
            {
                "frames": n,
                "read_cpu_s": round(reads.cpu_med, 4),
                "read_wall_s": round(reads.wall_med, 4),
                "fast_cpu_s": round(fasts.cpu_med, 4),
                "fast_wall_s": round(fasts.wall_med, 4),
                "numpy_cpu_s": round(nump.cpu_med, 4),
                "slow_cpu_s": round(slow.cpu_med, 4),
                "cli_wall_s": round(t_cli, 4),
                "cli_rss_mb": round(rss_fast, 1),
                "cli_rss_python_can_mb": round(rss_slow, 1),
                "cli_rss_version_mb": round(rss_base, 1),
                "speedup_cpu": round(reads.cpu_med / fasts.cpu_med, 2),
                "speedup_wall": round(reads.wall_med / fasts.wall_med, 2),
                "speedup_cpu_worst_round": round(min(ratio_cpu), 2),
                "speedup_cpu_numpy": round(reads.cpu_med / nump.cpu_med, 2),
                "same": same,
            }
        )
    )
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
