"""``locomata theory stability``: margins of the ideal machine (McGhee & Frank 1968), checked
against hand computations, and the CLI (every --help option, --json, errors, --map)."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path
from typing import Any

import pytest
from locomata.cli import main
from locomata.theory import catalog as cat
from locomata.theory import stability as st

ROOT = Path(__file__).resolve().parents[2]
L = 0.5  # thigh + shank
R = L * math.tan(0.4)  # a foot lands R ahead of its hip and lifts R behind it
D = 2 * R  # stride


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["theory", "stability", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> Any:
    status, out, _ = run(capsys, *argv, "--json")
    assert status == 0, out
    return json.loads(out)


# ---- geometry and margins by hand ----------------------------------------------------------


def test_machine_geometry_matches_host_sim() -> None:
    m = st.load_machine("quadruped")
    assert m.legs == 4
    assert m.leg_names == ("LF", "RF", "LH", "RH")
    # host_sim: hip at hip_x_m - com_ahead_of_hips_m (-0.003) relative to the centre of mass
    assert m.hips[0] == pytest.approx((0.253, 0.30))
    assert m.hips[3] == pytest.approx((-0.247, -0.30))
    assert m.stride_m == pytest.approx(
        0.4228, abs=5e-5
    )  # host_sim's stride_m for the crawl
    h = st.load_machine("hexapod")
    assert h.legs == 6 and h.hips[2] == (0.0, 0.30)


def test_rectangle_margins_by_hand() -> None:
    feet = [(0.2, 0.3), (0.2, -0.3), (-0.2, 0.3), (-0.2, -0.3)]
    assert st.static_margin(feet) == pytest.approx(0.2)  # nearest edges: front and rear
    assert st.longitudinal_margin(feet) == pytest.approx(0.2)
    # centre of mass 0.15 ahead: 0.05 to the front edge
    assert st.static_margin(feet, (0.15, 0.0)) == pytest.approx(0.05)
    assert st.longitudinal_margin(feet, (0.15, 0.1)) == pytest.approx(0.05)
    # outside, 0.1 ahead of the front edge: negative, as host_sim
    assert st.static_margin(feet, (0.3, 0.0)) == pytest.approx(-0.1)
    assert st.longitudinal_margin(feet, (0.3, 0.0)) == pytest.approx(-0.1)
    # beside the polygon: the line y = 0.5 misses it
    assert st.longitudinal_margin(feet, (0.0, 0.5)) is None


def test_few_feet_follow_host_sim_signs() -> None:
    assert st.static_margin([]) == -1.0
    assert st.static_margin([(0.3, 0.4)]) == pytest.approx(-0.5)
    # a diagonal pair through the centre of mass: distance 0
    assert st.static_margin([(0.2, 0.3), (-0.2, -0.3)]) == pytest.approx(0.0)
    assert st.static_margin([(0.2, 0.3), (-0.2, 0.3)]) == pytest.approx(-0.3)
    assert st.static_margin([(0.2, 0.3), (0.0, 0.3), (-0.2, 0.3)]) == pytest.approx(
        -0.3
    )
    assert st.longitudinal_margin([(0.2, 0.3), (-0.2, -0.3)]) is None
    assert st.longitudinal_margin([(0.2, 0.3), (0.0, 0.3), (-0.2, 0.3)]) is None


def test_crawl_least_margin_by_hand() -> None:
    """Row 0001 begins at 1/6 (RH lifts): LF, RF, LH down, 2/11, 8/11 and 5/11 through their
    strokes; the margin is the distance from (0, 0) to the diagonal RF-LH."""
    m = st.load_machine("quadruped")
    res = st.analyse(m, cat.find("crawl").realization)  # type: ignore[union-attr]
    rf = (0.253 + R - 8 / 11 * D, -0.30)
    lh = (-0.247 + R - 5 / 11 * D, 0.30)
    dx, dy = lh[0] - rf[0], lh[1] - rf[1]
    hand = abs(rf[0] * dy - rf[1] * dx) / math.hypot(dx, dy)
    assert hand == pytest.approx(0.0298, abs=1e-4)
    s = res.min_static.sample
    assert res.min_static.margin_m == pytest.approx(hand, abs=1e-12)
    assert (str(s.fraction), s.row, s.side) == ("1/6", 1, "start")
    # the same order as host_sim's measured +22 mm (row 0001)
    assert 0.015 < hand < 0.04
    assert res.regular
    lon = res.min_longitudinal
    assert (
        lon.margin_m is not None and lon.margin_m > hand
    )  # along x is longer than normal
    assert lon.sample.row == 1


def test_hexapod_tripod_is_77_mm_as_docs_simulator() -> None:
    m = st.load_machine("hexapod")
    res = st.analyse(m, cat.find("hexapod_tripod").realization)  # type: ignore[union-attr]
    s, w = 0.65, 0.30
    hand = w * (s - D) / math.sqrt(s * s + 4 * w * w)
    assert hand == pytest.approx(0.077, abs=5e-4)
    assert res.min_static.margin_m == pytest.approx(hand, abs=1e-12)
    # both ends of a stroke are the least, mid-stroke is 220 mm (docs/simulator.md)
    mid = [x for x in res.samples if x.fraction == 1 / 4]
    assert mid and mid[0].static_m == pytest.approx(0.220, abs=1e-3)


def test_trot_and_pace_are_unstable() -> None:
    m = st.load_machine("quadruped")
    for name in ("trot", "pace"):
        res = st.analyse(m, cat.find(name).realization)  # type: ignore[union-attr]
        assert res.min_static.margin_m is not None and res.min_static.margin_m < 0
        assert res.min_longitudinal.margin_m is None  # no polygon with two feet
    # the pace: two feet of one side: margin = -half width
    pace = st.analyse(m, cat.find("pace").realization)  # type: ignore[union-attr]
    assert pace.min_static.margin_m == pytest.approx(-0.30)


def test_events_both_sides_and_samples() -> None:
    m = st.load_machine("quadruped")
    u = cat.find("crawl").realization  # type: ignore[union-attr]
    only = st.analyse(m, u, samples=0)
    assert len(only.samples) == 2 * u.matrix.n
    assert [s.side for s in only.samples[:2]] == ["start", "end"]
    many = st.analyse(m, u, samples=120)
    # every k/120 not at an event, inside a row: 120 - 8 event instants
    assert sum(s.side == "inside" for s in many.samples) == 120 - 8
    # regular gait: the margin is concave between events, so samples never go lower
    assert many.min_static.margin_m == only.min_static.margin_m
    # the end of row 0001 is its limit before LH... no: before RH lands (1/4): 3 feet
    end = only.row_samples(1)[1]
    assert end.fraction == 1 / 4 and len(end.feet) == 3


def test_irregular_gait_is_sampled() -> None:
    m = st.load_machine("quadruped")
    from locomata.theory.core import Formula

    u = Formula.make(["5/6", "11/12", "11/12", "5/6"], ["1/2", "3/4", "1/4"]).realize(
        12
    )
    res = st.analyse(m, u, samples=500)
    assert not res.regular
    assert any(s.side == "inside" for s in res.samples)


def test_legs_mismatch_is_an_error() -> None:
    with pytest.raises(st.MachineError, match="6 legs; the machine 'quadruped'"):
        st.analyse(st.load_machine("quadruped"), cat.find("hexapod_tripod").realization)  # type: ignore[union-attr]


def test_margin_map_small_grid() -> None:
    v = st.margin_map(st.load_machine("quadruped"), grid=4)
    # cell (beta 15/16, phi_3 7/8): the crawl's region (16): positive
    assert v[3][3] > 0
    # cell (beta 9/16, phi_3 1/8): two feet down in rows: negative
    assert v[0][0] < 0
    with pytest.raises(st.MachineError, match="quadruped gaits"):
        st.margin_map(st.load_machine("hexapod"), grid=2)


# ---- CLI -----------------------------------------------------------------------------------


def test_help_lists_every_option(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["theory", "stability", "--help"])
    assert exc.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    for opt in (
        "--machine",
        "--gait",
        "--matrix",
        "--durations",
        "--beta",
        "--phi",
        "--tau",
        "--samples",
        "--map",
        "--dpi",
        "--json",
        "60 x 60",
        "0..100000, default 1000",
        "default quadruped",
    ):
        assert opt in out, opt


def test_json_shape_crawl(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "--gait", "crawl")
    assert (
        d["machine"] == "quadruped" and d["machine_file"] == "machines/quadruped.json"
    )
    assert d["beta"] == ["11/12"] * 4 and d["phi"] == ["1/2", "3/4", "1/4"]
    assert d["tau_s"] == 12.0 and d["samples_per_cycle"] == 1000
    assert d["stride_m"] == pytest.approx(0.422793)
    assert d["min_static_margin_m"] == pytest.approx(0.029831, abs=2e-6)
    at = d["min_static_margin_at"]
    assert at == {
        "fraction": "1/6",
        "time_s": 2.0,
        "row": "0001",
        "row_number": 2,
        "side": "start",
        "feet_down": [1, 2, 3],
    }
    assert d["statically_stable"] is True and d["exact_at_events"] is True
    assert len(d["rows"]) == 8
    r = d["rows"][1]
    assert r["row"] == "0001" and r["start"] == "1/6" and r["end"] == "1/4"
    assert len(r["polygon_start_m"]) == 3
    assert d["body_speed_mps"] == pytest.approx(0.422793 / 11, abs=1e-6)


def test_default_machine_is_quadruped_and_forms_agree(
    capsys: pytest.CaptureFixture[str],
) -> None:
    by_name = run_json(capsys, "--gait", "crawl", "--machine", "quadruped")
    by_file = run_json(
        capsys,
        "--gait",
        "crawl",
        "--machine",
        str(ROOT / "machines" / "quadruped.json"),
    )
    by_matrix = run_json(
        capsys,
        "--matrix",
        "0000,0001,0000,0100,0000,0010,0000,1000",
        "--durations",
        "2,1,2,1,2,1,2,1",
    )
    by_formula = run_json(
        capsys, "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4"
    )
    for d in (by_file, by_matrix, by_formula):
        assert d["min_static_margin_m"] == by_name["min_static_margin_m"]
        assert d["rows"] == by_name["rows"]


def test_tau_scales_times(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "--gait", "crawl", "--tau", "6")
    assert d["tau_s"] == 6.0 and d["min_static_margin_at"]["time_s"] == 1.0
    assert d["body_speed_mps"] == pytest.approx(0.422793 / 5.5, abs=1e-6)


def test_samples_option(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "--gait", "crawl", "--samples", "0")
    assert d["samples_per_cycle"] == 0
    status, out, _ = run(capsys, "--gait", "crawl", "--samples", "-1", "--json")
    assert status == 2 and "--samples -1: give 0..100000" in json.loads(out)["error"]
    status, out, _ = run(capsys, "--gait", "crawl", "--samples", "100001", "--json")
    assert status == 2 and "--samples 100001" in json.loads(out)["error"]
    d = run_json(capsys, "--gait", "crawl", "--samples", "100000")
    assert d["samples_per_cycle"] == 100000


def test_table_output(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "--machine", "hexapod", "--gait", "hexapod_tripod")
    assert status == 0
    assert "least static margin +0.0771 m at 0 of the cycle" in out
    assert "exact (regular gait" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--gait", "gallop"], "--gait 'gallop': no catalog gait"),
        (["--machine", "hexapod", "--gait", "crawl"], "the gait has 4 legs"),
        (["--machine", "octopod", "--gait", "crawl"], "--machine octopod: cannot open"),
        (["--gait", "crawl", "--beta", "1/2"], "give one gait"),
        (["--matrix", "0001"], "--matrix needs --durations"),
        (["--durations", "1"], "--durations goes with --matrix"),
        (["--phi", "1/2"], "--phi goes with --beta"),
        ([], "give a gait"),
        (["--beta", "1/2,1/2", "--phi", "x"], "--phi: phi_2 'x' is not a number"),
        (["--gait", "crawl", "--tau", "0"], "--tau '0'"),
        (["--map", "m.gif"], "--map 'm.gif': unknown picture suffix"),
        (["--machine", "hexapod", "--map", "m.png"], "--map draws quadruped gaits"),
        (["--matrix", "0000", "--durations", "1"], "row 1 0000 equals row 1"),
        (["--matrix", "01,10", "--durations", "1,0"], "duration t_2 = 0 of row 2"),
        (["--beta", "3/2", "--phi", ""], "outside the open interval (0,1)"),
    ],
)
def test_errors(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str, tmp_path: Path
) -> None:
    status, out, err = run(capsys, *argv, "--json")
    assert status == 2
    assert message in json.loads(out)["error"]
    assert message in err


def _machine_file(tmp_path: Path, edit: Any) -> str:
    data = json.loads((ROOT / "machines" / "quadruped.json").read_text())
    edit(data)
    p = tmp_path / "m.json"
    p.write_text(json.dumps(data))
    return str(p)


def test_machine_file_errors_name_file_and_field(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = _machine_file(tmp_path, lambda d: d["hip"].pop("h1_rad"))
    status, out, _ = run(capsys, "--machine", path, "--gait", "crawl", "--json")
    assert status == 2
    assert json.loads(out)["error"] == f"{path}: field 'hip.h1_rad': missing"
    path = _machine_file(tmp_path, lambda d: d["legs"][2].update(hip_y_m="x"))
    status, out, _ = run(capsys, "--machine", path, "--gait", "crawl", "--json")
    assert (
        json.loads(out)["error"]
        == f"{path}: field 'legs[2].hip_y_m': expected a number"
    )
    bad = tmp_path / "bad.json"
    bad.write_text('{\n"legs": [,]\n}')
    status, out, _ = run(capsys, "--machine", str(bad), "--gait", "crawl", "--json")
    assert status == 2 and f"{bad}: line 2: not valid JSON" in json.loads(out)["error"]


def test_a_machine_file_changes_the_answer(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Hips 0.1 m wider on each side: the pace's margin is minus the half-width, 0.40 m."""

    def wider(d: dict[str, Any]) -> None:
        for leg in d["legs"]:
            leg["hip_y_m"] = math.copysign(0.40, leg["hip_y_m"])

    d = run_json(capsys, "--machine", _machine_file(tmp_path, wider), "--gait", "pace")
    assert d["min_static_margin_m"] == pytest.approx(-0.40)
    assert d["min_longitudinal_margin_m"] is None
    assert d["statically_stable"] is False


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", head[16:24])
    return w, h


