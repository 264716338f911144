"""The fast reader for candump ``-l`` text: the compiled scanner, then the DBC layout.

A *strict* line is exactly::

    "(" SECONDS "." MICROS ")" " " CHANNEL " " ID "#" DATA [" " R|T]

SECONDS 1-10 decimal digits (a 10-digit value starts with 0-3: below 4e9 s python-can's float
seconds are exact to the microsecond), MICROS 6 digits, CHANNEL 1-16 printable non-blank ASCII
bytes, ID 3 hex digits, DATA 0-8 bytes as pairs of hex digits, the direction letter in either
case (python-can's writer adds it).

The compiled scanner :mod:`locomata._candump` (``tools/locomata/_candump.c``) reads the whole
text once, parsing every strict line field by field; only the frames asked for are then
decoded, by shifting and masking with the bit layout cantools reads from the DBC
(:mod:`locomata.readers.dbclayout`).  A line that is not strict (remote, error, extended or
CAN FD frames, odd spacing, garbage) is handed to python-can's ``CanutilsLogReader`` alone,
so this reader and :mod:`locomata.readers.pycan` accept and reject the same lines and give
the same :class:`~locomata.readers.base.LogData`.

The file is memory-mapped and read in chunks of about :data:`CHUNK_BYTES` ending at line
ends, whose pages are released as the reader goes, so its memory does not grow with the log.

Without the compiled scanner (``LOCOMATA_NO_EXT=1`` at install, or no C compiler)
:data:`AVAILABLE` is False and ``locomata analyze`` reads candump logs with python-can (the
same answer, more slowly).  A numpy statement of the same scanner lives in the tests
(``tests/fuzz/candump_numpy.py``), as the compiled one's oracle.
"""

from __future__ import annotations

import io
import mmap
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import can
import numpy as np

from locomata.readers import dbclayout
from locomata.readers.base import (
    KINDS,
    MAX_DATA_BYTES,
    MAX_LINE_BYTES,
    NOT_UTF8,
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
    too_long,
    too_much_data,
)

try:
    from locomata import _candump
except ImportError:  # not compiled (LOCOMATA_NO_EXT=1, or no C compiler)
    _candump = None  # type: ignore[assignment]

NAME = "fast"

#: Whether the compiled scanner was built (this reader needs it).
AVAILABLE = _candump is not None


@dataclass
class Scan:
    """What the scanner found, per non-empty line of the text (in file order); positions
    index the text.

    ``want`` marks the strict lines of a wanted id; ``fid``, ``nbytes``, ``t_us`` (absolute
    microseconds) and ``word`` (the data bytes, little endian) are filled at every strict
    line (the reader uses them at the wanted lines and the first and the last strict line).
    """

    lines: int
    #: Line numbers (1-based) of the non-empty lines; None when no line is empty (then a
    #: line's number is its index + 1: see :meth:`line_numbers`).
    lineno: np.ndarray | None
    s: np.ndarray
    e: np.ndarray
    ok: np.ndarray
    want: np.ndarray
    fid: np.ndarray
    nbytes: np.ndarray
    t_us: np.ndarray
    word: np.ndarray
    #: Strict lines per id.
    counts: np.ndarray

    def line_numbers(self, rows: np.ndarray) -> np.ndarray:
        """The 1-based line numbers of the non-empty lines ``rows``."""
        if self.lineno is None:
            return np.asarray(rows, dtype=np.int64) + 1
        out: np.ndarray = self.lineno[rows]
        return out


