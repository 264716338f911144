"""Step 3: near-simultaneous events.  All legs' transitions in the legs' common window, in
time order; a row (the interval between two consecutive transitions) shorter than the merge
threshold is not a row of the gait: its transitions are merged into one instant (leg 1's
transition time when it takes part, so the cycle reference is unchanged, else their mean).
Every merged row is listed, and the resulting matrix is typically singular (Definition 13,
Theorem 4)."""

from __future__ import annotations

import itertools
import statistics

import numpy as np

from locomata.reconstruct.model import MergedRow, Options
from locomata.tracks import LegTrack, state_at_time


def row_string(states: list[int]) -> str:
    """A row of a gait matrix: leg 1's state first."""
    return "".join(str(s) for s in states)


def events(
    tracks: dict[int, LegTrack], window: tuple[float, float]
) -> tuple[np.ndarray, dict[int, int]]:
    """(time, leg, new state) of every transition inside ``window`` (after its start, up to
    its end), in time order (leg order at equal times, a leg's own order kept: the sort is
    stable), and each leg's state at the window's start."""
    state_at = {leg: state_at_time(t, window[0]) for leg, t in tracks.items()}
    lo, hi = window
    per_leg = []
    for leg, tr in tracks.items():
        changes = tr.runs[1:]
        x = np.fromiter(  # (start, end, state) of every run after the first
            itertools.chain.from_iterable(changes), np.float64, 3 * len(changes)
        ).reshape(-1, 3)
        x = x[(x[:, 0] > lo) & (x[:, 0] <= hi)]  # a copy: the end column becomes the leg
        x[:, 1] = leg
        per_leg.append(x)  # (time, leg, new state)
    ev = np.concatenate(per_leg)
    return ev[np.lexsort((ev[:, 1], ev[:, 0]))], state_at


def threshold(ev: np.ndarray, options: Options) -> tuple[float, float | None]:
    """The merge threshold in seconds and the median cycle (leg-1 landing to leg-1 landing)
    it is a fraction of when ``options.merge_is_fraction``."""
    landings = ev[(ev[:, 1] == 1) & (ev[:, 2] == 0), 0]
    median: float | None = None
    if landings.size >= 2:
        median = statistics.median(np.diff(landings).tolist())
    if options.merge_is_fraction:
        return (options.merge * median if median is not None else 0.0), median
    return options.merge, median


def merge(
    ev: np.ndarray, threshold_s: float, state_at: dict[int, int], legs: int
) -> tuple[np.ndarray, list[MergedRow], list[tuple[int, float]]]:
    """The events with every row shorter than ``threshold_s`` merged away; the merged rows;
    the (leg, time) of events that cancelled (a leg changing twice inside one cluster)."""
    if ev.shape[0] < 2 or float(np.diff(ev[:, 0]).min()) >= threshold_s:
        return ev, [], []
    evs = [(t, int(leg), int(st)) for t, leg, st in ev.tolist()]
    merged, rows, cancelled = _merge_events(evs, threshold_s, state_at, legs)
    return np.array(merged, dtype=np.float64).reshape(len(merged), 3), rows, cancelled


def _merge_events(
    events: list[tuple[float, int, int]],
    threshold: float,
    state_at: dict[int, int],
    legs: int,
) -> tuple[list[tuple[float, int, int]], list[MergedRow], list[tuple[int, float]]]:
    """Cluster events closer than ``threshold``; returns the merged events, the merged rows
    and the (leg, time) of events that cancelled (a leg changing twice inside one cluster).
    merge calls it only when some row is shorter than the threshold."""
    merged: list[tuple[float, int, int]] = []
    rows: list[MergedRow] = []
    cancelled: list[tuple[int, float]] = []
    n = len(events)
    state = dict(state_at)
    i = 0
    while i < n:
        j = i + 1
        while j < n and events[j][0] - events[j - 1][0] < threshold:
            j += 1
        cluster = events[i:j]
        if len(cluster) == 1:
            merged.append(cluster[0])
            state[cluster[0][1]] = cluster[0][2]
            i = j
            continue
        leg1 = [e for e in cluster if e[1] == 1]
        at = leg1[0][0] if leg1 else statistics.fmean(e[0] for e in cluster)
        # The short rows inside the cluster, with the state vector during each.
        for a, b in itertools.pairwise(cluster):
            state[a[1]] = a[2]
            if b[0] > a[0]:
                rows.append(
                    MergedRow(
                        start_s=a[0],
                        duration_s=b[0] - a[0],
                        row=row_string([state[leg] for leg in range(1, legs + 1)]),
                        events=tuple((e[1], e[2], e[0]) for e in cluster),
                        merged_at_s=at,
                    )
                )
        state[cluster[-1][1]] = cluster[-1][2]
        per_leg: dict[int, list[tuple[float, int, int]]] = {}
        for e in cluster:
            per_leg.setdefault(e[1], []).append(e)
        for leg, evs in sorted(per_leg.items()):
            if len(evs) % 2 == 0:
                cancelled.extend((leg, e[0]) for e in evs)
            else:
                merged.append((at, leg, evs[-1][2]))
        i = j
    merged.sort(key=lambda e: (e[0], e[1]))
    return merged, rows, cancelled
