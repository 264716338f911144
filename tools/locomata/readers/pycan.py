"""The python-can reader: every format python-can reads, each frame decoded with cantools.

python-can's reader classes (its public ``can.CanutilsLogReader``, ``can.ASCReader``,
``can.CSVReader``, ``can.TRCReader``, ``can.BLFReader``; ``.gz`` of any of them) give
``can.Message`` objects; each frame of a wanted id goes through
:func:`locomata.dbc.decode_frame` (cantools plus the C codec's rules).

Text formats are read through a line-counting iterator, so every error names its line.  A
python-can reader stops at the first line it cannot parse; with ``skip_bad`` that line is
listed and a fresh reader continues after it, first fed the format's header again (the
lines before the first message: ASC's ``base hex``/``timestamps`` lines, CSV's column
names, TRC's ``$FILEVERSION``), so that it reads the rest as the first reader would have.
Binary formats (BLF) have records, not lines: an error names the record, and a record
python-can cannot parse ends the log (a binary reader cannot be resumed past it).
"""

from __future__ import annotations

import gzip
import re
import zlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

import can
import numpy as np

from locomata.readers.base import (
    KINDS,
    MAX_DATA_BYTES,
    MAX_LINE_BYTES,
    NOT_UTF8,
    SUFFIXES,
    Decoded,
    LogData,
    LogError,
    bad_time,
    frame_problem,
    kept_signals,
    kind_of,
    malformed,
    relative_us,
    strip_len8_dlc,
    suffix_of,
    too_long,
    too_much_data,
)

NAME = "python-can"

#: A TRC message line's first column: the message number (``1)`` in TRC 1.x).
_TRC_NUMBER = re.compile(r"\d+\)?")


class StrictTRCReader(can.TRCReader):
    """python-can's TRC reader, but a line that is not a message line is a ValueError
    (python-can logs a warning and passes over it, so a garbage line would vanish): a line
    with too few columns or whose first column is not a message number.  A numbered line of a
    type python-can does not read (status, error counter, event) is still passed over."""

    def _parse_line(self, line: str) -> Any:
        cols = line.split()
        if not cols or not _TRC_NUMBER.fullmatch(cols[0]):
            shown = line if len(line) <= 60 else line[:57] + "..."
            raise ValueError(f"not a TRC message line (no message number): {shown!r}")
        try:
            return self._parse_cols(tuple(line.split(maxsplit=self._num_columns)))
        except IndexError:
            raise ValueError(
                f"not a TRC message line (too few columns for TRC "
                f"{getattr(self.file_version, 'name', self.file_version)}): "
                f"{line[:60]!r}"
            ) from None


#: python-can's public reader class for each text format (each takes a text file object);
#: TRC's made strict (:class:`StrictTRCReader`).
TEXT_READERS: dict[str, Any] = {
    ".log": can.CanutilsLogReader,
    ".asc": can.ASCReader,
    ".csv": can.CSVReader,
    ".trc": StrictTRCReader,
}
#: Formats of records (read with ``can.LogReader``, which also undoes ``.gz``).
BINARY = (".blf",)


class _Lines:
    """A line iterator over a text file that counts lines (python-can readers iterate it).

    ``replay`` lines are served first without being counted (the header of a format, replayed
    to a fresh reader after a bad line is skipped).  While ``recording`` every line served is
    remembered (to learn the header).  With ``len8`` (candump text) a line holding a classic
    frame with a raw dlc above 8 is served without its ``_X`` suffix and its number is added
    to ``len8``.
    """

    def __init__(
        self,
        path: str,
        source: Iterator[str],
        start: int = 0,
        replay: Sequence[str] = (),
        len8: set[int] | None = None,
    ) -> None:
        self.path = path
        self.source = source
        self._replay = list(replay)
        self.line = start
        self.recording = not replay
        self.seen: list[str] = []
        self.len8 = len8

    def __iter__(self) -> _Lines:
        return self

    def __next__(self) -> str:
        if self._replay:
            return self._replay.pop(0)
        try:
            text = next(self.source)
        except (OSError, EOFError, zlib.error) as exc:  # a corrupt or truncated .gz
            what = "a corrupt" if not isinstance(exc, EOFError) else "a truncated"
            raise LogError(
                self.path,
                None,
                f"{what} compressed file: {exc} (after line {self.line}; {self.line} line(s) read)",
            ) from None
        self.line += 1
        if text is _TOO_LONG:
            raise ValueError(too_long())
        if not text.isascii():
            try:
                text.encode("utf-8")
            except UnicodeEncodeError:  # undecodable bytes, kept as surrogates
                raise ValueError(NOT_UTF8) from None
        if self.len8 is not None and "_" in text:
            plain = strip_len8_dlc(text)
            if plain is not None:
                text = plain
                self.len8.add(self.line)
        if self.recording:
            self.seen.append(text)
        return text

    def readline(self) -> str:
        try:
            return next(self)
        except StopIteration:
            return ""

    def close(self) -> None:
        pass


#: What :func:`_bounded_lines` yields for a line longer than MAX_LINE_BYTES characters.
_TOO_LONG = "\n" + "too long"


def _bounded_lines(f: TextIO) -> Iterator[str]:
    """The lines of ``f`` (as iterating it gives them), each read with a length limit: a
    line longer than :data:`MAX_LINE_BYTES` is passed over without being held whole and
    :data:`_TOO_LONG` is yielded in its place."""
    while True:
        text = f.readline(MAX_LINE_BYTES + 1)
        if not text:
            return
        if len(text) > MAX_LINE_BYTES and not text.endswith(("\n", "\r")):
            while text and not text.endswith(("\n", "\r")):
                text = f.readline(MAX_LINE_BYTES + 1)
            yield _TOO_LONG
            continue
        yield text


