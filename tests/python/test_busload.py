"""``locomata busload`` and locomata.busload: frame lengths, the crawl's worst case (the
statement in can_proto.h and docs/can_protocol.md) and the load measured on a log."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from locomata import busload as bl
from locomata import cli, cmd_busload

from tests.python.firmware_defs import CAN_VECTORS, header_defines

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "can_protocol.md"
CRAWL_LOG = ROOT / "tests" / "data" / "crawl_small.log"
HOST_SIM = ROOT / "host_sim" / "host_sim"
VECTORS = CAN_VECTORS


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(["busload", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> Any:
    status, out, err = run(capsys, *argv, "--json")
    assert status == 0, err
    return json.loads(out)


# ---- frame lengths -------------------------------------------------------------------------


def test_worst_case_frame_lengths_match_the_formula_and_the_linux_count() -> None:
    assert [bl.worst_case_bits(n) for n in range(9)] == [
        55, 65, 75, 85, 95, 105, 115, 125, 135
    ]  # fmt: skip
    assert [bl.worst_case_bits_linux(n) for n in range(9)] == [
        bl.worst_case_bits(n) for n in range(9)
    ]
    assert header_defines("can_proto.h")["LM_CAN_BITRATE"] == bl.BITRATE_BPS


def test_crc15_gives_the_catalogued_check_value() -> None:
    bits = [(byte >> (7 - i)) & 1 for byte in b"123456789" for i in range(8)]
    assert bl.crc15(bits) == 0x059E  # CRC-15/CAN check value


def test_stuffing_of_the_alternating_four_bit_pattern_is_the_worst_case() -> None:
    pattern = [1] + [1, 1, 1, 1, 0, 0, 0, 0] * 2 + [1, 1, 1, 1]
    assert bl.stuff_count(pattern) == (len(pattern) - 1) // 4 == 5
    assert bl.stuff_count([0, 1] * 20) == 0
    assert bl.stuff_count([0] * 5) == 1
    assert bl.stuff_count([0] * 9) == 1  # the stuff bit starts a run of ones
    assert bl.stuff_count([0] * 10) == 2


def test_every_vector_frame_is_no_longer_than_its_worst_case() -> None:
    for vec in VECTORS["frames"]:
        data = bytes.fromhex(vec["data"])
        actual = bl.actual_bits(int(vec["id"], 16), data)
        assert 47 + 8 * len(data) <= actual <= bl.worst_case_bits(len(data)), vec[
            "name"
        ]


def test_lengths_outside_classic_can_are_refused() -> None:
    with pytest.raises(bl.BusLoadError, match="data length 9 outside 0..8"):
        bl.worst_case_bits(9)
    with pytest.raises(bl.BusLoadError, match="not a classic 11-bit frame: id 0x800"):
        bl.actual_bits(0x800, b"")


# ---- the crawl's worst case ----------------------------------------------------------------


def test_crawl_bus_load_of_four_legs_is_under_ten_percent() -> None:
    # periodic: 100 x 135 + 100 x 75 + 10 x 135 + 50 x 95 = 27100 bit/s;
    # per cycle: 4 x (20 x 135 + 8 x 75) + 12 x 135 = 14820 bits
    lines = bl.load_table(4, 1.2, 0.04, 0.04)
    assert bl.traffic_bps(lines) == pytest.approx(27100 + 14820 / 1.2)
    assert round(100 * bl.bus_load(lines), 2) == 7.89
    assert round(100 * bl.bus_load(bl.load_table(4, 1.0, 0.04, 0.04)), 2) == 8.38
    assert bl.shortest_cycle_s(4, 0.04, 0.04) == pytest.approx(14820 / 22900)
    # the statement in can_proto.h, for the simulator to cite
    d = header_defines("can_proto.h")
    stated = bl.load_table(4, d["LM_CAN_BUSLOAD_CRAWL4_CYCLE_MS"] / 1000, 0.04, 0.04)
    assert bl.traffic_bps(stated) == pytest.approx(d["LM_CAN_BUSLOAD_CRAWL4_WORST_BPS"])
    assert bl.DEFAULT_CYCLE_S * 1000 == d["LM_CAN_BUSLOAD_CRAWL4_CYCLE_MS"]
    assert 100 * d["LM_CAN_BUSLOAD_CRAWL4_WORST_BPS"] < (
        d["LM_CAN_BUSLOAD_LIMIT_PERCENT"] * d["LM_CAN_BITRATE"]
    )
    assert bl.LIMIT * 100 == d["LM_CAN_BUSLOAD_LIMIT_PERCENT"]
    # the original 20 ms refresh periods would not fit under 10 % for the 1.2 s crawl
    assert bl.bus_load(bl.load_table(4, 1.2, 0.02, 0.02)) > 0.119


def test_the_model_refuses_impossible_input() -> None:
    with pytest.raises(bl.BusLoadError, match="legs 9 outside 1..8"):
        bl.load_table(9, 1.2, 0.04, 0.04)
    with pytest.raises(bl.BusLoadError, match="cycle time 0 must be a positive"):
        bl.load_table(4, 0.0, 0.04, 0.04)
    with pytest.raises(bl.BusLoadError, match="LEG_FB period nan"):
        bl.load_table(4, 1.2, float("nan"), 0.04)


def test_busload_json_is_the_statement_in_si_units_and_fractions(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys)
    assert d["legs"] == 4 and d["tau_s"] == 1.2
    assert d["leg_fb_period_s"] == d["act_cmd_period_s"] == 0.04
    assert d["bitrate_bps"] == 500_000
    assert d["frame_bits_by_dlc"]["8"] == 135 and d["frame_bits_by_dlc"]["0"] == 55
    assert d["traffic_bps"] == pytest.approx(39450)
    assert d["bus_load"] == pytest.approx(
        39450 / 500_000
    )  # a fraction, not a percentage
    assert d["limit"] == 0.1
    assert d["shortest_tau_s"] == pytest.approx(14820 / 22900)
    assert d["frame_rate_hz"] == pytest.approx(363.3, abs=0.05)
    assert [round(x["traffic_bps"]) for x in d["lines"]] == [
        13500, 9000, 7500, 2000, 1350, 1350, 4750
    ]  # fmt: skip
    assert sum(x["traffic_bps"] for x in d["lines"]) == pytest.approx(d["traffic_bps"])


@pytest.mark.parametrize(
    ("argv", "bps"),
    [
        (["--cycle-time", "1"], 27100 + 14820),
        (["--cycle-time", "6/5"], 27100 + 14820 / 1.2),
        (["--cycle-time", "6"], 27100 + 14820 / 6),
        # 2 legs: 50 x 135 + 50 x 75 + 10 x 135 + 30 x 95 = 14700 periodic,
        # 2 x (20 x 135 + 8 x 75) + 3 x 2 x 135 = 7410 per cycle
        (["--legs", "2"], 14700 + 7410 / 1.2),
        # 6 legs: 150 x 135 + 150 x 75 + 10 x 135 + 70 x 95 = 39500 periodic,
        # 6 x (20 x 135 + 8 x 75) + 3 x 6 x 135 = 22230 per cycle
        (["--legs", "6"], 39500 + 22230 / 1.2),
        (["--legs", "6", "--cycle-time", "6"], 39500 + 22230 / 6),
        # 20 ms refresh: 27000 + 15000 + 1350 + 4750 = 48100 periodic (the doc's 12.09 %)
        (["--leg-fb-period", "0.02", "--act-cmd-period", "1/50"], 48100 + 14820 / 1.2),
    ],
)
def test_the_model_options_change_the_load_as_worked_out_by_hand(
    capsys: pytest.CaptureFixture[str], argv: list[str], bps: float
) -> None:
    d = run_json(capsys, *argv)
    assert d["traffic_bps"] == pytest.approx(bps)


def test_busload_text_ends_with_the_total_and_the_limit(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, _ = run(capsys)
    assert status == 0
    assert out.splitlines()[-1] == (
        "total 39450 bit/s of 500000 = 7.89 % (limit 10 %: reached at a crawl cycle of 647 ms)"
    )
    status, out, _ = run(capsys, "--leg-fb-period", "0.004")
    assert status == 0 and out.splitlines()[-1].endswith(
        "periodic traffic alone reaches it)"
    )


def test_the_help_states_the_defaults_the_command_uses(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as info:
        cli.main(["busload", "--help"])
    assert info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "leg nodes, 1..8 (default 4)" in text
    assert "crawl cycle time tau (default 1.2," in text
    assert "LEG_FB refresh period (default: the DBC's, 0.04)" in text
    assert "ACT_CMD refresh period (default: the DBC's, 0.04)" in text
    assert cmd_busload.DEFAULT_LEGS == 4
    assert cmd_busload.DEFAULT_CYCLE_S == bl.DEFAULT_CYCLE_S
    assert (
        cmd_busload.DBC_PERIOD_MS / 1000
        == bl.period_s("LEG_FB")
        == bl.period_s("ACT_CMD")
    )
    d = run_json(capsys)
    assert (d["legs"], d["tau_s"], d["leg_fb_period_s"]) == (4, 1.2, 0.04)


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--legs", "9"], "--legs 9: give 1..8 leg nodes"),
        (["--legs", "four"], "--legs 'four' is not a whole number"),
        (
            ["--cycle-time", "0"],
            "--cycle-time '0': must be a positive number of seconds",
        ),
        (["--cycle-time=-1"], "--cycle-time '-1': must be a positive"),
        (["--cycle-time", "abc"], "--cycle-time 'abc' is not a number of seconds"),
        (["--cycle-time", "1/0"], "--cycle-time '1/0' is not a number of seconds"),
        (["--leg-fb-period", "inf"], "--leg-fb-period 'inf'"),
        (["--act-cmd-period", ""], "--act-cmd-period ''"),
        ([str(CRAWL_LOG), "--legs", "4"], "--legs: options of the modelled crawl"),
        ([str(CRAWL_LOG), "--limit", "15%"], "--limit: options of the modelled crawl"),
        (["--limit", "0"], "--limit '0': must be between 0 and 1"),
        (["--limit", "100%"], "--limit '100%': must be between 0 and 1"),
        (["--limit", "1.5"], "--limit '1.5': must be between 0 and 1"),
        (
            ["--limit", "x%"],
            "--limit 'x%' is not a fraction (0.15) or a percentage (15%)",
        ),
        (["/no/such/run.log"], "/no/such/run.log: no such file"),
    ],
)
def test_bad_input_exits_2_naming_it_in_text_and_json(
    capsys: pytest.CaptureFixture[str], argv: list[str], needle: str
) -> None:
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == ""
    assert err == f"locomata: error: {needle}" + err.split(needle, 1)[1]
    status, out, err = run(capsys, *argv, "--json")
    assert status == 2
    doc = json.loads(out)
    assert needle in doc["error"] and doc["error"] in err


def test_the_doc_table_is_the_commands_output(
    capsys: pytest.CaptureFixture[str],
) -> None:
    text = DOC.read_text(encoding="utf-8")
    section = text.split("**The crawl, 4 legs, τ = 1.2 s, 500 kbit/s:**", 1)[1]
    rows = re.findall(
        r"^\| ([A-Z_]+ [^|]+?) \| ([\d.]+) \| (\d+) \| ([\d ]+) \|$",
        section,
        re.MULTILINE,
    )
    d = run_json(capsys)
    assert [(m, float(f), int(b), int(t.replace(" ", ""))) for m, f, b, t in rows] == [
        (
            x["message"],
            round(x["frame_rate_hz"], 1),
            x["frame_bits"],
            round(x["traffic_bps"]),
        )
        for x in d["lines"]
    ]
    assert "**39 450 = 7.89 %**" in section
    for tau, load in (("1", "8.38"), ("6", "5.91")):
        assert f"{load} %" in text
        assert round(
            100 * run_json(capsys, "--cycle-time", tau)["bus_load"], 2
        ) == float(load)


# ---- a measured log ------------------------------------------------------------------------


def test_a_candump_log_is_measured_per_message_kind(tmp_path: Path) -> None:
    log = tmp_path / "run.log"
    log.write_text(
        "(1700000000.000000) vcan0 181#3302780005001100\n"
        "(1700000000.500000) vcan0 203#0509\n"
        "(1700000000.750000) vcan0 700#01000000\n"
        "(1700000001.000000) vcan0 7FF#ffffffffffffffff\n",
        encoding="utf-8",
    )
    load = bl.measure_log(str(log))
    assert load.duration_s == pytest.approx(1.0)
    assert {k: m.frames for k, m in load.kinds.items()} == {
        "LEG_FB": 1,
        "ACT_CMD": 1,
        "HEARTBEAT": 1,
        "other": 1,
    }
    assert load.total("worst_bits") == 135 + 75 + 95 + 135
    exact = bl.actual_bits(0x181, bytes.fromhex("3302780005001100"))
    assert load.kinds["LEG_FB"].exact_bits == exact
    assert load.bus_load("worst_bits") == pytest.approx(440 / 500_000)


def test_error_remote_and_fd_frames_are_counted_but_not_in_the_load(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    log = tmp_path / "mixed.log"
    log.write_text(
        "(1700000000.000000) vcan0 181#3302780005001100\n"
        "(1700000000.100000) vcan0 123##1" + "00" * 32 + "\n"  # CAN FD, 32 bytes
        "(1700000000.200000) vcan0 181#R\n"  # remote
        "(1700000000.300000) vcan0 20000080#0000000000000000\n"  # error frame (CAN_ERR_FLAG)
        "(1700000002.000000) vcan0 12345678#00\n",  # extended id: worst case 67 + 8 + 15
        encoding="utf-8",
    )
    d = run_json(capsys, str(log))
    assert d["not_counted"] == {"can_fd": 1, "error": 1, "remote": 1}
    assert d["kinds"]["other"] == {"frames": 1, "worst_bits": 90, "exact_bits": 90}
    assert d["frames"] == 2 and d["duration_s"] == pytest.approx(2.0)
    assert d["worst_traffic_bps"] == pytest.approx((135 + 90) / 2)
    assert d["bus_load"] == pytest.approx((135 + 90) / 2 / 500_000)
    status, out, _ = run(capsys, str(log))
    assert status == 0 and "(not counted: 1 can_fd, 1 error, 1 remote frames)" in out


def test_a_malformed_log_is_an_error_naming_the_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    log = tmp_path / "bad.log"
    log.write_text("(1700000000.000000) vcan0 181#3302780005001100\nnonsense\n")
    with pytest.raises(
        bl.BusLoadError, match=r"bad\.log: not a candump -l line after 1 frames"
    ):
        bl.measure_log(str(log))
    status, out, _ = run(capsys, str(log), "--json")
    assert status == 2 and json.loads(out)["file"] == str(log)
    empty = tmp_path / "empty.log"
    empty.write_text("")
    with pytest.raises(bl.BusLoadError, match="no data frames"):
        bl.measure_log(str(empty))
    one = tmp_path / "one.log"
    one.write_text("(1700000000.000000) vcan0 181#3302780005001100\n")
    with pytest.raises(bl.BusLoadError, match="same timestamp, no duration"):
        bl.measure_log(str(one))


def test_the_fixture_log_is_measured_as_counted_independently(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Count the fixture by hand: frames per id range (docs/can_protocol.md's frame table),
    # worst-case bits from each frame's data length, time from the first to the last line.
    kinds = {
        0x180: "CTRL_STATUS",
        0x200: "ACT_CMD",
        0x700: "HEARTBEAT",
        0x180 | 1: "LEG_FB",
    }
    frames: dict[str, int] = {}
    worst: dict[str, int] = {}
    times = []
    for line in CRAWL_LOG.read_text(encoding="utf-8").splitlines():
        stamp, _, frame = line.split()[:3]
        times.append(float(stamp.strip("()")))
        ident, data = frame.split("#")
        i = int(ident, 16)
        kind = (
            kinds[0x180]
            if i == 0x180
            else kinds[0x181]
            if i < 0x190
            else kinds[i & 0x780]
        )
        frames[kind] = frames.get(kind, 0) + 1
        worst[kind] = (
            worst.get(kind, 0) + 47 + 4 * len(data) + (34 + 4 * len(data) - 1) // 4
        )
    d = run_json(capsys, str(CRAWL_LOG))
    assert {k: v["frames"] for k, v in d["kinds"].items()} == frames
    assert {k: v["worst_bits"] for k, v in d["kinds"].items()} == worst
    seconds = max(times) - min(times)
    assert d["duration_s"] == pytest.approx(seconds)
    assert d["bus_load"] == pytest.approx(sum(worst.values()) / seconds / 500_000)
    assert d["bus_load_exact"] < d["bus_load"]


def test_six_legs_stay_under_issue_11s_fifteen_percent_at_the_default_cycle(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # By hand (docs/can_protocol.md, "Six legs"): 39500 bit/s periodic, 22230 bits per cycle,
    # CTRL_STATUS counted at 3k = 18 stage changes per cycle.
    lines = bl.load_table(6, 1.2, 0.04, 0.04)
    assert bl.traffic_bps(lines) == pytest.approx(58025)
    assert round(100 * bl.bus_load(lines), 2) == 11.61 and bl.bus_load(lines) <= 0.15
    assert "CTRL_STATUS on stage change (18 per cycle)" in [x.message for x in lines]
    assert (
        bl.stages_per_cycle(6) == 18 and bl.stages_per_cycle(4) == bl.CRAWL_STAGES == 12
    )
    assert bl.shortest_cycle_s(6, 0.04, 0.04, 0.15) == pytest.approx(22230 / 35500)
    assert bl.shortest_cycle_s(6, 0.04, 0.04) == pytest.approx(22230 / 10500)
    # --limit: a fraction or a percentage; the JSON's limit and shortest_tau_s follow it.
    for text in ("15%", "0.15", "3/20"):
        d = run_json(capsys, "--legs", "6", "--limit", text)
        assert d["limit"] == pytest.approx(0.15)
        assert d["shortest_tau_s"] == pytest.approx(22230 / 35500)
        assert d["bus_load"] == pytest.approx(58025 / 500_000)
    assert run_json(capsys, "--legs", "6")["limit"] == 0.1
    status, out, _ = run(capsys, "--legs", "6", "--limit", "15%")
    assert status == 0 and out.splitlines()[-1] == (
        "total 58025 bit/s of 500000 = 11.61 % (limit 15 %: reached at a crawl cycle of 626 ms)"
    )
    with pytest.raises(bl.BusLoadError, match="limit 1 must be a fraction"):
        bl.shortest_cycle_s(6, 0.04, 0.04, 1.0)


def test_the_six_leg_doc_table_is_the_commands_output(
    capsys: pytest.CaptureFixture[str],
) -> None:
    text = DOC.read_text(encoding="utf-8")
    section = text.split("### Six legs", 1)[1].split("\n## ", 1)[0]
    status, out, _ = run(capsys, "--legs", "6")
    assert status == 0 and out in section
    assert "**11.61 %** (58 025 bit/s)" in section and "**626 ms**" in section
    assert "8.64 %" in section
    assert (
        round(100 * run_json(capsys, "--legs", "6", "--cycle-time", "6")["bus_load"], 2)
        == 8.64
    )


@pytest.mark.skipif(not HOST_SIM.exists(), reason="host_sim not built (make sim)")
def test_a_simulated_hexapod_ripple_stays_under_the_model_and_fifteen_percent(
    tmp_path: Path,
) -> None:
    """The ripple under sync on host_sim's hexapod (machines/hexapod.json;
    docs/can_protocol.md, "Six legs"): measured worst case under the model for tau = 6 s
    (8.64 %) and under 15 %, and equal to host_sim's own bus_load within 0.1 point."""
    log = tmp_path / "ripple.log"
    sim = subprocess.run(
        [str(HOST_SIM), "--machine", "hexapod", "--gait", "hexapod_ripple", "--controller",
         "sync", "--duration", "30", "--log", str(log), "--no-progress", "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    summary = json.loads(sim.stdout)
    assert summary["legs"] == 6 and summary["faults"] == []
    load = bl.measure_log(str(log))
    worst = load.bus_load("worst_bits")
    model = bl.bus_load(bl.load_table(6, 6.0, 0.04, 0.04))
    assert 0.07 < worst < model < 0.15
    assert load.bus_load("exact_bits") < worst
    assert worst == pytest.approx(summary["bus_load"], abs=0.001)
    assert {k for k in load.kinds} >= {"LEG_FB", "ACT_CMD", "HEARTBEAT", "CTRL_STATUS"}
    # six leg nodes and the controller node send heartbeats: 7 x 10 per second
    assert load.kinds["HEARTBEAT"].frames / load.duration_s == pytest.approx(
        70, rel=0.03
    )


@pytest.mark.skipif(not HOST_SIM.exists(), reason="host_sim not built (make sim)")
def test_the_doc_measurement_of_the_simulator_default_run(tmp_path: Path) -> None:
    """The figures docs/can_protocol.md quotes for `host_sim --gait crawl --controller sync
    --duration 30 --log run.log` (tau 6 s, the quadruped's 10 ms step and 2 ms control tick:
    the simulator's defaults)."""
    log = tmp_path / "run.log"
    sim = subprocess.run(
        [str(HOST_SIM), "--gait", "crawl", "--controller", "sync", "--duration", "30",
         "--log", str(log), "--no-progress", "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    summary = json.loads(sim.stdout)
    assert summary["step_s"] == 0.010 and summary["control_period_s"] == 0.002
    assert summary.get("tau_s", summary.get("cycle_time_s")) == 6
    load = bl.measure_log(str(log))
    text = DOC.read_text(encoding="utf-8")
    assert f"worst case: **{100 * load.bus_load('worst_bits'):.2f} %**" in text
    assert f"exact stuffing: {100 * load.bus_load('exact_bits'):.2f} %" in text
    for kind, m in load.kinds.items():
        rate = f"{m.frames / load.duration_s:.1f}"
        bps = f"{m.worst_bits / load.duration_s:,.0f}".replace(",", " ")
        assert f"| {kind} | {rate} | {bps} |" in text, kind


def test_the_command_module_imports_neither_cantools_nor_python_can() -> None:
    code = (
        "import sys, locomata.cmd_busload; "
        "print(sorted(m for m in ('can', 'cantools', 'numpy') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def _float_keys(doc: Any, key: str = "") -> list[str]:
    """The keys of every float in ``doc`` (a list's floats under its key)."""
    if isinstance(doc, float):
        return [key]
    if isinstance(doc, dict):
        return [k2 for k, v in doc.items() for k2 in _float_keys(v, k)]
    if isinstance(doc, list):
        return [k2 for v in doc for k2 in _float_keys(v, key)]
    return []


def test_busload_json_follows_docs_json_md(capsys: pytest.CaptureFixture[str]) -> None:
    # measured values: SI unit suffix; fractions 0..1 without one; never a percentage
    for doc in (run_json(capsys), run_json(capsys, str(CRAWL_LOG))):
        for key in _float_keys(doc):
            assert key.endswith(("_s", "_hz", "_bps")) or key in {
                "bus_load",
                "bus_load_exact",
                "limit",
            }, key
        text = json.dumps(doc)
        assert "pct" not in text and "percent" not in text
        assert 0 < doc["bus_load"] < 1


@pytest.mark.parametrize("suffix", [".asc", ".blf", ".csv", ".trc"])
def test_python_can_formats_are_measured_like_the_candump_log(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, suffix: str
) -> None:
    import can

    # the first 200 frames of the fixture, written by python-can's own writer for the format
    with can.CanutilsLogReader(str(CRAWL_LOG)) as reader:
        msgs = [m for _, m in zip(range(200), reader, strict=False)]
    candump = tmp_path / "part.log"
    candump.write_text(
        "".join(CRAWL_LOG.read_text(encoding="utf-8").splitlines(keepends=True)[:200]),
        encoding="utf-8",
    )
    path = tmp_path / f"part{suffix}"
    with can.Logger(str(path)) as writer:
        for m in msgs:
            writer.on_message_received(m)
    want = run_json(capsys, str(candump))
    got = run_json(capsys, str(path))
    assert got["kinds"] == want["kinds"]
    assert got["duration_s"] == pytest.approx(want["duration_s"], abs=1e-3)


def test_a_bad_binary_log_or_a_directory_is_an_error_naming_it(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    blf = tmp_path / "bad.blf"
    blf.write_bytes(b"not a BLF file at all")
    status, _, err = run(capsys, str(blf))
    assert status == 2 and f"{blf}: cannot be read as a .blf log" in err
    status, _, err = run(capsys, str(tmp_path))
    assert status == 2 and f"{tmp_path}: not a file" in err


def test_the_busload_examples_in_the_doc_print_what_it_shows(
    capsys: pytest.CaptureFixture[str],
) -> None:
    block = DOC.read_text(encoding="utf-8").split("```\n$ locomata busload\n", 1)[1]
    block = "$ locomata busload\n" + block.split("```", 1)[0]
    examples = [e for e in block.split("$ ") if e]
    assert len(examples) == 3
    for example in examples:
        command, shown = example.split("\n", 1)
        argv = command.split()
        tail = argv[-3:] == ["|", "tail", "-1"]
        status, out, _ = run(capsys, *argv[2 : -3 if tail else None])
        assert status == 0
        assert (out.splitlines()[-1] + "\n" if tail else out) == shown, command
