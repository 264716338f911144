"""make bench-runs: what one short host_sim run costs end to end, for planning studies.

A study (a sweep of gaits, controllers, faults, seeds) is many short runs of
``host_sim --duration 10 --json --no-progress``.  This runs that command --runs times for each
machine, one after the other, and measures each run from outside (wall time around the child;
its CPU time, user + system, from ``resource.getrusage(RUSAGE_CHILDREN)``) and from inside (the
summary's ``phase_cpu_s``: the CPU time before ``main`` -- fork's child side, exec, the dynamic
linking of ODE, cJSON and libstdc++ --, the setup -- options, the machine description, the gait
and the catalog, the plan, the bus --, the model build, the settle, the walk, the finish); what
the outside sees beyond the inside phases is the summary's printing and the exit.  Then the
same number of runs --parallel at a time (the studies' way on this machine's two cores):
runs per second with that many processes.  And ``host_sim --help`` as many times: a process
that starts, links and exits with nothing to do.

Every figure is a median over the runs with its quartiles: the machine is shared, and single
times move.  Runs per CPU-second (1 / the median CPU time of a run) is the number to plan with.

    .venv/bin/python -m bench.runs                      # the table
    .venv/bin/python -m bench.runs --json               # the same as JSON
    .venv/bin/python -m bench.runs --runs 10 --machine hexapod
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PHASES = ["to_main", "setup", "build", "settle", "walk", "finish"]
#: what each phase is, for the table
PHASE_TEXT = {
    "to_main": "start: fork (child side), exec, dynamic linking, initialisers",
    "setup": "options, machine description, gait + catalog, plan, bus",
    "build": "ODE world (dInitODE2, bodies, joints), nodes booted",
    "settle": "standing until START (--settle 0.5 s)",
    "walk": "walking (--duration)",
    "finish": "metrics finish, outputs closed",
    "exit": "summary printed, world freed (dCloseODE), exit",
}


@dataclass
class Run:
    """One run of host_sim seen from outside and inside."""

    wall_s: float
    cpu_s: float
    phase_cpu_s: dict[str, float]
    phase_s: dict[str, float]


def children_cpu_s() -> float:
    """CPU time (user + system) of the children waited for so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(cmd: list[str], summary: bool) -> Run:
    """Run cmd; its wall and CPU time from outside, and with summary its phases."""
    c0, t0 = children_cpu_s(), time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    t1, c1 = time.perf_counter(), children_cpu_s()
    if done.returncode != 0:
        sys.exit(
            f"bench.runs: {' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}"
        )
    phase_cpu: dict[str, float] = {}
    phase: dict[str, float] = {}
    if summary:
        s = json.loads(done.stdout)
        phase_cpu = {k: float(s["phase_cpu_s"][k]) for k in PHASES}
        phase = {k: float(v) for k, v in s["phase_s"].items()}
    return Run(t1 - t0, c1 - c0, phase_cpu, phase)


def stats(xs: list[float]) -> dict[str, float]:
    """Median and quartiles (the spread) of xs."""
    if len(xs) == 1:
        return {"median": xs[0], "q1": xs[0], "q3": xs[0], "n": 1}
    q1, _, q3 = statistics.quantiles(xs, n=4, method="inclusive")
    return {"median": statistics.median(xs), "q1": q1, "q3": q3, "n": len(xs)}


def parallel_batch(cmd: list[str], runs: int, parallel: int) -> dict[str, float]:
    """runs runs of cmd, parallel at a time: wall and CPU time of the whole batch."""
    c0, t0 = children_cpu_s(), time.perf_counter()
    with ThreadPoolExecutor(max_workers=parallel) as pool:
        list(pool.map(lambda _: run_once(cmd, False), range(runs)))
    wall, cpu = time.perf_counter() - t0, children_cpu_s() - c0
    return {
        "parallel": parallel,
        "runs": runs,
        "wall_s": wall,
        "cpu_s": cpu,
        "runs_per_s": runs / wall,
        "runs_per_cpu_s": runs / cpu if cpu > 0 else 0.0,
    }


