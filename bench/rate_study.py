#!/usr/bin/env python3
"""The rate study's table and figure (issue 13 item 5; docs/studies.md "The rate study").

Reads a finished ``locomata sweep studies/rate_claim.toml -o DIR`` (its ``runs.jsonl``: every
run's whole summary) and prints, per gait and controller, how many runs kept the commanded
gait, how many showed a wrong sequence, a fault or a fall.  ``--doc FILE`` replaces the text
between ``<!-- rate-study: begin -->`` and ``<!-- rate-study: end -->`` in FILE with the
table; ``--figure FILE.png`` draws the fraction of runs that keep the gait against the
profile's mean support rate and against its range (max - min), one panel per gait.

A run's outcome, from host_sim's summary (docs/simulator.md, "Summary keys"):

* **wrong sequence** -- a steady cycle (every complete cycle after the first) whose observed
  gait matrix is not the commanded one: ``matching_cycles < steady_cycles``;
* **fault** -- the supervisor stopped the machine while walking (``faults_walking > 0``);
* **fell** -- the torso touched the ground or tipped (``fell``);
* **tipped** -- none of these, but the static stability margin (from the model: the centre of
  mass against the feet whose switches are closed) went to zero or below at some moment
  (``min_stability_margin_m <= 0``): the sequence was kept, the machine rocked onto an edge;
* **kept the gait** -- none of these, at least one steady cycle and the margin above zero
  throughout.

Run by ``make study-rates``; ``--check-async`` exits 1 when an asynchronous run did not keep
the gait (the test of the small study uses it).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

BEGIN = "<!-- rate-study: begin -->"
END = "<!-- rate-study: end -->"
GAITS = ("crawl", "hexapod_wave", "hexapod_ripple")
CONTROLLERS = ("sync", "async", "async_robust")
ASYNC = ("async", "async_robust")


def outcome(s: dict[str, Any]) -> str:
    """'kept', 'tipped', 'wrong_sequence', 'fault', 'fell' or 'no_cycle' (the first that
    applies, in the order fell, fault, wrong sequence, no steady cycle, tipped)."""
    if s["fell"]:
        return "fell"
    if s["faults_walking"] > 0:
        return "fault"
    if s["steady_cycles"] >= 1 and s["matching_cycles"] < s["steady_cycles"]:
        return "wrong_sequence"
    if s["steady_cycles"] < 1:
        return "no_cycle"
    if s["min_stability_margin_m"] <= 0:
        return "tipped"
    return "kept"


def load(run_dir: Path) -> list[dict[str, Any]]:
    """The summaries of the sweep's records (locomata.sweep.results.load_records: a later
    record of a run replaces an earlier one, a cut-off line is skipped); every run must have
    completed."""
    from locomata.sweep.results import RECORDS, load_records

    path = run_dir / RECORDS
    if not path.exists():
        sys.exit(
            f"rate_study: {path}: no such file (run the study first: make study-rates)"
        )
    out = []
    for h, rec in load_records(path).items():
        if rec.get("status") != "ok" or not isinstance(rec.get("summary"), dict):
            sys.exit(
                f"rate_study: {path}: run {h} did not complete: {rec.get('error')}"
            )
        out.append(rec["summary"])
    return out


def wrong_seq_cycles(s: dict[str, Any]) -> int:
    return (
        int(s["steady_cycles"] - s["matching_cycles"]) if s["steady_cycles"] >= 1 else 0
    )


def table(summaries: list[dict[str, Any]]) -> tuple[str, dict[str, Any]]:
    cells: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for s in summaries:
        cells[(s["gait"], s["controller"])].append(s)
    profiles = {s["hip_rate_profile"] for s in summaries}
    lines = [
        (
            f"{len(summaries)} runs: {len(profiles)} rate profiles x "
            f"{len(cells)} gait-controller cells."
        ),
        "",
        (
            "| gait | controller | runs | kept the gait | tipped | wrong sequence "
            "| fault (first fault) | fell | steady cycles (wrong) "
            "| least margin of the runs that kept the gait | failure rate |"
        ),
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    data: dict[str, Any] = {}
    for gait in GAITS:
        for ctl in CONTROLLERS:
            runs = cells.get((gait, ctl), [])
            if not runs:
                continue
            n = len(runs)
            counts: dict[str, int] = defaultdict(int)
            for s in runs:
                counts[outcome(s)] += 1
            cyc = sum(int(s["steady_cycles"]) for s in runs)
            wrong = sum(wrong_seq_cycles(s) for s in runs)
            kept = [s["min_stability_margin_m"] for s in runs if outcome(s) == "kept"]
            margin = min(kept) if kept else None
            first: dict[str, int] = defaultdict(int)
            for s in runs:
                walking = [f for f in s["faults"] if f["walking"]]
                if walking:
                    first[walking[0]["name"]] += 1
            names = ", ".join(
                f"{k} {v}" for k, v in sorted(first.items(), key=lambda kv: -kv[1])
            )
            fault = f"{counts['fault']} ({names})" if names else str(counts["fault"])
            fail = n - counts["kept"]
            lines.append(
                f"| {gait} | {ctl} | {n} | {counts['kept']} | {counts['tipped']} "
                f"| {counts['wrong_sequence']} "
                f"| {fault} | {counts['fell']} | {cyc} ({wrong}) "
                f"| {'—' if margin is None else f'{margin * 1000:+.1f} mm'} "
                f"| {100.0 * fail / n:.1f} % |"
            )
            data[f"{gait}/{ctl}"] = {
                "runs": n,
                **counts,
                "first_faults": dict(first),
                "steady_cycles": cyc,
                "wrong_cycles": wrong,
                "least_margin_kept_m": margin,
            }
    return "\n".join(lines) + "\n", data


def kept_fraction(
    runs: list[dict[str, Any]], key: Any, edges: list[float]
) -> list[float]:
    out = []
    for lo, hi in itertools.pairwise(edges):
        sel = [s for s in runs if lo <= key(s) < hi]
        out.append(
            sum(outcome(s) == "kept" for s in sel) / len(sel) if sel else float("nan")
        )
    return out


def figure(summaries: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = (
        (
            "mean support rate of the profile",
            lambda s: s["hip_rate_mean"],
            [0.75 + 0.05 * i for i in range(12)],
        ),
        (
            "range of the support rate over the run (max - min)",
            lambda s: s["hip_rate_max"] - s["hip_rate_min"],
            [0.05 * i for i in range(12)],
        ),
    )
    fig, axes = plt.subplots(2, len(GAITS), figsize=(12, 7), sharey=True)
    style = {
        "sync": ("tab:red", "o-"),
        "async": ("tab:blue", "s-"),
        "async_robust": ("tab:green", "^--"),
    }
    for r, (label, key, edges) in enumerate(rows):
        mids = [(a + b) / 2 for a, b in itertools.pairwise(edges)]
        for c, gait in enumerate(GAITS):
            ax = axes[r][c]
            for ctl in CONTROLLERS:
                runs = [
                    s for s in summaries if s["gait"] == gait and s["controller"] == ctl
                ]
                if not runs:
                    continue
                colour, fmt = style[ctl]
                ax.plot(
                    mids,
                    kept_fraction(runs, key, edges),
                    fmt,
                    color=colour,
                    label=ctl,
                    markersize=4,
                )
            ax.set_ylim(-0.05, 1.05)
            ax.grid(True, alpha=0.3)
            ax.set_xlabel(label)
            if r == 0:
                ax.set_title(gait)
            if c == 0:
                ax.set_ylabel("fraction keeping the gait")
    axes[0][0].legend(loc="lower left")
    n = len({s["hip_rate_profile"] for s in summaries})
    fig.suptitle(
        f"{n} random rate profiles: the fraction of runs that keep the commanded gait "
        "(no wrong sequence, fault, fall or margin <= 0)\n"
        "where a controller's line is missing it lies under another: at 1 "
        "for every controller on the hexapod, for async and async_robust on the crawl"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def replace_between(doc: Path, text: str) -> None:
    src = doc.read_text()
    if BEGIN not in src or END not in src:
        sys.exit(f"rate_study: {doc}: no {BEGIN} ... {END} markers")
    a = src.index(BEGIN) + len(BEGIN)
    b = src.index(END)
    doc.write_text(src[:a] + "\n" + text + src[b:])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path, help="the sweep's output directory")
    ap.add_argument(
        "--doc", type=Path, help="write the table between the markers of FILE"
    )
    ap.add_argument("--figure", type=Path, help="draw the figure into FILE.png")
    ap.add_argument("--json", action="store_true", help="print the counts as JSON")
    ap.add_argument(
        "--check-async",
        action="store_true",
        help="exit 1 unless every asynchronous run kept the gait",
    )
    a = ap.parse_args()
    summaries = load(a.dir)
    text, data = table(summaries)
    if a.json:
        print(json.dumps(data, indent=2))
    else:
        print(text, end="")
    if a.doc:
        replace_between(a.doc, text)
    if a.figure:
        figure(summaries, a.figure)
    if a.check_async:
        bad = [
            s for s in summaries if s["controller"] in ASYNC and outcome(s) != "kept"
        ]
        for s in bad:
            print(
                f"rate_study: {s['gait']} {s['controller']} {s['hip_rate_profile']} "
                f"{s['transfer_speed_scale']}: {outcome(s)}",
                file=sys.stderr,
            )
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
