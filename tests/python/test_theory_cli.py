"""``locomata theory``: exit codes, JSON keys, error messages."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from locomata.cli import main

CRAWL = "0000,0001,0000,0100,0000,0010,0000,1000"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["theory", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> Any:
    status, out, _ = run(capsys, *argv, "--json")
    assert status == 0
    return json.loads(out)


def test_convert_matrix_to_formula_gives_fig1b(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "convert", "--matrix", CRAWL, "--durations", "2,1,2,1,2,1,2,1")
    assert d["beta"] == ["11/12"] * 4
    assert d["phi"] == ["1/2", "3/4", "1/4"]
    assert d["tau"] == 12
    assert d["matrix"] == CRAWL.split(",")
    assert d["durations"] == [2, 1, 2, 1, 2, 1, 2, 1]


def test_convert_formula_without_tau_picks_smallest_whole_tau(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(
        capsys, "convert", "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4"
    )
    assert d["tau"] == 12
    assert d["matrix"] == CRAWL.split(",")
    assert d["durations"] == [2, 1, 2, 1, 2, 1, 2, 1]


def test_convert_formula_with_tau_24_doubles_durations(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(
        capsys,
        "convert",
        "--beta",
        "11/12,11/12,11/12,11/12",
        "--phi",
        "1/2,3/4,1/4",
        "--tau",
        "24",
    )
    assert d["durations"] == [4, 2, 4, 2, 4, 2, 4, 2]


def test_convert_table_mentions_the_formula(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        capsys, "convert", "--matrix", CRAWL, "--durations", "2,1,2,1,2,1,2,1"
    )
    assert status == 0
    assert "11/12, 11/12, 11/12, 11/12" in out
    assert "1/2, 3/4, 1/4" in out


def test_classify_crawl_json_has_every_key(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(
        capsys, "classify", "--matrix", CRAWL, "--durations", "2,1,2,1,2,1,2,1"
    )
    for key in (
        "matrix",
        "durations",
        "beta",
        "phi",
        "tau",
        "connected",
        "singular",
        "markov",
        "regularly_realizable",
        "symmetrically_realizable",
        "regular",
        "symmetric",
    ):
        assert key in d, key
    assert d["connected"] is True and d["singular"] is False and d["markov"] is False
    assert d["markov_witness"]["state"] == "0000"
    assert d["regular"] is True and d["symmetric"] is True
    assert d["regular_witness"]["objective_8"] == 0
    assert d["symmetric_witness"]["objective_13"] == 0
    assert d["tau"] == 12


def test_classify_eq9_has_no_regular_realization(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "classify", "--matrix", "01,11,00")
    assert d["regularly_realizable"] is False
    assert d["regular_witness"] is None
    assert d["markov"] is True
    assert d["markov_next"] == [["01", "11"], ["11", "00"], ["00", "01"]]
    assert "regular" not in d  # no durations given


def test_classify_trot_is_markov_with_successor(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, _ = run(capsys, "classify", "--matrix", "0110,1001")
    assert status == 0
    assert "0110 -> 1001" in out and "1001 -> 0110" in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["classify", "--matrix", "000,01"], "'01'"),
        (["classify", "--matrix", "0000,0001,0000,0001"], "leg 1 stays 0"),
        (
            ["classify", "--matrix", "0000,0001,0000,0001,0000,0010,0100,1000"],
            "leg 4 changes",
        ),
        (["classify", "--matrix", "00,02"], "'2'"),
        (["classify", "--matrix", "01,01,10"], "row 2"),
        (["convert", "--beta", "1,1/2", "--phi", "1/2"], "beta_1 = 1"),
        (["convert", "--beta", "1/2,1/2", "--phi", "1"], "phi_2 = 1"),
        (["convert", "--beta", "1/2,x/3", "--phi", "1/2"], "beta_2 'x/3'"),
        (["convert", "--beta", "1/2,1/0", "--phi", "1/2"], "'1/0'"),
        (["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau", "0"], "--tau '0'"),
        (
            ["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau=-6/5"],
            "--tau '-6/5'",
        ),
        (
            ["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau", "-1.2"],
            "--tau '-1.2'",
        ),
        (
            ["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau", "abc"],
            "--tau 'abc'",
        ),
        (
            ["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau", "1/0"],
            "--tau '1/0'",
        ),
        (["convert", "--beta", "1/2,1/2", "--phi", "1/2", "--tau", ""], "--tau ''"),
        (["convert", "--beta", "1/2,1/2", "--phi", "x"], "--phi: phi_2 'x'"),
        (
            ["convert", "--matrix", "01,10", "--durations", "1,y"],
            "--durations: duration t_2 'y'",
        ),
        (
            ["classify", "--matrix", "01,10", "--durations", "1/0,1"],
            "--durations: duration t_1",
        ),
        (["convert", "--matrix", "01,10", "--durations", "1,0"], "t_2 = 0"),
        (["convert", "--matrix", "01,10", "--durations", "1"], "1 durations"),
        (["convert"], "--matrix"),
        (["enumerate", "--legs", "9"], "--legs 9"),
        (["enumerate", "--legs", "6", "--connected"], "--count"),
        (["catalog", "no_such_gait"], "no_such_gait"),
    ],
)
def test_bad_input_exits_2_naming_the_value(
    capsys: pytest.CaptureFixture[str], argv: list[str], needle: str
) -> None:
    status, _, err = run(capsys, *argv)
    assert status == 2
    assert needle in err


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["convert"],
        ["classify"],
        ["enumerate"],
        ["hildebrand"],
        ["catalog"],
    ],
)
def test_help_everywhere(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["theory", *argv, "--help"])
    assert info.value.code == 0
    assert "usage:" in capsys.readouterr().out


def test_enumerate_count_k4_connected(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "enumerate", "--legs", "4", "--connected", "--count")
    assert d["count"] == 5040 == d["theorem5"]
    assert d["method"] == "enumeration"


def test_enumerate_lists_k2_connected(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "enumerate", "--legs", "2", "--connected")
    assert d["count"] == 6 == len(d["matrices"])
    assert ["00", "01", "00", "10"] in d["matrices"]
    status, out, _ = run(capsys, "enumerate", "--legs", "2", "--connected")
    assert status == 0 and out.count("\n") == 7


def test_enumerate_count_beyond_enumeration_uses_dp(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "enumerate", "--legs", "8", "--connected", "--count")
    assert d["count"] == d["theorem5"] == 1307674368000
    assert d["method"] == "dynamic programming"


def test_hildebrand_json_and_plot(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    png = tmp_path / "h.png"
    d = run_json(capsys, "hildebrand", "--plot", str(png))
    assert d["count"] == 44 and d["connected_count"] == 16
    assert len(d["gaits"]) == 44
    for g in d["gaits"]:
        assert {"matrix", "beta", "phi", "tau", "connected", "markov", "phi_3"} <= set(
            g
        )
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_hildebrand_plot_to_unwritable_path_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    status, _, err = run(
        capsys, "hildebrand", "--plot", str(tmp_path / "no" / "dir.png")
    )
    assert status == 2
    assert "dir.png" in err


def test_catalog_lists_the_first_five_in_firmware_order(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "catalog")
    names = [g["name"] for g in d["gaits"]]
    assert names[:5] == ["crawl", "trot", "slow_trot", "walk", "pace"]
    assert len(names) == 26  # 21 quadruped gaits, then the five hexapod gaits
    status, out, _ = run(capsys, "catalog")
    assert status == 0 and "crawl" in out


def test_catalog_table_shows_legs_and_legs_filters(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, _ = run(capsys, "catalog")
    header, *rows = out.splitlines()
    col = header.split().index("legs")
    legs = {r.split()[1]: int(r.split()[col]) for r in rows}
    assert legs["crawl"] == 4 and legs["hexapod_ripple"] == 6 and len(legs) == 26
    d = run_json(capsys, "catalog", "--legs", "6")
    assert [g["id"] for g in d["gaits"]] == [21, 22, 23, 24, 25]
    assert {g["legs"] for g in d["gaits"]} == {6}
    d = run_json(capsys, "catalog", "--legs", "4")
    assert [g["id"] for g in d["gaits"]] == list(range(21))
    status, out, _ = run(capsys, "catalog", "--legs", "6")
    assert status == 0 and "hexapod_tripod" in out and "crawl" not in out
    assert run_json(capsys, "catalog", "--legs", "5") == {"gaits": []}
    status, out, _ = run(capsys, "catalog", "--legs", "5")
    assert status == 0 and out == "no catalog gait has 5 legs\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--legs", "9"], "--legs 9: give 1..8 legs"),
        (["--legs", "0"], "--legs 0: give 1..8 legs"),
        (["walk", "--legs", "4"], "--legs filters the list"),
        (["--regenerate", "--legs", "4"], "--legs filters the list"),
    ],
)
def test_catalog_legs_errors_exit_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    status, _, err = run(capsys, "catalog", *argv)
    assert status == 2 and message in err


def test_hexapod_catalog_entries_are_what_convert_gives_for_their_formulas(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # The catalog's canonical matrices and smallest whole durations are exactly
    # `locomata theory convert --beta ... --phi ...` (without --tau) of their formulas.
    for g in run_json(capsys, "catalog", "--legs", "6")["gaits"]:
        c = run_json(
            capsys,
            "convert",
            "--beta",
            ",".join(g["beta"]),
            "--phi",
            ",".join(g["phi"]),
        )
        assert (c["matrix"], c["durations"], c["tau"]) == (
            g["matrix"],
            g["durations"],
            g["tau"],
        )
        assert c["smallest_whole_tau"] == g["tau"]


def test_catalog_single_entry(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, "catalog", "walk")
    assert d["markov"] is True and d["connected"] is True


# ---- convert --tau: any positive rational or decimal (Theorem 3's durations are real) ----

# beta_i = 3/4, phi = 1/2, 1/4, 3/4 by hand (time in fractions of tau, leg 1 lands at 0):
#   leg 1 lands 0,   lifts 3/4;   leg 2 lands 1/2, lifts 1/2 + 3/4 = 5/4 = 1/4 (mod 1);
#   leg 3 lands 1/4, lifts 1 = 0; leg 4 lands 3/4, lifts 3/2 = 1/2.
# Event instants {0, 1/4, 1/2, 3/4}: four rows of tau/4 each.  At instant 0 leg 3 is raised
# (its support is [1/4, 1)), the others down: 0010; at 1/4 leg 2 (support [1/2, 1/4 + 1)):
# 0100; at 1/2 leg 4: 0001; at 3/4 leg 1: 1000.  With tau = 6/5 every row lasts
# 6/5 / 4 = 3/10; the smallest whole tau is lcm(4, 2, 4, 4) = 4.
CRAWL34 = ["--beta", "3/4,3/4,3/4,3/4", "--phi", "1/2,1/4,3/4"]


@pytest.mark.parametrize("tau", ["6/5", "1.2", "12/10", "1.20"])
def test_convert_tau_six_fifths_gives_exact_durations_however_it_is_written(
    capsys: pytest.CaptureFixture[str], tau: str
) -> None:
    d = run_json(capsys, "convert", *CRAWL34, "--tau", tau)
    assert d == {
        "beta": ["3/4"] * 4,
        "phi": ["1/2", "1/4", "3/4"],
        "tau": "6/5",
        "matrix": ["0010", "0100", "0001", "1000"],
        "durations": ["3/10"] * 4,
        "smallest_whole_tau": 4,
    }


def test_convert_tau_6_5_and_1_2_print_the_same_bytes(
    capsys: pytest.CaptureFixture[str],
) -> None:
    texts = {}
    for mode, extra in (("", []), ("--json", ["--json"])):
        for tau in ("6/5", "1.2"):
            status, out, err = run(capsys, "convert", *CRAWL34, "--tau", tau, *extra)
            assert status == 0, err
            texts[mode, tau] = out
    assert texts["", "6/5"] == texts["", "1.2"]
    assert texts["--json", "6/5"] == texts["--json", "1.2"]
    assert texts["", "1.2"] == (
        "row  G     t\n"
        "  1  0010  3/10\n"
        "  2  0100  3/10\n"
        "  3  0001  3/10\n"
        "  4  1000  3/10\n"
        "tau = 6/5 (smallest whole: 4)\n"
    )


def test_convert_a_biologists_tau_of_1_102_s(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Fig. 1's crawl (beta 11/12, phi 1/2, 3/4, 1/4) has rows of 2/12 and 1/12 of tau
    # (t = 2,1,2,1,2,1,2,1 at tau = 12).  tau = 1.102 = 551/500, so the rows last
    # 2/12 * 551/500 = 551/3000 and 1/12 * 551/500 = 551/6000; they add up to
    # 4 * (1102 + 551)/6000 = 6612/6000 = 551/500.
    d = run_json(
        capsys, "convert", "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4",
        "--tau", "1.102",
    )  # fmt: skip
    assert d["tau"] == "551/500"
    assert d["matrix"] == CRAWL.split(",")
    assert d["durations"] == ["551/3000", "551/6000"] * 4
    assert d["smallest_whole_tau"] == 12
    status, out, _ = run(
        capsys, "convert", "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4",
        "--tau", "1.102",
    )  # fmt: skip
    assert status == 0
    assert "  2  0001  551/6000\n" in out
    assert out.endswith("tau = 551/500 (smallest whole: 12)\n")


def test_convert_a_whole_tau_written_as_a_decimal_gives_integer_durations(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "convert", *CRAWL34, "--tau", "8.0")
    assert d["tau"] == 8 and d["durations"] == [2, 2, 2, 2]


def test_convert_without_tau_is_the_smallest_whole_tau(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = run_json(capsys, "convert", *CRAWL34)
    assert d["tau"] == 4 == d["smallest_whole_tau"] and d["durations"] == [1, 1, 1, 1]


def test_convert_decimal_and_fraction_durations_give_the_formula_back(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # The rows of the 1.102 s crawl above, as decimals (0.2 and 0.1 of a 1.2 s cycle) and as
    # fractions: the same formula, tau exact.
    d = run_json(
        capsys,
        "convert",
        "--matrix",
        CRAWL,
        "--durations",
        "0.2,0.1,0.2,0.1,0.2,0.1,0.2,0.1",
    )
    assert d["tau"] == "6/5"
    assert d["beta"] == ["11/12"] * 4 and d["phi"] == ["1/2", "3/4", "1/4"]
    assert d["durations"] == ["1/5", "1/10"] * 4
    d = run_json(
        capsys,
        "convert",
        "--matrix",
        CRAWL,
        "--durations",
        ",".join(["551/3000", "551/6000"] * 4),
    )
    assert d["tau"] == "551/500" and d["beta"] == ["11/12"] * 4


def test_classify_takes_decimal_durations(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(
        capsys, "classify", "--matrix", CRAWL, "--durations", "0.2,0.1," * 3 + "0.2,0.1"
    )
    assert d["tau"] == "6/5" and d["durations"] == ["1/5", "1/10"] * 4
    assert d["regular"] is True and d["symmetric"] is True


def test_the_tau_example_in_docs_theory_md_is_what_convert_prints(
    capsys: pytest.CaptureFixture[str],
) -> None:
    doc = (Path(__file__).resolve().parents[2] / "docs" / "theory.md").read_text(
        "utf-8"
    )
    command = "$ locomata theory convert --beta 11/12,11/12,11/12,11/12 --phi 1/2,3/4,1/4 --tau 1.102\n"
    shown = doc.split(command, 1)[1].split("```", 1)[0]
    argv = command.split()[3:]
    status, out, _ = run(capsys, *argv)
    assert status == 0 and out == shown


def test_convert_tau_24_0_is_whole(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(
        capsys, "convert", "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4",
        "--tau", "24.0",
    )  # fmt: skip
    assert d["tau"] == 24 and d["durations"] == [4, 2, 4, 2, 4, 2, 4, 2]


def test_beta_and_phi_take_decimals_exactly(capsys: pytest.CaptureFixture[str]) -> None:
    decimal = run_json(
        capsys, "convert", "--beta", "0.75,0.75,0.75,0.75", "--phi", "0.5,0.25,0.75",
        "--tau", "1.2",
    )  # fmt: skip
    fraction = run_json(capsys, "convert", *CRAWL34, "--tau", "6/5")
    assert decimal == fraction
    # 0.1 is 1/10 exactly (not the binary float 0.1000000000000000055...)
    d = run_json(capsys, "convert", "--beta", "0.9,0.9", "--phi", "0.5")
    assert d["beta"] == ["9/10", "9/10"] and d["smallest_whole_tau"] == 10
