"""Footfall tables (time_s,leg,event): parsing, checks, and the gaits they give."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from locomata import footfall


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "t.csv"
    p.write_text(text)
    return p


def test_a_table_is_read_sorted_by_time_with_states_from_events(tmp_path: Path) -> None:
    p = write(
        tmp_path, "time_s,leg,event\n0.5,2,liftoff\n# comment\n\n0.1,1,touchdown\n"
    )
    t = footfall.read_footfall(p)
    assert [(e.time_s, e.leg, e.state, e.line) for e in t.events] == [
        (0.1, 1, 0, 5),
        (0.5, 2, 1, 2),
    ]
    assert t.legs == 2
    assert not footfall.is_can_csv(p)


@pytest.mark.parametrize(
    ("row", "why"),
    [
        ("x,1,touchdown", "time_s 'x' is not a number"),
        ("0.2,nine,touchdown", "leg 'nine' is not an integer"),
        ("0.2,9,touchdown", "leg 9 is outside 1..8"),
        ("0.2,1,landing", "event 'landing' is neither"),
        ("0.2,1", "2 fields, expected 3"),
        ("nan,1,liftoff", "not a finite number"),
    ],
)
def test_a_malformed_row_names_the_file_and_line(
    tmp_path: Path, row: str, why: str
) -> None:
    p = write(tmp_path, f"time_s,leg,event\n0.1,1,touchdown\n{row}\n0.3,1,liftoff\n")
    with pytest.raises(footfall.FootfallError) as exc:
        footfall.read_footfall(p)
    assert str(exc.value).startswith(f"{p}, line 3: ")
    assert why in str(exc.value)
    t = footfall.read_footfall(p, skip_bad=True)
    assert [s[0] for s in t.skipped] == [3]
    assert len(t.events) == 2


def test_events_of_a_leg_must_alternate(tmp_path: Path) -> None:
    p = write(
        tmp_path, "time_s,leg,event\n0.1,1,touchdown\n0.2,1,touchdown\n0.3,1,liftoff\n"
    )
    with pytest.raises(
        footfall.FootfallError, match="line 3: leg 1 touchdown at 0.2 s follows"
    ):
        footfall.read_footfall(p)
    assert len(footfall.read_footfall(p, skip_bad=True).events) == 2


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("", "empty file"),
        ("time_s,leg,event\n", "no events"),
        ("t,leg,ev\n1,1,liftoff\n", "header"),
    ],
)
def test_an_empty_table_or_a_wrong_header_is_an_error(
    tmp_path: Path, text: str, why: str
) -> None:
    with pytest.raises(footfall.FootfallError, match=why):
        footfall.read_footfall(write(tmp_path, text))


def test_written_tables_read_back(tmp_path: Path) -> None:
    p = tmp_path / "w.csv"
    footfall.write_footfall(p, [(0.25, 3, 1), (0.5, 3, 0)])
    t = footfall.read_footfall(p)
    assert [(e.time_s, e.leg, e.state) for e in t.events] == [(0.25, 3, 1), (0.5, 3, 0)]


# ---------------------------------------------------------------------------------------------
# Tables as spreadsheets and data tools save them (tests/data/tables/README.md)

TABLES = Path(__file__).resolve().parent.parent / "data" / "tables"
WALK = ["0001", "0101", "0100", "0110", "0010", "1010", "1000", "1001"]


@pytest.mark.parametrize(
    "name",
    ["walk_r_write_csv.csv", "walk_excel_csv_utf8.csv", "tripod_pandas_to_csv.csv"],
)
def test_tables_saved_by_r_excel_and_pandas_give_their_gaits(
    capsys: pytest.CaptureFixture[str], name: str
) -> None:
    from locomata import cli

    assert cli.main(["analyze", "--json", str(TABLES / name)]) == 0
    r = json.loads(capsys.readouterr().out)
    if name.startswith("walk"):
        # gaitgen.WALK: beta 7/10 with the crawl's phases, rows 0.2/0.05 s, tau 1 s.
        assert r["legs"] == 4 and r["matrix"] == WALK
        assert r["durations_s"] == pytest.approx([0.2, 0.05] * 4, abs=0.006)
        assert r["beta"] == pytest.approx([0.7] * 4, abs=0.006)
        assert r["phi"] == pytest.approx([0.5, 0.75, 0.25], abs=0.006)
        assert r["name"] == "walk"
    else:
        # The tripods {L1 R2 L3} = legs 1 4 5 and {R1 L2 R3} = 2 3 6, rows 0.2/0.3 s.
        assert r["legs"] == 6
        assert r["matrix"] == ["000000", "011001", "000000", "100110"]
        assert r["durations_s"] == pytest.approx([0.2, 0.3, 0.2, 0.3], abs=0.006)
        assert r["tau_s"] == pytest.approx(1.0, abs=0.003)
    assert r["frames"] == (48 if name.startswith("walk") else 72)
    assert r["skipped_lines"] == 0


def test_the_three_writers_hold_the_same_events() -> None:
    r = footfall.read_footfall(TABLES / "walk_r_write_csv.csv")
    x = footfall.read_footfall(TABLES / "walk_excel_csv_utf8.csv")
    assert [(e.time_s, e.leg, e.state) for e in r.events] == [
        (e.time_s, e.leg, e.state) for e in x.events
    ]
    # R numbers its data rows from line 2; the legs LF RF LH RH are 1 2 3 4.
    first = min(r.events, key=lambda e: e.line)
    assert (first.line, first.time_s, first.leg, first.state) == (2, 0.249, 2, 1)


@pytest.mark.parametrize(
    ("text", "events"),
    [
        # Excel: a byte order mark and CRLF.
        (
            "\ufefftime_s,leg,event\r\n0.1,1,touchdown\r\n0.5,1,liftoff\r\n",
            [(0.1, 1, 0), (0.5, 1, 1)],
        ),
        # R's write.csv: quoted, with row names.
        (
            '"","time_s","leg","event"\n"1",0.1,"LH","touchdown"\n"2",0.5,"LH","liftoff"\n',
            [(0.1, 3, 0), (0.5, 3, 1)],
        ),
        # pandas' to_csv: an index column.
        (
            ",time_s,leg,event\n0,0.1,R3,touchdown\n1,0.5,r3,liftoff\n",
            [(0.1, 6, 0), (0.5, 6, 1)],
        ),
        # Columns in another order, an extra one, a comment; names of every kind.
        (
            "# from video\nevent,note,leg,time_s\ntouchdown,x,RF,0.1\nliftoff,,2,0.5\n# end\n",
            [(0.1, 2, 0), (0.5, 2, 1)],
        ),
        (
            "time_s,leg,event\n0.1,L4,touchdown\n0.2,R4,touchdown\n0.3,L1,touchdown\n",
            [(0.1, 7, 0), (0.2, 8, 0), (0.3, 1, 0)],
        ),
    ],
)
def test_tables_as_tools_write_them(
    tmp_path: Path, text: str, events: list[tuple[float, int, int]]
) -> None:
    p = tmp_path / "t.csv"
    p.write_bytes(text.encode("utf-8"))
    t = footfall.read_footfall(p)
    assert [(e.time_s, e.leg, e.state) for e in t.events] == events
    assert not footfall.is_can_csv(p)


@pytest.mark.parametrize(
    ("text", "line", "header"),
    [
        ("timestamp,leg\n1,2\n", 1, "timestamp,leg"),
        ("# digitized\n\nt,leg,event,time_s,time_s\n", 3, "t,leg,event,time_s,time_s"),
        ("a;b;c\n", 1, "a;b;c"),
    ],
)
def test_a_csv_whose_header_is_not_a_footfall_header_says_so(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    line: int,
    header: str,
) -> None:
    from locomata import cli

    p = tmp_path / "other.csv"
    p.write_text(text)
    with pytest.raises(footfall.FootfallError) as exc:
        footfall.read_footfall(p)
    want = (
        f"{p}, line {line}: not a footfall table: header {header!r} has not the columns "
        "time_s, leg, event"
    )
    assert str(exc.value) == want
    # analyze names it so (exit 2), never as a CAN log; --json prints it too.
    assert cli.main(["analyze", "--json", str(p)]) == 2
    cap = capsys.readouterr()
    assert cap.err == f"locomata: error: {want}\n"
    assert json.loads(cap.out) == {"error": want, "file": str(p)}


def test_a_python_can_csv_log_is_still_a_can_log(tmp_path: Path) -> None:
    p = tmp_path / "log.csv"
    p.write_text("timestamp,arbitration_id,extended,remote,error,dlc,data\n")
    assert footfall.is_can_csv(p)


def test_a_leg_name_that_is_not_one_is_named(tmp_path: Path) -> None:
    p = tmp_path / "t.csv"
    p.write_text("time_s,leg,event\n0.1,LM,touchdown\n")
    with pytest.raises(
        footfall.FootfallError,
        match=r"line 2: leg 'LM' is not an integer or a leg name \(L1 L2 L3 L4 R1",
    ):
        footfall.read_footfall(p)
