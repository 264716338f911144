"""End to end: host_sim walks the crawl, logs every frame (candump -l), analyze recovers Fig. 1.

`make test` builds the simulator; this module builds it too (``make sim``) when it runs on
its own, and fails — it does not skip — when the simulator cannot be built or run.

Tolerance (stated in docs/tools.md).  Commanded rows (CTRL_STATUS): Fig. 1's G and t in the
ratio 2:1:2:1:2:1:2:1 to the microsecond.  Feet (LEG_FB contact): Fig. 1's G exactly; each
row's duration, in units of tau/12, within 0.35 of 2:1:2:1:2:1:2:1 — the foot switches see
the physical foot, which is off the ground for the commanded transfer row plus the knee's
raise and lower (about 0.14 s in this model at tau = 6 s, i.e. 1.7:1.3 rather than 2:1);
every support row plus the transfer row after it lasts tau/4 within 2 %, and the phases are
Fig. 1's 1/2, 3/4, 1/4 within 0.01 (the legs keep the crawl's timing exactly).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest
from locomata import cli

from tests.python.host_sim_binary import logged_run

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "build" / "host_sim" / "host_sim"
FIG1 = ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]
RATIO = [2, 1, 2, 1, 2, 1, 2, 1]
TOLERANCE_UNITS = 0.35


@pytest.fixture(scope="module")
def host_sim() -> Path:
    done = subprocess.run(
        ["make", "-C", str(ROOT), "sim"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, f"make sim failed:\n{done.stdout}\n{done.stderr}"
    assert HOST_SIM.exists()
    return HOST_SIM


@pytest.fixture(scope="module")
def crawl(
    host_sim: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict[str, Any]]:
    del host_sim  # built by its fixture
    return logged_run(
        tmp_path_factory.mktemp("sim") / "crawl.log",
        "--gait",
        "crawl",
        "--duration",
        "60",
    )


def analyze(
    capsys: pytest.CaptureFixture[str], *argv: str, ok: bool = True
) -> dict[str, Any]:
    status = cli.main(["analyze", "--json", *argv])
    out, err = capsys.readouterr()
    if ok:
        assert status == 0, err + out[-3000:]
    result: dict[str, Any] = json.loads(out)
    return result


def units(r: dict[str, Any]) -> list[float]:
    return [t / (r["tau_s"] / 12) for t in r["durations_s"]]


def test_the_commanded_rows_are_fig1_exactly(
    crawl: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    log, summary = crawl
    r = analyze(capsys, "--source", "command", str(log))
    assert r["matrix"] == FIG1
    assert units(r) == pytest.approx(RATIO, abs=1e-4)
    assert r["tau_s"] == pytest.approx(summary["tau_s"], abs=1e-6)
    assert r["durations_s"] == pytest.approx(summary["commanded_durations_s"], abs=1e-6)


def test_the_hip_bits_of_the_simulated_crawl_give_fig1(
    crawl: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = crawl
    r = analyze(capsys, "--source", "hbits", str(log))
    assert r["matrix"] == FIG1
    assert r["phi"] == pytest.approx([0.5, 0.75, 0.25], abs=0.01)


def test_both_readers_agree_on_the_simulator_log(
    crawl: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = crawl
    for source in ("contact", "command", "hbits"):
        a = analyze(capsys, "--source", source, str(log), ok=False)
        b = analyze(
            capsys, "--source", source, "--reader", "python-can", str(log), ok=False
        )
        assert a["reader"] == "fast" and b["reader"] == "python-can"
        assert {**a, "reader": None} == {**b, "reader": None}
    assert {**a, "reader": None} == {**b, "reader": None}


def test_the_feet_of_the_simulated_crawl_give_fig1(
    crawl: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    log, summary = crawl
    r = analyze(capsys, str(log))
    assert r["matrix"] == FIG1
    assert "crawl" in r["nearest"]["same_matrix_names"]
    for got, want in zip(units(r), RATIO, strict=True):
        assert abs(got - want) <= TOLERANCE_UNITS, units(r)
    d = r["durations_s"]
    for i in range(0, 8, 2):
        assert d[i] + d[i + 1] == pytest.approx(r["tau_s"] / 4, rel=0.02), d
    assert r["phi"] == pytest.approx([0.5, 0.75, 0.25], abs=0.01)
    assert r["stats"]["tau_s"]["std"] < 0.05
    assert r["cycles"] >= int(60 / summary["tau_s"]) - 2  # all but the partial ends
    assert r["lost_frames"]["1"]["missing"] == 0
    # The simulator's own reconstruction agrees.
    assert summary["observed_matrix"] == FIG1
    assert summary["observed_matches_commanded"] is True


def test_the_simulated_crawl_draws(
    crawl: tuple[Path, dict[str, Any]],
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    log, _ = crawl
    out = tmp_path / "crawl.png"
    assert cli.main(["diagram", str(log), "-o", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["matrix"] == FIG1 and out.stat().st_size > 20000
    assert info["point"][0] == pytest.approx(11 / 12, abs=0.03)
