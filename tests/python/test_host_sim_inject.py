"""host_sim --inject (docs/simulator.md "Fault injection"): the grammar and its errors, what
each kind does (read back from the bus log and the summary), repeatability, and a
representative part of the fault sweep (bench/fault_sweep.py; the whole sweep is
`make fault-sweep`)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from bench import fault_sweep
from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(
        [str(built()), "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def summary(*args: str) -> dict[str, Any]:
    out: dict[str, Any] = json.loads(run("--json", *args).stdout)
    return out


def frames(log: Path) -> list[tuple[float, int, bytes]]:
    out = []
    for line in log.read_text().splitlines():
        t, _iface, frame = line.split()
        ident, data = frame.split("#")
        out.append((float(t[1:-1]) - 1700000000, int(ident, 16), bytes.fromhex(data)))
    return out


# ---- the grammar ---------------------------------------------------------------------------

BAD = [
    ("stuck:leg=1,signal=h4,value=0@8", "signal 'h4' is not one of h1 h2 h3"),
    ("stuck:leg=5,signal=h1,value=0@8", "leg '5' is not a whole number 1..4"),
    ("stuck:leg=1,signal=h1,value=2@8", "value '2' is not 0 or 1"),
    ("stuck:leg=1,signal=h1@8", "stuck needs 'value='"),
    ("stuck:leg=1,leg=2,signal=h1,value=1@8", "parameter 'leg' given twice"),
    ("stuck:leg=1,signal=h1,value=1", "no '@TIME'"),
    ("stuck:leg=1,signal=h1,value=1@soon", "time 'soon' is not a number"),
    ("stuck:leg=1,signal=h1,value=1@-1", "time '-1' is not a number"),
    ("stuck:leg=1,signal=h1,value=1@4000", "time 4000 is outside 0..3600"),
    ("stuck:leg=1,signal=h1,value=1@9..8", "the end must come after the start"),
    ("melt:leg=1@8", "kind 'melt' is not one of stuck silent busoff"),
    ("silent@8", "expected KIND:PARAMS@TIME"),
    ("silent:node=leg9@8", "node 'leg9' is not controller or leg1..leg4"),
    ("silent:node=leg1,ms=3@8", "silent takes no parameter 'ms'"),
    ("drop:rate=1.5@8", "rate 1.5 is outside 0..1"),
    ("drop:rate=nan@8", "rate 'nan' is not a number"),
    ("garbage:rate= 0.1@8", "rate ' 0.1' is not a number"),
    ("delay:node=leg1,ms=0@8", "ms 0 is outside 1..1000"),
    ("delay:node=leg1@8", "delay needs 'ms='"),
    ("slow:leg=1,joint=ankle,scale=0.5@8", "joint 'ankle' is not hip or knee"),
    ("slow:leg=1,joint=hip,scale=2@8", "scale 2 is outside 0.01..1"),
    ("jam:leg=1,joint=hip,scale=2@8", "jam takes no parameter 'scale'"),
    ("jam:leg=1,joint@8", "parameter 'joint' is not KEY=VALUE"),
]


@pytest.mark.parametrize(("spec", "message"), BAD)
def test_a_bad_spec_is_a_usage_error_naming_the_bad_part(
    spec: str, message: str
) -> None:
    proc = run("--json", "--inject", spec, check=False)
    assert proc.returncode == 2
    err = json.loads(proc.stdout)["error"]
    assert err.startswith(f"--inject '{spec}': ")
    assert message in err


def test_the_help_gives_the_grammar_of_every_kind() -> None:
    text = run("--help").stdout
    for piece in (
        "--inject SPEC",
        "stuck:leg=N,signal=S,value=0|1",
        "silent:node=legN|controller",
        "busoff:node=legN|controller",
        "drop:rate=R",
        "garbage:rate=R",
        "delay:node=legN|controller,ms=M",
        "slow:leg=N,joint=hip|knee,scale=S",
        "jam:leg=N,joint=hip|knee",
        "@T1..T2",
    ):
        assert piece in text, piece


def test_a_node_not_hosted_by_the_role_is_refused() -> None:
    proc = run(
        "--role",
        "controller",
        "--can",
        "vcan0",
        "--inject",
        "jam:leg=1,joint=hip@1",
        check=False,
    )
    assert proc.returncode == 2
    assert "not hosted in --role controller" in proc.stderr


def test_bench_and_inject_do_not_go_together() -> None:
    proc = run("--bench", "--inject", "drop:rate=0.1@1", check=False)
    assert proc.returncode == 2
    assert "--bench" in proc.stderr


# ---- what each kind does ---------------------------------------------------------------------


def test_a_healthy_run_lists_no_injections() -> None:
    s = summary("--duration", "1")
    assert s["injections"] == []
    assert s["interrupted"] is None
    assert set(s["injected_frames"].values()) == {0}
    assert isinstance(s["final_stability_margin_m"], float)


def test_an_injection_that_never_begins_leaves_the_log_as_it_was(
    tmp_path: Path,
) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    run("--duration", "3", "--log", str(a))
    specs = [
        "stuck:leg=1,signal=h3,value=0@100",
        "garbage:rate=0.5@100",
        "delay:node=leg2,ms=50@100",
    ]
    run(
        "--duration",
        "3",
        "--log",
        str(b),
        *[x for sp in specs for x in ("--inject", sp)],
    )
    assert a.read_bytes() == b.read_bytes()


def test_a_stuck_input_is_what_the_leg_node_reports_on_the_bus(tmp_path: Path) -> None:
    log = tmp_path / "x.log"
    run(
        "--duration",
        "4",
        "--log",
        str(log),
        "--inject",
        "stuck:leg=2,signal=knee_raised,value=1@2",
    )
    fb = [(t, d) for t, i, d in frames(log) if i == 0x182]  # LEG_FB of leg 2
    before = [d[0] >> 3 & 1 for t, d in fb if t < 1.99]
    after = [d[0] >> 3 & 1 for t, d in fb if t > 2.01]
    assert before and set(before) == {
        0
    }  # standing and walking, its knee never at the raised stop
    assert after and set(after) == {1}
    other = [d[0] >> 3 & 1 for t, i, d in frames(log) if i == 0x181 and 2.01 < t < 2.5]
    assert set(other) == {0}  # leg 1 is untouched


def test_a_time_range_ends_the_fault() -> None:
    # 52 ms of silence is within the controller's 100 ms feedback timeout: nothing to see;
    # 300 ms is not
    short = summary("--duration", "12", "--inject", "silent:node=leg2@8..8.052")
    assert short["injections"][0]["first_fault"] is None
    assert short["faults_total"] == 0
    long = summary("--duration", "12", "--inject", "silent:node=leg2@8..8.3")
    assert long["injections"][0]["first_fault"]["name"] == "feedback_timeout"


def test_the_injections_record_has_the_documented_keys() -> None:
    s = summary("--duration", "10", "--inject", "silent:node=leg3@8")
    (x,) = s["injections"]
    assert set(x) == {
        "spec",
        "t_s",
        "first_fault",
        "detect_s",
        "safe_s",
        "margin_at_stop_m",
        "min_margin_after_m",
        "fell",
        "fell_s",
    }
    assert x["spec"] == "silent:node=leg3@8"
    assert x["t_s"] == 8
    assert x["first_fault"]["name"] == "feedback_timeout"
    assert x["first_fault"]["leg"] == 3
    assert x["detect_s"] == pytest.approx(x["first_fault"]["t_s"] - 8, abs=1e-9)
    # the feedback timeout is 100 ms after the last LEG_FB (sent at most 40 ms before 8 s)
    assert 0.06 <= x["detect_s"] <= 0.104
    assert x["safe_s"] is not None and x["detect_s"] <= x["safe_s"] < 0.25
    assert x["fell"] is False and x["fell_s"] is None


def test_the_text_summary_shows_the_same() -> None:
    s = summary("--duration", "10", "--inject", "silent:node=leg3@8")
    text = run("--duration", "10", "--inject", "silent:node=leg3@8").stdout
    x = s["injections"][0]
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("injection 1"))
    assert "silent:node=leg3@8 (from 8.000 s)" in line
    assert (
        f"first fault feedback_timeout (node 0, leg 3) after {x['detect_s']:.3f} s"
        in line
    )
    assert (
        f"safe state after {x['safe_s']:.3f} s, margin {x['margin_at_stop_m']:+.4f} m"
        in line
    )
    assert "did not fall" in line


def test_busoff_refuses_the_nodes_sends_and_silent_loses_them(tmp_path: Path) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    sa = summary("--duration", "9", "--log", str(a), "--inject", "busoff:node=leg1@8")
    run("--duration", "9", "--log", str(b), "--inject", "silent:node=leg1@8")
    for log in (a, b):
        assert not [
            t for t, i, _ in frames(log) if t > 8.01 and i in (0x181, 0x701, 0x81)
        ]
    # bus-off also stops the node hearing: it holds (its own LEG_FB is not seen, but the
    # controller's feedback timeout is)
    assert sa["injections"][0]["first_fault"]["name"] == "feedback_timeout"


def test_a_delayed_node_s_frames_arrive_late(tmp_path: Path) -> None:
    log = tmp_path / "x.log"
    run("--duration", "6", "--log", str(log), "--inject", "delay:node=leg4,ms=30@3")
    fb = [t for t, i, _ in frames(log) if i == 0x184]
    # no LEG_FB of leg 4 in the first 30 ms after the delay began, then they come again
    assert not [t for t in fb if 3.0 <= t < 3.029]
    assert [t for t in fb if 3.03 <= t < 3.2]


def test_garbage_and_drop_are_repeatable_and_follow_the_seed(tmp_path: Path) -> None:
    logs = []
    for i, seed in enumerate(("1", "1", "2")):
        log = tmp_path / f"{i}.log"
        run(
            "--duration",
            "4",
            "--seed",
            seed,
            "--log",
            str(log),
            "--inject",
            "garbage:rate=0.3@1",
            "--inject",
            "drop:rate=0.2@2",
        )
        logs.append(log.read_bytes())
    assert logs[0] == logs[1]
    assert logs[0] != logs[2]


def test_garbage_puts_random_frames_on_the_bus(tmp_path: Path) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    run("--duration", "3", "--log", str(a))
    run("--duration", "3", "--log", str(b), "--inject", "garbage:rate=0.25@1")
    ids_a = {i for _, i, _ in frames(a)}
    extra = [i for _, i, _ in frames(b) if i not in ids_a]
    n_a, n_b = len(frames(a)), len(frames(b))
    # frames after 1 s: about a quarter more (some of the random ids happen to be real ones)
    assert n_b > n_a
    assert len(extra) > 0.1 * (n_b - n_a)


def test_the_rates_are_what_was_asked() -> None:
    s = summary(
        "--duration",
        "20",
        "--inject",
        "drop:rate=0.1@0",
        "--inject",
        "garbage:rate=0.05@0",
    )
    n = (
        s["frames"] - s["injected_frames"]["garbage"]
    )  # frames the nodes put on the bus...
    sent = n + s["injected_frames"]["dropped"]  # ...before the drops
    assert s["injected_frames"]["dropped"] / sent == pytest.approx(0.1, abs=0.01)
    assert s["injected_frames"]["garbage"] / n == pytest.approx(0.05, abs=0.01)


def test_drop_loses_frames(tmp_path: Path) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    run("--duration", "3", "--log", str(a))
    run("--duration", "3", "--log", str(b), "--inject", "drop:rate=1@2")
    assert [t for t, _, _ in frames(a) if t > 2.01]
    assert not [t for t, _, _ in frames(b) if t > 2.01]


def test_a_jammed_knee_stops_and_the_firmware_notices(tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    s = summary(
        "--duration", "20", "--trace", str(trace), "--inject", "jam:leg=1,joint=knee@1"
    )
    rows = [ln.split(",") for ln in trace.read_text().splitlines()]
    col = rows[0].index("knee1_rad")
    knee = [float(r[col]) for r in rows[1:] if float(r[0]) > 1.01]
    # held where the jam caught it (within the hold loop's give under load), never raised
    # (the raise is 0.8 rad)
    assert max(knee) - min(knee) < 0.05
    assert s["injections"][0]["first_fault"] is not None


def test_a_slow_hip_turns_slower(tmp_path: Path) -> None:
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    run("--duration", "3", "--trace", str(a))
    s = summary(
        "--duration",
        "3",
        "--trace",
        str(b),
        "--inject",
        "slow:leg=3,joint=hip,scale=0.5@0",
    )
    # the slowed hip falls behind the other pushing hips: the supervisor's drift check names
    # it (docs/safety.md) and locks every hip, so compare the travel from START (0.5 s)
    # until that fault
    first = s["injections"][0]["first_fault"]
    assert first["name"] == "hip_angle" and first["leg"] == 3
    until = float(first["t_s"])

    def travel(p: Path) -> float:
        rows = [ln.split(",") for ln in p.read_text().splitlines()]
        col = rows[0].index("hip3_rad")
        v = [float(r[col]) for r in rows[1:] if 0.5 <= float(r[0]) <= until]
        return v[-1] - v[0]

    # leg 3 is in support from the start (rearward at the support speed): half the travel
    # (over about 0.3 s, read to 1 mrad: 10 %)
    assert travel(b) == pytest.approx(0.5 * travel(a), rel=0.1)


# ---- a representative part of the sweep (make fault-sweep runs all of it) ----------------------

# Bus faults: detected within the documented timeouts (100 ms feedback/command, 250 ms heartbeat)
# and the machine stands; these hold now (the stuck-input cases wait for the firmware's
# cross-checks, issue 10 item 2, and are in make fault-sweep).
SWEEP = [
    ("sync", "silent:node=leg2@8", "feedback_timeout", 0.105),
    ("async", "busoff:node=leg4@8", "feedback_timeout", 0.105),
    ("async_robust", "silent:node=controller@8", "command_timeout", 0.105),
    ("sync", "delay:node=leg1,ms=150@8", "feedback_timeout", 0.105),
    ("async", "drop:rate=0.3@8", None, 0.5),
]


@pytest.mark.parametrize(("controller", "spec", "fault", "within_s"), SWEEP)
def test_sweep_sample(
    controller: str, spec: str, fault: str | None, within_s: float
) -> None:
    r = fault_sweep.run_one(
        built(), fault_sweep.Run(controller, "crawl", spec, spec.split(":")[0]), 20
    )
    rec = fault_sweep.row(r)
    assert rec["error"] is None
    assert rec["fell"] is False
    assert rec["first_fault"] is not None
    if fault is not None:
        assert rec["first_fault"]["name"] == fault
    assert rec["detect_s"] <= within_s


# Sensor and actuator faults (issue 10 items 2 and 3): each is found by the firmware's
# cross-checks (docs/safety.md) and the machine stands in its safe state with its stability
# margin positive all the way from the injection (read from the run's --trace: "until safe"),
# and does not fall.  A sample of `make fault-sweep`'s crawl and hexapod-ripple runs: every
# controller, every check, the cases whose margin went negative before the drift check
# (jammed and slowed hips), and the combinational controller walking the hexapod ripple.
XCHECK = [
    # (machine, controller, spec, first fault, detected within s)
    ("quadruped", "async", "jam:leg=2,joint=hip@8", "hip_angle", 0.3),  # was -312 mm
    ("quadruped", "async_robust", "jam:leg=3,joint=hip@8", "hip_angle", 0.3),  # -219
    (
        "quadruped",
        "async",
        "slow:leg=1,joint=hip,scale=0.3@8",
        "hip_angle",
        0.45,
    ),  # -295
    ("quadruped", "sync", "slow:leg=3,joint=hip,scale=0.3@8", "hip_angle", 0.45),  # -96
    ("quadruped", "async", "stuck:leg=1,signal=h3,value=0@8", "hip_angle", 5.0),
    ("quadruped", "sync", "stuck:leg=2,signal=contact,value=1@8", "contact", 1.5),
    (
        "quadruped",
        "async_robust",
        "stuck:leg=2,signal=contact,value=0@8",
        "contact",
        0.6,
    ),
    (
        "quadruped",
        "sync",
        "stuck:leg=4,signal=knee_lowered,value=1@8",
        "knee_implausible",
        0.1,
    ),
    ("hexapod", "combinational", "stuck:leg=3,signal=h2,value=0@8", "hip_angle", 1.0),
    (
        "hexapod",
        "combinational",
        "stuck:leg=5,signal=contact,value=1@8",
        "contact",
        3.0,
    ),
    (
        "hexapod",
        "combinational",
        "stuck:leg=2,signal=knee_lowered,value=1@8",
        "knee_implausible",
        3.0,
    ),
    ("hexapod", "combinational", "jam:leg=4,joint=hip@8", "hip_angle", 0.5),
    # 3.86 s: the slowed leg's knee is held by its brake, so the leg is rigid and the other
    # legs turn its hip with them for longer (0.26 s while that knee yielded at 2.5 N*m)
    ("hexapod", "combinational", "slow:leg=6,joint=hip,scale=0.3@8", "hip_angle", 4.5),
    ("hexapod", "async", "stuck:leg=1,signal=h3,value=0@8", "hip_angle", 4.5),  # 4.02 s
]


@pytest.mark.parametrize(("machine", "controller", "spec", "fault", "within_s"), XCHECK)
def test_sweep_sample_cross_checks(
    machine: str, controller: str, spec: str, fault: str, within_s: float
) -> None:
    gait = "crawl" if machine == "quadruped" else "hexapod_ripple"
    r = fault_sweep.run_one(
        built(),
        fault_sweep.Run(controller, gait, spec, spec.split(":")[0], machine=machine),
        16,
    )
    rec = fault_sweep.row(r)
    assert rec["error"] is None
    assert rec["fell"] is False
    assert rec["outcome"] == "safe"
    assert rec["first_fault"] is not None and rec["first_fault"]["name"] == fault
    assert rec["detect_s"] <= within_s
    assert rec["min_margin_to_safe_m"] is not None and rec["min_margin_to_safe_m"] > 0.0


def test_trace_margins_split_at_the_fault_and_the_safe_state(tmp_path: Path) -> None:
    tr = tmp_path / "t.csv"
    tr.write_text(
        "t_s,margin_m\n7.9,-0.5\n8.0,0.03\n8.1,0.02\n8.2,0.04\n8.3,-0.001\n8.4,0.05\n"
    )
    m = fault_sweep.trace_margins(tr, 8.0, 8.2, 8.3)
    assert m == {
        "min_margin_to_fault_m": 0.02,  # 8.0 and 8.1: before the fault at 8.2
        "min_margin_to_safe_m": 0.02,  # up to 8.3 (excluded): safe from there
        "min_margin_after_safe_m": -0.001,
    }
    never_safe = fault_sweep.trace_margins(tr, 8.0, None, None)
    assert never_safe["min_margin_to_safe_m"] == -0.001
    assert never_safe["min_margin_after_safe_m"] is None


def test_the_sweep_specs_follow_the_machine_s_legs() -> None:
    six = fault_sweep.stuck_specs(8.0, 6)
    assert (
        len(six) == 6 * 6 * 2
        and six[-1][1] == "stuck:leg=6,signal=knee_lowered,value=1@8"
    )
    other = [sp for _, sp in fault_sweep.other_specs(8.0, 6)]
    assert "silent:node=leg6@8" in other and "jam:leg=6,joint=knee@8" in other
    assert "slow:leg=6,joint=hip,scale=0.3@8" in other
    assert not any("leg=7" in sp or "leg7" in sp for sp in other)
    assert fault_sweep.gait_args("hexapod_ripple") == ["--gait", "hexapod_ripple"]
    assert fault_sweep.gait_args("g/ripple.json") == ["--gait-file", "g/ripple.json"]


def test_sweep_tool_writes_the_table(tmp_path: Path) -> None:
    md, js = tmp_path / "s.md", tmp_path / "s.json"
    rc = fault_sweep.main(
        [
            "--host-sim",
            str(built()),
            "--controllers",
            "sync,combinational",
            "--kinds",
            "other",
            "--match",
            "silent",
            "--duration",
            "20",
            "--jobs",
            "2",
            "--markdown",
            str(md),
            "--json",
            str(js),
        ]
    )
    assert rc == 0
    data = json.loads(js.read_text())
    assert {b["controller"] for b in data["baselines"]} == {"sync", "combinational"}
    comb = next(b for b in data["baselines"] if b["controller"] == "combinational")
    assert "not swept" in comb["note"]
    assert {r["controller"] for r in data["runs"]} == {"sync"}
    assert [r["spec"] for r in data["runs"]] == [
        sp for _, sp in fault_sweep.other_specs(8.0) if "silent" in sp
    ]
    text = md.read_text()
    assert "| sync | `silent:node=leg1@8` |" in text
