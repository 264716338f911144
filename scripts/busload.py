#!/usr/bin/env python3
"""Worst-case CAN bus load of the locomata protocol for a k-legged crawl.

Usage (from the repository root, with the project venv):
    .venv/bin/python scripts/busload.py                      # 4 legs, 1.2 s crawl cycle
    .venv/bin/python scripts/busload.py --cycle-ms 2000 --json
    .venv/bin/python scripts/busload.py --leg-fb-period-ms 20 --act-cmd-period-ms 20
    .venv/bin/python scripts/busload.py --log candump-2026-01-01_000000.log   # measure a run

Frame lengths are worst case with bit stuffing, for classic CAN 2.0A (11-bit ids):

    bits(s) = 47 + 8 s + floor((34 + 8 s - 1) / 4)        s = data bytes

(Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN) schedulability analysis:
refuted, revisited and revised", Real-Time Systems 35(3):239-272, 2007, the frame
transmission time C_m with g = 34; the Linux kernel's can_frame_bits() in
include/linux/can/length.h gives the same numbers for 0..8 bytes, which
``worst_case_bits_linux`` recomputes independently).  47 = SOF 1 + id 11 + RTR 1 + IDE 1 +
r0 1 + DLC 4 + CRC 15 + CRC delimiter 1 + ACK 2 + EOF 7 + intermission 3; the 34 + 8 s bits
from SOF to the end of the CRC are the ones subject to stuffing, and a stuff bit can follow
at most every 4 of them after the first.

Periods come from the DBC (GenMsgCycleTime of each message); event frames from the crawl's
state changes per cycle (docs/can_protocol.md, "Bus load"), each counted as its own frame.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass, field

import can
from locomata import dbc

BITRATE = 500_000
LIMIT_PERCENT = 10.0

#: Per leg per crawl cycle, every change of a LEG_FB binary field (worst case: no two
#: changes fall in the same control step).  Byte 0: h1 h2 h3 rise during support and fall
#: during the forward swing (6); knee_lowered falls and knee_raised rises while raising,
#: knee_raised falls and knee_lowered rises while lowering (4); contact falls and rises (2).
#: Byte 1 mirrors the applied actuator states, which change with every ACT_CMD change (8).
LEG_FB_EVENTS_PER_CYCLE = 6 + 4 + 2 + 8

#: Per leg per crawl cycle, the (hip, knee) command changes of the leg sequencer
#: (firmware/include/locomata/legseq.h with knee.h): (L,R) lowering, (L,L) lowered,
#: (R,L) pushing, (L,L) at h3, (L,F) raising, (L,L) raised, (F,L) swinging, (L,L) at the
#: forward limit.  L locked, F forward, R rearward.
ACT_CMD_EVENTS_PER_CYCLE = 8

#: CTRL_STATUS goes out on every stage change.  Per crawl cycle: 8 with the shift register
#: and the combinational controller (Fig. 1 has 8 rows), 2k = 8 with the asynchronous
#: controller, 3k = 12 with the robust one (async.h); the worst case is counted.
CRAWL_STAGES = 12

#: The controller application's default crawl cycle: 12 ticks x LM_CTRLNODE_DEFAULT_TICK_US
#: (100 ms, ctrlnode.h) = 1.2 s.
DEFAULT_CYCLE_MS = 1200.0


def worst_case_bits(data_bytes: int) -> int:
    """Worst-case bits on the wire of a classic 11-bit-id data frame, intermission included."""
    if not 0 <= data_bytes <= 8:
        raise ValueError(f"data length {data_bytes} outside 0..8")
    return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) // 4


def worst_case_bits_linux(data_bytes: int) -> int:
    """The same length counted the Linux kernel's way (can_frame_bits with bit stuffing and
    intermission): header 19 + data + CRC field 16 stuffed as ``n + (n - 1) // 4``, then the
    9-bit footer and the 3-bit intermission."""
    stuffed = 19 + 8 * data_bytes + 16
    return stuffed + (stuffed - 1) // 4 + 9 + 3


def crc15(bits: list[int]) -> int:
    """CAN CRC-15 (polynomial 0x4599) over a bit list."""
    crc = 0
    for b in bits:
        nxt = b ^ ((crc >> 14) & 1)
        crc = (crc << 1) & 0x7FFF
        if nxt:
            crc ^= 0x4599
    return crc


def stuff_count(bits: list[int]) -> int:
    """Stuff bits a transmitter inserts in ``bits``: one after every 5 equal bits, the
    stuff bit itself starting the next run."""
    count = 0
    run_bit, run_len = -1, 0
    for b in bits:
        if b == run_bit:
            run_len += 1
        else:
            run_bit, run_len = b, 1
        if run_len == 5:
            count += 1
            run_bit, run_len = 1 - b, 1  # the inserted complement bit
    return count


def actual_bits(frame_id: int, data: bytes) -> int:
    """Exact bits on the wire of one concrete frame (stuffing counted on its real bits)."""
    if not 0 <= frame_id <= 0x7FF or len(data) > 8:
        raise ValueError(
            f"not a classic 11-bit frame: id 0x{frame_id:X}, {len(data)} bytes"
        )
    bits = [0]  # SOF (dominant)
    bits += [(frame_id >> (10 - i)) & 1 for i in range(11)]
    bits += [0, 0, 0]  # RTR (data frame), IDE (standard), r0
    bits += [(len(data) >> (3 - i)) & 1 for i in range(4)]
    for byte in data:
        bits += [(byte >> (7 - i)) & 1 for i in range(8)]
    crc = crc15(bits)
    bits += [(crc >> (14 - i)) & 1 for i in range(15)]
    return len(bits) + stuff_count(bits) + 1 + 2 + 7 + 3


@dataclass(frozen=True)
class Line:
    """One row of the load table."""

    what: str
    frames_per_s: float
    bits_per_frame: int

    @property
    def bits_per_s(self) -> float:
        return self.frames_per_s * self.bits_per_frame


def dlc_of(kind: str) -> int:
    return dbc.message_info(kind, 1 if kind in ("LEG_FB", "ACT_CMD") else 0).dlc


def period_ms(kind: str) -> int:
    info = dbc.message_info(kind, 1 if kind in ("LEG_FB", "ACT_CMD") else 0)
    cycle = dbc.database().get_message_by_frame_id(info.frame_id).cycle_time
    if cycle is None:
        raise ValueError(f"{info.message} has no GenMsgCycleTime in the DBC")
    return int(cycle)


def load_table(
    legs: int, cycle_ms: float, leg_fb_period_ms: float, act_cmd_period_ms: float
) -> list[Line]:
    """Frames per second of every periodic and event-driven message of the crawl."""
    if not 1 <= legs <= 8:
        raise ValueError(f"legs {legs} outside 1..8")
    if cycle_ms <= 0 or leg_fb_period_ms <= 0 or act_cmd_period_ms <= 0:
        raise ValueError("cycle and periods must be positive")
    cycles_per_s = 1000.0 / cycle_ms
    fb, act = worst_case_bits(dlc_of("LEG_FB")), worst_case_bits(dlc_of("ACT_CMD"))
    st, hb = (
        worst_case_bits(dlc_of("CTRL_STATUS")),
        worst_case_bits(dlc_of("HEARTBEAT")),
    )
    return [
        Line(f"LEG_FB refresh ({legs} legs, every {leg_fb_period_ms:g} ms)",
             legs * 1000.0 / leg_fb_period_ms, fb),
        Line(f"LEG_FB on change ({legs} x {LEG_FB_EVENTS_PER_CYCLE} per cycle)",
             legs * LEG_FB_EVENTS_PER_CYCLE * cycles_per_s, fb),
        Line(f"ACT_CMD refresh ({legs} legs, every {act_cmd_period_ms:g} ms)",
             legs * 1000.0 / act_cmd_period_ms, act),
        Line(f"ACT_CMD on change ({legs} x {ACT_CMD_EVENTS_PER_CYCLE} per cycle)",
             legs * ACT_CMD_EVENTS_PER_CYCLE * cycles_per_s, act),
        Line(f"CTRL_STATUS refresh (every {period_ms('CTRL_STATUS')} ms)",
             1000.0 / period_ms("CTRL_STATUS"), st),
        Line(f"CTRL_STATUS on stage change ({CRAWL_STAGES} per cycle)",
             CRAWL_STAGES * cycles_per_s, st),
        Line(f"HEARTBEAT ({legs + 1} nodes, every {period_ms('HEARTBEAT')} ms)",
             (legs + 1) * 1000.0 / period_ms("HEARTBEAT"), hb),
    ]  # fmt: skip


def percent(lines: list[Line]) -> float:
    return 100.0 * sum(line.bits_per_s for line in lines) / BITRATE


def shortest_cycle_ms(
    legs: int, leg_fb_period_ms: float, act_cmd_period_ms: float
) -> float:
    """The crawl cycle at which the worst-case load reaches LIMIT_PERCENT."""
    fixed = load_table(legs, 1e12, leg_fb_period_ms, act_cmd_period_ms)
    per_cycle = load_table(legs, 1000.0, leg_fb_period_ms, act_cmd_period_ms)
    fixed_bits = sum(line.bits_per_s for line in fixed)
    event_bits = sum(line.bits_per_s for line in per_cycle) - fixed_bits
    room = BITRATE * LIMIT_PERCENT / 100.0 - fixed_bits
    return float("inf") if room <= 0 else 1000.0 * event_bits / room


def worst_case_bits_extended(data_bytes: int) -> int:
    """Worst-case bits of a 29-bit-id data frame (Davis et al. with g = 54)."""
    if not 0 <= data_bytes <= 8:
        raise ValueError(f"data length {data_bytes} outside 0..8")
    return 67 + 8 * data_bytes + (54 + 8 * data_bytes - 1) // 4


@dataclass
class Measured:
    """Traffic of one message kind in a log."""

    frames: int = 0
    worst_bits: int = 0
    exact_bits: int = 0


@dataclass
class LogLoad:
    """Bus load measured on a candump log."""

    path: str
    seconds: float
    kinds: dict[str, Measured] = field(default_factory=dict)
    skipped: int = 0  #: error and remote frames (not counted)

    def total(self, attr: str) -> int:
        return sum(int(getattr(m, attr)) for m in self.kinds.values())

    def percent(self, attr: str) -> float:
        return 100.0 * self.total(attr) / (BITRATE * self.seconds)


def measure_log(path: str) -> LogLoad:
    """Count every data frame of a ``candump -l`` log (read with python-can) by message
    kind, with worst-case and exact (real bits, real stuffing) lengths.  Frames that are
    not protocol frames are counted under "other"."""
    first: float | None = None
    last = 0.0
    load = LogLoad(path, 0.0)
    try:
        for msg in can.CanutilsLogReader(path):
            if msg.is_error_frame or msg.is_remote_frame:
                load.skipped += 1
                continue
            first = msg.timestamp if first is None else first
            last = msg.timestamp
            data = bytes(msg.data)
            info = None if msg.is_extended_id else dbc.frame_info(msg.arbitration_id)
            kind = load.kinds.setdefault(info.kind if info else "other", Measured())
            kind.frames += 1
            if msg.is_extended_id:
                worst = worst_case_bits_extended(len(data))
                kind.worst_bits += worst
                kind.exact_bits += worst  # no exact count for extended frames
            else:
                kind.worst_bits += worst_case_bits(len(data))
                kind.exact_bits += actual_bits(msg.arbitration_id, data)
    except OSError as exc:
        raise ValueError(f"{path}: {exc}") from exc
    except (ValueError, IndexError) as exc:
        read = sum(m.frames for m in load.kinds.values()) + load.skipped
        raise ValueError(
            f"{path}: not a candump -l line after {read} frames: {exc}"
        ) from exc
    if first is None:
        raise ValueError(f"{path}: no data frames")
    load.seconds = last - first
    if load.seconds <= 0:
        raise ValueError(f"{path}: all frames have the same timestamp, no duration")
    return load


def print_log_load(load: LogLoad, as_json: bool) -> None:
    if as_json:
        print(
            json.dumps(
                {
                    "log": load.path,
                    "seconds": load.seconds,
                    "bitrate": BITRATE,
                    "kinds": {k: asdict(m) for k, m in sorted(load.kinds.items())},
                    "skipped": load.skipped,
                    "worst_bits_per_s": load.total("worst_bits") / load.seconds,
                    "exact_bits_per_s": load.total("exact_bits") / load.seconds,
                    "worst_load_percent": round(load.percent("worst_bits"), 3),
                    "exact_load_percent": round(load.percent("exact_bits"), 3),
                },
                indent=2,
            )
        )
        return
    print(f"{load.path}: {load.seconds:.3f} s")
    print(
        f"{'message':<14} {'frames':>8} {'frames/s':>9} {'worst bit/s':>12} {'exact bit/s':>12}"
    )
    for name, m in sorted(load.kinds.items()):
        print(
            f"{name:<14} {m.frames:>8} {m.frames / load.seconds:>9.1f} "
            f"{m.worst_bits / load.seconds:>12.0f} {m.exact_bits / load.seconds:>12.0f}"
        )
    print(
        f"total: worst case {load.percent('worst_bits'):.2f} %, exact stuffing "
        f"{load.percent('exact_bits'):.2f} % of {BITRATE} bit/s"
        + (f" ({load.skipped} error/remote frames not counted)" if load.skipped else "")
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Worst-case bus load (bit stuffing included) of the locomata CAN "
        f"protocol for a crawl at {BITRATE // 1000} kbit/s."
    )
    parser.add_argument(
        "--legs", type=int, default=4, help="leg nodes, 1..8 (default 4)"
    )
    parser.add_argument(
        "--cycle-ms",
        type=float,
        default=DEFAULT_CYCLE_MS,
        help=f"crawl cycle time tau, ms (default {DEFAULT_CYCLE_MS:g}, the application's)",
    )
    parser.add_argument(
        "--leg-fb-period-ms",
        type=float,
        default=None,
        help="LEG_FB refresh (default: DBC)",
    )
    parser.add_argument(
        "--act-cmd-period-ms",
        type=float,
        default=None,
        help="ACT_CMD refresh (default: DBC)",
    )
    parser.add_argument(
        "--log",
        metavar="FILE",
        help="measure a candump -l log instead (frames counted, worst and exact bits)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    if args.log is not None:
        try:
            print_log_load(measure_log(args.log), args.json)
        except ValueError as exc:
            parser.error(str(exc))
        return 0
    fb_p = (
        args.leg_fb_period_ms
        if args.leg_fb_period_ms is not None
        else period_ms("LEG_FB")
    )
    act_p = (
        args.act_cmd_period_ms
        if args.act_cmd_period_ms is not None
        else period_ms("ACT_CMD")
    )
    try:
        lines = load_table(args.legs, args.cycle_ms, fb_p, act_p)
    except ValueError as exc:
        parser.error(str(exc))
    total = percent(lines)
    limit_cycle = shortest_cycle_ms(args.legs, fb_p, act_p)
    if args.json:
        print(
            json.dumps(
                {
                    "bitrate": BITRATE,
                    "legs": args.legs,
                    "cycle_ms": args.cycle_ms,
                    "frame_bits": {str(n): worst_case_bits(n) for n in range(9)},
                    "lines": [
                        asdict(line) | {"bits_per_s": line.bits_per_s} for line in lines
                    ],
                    "bits_per_s": sum(line.bits_per_s for line in lines),
                    "load_percent": round(total, 3),
                    "shortest_cycle_ms_under_10_percent": round(limit_cycle, 1),
                },
                indent=2,
            )
        )
        return 0
    print(f"{'message':<52} {'frames/s':>9} {'bits':>5} {'bits/s':>9}")
    for line in lines:
        print(
            f"{line.what:<52} {line.frames_per_s:>9.1f} {line.bits_per_frame:>5} "
            f"{line.bits_per_s:>9.0f}"
        )
    print(
        f"total {sum(line.bits_per_s for line in lines):.0f} bit/s of {BITRATE} = {total:.2f} %"
        f" (limit {LIMIT_PERCENT:g} %: reached at a crawl cycle of {limit_cycle:.0f} ms)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
