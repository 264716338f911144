"""The options analyze and diagram share, and running the pipeline from them.

Only argparse and the standard library are imported here (the command line registers its
commands without loading numpy, cantools or python-can); :func:`run` imports the pipeline
when a command runs.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from locomata.cli import UsageError
from locomata.sources import SOURCE_HELP, SOURCES

if TYPE_CHECKING:
    from locomata import pipeline, reconstruct

#: ``--reader`` choices (locomata.readers.READERS; a test checks they agree).
READERS = ("auto", "fast", "python-can")


def parse_merge(text: str) -> tuple[float, bool]:
    """``0.02`` (seconds) or ``2%`` (of the median cycle time)."""
    t = text.strip()
    try:
        if t.endswith("%"):
            v = float(t[:-1]) / 100
            frac = True
        else:
            v = float(t)
            frac = False
    except ValueError:
        raise UsageError(f"--merge {text!r}: give seconds (0.02) or a percentage (2%)") from None
    if not math.isfinite(v) or v < 0 or (frac and v >= 0.5):
        raise UsageError(f"--merge {text!r} is out of range (seconds >= 0, or 0% to <50%)")
    return v, frac


def _positive(name: str, v: float | None, allow_zero: bool = True) -> None:
    if v is None:
        return
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise UsageError(
            f"{name} {v!r} must be a {'non-negative' if allow_zero else 'positive'} number"
        )


def add_common(p: argparse.ArgumentParser) -> None:
    """Options shared by analyze and diagram."""
    p.add_argument("file", help="candump -l .log, .asc, .blf, .csv, .trc, or a footfall CSV")
    p.add_argument(
        "--source",
        choices=SOURCES,
        default="contact",
        help="which leg state to reconstruct (default contact): "
        + "; ".join(f"{k}: {v}" for k, v in SOURCE_HELP.items()),
    )
    p.add_argument(
        "--legs",
        type=int,
        help="number of legs k (default: from the LEG_FB ids "
        "present, or the highest leg in a footfall table)",
    )
    p.add_argument(
        "--debounce",
        type=float,
        default=0.010,
        metavar="SECONDS",
        help="runs of a leg state shorter than this are contact chatter and are "
        "removed (default 0.010 s)",
    )
    p.add_argument(
        "--merge",
        default="2%",
        metavar="SECONDS|P%",
        help="rows shorter than this are merged (near-simultaneous events): seconds, "
        "or a percentage of the median cycle time (default 2%%)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.02,
        help="tolerance on beta and phi for calling the measured gait regular or "
        "symmetric (default 0.02)",
    )
    p.add_argument(
        "--tau-change",
        type=float,
        default=0.10,
        metavar="FRACTION",
        help="a step in the cycle time by more than this fraction (cycle to cycle, and "
        "between the medians of the 3 cycles either side) starts a new segment with the "
        "same matrix; a gradual drift does not (default 0.10; inf: never)",
    )
    p.add_argument(
        "--min-cycles",
        type=int,
        default=2,
        metavar="N",
        help="segments of fewer valid cycles between two longer ones are transient: part "
        "of the transition between those (default 2)",
    )
    p.add_argument(
        "--refresh",
        type=float,
        metavar="SECONDS",
        help="refresh period of the source frames; a gap with lost frames longer "
        "than this makes the interval uncertain (default: the DBC's cycle time)",
    )
    p.add_argument(
        "--reader",
        choices=READERS,
        default="auto",
        help="candump .log reader: the fast path (auto; the compiled line scanner, or "
        "python-can when it is not built) or python-can's readers + cantools (same result, "
        "about 70x slower); other formats use python-can",
    )
    p.add_argument(
        "--skip-bad",
        action="store_true",
        help="skip malformed lines/rows and bad frames (counted and listed) instead "
        "of stopping with exit status 2",
    )
    p.add_argument(
        "--sort",
        action="store_true",
        help="sort a log's frames by timestamp (stable) before the analysis; without it a "
        "frame of the source whose timestamp goes back is an error (exit status 2) naming "
        "its line",
    )


def options_from(args: argparse.Namespace) -> reconstruct.Options:
    """The reconstruction's :class:`locomata.reconstruct.Options` from the parsed options
    (UsageError for an out-of-range value)."""
    from locomata import reconstruct

    _positive("--debounce", args.debounce)
    _positive("--tolerance", args.tolerance)
    _positive("--refresh", args.refresh, allow_zero=False)
    tc = args.tau_change
    if math.isnan(tc) or tc <= 0:
        raise UsageError(f"--tau-change {tc!r} must be a positive fraction (or inf: never)")
    if args.min_cycles < 1:
        raise UsageError(f"--min-cycles {args.min_cycles} must be at least 1")
    if args.legs is not None and not 1 <= args.legs <= 8:
        raise UsageError(f"--legs {args.legs} is outside 1..8")
    merge, frac = parse_merge(args.merge)
    return reconstruct.Options(
        debounce_s=args.debounce,
        merge=merge,
        merge_is_fraction=frac,
        tolerance=args.tolerance,
        tau_change=tc,
        min_cycles=args.min_cycles,
    )


def run(args: argparse.Namespace) -> pipeline.Result:
    """The pipeline (:func:`locomata.pipeline.analyze_file`) on ``args``: a
    :class:`locomata.pipeline.Result`.  Malformed input becomes UsageError (exit status 2);
    :class:`locomata.pipeline.AnalyzeError` (no answer, exit status 1) passes through."""
    options = options_from(args)
    from locomata import footfall, pipeline, readers, tracks

    try:
        return pipeline.analyze_file(
            args.file,
            options,
            source=args.source,
            legs=args.legs,
            reader=args.reader,
            skip_bad=args.skip_bad,
            refresh_s=args.refresh,
            sort=args.sort,
        )
    except (
        readers.LogError,
        footfall.FootfallError,
        tracks.NeedLegsError,
        FileNotFoundError,
    ) as exc:
        raise UsageError(str(exc), file=args.file) from None
