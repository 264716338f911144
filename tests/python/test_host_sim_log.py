"""host_sim's candump log carries a real epoch (issue 9): timestamps are --log-epoch (default
1700000000 s) + simulation time, so can-utils' log2asc converts a log with one date banner and
no shifted times (at epoch 0 log2asc took tv_sec == 0 for "no start yet", wrote a date banner
for every frame of the first second and shifted every later time by -1 s), and `locomata
analyze` of the .asc gives the result it gives for the .log."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from locomata import cli

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"
LINE = re.compile(r"^\((\d{10})\.(\d{6})\) vcan0 ([0-9A-F]{3})#([0-9A-F]*)$")


def sim(log: Path, *args: str) -> dict[str, Any]:
    proc = subprocess.run(
        [str(built()), "--no-progress", "--json", "--log", str(log), *args],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    data: dict[str, Any] = json.loads(proc.stdout)
    return data


def frames(log: Path) -> list[tuple[int, str, str]]:
    """(time in us, id, data) of every line; every line must be a candump -l line."""
    out = []
    for line in log.read_text().splitlines():
        m = LINE.match(line)
        assert m, line
        out.append((int(m[1]) * 1_000_000 + int(m[2]), m[3], m[4]))
    return out


@cache
def crawl_log(tmp: str, epoch: str | None) -> tuple[Path, dict[str, Any]]:
    log = Path(tmp) / f"crawl-{epoch}.log"
    args = ["--duration", "30"] + (["--log-epoch", epoch] if epoch is not None else [])
    return log, sim(log, *args)


@pytest.fixture(scope="module")
def tmp(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(tmp_path_factory.mktemp("log"))


def test_timestamps_are_the_default_epoch_plus_simulation_time(tmp: str) -> None:
    log, s = crawl_log(tmp, None)
    assert s["log_epoch_s"] == 1_700_000_000
    f = frames(log)
    assert len(f) == s["frames"]
    # the first frames go out at the first control tick (2 ms: the default 10 ms step in five
    # ticks), the last in the last one
    assert s["control_period_s"] == 0.002
    assert f[0][0] == 1_700_000_000 * 1_000_000 + 2_000
    # the last within the last physics step (each physics step has frames; its last ticks
    # may have none)
    end = 1_700_000_000 * 1_000_000 + round(s["sim_total_s"] * 1e6)
    assert end - round(s["step_s"] * 1e6) < f[-1][0] <= end


@pytest.mark.parametrize("epoch", ["0", "1234567890", "9000000000"])
def test_log_epoch_shifts_the_seconds_and_changes_nothing_else(
    tmp: str, epoch: str
) -> None:
    default, _ = crawl_log(tmp, None)
    shifted, _ = crawl_log(tmp, epoch)
    shift = (int(epoch) - 1_700_000_000) * 1_000_000
    assert [(t + shift, i, d) for t, i, d in frames(default)] == frames(shifted)


@pytest.mark.parametrize("value", ["-1", "1.5", "soon", "9000000001", "+5"])
def test_a_bad_log_epoch_is_a_usage_error(value: str) -> None:
    proc = subprocess.run(
        [str(built()), "--log-epoch", value, "--duration", "1"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert (
        f"--log-epoch: '{value}' is not a whole number of seconds 0..9000000000"
        in proc.stderr
    )


def log2asc(log: Path, asc: Path) -> str:
    exe = shutil.which("log2asc")
    assert exe, "can-utils' log2asc is not installed (make deps installs can-utils)"
    subprocess.run([exe, "-I", str(log), "-O", str(asc), "vcan0"], check=True)
    return asc.read_text()


def test_log2asc_converts_the_log_with_one_banner_and_unshifted_times(tmp: str) -> None:
    log, s = crawl_log(tmp, None)
    text = log2asc(log, Path(tmp) / "crawl.asc")
    assert text.count("date ") == 1  # the header's only: none per frame
    assert text.startswith("date Tue Nov 14 22:13:20 2023\n")
    rx = [line.split() for line in text.splitlines() if " Rx " in line]
    f = frames(log)
    assert len(rx) == len(f) == s["frames"]
    # log2asc writes times relative to the first frame: every one is the log's minus the first
    t0 = f[0][0]
    for (t, frame_id, data), r in zip(f, rx, strict=True):
        assert round(float(r[0]) * 1e6) == t - t0
        assert r[2] == frame_id.lstrip("0") or r[2] == frame_id
        assert "".join(r[6:]) == data


def analyze(capsys: pytest.CaptureFixture[str], path: Path) -> dict[str, Any]:
    status = cli.main(["analyze", "--json", str(path)])
    out, err = capsys.readouterr()
    assert status == 0, err
    result: dict[str, Any] = json.loads(out)
    return result


def test_analyze_of_the_asc_is_analyze_of_the_log(
    tmp: str, capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = crawl_log(tmp, None)
    asc = Path(tmp) / "crawl-analyze.asc"
    log2asc(log, asc)
    a, b = analyze(capsys, log), analyze(capsys, asc)
    # what differs is the reader and where time 0 is: log2asc keeps the start as a date
    # banner of whole seconds and writes times relative to the first frame, and python-can's
    # ASC reader returns those relative times; every measured quantity is the same
    assert a["t0_s"] == pytest.approx(1_700_000_000.002)
    assert b["t0_s"] == 0.0
    assert {k for k in a if a[k] != b.get(k)} <= {"reader", "file", "input", "t0_s"}
    assert a["cycles"] == b["cycles"] > 0
