"""make bench-sweep: the throughput of ``locomata sweep`` through a real Dask scheduler with
one worker and with two (issue 13 item 6: two workers at least 1.7x one on a 2-core machine).

The same study -- the crawl on the quadruped and the ripple on the hexapod, --runs runs of
--duration s walking, distinct seeds -- runs through ``dask scheduler`` + N ``dask worker``
processes (bench/sweep_cluster.py) with ``--scheduler ADDRESS --no-resume``; throughput is
runs per wall second of the sweep (``run_rate_hz``: from the first task submitted to the
last row).  One and two workers alternate --repeat times, so each ratio compares two
measurements made within the same minute on a machine that others share; the load average
before each measurement and the mean CPU time of a run (the runs' own ``cpu_time_s``: it
grows when the cores are contended) are reported beside it.

    .venv/bin/python -m bench.sweep_throughput                 # the table
    .venv/bin/python -m bench.sweep_throughput --runs 40 --repeat 1 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from bench.sweep_cluster import local_processes

ROOT = Path(__file__).resolve().parents[1]
LOCOMATA = ROOT / ".venv" / "bin" / "locomata"

STUDY = """
[study]
name = "bench-sweep"
keep = ["distance_m", "cpu_time_s"]

[fixed]
duration = {duration}

[[cells]]
machine = "quadruped"
gait = "crawl"

[[cells]]
machine = "hexapod"
gait = "hexapod_ripple"

[grid]
seed = {seeds}
"""


def measure(spec: Path, workers: int, tmp: Path) -> dict[str, Any]:
    load = os.getloadavg()[0]
    with local_processes(workers, tmp / f"cluster{workers}") as (address, _):
        out = tmp / f"out{workers}"
        done = subprocess.run(
            [str(LOCOMATA), "sweep", str(spec), "-o", str(out), "--scheduler", address,
             "--no-resume", "--json"],
            capture_output=True, text=True, timeout=3600, check=False,
        )  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"bench-sweep: the sweep failed: {done.stderr}")
    doc = json.loads(done.stdout)
    cpu = [
        json.loads(line)["summary"]["cpu_time_s"]
        for line in (out / "runs.jsonl").read_text().splitlines()
    ]
    return {
        "workers": workers,
        "runs": doc["ran"],
        "wall_time_s": doc["wall_time_s"],
        "run_rate_hz": doc["run_rate_hz"],
        "run_cpu_time_s": statistics.fmean(cpu),
        "load_before": load,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--runs", type=int, default=100, help="runs of the study (default 100)"
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=20,
        help="simulated walking s per run (default 20)",
    )
    ap.add_argument(
        "--repeat", type=int, default=3, help="1-then-2-worker pairs (default 3)"
    )
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    ap.add_argument(
        "--markdown", metavar="FILE", help="also write the table as Markdown"
    )
    args = ap.parse_args(argv)
    if args.runs < 2 or args.runs % 2 or args.repeat < 1:
        ap.error("--runs: an even number >= 2; --repeat >= 1")
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as t:
        tmp = Path(t)
        spec = tmp / "bench.toml"
        spec.write_text(
            STUDY.format(
                duration=args.duration, seeds=list(range(1, args.runs // 2 + 1))
            )
        )
        pairs = []
        for _ in range(args.repeat):
            one = measure(spec, 1, tmp)
            two = measure(spec, 2, tmp)
            pairs.append(
                {
                    "one": one,
                    "two": two,
                    "ratio": two["run_rate_hz"] / one["run_rate_hz"],
                }
            )
    ratios = [p["ratio"] for p in pairs]
    result = {
        "runs": args.runs,
        "duration_s": args.duration,
        "cores": os.cpu_count(),
        "pairs": pairs,
        "median_ratio": statistics.median(ratios),
    }
    lines = [
        (
            f"`locomata sweep --scheduler` throughput, {args.runs} runs of "
            f"{args.duration:g} s walking, {os.cpu_count()} cores:"
        ),
        "",
        "| pair | workers | runs/s | wall s | CPU s per run | load before | ratio 2/1 |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for i, p in enumerate(pairs, 1):
        for m in (p["one"], p["two"]):
            ratio = f"{p['ratio']:.2f}" if m is p["two"] else ""
            lines.append(
                f"| {i} | {m['workers']} | {m['run_rate_hz']:.2f} | {m['wall_time_s']:.1f} | "
                f"{m['run_cpu_time_s']:.3f} | {m['load_before']:.2f} | {ratio} |"
            )
    lines += ["", f"median ratio (two workers / one): {result['median_ratio']:.2f}"]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
