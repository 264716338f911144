"""From observed leg states to gait matrices: debounce, merge, cycles, segments, statistics.

The pipeline (docs/tools.md explains it with an example), one module per step:

1. **State functions** m_i(t), one :class:`~locomata.tracks.LegTrack` per leg
   (:mod:`locomata.tracks`).
2. **Debounce** contact chatter (:mod:`locomata.reconstruct.debounce`).
3. **Near-simultaneous events** merged into one instant (:mod:`locomata.reconstruct.merge`).
4. **Cycles** from one leg-1 landing to the next, and 5. **segments** of consecutive valid
   cycles with one matrix (:mod:`locomata.reconstruct.cycles`).
6. Each segment **measured** against the exact theory and the catalog
   (:mod:`locomata.reconstruct.measure`).
7. The **transitions** between consecutive segments, with the rows observed between them
   (:mod:`locomata.reconstruct.transitions`).

:func:`analyze_tracks` runs them all; the results are the plain data of
:mod:`locomata.reconstruct.model`.
"""

from __future__ import annotations

from collections.abc import Sequence

from locomata.reconstruct import cycles, debounce, measure, merge, transitions
from locomata.reconstruct.model import (
    Analysis,
    Cycle,
    MergedRow,
    NoCycleError,
    Options,
    Row,
    Segment,
    Stat,
    Transition,
)
from locomata.tracks import LegTrack


def analyze_tracks(tracks: Sequence[LegTrack], legs: int, options: Options) -> Analysis:
    """Run the whole pipeline on one track per leg 1..legs.

    Raises NoCycleError when a leg was never observed or never changes state, or when there is
    no complete cycle; the message says which.
    """
    by_leg = {t.leg: t for t in tracks}
    missing = [leg for leg in range(1, legs + 1) if leg not in by_leg]
    if missing:
        raise NoCycleError(
            "no observations of leg"
            + ("s " if len(missing) > 1 else " ")
            + ", ".join(str(x) for x in missing)
        )
    removed: dict[int, list[float]] = {}
    clean: dict[int, LegTrack] = {}
    for leg in range(1, legs + 1):
        d = debounce.debounce(by_leg[leg], options.debounce_s)
        clean[leg] = d.track
        if d.removed:
            removed[leg] = d.removed
    window = (max(t.start for t in clean.values()), min(t.end for t in clean.values()))
    uncertain = {leg: t.uncertain for leg, t in clean.items() if t.uncertain}
    if window[1] <= window[0]:
        raise NoCycleError("the legs were never observed at the same time")
    ev, state_at = merge.events(clean, window)
    threshold, median = merge.threshold(ev, options)
    ev, merged_rows, cancelled = merge.merge(ev, threshold, state_at, legs)
    found, partial, rows = cycles.cycles(ev, state_at, legs, window, uncertain)
    segments, gaits = cycles.segments(
        found, lambda cs: measure.summarize(cs, options), options.tau_change
    )
    changes = transitions.transitions(segments, rows, found, options.tau_change, options.min_cycles)
    return Analysis(
        legs=legs,
        options=options,
        window=window,
        debounce_removed=removed,
        merge_threshold_s=threshold,
        median_cycle_s=median,
        merged_rows=merged_rows,
        cancelled=cancelled,
        cycles=found,
        partial=partial,
        segments=segments,
        uncertain=uncertain,
        gaits=gaits,
        tracks=clean,
        rows=rows,
        transitions=changes,
    )


__all__ = [
    "Analysis",
    "Cycle",
    "MergedRow",
    "NoCycleError",
    "Options",
    "Row",
    "Segment",
    "Stat",
    "Transition",
    "analyze_tracks",
]
