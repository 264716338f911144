"""Pictures take their format from the file suffix (.png, .svg, .pdf), checked by the bytes
written: the PNG signature and the IHDR size, an ``<svg>`` root whose ``<text>`` elements hold
the labels, the ``%PDF-`` header.  Both picture writers: ``theory hildebrand --plot`` and
``diagram -o`` (locomata.pictures)."""

from __future__ import annotations

import json
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from locomata import cli, pictures

DATA = Path(__file__).resolve().parent.parent / "data"
CRAWL_TABLE = DATA / "footfall_crawl_jitter_chatter.csv"
SVG = "{http://www.w3.org/2000/svg}"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk, after checking the signature."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def svg_texts(data: bytes) -> list[str]:
    """The text of every ``<text>`` element, after checking the root is ``<svg>``."""
    root = ET.fromstring(data)
    assert root.tag == f"{SVG}svg"
    return ["".join(t.itertext()) for t in root.iter(f"{SVG}text")]


def hildebrand(capsys: pytest.CaptureFixture[str], path: Path, *extra: str) -> bytes:
    status, out, err = run(capsys, "theory", "hildebrand", "--plot", str(path), *extra)
    assert status == 0, err
    assert f"plot written to {path}" in out
    return path.read_bytes()


def diagram(capsys: pytest.CaptureFixture[str], path: Path, *extra: str) -> bytes:
    status, _, err = run(
        capsys, "diagram", str(CRAWL_TABLE), "-o", str(path), "--cycles", "2", *extra
    )
    assert status == 0, err
    return path.read_bytes()


# ---- theory hildebrand --plot --------------------------------------------------------------


