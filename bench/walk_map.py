#!/usr/bin/env python3
"""The map of what walks (``make walk-map``): every machine x catalog gait x controller, each a
real ``host_sim --machine M --gait G --controller C --json`` run, classified as

  walks     not fallen, minimum static stability margin > 0, the observed gait matrix equal to
            the commanded one in at least 90 % of the steady cycles, and the distance of the
            complete cycles at least 80 % of the kinematic prediction (issue 11's definition)
  refused   host_sim exits 2 before the walk: the controller cannot run the gait (not Markov,
            not connected, ...); the reason is host_sim's message
  safe      a fault was reported while walking and the controller went to its safe state
            (the fault is named); the machine did not fall
  falls     the machine fell (with the first fault before the fall, if any)
  no walk   none of the above: no fault, no fall, but one of the walk criteria failed (named)

and, for every gait, why it can or cannot walk statically: the fewest feet down in any row of its
matrix (a row with fewer than three feet down has no support polygon, so no static stability
margin on any machine; docs/simulator.md "What walks").

Output: a Markdown section (``--markdown``), JSON records (``--json``) and, with ``--doc FILE``,
the section between the ``<!-- walk-map: begin -->`` and ``<!-- walk-map: end -->`` markers of
FILE rewritten.  ``--check FILE`` reruns only the cells given with ``--cell`` (or all) and exits 1
if the doc says something else for any of them.  Same arguments = same table: host_sim runs are
deterministic (same arguments + seed = same log).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
HOST_SIM = ROOT / "host_sim" / "host_sim"
CATALOG = ROOT / "tools" / "locomata" / "data" / "catalog.json"
MACHINES = ROOT / "machines"
CONTROLLERS = ("sync", "combinational", "async", "async_robust")
BEGIN = "<!-- walk-map: begin -->"
END = "<!-- walk-map: end -->"
#: issue 11's walk criteria
MATCH_SHARE = 0.9
DISTANCE_SHARE = 0.8


@dataclass
class Cell:
    """One run: a machine, a gait, a controller, and what host_sim said."""

    machine: str
    gait: str
    controller: str
    summary: dict[str, Any] = field(default_factory=dict)
    returncode: int = 0
    message: str = ""

    @property
    def key(self) -> str:
        return f"{self.machine}/{self.gait}/{self.controller}"

    def failed_criteria(self) -> list[str]:
        """The walk criteria this run does not meet (empty: it walks)."""
        s = self.summary
        out = []
        if s.get("fell"):
            out.append("fell")
        margin = s.get("min_stability_margin_m")
        if margin is None or margin <= 0:
            out.append("margin <= 0")
        steady = int(s.get("steady_cycles") or 0)
        matching = int(s.get("matching_cycles") or 0)
        if steady == 0 or matching < MATCH_SHARE * steady:
            out.append(f"G = commanded in {matching} of {steady} cycles")
        ratio = s.get("distance_ratio")
        if ratio is None or ratio < DISTANCE_SHARE:
            pct = "—" if ratio is None else f"{ratio * 100:.0f} %"
            out.append(f"distance {pct} of the prediction")
        return out

    @property
    def outcome(self) -> str:
        if self.returncode == 2:
            return "refused"
        if self.returncode != 0:
            return "error"
        s = self.summary
        if s.get("fell"):
            return "falls"
        if any(f.get("walking") for f in s.get("faults", [])):
            return "safe"
        return "walks" if not self.failed_criteria() else "no walk"

    def first_fault(self) -> dict[str, Any] | None:
        for f in self.summary.get("faults", []):
            if f.get("walking"):
                return dict(f)
        return None

    def text(self) -> str:
        """The cell as the doc's table shows it."""
        s = self.summary
        o = self.outcome
        if o == "refused":
            return f"refused: {refusal_short(self.message)}"
        if o == "error":
            return f"error: exit {self.returncode}: {self.message}"
        margin = s.get("min_stability_margin_m")
        m = "—" if margin is None or margin <= -0.999 else f"{signed(margin * 1000)} mm"
        if margin is not None and margin <= 0 and s.get("min_stability_margin_row"):
            # where the centre of mass left the support polygon: the reason it cannot walk
            m += f" in row {s['min_stability_margin_row']}"
        dist = f"{s.get('distance_m', 0.0):.2f} m".replace("-", "\u2212")
        if o == "walks":
            return (
                f"walks: {dist}, margin {m}, "
                f"G {s['matching_cycles']}/{s['steady_cycles']}"
            )
        ff = self.first_fault()
        fault = (
            "" if ff is None else f"{ff['name']} (leg {ff['leg']}) {ff['t_s']:.2f} s"
        )
        if o == "falls":
            lead = f"falls {s.get('fell_t_s', 0.0):.2f} s"
            return f"{lead}, after {fault}" if fault else lead
        if o == "safe":
            return f"safe: {fault}, margin {m}, {dist}"
        return f"no walk: {'; '.join(self.failed_criteria())}, {dist}"


