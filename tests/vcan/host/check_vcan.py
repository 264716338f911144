#!/usr/bin/env python3
"""Host-side checks of what the vcan test VM brought back (run by tests/vcan/host/test-vcan.sh).

Usage: ``check_vcan.py CHECK ARG``; exit status 0 when the check passes, 1 with a
``FAIL:`` line saying what is wrong.

``pycan OUTDIR``
    compares, frame by frame, what candump -l and ``locomata record`` (python-can's
    socketcan interface) captured from the same vcan0 traffic (``OUTDIR/pycan/``).
``crawl OUTDIR``
    runs ``locomata analyze --json`` on candump's own file from the two-process
    host_sim run (``OUTDIR/crawl/``), once for the controller's commanded rows
    and once for the feet: both must be the catalog's crawl (Fig. 1's G), with
    rows in the ratio 2:1:2:1:2:1:2:1 and Fig. 1's phases (within ``TOLERANCE``),
    over at least ``MIN_CYCLES`` complete cycles.
``hexapod OUTDIR``
    the same for the six-legged machine walking the catalog's ``hexapod_ripple``
    (``OUTDIR/hexapod/``): its 12 rows of one tick each, its phases.
``nocan HOST_SIM``
    on a kernel without AF_CAN (this one), ``HOST_SIM --can vcan0`` must exit 1
    with a message saying the kernel has no SocketCAN, in every role.

For pycan, both files are read with python-can's ``LogReader`` (the candump ``-l`` reader);
a frame is its (id, extended?, remote?, dlc, data).  The two captures must hold
exactly the frames that were sent (``sent-count``), in the same order, with the
same kernel receive timestamps (both read SO_TIMESTAMP of the same skb; allowed
difference ``TIMESTAMP_TOLERANCE_S`` for rounding of the float seconds).
"""

from __future__ import annotations

import errno
import json
import socket
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import can

#: The frames tests/vcan/guest/pycan.sh sends first with cansend, as candump -l prints them.
HANDPICKED = ("123#DEADBEEF", "000#", "7FF#0102030405060708", "1ABCDEF0#CAFE", "321#R")
#: Largest allowed timestamp difference between the two captures of one frame.
TIMESTAMP_TOLERANCE_S = 2e-6

#: Largest allowed differences from Fig. 1, per ``--source``: (row duration in
#: twelfths of the cycle, the crawl's tick; phase).  "command" is the controller's
#: commanded rows (CTRL_STATUS): its clock seen through the real bus, exact.
#: "contact" is the feet (LEG_FB): the physical foot is off the ground for the
#: commanded transfer row plus the knee's raise and lower, so the rows come out
#: near 1.8:1.2 rather than 2:1 -- the tolerance of the native end-to-end test
#: tests/python/test_analyze_host_sim.py (0.35 twelfths); measured in the VM
#: 1.78:1.24:1.76:1.22:1.78:1.24:1.76:1.22 and phases 0.501, 0.752, 0.252.
TOLERANCE = {"command": (0.01, 0.005), "contact": (0.35, 0.02)}
#: Fewest complete gait cycles the crawl capture must hold.
MIN_CYCLES = 1

Frame = tuple[int, bool, bool, int, bytes]


class CheckError(Exception):
    """A check failed; the message says what and where."""


def read_log(path: Path) -> tuple[list[Frame], list[float]]:
    """Frames and timestamps of a candump -l log, through python-can's reader."""
    frames: list[Frame] = []
    stamps: list[float] = []
    try:
        for msg in can.LogReader(str(path)):
            frames.append(
                (
                    msg.arbitration_id,
                    msg.is_extended_id,
                    msg.is_remote_frame,
                    msg.dlc,
                    bytes(msg.data),
                )
            )
            stamps.append(msg.timestamp)
    except (ValueError, OSError) as exc:
        raise CheckError(f"{path}: python-can cannot read it: {exc}") from exc
    return frames, stamps


def candump_text(frame: Frame) -> str:
    """A frame as candump -l writes it after the interface name."""
    ident, extended, remote, _dlc, data = frame
    head = f"{ident:08X}" if extended else f"{ident:03X}"
    return f"{head}#R" if remote else f"{head}#{data.hex().upper()}"


