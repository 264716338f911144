"""The analyze report: one :class:`locomata.pipeline.Result`, rendered as JSON or as text.

JSON keys follow the project's convention: measured times are floats in seconds with an
``_s`` suffix (``tau_s``, ``durations_s``, ``t0_s``, ...), fractions (``beta``, ``phi``)
floats in 0..1 without a suffix.
"""

from __future__ import annotations

import math
from typing import Any

from locomata import reconstruct
from locomata.pipeline import Result
from locomata.readers import undecoded_text
from locomata.sources import SOURCE_HELP


def _f(x: float) -> float:
    return round(float(x), 6)


def _segment_json(s: reconstruct.Segment) -> dict[str, Any]:
    return {
        "start_s": _f(s.start_s),
        "end_s": _f(s.end_s),
        "cycles": len(s.cycles),
        "matrix": list(s.matrix),
        "durations_s": [_f(x) for x in s.durations],
        "tau_s": s.tau,
        "beta": list(s.beta),
        "phi": list(s.phi),
        **{k: v for k, v in s.properties.items()},
        "name": s.nearest["name"] if s.nearest else None,
        "catalog_name": s.catalog_name,
        "nearest": s.nearest,
        "stats": _stats_json(s),
    }


def _stats_json(s: reconstruct.Segment) -> dict[str, Any]:
    return {
        "cycles": len(s.cycles),
        "tau_s": s.stats_tau.as_json(),
        "beta": [x.as_json() for x in s.stats_beta],
        "phi": [x.as_json() for x in s.stats_phi],
    }


def _label(s: reconstruct.Segment) -> str:
    """A segment's gait for the text report: its catalog name, else ~nearest."""
    if s.catalog_name is not None:
        return s.catalog_name
    return "~" + s.nearest["name"] if s.nearest else "?"


def transition_json(a: reconstruct.Analysis, t: reconstruct.Transition) -> dict[str, Any]:
    """One transition: the segments on either side (1-based numbers into ``segments``),
    their gaits, the instants (docs/tools.md, "Segments and transitions") and the rows."""
    index = {id(s): i for i, s in enumerate(a.segments, 1)}
    return {
        "kind": t.kind,
        "from": t.before.catalog_name,
        "to": t.after.catalog_name,
        "from_segment": index[id(t.before)],
        "to_segment": index[id(t.after)],
        "from_matrix": list(t.before.matrix),
        "to_matrix": list(t.after.matrix),
        "from_tau_s": t.before.tau,
        "to_tau_s": t.after.tau,
        "last_cycle_end_s": _f(t.last_cycle_end_s),
        "started_s": _f(t.started_s),
        "completed_s": _f(t.completed_s),
        "first_cycle_start_s": _f(t.first_cycle_start_s),
        "duration_s": _f(t.completed_s - t.started_s),
        "rows": [
            {"row": r.row, "start_s": _f(r.start_s), "duration_s": _f(r.duration_s)} for r in t.rows
        ],
        "cycles_between": dict(sorted(t.between.items())),
        "through_segments": [index[id(s)] for s in t.through],
    }


def report_json(result: Result, error: str | None = None) -> dict[str, Any]:
    """The report as a JSON object (``error``: why the answer is missing, exit status 1)."""
    inp, a = result.observation, result.analysis
    out: dict[str, Any] = {
        "file": inp.path,
        "input": inp.kind,
        "reader": inp.reader or None,
        "source": inp.source,
        "legs": inp.legs,
        "frames": inp.frames,
        "skipped_lines": len(inp.skipped),
        "skipped": [{inp.unit: ln, "reason": r} for ln, r in inp.skipped],
    }
    if inp.kind != "footfall":
        out["t0_s"] = inp.t0_s
        out["decoded_frames"] = inp.decoded
        out["ignored_frames"] = inp.ignored
        out["undecoded_frames"] = dict(inp.undecoded)
        out["refresh_s"] = inp.refresh_s
        out["legs_missing"] = list(inp.legs_missing)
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
    seg = a.primary
    keys = ("matrix", "durations_s", "beta", "phi", "tau_s", "name", "cycles", "stats")
    if seg is None:
        out.update(dict.fromkeys(keys))
        out["cycles"] = 0
    else:
        sj = _segment_json(seg)
        out.update(sj)
        del out["start_s"], out["end_s"]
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
                "events": [{"leg": leg, "state": st, "time_s": _f(t)} for leg, st, t in m.events],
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
    out["partial_cycles_s"] = [[_f(x), _f(y)] for x, y in a.partial]
    out["rejected_cycles"] = [
        {"start_s": _f(c.start_s), "end_s": _f(c.end_s), "status": c.status, "reason": c.reason}
        for c in a.cycles
        if c.status != "valid"
    ]
    out["segments"] = [_segment_json(s) for s in a.segments]
    out["tau_change"] = a.options.tau_change if math.isfinite(a.options.tau_change) else None
    out["min_cycles"] = a.options.min_cycles
    transient = {id(s) for t in a.transitions for s in t.through}
    for sj, s in zip(out["segments"], a.segments, strict=True):
        sj["transient"] = id(s) in transient
    out["transitions"] = [transition_json(a, t) for t in a.transitions]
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


