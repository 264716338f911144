"""locomata diagram: Hildebrand's gait diagram and the (beta, phi) square, PNG and SVG."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from locomata import cli, footfall

from tests.python import gaitgen

DATA = Path(__file__).resolve().parent.parent / "data"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_the_crawl_diagram_is_written_with_its_point_on_the_square(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    out = tmp_path / f"crawl{suffix}"
    status, text, err = run(
        capsys,
        "diagram",
        str(DATA / "footfall_crawl_jitter_chatter.csv"),
        "-o",
        str(out),
        "--json",
        "--cycles",
        "3",
    )
    assert status == 0, err
    info = json.loads(text)
    assert info["cycles_drawn"] == 3
    assert info["name"] == "crawl"
    assert info["matrix"] == list(gaitgen.CRAWL)
    # A quadruped keeps leg 1 at the top (--leg-order auto = numbers for four legs).
    assert info["legs_top_to_bottom"] == ["LF", "RF", "LH", "RH"]
    # Fig. 1: beta = 11/12, phi_3 = 3/4, within the table's 2 ms jitter.
    assert info["point"] == pytest.approx([11 / 12, 0.75], abs=0.005)
    assert info["to_s"] - info["from_s"] == pytest.approx(3 * 1.2, abs=0.02)
    data = out.read_bytes()
    if suffix == ".png":
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    else:
        assert b"<svg" in data[:400] and b"Hildebrand" in data


def test_a_two_legged_gait_is_drawn_without_the_quadruped_square(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ts = gaitgen.unroll(("01", "10"), [0.3, 0.3], 5, start_s=0.1)
    table = tmp_path / "biped.csv"
    footfall.write_footfall(table, gaitgen.footfall_rows(ts))
    out = tmp_path / "biped.png"
    status, text, err = run(capsys, "diagram", str(table), "-o", str(out), "--json")
    assert status == 0, err
    info = json.loads(text)
    assert info["point"] is None and info["matrix"] == ["01", "10"]
    assert out.stat().st_size > 5000


def test_the_text_summary_names_the_picture(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "c.svg"
    status, text, _ = run(
        capsys, "diagram", str(DATA / "crawl_small.log"), "-o", str(out)
    )
    assert status == 0
    assert text.startswith(f"wrote {out}: 2 cycles")
    assert "(beta, phi_3) = (0.917, 0.750)" in text


def test_a_picture_format_other_than_png_or_svg_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, _, err = run(
        capsys, "diagram", str(DATA / "crawl_small.log"), "-o", str(tmp_path / "x.jpg")
    )
    assert status == 2 and "'.jpg'; use .png, .svg or .pdf" in err


def test_no_complete_cycle_means_no_picture(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ts = gaitgen.unroll(gaitgen.CRAWL, [0.2, 0.1] * 4, 1, start_s=0.3)
    table = tmp_path / "one.csv"
    footfall.write_footfall(table, gaitgen.footfall_rows(ts[:-1]))
    out = tmp_path / "none.png"
    status, _, err = run(capsys, "diagram", str(table), "-o", str(out))
    assert status == 1 and "no complete gait cycle" in err
    assert not out.exists()


def test_a_malformed_input_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.log"
    bad.write_text("(1.000000) vcan0 181#2001000000000000\nnot a frame\n")
    status, _, err = run(capsys, "diagram", str(bad), "-o", str(tmp_path / "x.png"))
    assert status == 2 and f"{bad}, line 2" in err
