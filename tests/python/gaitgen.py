"""Synthetic gait data for the tools' tests: footfall tables and CAN logs with known answers.

A gait realization {G, t} (seconds) is unrolled over several cycles into per-leg transitions,
then optionally messed up the way real data is: timing jitter, contact chatter (short pulses
right after a transition), lost frames.  ``python tests/python/gaitgen.py`` rewrites the
committed fixtures in tests/data/ (see tests/data/README.md).
"""

from __future__ import annotations

import itertools
import random
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import can
from locomata import dbc, readers, theory

CRAWL = ("0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000")
CRAWL_T = (2, 1, 2, 1, 2, 1, 2, 1)
TROT = ("0110", "1001")
SLOW_TROT = ("0000", "0110", "0000", "1001")


def realize(
    beta: Sequence[str], phi: Sequence[str], tau_s: float
) -> tuple[tuple[str, ...], list[float]]:
    """Canonical {G, t} (seconds) of a gait formula, through the theory (Theorem 3)."""
    u = theory.Formula.make(list(beta), list(phi)).realize(1)
    return tuple(u.matrix.strings()), [float(x) * tau_s for x in u.durations]


#: A lateral-sequence walk: the crawl's phases with duty factor 7/10 (1 s per cycle).
WALK, WALK_T = realize(["7/10"] * 4, ["1/2", "3/4", "1/4"], 1.0)


@dataclass(frozen=True)
class Transition:
    time_s: float
    leg: int
    state: int


def unroll(
    matrix: Sequence[str],
    durations_s: Sequence[float],
    cycles: int,
    start_s: float = 0.0,
) -> list[Transition]:
    """Every leg transition of ``cycles`` repetitions of {G, t} starting at ``start_s``
    (row 0 begins at ``start_s``), plus the transitions into row 0 at ``start_s`` itself."""
    out: list[Transition] = []
    n = len(matrix)
    k = len(matrix[0])
    t = start_s
    for c in range(cycles):
        for r in range(n):
            prev = matrix[r - 1]
            cur = matrix[r]
            if c > 0 or r > 0:
                for leg in range(1, k + 1):
                    if prev[leg - 1] != cur[leg - 1]:
                        out.append(Transition(t, leg, int(cur[leg - 1])))
            t += durations_s[r]
    # Close the last cycle: the transitions into row 0 again.
    for leg in range(1, k + 1):
        if matrix[-1][leg - 1] != matrix[0][leg - 1]:
            out.append(Transition(t, leg, int(matrix[0][leg - 1])))
    return out


def initial_states(matrix: Sequence[str]) -> list[int]:
    """Leg states just before row 0 (the last row)."""
    return [int(c) for c in matrix[-1]]


def jitter(
    ts: list[Transition], sigma_s: float, rng: random.Random
) -> list[Transition]:
    """Gaussian timing noise, clipped to +-3 sigma."""
    out = [
        Transition(
            x.time_s + max(-3 * sigma_s, min(3 * sigma_s, rng.gauss(0, sigma_s))),
            x.leg,
            x.state,
        )
        for x in ts
    ]
    return sorted(out, key=lambda x: x.time_s)


def chatter(
    ts: list[Transition], prob: float, pulse_s: float, rng: random.Random
) -> tuple[list[Transition], int]:
    """After a transition, with probability ``prob``, the contact bounces: two extra flips
    ``pulse_s`` apart (a pulse of the old state).  Returns the new list and pulses added."""
    out: list[Transition] = []
    added = 0
    for x in ts:
        out.append(x)
        if rng.random() < prob:
            out.append(Transition(x.time_s + pulse_s, x.leg, 1 - x.state))
            out.append(Transition(x.time_s + 2 * pulse_s, x.leg, x.state))
            added += 1
    return sorted(out, key=lambda x: x.time_s), added


def footfall_rows(ts: Sequence[Transition]) -> list[tuple[float, int, int]]:
    return [(x.time_s, x.leg, x.state) for x in ts]


# ---------------------------------------------------------------------------------------------
# CAN frames


def _state_at(trans: Sequence[Transition], leg: int, initial: int, t: float) -> int:
    s = initial
    for x in trans:
        if x.time_s > t:
            break
        if x.leg == leg:
            s = x.state
    return s


