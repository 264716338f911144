"""Step 7: transitions between consecutive segments (docs/tools.md, "Segments and
transitions").

Transitions join the *gait segments*: segments of at least ``min_cycles`` cycles (default
2).  A shorter segment between two of them is *transient*: the rows of a transition can
happen to form a complete gait cycle of some other matrix (a planned wave -> tetrapod ->
tripod does), which is not a gait walked; it is reported as a segment and listed in its
transition (``through``).  Shorter segments before the first or after the last gait segment
are left out of the transitions.

Between two consecutive segments A and B the log holds: A's last cycle, ending at a leg-1
landing (``last_cycle_end_s``); the rows after it; B's first cycle, starting at a leg-1
landing (``first_cycle_start_s``).  The rows in between still include some of A's rows
(walked on up to the switch) and some of B's (from the entry row to the next leg-1 landing).
The transition proper is what is left when those are taken off:

* *forward*: from ``last_cycle_end_s``, every row that is the next row of A's cycle (A's
  matrix read cyclically from its row 1) with a duration within the tolerance of A's mean
  duration of that row belongs to A; ``started_s`` is the end of the last of them (the
  switch);
* *backward*: from ``first_cycle_start_s`` back, every row that is the previous row of B's
  cycle with a duration within the tolerance of B's belongs to B; ``completed_s`` is the
  start of the first of them (the entry);
* ``rows``: the rows observed from ``started_s`` to ``completed_s``, in order (empty for a
  change at a row boundary, e.g. a change of speed between two cycles).

A duration is *within the tolerance* of a segment's mean duration d of that row when it
differs from d by at most max(tau_change x d, 3 standard deviations of that row's durations
over the segment's cycles).  A row the transition shares with either gait, state and
duration (for example a plan whose first row is the first gait's next row at full length),
cannot be told apart from that gait and is counted as the gait's.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Sequence

import numpy as np

from locomata.reconstruct.model import Cycle, Row, Segment, Transition


def _limits(seg: Segment, rel: float) -> list[tuple[float, float]]:
    """Per row of the segment's matrix: (mean duration, allowed deviation)."""
    d = np.asarray([c.durations for c in seg.cycles], dtype=np.float64)
    std = d.std(axis=0, ddof=1) if d.shape[0] > 1 else np.zeros(d.shape[1])
    rel = rel if math.isfinite(rel) else 0.0
    return [(m, max(rel * m, 3 * float(s), 1e-6)) for m, s in zip(seg.durations, std, strict=True)]


def _fits(row: Row, want: str, lim: tuple[float, float]) -> bool:
    return row.row == want and abs(row.duration_s - lim[0]) <= lim[1]


def transitions(
    segments: Sequence[Segment],
    rows: Sequence[Row],
    cycles: Sequence[Cycle],
    tau_change: float,
    min_cycles: int = 2,
) -> list[Transition]:
    """The transition between every two consecutive gait segments (module docstring)."""
    starts = [r.start_s for r in rows]
    out: list[Transition] = []
    gait = [i for i, seg in enumerate(segments) if len(seg.cycles) >= min_cycles]
    for ia, ib in itertools.pairwise(gait):
        a, b = segments[ia], segments[ib]
        e, s = a.end_s, b.start_s
        i_e = bisect.bisect_left(starts, e)
        i_s = bisect.bisect_left(starts, s)
        la, lb = _limits(a, tau_change), _limits(b, tau_change)
        na, nb = len(a.matrix), len(b.matrix)
        j, r = i_e, 0
        while j < i_s and _fits(rows[j], a.matrix[r % na], la[r % na]):
            j += 1
            r += 1
        k, r = i_s - 1, nb - 1
        while k >= j and _fits(rows[k], b.matrix[r % nb], lb[r % nb]):
            k -= 1
            r -= 1
        started = rows[j].start_s if j < i_s else s
        completed = rows[k + 1].start_s if k + 1 < i_s else s
        between: dict[str, int] = {}
        for c in cycles:
            if c.start_s >= e and c.end_s <= s:
                between[c.status] = between.get(c.status, 0) + 1
        out.append(
            Transition(
                before=a,
                after=b,
                kind="gait" if a.matrix != b.matrix else "speed",
                last_cycle_end_s=e,
                first_cycle_start_s=s,
                started_s=started,
                completed_s=completed,
                rows=tuple(rows[j : k + 1]),
                between=between,
                through=tuple(segments[ia + 1 : ib]),
            )
        )
    return out
