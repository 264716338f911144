"""Bad input to analyze, diagram and theory (issue 10): a clear message naming the file, line
or record, frame id or field, exit status 2 (1 for no answer), never a traceback and never a
silent wrong answer."""

from __future__ import annotations

import gzip
import json
import os
from pathlib import Path

import pytest
from locomata import cli
from locomata.readers import base, candump, pycan

DATA = Path(__file__).resolve().parent.parent / "data"
CRAWL = DATA / "crawl_small.log"
READERS = ("fast", "python-can") if candump.AVAILABLE else ("python-can",)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def crawl_lines() -> list[str]:
    return CRAWL.read_text().splitlines(keepends=True)


# --- 1. data fields and lines too long ---------------------------------------------------------


@pytest.mark.parametrize("reader", READERS)
@pytest.mark.parametrize("nbytes", [65, 40000])
def test_a_data_field_longer_than_64_bytes_is_named_with_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], reader: str, nbytes: int
) -> None:
    lines = crawl_lines()
    lines.insert(5, "(1700000000.010000) vcan0 123#" + "00" * nbytes + "\n")
    log = tmp_path / "long.log"
    log.write_text("".join(lines))
    status, _, err = run(capsys, "analyze", str(log), "--reader", reader)
    assert status == 2
    assert (
        f"long.log, line 6: data field of {nbytes} bytes (a CAN frame carries at most 64)"
        in (err)
    )
    assert "Traceback" not in err
    # skippable, and the rest of the log is the crawl as before
    status, out, err = run(
        capsys, "analyze", str(log), "--reader", reader, "--skip-bad", "--json"
    )
    assert status == 0, err
    rep = json.loads(out)
    assert rep["skipped"] == [
        {
            "line": 6,
            "reason": f"data field of {nbytes} bytes (a CAN frame carries at most 64)",
        }
    ]
    status, clean, _ = run(capsys, "analyze", str(CRAWL), "--reader", reader, "--json")
    want = json.loads(clean)
    assert rep["matrix"] == want["matrix"] and rep["durations_s"] == want["durations_s"]
    assert rep["frames"] == want["frames"]


def test_diagram_names_a_long_data_field_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "long.log"
    log.write_text("(1700000000.010000) vcan0 123#" + "00" * 32768 + "\n")
    for extra in ((), ("--skip-bad",)):
        status, _, err = run(
            capsys, "diagram", str(log), "-o", str(tmp_path / "d.png"), *extra
        )
        assert status in (1, 2) and "Traceback" not in err
    status, _, err = run(capsys, "diagram", str(log), "-o", str(tmp_path / "d.png"))
    assert status == 2
    assert "line 1: data field of 32768 bytes" in err


@pytest.mark.parametrize("reader", READERS)
def test_an_over_long_line_is_refused_naming_it_without_reading_it_whole(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    reader: str,
) -> None:
    monkeypatch.setattr(base, "MAX_LINE_BYTES", 1000)
    monkeypatch.setattr(candump, "MAX_LINE_BYTES", 1000)
    monkeypatch.setattr(pycan, "MAX_LINE_BYTES", 1000)
    lines = crawl_lines()
    lines.insert(3, "x" * 5000 + "\n")
    log = tmp_path / "wide.log"
    log.write_text("".join(lines))
    status, _, err = run(capsys, "analyze", str(log), "--reader", reader)
    assert status == 2
    assert "wide.log, line 4: malformed line: line of " in err
    assert "bytes is too long (at most 1000)" in err
    status, out, err = run(
        capsys, "analyze", str(log), "--reader", reader, "--skip-bad", "--json"
    )
    assert status == 0, err
    assert [s["line"] for s in json.loads(out)["skipped"]] == [4]


def test_the_fast_reader_never_copies_an_over_long_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A line longer than a chunk (here 4 KiB chunks, a 1 MiB line) is refused from its
    positions alone: python-can's line parser is never handed it."""
    if not candump.AVAILABLE:
        pytest.skip("compiled scanner not built")
    monkeypatch.setattr(candump, "MAX_LINE_BYTES", 1 << 16)
    seen: list[int] = []
    real = candump._slow_line
    monkeypatch.setattr(candump, "_slow_line", lambda t: seen.append(len(t)) or real(t))
    log = tmp_path / "one.log"
    log.write_bytes(b"(1700000000.000000) vcan0 123#00\n" + b"y" * (1 << 20))
    scanned: list[int] = []
    real_scan = candump.scan
    monkeypatch.setattr(
        candump, "scan", lambda t, w: scanned.append(t.size) or real_scan(t, w)
    )
    with pytest.raises(
        base.LogError, match=r"line 2: malformed line: line of 1048576 bytes"
    ):
        candump.read(log, [0x181], chunk_bytes=4096)
    assert all(n <= 1 << 16 for n in seen)
    assert scanned and all(n <= 4096 for n in scanned)  # the long line is never scanned


