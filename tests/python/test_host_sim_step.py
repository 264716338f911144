"""host_sim's physics step and control period (issue 12; docs/simulator.md "Solver, step and
speed" and "Control period"):

- ``--control-period`` is the firmware's and the bus's tick: its documented default splits
  ``--step`` into the fewest equal whole-microsecond ticks of at most 2 ms, an explicit value
  must divide the step, and the frames on the bus fall on that tick's grid;
- the locked joints' hold loop is step-independent: at 12 ms (where the plain loop
  -g (angle - held) with g = 200/s overshoots, g h = 2.4) the crawl still walks;
- the default run is within issue 12's bounds of the 0.5 ms direct-solver reference (a
  representative part of ``make bench-step``, which runs every walking cell for 60 s).
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built, logged_run, summary

FRAME_TIME = re.compile(r"^\((\d+)\.(\d{6})\) ")


def help_text() -> str:
    return subprocess.run(
        [str(built()), "--help"], capture_output=True, text=True, check=True
    ).stdout


@pytest.mark.parametrize(
    ("step", "period"),
    [
        ("0.0005", 0.0005),  # finer than 2 ms: one tick per step
        ("0.002", 0.002),
        ("0.003", 0.0015),  # two ticks
        ("0.004", 0.002),
        ("0.007", 0.00175),  # four ticks of 1750 us
        ("0.008", 0.002),
        ("0.012", 0.002),  # six ticks
    ],
)
def test_the_default_control_period_splits_the_step_into_ticks_of_at_most_2_ms(
    step: str, period: float
) -> None:
    s = summary("--step", step, "--duration", "0")
    assert s["step_s"] == float(step)
    assert s["control_period_s"] == pytest.approx(period, abs=1e-12)


def test_help_states_the_control_period_default_this_test_checks() -> None:
    text = " ".join(help_text().split())
    assert "--control-period SECONDS" in text
    assert (
        "(default: --step split into the fewest equal ticks of at most 0.002 s)" in text
    )


MACHINES = Path(__file__).resolve().parents[2] / "machines"


@pytest.mark.parametrize(
    ("machine", "step"), [("quadruped", 0.010), ("hexapod", 0.008)]
)
def test_the_default_step_is_the_machine_descriptions_as_help_says(
    machine: str, step: float
) -> None:
    text = " ".join(help_text().split())
    assert (
        "(default: the machine description's sim_step_s, 0.01 s for the quadruped, "
        "0.008 s for the hexapod)" in text
    )
    assert json.loads((MACHINES / f"{machine}.json").read_text())["sim_step_s"] == step
    s = summary("--machine", machine, "--duration", "0")
    assert s["step_s"] == step and s["control_period_s"] == 0.002
    # and an explicit --step wins over the description
    assert (
        summary("--machine", machine, "--duration", "0", "--step", "0.004")["step_s"]
        == 0.004
    )


def test_a_machine_file_with_a_step_out_of_range_is_a_usage_error(
    tmp_path: Path,
) -> None:
    d = json.loads((MACHINES / "quadruped.json").read_text())
    d["sim_step_s"] = 0.05
    f = tmp_path / "m.json"

    def refused(description: dict[str, Any]) -> str:
        f.write_text(json.dumps(description))
        done = subprocess.run(
            [str(built()), "--no-progress", "--machine", str(f), "--duration", "0"],
            capture_output=True,
            text=True,
            check=False,
        )
        assert done.returncode == 2
        return done.stderr

    assert "sim_step_s 0.05 is outside --step's range 0.0001..0.02" in refused(d)
    del d["sim_step_s"]
    assert "sim_step_s" in refused(d)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--step", "0.008", "--control-period", "0.003"],
            "does not divide --step 0.008 s",
        ),
        (
            ["--step", "0.004", "--control-period", "0.008"],
            "does not divide --step 0.004 s",
        ),
        (["--control-period", "0.00000001"], "--control-period"),
        (["--control-period", "x"], "--control-period"),
    ],
)
def test_a_control_period_that_does_not_divide_the_step_is_a_usage_error(
    args: list[str], message: str
) -> None:
    done = subprocess.run(
        [str(built()), "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert message in done.stderr


def frame_times_us(log: Path) -> list[int]:
    out = []
    for line in log.read_text().splitlines():
        m = FRAME_TIME.match(line)
        assert m, line
        out.append(int(m.group(1)) * 1_000_000 + int(m.group(2)))
    return out


@pytest.mark.parametrize("period_us", [2000, 8000])
def test_frames_go_out_on_the_control_period_grid(
    tmp_path: Path, period_us: int
) -> None:
    # the nodes send only when they tick: every frame's time is a whole number of ticks
    log, s = logged_run(
        tmp_path / "run.log",
        "--step",
        "0.008",
        "--control-period",
        f"{period_us / 1e6:g}",
        "--duration",
        "3",
    )
    assert s["control_period_s"] == period_us / 1e6
    times = frame_times_us(log)
    assert times and all(t % period_us == 0 for t in times)
    if period_us < 8000:
        # and some fall between physics steps (the firmware ticks inside a step)
        assert any(t % 8000 != 0 for t in times)


def test_the_bare_replay_reproduces_a_run_with_several_ticks_per_step() -> None:
    s = summary("--step", "0.012", "--duration", "10", "--bench")
    assert s["control_period_s"] == 0.002
    assert s["bench"]["replay_reproduces_run"] is True
    assert s["bench"]["steps"] == pytest.approx((10 + s["settle_s"]) / 0.012, abs=2)


def test_the_crawl_walks_at_12_ms_where_the_plain_hold_loop_diverged() -> None:
    # g h = 200/s x 12 ms = 2.4: the plain loop v = -g (angle - held) multiplies the error by
    # 1 - g h = -1.4 each step; discretised exactly (1 - exp(-g h) per step) it settles
    s = summary("--step", "0.012", "--control-period", "0.012", "--duration", "20")
    assert s["faults_total"] == 0
    assert s["observed_matches_commanded"] is True
    assert s["distance_m"] > 1.5


@pytest.mark.parametrize(
    "cell", [("quadruped", "crawl"), ("hexapod", "hexapod_ripple")], ids=lambda c: c[1]
)
def test_the_default_run_is_within_issue_12s_bounds_of_the_half_millisecond_reference(
    cell: tuple[str, str],
) -> None:
    machine, gait = cell
    base = ["--machine", machine, "--gait", gait, "--duration", "20"]
    ref = summary(
        *base, "--step", "0.0005", "--iterations", "0", "--control-period", "0.0005"
    )
    run = summary(*base)
    assert run["observed_matrix"] == ref["observed_matrix"]
    assert run["faults_total"] == 0 and ref["faults_total"] == 0
    assert run["distance_m"] == pytest.approx(ref["distance_m"], rel=0.05)
    for got, want in zip(
        run["observed_durations_s"], ref["observed_durations_s"], strict=True
    ):
        assert got == pytest.approx(want, rel=0.05)
    assert run["min_stability_margin_m"] == pytest.approx(
        ref["min_stability_margin_m"], abs=0.002
    )