def only_file(folder: Path, pattern: str, what: str) -> Path:
    """The single file matching ``pattern`` in ``folder``."""
    found = sorted(folder.glob(pattern))
    if len(found) != 1:
        raise CheckError(
            f"{folder}: expected one {what} ({pattern}), found {len(found)}"
        )
    return found[0]


def check_pycan(out: str) -> list[str]:
    """Compare candump's and python-can's captures; return the report lines."""
    folder = Path(out) / "pycan"
    dump = only_file(folder, "candump-*.log", "candump -l file")
    rec = folder / "locomata-record.log"
    if not rec.is_file():
        raise CheckError(f"{rec} missing: locomata record wrote nothing")
    sent = int((folder / "sent-count").read_text())
    d_frames, d_stamps = read_log(dump)
    r_frames, r_stamps = read_log(rec)
    if len(d_frames) != sent:
        raise CheckError(
            f"{dump.name}: candump captured {len(d_frames)} frames, {sent} were sent"
        )
    got = tuple(candump_text(f) for f in d_frames[: len(HANDPICKED)])
    if got != HANDPICKED:
        raise CheckError(f"{dump.name}: first frames {got}, cansend sent {HANDPICKED}")
    if len(r_frames) != sent:
        raise CheckError(
            f"{rec.name}: locomata record captured {len(r_frames)} frames, {sent} were sent "
            f"(candump captured all {sent})"
        )
    for i, (d, r) in enumerate(zip(d_frames, r_frames, strict=True)):
        if d != r:
            raise CheckError(
                f"frame {i + 1}: candump has {candump_text(d)}, locomata record has {candump_text(r)}"
            )
    worst = max(abs(a - b) for a, b in zip(d_stamps, r_stamps, strict=True))
    if worst > TIMESTAMP_TOLERANCE_S:
        raise CheckError(
            f"timestamps differ by up to {worst * 1e6:.1f} us between the captures"
        )
    return [
        f"pycan: candump ({dump.name}) and locomata record via python-can socketcan "
        + f"({rec.name}) both hold "
        + f"the {sent} frames sent, identical in order, id, flags, dlc and data; "
        + f"timestamps agree within {worst * 1e6:.1f} us",
    ]


