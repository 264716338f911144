"""host_sim's --help states a default for every option that has one; a run with no options
must use exactly those (issue 9: --help once said the default cycle time was 3 s while runs
used 6 s).  The defaults are read out of the help text and compared with the run's --json
summary and its log, so help and behaviour cannot drift apart again."""

from __future__ import annotations

import datetime
import json
import re
import subprocess
import tempfile
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import ROOT, built, locked_make

HOST_SIM = ROOT / "host_sim" / "host_sim"

OPTION = re.compile(r"^  (?:-h, )?(--[a-z][a-z-]*)(?: [A-Z]+)?(?:\s|$)")
DEFAULT = re.compile(r"\(default ([^);]+)")


def help_defaults() -> dict[str, str]:
    """Option -> the text after "(default " in its help entry."""
    out = subprocess.run(
        [str(built()), "--help"], capture_output=True, text=True, check=True
    ).stdout
    blocks: dict[str, str] = {}
    current = None
    for line in out.splitlines():
        m = OPTION.match(line)
        if m:
            current = m.group(1)
            blocks[current] = line
        elif current is not None and line.startswith("      "):
            blocks[current] += " " + line.strip()
        else:
            current = None
    found: dict[str, str] = {}
    for opt, text in blocks.items():
        d = DEFAULT.search(" ".join(text.split()))
        if d:
            found[opt] = d.group(1).strip()
    return found


@cache
def default_run(tmp: str) -> tuple[dict[str, Any], str]:
    log = Path(tmp) / "default.log"
    proc = subprocess.run(
        [str(built()), "--json", "--no-progress", "--log", str(log)],
        capture_output=True,
        text=True,
        check=True,
        cwd="/",  # the built-in machine description: runs from any directory
        timeout=300,
    )
    first = log.read_text().split("\n", 1)[0]
    return json.loads(proc.stdout), first


def seconds(v: str) -> float:
    """'6 s' -> 6.0, '0.004 s' -> 0.004, '1' -> 1.0"""
    return float(v.split()[0])


def check_epoch(v: str, s: dict[str, Any], first_line: str) -> None:
    epoch = int(v.split()[0])
    assert s["log_epoch_s"] == epoch
    # the log's first frame: (EPOCH.002000) -- the epoch plus the first control tick
    assert s["control_period_s"] == 0.002
    assert first_line.startswith(f"({epoch:010d}.002000) ")
    # and the date the help gives for it is that epoch's
    date = datetime.datetime.fromtimestamp(epoch, datetime.UTC)
    assert date.strftime("%Y-%m-%d %H:%M:%S UTC") in v


def check_record_rate(v: str, s: dict[str, Any], first_line: str) -> None:
    """--record's default rate: a recording made without --record-rate says it in its
    header and has that many samples per second (a run of its own: the default run does not
    record)."""
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "r.jsonl"
        subprocess.run(
            [str(built()), "--no-progress", "--duration", "0.5", "--record", str(rec)],
            capture_output=True,
            check=True,
            timeout=60,
        )
        lines = rec.read_text().splitlines()
    hz = int(v)
    assert json.loads(lines[0])["rate_hz"] == hz
    # 0.5 s settle + 0.5 s walking: samples at 0, 1/hz, ..., 1 s and the end line
    assert len(lines) == 1 + (hz + 1) + 1


def check_image_guard(v: str, s: dict[str, Any], _: str) -> None:
    # only with --controller-image: an image run without the option is the run with the
    # stated default (the same image section, CPU times apart)
    assert_eq(v, "0.0002 s")
    locked_make("firmware-stm32f0")
    image = ROOT / "build" / "stm32f0" / "locomata-ctrl.elf"
    sections = []
    for extra in ([], ["--image-guard", v.split()[0]]):
        done = subprocess.run(
            [str(built()), "--controller-image", str(image), *extra, "--duration", "0.5",
             "--no-progress", "--json"],
            capture_output=True, text=True, check=True, timeout=120,
        )  # fmt: skip
        m = json.loads(done.stdout)["image"]
        for key in ("cpu_time_s", "emulated_per_cpu"):
            m.pop(key)
        sections.append(m)
    assert_eq(sections[0], sections[1])
    assert_eq("image" in s, False)


#: option -> check(help default, summary, first log line)
CHECKS: dict[str, Callable[[str, dict[str, Any], str], None]] = {
    "--gait": lambda v, s, _: assert_eq(s["gait"], v),
    "--controller": lambda v, s, _: assert_eq(s["controller"], v),
    "--cycle-time": lambda v, s, _: assert_eq(s["tau_s"], seconds(v)),
    "--hip-speed-scale": lambda v, s, _: assert_eq(
        s["hip_speed_scale"], [seconds(v)] * s["legs"]
    ),
    "--transfer-speed-scale": lambda v, s, _: assert_eq(
        s["transfer_speed_scale"], [seconds(v)] * s["legs"]
    ),
    "--hip-rate-profile": lambda v, s, _: (
        assert_eq(v, "none: r = 1"),
        assert_eq(s["hip_rate_profile"], None),
        assert_eq(
            (s["hip_rate_min"], s["hip_rate_max"], s["hip_rate_mean"]), (1, 1, 1)
        ),
    ),
    "--schedule": lambda v, s, _: (
        assert_eq(v, "none"),
        assert_eq(s["schedule"], None),
        assert_eq(s["transitions"], []),
    ),
    "--machine": lambda v, s, _: assert_eq(s["machine"], v),
    "--duration": lambda v, s, _: (
        assert_eq(s["duration_s"], seconds(v)),
        assert_eq(s["sim_time_s"], seconds(v)),
    ),
    "--settle": lambda v, s, _: (
        assert_eq(s["settle_s"], seconds(v)),
        # START goes out at the first step at or after the settle time
        assert_eq(s["start_s"], pytest.approx(seconds(v), abs=s["step_s"])),
    ),
    "--seed": lambda v, s, _: assert_eq(s["seed"], int(v)),
    "--time-every": lambda v, s, _: assert_eq(s["timing"]["every"], int(v)),
    "--realtime": lambda v, s, _: assert_eq(s["realtime"], not v.startswith("off")),
    "--log-epoch": check_epoch,
    "--can": lambda v, s, _: assert_eq(s["bus"], v),
    "--role": lambda v, s, _: assert_eq(s["role"], v),
    "--record-rate": check_record_rate,
    # without it the host-built node: no "image" section in the summary
    "--controller-image": lambda v, s, _: (
        assert_eq(v.split(":")[0], "none"),
        assert_eq("image" in s, False),
    ),
    "--image-guard": check_image_guard,
}


def assert_eq(a: object, b: object) -> None:
    assert a == b


def test_help_states_a_default_for_each_option_this_test_checks() -> None:
    # a default added to --help without a check here (or a check whose default the help no
    # longer states) fails: every stated default is compared with a run
    assert set(help_defaults()) == set(CHECKS)


@pytest.mark.parametrize("option", sorted(CHECKS))
def test_the_default_in_help_is_what_a_run_without_options_uses(
    option: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    tmp = tmp_path_factory.getbasetemp() / "defaults"
    tmp.mkdir(exist_ok=True)
    summary, first_line = default_run(str(tmp))
    value = help_defaults()[option]
    CHECKS[option](value, summary, first_line)


def test_the_default_cycle_time_is_six_seconds_in_help_and_run(
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    # the defect the issue names, stated directly
    assert help_defaults()["--cycle-time"] == "6 s"
    tmp = tmp_path_factory.getbasetemp() / "defaults"
    tmp.mkdir(exist_ok=True)
    assert default_run(str(tmp))[0]["tau_s"] == 6.0
