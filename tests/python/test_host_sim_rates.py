"""host_sim's rate profiles (issue 13 item 4; docs/simulator.md "Rate profiles"):
--hip-rate-profile (the common support rate r(t): steps, sine, walk) and
--transfer-speed-scale (per-leg transfer rates).  Each option is checked to do what --help
and the docs say, measured from --trace (hip angles, ACT_CMD) or from the summary."""

from __future__ import annotations

import csv
import json
import math
import statistics
import subprocess
from pathlib import Path
from typing import Any

import pytest

from bench.rate_bounds import transfers
from tests.python.host_sim_binary import built, logged_run, summary


def traced(tmp_path: Path, *args: str) -> tuple[list[dict[str, str]], dict[str, Any]]:
    """A run's --trace rows and its summary."""
    trace = tmp_path / "trace.csv"
    s = summary(*args, "--trace", str(trace))
    return list(csv.DictReader(trace.open())), s


def support_rates(
    rows: list[dict[str, str]], leg: int, t0: float, t1: float
) -> list[float]:
    """The hip's mean speed, rad/s, over each stretch of at least 0.5 s within [t0, t1) in
    which the leg pushes (ACT_CMD hip REARWARD, knee locked) between -0.35 and 0.35 rad (the
    trace's angles are in mrad: a stretch, not a step, resolves the speed)."""
    out: list[float] = []
    start: tuple[float, float] | None = None
    last: tuple[float, float] | None = None
    for r in rows:
        t, th = float(r["t_s"]), float(r[f"hip{leg}_rad"])
        pushing = t0 <= t < t1 and r[f"cmd{leg}"] == "20" and -0.35 < th < 0.35
        if pushing:
            start = start or (t, th)
            last = (t, th)
        if (not pushing or r is rows[-1]) and start is not None and last is not None:
            if last[0] - start[0] >= 0.5:
                out.append((last[1] - start[1]) / (last[0] - start[0]))
            start = last = None
    return out


# ---- without the options, and with neutral values: the same log, byte for byte ----------


def test_neutral_profiles_write_the_log_of_a_run_without_them(tmp_path: Path) -> None:
    base = ["--gait", "crawl", "--controller", "async", "--duration", "8"]
    log0, s0 = logged_run(tmp_path / "none.log", *base)
    assert s0["hip_rate_profile"] is None
    assert (s0["hip_rate_min"], s0["hip_rate_max"], s0["hip_rate_mean"]) == (1, 1, 1)
    assert s0["transfer_speed_scale"] == [1, 1, 1, 1]
    neutral = [
        ["--hip-rate-profile", "steps:0=1", "--transfer-speed-scale", "1"],
        [
            "--hip-rate-profile",
            "sine:mean=1,amp=0,period=5",
            "--transfer-speed-scale",
            "1:1",
        ],
        ["--hip-rate-profile", "walk:lo=1,hi=1,sigma=0.3,dt=0.5"],
    ]
    for k, extra in enumerate(neutral):
        log1, s1 = logged_run(tmp_path / f"n{k}.log", *base, *extra)
        assert log1.read_bytes() == log0.read_bytes(), extra
        assert s1["hip_rate_profile"] == extra[1]
        assert (s1["hip_rate_min"], s1["hip_rate_max"], s1["hip_rate_mean"]) == (
            1,
            1,
            1,
        )
        assert s1["distance_m"] == s0["distance_m"]


# ---- --hip-rate-profile ----------------------------------------------------------------


