"""The rate study (issue 13 item 5; docs/studies.md "The rate study"): its small version runs
here, through locomata sweep on the default LocalCluster, and must give exactly what the full
study gave for the same runs; bench/rate_study.py's outcomes, table and doc markers."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from bench import rate_study
from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
LOCOMATA = ROOT / ".venv" / "bin" / "locomata"
FULL = ROOT / "studies" / "rate_claim.toml"
SMALL = ROOT / "studies" / "rate_claim_small.toml"

#: The first two profiles of the full study, as its 9,000-run sweep of 2026-12-17 recorded them
#: (build/study-rates/runs.jsonl, classified by rate_study.outcome): hash, gait, controller,
#: outcome.  host_sim is deterministic, so the same runs give the same outcomes.
EXPECTED = [
    ("44647b15da5adbb2", "crawl", "sync", "tipped"),
    ("a5e29fbd8667828b", "crawl", "async", "kept"),
    ("340b6d57f804d8db", "crawl", "async_robust", "kept"),
    ("2f20698663bbc973", "hexapod_wave", "sync", "kept"),
    ("fe521272ea239e8b", "hexapod_wave", "async", "kept"),
    ("0380742a7d5481cd", "hexapod_wave", "async_robust", "kept"),
    ("2f93c44b73b5950f", "hexapod_ripple", "sync", "kept"),
    ("30db73bff5ead23d", "hexapod_ripple", "async", "kept"),
    ("886da7a6d160496c", "hexapod_ripple", "async_robust", "kept"),
    ("0dd97d6979bdf6b0", "crawl", "sync", "fault"),
    ("e387242453dcaf5c", "crawl", "async", "kept"),
    ("e3b925b0aaacc01a", "crawl", "async_robust", "kept"),
    ("0182fd08ed841e6b", "hexapod_wave", "sync", "kept"),
    ("62193f2edfd700dd", "hexapod_wave", "async", "kept"),
    ("92461bf1c6f936f1", "hexapod_wave", "async_robust", "kept"),
    ("55455b03eee7465e", "hexapod_ripple", "sync", "kept"),
    ("9efae8740b686c82", "hexapod_ripple", "async", "kept"),
    ("63cc9936aa494a3e", "hexapod_ripple", "async_robust", "kept"),
]


def dry_run(spec: Path) -> dict[str, Any]:
    p = subprocess.run(
        [str(LOCOMATA), "sweep", str(spec), "--dry-run", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    out: dict[str, Any] = json.loads(p.stdout)
    return out


def test_small_study_is_the_full_study_begun() -> None:
    """Same seed, same keys: the small study's 18 runs are the full study's first 18, and the
    full study is 1,000 profiles x 3 gaits x 3 controllers, every profile walked by all 9."""
    built()
    full, small = dry_run(FULL), dry_run(SMALL)
    assert full["runs"] == full["unique_runs"] == 9000
    assert small["runs"] == 18
    assert [i["hash"] for i in small["items"]] == [
        i["hash"] for i in full["items"][:18]
    ]
    assert [i["hash"] for i in small["items"]] == [e[0] for e in EXPECTED]
    profiles: dict[str, set[tuple[str, str]]] = {}
    for item in full["items"]:
        c = item["columns"]
        profiles.setdefault(c["hip_rate_profile"], set()).add(
            (c["gait"], c["controller"])
        )
        # inside the documented bounds (docs/simulator.md "Rate profiles")
        assert c["hip_rate_profile"].startswith(
            "walk:lo=0.75,hi=1.3,sigma=0.1,dt=2,seed="
        )
        scales = [float(x.split(":")[1]) for x in c["transfer_speed_scale"].split(",")]
        assert len(scales) == (4 if c["machine"] == "quadruped" else 6)
        assert all(0.8 <= s <= 1.2 for s in scales)
    assert len(profiles) == 1000
    assert all(len(cells) == 9 for cells in profiles.values())


def test_small_study_runs_and_matches_the_full_study(tmp_path: Path) -> None:
    """The 18 runs through locomata sweep (LocalCluster, 2 workers): every asynchronous run
    keeps the gait (no wrong sequence, fault, fall, margin <= 0), and every run's outcome is
    the one the full study recorded."""
    built()
    out = tmp_path / "small"
    p = subprocess.run(
        [
            str(LOCOMATA),
            "sweep",
            str(SMALL),
            "-o",
            str(out),
            "--workers",
            "2",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert p.returncode == 0, p.stderr
    records = [
        json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()
    ]
    got = {
        r["hash"]: (
            r["summary"]["gait"],
            r["summary"]["controller"],
            rate_study.outcome(r["summary"]),
        )
        for r in records
    }
    assert got == {h: (g, c, o) for h, g, c, o in EXPECTED}
    check = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "rate_study.py"),
            str(out),
            "--check-async",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert check.returncode == 0, check.stderr
    counts = json.loads(check.stdout)
    assert counts["crawl/async"]["kept"] == 2
    assert (
        counts["crawl/sync"]["runs"] == 2 and counts["crawl/sync"].get("kept", 0) == 0
    )
    assert counts["hexapod_ripple/async_robust"]["wrong_cycles"] == 0


def summary(**kw: Any) -> dict[str, Any]:
    s: dict[str, Any] = {
        "fell": False,
        "faults_walking": 0,
        "faults": [],
        "steady_cycles": 3,
        "matching_cycles": 3,
        "min_stability_margin_m": 0.01,
    }
    s.update(kw)
    return s


@pytest.mark.parametrize(
    ("kw", "want"),
    [
        ({}, "kept"),
        ({"fell": True, "faults_walking": 1}, "fell"),
        ({"faults_walking": 1, "matching_cycles": 1}, "fault"),
        ({"matching_cycles": 2}, "wrong_sequence"),
        ({"steady_cycles": 0, "matching_cycles": 0}, "no_cycle"),
        ({"min_stability_margin_m": 0.0}, "tipped"),
        ({"min_stability_margin_m": -0.2, "matching_cycles": 2}, "wrong_sequence"),
    ],
)
def test_outcome_order(kw: dict[str, Any], want: str) -> None:
    """The first that applies: fell, fault, wrong sequence, no steady cycle, tipped."""
    assert rate_study.outcome(summary(**kw)) == want


def test_table_and_doc_markers(tmp_path: Path) -> None:
    runs = [
        summary(gait="crawl", controller="async", hip_rate_profile="p1"),
        summary(gait="crawl", controller="async", hip_rate_profile="p2"),
        summary(
            gait="crawl",
            controller="sync",
            hip_rate_profile="p1",
            faults_walking=1,
            faults=[{"name": "contact", "walking": True}],
        ),
        summary(
            gait="crawl", controller="sync", hip_rate_profile="p2", matching_cycles=1
        ),
    ]
    text, data = rate_study.table(runs)
    assert text.startswith("4 runs: 2 rate profiles x 2 gait-controller cells.")
    assert (
        "| crawl | sync | 2 | 0 | 0 | 1 | 1 (contact 1) | 0 | 6 (2) | — | 100.0 % |"
        in text
    )
    assert (
        "| crawl | async | 2 | 2 | 0 | 0 | 0 | 0 | 6 (0) | +10.0 mm | 0.0 % |" in text
    )
    assert data["crawl/sync"]["first_faults"] == {"contact": 1}
    doc = tmp_path / "d.md"
    doc.write_text(f"before\n{rate_study.BEGIN}\nold\n{rate_study.END}\nafter\n")
    rate_study.replace_between(doc, text)
    body = doc.read_text()
    assert (
        "old" not in body and body.startswith("before\n") and body.endswith("after\n")
    )
    assert text in body
