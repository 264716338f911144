"""Step 2: contact chatter.  A run shorter than ``debounce_s`` inside a track is not a state
of the leg.  A burst of such runs between two long runs is removed; if the long runs have
different states the one transition is placed at the burst's first edge (the first contact,
the first loss of contact), otherwise the burst was a glitch and vanishes."""

from __future__ import annotations

from dataclasses import dataclass

from locomata.tracks import LegTrack, Run


@dataclass(frozen=True)
class DebounceResult:
    track: LegTrack
    #: Start times of the runs removed as chatter.
    removed: list[float]


def debounce(track: LegTrack, threshold_s: float) -> DebounceResult:
    """Remove runs shorter than ``threshold_s`` (see the module docstring); a short first
    run joins the next one."""
    runs = list(track.runs)
    removed: list[float] = []
    # A first run shorter than the threshold is no state either: the leg is taken to be in
    # the next run's state from the start of the observation (e.g. a simulator's feet
    # touching down in its first milliseconds).  (The last run ends at the last sample or
    # event, so it is short by construction and is kept.)
    if threshold_s > 0 and len(runs) >= 2 and runs[0].length < threshold_s:
        removed.append(runs[0].start)
        runs = [Run(runs[0].start, runs[1].end, runs[1].state), *runs[2:]]
    if threshold_s <= 0 or len(runs) < 3:
        return DebounceResult(LegTrack(track.leg, runs, list(track.uncertain)), removed)
    if min(r.end - r.start for r in runs[1:-1]) >= threshold_s:
        return DebounceResult(LegTrack(track.leg, runs, list(track.uncertain)), removed)
    out: list[Run] = [runs[0]]
    i = 1
    n = len(runs)
    while i < n:
        r = runs[i]
        if i == n - 1 or r.length >= threshold_s:
            prev = out[-1]
            if prev.state == r.state:
                out[-1] = Run(prev.start, r.end, r.state)
            elif prev.end != r.start:
                # A burst was removed before r: the transition is at the burst's first edge.
                out.append(Run(prev.end, r.end, r.state))
            else:
                out.append(r)
            i += 1
            continue
        # r is a short interior run: it and any short runs right after it form a burst.
        j = i
        while j < n - 1 and runs[j].length < threshold_s:
            removed.append(runs[j].start)
            j += 1
        i = j
    return DebounceResult(LegTrack(track.leg, out, list(track.uncertain)), removed)
