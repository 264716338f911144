"""bench/fault_sweep_doc.py: docs/safety.md's sweep tables from a sweep's JSON records."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from bench import fault_sweep_doc as fsd


def run(
    controller: str,
    spec: str,
    outcome: str,
    fault: str | None,
    leg: int,
    detect: float | None,
    margin: float,
) -> dict[str, Any]:
    return {
        "controller": controller,
        "spec": spec,
        "outcome": outcome,
        "first_fault": None
        if fault is None
        else {"name": fault, "node": 0, "leg": leg},
        "detect_s": detect,
        "min_margin_to_safe_m": margin,
        "fell_s": None,
    }


RUNS = [
    run(
        "sync", "stuck:leg=1,signal=h1,value=0@8", "safe", "hip_angle", 1, 0.002, 0.0553
    ),
    run("sync", "stuck:leg=2,signal=h1,value=0@8", "walks", None, 0, None, 0.0221),
    run(
        "async",
        "stuck:leg=1,signal=h1,value=0@8",
        "fault",
        "knee_timeout",
        1,
        4.756,
        -0.0031,
    ),
    run("sync", "silent:node=leg3@8", "safe", "feedback_timeout", 3, 0.094, 0.0626),
]


def sweep(tmp_path: Path) -> Path:
    f = tmp_path / "fault-sweep.json"
    f.write_text(json.dumps({"machine": "quadruped", "legs": 4, "runs": RUNS}))
    return f


def test_the_three_tables_say_each_run_in_the_docs_words(tmp_path: Path) -> None:
    t = fsd.tables(sweep(tmp_path))
    # summary: counts per controller, and the least margin with the run that gave it
    assert (
        "| sync | 3 | 0 | 0 | 2 | 0 | 1 | 0 | 0 | +22 mm (`stuck:leg=2,signal=h1,"
        in t["summary"]
    )
    assert "| async | 1 | 0 | 0 | 0 | 1 | 0 | 0 | 1 | −3 mm (" in t["summary"]
    # stuck: legs by the machine's names (machines/quadruped.json), delay and margin
    row = next(
        line for line in t["stuck"].splitlines() if line.startswith("| h1 = 0 |")
    )
    sync, asyn = row.split(" | ")[1:3]
    assert sync == "LF: hip_angle 0.00 s, +55 mm<br>RF: walks on, +22 mm"
    assert asyn.rstrip(" |") == "LF: knee_timeout 4.76 s, not safe, −3 mm"
    # other injections: the leg the fault names in brackets
    assert (
        "| `silent:node=leg3@8` | feedback_timeout (LH) 0.09 s, +63 mm |" in t["other"]
    )


def test_rewrite_replaces_only_the_tables_after_a_comment_naming_the_json(
    tmp_path: Path,
) -> None:
    f = sweep(tmp_path)
    doc = tmp_path / "safety.md"
    doc.write_text(
        "text\n<!-- from: make fault-sweep, build/fault-sweep.json -->\n"
        "| stuck | sync |\n| --- | --- |\n| h1 = 0 | old |\n\nafter\n"
        "<!-- from: build/other.json -->\n| stuck | sync |\n| --- | --- |\n| kept | x |\n"
    )
    assert fsd.rewrite(doc, f, fsd.tables(f)) == 1
    text = doc.read_text()
    assert "| h1 = 0 | old |" not in text and "LF: hip_angle 0.00 s, +55 mm" in text
    assert "| kept | x |" in text and text.startswith("text\n") and "\nafter\n" in text


def test_a_missing_json_is_an_error_naming_it(tmp_path: Path, capsys: Any) -> None:
    assert fsd.main([str(tmp_path / "none.json")]) == 1
    assert "none.json: no such file" in capsys.readouterr().err
