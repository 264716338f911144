"""host_sim's time split (issue 12, "Where the time goes"; docs/simulator.md): --time-every N
times the phases of every Nth step -- collision, solver, model, firmware, bus, other -- and
the summary reports their shares, the microseconds per step, the solver's time by the number
of foot contacts with the constraint rows, and the run's phases (phase_s, phase_cpu_s).  The
timing only reads a clock: the walk, the log and the trace are the same with it and without
it.  And bench/runs.py (make bench-runs), which reads those phases: its options and data.  No
assertion here is about speed (speeds are measured in make bench)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]

PARTS = ["collision", "solver", "model", "firmware", "bus", "other"]
PHASES = ["setup", "build", "settle", "walk", "finish"]
#: the constraint rows without contacts: every hinge has a motor (FMax > 0), so 5 rows + the
#: one its motor and limit share (ODE 0.16 dxJointHinge::getInfo1); two hinges a leg
HINGE_ROWS = {"quadruped": 4 * 2 * 6, "hexapod": 6 * 2 * 6}
DURATION = "2"


@cache
def run(
    machine: str, every: str, tmp: Path
) -> tuple[dict[str, Any], bytes, bytes, str]:
    """(summary, log bytes, trace bytes, text summary) of a short run with --time-every."""
    base = [str(built()), "--no-progress", "--machine", machine, "--duration", DURATION]
    base += ["--time-every", every]
    log, trace = tmp / f"{machine}-{every}.log", tmp / f"{machine}-{every}.csv"
    done = subprocess.run(
        [*base, "--json", "--log", str(log), "--trace", str(trace)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    text = subprocess.run(base, capture_output=True, text=True, check=True, timeout=120)
    return json.loads(done.stdout), log.read_bytes(), trace.read_bytes(), text.stdout


@pytest.fixture(scope="module")
def tmp(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("timeshare")


def steps_of(s: dict[str, Any]) -> int:
    return round(s["sim_total_s"] / s["step_s"])


@pytest.mark.parametrize("machine", ["quadruped", "hexapod"])
def test_the_split_is_complete_and_sums_to_one(machine: str, tmp: Path) -> None:
    s = run(machine, "1", tmp)[0]
    share, us, med = s["time_share"], s["step_us"], s["step_median_us"]
    assert set(share) == {*PARTS, "ode"}
    assert set(us) == set(med) == {*PARTS, "total"}
    assert all(share[k] >= 0 for k in share) and all(us[k] >= 0 for k in us)
    assert all(med[k] > 0 for k in ("solver", "total"))
    assert math.fsum(share[k] for k in PARTS) == pytest.approx(1.0, abs=1e-9)
    # "ode" (the key before the split) is the model's step: collision + solver + model
    assert share["ode"] == pytest.approx(
        share["collision"] + share["solver"] + share["model"]
    )
    assert us["total"] == pytest.approx(math.fsum(us[k] for k in PARTS))
    # every step was timed, and the shares are the per-step times' shares
    t = s["timing"]
    assert t["every"] == 1 and t["timed_steps"] == steps_of(s)
    for k in PARTS:
        assert share[k] == pytest.approx(us[k] / us["total"])
    assert t["clock_read_us"] > 0 and 0 < t["overhead"] < 1


@pytest.mark.parametrize("machine", ["quadruped", "hexapod"])
def test_solver_by_contacts_counts_every_step_and_its_rows(
    machine: str, tmp: Path
) -> None:
    s = run(machine, "1", tmp)[0]
    bins = s["solver_by_contacts"]
    assert [b["contacts"] for b in bins] == sorted({b["contacts"] for b in bins})
    assert sum(b["steps"] for b in bins) == s["timing"]["timed_steps"]
    legs = s["legs"]
    for b in bins:
        assert 0 <= b["contacts"] <= legs and b["steps"] > 0
        # a foot is a sphere on a plane: one contact, 3 rows with friction (mu > 0)
        assert b["rows"] == HINGE_ROWS[machine] + 3 * b["contacts"]
        assert (
            b["solver_us"] > 0 and b["solver_median_us"] > 0 and b["collision_us"] >= 0
        )
    # the machine stands and walks on its feet: most steps have at least three down
    walking = sum(b["steps"] for b in bins if b["contacts"] >= 3)
    assert walking > 0.9 * s["timing"]["timed_steps"]


@pytest.mark.parametrize("machine", ["quadruped", "hexapod"])
def test_the_phases_of_the_run_are_reported(machine: str, tmp: Path) -> None:
    s = run(machine, "1", tmp)[0]
    assert set(s["phase_s"]) == set(PHASES)
    assert set(s["phase_cpu_s"]) == {"to_main", *PHASES}
    assert all(v >= 0 for v in s["phase_s"].values())
    assert all(v >= 0 for v in s["phase_cpu_s"].values())
    # the loop's own clocks cover the settle and the walk
    loop = s["phase_s"]["settle"] + s["phase_s"]["walk"]
    assert loop == pytest.approx(s["wall_time_s"], rel=0.05, abs=2e-3)
    assert s["phase_cpu_s"]["to_main"] > 0


@pytest.mark.parametrize("machine", ["quadruped", "hexapod"])
@pytest.mark.parametrize("every", ["0", "7"])
def test_timing_does_not_change_the_run(machine: str, every: str, tmp: Path) -> None:
    full, log1, trace1, text1 = run(machine, "1", tmp)
    s, log, trace, text = run(machine, every, tmp)
    assert log == log1 and trace == trace1
    assert s["distance_m"] == full["distance_m"]
    assert s["min_stability_margin_m"] == full["min_stability_margin_m"]
    assert s["observed_durations_s"] == full["observed_durations_s"]
    assert s["timing"]["every"] == int(every)

    # the text summaries differ only in the time and the time share lines
    def rest(t: str) -> list[str]:
        return [x for x in t.splitlines() if not x.lstrip().startswith("time")]

    assert rest(text) == rest(text1)
    share_line = [x for x in text.splitlines() if x.lstrip().startswith("time share")]
    if every == "0":
        assert s["time_share"] is None and s["step_us"] is None
        assert s["solver_by_contacts"] == [] and s["timing"]["timed_steps"] == 0
        assert share_line == [
            "  time share                   not measured (--time-every 0)"
        ]
    else:
        # steps 0, 7, 14, ...
        assert s["timing"]["timed_steps"] == -(-steps_of(s) // 7)
        assert (
            sum(b["steps"] for b in s["solver_by_contacts"])
            == s["timing"]["timed_steps"]
        )
        assert share_line[0].split()[2] == "collision"


@pytest.mark.parametrize("bad", ["-1", "1.5", "x", "1000001"])
def test_a_bad_time_every_is_a_usage_error(bad: str) -> None:
    done = subprocess.run(
        [str(built()), "--time-every", bad, "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=30,
    )
    assert done.returncode == 2
    assert "--time-every" in json.loads(done.stdout)["error"]


# bench/runs.py (make bench-runs; docs/simulator.md "Runs per CPU-second"): its options and
# its data, on a few very short runs (what it measures is not checked: no timed assertions)


def bench_runs(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bench.runs", "--host-sim", str(built()), *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        cwd=ROOT,
    )


def test_bench_runs_reports_each_machine_with_its_phases() -> None:
    done = bench_runs(
        "--runs", "3", "--duration", "0.5", "--machine", "quadruped", "--json"
    )
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["runs"] == 3 and d["duration_s"] == 0.5
    assert d["empty_process"]["cpu_s"]["n"] == 3
    [m] = d["machines"]
    assert m["machine"] == "quadruped" and "--duration 0.5" in m["command"]
    assert set(m["phase_cpu_s"]) == {"to_main", *PHASES, "exit"}
    assert (
        m["cpu_s"]["n"] == 3
        and m["cpu_s"]["q1"] <= m["cpu_s"]["median"] <= m["cpu_s"]["q3"]
    )
    assert m["runs_per_cpu_s"] == pytest.approx(1 / m["cpu_s"]["median"])
    assert m["runs_per_s_serial"] == pytest.approx(1 / m["wall_s"]["median"])
    b = m["batch"]  # --parallel 2 by default
    assert b["parallel"] == 2 and b["runs"] == 3
    assert b["runs_per_s"] == pytest.approx(3 / b["wall_s"])
    assert b["speedup"] == pytest.approx(b["runs_per_s"] / m["runs_per_s_serial"])


def test_bench_runs_table_and_parallel_one() -> None:
    done = bench_runs(
        "--runs", "1", "--duration", "0", "--machine", "hexapod", "--parallel", "1"
    )
    assert done.returncode == 0, done.stderr
    assert "hexapod:" in done.stdout and "runs per CPU-second" in done.stdout
    assert "in parallel" not in done.stdout  # --parallel 1: no batch


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--runs", "0"], "--runs"),
        (["--parallel", "0"], "--parallel"),
        (["--machine", "octopod"], "octopod"),
    ],
)
def test_bench_runs_bad_arguments_are_named(args: list[str], message: str) -> None:
    done = bench_runs("--duration", "0", "--runs", "1", *args)
    assert done.returncode != 0 and message in done.stderr
    assert "Traceback" not in done.stderr


def test_bench_runs_help() -> None:
    done = bench_runs("--help")
    assert done.returncode == 0
    for opt in (
        "--host-sim",
        "--machine",
        "--runs",
        "--duration",
        "--parallel",
        "--json",
    ):
        assert opt in done.stdout