def test_a_step_multiplies_the_support_speed_by_its_factor(tmp_path: Path) -> None:
    # the crawl's support speed is stroke / (beta tau) = 0.801 / 5.5 s = 0.146 rad/s; from
    # t = 6 s on every pushing hip turns 1.5 times as fast (the transfer is unchanged)
    rows, s = traced(
        tmp_path,
        *("--gait", "crawl", "--controller", "async", "--duration", "12"),
        *("--hip-rate-profile", "steps:0=1,6=1.5"),
    )
    before = [v for leg in range(1, 5) for v in support_rates(rows, leg, 0.6, 6.0)]
    after = [v for leg in range(1, 5) for v in support_rates(rows, leg, 6.05, 13.0)]
    assert len(before) >= 4 and len(after) >= 4
    v0, v1 = statistics.median(before), statistics.median(after)
    assert v0 == pytest.approx(0.801 / 5.5, rel=0.03)
    assert v1 / v0 == pytest.approx(1.5, rel=0.03)
    assert (s["hip_rate_min"], s["hip_rate_max"]) == (1, 1.5)
    # walking from start_s = 0.5 s for 12 s: 5.5 s at 1, 6.5 s at 1.5
    assert s["hip_rate_mean"] == pytest.approx((5.5 * 1 + 6.5 * 1.5) / 12, abs=2e-3)
    # and the swing (lift-off to the hip at its forward limit) is the same before and after
    swing = {t.leg: t.raise_s + t.swing_s for t in transfers(tmp_path / "trace.csv", 4)}
    assert all(v == pytest.approx(0.24, abs=0.015) for v in swing.values())


def test_the_support_rate_sets_the_asynchronous_cycle_time() -> None:
    # the asynchronous controller has no clock: a common rate r divides its cycle by r
    base = ["--gait", "crawl", "--controller", "async", "--duration", "40"]
    c1 = summary(*base)["observed_cycle_s"]
    c2 = summary(*base, "--hip-rate-profile", "steps:0=1.25")["observed_cycle_s"]
    assert c1 / c2 == pytest.approx(1.25, rel=0.05)


def test_sine_min_max_mean_are_the_formulas_over_the_walk() -> None:
    m, a, p, f = 1.0, 0.3, 4.0, 0.25
    s = summary(
        *("--gait", "crawl", "--controller", "async", "--duration", "8"),
        *("--hip-rate-profile", f"sine:mean={m},amp={a},period={p},phase={f}"),
    )
    # r at every physics step of the walk (start_s .. + 8 s; host_sim evaluates it at the
    # step's last control tick, within one step of these times)
    h, t0 = s["step_s"], s["start_s"]
    n = round(s["sim_time_s"] / h)
    r = [m + a * math.sin(2 * math.pi * ((t0 + k * h) / p + f)) for k in range(n)]
    assert s["hip_rate_min"] == pytest.approx(min(r), abs=1e-4)
    assert s["hip_rate_max"] == pytest.approx(max(r), abs=1e-4)
    assert s["hip_rate_mean"] == pytest.approx(statistics.fmean(r), abs=2e-3)
    # two whole periods: the extremes are reached and the mean is M
    assert s["hip_rate_min"] == pytest.approx(m - a, abs=1e-3)
    assert s["hip_rate_max"] == pytest.approx(m + a, abs=1e-3)
    assert s["hip_rate_mean"] == pytest.approx(m, abs=2e-3)


def rate_stats(*args: str) -> tuple[float, float, float]:
    s = summary("--gait", "crawl", "--controller", "async", "--duration", "20", *args)
    return s["hip_rate_min"], s["hip_rate_max"], s["hip_rate_mean"]


def test_walk_stays_within_its_bounds_and_is_reproducible_by_seed() -> None:
    spec = "walk:lo=0.75,hi=1.3,sigma=0.2,dt=0.5"
    a = rate_stats("--hip-rate-profile", f"{spec},seed=7")
    assert 0.75 <= a[0] < a[1] <= 1.3
    # 40 draws of sigma 0.2: the walk spreads over most of [lo, hi]
    assert a[1] - a[0] > 0.25
    assert rate_stats("--hip-rate-profile", f"{spec},seed=7") == a
    assert rate_stats("--hip-rate-profile", f"{spec},seed=8") != a
    # seed= defaults to --seed
    assert rate_stats("--hip-rate-profile", spec, "--seed", "7") == a
    # with sigma 0 the walk stays at start= (default (lo + hi) / 2)
    mid = rate_stats("--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0,dt=3")
    assert mid == (1, 1, 1)
    low = rate_stats("--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0,dt=3,start=0.9")
    assert low == pytest.approx((0.9, 0.9, 0.9))


def test_walk_is_linear_between_its_points() -> None:
    # dt = 200 s: the 10 s walk lies on the first segment, r_0 = 1 to r_1 (a draw of sigma 5
    # reflected into [0.5, 1.5]): r moves linearly, so its mean is the middle of its range
    lo, hi, mean = rate_stats(
        "--hip-rate-profile", "walk:lo=0.5,hi=1.5,sigma=5,dt=200,seed=2"
    )
    assert hi - lo > 1e-3
    assert mean == pytest.approx((lo + hi) / 2, abs=1e-6)


