"""What every log reader shares: the result types, the error, and the checks they all make.

A reader is a function ``read(path, frame_ids, *, skip_bad=False, signals=None) -> LogData``
(:func:`locomata.readers.pycan.read`, :func:`locomata.readers.candump.read`); both give the
same :class:`LogData` for the same file, so the command line only chooses one.

Checks, identical in every reader, on every frame whatever its id: a line or record the
format's parser cannot read, a line that is not UTF-8, a timestamp that is not a finite time
below :data:`MAX_TIME_S`, a classic data frame whose data length disagrees with its dlc
(0..8) are each a :class:`LogError` (file, line or record).  Of the wanted ids: a frame with
the wrong length or a signal outside the DBC's range (reserved bits must be 0) is a LogError
(file, line, frame id, signal).

Frames of kinds the DBC does not describe -- error, remote, CAN FD, extended-id frames, and
classic frames with a dlc above 8 -- are never decoded and never fatal: they are counted per
kind (:data:`KINDS`, ``LogData.undecoded``); those with a wanted id are also counted as
``ignored``.  The first problem in file order is the one raised; with ``skip_bad`` those
lines are skipped and listed instead.

Times: every frame's time is python-can's float seconds (for a strict candump line that is
``t_us / 1e6``, the same double); ``Decoded.t_us`` holds whole microseconds after the log's
first frame, ``round((t - t0) * 1e6)``, in every reader.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from locomata import dbc

#: Every suffix analyze reads (python-can's formats; ``.gz`` of any of them too).
SUFFIXES = (".log", ".asc", ".blf", ".csv", ".trc")

#: Kinds of frames no reader decodes, in the order a frame is classified (a frame counts
#: once, under its first kind): error frames, CAN FD frames, remote frames, extended-id
#: frames, classic frames with a dlc of 9..15 (8 data bytes; some tools write the raw code).
KINDS = ("error", "fd", "remote", "extended", "dlc_over_8")

#: Words for the kinds in the text report.
KIND_NAMES = {
    "error": "error",
    "fd": "CAN FD",
    "remote": "remote",
    "extended": "extended-id",
    "dlc_over_8": "dlc > 8",
}


def undecoded_text(counts: dict[str, int]) -> str:
    """Frames not decoded, by kind, in words: "4 error, 2 CAN FD, 2 of ids not in
    locomata.dbc" (``counts``: :data:`KINDS` and "unknown_id", standard-id data frames of
    ids not in the locomata frame set); "" when there are none."""
    parts = [f"{counts[k]} {name}" for k, name in KIND_NAMES.items() if counts.get(k)]
    if counts.get("unknown_id"):
        parts.append(f"{counts['unknown_id']} of ids not in locomata.dbc")
    return ", ".join(parts)


class LogError(ValueError):
    """A malformed log: the message names the file and the line or record and the cause."""

    def __init__(self, path: str, line: int | None, message: str, *, unit: str = "line") -> None:
        where = f"{path}, {unit} {line}" if line is not None else path
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line
        self.unit = unit
        self.reason = message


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

    @classmethod
    def empty(cls, names: Sequence[str]) -> Decoded:
        return cls(
            np.zeros(0, np.uint32),
            np.zeros(0, np.int64),
            np.zeros(0, np.int64),
            {nm: np.zeros(0, np.int64) for nm in names},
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
    #: Frames of the wanted ids that were not classic standard-id data frames.
    ignored: int = 0
    skipped: list[tuple[int | None, str]] = field(default_factory=list)
    #: Standard-id classic data frames per id (every id in the log, decoded or not).
    id_counts: dict[int, int] = field(default_factory=dict)
    #: Frames of each of :data:`KINDS` (any id), never decoded.
    undecoded: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    #: What ``line`` numbers count: "line" (text formats) or "record" (binary formats).
    unit: str = "line"
    #: The ``ignored`` frames (of the wanted ids, not decoded) per kind of :data:`KINDS`.
    ignored_kinds: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))


#: can-utils' candump -l form of a classic frame with a raw dlc of 9..15 (``candump -8``):
#: eight data bytes, then ``_`` and the dlc code in hex, which python-can does not read.
_LEN8_DLC = re.compile(r"([^#]*#(?:[0-9A-Fa-f]{2}){8})_([9A-Fa-f])((?:\s.*)?)", re.S)


def strip_len8_dlc(line: str) -> str | None:
    """The candump line without its ``_X`` raw-dlc suffix (X 9..F), None for any other line:
    the frame is a classic 8-byte frame with a dlc above 8, counted as ``dlc_over_8``."""
    m = _LEN8_DLC.fullmatch(line)
    return None if m is None else m.group(1) + m.group(3)


def suffix_of(path: str) -> str:
    """The format suffix of a log, lower case; ``x.asc.gz`` is ``.asc``."""
    p = Path(path)
    suffixes = [s.lower() for s in p.suffixes]
    if suffixes and suffixes[-1] == ".gz" and len(suffixes) >= 2:
        return suffixes[-2]
    return p.suffix.lower()


def kind_of(msg: Any) -> str | None:
    """The first of :data:`KINDS` a python-can message is, None for a classic standard-id
    data frame of at most 8 bytes (the only frames the DBC describes)."""
    if msg.is_error_frame:
        return "error"
    if msg.is_fd:
        return "fd"
    if msg.is_remote_frame:
        return "remote"
    if msg.is_extended_id:
        return "extended"
    if msg.dlc > 8:
        return "dlc_over_8"
    return None


def message_signals(frame_ids: Sequence[int]) -> list[str]:
    """The union of the wanted messages' signal names, in DBC order."""
    db = dbc.database()
    names: list[str] = []
    for fid in sorted(set(frame_ids)):
        for sg in db.get_message_by_frame_id(fid).signals:
            if sg.name not in names:
                names.append(sg.name)
    return names


