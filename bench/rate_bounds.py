"""The paper's tau_r condition on this plant (docs/simulator.md, "Rate profiles"): from
host_sim --trace, each transfer's parts -- knee raise, hip swing to the forward limit, knee
lower -- and the time from the lift-off command to the landing (support) command.

    .venv/bin/python bench/rate_bounds.py [--duration S] [--json]
    .venv/bin/python bench/rate_bounds.py --check N [--sigma S] [--dt D] [--seed K]

prints, for the crawl (tau = 6 s) and the hexapod wave and ripple under the asynchronous
controller, tau_r at transfer scales 0.5 .. 2 and the lift-to-landing-command time at
support rates 0.6 .. 1.6 (each the median over the run's transfers, and the least); with
--check, N random profiles inside the documented bounds on those gaits under async,
async_robust and sync, and how many walk with the commanded gait.
"""

from __future__ import annotations

import argparse
import csv
import json
import random
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
HOST_SIM = ROOT / "host_sim" / "host_sim"
#: the machines' h1 angle (machines/*.json hip.h1_rad): a hip at or before it is at its
#: forward limit (h1'h2'h3')
H1_RAD = -0.40

CELLS = [
    ("quadruped", "crawl"),
    ("hexapod", "hexapod_wave"),
    ("hexapod", "hexapod_ripple"),
]
TRANSFER_SCALES = [0.5, 0.75, 0.8, 1.0, 1.2, 1.5, 2.0]
SUPPORT_RATES = [0.6, 0.75, 0.8, 1.0, 1.2, 1.3, 1.4, 1.6]


@dataclass
class Transfer:
    """One transfer of one leg, seconds of simulation time."""

    leg: int
    raise_s: float  # lift-off command -> knee raised (knee command leaves FORWARD)
    swing_s: float  # knee raised -> hip at its forward limit (angle <= h1)
    lower_s: float  # landing command -> knee lowered (knee command leaves REARWARD)
    lift_to_land_cmd_s: float  # lift-off command -> landing command

    @property
    def tau_r_s(self) -> float:
        """Knee raise + hip swing + knee lower."""
        return self.raise_s + self.swing_s + self.lower_s


def transfers(trace: Path, legs: int) -> list[Transfer]:
    """Every complete transfer in a --trace CSV (cmdN = hip digit, knee digit: 0 locked,
    1 forward, 2 rearward)."""
    rows = list(csv.DictReader(trace.open()))
    out: list[Transfer] = []
    for i in range(1, legs + 1):
        t_lift = t_raised = t_fwd = t_land = None
        prev = None
        for r in rows:
            t = float(r["t_s"])
            hip, knee = r[f"cmd{i}"][0], r[f"cmd{i}"][1]
            if prev is not None:
                phip, pknee = prev
                if hip == "1" and phip != "1":
                    t_lift, t_raised, t_fwd, t_land = t, None, None, None
                if (
                    t_lift is not None
                    and t_raised is None
                    and pknee == "1"
                    and knee != "1"
                ):
                    t_raised = t
                if (
                    t_raised is not None
                    and t_fwd is None
                    and float(r[f"hip{i}_rad"]) <= H1_RAD
                ):
                    t_fwd = t
                if t_lift is not None and hip == "2" and phip == "1":
                    t_land = t
                if t_land is not None and pknee == "2" and knee != "2":
                    if (
                        t_raised is not None
                        and t_fwd is not None
                        and t_lift is not None
                    ):
                        out.append(
                            Transfer(
                                i,
                                t_raised - t_lift,
                                t_fwd - t_raised,
                                t - t_land,
                                t_land - t_lift,
                            )
                        )
                    t_lift = t_land = None
            prev = (hip, knee)
    return out


def median(xs: list[float]) -> float | None:
    """The median, or None when there is nothing (a run that faulted before a transfer)."""
    return statistics.median(xs) if xs else None