def signed(x: float) -> str:
    return f"{x:+.0f}".replace("-", "\u2212")


def refusal_reason(message: str) -> str:
    """host_sim's one-line refusal without its program prefix."""
    line = message.strip().splitlines()[-1] if message.strip() else "(no message)"
    return re.sub(r"^host_sim:\s*", "", line)


#: host_sim's refusals, by the words that say why (sim_gaits.c), and their short form
REFUSALS = (
    (re.compile(r"has (\d+) feet down"), "{0} feet down in a row"),
    (re.compile(r"is not Markov"), "not Markov"),
    (re.compile(r"is not connected"), "not connected"),
    (re.compile(r"no sensor position"), "no sensor position"),
)


def refusal_short(message: str) -> str:
    """The reason of a refusal in a few words, for the table ("not Markov", ...)."""
    reason = refusal_reason(message)
    for pattern, short in REFUSALS:
        m = pattern.search(reason)
        if m:
            return short.format(*m.groups())
    return reason


def machine_legs(machine: str) -> int:
    path = MACHINES / f"{machine}.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise SystemExit(
            f"walk_map: machine '{machine}': {path}: {e.strerror}"
        ) from None
    return len(data["legs"])


def catalog_gaits(legs: int) -> list[dict[str, Any]]:
    data = json.loads(CATALOG.read_text(encoding="utf-8"))
    return [g for g in data["gaits"] if int(g["legs"]) == legs]


def fewest_feet(gait: dict[str, Any]) -> tuple[int, str]:
    """(fewest feet down in a row, that row): the row with the most legs in transfer."""
    rows = list(gait["matrix"])
    worst = max(rows, key=lambda r: r.count("1"))
    return worst.count("0"), worst


def why(gait: dict[str, Any]) -> str:
    feet, row = fewest_feet(gait)
    if feet == 0:
        return (
            f"row {row}: no foot down (a run's flight phase): never statically stable"
        )
    if feet < 3:
        return (
            f"row {row}: {feet} feet down, no support polygon: never statically stable"
        )
    return f"at least 3 feet down in every row (row {row}: {feet})"


def run(cell: Cell, duration: float) -> Cell:
    cmd = [
        str(HOST_SIM),
        "--no-progress",
        "--json",
        "--machine",
        str(MACHINES / f"{cell.machine}.json"),  # the same machine as the built-in name
        "--gait",
        cell.gait,
        "--controller",
        cell.controller,
        "--duration",
        f"{duration:g}",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, timeout=900)
    cell.returncode = proc.returncode
    cell.message = proc.stderr
    try:
        cell.summary = json.loads(proc.stdout) if proc.returncode == 0 else {}
    except json.JSONDecodeError:
        cell.returncode, cell.message = 1, "no JSON on stdout: " + proc.stdout[:200]
    return cell


def cells_for(machines: list[str], only: set[str] | None) -> list[Cell]:
    out = []
    for m in machines:
        for g in catalog_gaits(machine_legs(m)):
            for c in CONTROLLERS:
                cell = Cell(m, g["name"], c)
                if only is None or cell.key in only:
                    out.append(cell)
    return out


def markdown(cells: list[Cell], machines: list[str], duration: float) -> str:
    by = {c.key: c for c in cells}
    lines = [
        BEGIN,
        "",
        (
            f"<!-- from: make walk-map (bench/walk_map.py --duration {duration:g}); "
            "do not edit by hand -->"
        ),
    ]
    for m in machines:
        gaits = catalog_gaits(machine_legs(m))
        counts: dict[str, int] = {}
        for c in cells:
            if c.machine == m:
                counts[c.outcome] = counts.get(c.outcome, 0) + 1
        total = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        lines += [
            "",
            f"#### {m} ({len(gaits)} gaits x {len(CONTROLLERS)} controllers: {total})",
            "",
            "| gait | static support | " + " | ".join(CONTROLLERS) + " |",
            "| --- | --- | " + " | ".join("---" for _ in CONTROLLERS) + " |",
        ]
        for g in gaits:
            texts = []
            for ctrl in CONTROLLERS:
                run_ = by.get(f"{m}/{g['name']}/{ctrl}")
                texts.append("(not run)" if run_ is None else run_.text())
            lines.append(f"| `{g['name']}` | {why(g)} | " + " | ".join(texts) + " |")
        said: dict[str, list[str]] = {}
        for c in cells:
            if c.machine == m and c.outcome == "refused":
                reason = refusal_reason(c.message)
                if "feet down" not in reason:  # the static support column says it
                    said.setdefault(reason, []).append(c.controller)
        if said:
            lines += ["", "The controllers' refusals, in host_sim's words:", ""]
            lines += [f"- {', '.join(cs)}: {r}" for r, cs in said.items()]
    lines += ["", END]
    return "\n".join(lines) + "\n"