def test_hildebrand_png_is_10_inches_at_the_default_120_dpi(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert png_size(hildebrand(capsys, tmp_path / "h.png")) == (1200, 1200)


def test_hildebrand_dpi_sets_the_png_pixel_size(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert png_size(hildebrand(capsys, tmp_path / "h.png", "--dpi", "50")) == (500, 500)


def test_hildebrand_svg_keeps_every_label_as_text_and_the_same_bytes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    data = hildebrand(capsys, tmp_path / "a.svg")
    texts = svg_texts(data)
    assert {str(n) for n in range(1, 45)} <= set(texts)  # the 44 gait numbers
    assert "duty factor beta (all legs)" in texts
    assert "Hildebrand phase h" in texts
    assert hildebrand(capsys, tmp_path / "b.svg") == data  # no date, fixed ids


def test_hildebrand_pdf_embeds_truetype_fonts_and_is_the_same_bytes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    data = hildebrand(capsys, tmp_path / "a.pdf")
    assert data[:5] == b"%PDF-"
    assert b"/FontFile2" in data  # pdf.fonttype 42
    assert data.rstrip().endswith(b"%%EOF")
    assert hildebrand(capsys, tmp_path / "b.pdf") == data  # no creation date


def test_the_suffix_is_matched_without_regard_to_case(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert png_size(hildebrand(capsys, tmp_path / "H.PNG", "--dpi", "20")) == (200, 200)


@pytest.mark.parametrize(
    ("name", "needle"),
    [
        ("h.jpg", "unknown picture suffix '.jpg'; use .png, .svg or .pdf"),
        ("h.Svgz", "unknown picture suffix '.Svgz'; use .png, .svg or .pdf"),
        ("h", "no file suffix to take the picture format from; use .png, .svg or .pdf"),
    ],
)
def test_hildebrand_refuses_another_suffix_and_writes_nothing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, needle: str
) -> None:
    path = tmp_path / name
    status, out, err = run(capsys, "theory", "hildebrand", "--plot", str(path))
    assert status == 2 and out == ""
    assert f"--plot '{path}'" in err and needle in err
    assert not path.exists()


@pytest.mark.parametrize(
    ("dpi", "needle"),
    [("9", "9 is outside 10..600"), ("601", "601 is outside"), ("x", "'x'")],
)
def test_a_dpi_outside_its_range_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, dpi: str, needle: str
) -> None:
    argv = ["theory", "hildebrand", "--plot", str(tmp_path / "h.png"), "--dpi", dpi]
    try:  # argparse's own error: exit status 2, returned or raised as SystemExit
        status = cli.main(argv)
    except SystemExit as exc:
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert "--dpi" in err and needle in err


def test_the_documented_dpi_defaults_are_the_parsers(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for argv, default in (
        (["theory", "hildebrand"], pictures.HILDEBRAND_DPI),
        (["diagram", "x.log", "-o", "x.png"], pictures.DIAGRAM_DPI),
    ):
        with pytest.raises(SystemExit):
            cli.main([*argv, "--help"])
        assert f"(default {default})" in " ".join(capsys.readouterr().out.split())
        assert cli.build_parser().parse_args(argv).dpi == default
    assert (pictures.HILDEBRAND_DPI, pictures.DIAGRAM_DPI) == (120, 110)


# ---- diagram -o ----------------------------------------------------------------------------


def test_diagram_png_is_15_by_5_6_inches_at_the_default_110_dpi(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert png_size(diagram(capsys, tmp_path / "d.png")) == (1650, 616)


def test_diagram_dpi_sets_the_png_pixel_size(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert png_size(diagram(capsys, tmp_path / "d.png", "--dpi", "50")) == (750, 280)


def test_diagram_svg_keeps_the_labels_as_text(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    texts = svg_texts(diagram(capsys, tmp_path / "d.svg"))
    assert {"leg 1 LF", "leg 2 RF", "leg 3 LH", "leg 4 RH"} <= set(texts)
    assert any(t.startswith("measured: beta 0.91") for t in texts)
    assert "Hildebrand's regions of regular symmetric gaits" in texts


def test_diagram_json_names_its_times_in_seconds(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # docs/json.md: measured times carry _s; the point is (mean beta, phi_3), fractions
    status, out, err = run(
        capsys, "diagram", str(CRAWL_TABLE), "-o", str(tmp_path / "d.svg"), "--json"
    )
    assert status == 0, err
    info = json.loads(out)
    assert "tau" not in info and info["tau_s"] == pytest.approx(1.2, abs=0.01)
    assert info["from_s"] < info["to_s"]
    assert all(0 < x < 1 for x in info["point"])
    status, out, _ = run(
        capsys, "diagram", str(CRAWL_TABLE), "-o", str(tmp_path / "d.svg")
    )
    assert status == 0 and f"tau {info['tau_s']:.3f} s" in out


def test_diagram_pdf_is_a_pdf(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert diagram(capsys, tmp_path / "d.pdf")[:5] == b"%PDF-"


@pytest.mark.parametrize("name", ["d.jpeg", "d"])
def test_diagram_refuses_another_suffix_before_analysing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str
) -> None:
    path = tmp_path / name
    # the input does not exist: the suffix is checked first, so the error is about -o
    status, _, err = run(
        capsys, "diagram", str(tmp_path / "missing.log"), "-o", str(path)
    )
    assert status == 2
    assert f"-o '{path}'" in err and ".png, .svg or .pdf" in err
    assert not path.exists()


# ---- the helper itself ---------------------------------------------------------------------


def test_picture_format_maps_each_suffix() -> None:
    assert [
        pictures.picture_format(f"a/b.{s}") for s in ("png", "svg", "pdf", "PDF")
    ] == [
        "png",
        "svg",
        "pdf",
        "pdf",
    ]
    with pytest.raises(
        pictures.PictureError, match=r"-o 'x\.gif': unknown picture suffix"
    ):
        pictures.picture_format("x.gif", "-o")


def test_importing_the_helper_loads_no_matplotlib() -> None:
    code = "import sys, locomata.pictures; print('matplotlib' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "False"