def test_the_same_walk_writes_the_same_log(tmp_path: Path) -> None:
    args = [
        *("--gait", "crawl", "--controller", "async", "--duration", "10"),
        *("--hip-rate-profile", "walk:lo=0.75,hi=1.3,sigma=0.2,dt=0.5,seed=3"),
    ]
    log1, _ = logged_run(tmp_path / "a.log", *args)
    log2, _ = logged_run(tmp_path / "b.log", *args)
    log3, _ = logged_run(
        tmp_path / "c.log", *args[:-1], args[-1].replace("seed=3", "seed=4")
    )
    assert log1.read_bytes() == log2.read_bytes()
    assert log1.read_bytes() != log3.read_bytes()


def test_the_bench_replay_applies_the_same_profile() -> None:
    # --bench replays the recorded leg commands to bare ODE: with r(t) replayed at the same
    # ticks it must end where the run ended (without it the support speeds would differ)
    s = summary(
        *("--duration", "8", "--bench", "--transfer-speed-scale", "2:0.8"),
        *("--hip-rate-profile", "walk:lo=0.75,hi=1.3,sigma=0.2,dt=1"),
    )
    assert s["bench"]["replay_reproduces_run"]


# ---- --transfer-speed-scale -------------------------------------------------------------


def test_a_transfer_scale_divides_that_legs_transfer_time(tmp_path: Path) -> None:
    rows, s = traced(
        tmp_path,
        *("--gait", "crawl", "--controller", "async", "--duration", "14"),
        *("--transfer-speed-scale", "2:0.5,3:1.5"),
    )
    assert s["transfer_speed_scale"] == [1, 0.5, 1.5, 1]
    tr = transfers(tmp_path / "trace.csv", 4)
    ret = {
        leg: statistics.median(t.tau_r_s for t in tr if t.leg == leg)
        for leg in (1, 2, 3, 4)
    }
    # knee raise + hip swing + knee lower: 0.31 s at scale 1 (docs/simulator.md)
    assert ret[1] == pytest.approx(0.31, abs=0.015)
    assert ret[4] == pytest.approx(ret[1], abs=0.011)
    # the step is 10 ms: each of the three parts is a whole number of steps
    assert ret[2] / ret[1] == pytest.approx(1 / 0.5, rel=0.08)
    assert ret[3] / ret[1] == pytest.approx(1 / 1.5, rel=0.08)
    # the support speed is every leg's own: the transfer scale does not touch it
    for leg in (2, 3):
        v, v1 = (
            statistics.median(support_rates(rows, leg, 0.6, 15)),
            statistics.median(support_rates(rows, 1, 0.6, 15)),
        )
        assert v == pytest.approx(v1, rel=0.02)
    assert s["observed_matches_commanded"] and s["faults"] == []


def test_transfer_scale_multiplies_the_hip_speed_scale(tmp_path: Path) -> None:
    # --hip-speed-scale 0.8 slows support and swing; --transfer-speed-scale 1.25 brings the
    # swing back: the transfer at 0.8 x 1.25 = 1 for the hip (the knee at 1.25)
    tr_run = tmp_path / "t"
    tr_run.mkdir()
    _rows, _ = traced(
        tr_run,
        *("--gait", "crawl", "--controller", "async", "--duration", "10"),
        *("--hip-speed-scale", "0.8", "--transfer-speed-scale", "1.25"),
    )
    swing = statistics.median(t.swing_s for t in transfers(tr_run / "trace.csv", 4))
    _rows0, _ = traced(
        tmp_path, "--gait", "crawl", "--controller", "async", "--duration", "10"
    )
    swing0 = statistics.median(t.swing_s for t in transfers(tmp_path / "trace.csv", 4))
    # the swing after the knee is raised: the hip's share, at its scale-1 speed
    assert swing == pytest.approx(swing0, abs=0.021)


