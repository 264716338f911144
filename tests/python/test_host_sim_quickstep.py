"""host_sim's `--iterations N` (ODE's iterative QuickStep instead of the direct dWorldStep),
issue 12 item 1.

ODE 0.16's QuickStep starts every step from zero constraint forces; on these machines (a 3 kg
torso on 50-80 g links, support legs near their torque limits) it does not converge.  With the
armature the model gives the links under QuickStep (inertia x20 thigh, x2 shank, sim_model.c)
it held the hexapod's gaits at 30 iterations, until the hexapod's locked knees got their 5 N m
brake (the tripod's middle knee carries 3.0 N m, more than its 2.5 N m motor): since then it
holds only the quadruped's synchronous crawl (50 iterations) and the hexapod's synchronous
ripple (30) like dWorldStep, and stops the other hexapod gaits with hip_angle faults.  So the
option is out of --help (issue 12: "take the option out of the help") and host_sim warns when
it is used; docs/simulator.md ("Solver, step and speed") has the measurements.  These tests
check exactly that, at a 4 ms step and tick: the help does not offer it, its use warns, the two
walks it holds are within issue 12's bound of dWorldStep at the same step (distance and every
observed row within 5 %, margin within 2 mm, the same matrix, no fault), the tripod and the
asynchronous crawl are not, and QuickStep runs stay repeatable (the seed sets its constraint
order)."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built, logged_run, summary

#: issue 12's bound
DISTANCE = 0.05
ROW = 0.05
MARGIN_M = 0.002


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


def test_help_does_not_offer_quickstep_and_using_it_warns() -> None:
    text = subprocess.run(
        [str(built()), "--help"], capture_output=True, text=True, check=True
    ).stdout
    assert "--iterations" not in text and "QuickStep" not in text
    done = subprocess.run(
        [str(built()), "--no-progress", "--duration", "0", "--iterations", "30"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0
    assert (
        "warning: --iterations 30 (QuickStep) does not hold most walking gaits"
        in done.stderr
    )
    quiet = subprocess.run(
        [str(built()), "--no-progress", "--duration", "0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert "warning" not in quiet.stderr


@pytest.mark.parametrize(
    ("machine", "gait", "iterations"),
    [
        # 30 iterations: crawl distance +4.3 %, margin -2.5 mm (out of the bound); 50: +2.5 %,
        # -1.4 mm
        ("quadruped", "crawl", "50"),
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


def test_quickstep_stops_the_hexapod_tripod_since_the_knee_brake() -> None:
    args = ("--machine", "hexapod", "--gait", "hexapod_tripod", "--duration", "20")
    args += ("--step", "0.004", "--control-period", "0.004")
    direct = summary(*args, "--iterations", "0")
    assert differences(direct, direct) == []
    for n in ("30", "50"):
        quick = summary(*args, "--iterations", n)
        assert "hip_angle" in {f["name"] for f in quick["faults"]}, n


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
