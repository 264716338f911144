"""The analysis pipeline end to end: a file in, an :class:`Result` out (analyze and diagram).

reader (:mod:`locomata.readers`, or :mod:`locomata.footfall` for a footfall table) ->
per-leg tracks (:mod:`locomata.tracks`) -> reconstruction (:mod:`locomata.reconstruct`);
:mod:`locomata.report` renders the result as JSON or text.

Errors: malformed input raises :class:`locomata.readers.LogError` or
:class:`locomata.footfall.FootfallError` (file, line or record, cause); input that cannot be
analyzed without more information (``--legs``) raises :class:`locomata.tracks.NeedLegsError`;
input that holds no answer raises :class:`AnalyzeError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from locomata import footfall, readers, reconstruct, tracks


class AnalyzeError(Exception):
    """Input that holds no answer (empty, no complete cycle): exit status 1.  ``context``:
    keys for the ``--json`` error object."""

    def __init__(self, message: str, **context: object) -> None:
        super().__init__(message)
        self.context = context


@dataclass
class Result:
    """What was read and what the reconstruction found."""

    observation: tracks.Observation
    analysis: reconstruct.Analysis


def observe(
    path: str,
    *,
    source: str = "contact",
    legs: int | None = None,
    reader: str = "auto",
    skip_bad: bool = False,
    refresh_s: float | None = None,
    sort: bool = False,
) -> tracks.Observation:
    """Read a log or a footfall table into one track per leg.  A ``.csv`` is a footfall
    table unless its first row is python-can's CSV header; any other file is a CAN log.
    A log whose frames of the source go back in time is a LogError, unless ``sort``
    (:func:`locomata.readers.in_time_order`)."""
    p = Path(path)
    readers.check_file(path)
    if p.suffix.lower() == ".csv" and not footfall.is_can_csv(p):
        return tracks.from_footfall(footfall.read_footfall(p, skip_bad=skip_bad), legs)
    ids, keep = tracks.frame_ids(source)
    log = readers.read_log(path, ids, skip_bad=skip_bad, reader=reader, signals=keep)
    log = readers.in_time_order(log, sort=sort)
    try:
        return tracks.from_log(log, source=source, legs=legs, refresh_s=refresh_s)
    except tracks.NoDataError as exc:
        raise AnalyzeError(str(exc), **exc.context) from None


def reconstruct_gait(obs: tracks.Observation, options: reconstruct.Options) -> Result:
    """The reconstruction of the observed tracks (AnalyzeError when it finds no cycle)."""
    try:
        return Result(obs, reconstruct.analyze_tracks(obs.tracks, obs.legs, options))
    except reconstruct.NoCycleError as exc:
        context = {"legs_missing": obs.legs_missing} if obs.legs_missing else {}
        raise AnalyzeError(f"{obs.path}: {exc}", **context) from None


def analyze_file(
    path: str,
    options: reconstruct.Options,
    *,
    source: str = "contact",
    legs: int | None = None,
    reader: str = "auto",
    skip_bad: bool = False,
    refresh_s: float | None = None,
    sort: bool = False,
) -> Result:
    """:func:`observe` (arguments as there), then :func:`reconstruct_gait`."""
    obs = observe(
        path,
        source=source,
        legs=legs,
        reader=reader,
        skip_bad=skip_bad,
        refresh_s=refresh_s,
        sort=sort,
    )
    return reconstruct_gait(obs, options)
