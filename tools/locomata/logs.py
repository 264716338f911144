"""Reading CAN logs: every format python-can reads, decoded with the project DBC (cantools).

Two readers give the same answer:

* :func:`read_python_can` — ``can.LogReader`` (candump ``.log``, ``.asc``, ``.blf``, ``.csv``,
  ``.trc``, also ``.gz`` of the text ones) and cantools' ``Message.decode`` per frame.
* :func:`read_candump_fast` — candump ``-l`` text only: the strict line format
  ``(SECONDS.MICROS) CHANNEL ID#HEXDATA`` (python-can's writer adds `` R``/`` T``) checked
  and parsed in one pass over the whole file (:mod:`locomata.candump_scan`: the compiled
  scanner :mod:`locomata._candump`, or numpy when it is not built); only the
  frames asked for are decoded, by shifting and masking with the bit layout cantools reads
  from the DBC.  A line that does not match the strict pattern (remote, error, extended or
  CAN FD frames, odd spacing, garbage) is handed to python-can's ``CanutilsLogReader``
  alone, so both readers accept and reject the same lines.

Both return a :class:`LogData`: per decoded frame its id, time (integer microseconds since
the log's first frame — candump's resolution), line number and raw signal values.

Checks, identical in both readers, on every line whatever its id: a line python-can cannot
parse, a line that is not UTF-8, a timestamp that is not a finite time below
:data:`MAX_TIME_S`, a data field whose length disagrees with its dlc are each a
:class:`LogError` (file, line).  Of the wanted ids: a frame with the wrong length or a signal
outside the DBC's range (reserved bits must be 0) is a LogError (file, line, frame id,
signal); extended-id, remote, error and CAN FD frames are counted as ``ignored``, never
decoded.  The first problem in file order is the one raised; with ``skip_bad`` those lines
are skipped and listed instead.
"""

from __future__ import annotations

import functools
import io
import math
import mmap
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import can
import numpy as np
from can.io.generic import TextIOMessageReader

from locomata import candump_scan, dbc

#: Text formats whose readers take line-numbered file objects.
TEXT_SUFFIXES = (".log", ".asc", ".csv", ".trc")
#: Every suffix python-can reads that analyze accepts.
SUFFIXES = (".log", ".asc", ".blf", ".csv", ".trc")


class LogError(ValueError):
    """A malformed log: the message names the file and the line (or record) and the cause."""

    def __init__(self, path: str, line: int | None, message: str) -> None:
        where = f"{path}, line {line}" if line is not None else path
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line
        self.reason = message


def database() -> Any:
    """The project DBC loaded by cantools (:func:`locomata.dbc.database`)."""
    return dbc.database()


@dataclass
class Decoded:
    """Decoded frames, in log order.  ``signals[name][i]`` is frame i's raw value."""

    frame_id: np.ndarray
    t_us: np.ndarray
    line: np.ndarray
    signals: dict[str, np.ndarray]

    def __len__(self) -> int:
        return int(self.frame_id.size)

    def select(self, frame_id: int, signals: Sequence[str] | None = None) -> Decoded:
        """The frames of one id, with all signals or only ``signals``."""
        i = np.flatnonzero(self.frame_id == frame_id)
        names = self.signals if signals is None else signals
        return Decoded(
            self.frame_id[i], self.t_us[i], self.line[i], {k: self.signals[k][i] for k in names}
        )


@dataclass
class LogData:
    """What a reader found in one log."""

    path: str
    reader: str
    frames: int
    #: Absolute timestamp (seconds) of the log's first frame; times in ``decoded`` count from it.
    t0_s: float
    #: Last frame's time in microseconds after the first.
    span_us: int
    decoded: Decoded
    #: Frames of the wanted ids that were not data frames (remote, extended id, error frames).
    ignored: int = 0
    skipped: list[tuple[int | None, str]] = field(default_factory=list)
    #: Standard-id data frames per id (every id in the log, decoded or not).
    id_counts: dict[int, int] = field(default_factory=dict)


def _message_signals(frame_ids: Sequence[int]) -> list[str]:
    """The union of the wanted messages' signal names, in DBC order."""
    db = database()
    names: list[str] = []
    for fid in sorted(set(frame_ids)):
        for sg in db.get_message_by_frame_id(fid).signals:
            if sg.name not in names:
                names.append(sg.name)
    return names


