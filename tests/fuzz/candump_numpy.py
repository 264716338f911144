"""The candump -l scanner in numpy: the compiled scanner's test oracle.

:func:`scan` computes what :func:`locomata.readers.candump.scan_c` (``tools/locomata/
_candump.c``) computes, by a different method, so that the two can be compared on any text:
``make scanner-asan`` fuzzes them against each other under ASan/UBSan
(``tests/fuzz/candump_scanner.py``) and ``tests/python/test_logs.py`` runs the fast reader
on both.  :data:`STRICT` is the strict line as a regular expression, a third statement of
the pattern (see :mod:`locomata.readers.candump`).

How (no Python loop over lines, no object per frame):

* one pass over the file finds every byte outside 0x20-0x7E: the newlines (line ends), the
  carriage returns (CRLF, or a lone CR, which python-can's universal newlines also treat as a
  line end) and anything else (a line holding a byte >= 0x80 is never strict);
* lines are grouped by length; within a group the first strict line (checked with
  :data:`STRICT`) gives a *layout* — the offset of every field — and all lines of the group
  are checked against that layout at once: each line's bytes are gathered as rows of 64-bit
  words, and every byte lane is range-checked (exact character, digit, hex digit, printable)
  with two additions and an exclusive or per word, the constants built once per layout.
  Lines that fail are checked again against the layout of the next strict line among them,
  until none is left;
* frame ids come from the same words (hex nibbles by masking), and the timestamps and data of
  the frames the caller wants only (SWAR digit and hex parsing).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import numpy as np
from locomata.readers.candump import Scan

#: The strict line (without its line end).
STRICT = re.compile(
    rb"\(([0-3][0-9]{9}|[0-9]{1,9})\.[0-9]{6}\) ([\x21-\x7e]{1,16}) [0-9A-Fa-f]{3}#"
    rb"((?:[0-9A-Fa-f]{2}){0,8})( [RrTt])?"
)

#: The longest strict line: 10 + 6 digits, a 16-byte channel, 8 data bytes, " R".
MAX_STRICT = 1 + 10 + 1 + 6 + 1 + 1 + 16 + 1 + 3 + 1 + 16 + 2

_ONES = 0x0101010101010101
_H = 0x8080808080808080
_U = np.uint64


@dataclass(frozen=True)
class Layout:
    """Field offsets of one strict line shape."""

    length: int
    intlen: int
    chlen: int
    nbytes: int
    rt: bool

    @property
    def close(self) -> int:
        return self.intlen + 8

    @property
    def hsh(self) -> int:
        return self.close + self.chlen + 6


def layout_of(line: bytes) -> Layout | None:
    """The layout of a strict line, None if the line is not strict."""
    m = STRICT.fullmatch(line)
    if m is None:
        return None
    return Layout(
        len(line),
        len(m.group(1)),
        len(m.group(2)),
        len(m.group(3)) // 2,
        bool(m.group(4)),
    )


# Byte classes: (lo, hi) of a plain range test, and whether a hex letter is also allowed.
_DIGIT = (0x30, 0x39)
_PRINT = (0x21, 0x7E)


def _classes(lay: Layout) -> list[tuple[int, int, bool] | None]:
    """Per byte offset of the line: (lo, hi, hex letters too) or None (checked apart)."""
    out: list[tuple[int, int, bool] | None] = []

    def exact(c: str) -> None:
        out.append((ord(c), ord(c), False))

    exact("(")
    for k in range(lay.intlen):
        out.append(
            (0x30, 0x33, False) if (k == 0 and lay.intlen == 10) else (*_DIGIT, False)
        )
    exact(".")
    out.extend([(*_DIGIT, False)] * 6)
    exact(")")
    exact(" ")
    out.extend([(*_PRINT, False)] * lay.chlen)
    exact(" ")
    out.extend([(*_DIGIT, True)] * 3)
    exact("#")
    out.extend([(*_DIGIT, True)] * (2 * lay.nbytes))
    if lay.rt:
        exact(" ")
        out.append(None)  # R, r, T or t
    assert len(out) == lay.length
    return out


@dataclass(frozen=True)
class _WordTest:
    j: int
    a1: np.uint64
    b1: np.uint64
    hexy: bool
    or2: np.uint64
    a2: np.uint64
    b2: np.uint64
    req: np.uint64


@functools.cache
def _word_tests(lay: Layout) -> list[_WordTest]:
    """Constants of the per-word lane tests.  For a byte b < 0x80 in a lane,
    (b + 0x80 - lo) has its high bit set iff b >= lo, (b + 0x7F - hi) iff b > hi; since hi >=
    lo the exclusive or of the two has it iff lo <= b <= hi.  No lane carries into the next
    (the caller never passes a line holding a byte >= 0x80).  Hex lanes OR a second test,
    of (b | 0x20) against a-f.  Unchecked lanes add 0 and are masked out."""
    cls = _classes(lay)
    tests = []
    for j in range((lay.length + 7) // 8):
        a1 = b1 = or2 = a2 = b2 = req = 0
        hexy = False
        for k in range(8):
            o = 8 * j + k
            if o >= lay.length or cls[o] is None:
                continue
            lo, hi, hx = cls[o]  # type: ignore[misc]
            a1 |= (0x80 - lo) << (8 * k)
            b1 |= (0x7F - hi) << (8 * k)
            req |= 0x80 << (8 * k)
            if hx:
                hexy = True
                or2 |= 0x20 << (8 * k)
                a2 |= (0x80 - 0x61) << (8 * k)
                b2 |= (0x7F - 0x66) << (8 * k)
        tests.append(
            _WordTest(j, _U(a1), _U(b1), hexy, _U(or2), _U(a2), _U(b2), _U(req))
        )
    return tests


def _word(m: np.ndarray, off: int) -> np.ndarray:
    """The 8 bytes at byte offset ``off`` of every row of the word matrix ``m``."""
    j, k = divmod(off, 8)
    if k == 0:
        return m[:, j]
    return (m[:, j] >> _U(8 * k)) | (m[:, j + 1] << _U(64 - 8 * k))


def _check(m: np.ndarray, lay: Layout) -> np.ndarray:
    """Rows of ``m`` that match ``lay`` in every byte."""
    ok = np.ones(m.shape[0], dtype=bool)
    for t in _word_tests(lay):
        w = m[:, t.j]
        r = np.add(w, t.a1)
        r ^= w + t.b1
        if t.hexy:
            y = w | t.or2
            r2 = np.add(y, t.a2)
            r2 ^= y + t.b2
            r |= r2
        r &= t.req
        ok &= r == t.req
    if lay.rt:
        c = ((_word(m, lay.length - 1) & _U(0xFF)) | _U(0x20)).astype(np.uint8)
        ok &= (c == 0x72) | (c == 0x74)
    return ok


def _parse8(x: np.ndarray) -> np.ndarray:
    """Eight ASCII digits (most significant in the lowest lane) -> their value."""
    x = x - _U(0x3030303030303030)
    x = (x * _U(10) + (x >> _U(8))) & _U(0x00FF00FF00FF00FF)
    x = (x * _U(100) + (x >> _U(16))) & _U(0x0000FFFF0000FFFF)
    return (x * _U(10000) + (x >> _U(32))) & _U(0xFFFFFFFF)


def _digits_right(w: np.ndarray, k: int) -> np.ndarray:
    """The value of the first ``k`` (1..8) digit lanes of ``w``."""
    if k < 8:
        w = (w << _U(8 * (8 - k))) | _U(0x3030303030303030 >> (8 * k))
    return _parse8(w)


def _stamps(m: np.ndarray, lay: Layout) -> np.ndarray:
    """Absolute integer microseconds of the rows (strict, layout ``lay``)."""
    n = lay.intlen
    if n <= 8:
        whole = _digits_right(_word(m, 1), n)
    else:
        head = _digits_right(_word(m, 1), n - 8)
        whole = head * _U(100_000_000) + _parse8(_word(m, 1 + n - 8))
    frac = _digits_right(_word(m, lay.close - 6), 6)
    return (whole * _U(1_000_000) + frac).astype(np.int64)


def _nibbles(w: np.ndarray) -> np.ndarray:
    """Hex digit lanes -> their values 0..15 (valid for [0-9A-Fa-f])."""
    return (w & _U(0x0F0F0F0F0F0F0F0F)) + ((w >> _U(6)) & _U(_ONES)) * _U(9)


def _pack4(w: np.ndarray) -> np.ndarray:
    """Eight hex digits (first in the lowest lane) -> their four bytes, little endian."""
    v = _nibbles(w)
    lo = _U(0x000F000F000F000F)
    t = ((v & lo) << _U(4)) | ((v >> _U(8)) & lo)
    return (
        (t & _U(0xFF))
        | ((t >> _U(8)) & _U(0xFF00))
        | ((t >> _U(16)) & _U(0xFF0000))
        | ((t >> _U(24)) & _U(0xFF000000))
    )


def _data(m: np.ndarray, lay: Layout) -> np.ndarray:
    """The data bytes of the rows as little-endian 64-bit words."""
    nb = lay.nbytes
    if nb == 0:
        return np.zeros(m.shape[0], dtype=np.uint64)
    w = _pack4(_word(m, lay.hsh + 1))
    if nb > 4:
        w |= _pack4(_word(m, lay.hsh + 9)) << _U(32)
    if nb < 8:
        w &= _U((1 << (8 * nb)) - 1)
    return w


def _ids(m: np.ndarray, lay: Layout) -> np.ndarray:
    v = _nibbles(_word(m, lay.hsh - 3))
    return (
        ((v & _U(0xF)) << _U(8)) | ((v >> _U(4)) & _U(0xF0)) | ((v >> _U(16)) & _U(0xF))
    ).astype(np.int64)


def _rows(buf: np.ndarray, starts: np.ndarray, width: int) -> np.ndarray:
    """(len(starts), width / 8) 64-bit words: ``width`` bytes from each start (each start
    at most ``buf.size - width``)."""
    view = np.lib.stride_tricks.as_strided(
        buf, shape=(buf.size - width + 1, width), strides=(1, 1), writeable=False
    )
    return view[starts].view("<u8")


def _line_bounds(text: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """(line count, starts, ends, non-ASCII byte positions) of the text; lines end at LF, CRLF
    or a lone CR (python-can opens text with universal newlines); an end excludes the line
    end."""
    size = text.size
    # One pass: as signed bytes, every control character and every byte >= 0x80 is < 0x20.
    # In chunks into one reused mask: a mask of the whole text would be a fresh allocation
    # as large as the file (page faults cost more than the comparison).
    signed = text.view(np.int8)
    mask = np.empty(min(size, CHUNK), dtype=bool)
    found = []
    for a in range(0, size, CHUNK):
        part = signed[a : a + CHUNK]
        m = mask[: part.size]
        np.less(part, 0x20, out=m)
        found.append(np.flatnonzero(m) + a)
    odd = np.concatenate(found) if found else np.zeros(0, dtype=np.int64)
    vals = text[odd]
    is_nl = vals == 10
    if is_nl.all():
        nl = odd
        cr = high = np.zeros(0, dtype=np.int64)
    else:
        nl = odd[is_nl]
        rest = odd[~is_nl]
        rvals = vals[~is_nl]
        cr = rest[rvals == 13]
        high = rest[rvals >= 0x80]
    ends_cr = np.zeros(0, dtype=np.int64)
    if cr.size:
        crlf = text[np.minimum(cr + 1, size - 1)] == 10
        crlf &= cr + 1 < size
        lone = cr[~crlf]
        ends_cr = cr[crlf]
        term = np.union1d(nl, lone) if lone.size else nl
    else:
        term = nl
    starts = np.empty(term.size + 1, dtype=np.int64)
    starts[0] = 0
    np.add(term, 1, out=starts[1:])
    ends = np.empty(term.size + 1, dtype=np.int64)
    ends[:-1] = term
    ends[-1] = size
    if starts[-1] >= size:  # the text ends with a line end (or is empty)
        starts, ends = starts[:-1], ends[:-1]
    if ends_cr.size:  # CRLF: the line's text ends at the CR
        i = np.searchsorted(ends, ends_cr + 1)
        ends[i] = ends_cr
    return int(starts.size), starts, ends, high


def scan(text: np.ndarray, wanted: np.ndarray) -> Scan:
    """:func:`locomata.readers.candump.scan_c` in numpy alone: the same ``Scan``, with
    ``fid``, ``nbytes``, ``t_us`` and ``word`` filled at the wanted lines and the times of
    the first and the last strict line (all the reader uses)."""
    lines, s, e, high = _line_bounds(text)
    lineno = None
    length = e - s
    keep = length > 0  # python-can skips empty lines
    if not keep.all():
        lineno = np.flatnonzero(keep) + 1
        s, e, length = s[keep], e[keep], length[keep]
    n = s.size
    ok = np.zeros(n, dtype=bool)
    want = np.zeros(n, dtype=bool)
    fid = np.zeros(
        n, dtype=np.int32
    )  # 29-bit ids (python-can's, of the other lines) fit
    nbytes = np.zeros(n, dtype=np.int16)
    t_us = np.zeros(n, dtype=np.int64)
    word = np.zeros(n, dtype=np.uint64)
    counts = np.zeros(4096, dtype=np.int64)
    out = Scan(lines, lineno, s, e, ok, want, fid, nbytes, t_us, word, counts)
    if n == 0:
        return out
    key = np.minimum(length, MAX_STRICT + 1, out=length)
    if high.size:  # lines holding a byte >= 0x80 are never strict
        key[np.searchsorted(s, high, side="right") - 1] = MAX_STRICT + 1
    per_len = np.bincount(key, minlength=MAX_STRICT + 2)
    distinct = np.flatnonzero(per_len[: MAX_STRICT + 1])
    if distinct.size == 1 and per_len[distinct[0]] == n:
        _scan_group(text, out, np.arange(n), int(distinct[0]), wanted)
        return out
    for ln in distinct.tolist():
        _scan_group(text, out, np.flatnonzero(key == ln), ln, wanted)
    return out


#: Bytes of text searched for line ends at a time.
CHUNK = 1 << 18

#: Lines checked per block: the block's word rows and temporaries stay in the L2 cache
#: (measured here: 8192 rows twice as fast as one pass over all rows; 2048 slower again).
BLOCK = 8192


def _width(ln: int) -> int:
    """Bytes of the word rows of a line ``ln`` long (whole words, one spare)."""
    return 8 * ((ln + 7) // 8) + 8


def _scan_group(
    buf: np.ndarray, out: Scan, group: np.ndarray, ln: int, wanted: np.ndarray
) -> None:
    """Check and decode the lines ``group`` (indices of ``out``'s arrays), all ``ln`` long."""
    width = _width(ln)
    # The word rows are ``width`` bytes from each line start: the lines that close to the end
    # of the text are read from a padded copy of the text's end (the text can be a map).
    if group.size and out.s[group[-1]] + width > buf.size:
        near = out.s[group] + width > buf.size
        tail = group[near]
        base = int(out.s[tail[0]])
        pad = np.zeros(buf.size - base + width, dtype=np.uint8)
        pad[: buf.size - base] = buf[base:]
        _scan_lines(pad, out, tail, ln, wanted, base)
        group = group[~near]
    _scan_lines(buf, out, group, ln, wanted, 0)


def _scan_lines(
    buf: np.ndarray,
    out: Scan,
    group: np.ndarray,
    ln: int,
    wanted: np.ndarray,
    base: int,
) -> None:
    """:func:`_scan_group` of lines that lie in ``buf``, which begins at byte ``base`` of
    the text and holds a word row from each line's start."""
    s, e = out.s, out.e
    width = _width(ln)
    while group.size:
        lay = None
        i = 0
        while i < group.size:
            r = int(group[i])
            lay = layout_of(bytes(buf[s[r] - base : e[r] - base]))
            if lay is not None:
                break
            i += 1
        if lay is None:
            return
        group = group[i:]
        failed = []
        last = -1
        for a in range(0, group.size, BLOCK):
            g = group[a : a + BLOCK]
            m = _rows(buf, s[g] - base if base else s[g], width)
            good = _check(m, lay)
            every = bool(good.all())
            rows = g if every else g[good]
            if not every:
                failed.append(g[~good])
                if rows.size == 0:
                    continue
                m = m[good]
            out.ok[rows] = True
            f = _ids(m, lay)
            out.counts += np.bincount(f, minlength=4096)
            need = wanted[f]
            sel = np.flatnonzero(need)
            if a == 0 and not need[0]:  # the first strict line's time
                out.t_us[rows[0]] = _stamps(m[:1], lay)[0]
            last = int(rows[-1])
            lastm = m[-1:]
            if sel.size == 0:
                continue
            msel = m[sel]
            rsel = rows[sel]
            out.t_us[rsel] = _stamps(msel, lay)
            out.want[rsel] = True
            out.fid[rsel] = f[sel]
            out.nbytes[rsel] = lay.nbytes
            out.word[rsel] = _data(msel, lay)
        if last >= 0 and not out.want[last]:  # the last strict line's time
            out.t_us[last] = _stamps(lastm, lay)[0]
        group = np.concatenate(failed) if failed else group[:0]