def test_map_is_written(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(st, "MAP_GRID", 6)  # the real 60 x 60 grid is in the docs run
    out_file = tmp_path / "map.png"
    status, out, _ = run(capsys, "--map", str(out_file), "--dpi", "50")
    assert status == 0
    assert f"map written to {out_file} (6 x 6 grid" in out
    assert _png_size(out_file) == (18 * 50, 9 * 50)
    d = run_json(capsys, "--gait", "crawl", "--map", str(out_file))
    assert d["map"] == {"file": str(out_file), "grid": 6, "margin": "static"}
    assert d["min_static_margin_m"] == pytest.approx(0.029831, abs=2e-6)


def test_map_write_failure_is_an_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(st, "MAP_GRID", 2)
    target = tmp_path / "missing" / "map.png"
    status, out, _ = run(capsys, "--map", str(target), "--json")
    assert status == 2
    assert json.loads(out)["error"].startswith(f"cannot write map {str(target)!r}")
    assert not target.exists()


def test_json_follows_docs_json(capsys: pytest.CaptureFixture[str]) -> None:
    """Exact theory values stay exact (one element type per list), physical values are
    floats with the unit in the key, and every key docs/json.md lists is printed."""
    import re
    from fractions import Fraction

    d = run_json(capsys, "--gait", "pace", "--tau", "0.8")
    assert d["beta"] == ["1/2"] * 4 and d["phi"] == ["1/2", "0", "1/2"]
    assert d["tau_s"] == 0.8 and d["min_static_margin_at"]["time_s"] == 0.0
    assert d["durations"] == [1, 1]

    def walk(x: Any, key: str = "") -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, k)
        elif isinstance(x, list) and key not in ("polygon_start_m", "polygon_end_m"):
            for v in x:
                walk(v, key)
        elif isinstance(x, float):
            assert key.endswith(("_m", "_s", "_mps")), key

    walk(d)
    for key in ("beta", "phi", "durations"):
        xs = d[key]
        assert all(isinstance(x, int) for x in xs) or all(
            isinstance(x, str) for x in xs
        )
    assert isinstance(d["rows"][0]["end"], str) and Fraction(
        d["rows"][0]["end"]
    ) == Fraction(1, 2)
    doc = (ROOT / "docs" / "json.md").read_text(encoding="utf-8")
    line = next(
        ln for ln in doc.splitlines() if ln.startswith("| `theory stability` |")
    )
    listed = set(re.findall(r"`([a-z_0-9]+)`", line.split("|", 2)[2]))
    printed: set[str] = set()

    def keys(x: Any) -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                printed.add(k)
                keys(v)
        elif isinstance(x, list):
            for v in x:
                keys(v)

    keys(d)
    assert not listed - printed, sorted(listed - printed)
