"""tests/vcan/host/check_vcan.py: the host-side checks of `make test-vcan` catch what they claim."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from tests.vcan.host import check_vcan as check_vcan_module

FIG1 = ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]


@pytest.fixture(scope="module")
def check() -> ModuleType:
    return check_vcan_module


def candump_lines(frames: list[str], t0: float = 1700000000.0) -> str:
    return "".join(f"({t0 + i * 0.002:.6f}) vcan0 {f}\n" for i, f in enumerate(frames))


SENT = [
    "123#DEADBEEF",
    "000#",
    "7FF#0102030405060708",
    "1ABCDEF0#CAFE",
    "321#R",
    "42A#0011",
]


def pycan_dir(
    tmp_path: Path, dump: list[str], record: list[str], sent: int = 6
) -> Path:
    folder = tmp_path / "pycan"
    folder.mkdir()
    (folder / "candump-2026-12-12_120000.log").write_text(candump_lines(dump))
    (folder / "locomata-record.log").write_text(candump_lines(record))
    (folder / "sent-count").write_text(f"{sent}\n")
    return tmp_path


def test_identical_captures_pass(check: ModuleType, tmp_path: Path) -> None:
    lines = check.check_pycan(str(pycan_dir(tmp_path, SENT, SENT)))
    assert "both hold the 6 frames sent" in lines[0]


def test_a_frame_python_can_lost_is_reported(check: ModuleType, tmp_path: Path) -> None:
    out = pycan_dir(tmp_path, SENT, SENT[:-1])
    with pytest.raises(
        check.CheckError, match="locomata record captured 5 frames, 6 were sent"
    ):
        check.check_pycan(str(out))


def test_different_data_names_the_frame(check: ModuleType, tmp_path: Path) -> None:
    out = pycan_dir(tmp_path, SENT, [*SENT[:-1], "42A#0012"])
    with pytest.raises(
        check.CheckError, match="frame 6: candump has 42A#0011, .* 42A#0012"
    ):
        check.check_pycan(str(out))


def test_candump_missing_frames_is_reported(check: ModuleType, tmp_path: Path) -> None:
    out = pycan_dir(tmp_path, SENT, SENT, sent=7)
    with pytest.raises(
        check.CheckError, match="candump captured 6 frames, 7 were sent"
    ):
        check.check_pycan(str(out))


def test_cansend_frames_must_come_first_as_sent(
    check: ModuleType, tmp_path: Path
) -> None:
    swapped = [SENT[1], SENT[0], *SENT[2:]]
    out = pycan_dir(tmp_path, swapped, swapped)
    with pytest.raises(check.CheckError, match="first frames"):
        check.check_pycan(str(out))


def analysis(
    rows: list[str], durations: list[float], phi: list[float]
) -> dict[str, Any]:
    return {
        "matrix": rows,
        "durations_s": durations,
        "tau_s": sum(durations),
        "phi": phi,
        "cycles": 2,
        "name": "crawl",
        "nearest": {"same_matrix_names": ["crawl", "rs_walk_lateral_43"]},
    }


@pytest.fixture
def crawl_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "crawl"
    folder.mkdir()
    (folder / "candump-2026-12-12_120000.log").write_text("")
    (folder / "controller.json").write_text(
        json.dumps({"faults": [], "faults_total": 0, "faults_walking": 0, "frames": 10})
    )
    (folder / "plant.json").write_text(
        json.dumps(
            {"fell": False, "distance_m": 1.0, "machine": "quadruped", "legs": 4}
        )
    )
    return tmp_path


def fake_analyze(
    monkeypatch: pytest.MonkeyPatch,
    check: ModuleType,
    contact: dict[str, Any],
    command: dict[str, Any] | None = None,
) -> None:
    """``analyze`` answering ``contact`` for the feet and ``command`` (default: Fig. 1's
    crawl exactly) for the controller's rows."""
    if command is None:
        command = analysis(FIG1, [0.5, 0.25] * 4, [0.5, 0.75, 0.25])
    monkeypatch.setattr(
        check,
        "analyze",
        lambda _dump, source: command if source == "command" else contact,
    )


