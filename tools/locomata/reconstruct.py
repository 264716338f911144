"""From observed leg states to gait matrices: state functions, cycles, segments, statistics.

The pipeline (docs/tools.md explains it with an example):

1. **State functions** m_i(t) (Definition 1: 0 support, 1 transfer), one :class:`LegTrack` per
   leg, as alternating runs over the interval where the leg was observed, plus the intervals
   where it was *not* reliably observed (lost frames).
2. **Debounce** (contact chatter): a run shorter than ``debounce_s`` inside a track is not a
   state of the leg.  A burst of such runs between two long runs is removed; if the long runs
   have different states the one transition is placed at the burst's first edge (the first
   contact, the first loss of contact), otherwise the burst was a glitch and vanishes.
3. **Near-simultaneous events**: all legs' transitions in time order; a row (the interval
   between two consecutive transitions) shorter than the merge threshold is not a row of the
   gait: its transitions are merged into one instant (leg 1's transition time when it takes
   part, so the cycle reference is unchanged, else their mean).  Every merged row is listed,
   and the resulting matrix is typically singular (Definition 13, Theorem 4).
4. **Cycles**: from one 1-to-0 transition of leg 1 to the next (Definition 8's reference, so
   every cycle's matrix is in canonical form, Definition 4).  A cycle is *complete* when all
   legs were observed throughout it without lost-frame intervals; it is *valid* when it is a
   gait cycle (Definition 3: each leg changes exactly once each way; checked by the theory).
   The stretches before the first and after the last leg-1 landing are partial cycles.
5. **Segments**: consecutive valid cycles with the same matrix G.  A change of gait in the log
   starts a new segment; each segment reports G, the mean duration of each row, tau, and the
   mean and standard deviation over its cycles of beta_i, phi_i and tau.

Exact theory (beta and phi from {G, t}, properties, catalog) comes from :mod:`locomata.theory`;
measured durations enter it as fractions of whole microseconds (the resolution of candump).
"""

from __future__ import annotations

import functools
import itertools
import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, NamedTuple

import numpy as np

from locomata import theory
from locomata.theory.properties import pairings

#: Resolution of every measured time (candump -l writes microseconds).
RESOLUTION_S = 1e-6


# ---------------------------------------------------------------------------------------------
# State functions


class Run(NamedTuple):
    """A stretch of constant leg state ``state`` over [start, end) seconds."""

    start: float
    end: float
    state: int

    @property
    def length(self) -> float:
        return self.end - self.start


@dataclass
class LegTrack:
    """The observed state function of one leg (1-based ``leg``).

    ``runs`` alternate in state and are contiguous; together they cover the interval where the
    leg was observed.  ``uncertain`` lists intervals inside it where frames were lost and the
    gap was longer than the source's refresh period, so a change could have been missed or its
    time is unknown.
    """

    leg: int
    runs: list[Run]
    uncertain: list[tuple[float, float]] = field(default_factory=list)

    @property
    def start(self) -> float:
        return self.runs[0].start

    @property
    def end(self) -> float:
        return self.runs[-1].end

    def transitions(self) -> list[tuple[float, int]]:
        """(time, new state) at every change, in time order."""
        return [(r.start, r.state) for r in self.runs[1:]]


def track_from_samples(
    leg: int,
    times: Any,
    states: Any,
    uncertain: Sequence[tuple[float, float]] = (),
) -> LegTrack | None:
    """A track from sampled states (e.g. one per LEG_FB frame): a change at a sample time
    means the leg changed then.  None when there are no samples."""
    t = np.asarray(times, dtype=np.float64)
    m = np.asarray(states, dtype=np.int64)
    if t.size == 0:
        return None
    change = np.flatnonzero(m[1:] != m[:-1]) + 1
    bounds = np.concatenate(([0], change))
    starts = t[bounds].tolist()
    ends = [*t[change].tolist(), float(t[-1])]
    vals = m[bounds].tolist()  # Python ints
    return LegTrack(leg, list(map(Run, starts, ends, vals)), list(uncertain))


def track_from_events(
    leg: int, events: Sequence[tuple[float, int]], start: float, end: float
) -> LegTrack | None:
    """A track from (time, new state) events observed over [start, end]: before the first
    event the leg was in the opposite state.  None when the leg has no events."""
    if not events:
        return None
    runs: list[Run] = []
    t0 = start
    state = 1 - events[0][1]
    for t, s in events:
        if s == state:
            continue
        runs.append(Run(t0, t, state))
        t0, state = t, s
    runs.append(Run(t0, end, state))
    return LegTrack(leg, runs)


