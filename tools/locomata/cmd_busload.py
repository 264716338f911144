"""``locomata busload``: the worst-case CAN bus load of a crawl, or the load measured on a
``candump -l`` log.  See docs/can_protocol.md ("Bus load") and locomata.busload.

Only the standard library is imported at module level: cantools (through the DBC) and
python-can are imported when the command runs.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

#: Defaults stated in --help (a test checks them against locomata.busload and the DBC).
DEFAULT_LEGS = 4
DEFAULT_CYCLE_S = 1.2
DBC_PERIOD_MS = 40  # GenMsgCycleTime of LEG_FB and ACT_CMD


class _Bad(Exception):
    """Bad input: the message, printed as ``locomata: error: ...``, exit status 2."""


def _fail(args: argparse.Namespace, message: str) -> int:
    """Report bad input: ``{"error": ...}`` on stdout under --json (docs/json.md), the
    message on stderr, exit status 2."""
    if args.json:
        doc: dict[str, Any] = {"error": message}
        if args.log is not None:
            doc["file"] = args.log
        print(json.dumps(doc, indent=2))
    print(f"locomata: error: {message}", file=sys.stderr)
    return 2


def _seconds(text: str | None, option: str) -> float | None:
    """A positive finite number of seconds (decimal, or p/q); None when not given."""
    if text is None:
        return None
    from fractions import Fraction

    try:
        value = float(Fraction(text.strip()))
    except (ValueError, ZeroDivisionError):
        raise _Bad(f"{option} {text!r} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0):
        raise _Bad(f"{option} {text!r}: must be a positive number of seconds")
    return value


def _limit(text: str | None) -> float:
    """``--limit``: a fraction (0.15, 3/20) or a percentage (15%) strictly between 0 and 1
    (100 %); default the protocol's 10 %."""
    from fractions import Fraction

    from locomata import busload as bl

    if text is None:
        return bl.LIMIT
    t = text.strip()
    try:
        value = float(Fraction(t[:-1]) / 100) if t.endswith("%") else float(Fraction(t))
    except (ValueError, ZeroDivisionError):
        raise _Bad(f"--limit {text!r} is not a fraction (0.15) or a percentage (15%)") from None
    if not (math.isfinite(value) and 0 < value < 1):
        raise _Bad(f"--limit {text!r}: must be between 0 and 1 (0 % and 100 %), exclusive")
    return value


def _model(args: argparse.Namespace) -> int:
    from locomata import busload as bl

    legs = DEFAULT_LEGS
    if args.legs is not None:
        try:
            legs = int(args.legs)
        except ValueError:
            raise _Bad(f"--legs {args.legs!r} is not a whole number") from None
        if not 1 <= legs <= 8:
            raise _Bad(f"--legs {args.legs}: give 1..8 leg nodes")
    cycle_s = _seconds(args.cycle_time, "--cycle-time") or DEFAULT_CYCLE_S
    fb_p = _seconds(args.leg_fb_period, "--leg-fb-period") or bl.period_s("LEG_FB")
    act_p = _seconds(args.act_cmd_period, "--act-cmd-period") or bl.period_s("ACT_CMD")
    limit = _limit(args.limit)
    lines = bl.load_table(legs, cycle_s, fb_p, act_p)
    total = bl.traffic_bps(lines)
    load = bl.bus_load(lines)
    limit_cycle = bl.shortest_cycle_s(legs, fb_p, act_p, limit)
    if args.json:
        doc = {
            "legs": legs,
            "tau_s": cycle_s,
            "leg_fb_period_s": fb_p,
            "act_cmd_period_s": act_p,
            "bitrate_bps": bl.BITRATE_BPS,
            "frame_bits_by_dlc": {str(n): bl.worst_case_bits(n) for n in range(9)},
            "lines": [
                {
                    "message": line.message,
                    "frame_rate_hz": line.frame_rate_hz,
                    "frame_bits": line.frame_bits,
                    "traffic_bps": line.traffic_bps,
                }
                for line in lines
            ],
            "frame_rate_hz": sum(line.frame_rate_hz for line in lines),
            "traffic_bps": total,
            "bus_load": load,
            "limit": limit,
            "shortest_tau_s": None if math.isinf(limit_cycle) else limit_cycle,
        }
        print(json.dumps(doc, indent=2))
        return 0
    print(f"{'message':<52} {'frames/s':>9} {'bits':>5} {'bit/s':>9}")
    for line in lines:
        print(
            f"{line.message:<52} {line.frame_rate_hz:>9.1f} {line.frame_bits:>5} "
            f"{line.traffic_bps:>9.0f}"
        )
    reach = (
        "periodic traffic alone reaches it"
        if math.isinf(limit_cycle)
        else f"reached at a crawl cycle of {1000 * limit_cycle:.0f} ms"
    )
    print(
        f"total {total:.0f} bit/s of {bl.BITRATE_BPS} = {100 * load:.2f} % "
        f"(limit {100 * limit:g} %: {reach})"
    )
    return 0


