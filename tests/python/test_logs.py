"""Log readers: the fast candump reader equals python-can + cantools; every format round-trips."""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path

import can
import numpy as np
import pytest
from locomata import cli, pipeline, readers, reconstruct, report
from locomata.readers import candump, pycan

from tests.fuzz import candump_numpy
from tests.python import gaitgen

DATA = Path(__file__).resolve().parent.parent / "data"


#: The scanners the fast reader can run on: the compiled one (locomata._candump) and its
#: numpy oracle (tests/fuzz/candump_numpy.py).
SCANNERS = {"c": candump.scan_c, "numpy": candump_numpy.scan}
ENGINES = ("c", "numpy") if candump.AVAILABLE else ("numpy",)


@pytest.fixture(autouse=True, params=ENGINES)
def engine(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Every test here runs with each scanner behind the fast reader."""
    monkeypatch.setattr(candump, "scan", SCANNERS[request.param])
    return str(request.param)


LEG_FB = [0x180 + n for n in range(1, 9)]
ALL = [0x180, *LEG_FB]


def assert_same(a: readers.LogData, b: readers.LogData) -> None:
    assert a.frames == b.frames
    assert a.t0_s == b.t0_s
    assert a.span_us == b.span_us
    assert a.id_counts == b.id_counts
    assert a.ignored == b.ignored
    assert a.undecoded == b.undecoded
    assert a.skipped == b.skipped
    assert np.array_equal(a.decoded.frame_id, b.decoded.frame_id)
    assert np.array_equal(a.decoded.t_us, b.decoded.t_us)
    assert np.array_equal(a.decoded.line, b.decoded.line)
    assert sorted(a.decoded.signals) == sorted(b.decoded.signals)
    for k in a.decoded.signals:
        assert np.array_equal(a.decoded.signals[k], b.decoded.signals[k]), k


def test_fast_reader_equals_python_can_on_the_crawl_fixture() -> None:
    path = DATA / "crawl_small.log"
    a = candump.read(path, ALL)
    b = pycan.read(path, ALL)
    assert a.reader == "fast" and b.reader == "python-can"
    assert a.frames == 1786
    assert len(a.decoded) > 600
    assert_same(a, b)


def test_fast_reader_equals_python_can_on_unusual_but_valid_lines(
    tmp_path: Path,
) -> None:
    # Lines the strict numpy pattern does not take go to python-can one by one.
    lines = [
        "(1700000000.000000) vcan0 181#2001000000000000",
        "",
        "   (1700000000.010000) vcan0 181#2001000000000100",  # leading blanks
        "(1700000000.020000) can1 182#2001000000000000 R",  # python-can direction suffix
        "(1700000000.030000)\tvcan0\t183#2001000000000000",  # tabs
        "(1700000000.040000) vcan0 00000181#2001000000000200",  # extended id: not LEG_FB
        "(1700000000.050000) vcan0 181#R",  # remote frame
        "(1700000000.06) vcan0 184#2001000000000000",  # short fraction
        "(1700000000.070000) vcan0 181#2001000000000300\r",  # CRLF
        "(1700000000.080000) averyveryverylongchannelname0 181#2001000000000400",
        "(1700000000.090000) vcan0 700#01020000",
    ]
    p = tmp_path / "odd.log"
    p.write_text("\n".join(lines) + "\n")
    a = candump.read(p, LEG_FB)
    b = pycan.read(p, LEG_FB)
    assert_same(a, b)
    assert a.frames == 10
    assert a.ignored == 2  # the extended-id and the remote frame
    assert a.decoded.line.tolist() == [1, 3, 4, 5, 8, 9, 10]
    assert a.decoded.signals["seq"].tolist() == [0, 1, 0, 0, 0, 3, 4]
    assert a.decoded.t_us.tolist() == [0, 10000, 20000, 30000, 60000, 70000, 80000]


@pytest.mark.parametrize(
    ("line", "why"),
    [
        ("garbage", "malformed line"),
        ("(17000000x0.000000) vcan0 181#2001000000000000", "malformed line"),
        ("(1700000000.010000) vcan0 181#2001000000ZZ0000", "malformed line"),
        ("(1700000000.010000) vcan0 181#20010000", "needs dlc 8, got 4"),
        ("(1700000000.010000) vcan0 181#E001000000000000", "reserved0"),
        ("(1700000000.010000) vcan0 181#2003000000000000", "hip_state"),
        ("(1700000000.010000) vcan0 181#200100000000000", "malformed"),
        ("(1700000000.010000) vc\tan0 181#2001000000000000", "malformed line"),
        ("(1700000000.010000) vc\x0ban0 181#2001000000000000", "malformed line"),
        ("(1700000000.010000) vc\x1fan0 181#2001000000000000", "malformed line"),
    ],
)
def test_a_bad_line_is_named_with_file_and_line_by_both_readers(
    tmp_path: Path, line: str, why: str
) -> None:
    p = tmp_path / "bad.log"
    p.write_text("(1700000000.000000) vcan0 181#2001000000000000\n" + line + "\n")
    errors = []
    for read in (candump.read, pycan.read):
        with pytest.raises(readers.LogError) as exc:
            read(p, LEG_FB)
        assert exc.value.line == 2
        assert str(p) in str(exc.value)
        assert why in str(exc.value)
        errors.append(str(exc.value))
    assert errors[0] == errors[1]
    # With skip_bad the line is skipped and listed, identically.
    a = candump.read(p, LEG_FB, skip_bad=True)
    b = pycan.read(p, LEG_FB, skip_bad=True)
    assert_same(a, b)
    assert [ln for ln, _ in a.skipped] == [2]
    assert len(a.decoded) == 1


def test_a_frame_of_an_undecoded_message_is_not_checked(tmp_path: Path) -> None:
    p = tmp_path / "other.log"
    p.write_text("(1.000000) vcan0 201#FF\n(1.100000) vcan0 181#2001000000000000\n")
    a = candump.read(p, LEG_FB)
    assert_same(a, pycan.read(p, LEG_FB))
    assert a.frames == 2 and len(a.decoded) == 1 and a.id_counts == {0x181: 1, 0x201: 1}


def test_an_empty_log_reads_as_no_frames(tmp_path: Path) -> None:
    p = tmp_path / "empty.log"
    p.write_text("")
    for read in (candump.read, pycan.read):
        d = read(p, LEG_FB)
        assert d.frames == 0 and len(d.decoded) == 0


def test_fast_and_python_can_readers_agree_on_a_random_log(tmp_path: Path) -> None:
    rng = random.Random(5)
    msgs = []
    t = 1_700_000_123.0
    for i in range(3000):
        t += rng.choice([0.000001, 0.0005, 0.013, 0.2])
        fid = rng.choice([0x181, 0x182, 0x180, 0x201, 0x700, 0x7FF])
        if 0x181 <= fid <= 0x188:
            data = bytes(
                [
                    rng.randrange(64),
                    rng.randrange(32) & 0x1E,
                    rng.randrange(256),
                    rng.randrange(256),
                    rng.randrange(256),
                    rng.randrange(256),
                    i % 256,
                    0,
                ]
            )
        elif fid == 0x180:
            data = bytes([1, 0, 0, 0, rng.randrange(16), 0, 0, i % 256])
        else:
            data = bytes(rng.randrange(256) for _ in range(rng.randrange(9)))
        msgs.append(
            can.Message(
                timestamp=t, arbitration_id=fid, is_extended_id=False, data=data
            )
        )
    p = tmp_path / "random.log"
    readers.write_messages(p, msgs)
    a = candump.read(p, ALL, skip_bad=True)
    b = pycan.read(p, ALL, skip_bad=True)
    assert_same(a, b)
    assert a.skipped  # some random LEG_FB frames have a bad hip/knee state


# ---------------------------------------------------------------------------------------------
# Every format python-can writes round-trips to the same answer.

FORMATS = [".log", ".asc", ".blf", ".csv", ".trc"]


@pytest.fixture(scope="module")
def crawl_messages() -> list[can.Message]:
    ts = gaitgen.unroll(gaitgen.CRAWL, [0.2, 0.1] * 4, 4, start_s=0.3)
    return gaitgen.can_messages(ts, 4, gaitgen.initial_states(gaitgen.CRAWL), 5.1)


@pytest.mark.parametrize("suffix", FORMATS)
def test_every_python_can_format_gives_the_same_gait(
    tmp_path: Path, crawl_messages: list[can.Message], suffix: str
) -> None:
    ref_path = tmp_path / "ref.log"
    readers.write_messages(ref_path, crawl_messages)
    p = tmp_path / f"crawl{suffix}"
    readers.write_messages(p, crawl_messages)
    opts = reconstruct.Options()
    ref = report.report_json(pipeline.analyze_file(str(ref_path), opts))
    got = report.report_json(pipeline.analyze_file(str(p), opts))
    assert got["matrix"] == list(gaitgen.CRAWL)
    assert got["durations_s"] == pytest.approx([0.2, 0.1] * 4, abs=1e-6)
    assert got["name"] == "crawl"
    for key in (
        "matrix",
        "durations_s",
        "beta",
        "phi",
        "tau_s",
        "cycles",
        "stats",
        "name",
        "legs",
        "segments",
        "cycle_counts",
        "partial_cycles_s",
        "lost_frames",
    ):
        assert got[key] == ref[key], key


def test_a_large_log_gives_the_same_frames_lines_and_errors(tmp_path: Path) -> None:
    lines = [
        f"({1_700_000_000 + i // 1000}.{(i % 1000) * 1000:06d}) vcan0 181#200100000000{i % 256:02X}00"
        for i in range(120_000)
    ]
    lines[90_001] = "(1700000090.001000) vcan0 181#20010000ZZ000000"
    p = tmp_path / "big.log"
    p.write_text("\n".join(lines) + "\n")
    assert p.stat().st_size > 4_000_000
    for read in (candump.read, pycan.read):
        with pytest.raises(readers.LogError) as exc:
            read(p, LEG_FB)
        assert exc.value.line == 90_002
    a = candump.read(p, LEG_FB, skip_bad=True)
    b = pycan.read(p, LEG_FB, skip_bad=True)
    assert_same(a, b)
    assert a.frames == 119_999 and a.decoded.line[-1] == 120_000


@pytest.mark.parametrize("suffix", [".asc", ".csv", ".trc", ".log"])
def test_a_bad_line_in_any_text_format_is_named_and_skip_bad_resumes_after_it(
    tmp_path: Path, crawl_messages: list[can.Message], suffix: str
) -> None:
    good = tmp_path / f"good{suffix}"
    readers.write_messages(good, crawl_messages)
    lines = good.read_text().splitlines()
    idx = [i for i, ln in enumerate(lines) if "181" in ln][40]
    lines[idx] = (
        lines[idx].replace(",", ";", 1)
        if suffix == ".csv"
        else lines[idx].replace("181", "1G1", 1)
    )
    bad = tmp_path / f"bad{suffix}"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(readers.LogError) as exc:
        pycan.read(bad, LEG_FB)
    assert exc.value.line == idx + 1 and str(bad) in str(exc.value)
    a = pycan.read(good, LEG_FB)
    b = pycan.read(bad, LEG_FB, skip_bad=True)
    assert [ln for ln, _ in b.skipped] == [idx + 1]
    assert b.frames == a.frames - 1
    assert len(b.decoded) == len(a.decoded) - 1


# ---------------------------------------------------------------------------------------------
# Edge cases of the candump text: both readers agree on every one of them.

GOOD = "(1700000000.000000) vcan0 181#2001000000000000"


def both(p: Path, ids: list[int] = LEG_FB) -> tuple[readers.LogData, readers.LogData]:
    """Both readers with --skip-bad, asserted equal; and without it, the same error (or
    none) from both."""
    a = candump.read(p, ids, skip_bad=True)
    b = pycan.read(p, ids, skip_bad=True)
    assert_same(a, b)
    errs = []
    for read in (candump.read, pycan.read):
        try:
            read(p, ids)
            errs.append(None)
        except readers.LogError as exc:
            errs.append((exc.line, str(exc)))
    assert errs[0] == errs[1]
    if a.skipped:
        assert errs[0] is not None and errs[0][0] == a.skipped[0][0]
    else:
        assert errs[0] is None
    return a, b


@pytest.mark.parametrize(
    "channel",
    ["c", "0", "can-0.1", "vcan#0", "(x)", "a" * 16, "b" * 17, "can_ß", "x\x7fy"],
)
def test_odd_interface_names_read_alike(tmp_path: Path, channel: str) -> None:
    p = tmp_path / "ch.log"
    p.write_text(
        f"(1700000000.000000) {channel} 181#2001000000000000\n"
        f"(1700000000.100000) {channel} 181#2001000000000100 R\n",
        encoding="utf-8",
    )
    a, _ = both(p)
    if channel != "x\x7fy":
        assert len(a.decoded) == 2 and a.decoded.signals["seq"].tolist() == [0, 1]


def test_every_data_length_0_to_8_reads_alike_and_a_wrong_one_is_named(
    tmp_path: Path,
) -> None:
    lines = [f"(1700000000.{i:06d}) vcan0 201#{'A5' * i}" for i in range(9)]
    lines += [f"(1700000001.{i:06d}) vcan0 181#{'00' * i}" for i in range(9)]
    p = tmp_path / "dlc.log"
    p.write_text("\n".join(lines) + "\n")
    a, _ = both(p)
    assert a.frames == 18
    assert a.id_counts == {0x181: 9, 0x201: 9}
    # LEG_FB is 8 bytes: the frames of 0..7 bytes are rejected, naming their lines.
    assert [ln for ln, _ in a.skipped] == list(range(10, 18))
    assert "needs dlc 8, got 0" in a.skipped[0][1]
    assert len(a.decoded) == 1 and a.decoded.line.tolist() == [18]


def test_extended_remote_error_and_fd_frames_are_counted_not_decoded(
    tmp_path: Path,
) -> None:
    lines = [
        GOOD,
        "(1700000000.010000) vcan0 00000181#2001000000000000",  # extended id 0x181
        "(1700000000.020000) vcan0 181#R",  # remote
        "(1700000000.030000) vcan0 181#R8",  # remote with dlc
        "(1700000000.040000) vcan0 20000080#0000000000000000",  # error frame
        "(1700000000.050000) vcan0 181##12001000000000000",  # CAN FD, 8 bytes
        "(1700000000.060000) vcan0 182##1" + "00" * 16,  # CAN FD, 16 bytes
        "(1700000000.070000) vcan0 181#2001000000000100",
    ]
    p = tmp_path / "kinds.log"
    p.write_text("\n".join(lines) + "\n")
    a, _ = both(p)
    assert a.frames == 8
    assert a.ignored == 5  # extended, 2 remote, 2 CAN FD (the error frame has id 0)
    assert a.decoded.line.tolist() == [1, 8]
    assert a.id_counts == {0x181: 2}
    assert a.undecoded == {
        "error": 1,
        "fd": 2,
        "remote": 2,
        "extended": 1,
        "dlc_over_8": 0,
    }


def test_crlf_lone_cr_and_a_last_line_without_newline(tmp_path: Path) -> None:
    p = tmp_path / "crlf.log"
    body = f"{GOOD}\r\n\r\n(1700000000.010000) vcan0 181#2001000000000100"
    p.write_bytes(
        (body + "\r\n(1700000000.020000) vcan0 181#2001000000000200").encode()
    )
    a, _ = both(p)
    assert a.decoded.line.tolist() == [1, 3, 4]
    assert a.decoded.t_us.tolist() == [0, 10000, 20000]
    # A lone CR ends a line for python-can's universal newlines: the line numbers follow.
    q = tmp_path / "cr.log"
    q.write_bytes(
        (
            GOOD
            + "\r(1700000000.010000) vcan0 181#2001000000000100\r\r\n"
            + GOOD
            + "\n"
        ).encode()
    )
    a, _ = both(q)
    assert a.decoded.line.tolist() == [1, 2, 4]


@pytest.mark.parametrize("where", ["first", "middle", "last", "last-no-newline"])
@pytest.mark.parametrize(
    "bad",
    [
        "(1700000000.010000) vcan0 181#2001000000000Q00",
        "(1700000000.01000) vcan0 201#00 X",
        "(inf) vcan0 201#00",  # python-can reads a float; not a time
        "(1e300) vcan0 201#00",
        "(1700000000.010000) vcan0 2G1#00",  # an undecoded message: still checked
        "(1700000000.010000) vcan0 201#000",
        "(1700000000.010000) vcan0 201#00 R extra",
        "(1700000000.010000) vcan0 201#00\x00",
        "(17000000\xff0.010000) vcan0 201#00",  # not UTF-8
    ],
)
def test_a_malformed_line_anywhere_is_named_and_skipped_alike(
    tmp_path: Path, where: str, bad: str
) -> None:
    good = [
        f"(1700000000.{i:06d}) vcan0 181#200100000000{i:02X}00" for i in range(1, 7)
    ]
    i = {"first": 0, "middle": 3}.get(where, 6)
    lines = [*good[:i], bad, *good[i:]]
    p = tmp_path / "bad.log"
    text = "\n".join(lines) + ("" if where == "last-no-newline" else "\n")
    p.write_bytes(text.encode("latin-1"))
    a, _ = both(p)
    assert [ln for ln, _ in a.skipped] == [i + 1]
    assert len(a.decoded) == 6
    with pytest.raises(readers.LogError) as exc:
        candump.read(p, LEG_FB)
    assert exc.value.line == i + 1 and str(p) in str(exc.value)


def test_the_first_problem_in_the_file_is_the_one_reported(tmp_path: Path) -> None:
    # A rejected frame (line 2) before a malformed line (line 3): line 2 is named.
    p = tmp_path / "order.log"
    p.write_text(GOOD + "\n(1700000000.1) vcan0 181#E001000000000000\ngarbage\n")
    a, _ = both(p)
    assert [ln for ln, _ in a.skipped] == [2, 3]


def test_timestamps_of_every_width_and_beyond_4e9_seconds(tmp_path: Path) -> None:
    lines = [
        "(0.000001) vcan0 181#2001000000000000",
        "(1.000002) vcan0 181#2001000000000100",
        "(12345678.999999) vcan0 181#2001000000000200",
        "(123456789.000000) vcan0 181#2001000000000300",
        "(3999999999.999999) vcan0 181#2001000000000400",
        "(4000000000.000001) vcan0 181#2001000000000500",  # python-can parses it
        "(9999999999.999999) vcan0 181#2001000000000600",
        "(99999999999.000000) vcan0 181#2001000000000700",
    ]
    p = tmp_path / "ts.log"
    p.write_text("\n".join(lines) + "\n")
    a, _ = both(p)
    assert len(a.decoded) == 8


def test_strict_lines_are_exactly_what_the_scanner_accepts(engine: str) -> None:
    # The regular expression, the numpy lane tests and the C parser are three statements of
    # one pattern; the two scanners also agree on every field the reader uses.
    rng = random.Random(11)
    alphabet = b"0123456789abcdefABCDEFRrTt ()#.\t\x7f\x80xyz-_"
    base = [
        b"(1700000000.000000) vcan0 181#2001000000000000 R",
        b"(1.000000) c 7FF#",
        b"(123.456789) abcdefghijklmnop 000#0011223344556677 t",
        b"(3999999999.999999) can0 1A2#C0FFEE",
    ]
    lines = []
    for _ in range(6000):
        line = bytearray(rng.choice(base))
        for _ in range(rng.randrange(3)):
            k = rng.randrange(len(line))
            op = rng.randrange(3)
            if op == 0:
                line[k] = rng.choice(alphabet)
            elif op == 1:
                del line[k]
            else:
                line.insert(k, rng.choice(alphabet))
        if line:
            lines.append(bytes(line))
    # Every line break python-can knows, and a last line without one (strict or not, it is
    # checked like the others: the numpy scanner reads it from a padded copy).
    breaks = [rng.choice([b"\n", b"\r\n", b"\r"]) for _ in lines]
    text = b"".join(ln + br for ln, br in zip(lines, breaks, strict=True))[
        : -len(breaks[-1])
    ]
    wanted = np.zeros(4096, dtype=bool)
    wanted[[0x181, 0x7FF, 0x000]] = True
    sc = SCANNERS[engine](np.frombuffer(text, dtype=np.uint8), wanted)
    expect = [candump_numpy.STRICT.fullmatch(ln) is not None for ln in lines]
    assert sc.lines == len(lines) and sc.lineno is None
    assert sc.ok.tolist() == expect
    assert 0 < sum(expect) < len(expect)
    other = candump_numpy.scan(np.frombuffer(text, dtype=np.uint8), wanted)
    for k in ("s", "e", "ok", "want", "counts"):
        assert np.array_equal(getattr(sc, k), getattr(other, k)), k
    w = sc.want
    assert 0 < w.sum() < sum(expect)
    for k in ("fid", "nbytes", "t_us", "word"):
        assert np.array_equal(getattr(sc, k)[w], getattr(other, k)[w]), k
    # And the values are the line's own.
    for i in np.flatnonzero(w).tolist()[:200]:
        m = candump_numpy.STRICT.fullmatch(lines[i])
        assert m is not None
        sec, us = lines[i][1:].split(b")")[0].split(b".")
        assert sc.t_us[i] == int(sec) * 1_000_000 + int(us)
        assert sc.word[i] == int.from_bytes(
            bytes.fromhex(m.group(3).decode()), "little"
        )
        assert sc.nbytes[i] == len(m.group(3)) // 2


def test_empty_lines_are_numbered_and_skipped_by_both_scanners(engine: str) -> None:
    text = b"\n(1.000000) c 181#00\r\n\r\r\n(2.000000) c 182#\n\n"
    sc = SCANNERS[engine](np.frombuffer(text, dtype=np.uint8), np.ones(4096, bool))
    assert sc.lines == 6  # the last empty line counts, the last line break ends it
    assert sc.lineno is not None and sc.lineno.tolist() == [2, 5]
    assert sc.ok.tolist() == [True, True]
    assert sc.t_us.tolist() == [1_000_000, 2_000_000]
    assert sc.fid.tolist() == [0x181, 0x182]


def test_the_compiled_scanner_is_built_and_python_can_stands_in_without_it(
    tmp_path: Path,
) -> None:
    # make venv builds locomata._candump; without it (LOCOMATA_NO_EXT=1) --reader auto reads
    # candump logs with python-can (the same answer) and --reader fast says what is missing.
    import os
    import subprocess

    if not os.environ.get("LOCOMATA_NO_EXT"):
        assert candump.AVAILABLE
    log = tmp_path / "one.log"
    log.write_text(GOOD + "\n")
    code = (
        "import sys; sys.modules['locomata._candump'] = None\n"
        "from locomata import readers\n"
        "from locomata.readers import candump\n"
        f"print(candump.AVAILABLE, readers.read_log({str(log)!r}, [0x181]).reader)\n"
        "try:\n"
        f"    readers.read_log({str(log)!r}, [0x181], reader='fast')\n"
        "except readers.LogError as exc:\n"
        "    print(exc)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    ).stdout.splitlines()
    assert out[0] == "False python-can"
    assert out[1] == (
        f"{log}: the fast reader needs the compiled scanner locomata._candump, which was not "
        "built (LOCOMATA_NO_EXT); use --reader python-can"
    )


def test_fast_and_python_can_readers_agree_on_mutated_lines(tmp_path: Path) -> None:
    rng = random.Random(7)
    alphabet = "0123456789abcdefABCDEF RrTt()#.\t\r-x"
    lines = []
    for i in range(4000):
        fid = rng.choice(["181", "182", "180", "201", "700"])
        data = "2001000000000000" if fid != "201" else "0200"
        line = list(
            f"(1700000{i // 100:03d}.{i % 100:06d}) vcan0 {fid}#{data}"
            + rng.choice(["", " R"])
        )
        if rng.random() < 0.05:
            k = rng.randrange(len(line))
            line[k] = rng.choice(alphabet)
        lines.append("".join(line))
    p = tmp_path / "mut.log"
    p.write_bytes(("\n".join(lines) + "\n").encode())
    a, _ = both(p, ALL)
    assert a.skipped and len(a.decoded) > 1400


def read_outcome(p: Path, ids: list[int], **kw: int) -> tuple[object, ...]:
    """Everything the fast reader says about a file: its data with --skip-bad, and the
    first error without it."""
    a = candump.read(p, ids, skip_bad=True, **kw)
    try:
        candump.read(p, ids, **kw)
        err = None
    except readers.LogError as exc:
        err = (exc.line, str(exc))
    return a, err


@pytest.mark.parametrize("chunk", [1, 37, 512, 4096])
def test_chunk_boundaries_change_nothing(tmp_path: Path, chunk: int) -> None:
    # The fast reader scans the file in chunks ending at line ends: any chunk size gives
    # the answer of one chunk — frames, times (relative to a first frame in an earlier
    # chunk), line numbers across empty lines, CRLF and lone CRs, counts, skipped lines and
    # the first error — including chunks of one line and lines longer than a chunk.
    rng = random.Random(chunk)
    lines = []
    for i in range(600):
        fid = rng.choice(["181", "182", "180", "201", "700"])
        data = "2001000000000000" if fid != "201" else "0200"
        line = f"(1700000{i // 100:03d}.{i % 100:06d}) vcan0 {fid}#{data}" + rng.choice(
            ["", " R"]
        )
        r = rng.random()
        if r < 0.03:
            line = line.replace("#", "#Z")  # malformed
        elif r < 0.06:
            line = ""  # empty line
        elif r < 0.08:
            line = f"(1700000{i // 100:03d}.{i % 100:06d})  vcan0 {fid}#{data}"  # python-can
        lines.append(line + rng.choice(["\n", "\r\n", "\r"]))
    lines[0] = (
        "(1700000000.000000)  vcan0 181#2001000000000000\n"  # a first frame python-can reads
    )
    p = tmp_path / "chunks.log"
    p.write_bytes("".join(lines).encode())
    whole, err = read_outcome(p, ALL, chunk_bytes=1 << 30)
    parts, err_parts = read_outcome(p, ALL, chunk_bytes=chunk)
    assert isinstance(whole, readers.LogData) and isinstance(parts, readers.LogData)
    assert_same(parts, whole)
    assert err_parts == err and err is not None
    assert whole.skipped and len(whole.decoded) > 200
    b = pycan.read(p, ALL, skip_bad=True)
    assert_same(whole, b)


def test_a_chunk_ends_only_after_a_line_feed() -> None:
    text = np.frombuffer(b"ab\r\ncd\ref\n" + b"x" * 10 + b"\n", dtype=np.uint8)
    assert candump.chunk_end(text, 0, 3) == 4  # not between the CR and the LF
    assert candump.chunk_end(text, 0, 9) == 4  # a lone CR is not a chunk end
    assert candump.chunk_end(text, 4, 2) == 10  # no LF within: the next one
    assert candump.chunk_end(text, 10, 5) == text.size  # the last line


# ---------------------------------------------------------------------------------------------
# Other devices' frames: counted per kind, never fatal.

PYCAN = DATA / "python-can"
SAMPLES = sorted(
    p for p in PYCAN.iterdir() if p.suffix in (".asc", ".blf", ".trc", ".gz")
)


@pytest.mark.parametrize("path", SAMPLES, ids=[p.name for p in SAMPLES])
def test_python_cans_own_sample_logs_exit_1_saying_what_they_hold(
    capsys: pytest.CaptureFixture[str], path: Path, engine: str
) -> None:
    # python-can's test logs hold CAN FD (dlc 64), remote, error and extended frames and
    # ids of other devices, and no LEG_FB frame: exit 1 with a message, never 2.
    assert cli.main(["analyze", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(
        f"locomata: {path}: no LEG_FB frames (ids 0x181-0x188) in the log"
    )
    assert "Traceback" not in err
    assert cli.main(["analyze", "--json", str(path)]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["error"] == err.removeprefix("locomata: ").strip()
    assert sum(out["undecoded_frames"].values()) <= out["frames"]


def test_the_kinds_of_python_cans_logfile_asc_are_counted_as_vector_wrote_them(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Read off the file: 3 CAN and 1 CAN FD ErrorFrame lines; remote frames 100, 200 and
    # 300 ("r"); CAN FD frames 300, 50005x (extended, but FD first) and 4EE (64 bytes);
    # 8 frames of 18EBFF00x; 6F9 and 6F8, ids locomata does not use.
    assert cli.main(["analyze", "--json", str(PYCAN / "logfile.asc")]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["frames"] == 20
    assert out["undecoded_frames"] == {
        "error": 4,
        "fd": 3,
        "remote": 3,
        "extended": 8,
        "dlc_over_8": 0,
        "unknown_id": 2,
    }
    assert (
        "(it holds 20 frame(s): 4 error, 3 CAN FD, 3 remote, 8 extended-id, 2 of ids "
        in (out["error"])
    )


@pytest.mark.parametrize("suffix", [".asc", ".blf", ".log"])
def test_a_gait_log_with_other_devices_frames_is_analyzed_and_they_are_reported(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    crawl_messages: list[can.Message],
    suffix: str,
) -> None:
    t0 = crawl_messages[0].timestamp
    std = {"is_extended_id": False}
    other = [
        can.Message(
            timestamp=t0 + 0.5, arbitration_id=0x181, is_fd=True, data=bytes(64), **std
        ),
        can.Message(
            timestamp=t0 + 0.6, arbitration_id=0x123, is_fd=True, data=bytes(12), **std
        ),
        can.Message(
            timestamp=t0 + 0.7, arbitration_id=0x182, is_remote_frame=True, dlc=8, **std
        ),
        can.Message(timestamp=t0 + 0.8, arbitration_id=0x18EBFF00, data=bytes(8)),
        can.Message(timestamp=t0 + 0.9, arbitration_id=0x6F8, data=bytes(8), **std),
        can.Message(timestamp=t0 + 1.0, arbitration_id=0, is_error_frame=True, **std),
    ]
    msgs = sorted([*crawl_messages, *other], key=lambda m: m.timestamp)
    p = tmp_path / f"mixed{suffix}"
    readers.write_messages(p, msgs)
    assert cli.main(["analyze", "--json", str(p)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["name"] == "crawl"
    assert out["undecoded_frames"] == {
        "error": 1,
        "fd": 2,
        "remote": 1,
        "extended": 1,
        "dlc_over_8": 0,
        "unknown_id": 1,
    }
    assert (
        out["ignored_frames"] == 2
    )  # the FD frame of id 0x181, the remote one of 0x182
    assert cli.main(["analyze", str(p)]) == 0
    text = capsys.readouterr().out
    assert (
        "other     6 frame(s) not decoded (counted, never decoded): 1 error, 2 CAN FD, "
        "1 remote, 1 extended-id, 1 of ids not in locomata.dbc"
    ) in text


def test_a_classic_frame_with_a_raw_dlc_above_8_is_counted_not_decoded(
    tmp_path: Path,
) -> None:
    # CAN 2.0 allows dlc codes 9..15 for 8 data bytes; python-can's ASC reader gives such a
    # frame dlc 32 (its FD length of the code D) with 8 bytes.
    p = PYCAN / "issue_1299.asc"
    d = pycan.read(p, LEG_FB)
    assert d.frames == 4 and d.undecoded["dlc_over_8"] == 1 and not d.skipped


def test_a_bad_frame_in_a_binary_log_names_its_record(
    tmp_path: Path, crawl_messages: list[can.Message]
) -> None:
    msgs = list(crawl_messages)
    i = [k for k, m in enumerate(msgs) if m.arbitration_id == 0x181][10]
    m = msgs[i]
    msgs[i] = can.Message(
        timestamp=m.timestamp,
        arbitration_id=0x181,
        is_extended_id=False,
        data=b"\xe0" + m.data[1:],
    )
    p = tmp_path / "bad.blf"
    readers.write_messages(p, msgs)
    with pytest.raises(readers.LogError) as exc:
        pycan.read(p, LEG_FB)
    assert str(exc.value).startswith(f"{p}, record {i + 1}: frame 0x181: ")
    d = pycan.read(p, LEG_FB, skip_bad=True)
    assert d.unit == "record" and [r for r, _ in d.skipped] == [i + 1]


def test_legs_that_never_change_state_give_no_cycle_and_no_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Standing still: every LEG_FB frame says the same (a controller that never walked).
    p = tmp_path / "still.log"
    p.write_text(
        "".join(
            f"(1700000000.{i * 40000:06d}) vcan0 18{leg}#200100000000{i:02X}00\n"
            for i in range(20)
            for leg in range(1, 5)
        )
    )
    assert cli.main(["analyze", "--json", str(p)]) == 1
    cap = capsys.readouterr()
    assert json.loads(cap.out)["cycle_counts"] == {
        "valid": 0,
        "invalid": 0,
        "uncertain": 0,
        "partial": 1,
    }
    assert (
        cap.err
        == f"locomata: {p}: no complete gait cycle (0 not gait cycles, 0 uncertain, 1 partial)\n"
    )


def test_candumps_raw_dlc_suffix_is_a_frame_counted_not_a_malformed_line(
    tmp_path: Path,
) -> None:
    # `candump -8 -l` writes a classic frame with a raw dlc of 9..15 as its 8 bytes and
    # "_" + the dlc code; python-can cannot parse the suffix.  Both readers count the frame.
    p = tmp_path / "len8.log"
    p.write_text(
        "(1700000000.000000) vcan0 123#1122334455667788_F\n"
        "(1700000000.050000) vcan0 181#2001000000000000_9 R\n"
        + GOOD.replace("00.000000", "00.100000")
        + "\n(1700000000.150000) vcan0 181#20010000000000_9\n"  # 7 bytes: malformed
    )
    a, _ = both(p)
    assert a.frames == 3 and a.undecoded["dlc_over_8"] == 2 and a.ignored == 1
    assert len(a.decoded) == 1 and [ln for ln, _ in a.skipped] == [4]
