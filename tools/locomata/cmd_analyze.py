"""``locomata analyze FILE``: the gait walked, recovered from a CAN log or a footfall table.

See docs/tools.md for the method, the thresholds and examples; :mod:`locomata.reconstruct`
for the pipeline.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from locomata import footfall, logs, reconstruct
from locomata.cli import UsageError

LEG_FB_BASE = 0x180
CTRL_STATUS = 0x180
SOURCES = ("contact", "command", "hbits")
SOURCE_HELP = {
    "contact": "LEG_FB contact bit of each leg (the feet: 1 = on the ground = state 0)",
    "command": "CTRL_STATUS legs byte (the controller's commanded leg states, its gait row)",
    "hbits": "LEG_FB hip feedback h1 h2 h3 (transfer = the return stroke, see docs/tools.md)",
}


@dataclass
class Input:
    """What was read, for the report."""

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
    refresh_s: float | None = None
    losses: dict[int, reconstruct.Loss] = field(default_factory=dict)
    hbit_odd: dict[int, int] = field(default_factory=dict)
    tracks: list[reconstruct.LegTrack] = field(default_factory=list)


class AnalyzeError(Exception):
    """Input that holds no answer (empty, no complete cycle): exit status 1."""


def _leg_count(log: logs.LogData, legs: int | None, source: str) -> int:
    present = [n for n in range(1, 9) if log.id_counts.get(LEG_FB_BASE + n, 0) > 0]
    if legs is not None:
        return legs
    if not present:
        if source == "command":
            raise UsageError(f"{log.path}: no LEG_FB frames to count the legs from; give --legs K")
        raise AnalyzeError(f"{log.path}: no LEG_FB frames (ids 0x181-0x188) in the log")
    return max(present)


def load(
    path: str,
    *,
    source: str = "contact",
    legs: int | None = None,
    reader: str = "auto",
    skip_bad: bool = False,
    refresh_s: float | None = None,
) -> Input:
    """Read a log or footfall table into one track per leg (raises LogError/FootfallError for
    malformed input, AnalyzeError when there is nothing to analyze)."""
    p = Path(path)
    if not p.exists():
        raise UsageError(f"{path}: no such file")
    if p.suffix.lower() == ".csv" and footfall.looks_like_footfall(p):
        table = footfall.read_footfall(p, skip_bad=skip_bad)
        k = legs if legs is not None else table.legs
        inp = Input(path, "footfall", "footfall", k, skipped=list(table.skipped))
        inp.frames = len(table.events)
        inp.t0_s = 0.0
        inp.span_s = table.end_s - table.start_s
        for leg in range(1, k + 1):
            evs = [(e.time_s, e.state) for e in table.events if e.leg == leg]
            tr = reconstruct.track_from_events(leg, evs, table.start_s, table.end_s)
            if tr is not None:
                inp.tracks.append(tr)
        return inp
    ids = [CTRL_STATUS] if source == "command" else [LEG_FB_BASE + n for n in range(1, 9)]
    keep = ("legs", "seq") if source == "command" else ("contact", "h1", "h2", "h3", "seq")
    log = logs.read_log(path, ids, skip_bad=skip_bad, reader=reader, signals=keep)
    if log.frames == 0:
        raise AnalyzeError(f"{path}: empty log: no CAN frames")
    k = _leg_count(log, legs, source)
    db = logs.database()
    inp = Input(
        path,
        logs._suffix(path),
        source,
        k,
        reader=log.reader,
        frames=log.frames,
        decoded=len(log.decoded),
        t0_s=log.t0_s,
        span_s=log.span_us / 1e6,
        ignored=log.ignored,
        skipped=list(log.skipped),
    )
    if source == "command":
        cyc = db.get_message_by_frame_id(CTRL_STATUS).cycle_time
        inp.refresh_s = refresh_s if refresh_s is not None else (cyc or 100) / 1000
        d = log.decoded.select(CTRL_STATUS)
        if len(d) == 0:
            raise AnalyzeError(f"{path}: no CTRL_STATUS frames (id 0x180) in the log")
        t = d.t_us / 1e6
        loss = reconstruct.seq_losses(t, d.signals["seq"], inp.refresh_s)
        inp.losses[0] = loss
        for leg in range(1, k + 1):
            m = (d.signals["legs"] >> (leg - 1)) & 1
            tr = reconstruct.track_from_samples(leg, t, m, loss.uncertain)
            if tr is not None:
                inp.tracks.append(tr)
        return inp
    cyc = db.get_message_by_frame_id(LEG_FB_BASE + 1).cycle_time
    inp.refresh_s = refresh_s if refresh_s is not None else (cyc or 40) / 1000
    for leg in range(1, k + 1):
        d = log.decoded.select(
            LEG_FB_BASE + leg, ("contact", "seq") if source == "contact" else None
        )
        if len(d) == 0:
            continue
        t = d.t_us / 1e6
        loss = reconstruct.seq_losses(t, d.signals["seq"], inp.refresh_s)
        inp.losses[leg] = loss
        if source == "contact":
            m = 1 - d.signals["contact"]
            tr = reconstruct.track_from_samples(leg, t, m, loss.uncertain)
        else:
            states, odd = reconstruct.hbit_states(d.signals["h1"], d.signals["h2"], d.signals["h3"])
            if odd:
                inp.hbit_odd[leg] = odd
            known = [i for i, s in enumerate(states) if s is not None]
            tr = None
            if known:
                i0 = known[0]
                tr = reconstruct.track_from_samples(
                    leg,
                    t[i0:].tolist(),
                    [int(s) for s in states[i0:] if s is not None],
                    loss.uncertain,
                )
        if tr is not None:
            inp.tracks.append(tr)
    return inp


def run(inp: Input, options: reconstruct.Options) -> reconstruct.Analysis:
    try:
        return reconstruct.analyze_tracks(inp.tracks, inp.legs, options)
    except reconstruct.NoCycleError as exc:
        raise AnalyzeError(f"{inp.path}: {exc}") from None


# ---------------------------------------------------------------------------------------------
# Report


def _f(x: float) -> float:
    return round(float(x), 6)


def _segment_json(s: reconstruct.Segment) -> dict[str, Any]:
    return {
        "start_s": _f(s.start_s),
        "end_s": _f(s.end_s),
        "cycles": len(s.cycles),
        "matrix": list(s.matrix),
        "durations": [_f(x) for x in s.durations],
        "tau": s.tau,
        "beta": list(s.beta),
        "phi": list(s.phi),
        **{k: v for k, v in s.properties.items()},
        "name": s.nearest["name"] if s.nearest else None,
        "nearest": s.nearest,
        "stats": _stats_json(s),
    }


def _stats_json(s: reconstruct.Segment) -> dict[str, Any]:
    return {
        "cycles": len(s.cycles),
        "tau": s.stats_tau.as_json(),
        "beta": [x.as_json() for x in s.stats_beta],
        "phi": [x.as_json() for x in s.stats_phi],
    }


def report_json(
    inp: Input, a: reconstruct.Analysis | None, error: str | None = None
) -> dict[str, Any]:
    out: dict[str, Any] = {
        "file": inp.path,
        "input": inp.kind,
        "reader": inp.reader or None,
        "source": inp.source,
        "legs": inp.legs,
        "frames": inp.frames,
        "skipped_lines": len(inp.skipped),
        "skipped": [{"line": ln, "reason": r} for ln, r in inp.skipped],
    }
    if inp.kind != "footfall":
        out["t0_s"] = inp.t0_s
        out["decoded_frames"] = inp.decoded
        out["ignored_frames"] = inp.ignored
        out["refresh_s"] = inp.refresh_s
        out["lost_frames"] = {
            ("ctrl_status" if k == 0 else str(k)): {
                "frames": v.frames,
                "missing": v.missing,
                "gaps": v.gaps,
                "repeated": v.repeated,
                "uncertain": [[_f(x), _f(y)] for x, y in v.uncertain],
            }
            for k, v in sorted(inp.losses.items())
        }
        if inp.hbit_odd:
            out["hbit_inconsistent_frames"] = {str(k): v for k, v in inp.hbit_odd.items()}
    seg = a.primary if a is not None else None
    keys = ("matrix", "durations", "beta", "phi", "tau", "name", "cycles", "stats")
    if seg is None:
        out.update(dict.fromkeys(keys))
        out["cycles"] = 0
    else:
        sj = _segment_json(seg)
        out.update(sj)
        del out["start_s"], out["end_s"]
    if a is not None:
        out["debounce"] = {
            "threshold_s": a.options.debounce_s,
            "removed": {str(k): len(v) for k, v in sorted(a.debounce_removed.items())},
        }
        out["merge"] = {
            "threshold_s": _f(a.merge_threshold_s),
            "rule": (
                f"{a.options.merge * 100:g}% of the median cycle"
                if a.options.merge_is_fraction
                else "seconds"
            ),
            "median_cycle_s": _f(a.median_cycle_s) if a.median_cycle_s is not None else None,
            "merged_rows": [
                {
                    "start_s": _f(m.start_s),
                    "duration_s": _f(m.duration_s),
                    "row": m.row,
                    "merged_at_s": _f(m.merged_at_s),
                    "events": [
                        {"leg": leg, "state": st, "time_s": _f(t)} for leg, st, t in m.events
                    ],
                }
                for m in a.merged_rows
            ],
            "cancelled": [{"leg": leg, "time_s": _f(t)} for leg, t in a.cancelled],
        }
        out["window_s"] = [_f(a.window[0]), _f(a.window[1])]
        out["cycle_counts"] = {
            "valid": a.count("valid"),
            "invalid": a.count("invalid"),
            "uncertain": a.count("uncertain"),
            "partial": len(a.partial),
        }
        out["partial_cycles"] = [[_f(x), _f(y)] for x, y in a.partial]
        out["rejected_cycles"] = [
            {"start_s": _f(c.start_s), "end_s": _f(c.end_s), "status": c.status, "reason": c.reason}
            for c in a.cycles
            if c.status != "valid"
        ]
        out["segments"] = [_segment_json(s) for s in a.segments]
        out["gaits"] = [_segment_json(g) for g in a.gaits]
    if error is not None:
        out["error"] = error
    return out


FORMAT_NAMES = {
    ".log": "candump -l",
    ".asc": "Vector ASC",
    ".blf": "Vector BLF",
    ".csv": "python-can CSV",
    ".trc": "PEAK TRC",
}


def _pct(x: float) -> str:
    return f"{x:.3f}"


def report_text(inp: Input, a: reconstruct.Analysis) -> str:
    lines: list[str] = []
    w = lines.append
    if inp.kind == "footfall":
        w(f"file      {inp.path} (footfall table, {inp.frames} events, {inp.legs} legs)")
    else:
        w(
            f"file      {inp.path} ({FORMAT_NAMES.get(inp.kind, inp.kind)}, {inp.frames} frames "
            f"over {inp.span_s:.3f} s, "
            f"{inp.reader} reader; times from the first frame)"
        )
        w(f"source    {inp.source}: {SOURCE_HELP[inp.source]}; legs 1..{inp.legs}")
    if inp.skipped:
        w(
            f"skipped   {len(inp.skipped)} bad line(s) (--skip-bad), first: line "
            f"{inp.skipped[0][0]}: {inp.skipped[0][1]}"
        )
    if inp.losses:
        parts = []
        for k, v in sorted(inp.losses.items()):
            who = "CTRL_STATUS" if k == 0 else f"leg {k}"
            if v.missing or v.repeated:
                extra = f", {len(v.uncertain)} interval(s) uncertain" if v.uncertain else ""
                parts.append(f"{who}: {v.missing} lost in {v.gaps} gap(s){extra}")
        w(
            "frames    "
            + ("; ".join(parts) if parts else "no frames lost (sequence counters contiguous)")
            + (f" [refresh period {inp.refresh_s * 1000:g} ms]" if inp.refresh_s else "")
        )
    if inp.hbit_odd:
        w(
            "h-bits    inconsistent patterns: "
            + ", ".join(f"leg {k}: {v} frame(s)" for k, v in sorted(inp.hbit_odd.items()))
        )
    o = a.options
    removed = sum(len(v) for v in a.debounce_removed.values())
    detail = ", ".join(f"leg {k}: {len(v)}" for k, v in sorted(a.debounce_removed.items()))
    w(
        f"debounce  {o.debounce_s * 1000:g} ms: {removed} chatter run(s) removed"
        + (f" ({detail})" if detail else "")
    )
    rule = (
        f"{o.merge * 100:g}% of the median cycle"
        + (f" ({a.median_cycle_s:.3f} s)" if a.median_cycle_s is not None else "")
        if o.merge_is_fraction
        else "given"
    )
    w(
        f"merge     rows shorter than {a.merge_threshold_s * 1000:.1f} ms ({rule}): "
        f"{len(a.merged_rows)} merged"
        + (
            " (their events moved to one instant: leg 1's, else their mean)"
            if a.merged_rows
            else ""
        )
    )
    groups: list[list[reconstruct.MergedRow]] = []
    for m in a.merged_rows:
        if groups and groups[-1][0].events == m.events:
            groups[-1].append(m)
        else:
            groups.append([m])
    for grp in groups[:8]:
        rows = ", ".join(f"{m.row} {m.duration_s * 1000:.1f} ms" for m in grp)
        evs = ", ".join(
            f"leg {leg} {'down' if st == 0 else 'up'} {t:.3f}" for leg, st, t in grp[0].events
        )
        w(f"            at {grp[0].merged_at_s:.3f} s: {rows} [{evs}]")
    if len(groups) > 8:
        w(f"            ... {len(groups) - 8} more instants (see --json: merge.merged_rows)")
    rejected = [c for c in a.cycles if c.status != "valid"]
    for c in rejected[:10]:
        w(f"            {c.start_s:.3f}-{c.end_s:.3f} s {c.status}: {c.reason}")
    if len(rejected) > 10:
        w(f"            ... {len(rejected) - 10} more (see --json: rejected_cycles)")
    if len(a.segments) > 1 or len(a.gaits) > 1:
        w("segments  (consecutive valid cycles with one matrix; a new one where the gait changes)")
        for si, seg in enumerate(a.segments, 1):
            nm = seg.nearest["name"] if seg.nearest else "?"
            w(
                f"  {si:>2}. {seg.start_s:8.3f}-{seg.end_s:8.3f} s  {len(seg.cycles):>4} cycle(s)  "
                f"{','.join(seg.matrix)}  tau {seg.tau:.3f} s  ~{nm}"
            )
    for gi, s in enumerate(a.gaits):
        w("")
        if gi == 0:
            w(f"gait: {len(s.cycles)} valid cycle(s) with this matrix (the answer)")
        else:
            w(f"other gait: {len(s.cycles)} valid cycle(s)")
        w("  row  G" + " " * max(1, inp.legs - 1) + "  t (s)   t/tau")
        for r, (row, t) in enumerate(zip(s.matrix, s.durations, strict=True)):
            w(f"  {r:>3}  {row}  {t:7.3f}  {t / s.tau:6.3f}")
        w(f"  tau  = {s.tau:.3f} s")
        w("  beta = " + " ".join(_pct(b) for b in s.beta))
        w("  phi  = " + " ".join(_pct(p) for p in s.phi) + "   (phi_2..phi_k, Definition 8)")
        pr = s.properties
        yes = lambda b, n: n if b else f"not {n}"  # noqa: E731
        w(
            "  G is  "
            + ", ".join(
                [
                    yes(pr["connected"], "connected"),
                    yes(pr["singular"], "singular"),
                    yes(pr["markov"], "Markov"),
                    yes(pr["regularly_realizable"], "regularly realizable"),
                    yes(pr["symmetrically_realizable"], "symmetrically realizable"),
                ]
            )
        )
        pairs = pr["symmetric_pairs"]
        w(
            f"  measured (within {pr['tolerance']:g}): "
            + ", ".join(
                [
                    yes(pr["regular"], "regular"),
                    yes(pr["symmetric"], "symmetric")
                    + (f" (pairs {', '.join(f'{i}-{j}' for i, j in pairs)})" if pairs else ""),
                ]
            )
        )
        if s.nearest:
            n = s.nearest
            how = "same matrix" if n["same_matrix"] else "different matrix"
            w(f"  nearest catalog gait: {n['name']} ({how}, formula distance {n['distance']:.3f})")
            others = [x for x in n["same_matrix_names"] if x != n["name"]]
            if others:
                w(f"  same matrix in the catalog: {', '.join(others)}")
        st = s.stats_tau
        w(f"  over {len(s.cycles)} cycle(s), mean +- std:  tau {st.mean:.4f} +- {st.std:.4f} s")
        w("    beta " + "  ".join(f"{x.mean:.4f}+-{x.std:.4f}" for x in s.stats_beta))
        w("    phi  " + "  ".join(f"{x.mean:.4f}+-{x.std:.4f}" for x in s.stats_phi))
        if pr["singular"] and a.merged_rows:
            w("  singular: rows shorter than the merge threshold were merged (listed above)")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# CLI


def parse_merge(text: str) -> tuple[float, bool]:
    """``0.02`` (seconds) or ``2%`` (of the median cycle time)."""
    t = text.strip()
    try:
        if t.endswith("%"):
            v = float(t[:-1]) / 100
            frac = True
        else:
            v = float(t)
            frac = False
    except ValueError:
        raise UsageError(f"--merge {text!r}: give seconds (0.02) or a percentage (2%)") from None
    if not math.isfinite(v) or v < 0 or (frac and v >= 0.5):
        raise UsageError(f"--merge {text!r} is out of range (seconds >= 0, or 0% to <50%)")
    return v, frac


def _positive(name: str, v: float | None, allow_zero: bool = True) -> None:
    if v is None:
        return
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise UsageError(
            f"{name} {v!r} must be a {'non-negative' if allow_zero else 'positive'} number"
        )


def add_common(p: argparse.ArgumentParser) -> None:
    """Options shared by analyze and diagram."""
    p.add_argument("file", help="candump -l .log, .asc, .blf, .csv, .trc, or a footfall CSV")
    p.add_argument(
        "--source",
        choices=SOURCES,
        default="contact",
        help="which leg state to reconstruct (default contact): "
        + "; ".join(f"{k}: {v}" for k, v in SOURCE_HELP.items()),
    )
    p.add_argument(
        "--legs",
        type=int,
        help="number of legs k (default: from the LEG_FB ids "
        "present, or the highest leg in a footfall table)",
    )
    p.add_argument(
        "--debounce",
        type=float,
        default=0.010,
        metavar="SECONDS",
        help="runs of a leg state shorter than this are contact chatter and are "
        "removed (default 0.010 s)",
    )
    p.add_argument(
        "--merge",
        default="2%",
        metavar="SECONDS|P%",
        help="rows shorter than this are merged (near-simultaneous events): seconds, "
        "or a percentage of the median cycle time (default 2%%)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.02,
        help="tolerance on beta and phi for calling the measured gait regular or "
        "symmetric (default 0.02)",
    )
    p.add_argument(
        "--refresh",
        type=float,
        metavar="SECONDS",
        help="refresh period of the source frames; a gap with lost frames longer "
        "than this makes the interval uncertain (default: the DBC's cycle time)",
    )
    p.add_argument(
        "--reader",
        choices=("auto", "fast", "python-can"),
        default="auto",
        help="candump .log reader: the fast path (auto; a compiled line scanner, or numpy "
        "when it is not built) or python-can's LogReader + cantools (same result, about "
        "70x slower); other formats use python-can",
    )
    p.add_argument(
        "--skip-bad",
        action="store_true",
        help="skip malformed lines/rows and bad frames (counted and listed) instead "
        "of stopping with exit status 2",
    )


def options_from(args: argparse.Namespace) -> reconstruct.Options:
    _positive("--debounce", args.debounce)
    _positive("--tolerance", args.tolerance)
    _positive("--refresh", args.refresh, allow_zero=False)
    if args.legs is not None and not 1 <= args.legs <= 8:
        raise UsageError(f"--legs {args.legs} is outside 1..8")
    merge, frac = parse_merge(args.merge)
    return reconstruct.Options(
        debounce_s=args.debounce, merge=merge, merge_is_fraction=frac, tolerance=args.tolerance
    )


def load_and_run(args: argparse.Namespace) -> tuple[Input, reconstruct.Analysis]:
    """Shared by analyze and diagram: bad input becomes UsageError (exit 2)."""
    options = options_from(args)
    try:
        inp = load(
            args.file,
            source=args.source,
            legs=args.legs,
            reader=args.reader,
            skip_bad=args.skip_bad,
            refresh_s=args.refresh,
        )
    except (logs.LogError, footfall.FootfallError) as exc:
        raise UsageError(str(exc)) from None
    return inp, run(inp, options)


def cmd_analyze(args: argparse.Namespace) -> int:
    try:
        inp, a = load_and_run(args)
    except AnalyzeError as exc:
        if args.json:
            print(json.dumps({"file": args.file, "matrix": None, "error": str(exc)}))
        print(f"locomata: {exc}", file=__import__("sys").stderr)
        return 1
    if a.primary is None:
        msg = (
            f"{inp.path}: no complete gait cycle ({a.count('invalid')} not gait cycles, "
            f"{a.count('uncertain')} uncertain, {len(a.partial)} partial)"
        )
        if args.json:
            print(json.dumps(report_json(inp, a, msg), indent=2))
        else:
            print(report_text(inp, a))
        print(f"locomata: {msg}", file=__import__("sys").stderr)
        return 1
    if args.json:
        print(json.dumps(report_json(inp, a), indent=2))
    else:
        print(report_text(inp, a))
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
        "cycles, gait changes and lost frames are handled and reported. Exit status: 0 "
        "answer, 1 no complete cycle in the data, 2 malformed input.",
    )
    add_common(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_analyze)


__all__ = ["Input", "load", "load_and_run", "register", "report_json", "report_text", "run"]

_ = np  # numpy arrays flow through Input.tracks construction
