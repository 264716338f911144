"""make bench-sweep: the throughput of ``locomata sweep`` through a real Dask scheduler with
one worker and with two (issue 13 item 6: two workers at least 1.7x one on a 2-core machine).

The same study -- the crawl on the quadruped and the ripple on the hexapod, --runs runs of
--duration s walking, distinct seeds -- runs through ``dask scheduler`` + N ``dask worker``
processes (bench/sweep_cluster.py) with ``--scheduler ADDRESS --no-resume``; throughput is
runs per wall second of the sweep (``run_rate_hz``: from the first task submitted to the
last row).  One and two workers alternate --repeat times, so each ratio compares two
measurements made within the same minute on a machine that others share; the load average
before each measurement and the mean CPU time of a run (the runs' own ``cpu_time_s``) are
reported beside it.  As a control, each pair also runs the same runs without Dask -- the
task's own function (locomata.sweep.task.run_host_sim) called from 1 and from 2 threads, each
a host_sim child -- so the table shows what the machine gave two processes in the same minute
(``direct``) beside what the sweep got (``sweep``).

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
import time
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


def measure_direct(spec: Path, workers: int) -> dict[str, Any]:
    """The study's runs without Dask: the task function from ``workers`` threads."""
    from concurrent.futures import ThreadPoolExecutor

    from locomata.sweep import expand, task
    from locomata.sweep import spec as sp

    study = sp.load(spec)
    runs = expand.expand(study)
    load = os.getloadavg()[0]
    start = time.monotonic()

    def one(r: Any) -> dict[str, Any]:
        return task.run_host_sim(
            str(study.host_sim), list(r.argv), r.files, study.timeout_s
        )

    with ThreadPoolExecutor(max_workers=workers) as pool:
        got = list(pool.map(one, runs))
    wall = time.monotonic() - start
    if any(g["status"] != "ok" for g in got):
        raise SystemExit("bench-sweep: a direct run failed")
    return {
        "mode": "direct",
        "workers": workers,
        "runs": len(runs),
        "wall_time_s": wall,
        "run_rate_hz": len(runs) / wall,
        "run_cpu_time_s": statistics.fmean(g["summary"]["cpu_time_s"] for g in got),
        "load_before": load,
    }


def measure(spec: Path, workers: int, tmp: Path) -> dict[str, Any]:
    """The study through a real scheduler with ``workers`` dask workers."""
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
        "mode": "sweep",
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
        "--runs", type=int, default=80, help="runs of the study (default 80)"
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=20,
        help="simulated walking s per run (default 20)",
    )
    ap.add_argument(
        "--repeat", type=int, default=4, help="measurement rounds (default 4)"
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
        rounds = []
        for _ in range(args.repeat):
            d1 = measure_direct(spec, 1)
            s1 = measure(spec, 1, tmp)
            d2 = measure_direct(spec, 2)
            s2 = measure(spec, 2, tmp)
            rounds.append(
                {
                    "direct": [d1, d2],
                    "sweep": [s1, s2],
                    "direct_ratio": d2["run_rate_hz"] / d1["run_rate_hz"],
                    "sweep_ratio": s2["run_rate_hz"] / s1["run_rate_hz"],
                }
            )
    result = {
        "runs": args.runs,
        "duration_s": args.duration,
        "cores": os.cpu_count(),
        "rounds": rounds,
        "median_sweep_ratio": statistics.median(r["sweep_ratio"] for r in rounds),
        "median_direct_ratio": statistics.median(r["direct_ratio"] for r in rounds),
    }
    lines = [
        (f"`locomata sweep --scheduler` throughput, {args.runs} runs of {args.duration:g} s "
        f"walking, {os.cpu_count()} cores:"),
        "",
        "| round | how | workers | runs/s | wall s | CPU s per run | load before | ratio 2/1 |",
        "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]  # fmt: skip
    for i, r in enumerate(rounds, 1):
        for mode in ("direct", "sweep"):
            for m in r[mode]:
                ratio = f"{r[mode + '_ratio']:.2f}" if m["workers"] == 2 else ""
                lines.append(
                    f"| {i} | {mode} | {m['workers']} | {m['run_rate_hz']:.2f} | "
                    f"{m['wall_time_s']:.1f} | {m['run_cpu_time_s']:.3f} | "
                    f"{m['load_before']:.2f} | {ratio} |"
                )
    lines += [
        "",
        (
            f"median ratio, two workers / one: sweep {result['median_sweep_ratio']:.2f}, "
            f"direct (no Dask) {result['median_direct_ratio']:.2f}"
        ),
    ]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
