"""Steps 4-5: cycles and segments.

Cycles run from one 1-to-0 transition of leg 1 to the next (Definition 8's reference, so every
cycle's matrix is in canonical form, Definition 4).  A cycle is *complete* when all legs were
observed throughout it without lost-frame intervals; it is *valid* when it is a gait cycle
(Definition 3: each leg changes exactly once each way; checked by the theory).  The stretches
before the first and after the last leg-1 landing are partial cycles.

Segments are consecutive valid cycles with the same matrix G (a change of gait in the log
starts a new one); gaits are all valid cycles grouped by matrix, most cycles first.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable

import numpy as np

from locomata import theory
from locomata.reconstruct.merge import row_string
from locomata.reconstruct.model import Cycle, Segment


def cycles(
    ev: np.ndarray,
    state_at: dict[int, int],
    legs: int,
    window: tuple[float, float],
    uncertain: dict[int, list[tuple[float, float]]],
) -> tuple[list[Cycle], list[tuple[float, float]]]:
    """The cycles between consecutive leg-1 landings of the (time, leg, new state) events
    ``ev`` (numpy over all the events), and the partial stretches before and after them."""
    n_ev = ev.shape[0]
    if n_ev == 0:  # no leg changed state while all were observed: no cycle, all partial
        return [], [window]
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
    return out, partial


@functools.cache
def _invalid(legs: int, rows: tuple[str, ...]) -> str | None:
    """Why these rows are not one gait cycle (Definition 3, by the theory), or None.
    (Durations are positive by construction: row starts are distinct times.)"""
    try:
        theory.validate(legs, [int(r[::-1], 2) for r in rows])
    except theory.GaitError as exc:
        return str(exc)
    return None


def segments(
    all_cycles: list[Cycle], summarize: Callable[[list[Cycle]], Segment]
) -> tuple[list[Segment], list[Segment]]:
    """The segments (runs of consecutive valid cycles with one matrix) and the gaits (all
    valid cycles by matrix, most cycles first, the earliest of equals), each summarized once
    per set of cycles by ``summarize`` (a segment often is a whole gait)."""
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
            segs.append(segment(list(group)))
            group.clear()

    for c in all_cycles:
        if c.status != "valid":
            close_group()
            continue
        if group and group[-1].matrix != c.matrix:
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
