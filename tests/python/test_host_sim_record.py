"""host_sim --record FILE [--record-rate HZ]: the "locomata-record" v1 JSON Lines file
(docs/simulator.md "Recording the motion (--record)") checked against what else the run
wrote: the machine description, the summary, the candump log, the --trace CSV; and the
--trace CSV's per-leg contact and foot columns.

Every run is short (3-5 s of walking; all of them together take about 1 s of CPU).
"""

from __future__ import annotations

import csv
import json
import math
import resource
import signal
import subprocess
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import ROOT, built, signalled_run
from tests.python.host_sim_binary import cli as host_sim

CTRL_STATUS_ID = 0x180
STATES = {0: "IDLE", 1: "RUNNING", 2: "SAFE"}


@dataclass
class Run:
    header: dict[str, Any]
    samples: list[dict[str, Any]]
    end: dict[str, Any]
    summary: dict[str, Any]
    log: Path
    trace: Path | None
    record: Path


def recorded(tmp: Path, name: str, *args: str, trace: bool = False) -> Run:
    """A run with --record, --log (and --trace) next to each other in tmp."""
    rec, log, tr = tmp / f"{name}.jsonl", tmp / f"{name}.log", tmp / f"{name}.csv"
    extra = ["--trace", str(tr)] if trace else []
    done = host_sim(*args, "--record", str(rec), "--log", str(log), *extra, "--json")
    assert done.returncode == 0, done.stderr
    lines = [json.loads(x) for x in rec.read_text(encoding="utf-8").splitlines()]
    return Run(
        lines[0],
        lines[1:-1],
        lines[-1],
        json.loads(done.stdout),
        log,
        tr if trace else None,
        rec,
    )


