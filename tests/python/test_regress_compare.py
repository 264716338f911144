"""tests/regress/compare.py: what it accepts as "unchanged" and what it reports."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

LOG = b"(0000000000.004000) vcan0 181#110075FE00000000\n(0000000000.008000) vcan0 701#05\n"
LOG_EPOCH = b"(1700000000.004000) vcan0 181#110075FE00000000\n(1700000000.008000) vcan0 701#05\n"


def _snap(
    d: Path, log: bytes, summary: dict[str, object], analyze: dict[str, object]
) -> Path:
    d.mkdir()
    (d / "crawl-sync-1.log").write_bytes(log)
    (d / "crawl-sync-1.json").write_text(json.dumps(summary))
    (d / "crawl-sync-1.analyze.json").write_text(json.dumps(analyze))
    (d / "crawl-sync-1.rc").write_text("0\n")
    (d / "theory-convert1.json").write_text(json.dumps({"tau": "12"}))
    return d


def _compare(a: Path, b: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "tests.regress.compare", str(a), str(b), *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )


def test_epoch_shift_and_key_renames_count_as_unchanged(tmp_path: Path) -> None:
    a = _snap(
        tmp_path / "a",
        LOG,
        {"cycle_time_s": 6, "bus_load_pct": 5.5, "wall_time_s": 0.4},
        {"tau": 6.0, "durations": [2.0, 1.0], "t0_s": 0.004},
    )
    b = _snap(
        tmp_path / "b",
        LOG_EPOCH,
        {"tau_s": 6, "bus_load": 0.055, "wall_time_s": 9.9},
        {"tau_s": 6.0, "durations_s": [2.0, 1.0], "t0_s": 1700000000.004},
    )
    (b / "theory-convert1.json").write_text(json.dumps({"tau": 12}))
    r = _compare(a, b)
    assert r.returncode == 0, r.stdout
    assert "epoch shift [1700000000]" in r.stdout


def test_a_changed_frame_and_a_changed_value_are_reported(tmp_path: Path) -> None:
    a = _snap(tmp_path / "a", LOG, {"cycle_time_s": 6}, {"tau": 6.0})
    b = _snap(
        tmp_path / "b",
        LOG_EPOCH.replace(b"701#05", b"701#04"),
        {"tau_s": 6.5},
        {"tau_s": 6.0},
    )
    r = _compare(a, b)
    assert r.returncode == 1
    assert "DIFF: crawl-sync-1.log:2:" in r.stdout
    assert "DIFF: crawl-sync-1.json.tau_s: 6 -> 6.5" in r.stdout


def test_logs_shifted_by_different_epochs_are_reported(tmp_path: Path) -> None:
    a = _snap(tmp_path / "a", LOG, {}, {})
    b = _snap(
        tmp_path / "b",
        LOG_EPOCH.replace(b"(1700000000.008", b"(1700000001.008"),
        {},
        {},
    )
    r = _compare(a, b)
    assert r.returncode == 1
    assert "different epochs" in r.stdout
