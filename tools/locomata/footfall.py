"""Footfall tables: gait timings digitized from video (or written by hand).

A footfall table is CSV (read with the standard :mod:`csv` module) with the columns
``time_s``, ``leg`` and ``event``, one row per event: ``time_s`` in seconds (any real number,
rows in any order), ``leg`` an integer 1..k (the numbering of docs/theory.md: front to back,
odd = left) or a leg name -- ``LF RF LH RH`` for a quadruped, ``L1 R1 L2 R2 L3 R3`` (up to
``L4 R4``) for six or eight legs, in any case --, ``event`` ``touchdown`` (the foot is placed:
the leg enters state 0, support) or ``liftoff`` (the foot is raised: state 1, transfer).

The tables spreadsheets and data tools write are read as they are: a UTF-8 byte order mark
(Excel's "CSV UTF-8"), quoted fields, CRLF line ends, the columns in any order, other columns
beside them (notes, R's ``write.csv`` row names, pandas' ``to_csv`` index column) ignored.
Blank lines and lines whose first field starts with ``#`` are ignored.  A header without the
three columns is "not a footfall table" (file and line named).

The table is taken to cover every leg from its first to its last row: before a leg's first
event the leg is in the opposite state, after its last event it stays in that event's state.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

HEADER = ("time_s", "leg", "event")
EVENTS = {"touchdown": 0, "liftoff": 1}
EVENT_NAMES = {0: "touchdown", 1: "liftoff"}

#: Most legs a table may name (the theory's and the firmware's bound).
MAX_LEGS = 8

#: Leg names: L<n>/R<n> (pair n from the front, left odd), and the quadruped's LF RF LH RH.
LEG_NAMES: dict[str, int] = {
    **{f"L{n}": 2 * n - 1 for n in range(1, MAX_LEGS // 2 + 1)},
    **{f"R{n}": 2 * n for n in range(1, MAX_LEGS // 2 + 1)},
    "LF": 1,
    "RF": 2,
    "LH": 3,
    "RH": 4,
}

#: The header python-can's CSV writer writes: such a ``.csv`` is a CAN log.
PYTHON_CAN_CSV_HEADER = (
    "timestamp",
    "arbitration_id",
    "extended",
    "remote",
    "error",
    "dlc",
    "data",
)


class FootfallError(ValueError):
    """A malformed footfall table: names the file, the line and what is wrong."""

    def __init__(self, path: str, line: int, message: str) -> None:
        super().__init__(f"{path}, line {line}: {message}")
        self.path = path
        self.line = line


@dataclass(frozen=True)
class Event:
    """One footfall event: ``state`` is the leg's state from ``time_s`` on (0 touchdown)."""

    time_s: float
    leg: int
    state: int
    line: int


@dataclass
class FootfallTable:
    """The events of one table, sorted by time (stable in file order for equal times)."""

    path: str
    events: list[Event]
    legs: int
    #: Lines skipped with ``skip_bad``: (line number, reason).
    skipped: list[tuple[int, str]] = field(default_factory=list)

    @property
    def start_s(self) -> float:
        return self.events[0].time_s

    @property
    def end_s(self) -> float:
        return self.events[-1].time_s


def _rows(text: str) -> Iterator[tuple[int, list[str]]]:
    """(line number, fields) of every row that is not blank or a comment."""
    reader = csv.reader(io.StringIO(text, newline=""))
    line = 1
    for cells in reader:
        start, line = line, reader.line_num + 1
        if not cells or not "".join(cells).strip() or cells[0].lstrip().startswith("#"):
            continue
        yield start, cells


def _read_text(path: str | Path) -> str:
    """The file's text (a UTF-8 byte order mark dropped)."""
    return Path(path).read_text(encoding="utf-8-sig")


def is_can_csv(path: str | Path) -> bool:
    """True when the file's first row is python-can's CSV header (a CAN log, not a table)."""
    try:
        for _, cells in _rows(_read_text(path)):
            return tuple(c.strip().lower() for c in cells) == PYTHON_CAN_CSV_HEADER
    except (OSError, UnicodeDecodeError, csv.Error):
        return False
    return False


def _columns(cells: Sequence[str]) -> dict[str, int] | None:
    """The index of each of HEADER's columns in a header row, None when one is missing or
    appears twice."""
    names = [c.strip().lower() for c in cells]
    if any(names.count(h) != 1 for h in HEADER):
        return None
    return {h: names.index(h) for h in HEADER}