def run(
    machine: str, gait: str, args: list[str], duration: float
) -> tuple[list[Transfer], dict[str, Any]]:
    with tempfile.TemporaryDirectory() as d:
        trace = Path(d) / "t.csv"
        done = subprocess.run(
            [str(HOST_SIM), "--machine", machine, "--gait", gait, "--controller", "async",
             "--duration", str(duration), "--no-progress", "--json", "--trace", str(trace),
             *args],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        summary = json.loads(done.stdout)
        return transfers(trace, int(summary["legs"])), summary


#: docs/simulator.md "The tau_r condition on this plant": the bounds
RATE_BOUNDS = (0.75, 1.3)
TRANSFER_BOUNDS = (0.8, 1.2)


def check_bounds(
    samples: int, sigma: float, dt: float, seed: int, duration: float
) -> int:
    """Random profiles inside the bounds: per sample a walk of the common rate (its seed
    drawn) and per-leg transfer scales uniform in TRANSFER_BOUNDS, on every cell under the
    asynchronous controllers and the synchronous one; one line per run, then the counts."""
    rng = random.Random(seed)
    counts: dict[tuple[str, str], list[int]] = {}
    lo, hi = RATE_BOUNDS
    for k in range(samples):
        walk_seed = rng.randrange(1, 10**6)
        scales = [round(rng.uniform(*TRANSFER_BOUNDS), 3) for _ in range(6)]
        for machine, gait in CELLS:
            legs = 4 if machine == "quadruped" else 6
            for ctrl in ("async", "async_robust", "sync"):
                done = subprocess.run(
                    [str(HOST_SIM), "--machine", machine, "--gait", gait, "--controller", ctrl,
                     "--duration", str(duration), "--no-progress", "--json",
                     "--hip-rate-profile",
                     f"walk:lo={lo},hi={hi},sigma={sigma},dt={dt},seed={walk_seed}",
                     "--transfer-speed-scale",
                     ",".join(f"{i + 1}:{scales[i]}" for i in range(legs))],
                    capture_output=True, text=True, check=True,
                )  # fmt: skip
                d = json.loads(done.stdout)
                ok = (
                    d["observed_matches_commanded"]
                    and d["matching_cycles"] == d["steady_cycles"]
                    and not d["faults"]
                    and not d["fell"]
                )
                c = counts.setdefault((gait, ctrl), [0, 0])
                c[0 if ok else 1] += 1
                faults = [f["name"] for f in d["faults"][:1]]
                print(
                    f"{k} {walk_seed} {gait} {ctrl} {'OK' if ok else 'FAIL'} "
                    f"{d['matching_cycles']}/{d['steady_cycles']} {faults}"
                    f"{' fell' if d['fell'] else ''}",
                    flush=True,
                )
    for (gait, ctrl), (good, bad) in counts.items():
        print(f"{gait} {ctrl}: {good} walk with G = commanded, {bad} do not")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--duration", type=float, default=30.0, help="walking time per run, s"
    )
    ap.add_argument("--json", action="store_true", help="the measurements as JSON")
    ap.add_argument(
        "--check",
        type=int,
        metavar="N",
        help="instead: N random profiles inside the bounds (--sigma, --dt, --seed)",
    )
    ap.add_argument(
        "--sigma", type=float, default=0.1, help="--check: the walk's sigma"
    )
    ap.add_argument("--dt", type=float, default=2.0, help="--check: the walk's dt, s")
    ap.add_argument("--seed", type=int, default=2026, help="--check: the draws' seed")
    a = ap.parse_args()
    if a.check is not None:
        return check_bounds(a.check, a.sigma, a.dt, a.seed, a.duration)
    result: dict[str, dict[str, dict[str, object]]] = {}
    for machine, gait in CELLS:
        cell: dict[str, dict[str, object]] = {"tau_r": {}, "lift_to_land": {}}
        for s in TRANSFER_SCALES:
            tr, summ = run(
                machine, gait, ["--transfer-speed-scale", str(s)], a.duration
            )
            cell["tau_r"][str(s)] = {
                "raise_s": median([x.raise_s for x in tr]),
                "swing_s": median([x.swing_s for x in tr]),
                "lower_s": median([x.lower_s for x in tr]),
                "tau_r_s": median([x.tau_r_s for x in tr]),
                "tau_r_max_s": max((x.tau_r_s for x in tr), default=None),
                "transfers": len(tr),
                "matches": summ["observed_matches_commanded"],
                "faults": [f["name"] for f in summ["faults"]],
            }
        for r in SUPPORT_RATES:
            tr, summ = run(
                machine, gait, ["--hip-rate-profile", f"steps:0={r}"], a.duration
            )
            cell["lift_to_land"][str(r)] = {
                "median_s": median([x.lift_to_land_cmd_s for x in tr]),
                "min_s": min((x.lift_to_land_cmd_s for x in tr), default=None),
                "transfers": len(tr),
                "matches": summ["observed_matches_commanded"],
                "faults": [f["name"] for f in summ["faults"]],
            }
        result[f"{machine} {gait}"] = cell
        print(f"done {machine} {gait}", file=sys.stderr)
    if a.json:
        print(json.dumps(result, indent=1))
        return 0
    for name, cell in result.items():
        print(f"## {name}")
        for key, v in cell["tau_r"].items():
            print(f"  transfer scale {key}: {v}")
        for key, v in cell["lift_to_land"].items():
            print(f"  support rate {key}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
