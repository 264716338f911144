#!/usr/bin/env python3
"""The fault sweep (``make fault-sweep``): every single stuck sensed input x value x leg x
controller, plus the other injection kinds, on one machine and gait (default the crawl on the
quadruped; ``--machine hexapod`` sweeps the hexapod ripple), each a ``host_sim --inject SPEC
--json --trace`` run; the table (fault -> first fault reported, detection delay, time to the
safe state, least margin until the safe state, margin at the stop, least margin after, fell)
as Markdown and JSON.

Controllers: all four by default.  A controller that refuses the gait (the combinational one
takes Markov gaits only: the crawl is not one, host_sim exits 2 before the walk) is reported
as ``refused`` and not swept; ``--combinational-gait NAME`` gives it another gait.

Each controller's healthy run (no --inject) is the baseline; a controller whose baseline does
not walk (a fault, a fall, or an observed gait other than the commanded one) is reported as such
and not swept.  The number of legs (and so the specs) comes from the baselines' summaries.
Runs go in parallel processes (``--jobs``); same arguments = same table (the runs are
deterministic: host_sim's "same arguments + seed = same log").

Margins come from the run's --trace (the model's static stability margin every step, the
value host_sim's summary takes its own from), split at the safe state (host_sim's
``safe_s``): ``min_margin_to_safe_m`` from the injection until the machine stands safe (to the
end of the run when it never does) -- issue 10's criterion: the fault is detected and the
machine stands in its safe state before the margin goes negative -- and
``min_margin_after_safe_m`` from then to the end of the run (the machine settling on its
lowered feet).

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
import csv
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
HOST_SIM = ROOT / "host_sim" / "host_sim"
CONTROLLERS = ("sync", "combinational", "async", "async_robust")
SIGNALS = ("h1", "h2", "h3", "contact", "knee_raised", "knee_lowered")
LEGS = (1, 2, 3, 4)


def gait_args(gait: str) -> list[str]:
    """host_sim's options for a catalog gait name or a gait file (a path ending in .json or
    naming an existing file)."""
    if gait.endswith(".json") or os.sep in gait or Path(gait).is_file():
        return ["--gait-file", gait]
    return ["--gait", gait]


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
    #: the machine: a built-in name or a file (None: host_sim's default, the quadruped)
    machine: str | None = None
    #: least margins from the trace (see the module docstring); None without a trace
    margins: dict[str, float | None] = field(default_factory=dict)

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


def stuck_specs(at: float, legs: int = 4) -> list[tuple[str, str]]:
    return [
        ("stuck", f"stuck:leg={leg},signal={sig},value={v}@{at:g}")
        for leg in range(1, legs + 1)
        for sig in SIGNALS
        for v in (0, 1)
    ]


def other_specs(at: float, legs: int = 4) -> list[tuple[str, str]]:
    t = f"@{at:g}"
    every = range(1, legs + 1)
    nodes = [f"leg{leg}" for leg in every] + ["controller"]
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
    out += [
        ("slow", f"slow:leg={leg},joint=hip,scale={sc}{t}")
        for leg in every
        for sc in ("0.5", "0.3")
    ]
    out += [("slow", f"slow:leg={leg},joint=knee,scale=0.2{t}") for leg in every]
    out += [
        ("jam", f"jam:leg={leg},joint={j}{t}") for leg in every for j in ("hip", "knee")
    ]
    return out


def trace_margins(
    path: Path, t_inj: float | None, t_fault: float | None, t_safe: float | None
) -> dict[str, float | None]:
    """Least margins of a --trace file: from the injection to the first fault, to the safe
    state (the end when never safe), and after the safe state."""
    to_fault: float | None = None
    to_safe: float | None = None
    after: float | None = None
    if t_inj is None:
        return {}
    with path.open(newline="") as f:
        for rec in csv.DictReader(f):
            t = float(rec["t_s"])
            if t < t_inj:
                continue
            m = float(rec["margin_m"])
            if t_fault is None or t < t_fault:
                to_fault = m if to_fault is None else min(to_fault, m)
            if t_safe is None or t < t_safe:
                to_safe = m if to_safe is None else min(to_safe, m)
            else:
                after = m if after is None else min(after, m)
    return {
        "min_margin_to_fault_m": to_fault,
        "min_margin_to_safe_m": to_safe,
        "min_margin_after_safe_m": after,
    }


def run_one(host_sim: Path, run: Run, duration: float, trace: bool = True) -> Run:
    cmd = [str(host_sim), "--no-progress", "--json"]
    if run.machine is not None:
        cmd += ["--machine", run.machine]
    cmd += gait_args(run.gait)
    cmd += ["--controller", run.controller, "--duration", f"{duration:g}"]
    if run.spec is not None:
        cmd += ["--inject", run.spec]
    with tempfile.TemporaryDirectory(prefix="fault_sweep.") as tmp:
        tr = Path(tmp) / "trace.csv"
        if trace and run.spec is not None:
            cmd += ["--trace", str(tr)]
        proc = subprocess.run(
            cmd, capture_output=True, text=True, check=False, timeout=600
        )
        try:
            out = json.loads(proc.stdout)
        except json.JSONDecodeError:
            out = {}
        if proc.returncode != 0:
            run.error = str(
                out.get("error") or proc.stderr.strip() or f"exit {proc.returncode}"
            )
            run.refused = proc.returncode == 2 and " refuses gait " in run.error
            return run
        run.summary = out
        if tr.is_file():
            x = run.injection
            t0 = x.get("t_s")
            ff = x.get("first_fault")
            safe = x.get("safe_s")
            run.margins = trace_margins(
                tr,
                t0,
                None if ff is None else float(ff["t_s"]),
                None if safe is None or t0 is None else float(t0) + float(safe),
            )
    return run


def fmt(x: Any, unit: str = "", scale: float = 1.0, plus: bool = False) -> str:
    if x is None:
        return "—"
    v = float(x) * scale
    return (f"{v:+.0f}" if plus else f"{v:.3f}") + unit


def fmt_mm(x: Any) -> str:
    """A margin in mm: whole mm, one decimal under 10 mm (so -1.6 is not read as -2)."""
    if x is None:
        return "—"
    v = float(x) * 1000.0
    return f"{v:+.1f}" if abs(v) < 10.0 else f"{v:+.0f}"


def row(r: Run) -> dict[str, Any]:
    """The table row of a run (also the JSON record)."""
    x = r.injection
    ff = x.get("first_fault")
    s = r.summary
    return {
        "controller": r.controller,
        "gait": r.gait,
        "machine": s.get("machine", r.machine),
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
        "min_margin_to_fault_m": r.margins.get("min_margin_to_fault_m"),
        "min_margin_to_safe_m": r.margins.get("min_margin_to_safe_m"),
        "min_margin_after_safe_m": r.margins.get("min_margin_after_safe_m"),
        "fell": x.get("fell") if r.spec is not None else s.get("fell"),
        "fell_s": x.get("fell_s"),
        "faults_walking": s.get("faults_walking"),
        "observed_matches_commanded": s.get("observed_matches_commanded"),
        "error": r.error,
    }


def summary_counts(rs: list[dict[str, Any]]) -> dict[str, int]:
    """The summary columns of one controller's rows."""
    fell_nofault = [
        r
        for r in rs
        if r["fell"]
        and (
            r["first_fault"] is None
            or (r["fell_s"] is not None and r["detect_s"] > r["fell_s"])
        )
    ]
    neg = [
        r
        for r in rs
        if r["min_margin_to_safe_m"] is not None and r["min_margin_to_safe_m"] <= 0.0
    ]
    cnt = {
        o: sum(1 for r in rs if r["outcome"] == o)
        for o in ("fell", "safe", "fault", "walks", "undetected")
    }
    cnt["runs"] = len(rs)
    cnt["fell_no_fault"] = len(fell_nofault)
    cnt["margin_not_positive"] = len(neg)
    return cnt