def kept_signals(frame_ids: Sequence[int], signals: Sequence[str] | None) -> list[str]:
    """The signals a reader keeps: ``signals`` (checked to exist) or all of the messages'."""
    names = message_signals(frame_ids)
    if signals is None:
        return names
    unknown = sorted(set(signals) - set(names))
    if unknown:
        raise ValueError(f"no signal(s) {', '.join(unknown)} in messages {list(frame_ids)}")
    return [n for n in names if n in signals]


def frame_problem(fid: int, data: bytes) -> tuple[dict[str, int] | None, str | None]:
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


#: Timestamps beyond this many seconds (either sign) are not times: python-can reads
#: "(1e300)", "(inf)" or "(nan)" as a float; this project rejects the line.
MAX_TIME_S = 1e12


def bad_time(t: float, unit: str = "line") -> str | None:
    """Why a frame's timestamp is not usable (None when it is); ``unit``: "line" or
    "record", what holds the frame."""
    if math.isfinite(t) and abs(t) < MAX_TIME_S:
        return None
    return f"malformed {unit}: timestamp {t!r} s is not a time (at most {MAX_TIME_S:g} s)"


#: Why a line that is not UTF-8 is malformed (both readers say the same).
NOT_UTF8 = "not UTF-8 text"


#: The most data bytes any CAN frame carries (CAN FD); a longer data field is malformed.
MAX_DATA_BYTES = 64

#: The longest line (bytes, line end excluded) a text reader accepts: far above any real
#: log line (a CAN FD candump line is under 200 bytes), so that a corrupt file with no line
#: ends is refused naming its line instead of being read into memory whole.
MAX_LINE_BYTES = 1 << 20


def too_much_data(n: int) -> str:
    """Why a frame with a data field of ``n`` bytes (more than :data:`MAX_DATA_BYTES`) is
    malformed."""
    return f"data field of {n} bytes (a CAN frame carries at most {MAX_DATA_BYTES})"


def too_long(n: int | None = None) -> str:
    """Why a line of ``n`` bytes (None: more than :data:`MAX_LINE_BYTES`, not counted) is
    malformed."""
    size = f"more than {MAX_LINE_BYTES}" if n is None else str(n)
    return f"line of {size} bytes is too long (at most {MAX_LINE_BYTES})"


def check_file(path: str) -> None:
    """LogError unless ``path`` is a regular file (a directory, a FIFO, a device or a socket
    is refused by name; a missing file is FileNotFoundError)."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except OSError as exc:
        raise LogError(path, None, f"cannot open: {exc.strerror}") from None
    if stat.S_ISREG(mode):
        return
    if stat.S_ISDIR(mode):
        raise LogError(path, None, "is a directory, not a log file")
    what = (
        "a FIFO (named pipe)"
        if stat.S_ISFIFO(mode)
        else "a socket"
        if stat.S_ISSOCK(mode)
        else "a device"
    )
    raise LogError(
        path, None, f"is {what}, not a regular file: save the stream to a file and analyze that"
    )


def malformed(fid: int, dlc: int, n: int) -> str:
    return f"frame 0x{fid:03X}: malformed data field ({n} bytes for dlc {dlc})"


def relative_us(t_s: np.ndarray, t0_s: float) -> np.ndarray:
    """Whole microseconds after ``t0_s`` of the float-second times ``t_s`` (round half to
    even, as Python's round)."""
    return np.rint((np.asarray(t_s, dtype=np.float64) - t0_s) * 1e6).astype(np.int64)


def in_time_order(log: LogData, *, sort: bool = False) -> LogData:
    """``log`` when its decoded frames are in time order (equal times allowed); otherwise
    LogError naming the first frame whose timestamp goes back (its line or record and the
    frame before it), or with ``sort`` the log with its decoded frames stably sorted by time
    (times still count from the earliest of them when that is before the first frame)."""
    d = log.decoded
    back = np.flatnonzero(d.t_us[1:] < d.t_us[:-1])
    if back.size == 0:
        return log
    i = int(back[0]) + 1
    if not sort:
        t, t_prev = log.t0_s + d.t_us[i] / 1e6, log.t0_s + d.t_us[i - 1] / 1e6
        raise LogError(
            log.path,
            int(d.line[i]),
            f"timestamp goes backwards: frame 0x{int(d.frame_id[i]):03X} at {t:.6f} s is "
            f"{(t_prev - t):.6f} s before the frame at {log.unit} {int(d.line[i - 1])} "
            f"({t_prev:.6f} s); the frames are out of order (--sort reorders them by time)",
            unit=log.unit,
        )
    order = np.argsort(d.t_us, kind="stable")
    t_us = d.t_us[order]
    shift = max(0, -int(t_us[0]))
    out = Decoded(
        d.frame_id[order],
        t_us + shift,
        d.line[order],
        {k: v[order] for k, v in d.signals.items()},
    )
    return replace(
        log,
        decoded=out,
        t0_s=log.t0_s - shift / 1e6,
        span_us=max(log.span_us + shift, int(out.t_us[-1])),
    )
