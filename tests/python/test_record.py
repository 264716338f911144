"""locomata record: capture from python-can interfaces; stopping never loses a frame."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import can
import pytest
from locomata import cli, record

LOCOMATA = [sys.executable, "-m", "locomata.cli"]

# A child process: a virtual-bus sender thread in the same process as `locomata record`
# (python-can's virtual bus is in-process).  It sends N frames once the recorder's bus
# exists, says "sent N" on stdout, and keeps running until a signal stops the recorder.
CHILD = textwrap.dedent(
    """
    import sys, threading, time
    import can
    from can.interfaces import virtual
    from locomata import cli

    n, path, extra = int(sys.argv[1]), sys.argv[2], sys.argv[3:]

    def send():
        while len(virtual.channels.get("rec-test", [])) < 1:
            time.sleep(0.01)
        bus = can.Bus(interface="virtual", channel="rec-test")
        for i in range(n):
            bus.send(can.Message(arbitration_id=0x181, is_extended_id=False,
                                 data=bytes([0x20, 1, 0, 0, 0, 0, i % 256, 0])))
        print(f"sent {n}", flush=True)
        bus.shutdown()

    threading.Thread(target=send, daemon=True).start()
    sys.exit(cli.main(["record", "--interface", "virtual", "--channel", "rec-test",
                       "-o", path, *extra]))
    """
)


def spawn(
    tmp_path: Path, n: int, name: str, *extra: str
) -> tuple[subprocess.Popen[str], Path]:
    out = tmp_path / name
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    p = subprocess.Popen(
        [sys.executable, str(script), str(n), str(out), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert p.stdout is not None
    line = p.stdout.readline()
    assert line.strip() == f"sent {n}", p.stderr.read() if p.stderr else ""
    return p, out


def count_frames(path: Path) -> list[can.Message]:
    return list(can.LogReader(str(path)))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_recording_and_no_received_frame_is_lost(
    tmp_path: Path, sig: signal.Signals
) -> None:
    n = 20000
    p, out = spawn(tmp_path, n, "run.log")
    p.send_signal(sig)  # right after the last frame was sent: many are still queued
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    msgs = count_frames(out)
    assert len(msgs) == n
    assert [m.data[6] for m in msgs[:300]] == [i % 256 for i in range(300)]
    assert f"recorded {n} frames" in stdout
    assert f"stopped by {sig.name}" in stdout


@pytest.mark.parametrize("suffix", [".log", ".asc", ".blf", ".csv", ".trc"])
def test_the_file_extension_chooses_the_format(tmp_path: Path, suffix: str) -> None:
    p, out = spawn(tmp_path, 500, f"run{suffix}")
    p.send_signal(signal.SIGINT)
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    msgs = count_frames(out)
    assert len(msgs) == 500
    assert all(m.arbitration_id == 0x181 for m in msgs)


def test_the_default_format_is_candump_l_text(tmp_path: Path) -> None:
    p, out = spawn(tmp_path, 3, "run.log")
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=60)
    lines = out.read_text().splitlines()
    assert len(lines) == 3
    # "(seconds.micros) channel id#data", python-can's candump writer (direction suffix R).
    for i, ln in enumerate(lines):
        ts, chan, frame, *rest = ln.split()
        assert ts.startswith("(") and ts.endswith(")") and len(ts.split(".")[1]) == 7
        assert chan == "rec-test"
        assert frame == f"181#200100000000{i:02X}00"
        assert rest in ([], ["R"])


def test_progress_shows_frames_rate_and_elapsed(tmp_path: Path) -> None:
    p, out = spawn(tmp_path, 100, "run.log", "--progress", "always")
    time.sleep(0.6)
    p.send_signal(signal.SIGINT)
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 0
    updates = [ln for ln in stderr.splitlines() if "frames/s" in ln and " s  -> " in ln]
    assert len(updates) >= 2  # rewritten in place with \r (seen here as separate lines)
    assert str(out) in stderr


def _feed(channel: str, n: int, delay: float = 0.05) -> threading.Thread:
    def run() -> None:
        from can.interfaces import virtual

        while len(virtual.channels.get(channel, [])) < 1:
            time.sleep(0.005)
        time.sleep(delay)
        with can.Bus(interface="virtual", channel=channel) as bus:
            for i in range(n):
                bus.send(
                    can.Message(
                        arbitration_id=0x700,
                        is_extended_id=False,
                        data=bytes([i % 256]),
                    )
                )

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def test_count_stops_after_n_frames(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "c.log"
    t = _feed("count-test", 50)
    status = cli.main(
        [
            "record",
            "-i",
            "virtual",
            "-c",
            "count-test",
            "-o",
            str(out),
            "--count",
            "20",
            "--json",
            "--duration",
            "30",
        ]
    )
    t.join(10)
    assert status == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frames"] == 20 and summary["stopped_by"] == "count"
    assert len(count_frames(out)) == 20


def test_duration_stops_recording(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "d.log"
    t0 = time.monotonic()
    status = cli.main(
        [
            "record",
            "-i",
            "virtual",
            "-c",
            "dur-test",
            "-o",
            str(out),
            "--duration",
            "0.5",
            "--json",
        ]
    )
    elapsed = time.monotonic() - t0
    assert status == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["stopped_by"] == "duration" and summary["frames"] == 0
    assert 0.5 <= elapsed < 5
    assert out.exists() and out.read_text() == ""


def test_udp_multicast_between_two_processes(tmp_path: Path) -> None:
    out = tmp_path / "udp.log"
    group = "239.74.163.2"
    rec = subprocess.Popen(
        [
            *LOCOMATA,
            "record",
            "-i",
            "udp_multicast",
            "-c",
            group,
            "-o",
            str(out),
            "--count",
            "5",
            "--duration",
            "30",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # The recorder joins the group some time after it starts (longer on a loaded machine):
    # send numbered frames until it has recorded its five and exited, then check that it
    # kept five consecutive ones, in order.
    deadline = time.monotonic() + 30
    sent = 0
    with can.Bus(interface="udp_multicast", channel=group) as bus:
        while rec.poll() is None and time.monotonic() < deadline:
            bus.send(
                can.Message(
                    arbitration_id=0x180,
                    is_extended_id=False,
                    data=bytes([sent % 256] * 8),
                )
            )
            sent += 1
            time.sleep(0.05)
    _, stderr = rec.communicate(timeout=40)
    assert rec.returncode == 0, stderr
    msgs = count_frames(out)
    first = msgs[0].data[0]
    assert [m.data[0] for m in msgs] == [(first + i) % 256 for i in range(5)]


def test_socketcan_without_kernel_support_fails_clearly(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    try:
        can.Bus(interface="socketcan", channel="vcan0").shutdown()
        pytest.skip(
            "this machine has SocketCAN with vcan0; the failure path cannot be shown"
        )
    except OSError:
        pass
    status = cli.main(
        ["record", "-i", "socketcan", "-c", "vcan0", "-o", str(tmp_path / "x.log")]
    )
    err = capsys.readouterr().err
    assert status == 1
    assert "cannot open socketcan channel 'vcan0'" in err and "no CAN support" in err


@pytest.mark.parametrize(
    ("args", "why"),
    [
        (["-i", "no-such-interface"], "unknown interface"),
        (["-i", "virtual", "--duration", "0"], "--duration"),
        (["-i", "virtual", "--count", "0"], "--count"),
        (["-i", "virtual", "-o", "x.nosuchformat"], "x.nosuchformat"),
    ],
)
def test_bad_arguments_exit_with_a_clear_message(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    args: list[str],
    why: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    status = cli.main(["record", *args])
    err = capsys.readouterr().err
    assert status in (1, 2)
    assert why in err


def test_default_name_follows_candump() -> None:
    assert record.default_name(0).startswith("candump-19")
    assert record.default_name(0).endswith(".log")