# --- 2. compressed logs --------------------------------------------------------------------


def test_a_truncated_gz_log_is_named_with_how_far_it_got(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    whole = gzip.compress(CRAWL.read_bytes())
    log = tmp_path / "cut.log.gz"
    log.write_bytes(whole[: len(whole) // 2])
    status, out, err = run(capsys, "analyze", str(log), "--json")
    assert status == 2
    assert "Traceback" not in err
    assert "cut.log.gz: a truncated compressed file: " in err
    assert "line(s) read)" in err
    assert json.loads(out)["file"] == str(log)


@pytest.mark.parametrize("suffix", [".log.gz", ".asc.gz", ".trc.gz"])
def test_a_corrupt_gz_log_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    log = tmp_path / ("bad" + suffix)
    log.write_bytes(b"this is not gzip data at all\n")
    status, _, err = run(capsys, "analyze", str(log))
    assert status == 2
    assert f"bad{suffix}: a corrupt compressed file: " in err
    assert "after line 0" in err
    whole = bytearray(gzip.compress(CRAWL.read_bytes()))
    whole[len(whole) // 2] ^= 0xFF  # a flipped byte in the deflate stream
    log.write_bytes(bytes(whole))
    status, _, err = run(capsys, "analyze", str(log), "--skip-bad")
    assert status == 2 and "Traceback" not in err
    assert f"bad{suffix}: " in err


# --- 5. not a regular file ----------------------------------------------------------------


def test_a_directory_is_named_as_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = tmp_path / "logs.log"
    d.mkdir()
    for cmd in (
        ("analyze", str(d)),
        ("diagram", str(d), "-o", str(tmp_path / "x.png")),
    ):
        status, _, err = run(capsys, *cmd)
        assert status == 2
        assert f"{d}: is a directory, not a log file" in err


def test_a_fifo_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fifo = tmp_path / "live.log"
    os.mkfifo(fifo)
    status, _, err = run(capsys, "analyze", str(fifo))
    assert status == 2
    assert f"{fifo}: is a FIFO (named pipe), not a regular file" in err


# --- 3. numbers with too many digits ------------------------------------------------------

MANY = "1" * 5000


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (
            ("convert", "--matrix", "0,1", "--durations", f"1,{MANY}"),
            "--durations: duration t_2",
        ),
        (
            ("convert", "--matrix", "0,1", "--durations", f"1/{MANY},1"),
            "--durations: duration t_1",
        ),
        (
            ("convert", "--matrix", "0,1", "--durations", f".{MANY},1"),
            "--durations: duration t_1",
        ),
        (
            ("convert", "--beta", f"1/2,1/2,1/{MANY},1/2", "--phi", "1/2,0,1/2"),
            "--beta: beta_3",
        ),
        (
            ("convert", "--beta", "1/2,1/2,1/2,1/2", "--phi", f"1/2,0,{MANY}/2"),
            "--phi: phi_4",
        ),
        (
            ("classify", "--matrix", "0,1", "--durations", f"{MANY},1"),
            "--durations: duration t_1",
        ),
    ],
)
@pytest.mark.parametrize("as_json", [False, True])
def test_a_number_of_too_many_digits_is_named_with_its_option(
    capsys: pytest.CaptureFixture[str], argv: tuple[str, ...], named: str, as_json: bool
) -> None:
    extra = ("--json",) if as_json else ()
    status, out, err = run(capsys, "theory", *argv, *extra)
    assert status == 2
    assert "Traceback" not in err
    assert f"locomata: error: {named} " in err
    assert "too many digits (5000; at most 4300 in a numerator or denominator)" in err
    assert len(err) < 400  # the number is not echoed whole
    if as_json:
        assert "too many digits" in json.loads(out)["error"]


def test_4300_digits_are_still_read_and_a_too_long_result_is_an_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, _ = run(
        capsys,
        "theory",
        "convert",
        "--matrix",
        "0,1",
        "--durations",
        f"{'1' * 4300},1",
        "--json",
    )
    assert status == 0
    assert json.loads(out)["durations"] == [int("1" * 4300), 1]
    d, e = "3" * 3000, "7" * 2999 + "1"  # the sum's denominator has about 6000 digits
    status, out, err = run(
        capsys,
        "theory",
        "classify",
        "--matrix",
        "0,1",
        "--durations",
        f"1/{d},1/{e}",
        "--json",
    )
    assert status == 2 and "Traceback" not in err
    assert "an exact result has more than 4300 digits, too many to print" in err
    assert "too many to print" in json.loads(out)["error"]


# --- 4. order, duplicates, missing legs, TRC garbage ----------------------------------------


def crawl_json(capsys: pytest.CaptureFixture[str], *extra: str) -> dict:  # type: ignore[type-arg]
    status, out, err = run(capsys, "analyze", str(CRAWL), "--json", *extra)
    assert status == 0, err
    return json.loads(out)  # type: ignore[no-any-return]


@pytest.mark.parametrize("reader", READERS)
def test_timestamps_going_back_are_named_and_sort_reorders_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], reader: str
) -> None:
    lines = crawl_lines()
    half = len(lines) // 2
    log = tmp_path / "rev.log"
    log.write_text("".join(lines[:half] + lines[half:][::-1]))
    status, out, err = run(capsys, "analyze", str(log), "--reader", reader, "--json")
    assert status == 2
    # the first LEG_FB frame of the reversed half (line 894 holds the last frame of the
    # log, a LEG_FB_4 at 6.300 s; line 900 the LEG_FB_4 of 6.280 s)
    msg = (
        "rev.log, line 900: timestamp goes backwards: frame 0x184 at 1700000006.280000 s is "
        "0.020000 s before the frame at line 894 (1700000006.300000 s); the frames are out "
        "of order (--sort reorders them by time)"
    )
    assert msg in err and msg in json.loads(out)["error"]
    status, out, err = run(
        capsys, "analyze", str(log), "--reader", reader, "--json", "--sort"
    )
    assert status == 0, err
    got, want = json.loads(out), crawl_json(capsys, "--reader", reader)
    for key in ("matrix", "durations_s", "tau_s", "beta", "phi", "t0_s", "lost_frames"):
        assert got[key] == want[key], key
    # --sort changes nothing on a log in order
    assert crawl_json(capsys, "--reader", reader, "--sort") == want