def can_messages(
    trans: Sequence[Transition],
    legs: int,
    initial: Sequence[int],
    end_s: float,
    *,
    commanded: Sequence[Transition] | None = None,
    t0: float = 1_700_000_000.0,
    refresh_s: float = 0.040,
    drop: Sequence[tuple[int, float, float]] = (),
    channel: str = "vcan0",
) -> list[can.Message]:
    """The frames a bus would carry for these leg states: LEG_FB per leg on every change and
    every ``refresh_s``, CTRL_STATUS (commanded rows, default = the same transitions) on
    change and every 100 ms, ACT_CMD and HEARTBEAT for realism.  ``drop`` lists (leg, from,
    to): LEG_FB frames of that leg in [from, to) are lost (their seq numbers are used up).
    Times are multiples of 1 us from ``t0``."""
    db = dbc.database()
    cmd = list(commanded) if commanded is not None else list(trans)
    frames: list[tuple[float, int, bytes]] = []

    def us(x: float) -> float:
        return round(x * 1e6) / 1e6

    # LEG_FB per leg.
    for leg in range(1, legs + 1):
        mine = [x for x in trans if x.leg == leg]
        # Frames on every change of contact or hip level, and every refresh period.
        thirds = {
            us(a.time_s + f * (b.time_s - a.time_s))
            for a, b in itertools.pairwise(mine)
            for f in (1 / 3, 2 / 3)
        }
        times = sorted(
            {us(x.time_s) for x in mine}
            | thirds
            | {us(i * refresh_s) for i in range(int(end_s / refresh_s) + 1)}
        )
        seq = 0
        state = initial[leg - 1]
        j = 0
        for t in times:
            if t > end_s:
                break
            while j < len(mine) and us(mine[j].time_s) <= t:
                state = mine[j].state
                j += 1
            # A simple hip: level 0..3 rises through support, falls through transfer.
            level = _hip_level(mine, initial[leg - 1], t)
            data = db.encode_message(
                0x180 + leg,
                {
                    "h1": int(level >= 1),
                    "h2": int(level >= 2),
                    "h3": int(level >= 3),
                    "knee_raised": state,
                    "knee_lowered": 1 - state,
                    "contact": 1 - state,
                    "reserved0": 0,
                    "hip_state": 1 if state else 2,
                    "knee_state": 0,
                    "holding": 0,
                    "reserved1": 0,
                    "hip_mrad": 0,
                    "knee_mrad": 0,
                    "seq": seq % 256,
                    "reserved2": 0,
                },
            )
            seq += 1
            if any(d[0] == leg and d[1] <= t < d[2] for d in drop):
                continue
            frames.append((t, 0x180 + leg, data))
    # CTRL_STATUS.
    mask0 = sum(s << i for i, s in enumerate(initial))
    ctimes = sorted(
        {us(x.time_s) for x in cmd} | {us(i * 0.1) for i in range(int(end_s / 0.1) + 1)}
    )
    mask = mask0
    j = 0
    for seq, t in enumerate(ctimes):
        if t > end_s:
            break
        while j < len(cmd) and us(cmd[j].time_s) <= t:
            x = cmd[j]
            mask = (mask & ~(1 << (x.leg - 1))) | (x.state << (x.leg - 1))
            j += 1
        data = db.encode_message(
            0x180,
            {
                "state": 1,
                "controller": 0,
                "gait_id": 0,
                "stage": 0,
                "legs": mask,
                "cycle_count": 0,
                "seq": seq % 256,
            },
        )
        frames.append((t, 0x180, data))
    # Heartbeats and actuator commands (not decoded by analyze; they make the log realistic).
    for i in range(int(end_s / 0.1) + 1):
        t = us(i * 0.1 + 0.0005)
        for node in range(legs + 1):
            frames.append((t, 0x700 + node, bytes([1, i % 256, 0, 0])))
    for i in range(int(end_s / refresh_s) + 1):
        t = us(i * refresh_s + 0.0002)
        for leg in range(1, legs + 1):
            frames.append((t, 0x200 + leg, bytes([0x02, i % 256])))
    frames.sort(key=lambda f: (f[0], f[1]))
    return [
        can.Message(
            timestamp=t0 + t,
            arbitration_id=fid,
            is_extended_id=False,
            data=data,
            channel=channel,
        )
        for t, fid, data in frames
    ]


