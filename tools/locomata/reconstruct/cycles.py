"""Steps 4-5: cycles and segments.

Cycles run from one 1-to-0 transition of leg 1 to the next (Definition 8's reference, so every
cycle's matrix is in canonical form, Definition 4).  A cycle is *complete* when all legs were
observed throughout it without lost-frame intervals; it is *valid* when it is a gait cycle
(Definition 3: each leg changes exactly once each way; checked by the theory).  The stretches
before the first and after the last leg-1 landing are partial cycles.

Segments are consecutive valid cycles with the same matrix G (a change of gait in the log
starts a new one) and no step in the cycle time (a change of speed starts a new one,
:func:`tau_steps`); gaits are all valid cycles grouped by matrix, most cycles first.
"""

from __future__ import annotations

import functools
import itertools
import math
import statistics
from collections.abc import Callable

import numpy as np

from locomata import theory
from locomata.reconstruct.merge import row_string
from locomata.reconstruct.model import Cycle, Row, Segment

#: Cycles on each side of a boundary whose median cycle times :func:`tau_steps` compares.
TAU_WINDOW = 3


def cycles(
    ev: np.ndarray,
    state_at: dict[int, int],
    legs: int,
    window: tuple[float, float],
    uncertain: dict[int, list[tuple[float, float]]],
) -> tuple[list[Cycle], list[tuple[float, float]], list[Row]]:
    """The cycles between consecutive leg-1 landings of the (time, leg, new state) events
    ``ev`` (numpy over all the events), the partial stretches before and after them, and
    every complete row observed (start, duration, row: from one event time to the next)."""
    n_ev = ev.shape[0]
    if n_ev == 0:  # no leg changed state while all were observed: no cycle, all partial
        return [], [window], []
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
        row_string([(m >> (leg - 1)) & 1 for leg in range(1, legs + 1)]) for m in range(1 << legs)
    ]
    row_name = [names[m] for m in mask[np.append(first[1:], n_ev) - 1].tolist()]
    row_start = ev_t[first].tolist()
    row_len = np.diff(ev_t[first]).tolist()  # exactly the differences of row_start
    all_rows = [Row(t0, d, r) for t0, d, r in zip(row_start, row_len, row_name, strict=False)]
    out: list[Cycle] = []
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
            out.append(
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
            out.append(Cycle(ci, c0, c1, "invalid", why, rows, durations))
            continue
        out.append(Cycle(ci, c0, c1, "valid", "", rows, durations))
    return out, partial, all_rows


@functools.cache
def _invalid(legs: int, rows: tuple[str, ...]) -> str | None:
    """Why these rows are not one gait cycle (Definition 3, by the theory), or None.
    (Durations are positive by construction: row starts are distinct times.)"""
    try:
        theory.validate(legs, [int(r[::-1], 2) for r in rows])
    except theory.GaitError as exc:
        return str(exc)
    return None


def tau_steps(taus: list[float], tol: float, window: int = TAU_WINDOW) -> list[tuple[int, int]]:
    """Where the cycle time steps in a run of cycles of one matrix: (first, last) pairs of
    0-based cycle indices, the cycles strictly between them (none, or the few cycles a
    change spans) belong to neither side.

    A *step* between cycles i and i+1: the cycle time changes by more than ``tol`` (relative)
    from cycle i to cycle i+1, and the median of up to ``window`` cycles after the boundary
    differs by more than ``tol`` from the median of up to ``window`` cycles before it
    (relative to the earlier), with at least two cycles on either side (a first or last
    cycle that differs, e.g. a start-up cycle, is not a segment).  The second condition
    ignores a single odd cycle (one long cycle does not move a median of three); the first
    ignores a gradual drift (no single cycle-to-cycle change exceeds ``tol``, however far
    the drift goes).  Consecutive step
    boundaries (a change that takes more than one cycle: the cycle between runs at an
    intermediate time) form one step; its inner cycles go to neither side.  ``tol`` <= 0
    or infinite: no steps."""
    n = len(taus)
    if n < 2 or not (0 < tol < math.inf):
        return []

    def med(xs: list[float]) -> float:
        return float(statistics.median(xs))

    cand = []
    for i in range(1, n - 2):  # at least two cycles on either side
        a, b = taus[i], taus[i + 1]
        if abs(b - a) <= tol * a:
            continue
        before = med(taus[max(0, i + 1 - window) : i + 1])
        after = med(taus[i + 1 : i + 1 + window])
        if abs(after - before) > tol * before:
            cand.append(i)
    steps: list[tuple[int, int]] = []
    for i in cand:
        if steps and steps[-1][1] == i and i - steps[-1][0] < window:
            steps[-1] = (steps[-1][0], i + 1)
        else:
            steps.append((i, i + 1))
    return steps


def segments(
    all_cycles: list[Cycle],
    summarize: Callable[[list[Cycle]], Segment],
    tau_change: float = math.inf,
) -> tuple[list[Segment], list[Segment]]:
    """The segments (runs of consecutive valid cycles with one matrix, split where the cycle
    time steps by more than ``tau_change``: :func:`tau_steps`) and the gaits (all valid
    cycles by matrix, most cycles first, the earliest of equals), each summarized once per
    set of cycles by ``summarize`` (a segment often is a whole gait)."""
    done: dict[tuple[int, ...], Segment] = {}

    def segment(cs: list[Cycle]) -> Segment:
        key = tuple(c.index for c in cs)
        if key not in done:
            done[key] = summarize(cs)
        return done[key]

    segs: list[Segment] = []
    group: list[Cycle] = []

    def close_group() -> None:
        if group:
            start = 0
            for last, first in tau_steps([c.tau for c in group], tau_change):
                segs.append(segment(group[start : last + 1]))
                start = first
            segs.append(segment(group[start:]))
            group.clear()

    for c in all_cycles:
        if c.status != "valid":
            close_group()
            continue
        if group and (group[-1].matrix != c.matrix or group[-1].index + 1 != c.index):
            close_group()
        group.append(c)
    close_group()
    by_matrix: dict[tuple[str, ...], list[Cycle]] = {}
    for c in all_cycles:
        if c.status == "valid":
            by_matrix.setdefault(c.matrix, []).append(c)
    gaits = [segment(cs) for cs in by_matrix.values()]
    gaits.sort(key=lambda g: (-len(g.cycles), g.start_s))
    return segs, gaits