def test_duplicated_frames_are_reported_in_text_and_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "dup.log"
    log.write_text("".join(x + x for x in crawl_lines()))
    status, out, err = run(capsys, "analyze", str(log))
    assert status == 0, err
    frames = next(x for x in out.splitlines() if x.startswith("frames "))
    assert (
        "leg 1: 0 lost in 0 gap(s), 193 repeated (duplicate sequence number)" in frames
    )
    status, out, _ = run(capsys, "analyze", str(log), "--json")
    lost = json.loads(out)["lost_frames"]
    assert [lost[k]["repeated"] for k in "1234"] == [193, 193, 196, 193]
    assert [lost[k]["frames"] for k in "1234"] == [386, 386, 392, 386]
    status, out, _ = run(capsys, "analyze", str(CRAWL))
    assert "repeated" not in out


def test_missing_legs_are_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "legs12.log"
    log.write_text(
        "".join(x for x in crawl_lines() if x.split()[2][:3] not in ("183", "184"))
    )
    status, out, err = run(capsys, "analyze", str(log), "--json")
    assert status == 2
    msg = (
        "legs12.log: no LEG_FB frames of leg(s) 3, 4, though the log holds other frames of "
        "legs up to 4 (FAULT, ACT_CMD or HEARTBEAT); give --legs 2 to analyze legs 1..2 alone"
    )
    assert msg in err and msg in json.loads(out)["error"]
    status, out, err = run(capsys, "analyze", str(log), "--legs", "2", "--json")
    assert status == 0, err
    assert json.loads(out)["legs_missing"] == []
    status, out, err = run(capsys, "analyze", str(log), "--legs", "4")
    assert status == 1
    assert "no observations of legs 3, 4" in err
    # a leg in the middle: legs_missing in the JSON and a line in the text
    mid = tmp_path / "no3.log"
    mid.write_text("".join(x for x in crawl_lines() if x.split()[2][:3] != "183"))
    status, out, err = run(capsys, "analyze", str(mid), "--json")
    assert status == 1 and "no3.log: no observations of leg 3" in err
    assert json.loads(out)["legs_missing"] == [3]
    assert crawl_json(capsys)["legs_missing"] == []


def test_the_missing_legs_line_of_the_text_report() -> None:
    from locomata import pipeline, reconstruct, report

    obs = pipeline.observe(str(CRAWL))
    obs.legs_missing = [3]
    result = pipeline.reconstruct_gait(obs, reconstruct.Options())
    text = report.report_text(result)
    assert (
        "missing   no LEG_FB frames of leg(s) 3 (legs 1..4; their tracks are absent)"
        in text
    )
    assert "missing" not in report.report_text(
        pipeline.analyze_file(str(CRAWL), reconstruct.Options())
    )


TRC = DATA / "python-can" / "test_CanMessage_V2_1.trc"


