"""The theory commands' JSON follows docs/json.md: exact values are integers when whole and
"p/q" strings in lowest terms otherwise, one element type per list, no unit suffixes, no
floats; and the keys docs/json.md lists for each theory command are the ones printed."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from locomata.cli import main

DOC = Path(__file__).resolve().parents[2] / "docs" / "json.md"
CRAWL = "0000,0001,0000,0100,0000,0010,0000,1000"

#: Keys holding exact numbers (docs/json.md, "exact theory quantities").
EXACT = {
    "tau",
    "durations",
    "canonical_durations",
    "normalized",
    "min_duration",
    "objective_8",
    "objective_13",
    "beta",
    "phi",
    "phi_3",
    "hildebrand_phase",
    "smallest_whole_tau",
}
UNIT_SUFFIXES = ("_s", "_m", "_mps", "_hz", "_bps")

RUNS: dict[str, list[str]] = {
    "convert --matrix --durations": ["convert", "--matrix", CRAWL, "--durations", "0.2,0.1" + ",0.2,0.1" * 3],
    "convert --beta --phi [--tau]": [
        "convert", "--beta", "11/12,11/12,11/12,11/12", "--phi", "1/2,3/4,1/4", "--tau", "1.102",
    ],
    "convert --beta --phi": ["convert", "--beta", "3/4,3/4,3/4,3/4", "--phi", "1/2,1/4,3/4"],
    "classify": ["classify", "--matrix", CRAWL, "--durations", "2,1,2,1,2,1,2,1"],
    "classify (matrix only)": ["classify", "--matrix", "0000,0011,0000,1100"],
    "hildebrand": ["hildebrand"],
    "catalog [NAME]": ["catalog"],
    "catalog pace": ["catalog", "pace"],
    "enumerate": ["enumerate", "--legs", "2", "--connected"],
}  # fmt: skip


def theory_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> Any:
    status = main(["theory", *argv, "--json"])
    out, err = capsys.readouterr()
    assert status == 0, err
    return json.loads(out)


def items(doc: Any, path: str = "") -> Iterator[tuple[str, str, Any]]:
    """(path, key, value) of every key of every object in ``doc``."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield f"{path}.{k}", k, v
            yield from items(v, f"{path}.{k}")
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from items(v, f"{path}[{i}]")


def check_exact(where: str, v: Any) -> None:
    """One exact number: an int (whole) or a "p/q" string with q > 1 in lowest terms."""
    assert not isinstance(v, bool), f"{where}: {v!r} is a boolean"
    if isinstance(v, int):
        return
    assert isinstance(v, str) and re.fullmatch(r"-?\d+/\d+", v), f"{where}: {v!r}"
    f = Fraction(v)
    assert f.denominator > 1 and str(f) == v, (
        f"{where}: {v!r} is whole or not in lowest terms"
    )
    return str


def check_exact_list(where: str, xs: list[Any]) -> None:
    """A list of exact numbers: all integers when every element is whole, otherwise all
    strings in lowest terms ("0", "1/2"), at least one of them not whole."""
    if all(isinstance(x, int) and not isinstance(x, bool) for x in xs):
        return
    assert all(isinstance(x, str) for x in xs), (
        f"{where}: mixed integers and strings {xs!r}"
    )
    for i, x in enumerate(xs):
        assert re.fullmatch(r"-?\d+(/\d+)?", x) and str(Fraction(x)) == x, (
            f"{where}[{i}]: {x!r}"
        )
    assert any(Fraction(x).denominator > 1 for x in xs), (
        f"{where}: whole numbers as strings"
    )


def floats(doc: Any) -> Iterator[float]:
    if isinstance(doc, float):
        yield doc
    elif isinstance(doc, dict):
        for v in doc.values():
            yield from floats(v)
    elif isinstance(doc, list):
        for v in doc:
            yield from floats(v)


@pytest.mark.parametrize("name", list(RUNS))
def test_theory_json_follows_the_convention(
    capsys: pytest.CaptureFixture[str], name: str
) -> None:
    doc = theory_json(capsys, RUNS[name])
    assert list(floats(doc)) == []  # exact: no float anywhere
    seen = 0
    for where, key, value in items(doc):
        assert not key.endswith(UNIT_SUFFIXES), f"{where}: theory keys carry no unit"
        assert "pct" not in key and "percent" not in key, where
        if key not in EXACT or value is None:
            continue
        seen += 1
        if isinstance(value, list):
            check_exact_list(where, value)
        else:
            check_exact(where, value)
    assert seen > 0 or name == "enumerate"


def test_whole_and_non_whole_values_are_spelled_as_documented(
    capsys: pytest.CaptureFixture[str],
) -> None:
    d = theory_json(capsys, RUNS["convert --beta --phi [--tau]"])
    assert d["tau"] == "551/500" and d["smallest_whole_tau"] == 12
    assert d["durations"] == ["551/3000", "551/6000"] * 4
    d = theory_json(capsys, RUNS["classify"])
    assert d["tau"] == 12 and d["durations"] == [
        2,
        1,
        2,
        1,
        2,
        1,
        2,
        1,
    ]  # was "12", ["2", ...]
    assert d["regular_witness"]["normalized"] == [1] * 8  # was ["1", ...]
    assert d["symmetric_witness"]["normalized"] == ["1/8"] * 8
    assert d["symmetric_witness"]["min_duration"] == "1/8"
    assert d["regular_witness"]["objective_8"] == 0
    pace = theory_json(capsys, RUNS["catalog pace"])
    assert pace["tau"] == 2 and pace["phi"] == ["1/2", "0", "1/2"]  # one type per list
    h = theory_json(capsys, ["hildebrand"])["gaits"]
    assert all(isinstance(g["tau"], int) for g in h)
    assert {g["phi_3"] for g in h} >= {0, "1/2"}


def doc_keys(command: str) -> set[str]:
    """The keys docs/json.md lists for a theory command (the row's backticked words)."""
    for line in DOC.read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 2 and cells[1] == f"`theory {command}`":
            return set(re.findall(r"`([a-z_0-9]+)`", "|".join(cells[2:])))
    raise AssertionError(f"docs/json.md has no row for theory {command}")


@pytest.mark.parametrize(
    ("command", "run"),
    [
        ("convert --matrix --durations", "convert --matrix --durations"),
        ("convert --beta --phi [--tau]", "convert --beta --phi [--tau]"),
        ("classify", "classify"),
        ("hildebrand", "hildebrand"),
        ("catalog [NAME]", "catalog pace"),
        ("enumerate", "enumerate"),
    ],
)
def test_the_documented_keys_are_printed(
    capsys: pytest.CaptureFixture[str], command: str, run: str
) -> None:
    printed = {key for _, key, _ in items(theory_json(capsys, RUNS[run]))}
    if command == "enumerate":
        printed |= {"theorem5", "count", "method"}  # with --connected / --count
        assert {"legs", "connected_only", "matrices"} <= printed
    missing = doc_keys(command) - printed
    assert not missing, f"docs/json.md lists {sorted(missing)} for theory {command}"