@pytest.fixture(scope="module")
def tmp(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("record")


@pytest.fixture(scope="module")
def quad(tmp: Path) -> Run:
    """The quadruped, crawl, sync, at the default rate (50 Hz), with --trace."""
    return recorded(tmp, "quad", "--duration", "3", trace=True)


@pytest.fixture(scope="module")
def hexa(tmp: Path) -> Run:
    """The hexapod, ripple, async, at 25 Hz."""
    return recorded(
        tmp,
        "hexa",
        "--machine",
        "hexapod",
        "--controller",
        "async",
        "--duration",
        "3",
        "--record-rate",
        "25",
    )


@pytest.fixture(params=["quad", "hexa"])
def run(request: pytest.FixtureRequest) -> Run:
    r: Run = request.getfixturevalue(request.param)
    return r


@cache
def machine_file(name: str) -> dict[str, Any]:
    d: dict[str, Any] = json.loads((ROOT / "machines" / f"{name}.json").read_text())
    return d


def is_num(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def nums(x: Any, n: int) -> bool:
    return isinstance(x, list) and len(x) == n and all(is_num(v) for v in x)


# ---- the header ---------------------------------------------------------------------------


def test_the_header_describes_the_machine_as_its_description_file_does(
    run: Run,
) -> None:
    h, s = run.header, run.summary
    assert set(h) == {
        "format",
        "version",
        "rate_hz",
        "time_base",
        "t0_s",
        "machine",
        "bodies",
        "gait",
        "controller",
        "cycle_s",
        "schedule",
    }
    assert (h["format"], h["version"], h["time_base"]) == (
        "locomata-record",
        1,
        "can_log",
    )
    assert h["rate_hz"] == (50 if s["legs"] == 4 else 25)
    assert h["t0_s"] == s["log_epoch_s"] == 1700000000
    assert (h["gait"], h["controller"], h["cycle_s"]) == (
        s["gait"],
        s["controller"],
        s["tau_s"],
    )
    assert h["schedule"] is None
    m = h["machine"]
    assert set(m) == {
        "name",
        "source",
        "legs",
        "leg_names",
        "hips",
        "thigh_len_m",
        "shank_len_m",
        "torso",
        "foot_radius_m",
        "stride_m",
    }
    f = machine_file(s["machine"])
    k = len(f["legs"])
    assert (
        (m["name"], m["source"], m["legs"])
        == (f["name"], "built-in", k)
        == (s["machine"], "built-in", s["legs"])
    )
    assert m["leg_names"] == [leg["name"] for leg in f["legs"]]
    # hips in the torso's frame, from its centre (com_ahead_of_hips_m ahead of the hips' middle)
    ahead = f["torso"]["com_ahead_of_hips_m"]
    assert m["hips"] == [
        [leg["hip_x_m"] - ahead, leg["hip_y_m"], 0] for leg in f["legs"]
    ]
    assert (m["thigh_len_m"], m["shank_len_m"], m["foot_radius_m"]) == (
        f["thigh"]["length_m"],
        f["shank"]["length_m"],
        f["foot"]["radius_m"],
    )
    t = f["torso"]
    assert m["torso"] == {"size_m": [t["length_m"], t["width_m"], t["height_m"]]}
    assert m["stride_m"] == s["stride_m"]
    names = (
        ["torso"]
        + [f"thigh{i}" for i in range(1, k + 1)]
        + [f"shank{i}" for i in range(1, k + 1)]
    )
    assert [b["name"] for b in h["bodies"]] == names
    assert h["bodies"][0] == {
        "name": "torso",
        "shape": "box",
        "size_m": m["torso"]["size_m"],
    }
    for b in h["bodies"][1:]:
        part = f["thigh"] if b["name"].startswith("thigh") else f["shank"]
        assert b == {
            "name": b["name"],
            "shape": "capsule",
            "size_m": [part["radius_m"], part["length_m"]],
        }


# ---- the samples --------------------------------------------------------------------------

SAMPLE_KEYS = {
    "t_s",
    "bodies",
    "hip_rad",
    "knee_rad",
    "contact",
    "force_n",
    "feet",
    "com",
    "support",
    "margin_m",
    "ctrl",
    "events",
}


def test_every_sample_has_every_key_with_its_type(run: Run) -> None:
    k = run.header["machine"]["legs"]
    nb = len(run.header["bodies"])
    for x in run.samples:
        assert set(x) == SAMPLE_KEYS, x["t_s"]
        assert is_num(x["t_s"])
        assert len(x["bodies"]) == nb and all(nums(p, 7) for p in x["bodies"])
        for p in x["bodies"]:  # unit quaternions (w, x, y, z)
            assert math.isclose(math.hypot(*p[3:]), 1.0, abs_tol=1e-9)
        assert (
            nums(x["hip_rad"], k) and nums(x["knee_rad"], k) and nums(x["force_n"], k)
        )
        assert len(x["contact"]) == k
        assert all(type(c) is int and c in (0, 1) for c in x["contact"])
        assert len(x["feet"]) == k and all(nums(p, 3) for p in x["feet"])
        assert nums(x["com"], 3)
        assert all(nums(p, 2) for p in x["support"])
        assert x["margin_m"] is None or type(x["margin_m"]) is float
        c = x["ctrl"]
        assert set(c) == {"state", "gait_id", "stage", "legs"}
        assert c["state"] in ("IDLE", "RUNNING", "SAFE")
        assert type(c["gait_id"]) is int and type(c["stage"]) is int
        assert len(c["legs"]) == k and set(c["legs"]) <= {"0", "1"}
        assert isinstance(x["events"], list)
    assert any(x["ctrl"]["state"] == "RUNNING" for x in run.samples)


def test_samples_are_every_1_over_rate_from_0_to_the_end(run: Run) -> None:
    """N = floor(sim_total_s x rate) + 1 samples (settle + walking: the whole simulated
    time), sample k at exactly k / rate; the end line counts them."""
    rate, total = run.header["rate_hz"], run.summary["sim_total_s"]
    n = math.floor(total * rate + 1e-9) + 1
    assert total == 3.5 and n == {50: 176, 25: 88}[rate]
    assert [x["t_s"] for x in run.samples] == [k / rate for k in range(n)]
    assert run.end == {
        "end": True,
        "samples": n,
        "duration_s": total,
        "fell": run.summary["fell"],
    }


def test_the_record_rate_sets_the_samples_per_second(tmp: Path) -> None:
    r = recorded(tmp, "r10", "--duration", "1.26", "--record-rate", "10")
    # 1.76 s simulated: samples at 0, 0.1, ..., 1.7 (1.76 is between samples)
    assert r.summary["sim_total_s"] == 1.76
    assert [x["t_s"] for x in r.samples] == [k / 10 for k in range(18)]
    assert r.end["samples"] == 18 and r.end["duration_s"] == 1.76


def ctrl_statuses(log: Path) -> list[tuple[int, dict[str, Any]]]:
    """Every CTRL_STATUS frame of a candump log: (timestamp in us, what it says)."""
    out = []
    for line in log.read_text().splitlines():
        stamp, _iface, frame = line.split()
        ident, data = frame.split("#")
        if int(ident, 16) != CTRL_STATUS_ID:
            continue
        sec, usec = stamp.strip("()").split(".")
        b = bytes.fromhex(data)
        out.append(
            (
                int(sec) * 1000000 + int(usec),
                {
                    "state": STATES[b[0]],
                    "gait_id": b[2],
                    "stage": b[3],
                    "legs": "".join("1" if b[4] >> i & 1 else "0" for i in range(8)),
                },
            )
        )
    return out


def test_the_time_base_is_the_can_logs_each_samples_ctrl_is_the_latest_ctrl_status(
    run: Run,
) -> None:
    """t_s + t0_s is the candump timestamp: at every sample, ctrl is what the last
    CTRL_STATUS logged at or before that timestamp said (IDLE/0/0/zeros before the first)."""
    k = run.header["machine"]["legs"]
    t0_us = run.header["t0_s"] * 1000000
    frames = ctrl_statuses(run.log)
    assert frames
    i = 0
    last: dict[str, Any] = {"state": "IDLE", "gait_id": 0, "stage": 0, "legs": "0" * 8}
    for x in run.samples:
        t_us = t0_us + round(x["t_s"] * 1e6)
        while i < len(frames) and frames[i][0] <= t_us:
            last = frames[i][1]
            i += 1
        assert x["ctrl"] == {**last, "legs": last["legs"][:k]}, x["t_s"]
    # and the start of the walk: the first RUNNING sample is the first on or after the frame
    running_us = next(t for t, f in frames if f["state"] == "RUNNING")
    first = next(x for x in run.samples if x["ctrl"]["state"] == "RUNNING")
    t_us = t0_us + round(first["t_s"] * 1e6)
    assert running_us <= t_us < running_us + 1e6 / run.header["rate_hz"]


def test_contacts_and_feet_agree_with_the_trace(quad: Run) -> None:
    """--trace has a row per physics step (10 ms) while walking; the 50 Hz samples after the
    start fall on those steps and are the same state."""
    assert quad.trace is not None
    rows = {r["t_s"]: r for r in csv.DictReader(quad.trace.open())}
    start = quad.summary["start_s"]
    walking = [x for x in quad.samples if x["t_s"] > start + 1e-9]
    assert len(walking) == 150
    changes = 0
    for x in walking:
        r = rows[f"{x['t_s']:.3f}"]
        assert [int(r[f"contact_{i}"]) for i in range(1, 5)] == x["contact"], x["t_s"]
        assert r["contacts"] == "".join(map(str, x["contact"]))
        for i, foot in enumerate(x["feet"], 1):
            for axis, v in zip("xyz", foot):
                assert abs(float(r[f"foot_{i}_{axis}"]) - v) <= 0.5e-5 + 1e-12
        assert abs(float(r["com_x"]) - x["com"][0]) <= 0.5e-4 + 1e-12
        changes += x["contact"] != walking[0]["contact"]
    assert changes > 0  # legs were lifted: the comparison saw both states


def cross(o: list[float], a: list[float], b: list[float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def seg_dist(p: list[float], a: list[float], b: list[float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = max(
        0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy))
    )
    return math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])


def test_the_support_polygon_holds_the_feet_down_and_the_margin_is_the_com_to_its_edges(
    run: Run,
) -> None:
    for x in run.samples:
        down = [f[:2] for f, c in zip(x["feet"], x["contact"]) if c]
        poly = x["support"]
        # its corners are feet down, every foot down is inside or on it
        assert all(v in down for v in poly)
        assert (len(poly) == 0) == (len(down) == 0)
        if len(poly) >= 3:
            edges = list(zip(poly, poly[1:] + poly[:1]))
            area = sum(a[0] * b[1] - b[0] * a[1] for a, b in edges) / 2
            assert area > 0  # counter-clockwise
            for f in down:
                assert all(cross(a, b, f) >= -1e-12 for a, b in edges)
            c = x["com"][:2]
            inside = all(cross(a, b, c) >= 0 for a, b in edges)
            d = min(seg_dist(c, a, b) for a, b in edges)
            assert x["margin_m"] is not None
            assert math.isclose(x["margin_m"], d if inside else -d, abs_tol=1e-12)
        if len(down) < 3:
            assert x["margin_m"] is None


def walking_margins(r: Run) -> list[float]:
    start = r.summary["start_s"]
    return [
        x["margin_m"]
        for x in r.samples
        if x["t_s"] > start + 1e-9 and x["margin_m"] is not None
    ]


def test_the_margin_over_the_samples_bounds_the_summarys_minimum(
    run: Run, tmp: Path
) -> None:
    """The summary's min_stability_margin_m is the minimum over every physics step while
    walking; the samples after START are some of those states, so their minimum is no
    smaller (up to the printing of the numbers: 15-17 significant digits)."""
    m = walking_margins(run)
    assert len(m) > 0
    assert min(m) >= run.summary["min_stability_margin_m"] - 1e-12


def test_sampled_at_every_physics_step_the_margins_minimum_is_the_summarys(
    tmp: Path,
) -> None:
    """At 100 Hz on the quadruped's 10 ms step every walking step is a sample: the same
    minimum, at the same time."""
    r = recorded(tmp, "q100", "--duration", "3", "--record-rate", "100")
    s = r.summary
    start = s["start_s"]
    walking = [x for x in r.samples if x["t_s"] > start + 1e-9]
    assert len(walking) == 300
    low = min(
        walking, key=lambda x: x["margin_m"] if x["margin_m"] is not None else -1.0
    )
    assert low["margin_m"] is not None
    assert math.isclose(low["margin_m"], s["min_stability_margin_m"], abs_tol=1e-12)
    assert math.isclose(low["t_s"], s["min_stability_margin_t_s"], abs_tol=1e-9)


def quat_mul(a: list[float], b: list[float]) -> list[float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]


def rotate(q: list[float], v: list[float]) -> list[float]:
    _w, *u = quat_mul(quat_mul(q, [0.0, *v]), [q[0], -q[1], -q[2], -q[3]])
    return u


def test_the_body_poses_assemble_the_legs_at_the_hips_with_the_joint_angles(
    run: Run,
) -> None:
    """The poses are the shapes' centres: each thigh's upper end is its hip (the torso's pose
    applied to the header's hips), its lower end the shank's upper end (the knee), the foot
    lies on the shank's axis below its lower end; each link's rotation relative to its parent
    is a turn about y by the hip and knee angles.  ODE holds its joints to within microns at
    rest (the median) and a few mm while a knee swings fast (the worst)."""
    m = run.header["machine"]
    k, lt, ls = m["legs"], m["thigh_len_m"], m["shank_len_m"]
    gaps: list[float] = []
    turns: list[float] = []
    for x in run.samples:
        torso = x["bodies"][0]
        for i in range(k):
            th, sh = x["bodies"][1 + i], x["bodies"][1 + k + i]
            hip = [a + b for a, b in zip(torso[:3], rotate(torso[3:], m["hips"][i]))]
            top = [a + b for a, b in zip(th[:3], rotate(th[3:], [0, 0, lt / 2]))]
            knee = [a + b for a, b in zip(th[:3], rotate(th[3:], [0, 0, -lt / 2]))]
            sh_top = [a + b for a, b in zip(sh[:3], rotate(sh[3:], [0, 0, ls / 2]))]
            gaps += [math.dist(hip, top), math.dist(knee, sh_top)]
            axis = rotate(sh[3:], [0, 0, -1])
            rel = [a - b for a, b in zip(x["feet"][i], sh[:3])]
            along = sum(a * b for a, b in zip(rel, axis))
            assert along >= ls / 2 - 1e-9
            assert math.dist(rel, [along * a for a in axis]) < 1e-9
            for parent, child, angle in (
                (torso, th, x["hip_rad"][i]),
                (th, sh, x["knee_rad"][i]),
            ):
                inv = [parent[3], -parent[4], -parent[5], -parent[6]]
                r = quat_mul(inv, child[3:])
                turns += [
                    abs(r[1]),
                    abs(r[3]),
                    abs(
                        math.remainder(2 * math.atan2(r[2], r[0]) - angle, 2 * math.pi)
                    ),
                ]
    gaps.sort()
    turns.sort()
    assert gaps[len(gaps) // 2] < 1e-5 and gaps[-1] < 5e-3
    assert turns[len(turns) // 2] < 1e-4 and turns[-1] < 0.05


# ---- events -------------------------------------------------------------------------------


def first_sample_at_or_after(r: Run, t_s: float) -> dict[str, Any]:
    return next(x for x in r.samples if x["t_s"] >= t_s - 1e-9)


def test_a_fault_frame_is_an_event_of_the_next_sample(tmp: Path) -> None:
    r = recorded(tmp, "fault", "--duration", "3", "--inject", "silent:node=leg2@2")
    faults = r.summary["faults"]
    assert [f["name"] for f in faults] == ["feedback_timeout", "heartbeat_timeout"]
    events = [(x["t_s"], e) for x in r.samples for e in x["events"]]
    assert [e for _, e in events] == [
        {
            "kind": "fault",
            "node": f["node"],
            "code": f["name"],
            "leg": f["leg"],
            "detail": f["detail"],
        }
        for f in faults
    ]
    for (t, _), f in zip(events, faults):
        assert t == first_sample_at_or_after(r, f["t_s"])["t_s"]
        assert f["t_s"] > t - 1 / 50
    assert first_sample_at_or_after(r, faults[0]["t_s"])["ctrl"]["state"] == "SAFE"


def test_a_schedules_gait_change_is_switched_then_entered(tmp: Path) -> None:
    r = recorded(
        tmp,
        "sched",
        "--duration",
        "5",
        "--schedule",
        "0:crawl:6,1:rs_walk_lateral_43:4",
    )
    assert r.header["schedule"] == [
        {"t_s": 0, "gait": "crawl", "tau_s": 6},
        {"t_s": 1, "gait": "rs_walk_lateral_43", "tau_s": 4},
    ]
    (tr,) = r.summary["transitions"]
    assert tr["started_s"] is not None and tr["completed_s"] is not None
    events = [(x["t_s"], e) for x in r.samples for e in x["events"]]
    base = {"kind": "transition", "from": "crawl", "to": "rs_walk_lateral_43"}
    switched = first_sample_at_or_after(r, tr["started_s"])["t_s"]
    entered = first_sample_at_or_after(r, tr["completed_s"])["t_s"]
    assert events == [
        (switched, {**base, "phase": "switched"}),
        (entered, {**base, "phase": "entered"}),
    ]
    # what CTRL_STATUS said meanwhile: the old gait before the switch, the transition plan's
    # steps (stage 0x80 | step) until the entry, the new gait's rows after it
    for x in r.samples:
        c = x["ctrl"]
        if x["t_s"] < switched:
            assert c["gait_id"] == r.summary["gait_id"]
        elif x["t_s"] < entered:
            assert c["gait_id"] != r.summary["gait_id"] and c["stage"] & 0x80
        else:
            assert c["gait_id"] != r.summary["gait_id"] and not c["stage"] & 0x80


def test_a_speed_change_is_switched_and_entered(tmp: Path) -> None:
    r = recorded(tmp, "speed", "--duration", "3", "--schedule", "0:crawl:6,1.5:crawl:5")
    (tr,) = r.summary["transitions"]
    phases = [(x["t_s"], e["phase"]) for x in r.samples for e in x["events"]]
    assert phases == [
        (first_sample_at_or_after(r, tr["started_s"])["t_s"], "switched"),
        (first_sample_at_or_after(r, tr["completed_s"])["t_s"], "entered"),
    ]


# ---- the rest of the run is unchanged -----------------------------------------------------


def test_recording_changes_neither_the_log_nor_the_summary(
    quad: Run, tmp: Path
) -> None:
    log = tmp / "plain.log"
    done = host_sim("--duration", "3", "--log", str(log), "--json")
    assert done.returncode == 0, done.stderr
    assert log.read_bytes() == quad.log.read_bytes()
    plain = json.loads(done.stdout)
    timing = {
        "wall_time_s",
        "realtime_factor",
        "cpu_time_s",
        "cpu_realtime_factor",
        "phase_s",
        "phase_cpu_s",
        "time_share",
        "step_us",
        "step_median_us",
        "solver_by_contacts",
        "timing",
    }
    assert {k: v for k, v in plain.items() if k not in timing} == {
        k: v for k, v in quad.summary.items() if k not in timing
    }
    assert not list(tmp.glob("*.tmp.*"))  # every output renamed into place


def test_the_trace_keeps_its_columns_and_adds_contacts_and_feet_at_the_end(
    quad: Run,
) -> None:
    assert quad.trace is not None
    header = quad.trace.read_text().splitlines()[0].split(",")
    old = ["t_s", "com_x", "com_y", "torso_z", "contacts"]
    for i in range(1, 5):
        old += [f"hip{i}_rad", f"knee{i}_rad", f"cmd{i}"]
    old += ["margin_m", "stage", "f1_n", "f2_n", "f3_n", "f4_n", "torso_up_z"]
    new = [f"contact_{i}" for i in range(1, 5)]
    new += [f"foot_{i}_{a}" for i in range(1, 5) for a in "xyz"]
    assert header == old + new
    for row in csv.DictReader(quad.trace.open()):
        assert "".join(row[f"contact_{i}"] for i in range(1, 5)) == row["contacts"]


# ---- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--record-rate", "5"], "--record-rate: 5 is outside 10..1000"),
        (["--record-rate", "1001"], "--record-rate: 1001 is outside 10..1000"),
        (["--record-rate", "fast"], "--record-rate: 'fast' is not a number"),
        (
            ["--record-rate", "12.5"],
            "--record-rate: '12.5' is not a whole number of Hz",
        ),
        (["--record-rate=", ""], "--record-rate: '' is not a number"),
    ],
)
def test_a_bad_record_rate_is_a_usage_error_naming_the_option(
    tmp: Path, args: list[str], message: str
) -> None:
    done = host_sim(
        "--duration", "1", "--record", str(tmp / "bad.jsonl"), *[a for a in args if a]
    )
    assert done.returncode == 2
    assert message in done.stderr
    assert not (tmp / "bad.jsonl").exists()


def test_record_usage_errors(tmp: Path) -> None:
    done = host_sim("--record-rate", "20")
    assert done.returncode == 2 and "--record-rate needs --record FILE" in done.stderr
    done = host_sim(
        "--role", "controller", "--can", "vcan0", "--record", str(tmp / "c.jsonl")
    )
    assert (
        done.returncode == 2 and "--record records the machine's motion" in done.stderr
    )
    done = host_sim("--record", "/nonexistent/dir/x.jsonl", "--json")
    assert done.returncode == 2
    assert json.loads(done.stdout)["error"] == (
        "--record /nonexistent/dir/x.jsonl: cannot create: No such file or directory"
    )
    done = host_sim("--record")
    assert done.returncode == 2 and "--record needs a value" in done.stderr


def test_the_docs_example_is_the_first_two_lines_a_run_writes(tmp: Path) -> None:
    """docs/simulator.md "Recording the motion" shows the first two lines of
    `host_sim --duration 3 --record run.jsonl` (spread over lines): they are these."""
    doc = (ROOT / "docs" / "simulator.md").read_text(encoding="utf-8")
    section = doc.split("## Recording the motion (`--record`)", 1)[1].split("\n## ", 1)[
        0
    ]
    blocks = [b.split("```", 1)[0] for b in section.split("```json\n")[1:]]
    assert len(blocks) == 2
    rec = tmp / "doc.jsonl"
    done = host_sim("--duration", "3", "--record", str(rec))
    assert done.returncode == 0, done.stderr
    lines = rec.read_text(encoding="utf-8").splitlines()
    assert [json.loads(b) for b in blocks] == [json.loads(x) for x in lines[:2]]
    assert f"one line: {len(lines[0])} and {len(lines[1])} bytes" in " ".join(
        section.split()
    )


def test_a_machine_file_is_the_headers_source(tmp: Path) -> None:
    path = str(ROOT / "machines" / "hexapod.json")
    r = recorded(
        tmp, "file", "--machine", path, "--duration", "0.5", "--record-rate", "10"
    )
    assert r.header["machine"]["source"] == path
    assert r.header["machine"]["name"] == "hexapod"
    assert r.end["samples"] == 11  # 0.5 s settle + 0.5 s: 0, 0.1, ..., 1.0


# ---- writes and signals, as for --log and --trace ------------------------------------------


def test_a_full_device_is_a_runtime_error_with_no_summary() -> None:
    done = host_sim("--duration", "3", "--record", "/dev/full")
    assert done.returncode == 1
    assert (
        "host_sim: --record /dev/full: write failed: No space left on device"
        in done.stderr
    )
    assert done.stdout == ""


def test_a_failed_write_leaves_nothing_behind(tmp_path: Path) -> None:
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, 100_000))

    done = subprocess.run(
        [
            str(built()),
            "--no-progress",
            "--duration",
            "20",
            "--record",
            str(tmp_path / "r"),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        preexec_fn=limit,
    )
    assert done.returncode == 1
    assert "--record" in done.stderr and "write failed: File too large" in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_sigint_keeps_the_recording_up_to_the_stop_with_its_end_line(
    tmp_path: Path,
) -> None:
    rec = tmp_path / "run.jsonl"
    rc, out, err = signalled_run(
        rec, 300_000, signal.SIGINT,
        "--no-progress", "--json", "--duration", "3600", "--record", str(rec),
    )  # fmt: skip
    assert rc == 130, err
    s = json.loads(out)
    assert [q.name for q in tmp_path.iterdir()] == ["run.jsonl"]
    lines = [json.loads(x) for x in rec.read_text().splitlines()]
    n = math.floor(s["sim_total_s"] * 50 + 1e-9) + 1
    assert lines[-1] == {
        "end": True,
        "samples": n,
        "duration_s": s["sim_total_s"],
        "fell": s["fell"],
    }
    assert [x["t_s"] for x in lines[1:-1]] == [k / 50 for k in range(n)]


def test_a_refused_gait_change_is_its_fault_and_a_refused_transition(tmp: Path) -> None:
    # the crawl has no transition plan to the diagonal 4-3 walk: FAULT bad_config (no_plan)
    r = recorded(
        tmp,
        "refused",
        "--duration",
        "3",
        "--schedule",
        "0:crawl:6,1:rs_walk_diagonal_43",
    )
    (tr,) = r.summary["transitions"]
    assert tr["refused"] == {"fault": "bad_config", "reason": "no_plan"}
    (f,) = r.summary["faults"]
    at = first_sample_at_or_after(r, tr["started_s"])
    assert [(x["t_s"], e) for x in r.samples for e in x["events"]] == [
        (
            at["t_s"],
            {
                "kind": "fault",
                "node": 0,
                "code": "bad_config",
                "leg": 0,
                "detail": f["detail"],
            },
        ),
        (
            at["t_s"],
            {
                "kind": "transition",
                "from": "crawl",
                "to": "rs_walk_diagonal_43",
                "phase": "refused",
            },
        ),
    ]
    assert {
        x["ctrl"]["gait_id"] for x in r.samples if x["ctrl"]["state"] == "RUNNING"
    } == {r.summary["gait_id"]}  # walking on in the crawl


@pytest.mark.parametrize("suffix", [".html", ".mcap"])
def test_locomata_view_reads_a_real_recording(run: Run, tmp: Path, suffix: str) -> None:
    """End to end: host_sim's recording, of both machines, read by `locomata view` (the
    reader validates every line) into a page and an MCAP file (with the run's CAN log) whose
    sample count and duration are the recording's."""
    out = tmp / f"{run.header['machine']['name']}{suffix}"
    extra = ["--can-log", str(run.log)] if suffix == ".mcap" else []
    done = subprocess.run(
        [
            str(ROOT / ".venv" / "bin" / "locomata"),
            "view",
            str(run.record),
            "-o",
            str(out),
            *extra,
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    assert got["samples"] == len(run.samples) == run.end["samples"]
    assert got["duration_s"] == pytest.approx(run.end["duration_s"])
    assert out.stat().st_size == got["bytes"] > 0
