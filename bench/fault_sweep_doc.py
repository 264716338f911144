#!/usr/bin/env python3
"""docs/safety.md's fault-sweep tables from a sweep's JSON (``make fault-sweep`` writes
build/fault-sweep.json and build/fault-sweep-hexapod.json).

Three tables, in the doc's formats:

  summary  one row per controller: runs, fell, fell with no fault before, safe, fault not safe,
           walks on, undetected, margin <= 0 until safe, and the least margin until safe with
           the injection that gave it
  stuck    one row per stuck input and value, one column per controller; each cell lists the
           legs: the first fault and its delay after the injection, and the least margin until
           the safe state (", not safe" when a fault came but no safe state)
  other    the other injections (silent, bus-off, drop, garbage, delay, slow, jam) the same way

``--doc FILE`` rewrites, in FILE, each table that follows a ``<!-- from: ... JSON -->`` comment
naming the JSON file given (build/fault-sweep.json or build/fault-sweep-hexapod.json) and
whose header matches; without it the tables are printed.  Machine leg names come from
machines/NAME.json (``leg N`` for a machine file the sweep names by path).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
CONTROLLERS = ("sync", "combinational", "async", "async_robust")
SIGNALS = ("h1", "h2", "h3", "contact", "knee_raised", "knee_lowered")
STUCK = re.compile(r"^stuck:leg=(\d+),signal=(\w+),value=([01])@")


def leg_names(machine: str, legs: int) -> list[str]:
    f = ROOT / "machines" / f"{machine}.json"
    if f.is_file():
        return [str(leg["name"]) for leg in json.loads(f.read_text())["legs"]]
    return [f"leg {i + 1}" for i in range(legs)]


def mm(x: float | None) -> str:
    return "—" if x is None else f"{x * 1000:+.0f} mm".replace("-", "−")


def outcome_text(r: dict[str, Any], names: list[str], with_leg: bool) -> str:
    ff = r["first_fault"]
    margin = mm(r["min_margin_to_safe_m"])
    if r["outcome"] == "walks":
        return f"walks on, {margin}"
    if ff is None:
        return f"{r['outcome']}, {margin}"
    leg = ff.get("leg") or 0
    who = f" ({names[leg - 1]})" if with_leg and 1 <= leg <= len(names) else ""
    text = f"{ff['name']}{who} {r['detect_s']:.2f} s"
    if r["outcome"] == "fell":
        return f"{text}, **fell** after {r['fell_s']:.2f} s, {margin}"
    if r["outcome"] == "fault":
        text += ", not safe"
    return f"{text}, {margin}"


def controllers_of(runs: list[dict[str, Any]]) -> list[str]:
    present = {r["controller"] for r in runs}
    return [c for c in CONTROLLERS if c in present]


def summary_table(runs: list[dict[str, Any]]) -> str:
    lines = [
        (
            "| controller | runs | fell | fell, no fault before | safe | fault, not safe "
            "| walks on | undetected | margin ≤ 0 until safe | least margin until safe |"
        ),
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in controllers_of(runs):
        rs = [r for r in runs if r["controller"] == c]
        count = {o: sum(1 for r in rs if r["outcome"] == o) for o in
                 ("fell", "safe", "fault", "walks", "undetected")}  # fmt: skip
        nofault = sum(
            1 for r in rs if r["outcome"] == "fell" and r["first_fault"] is None
        )
        margins = [r for r in rs if r["min_margin_to_safe_m"] is not None]
        neg = sum(1 for r in margins if r["min_margin_to_safe_m"] <= 0.0)
        least = (
            min(margins, key=lambda r: r["min_margin_to_safe_m"]) if margins else None
        )
        least_text = (
            "—"
            if least is None
            else f"{mm(least['min_margin_to_safe_m'])} (`{least['spec']}`)"
        )
        lines.append(
            f"| {c} | {len(rs)} | {count['fell']} | {nofault} | {count['safe']} | "
            f"{count['fault']} | {count['walks']} | {count['undetected']} | {neg} | {least_text} |"
        )
    return "\n".join(lines) + "\n"


def head(first: str, ctrls: list[str]) -> list[str]:
    """A table's header: the first column, then one per controller."""
    return [
        f"| {first} | " + " | ".join(ctrls) + " |",
        "| --- | " + " | ".join("---" for _ in ctrls) + " |",
    ]


