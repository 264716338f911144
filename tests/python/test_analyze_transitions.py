"""analyze and diagram on logs that change gait or speed (issue 14 item 4).

The logs are built from exact row sequences, so the answer is known: gait A for some cycles,
A walked up to the row the theory's plan switches after, the plan's rows
(`locomata theory transition`, tools/locomata/theory/transition.py) with their durations,
then gait B from the plan's entry row.  The same sequences are written as footfall tables
and as CAN logs (LEG_FB/CTRL_STATUS frames encoded with the project DBC, tests/python/
gaitgen.py); a CAN log spliced from two single-gait logs and hand-written footfall tables
(tests/python/data/) are checked too.  Times: the instants analyze reports are compared with
the known ones to 1 us in exact data (the resolution of every log) and within one cycle in
jittered data.
"""

from __future__ import annotations

import itertools
import json
import random
from fractions import Fraction
from pathlib import Path

import can
import pytest
from locomata import cli, diagram, footfall, pipeline, readers, reconstruct, theory
from locomata.reconstruct import cycles as cycles_mod
from locomata.theory import transition as tr

from tests.python import gaitgen

DATA = Path(__file__).resolve().parent / "data"

Rows = list[tuple[str, Fraction]]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def spec(name: str, tau: int) -> tr.GaitSpec:
    e = theory.find(name)
    assert e is not None
    return tr.gait_in_seconds(name, e.realization, Fraction(tau))


def gait_rows(g: tr.GaitSpec, first: int = 0, count: int | None = None) -> Rows:
    """The rows of g from row ``first`` (0-based), ``count`` of them (default: to the end of
    its cycle)."""
    u = g.realization
    m = u.matrix.strings()
    n = len(m)
    count = n - first if count is None else count
    return [(m[(first + i) % n], u.durations[(first + i) % n]) for i in range(count)]


def planned(
    machine: str, a: tr.GaitSpec, b: tr.GaitSpec, cycles_a: int, cycles_b: int
) -> tuple[Rows, Rows, Fraction, Fraction]:
    """The whole row sequence (A's last row first, so that the log starts just before a
    leg-1 landing), the plan's rows, and the switch and entry instants (seconds)."""
    res = tr.plan_transition(machine, a, b)
    p = res.plan
    assert p is not None
    j = tr.plan_json(res, p)
    plan_rows: Rows = [(s["row"], Fraction(str(s["duration_s"]))) for s in j["steps"]]
    seq: Rows = gait_rows(a, len(a.realization.matrix.strings()) - 1)
    for _ in range(cycles_a):
        seq += gait_rows(a)
    seq += gait_rows(a, 0, p.after_row + 1)
    switch = sum((d for _, d in seq), Fraction(0))
    seq += plan_rows
    entry = sum((d for _, d in seq), Fraction(0))
    seq += gait_rows(b, p.entry_row)
    for _ in range(cycles_b):
        seq += gait_rows(b)
    seq += gait_rows(b, 0, 1)
    return seq, plan_rows, switch, entry


def events(seq: Rows, start: float = 0.0) -> list[gaitgen.Transition]:
    """Every leg change of a row sequence (rows start at ``start``), plus each leg's state at
    the start as an event there (so that footfall tables know it)."""
    out = [gaitgen.Transition(start, leg, int(c)) for leg, c in enumerate(seq[0][0], 1)]
    t = Fraction(start)
    for (prev, d), (cur, _) in itertools.pairwise(seq):
        t += d
        out += [
            gaitgen.Transition(float(t), leg, int(c))
            for leg, (p, c) in enumerate(zip(prev, cur, strict=True), 1)
            if p != c
        ]
    return out


def table(tmp: Path, seq: Rows, name: str = "t.csv") -> Path:
    """The sequence as a footfall table (the first row's states are implied: each leg's
    first event is its first change)."""
    ts = events(seq)[len(seq[0][0]) :]
    path = tmp / name
    footfall.write_footfall(path, gaitgen.footfall_rows(ts))
    return path


def canlog(tmp: Path, seq: Rows, name: str = "t.log") -> Path:
    ts = events(seq)[len(seq[0][0]) :]
    end = float(sum((d for _, d in seq), Fraction(0)))
    msgs = gaitgen.can_messages(ts, len(seq[0][0]), [int(c) for c in seq[0][0]], end)
    path = tmp / name
    gaitgen.write_candump(path, msgs)
    return path


