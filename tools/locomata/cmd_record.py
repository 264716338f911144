"""``locomata record``: capture a CAN bus to a log file (candump -l by default)."""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from types import FrameType
from typing import TYPE_CHECKING, Any

from locomata.cli import UsageError, json_error

if TYPE_CHECKING:
    from locomata import record


def _bus_option(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"{text!r} is not KEY=VALUE")
    key, value = text.split("=", 1)
    v: Any = value
    for conv in (int, float):
        try:
            v = conv(value)
            break
        except ValueError:
            continue
    if value.lower() in ("true", "false"):
        v = value.lower() == "true"
    return key.strip(), v


class _Progress:
    """One line on a terminal, rewritten in place: frames, rate, elapsed."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.shown = False

    def __call__(self, s: record.Stats) -> None:
        rate = f"{s.rate:>9.1f}" if s.elapsed_s >= 0.5 else " " * 9
        self.stream.write(
            f"\r{s.frames:>10} frames  {rate} frames/s  {s.elapsed_s:>8.1f} s  -> {s.path}"
        )
        self.stream.flush()
        self.shown = True

    def done(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _failed(args: argparse.Namespace, message: str) -> int:
    """Exit status 1: the bus or the file could not be used (JSON too under --json)."""
    print(f"locomata: {message}", file=sys.stderr)
    if args.json:
        json_error(message, interface=args.interface, channel=args.channel)
    return 1


def cmd_record(args: argparse.Namespace) -> int:
    from locomata import record

    if args.duration is not None and not args.duration > 0:
        raise UsageError(f"--duration {args.duration!r} must be a positive number of seconds")
    if args.count is not None and args.count < 1:
        raise UsageError(f"--count {args.count!r} must be at least 1")
    options: dict[str, Any] = dict(args.bus_option or [])
    if args.bitrate is not None:
        options["bitrate"] = args.bitrate
    path = args.output or record.default_name()
    stop = threading.Event()
    caught: list[str] = []

    def handler(signum: int, _frame: FrameType | None) -> None:
        caught.append(signal.Signals(signum).name)
        stop.set()

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        try:
            bus = record.open_bus(args.interface, args.channel, **options)
        except record.RecordError as exc:
            if "unknown interface" in str(exc):
                raise UsageError(str(exc), interface=args.interface) from None
            return _failed(args, str(exc))
        show = args.progress == "always" or (args.progress == "auto" and sys.stderr.isatty())
        prog = _Progress(sys.stderr) if show else None
        try:
            stats = record.record(
                bus, path, stop=stop, duration_s=args.duration, count=args.count, progress=prog
            )
        except record.RecordError as exc:
            return _failed(args, str(exc))
        finally:
            bus.shutdown()
            if prog is not None:
                prog.done()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if caught:
        stats.stopped_by = caught[0]
    summary = {
        "file": stats.path,
        "frames": stats.frames,
        "elapsed_s": round(stats.elapsed_s, 3),
        "frame_rate_hz": round(stats.rate, 1),
        "stopped_by": stats.stopped_by,
        "interface": args.interface,
        "channel": args.channel,
        "errors": stats.errors,
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"recorded {stats.frames} frames in {stats.elapsed_s:.1f} s to {stats.path} "
            f"(stopped by {stats.stopped_by})"
        )
        for e in stats.errors:
            print(f"locomata: {e}", file=sys.stderr)
    return 1 if stats.errors else 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "record",
        help="capture CAN frames from any python-can interface to a log (candump -l default)",
        description="Capture every frame from a python-can interface into a log file whose "
        "format is chosen by its extension (python-can's writers: .log candump -l text, the "
        "default; .asc, .blf, .csv, .trc, ...). A progress line (frames, rate, elapsed) is "
        "shown on a terminal. Ctrl-C (SIGINT) or SIGTERM stops cleanly: frames already "
        "received are drained from the bus and written before the file is closed.",
    )
    p.add_argument(
        "--interface",
        "-i",
        default="socketcan",
        help="python-can interface: socketcan (default), virtual, udp_multicast, ...",
    )
    p.add_argument(
        "--channel",
        "-c",
        default="vcan0",
        help="channel (default vcan0; udp_multicast: a multicast group address)",
    )
    p.add_argument("--bitrate", type=int, help="bit rate for interfaces that set one")
    p.add_argument(
        "--bus-option",
        action="append",
        type=_bus_option,
        metavar="KEY=VALUE",
        help="extra keyword for can.Bus (repeatable), e.g. receive_own_messages=true",
    )
    p.add_argument(
        "--output",
        "-o",
        help="log file; the extension picks the format "
        "(default candump-YYYY-MM-DD_HHMMSS.log in the current folder)",
    )
    p.add_argument("--duration", type=float, metavar="SECONDS", help="stop after this long")
    p.add_argument("--count", type=int, metavar="N", help="stop after N frames")
    p.add_argument(
        "--progress",
        choices=("auto", "always", "never"),
        default="auto",
        help="progress line on stderr (auto: only on a terminal)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_record)