def records(cells: list[Cell]) -> list[dict[str, Any]]:
    out = []
    for c in cells:
        s = c.summary
        out.append(
            {
                "machine": c.machine,
                "gait": c.gait,
                "controller": c.controller,
                "outcome": c.outcome,
                "text": c.text(),
                "failed_criteria": c.failed_criteria() if c.returncode == 0 else None,
                "refusal": refusal_reason(c.message) if c.returncode == 2 else None,
                "first_fault": c.first_fault(),
                "distance_m": s.get("distance_m"),
                "min_stability_margin_m": s.get("min_stability_margin_m"),
                "matching_cycles": s.get("matching_cycles"),
                "steady_cycles": s.get("steady_cycles"),
                "distance_ratio": s.get("distance_ratio"),
                "bus_load": s.get("bus_load"),
            }
        )
    return out


def doc_cells(text: str) -> dict[str, str]:
    """machine/gait/controller -> cell text, read back from a doc's walk-map section."""
    if BEGIN not in text or END not in text:
        raise SystemExit(f"walk_map: no '{BEGIN}' ... '{END}' section in the doc")
    section = text.split(BEGIN, 1)[1].split(END, 1)[0]
    out: dict[str, str] = {}
    machine = ""
    for line in section.splitlines():
        h = re.match(r"^#### (\S+) \(", line)
        if h:
            machine = h.group(1)
            continue
        r = re.match(r"^\| `([^`]+)` \| [^|]* \| (.*) \|$", line)
        if r and machine:
            texts = [t.strip() for t in r.group(2).split(" | ")]
            for c, t in zip(CONTROLLERS, texts, strict=True):
                out[f"{machine}/{r.group(1)}/{c}"] = t
    return out


def replace_section(path: Path, section: str) -> None:
    text = path.read_text(encoding="utf-8")
    if BEGIN not in text or END not in text:
        raise SystemExit(f"walk_map: {path}: no '{BEGIN}' ... '{END}' section")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(head + section.rstrip("\n") + tail, encoding="utf-8")
    tmp.replace(path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Run every machine x catalog gait x controller and map what walks.",
        epilog="This is a study: it exits 0 whatever the machines do (1 on a failed run or "
        "a --check mismatch, 2 on bad arguments).",
    )
    ap.add_argument(
        "--machine",
        action="append",
        metavar="NAME",
        help="machine (machines/NAME.json); repeatable (default: quadruped and hexapod, "
        "those of them that exist)",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=30.0,
        help="simulated seconds of walking per run (default 30)",
    )
    ap.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="runs in parallel (default: the number of CPUs)",
    )
    ap.add_argument("--markdown", type=Path, help="write the Markdown section here")
    ap.add_argument("--json", type=Path, help="write one JSON record per run here")
    ap.add_argument(
        "--doc", type=Path, help="rewrite the walk-map section of this Markdown file"
    )
    ap.add_argument(
        "--check",
        type=Path,
        metavar="DOC",
        help="rerun the cells (all, or those of --cell) and exit 1 if DOC's section says "
        "something else for one of them",
    )
    ap.add_argument(
        "--cell",
        action="append",
        metavar="MACHINE/GAIT/CONTROLLER",
        help="run only this cell; repeatable",
    )
    args = ap.parse_args(argv)
    if args.duration <= 0:
        ap.error("--duration must be > 0")
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    machines = args.machine or [
        m for m in ("quadruped", "hexapod") if (MACHINES / f"{m}.json").exists()
    ]
    for m in machines:
        machine_legs(m)
    only = set(args.cell) if args.cell else None
    cells = cells_for(machines, only)
    if only is not None:
        missing = only - {c.key for c in cells}
        if missing:
            ap.error(f"--cell {min(missing)}: no such machine/gait/controller")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        cells = list(pool.map(lambda c: run(c, args.duration), cells))
    bad = [c for c in cells if c.outcome == "error"]
    for c in bad:
        print(f"walk_map: {c.key}: {c.text()}", file=sys.stderr)
    if args.check:
        want = doc_cells(args.check.read_text(encoding="utf-8"))
        wrong = 0
        for c in cells:
            if want.get(c.key) != c.text():
                wrong += 1
                print(
                    f"walk_map: {args.check}: {c.key}: the doc says "
                    f"{want.get(c.key)!r}, the run {c.text()!r}",
                    file=sys.stderr,
                )
        print(f"walk_map: {len(cells) - wrong} of {len(cells)} cells as the doc says")
        return 1 if wrong or bad else 0
    section = markdown(cells, machines, args.duration)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(section, encoding="utf-8")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(records(cells), indent=1) + "\n", "utf-8")
    if args.doc:
        replace_section(args.doc, section)
    if not (args.markdown or args.json or args.doc):
        sys.stdout.write(section)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
