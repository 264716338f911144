"""scripts/stm32f0_config.py writes the STM32F042 configuration page byte for byte as the
contract (firmware/port/stm32f0/config_page.h) says, and refuses bad values clearly.  The
expected pages are the ones tests/unit/test_stm32f0_config.c feeds the firmware's parser, so
what the script writes is what the node accepts."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "stm32f0_config.py"


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        capture_output=True,
        text=True,
        check=False,
    )


def test_defaults_are_gait_0_no_support_check_1000_us(tmp_path: Path) -> None:
    out = tmp_path / "cfg.bin"
    r = run("-o", str(out))
    assert r.returncode == 0, r.stderr
    # magic "LMCF", version 1, gait 0, min support 0, reserved 0, 1000 us, crc 0x564279C8
    assert out.read_bytes() == bytes.fromhex("4c4d434601000000e8030000c8794256")
    assert "st-flash write" in r.stdout and "0x08007C00" in r.stdout


def test_slow_trot_by_name_and_by_id_give_the_same_page(tmp_path: Path) -> None:
    # gait 2, min support 2, reserved 0, 5000 us, crc 0xAB159D99
    want = bytes.fromhex("4c4d43460102020088130000999d15ab")
    for spec in ("slow_trot", "2"):
        out = tmp_path / f"{spec}.bin"
        r = run(
            "-o",
            str(out),
            "--gait",
            spec,
            "--min-support-legs",
            "2",
            "--step-period-us",
            "5000",
        )
        assert r.returncode == 0, r.stderr
        assert out.read_bytes() == want


def test_json_describes_the_page(tmp_path: Path) -> None:
    out = tmp_path / "cfg.bin"
    r = run(
        "-o",
        str(out),
        "--gait",
        "hexapod_tripod",
        "--step-period-us",
        "20000",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert (
        info["gait"] == "hexapod_tripod" and info["gait_id"] == 25 and info["legs"] == 6
    )
    assert info["step_period_us"] == 20000 and info["address"] == "0x08007C00"
    data = out.read_bytes()
    assert info["bytes"] == data.hex() and len(data) == 16
    assert data[5] == 25 and int.from_bytes(data[8:12], "little") == 20000


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--gait", "gallop"], "--gait 'gallop': no catalog gait of that name"),
        (
            ["--gait", "26"],
            "--gait 26: no gait with that id (the catalog has ids 0..25)",
        ),
        (
            ["--step-period-us", "1500"],
            "--step-period-us 1500: must be a multiple of 1000",
        ),
        (["--step-period-us", "0"], "--step-period-us 0: must be a multiple of 1000"),
        (["--step-period-us", "21000"], "in 1000..20000"),
        (["--min-support-legs", "9"], "--min-support-legs 9: must be 0..8"),
        (["--min-support-legs", "-1"], "--min-support-legs -1: must be 0..8"),
        # the crawl lifts one leg at a time: 3 feet down at the least; the slow trot two
        (
            ["--gait", "crawl", "--min-support-legs", "4"],
            "gait 'crawl' has a row with only 3 feet down; the node would refuse it",
        ),
        (
            ["--gait", "slow_trot", "--min-support-legs", "3"],
            "gait 'slow_trot' has a row with only 2 feet down",
        ),
    ],
)
def test_bad_values_are_clear_errors_and_write_nothing(
    tmp_path: Path, args: list[str], message: str
) -> None:
    out = tmp_path / "cfg.bin"
    r = run("-o", str(out), *args)
    assert r.returncode == 1
    assert message in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()
    r = run("-o", str(out), "--json", *args)
    assert r.returncode == 1
    assert message in json.loads(r.stdout)["error"]


def test_crawl_with_three_feet_is_accepted(tmp_path: Path) -> None:
    out = tmp_path / "cfg.bin"
    assert (
        run("-o", str(out), "--gait", "crawl", "--min-support-legs", "3").returncode
        == 0
    )
    assert out.read_bytes()[6] == 3


def test_unwritable_output_is_a_clear_error(tmp_path: Path) -> None:
    r = run("-o", str(tmp_path / "no" / "such" / "dir" / "cfg.bin"))
    assert (
        r.returncode == 1 and "cannot write" in r.stderr and "Traceback" not in r.stderr
    )


def test_help_names_every_option() -> None:
    r = run("--help")
    assert r.returncode == 0
    for opt in (
        "--output",
        "--gait",
        "--min-support-legs",
        "--step-period-us",
        "--json",
    ):
        assert opt in r.stdout
