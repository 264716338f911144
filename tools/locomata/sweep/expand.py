"""A study -> its runs: every sample x cell x grid combination, each a canonical host_sim argv,
the files it needs (written beside the run wherever it runs) and the hash of both.

Order: sample 0..N-1 (one pass when the study draws nothing), then cell by cell (each cell's
own combinations in file order), then the grid's cartesian product, the first key of [grid]
varying slowest.  The draws of a sample come from a generator seeded with the study seed,
the sample number and the key (``random.Random("SEED:SAMPLE:KEY")``): a sample's values do not
depend on how many samples the study has, nor on the other keys drawn.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import random
import re
from dataclasses import dataclass
from typing import Any

from locomata.sweep import SweepError
from locomata.sweep.spec import (
    REPEATABLE,
    Generator,
    Study,
    column_name,
    formula_gait,
    machine_legs,
    option_name,
)


@dataclass(frozen=True)
class Run:
    """One host_sim run of a study."""

    index: int
    sample: int | None
    cell: int | None
    #: the varied arguments, by result column
    columns: dict[str, Any]
    #: host_sim's arguments (without the program), canonical: options sorted by name,
    #: --inject in the order given, then --json --no-progress
    argv: tuple[str, ...]
    #: files the argv names (gait files, machine descriptions): name -> content
    files: dict[str, str]
    #: sha256 of the argv and the files (first 16 hex digits): the run's identity
    hash: str


def run_hash(argv: tuple[str, ...] | list[str], files: dict[str, str]) -> str:
    """The identity of a run: its canonical argv and the contents of its files (not the path
    of host_sim, not where it runs)."""
    text = json.dumps({"argv": list(argv), "files": files}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fmt(value: Any) -> str:
    """A value as host_sim reads it: integers as digits, floats by repr (shortest exact)."""
    if isinstance(value, bool):
        raise TypeError("a flag has no value text")
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _per_leg(values: list[Any], legs: int) -> str:
    return ",".join(f"{i + 1}:{fmt(v)}" for i, v in enumerate(values[:legs]))


def draw(gen: Generator, rng: random.Random) -> Any:
    """One draw of ``gen``: a number, a list of numbers (``legs``), a choice or a string."""
    if gen.kind == "uniform":

        def one() -> float:
            return round(rng.uniform(gen.lo, gen.hi), gen.digits)

        return one() if gen.legs is None else [one() for _ in range(gen.legs)]
    if gen.kind == "integer":
        lo, hi = int(gen.lo), int(gen.hi)
        return (
            rng.randint(lo, hi)
            if gen.legs is None
            else [rng.randint(lo, hi) for _ in range(gen.legs)]
        )
    if gen.kind == "choice":
        return gen.values[rng.randrange(len(gen.values))]
    got = {name: draw(g, rng) for name, g in gen.fields}

    def sub(m: re.Match[str]) -> str:
        v = got[m.group(1)]
        return ",".join(fmt(x) for x in v) if isinstance(v, list) else fmt(v)

    return re.sub(r"\{([a-z_][a-z0-9_]*)\}", sub, gen.text)


def sample_draws(study: Study, sample: int) -> dict[str, Any]:
    """The values sample ``sample`` draws, by key (per-leg draws as lists)."""
    return {
        key: draw(gen, random.Random(f"{study.seed}:{sample}:{key}"))
        for key, gen in study.draws.items()
    }


def _grid_combos(study: Study) -> list[dict[str, Any]]:
    keys = [k for k, _ in study.grid]
    return [
        dict(zip(keys, vals, strict=True))
        for vals in itertools.product(*(v for _, v in study.grid))
    ]


def _file_name(kind: str, text: str) -> str:
    return f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:16]}.json"


def expand(study: Study) -> list[Run]:
    """Every run of ``study``, in order (see the module docstring)."""
    grid = _grid_combos(study)
    cells: list[tuple[int | None, dict[str, Any]]] = (
        [(ci, opts) for ci, cell in enumerate(study.cells) for opts in cell]
        if study.cells
        else [(None, {})]
    )
    runs: list[Run] = []
    for sample in range(study.samples) if study.samples else [None]:
        drawn = sample_draws(study, sample) if sample is not None else {}
        for ci, cell_opts in cells:
            for combo in grid:
                opts = {**study.fixed, **cell_opts, **combo}
                runs.append(_make_run(study, len(runs), sample, ci, opts, cell_opts, combo, drawn))
    return runs


def _make_run(
    study: Study,
    index: int,
    sample: int | None,
    cell: int | None,
    opts: dict[str, Any],
    cell_opts: dict[str, Any],
    combo: dict[str, Any],
    drawn: dict[str, Any],
) -> Run:
    machine = str(opts.get("machine", "quadruped"))
    legs: int | None = None
    columns: dict[str, Any] = {}
    for k, v in {**cell_opts, **combo}.items():
        if k == "gait_formula":
            for f, x in v.items():
                columns[column_name(f"gait_formula.{f}")] = _formula_text(x)
        else:
            columns[k] = v
    for k, v in drawn.items():
        if isinstance(v, list):
            if legs is None:
                legs = machine_legs(machine, study)
            if len(v) < legs:
                raise SweepError(
                    f"{study.path}: random.{k}: legs = {len(v)} draws {len(v)} values, but "
                    f"machine {machine!r} (run {index}) has {legs} legs"
                )
            v = _per_leg(v, legs)
        opts[k] = v
        columns[k] = v
    files: dict[str, str] = {}
    pairs: list[tuple[str, list[str]]] = []
    for k, v in opts.items():
        if k == "gait_formula":
            _, text = formula_gait(v)
            name = _file_name("gait", text)
            files[name] = text
            pairs.append(("--gait-file", [name]))
        elif k in ("gait_file", "machine") and v in study.file_texts:
            text = study.file_texts[v]
            name = _file_name("gait" if k == "gait_file" else "machine", text)
            files[name] = text
            pairs.append((option_name(k), [name]))
        elif k in REPEATABLE:
            for spec in v:
                pairs.append((option_name(k), [spec]))
        elif isinstance(v, bool):
            if v:
                pairs.append((option_name(k), []))
        else:
            pairs.append((option_name(k), [fmt(v)]))
    if "time_every" not in opts:
        pairs.append(("--time-every", ["0"]))
    # sorted by option name; a stable sort keeps the --inject specs in the order given
    pairs.sort(key=lambda p: p[0])
    argv = (*(x for opt, vals in pairs for x in (opt, *vals)), "--json", "--no-progress")
    return Run(index, sample, cell, columns, argv, files, run_hash(argv, files))


def _formula_text(x: Any) -> Any:
    if isinstance(x, list):
        return ",".join(str(v) for v in x)
    return x
