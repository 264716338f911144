"""Per-leg state functions (Definition 1), and how they are built from what a log holds.

* The model: a :class:`LegTrack` is one leg's observed state function m_i(t) (0 support,
  1 transfer) as alternating :class:`Run` s over the interval where the leg was observed,
  plus the intervals where it was *not* reliably observed (lost frames).
* From samples (one state per CAN frame, :func:`track_from_samples`) or from events (a
  footfall table, :func:`track_from_events`).
* From CAN frames (:func:`from_log`): which frames carry the leg state for each ``--source``,
  their lost frames (sequence counters, :func:`seq_losses`) and the hip-bit state
  (:func:`hbit_states`) -- the CAN-only accounting; from a footfall table
  (:func:`from_footfall`).  Both give an :class:`Observation`: the tracks and what was read.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

# The CAN part (from_log) imports the DBC and the readers when it runs: the state functions
# and the reconstruction built on them need only numpy.
if TYPE_CHECKING:
    from locomata.footfall import FootfallTable
    from locomata.readers.base import LogData

#: First LEG_FB identifier (leg n's is LEG_FB_BASE + n) and CTRL_STATUS's.
LEG_FB_BASE = 0x180
CTRL_STATUS = 0x180


class NoDataError(ValueError):
    """Input that holds nothing to analyze (no frames of the source): exit status 1.
    ``context``: what the log holds (for the ``--json`` error object)."""

    def __init__(self, message: str, **context: object) -> None:
        super().__init__(message)
        self.context = context


class NeedLegsError(ValueError):
    """The leg count cannot be found from the input and must be given (exit status 2)."""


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


# ---------------------------------------------------------------------------------------------
# From what was read to one track per leg


@dataclass
class Observation:
    """One track per leg, and what was read to get them (for the report)."""

    path: str
    kind: str  # "footfall" or the log suffix
    source: str
    legs: int
    reader: str = ""
    frames: int = 0
    decoded: int = 0
    t0_s: float = 0.0
    span_s: float = 0.0
    ignored: int = 0
    skipped: list[tuple[int | None, str]] = field(default_factory=list)
    #: What the numbers in ``skipped`` count: "line" or "record" (binary logs).
    unit: str = "line"
    refresh_s: float | None = None
    losses: dict[int, Loss] = field(default_factory=dict)
    hbit_odd: dict[int, int] = field(default_factory=dict)
    tracks: list[LegTrack] = field(default_factory=list)
    #: Frames of each undecoded kind (:data:`locomata.readers.KINDS`), and standard-id data
    #: frames whose id is not in the locomata frame set ("unknown_id").
    undecoded: dict[str, int] = field(default_factory=dict)
    #: Legs 1..``legs`` without a frame of the source (LEG_FB for ``contact`` and ``hbits``).
    legs_missing: list[int] = field(default_factory=list)


def from_footfall(table: FootfallTable, legs: int | None = None) -> Observation:
    """One track per leg of a footfall table (legs 1..``legs``, default the table's)."""
    k = legs if legs is not None else table.legs
    obs = Observation(table.path, "footfall", "footfall", k, skipped=list(table.skipped))
    obs.frames = len(table.events)
    obs.span_s = table.end_s - table.start_s
    for leg in range(1, k + 1):
        evs = [(e.time_s, e.state) for e in table.events if e.leg == leg]
        tr = track_from_events(leg, evs, table.start_s, table.end_s)
        if tr is not None:
            obs.tracks.append(tr)
    return obs


#: First identifier of each per-leg message but LEG_FB (leg n's is base + n): FAULT_n,
#: ACT_CMD_n, HEARTBEAT_n.  A frame of one of them shows that the machine has leg n.
PER_LEG_BASES = {"FAULT": 0x080, "ACT_CMD": 0x200, "HEARTBEAT": 0x700}


def legs_seen(log: LogData) -> list[int]:
    """The legs any per-leg frame of the log (LEG_FB, FAULT, ACT_CMD, HEARTBEAT) names."""
    bases = (LEG_FB_BASE, *PER_LEG_BASES.values())
    return [n for n in range(1, 9) if any(log.id_counts.get(b + n, 0) for b in bases)]


def leg_count(log: LogData, legs: int | None, source: str) -> int:
    """``legs`` when given, else the highest leg whose LEG_FB frames the log holds.  Without
    ``legs``, NeedLegsError when other per-leg frames (:data:`PER_LEG_BASES`) show a leg
    above that one: the LEG_FB frames of the machine's last legs are missing, and the
    legs present would be analyzed as a smaller machine."""
    present = [n for n in range(1, 9) if log.id_counts.get(LEG_FB_BASE + n, 0) > 0]
    if legs is not None:
        return legs
    seen = legs_seen(log)
    if present and source != "command" and seen and max(seen) > max(present):
        missing = [n for n in range(1, max(seen) + 1) if n not in present]
        raise NeedLegsError(
            f"{log.path}: no LEG_FB frames of leg(s) {', '.join(map(str, missing))}, though "
            f"the log holds other frames of legs up to {max(seen)} (FAULT, ACT_CMD or "
            f"HEARTBEAT); give --legs {max(present)} to analyze legs 1..{max(present)} alone"
        )
    if not present:
        if source == "command":
            raise NeedLegsError(
                f"{log.path}: no LEG_FB frames to count the legs from; give --legs K"
            )
        raise _no_data(log, "no LEG_FB frames (ids 0x181-0x188) in the log")
    return max(present)


def frame_ids(source: str) -> tuple[list[int], tuple[str, ...]]:
    """The frames a source reads and the signals it keeps of them."""
    if source == "command":
        return [CTRL_STATUS], ("legs", "seq")
    return [LEG_FB_BASE + n for n in range(1, 9)], ("contact", "h1", "h2", "h3", "seq")


def _no_data(log: LogData, why: str, whose: str = "LEG_FB") -> NoDataError:
    """NoDataError naming what the log holds instead: first the frames of the wanted ids
    (``whose``) that were of a kind never decoded (CAN FD, remote, extended-id ...), then
    every frame by kind."""
    from locomata.readers.base import KIND_NAMES, undecoded_text

    counts = undecoded_counts(log)
    held = undecoded_text(counts)
    rest = log.frames - sum(counts.values())
    if held and rest:
        held += f", {rest} of other locomata messages"
    at_ids = [f"{n} {KIND_NAMES[k]}" for k, n in log.ignored_kinds.items() if n]
    seen = (
        f": {', '.join(at_ids)} frame(s) with {whose} ids, which are never decoded "
        f"({whose} is a classic standard-id data frame)"
        if at_ids
        else ""
    )
    ignored = {k: n for k, n in log.ignored_kinds.items() if n}
    extra: dict[str, object] = {"ignored_frames": ignored} if ignored else {}
    return NoDataError(
        f"{log.path}: {why}{seen}" + (f" (it holds {log.frames} frame(s): {held})" if held else ""),
        frames=log.frames,
        undecoded_frames=counts,
        **extra,
    )


def undecoded_counts(log: LogData) -> dict[str, int]:
    """Frames of each undecoded kind, and "unknown_id": standard-id data frames whose id is
    not in the locomata frame set."""
    from locomata import dbc
    from locomata.readers.base import KINDS

    known = {f.frame_id for f in dbc.all_frames()}
    out = {k: log.undecoded.get(k, 0) for k in KINDS}
    out["unknown_id"] = sum(n for fid, n in log.id_counts.items() if fid not in known)
    return out


def from_log(
    log: LogData,
    *,
    source: str = "contact",
    legs: int | None = None,
    refresh_s: float | None = None,
) -> Observation:
    """One track per leg from the decoded frames of a log (read with the ids and signals of
    :func:`frame_ids`): the leg states of ``source``, made uncertain where frames were lost
    for longer than the refresh period (default: the DBC's cycle time of the frames)."""
    from locomata import dbc
    from locomata.readers.base import suffix_of

    path = log.path
    if log.frames == 0:
        raise NoDataError(f"{path}: empty log: no CAN frames")
    k = leg_count(log, legs, source)
    db = dbc.database()
    obs = Observation(
        path,
        suffix_of(path),
        source,
        k,
        reader=log.reader,
        frames=log.frames,
        decoded=len(log.decoded),
        t0_s=log.t0_s,
        span_s=log.span_us / 1e6,
        ignored=log.ignored,
        skipped=list(log.skipped),
        unit=log.unit,
        undecoded=undecoded_counts(log),
    )
    if source == "command":
        cyc = db.get_message_by_frame_id(CTRL_STATUS).cycle_time
        obs.refresh_s = refresh_s if refresh_s is not None else (cyc or 100) / 1000
        d = log.decoded.select(CTRL_STATUS)
        if len(d) == 0:
            raise _no_data(log, "no CTRL_STATUS frames (id 0x180) in the log", "CTRL_STATUS")
        t = d.t_us / 1e6
        loss = seq_losses(t, d.signals["seq"], obs.refresh_s)
        obs.losses[0] = loss
        for leg in range(1, k + 1):
            m = (d.signals["legs"] >> (leg - 1)) & 1
            tr = track_from_samples(leg, t, m, loss.uncertain)
            if tr is not None:
                obs.tracks.append(tr)
        return obs
    cyc = db.get_message_by_frame_id(LEG_FB_BASE + 1).cycle_time
    obs.refresh_s = refresh_s if refresh_s is not None else (cyc or 40) / 1000
    for leg in range(1, k + 1):
        d = log.decoded.select(
            LEG_FB_BASE + leg, ("contact", "seq") if source == "contact" else None
        )
        if len(d) == 0:
            continue
        t = d.t_us / 1e6
        loss = seq_losses(t, d.signals["seq"], obs.refresh_s)
        obs.losses[leg] = loss
        if source == "contact":
            tr = track_from_samples(leg, t, 1 - d.signals["contact"], loss.uncertain)
        else:
            states, odd = hbit_states(d.signals["h1"], d.signals["h2"], d.signals["h3"])
            if odd:
                obs.hbit_odd[leg] = odd
            known = [i for i, s in enumerate(states) if s is not None]
            tr = None
            if known:
                i0 = known[0]
                tr = track_from_samples(
                    leg,
                    t[i0:].tolist(),
                    [int(s) for s in states[i0:] if s is not None],
                    loss.uncertain,
                )
        if tr is not None:
            obs.tracks.append(tr)
    obs.legs_missing = [n for n in range(1, k + 1) if n not in obs.losses]
    return obs
