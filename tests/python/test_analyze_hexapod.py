"""Six legs through the tools: footfall tables with leg names L1..R3, analyze recovering each
hexapod catalog gait (from a table and from a host_sim log), diagram's leg order.

Legs 1 L1, 2 R1, 3 L2, 4 R2, 5 L3, 6 R3 (front to back, odd = left).  The tables are
unrolled from the catalog's {G, t} at tau = 1.2 s with Gaussian timing jitter (sigma 2 ms,
clipped at 6 ms): events the gait makes simultaneous (the singular gaits) are then up to
12 ms apart, below analyze's default merge of 2 % of the cycle (24 ms); the shortest row of
a connected hexapod gait lasts tau/12 = 100 ms (less 12 ms of jitter), well above it.
"""

from __future__ import annotations

import csv
import json
import random
from pathlib import Path
from typing import Any

import pytest
from locomata import cli, diagram, theory
from locomata.theory.catalog import HEXAPOD_LEGS

from tests.python import gaitgen
from tests.python.host_sim_binary import logged_run

HEXAPOD_GAITS = [
    "hexapod_wave",
    "hexapod_wave_singular",
    "hexapod_ripple",
    "hexapod_tetrapod",
    "hexapod_tripod",
]
TAU_S = 1.2


def entry(name: str) -> theory.CatalogEntry:
    e = theory.find(name)
    assert e is not None
    return e


def write_table(path: Path, name: str, *, names: bool = True, seed: int = 11) -> Path:
    """Six cycles of the catalog gait ``name`` as a footfall table, legs by name (L1..R3) or
    by number."""
    u = entry(name).realization
    tau = float(u.tau)
    durations = [float(t) / tau * TAU_S for t in u.durations]
    ts = gaitgen.unroll(u.matrix.strings(), durations, 6, start_s=0.5)
    ts = gaitgen.jitter(ts, 0.002, random.Random(seed))
    with path.open("w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time_s", "leg", "event"])
        for x in ts:
            leg = HEXAPOD_LEGS[x.leg - 1] if names else str(x.leg)
            w.writerow([f"{x.time_s:.6f}", leg, "liftoff" if x.state else "touchdown"])
    return path


def analyze(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, Any]:
    status = cli.main(["analyze", "--json", *argv])
    out, err = capsys.readouterr()
    assert status == 0, err + out[-2000:]
    result: dict[str, Any] = json.loads(out)
    return result


# ---- footfall tables --------------------------------------------------------------------