def _kept(frame_ids: Sequence[int], signals: Sequence[str] | None) -> list[str]:
    names = _message_signals(frame_ids)
    if signals is None:
        return names
    unknown = sorted(set(signals) - set(names))
    if unknown:
        raise ValueError(f"no signal(s) {', '.join(unknown)} in messages {list(frame_ids)}")
    return [n for n in names if n in signals]


def _frame_problem(fid: int, data: bytes) -> tuple[dict[str, int] | None, str | None]:
    """Decode one frame through :func:`locomata.dbc.decode_frame` (the C codec's rules:
    length, range, value tables, valid masks): (signals, None) or (None, why it is bad)."""
    try:
        return dbc.decode_frame(fid, data).signals, None
    except dbc.FrameRejected as exc:
        info = dbc.frame_info(fid)
        text = str(exc)
        if info is not None and info.message not in text:
            text += f" ({info.message})"
        return None, text


def _is_plain(msg: Any) -> bool:
    """A classic CAN data frame with a standard id: the only frames the DBC describes.
    Extended-id, remote, error and CAN FD frames are counted as ``ignored`` when their id is
    a wanted one, never decoded."""
    return not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame or msg.is_fd)


#: Timestamps beyond this many seconds (either sign) are not times: python-can reads
#: "(1e300)", "(inf)" or "(nan)" as a float; this project rejects the line.
MAX_TIME_S = 1e12


def _bad_time(t: float) -> str | None:
    """Why a frame's timestamp is not usable (None when it is)."""
    if math.isfinite(t) and abs(t) < MAX_TIME_S:
        return None
    return f"malformed line: timestamp {t!r} s is not a time (at most {MAX_TIME_S:g} s)"


#: Why a line that is not UTF-8 is malformed (both readers say the same).
NOT_UTF8 = "not UTF-8 text"


def _malformed(fid: int, dlc: int, n: int) -> str:
    return f"frame 0x{fid:03X}: malformed data field ({n} bytes for dlc {dlc})"


# ---------------------------------------------------------------------------------------------
# python-can path


class _Lines:
    """A line iterator over a text file that counts lines (python-can readers iterate it).

    ``replay`` lines are served first without being counted (the header of a format, replayed
    to a fresh reader after a bad line is skipped).  While ``recording`` every line served is
    remembered (to learn the header).
    """

    def __init__(self, source: Iterator[str], start: int = 0, replay: Sequence[str] = ()) -> None:
        self._source = source
        self._replay = list(replay)
        self.line = start
        self.recording = True
        self.seen: list[str] = []

    def __iter__(self) -> _Lines:
        return self

    def __next__(self) -> str:
        if self._replay:
            return self._replay.pop(0)
        text = next(self._source)
        self.line += 1
        if not text.isascii():
            try:
                text.encode("utf-8")
            except UnicodeEncodeError:  # undecodable bytes, kept as surrogates
                raise ValueError(NOT_UTF8) from None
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


def _open_text(path: str) -> TextIO:
    if path.endswith(".gz"):
        import gzip

        return gzip.open(path, "rt", encoding="utf-8", errors="surrogateescape")
    # Undecodable bytes are kept as surrogates and _Lines rejects their line (a strict
    # decoder would fail on a whole chunk, naming no line or the wrong one).
    return open(path, encoding="utf-8", errors="surrogateescape")


def _suffix(path: str) -> str:
    p = Path(path)
    suffixes = [s.lower() for s in p.suffixes]
    if suffixes and suffixes[-1] == ".gz" and len(suffixes) >= 2:
        return suffixes[-2]
    return p.suffix.lower()