def scan_c(text: np.ndarray, wanted: np.ndarray) -> Scan:
    """Scan the bytes ``text`` (uint8, e.g. a memory map of the file) with the compiled
    scanner; ``wanted`` is a boolean table over ids 0x000-0xFFF of the frames whose time and
    data are wanted.  Lines end at LF, CRLF or a lone CR (python-can's universal newlines);
    empty lines are skipped but counted in the line numbers."""
    if _candump is None:
        raise RuntimeError("the compiled candump scanner locomata._candump is not built")
    cap = _candump.breaks(text) + 1 if text.size else 0
    s = np.empty(cap, dtype=np.int64)
    e = np.empty(cap, dtype=np.int64)
    ok = np.empty(cap, dtype=bool)
    want = np.empty(cap, dtype=bool)
    fid = np.empty(cap, dtype=np.int32)
    nbytes = np.empty(cap, dtype=np.int16)
    t_us = np.empty(cap, dtype=np.int64)
    word = np.empty(cap, dtype=np.uint64)
    counts = np.zeros(4096, dtype=np.int64)
    lineno = np.empty(cap, dtype=np.int64)
    lut = np.ascontiguousarray(wanted, dtype=bool)
    lines, n = _candump.scan(text, lut, s, e, ok, want, fid, nbytes, t_us, word, counts, lineno)
    return Scan(
        lines,
        None if n == lines else lineno[:n],
        s[:n],
        e[:n],
        ok[:n],
        want[:n],
        fid[:n],
        nbytes[:n],
        t_us[:n],
        word[:n],
        counts,
    )


#: The scanner the reader uses (tests put the numpy oracle here to run the reader on it).
scan: Callable[[np.ndarray, np.ndarray], Scan] = scan_c


def _slow_line(text: str) -> Any:
    """python-can's own parse of one candump line (ValueError etc. when it cannot)."""
    msgs = list(can.CanutilsLogReader(io.StringIO(text)))
    return msgs[0] if msgs else None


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


#: Bytes of the log scanned at a time (the last chunk ends at a line end): the scan's
#: per-line arrays stay about 12 MB whatever the size of the log.
CHUNK_BYTES = 8 << 20


def chunk_end(
    buf: np.ndarray, start: int, want: int, release: Callable[[int], None] | None = None
) -> int:
    """End of the chunk starting at ``start``: just after the last LF within ``want`` bytes
    (so that a CRLF is never split), or after the first LF beyond, or the end of the text.
    While it looks beyond, ``release(upto)`` is told how far it has looked (so the pages of
    an over-long line can leave memory as they are passed)."""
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
        if release is not None:
            release(lo)
    return size


def _no_byte(
    buf: np.ndarray, lo: int, hi: int, byte: int, drop: Callable[[int, int], None]
) -> bool:
    """Whether ``buf[lo:hi]`` holds no ``byte``, looked at 1 MiB at a time (each part
    dropped from memory once looked at: ``drop(lo, hi)``)."""
    while lo < hi:
        top = min(hi, lo + (1 << 20))
        found = bool(np.any(buf[lo:top] == byte))
        drop(lo, top)
        if found:
            return False
        lo = top
    return True


@dataclass
class _Part:
    """What one chunk of a candump log holds (line numbers are the file's)."""

    lines: int
    frames: int = 0
    ignored: int = 0
    ignored_kinds: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    undecoded: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    problems: list[tuple[int, str]] = field(default_factory=list)
    counts: np.ndarray = field(default_factory=lambda: np.zeros(4096, dtype=np.int64))
    #: python-can's float seconds of the chunk's first and last frame.
    first_s: float | None = None
    last_s: float | None = None
    #: The decoded frames: id, line, python-can's float seconds.
    fid: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    line: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    t_s: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.float64))
    signals: dict[str, np.ndarray] = field(default_factory=dict)