def state_at_time(track: LegTrack, t: float) -> int:
    """The leg's state at time ``t`` (a change at ``t`` counts as already happened)."""
    state = track.runs[0].state
    for r in track.runs:
        if r.start > t:
            break
        state = r.state
    return state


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


# ---------------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class MergedRow:
    """A row shorter than the merge threshold that was merged away."""

    start_s: float
    duration_s: float
    row: str
    #: The transitions it separated: (leg, new state, original time).
    events: tuple[tuple[int, int, float], ...]
    merged_at_s: float


@dataclass(frozen=True)
class Cycle:
    """One leg-1 landing to the next.  ``status``: valid | invalid | uncertain | incomplete."""

    index: int
    start_s: float
    end_s: float
    status: str
    reason: str = ""
    matrix: tuple[str, ...] = ()
    durations: tuple[float, ...] = ()

    @property
    def tau(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class Stat:
    mean: float
    std: float

    def as_json(self) -> dict[str, float]:
        return {"mean": self.mean, "std": self.std}


@dataclass(frozen=True)
class Segment:
    """Consecutive valid cycles with the same canonical matrix."""

    matrix: tuple[str, ...]
    cycles: list[Cycle]
    durations: tuple[float, ...]
    tau: float
    beta: tuple[float, ...]
    phi: tuple[float, ...]
    stats_beta: tuple[Stat, ...]
    stats_phi: tuple[Stat, ...]
    stats_tau: Stat
    properties: dict[str, Any]
    nearest: dict[str, Any] | None

    @property
    def start_s(self) -> float:
        return self.cycles[0].start_s

    @property
    def end_s(self) -> float:
        return self.cycles[-1].end_s


@dataclass
class Options:
    """Thresholds of the reconstruction; every one is stated in the report."""

    #: Runs shorter than this (seconds) are contact chatter.
    debounce_s: float = 0.010
    #: Rows shorter than this are merged: seconds, or a fraction of the median cycle time
    #: when ``merge_is_fraction``.
    merge: float = 0.02
    merge_is_fraction: bool = True
    #: Tolerance on beta and phi when judging a measured realization regular or symmetric.
    tolerance: float = 0.02


@dataclass
class Analysis:
    legs: int
    options: Options
    window: tuple[float, float]
    debounce_removed: dict[int, list[float]]
    merge_threshold_s: float
    median_cycle_s: float | None
    merged_rows: list[MergedRow]
    cancelled: list[tuple[int, float]]
    cycles: list[Cycle]
    partial: list[tuple[float, float]]
    segments: list[Segment]
    uncertain: dict[int, list[tuple[float, float]]]
    #: All valid cycles grouped by matrix (over every segment), most cycles first.
    gaits: list[Segment] = field(default_factory=list)
    #: The state functions after debouncing, by leg (what the diagrams draw).
    tracks: dict[int, LegTrack] = field(default_factory=dict)

    @property
    def primary(self) -> Segment | None:
        """The gait with the most valid cycles over the whole log (the earliest of equals):
        the answer ``analyze`` reports, its statistics taken over all those cycles."""
        return self.gaits[0] if self.gaits else None

    def count(self, status: str) -> int:
        return sum(1 for c in self.cycles if c.status == status)


class NoCycleError(ValueError):
    """The data holds no complete, valid gait cycle (the message says why)."""


# ---------------------------------------------------------------------------------------------
# Helpers


def _us(x: float) -> Fraction:
    """A measured time as an exact fraction of whole microseconds."""
    return Fraction(round(x / RESOLUTION_S), round(1 / RESOLUTION_S))


def _r6(x: float) -> float:
    """Rounded to the measurement resolution (so every log format gives the same numbers)."""
    return round(x, 6)


def _row_string(states: Sequence[int]) -> str:
    return "".join(str(s) for s in states)


def _stat(values: Sequence[float]) -> Stat:
    """Mean and sample standard deviation (ddof 1; 0 for a single value)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return Stat(math.nan, math.nan)
    std = float(v.std(ddof=1)) if v.size > 1 else 0.0
    return Stat(_r6(float(v.mean())), _r6(std))


def _phase_stat(values: Sequence[float], centre: float) -> Stat:
    """Phases are on a circle: unwrap around ``centre`` before mean and deviation."""
    d = np.mod(np.asarray(values, dtype=np.float64) - centre + 0.5, 1.0) - 0.5
    s = _stat(d.tolist())
    return Stat(_r6((centre + s.mean) % 1.0), s.std)


def formula_of(
    matrix: Sequence[str], durations: Sequence[float]
) -> tuple[list[float], list[float]]:
    """beta_1..beta_k and phi_2..phi_k of a measured realization, via the exact theory."""
    u = theory.Realization.make(list(matrix), [_us(t) for t in durations])
    f = u.formula()
    return [float(b) for b in f.beta], [float(p) for p in f.phi]


def measured_regular(beta: Sequence[float], tol: float) -> bool:
    """Definition 10 for measured numbers: all duty factors within ``tol`` of each other."""
    return max(beta) - min(beta) <= tol


def measured_symmetric_pairs(
    beta: Sequence[float], phi: Sequence[float], tol: float
) -> tuple[tuple[int, int], ...] | None:
    """Definitions 11-12 within ``tol``: a pairing of the legs with equal duty factors and
    phase difference 1/2 (any pairing, as the theory tries them)."""
    k = len(beta)
    if k % 2:
        return None
    phases = [0.0, *phi]

    def ok(i: int, j: int) -> bool:
        d = (phases[i - 1] - phases[j - 1]) % 1.0
        return abs(beta[i - 1] - beta[j - 1]) <= tol and abs(d - 0.5) <= tol

    for pairing in pairings(list(range(1, k + 1))):
        if all(ok(i, j) for i, j in pairing):
            return pairing
    return None


@functools.lru_cache(maxsize=64)
def matrix_properties(matrix: tuple[str, ...]) -> dict[str, bool]:
    """Properties of G alone, exactly, from the theory: connected and singular (Definitions
    13-14, Theorem 4), Markov (Definition 15), regularly and symmetrically realizable
    (Theorems 7 and 8).  For realizability a catalog gait with the same matrix whose
    realization is regular (symmetric) is itself the witness; otherwise the theory's exact
    linear programs decide."""
    g = theory.GaitMatrix.from_strings(list(matrix))
    reg: bool | None = None
    sym: bool | None = None
    for e in theory.load_catalog():
        if e.matrix.legs == g.legs and e.matrix.canonical() == g.canonical():
            f = e.formula
            reg = True if theory.is_regular(f) else reg
            sym = True if theory.is_symmetric(f) else sym
    if reg is None:
        reg = theory.regular_realization(g) is not None
    if sym is None:
        sym = theory.symmetric_realization(g) is not None
    return {
        "connected": theory.is_connected(g),
        "singular": theory.is_singular(g),
        "markov": theory.markov(g).markov,
        "regularly_realizable": reg,
        "symmetrically_realizable": sym,
    }


def _properties(
    matrix: Sequence[str], beta: Sequence[float], phi: Sequence[float], tol: float
) -> dict[str, Any]:
    """The matrix's exact properties plus regular/symmetric for the measured realization
    within ``tol``."""
    pairs = measured_symmetric_pairs(beta, phi, tol)
    return {
        **matrix_properties(tuple(matrix)),
        "regular": measured_regular(beta, tol),
        "symmetric": pairs is not None,
        "symmetric_pairs": [list(p) for p in pairs] if pairs else None,
        "tolerance": tol,
    }


def _nearest(
    matrix: Sequence[str], beta: Sequence[float], phi: Sequence[float]
) -> dict[str, Any] | None:
    m = theory.nearest_catalog_gait(list(matrix), beta, phi)
    if m is None:
        return None
    g = theory.GaitMatrix.from_strings(list(matrix)).canonical()
    same = [
        e.name
        for e in theory.load_catalog()
        if e.matrix.legs == g.legs and e.matrix.canonical() == g
    ]
    return {
        "name": m.entry.name,
        "same_matrix_names": same,
        "id": m.entry.id,
        "source": m.entry.source,
        "same_matrix": m.same_matrix,
        "distance": float(m.distance),
        "matrix": m.entry.matrix.strings(),
    }


# ---------------------------------------------------------------------------------------------
# The analysis


def _merge_events(
    events: list[tuple[float, int, int]],
    threshold: float,
    state_at: dict[int, int],
    legs: int,
) -> tuple[list[tuple[float, int, int]], list[MergedRow], list[tuple[int, float]]]:
    """Cluster events closer than ``threshold``; returns the merged events, the merged rows
    and the (leg, time) of events that cancelled (a leg changing twice inside one cluster).
    analyze_tracks calls it only when some row is shorter than the threshold."""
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
                        row=_row_string([state[leg] for leg in range(1, legs + 1)]),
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
    # 1-2. Debounce.
    removed: dict[int, list[float]] = {}
    clean: dict[int, LegTrack] = {}
    for leg in range(1, legs + 1):
        d = debounce(by_leg[leg], options.debounce_s)
        clean[leg] = d.track
        if d.removed:
            removed[leg] = d.removed
    window = (max(t.start for t in clean.values()), min(t.end for t in clean.values()))
    uncertain = {leg: t.uncertain for leg, t in clean.items() if t.uncertain}
    if window[1] <= window[0]:
        raise NoCycleError("the legs were never observed at the same time")

    # 3. All transitions in the common window, in time order (leg order at equal times, a
    # leg's own order kept: the sort is stable), then merged.
    state_at = {leg: state_at_time(t, window[0]) for leg, t in clean.items()}
    lo, hi = window
    per_leg = []
    for leg, tr in clean.items():
        changes = tr.runs[1:]
        x = np.fromiter(  # (start, end, state) of every run after the first
            itertools.chain.from_iterable(changes), np.float64, 3 * len(changes)
        ).reshape(-1, 3)
        x = x[(x[:, 0] > lo) & (x[:, 0] <= hi)]  # a copy: the end column becomes the leg
        x[:, 1] = leg
        per_leg.append(x)  # (time, leg, new state)
    ev = np.concatenate(per_leg)
    ev = ev[np.lexsort((ev[:, 1], ev[:, 0]))]
    landings = ev[(ev[:, 1] == 1) & (ev[:, 2] == 0), 0]
    median: float | None = None
    if landings.size >= 2:
        median = statistics.median(np.diff(landings).tolist())
    if options.merge_is_fraction:
        threshold = options.merge * median if median is not None else 0.0
    else:
        threshold = options.merge
    merged_rows: list[MergedRow] = []
    cancelled: list[tuple[int, float]] = []
    if ev.shape[0] >= 2 and float(np.diff(ev[:, 0]).min()) < threshold:
        events = [(t, int(leg), int(st)) for t, leg, st in ev.tolist()]
        merged, merged_rows, cancelled = _merge_events(events, threshold, state_at, legs)
        ev = np.array(merged, dtype=np.float64).reshape(len(merged), 3)

    # 4. Cycles between consecutive leg-1 landings, with numpy over all the events.
    n_ev = ev.shape[0]
    ev_t = ev[:, 0]
    ev_leg = ev[:, 1].astype(np.int64)
    ev_st = ev[:, 2].astype(np.int64)
    marks = np.flatnonzero((ev_leg == 1) & (ev_st == 0)).tolist()
    # The row after each event as a bitmask (leg i is bit i-1): each leg's state is that of
    # its last event so far, or its state at the window's start.
    mask = np.zeros(n_ev, dtype=np.int64)
    order = np.arange(n_ev)
    for leg in range(1, legs + 1):
        last = np.maximum.accumulate(np.where(ev_leg == leg, order, -1))
        st = np.where(last >= 0, ev_st[np.maximum(last, 0)], state_at[leg])
        mask |= st << (leg - 1)
    # Rows start at the distinct event times; the row from one is the row after the last
    # event at that time.  A mark starts a row (leg 1 sorts first among equal times).
    new = np.ones(n_ev, dtype=bool)
    new[1:] = ev_t[1:] != ev_t[:-1]
    row_of = (np.cumsum(new) - 1).tolist()  # per event, the index of its row
    first = np.flatnonzero(new)
    names = [
        _row_string([(m >> (leg - 1)) & 1 for leg in range(1, legs + 1)]) for m in range(1 << legs)
    ]
    row_name = [names[m] for m in mask[np.append(first[1:], n_ev) - 1].tolist()]
    row_start = ev_t[first].tolist()
    row_len = np.diff(ev_t[first]).tolist()  # exactly the differences of row_start
    cycles: list[Cycle] = []
    partial: list[tuple[float, float]] = []
    if not marks:
        partial.append(window)
    else:
        first_mark, last_mark = float(ev_t[marks[0]]), float(ev_t[marks[-1]])
        if first_mark > window[0]:
            partial.append((window[0], first_mark))
        if last_mark < window[1]:
            partial.append((last_mark, window[1]))
    for ci, (a, b) in enumerate(itertools.pairwise(marks)):
        ra, rb = row_of[a], row_of[b]
        c0, c1 = row_start[ra], row_start[rb]
        bad = (
            [(leg, u) for leg, us in uncertain.items() for u in us if u[0] < c1 and u[1] > c0]
            if uncertain
            else []
        )
        if bad:
            leg, u = bad[0]
            cycles.append(
                Cycle(
                    ci,
                    c0,
                    c1,
                    "uncertain",
                    f"leg {leg} frames lost {u[0]:.6f}-{u[1]:.6f} s "
                    "(longer than the refresh period)",
                )
            )
            continue
        # The rows of the cycle: those starting at the distinct event times in [c0, c1).
        rows = tuple(row_name[ra:rb])
        durations = tuple(row_len[ra:rb])
        why = _invalid(legs, rows)
        if why is not None:
            cycles.append(Cycle(ci, c0, c1, "invalid", why, rows, durations))
            continue
        cycles.append(Cycle(ci, c0, c1, "valid", "", rows, durations))

    # 5. Segments.
    segments: list[Segment] = []
    group: list[Cycle] = []

    done: dict[tuple[int, ...], Segment] = {}

    def segment(cs: list[Cycle]) -> Segment:
        """_segment, once per set of cycles (a segment often is a whole gait)."""
        key = tuple(c.index for c in cs)
        if key not in done:
            done[key] = _segment(cs, options)
        return done[key]

    def close_group() -> None:
        if group:
            segments.append(segment(list(group)))
            group.clear()

    for c in cycles:
        if c.status != "valid":
            close_group()
            continue
        if group and group[-1].matrix != c.matrix:
            close_group()
        group.append(c)
    close_group()
    by_matrix: dict[tuple[str, ...], list[Cycle]] = {}
    for c in cycles:
        if c.status == "valid":
            by_matrix.setdefault(c.matrix, []).append(c)
    gaits = [segment(cs) for cs in by_matrix.values()]
    gaits.sort(key=lambda g: (-len(g.cycles), g.start_s))
    return Analysis(
        legs=legs,
        options=options,
        window=window,
        debounce_removed=removed,
        merge_threshold_s=threshold,
        median_cycle_s=median,
        merged_rows=merged_rows,
        cancelled=cancelled,
        cycles=cycles,
        partial=partial,
        segments=segments,
        uncertain=uncertain,
        gaits=gaits,
        tracks=clean,
    )


@functools.cache
def _invalid(legs: int, rows: tuple[str, ...]) -> str | None:
    """Why these rows are not one gait cycle (Definition 3, by the theory), or None.
    (Durations are positive by construction: row starts are distinct times.)"""
    try:
        theory.validate(legs, [int(r[::-1], 2) for r in rows])
    except theory.GaitError as exc:
        return str(exc)
    return None


def per_cycle_formulas(matrix: Sequence[str], durations: Any) -> tuple[Any, Any, Any]:
    """beta (cycles x k), phi (cycles x k-1) and tau (cycles) of many realizations of one
    canonical matrix, vectorized.  The theory supplies the structure — which rows are
    support rows of each leg (Definition 7) and each leg's landing row (Definition 8) — and
    numpy evaluates the sums for every cycle at once; tests check it against
    :meth:`locomata.theory.Realization.formula` cycle by cycle."""
    g = theory.GaitMatrix.from_strings(list(matrix))
    d = np.asarray(durations, dtype=np.float64)
    tau = d.sum(axis=1)
    support = np.array(
        [[g.state(r, leg) == 0 for r in range(g.n)] for leg in range(1, g.legs + 1)], dtype=float
    )
    beta = (d @ support.T) / tau[:, None]
    starts = np.concatenate((np.zeros((d.shape[0], 1)), np.cumsum(d, axis=1)[:, :-1]), axis=1)
    land = [g.landing_row(leg) for leg in range(1, g.legs + 1)]
    ref = starts[:, land[0]]
    phi = (
        np.stack([np.mod(starts[:, land[i]] - ref, tau) / tau for i in range(1, g.legs)], axis=1)
        if g.legs > 1
        else np.zeros((d.shape[0], 0))
    )
    return beta, phi, tau


def _segment(cycles: list[Cycle], options: Options) -> Segment:
    matrix = cycles[0].matrix
    n = len(matrix)
    # The mean of each row's durations (math.fsum / n, exactly as statistics.fmean).
    columns = list(zip(*(c.durations for c in cycles), strict=True))
    durations = tuple(_r6(math.fsum(col) / len(col)) for col in columns)
    assert len(durations) == n
    beta, phi = formula_of(matrix, durations)
    cb, cp, _ = per_cycle_formulas(matrix, [c.durations for c in cycles])
    k = len(beta)
    stats_beta = tuple(_stat(cb[:, i].tolist()) for i in range(k))
    stats_phi = tuple(_phase_stat(cp[:, i].tolist(), phi[i]) for i in range(k - 1))
    stats_tau = _stat([c.tau for c in cycles])
    props = _properties(matrix, beta, phi, options.tolerance)
    nearest = _nearest(matrix, beta, phi)
    return Segment(
        matrix=matrix,
        cycles=cycles,
        durations=durations,
        tau=_r6(sum(durations)),
        beta=tuple(_r6(b) for b in beta),
        phi=tuple(_r6(p) for p in phi),
        stats_beta=stats_beta,
        stats_phi=stats_phi,
        stats_tau=stats_tau,
        properties=props,
        nearest=nearest,
    )


# ---------------------------------------------------------------------------------------------
# State functions from decoded CAN frames


@dataclass
class Loss:
    """Lost frames of one sender, found from its sequence counter (uint8, +1 per frame)."""

    frames: int = 0
    missing: int = 0
    gaps: int = 0
    repeated: int = 0
    uncertain: list[tuple[float, float]] = field(default_factory=list)


def seq_losses(t_s: Any, seq: Any, refresh_s: float) -> Loss:
    """Count frames lost between consecutive frames (seq jumps by more than 1, mod 256).

    A gap with lost frames that lasted longer than the sender's refresh period makes that
    interval uncertain: a change of state could have been sent and lost.
    """
    t = np.asarray(t_s, dtype=np.float64)
    q = np.asarray(seq, dtype=np.int64)
    loss = Loss(frames=int(t.size))
    if t.size < 2:
        return loss
    d = (q[1:] - q[:-1]) % 256
    lost = np.where(d == 0, 0, d - 1)
    loss.missing = int(lost.sum())
    loss.gaps = int((lost > 0).sum())
    loss.repeated = int((d == 0).sum())
    dt = t[1:] - t[:-1]
    for i in np.flatnonzero((lost > 0) & (dt > refresh_s)).tolist():
        loss.uncertain.append((float(t[i]), float(t[i + 1])))
    return loss


def hbit_states(h1: Any, h2: Any, h3: Any) -> tuple[list[int | None], int]:
    """Leg state from the hip feedback bits alone (``--source hbits``).

    The bits are thresholds passed in order as the hip rotates rearward (h1, then h2, then
    h3 at the normal rearward limit), so h1 + h2 + h3 is the hip's position level 0..3: it
    rises through the support phase and falls on the return stroke.  Transfer (1) is taken
    from the frame where the level first falls (the return stroke begins) to the frame where
    it rises again (the hip rotates rearward: support), counted only when the level reached 0
    in between (the hip came forward past h1, where the foot is placed); a fall that rises
    again before reaching 0 is chatter at a threshold, not a transfer.  The state is unknown
    (None) until the first rise.  Returns the states and the number of frames whose bits are
    not a threshold pattern (h3 without h2, or h2 without h1).
    """
    b1 = np.asarray(h1, dtype=np.int64)
    b2 = np.asarray(h2, dtype=np.int64)
    b3 = np.asarray(h3, dtype=np.int64)
    n = b1.size
    odd = int((((b3 == 1) & (b2 == 0)) | ((b2 == 1) & (b1 == 0))).sum())
    level = b1 + b2 + b3
    marks: list[tuple[int, int]] = []  # (frame, new state)
    fall: int | None = None  # frame of the first fall of the current return stroke
    reached0 = False
    for i in (np.flatnonzero(level[1:] != level[:-1]) + 1).tolist():
        prev, cur = int(level[i - 1]), int(level[i])
        if cur < prev:
            if fall is None:
                fall = i
            reached0 = reached0 or cur == 0
        else:  # a rise: rearward rotation, the leg is in support
            if fall is not None and reached0:
                marks.append((fall, 1))
            marks.append((i, 0))
            fall, reached0 = None, False
    out: list[int | None] = [None] * n
    state: int | None = None
    j = 0
    for idx, st in marks:
        if state is not None:
            out[j:idx] = [state] * (idx - j)
        state, j = st, idx
    if state is not None:
        out[j:] = [state] * (n - j)
    return out, odd
