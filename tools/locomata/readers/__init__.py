"""CAN log readers, one module per reader with one interface (python-can's ``can/io`` spirit).

=====================================  =====================================================
:mod:`locomata.readers.base`           what they share: :class:`LogData`, :class:`LogError`,
                                       the checks every reader makes, the undecoded kinds
:mod:`locomata.readers.pycan`          every python-can format (``.log .asc .blf .csv .trc``,
                                       ``.gz``), frames decoded with cantools
:mod:`locomata.readers.candump`        candump ``-l`` text through the compiled scanner
                                       :mod:`locomata._candump` (same result, ~70x faster)
:mod:`locomata.readers.dbclayout`      the DBC's bit layout, decoded for arrays of frames
=====================================  =====================================================

Each reader is ``read(path, frame_ids, *, skip_bad=False, signals=None) -> LogData``;
:func:`read_log` only chooses one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from locomata.readers import candump, pycan
from locomata.readers.base import (
    KIND_NAMES,
    KINDS,
    SUFFIXES,
    Decoded,
    LogData,
    LogError,
    check_file,
    in_time_order,
    suffix_of,
    undecoded_text,
)

#: Reader names for ``--reader``: "auto" is the fast reader for candump ``.log`` files when
#: the compiled scanner is built, python-can otherwise.
READERS = ("auto", candump.NAME, pycan.NAME)


def read_log(
    path: str | Path,
    frame_ids: Sequence[int],
    *,
    skip_bad: bool = False,
    reader: str = "auto",
    signals: Sequence[str] | None = None,
) -> LogData:
    """Read a log with the reader ``reader`` (see :data:`READERS`)."""
    name = str(path)
    if reader not in READERS:
        raise ValueError(f"unknown reader {reader!r}")
    check_file(name)
    is_log = suffix_of(name) == ".log" and not name.lower().endswith(".gz")
    if reader == candump.NAME:
        if not is_log:
            raise LogError(name, None, "the fast reader reads candump -l text (.log) only")
        if not candump.AVAILABLE:
            raise LogError(
                name,
                None,
                "the fast reader needs the compiled scanner locomata._candump, which was not "
                "built (LOCOMATA_NO_EXT); use --reader python-can",
            )
    if reader != pycan.NAME and is_log and candump.AVAILABLE:
        return candump.read(name, frame_ids, skip_bad=skip_bad, signals=signals)
    return pycan.read(name, frame_ids, skip_bad=skip_bad, signals=signals)


def write_messages(path: str | Path, messages: Iterable[Any]) -> None:
    """Write ``can.Message`` objects with python-can's writer for the file's suffix
    (``can.Logger``)."""
    import can

    with can.Logger(str(path)) as w:
        for m in messages:
            w.on_message_received(m)


__all__ = [
    "KINDS",
    "KIND_NAMES",
    "READERS",
    "SUFFIXES",
    "Decoded",
    "LogData",
    "LogError",
    "check_file",
    "in_time_order",
    "read_log",
    "suffix_of",
    "undecoded_text",
    "write_messages",
]
