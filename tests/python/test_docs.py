"""Every command-line example in README.md and docs/*.md still runs and prints what the doc shows.

The examples and their convention (``$ `` lines, ``[exit N]``, ``...`` and ``…`` wildcards,
``<!-- doc-example: ... -->`` directives) are described in scripts/gen_docs.py and
docs/building.md; the same script rewrites the outputs when they change
(``.venv/bin/python scripts/gen_docs.py``, then review the diff).  One test per block, named
after the doc file and line; a failure shows the difference line by line with the doc's line
numbers.  Examples that run host_sim build it first (``make sim``, a no-op when up to date).
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]


def _load() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "gen_docs", ROOT / "scripts" / "gen_docs.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["gen_docs"] = module
    spec.loader.exec_module(module)
    return module


gen_docs = _load()


def _collect() -> tuple[list[Any], list[str]]:
    blocks: list[Any] = []
    errors: list[str] = []
    for f in gen_docs.doc_files():
        try:
            blocks += gen_docs.parse(f)
        except gen_docs.DocError as e:
            errors.append(str(e))
    return blocks, errors


BLOCKS, PARSE_ERRORS = _collect()


@pytest.fixture(scope="module")
def runner() -> Iterator[Any]:
    r = gen_docs.Runner()
    yield r
    r.close()


def test_the_docs_have_examples_and_every_command_block_is_marked() -> None:
    # parse() raises for an unmarked `sh` block or a bad directive; the message names the line.
    assert not PARSE_ERRORS, "\n".join(PARSE_ERRORS)
    kinds = [b.kind for b in BLOCKS]
    assert kinds.count("example") >= 10
    assert "run" in kinds and "skip" in kinds
    for b in BLOCKS:
        if b.kind == "skip":
            assert b.reason, b.where


@pytest.mark.parametrize(
    "block", [b for b in BLOCKS if b.kind != "skip"], ids=lambda b: b.where
)
def test_example(block: Any, runner: Any) -> None:
    reason = gen_docs.skipped_here(block)
    if reason:
        pytest.skip(reason)
    text = " ".join([*block.setup, *(c.cmd for c in block.commands)])
    if "host_sim" in text:
        built()
    _, problems = gen_docs.check_block(runner, block)
    if problems:
        pytest.fail(
            "\n\n".join(problems)
            + "\n\nIf the program is right and the doc is stale: .venv/bin/python "
            "scripts/gen_docs.py rewrites the outputs (then review the diff).",
            pytrace=False,
        )


def test_every_figures_marker_is_followed_by_a_table() -> None:
    tables = [t for f in gen_docs.doc_files() for t in gen_docs.figure_tables(f)]
    assert tables, (
        "docs/firmware.md's benchmark tables carry <!-- figures: ... --> markers"
    )
    for t in tables:
        lines = t.path.read_text(encoding="utf-8").split("\n")
        first, end = gen_docs.table_after(lines, t.line)
        assert end - first >= 3, (
            f"{gen_docs.rel(t.path)}:{t.line}: no table after the marker"
        )


def test_a_figures_table_is_taken_from_under_its_heading(tmp_path: Path) -> None:
    text = "### Other\n\n| a |\n|---|\n| 1 |\n\n### Sizes (M0)\n\n| b |\n|---|\n| 2 |\n"
    assert gen_docs.source_table(text, "Sizes", "x") == ["| b |", "|---|", "| 2 |"]
    with pytest.raises(
        gen_docs.DocError, match="no table under a heading with 'Speed'"
    ):
        gen_docs.source_table(text, "Speed", "x")


# The checker itself: what it accepts and what it rejects.


def _doc(tmp_path: Path, text: str) -> list[Any]:
    p = tmp_path / "x.md"
    p.write_text(text, encoding="utf-8")
    blocks: list[Any] = gen_docs.parse(p)
    return blocks


def test_an_indented_example_is_split_into_commands_outputs_and_exit_statuses(
    tmp_path: Path,
) -> None:
    (b,) = _doc(
        tmp_path, "Text:\n\n    $ echo a\n    a\n    $ false\n    [exit 1]\n\nMore.\n"
    )
    assert b.kind == "example" and b.line == 3
    assert [(c.cmd, c.expected, c.exit, c.line) for c in b.commands] == [
        ("echo a", ["a"], 0, 3),
        ("false", [], 1, 5),
    ]


def test_an_unmarked_sh_block_without_dollar_lines_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(gen_docs.DocError, match=r"x\.md:1: .*doc-example: run"):
        _doc(tmp_path, "```sh\nmake test\n```\n")
    (b,) = _doc(
        tmp_path, "<!-- doc-example: skip (takes minutes) -->\n```sh\nmake test\n```\n"
    )
    assert (b.kind, b.reason) == ("skip", "takes minutes")
    with pytest.raises(gen_docs.DocError, match="needs a reason"):
        _doc(tmp_path, "<!-- doc-example: skip -->\n```sh\nmake test\n```\n")
    with pytest.raises(gen_docs.DocError, match="unknown doc-example option 'loud=1'"):
        _doc(tmp_path, "<!-- doc-example: loud=1 -->\n```sh\nmake test\n```\n")


def test_wildcards_noisy_labels_and_elided_lines() -> None:
    m = gen_docs.lines_match
    assert m(["a", "...", "z"], ["a", "b", "c", "z"], [])
    assert m(["a", "...", "z"], ["a", "z"], [])
    assert not m(["a", "...", "z"], ["a", "b"], [])
    assert m(["took \u2026 s, done"], ["took 0.25 s, done"], [])
    assert not m(["took \u2026 s, done"], ["took 0.25 s, failed"], [])
    assert m(["  time     0.7 s wall"], ["  time     0.9 s wall"], ["time"])
    assert not m(["  time     0.7 s wall"], ["  time     0.9 s wall"], [])
    assert not m(["  time share  ODE 96 %"], ["  time share  ODE 95 %"], ["time"])


def test_json_patterns_compare_the_members_shown() -> None:
    p = gen_docs.parse_json_pattern('{"a": 1, "b": [1, 2, ...], ...}')
    ok = gen_docs.json_matches
    assert ok(p, {"a": 1, "b": [1, 2, 3], "c": 0}, [])
    assert not ok(p, {"a": 2, "b": [1, 2, 3]}, [])
    assert not ok(p, {"a": 1, "b": [1]}, [])
    assert ok(p, {"a": 5, "b": [1, 2]}, ["a"])
    exact = gen_docs.parse_json_pattern('{"a": true}')
    assert not ok(exact, {"a": True, "extra": 1}, [])
    assert not ok(exact, {"a": 1}, [])


def test_the_generator_keeps_matching_lines_and_renamed_keys() -> None:
    regen = gen_docs.regenerate_lines
    assert regen(["x \u2026", "b"], ["x 1", "c"], []) == ["x \u2026", "c"]
    assert regen(["a", "...", "y 1"], ["a", "q", "y 2"], []) == ["a", "...", "y 2"]
    p = gen_docs.parse_json_pattern('{"tau": 1.0, "beta": [0.5, ...], ...}')
    filled = gen_docs.fill_json(p, {"tau_s": 2.0, "beta": [0.25, 0.75], "phi": []}, [])
    assert gen_docs.render_json(filled) == ['{"tau_s": 2.0, "beta": [0.25, ...], ...}']


def test_a_mismatch_names_the_doc_file_and_line(tmp_path: Path) -> None:
    (b,) = _doc(tmp_path, "Intro.\n\n    $ printf 'one\\ntwo\\n'\n    one\n    three\n")
    r = gen_docs.Runner(tmp_path / "work")
    _, problems = gen_docs.check_block(r, b)
    assert len(problems) == 1
    assert "x.md:3: `printf 'one\\ntwo\\n'` prints something else" in problems[0]
    assert (
        "- three  [" in problems[0]
        and "x.md:5]" in problems[0]
        and "+ two" in problems[0]
    )


def test_a_noisy_label_that_labels_nothing_is_reported(tmp_path: Path) -> None:
    (b,) = _doc(
        tmp_path,
        "<!-- doc-example: noisy=wall -->\n\n    $ echo 'time  1 s'\n    time  1 s\n",
    )
    r = gen_docs.Runner(tmp_path / "work")
    _, problems = gen_docs.check_block(r, b)
    assert len(problems) == 1 and "noisy='wall' labels no line" in problems[0]
