#!/usr/bin/env python3
"""The solver and step against a fixed yardstick (``make bench-step``; docs/simulator.md
"Solver, step and speed").

For every walking cell of the walk map (machine x gait x controller; ``--cell`` picks some),
three runs of ``host_sim --json`` with the same arguments, made back to back in the same minute:

  reference   ``--step 0.0005 --iterations 0 --control-period 0.0005``: ODE's direct solver at 0.5 ms, the yardstick of
              accuracy
  old         ``--step 0.004 --iterations 0 --control-period 0.004``: the default until issue 12, the yardstick of speed
  candidate   the settings under test (default: host_sim's own defaults, no --step/--iterations;
              ``--candidate "--step 0.012"`` for others)

and, for each candidate, the bounds of issue 12 against the reference: distance and every
observed row duration within 5 %, the minimum stability margin within 2 mm, the same observed
gait matrix, no fault; and the speed against the old default as the ratio of CPU times
(``cpu_time_s``) of runs made one after the other (``--repeat N`` takes the median of N pairs):
absolute real-time factors on a shared machine move by 2x from day to day, ratios of runs made in
the same minute do not.  Same arguments = same simulation (host_sim is deterministic), so only the
speed figures vary between invocations.

Exit status 0 if every candidate meets every bound (and, with ``--min-speedup X``, is at least
X times faster than the old default), 1 otherwise, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import json
import shlex
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
HOST_SIM = ROOT / "host_sim" / "host_sim"
REFERENCE = ["--step", "0.0005", "--iterations", "0", "--control-period", "0.0005"]
OLD_DEFAULT = ["--step", "0.004", "--iterations", "0", "--control-period", "0.004"]
#: issue 12's bounds against the 0.5 ms reference
DISTANCE_BOUND = 0.05
ROW_BOUND = 0.05
MARGIN_BOUND_M = 0.002

#: the walking cells of the walk map (docs/simulator.md "What walks": make walk-map)
WALKING = [
    ("quadruped", "crawl", "sync"),
    ("quadruped", "crawl", "async"),
    ("quadruped", "crawl", "async_robust"),
    ("quadruped", "rs_walk_lateral_43", "sync"),
    ("quadruped", "rs_walk_lateral_43", "async"),
    ("quadruped", "rs_walk_lateral_43", "async_robust"),
    ("hexapod", "hexapod_wave", "sync"),
    ("hexapod", "hexapod_wave", "async"),
    ("hexapod", "hexapod_wave", "async_robust"),
    ("hexapod", "hexapod_wave_singular", "sync"),
    ("hexapod", "hexapod_wave_singular", "combinational"),
    ("hexapod", "hexapod_ripple", "sync"),
    ("hexapod", "hexapod_ripple", "combinational"),
    ("hexapod", "hexapod_ripple", "async"),
    ("hexapod", "hexapod_ripple", "async_robust"),
    ("hexapod", "hexapod_tetrapod", "sync"),
    ("hexapod", "hexapod_tetrapod", "combinational"),
    ("hexapod", "hexapod_tripod", "sync"),
    ("hexapod", "hexapod_tripod", "combinational"),
]


def run_sim(args: list[str]) -> dict[str, Any]:
    """One host_sim run's JSON summary (an error summary has "error")."""
    p = subprocess.run(
        [str(HOST_SIM), "--json", "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
    )
    try:
        out: dict[str, Any] = json.loads(p.stdout)
    except json.JSONDecodeError:
        out = {"error": p.stderr.strip() or f"exit {p.returncode}, no JSON"}
    if p.returncode != 0 and "error" not in out:
        out["error"] = p.stderr.strip() or f"exit {p.returncode}"
    return out


@dataclass
class Compared:
    """A candidate's figures against the reference, and the bounds it misses."""

    settings: str
    distance_err: float = 0.0
    worst_row_err: float = 0.0
    margin_err_m: float = 0.0
    same_matrix: bool = False
    faults: int = 0
    speedup: float = 0.0
    misses: list[str] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        return {
            "settings": self.settings,
            "distance_err": self.distance_err,
            "worst_row_err": self.worst_row_err,
            "margin_err_m": self.margin_err_m,
            "same_matrix": self.same_matrix,
            "faults": self.faults,
            "speedup_vs_old": self.speedup,
            "misses": self.misses,
        }


def compare(
    settings: str, ref: dict[str, Any], cand: dict[str, Any], speedup: float
) -> Compared:
    c = Compared(settings=settings, speedup=speedup)
    if "error" in cand:
        c.misses.append(f"error: {cand['error']}")
        return c
    c.distance_err = cand["distance_m"] / ref["distance_m"] - 1.0
    c.margin_err_m = cand["min_stability_margin_m"] - ref["min_stability_margin_m"]
    c.same_matrix = cand["observed_matrix"] == ref["observed_matrix"]
    c.faults = int(cand["faults_total"])
    rd, cd = ref["observed_durations_s"], cand["observed_durations_s"]
    if ref["observed_matrix"] is None or ref["faults_total"]:
        c.misses.append("the reference itself does not walk")
    elif not ref["observed_matches_commanded"]:
        c.misses.append("the reference itself does not keep the commanded gait")
    if c.same_matrix and rd is not None and cd is not None and len(rd) == len(cd):
        c.worst_row_err = max((b / a - 1.0 for a, b in zip(rd, cd)), key=abs)
    if abs(c.distance_err) > DISTANCE_BOUND:
        c.misses.append(f"distance {c.distance_err:+.1%}")
    if not c.same_matrix:
        c.misses.append(
            f"observed matrix {cand['observed_matrix']} != {ref['observed_matrix']}"
        )
    elif abs(c.worst_row_err) > ROW_BOUND:
        c.misses.append(f"worst row {c.worst_row_err:+.1%}")
    if abs(c.margin_err_m) > MARGIN_BOUND_M:
        c.misses.append(f"margin {c.margin_err_m * 1e3:+.2f} mm")
    if c.faults:
        c.misses.append(f"{c.faults} faults")
    if cand.get("fell"):
        c.misses.append("fell")
    return c


def measure_cell(
    cell: tuple[str, str, str],
    candidates: list[list[str]],
    duration: float,
    repeat: int,
) -> dict[str, Any]:
    machine, gait, controller = cell
    base = ["--machine", machine, "--gait", gait, "--controller", controller]
    base += ["--duration", f"{duration:g}"]
    ref = run_sim(base + REFERENCE)
    old = run_sim(base + OLD_DEFAULT)
    out: dict[str, Any] = {
        "machine": machine,
        "gait": gait,
        "controller": controller,
        "reference": {
            k: ref.get(k)
            for k in ("distance_m", "min_stability_margin_m", "cpu_time_s")
        },
        "old": compare(" ".join(OLD_DEFAULT), ref, old, 1.0).as_json(),
        "candidates": [],
    }
    if "error" in ref:
        out["error"] = ref["error"]
        return out
    for cand_args in candidates:
        cand = run_sim(base + cand_args)
        ratios = []
        if "error" not in cand and "error" not in old:
            ratios.append(old["cpu_time_s"] / cand["cpu_time_s"])
            for _ in range(repeat - 1):
                o = run_sim(base + OLD_DEFAULT)
                c = run_sim(base + cand_args)
                ratios.append(o["cpu_time_s"] / c["cpu_time_s"])
        speed = statistics.median(ratios) if ratios else 0.0
        label = " ".join(cand_args) or "host_sim defaults"
        out["candidates"].append(compare(label, ref, cand, speed).as_json())
    return out


def markdown(results: list[dict[str, Any]]) -> str:
    lines = [
        (
            "| machine | gait | controller | settings | distance | worst row | margin | G | "
            "CPU speed-up vs 4 ms | meets the bounds |"
        ),
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in results:
        if "error" in r:
            lines.append(
                f"| {r['machine']} | `{r['gait']}` | {r['controller']} | reference | "
                f"{r['error']} | | | | | |"
            )
            continue
        for c in [r["old"], *r["candidates"]]:
            ok = "yes" if not c["misses"] else "no: " + "; ".join(c["misses"])
            speed = (
                f"{c['speedup_vs_old']:.2f}x" if c is not r["old"] else "1 (yardstick)"
            )
            lines.append(
                f"| {r['machine']} | `{r['gait']}` | {r['controller']} | `{c['settings']}` | "
                f"{c['distance_err']:+.1%} | {c['worst_row_err']:+.1%} | "
                f"{c['margin_err_m'] * 1e3:+.2f} mm | {'same' if c['same_matrix'] else 'differs'} "
                f"| {speed} | {ok} |"
            )
    return "\n".join(lines) + "\n"


BEGIN = "<!-- bench-step: begin -->"
END = "<!-- bench-step: end -->"


def write_doc(doc: Path, table: str, a: argparse.Namespace) -> None:
    """Replace what is between the markers of `doc` with the table and its provenance."""
    text = doc.read_text()
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        raise ValueError(f"{doc}: no {BEGIN} ... {END} section")
    cmd = "bench/step_accuracy.py"
    for c in a.candidate:
        cmd += f' --candidate "{c}"'
    cmd += f" --duration {a.duration:g} --repeat {a.repeat}"
    body = (
        f"{BEGIN}\n\n<!-- from: make bench-step ({cmd}); the speed-ups move with the load "
        "of the machine, the rest does not: host_sim is deterministic -->\n"
        + table
        + "\n"
    )
    doc.write_text(text[:i] + body + text[j:])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="host_sim's step and solver against the 0.5 ms direct-solver reference "
        "(accuracy) and the old 4 ms default (speed), for every walking cell",
    )
    ap.add_argument(
        "--cell",
        action="append",
        default=[],
        metavar="MACHINE/GAIT/CONTROLLER",
        help="a cell to run (repeatable; default every walking cell of the walk map)",
    )
    ap.add_argument(
        "--candidate",
        action="append",
        default=[],
        metavar="ARGS",
        help='host_sim arguments of a candidate, e.g. "--step 0.012" (repeatable; default '
        "host_sim's own defaults)",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=60.0,
        help="walking time of every run, s (default 60)",
    )
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="speed: the median CPU-time ratio over N old/candidate pairs (default 1)",
    )
    ap.add_argument(
        "--jobs", type=int, default=2, help="cells run in parallel (default 2)"
    )
    ap.add_argument(
        "--min-speedup",
        type=float,
        default=0.0,
        help="also fail a candidate slower than X times the old default (default 0: no check)",
    )
    ap.add_argument("--markdown", type=Path, help="also write the table to this file")
    ap.add_argument(
        "--doc",
        type=Path,
        help="rewrite the table between the <!-- bench-step: begin --> and <!-- bench-step: "
        "end --> markers of this file (docs/simulator.md)",
    )
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    a = ap.parse_args(argv)
    if a.repeat < 1 or a.jobs < 1 or a.duration <= 0:
        ap.error("--repeat and --jobs must be at least 1 and --duration positive")
    cells: list[tuple[str, str, str]] = []
    for spec in a.cell:
        parts = spec.split("/")
        if len(parts) != 3:
            ap.error(f"--cell {spec!r}: expected MACHINE/GAIT/CONTROLLER")
        cells.append((parts[0], parts[1], parts[2]))
    cells = cells or WALKING
    candidates = [shlex.split(c) for c in a.candidate] or [[]]
    if not HOST_SIM.exists():
        print(f"{HOST_SIM}: not built (make sim)", file=sys.stderr)
        return 2
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(
            ex.map(lambda c: measure_cell(c, candidates, a.duration, a.repeat), cells)
        )
    failed = False
    for r in results:
        if "error" in r:
            failed = True
        for c in r["candidates"]:
            if c["misses"] or c["speedup_vs_old"] < a.min_speedup:
                failed = True
    table = markdown(results)
    if a.markdown:
        a.markdown.write_text(table)
    if a.doc:
        try:
            write_doc(a.doc, table, a)
        except ValueError as e:
            print(f"step_accuracy: {e}", file=sys.stderr)
            return 2
    if a.json:
        print(json.dumps({"results": results, "ok": not failed}, indent=2))
    else:
        print(table, end="")
        print(
            "every candidate within the bounds"
            if not failed
            else "some candidate misses a bound"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