def run_json(args: list[str], what: str) -> Any:
    """Run ``args``, return its stdout parsed as JSON; fail naming ``what``."""
    proc = subprocess.run(args, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise CheckError(f"{what} exited with {proc.returncode}: {proc.stderr.strip()}")
    try:
        return json.loads(proc.stdout)
    except json.JSONDecodeError as exc:
        raise CheckError(
            f"{what} printed no JSON ({exc}): {proc.stdout[:200]!r}"
        ) from exc


def locomata(*args: str) -> list[str]:
    """The command line running the project's CLI with this interpreter."""
    return [sys.executable, "-m", "locomata.cli", *args]


def analyze(dump: Path, source: str) -> Any:
    """``locomata analyze --json --source SOURCE`` of a capture."""
    return run_json(
        locomata("analyze", str(dump), "--source", source, "--json"),
        f"locomata analyze --source {source} {dump.name}",
    )


def in_ticks(result: Any, tau_ticks: int) -> list[float]:
    """Row durations in units of tau/tau_ticks, the gait's tick (the crawl: twelfths of the
    cycle, t = 2,1,2,1,2,1,2,1)."""
    tau = float(result["tau_s"])
    return [float(d) / (tau / tau_ticks) for d in result["durations_s"]]


#: The one fault allowed before START: leg nodes that ran before the controller (the plant
#: starts first) time out waiting for commands and hold, as on the real machine; the
#: controller sees them, enters its safe state, and the operator's CLEAR_FAULT lets it go.
START_ORDER_FAULT = "command_timeout"


def check_faults(ctrl: dict[str, Any]) -> str:
    """No fault while walking; before START only the start-order command timeouts, cleared
    by the operator.  Returns a note on the faults before START ("" when none)."""
    faults = ctrl.get("faults")
    total = ctrl.get("faults_total")
    if not isinstance(faults, list) or not isinstance(total, int):
        raise CheckError(f"controller.json has no faults/faults_total: {ctrl}")
    walking = [f for f in faults if f.get("walking", True)]
    if ctrl.get("faults_walking", total) != 0 or walking:
        raise CheckError(
            f"the controller raised faults over vcan0 while walking: {walking or faults}"
        )
    if total > len(faults):
        raise CheckError(
            f"the controller raised {total} faults, only {len(faults)} listed"
        )
    odd = [f for f in faults if f.get("name") != START_ORDER_FAULT]
    if odd:
        raise CheckError(f"the controller raised faults over vcan0 before START: {odd}")
    if faults and not ctrl.get("operator_clear_faults"):
        raise CheckError(f"faults before START were never cleared: {faults}")
    if not faults:
        return ""
    legs = sorted({int(f.get("leg", 0)) for f in faults})
    return (
        f"before START: {len(faults)} {START_ORDER_FAULT} of legs "
        + ",".join(str(x) for x in legs)
        + f" (the plant ran first), cleared by {ctrl['operator_clear_faults']} CLEAR_FAULT"
    )


#: Largest allowed differences from the catalog's hexapod ripple (12 rows of one tick each),
#: per ``--source`` (row duration in ticks, phase).  "command" is exact as for the crawl;
#: "contact": every foot is off the ground for its commanded transfer plus the knee's raise
#: and lower, which lengthens the rows a landing ends and shortens the ones a lift begins;
#: measured in the VM 0.69:1.37:0.63:1.35:0.65:1.33:0.67:1.38:0.62:1.37:0.63:1.31 (at most
#: 0.38 ticks off: the hexapod's cam keeps a landing foot off its switch a little longer than
#: the quadruped's), phases within 0.005.
RIPPLE_TOLERANCE = {"command": (0.01, 0.005), "contact": (0.45, 0.03)}


def check_walk(
    out: str,
    name: str,
    gait: str,
    tolerances: dict[str, tuple[float, float]],
    label: str,
) -> list[str]:
    """Analyze candump's capture of a two-process walk (scenario ``name``, catalog gait
    ``gait``, called ``label`` in messages); return the report lines."""
    folder = Path(out) / name
    dump = only_file(folder, "candump-*.log", "candump -l file")
    want = run_json(
        locomata("theory", "catalog", gait, "--json"), "locomata theory catalog"
    )
    ticks = [int(t) for t in want["durations"]]
    tau_ticks = int(want["tau"])
    ctrl = json.loads((folder / "controller.json").read_text())
    plant = json.loads((folder / "plant.json").read_text())
    start_faults = check_faults(ctrl)
    if plant.get("fell") is not False:
        raise CheckError(
            f"the simulated machine fell (plant.json fell = {plant.get('fell')})"
        )
    legs = plant.get("legs")
    if legs != want["legs"]:
        raise CheckError(f"plant.json: {legs} legs, {gait} has {want['legs']}")
    lines = [
        f"{name}: host_sim --role controller: {ctrl['frames']} frames, no fault while walking"
        + (f" ({start_faults})" if start_faults else "")
        + f"; --role plant ({plant.get('machine')}, {legs} legs): walked "
        + f"{plant['distance_m']:.3f} m, did not fall",
    ]
    for source, (tolerance, phase_tolerance) in tolerances.items():
        got = analyze(dump, source)
        where = f"{dump.name} (--source {source})"
        if got.get("matrix") != want["matrix"]:
            raise CheckError(
                f"{where}: G = {got.get('matrix')}, not {label} {want['matrix']}"
            )
        names = (got.get("nearest") or {}).get("same_matrix_names") or [got.get("name")]
        if gait not in names:
            raise CheckError(
                f"{where}: the catalog names for this G are {names}, not '{gait}'"
            )
        if not isinstance(got.get("cycles"), int) or got["cycles"] < MIN_CYCLES:
            raise CheckError(
                f"{where}: {got.get('cycles')} complete cycles, need {MIN_CYCLES}"
            )
        units = in_ticks(got, tau_ticks)
        for i, (u, t) in enumerate(zip(units, ticks, strict=True)):
            if abs(u - t) > tolerance:
                raise CheckError(
                    f"{where}: row {i + 1} ({want['matrix'][i]}) lasts {u:.2f} ticks "
                    f"(1/{tau_ticks} of the cycle), {label} says {t} (tolerance "
                    f"{tolerance}); all: " + ":".join(f"{x:.2f}" for x in units)
                )
        phases = [float(p) for p in got["phi"]]
        exact = [float(Fraction(p)) for p in want["phi"]]
        if (
            max(abs(a - b) for a, b in zip(phases, exact, strict=True))
            > phase_tolerance
        ):
            raise CheckError(
                f"{where}: phases {phases}, {label} says {exact} (+-{phase_tolerance})"
            )
        lines.append(
            f"{name} --source {source}: G = {','.join(got['matrix'])} ({', '.join(names)}), "
            + f"{got['cycles']} complete cycle(s), tau = {float(got['tau_s']):.3f} s, rows "
            + ":".join(f"{x:.2f}" for x in units)
            + f" ticks of tau/{tau_ticks} ({label} "
            + ":".join(str(t) for t in ticks)
            + f", +-{tolerance}), phases "
            + ", ".join(f"{p:.3f}" for p in phases)
            + f" ({label} "
            + ", ".join(f"{p:.3f}" for p in exact)
            + f", +-{phase_tolerance})"
        )
    return lines


def check_crawl(out: str) -> list[str]:
    """The two-process crawl on the quadruped: Fig. 1's G, rows 2:1:2:1:2:1:2:1, its phases."""
    return check_walk(out, "crawl", "crawl", TOLERANCE, "Fig. 1's crawl")


def check_hexapod(out: str) -> list[str]:
    """The two-process hexapod ripple: the catalog's hexapod_ripple, 12 rows of one tick."""
    return check_walk(
        out, "hexapod", "hexapod_ripple", RIPPLE_TOLERANCE, "the catalog's ripple"
    )


def kernel_has_can() -> bool:
    """Whether this kernel opens AF_CAN raw sockets."""
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
    except OSError as exc:
        if exc.errno in (errno.EAFNOSUPPORT, errno.EPROTONOSUPPORT):
            return False
        raise CheckError(f"probing AF_CAN failed unexpectedly: {exc}") from exc
    return True


def check_nocan(host_sim: str) -> list[str]:
    """On a CAN-less kernel, host_sim --can must fail with a clear message."""
    if kernel_has_can():
        return [
            "nocan: skipped: this kernel has AF_CAN (the check is for kernels without it)"
        ]
    lines = []
    for role in ("both", "plant", "controller"):
        args = [
            host_sim,
            "--can",
            "vcan0",
            "--role",
            role,
            "--duration",
            "1",
            "--no-progress",
        ]
        proc = subprocess.run(
            args, capture_output=True, text=True, timeout=30, check=False
        )
        err = proc.stderr.strip()
        if proc.returncode != 1:
            raise CheckError(
                f"{' '.join(args)}: exit status {proc.returncode}, expected 1: {err}"
            )
        if "no SocketCAN support" not in err or "vcan0" not in err:
            raise CheckError(f"{' '.join(args)}: unclear message: {err!r}")
        lines.append(f"nocan: --role {role}: exit 1, {err.splitlines()[0]!r}")
    return lines


CHECKS = {
    "pycan": check_pycan,
    "crawl": check_crawl,
    "hexapod": check_hexapod,
    "nocan": check_nocan,
}


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[1] not in CHECKS:
        print(
            f"usage: check_vcan.py {{{'|'.join(CHECKS)}}} OUTDIR|HOST_SIM",
            file=sys.stderr,
        )
        return 2
    try:
        for line in CHECKS[argv[1]](argv[2]):
            print(f"vcan-check: {line}")
    except CheckError as exc:
        print(f"vcan-check: FAIL: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