def test_the_text_summary_shows_the_profile_and_the_transfer_scale() -> None:
    done = subprocess.run(
        [str(built()), "--no-progress", "--duration", "4"]
        + ["--hip-rate-profile", "steps:0=1.2", "--transfer-speed-scale", "3:0.9"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert (
        "hip rate profile             steps:0=1.2: min 1.2000, max 1.2000, mean 1.2000"
        in (done.stdout)
    )
    assert (
        "transfer speed scale         leg 1 1, leg 2 1, leg 3 0.9, leg 4 1"
        in done.stdout
    )
    plain = subprocess.run(
        [str(built()), "--no-progress", "--duration", "1"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert (
        "hip rate profile" not in plain.stdout and "transfer speed" not in plain.stdout
    )


# ---- the paper's claim, within the documented bounds -------------------------------------

#: docs/simulator.md "Rate profiles": the bounds within which the tau_r condition holds
RATE_LO, RATE_HI, TRANSFER_LO, TRANSFER_HI = 0.75, 1.3, 0.8, 1.2


def test_async_crawl_keeps_its_gait_under_a_walk_within_the_bounds() -> None:
    s = summary(
        *("--gait", "crawl", "--controller", "async", "--duration", "40"),
        *(
            "--hip-rate-profile",
            f"walk:lo={RATE_LO},hi={RATE_HI},sigma=0.15,dt=1,seed=11",
        ),
        *("--transfer-speed-scale", f"1:{TRANSFER_LO},2:{TRANSFER_HI},3:0.9,4:1.1"),
    )
    assert RATE_LO <= s["hip_rate_min"] < s["hip_rate_max"] <= RATE_HI
    assert s["faults"] == [] and not s["fell"]
    assert s["steady_cycles"] >= 4
    assert s["observed_matches_commanded"]
    assert s["matching_cycles"] == s["steady_cycles"]


def test_async_fails_outside_the_tau_r_condition() -> None:
    # the first landing of the crawl comes 0.59 s / r after its lift-off; at r = 2 that is
    # 0.30 s, shorter than the 0.30 s (0.24 s / 0.8) the hip needs to return at transfer
    # scale 0.8: the asynchronous controller commands a support too early and says so
    s = summary(
        *("--gait", "crawl", "--controller", "async", "--duration", "6"),
        *("--hip-rate-profile", "steps:0=2", "--transfer-speed-scale", "0.75"),
    )
    assert [f["name"] for f in s["faults"]][:1] == ["transfer_too_short"]
    # the robust variant waits for the hip to lock and walks
    r = summary(
        *("--gait", "crawl", "--controller", "async_robust", "--duration", "20"),
        *("--hip-rate-profile", "steps:0=2", "--transfer-speed-scale", "0.75"),
    )
    assert r["faults"] == [] and r["observed_matches_commanded"]


def test_sync_crawl_fails_under_a_strong_profile() -> None:
    # the shift register keeps its clock whatever the legs do: at 1.3 x the legs reach h3
    # early and stand there, and the supervisor stops the machine (docs/simulator.md)
    s = summary(
        *("--gait", "crawl", "--controller", "sync", "--duration", "20"),
        *("--hip-rate-profile", "steps:0=1,2=1.3"),
    )
    assert s["faults"] != []
    assert not s["observed_matches_commanded"]


# ---- bad specs: exit 2, the field named --------------------------------------------------

BAD = [
    (["--hip-rate-profile", "steps"], "expected FORM:FIELDS"),
    (["--hip-rate-profile", "ramp:0=1"], "form 'ramp' is not one of steps sine walk"),
    (["--hip-rate-profile", "steps:"], "needs at least one T=S"),
    (
        ["--hip-rate-profile", "steps:1=1"],
        "step 1 time 1: the first step must be at time 0",
    ),
    (
        ["--hip-rate-profile", "steps:0=1,5=2,5=3"],
        "step 3 time 5: the times must strictly",
    ),
    (["--hip-rate-profile", "steps:0=1,x=2"], "step 2 time 'x' is not a number"),
    (["--hip-rate-profile", "steps:0=30"], "step 1 rate 30 is outside 0.05..20"),
    (["--hip-rate-profile", "steps:0"], "step '0' is not T=S"),
    (["--hip-rate-profile", "sine:mean=1,amp=0.2"], "sine: needs 'period='"),
    (
        ["--hip-rate-profile", "sine:mean=1,amp=0.2,period=0"],
        "period 0: must be more than 0",
    ),
    (
        ["--hip-rate-profile", "sine:mean=1,amp=1,period=5"],
        "amp 1: mean 1 +- amp leaves",
    ),
    (["--hip-rate-profile", "sine:mean=1,amp=-1,period=5"], "amp '-1' is not a number"),
    (
        ["--hip-rate-profile", "sine:mean=1,amp=0.1,period=5,phase=2"],
        "phase 2 is outside 0..1",
    ),
    (
        ["--hip-rate-profile", "sine:mean=1,amp=0.1,period=5,freq=2"],
        "takes no field 'freq'",
    ),
    (
        ["--hip-rate-profile", "sine:mean=1,mean=2,amp=0,period=1"],
        "field 'mean' given twice",
    ),
    (["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0.1"], "walk: needs 'dt='"),
    (
        ["--hip-rate-profile", "walk:lo=1.2,hi=0.8,sigma=0.1,dt=1"],
        "hi 0.8 is below lo 1.2",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0.1,dt=1,start=2"],
        "start 2 is outside",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0.1,dt=0"],
        "dt 0 is outside 0.001..3600",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.01,hi=1.2,sigma=0.1,dt=1"],
        "lo 0.01 is outside 0.05..20",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=x,dt=1"],
        "sigma 'x' is not a number",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0.1,dt=1,seed=1.5"],
        "seed 1.5 is not a",
    ),
    (
        ["--hip-rate-profile", "walk:lo=0.8,hi=1.2,sigma=0.1,dt=1,seed"],
        "field 'seed' is not",
    ),
    (["--hip-rate-profile"], "--hip-rate-profile needs a value"),
    (["--transfer-speed-scale", "0"], "--transfer-speed-scale: 0 is outside 0.05..20"),
    (
        ["--transfer-speed-scale", "fast"],
        "--transfer-speed-scale: 'fast' is not a number",
    ),
    (
        ["--transfer-speed-scale", "5:1.2"],
        "--transfer-speed-scale: leg '5' is not 1..4",
    ),
    (
        ["--transfer-speed-scale", "1:1.2,2"],
        "--transfer-speed-scale: '2' is not LEG:SCALE",
    ),
    (
        ["--transfer-speed-scale", "1:30"],
        "--transfer-speed-scale: 30 is outside 0.05..20",
    ),
]


@pytest.mark.parametrize(("args", "message"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_a_bad_spec_is_a_usage_error_naming_the_field(
    args: list[str], message: str
) -> None:
    done = subprocess.run(
        [str(built()), "--no-progress", "--duration", "1", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert done.returncode == 2, done.stderr
    assert message in done.stderr
    if len(args) > 1 and args[0] == "--hip-rate-profile":
        assert f"--hip-rate-profile '{args[1]}'" in done.stderr
    # under --json: the same message as {"error": ...}
    js = subprocess.run(
        [str(built()), "--no-progress", "--json", "--duration", "1", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert js.returncode == 2
    assert message in json.loads(js.stdout)["error"]


def test_the_help_gives_both_options_and_the_three_forms() -> None:
    text = subprocess.run(
        [str(built()), "--help"], capture_output=True, text=True, check=True
    ).stdout
    assert "--transfer-speed-scale S  scale the TRANSFER phase of all legs by S" in text
    assert "--hip-rate-profile SPEC  the common support rate r(t)" in text
    for form in (
        "steps:T=S[,T=S...]",
        "sine:mean=M,amp=A,period=P[,phase=F]",
        "walk:lo=L,hi=H,sigma=S,dt=D[,start=X][,seed=N]",
    ):
        assert form in text


def test_the_hexapods_sixth_leg_takes_a_transfer_scale() -> None:
    s = summary(
        "--machine", "hexapod", "--duration", "1", "--transfer-speed-scale", "6:0.8"
    )
    assert s["transfer_speed_scale"] == [1, 1, 1, 1, 1, 0.8]
    done = subprocess.run(
        [str(built()), "--machine", "hexapod", "--transfer-speed-scale", "7:0.8"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert done.returncode == 2 and "leg '7' is not 1..6" in done.stderr