def _iter_messages(path: str, skip_bad: bool) -> Iterator[tuple[int | None, Any]]:
    """(line or record number, can.Message) for every message python-can reads, raising
    LogError (or, with ``skip_bad``, yielding (line, error string)) for bad lines."""
    suffix = _suffix(path)
    if suffix not in SUFFIXES:
        raise LogError(path, None, f"unknown log format {suffix!r} (use one of {SUFFIXES})")
    reader_cls = can.io.player.MESSAGE_READERS[suffix]
    if not issubclass(reader_cls, TextIOMessageReader):
        # Binary (BLF): records, no lines; a bad record cannot be skipped past.
        index = 0
        try:
            with can.LogReader(path) as reader:
                for msg in reader:
                    index += 1
                    yield index, msg
        except Exception as exc:
            raise LogError(path, None, f"record {index + 1}: {exc}") from None
        return
    try:
        f = _open_text(path)
    except OSError as exc:
        raise LogError(path, None, f"cannot open: {exc.strerror}") from None
    with f:
        lines = _Lines(iter(f))
        header: list[str] | None = None
        while True:
            reader = reader_cls(lines)  # type: ignore[arg-type]
            try:
                for msg in reader:
                    if header is None:
                        header = lines.seen[:-1]
                        lines.recording = False
                    yield lines.line, msg
                return
            except (ValueError, IndexError, KeyError, TypeError, UnicodeDecodeError) as exc:
                if not skip_bad:
                    raise LogError(path, lines.line, f"malformed line: {exc}") from None
                yield lines.line, str(exc)
                replay = header if header is not None else lines.seen[:-1]
                lines.recording = False
                lines = _Lines(lines._source, lines.line, replay)
                lines.recording = False


