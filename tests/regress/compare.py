"""The outputs of tests/regress/snapshot.sh before and after a change, compared.

Run as ``python -m tests.regress.compare BEFORE AFTER``.  Logs: byte for byte once every
timestamp is shifted by one whole-second epoch (the same for all lines of all logs: host_sim
logs gained a real epoch, ``--log-epoch``).  JSON: the same values after the key renames of
docs/json.md (``cycle_time_s`` -> ``tau_s``, ``bus_load_pct`` -> ``bus_load``; analyze's measured
``tau``/``durations`` -> ``tau_s``/``durations_s``), ignoring wall-clock fields; an exact number
written as an integer or a "p/q" string is the same number.  Exit statuses: equal.  Traces:
equal, or the differing columns are named.  Exit status 0 when nothing differs, 1 otherwise.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path
from typing import Any

from locomata.sweep import TIMING_KEYS

#: host_sim's timing keys (the sweep's list: the same set a sweep ignores when it compares a row
#: with a direct run) and the --bench replay's wall and CPU times
NOISY = set(TIMING_KEYS) | {
    "bare_wall_s",
    "bare_realtime_factor",
    "loop_over_bare",
    "bare_cpu_s",
    "bare_cpu_realtime_factor",
    "cpu_loop_over_bare",
}
HOST_SIM_RENAMES = {"cycle_time_s": "tau_s", "bus_load_pct": "bus_load"}
ANALYZE_RENAMES = {
    "tau": "tau_s",
    "durations": "durations_s",
    "partial_cycles": "partial_cycles_s",
}
TS = re.compile(rb"^\((\d+)\.(\d{6})\)(.*)$", re.DOTALL)

problems: list[str] = []
notes: list[str] = []


def norm(obj: Any, renames: dict[str, str]) -> Any:
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            if k in NOISY:
                continue
            nk = renames.get(k, k)
            if k == "bus_load_pct" and isinstance(v, (int, float)):
                v = v / 100.0
            if k == "file" and isinstance(v, str):
                v = Path(v).name
            elif isinstance(v, str):
                for d in snapshot_dirs:
                    v = v.replace(d, "SNAPSHOT")
            out[nk] = norm(v, renames)
        return out
    if isinstance(obj, list):
        return [norm(v, renames) for v in obj]
    return obj


def diff(a: Any, b: Any, path: str, out: list[str], missing_ok: bool) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k not in b:
                out.append(f"{path}.{k}: missing after")
            else:
                diff(a[k], b[k], f"{path}.{k}", out, missing_ok)
        for k in b:
            if k not in a:
                notes.append(f"{path}.{k}: new key after")
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} -> {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out, missing_ok)
        return
    if isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        if path.endswith(".t0_s") and abs((b - a) - round(b - a)) < 1e-6:
            t0_shifts.add(round(b - a))
            return
        if not (a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)):
            out.append(f"{path}: {a!r} -> {b!r}")
        return
    if a != b:
        if exact_equal(a, b):
            notes.append(f"{path}: {a!r} -> {b!r} (same exact number)")
            return
        out.append(f"{path}: {a!r} -> {b!r}")


epochs: set[int] = set()  # shifts of the logs' timestamps
t0_shifts: set[int] = (
    set()
)  # shifts of analyze's t0_s (0 for fixtures, the epoch for host_sim logs)
ignored_columns: set[str] = set()
snapshot_dirs: list[str] = []  # the two folders' paths, as messages quote them


def exact_equal(a: Any, b: Any) -> bool:
    """A "p/q" string and an integer of the same value (the theory JSON's exact numbers)."""
    from fractions import Fraction

    if isinstance(a, bool) or isinstance(b, bool):
        return False
    if not all(isinstance(x, (str, int)) for x in (a, b)):
        return False
    try:
        return Fraction(str(a)) == Fraction(str(b))
    except (ValueError, ZeroDivisionError):
        return False


def cmp_log(a: Path, b: Path) -> None:
    la = a.read_bytes().splitlines(keepends=True)
    lb = b.read_bytes().splitlines(keepends=True)
    if len(la) != len(lb):
        problems.append(f"{a.name}: {len(la)} lines -> {len(lb)}")
        return
    for i, (x, y) in enumerate(zip(la, lb)):
        mx, my = TS.match(x), TS.match(y)
        if not mx or not my:
            if x != y:
                problems.append(f"{a.name}:{i + 1}: {x!r} -> {y!r}")
                return
            continue
        if mx.group(2) != my.group(2) or mx.group(3) != my.group(3):
            problems.append(f"{a.name}:{i + 1}: {x!r} -> {y!r}")
            return
        epochs.add(int(my.group(1)) - int(mx.group(1)))


def cmp_json(a: Path, b: Path) -> None:
    name = a.name
    renames = {}
    if name.endswith(".analyze.json"):
        renames = ANALYZE_RENAMES
    elif not name.startswith("theory-"):
        renames = HOST_SIM_RENAMES
    try:
        ja = json.loads(a.read_text() or "null")
        jb = json.loads(b.read_text() or "null")
    except json.JSONDecodeError as exc:
        problems.append(f"{name}: not JSON ({exc})")
        return
    out: list[str] = []
    diff(norm(ja, renames), norm(jb, {}), name, out, False)
    problems.extend(out[:20])
    if len(out) > 20:
        problems.append(f"{name}: ... {len(out) - 20} more differences")


def cmp_trace(a: Path, b: Path) -> None:
    ra = a.read_text().splitlines()
    rb = b.read_text().splitlines()
    ha, hb = ra[0].split(","), rb[0].split(",")
    if ha != hb:
        notes.append(f"{a.name}: header {ha} -> {hb}")
    common = [c for c in ha if c in hb and c not in ignored_columns]
    ia = {c: ha.index(c) for c in common}
    ib = {c: hb.index(c) for c in common}
    if len(ra) != len(rb):
        problems.append(f"{a.name}: {len(ra)} rows -> {len(rb)}")
        return
    bad: dict[str, int] = {}
    for x, y in zip(ra[1:], rb[1:]):
        fx, fy = x.split(","), y.split(",")
        for c in common:
            if fx[ia[c]] != fy[ib[c]]:
                bad[c] = bad.get(c, 0) + 1
    if bad:
        problems.append(f"{a.name}: columns differ: {bad}")


def main() -> int:
    import argparse

    ap = argparse.ArgumentParser(
        prog="python -m tests.regress.compare", description=__doc__
    )
    ap.add_argument("before", type=Path, help="snapshot.sh output of the old tree")
    ap.add_argument("after", type=Path, help="snapshot.sh output of the new tree")
    ap.add_argument(
        "--ignore-trace-columns",
        default="",
        metavar="COLS",
        help="comma-separated trace columns changed on purpose (e.g. cmd1,cmd2,cmd3,cmd4)",
    )
    args = ap.parse_args()
    before, after = args.before, args.after
    snapshot_dirs.extend(str(d.resolve()) for d in (before, after))
    snapshot_dirs.extend(str(d) for d in (before, after))
    ignored_columns.update(c for c in args.ignore_trace_columns.split(",") if c)
    n = 0
    for a in sorted(before.iterdir()):
        b = after / a.name
        if not b.exists():
            problems.append(f"{a.name}: missing after")
            continue
        n += 1
        if a.name.endswith(".log"):
            cmp_log(a, b)
        elif a.name.endswith(".json"):
            cmp_json(a, b)
        elif a.name.endswith(".trace.csv"):
            cmp_trace(a, b)
        elif a.name.endswith(".rc"):
            if a.read_text() != b.read_text():
                problems.append(
                    f"{a.name}: exit {a.read_text().strip()} -> {b.read_text().strip()}"
                )
        elif a.name.endswith(".err") and a.read_text() != b.read_text():
            notes.append(f"{a.name}: stderr differs")
    if len(epochs) > 1:
        problems.append(f"logs shifted by different epochs: {sorted(epochs)}")
    if t0_shifts - epochs - {0}:
        problems.append(
            f"analyze t0_s shifted by {sorted(t0_shifts)}, logs by {sorted(epochs)}"
        )
    for x in notes:
        print("note:", x)
    for x in problems:
        print("DIFF:", x)
    print(
        f"{n} files compared; epoch shift {sorted(epochs)}; {len(problems)} differences"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
