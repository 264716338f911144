"""host_sim's `--iterations N` (ODE's iterative QuickStep instead of the direct dWorldStep),
issue 12 item 1: what `--help` and docs/simulator.md ("Solver, step and speed") say of it.

ODE 0.16's QuickStep starts every step from zero constraint forces; on this machine (a 3 kg
torso on 50-80 g links, support legs near their torque limits) it does not converge, so with
QuickStep the model gives the links an armature (their inertia tensors x20 thigh, x2 shank,
sim_model.c), which dWorldStep runs never get.  The doc states what that buys, and these tests
check it on a sample: at a 4 ms step and tick, 50 iterations walk the quadruped's synchronous
crawl and 30 the hexapod's tripod and ripple like dWorldStep at the same step (distance and every
observed row within 5 %, minimum stability margin within 2 mm, the same gait matrix, no
fault); the quadruped's asynchronous crawl does not keep its gait (the limitation the help
states); and QuickStep runs stay repeatable: the seed sets its constraint order, so the same
arguments and seed give the same log, another seed another one.

The comparison is with dWorldStep at the same step, not with the 0.5 ms reference of
issue 12: that is the step's error, which the doc measures for each solver (and the hexapod
tripod's 0.5 ms run itself faults)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built, logged_run

#: issue 12's bound
DISTANCE = 0.05
ROW = 0.05
MARGIN_M = 0.002


def summary(*args: str) -> dict[str, Any]:
    done = subprocess.run(
        [str(built()), "--no-progress", *args, "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def differences(run: dict[str, Any], ref: dict[str, Any]) -> list[str]:
    """What of `run` is outside issue 12's bound around `ref` (empty: within it)."""
    out = []
    if run["faults_walking"] or run["fell"]:
        out.append(f"faults {run['faults']}, fell {run['fell']}")
    d = run["distance_m"] / ref["distance_m"] - 1
    if abs(d) > DISTANCE:
        out.append(
            f"distance {run['distance_m']:.3f} m against {ref['distance_m']:.3f} m"
        )
    m = run["min_stability_margin_m"] - ref["min_stability_margin_m"]
    if abs(m) > MARGIN_M:
        out.append(f"margin {m * 1000:+.1f} mm")
    if run["observed_matrix"] != ref["observed_matrix"]:
        out.append(f"matrix {run['observed_matrix']} against {ref['observed_matrix']}")
    else:
        for i, (a, b) in enumerate(
            zip(run["observed_durations_s"], ref["observed_durations_s"], strict=True)
        ):
            if abs(a / b - 1) > ROW:
                out.append(f"row {i}: {a:.3f} s against {b:.3f} s")
    if run["matching_cycles"] != run["steady_cycles"] or run["steady_cycles"] == 0:
        out.append(
            f"G = commanded in {run['matching_cycles']} of {run['steady_cycles']}"
        )
    return out


@pytest.mark.parametrize(
    ("machine", "gait", "iterations"),
    [
        # 30 iterations: crawl distance +5.0 %, margin -2.7 mm (out of the bound) once the
        # hold loop became step-exact; 50: +2.5 %, -1.1 mm
        ("quadruped", "crawl", "50"),
        ("hexapod", "hexapod_tripod", "30"),
        ("hexapod", "hexapod_ripple", "30"),
    ],
)
def test_quickstep_walks_like_dworldstep_at_the_same_step(
    machine: str, gait: str, iterations: str
) -> None:
    args = (
        "--machine",
        machine,
        "--gait",
        gait,
        "--duration",
        "20",
        "--step",
        "0.004",
        "--control-period",
        "0.004",
    )
    direct = summary(*args, "--iterations", "0")
    quick = summary(*args, "--iterations", iterations)
    assert direct["iterations"] == 0 and quick["iterations"] == int(iterations)
    assert (
        differences(direct, direct) == []
    )  # the bound itself: a run is within it of itself
    assert differences(quick, direct) == []


def test_quickstep_does_not_keep_the_quadrupeds_asynchronous_crawl() -> None:
    args = (
        "--controller",
        "async",
        "--duration",
        "30",
        "--step",
        "0.004",
        "--control-period",
        "0.004",
    )
    direct = summary(*args, "--iterations", "0")
    quick = summary(*args, "--iterations", "30")
    assert differences(direct, direct) == []
    assert direct["matching_cycles"] == direct["steady_cycles"] > 0
    # a support foot lifts off its switch when it should not: two legs in transfer at once
    assert quick["matching_cycles"] < quick["steady_cycles"]
    assert quick["min_stability_margin_m"] < 0


def test_dworldstep_runs_do_not_depend_on_the_seed(tmp_path: Path) -> None:
    """docs/simulator.md: the seed is ODE's for QuickStep's row order (and --inject's), and
    dWorldStep does not use it: without --inject, two seeds give the same log."""
    a, sa = logged_run(tmp_path / "a.log", "--duration", "10", "--iterations", "0")
    b, sb = logged_run(
        tmp_path / "b.log", "--duration", "10", "--iterations", "0", "--seed", "7"
    )
    assert sa["seed"] == 1 and sb["seed"] == 7
    assert a.read_bytes() == b.read_bytes()


def test_quickstep_runs_are_repeatable_and_the_seed_sets_them(tmp_path: Path) -> None:
    args = (
        "--duration",
        "10",
        "--iterations",
        "30",
        "--step",
        "0.004",
        "--control-period",
        "0.004",
    )
    a, sa = logged_run(tmp_path / "a.log", *args)
    b, sb = logged_run(tmp_path / "b.log", *args)
    assert sa["iterations"] == 30 and sa["seed"] == 1
    assert a.read_bytes() == b.read_bytes()
    assert sa["distance_m"] == sb["distance_m"]
    # QuickStep shuffles its constraint rows with ODE's generator, seeded from --seed
    c, sc = logged_run(tmp_path / "c.log", *args, "--seed", "7")
    assert sc["seed"] == 7
    assert c.read_bytes() != a.read_bytes()
