#!/usr/bin/env python3
"""Predicted against measured static stability for every catalog gait on both machines (issue 13
item 2; docs/theory.md "Prediction against measurement").

For each machine and each catalog gait with the machine's number of legs: the ideal machine's
least static margin (``locomata theory stability --json``, McGhee & Frank's assumptions) beside
what host_sim did under each controller (the walk map's records, ``make walk-map`` writes
build/walk-map.json): walks with its measured least margin, safe (a fault, the named safe
state), refused before the walk (with the reason's kind), or falls.  ``--doc FILE`` rewrites
the table between the ``<!-- stability-vs-sim: begin -->`` and ``<!-- stability-vs-sim: end -->``
markers of FILE; without it the table is printed.  The classification the table's last
column states is the one tests/python/test_stability_vs_sim.py checks with fresh runs: every
gait predicted stable by more than 5 mm walks, every gait predicted unstable by more than
5 mm is refused before the walk or stopped in the safe state, and none falls.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
LOCOMATA = ROOT / ".venv" / "bin" / "locomata"
BEGIN = "<!-- stability-vs-sim: begin -->"
END = "<!-- stability-vs-sim: end -->"
#: issue 13's band: a prediction within 5 mm of 0 makes no claim
BAND_M = 0.005
CONTROLLERS = ("sync", "combinational", "async", "async_robust")


def predicted_margin_m(machine: str, gait: str) -> float:
    """The ideal machine's least static margin of a catalog gait, m."""
    p = subprocess.run(
        [
            str(LOCOMATA),
            "theory",
            "stability",
            "--machine",
            machine,
            "--gait",
            gait,
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    if p.returncode != 0:
        raise RuntimeError(f"theory stability {machine} {gait}: {p.stderr.strip()}")
    return float(json.loads(p.stdout)["min_static_margin_m"])


def claim(pred_m: float) -> str:
    if pred_m > BAND_M:
        return "stable"
    if pred_m < -BAND_M:
        return "unstable"
    return "marginal"


def cell_text(r: dict[str, Any]) -> str:
    o = r["outcome"]
    if o == "walks":
        return f"walks, {r['min_stability_margin_m'] * 1000:+.0f} mm"
    if o == "refused":
        why = str(r.get("refusal") or "")
        if "feet down" in why:
            return "refused: < 3 feet"
        if "Markov" in why:
            return "refused: not Markov"
        if "connected" in why:
            return "refused: not connected"
        return "refused"
    if o == "safe":
        ff = r.get("first_fault") or {}
        return f"safe ({ff.get('name', 'fault')}), {r['min_stability_margin_m'] * 1000:+.0f} mm"
    return o


def agrees(pred: str, runs: list[dict[str, Any]]) -> bool:
    """The classification issue 13 asks for (refusals of a controller that cannot run the gait
    at all, not Markov or not connected, say nothing about stability and are left out)."""
    judged = [
        r
        for r in runs
        if not (
            r["outcome"] == "refused"
            and (
                "Markov" in str(r.get("refusal"))
                or "connected" in str(r.get("refusal"))
            )
        )
    ]
    if any(r["outcome"] == "falls" for r in judged):
        return False
    if pred == "stable":
        return bool(judged) and all(r["outcome"] == "walks" for r in judged)
    if pred == "unstable":
        return all(r["outcome"] in ("refused", "safe") for r in judged)
    return True


def table(walk_map: list[dict[str, Any]]) -> str:
    by: dict[tuple[str, str], dict[str, dict[str, Any]]] = {}
    for r in walk_map:
        by.setdefault((r["machine"], r["gait"]), {})[r["controller"]] = r
    lines = [
        "| machine | gait | predicted least margin | "
        + " | ".join(CONTROLLERS)
        + " | prediction and outcome agree |",
        "| --- | --- | --- | " + " | ".join("---" for _ in CONTROLLERS) + " | --- |",
    ]
    for (machine, gait), cells in by.items():
        pred_m = predicted_margin_m(machine, gait)
        p = claim(pred_m)
        runs = [cells[c] for c in CONTROLLERS if c in cells]
        ok = "yes" if agrees(p, runs) else "**no**"
        lines.append(
            f"| {machine} | `{gait}` | {pred_m * 1000:+.1f} mm ({p}) | "
            + " | ".join(cell_text(cells[c]) if c in cells else "" for c in CONTROLLERS)
            + f" | {ok} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    ap.add_argument(
        "walk_map",
        type=Path,
        nargs="?",
        default=ROOT / "build" / "walk-map.json",
        help="the walk map's JSON records (default build/walk-map.json: make walk-map)",
    )
    ap.add_argument("--doc", type=Path, help="rewrite the marked table in this file")
    a = ap.parse_args(argv)
    if not a.walk_map.is_file():
        print(
            f"stability_table: {a.walk_map}: no such file (make walk-map)",
            file=sys.stderr,
        )
        return 1
    t = table(json.loads(a.walk_map.read_text()))
    if a.doc is None:
        print(t, end="")
        return 0
    text = a.doc.read_text()
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        print(
            f"stability_table: {a.doc}: no {BEGIN} ... {END} section", file=sys.stderr
        )
        return 2
    body = (
        f"{BEGIN}\n\n<!-- from: make walk-map, then bench/stability_table.py --doc {a.doc} -->\n"
        + t
        + "\n"
    )
    a.doc.write_text(text[:i] + body + text[j:])
    print(f"stability_table: {a.doc}: table rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
