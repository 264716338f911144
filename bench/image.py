"""make bench-image: the controller node's STM32F042 image (make firmware-stm32f0) in the closed
loop (host_sim --controller-image) for every controller, a longer walk each: cycles per control
step, the worst interrupt latency per IRQ (SysTick, CAN), the worst time from a frame's arrival
in the bxCAN FIFO to its read, when the frames leave after the tick, overruns, and the
emulation's speed (emulated seconds per CPU second, and the run's CPU time against the
host-built node's in the same minute).  Each image run's candump log is compared with the host
build's: byte-identical or not is reported.

Then (unless --catalog-duration 0) every machine x catalog gait x controller that host_sim takes
(`host_sim --machine M --list-gaits --json`: the controllers each gait accepts), a short walk
each with the image and with the host-built node: how many give the same candump log byte for
byte, and the ones that do not.

Writes a Markdown table (--markdown FILE) and, with --doc FILE, replaces the text between the
markers ``<!-- bench-image:begin -->`` and ``<!-- bench-image:end -->`` in FILE.

Usage: python -m bench.image --image ELF --host-sim PATH [--duration S] [--catalog-duration S]
       [--markdown FILE] [--doc FILE]...
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

#: (label, host_sim arguments, walking time or None for --duration): every controller; the
#: combinational one on the hexapod's ripple (no quadruped catalog gait is Markov with three
#: feet down), at the default 2 ms and at 8 ms; gait changes while walking (--schedule: the
#: SELECT with a transition plan is the heaviest step), each with its own walking time.
RUNS: tuple[tuple[str, tuple[str, ...], float | None], ...] = (
    ("crawl, sync", ("--controller", "sync"), None),
    ("crawl, async", ("--controller", "async"), None),
    ("crawl, async_robust", ("--controller", "async_robust"), None),
    (
        "hexapod ripple, combinational",
        ("--machine", "hexapod", "--gait", "hexapod_ripple", "--controller", "combinational"),
        None,
    ),
    (
        "hexapod ripple, combinational, 8 ms",
        ("--machine", "hexapod", "--gait", "hexapod_ripple", "--controller", "combinational",
         "--control-period", "0.008"),
        None,
    ),
    ("hexapod ripple, sync", ("--machine", "hexapod", "--gait", "hexapod_ripple"), None),
    (
        "crawl 6 s -> rs_walk_lateral_43 4 s at 10 s, sync, 30 s",
        ("--schedule", "0:crawl:6,10:rs_walk_lateral_43:4"),
        30.0,
    ),
    (
        "crawl 6 s -> rs_walk_lateral_43 4 s at 10 s, async, 30 s",
        ("--controller", "async", "--schedule", "0:crawl:6,10:rs_walk_lateral_43:4"),
        30.0,
    ),
    (
        "hexapod wave 8 s -> tetrapod 7 s -> tripod 6 s (30, 60 s), sync, 90 s",
        ("--machine", "hexapod",
         "--schedule", "0:hexapod_wave:8,30:hexapod_tetrapod:7,60:hexapod_tripod:6"),
        90.0,
    ),
)  # fmt: skip

BEGIN, END = "<!-- bench-image:begin -->", "<!-- bench-image:end -->"


def run(host_sim: Path, log: Path, args: tuple[str, ...]) -> dict[str, Any]:
    done = subprocess.run(
        [str(host_sim), "--no-progress", "--json", "--log", str(log), *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=3600,
    )
    if done.returncode != 0:
        raise SystemExit(
            f"bench-image: host_sim {' '.join(args)} failed: {done.stderr.strip()}"
        )
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def table(rows: list[dict[str, Any]], duration: float) -> str:
    head = (
        f"Measured by `make bench-image` ({duration:g} s of walking, or what the label says, "
        "after 0.5 s standing, seed 1; "
        "48 MHz HCLK, one flash wait state with prefetch; cycles from the SysTick that "
        "schedules a step to the WFI after it; latency from the line becoming pending to the "
        "handler's first instruction; CPU time of the whole host_sim run, image against the "
        "host-built node, measured one after the other).\n\n"
        "| run | log = host build | cycles per step min / mean / max | step max | "
        "SysTick latency max | CAN latency max | FIFO to read max | frames leave after the "
        "tick | overruns | emulated s per CPU s | CPU s image / host |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    )
    lines = []
    for r in rows:
        m = r["image"]
        c = m["cycles_per_step"]
        lat = m["irq_latency"]
        lines.append(
            f"| {r['label']} | {'yes' if r['same'] else 'no'} | "
            f"{c['min']:.0f} / {c['mean']:.0f} / {c['max']:.0f} | "
            f"{m['step_max_s'] * 1e6:.0f} us | "
            f"{lat['systick']['max_cycles']:.0f} cycles ({lat['systick']['max_s'] * 1e9:.0f} ns) | "
            f"{lat['can']['max_cycles']:.0f} cycles ({lat['can']['max_s'] * 1e9:.0f} ns) | "
            f"{m['rx']['fifo_to_read_max_s'] * 1e6:.1f} us | "
            f"{m['tx']['after_tick_min_s'] * 1e6:.0f}..{m['tx']['after_tick_max_s'] * 1e6:.0f} us | "
            f"{m['overruns']} | {m['emulated_per_cpu']:.1f} | "
            f"{r['cpu_image_s']:.2f} / {r['cpu_host_s']:.2f} |"
        )
    return head + "\n".join(lines) + "\n"


MACHINES = ("quadruped", "hexapod")


def catalog(
    host_sim: Path, image: Path, duration: float, tmp: Path
) -> tuple[list[str], list[str]]:
    """(cells with the same log, cells without) over machine x catalog gait x controller."""
    same, differ = [], []
    for machine in MACHINES:
        done = subprocess.run(
            [str(host_sim), "--machine", machine, "--list-gaits", "--json"],
            capture_output=True, text=True, check=True, timeout=60,
        )  # fmt: skip
        for g in json.loads(done.stdout):
            for ctrl in g["controllers"]:
                args = ("--machine", machine, "--gait", g["name"], "--controller", ctrl,
                        "--duration", f"{duration:g}", "--settle", "0.5")  # fmt: skip
                run(host_sim, tmp / "h.log", args)
                run(host_sim, tmp / "i.log", ("--controller-image", str(image), *args))
                cell = f"{machine} {g['name']} {ctrl}"
                ok = (tmp / "h.log").read_bytes() == (tmp / "i.log").read_bytes()
                (same if ok else differ).append(cell)
        print(f"bench-image: catalog on the {machine}: done", file=sys.stderr)
    return same, differ


def catalog_text(same: list[str], differ: list[str], duration: float) -> str:
    n = len(same) + len(differ)
    text = (
        f"\nEvery machine x catalog gait x controller host_sim takes ({n} runs of {duration:g} s "
        f"of walking): the image's candump log is the host build's, byte for byte, in "
        f"{len(same)} of {n}"
    )
    return text + (": " + ", ".join(differ) + " differ.\n" if differ else ".\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--image", type=Path, required=True, help="the STM32F042 image (ELF)"
    )
    ap.add_argument("--host-sim", type=Path, required=True, help="the host_sim binary")
    ap.add_argument(
        "--duration", type=float, default=30.0, help="walking time, s (default 30)"
    )
    ap.add_argument(
        "--catalog-duration",
        type=float,
        default=10.0,
        help="walking time of each machine x catalog gait x controller run, s (default 10; "
        "0: none)",
    )
    ap.add_argument("--markdown", type=Path, help="write the table here")
    ap.add_argument("--doc", type=Path, action="append", default=[],
                    help="replace the marked section of this file (repeatable)")  # fmt: skip
    a = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, args, walk in RUNS:
            duration = a.duration if walk is None else walk
            common = (*args, "--duration", f"{duration:g}", "--settle", "0.5")
            h = run(a.host_sim, Path(tmp) / "h.log", common)
            i = run(
                a.host_sim,
                Path(tmp) / "i.log",
                ("--controller-image", str(a.image), *common),
            )
            same = (Path(tmp) / "h.log").read_bytes() == (
                Path(tmp) / "i.log"
            ).read_bytes()
            rows.append(
                {
                    "label": label,
                    "image": i["image"],
                    "same": same,
                    "cpu_image_s": i["cpu_time_s"],
                    "cpu_host_s": h["cpu_time_s"],
                }
            )
            print(f"bench-image: {label}: done", file=sys.stderr)
        text = table(rows, a.duration)
        if a.catalog_duration > 0:
            text += catalog_text(
                *catalog(a.host_sim, a.image, a.catalog_duration, Path(tmp)),
                a.catalog_duration,
            )
    print(text)
    if a.markdown is not None:
        a.markdown.parent.mkdir(parents=True, exist_ok=True)
        a.markdown.write_text(text)
    for doc in a.doc:
        s = doc.read_text()
        if BEGIN not in s or END not in s:
            raise SystemExit(f"bench-image: {doc}: no {BEGIN} ... {END} markers")
        pre, rest = s.split(BEGIN, 1)
        _, post = rest.split(END, 1)
        doc.write_text(pre + BEGIN + "\n" + text + END + post)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