def report_text(result: Result) -> str:
    """The report as text (the answer first, then how it was found)."""
    inp, a = result.observation, result.analysis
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
    if inp.legs_missing:
        w(
            "missing   no LEG_FB frames of leg(s) "
            + ", ".join(str(n) for n in inp.legs_missing)
            + f" (legs 1..{inp.legs}; their tracks are absent)"
        )
    if inp.skipped:
        w(
            f"skipped   {len(inp.skipped)} bad {inp.unit}(s) (--skip-bad), first: {inp.unit} "
            f"{inp.skipped[0][0]}: {inp.skipped[0][1]}"
        )
    other = undecoded_text(inp.undecoded)
    if other:
        total = sum(inp.undecoded.values())
        w(f"other     {total} frame(s) not decoded (counted, never decoded): {other}")
    if inp.losses:
        parts = []
        for k, v in sorted(inp.losses.items()):
            who = "CTRL_STATUS" if k == 0 else f"leg {k}"
            if v.missing or v.repeated:
                extra = f", {len(v.uncertain)} interval(s) uncertain" if v.uncertain else ""
                if v.repeated:
                    extra += f", {v.repeated} repeated (duplicate sequence number)"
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
        step = (
            f"or where tau steps by more than {o.tau_change * 100:g}%"
            if math.isfinite(o.tau_change)
            else "tau steps not split: --tau-change inf"
        )
        w(
            "segments  (consecutive valid cycles with one matrix; a new one where the gait "
            f"changes {step}; ~ = nearest, not a catalog gait)"
        )
        transient = {id(s) for t in a.transitions for s in t.through}
        for si, seg in enumerate(a.segments, 1):
            w(
                f"  {si:>2}. {seg.start_s:8.3f}-{seg.end_s:8.3f} s  {len(seg.cycles):>4} cycle(s)  "
                f"{','.join(seg.matrix)}  tau {seg.tau:.3f} s  {_label(seg)}"
                + ("  (transient: inside a transition)" if id(seg) in transient else "")
            )
    if a.transitions:
        w(
            "transitions (switch = last row of the first gait ends, entry = first row of the "
            "second begins; rows observed in between)"
        )
        for ti, tr in enumerate(a.transitions, 1):
            rows = " ".join(f"{r.row}/{r.duration_s:.3f}" for r in tr.rows[:12])
            more = f" ... {len(tr.rows) - 12} more" if len(tr.rows) > 12 else ""
            w(
                f"  {ti:>2}. {tr.kind:<5} {_label(tr.before)} (tau {tr.before.tau:.3f} s) -> "
                f"{_label(tr.after)} (tau {tr.after.tau:.3f} s): switch {tr.started_s:.3f} s, "
                f"entry {tr.completed_s:.3f} s ({tr.completed_s - tr.started_s:.3f} s, "
                f"{len(tr.rows)} row(s)); cycles {tr.last_cycle_end_s:.3f} / "
                f"{tr.first_cycle_start_s:.3f} s"
            )
            if tr.through:
                idx = {id(s): i for i, s in enumerate(a.segments, 1)}
                w(
                    "      through transient segment(s) "
                    + ", ".join(str(idx[id(s)]) for s in tr.through)
                )
            if rows:
                w(f"      rows (row/s): {rows}{more}")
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

        def yes(b: bool, n: str) -> str:
            return n if b else f"not {n}"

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