def _hip_level(mine: Sequence[Transition], initial: int, t: float) -> int:
    """Hip position level 0..3 at t: support rises 1 -> 3 (h1 at touchdown + 1/3 of the
    phase, ...), transfer falls 3 -> 0 (h3 clears at lift-off, h1 clears at 2/3)."""
    prev_t = None
    state = initial
    nxt = None
    for x in mine:
        if x.time_s <= t:
            prev_t, state = x.time_s, x.state
        else:
            nxt = x.time_s
            break
    if prev_t is None or nxt is None:
        return 0 if state else 1
    frac = (t - prev_t) / (nxt - prev_t)
    if state == 0:
        return 1 + min(2, int(frac * 3))
    return max(0, 2 - int(frac * 3))


def write_candump(path: str | Path, messages: Sequence[can.Message]) -> None:
    readers.write_messages(path, messages)


def main() -> int:
    """Regenerate the committed fixtures in tests/data/."""
    from locomata.footfall import write_footfall

    out = Path(__file__).resolve().parent.parent / "data"
    out.mkdir(exist_ok=True)
    rng = random.Random(1968)
    # Footfall tables (seconds): the crawl at 1.2 s per cycle, with jitter and chatter.
    crawl_t = [x * 0.1 for x in CRAWL_T]
    ts = unroll(CRAWL, crawl_t, 8, start_s=0.35)
    ts = jitter(ts, 0.002, rng)
    ts, _ = chatter(ts, 0.3, 0.003, rng)
    write_footfall(out / "footfall_crawl_jitter_chatter.csv", footfall_rows(ts))
    # Trot (simultaneous diagonal pairs) with jitter: rows under the merge threshold.
    ts = unroll(TROT, [0.25, 0.25], 10, start_s=0.1)
    ts = jitter(ts, 0.003, rng)
    write_footfall(out / "footfall_trot_jitter.csv", footfall_rows(ts))
    # Muybridge's walk, beta = 3/4.
    ts = unroll(WALK, WALK_T, 8, start_s=0.05)
    ts = jitter(ts, 0.002, rng)
    ts, _ = chatter(ts, 0.2, 0.002, rng)
    write_footfall(out / "footfall_walk_chatter.csv", footfall_rows(ts))
    # A crawl that becomes a walk mid-table (at a leg-1 landing).
    switch = 0.2 + 5 * 1.2
    a = [x for x in unroll(CRAWL, crawl_t, 5, start_s=0.2) if x.time_s < switch - 1e-9]
    b = unroll(WALK, WALK_T, 6, start_s=switch)
    join = [
        Transition(switch, leg, int(WALK[0][leg - 1]))
        for leg in range(1, 5)
        if CRAWL[-1][leg - 1] != WALK[0][leg - 1]
    ]
    ts = sorted(a + join + b, key=lambda x: (x.time_s, x.leg))
    write_footfall(
        out / "footfall_crawl_then_walk.csv", footfall_rows(jitter(ts, 0.001, rng))
    )
    # A small candump log: 4 crawl cycles, contact chatter, leg 3 loses frames once.
    ts = unroll(CRAWL, crawl_t, 5, start_s=0.3)
    ts2, _ = chatter(ts, 0.25, 0.002, rng)
    msgs = can_messages(
        ts2, 4, initial_states(CRAWL), 6.3, commanded=ts, drop=[(3, 4.05, 4.2)]
    )
    write_candump(out / "crawl_small.log", msgs)
    # The hexapod ripple (catalog id 23) at 1.2 s per cycle, legs by name (L1 R1 L2 R2 L3 R3),
    # jitter 2 ms, chatter on 20 % of the events (2 ms pulses).
    ripple = theory.find("hexapod_ripple")
    assert ripple is not None
    u = ripple.realization
    ts = unroll(
        u.matrix.strings(), [float(t / u.tau) * 1.2 for t in u.durations], 6, 0.4
    )
    ts = jitter(ts, 0.002, rng)
    ts, _ = chatter(ts, 0.2, 0.002, rng)
    write_named_footfall(out / "footfall_hexapod_ripple.csv", ts)
    return 0


def write_named_footfall(path: Path, ts: Sequence[Transition]) -> None:
    """A footfall table with the legs named as on a hexapod (1 L1, 2 R1, ..., 6 R3) or a
    quadruped (1 LF, 2 RF, 3 LH, 4 RH)."""
    names = ("L1", "R1", "L2", "R2", "L3", "R3") if max(x.leg for x in ts) > 4 else (
        "LF", "RF", "LH", "RH")  # fmt: skip
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write("time_s,leg,event\n")
        f.writelines(
            f"{x.time_s:.6f},{names[x.leg - 1]},{'liftoff' if x.state else 'touchdown'}\n"
            for x in ts
        )


if __name__ == "__main__":
    sys.exit(main())
