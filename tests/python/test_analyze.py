"""locomata analyze: gaits recovered from footfall tables and CAN logs, messy data handled."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest
from locomata import cli, footfall, reconstruct, theory
from locomata.reconstruct import measure
from locomata.tracks import track_from_events

from tests.python import gaitgen

DATA = Path(__file__).resolve().parent.parent / "data"
CRAWL = list(gaitgen.CRAWL)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def analyze_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:  # type: ignore[type-arg]
    status, out, err = run(capsys, "analyze", "--json", *argv)
    assert status == 0, err
    return json.loads(out)  # type: ignore[no-any-return]


def test_the_crawl_footfall_table_with_jitter_and_chatter_is_the_crawl(
    capsys: pytest.CaptureFixture[str],
) -> None:
    r = analyze_json(capsys, str(DATA / "footfall_crawl_jitter_chatter.csv"))
    assert r["matrix"] == CRAWL
    assert r["name"] == "crawl"
    assert r["legs"] == 4
    # 2 ms jitter: durations within 3 sigma of 0.2/0.1 s; tau 1.2 s; Fig. 1's formula.
    assert r["durations_s"] == pytest.approx([0.2, 0.1] * 4, abs=0.006)
    assert r["tau_s"] == pytest.approx(1.2, abs=0.003)
    assert r["beta"] == pytest.approx([11 / 12] * 4, abs=0.005)
    assert r["phi"] == pytest.approx([0.5, 0.75, 0.25], abs=0.005)
    assert isinstance(r["tau_s"], float) and isinstance(r["beta"][0], float)
    assert r["cycles"] == 7
    assert r["stats"]["cycles"] == 7
    assert 0 < r["stats"]["tau_s"]["std"] < 0.01
    assert len(r["stats"]["beta"]) == 4 and len(r["stats"]["phi"]) == 3
    assert r["connected"] and not r["singular"] and not r["markov"]
    assert r["regular"] and r["symmetric"]
    assert r["debounce"]["threshold_s"] == 0.01
    assert sum(r["debounce"]["removed"].values()) > 0
    assert r["partial_cycles_s"] == [[0.549638, 1.549342]]


def test_chatter_is_removed_and_the_transition_keeps_the_first_edge() -> None:
    ts = gaitgen.unroll(gaitgen.CRAWL, [0.2, 0.1] * 4, 3, start_s=0.0)
    noisy, pulses = gaitgen.chatter(ts, 0.5, 0.003, random.Random(3))
    assert pulses > 5
    tracks = []
    for leg in range(1, 5):
        evs = [(x.time_s, x.state) for x in noisy if x.leg == leg]
        tr = track_from_events(leg, evs, -0.05, 3.7)
        assert tr is not None
        tracks.append(tr)
    a = reconstruct.analyze_tracks(tracks, 4, reconstruct.Options(debounce_s=0.005))
    assert sum(len(v) for v in a.debounce_removed.values()) == 2 * pulses
    g = a.primary
    assert g is not None and list(g.matrix) == CRAWL
    assert list(g.durations) == pytest.approx([0.2, 0.1] * 4, abs=1e-9)
    # Without debouncing the chattering cycles are not gait cycles (Definition 3).
    raw = reconstruct.analyze_tracks(
        tracks,
        4,
        reconstruct.Options(debounce_s=0.0, merge=0.0, merge_is_fraction=False),
    )
    assert raw.count("invalid") > 0
    assert any("Definition 3" in c.reason for c in raw.cycles if c.status == "invalid")


def test_a_trot_with_jitter_has_its_short_rows_merged_and_is_singular(
    capsys: pytest.CaptureFixture[str],
) -> None:
    r = analyze_json(capsys, str(DATA / "footfall_trot_jitter.csv"))
    assert r["matrix"] == ["0110", "1001"]
    assert r["name"] == "trot"
    assert r["singular"] and not r["connected"]
    merged = r["merge"]["merged_rows"]
    assert merged and all(m["duration_s"] < r["merge"]["threshold_s"] for m in merged)
    assert r["merge"]["threshold_s"] == pytest.approx(
        0.02 * r["merge"]["median_cycle_s"], abs=1e-6
    )
    assert r["durations_s"] == pytest.approx([0.25, 0.25], abs=0.01)
    status, out, _ = run(capsys, "analyze", str(DATA / "footfall_trot_jitter.csv"))
    assert status == 0
    assert "singular" in out and "merged" in out
    # With merging off the jittered trot is no single gait any more.
    r0 = analyze_json(capsys, "--merge", "0", str(DATA / "footfall_trot_jitter.csv"))
    assert r0["merge"]["merged_rows"] == []
    assert r0["matrix"] != ["0110", "1001"]


def test_a_gait_change_mid_table_gives_two_segments(
    capsys: pytest.CaptureFixture[str],
) -> None:
    r = analyze_json(capsys, str(DATA / "footfall_crawl_then_walk.csv"))
    segs = r["segments"]
    assert [s["matrix"] for s in segs] == [CRAWL, list(gaitgen.WALK)]
    assert [s["cycles"] for s in segs] == [4, 6]
    assert segs[0]["name"] == "crawl" and segs[1]["name"] == "walk"
    assert segs[0]["end_s"] == segs[1]["start_s"]
    assert segs[0]["tau_s"] == pytest.approx(1.2, abs=0.005)
    assert segs[1]["tau_s"] == pytest.approx(1.0, abs=0.005)
    # The answer is the gait with the most cycles: the walk.
    assert r["matrix"] == list(gaitgen.WALK) and r["cycles"] == 6
    assert r["markov"] and r["connected"]


def test_the_walk_table_with_chatter(capsys: pytest.CaptureFixture[str]) -> None:
    r = analyze_json(capsys, str(DATA / "footfall_walk_chatter.csv"))
    assert r["matrix"] == list(gaitgen.WALK)
    assert r["beta"] == pytest.approx([0.7] * 4, abs=0.01)
    assert r["name"] == "walk"


def test_the_candump_crawl_reports_lost_frames_and_the_uncertain_cycle(
    capsys: pytest.CaptureFixture[str],
) -> None:
    r = analyze_json(capsys, str(DATA / "crawl_small.log"))
    assert r["matrix"] == CRAWL and r["name"] == "crawl"
    assert r["durations_s"] == pytest.approx([0.2, 0.1] * 4, abs=1e-6)
    assert r["lost_frames"]["3"]["missing"] == 3
    assert r["lost_frames"]["3"]["uncertain"] == [[4.04, 4.2]]
    assert r["lost_frames"]["1"]["missing"] == 0
    assert r["cycle_counts"]["uncertain"] == 1
    rejected = r["rejected_cycles"]
    assert rejected[0]["status"] == "uncertain" and "leg 3" in rejected[0]["reason"]
    assert r["refresh_s"] == 0.04
    assert r["reader"] == "fast"


def test_the_commanded_rows_are_the_crawl_without_chatter(
    capsys: pytest.CaptureFixture[str],
) -> None:
    r = analyze_json(capsys, "--source", "command", str(DATA / "crawl_small.log"))
    assert r["source"] == "command"
    assert r["matrix"] == CRAWL
    assert r["durations_s"] == pytest.approx([0.2, 0.1] * 4, abs=1e-6)
    assert r["debounce"]["removed"] == {}
    assert r["cycle_counts"]["uncertain"] == 0  # CTRL_STATUS lost nothing


def test_hip_bits_give_the_crawl_matrix(capsys: pytest.CaptureFixture[str]) -> None:
    r = analyze_json(capsys, "--source", "hbits", str(DATA / "crawl_small.log"))
    assert r["matrix"] == CRAWL


def test_both_readers_give_the_same_report(capsys: pytest.CaptureFixture[str]) -> None:
    a = analyze_json(capsys, str(DATA / "crawl_small.log"))
    b = analyze_json(capsys, "--reader", "python-can", str(DATA / "crawl_small.log"))
    assert a["reader"] == "fast" and b["reader"] == "python-can"
    assert {**a, "reader": None} == {**b, "reader": None}


def test_per_cycle_formulas_equal_the_theory_cycle_by_cycle() -> None:
    tab = footfall.read_footfall(DATA / "footfall_crawl_jitter_chatter.csv")
    tracks = [
        t
        for leg in range(1, 5)
        if (
            t := track_from_events(
                leg,
                [(e.time_s, e.state) for e in tab.events if e.leg == leg],
                tab.start_s,
                tab.end_s,
            )
        )
    ]
    a = reconstruct.analyze_tracks(tracks, 4, reconstruct.Options())
    g = a.primary
    assert g is not None
    beta, phi, tau = measure.per_cycle_formulas(
        g.matrix, [c.durations for c in g.cycles]
    )
    for i, c in enumerate(g.cycles):
        f = theory.Realization.make(
            list(c.matrix), [measure._us(d) for d in c.durations]
        )
        ft = f.formula()
        assert beta[i].tolist() == pytest.approx([float(x) for x in ft.beta], abs=2e-6)
        assert phi[i].tolist() == pytest.approx([float(x) for x in ft.phi], abs=2e-6)
        assert tau[i] == pytest.approx(float(f.tau), abs=2e-6)


# ---------------------------------------------------------------------------------------------
# Bad input


def test_a_malformed_footfall_row_exits_2_naming_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = (DATA / "footfall_crawl_jitter_chatter.csv").read_text().splitlines()
    src.insert(5, "0.7,2,hop")
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(src) + "\n")
    status, _, err = run(capsys, "analyze", str(p))
    assert status == 2
    assert f"{p}, line 6: event 'hop'" in err
    r = analyze_json(capsys, "--skip-bad", str(p))
    assert r["skipped_lines"] == 1 and r["skipped"][0]["line"] == 6
    assert r["matrix"] == CRAWL


def test_a_malformed_log_line_exits_2_and_skip_bad_counts_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = (DATA / "crawl_small.log").read_text().splitlines()
    lines[100] = "(garbage"
    p = tmp_path / "bad.log"
    p.write_text("\n".join(lines) + "\n")
    for reader in ("fast", "python-can"):
        status, _, err = run(capsys, "analyze", "--reader", reader, str(p))
        assert status == 2
        assert f"{p}, line 101: malformed line" in err
        r = analyze_json(capsys, "--skip-bad", "--reader", reader, str(p))
        assert r["skipped_lines"] == 1 and r["matrix"] == CRAWL


def test_an_empty_log_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "empty.log"
    p.write_text("")
    status, _, err = run(capsys, "analyze", str(p))
    assert status == 1
    assert "empty log" in err


def test_a_table_without_a_complete_cycle_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ts = gaitgen.unroll(gaitgen.CRAWL, [0.2, 0.1] * 4, 1, start_s=0.3)
    p = tmp_path / "one.csv"
    footfall.write_footfall(p, gaitgen.footfall_rows(ts[:-1]))
    status, out, err = run(capsys, "analyze", str(p))
    assert status == 1
    assert "no complete gait cycle" in err
    status, out, _ = run(capsys, "analyze", "--json", str(p))
    assert status == 1 and json.loads(out)["matrix"] is None


def test_a_log_without_leg_feedback_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "hb.log"
    p.write_text("(1.000000) vcan0 700#01000000\n")
    status, _, err = run(capsys, "analyze", str(p))
    assert status == 1 and "no LEG_FB frames" in err


@pytest.mark.parametrize(
    "args",
    [
        ["--merge", "abc"],
        ["--merge", "60%"],
        ["--debounce", "-1"],
        ["--legs", "9"],
        ["--refresh", "0"],
    ],
)
def test_bad_options_exit_2(
    capsys: pytest.CaptureFixture[str], args: list[str]
) -> None:
    status, _, err = run(capsys, "analyze", *args, str(DATA / "crawl_small.log"))
    assert status == 2 and "error" in err


def test_a_missing_file_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "analyze", "/nonexistent.log")
    assert status == 2 and "no such file" in err