def _read_part(
    text: np.ndarray,
    line0: int,
    layouts: dict[int, dbclayout.Layout],
    names: Sequence[str],
    lut: np.ndarray,
) -> _Part:
    """Scan, check and decode one chunk of candump text whose first line is line0 + 1."""
    sc = scan(text, lut)
    part = _Part(sc.lines)
    s, e, ok, fid = sc.s, sc.e, sc.ok, sc.fid
    # Every frame's time as python-can's float seconds: t_us / 1e6 is the very double
    # python-can parses from a strict line (below 4e9 s); the other lines' come from it.
    t_s = sc.t_us / 1e6
    is_frame = ok.copy()
    usable = ok.copy()  # a classic standard-id data frame
    nbytes = sc.nbytes
    word = sc.word
    malformed_rows: set[int] = set()
    slow_rows = np.flatnonzero(~ok).tolist()
    row_kind: dict[int, str] = {}
    for row in slow_rows:  # lines outside the strict pattern: python-can parses them
        ln = line0 + (row + 1 if sc.lineno is None else int(sc.lineno[row]))
        size = int(e[row] - s[row])
        if size > MAX_LINE_BYTES:  # never copied out of the memory map
            part.problems.append((ln, f"malformed line: {too_long(size)}"))
            continue
        try:
            line_text = bytes(text[s[row] : e[row]]).decode("utf-8")
        except UnicodeDecodeError:
            part.problems.append((ln, f"malformed line: {NOT_UTF8}"))
            continue
        plain = strip_len8_dlc(line_text) if "_" in line_text else None
        try:
            msg = _slow_line(line_text if plain is None else plain)
        except (ValueError, IndexError, KeyError, TypeError) as exc:
            part.problems.append((ln, f"malformed line: {exc}"))
            continue
        if msg is None:
            continue
        when = bad_time(msg.timestamp)
        if when is not None:
            part.problems.append((ln, when))
            continue
        if len(msg.data) > MAX_DATA_BYTES:
            part.problems.append((ln, too_much_data(len(msg.data))))
            continue
        is_frame[row] = True
        t_s[row] = float(msg.timestamp)
        fid[row] = msg.arbitration_id
        data = bytes(msg.data)
        kind = "dlc_over_8" if plain is not None else kind_of(msg)
        if kind is not None:
            part.undecoded[kind] += 1
            row_kind[row] = kind
            continue
        usable[row] = True
        nbytes[row] = len(data)
        if msg.dlc != len(data):
            malformed_rows.add(row)
            part.problems.append((ln, malformed(int(fid[row]), msg.dlc, len(data))))
        else:
            word[row] = np.uint64(int.from_bytes(data, "little"))
    part.frames = int(np.count_nonzero(is_frame))
    if part.frames == 0:
        return part
    first = int(np.argmax(is_frame))
    last = is_frame.size - 1 - int(np.argmax(is_frame[::-1]))
    part.first_s, part.last_s = float(t_s[first]), float(t_s[last])
    counts = sc.counts.copy()
    want = sc.want
    if slow_rows:
        slow = np.array(slow_rows, dtype=np.int64)
        slow = slow[is_frame[slow]]
        np.add.at(counts, fid[slow[usable[slow]]], 1)
        w_slow = slow[lut[np.minimum(fid[slow], 4095)]]
        part.ignored = int(np.count_nonzero(~usable[w_slow]))
        for r in w_slow[~usable[w_slow]].tolist():
            part.ignored_kinds[row_kind[r]] += 1
        want = want.copy()
        want[[r for r in w_slow[usable[w_slow]].tolist() if r not in malformed_rows]] = True
    part.counts = counts
    rows = np.flatnonzero(want)
    r_ts = t_s[rows]
    r_word = word[rows]
    r_nb = nbytes[rows]
    r_fid = fid[rows]
    r_line = sc.line_numbers(rows) + line0
    # Decode every signal by shift and mask (the DBC layout) and find the frames the DBC
    # rules reject (length, range, value table, valid mask); each rejected frame is then
    # decoded once more through locomata.dbc for the very message the python-can reader gives.
    bad = r_nb != dbclayout.lengths(r_fid)
    sig = dbclayout.decode(layouts, names, r_fid, r_word, bad)
    if bad.any():
        for i in np.flatnonzero(bad).tolist():
            nb = int(r_nb[i])
            data = int(r_word[i]).to_bytes(8, "little")[:nb] if nb <= 8 else bytes(nb)
            why = (
                frame_problem(int(r_fid[i]), data)[1]
                or "rejected by the fast reader but not by locomata.dbc"
            )
            part.problems.append((int(r_line[i]), why))
        good = ~bad
        r_fid, r_line, r_ts = r_fid[good], r_line[good], r_ts[good]
        sig = {k: v[good] for k, v in sig.items()}
    part.fid, part.line, part.t_s, part.signals = r_fid, r_line, r_ts, sig
    return part