def analyze_json(capsys: pytest.CaptureFixture[str], path: Path, *extra: str) -> dict:
    status, out, err = run(capsys, "analyze", str(path), "--json", *extra)
    assert status == 0, err
    return json.loads(out)


def rows_of(t: dict) -> list[tuple[str, Fraction]]:
    return [
        (r["row"], Fraction(round(r["duration_s"] * 1e6), 10**6)) for r in t["rows"]
    ]


def same_rows(t: dict, plan: Rows) -> bool:
    """The observed rows are the plan's, durations to 2 us (both ends rounded to 1 us)."""
    return len(t["rows"]) == len(plan) and all(
        r["row"] == row and abs(r["duration_s"] - float(d)) <= 2e-6
        for r, (row, d) in zip(t["rows"], plan, strict=True)
    )


# ---- the hexapod: wave (tau 6) -> tetrapod (tau 4) -> tripod (tau 3), as the theory plans --


def hexapod_sequence() -> tuple[Rows, list[Rows], list[Fraction]]:
    wave, tetra, tri = (
        spec("hexapod_wave", 6),
        spec("hexapod_tetrapod", 4),
        spec("hexapod_tripod", 3),
    )
    s1, p1, sw1, en1 = planned("hexapod", wave, tetra, 3, 4)
    # The second change starts from the tetrapod as the first sequence left it: replan from
    # its last full cycle (the plan is the same from any cycle of the tetrapod).
    res = tr.plan_transition("hexapod", tetra, tri)
    assert res.plan is not None
    j = tr.plan_json(res, res.plan)
    p2: Rows = [(s["row"], Fraction(str(s["duration_s"]))) for s in j["steps"]]
    seq = s1[:-1]  # ends at the end of a tetrapod cycle
    seq += gait_rows(tetra, 0, res.plan.after_row + 1)
    sw2 = sum((d for _, d in seq), Fraction(0))
    seq += p2
    en2 = sum((d for _, d in seq), Fraction(0))
    seq += gait_rows(tri, res.plan.entry_row)
    for _ in range(5):
        seq += gait_rows(tri)
    seq += gait_rows(tri, 0, 1)
    return seq, [p1, p2], [sw1, en1, sw2, en2]