def stuck_table(runs: list[dict[str, Any]], names: list[str]) -> str:
    ctrls = controllers_of(runs)
    lines = head("stuck", ctrls)
    cells: dict[tuple[str, str, str], list[str]] = {}
    for r in runs:
        m = STUCK.match(r["spec"])
        if m is None:
            continue
        leg, sig, val = int(m.group(1)), m.group(2), m.group(3)
        cells.setdefault((sig, val, r["controller"]), []).append(
            f"{names[leg - 1]}: {outcome_text(r, names, with_leg=False)}"
        )
    for sig in SIGNALS:
        for val in ("0", "1"):
            row = [cells.get((sig, val, c)) for c in ctrls]
            if not any(row):
                continue
            lines.append(
                f"| {sig} = {val} | "
                + " | ".join("<br>".join(x or []) for x in row)
                + " |"
            )
    return "\n".join(lines) + "\n"


def other_table(runs: list[dict[str, Any]], names: list[str]) -> str:
    ctrls = controllers_of(runs)
    lines = head("injection", ctrls)
    specs: list[str] = []
    by: dict[tuple[str, str], dict[str, Any]] = {}
    for r in runs:
        if STUCK.match(r["spec"]) or r["spec"] is None:
            continue
        if r["spec"] not in specs:
            specs.append(r["spec"])
        by[(r["spec"], r["controller"])] = r
    for s in specs:
        row = [by.get((s, c)) for c in ctrls]
        lines.append(
            f"| `{s}` | "
            + " | ".join(
                "" if r is None else outcome_text(r, names, with_leg=True) for r in row
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def tables(path: Path) -> dict[str, str]:
    d = json.loads(path.read_text())
    runs = [r for r in d["runs"] if r.get("spec")]
    names = leg_names(str(d.get("machine") or "quadruped"), int(d.get("legs") or 4))
    return {
        "summary": summary_table(runs),
        "stuck": stuck_table(runs, names),
        "other": other_table(runs, names),
    }


def rewrite(doc: Path, json_path: Path, t: dict[str, str]) -> int:
    """Replace each table after a provenance comment naming json_path whose header is one of
    ours; returns how many were replaced."""
    text = doc.read_text()
    lines = text.split("\n")
    out: list[str] = []
    i = n = 0
    headers = {v.split("\n", 1)[0].split("|")[1].strip(): v for v in t.values()}
    while i < len(lines):
        line = lines[i]
        out.append(line)
        i += 1
        if line.startswith("<!-- from:") and json_path.name in line and i < len(lines):
            head = lines[i].split("|")[1].strip() if lines[i].startswith("|") else ""
            if head in headers:
                while i < len(lines) and lines[i].startswith("|"):
                    i += 1
                out.extend(headers[head].rstrip("\n").split("\n"))
                n += 1
    doc.write_text("\n".join(out))
    return n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="docs/safety.md's tables from a fault sweep's JSON"
    )
    ap.add_argument("json", type=Path, nargs="+", help="build/fault-sweep*.json")
    ap.add_argument(
        "--doc", type=Path, help="rewrite the tables in this file (docs/safety.md)"
    )
    a = ap.parse_args(argv)
    for j in a.json:
        if not j.is_file():
            print(
                f"fault_sweep_doc: {j}: no such file (make fault-sweep writes it)",
                file=sys.stderr,
            )
            return 1
        t = tables(j)
        if a.doc is not None:
            n = rewrite(a.doc, j, t)
            print(f"fault_sweep_doc: {a.doc}: {n} table(s) from {j} rewritten")
        else:
            for name, table in t.items():
                print(f"## {j.name}: {name}\n\n{table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