def read_python_can(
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
    wanted = set(frame_ids)
    names = _kept(frame_ids, signals)
    ids: list[int] = []
    ts: list[float] = []
    lns: list[int] = []
    vals: dict[str, list[int]] = {n: [] for n in names}
    skipped: list[tuple[int | None, str]] = []
    frames = 0
    ignored = 0
    id_counts: dict[int, int] = {}
    t_first: float | None = None
    t_last = 0.0
    for line, msg in _iter_messages(name, skip_bad):
        if isinstance(msg, str):
            skipped.append((line, f"malformed line: {msg}"))
            continue
        when = _bad_time(msg.timestamp)
        if when is not None:
            if not skip_bad:
                raise LogError(name, line, when)
            skipped.append((line, when))
            continue
        frames += 1
        if t_first is None:
            t_first = float(msg.timestamp)
        t_last = float(msg.timestamp)
        fid = msg.arbitration_id
        plain = _is_plain(msg)
        if plain:
            id_counts[fid] = id_counts.get(fid, 0) + 1
        data = bytes(msg.data)
        decoded: dict[str, int] | None = None
        problem: str | None = None
        if not msg.is_remote_frame and msg.dlc != len(data):
            problem = _malformed(fid, msg.dlc, len(data))  # any id: never silently accepted
        elif fid not in wanted:
            continue
        elif not plain:
            ignored += 1
            continue
        else:
            decoded, problem = _frame_problem(fid, data)
        if problem is not None or decoded is None:
            if not skip_bad:
                raise LogError(name, line, problem or "")
            skipped.append((line, problem or ""))
            continue
        ids.append(fid)
        ts.append(float(msg.timestamp))
        lns.append(line or 0)
        for n in names:
            vals[n].append(int(decoded.get(n, 0)))
    t0 = t_first if t_first is not None else 0.0
    t_us = np.array([round((t - t0) * 1e6) for t in ts], dtype=np.int64)
    out = Decoded(
        np.array(ids, dtype=np.uint32),
        t_us,
        np.array(lns, dtype=np.int64),
        {n: np.array(v, dtype=np.int64) for n, v in vals.items()},
    )
    return LogData(
        name,
        "python-can",
        frames,
        t0,
        round((t_last - t0) * 1e6) if t_first is not None else 0,
        out,
        ignored,
        skipped,
        dict(sorted(id_counts.items())),
    )


# ---------------------------------------------------------------------------------------------
# Fast candump path

Layout = list[tuple[str, int, int, bool, float, float, Any, int | None]]


@functools.cache
def _layout(frame_id: int) -> Layout:
    """(name, start bit, length, signed, min, max, allowed values or None, valid bit mask or
    None) of every signal of the message, read from the DBC by cantools.  Little endian only
    (all of the project's signals are); raw values (the project's scales are all 1)."""
    out: Layout = []
    for sg in database().get_message_by_frame_id(frame_id).signals:
        if sg.byte_order != "little_endian" or sg.scale != 1 or sg.offset != 0:
            raise ValueError(f"signal {sg.name}: the fast reader decodes raw little-endian only")
        choices = np.array(sorted(sg.choices), dtype=np.int64) if sg.choices else None
        mask = None
        if sg.dbc is not None and "LmValidMask" in sg.dbc.attributes:
            mask = int(sg.dbc.attributes["LmValidMask"].value)
        out.append(
            (
                sg.name,
                sg.start,
                sg.length,
                sg.is_signed,
                -math.inf if sg.minimum is None else float(sg.minimum),
                math.inf if sg.maximum is None else float(sg.maximum),
                choices,
                mask,
            )
        )
    return out


def _slow_line(text: str) -> Any:
    """python-can's own parse of one candump line (ValueError etc. when it cannot)."""
    reader = can.CanutilsLogReader(io.StringIO(text))
    msgs = list(reader)
    return msgs[0] if msgs else None


def _empty(names: Sequence[str]) -> Decoded:
    return Decoded(
        np.zeros(0, np.uint32),
        np.zeros(0, np.int64),
        np.zeros(0, np.int64),
        {nm: np.zeros(0, np.int64) for nm in names},
    )


def _map_file(name: str) -> np.ndarray:
    """The file's bytes: a read-only memory map (no copy, and the page cache's pages need no
    zeroing; measured here about 3x faster than reading into a fresh 43 MB array)."""
    try:
        with open(name, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            if size == 0:
                return np.zeros(0, dtype=np.uint8)
            mm = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError) as exc:
        raise LogError(
            name, None, f"cannot open: {getattr(exc, 'strerror', None) or exc}"
        ) from None
    return np.frombuffer(mm, dtype=np.uint8)


def _signal_checks(
    layouts: dict[int, Layout],
    names: Sequence[str],
    r_fid: np.ndarray,
    r_word: np.ndarray,
    bad: np.ndarray,
) -> dict[str, np.ndarray]:
    """Decode every kept signal by shift and mask (the DBC layout) and mark in ``bad`` the
    frames the DBC rules reject (range, value table, valid mask)."""
    sig: dict[str, np.ndarray] = {nm: np.zeros(r_fid.size, np.int64) for nm in names}
    groups: dict[tuple[Any, ...], list[int]] = {}
    for mid, layout in layouts.items():
        key = tuple(
            (x[0], x[1], x[2], x[3], x[4], x[5], None if x[6] is None else tuple(x[6]), x[7])
            for x in layout
        )
        groups.setdefault(key, []).append(mid)
    single = len(groups) == 1
    for mids in groups.values():
        layout = layouts[mids[0]]
        if single:
            rows_m = None
            gw = r_word
        else:
            glut = np.zeros(4096, dtype=bool)
            glut[mids] = True
            rows_m = np.flatnonzero(glut[r_fid])
            if rows_m.size == 0:
                continue
            gw = r_word[rows_m]
        # Signals that must be 0 (reserved bits: one allowed value, 0) and are not kept are
        # checked together with one mask over the word.
        zero_bits = 0
        for nm, start, length, signed, lo, hi_, choices, mask in layout:
            if (
                nm not in sig
                and not signed
                and mask is None
                and choices is not None
                and choices.tolist() == [0]
                and lo <= 0 <= hi_
            ):
                zero_bits |= ((1 << length) - 1) << start
        if zero_bits:
            zwrong = (gw & np.uint64(zero_bits)) != 0
            if rows_m is None:
                bad |= zwrong
            else:
                bad[rows_m[zwrong]] = True
        for nm, start, length, signed, lo, hi_, choices, mask in layout:
            if zero_bits >> start & 1 and start + length <= 64:
                continue  # checked above
            full = (
                (-(1 << (length - 1)), (1 << (length - 1)) - 1)
                if signed
                else (0, (1 << length) - 1)
            )
            always = choices is None and mask is None and lo <= full[0] and hi_ >= full[1]
            if nm not in sig and always:
                continue  # neither kept nor able to be out of range
            gv = ((gw >> np.uint64(start)) & np.uint64((1 << length) - 1)).astype(np.int64)
            if signed:
                gv = np.where(gv >= (1 << (length - 1)), gv - (1 << length), gv)
            if nm in sig:
                if rows_m is None:
                    sig[nm] = gv
                else:
                    sig[nm][rows_m] = gv
            if always:
                continue  # every raw value of this signal is in range
            gwrong = (gv < lo) | (gv > hi_)
            if choices is not None and not (
                choices.size == hi_ - lo + 1 and choices[0] == lo and choices[-1] == hi_
            ):
                if length <= 16:  # a table of the allowed raw values
                    table = np.zeros(1 << length, dtype=bool)
                    table[choices - (full[0] if signed else 0)] = True
                    gwrong |= ~table[gv - full[0] if signed else gv]
                else:
                    gwrong |= ~np.isin(gv, choices)
            if mask is not None:
                gwrong |= (gv & ~mask) != 0
            if rows_m is None:
                bad |= gwrong
            else:
                bad[rows_m[gwrong]] = True
    return sig


#: Bytes of the log scanned at a time by the fast reader (the last chunk ends at a line end):
#: the scan's per-line arrays stay about 12 MB whatever the size of the log.
CHUNK_BYTES = 8 << 20


def _chunk_end(buf: np.ndarray, start: int, want: int) -> int:
    """End of the chunk starting at ``start``: just after the last LF within ``want`` bytes
    (so that a CRLF is never split), or after the first LF beyond, or the end of the text."""
    size = buf.size
    end = min(start + want, size)
    if end == size:
        return size
    hi = end
    while hi > start:
        lo = max(start, hi - (1 << 16))
        nl = np.flatnonzero(buf[lo:hi] == 10)
        if nl.size:
            return lo + int(nl[-1]) + 1
        hi = lo
    lo = end
    while lo < size:
        hi = min(size, lo + (1 << 16))
        nl = np.flatnonzero(buf[lo:hi] == 10)
        if nl.size:
            return lo + int(nl[0]) + 1
        lo = hi
    return size


@dataclass
class _Part:
    """What one chunk of a candump log holds (line numbers are the file's)."""

    lines: int
    frames: int = 0
    ignored: int = 0
    problems: list[tuple[int, str]] = field(default_factory=list)
    counts: np.ndarray = field(default_factory=lambda: np.zeros(4096, dtype=np.int64))
    #: Time of the chunk's first and last frame: ("us", absolute integer microseconds) from
    #: a strict line, or ("s", python-can's float seconds) from any other.
    first: tuple[str, float] | None = None
    last: tuple[str, float] | None = None
    #: The decoded frames: id, line, absolute time in integer microseconds — except the
    #: frames python-can parsed, whose float seconds are in ``slow_s`` by index.
    fid: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    line: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    t_us: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    slow_s: dict[int, float] = field(default_factory=dict)
    signals: dict[str, np.ndarray] = field(default_factory=dict)


def _read_part(
    text: np.ndarray,
    line0: int,
    layouts: dict[int, Layout],
    names: Sequence[str],
    lut: np.ndarray,
) -> _Part:
    """Scan, check and decode one chunk of candump text whose first line is line0 + 1."""
    sc = candump_scan.scan(text, lut)
    part = _Part(sc.lines)
    s, e, ok, fid = sc.s, sc.e, sc.ok, sc.fid
    # Lines outside the strict pattern: python-can parses them (or rejects them).
    is_frame = ok.copy()
    usable = ok.copy()  # a standard-id data frame
    nbytes = sc.nbytes
    word = sc.word
    slow_t: dict[int, float] = {}
    malformed: dict[int, str] = {}
    slow_rows = np.flatnonzero(~ok).tolist()
    for row in slow_rows:
        ln = line0 + (row + 1 if sc.lineno is None else int(sc.lineno[row]))
        try:
            line_text = bytes(text[s[row] : e[row]]).decode("utf-8")
        except UnicodeDecodeError:
            part.problems.append((ln, f"malformed line: {NOT_UTF8}"))
            continue
        try:
            msg = _slow_line(line_text)
        except (ValueError, IndexError, KeyError, TypeError) as exc:
            part.problems.append((ln, f"malformed line: {exc}"))
            continue
        if msg is None:
            continue
        when = _bad_time(msg.timestamp)
        if when is not None:
            part.problems.append((ln, when))
            continue
        is_frame[row] = True
        slow_t[row] = float(msg.timestamp)
        fid[row] = msg.arbitration_id
        data = bytes(msg.data)
        usable[row] = _is_plain(msg)
        nbytes[row] = len(data)
        if not msg.is_remote_frame and msg.dlc != len(data):
            malformed[row] = _malformed(int(fid[row]), msg.dlc, len(data))
            part.problems.append((ln, malformed[row]))
        elif len(data) <= 8:
            word[row] = np.uint64(int.from_bytes(data, "little"))
    part.frames = int(np.count_nonzero(is_frame))
    if part.frames == 0:
        return part
    first = int(np.argmax(is_frame))
    last = is_frame.size - 1 - int(np.argmax(is_frame[::-1]))
    t_abs = sc.t_us
    part.first = ("us", int(t_abs[first])) if ok[first] else ("s", slow_t[first])
    part.last = ("us", int(t_abs[last])) if ok[last] else ("s", slow_t[last])
    counts = sc.counts.copy()
    want = sc.want
    if slow_rows:
        slow = np.array(slow_rows, dtype=np.int64)
        slow = slow[is_frame[slow]]
        plain = slow[usable[slow]]
        np.add.at(counts, fid[plain], 1)
        w_slow = slow[lut[np.minimum(fid[slow], 4095)]]
        part.ignored = sum(1 for r in w_slow[~usable[w_slow]].tolist() if r not in malformed)
        want = want.copy()
        w_slow = w_slow[usable[w_slow]]
        want[[r for r in w_slow.tolist() if r not in malformed]] = True
    part.counts = counts
    rows = np.flatnonzero(want)
    r_tus = t_abs[rows]
    r_word = word[rows]
    r_nb = nbytes[rows]
    r_fid = fid[rows]
    r_line = sc.line_numbers(rows) + line0
    # Decode every signal by shift and mask (the DBC layout) and find the frames the DBC
    # rules reject (length, range, value table, valid mask); each rejected frame is then
    # decoded once more through locomata.dbc for the very message read_python_can gives.
    bad = r_nb != _lengths(r_fid)
    sig = _signal_checks(layouts, names, r_fid, r_word, bad)
    if bad.any():
        for i in np.flatnonzero(bad).tolist():
            nb = int(r_nb[i])
            data = int(r_word[i]).to_bytes(8, "little")[:nb] if nb <= 8 else bytes(nb)
            why = (
                _frame_problem(int(r_fid[i]), data)[1]
                or "rejected by the fast reader but not by locomata.dbc"
            )
            part.problems.append((int(r_line[i]), why))
        good = ~bad
        rows, r_fid, r_line, r_tus = rows[good], r_fid[good], r_line[good], r_tus[good]
        sig = {k: v[good] for k, v in sig.items()}
    part.fid, part.line, part.t_us, part.signals = r_fid, r_line, r_tus, sig
    part.slow_s = {i: slow_t[int(rows[i])] for i in np.flatnonzero(~ok[rows]).tolist()}
    return part


def read_candump_fast(
    path: str | Path,
    frame_ids: Sequence[int],
    *,
    skip_bad: bool = False,
    signals: Sequence[str] | None = None,
    chunk_bytes: int = CHUNK_BYTES,
) -> LogData:
    """The fast reader for candump ``-l`` text (see the module docstring and
    :mod:`locomata.candump_scan`); ``signals`` as for :func:`read_python_can`.  The file is
    read in chunks of about ``chunk_bytes`` ending at line ends, so that the memory of the
    scan does not grow with the log."""
    name = str(path)
    buf = _map_file(name)
    layouts = {fid: _layout(fid) for fid in sorted(set(frame_ids))}
    names = _kept(frame_ids, signals)
    lut = np.zeros(4096, dtype=bool)
    lut[[f for f in layouts if 0 <= f < 4096]] = True
    parts: list[_Part] = []
    start = line0 = released = 0
    mm = buf.base.obj if isinstance(buf.base, memoryview) else None
    while start < buf.size:
        end = _chunk_end(buf, start, max(1, chunk_bytes))
        part = _read_part(buf[start:end], line0, layouts, names, lut)
        parts.append(part)
        line0 += part.lines
        start = end
        # The pages of the chunks read leave this process (they stay in the page cache), so
        # that its memory does not grow with the log.
        upto = end // mmap.PAGESIZE * mmap.PAGESIZE
        if isinstance(mm, mmap.mmap) and upto > released:
            mm.madvise(mmap.MADV_DONTNEED, released, upto - released)
            released = upto
        if part.problems and not skip_bad:
            break  # the first problem in file order is in this chunk
    problems = sorted((p for part in parts for p in part.problems), key=lambda x: x[0])
    if problems and not skip_bad:
        raise LogError(name, problems[0][0], problems[0][1])
    frames = sum(part.frames for part in parts)
    if frames == 0:
        return LogData(
            name, "fast", 0, 0.0, 0, _empty(names), 0, list[tuple[int | None, str]](problems)
        )
    with_frames = [part for part in parts if part.frames]
    first = with_frames[0].first
    last = with_frames[-1].last
    assert first is not None and last is not None
    counts = np.sum([part.counts for part in parts], axis=0)
    id_counts = {int(i): int(counts[i]) for i in np.flatnonzero(counts).tolist()}
    # Times relative to the first frame, exactly as read_python_can computes them from
    # python-can's float timestamps: below 4e9 s, t_us / 1e6 is the correctly rounded double
    # python-can parses, and the difference of two such doubles is within 0.5 us.
    t_us = np.concatenate([part.t_us for part in parts])
    if first[0] == "us":
        t0_us = int(first[1])
        t0_s = t0_us / 1e6
        r_t = t_us - t0_us
    else:
        t0_s = float(first[1])
        r_t = np.rint((t_us / 1e6 - t0_s) * 1e6).astype(np.int64)
    offset = 0
    for part in parts:
        for i, when in part.slow_s.items():
            r_t[offset + i] = round((when - t0_s) * 1e6)
        offset += part.t_us.size
    if last[0] == "s":
        span = round((float(last[1]) - t0_s) * 1e6)
    elif first[0] == "us":
        span = int(last[1]) - t0_us
    else:
        span = int(np.rint((int(last[1]) / 1e6 - t0_s) * 1e6))
    sig = {nm: np.concatenate([part.signals[nm] for part in with_frames]) for nm in names}
    return LogData(
        name,
        "fast",
        frames,
        t0_s,
        span,
        Decoded(
            np.concatenate([part.fid for part in parts]).astype(np.uint32),
            r_t.astype(np.int64),
            np.concatenate([part.line for part in parts]),
            sig,
        ),
        sum(part.ignored for part in parts),
        list(problems),
        id_counts,
    )


@functools.cache
def _length_table() -> np.ndarray:
    """DBC data length by frame id (0x000-0xFFF; -1 for ids the DBC does not define)."""
    out = np.full(4096, -1, dtype=np.int64)
    for m in database().messages:
        if m.frame_id < 4096:
            out[m.frame_id] = m.length
    return out


def _lengths(fids: np.ndarray) -> np.ndarray:
    return _length_table()[np.minimum(fids, 4095)]


def read_log(
    path: str | Path,
    frame_ids: Sequence[int],
    *,
    skip_bad: bool = False,
    reader: str = "auto",
    signals: Sequence[str] | None = None,
) -> LogData:
    """The fast reader for candump ``.log`` files (``reader='auto'`` or ``'fast'``), python-can
    for everything else or when ``reader='python-can'``."""
    name = str(path)
    if reader not in ("auto", "fast", "python-can"):
        raise ValueError(f"unknown reader {reader!r}")
    is_log = _suffix(name) == ".log" and not name.endswith(".gz")
    if reader == "fast" and not is_log:
        raise LogError(name, None, "the fast reader reads candump -l text (.log) only")
    if reader != "python-can" and is_log:
        return read_candump_fast(name, frame_ids, skip_bad=skip_bad, signals=signals)
    return read_python_can(name, frame_ids, skip_bad=skip_bad, signals=signals)


def write_messages(path: str | Path, messages: Iterable[can.Message]) -> None:
    """Write messages with python-can's writer for the file's suffix (``can.Logger``)."""
    with can.Logger(str(path)) as w:
        for m in messages:
            w.on_message_received(m)