@pytest.mark.parametrize(
    ("garbage", "why"),
    [
        ("garbage", "not a TRC message line (no message number): 'garbage'"),
        (
            "hello there this is no trc line",
            "not a TRC message line (no message number)",
        ),
        (
            "     14 1.0",
            "not a TRC message line (too few columns for TRC V2_1): '14 1.0'",
        ),
    ],
)
def test_a_garbage_line_in_a_trc_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], garbage: str, why: str
) -> None:
    lines = TRC.read_text().splitlines(keepends=True)
    lines.insert(22, garbage + "\n")
    log = tmp_path / "g.trc"
    log.write_text("".join(lines))
    status, _, err = run(capsys, "analyze", str(log))
    assert status == 2
    assert f"g.trc, line 23: malformed line: {why}" in err
    status, _, err = run(capsys, "analyze", str(log), "--skip-bad", "--json")
    assert (
        status == 1
    )  # the fixture holds no LEG_FB frames: the same answer as without it
    assert "it holds 11 frame(s)" in err
    status, _, clean = run(capsys, "analyze", str(TRC))
    assert status == 1 and "it holds 11 frame(s)" in clean


# --- 5. LEG_FB frames of a kind never decoded ---------------------------------------------


def _rewrite_leg_fb(tmp_path: Path, name: str, how: str) -> Path:
    out = []
    for x in crawl_lines():
        t, ch, f = x.split()[:3]
        i, d = f.split("#", 1)
        if i.startswith("18") and i != "180":
            if how == "fd":
                x = f"{t} {ch} {i}##0{d}\n"
            elif how == "extended":
                x = f"{t} {ch} 00000{i}#{d}\n"
            else:
                x = f"{t} {ch} {i}#R\n"
        out.append(x)
    log = tmp_path / name
    log.write_text("".join(out))
    return log


@pytest.mark.parametrize("reader", READERS)
@pytest.mark.parametrize(
    ("how", "words", "key"),
    [
        ("fd", "CAN FD", "fd"),
        ("extended", "extended-id", "extended"),
        ("remote", "remote", "remote"),
    ],
)
def test_leg_fb_frames_of_a_kind_never_decoded_are_named(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    reader: str,
    how: str,
    words: str,
    key: str,
) -> None:
    log = _rewrite_leg_fb(tmp_path, f"{how}.log", how)
    status, out, err = run(capsys, "analyze", str(log), "--reader", reader, "--json")
    assert status == 1
    n = 775  # the crawl's LEG_FB frames
    msg = (
        f"{how}.log: no LEG_FB frames (ids 0x181-0x188) in the log: {n} {words} frame(s) with "
        "LEG_FB ids, which are never decoded (LEG_FB is a classic standard-id data frame)"
    )
    assert msg in err
    rep = json.loads(out)
    assert rep["ignored_frames"] == {key: n}
    assert rep["undecoded_frames"][key] == n


# --- 6. a failed picture write leaves nothing behind ---------------------------------------


def _fail_after_part(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make every figure's savefig write part of the picture, then fail as a full disk does."""
    from matplotlib.figure import Figure

    def savefig(self: object, fname: object, **kwargs: object) -> None:
        if hasattr(fname, "write"):
            fname.write(b"\x89PNG partial picture")
        else:
            Path(str(fname)).write_bytes(b"\x89PNG partial picture")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", savefig)


@pytest.mark.parametrize("existing", [False, True])
def test_a_failed_diagram_write_leaves_no_partial_file(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    existing: bool,
) -> None:
    out = tmp_path / "d.svg"
    if existing:
        out.write_bytes(b"the old picture")
    _fail_after_part(monkeypatch)
    status, _, err = run(capsys, "diagram", str(CRAWL), "-o", str(out))
    assert status == 2
    assert f"cannot write {str(out)!r}: No space left on device" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == (["d.svg"] if existing else [])
    if existing:
        assert out.read_bytes() == b"the old picture"


def test_a_failed_hildebrand_plot_leaves_no_partial_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "h.png"
    _fail_after_part(monkeypatch)
    status, _, err = run(capsys, "theory", "hildebrand", "--plot", str(out))
    assert status == 2
    assert f"cannot write plot {str(out)!r}: No space left on device" in err
    assert list(tmp_path.iterdir()) == []


def test_a_picture_is_written_whole_with_the_usual_mode(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "d.png"
    out.write_bytes(b"old")
    status, _, err = run(capsys, "diagram", str(CRAWL), "-o", str(out))
    assert status == 0, err
    assert out.read_bytes().startswith(b"\x89PNG")
    assert [p.name for p in tmp_path.iterdir()] == ["d.png"]
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
    status, _, err = run(
        capsys, "diagram", str(CRAWL), "-o", str(tmp_path / "no" / "d.png")
    )
    assert status == 2 and "No such file or directory" in err
