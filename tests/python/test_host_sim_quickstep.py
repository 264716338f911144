"""host_sim's `--iterations N` (ODE's iterative QuickStep instead of the direct dWorldStep),
issue 12 item 1: what `--help` and docs/simulator.md ("Solver, step and speed") say of it.

QuickStep does not hold this machine (the doc gives the cause and the measurements: the
support hips and knees work near their torque limits against skidding feet, a problem the
projected Gauss-Seidel solver, started from zero every step, does not converge on in 20..200
iterations), so the help states a limitation rather than a speed-up, and these tests check that
limitation as stated -- at the 4 ms default step, 20 and 50 iterations fault within 2 s of
START on the quadruped's crawl (3 s on the hexapod) where the direct solver with the same
arguments walks -- and that QuickStep runs stay repeatable: the seed sets its constraint order,
so the same arguments and seed give the same log, another seed another one.  If a later ODE or
model makes QuickStep walk, the limitation tests fail and the help and the doc must change."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built, logged_run

#: seconds of walking per run: the faults come well before (0.2..2.9 s after START)
DURATION = "10"


def summary(*args: str) -> dict[str, Any]:
    done = subprocess.run(
        [str(built()), "--no-progress", "--duration", DURATION, *args, "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def first_walking_fault_after_start(s: dict[str, Any]) -> float | None:
    """Seconds from START to the first fault reported while walking (None: no fault)."""
    for f in s["faults"]:
        if f["walking"]:
            return float(f["t_s"]) - float(s["start_s"])
    return None


@pytest.mark.parametrize(
    ("machine", "gait", "bound_s"),
    [
        ("quadruped", "crawl", 2.0),
        ("hexapod", "hexapod_tripod", 3.0),
        ("hexapod", "hexapod_ripple", 3.0),
    ],
)
@pytest.mark.parametrize("iterations", ["20", "50"])
def test_quickstep_faults_early_where_the_direct_solver_walks(
    machine: str, gait: str, bound_s: float, iterations: str
) -> None:
    args = ("--machine", machine, "--gait", gait)
    direct = summary(*args, "--iterations", "0")
    assert direct["iterations"] == 0
    assert first_walking_fault_after_start(direct) is None
    assert direct["distance_m"] > 0.5  # 10 s of a walk: 0.8 m (crawl) to 1.4 m (tripod)

    quick = summary(*args, "--iterations", iterations)
    assert quick["iterations"] == int(iterations)
    t = first_walking_fault_after_start(quick)
    assert t is not None, f"QuickStep {iterations} walked {machine} {gait} without a fault"
    assert t < bound_s
    assert not quick["fell"]  # the supervisor stops it (the safe state), it does not fall
    # from the fault on it is in the safe state: under half the direct solver's distance
    # (the hexapod tripod at 20 iterations even creeps 1 m backward: QuickStep does not hold
    # the safe state's locked joints either)
    assert quick["distance_m"] < 0.5 * direct["distance_m"]


def test_quickstep_runs_are_repeatable_and_the_seed_sets_them(tmp_path: Path) -> None:
    args = ("--duration", DURATION, "--iterations", "20")
    a, sa = logged_run(tmp_path / "a.log", *args)
    b, sb = logged_run(tmp_path / "b.log", *args)
    assert sa["iterations"] == 20 and sa["seed"] == 1
    assert a.read_bytes() == b.read_bytes()
    assert sa["distance_m"] == sb["distance_m"]
    # QuickStep shuffles its constraint rows with ODE's generator, seeded from --seed
    c, sc = logged_run(tmp_path / "c.log", *args, "--seed", "7")
    assert sc["seed"] == 7
    assert c.read_bytes() != a.read_bytes()
