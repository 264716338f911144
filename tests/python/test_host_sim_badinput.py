"""host_sim on bad input and in bad conditions (issue 10 item 5; docs/simulator.md "Bad input,
full disks and signals"): every failed write is exit 1 with a message and leaves no file
behind, SIGINT/SIGTERM stop with a complete log and the summary (130/143), numeric options
are bounded, option-looking values are refused, gait files with repeated keys, contradicting
forms or too many ticks are usage errors naming the field."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.python.host_sim_binary import built, signalled_run

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"
CRAWL = ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]


def run(
    *args: str, cwd: Path | None = None, fsize: int | None = None
) -> subprocess.CompletedProcess[str]:
    def limit() -> None:
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    return subprocess.run(
        [str(built()), "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
        cwd=cwd,
        preexec_fn=limit,
    )


# ---- writes ----------------------------------------------------------------------------------


@pytest.mark.parametrize("option", ["--trace", "--log"])
def test_a_full_device_is_a_runtime_error(option: str) -> None:
    proc = run("--duration", "5", option, "/dev/full")
    assert proc.returncode == 1
    assert (
        f"host_sim: {option} /dev/full: write failed: No space left on device"
        in proc.stderr
    )
    assert proc.stdout == ""  # no summary of a run whose output was lost


@pytest.mark.parametrize("option", ["--trace", "--log"])
def test_a_failed_write_leaves_nothing_behind(tmp_path: Path, option: str) -> None:
    out = tmp_path / "out"
    proc = run("--duration", "20", option, str(out), fsize=100_000)
    assert proc.returncode == 1
    assert "write failed: File too large" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_an_existing_file_as_it_was(tmp_path: Path) -> None:
    out = tmp_path / "run.log"
    out.write_text("the previous run\n")
    proc = run("--duration", "20", "--log", str(out), fsize=100_000)
    assert proc.returncode == 1
    assert out.read_text() == "the previous run\n"
    assert list(tmp_path.iterdir()) == [out]


def test_a_completed_run_leaves_the_files_and_no_temporary_ones(tmp_path: Path) -> None:
    log, trace = tmp_path / "a.log", tmp_path / "a.csv"
    os.umask(0o022)
    proc = run("--duration", "2", "--log", str(log), "--trace", str(trace))
    assert proc.returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "a.log"]
    assert log.stat().st_mode & 0o777 == 0o644  # as a plain create would make it
    assert log.read_text().endswith("\n")


def test_a_full_stdout_is_a_runtime_error() -> None:
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [str(built()), "--no-progress", "--duration", "1"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            check=False,
            timeout=60,
        )
    assert proc.returncode == 1
    assert "the summary could not be written to stdout" in proc.stderr


@pytest.mark.parametrize(
    "args", [["--help"], ["--list-gaits"], ["--list-gaits", "--json"]]
)
def test_help_and_the_gait_list_check_their_writes(args: list[str]) -> None:
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [str(built()), *args],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            check=False,
            timeout=60,
        )
    assert proc.returncode == 1
    assert "stdout could not be written: No space left on device" in proc.stderr


def test_a_directory_is_not_a_log(tmp_path: Path) -> None:
    proc = run("--duration", "1", "--log", str(tmp_path))
    assert proc.returncode == 2
    assert f"--log {tmp_path}: cannot create: Is a directory" in proc.stderr


# ---- signals ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("sig", "status", "name"),
    [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")],
)
def test_a_signal_stops_the_run_with_a_whole_log_and_the_summary(
    tmp_path: Path, sig: signal.Signals, status: int, name: str
) -> None:
    log = tmp_path / "run.log"
    # signalled well into the run (its temporary log has grown past one buffer)
    rc, out, err = signalled_run(
        log,
        200_000,
        sig,
        "--no-progress",
        "--json",
        "--duration",
        "3600",
        "--log",
        str(log),
    )
    assert rc == status, err
    s = json.loads(out)  # the summary, one object
    assert s["interrupted"] == name
    assert 0 < s["sim_total_s"] < 3600
    assert [q.name for q in tmp_path.iterdir()] == ["run.log"]
    text = log.read_text()
    assert text.endswith("\n")
    lines = text.splitlines()
    assert len(lines) == s["frames"]  # every frame the run saw, none lost
    sec, usec = lines[-1].split()[0][1:-1].split(".")
    last = (int(sec) - 1700000000) + int(usec) * 1e-6
    # the log runs up to the stop (a frame goes out at least every 40 ms)
    assert s["sim_total_s"] - 0.041 <= last <= s["sim_total_s"] + 1e-9
    # analyze reads it (no half line)
    a = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "locomata"), "analyze", "--json", str(log)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert a.returncode == 0, a.stderr


def test_the_text_summary_says_it_was_interrupted(tmp_path: Path) -> None:
    p = subprocess.Popen(
        [
            str(built()),
            "--no-progress",
            "--duration",
            "3600",
            "--log",
            str(tmp_path / "x.log"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # the temporary log exists once host_sim is set up (its handlers are installed before)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(tmp_path.iterdir()):
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    out, _ = p.communicate(timeout=60)
    assert p.returncode == 143
    assert "interrupted                  by SIGTERM at t = " in out


# ---- options ---------------------------------------------------------------------------------

USAGE = [
    (["--duration", "1e6"], "--duration: 1e6 is outside 0..3600"),
    (["--duration", "3600.5"], "--duration: 3600.5 is outside 0..3600"),
    (["--seed", " -5"], "--seed: ' -5' is not a whole number 0..4294967295"),
    (["--seed", "+5"], "--seed: '+5' is not a whole number"),
    (["--seed", "5 "], "--seed: '5 ' is not a whole number"),
    (["--seed", "4294967296"], "--seed: '4294967296' is not a whole number"),
    (["--log", "--no-progress"], "--log needs a value, got the option '--no-progress'"),
    (["--trace", "--json"], "--trace needs a value, got the option '--json'"),
    (["--gait", "-h"], "--gait needs a value, got the option '-h'"),
    (["--settle", "100"], "--settle: 100 is outside 0.2..60"),
    (["--step", "1"], "--step: 1 is outside 0.0001..0.02"),
    (["--iterations", "5000"], "--iterations: 5000 is outside 0..1000"),
    (["--cycle-time", "100"], "--cycle-time: 100 is outside 0.1..65.535"),
    (["--hip-speed-scale", "30"], "--hip-speed-scale: 30 is outside 0.05..20"),
    (
        ["--transfer-speed-scale", "30"],
        "--transfer-speed-scale: 30 is outside 0.05..20",
    ),
    (
        ["--hip-rate-profile", "--json"],
        "--hip-rate-profile needs a value, got the option",
    ),
    (
        ["--hip-rate-profile", "steps:0=0"],
        "--hip-rate-profile 'steps:0=0': step 1 rate 0",
    ),
    (["--schedule", "--json"], "--schedule needs a value, got the option"),
    (
        ["--schedule", "0:crawl,5:crawl:0"],
        "--schedule '0:crawl,5:crawl:0': entry 2 TAU 0 is outside 0.1..65.535",
    ),
]


@pytest.mark.parametrize(("args", "message"), USAGE)
def test_bad_option_values_are_usage_errors(
    tmp_path: Path, args: list[str], message: str
) -> None:
    proc = run(*args, cwd=tmp_path)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert list(tmp_path.iterdir()) == []  # no file named --no-progress


def test_a_value_starting_with_a_dash_can_be_given_with_equals(tmp_path: Path) -> None:
    proc = run("--duration", "1", "--log=-odd.log", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "-odd.log").stat().st_size > 0


def test_a_negative_number_still_gets_the_range_message() -> None:
    proc = run("--duration", "-5")
    assert proc.returncode == 2
    assert "--duration: -5 is outside 0..3600" in proc.stderr


def test_the_help_states_the_bounds() -> None:
    text = run("--help").stdout
    assert "walking time after START, 0..3600" in text
    assert "--seed N               random seed, 0..4294967295" in text
    assert "130/143 stopped by SIGINT/SIGTERM" in text


# ---- gait files ------------------------------------------------------------------------------


def gait_file(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "g.json"
    p.write_text(text)
    return p


def test_a_repeated_key_is_named(tmp_path: Path) -> None:
    d = json.dumps(CRAWL)
    f = gait_file(
        tmp_path,
        f'{{"matrix": {d}, "durations": [2,1,2,1,2,1,2,1], "durations": [1,1,1,1,1,1,1,1]}}',
    )
    proc = run("--json", "--gait-file", str(f))
    assert proc.returncode == 2
    assert (
        json.loads(proc.stdout)["error"]
        == f"--gait-file {f}: key 'durations' appears more than once"
    )


def test_a_nul_escape_in_a_string_is_refused_not_cut_short(tmp_path: Path) -> None:
    # cJSON turns \u0000 into a NUL that ends its C string: "1\u00000" would read as "1"
    # and the file would be accepted as another gait (found by fuzzing, docs/fuzzing.md).
    f = gait_file(
        tmp_path, '{"matrix": ["1\\u00000", "0\\u00001"],\n "durations": [1, 1]}'
    )
    proc = run("--gait-file", str(f))
    assert proc.returncode == 2
    assert f"--gait-file {f}: line 1: a string holds \\u0000 (NUL)" in proc.stderr
    # An escaped backslash before "u0000" is no NUL: the text is the six characters \u0000.
    d = json.dumps(CRAWL)
    ok = gait_file(
        tmp_path, f'{{"matrix": {d}, "durations": [2,1,2,1,2,1,2,1], "n": "\\\\u0000"}}'
    )
    assert run("--gait-file", str(ok), "--duration", "1").returncode == 0


def test_a_repeated_key_deeper_down_is_named(tmp_path: Path) -> None:
    d = json.dumps(CRAWL)
    f = gait_file(
        tmp_path,
        f'{{"matrix": {d}, "durations": [2,1,2,1,2,1,2,1], "x": {{"a": 1, "a": 2}}}}',
    )
    proc = run("--gait-file", str(f))
    assert proc.returncode == 2
    assert "key 'a' appears more than once" in proc.stderr


def test_both_forms_of_the_same_gait_are_accepted(tmp_path: Path) -> None:
    # what `locomata theory convert --json` prints: matrix and formula together
    convert = subprocess.run(
        [
            str(ROOT / ".venv" / "bin" / "locomata"),
            "theory",
            "convert",
            "--json",
            "--matrix",
            ",".join(CRAWL),
            "--durations",
            "2,1,2,1,2,1,2,1",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    f = gait_file(tmp_path, convert.stdout)
    proc = run("--json", "--gait-file", str(f), "--duration", "1")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["gait"] == "crawl"


def test_forms_that_contradict_each_other_are_refused(tmp_path: Path) -> None:
    f = gait_file(
        tmp_path,
        json.dumps(
            {
                "matrix": CRAWL,
                "durations": [2, 1, 2, 1, 2, 1, 2, 1],
                "beta": ["7/8"] * 4,
                "phi": ["1/2", "3/4", "1/4"],
            }
        ),
    )
    proc = run("--gait-file", str(f))
    assert proc.returncode == 2
    assert (
        "fields 'matrix'/'durations' and 'beta'/'phi' describe different gaits"
        in proc.stderr
    )


def test_too_many_ticks_is_a_usage_error_naming_the_field(tmp_path: Path) -> None:
    # sum 21475 ticks: at the controller node's boot tick of 100 ms that is over 2^31 us
    f = gait_file(
        tmp_path,
        json.dumps({"matrix": CRAWL, "durations": [21468, 1, 2, 1, 2, 1, 2, 1]}),
    )
    proc = run("--json", "--gait-file", str(f))
    assert proc.returncode == 2
    err = json.loads(proc.stdout)["error"]
    assert err.startswith(
        f"--gait-file {f}: field 'durations': a cycle of 21478 ticks is too many"
    )


def test_a_tick_under_a_microsecond_names_tau(tmp_path: Path) -> None:
    f = gait_file(
        tmp_path,
        json.dumps(
            {"beta": ["11/12"] * 4, "phi": ["1/2", "3/4", "1/4"], "tau": 999996}
        ),
    )
    # 999996 ticks in 0.5 s: half a microsecond each
    proc = run("--gait-file", str(f), "--cycle-time", "0.5")
    assert proc.returncode == 2
    assert "field 'tau': a cycle of 999996 ticks is too many" in proc.stderr
