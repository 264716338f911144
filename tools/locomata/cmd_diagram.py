"""``locomata diagram FILE -o OUT.png|svg|pdf``: Hildebrand's gait diagram of a log or table."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from locomata import analysis_cli, pictures
from locomata.cli import UsageError, json_error


def cmd_diagram(args: argparse.Namespace) -> int:
    from locomata import diagram, pipeline

    try:
        pictures.picture_format(args.output, "-o")
    except pictures.PictureError as exc:
        raise UsageError(str(exc), file=args.file) from None
    if args.cycles < 1:
        raise UsageError(f"--cycles {args.cycles} must be at least 1")
    try:
        result = analysis_cli.run(args)
    except pipeline.AnalyzeError as exc:
        return _failed(args, str(exc))
    inp, a = result.observation, result.analysis
    if a.primary is None:
        return _failed(args, f"{inp.path}: no complete gait cycle to draw")
    try:
        diagram.leg_order(a.legs, args.leg_order)
    except ValueError as exc:  # --leg-order sides with an odd number of legs
        raise UsageError(f"{inp.path}: {exc}", file=args.file) from None
    try:
        info = diagram.draw(
            a,
            args.output,
            cycles=args.cycles,
            title=inp.path,
            source=inp.source,
            dpi=args.dpi,
            order=args.leg_order,
        )
    except OSError as exc:
        raise UsageError(f"cannot write {args.output!r}: {exc.strerror}", file=args.file) from None
    if args.json:
        print(json.dumps(info, indent=2))
    elif info["transitions"]:
        marks = "; ".join(
            f"{m['from'] or '?'} -> {m['to'] or '?'} {m['started_s']:.3f}-{m['completed_s']:.3f} s"
            for m in info["transitions"]
        )
        print(
            f"wrote {info['output']}: {info['cycles_drawn']} cycles "
            f"{info['from_s']:.3f}-{info['to_s']:.3f} s, {len(info['transitions'])} "
            f"transition(s) marked: {marks}"
        )
    else:
        pt = info["point"]
        where = f", (beta, phi_3) = ({pt[0]:.3f}, {pt[1]:.3f})" if pt else ""
        print(
            f"wrote {info['output']}: {info['cycles_drawn']} cycles "
            f"{info['from_s']:.3f}-{info['to_s']:.3f} s of {','.join(info['matrix'])} "
            f"(~{info['name']}, tau {info['tau_s']:.3f} s){where}"
        )
    return 0


def _failed(args: argparse.Namespace, message: str) -> int:
    """Exit status 1: nothing to draw (JSON too under --json)."""
    print(f"locomata: {message}", file=sys.stderr)
    if args.json:
        json_error(message, file=args.file)
    return 1


def register(sub: Any) -> None:
    p = sub.add_parser(
        "diagram",
        help="draw Hildebrand's gait diagram and the gait's point on the (beta, phi) square",
        description="Analyze FILE as `locomata analyze` does (same options) and draw the "
        "reported gait: support bars per leg over several cycles, time in seconds and in "
        "fractions of the cycle, and (quadrupeds) its point on Hildebrand's partition of the "
        "(beta, phi_3) square of regular symmetric gaits. A log that changes gait or speed "
        "is drawn from --cycles cycles before its first transition to --cycles cycles after "
        "its last, each transition a shaded span (switch to entry) labelled with the gaits "
        "on either side.",
    )
    analysis_cli.add_common(p)
    p.add_argument(
        "-o", "--output", required=True, help="picture to write: OUT.png, OUT.svg or OUT.pdf"
    )
    pictures.add_picture_args(p, default_dpi=pictures.DIAGRAM_DPI)
    p.add_argument(
        "--cycles",
        type=int,
        default=4,
        help="cycles to draw (default 4); with transitions: cycles drawn before the first and "
        "after the last",
    )
    p.add_argument(
        "--leg-order",
        choices=("auto", "numbers", "sides"),
        default="auto",
        help="legs top to bottom: numbers = leg 1 at the top, 1..k (LF RF LH RH); sides = "
        "left legs front to back, then right legs (L1 L2 L3 R1 R2 R3), as insect gait "
        "diagrams are drawn; auto (default) = sides for 6 and 8 legs, numbers otherwise",
    )
    p.add_argument("--json", action="store_true", help="print what was drawn as JSON")
    p.set_defaults(func=cmd_diagram)