@pytest.mark.parametrize("name", HEXAPOD_GAITS)
def test_analyze_recovers_each_hexapod_gait_from_a_table_with_leg_names(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    e = entry(name)
    r = analyze(capsys, str(write_table(tmp_path / f"{name}.csv", name)))
    assert r["legs"] == 6
    assert r["matrix"] == e.matrix.strings()
    assert r["name"] == name and r["nearest"]["same_matrix"] is True
    assert r["cycles"] >= 4
    f = e.formula
    assert r["tau_s"] == pytest.approx(TAU_S, abs=0.005)
    assert r["beta"] == pytest.approx([float(b) for b in f.beta], abs=0.02)
    assert r["phi"] == pytest.approx([float(p) for p in f.phi], abs=0.02)
    assert r["connected"] is theory.is_connected(e.matrix)
    assert r["markov"] is theory.markov(e.matrix).markov
    # Singular gaits: their simultaneous events were jittered apart and merged back.
    merged = r["merge"]["merged_rows"]
    assert (len(merged) > 0) is (not theory.is_connected(e.matrix))


@pytest.mark.parametrize("name", ["hexapod_ripple", "hexapod_tripod"])
def test_leg_numbers_and_leg_names_give_the_same_answer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    by_name = analyze(capsys, str(write_table(tmp_path / "a.csv", name)))
    by_number = analyze(capsys, str(write_table(tmp_path / "b.csv", name, names=False)))
    for key in ("matrix", "durations_s", "beta", "phi", "tau_s", "name"):
        assert by_name[key] == by_number[key]


def test_lower_case_names_and_a_missing_leg_are_read_as_the_docs_say(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    t = write_table(tmp_path / "t.csv", "hexapod_tripod")
    t.write_text(t.read_text().replace("L2", "l2").replace("R3", "r3"))
    r = analyze(capsys, str(t))
    assert r["name"] == "hexapod_tripod"
    # Without R3 (leg 6) the table has five legs: a five-legged gait, nothing in the catalog.
    t.write_text(
        "".join(ln for ln in t.read_text().splitlines(True) if ",r3," not in ln)
    )
    r = analyze(capsys, str(t))
    assert r["legs"] == 5 and r["nearest"] is None


# ---- diagram: the order of the legs -----------------------------------------------------


def test_leg_order_rules() -> None:
    assert diagram.leg_order(4) == [1, 2, 3, 4]  # LF RF LH RH, as before
    assert diagram.leg_order(6) == [1, 3, 5, 2, 4, 6]  # L1 L2 L3 R1 R2 R3
    assert diagram.leg_order(8) == [1, 3, 5, 7, 2, 4, 6, 8]
    assert diagram.leg_order(6, "numbers") == [1, 2, 3, 4, 5, 6]
    assert diagram.leg_order(4, "sides") == [1, 3, 2, 4]  # LF LH RF RH
    assert diagram.leg_order(2) == [1, 2]
    with pytest.raises(ValueError, match="even number of legs; this gait has 3"):
        diagram.leg_order(3, "sides")
    assert [diagram.leg_name(i, 6) for i in range(1, 7)] == list(HEXAPOD_LEGS)
    assert [diagram.leg_name(i, 4) for i in range(1, 5)] == ["LF", "RF", "LH", "RH"]
    assert diagram.leg_name(2, 3) == "2" and diagram.leg_name(2, 2) == "2"
    assert diagram.leg_name(8, 8) == "R4"


@pytest.mark.parametrize(
    ("option", "expected"),
    [
        ([], ["L1", "L2", "L3", "R1", "R2", "R3"]),
        (["--leg-order", "sides"], ["L1", "L2", "L3", "R1", "R2", "R3"]),
        (["--leg-order", "numbers"], ["L1", "R1", "L2", "R2", "L3", "R3"]),
    ],
)
def test_a_hexapod_diagram_draws_six_legs_grouped_by_side(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    option: list[str],
    expected: list[str],
) -> None:
    table = write_table(tmp_path / "ripple.csv", "hexapod_ripple")
    out = tmp_path / "ripple.svg"
    status = cli.main(["diagram", str(table), "-o", str(out), "--json", *option])
    text, err = capsys.readouterr()
    assert status == 0, err
    info = json.loads(text)
    assert info["legs_top_to_bottom"] == expected
    assert info["name"] == "hexapod_ripple" and info["point"] is None
    svg = out.read_text()
    # The tick labels: "leg N NAME" for each of the six legs, drawn as text.
    for n, leg in enumerate(HEXAPOD_LEGS, 1):
        assert f"leg {n} {leg}" in svg


def test_leg_order_sides_for_an_odd_number_of_legs_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ts = gaitgen.unroll(("100", "010", "001"), [0.2, 0.2, 0.2], 5, start_s=0.1)
    table = tmp_path / "three.csv"
    from locomata import footfall

    footfall.write_footfall(table, gaitgen.footfall_rows(ts))
    out = tmp_path / "three.png"
    status = cli.main(["diagram", str(table), "-o", str(out), "--leg-order", "sides"])
    _, err = capsys.readouterr()
    assert status == 2
    assert "--leg-order sides needs an even number of legs; this gait has 3" in err
    assert not out.exists()


# ---- host_sim logs ----------------------------------------------------------------------
# host_sim's built-in hexapod (machines/hexapod.json).  (gait, controller, analyze options): the
# documented ways to read each log (docs/tools.md, "Six legs").  The synchronous and
# combinational controllers realize a singular gait's simultaneous events make before break:
# the lifts wait for the landing legs' contact and a 120 ms settle, so such events are up to
# 140 ms apart in the log, more than the default merge of 2 % of the cycle (120 ms at 6 s) and
# less than --merge 0.2 (host_sim's own tolerance for the observed matrix), which keeps the
# connected gaits' rows (at least 300 ms) apart.  The asynchronous controllers' logs hold rows
# as short as one LEG_FB change (16 ms) and are read with --merge 0.
LOG_RUNS = [
    ("hexapod_wave", "sync", [[], ["--merge", "0.2"]]),
    ("hexapod_wave", "async", [["--merge", "0"]]),
    ("hexapod_wave_singular", "sync", [["--merge", "0.2"]]),
    ("hexapod_ripple", "sync", [[], ["--merge", "0.2"]]),
    ("hexapod_ripple", "combinational", [[], ["--merge", "0.2"]]),
    ("hexapod_ripple", "async_robust", [["--merge", "0"]]),
    ("hexapod_tetrapod", "sync", [["--merge", "0.2"]]),
    ("hexapod_tripod", "combinational", [["--merge", "0.2"]]),
]


def simulate(d: Path, gait: str, controller: str) -> tuple[Path, dict[str, Any]]:
    return logged_run(
        d / f"{gait}_{controller}.log",
        *("--machine", "hexapod", "--gait", gait, "--controller", controller),
        *("--duration", "32"),
    )


@pytest.mark.parametrize(("gait", "controller", "options"), LOG_RUNS)
def test_analyze_recovers_the_commanded_hexapod_gait_from_a_host_sim_log(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    gait: str,
    controller: str,
    options: list[list[str]],
) -> None:
    log, s = simulate(tmp_path, gait, controller)
    assert s["legs"] == 6 and s["machine"] == "hexapod"
    assert s["commanded_matrix"] == entry(gait).matrix.strings()
    if s["faults"] or s["fell"]:
        pytest.skip(
            f"host_sim does not walk {gait} under {controller} "
            f"(faults {[f['name'] for f in s['faults']]}, fell {s['fell']}); "
            "the footfall-table test covers it"
        )
    for opts in options:
        r = analyze(capsys, str(log), *opts)
        assert r["legs"] == 6
        assert r["matrix"] == s["commanded_matrix"], opts
        assert r["name"] == gait
        assert r["cycles"] >= 3
        assert r["tau_s"] == pytest.approx(s["tau_s"], rel=0.2)


def test_the_committed_hexapod_table_is_the_ripple(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # tests/data/footfall_hexapod_ripple.csv (gaitgen.py): legs by name, 2 ms jitter, chatter.
    table = (
        Path(__file__).resolve().parent.parent / "data" / "footfall_hexapod_ripple.csv"
    )
    r = analyze(capsys, str(table))
    assert r["legs"] == 6 and r["name"] == "hexapod_ripple" and r["cycles"] == 5
    assert r["matrix"] == entry("hexapod_ripple").matrix.strings()
    assert r["durations_s"] == pytest.approx([0.1] * 12, abs=0.006)
    # the chatter pulses were taken out (every leg had some)
    assert set(r["debounce"]["removed"]) == {"1", "2", "3", "4", "5", "6"}
