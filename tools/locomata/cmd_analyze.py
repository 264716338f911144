"""``locomata analyze FILE``: the gait walked, recovered from a CAN log or a footfall table.

See docs/tools.md for the method, the thresholds and examples; :mod:`locomata.pipeline` for
the pipeline and :mod:`locomata.report` for the report.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from locomata import analysis_cli
from locomata.cli import json_error


def cmd_analyze(args: argparse.Namespace) -> int:
    from locomata import pipeline, report

    try:
        result = analysis_cli.run(args)
    except pipeline.AnalyzeError as exc:
        if args.json:
            json_error(str(exc), file=args.file, matrix=None, **exc.context)
        print(f"locomata: {exc}", file=sys.stderr)
        return 1
    a = result.analysis
    if a.primary is None:
        msg = (
            f"{result.observation.path}: no complete gait cycle ({a.count('invalid')} not gait "
            f"cycles, {a.count('uncertain')} uncertain, {len(a.partial)} partial)"
        )
        if args.json:
            print(json.dumps(report.report_json(result, msg), indent=2))
        else:
            print(report.report_text(result))
        print(f"locomata: {msg}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(report.report_json(result), indent=2))
    else:
        print(report.report_text(result))
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "analyze",
        help="recover the gait (G, t, tau, beta, phi, properties, catalog name) from a CAN log "
        "or a footfall table",
        description="Reconstruct each leg's state function from a CAN log (any python-can "
        "format, decoded with the project DBC) or a footfall table (CSV time_s,leg,event), "
        "find the gait cycles (leg 1 landing to leg 1 landing), and report the canonical gait "
        "matrix G, row durations t (s), tau, beta, phi, its properties, the nearest catalog "
        "gait and cycle-to-cycle statistics. Chatter, near-simultaneous events, partial "
        "cycles and lost frames are handled and reported; a log that changes gait or speed "
        "is cut into segments (each with its own G, t, tau, beta, phi and catalog name) and "
        "every transition between them is reported with its switch and entry times and "
        "the rows in between (docs/tools.md, 'Segments and transitions'). Exit status: 0 "
        "answer, 1 no complete cycle in the data, 2 malformed input.",
    )
    analysis_cli.add_common(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_analyze)