def _open_text(path: str) -> TextIO:
    # Undecodable bytes are kept as surrogates and _Lines rejects their line (a strict
    # decoder would fail on a whole chunk, naming no line or the wrong one).
    if path.lower().endswith(".gz"):
        return gzip.open(path, "rt", encoding="utf-8", errors="surrogateescape")
    return open(path, encoding="utf-8", errors="surrogateescape")


def _records(path: str) -> Iterator[tuple[int, Any]]:
    index = 0
    try:
        with can.LogReader(path) as reader:
            for msg in reader:
                index += 1
                yield index, msg
    except Exception as exc:  # python-can raises anything from a corrupt binary file
        raise LogError(path, index + 1, f"malformed record: {exc}", unit="record") from None


def _text_messages(
    path: str, suffix: str, skip_bad: bool, len8: set[int]
) -> Iterator[tuple[int, Any]]:
    reader_cls = TEXT_READERS[suffix]
    try:
        f = _open_text(path)
    except OSError as exc:
        raise LogError(path, None, f"cannot open: {exc.strerror}") from None
    with f:
        lines = _Lines(path, _bounded_lines(f), len8=len8 if suffix == ".log" else None)
        header: list[str] | None = None
        while True:
            try:
                for msg in reader_cls(lines):
                    if header is None:
                        header = lines.seen[:-1]
                        lines.recording = False
                    yield lines.line, msg
                return
            except LogError:
                raise
            except (ValueError, IndexError, KeyError, TypeError, UnicodeDecodeError) as exc:
                if not skip_bad:
                    raise LogError(path, lines.line, f"malformed line: {exc}") from None
                yield lines.line, str(exc)
                replay = header if header is not None else lines.seen[:-1]
                lines = _Lines(path, lines.source, lines.line, replay, lines.len8)


def messages(
    path: str, *, skip_bad: bool = False, len8: set[int] | None = None
) -> Iterator[tuple[int, Any]]:
    """(line or record number, ``can.Message``) for every message python-can reads; a bad
    line raises LogError, or with ``skip_bad`` is yielded as (line, the error's text).  The
    numbers of candump lines with a raw dlc above 8 are added to ``len8``."""
    suffix = suffix_of(path)
    if suffix in BINARY:
        yield from _records(path)
    elif suffix in TEXT_READERS:
        yield from _text_messages(path, suffix, skip_bad, set() if len8 is None else len8)
    else:
        raise LogError(path, None, f"unknown log format {suffix!r} (use one of {SUFFIXES})")


def read(
    path: str | Path,
    frame_ids: Sequence[int],
    *,
    skip_bad: bool = False,
    signals: Sequence[str] | None = None,
) -> LogData:
    """Read any python-can format and decode the frames with ids in ``frame_ids`` (cantools,
    through :func:`locomata.dbc.decode_frame`); keep the values of ``signals`` (default all;
    every signal is still checked)."""
    name = str(path)
    unit = "record" if suffix_of(name) in BINARY else "line"
    wanted = set(frame_ids)
    names = kept_signals(frame_ids, signals)
    ids: list[int] = []
    ts: list[float] = []
    lns: list[int] = []
    vals: dict[str, list[int]] = {n: [] for n in names}
    skipped: list[tuple[int | None, str]] = []
    frames = ignored = 0
    id_counts: dict[int, int] = {}
    undecoded = dict.fromkeys(KINDS, 0)
    ignored_kinds = dict.fromkeys(KINDS, 0)
    t_first: float | None = None
    t_last = 0.0

    def problem(line: int, why: str) -> None:
        if not skip_bad:
            raise LogError(name, line, why, unit=unit)
        skipped.append((line, why))

    len8: set[int] = set()
    for line, msg in messages(name, skip_bad=skip_bad, len8=len8):
        if isinstance(msg, str):
            skipped.append((line, f"malformed line: {msg}"))
            continue
        when = bad_time(msg.timestamp, unit)
        if when is not None:
            problem(line, when)
            continue
        if len(msg.data) > MAX_DATA_BYTES:
            problem(line, too_much_data(len(msg.data)))
            continue
        frames += 1
        if t_first is None:
            t_first = float(msg.timestamp)
        t_last = float(msg.timestamp)
        fid = msg.arbitration_id
        kind = "dlc_over_8" if line in len8 else kind_of(msg)
        if kind is not None:
            undecoded[kind] += 1
            if fid in wanted:
                ignored += 1
                ignored_kinds[kind] += 1
            continue
        id_counts[fid] = id_counts.get(fid, 0) + 1
        data = bytes(msg.data)
        if msg.dlc != len(data):  # any id: never silently accepted
            problem(line, malformed(fid, msg.dlc, len(data)))
            continue
        if fid not in wanted:
            continue
        decoded, why = frame_problem(fid, data)
        if why is not None or decoded is None:
            problem(line, why or "")
            continue
        ids.append(fid)
        ts.append(float(msg.timestamp))
        lns.append(line)
        for n in names:
            vals[n].append(int(decoded.get(n, 0)))
    t0 = t_first if t_first is not None else 0.0
    out = Decoded(
        np.array(ids, dtype=np.uint32),
        relative_us(np.array(ts, dtype=np.float64), t0),
        np.array(lns, dtype=np.int64),
        {n: np.array(v, dtype=np.int64) for n, v in vals.items()},
    )
    return LogData(
        name,
        NAME,
        frames,
        t0,
        round((t_last - t0) * 1e6) if t_first is not None else 0,
        out,
        ignored,
        skipped,
        dict(sorted(id_counts.items())),
        undecoded,
        unit,
        ignored_kinds,
    )