def measure_machine(
    host_sim: str, machine: str, duration: float, runs: int, parallel: int
) -> dict[str, Any]:
    cmd = [host_sim, "--machine", machine, "--duration", f"{duration:g}"]
    cmd += ["--json", "--no-progress"]
    serial = [run_once(cmd, True) for _ in range(runs)]
    cpu = [r.cpu_s for r in serial]
    wall = [r.wall_s for r in serial]
    phases: dict[str, dict[str, float]] = {}
    for k in PHASES:
        phases[k] = stats([r.phase_cpu_s[k] for r in serial])
    # what the outside sees beyond the inside phases: the summary printed and the exit
    phases["exit"] = stats([r.cpu_s - sum(r.phase_cpu_s.values()) for r in serial])
    phase_wall = {k: stats([r.phase_s[k] for r in serial]) for k in serial[0].phase_s}
    med_cpu = statistics.median(cpu)
    out: dict[str, Any] = {
        "machine": machine,
        "command": " ".join(cmd),
        "cpu_s": stats(cpu),
        "wall_s": stats(wall),
        "runs_per_cpu_s": 1.0 / med_cpu if med_cpu > 0 else 0.0,
        "runs_per_s_serial": 1.0 / statistics.median(wall),
        "phase_cpu_s": phases,
        "phase_share": {
            k: phases[k]["median"] / med_cpu if med_cpu > 0 else 0.0 for k in phases
        },
        "phase_s": phase_wall,
    }
    if parallel > 1:
        b = parallel_batch(cmd, runs, parallel)
        # the same-minute ratio: what the parallel processes gained over one at a time
        b["speedup"] = b["runs_per_s"] / out["runs_per_s_serial"]
        out["batch"] = b
    out["loadavg_1min"] = os.getloadavg()[0]
    return out


def ms(x: float) -> str:
    return f"{1000 * x:8.2f}"


def spread(s: dict[str, float]) -> str:
    return f"{ms(s['median'])} ms ({1000 * s['q1']:.2f}–{1000 * s['q3']:.2f})"


def print_table(res: dict[str, Any]) -> None:
    e = res["empty_process"]
    print(
        f"bench-runs: {res['runs']} runs each, medians (quartiles); {res['host_sim']}"
    )
    print(
        f"  empty process (host_sim --help):  CPU {spread(e['cpu_s'])}, wall {spread(e['wall_s'])}"
    )
    for m in res["machines"]:
        print()
        print(f"  {m['machine']}: {m['command']}")
        print(f"    CPU a run              {spread(m['cpu_s'])}")
        print(f"    wall a run             {spread(m['wall_s'])}")
        print(f"    runs per CPU-second    {m['runs_per_cpu_s']:.2f}")
        print(
            f"    runs per second        {m['runs_per_s_serial']:.2f} (one at a time)"
        )
        if "batch" in m:
            b = m["batch"]
            print(
                f"    runs per second        {b['runs_per_s']:.2f} ({b['parallel']} in parallel:"
                f" {b['speedup']:.2f}x one at a time; {b['runs_per_cpu_s']:.2f} per CPU-second"
                f" in the batch)"
            )
        print(
            f"    load average (1 min)   {m['loadavg_1min']:.2f} on {os.cpu_count()} cores"
        )
        print(f"    {'phase (CPU)':<12} {'median':>11} {'share':>7}   what")
        for k, s in m["phase_cpu_s"].items():
            share = 100 * m["phase_share"][k]
            print(f"    {k:<12} {ms(s['median'])} ms {share:6.1f} %   {PHASE_TEXT[k]}")
    print()
    print(
        "  (CPU: user + system of the child, getrusage; phases: the summary's phase_cpu_s;"
    )
    print(
        "   exit = the run's CPU less its phases.  Wall times include the other jobs on"
    )
    print(
        "   the shared cores; compare CPU times, or ratios measured in the same minute.)"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m bench.runs",
        description="The cost of one short host_sim run end to end (process start, setup, "
        "model build, settle, walk, exit): runs per CPU-second and per second, for planning "
        "studies (docs/simulator.md, 'Runs per CPU-second').",
    )
    ap.add_argument(
        "--host-sim",
        default=str(ROOT / "host_sim" / "host_sim"),
        help="the host_sim binary (default host_sim/host_sim)",
    )
    ap.add_argument(
        "--machine",
        action="append",
        help="a machine to measure, repeatable (default quadruped and hexapod)",
    )
    ap.add_argument(
        "--runs",
        type=int,
        default=50,
        help="runs per machine and measurement (default 50)",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=10.0,
        help="--duration of each run, s (default 10)",
    )
    ap.add_argument(
        "--parallel",
        type=int,
        default=2,
        help="processes at a time in the batch measurement; 1: no batch (default 2)",
    )
    ap.add_argument(
        "--json", action="store_true", help="print the results as one JSON object"
    )
    a = ap.parse_args(argv)
    if a.runs < 1 or a.parallel < 1 or a.duration < 0:
        ap.error("--runs and --parallel must be at least 1, --duration not negative")
    if not Path(a.host_sim).is_file():
        ap.error(f"--host-sim {a.host_sim}: no such file (make sim builds it)")
    machines = a.machine or ["quadruped", "hexapod"]
    empty = [run_once([a.host_sim, "--help"], False) for _ in range(a.runs)]
    res: dict[str, Any] = {
        "host_sim": a.host_sim,
        "runs": a.runs,
        "duration_s": a.duration,
        "empty_process": {
            "cpu_s": stats([r.cpu_s for r in empty]),
            "wall_s": stats([r.wall_s for r in empty]),
        },
        "machines": [
            measure_machine(a.host_sim, m, a.duration, a.runs, a.parallel)
            for m in machines
        ],
    }
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        print_table(res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
