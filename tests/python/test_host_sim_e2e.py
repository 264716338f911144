"""End-to-end tests of the host simulator (issue 4, items 8-10): run the `host_sim` binary that
`make sim` builds and check what it reports and logs.

Each test starts the real program: the firmware's controller node (ctrlnode) and four leg-node instances
on the in-process CAN bus, driving the ODE quadruped.  The expectations come from the paper:
Fig. 1's crawl matrix, static stability whenever one leg is transferred, and the claim that
the asynchronous controller keeps the gait "regardless of the rate of leg rotation".
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

import can
import pytest
from locomata import dbc

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"

#: McGhee 1968, Fig. 1 (a): the crawl's gait matrix, leg 1 leftmost.
FIG1_G = ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]


def run_sim(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(
        [str(built()), "--no-progress", *args],
        check=False,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"host_sim {' '.join(args)} exited {proc.returncode}: {proc.stderr}"
        )
    return proc


@cache
def summary(*args: str) -> dict[str, Any]:
    """The --json summary of one run (cached: several tests look at the same run)."""
    out = run_sim("--json", *args).stdout
    data = json.loads(out)
    assert isinstance(data, dict)
    return data


def assert_walks_the_crawl(s: dict[str, Any]) -> None:
    assert s["gait"] == "crawl"
    assert s["sim_time_s"] == pytest.approx(60.0)
    assert s["fell"] is False
    # statically stable: the centre of mass stays inside the support polygon all the time
    assert s["min_stability_margin_m"] > 0.0
    # distance over the complete cycles >= 80 % of stride x cycles (docs/simulator.md)
    assert s["cycles"] >= 5
    assert s["cycles_distance_m"] >= 0.8 * s["stride_m"] * s["cycles"]
    assert s["distance_ratio"] >= 0.8
    assert s["observed_matrix"] == FIG1_G
    assert s["observed_matches_commanded"] is True
    assert s["matching_cycles"] == s["steady_cycles"] >= 4
    assert s["faults"] == []


@pytest.mark.parametrize("controller", ["sync", "async"])
def test_crawl_walks_sixty_seconds_without_falling_and_reproduces_fig1(
    controller: str,
) -> None:
    s = summary("--gait", "crawl", "--controller", controller, "--duration", "60")
    assert s["controller"] == controller
    assert s["commanded_matrix"] == FIG1_G
    assert_walks_the_crawl(s)
    # the observed durations are a realization of the same gait: 8 positive rows
    assert len(s["observed_durations_s"]) == 8
    assert all(t > 0 for t in s["observed_durations_s"])


@pytest.mark.parametrize("scale", ["0.7", "1.3"])
def test_async_controller_keeps_the_crawl_at_scaled_hip_speeds(scale: str) -> None:
    s = summary("--controller", "async", "--hip-speed-scale", scale, "--duration", "60")
    assert s["hip_speed_scale"] == [float(scale)] * 4
    assert_walks_the_crawl(s)


def test_async_cycle_time_follows_the_legs_not_a_clock() -> None:
    slow = summary(
        "--controller", "async", "--hip-speed-scale", "0.7", "--duration", "60"
    )
    fast = summary(
        "--controller", "async", "--hip-speed-scale", "1.3", "--duration", "60"
    )
    # slower legs -> longer cycles; the ratio follows the speed ratio (1.3 / 0.7 = 1.86)
    ratio = slow["observed_cycle_s"] / fast["observed_cycle_s"]
    assert 1.5 < ratio < 2.2


@pytest.mark.parametrize("scale", ["0.7", "1.3"])
def test_sync_controller_loses_the_crawl_when_hip_speeds_do_not_match_its_clock(
    scale: str,
) -> None:
    s = summary("--controller", "sync", "--hip-speed-scale", scale, "--duration", "60")
    # the open-loop shift register keeps its own clock: the legs no longer do what it assumes,
    # a fault stops it (paper: support/transfer rates must be matched to the cycle)
    assert s["faults"], "expected the synchronous controller to report a fault"
    assert s["observed_matches_commanded"] is False


def test_sync_controller_reports_the_tau_r_condition_when_transfer_rows_are_too_short() -> (
    None
):
    # tau = 3 s: a crawl transfer row lasts 0.25 s, less than the knee raise plus the hip's
    # swing (about 0.37 s): the paper's transfer-phase condition fails and the firmware says so
    s = summary("--controller", "sync", "--cycle-time", "3", "--duration", "20")
    assert "transfer_too_short" in {f["name"] for f in s["faults"]}
    # the asynchronous controller has no clock to outrun: the same plant walks
    a = summary("--controller", "async", "--cycle-time", "3", "--duration", "20")
    assert a["faults"] == [] and a["observed_matches_commanded"] is True


def test_combinational_controller_refuses_the_crawl_which_is_not_markov() -> None:
    # paper: "Since the quadruped crawl is not a Markov gait, no combinational control
    # algorithm exists for it"; host_sim asks the firmware's lm_comb_init before the walk and
    # refuses with its reason (lm_comb_why: 0000 follows both row 7 1000 and row 1 0001)
    for extra in ([], ["--json"]):
        proc = run_sim(
            "--controller", "combinational", "--duration", "5", *extra, check=False
        )
        assert proc.returncode == 2
        msg = (
            "--controller combinational refuses gait 'crawl': it is not Markov (Definition 15):"
            " state 0000 has two predecessors, 1000 and 0001"
        )
        assert msg in proc.stderr
        if extra:
            assert msg in json.loads(proc.stdout)["error"]
        else:
            assert proc.stdout == ""


def test_same_arguments_and_seed_give_a_byte_identical_log(tmp_path: Path) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    for log in (a, b):
        run_sim("--gait", "crawl", "--duration", "15", "--seed", "7", "--log", str(log))
    assert a.read_bytes() == b.read_bytes()
    assert a.stat().st_size > 10_000


def iter_log(path: Path) -> Iterator[can.Message]:
    yield from can.LogReader(str(path))


def test_log_is_candump_format_read_by_python_can_and_decoded_by_the_dbc(
    tmp_path: Path,
) -> None:
    log = tmp_path / "crawl.log"
    s = json.loads(
        run_sim(
            "--json", "--gait", "crawl", "--duration", "10", "--log", str(log)
        ).stdout
    )
    first = log.read_text().splitlines()[0]
    # (1700000000.002000) vcan0 181#...: the default epoch + simulation time, 3-hex-digit id
    assert first.startswith("(1700000000.")
    assert " vcan0 " in first and first.split()[2][3] == "#"
    n = 0
    last = -1.0
    kinds: set[str] = set()
    for msg in iter_log(log):
        n += 1
        assert not msg.is_extended_id
        assert msg.channel == "vcan0"
        assert msg.timestamp >= last
        last = msg.timestamp
        kinds.add(dbc.decode_frame(msg.arbitration_id, bytes(msg.data)).info.kind)
    assert n == s["frames"]
    assert last == pytest.approx(s["log_epoch_s"] + s["sim_total_s"], abs=0.01)
    assert {"CTRL_CMD", "CTRL_STATUS", "LEG_FB", "ACT_CMD", "HEARTBEAT"} <= kinds


@pytest.mark.skipif(
    shutil.which("log2asc") is None, reason="can-utils (log2asc) not installed"
)
def test_log_is_read_by_can_utils_log2asc(tmp_path: Path) -> None:
    log = tmp_path / "crawl.log"
    s = json.loads(run_sim("--json", "--duration", "3", "--log", str(log)).stdout)
    asc = subprocess.run(
        ["log2asc", "-I", str(log), "vcan0"], capture_output=True, text=True, check=True
    ).stdout
    rx = [line for line in asc.splitlines() if " Rx " in line]
    assert len(rx) == s["frames"]
    # the first frame, as log2asc prints it: channel 1, id, Rx, dlc, bytes
    first = log.read_text().splitlines()[0].split()[2]
    frame_id, data = first.split("#")
    assert rx[0].split()[2] == frame_id.lstrip("0") or rx[0].split()[2] == frame_id
    assert rx[0].split()[6:] == [data[i : i + 2] for i in range(0, len(data), 2)]


def test_gait_file_in_theory_convert_json_form_selects_the_catalog_crawl(
    tmp_path: Path,
) -> None:
    f = tmp_path / "crawl.json"
    f.write_text(
        json.dumps(
            {
                "beta": ["11/12", "11/12", "11/12", "11/12"],
                "phi": ["1/2", "3/4", "1/4"],
                "tau": "12",
                "matrix": FIG1_G,
                "durations": [2, 1, 2, 1, 2, 1, 2, 1],
            }
        )
    )
    s = json.loads(run_sim("--json", "--gait-file", str(f), "--duration", "5").stdout)
    assert s["gait"] == "crawl" and s["gait_id"] == 0
    g = tmp_path / "formula.json"
    g.write_text(json.dumps({"beta": ["11/12"] * 4, "phi": ["1/2", "3/4", "1/4"]}))
    s = json.loads(run_sim("--json", "--gait-file", str(g), "--duration", "5").stdout)
    assert s["commanded_matrix"] == FIG1_G and s["gait_id"] == 0


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (
            '{"matrix": ["0000", "0001",\n  "00x0"], "durations": [1, 1, 1]}',
            "'matrix'[2]",
        ),
        (
            '{"matrix": ["0000", "0001"],\n "durations": [1, 1}',
            "line 2: not valid JSON",
        ),
        (
            '{"matrix": ["0001", "0000"], "durations": [1]}',
            "'durations': 1 entries for 2 rows",
        ),
        (
            '{"matrix": ["0001", "0011"], "durations": [1, 1]}',
            "not a gait (Definition 3)",
        ),
        (
            '{"beta": ["3/2", "1/2"], "phi": ["1/2"]}',
            "'beta'[0]: 3/2 is outside (0, 1)",
        ),
        ('{"rows": []}', "no 'matrix'"),
    ],
)
def test_bad_gait_file_exits_2_naming_the_file_and_the_problem(
    tmp_path: Path, content: str, expected: str
) -> None:
    f = tmp_path / "bad.json"
    f.write_text(content)
    proc = run_sim("--gait-file", str(f), check=False)
    assert proc.returncode == 2
    assert str(f) in proc.stderr
    assert expected in proc.stderr


def test_missing_gait_file_exits_2() -> None:
    proc = run_sim("--gait-file", "/nonexistent/gait.json", check=False)
    assert proc.returncode == 2
    assert "/nonexistent/gait.json: cannot open" in proc.stderr


def test_unknown_gait_name_exits_2_with_the_name() -> None:
    proc = run_sim("--gait", "gallop_of_doom", check=False)
    assert proc.returncode == 2
    assert "unknown gait 'gallop_of_doom'" in proc.stderr


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--duration", "soon"], "--duration: 'soon' is not a number"),
        (["--controller", "fuzzy"], "--controller: 'fuzzy' is not one of"),
        (["--hip-speed-scale", "5:1.0"], "leg '5' is not 1..4"),
        (["--role", "plant"], "--role plant needs --can"),
        (["--frobnicate"], "unknown option '--frobnicate'"),
    ],
)
def test_bad_arguments_exit_2_with_a_clear_message(
    args: list[str], expected: str
) -> None:
    proc = run_sim(*args, check=False)
    assert proc.returncode == 2
    assert expected in proc.stderr


def test_per_leg_hip_speed_scale_is_applied_to_the_named_legs() -> None:
    s = summary(
        "--controller", "async", "--hip-speed-scale", "1:0.8,3:1.2", "--duration", "6"
    )
    assert s["hip_speed_scale"] == [0.8, 1.0, 1.2, 1.0]


def test_list_gaits_json_contains_the_catalog() -> None:
    gaits = json.loads(run_sim("--list-gaits", "--json").stdout)
    names = [g["name"] for g in gaits]
    assert names[0] == "crawl" and {"trot", "walk", "slow_trot", "pace"} <= set(names)
    assert gaits[0]["matrix"] == FIG1_G and gaits[0]["durations"] == [
        2,
        1,
        2,
        1,
        2,
        1,
        2,
        1,
    ]


def test_help_documents_every_option() -> None:
    out = run_sim("--help").stdout
    for opt in (
        "--gait",
        "--gait-file",
        "--controller",
        "--duration",
        "--cycle-time",
        "--hip-speed-scale",
        "--seed",
        "--log",
        "--can",
        "--role",
        "--realtime",
        "--json",
        "--list-gaits",
        "--bench",
    ):
        assert opt in out


def kernel_has_can() -> bool:
    try:
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except OSError:
        return False
    s.close()
    return True


@pytest.mark.skipif(
    kernel_has_can(), reason="this kernel has SocketCAN (docs/vcan.md tests it)"
)
def test_socketcan_on_a_kernel_without_can_fails_clearly_without_crashing() -> None:
    proc = run_sim("--can", "vcan0", "--duration", "1", check=False)
    assert proc.returncode == 1
    assert "this kernel has no SocketCAN support" in proc.stderr


def test_summary_has_every_key_the_issue_names() -> None:
    s = summary("--gait", "crawl", "--controller", "sync", "--duration", "60")
    for key in (
        "sim_time_s",
        "wall_time_s",
        "realtime_factor",
        "distance_m",
        "mean_speed_mps",
        "min_stability_margin_m",
        "fell",
        "frames",
        "bus_load",
        "commanded_matrix",
        "observed_matrix",
        "observed_durations_s",
        "observed_matches_commanded",
        "faults",
    ):
        assert key in s
    # a fraction of the bit rate (docs/can_protocol.md: under 10 %)
    assert 0 < s["bus_load"] < 0.1
    assert os.path.basename(str(HOST_SIM)) == "host_sim"