def test_the_crawl_from_both_sources_passes(
    check: ModuleType, crawl_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # What the VM measured (docs/vcan.md): rows in twelfths of tau = 6 s.
    twelfths = [1.78, 1.24, 1.76, 1.22, 1.78, 1.24, 1.76, 1.22]
    feet = [u * 6.0 / 12 for u in twelfths]
    fake_analyze(monkeypatch, check, analysis(FIG1, feet, [0.501, 0.752, 0.252]))
    lines = check.check_crawl(str(crawl_dir))
    assert len(lines) == 3 and "--source contact" in lines[2]


def test_feet_off_the_crawl_fail(
    check: ModuleType, crawl_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rows = ["0000", "0001", "0000", "1000", "0000", "0010", "0000", "0100"]
    fake_analyze(monkeypatch, check, analysis(rows, [0.5, 0.25] * 4, [0.5, 0.75, 0.25]))
    with pytest.raises(check.CheckError, match="--source contact.*not Fig. 1's crawl"):
        check.check_crawl(str(crawl_dir))


def test_feet_too_far_from_two_to_one_fail(
    check: ModuleType, crawl_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fake_analyze(monkeypatch, check, analysis(FIG1, [0.3, 0.45] * 4, [0.5, 0.75, 0.25]))
    with pytest.raises(
        check.CheckError, match=r"row 1 .* lasts 1.20 ticks \(1/12 of the cycle\)"
    ):
        check.check_crawl(str(crawl_dir))


def controller(faults: list[dict[str, Any]], clears: int = 0) -> str:
    walking = sum(1 for f in faults if f["walking"])
    return json.dumps(
        {
            "faults": faults,
            "faults_total": len(faults),
            "faults_walking": walking,
            "operator_clear_faults": clears,
            "frames": 10,
        }
    )


def timeout(leg: int, walking: bool) -> dict[str, Any]:
    return {"name": "command_timeout", "leg": leg, "node": leg, "walking": walking}


def test_controller_faults_while_walking_fail(
    check: ModuleType, crawl_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fake_analyze(monkeypatch, check, analysis(FIG1, [0.5, 0.25] * 4, [0.5, 0.75, 0.25]))
    ctrl = crawl_dir / "crawl" / "controller.json"
    for faults in (
        [{"name": "feedback_timeout", "leg": 2, "walking": True}],
        [timeout(2, False), timeout(3, True)],
    ):
        ctrl.write_text(controller(faults, clears=1))
        with pytest.raises(check.CheckError, match="faults over vcan0 while walking"):
            check.check_crawl(str(crawl_dir))


def test_start_order_timeouts_before_start_pass_when_cleared(
    check: ModuleType, crawl_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # What a slow VM can show: the plant's legs time out (100 ms without commands) just as
    # the controller starts; the controller goes safe, the operator clears it, it walks.
    fake_analyze(monkeypatch, check, analysis(FIG1, [0.5, 0.25] * 4, [0.5, 0.75, 0.25]))
    ctrl = crawl_dir / "crawl" / "controller.json"
    ctrl.write_text(controller([timeout(2, False), timeout(3, False)], clears=1))
    lines = check.check_crawl(str(crawl_dir))
    assert (
        "before START: 2 command_timeout of legs 2,3 (the plant ran first)" in lines[0]
    )
    ctrl.write_text(controller([timeout(2, False)], clears=0))
    with pytest.raises(check.CheckError, match="never cleared"):
        check.check_crawl(str(crawl_dir))
    ctrl.write_text(
        controller([{"name": "feedback_timeout", "leg": 1, "walking": False}], clears=1)
    )
    with pytest.raises(check.CheckError, match="before START"):
        check.check_crawl(str(crawl_dir))


def fake_host_sim(tmp_path: Path, message: str, status: int) -> str:
    script = tmp_path / "host_sim"
    script.write_text(f"#!/bin/sh\necho '{message}' >&2\nexit {status}\n")
    script.chmod(0o755)
    return str(script)


def test_nocan_accepts_a_clear_refusal(
    check: ModuleType, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(check, "kernel_has_can", lambda: False)
    sim = fake_host_sim(
        tmp_path, "host_sim: --can vcan0: this kernel has no SocketCAN support", 1
    )
    assert len(check.check_nocan(sim)) == 3


@pytest.mark.parametrize(
    ("message", "status", "complaint"),
    [
        (
            "host_sim: --can vcan0: this kernel has no SocketCAN support",
            139,
            "exit status 139",
        ),
        ("Segmentation fault", 1, "unclear message"),
    ],
)
def test_nocan_rejects_a_crash_or_an_unclear_message(
    check: ModuleType,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    message: str,
    status: int,
    complaint: str,
) -> None:
    monkeypatch.setattr(check, "kernel_has_can", lambda: False)
    with pytest.raises(check.CheckError, match=complaint):
        check.check_nocan(fake_host_sim(tmp_path, message, status))


#: the catalog's hexapod ripple, as the check reads it (tools/locomata/data/catalog.json)
_CATALOG = json.loads(
    (
        Path(__file__).resolve().parents[2] / "tools/locomata/data/catalog.json"
    ).read_text(encoding="utf-8")
)
_RIPPLE = next(g for g in _CATALOG["gaits"] if g["name"] == "hexapod_ripple")
RIPPLE: list[str] = _RIPPLE["matrix"]
RIPPLE_PHI = [float(Fraction(p)) for p in _RIPPLE["phi"]]


@pytest.fixture
def hexapod_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "hexapod"
    folder.mkdir()
    (folder / "candump-2026-12-17_120000.log").write_text("")
    (folder / "controller.json").write_text(controller([]))
    (folder / "plant.json").write_text(
        json.dumps({"fell": False, "distance_m": 1.26, "machine": "hexapod", "legs": 6})
    )
    return tmp_path


def ripple(durations: list[float], phi: list[float]) -> dict[str, Any]:
    a = analysis(RIPPLE, durations, phi)
    a["name"] = "hexapod_ripple"
    a["nearest"] = {"same_matrix_names": ["hexapod_ripple"]}
    return a


def fake_ripple(
    monkeypatch: pytest.MonkeyPatch, check: ModuleType, contact: dict[str, Any]
) -> None:
    fake_analyze(monkeypatch, check, contact, ripple([0.5] * 12, RIPPLE_PHI))


def test_the_hexapod_ripple_from_both_sources_passes(
    check: ModuleType, hexapod_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # What the VM measured (docs/vcan.md): rows in ticks of tau/12 = 0.5 s.
    ticks = [0.69, 1.37, 0.63, 1.35, 0.65, 1.33, 0.67, 1.38, 0.62, 1.37, 0.63, 1.31]
    feet = [u * 0.5 for u in ticks]
    fake_ripple(monkeypatch, check, ripple(feet, [0.501, 0.672, 0.172, 0.337, 0.838]))
    lines = check.check_hexapod(str(hexapod_dir))
    assert len(lines) == 3 and "(hexapod, 6 legs)" in lines[0]
    assert "hexapod --source contact: G = 000100," in lines[2]


def test_the_hexapod_check_wants_six_legs_and_the_ripples_rows(
    check: ModuleType, hexapod_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fake_ripple(monkeypatch, check, ripple([0.5] * 12, RIPPLE_PHI))
    plant = hexapod_dir / "hexapod" / "plant.json"
    plant.write_text(json.dumps({"fell": False, "distance_m": 1.0, "legs": 4}))
    with pytest.raises(
        check.CheckError, match="plant.json: 4 legs, hexapod_ripple has 6"
    ):
        check.check_hexapod(str(hexapod_dir))
    plant.write_text(json.dumps({"fell": False, "distance_m": 1.0, "legs": 6}))
    # a row 0.42 ticks long among the feet: beyond the 0.45 tolerance
    feet = [0.5] * 12
    feet[3] = 0.5 * 0.4
    fake_ripple(monkeypatch, check, ripple(feet, RIPPLE_PHI))
    with pytest.raises(check.CheckError, match=r"row 4 \(010010\) lasts 0.42 ticks"):
        check.check_hexapod(str(hexapod_dir))
