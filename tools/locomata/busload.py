"""Worst-case CAN bus load of the locomata protocol for a k-legged gait (the model counts a
crawl's events, which are those of any gait: every leg steps once per cycle, Definition 3;
only CTRL_STATUS's stage changes depend on the controller, at most 3k per cycle), and the
load measured on a ``candump -l`` log (``locomata busload``; docs/can_protocol.md, "Bus load").

Frame lengths are worst case with bit stuffing, for classic CAN 2.0A (11-bit ids):

    bits(s) = 47 + 8 s + floor((34 + 8 s - 1) / 4)        s = data bytes

(Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN) schedulability analysis:
refuted, revisited and revised", Real-Time Systems 35(3):239-272, 2007, the frame
transmission time C_m with g = 34; the Linux kernel's can_frame_bits() in
include/linux/can/length.h gives the same numbers for 0..8 bytes, which
:func:`worst_case_bits_linux` recomputes independently).  47 = SOF 1 + id 11 + RTR 1 +
IDE 1 + r0 1 + DLC 4 + CRC 15 + CRC delimiter 1 + ACK 2 + EOF 7 + intermission 3; the
34 + 8 s bits from SOF to the end of the CRC are the ones subject to stuffing, and a stuff
bit can follow at most every 4 of them after the first.

Periods come from the DBC (GenMsgCycleTime of each message); event frames from the crawl's
state changes per cycle (docs/can_protocol.md, "Bus load"), each counted as its own frame.

Times are in seconds, rates in frames or bits per second, loads as fractions of the bit
rate (0..1), as in the JSON of ``locomata busload --json`` (docs/json.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from locomata import dbc

#: The protocol's bit rate (LM_CAN_BITRATE, can_proto.h).
BITRATE_BPS = 500_000
#: The agreed ceiling of the worst-case load (LM_CAN_BUSLOAD_LIMIT_PERCENT / 100).
LIMIT = 0.10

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

#: CTRL_STATUS goes out on every stage change.  Per cycle: n <= 2k (Theorem 2) with the
#: shift register and the combinational controller (the crawl's Fig. 1 has 8 rows), 2k with
#: the asynchronous controller, 3k with the robust one (async.h); the worst case, 3k, is
#: counted (:func:`stages_per_cycle`): 12 for four legs, 18 for six.
STAGES_PER_LEG = 3
#: The four-legged crawl's count (3 x 4).
CRAWL_STAGES = STAGES_PER_LEG * 4


def stages_per_cycle(legs: int) -> int:
    """Worst-case CTRL_STATUS stage changes per gait cycle of ``legs`` legs: 3k."""
    return STAGES_PER_LEG * legs


#: The controller application's default crawl cycle: 12 ticks x LM_CTRLNODE_DEFAULT_TICK_US
#: (100 ms, ctrlnode.h) = 1.2 s (LM_CAN_BUSLOAD_CRAWL4_CYCLE_MS).
DEFAULT_CYCLE_S = 1.2


class BusLoadError(ValueError):
    """Bad input to the calculation or an unreadable log; the message names what and where."""


# ---- frame lengths -------------------------------------------------------------------------


def worst_case_bits(data_bytes: int) -> int:
    """Worst-case bits on the wire of a classic 11-bit-id data frame, intermission included."""
    if not 0 <= data_bytes <= 8:
        raise BusLoadError(f"data length {data_bytes} outside 0..8")
    return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) // 4


def worst_case_bits_linux(data_bytes: int) -> int:
    """The same length counted the Linux kernel's way (can_frame_bits with bit stuffing and
    intermission): header 19 + data + CRC field 16 stuffed as ``n + (n - 1) // 4``, then the
    9-bit footer and the 3-bit intermission."""
    stuffed = 19 + 8 * data_bytes + 16
    return stuffed + (stuffed - 1) // 4 + 9 + 3


def worst_case_bits_extended(data_bytes: int) -> int:
    """Worst-case bits of a 29-bit-id data frame (Davis et al. with g = 54)."""
    if not 0 <= data_bytes <= 8:
        raise BusLoadError(f"data length {data_bytes} outside 0..8")
    return 67 + 8 * data_bytes + (54 + 8 * data_bytes - 1) // 4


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
        raise BusLoadError(f"not a classic 11-bit frame: id 0x{frame_id:X}, {len(data)} bytes")
    bits = [0]  # SOF (dominant)
    bits += [(frame_id >> (10 - i)) & 1 for i in range(11)]
    bits += [0, 0, 0]  # RTR (data frame), IDE (standard), r0
    bits += [(len(data) >> (3 - i)) & 1 for i in range(4)]
    for byte in data:
        bits += [(byte >> (7 - i)) & 1 for i in range(8)]
    crc = crc15(bits)
    bits += [(crc >> (14 - i)) & 1 for i in range(15)]
    return len(bits) + stuff_count(bits) + 1 + 2 + 7 + 3


# ---- the crawl's worst case ----------------------------------------------------------------


@dataclass(frozen=True)
class Line:
    """One row of the load table: a message and why it is sent, its frames per second and
    its worst-case length."""

    message: str
    frame_rate_hz: float
    frame_bits: int

    @property
    def traffic_bps(self) -> float:
        return self.frame_rate_hz * self.frame_bits


def _info(kind: str) -> dbc.FrameInfo:
    return dbc.message_info(kind, 1 if kind in ("LEG_FB", "ACT_CMD") else 0)


def dlc_of(kind: str) -> int:
    """The data length of a message kind (the DBC's)."""
    return _info(kind).dlc


def period_s(kind: str) -> float:
    """The refresh period of a message kind: its DBC GenMsgCycleTime, in seconds."""
    info = _info(kind)
    cycle = dbc.database().get_message_by_frame_id(info.frame_id).cycle_time
    if cycle is None:  # pragma: no cover - the DBC test checks every message has one
        raise BusLoadError(f"{info.message} has no GenMsgCycleTime in the DBC")
    return int(cycle) / 1000.0


def _positive(value: float, what: str) -> None:
    if not (math.isfinite(value) and value > 0):
        raise BusLoadError(f"{what} {value:g} must be a positive number of seconds")


def load_table(
    legs: int, cycle_s: float, leg_fb_period_s: float, act_cmd_period_s: float
) -> list[Line]:
    """Frames per second of every periodic and event-driven message of a crawl of ``legs``
    legs with cycle time ``cycle_s`` (seconds), worst case."""
    if not 1 <= legs <= 8:
        raise BusLoadError(f"legs {legs} outside 1..8")
    _positive(cycle_s, "cycle time")
    _positive(leg_fb_period_s, "LEG_FB period")
    _positive(act_cmd_period_s, "ACT_CMD period")
    per_cycle = 1.0 / cycle_s
    fb, act = worst_case_bits(dlc_of("LEG_FB")), worst_case_bits(dlc_of("ACT_CMD"))
    st, hb = worst_case_bits(dlc_of("CTRL_STATUS")), worst_case_bits(dlc_of("HEARTBEAT"))
    st_p, hb_p = period_s("CTRL_STATUS"), period_s("HEARTBEAT")
    return [
        Line(f"LEG_FB refresh ({legs} legs, every {1000 * leg_fb_period_s:g} ms)",
             legs / leg_fb_period_s, fb),
        Line(f"LEG_FB on change ({legs} x {LEG_FB_EVENTS_PER_CYCLE} per cycle)",
             legs * LEG_FB_EVENTS_PER_CYCLE * per_cycle, fb),
        Line(f"ACT_CMD refresh ({legs} legs, every {1000 * act_cmd_period_s:g} ms)",
             legs / act_cmd_period_s, act),
        Line(f"ACT_CMD on change ({legs} x {ACT_CMD_EVENTS_PER_CYCLE} per cycle)",
             legs * ACT_CMD_EVENTS_PER_CYCLE * per_cycle, act),
        Line(f"CTRL_STATUS refresh (every {1000 * st_p:g} ms)", 1 / st_p, st),
        Line(f"CTRL_STATUS on stage change ({stages_per_cycle(legs)} per cycle)",
             stages_per_cycle(legs) * per_cycle, st),
        Line(f"HEARTBEAT ({legs + 1} nodes, every {1000 * hb_p:g} ms)", (legs + 1) / hb_p, hb),
    ]  # fmt: skip


def traffic_bps(lines: list[Line]) -> float:
    """Total worst-case bits per second of a table."""
    return sum(line.traffic_bps for line in lines)


def bus_load(lines: list[Line]) -> float:
    """Worst-case load of a table, a fraction of :data:`BITRATE_BPS`."""
    return traffic_bps(lines) / BITRATE_BPS


def shortest_cycle_s(
    legs: int, leg_fb_period_s: float, act_cmd_period_s: float, limit: float = LIMIT
) -> float:
    """The cycle (seconds) at which the worst-case load reaches ``limit`` (a fraction of the
    bit rate, default :data:`LIMIT`; infinite when the periodic traffic alone reaches it)."""
    if not (math.isfinite(limit) and 0 < limit < 1):
        raise BusLoadError(f"limit {limit:g} must be a fraction between 0 and 1")
    fixed = traffic_bps(load_table(legs, 1e12, leg_fb_period_s, act_cmd_period_s))
    event_bits = traffic_bps(load_table(legs, 1.0, leg_fb_period_s, act_cmd_period_s)) - fixed
    room = BITRATE_BPS * limit - fixed
    return math.inf if room <= 0 else event_bits / room


# ---- a measured log ------------------------------------------------------------------------


@dataclass
class Measured:
    """Traffic of one message kind in a log."""

    frames: int = 0
    worst_bits: int = 0
    exact_bits: int = 0


@dataclass
class LogLoad:
    """Bus load measured on a candump log: data frames counted by message kind (``other``
    for ids the protocol does not use); error, remote and CAN FD frames are counted in
    ``not_counted`` and left out of the load."""

    path: str
    duration_s: float
    kinds: dict[str, Measured] = field(default_factory=dict)
    not_counted: dict[str, int] = field(default_factory=dict)

    def total(self, attr: str) -> int:
        return sum(int(getattr(m, attr)) for m in self.kinds.values())

    def traffic_bps(self, attr: str) -> float:
        return self.total(attr) / self.duration_s

    def bus_load(self, attr: str) -> float:
        """The load with ``worst_bits`` or ``exact_bits``, a fraction of the bit rate."""
        return self.traffic_bps(attr) / BITRATE_BPS


#: Suffixes python-can's LogReader reads in their own format; any other file is read as a
#: candump ``-l`` log.
PYTHON_CAN_SUFFIXES = (".asc", ".blf", ".csv", ".trc")


def _count(load: LogLoad, frame_id: int, extended: bool, data: bytes) -> None:
    """Add one data frame to its message kind's counts."""
    info = None if extended else dbc.frame_info(frame_id)
    kind = load.kinds.setdefault(info.kind if info else "other", Measured())
    kind.frames += 1
    if extended:
        worst = worst_case_bits_extended(len(data))
        kind.worst_bits += worst
        kind.exact_bits += worst  # no exact count for extended frames
    else:
        kind.worst_bits += worst_case_bits(len(data))
        kind.exact_bits += actual_bits(frame_id, data)


def measure_log(path: str) -> LogLoad:
    """Count every data frame of a log by message kind, with worst-case and exact (real
    bits, real stuffing) lengths.  The log is read with python-can: a candump ``-l`` log
    (``.log`` or any suffix but those of :data:`PYTHON_CAN_SUFFIXES`), or ASC, BLF, CSV,
    TRC by suffix.

    Raises :class:`BusLoadError` naming the file (and, for a malformed line, how many frames
    were read before it) when the log cannot be read, holds no data frame or spans no time.
    """
    import can  # python-can: only when a log is measured

    p = Path(path)
    if not p.exists():
        raise BusLoadError(f"{path}: no such file")
    if not p.is_file():
        raise BusLoadError(f"{path}: not a file")
    first: float | None = None
    last = 0.0
    load = LogLoad(path, 0.0)
    read = 0
    candump = p.suffix.lower() not in PYTHON_CAN_SUFFIXES
    what = "a candump -l line" if candump else "a readable record"
    try:
        reader = can.CanutilsLogReader(path) if candump else can.LogReader(path)
    except OSError as exc:
        raise BusLoadError(f"{path}: {exc.strerror or exc}") from exc
    except Exception as exc:  # python-can's readers raise many kinds on a bad header
        raise BusLoadError(
            f"{path}: cannot be read as a {p.suffix or 'candump'} log ({exc})"
        ) from exc
    with reader:
        try:
            for msg in reader:
                read += 1
                skip = (
                    "error"
                    if msg.is_error_frame
                    else "remote"
                    if msg.is_remote_frame
                    else "can_fd"
                    if msg.is_fd or len(msg.data) > 8
                    else None
                )
                if skip is not None:
                    load.not_counted[skip] = load.not_counted.get(skip, 0) + 1
                    continue
                first = msg.timestamp if first is None else first
                last = msg.timestamp
                _count(load, msg.arbitration_id, msg.is_extended_id, bytes(msg.data))
        except OSError as exc:
            raise BusLoadError(f"{path}: {exc.strerror or exc}") from exc
        except Exception as exc:  # python-can: ValueError, IndexError, struct.error, ...
            raise BusLoadError(f"{path}: not {what} after {read} frames ({exc})") from exc
    if first is None:
        raise BusLoadError(f"{path}: no data frames")
    load.duration_s = last - first
    if load.duration_s <= 0:
        raise BusLoadError(f"{path}: all frames have the same timestamp, no duration")
    return load
