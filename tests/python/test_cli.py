"""The command line itself: lazy imports, ``python -m locomata``, errors under --json."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from locomata import analysis_cli, cli, readers, sources, tracks

HEAVY = ("numpy", "cantools", "can", "matplotlib")

PROBE = """
import json, sys
from locomata import cli
try:
    status = cli.main(sys.argv[1:])
except SystemExit as exc:
    status = exc.code
heavy = sorted({m.split(".")[0] for m in sys.modules} & set(HEAVY))
print(json.dumps({"status": status, "heavy": heavy}), file=sys.stderr)
""".replace("HEAVY", repr(HEAVY))


def probe(*argv: str) -> dict[str, object]:
    """Run the CLI in a fresh interpreter; its exit status and the heavy modules it loaded."""
    r = subprocess.run(
        [sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, check=True
    )
    return dict(json.loads(r.stderr.strip().splitlines()[-1]))


@pytest.mark.parametrize(
    "argv",
    [
        ["--version"],
        ["--help"],
        ["theory", "classify", "--matrix", "01,11,00", "--json"],
        [
            "theory",
            "convert",
            "--beta",
            "3/4,3/4,3/4,3/4",
            "--phi",
            "1/2,1/4,3/4",
            "--json",
        ],
        ["theory", "catalog", "--json"],
        ["theory", "enumerate", "--legs", "3", "--json"],
        ["theory", "hildebrand", "--json"],
    ],
)
def test_version_help_and_theory_load_no_numpy_cantools_python_can_or_matplotlib(
    argv: list[str],
) -> None:
    got = probe(*argv)
    assert got["status"] == 0
    assert got["heavy"] == []


def test_analyze_loads_what_it_uses() -> None:
    # The probe itself: analyze does load numpy, cantools and python-can (not matplotlib).
    log = Path(__file__).resolve().parent.parent / "data" / "crawl_small.log"
    got = probe("analyze", "--json", str(log))
    assert got["status"] == 0 and got["heavy"] == ["can", "cantools", "numpy"]


def test_python_dash_m_locomata_cli_reports_usage_errors_too() -> None:
    # (scripts/vm/check_vcan.py and test_record.py run `python -m locomata.cli`.)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "locomata.cli",
            "analyze",
            "--json",
            "/nonexistent/x.log",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 2
    assert r.stderr == "locomata: error: /nonexistent/x.log: no such file\n"
    assert json.loads(r.stdout)["error"] == "/nonexistent/x.log: no such file"


def test_python_dash_m_locomata_is_the_command_line() -> None:
    r = subprocess.run(
        [sys.executable, "-m", "locomata", "--version"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert (
        r.returncode == 0
        and r.stdout == f"locomata {__import__('locomata').__version__}\n"
    )
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "locomata",
            "theory",
            "classify",
            "--matrix",
            "0110,1001",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0 and json.loads(r.stdout)["connected"] is False


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["analyze", "--json", "/nonexistent/x.log"],
            "/nonexistent/x.log: no such file",
        ),
        (["analyze", "--json", "--merge", "9", "x.log"], None),
        (
            ["analyze", "--json", "--source", "feet", "x.log"],
            "argument --source: invalid choice",
        ),
        (
            ["diagram", "--json", "-o", "x.gif", "x.log"],
            "-o 'x.gif': unknown picture suffix '.gif'",
        ),
        (["theory", "classify", "--json", "--matrix", "012"], None),
        (["record", "--json", "--interface", "nosuchbus"], None),
    ],
)
def test_every_exit_2_prints_the_error_as_json_under_json_and_on_stderr(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str | None
) -> None:
    assert cli.main(argv) == 2
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert set(out) >= {"error"}
    # The stderr message is the same text (argparse's after its usage line).
    assert cap.err.rstrip("\n").endswith(f"error: {out['error']}")
    if message is not None:
        assert message in out["error"]


def test_without_json_an_exit_2_prints_nothing_on_stdout(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert cli.main(["analyze", "/nonexistent/x.log"]) == 2
    cap = capsys.readouterr()
    assert (
        cap.out == ""
        and cap.err == "locomata: error: /nonexistent/x.log: no such file\n"
    )


def test_the_light_modules_agree_with_the_pipeline() -> None:
    # analysis_cli and sources are imported at registration (no numpy): their copies of the
    # reader names must be the readers' own.
    assert analysis_cli.READERS == readers.READERS
    assert sources.SOURCES == ("contact", "command", "hbits")
    assert tracks.frame_ids("command")[0] == [tracks.CTRL_STATUS]


def test_the_reconstruction_needs_numpy_and_the_theory_only() -> None:
    # The state functions and the reconstruction (a replay viewer, a sweep) load neither the
    # DBC's cantools nor python-can; the CAN readers are loaded by who reads CAN.
    code = (
        "import sys, locomata.reconstruct, locomata.tracks\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & set("
        + repr(HEAVY)
        + ")))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "['numpy']"


def test_an_exit_1_prints_the_error_as_json_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / "empty.log"
    empty.write_text("")
    for argv in (
        ["analyze", "--json", str(empty)],
        ["diagram", "--json", "-o", str(tmp_path / "d.png"), str(empty)],
    ):
        assert cli.main(argv) == 1
        cap = capsys.readouterr()
        out = json.loads(cap.out)
        want = f"{empty}: empty log: no CAN frames"
        assert out["error"] == want and out["file"] == str(empty)
        assert cap.err == f"locomata: {want}\n"
