"""host_sim under --json: an error of any exit status prints one JSON object
{"error": MESSAGE, "exit_status": N} on stdout, MESSAGE being stderr's message (the project's
convention, issue 9); without --json stdout stays empty on error."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.python.host_sim_binary import cli as run

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"


CASES = [
    # usage errors (exit 2), also when --json comes after the bad option
    (["--json", "--duration", "soon"], 2, "--duration: 'soon' is not a number"),
    (["--controller", "fuzzy", "--json"], 2, "--controller: 'fuzzy' is not one of"),
    (["--json", "--frobnicate"], 2, "unknown option '--frobnicate'"),
    (
        ["--json", "--gait", "gallop_of_doom"],
        2,
        "--gait: unknown gait 'gallop_of_doom'",
    ),
    (
        ["--json", "--gait-file", "/nonexistent/g.json"],
        2,
        "/nonexistent/g.json: cannot open",
    ),
    (
        ["--json", "--log", "/nonexistent/dir/x.log"],
        2,
        "--log /nonexistent/dir/x.log: cannot create",
    ),
    # a runtime error (exit 1) on any kernel: SocketCAN interface names are at most 15 chars
    (
        ["--json", "--can", "a_very_long_interface0"],
        1,
        "interface name longer than 15 characters",
    ),
]


@pytest.mark.parametrize(("args", "status", "message"), CASES)
def test_an_error_under_json_is_one_json_object_with_the_stderr_message(
    args: list[str], status: int, message: str
) -> None:
    proc = run(*args)
    assert proc.returncode == status
    err = json.loads(proc.stdout)  # the whole of stdout: one object
    assert set(err) == {"error", "exit_status"}
    assert err["exit_status"] == status
    assert message in err["error"]
    # the same message as on stderr ("host_sim: MESSAGE")
    assert proc.stderr.splitlines()[0] == f"host_sim: {err['error']}"


def test_without_json_an_error_prints_nothing_on_stdout() -> None:
    proc = run("--duration", "soon")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "--duration: 'soon' is not a number" in proc.stderr


def test_help_and_list_gaits_are_unaffected_by_the_error_convention() -> None:
    proc = run("--json", "--list-gaits")
    assert proc.returncode == 0
    assert isinstance(json.loads(proc.stdout), list)
