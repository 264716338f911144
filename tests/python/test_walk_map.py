"""The map of what walks (bench/walk_map.py, `make walk-map`, docs/simulator.md "What walks"):
the classification of a run by issue 11's walk criteria, the static-support reason of a gait,
and a few of the doc's cells rerun with host_sim (the whole map is a study: `make walk-map`)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from bench import walk_map
from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "simulator.md"

#: cells of the doc rerun here: one of each outcome the map has on the two machines
CELLS = (
    "quadruped/crawl/sync",
    "quadruped/crawl/combinational",
    "quadruped/trot/async",
    "quadruped/rs_walk_diagonal_43/sync",
    "hexapod/hexapod_ripple/combinational",
    "hexapod/hexapod_tripod/sync",
)


def walking(**over: Any) -> dict[str, Any]:
    """A summary that meets every walk criterion, with some keys overridden."""
    s: dict[str, Any] = {
        "fell": False,
        "min_stability_margin_m": 0.021,
        "steady_cycles": 10,
        "matching_cycles": 9,
        "distance_ratio": 0.8,
        "distance_m": 2.39,
        "faults": [],
    }
    s.update(over)
    return s


def cell(summary: dict[str, Any], rc: int = 0, msg: str = "") -> walk_map.Cell:
    return walk_map.Cell("quadruped", "crawl", "sync", summary, rc, msg)


def test_a_run_walks_only_when_it_meets_every_criterion_at_its_limit() -> None:
    # 9 of 10 cycles = 90 %, 80 % of the prediction: both at the limit, so it walks
    c = cell(walking())
    assert c.outcome == "walks" and c.failed_criteria() == []
    assert c.text() == "walks: 2.39 m, margin +21 mm, G 9/10"
    # one cycle fewer, a distance just under 80 %, a margin of 0: each alone fails it
    c = cell(walking(matching_cycles=8))
    assert c.outcome == "no walk"
    assert c.failed_criteria() == ["G = commanded in 8 of 10 cycles"]
    assert cell(walking(distance_ratio=0.7999)).failed_criteria() == [
        "distance 80 % of the prediction"
    ]
    assert cell(walking(min_stability_margin_m=0.0)).failed_criteria() == [
        "margin <= 0"
    ]
    # no steady cycle at all is not "every cycle matched"
    c = cell(walking(steady_cycles=0, matching_cycles=0))
    assert c.failed_criteria() == ["G = commanded in 0 of 0 cycles"]


def test_faults_falls_and_refusals_are_named() -> None:
    fault = {"name": "contact", "leg": 3, "t_s": 1.5678, "walking": True}
    c = cell(
        walking(
            faults=[fault],
            min_stability_margin_m=-0.0913,
            min_stability_margin_row="0010",
            distance_m=0.04,
        )
    )
    assert c.outcome == "safe"
    assert (
        c.text()
        == "safe: contact (leg 3) 1.57 s, margin \u221291 mm in row 0010, 0.04 m"
    )
    # a fault before START (not walking) is not the run's fault
    before = dict(fault, walking=False)
    assert cell(walking(faults=[before])).outcome == "walks"
    c = cell(walking(fell=True, fell_t_s=1.02, faults=[fault]))
    assert c.outcome == "falls"
    assert c.text() == "falls 1.02 s, after contact (leg 3) 1.57 s"
    c = cell({}, 2, "host_sim: gait 'trot' refused: row 0 0110 has 2 feet down; ...\n")
    assert c.outcome == "refused"
    assert c.text() == "refused: 2 feet down in a row"
    c = cell(
        {},
        2,
        "host_sim: --controller combinational refuses gait 'crawl': it is not Markov",
    )
    assert c.text() == "refused: not Markov"
    assert cell({}, 1, "boom").outcome == "error"


def test_the_static_support_reason_counts_the_feet_of_the_worst_row() -> None:
    crawl = {"matrix": ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]}
    assert walk_map.fewest_feet(crawl) == (3, "0001")
    assert walk_map.why(crawl) == "at least 3 feet down in every row (row 0001: 3)"
    trot = {"matrix": ["0110", "1001"]}
    assert walk_map.why(trot).startswith("row 0110: 2 feet down, no support polygon")
    run = {"matrix": ["0111", "1111", "1101", "1111"]}
    assert walk_map.why(run).startswith("row 1111: no foot down")
    tripod = {"matrix": ["011001", "100110"]}
    assert walk_map.fewest_feet(tripod) == (3, "011001")


def test_the_doc_section_reads_back_cell_by_cell() -> None:
    text = DOC.read_text(encoding="utf-8")
    cells = walk_map.doc_cells(text)
    machines = {k.split("/")[0] for k in cells}
    assert machines == {"quadruped", "hexapod"}
    # every catalog gait of each machine, under every controller
    for m in machines:
        legs = walk_map.machine_legs(m)
        for g in walk_map.catalog_gaits(legs):
            for c in walk_map.CONTROLLERS:
                assert f"{m}/{g['name']}/{c}" in cells
    assert cells["quadruped/crawl/sync"].startswith("walks: ")


def run_map(*args: str) -> subprocess.CompletedProcess[str]:
    built()
    return subprocess.run(
        [sys.executable, str(ROOT / "bench" / "walk_map.py"), *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )


def test_a_few_cells_of_the_doc_are_what_host_sim_does_today() -> None:
    args = ["--check", str(DOC)]
    for c in CELLS:
        args += ["--cell", c]
    proc = run_map(*args)
    assert proc.returncode == 0, proc.stderr
    assert f"{len(CELLS)} of {len(CELLS)} cells as the doc says" in proc.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--cell", "quadruped/nosuch/sync"], "--cell quadruped/nosuch/sync: no such"),
        (["--duration", "0"], "--duration must be > 0"),
        (["--jobs", "0"], "--jobs must be >= 1"),
        (["--machine", "nosuch"], "machine 'nosuch'"),
    ],
)
def test_bad_arguments_are_named(args: list[str], message: str) -> None:
    proc = run_map(*args)
    assert proc.returncode in (1, 2) and message in proc.stderr
    assert "Traceback" not in proc.stderr