def read(
    path: str | Path,
    frame_ids: Sequence[int],
    *,
    skip_bad: bool = False,
    signals: Sequence[str] | None = None,
    chunk_bytes: int = CHUNK_BYTES,
) -> LogData:
    """Read a candump ``-l`` log (see the module docstring); arguments as for
    :func:`locomata.readers.pycan.read`, and the chunk size."""
    name = str(path)
    if not AVAILABLE and scan is scan_c:
        raise LogError(name, None, "the fast reader needs the compiled scanner (not built)")
    buf = _map_file(name)
    layouts = {fid: dbclayout.layout(fid) for fid in sorted(set(frame_ids))}
    names = kept_signals(frame_ids, signals)
    lut = np.zeros(4096, dtype=bool)
    lut[[f for f in layouts if 0 <= f < 4096]] = True
    parts: list[_Part] = []
    start = line0 = released = 0
    mm = buf.base.obj if isinstance(buf.base, memoryview) else None

    def release(end: int) -> None:
        # The pages of the text read leave this process (they stay in the page cache), so
        # that its memory does not grow with the log.
        nonlocal released
        upto = end // mmap.PAGESIZE * mmap.PAGESIZE
        if isinstance(mm, mmap.mmap) and upto > released:
            mm.madvise(mmap.MADV_DONTNEED, released, upto - released)
            released = upto

    def drop(lo: int, hi: int) -> None:
        # Pages already released once, looked at again: out of memory again.
        page = mmap.PAGESIZE
        a, b = lo // page * page, hi // page * page
        if isinstance(mm, mmap.mmap) and b > a:
            mm.madvise(mmap.MADV_DONTNEED, a, b - a)

    while start < buf.size:
        want = max(1, chunk_bytes)
        end = chunk_end(buf, start, want, release)
        size = end - start - (1 if buf[end - 1] == 10 else 0)
        if size > max(want, MAX_LINE_BYTES) and _no_byte(buf, start, end, 13, drop):
            # One line (no line end inside) longer than any log line: refused from its
            # length alone, never scanned or copied.
            part = _Part(1, problems=[(line0 + 1, f"malformed line: {too_long(size)}")])
        else:
            part = _read_part(buf[start:end], line0, layouts, names, lut)
        parts.append(part)
        line0 += part.lines
        start = end
        release(end)
        if part.problems and not skip_bad:
            break  # the first problem in file order is in this chunk
    problems: list[tuple[int | None, str]] = sorted(
        (p for part in parts for p in part.problems), key=lambda x: x[0] or 0
    )
    if problems and not skip_bad:
        raise LogError(name, problems[0][0], problems[0][1])
    undecoded = {k: sum(part.undecoded[k] for part in parts) for k in KINDS}
    with_frames = [part for part in parts if part.frames]
    if not with_frames:
        return LogData(name, NAME, 0, 0.0, 0, Decoded.empty(names), 0, problems, {}, undecoded)
    t0_s = with_frames[0].first_s
    t_last = with_frames[-1].last_s
    assert t0_s is not None and t_last is not None
    counts = np.sum([part.counts for part in parts], axis=0)
    return LogData(
        name,
        NAME,
        sum(part.frames for part in parts),
        t0_s,
        round((t_last - t0_s) * 1e6),
        Decoded(
            np.concatenate([part.fid for part in parts]).astype(np.uint32),
            relative_us(np.concatenate([part.t_s for part in parts]), t0_s),
            np.concatenate([part.line for part in parts]),
            {nm: np.concatenate([part.signals[nm] for part in with_frames]) for nm in names},
        ),
        sum(part.ignored for part in parts),
        problems,
        {int(i): int(counts[i]) for i in np.flatnonzero(counts).tolist()},
        undecoded,
        "line",
        {k: sum(part.ignored_kinds[k] for part in parts) for k in KINDS},
    )
