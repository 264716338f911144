#!/usr/bin/env python3
"""The fault sweep (``make fault-sweep``): every single stuck sensed input x value x leg x
controller, plus the other injection kinds, on the crawl, each a ``host_sim --inject SPEC
--json`` run; the table (fault -> first fault reported, detection delay, time to the safe
state, margin at the stop, least margin after the fault, fell) as Markdown and JSON.

Controllers: sync, async and async_robust walk the crawl.  The combinational controller
refuses the crawl (it is not Markov: host_sim exits 2 before the walk, outcome "refused") and no Markov gait of the catalog walks this machine even
without a fault (each one faults or falls: docs/simulator.md "Other gaits"), so a sweep of it
would measure the gait, not the faults: its healthy baseline is run and reported, and its
injections are run only with ``--combinational-gait NAME``.

Each controller's healthy run (no --inject) is the baseline; a controller whose baseline does
not walk (a fault, a fall, or an observed gait other than the commanded one) is reported as such
and not swept.  Runs go in parallel processes (``--jobs``); same arguments = same table (the
runs are deterministic: host_sim's "same arguments + seed = same log").

Outcome of a run, in this order:
  fell        the machine fell (``fell``) at or after the injection
  safe        a fault was reported and the machine reached its safe state (docs/simulator.md,
              "Fault injection": the controller reports SAFE, every leg's hip and knee locked,
              foot lowered)
  fault       a fault was reported, the safe state was not reached (and it did not fall)
  walks       no fault; the walk went on and every steady cycle was the commanded gait
  undetected  no fault, no fall, but the gait was not walked (a harmful fault nobody saw)
This is a study, not a test: it exits 0 whatever it finds (1 when a run itself fails).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
HOST_SIM = ROOT / "host_sim" / "host_sim"
CONTROLLERS = ("sync", "combinational", "async", "async_robust")
SIGNALS = ("h1", "h2", "h3", "contact", "knee_raised", "knee_lowered")
LEGS = (1, 2, 3, 4)


@dataclass
class Run:
    """One host_sim run and what it reported."""

    controller: str
    gait: str
    spec: str | None  # None: the healthy baseline
    kind: str
    summary: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    #: host_sim refused the controller for the gait before the walk (exit 2, the reason in error)
    refused: bool = False

    @property
    def injection(self) -> dict[str, Any]:
        inj = self.summary.get("injections") or [{}]
        return dict(inj[0])

    @property
    def outcome(self) -> str:
        s = self.summary
        if self.refused:
            return "refused"
        if self.error is not None:
            return "error"
        x = self.injection
        if self.spec is None:
            if s.get("fell"):
                return "fell"
            if s.get("faults_walking", 0) > 0 or not s.get(
                "observed_matches_commanded"
            ):
                return "does not walk"
            return "walks"
        if x.get("fell"):
            return "fell"
        if x.get("first_fault") is not None:
            return "safe" if x.get("safe_s") is not None else "fault"
        return "walks" if s.get("observed_matches_commanded") else "undetected"


def stuck_specs(at: float) -> list[tuple[str, str]]:
    return [
        ("stuck", f"stuck:leg={leg},signal={sig},value={v}@{at:g}")
        for leg in LEGS
        for sig in SIGNALS
        for v in (0, 1)
    ]


def other_specs(at: float) -> list[tuple[str, str]]:
    t = f"@{at:g}"
    nodes = [f"leg{leg}" for leg in LEGS] + ["controller"]
    out: list[tuple[str, str]] = []
    out += [("silent", f"silent:node={n}{t}") for n in nodes]
    out += [("busoff", f"busoff:node={n}{t}") for n in nodes]
    out += [("drop", f"drop:rate={r}{t}") for r in ("0.01", "0.1", "0.3")]
    out += [("garbage", f"garbage:rate={r}{t}") for r in ("0.01", "0.2")]
    out += [
        ("delay", f"delay:node={n},ms={ms}{t}")
        for n in ("leg1", "controller")
        for ms in (20, 150)
    ]
    out += [("slow", f"slow:leg={leg},joint=hip,scale=0.5{t}") for leg in LEGS]
    out += [("slow", f"slow:leg={leg},joint=knee,scale=0.2{t}") for leg in LEGS]
    out += [
        ("jam", f"jam:leg={leg},joint={j}{t}") for leg in LEGS for j in ("hip", "knee")
    ]
    return out


def run_one(host_sim: Path, run: Run, duration: float) -> Run:
    cmd = [
        str(host_sim),
        "--no-progress",
        "--json",
        "--gait",
        run.gait,
        "--controller",
        run.controller,
        "--duration",
        f"{duration:g}",
    ]
    if run.spec is not None:
        cmd += ["--inject", run.spec]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, timeout=600)
    try:
        out = json.loads(proc.stdout)
    except json.JSONDecodeError:
        out = {}
    if proc.returncode != 0:
        run.error = str(
            out.get("error") or proc.stderr.strip() or f"exit {proc.returncode}"
        )
        run.refused = proc.returncode == 2 and " refuses gait " in run.error
    else:
        run.summary = out
    return run


def fmt(x: Any, unit: str = "", scale: float = 1.0, plus: bool = False) -> str:
    if x is None:
        return "—"
    v = float(x) * scale
    return (f"{v:+.0f}" if plus else f"{v:.3f}") + unit


def row(r: Run) -> dict[str, Any]:
    """The table row of a run (also the JSON record)."""
    x = r.injection
    ff = x.get("first_fault")
    s = r.summary
    return {
        "controller": r.controller,
        "gait": r.gait,
        "kind": r.kind,
        "spec": r.spec,
        "outcome": r.outcome,
        "first_fault": None
        if ff is None
        else {
            "name": ff["name"],
            "node": ff["node"],
            "leg": ff["leg"],
            "t_s": ff["t_s"],
        },
        "detect_s": x.get("detect_s"),
        "safe_s": x.get("safe_s"),
        "margin_at_stop_m": x.get("margin_at_stop_m"),
        "min_margin_after_m": x.get("min_margin_after_m"),
        "fell": x.get("fell") if r.spec is not None else s.get("fell"),
        "fell_s": x.get("fell_s"),
        "faults_walking": s.get("faults_walking"),
        "observed_matches_commanded": s.get("observed_matches_commanded"),
        "error": r.error,
    }


def markdown(
    rows: list[dict[str, Any]],
    baselines: list[dict[str, Any]],
    args: argparse.Namespace,
) -> str:
    lines = [
        "# Fault sweep",
        "",
        (
            "`python3 bench/fault_sweep.py` (make fault-sweep): host_sim `--gait crawl "
            f"--duration {args.duration:g}`, each fault injected at t = {args.at:g} s "
            "(simulation time), seed 1."
        ),
        (
            "Delays are seconds after the injection; margins in mm (static stability margin, "
            "negative = the centre of mass outside the support polygon)."
        ),
        "",
        "## Baselines (no injection)",
        "",
        "| controller | gait | outcome | faults while walking | observed = commanded | note |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for b in baselines:
        lines.append(
            f"| {b['controller']} | {b['gait']} | {b['outcome']} | {b['faults_walking']} | "
            f"{b['observed_matches_commanded']} | {b.get('note', '')} |"
        )
    lines += [
        "",
        "## Summary",
        "",
        "| controller | runs | fell | fell, no fault before | safe | fault, not safe | walks on | undetected |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in sorted({r["controller"] for r in rows}, key=CONTROLLERS.index):
        rs = [r for r in rows if r["controller"] == c]
        fell_nofault = [
            r
            for r in rs
            if r["fell"]
            and (
                r["first_fault"] is None
                or (r["fell_s"] is not None and r["detect_s"] > r["fell_s"])
            )
        ]
        cnt = {
            o: sum(1 for r in rs if r["outcome"] == o)
            for o in ("fell", "safe", "fault", "walks", "undetected")
        }
        lines.append(
            f"| {c} | {len(rs)} | {cnt['fell']} | {len(fell_nofault)} | {cnt['safe']} | {cnt['fault']} | "
            f"{cnt['walks']} | {cnt['undetected']} |"
        )
    lines += [
        "",
        "## Every run",
        "",
        "| controller | injection | outcome | first fault (node, leg) | detect s | safe s | margin at stop mm | min margin after mm | fell s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        ff = r["first_fault"]
        f = "—" if ff is None else f"{ff['name']} ({ff['node']}, {ff['leg']})"
        lines.append(
            f"| {r['controller']} | `{r['spec']}` | {r['outcome']} | {f} | {fmt(r['detect_s'])} | "
            f"{fmt(r['safe_s'])} | {fmt(r['margin_at_stop_m'], scale=1000, plus=True)} | "
            f"{fmt(r['min_margin_after_m'], scale=1000, plus=True)} | {fmt(r['fell_s'])} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Fault sweep: host_sim --inject over every stuck sensed input x value x leg x "
        "controller and the other injection kinds on the crawl; writes the table as Markdown "
        "and JSON (a study: exit 0 whatever it finds, 1 when a run fails)."
    )
    ap.add_argument(
        "--host-sim",
        type=Path,
        default=HOST_SIM,
        help="host_sim binary (default %(default)s)",
    )
    ap.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="parallel runs (default: the cores, %(default)s)",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=30.0,
        help="--duration of each run, s (default %(default)g)",
    )
    ap.add_argument(
        "--at",
        type=float,
        default=8.0,
        help="injection time, simulation s (default %(default)g)",
    )
    ap.add_argument(
        "--controllers",
        default="sync,combinational,async,async_robust",
        help="comma-separated (default %(default)s)",
    )
    ap.add_argument(
        "--kinds",
        default="stuck,other",
        help="stuck (every stuck input), other (silent busoff drop garbage delay slow jam), or both (default %(default)s)",
    )
    ap.add_argument(
        "--match",
        default=None,
        metavar="TEXT",
        help="only the injections whose spec contains TEXT (e.g. 'leg=1,' or 'silent')",
    )
    ap.add_argument(
        "--combinational-gait",
        default=None,
        metavar="NAME",
        help="sweep the combinational controller on this (Markov) catalog gait; default: baseline only",
    )
    ap.add_argument(
        "--markdown",
        type=Path,
        default=ROOT / "build" / "fault-sweep.md",
        help="Markdown table (default %(default)s)",
    )
    ap.add_argument(
        "--json",
        type=Path,
        default=ROOT / "build" / "fault-sweep.json",
        help="JSON records (default %(default)s)",
    )
    args = ap.parse_args(argv)
    ctrls = [c for c in args.controllers.split(",") if c]
    for c in ctrls:
        if c not in CONTROLLERS:
            ap.error(f"--controllers: '{c}' is not one of {', '.join(CONTROLLERS)}")
    kinds = {k for k in args.kinds.split(",") if k}
    if not kinds <= {"stuck", "other"} or not kinds:
        ap.error(f"--kinds: '{args.kinds}' is not stuck, other or stuck,other")
    if args.jobs < 1:
        ap.error("--jobs must be at least 1")
    if not (0 < args.duration <= 3600) or not (0 <= args.at <= 3600):
        ap.error("--duration must be in (0, 3600] and --at in [0, 3600]")
    if not args.host_sim.is_file():
        print(
            f"fault_sweep: {args.host_sim}: no such host_sim (make sim builds it)",
            file=sys.stderr,
        )
        return 1

    def gait_of(c: str) -> str:
        if c == "combinational":
            return args.combinational_gait or "crawl"
        return "crawl"

    specs: list[tuple[str, str]] = []
    if "stuck" in kinds:
        specs += stuck_specs(args.at)
    if "other" in kinds:
        specs += other_specs(args.at)
    if args.match is not None:
        specs = [(k, sp) for k, sp in specs if args.match in sp]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        base = list(
            pool.map(
                lambda c: run_one(
                    args.host_sim, Run(c, gait_of(c), None, "baseline"), args.duration
                ),
                ctrls,
            )
        )
        swept = []
        baselines = []
        for b in base:
            rec = row(b)
            if b.controller == "combinational" and args.combinational_gait is None:
                rec["note"] = (
                    "refuses the crawl (not Markov) and no Markov catalog gait walks this machine: "
                    "not swept (--combinational-gait NAME sweeps it anyway)"
                )
            elif b.outcome != "walks":
                rec["note"] = "the healthy run does not walk: not swept"
            else:
                swept.append(b.controller)
            baselines.append(rec)
        todo = [Run(c, gait_of(c), spec, kind) for c in swept for kind, spec in specs]
        done = list(pool.map(lambda r: run_one(args.host_sim, r, args.duration), todo))
    rows = [row(r) for r in done]
    failed = [r for r in done + base if r.error is not None and not r.refused]
    args.markdown.parent.mkdir(parents=True, exist_ok=True)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.markdown.write_text(markdown(rows, baselines, args))
    args.json.write_text(
        json.dumps(
            {
                "duration_s": args.duration,
                "at_s": args.at,
                "gait": "crawl",
                "baselines": baselines,
                "runs": rows,
            },
            indent=1,
        )
        + "\n"
    )
    print(
        f"fault_sweep: {len(done)} runs ({', '.join(swept) or 'no controller'}) -> {args.markdown}, {args.json}"
    )
    for r in failed:
        print(f"fault_sweep: {r.controller} {r.spec}: {r.error}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