def markdown(
    rows: list[dict[str, Any]],
    baselines: list[dict[str, Any]],
    args: argparse.Namespace,
    machine: str,
    gait: str,
) -> str:
    lines = [
        "# Fault sweep",
        "",
        (
            f"`python3 bench/fault_sweep.py` (make fault-sweep): host_sim `--machine {machine} "
            f"--gait {gait} --duration {args.duration:g}`, each fault injected at "
            f"t = {args.at:g} s (simulation time), seed 1."
        ),
        (
            "Delays are seconds after the injection; margins in mm (static stability margin, "
            'negative = the centre of mass outside the support polygon); "until safe": from '
            "the injection until the machine stands in its safe state (the end of the run when "
            "it never does)."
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
        "| controller | runs | fell | fell, no fault before | safe | fault, not safe | walks on | undetected | margin ≤ 0 until safe |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in sorted({r["controller"] for r in rows}, key=CONTROLLERS.index):
        n = summary_counts([r for r in rows if r["controller"] == c])
        lines.append(
            f"| {c} | {n['runs']} | {n['fell']} | {n['fell_no_fault']} | {n['safe']} | "
            f"{n['fault']} | {n['walks']} | {n['undetected']} | {n['margin_not_positive']} |"
        )
    lines += [
        "",
        "## Every run",
        "",
        "| controller | injection | outcome | first fault (node, leg) | detect s | safe s | least margin until safe mm | margin at stop mm | least margin after safe mm | fell s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        ff = r["first_fault"]
        f = "—" if ff is None else f"{ff['name']} ({ff['node']}, {ff['leg']})"
        lines.append(
            f"| {r['controller']} | `{r['spec']}` | {r['outcome']} | {f} | {fmt(r['detect_s'])} | "
            f"{fmt(r['safe_s'])} | {fmt_mm(r['min_margin_to_safe_m'])} | "
            f"{fmt_mm(r['margin_at_stop_m'])} | {fmt_mm(r['min_margin_after_safe_m'])} | "
            f"{fmt(r['fell_s'])} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Fault sweep: host_sim --inject over every stuck sensed input x value x leg x "
        "controller and the other injection kinds on one machine and gait; writes the table as "
        "Markdown and JSON (a study: exit 0 whatever it finds, 1 when a run fails)."
    )
    ap.add_argument(
        "--host-sim",
        type=Path,
        default=HOST_SIM,
        help="host_sim binary (default %(default)s)",
    )
    ap.add_argument(
        "--machine",
        default=None,
        metavar="NAME|FILE",
        help="host_sim --machine: quadruped, hexapod or a machine file (default: host_sim's, the quadruped)",
    )
    ap.add_argument(
        "--gait",
        default=None,
        metavar="NAME|FILE",
        help="a catalog gait or a gait file (.json: host_sim --gait-file) (default: host_sim's "
        "for the machine: crawl on the quadruped, hexapod_ripple on the hexapod)",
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
        metavar="NAME|FILE",
        help="the combinational controller's gait when it differs (it takes Markov gaits only; "
        "default: --gait)",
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
        if c == "combinational" and args.combinational_gait is not None:
            return str(args.combinational_gait)
        if args.gait is not None:
            return str(args.gait)
        return "hexapod_ripple" if args.machine == "hexapod" else "crawl"

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        base = list(
            pool.map(
                lambda c: run_one(
                    args.host_sim,
                    Run(c, gait_of(c), None, "baseline", machine=args.machine),
                    args.duration,
                ),
                ctrls,
            )
        )
        swept = []
        baselines = []
        legs = 4
        machine = args.machine or "quadruped"
        for b in base:
            rec = row(b)
            if b.summary:
                legs = int(b.summary.get("legs", legs))
                machine = str(b.summary.get("machine", machine))
            if b.refused:
                rec["note"] = f"refuses the gait: not swept ({b.error})"
            elif b.outcome != "walks":
                rec["note"] = "the healthy run does not walk: not swept"
            else:
                swept.append(b.controller)
            baselines.append(rec)
        specs: list[tuple[str, str]] = []
        if "stuck" in kinds:
            specs += stuck_specs(args.at, legs)
        if "other" in kinds:
            specs += other_specs(args.at, legs)
        if args.match is not None:
            specs = [(k, sp) for k, sp in specs if args.match in sp]
        todo = [
            Run(c, gait_of(c), spec, kind, machine=args.machine)
            for c in swept
            for kind, spec in specs
        ]
        done = list(pool.map(lambda r: run_one(args.host_sim, r, args.duration), todo))
    rows = [row(r) for r in done]
    failed = [r for r in done + base if r.error is not None and not r.refused]
    gait = gait_of("sync")
    args.markdown.parent.mkdir(parents=True, exist_ok=True)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.markdown.write_text(markdown(rows, baselines, args, machine, gait))
    args.json.write_text(
        json.dumps(
            {
                "duration_s": args.duration,
                "at_s": args.at,
                "machine": machine,
                "legs": legs,
                "gait": gait,
                "baselines": baselines,
                "summary": {
                    c: summary_counts([r for r in rows if r["controller"] == c])
                    for c in swept
                },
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