def parse_leg(text: str) -> int:
    """A leg number 1..MAX_LEGS from ``3`` or a leg name (``LH``, ``l2``)."""
    t = text.strip()
    leg = LEG_NAMES.get(t.upper())
    if leg is None:
        try:
            leg = int(t)
        except ValueError:
            names = " ".join(LEG_NAMES)
            raise ValueError(f"leg {t!r} is not an integer or a leg name ({names})") from None
    if not 1 <= leg <= MAX_LEGS:
        raise ValueError(f"leg {leg} is outside 1..{MAX_LEGS}")
    return leg


def _parse_row(cells: Sequence[str], cols: dict[str, int], width: int) -> tuple[float, int, int]:
    extra = cells[width:]
    if len(cells) < width or any(c.strip() for c in extra):
        raise ValueError(f"{len(cells)} fields, expected {width} (as the header)")
    t_text = cells[cols["time_s"]].strip()
    ev_text = cells[cols["event"]].strip()
    try:
        t = float(t_text)
    except ValueError:
        raise ValueError(f"time_s {t_text!r} is not a number") from None
    if not math.isfinite(t):
        raise ValueError(f"time_s {t_text!r} is not a finite number")
    leg = parse_leg(cells[cols["leg"]])
    ev = ev_text.lower()
    if ev not in EVENTS:
        raise ValueError(f"event {ev_text!r} is neither 'touchdown' nor 'liftoff'")
    return t, leg, EVENTS[ev]


def read_footfall(path: str | Path, *, skip_bad: bool = False) -> FootfallTable:
    """Read and check a footfall table.

    Raises FootfallError (file, line, reason) for a header that is not a footfall header, a
    malformed row, or a leg whose events do not alternate (two touchdowns without a liftoff
    between them); with ``skip_bad`` such rows are skipped and listed in
    ``FootfallTable.skipped`` instead.  An empty table (header only) raises FootfallError
    too: there is nothing to analyze.
    """
    name = str(path)
    events: list[Event] = []
    skipped: list[tuple[int, str]] = []
    cols: dict[str, int] | None = None
    width = 0
    try:
        text = _read_text(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise FootfallError(name, 0, f"cannot read: {exc}") from None
    try:
        for lineno, cells in _rows(text):
            if cols is None:
                cols = _columns(cells)
                if cols is None:
                    raise FootfallError(
                        name,
                        lineno,
                        f"not a footfall table: header {','.join(cells)!r} has not the "
                        "columns time_s, leg, event",
                    )
                width = len(cells)
                continue
            try:
                t, leg, state = _parse_row(cells, cols, width)
            except ValueError as exc:
                if not skip_bad:
                    raise FootfallError(name, lineno, str(exc)) from None
                skipped.append((lineno, str(exc)))
                continue
            events.append(Event(t, leg, state, lineno))
    except csv.Error as exc:
        raise FootfallError(name, 0, f"not CSV: {exc}") from None
    if cols is None:
        raise FootfallError(name, 1, "empty file: no 'time_s,leg,event' header")
    if not events:
        raise FootfallError(name, 1, "no events: the table has a header and no rows")
    events.sort(key=lambda e: e.time_s)
    # Each leg's events must alternate touchdown / liftoff.
    last: dict[int, Event] = {}
    kept: list[Event] = []
    for e in events:
        prev = last.get(e.leg)
        if prev is not None and prev.state == e.state:
            msg = (
                f"leg {e.leg} {EVENT_NAMES[e.state]} at {e.time_s:g} s follows its "
                f"{EVENT_NAMES[prev.state]} at {prev.time_s:g} s (line {prev.line}) "
                f"without a {EVENT_NAMES[1 - e.state]} between them"
            )
            if not skip_bad:
                raise FootfallError(name, e.line, msg)
            skipped.append((e.line, msg))
            continue
        last[e.leg] = e
        kept.append(e)
    legs = max(e.leg for e in kept)
    skipped.sort()
    return FootfallTable(name, kept, legs, skipped)


def write_footfall(path: str | Path, events: Iterable[tuple[float, int, int]]) -> None:
    """Write ``(time_s, leg, state)`` triples as a footfall table (state 0 = touchdown)."""
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(HEADER)
        for t, leg, state in events:
            w.writerow([f"{t:.6f}", leg, EVENT_NAMES[state]])