def _log(args: argparse.Namespace) -> int:
    from locomata import busload as bl

    given = [
        opt
        for opt, value in (
            ("--legs", args.legs),
            ("--cycle-time", args.cycle_time),
            ("--leg-fb-period", args.leg_fb_period),
            ("--act-cmd-period", args.act_cmd_period),
            ("--limit", args.limit),
        )
        if value is not None
    ]
    if given:
        raise _Bad(f"{', '.join(given)}: options of the modelled crawl, not of a measured LOG")
    try:
        load = bl.measure_log(args.log)
    except bl.BusLoadError as exc:
        raise _Bad(str(exc)) from None
    if args.json:
        doc = {
            "file": load.path,
            "duration_s": load.duration_s,
            "bitrate_bps": bl.BITRATE_BPS,
            "kinds": {
                k: {"frames": m.frames, "worst_bits": m.worst_bits, "exact_bits": m.exact_bits}
                for k, m in sorted(load.kinds.items())
            },
            "not_counted": dict(sorted(load.not_counted.items())),
            "frames": load.total("frames"),
            "worst_traffic_bps": load.traffic_bps("worst_bits"),
            "exact_traffic_bps": load.traffic_bps("exact_bits"),
            "bus_load": load.bus_load("worst_bits"),
            "bus_load_exact": load.bus_load("exact_bits"),
        }
        print(json.dumps(doc, indent=2))
        return 0
    secs = load.duration_s
    print(f"{load.path}: {secs:.3f} s")
    print(f"{'message':<14} {'frames':>8} {'frames/s':>9} {'worst bit/s':>12} {'exact bit/s':>12}")
    for name, m in sorted(load.kinds.items()):
        print(
            f"{name:<14} {m.frames:>8} {m.frames / secs:>9.1f} "
            f"{m.worst_bits / secs:>12.0f} {m.exact_bits / secs:>12.0f}"
        )
    skipped = ", ".join(f"{n} {k}" for k, n in sorted(load.not_counted.items()))
    print(
        f"total: worst case {100 * load.bus_load('worst_bits'):.2f} %, exact stuffing "
        f"{100 * load.bus_load('exact_bits'):.2f} % of {bl.BITRATE_BPS} bit/s"
        + (f" (not counted: {skipped} frames)" if skipped else "")
    )
    return 0


def cmd_busload(args: argparse.Namespace) -> int:
    try:
        return _log(args) if args.log is not None else _model(args)
    except _Bad as exc:
        return _fail(args, str(exc))


def register(sub: Any) -> None:
    """Add ``busload`` to the ``locomata`` parser."""
    p = sub.add_parser(
        "busload",
        help="worst-case CAN bus load of a crawl, or the load measured on a candump log",
        description="Without LOG: the worst-case load (bit stuffing on every frame) of the "
        "locomata protocol at 500 kbit/s for a crawl of K legs with cycle time tau: the "
        "periodic frames (DBC GenMsgCycleTime) and every state change of a crawl cycle as a "
        "frame of its own (the same for any gait of K legs: each leg steps once per cycle; "
        "CTRL_STATUS counted at 3K stage changes per cycle, the robust asynchronous "
        "controller's), and the shortest cycle that stays under the limit (--limit, default "
        "10 %). "
        "With LOG (read with python-can: a candump -l log, or .asc, .blf, .csv, .trc by "
        "suffix): every data frame counted by message "
        "kind, with worst-case and exact (real bits, real stuffing) lengths; error, remote "
        "and CAN FD frames are counted but not in the load. Numbers in seconds take decimals "
        "or p/q. See docs/can_protocol.md, 'Bus load'. Exit status 2 for bad input.",
    )
    p.add_argument(
        "log",
        nargs="?",
        metavar="LOG",
        help="a log to measure: candump -l (any suffix but .asc, .blf, .csv, .trc, which "
        "python-can reads in their own format); without LOG: the model",
    )
    p.add_argument(
        "--legs",
        metavar="K",
        help=f"leg nodes, 1..8 (default {DEFAULT_LEGS})",
    )
    p.add_argument(
        "--cycle-time",
        metavar="SECONDS",
        help=f"crawl cycle time tau (default {DEFAULT_CYCLE_S:g}, the controller "
        "application's 12 ticks x 100 ms)",
    )
    p.add_argument(
        "--leg-fb-period",
        metavar="SECONDS",
        help=f"LEG_FB refresh period (default: the DBC's, {DBC_PERIOD_MS / 1000:g})",
    )
    p.add_argument(
        "--act-cmd-period",
        metavar="SECONDS",
        help=f"ACT_CMD refresh period (default: the DBC's, {DBC_PERIOD_MS / 1000:g})",
    )
    p.add_argument(
        "--limit",
        metavar="FRACTION|P%",
        help="the load limit for the shortest cycle, a fraction (0.15) or a percentage (15%%) "
        "(default 10 %%, LM_CAN_BUSLOAD_LIMIT_PERCENT)",
    )
    p.add_argument("--json", action="store_true", help="print the result as a JSON object")
    p.set_defaults(func=cmd_busload)