@pytest.mark.parametrize("kind", ["footfall", "can"])
def test_hexapod_wave_tetrapod_tripod_plan_rows_are_found(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    seq, plans, times = hexapod_sequence()
    path = table(tmp_path, seq) if kind == "footfall" else canlog(tmp_path, seq)
    # A CAN log's times count from its first frame, which is at the sequence's start (0).
    d = analyze_json(capsys, path)
    # The tetrapod -> tripod plan's rows happen to form two complete gait cycles of other
    # matrices: one-cycle segments, transient (inside the transition).
    gaits = [s for s in d["segments"] if not s["transient"]]
    names = [s["catalog_name"] for s in gaits]
    assert names == ["hexapod_wave", "hexapod_tetrapod", "hexapod_tripod"]
    assert [s["tau_s"] for s in gaits] == [6.0, 4.0, 3.0]
    assert [s["matrix"] for s in gaits] == [
        theory.find(n).matrix.strings()
        for n in names  # type: ignore[union-attr]
    ]
    ts = d["transitions"]
    assert [(t["from"], t["to"], t["kind"]) for t in ts] == [
        ("hexapod_wave", "hexapod_tetrapod", "gait"),
        ("hexapod_tetrapod", "hexapod_tripod", "gait"),
    ]
    for t, plan, (sw, en) in zip(ts, plans, [times[:2], times[2:]], strict=True):
        assert same_rows(t, plan), (t["rows"], plan)  # the plan's rows and durations
        assert t["started_s"] == pytest.approx(float(sw), abs=1e-6)
        assert t["completed_s"] == pytest.approx(float(en), abs=1e-6)
        assert t["duration_s"] == pytest.approx(float(en - sw), abs=2e-6)
        assert t["last_cycle_end_s"] <= t["started_s"] <= t["completed_s"]
        assert t["completed_s"] <= t["first_cycle_start_s"]
    transient = [i for i, s in enumerate(d["segments"], 1) if s["transient"]]
    assert ts[0]["through_segments"] == [] and ts[1]["through_segments"] == transient
    assert all(d["segments"][i - 1]["cycles"] == 1 for i in transient)
    # The segments end and start at the cycles around the transitions.
    for t in ts:
        assert d["segments"][t["from_segment"] - 1]["end_s"] == t["last_cycle_end_s"]
        assert d["segments"][t["to_segment"] - 1]["start_s"] == t["first_cycle_start_s"]
        assert d["segments"][t["from_segment"] - 1] is gaits[ts.index(t)]
    # The text report shows both.
    status, text, _ = run(capsys, "analyze", str(path))
    assert status == 0
    assert "transitions" in text
    assert "hexapod_wave (tau 6.000 s) -> hexapod_tetrapod (tau 4.000 s)" in text
    assert f"switch {float(times[0]):.3f} s, entry {float(times[1]):.3f} s" in text
    assert "hexapod_tetrapod (tau 4.000 s) -> hexapod_tripod (tau 3.000 s)" in text


def test_jittered_transitions_are_found_within_one_cycle(tmp_path: Path) -> None:
    seq, _, times = hexapod_sequence()
    rng = random.Random(14)
    ts = gaitgen.jitter(events(seq)[6:], 0.005, rng)
    path = tmp_path / "j.csv"
    footfall.write_footfall(path, gaitgen.footfall_rows(ts))
    a = pipeline.analyze_file(str(path), reconstruct.Options()).analysis
    assert len(a.transitions) == 2
    assert [(t.before.catalog_name, t.after.catalog_name) for t in a.transitions] == [
        ("hexapod_wave", "hexapod_tetrapod"),
        ("hexapod_tetrapod", "hexapod_tripod"),
    ]
    # Within one cycle of the slower gait on either side (tolerance stated in docs/tools.md).
    for t, sw, en in zip(a.transitions, times[0::2], times[1::2], strict=True):
        tau = max(t.before.tau, t.after.tau)
        assert abs(t.started_s - float(sw)) < tau
        assert abs(t.completed_s - float(en)) < tau


# ---- the quadruped: speed changes of the crawl, and crawl -> rs_walk_lateral_43 ---------


def test_crawl_speed_change_tau_6_to_4_is_a_speed_transition(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, b = spec("crawl", 6), spec("crawl", 4)
    seq, plan, sw, en = planned("quadruped", a, b, 4, 4)
    assert plan == [] and sw == en  # the theory changes speed at a row boundary
    for path in (table(tmp_path, seq), canlog(tmp_path, seq)):
        d = analyze_json(capsys, path)
        assert [s["catalog_name"] for s in d["segments"]] == ["crawl", "crawl"]
        (t,) = d["transitions"]
        assert t["kind"] == "speed" and t["from"] == t["to"] == "crawl"
        assert t["from_tau_s"] == 6.0
        assert t["rows"] == [] and t["started_s"] == t["completed_s"]
        # The change (after the first row of a cycle) is inside the cycle that starts at
        # the reported instant, which goes to the second segment: within one cycle.
        assert t["started_s"] == pytest.approx(float(sw) - 1, abs=1e-6)
        assert d["segments"][0]["end_s"] == t["started_s"]
        assert d["segments"][0]["tau_s"] == 6.0
        # The one gait (one matrix) over all cycles stays the answer.
        assert d["name"] == "crawl" and len(d["gaits"]) == 1
        # --tau-change inf: one segment, no transition (the behaviour before).
        d = analyze_json(capsys, path, "--tau-change", "inf")
        assert (
            len(d["segments"]) == 1
            and d["transitions"] == []
            and d["tau_change"] is None
        )


def test_hand_written_crawl_to_walk_43(capsys: pytest.CaptureFixture[str]) -> None:
    # tests/python/data/transition_crawl_walk43.csv, written by hand: the crawl (beta 11/12,
    # rows 2,1,2,1,... s: tau 12) for 2 cycles from 0 s, then rs_walk_lateral_43 (the same
    # matrix, all rows 1 s: beta 7/8, tau 8) from 24 s to 48 s.  Same matrix, new tau and
    # beta: a speed transition at 24 s with no rows between.
    d = analyze_json(capsys, DATA / "transition_crawl_walk43.csv")
    assert [(s["catalog_name"], s["tau_s"], s["cycles"]) for s in d["segments"]] == [
        ("crawl", 12.0, 2),
        ("rs_walk_lateral_43", 8.0, 3),
    ]
    assert d["segments"][1]["beta"] == [0.875] * 4
    (t,) = d["transitions"]
    assert (t["from"], t["to"], t["kind"]) == ("crawl", "rs_walk_lateral_43", "speed")
    assert t["started_s"] == t["completed_s"] == t["last_cycle_end_s"] == 24.0
    assert t["rows"] == []


def test_hand_written_hexapod_wave_tetrapod_tripod(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # tests/python/data/transition_hexapod_by_hand.csv: the wave (12 rows of 0.5 s) 0-12 s,
    # at 12 s the rows 000000 0.25 s, 011000 0.75 s (hand-made, not a plan), then the
    # tetrapod (rows of 1 s, from row 000110) 13-22 s, then the tripod (rows of 0.75 s)
    # from 22 s directly (tetrapod row 100001 -> tripod row 011001) to 26.5 s.
    d = analyze_json(capsys, DATA / "transition_hexapod_by_hand.csv")
    assert [(s["catalog_name"], s["tau_s"]) for s in d["segments"]] == [
        ("hexapod_wave", 6.0),
        ("hexapod_tetrapod", 3.0),
        ("hexapod_tripod", 1.5),
    ]
    t1, t2 = d["transitions"]
    assert (t1["started_s"], t1["completed_s"]) == (12.0, 13.0)
    assert rows_of(t1) == [("000000", Fraction(1, 4)), ("011000", Fraction(3, 4))]
    assert t1["cycles_between"] == {"invalid": 1}
    assert (t2["started_s"], t2["completed_s"]) == (22.0, 22.0)
    assert t2["rows"] == []


# ---- a CAN log spliced from two single-gait logs ----------------------------------------


def test_spliced_can_logs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Two logs of single gaits (the crawl at 1.2 s, the trot at 0.5 s), the second's frames
    # shifted to follow the first: an instantaneous change no machine makes (it only tests
    # the segmentation).
    crawl_t = [x * 0.1 for x in gaitgen.CRAWL_T]
    ta = gaitgen.unroll(gaitgen.CRAWL, crawl_t, 5, start_s=0.3)
    ma = gaitgen.can_messages(ta, 4, gaitgen.initial_states(gaitgen.CRAWL), 6.3)
    tb = gaitgen.unroll(gaitgen.TROT, [0.25, 0.25], 10, start_s=0.3)
    mb = gaitgen.can_messages(tb, 4, gaitgen.initial_states(gaitgen.TROT), 5.3)
    shift = ma[-1].timestamp - mb[0].timestamp + 0.001
    spliced = list(ma) + [
        can.Message(
            timestamp=m.timestamp + shift,
            arbitration_id=m.arbitration_id,
            is_extended_id=False,
            data=m.data,
            channel=m.channel,
        )
        for m in mb
    ]
    path = tmp_path / "spliced.log"
    readers.write_messages(path, spliced)
    d = analyze_json(capsys, path)
    assert [s["catalog_name"] for s in d["segments"]] == ["crawl", "trot"]
    (t,) = d["transitions"]
    assert (t["from"], t["to"], t["kind"]) == ("crawl", "trot", "gait")
    # The crawl's last complete cycle ends at a leg-1 landing (0.3 + 1.2 n s); the trot's
    # first starts at its first leg-1 landing after the splice (0.3 s + 0.5 n s into it).
    splice = ma[-1].timestamp - ma[0].timestamp
    assert t["last_cycle_end_s"] <= splice <= t["first_cycle_start_s"]
    assert round((t["last_cycle_end_s"] - 0.3) / 1.2, 6) % 1 == 0
    assert round((t["first_cycle_start_s"] - splice - 0.001 - 0.3) / 0.5, 3) % 1 == 0
    # The crawl's last cycle before the end of its log (6.3 s) may be cut by the window (the
    # legs' frames end a refresh period apart): at most two crawl cycles and one trot cycle.
    assert splice - t["last_cycle_end_s"] <= 2 * 1.2 + 1e-6
    assert t["first_cycle_start_s"] - splice <= 0.001 + 0.3 + 0.5 + 1e-6


# ---- the step rule ------------------------------------------------------------------------


def test_tau_steps_rule() -> None:
    steps = cycles_mod.tau_steps
    assert steps([6.0] * 5 + [4.0] * 5, 0.1) == [(4, 5)]
    # A change spread over one cycle: that cycle belongs to neither side.
    assert steps([6.0] * 5 + [5.0] + [4.0] * 5, 0.1) == [(4, 6)]
    # A gradual drift of 5% a cycle from 6 s to 3.6 s is not split at all.
    assert steps([6.0 * 0.95**i for i in range(10)], 0.1) == []
    # One odd cycle (a long one) does not split.
    assert steps([6.0, 6.0, 6.0, 8.0, 6.0, 6.0, 6.0], 0.1) == []
    # An odd first or last cycle (a start-up cycle) is not split off.
    assert steps([8.0, 6.0, 6.0, 6.0, 6.0], 0.1) == []
    assert steps([6.0, 6.0, 6.0, 6.0, 4.0], 0.1) == []
    assert steps([6.0, 6.0, 4.0, 4.0], 0.1) == [(1, 2)]
    # Below the threshold: no step.
    assert steps([6.0] * 4 + [5.5] * 4, 0.1) == []
    assert steps([6.0] * 4 + [4.0] * 4, float("inf")) == []


def test_drifting_speed_is_one_segment(tmp_path: Path) -> None:
    crawl = gait_rows(spec("crawl", 12))
    seq: Rows = [crawl[-1]]
    for i in range(10):  # tau from 12 s down by 4% a cycle
        k = Fraction(96, 100) ** i
        seq += [(r, d * k) for r, d in crawl]
    seq += [crawl[0]]
    path = table(tmp_path, seq)
    a = pipeline.analyze_file(str(path), reconstruct.Options()).analysis
    assert len(a.segments) == 1 and a.transitions == []


# ---- one gait: nothing new ----------------------------------------------------------------


def test_one_gait_has_no_transitions(capsys: pytest.CaptureFixture[str]) -> None:
    d = analyze_json(capsys, Path("tests/data/footfall_crawl_jitter_chatter.csv"))
    assert len(d["segments"]) == 1 and d["transitions"] == []
    assert d["catalog_name"] is None or isinstance(d["catalog_name"], str)
    _status, text, _ = run(
        capsys, "analyze", "tests/data/footfall_crawl_jitter_chatter.csv"
    )
    assert "transitions" not in text


def test_bad_tau_change_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    for bad in ("0", "-0.1", "nan"):
        status, out, _err = run(
            capsys, "analyze", "tests/data/footfall_crawl_jitter_chatter.csv", "--json",
            "--tau-change", bad,
        )  # fmt: skip
        assert status == 2
        assert "--tau-change" in json.loads(out)["error"]


# ---- diagram ------------------------------------------------------------------------------


def test_diagram_marks_the_transitions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    seq, _, times = hexapod_sequence()
    path = table(tmp_path, seq)
    out = tmp_path / "d.png"
    status, text, err = run(capsys, "diagram", str(path), "-o", str(out), "--json")
    assert status == 0, err
    info = json.loads(text)
    marks = info["transitions"]
    assert [(m["from"], m["to"]) for m in marks] == [
        ("hexapod_wave", "hexapod_tetrapod"),
        ("hexapod_tetrapod", "hexapod_tripod"),
    ]
    assert marks[0]["started_s"] == pytest.approx(float(times[0]), abs=1e-6)
    assert (
        info["from_s"] < marks[0]["started_s"]
        and marks[-1]["completed_s"] < info["to_s"]
    )
    assert out.stat().st_size > 10_000
    # The figure itself: a shaded span and a label per transition.
    a = pipeline.analyze_file(str(path), reconstruct.Options()).analysis
    fig = diagram.figure(a, cycles=2)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.texts]
    assert any("hexapod_wave" in x and "hexapod_tetrapod" in x for x in labels)
    assert any("hexapod_tetrapod" in x and "hexapod_tripod" in x for x in labels)
    spans = [p for p in ax.patches if p.get_gid() == "transition"]
    assert len(spans) == 2
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    assert (x0, x1) == pytest.approx((float(times[0]), float(times[1])), abs=1e-6)
    diagram.pictures.pyplot().close(fig)


def test_the_committed_planned_table_is_current(tmp_path: Path) -> None:
    # tests/python/data/transition_hexapod_planned.csv (the docs' example) is what
    # hexapod_sequence() writes, after its three comment lines.
    seq, _, _ = hexapod_sequence()
    fresh = table(tmp_path, seq).read_text().splitlines()
    committed = (DATA / "transition_hexapod_planned.csv").read_text().splitlines()
    assert [x for x in committed if not x.startswith("#")] == fresh


def test_min_cycles(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = DATA / "transition_hexapod_planned.csv"
    # --min-cycles 1: every segment is a gait segment, the one-cycle ones too (4 transitions,
    # none through a transient segment).
    d = analyze_json(capsys, path, "--min-cycles", "1")
    assert d["min_cycles"] == 1
    assert len(d["segments"]) == 5 and len(d["transitions"]) == 4
    assert not any(s["transient"] for s in d["segments"])
    assert all(t["through_segments"] == [] for t in d["transitions"])
    # --min-cycles 3: the wave (2 cycles) is no gait segment: one transition, tetrapod ->
    # tripod.
    d = analyze_json(capsys, path, "--min-cycles", "3")
    assert [(t["from"], t["to"]) for t in d["transitions"]] == [
        ("hexapod_tetrapod", "hexapod_tripod")
    ]
    status, out, _ = run(capsys, "analyze", str(path), "--json", "--min-cycles", "0")
    assert status == 2 and "--min-cycles" in json.loads(out)["error"]


def test_spliced_host_sim_logs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Two real host_sim runs, the crawl at tau 6 s and at tau 4 s (30 s each), the second's
    # candump lines shifted to follow the first by 1 ms: an instantaneous change (with the
    # second run's standing start after it) that the machine cannot make; it tests the
    # segmentation on real foot-switch data.
    from tests.python.host_sim_binary import logged_run

    a, _ = logged_run(tmp_path / "a.log", "--gait", "crawl", "--duration", "30")
    b, _ = logged_run(
        tmp_path / "b.log", "--gait", "crawl", "--cycle-time", "4", "--duration", "30"
    )

    def ts(line: str) -> float:
        return float(line[1 : line.index(")")])

    la, lb = a.read_text().splitlines(), b.read_text().splitlines()
    shift = ts(la[-1]) - ts(lb[0]) + 0.001
    spliced = la + [f"({ts(x) + shift:.6f}){x[x.index(')') + 1 :]}" for x in lb]
    path = tmp_path / "ab.log"
    path.write_text("\n".join(spliced) + "\n")
    splice = ts(la[-1]) - ts(la[0])
    d = analyze_json(capsys, path)
    gaits = [s for s in d["segments"] if not s["transient"]]
    assert [s["catalog_name"] for s in gaits] == ["crawl", "crawl"]
    assert gaits[0]["tau_s"] == pytest.approx(6.0, rel=0.02)
    assert gaits[1]["tau_s"] == pytest.approx(4.0, rel=0.02)
    (t,) = d["transitions"]
    assert t["kind"] == "speed"
    assert t["last_cycle_end_s"] <= t["started_s"] <= t["completed_s"]
    assert t["completed_s"] <= t["first_cycle_start_s"]
    # Within one cycle (of the slower gait, 6 s) of the splice.
    assert abs(t["started_s"] - splice) < 6.0
    assert abs(t["completed_s"] - splice) < 6.0


def test_diagram_of_one_gait_marks_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "one.png"
    src = "tests/data/footfall_crawl_jitter_chatter.csv"
    status, text, err = run(capsys, "diagram", src, "-o", str(out), "--json")
    assert status == 0, err
    assert json.loads(text)["transitions"] == []
    a = pipeline.analyze_file(src, reconstruct.Options()).analysis
    fig = diagram.figure(a)
    assert not [p for p in fig.axes[0].patches if p.get_gid() == "transition"]
    diagram.pictures.pyplot().close(fig)


def test_quadruped_diagram_shows_each_segment_on_the_square(
    capsys: pytest.CaptureFixture[str],
) -> None:
    a = pipeline.analyze_file(
        str(DATA / "transition_crawl_walk43.csv"), reconstruct.Options()
    ).analysis
    fig = diagram.figure(a, cycles=2)
    square = fig.axes[1]
    labels = [t.get_text() for t in square.texts]
    assert any(x.startswith("1. crawl: beta 0.917") for x in labels)
    assert any(x.startswith("2. rs_walk_lateral_43: beta 0.875") for x in labels)
    # The zero-length transition at 24 s: a line and a label "at 24.00 s".
    assert any("at 24.00 s" in t.get_text() for t in fig.axes[0].texts)
    diagram.pictures.pyplot().close(fig)
