"""A study file (TOML, docs/studies.md): read and checked, every error naming the file, the
key and the value.

Sections::

    [study]   name, description, seed (of the random samples), keep (summary keys),
              host_sim (the program), timeout_s (of one run)
    [fixed]   host_sim options of every run: TOML key -> option (``cycle_time`` ->
              ``--cycle-time``), ``inject`` a string or a list (repeated --inject)
    [grid]    options to vary: each a list of values; the runs are the cartesian product
    [[cells]] explicit combinations (each a table of options; a list inside a cell is a grid
              within the cell); every cell is crossed with the grid
    [random]  samples = N and generators: each sample draws every generator once (from the
              study seed, the sample number and the key) and is crossed with cells x grid
    [[plot]]  heatmaps and success maps drawn after the sweep

Special keys (anywhere an option goes): ``gait`` (catalog name), ``gait_file`` (a file; its
content travels with the run), ``gait_formula`` (beta, phi or phi_3: a gait file made with
locomata.theory), ``machine`` (a built-in name or a file, whose content travels too).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import tomllib
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cache
from pathlib import Path
from typing import Any

from locomata.sweep import SweepError

ROOT = Path(__file__).resolve().parents[3]
#: host_sim when neither the study nor --host-sim names another: the repository's, absolute.
DEFAULT_HOST_SIM = ROOT / "host_sim" / "host_sim"
#: Summary keys kept when the study gives no ``keep``.
DEFAULT_KEEP: tuple[str, ...] = (
    "distance_m",
    "mean_speed_mps",
    "fell",
    "observed_matches_commanded",
    "faults_walking",
    "min_stability_margin_m",
    "cycles",
)
DEFAULT_TIMEOUT_S = 600.0
#: Options the sweep sets itself or that make no sense in a study (files written beside the
#: run, a real bus, the wall clock, listing).
FORBIDDEN = {
    "json": "the sweep adds --json itself",
    "no_progress": "the sweep adds --no-progress itself",
    "log": "a run's files are not kept (its summary is the result)",
    "trace": "a run's files are not kept (its summary is the result)",
    "can": "runs use the in-process bus",
    "role": "runs use the in-process bus",
    "realtime": "runs go as fast as possible",
    "list_gaits": "not a run",
    "help": "not a run",
}
#: Options that may be given more than once.
REPEATABLE = frozenset({"inject"})
#: Keys that are not host_sim options.
SPECIAL = frozenset({"gait_formula"})
GAIT_KEYS = ("gait", "gait_file", "gait_formula")
#: Columns every result row has; no kept summary key may take their names.
RESERVED_COLUMNS = (
    "run",
    "hash",
    "status",
    "exit_status",
    "error",
    "sample",
    "cell",
    "argv",
    "worker",
    "elapsed_s",
)
BUILTIN_MACHINES = ("quadruped", "hexapod")
AGGREGATES = ("mean", "median", "min", "max", "sum", "count", "std")
PLOT_KINDS = ("heatmap", "success")
FORMULA_FIELDS = ("beta", "phi", "phi_3")

Scalar = str | int | float | bool


@dataclass(frozen=True)
class Generator:
    """One random generator of [random]: ``uniform`` (floats rounded to ``digits`` decimals),
    ``integer`` (inclusive bounds), ``choice`` (one of the values) or ``template`` (a string
    with ``{field}`` places, each drawn by its own generator).  With ``legs`` the uniform and
    integer kinds draw one value per leg (host_sim's ``LEG:S,...`` form, legs 1..k of the
    run's machine)."""

    kind: str
    lo: float = 0.0
    hi: float = 0.0
    digits: int = 4
    legs: int | None = None
    values: tuple[Any, ...] = ()
    text: str = ""
    fields: tuple[tuple[str, Generator], ...] = ()


@dataclass(frozen=True)
class PlotSpec:
    kind: str
    x: str
    y: str
    key: str | None
    aggregate: str
    condition: str | None
    where: str | None
    file: str
    title: str | None = None


@dataclass
class Study:
    path: Path
    name: str
    description: str
    seed: int
    keep: tuple[str, ...]
    host_sim: Path
    timeout_s: float
    #: option key -> value (a Formula dict for gait_formula; a list for inject)
    fixed: dict[str, Any]
    #: the grid's axes in file order: (key, alternatives); gait_formula's fields are axes too
    grid: list[tuple[str, list[Any]]]
    #: every cell expanded to its own list of option tables
    cells: list[list[dict[str, Any]]]
    samples: int
    draws: dict[str, Generator]
    plots: list[PlotSpec] = field(default_factory=list)
    #: contents of the files the runs need, by the path given in the study
    file_texts: dict[str, str] = field(default_factory=dict)

    def varied_columns(self) -> list[str]:
        """The argument columns of a result row: the varied keys, in file order."""
        cols: list[str] = []

        def add(key: str, values: list[Any]) -> None:
            if key == "gait_formula":  # one column per formula field given
                names = [f"gait_formula.{f}" for f in FORMULA_FIELDS if any(f in v for v in values)]
            else:
                names = [key]
            for n in names:
                name = column_name(n)
                if name not in cols:
                    cols.append(name)

        for cell in self.cells:
            for opts in cell:
                for k, v in opts.items():
                    add(k, [v])
        for k, alts in self.grid:
            add(k, alts)
        for k in self.draws:
            add(k, [])
        return cols

    def columns(self) -> list[str]:
        """Every column of a result row, in table order."""
        cols = ["run", "hash", "status", "exit_status", "error"]
        if self.samples:
            cols.append("sample")
        if self.cells:
            cols.append("cell")
        cols += self.varied_columns()
        cols += list(self.keep)
        cols += ["argv", "worker", "elapsed_s"]
        return cols


def column_name(key: str) -> str:
    """The result column of an option key: the key itself; gait_formula's fields are
    ``gait_formula.beta`` internally and ``gait_beta`` in the table."""
    if key.startswith("gait_formula."):
        return "gait_" + key.split(".", 1)[1]
    return key


def option_name(key: str) -> str:
    """TOML key -> host_sim option: ``cycle_time`` -> ``--cycle-time``."""
    return "--" + key.replace("_", "-")


@cache
def host_sim_options(host_sim: Path) -> dict[str, bool] | None:
    """The options ``host_sim --help`` lists, each with whether it takes a value; None when
    the program cannot be run here (a study for remote workers only)."""
    try:
        done = subprocess.run(
            [str(host_sim), "--help"], capture_output=True, text=True, timeout=30, check=False
        )
    except OSError:
        return None
    text = done.stdout + done.stderr
    found: dict[str, bool] = {}
    for m in re.finditer(r"^\s{1,4}(?:-\w, )?--([a-z][a-z0-9-]*)( [A-Z])?", text, re.M):
        found[m.group(1).replace("-", "_")] = m.group(2) is not None
    return found or None


@cache
def probe_option(host_sim: Path, key: str) -> bool | None:
    """Whether host_sim takes ``--KEY`` although --help does not list it (``--iterations``):
    ``host_sim --KEY --help`` names an unknown option; True when it takes a value, False for
    a flag, None when there is no such option."""
    opt = option_name(key)
    try:
        done = subprocess.run(
            [str(host_sim), opt, "--help"], capture_output=True, text=True, timeout=30,
            check=False,
        )  # fmt: skip
    except OSError:
        return None
    if f"unknown option '{opt}'" in done.stderr:
        return None
    return done.returncode != 0


@cache
def summary_keys(host_sim: Path) -> frozenset[str] | None:
    """The keys of host_sim's --json summary (a run of no walking time, about 10 ms); None
    when host_sim cannot be run here."""
    try:
        done = subprocess.run(
            [str(host_sim), "--duration", "0", "--time-every", "0", "--json", "--no-progress"],
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        doc = json.loads(done.stdout)
    except (OSError, ValueError, subprocess.TimeoutExpired):
        return None
    # "bench" is there only with --bench
    return frozenset(doc) | {"bench"} if isinstance(doc, dict) else None


def check_keep(study: Study) -> None:
    """Every kept key must be a key of host_sim's summary (a typo would give a column of
    nulls); not checked when host_sim cannot be run where the sweep starts."""
    if host_sim_options(study.host_sim) is None:
        return
    keys = summary_keys(study.host_sim)
    if keys is None:
        return
    for i, k in enumerate(study.keep):
        if k not in keys:
            raise SweepError(
                f"{study.path}: study.keep[{i}]: {k!r} is not a key of host_sim's --json "
                'summary (docs/simulator.md, "Summary keys")'
            )


def machine_legs(machine: str, study: Study) -> int:
    """The number of legs of a machine value (a built-in name or a file given in the study)."""
    if machine in study.file_texts:
        doc = json.loads(study.file_texts[machine])
    else:
        path = ROOT / "machines" / f"{machine}.json"
        if not path.is_file():  # locomata installed without the repository
            return {"quadruped": 4, "hexapod": 6}[machine]
        doc = json.loads(path.read_text())
    return len(doc["legs"])


class _Reader:
    def __init__(self, path: Path, host_sim: Path | None = None) -> None:
        self.path = path
        #: the program whose options the keys must be (None: not checked)
        self.host_sim = host_sim
        #: contents of the files named in the study (gait files, machine descriptions)
        self.files: dict[str, str] = {}

    def fail(self, where: str, message: str) -> SweepError:
        return SweepError(f"{self.path}: {where}: {message}")

    # ---- values -------------------------------------------------------------------------

    def scalar(self, where: str, value: Any) -> Scalar:
        if isinstance(value, bool | int | str):
            return value
        if isinstance(value, float):
            if not math.isfinite(value):
                raise self.fail(where, f"{value!r} is not a finite number")
            return value
        raise self.fail(
            where, f"{_show(value)} is a {_kind(value)}; give a string, a number or a boolean"
        )

    def option_value(
        self, where: str, key: str, value: Any, options: dict[str, bool] | None
    ) -> Any:
        """One value of option ``key`` (a single run's value)."""
        if key == "gait_formula":
            raise self.fail(where, "internal: formula handled apart")
        if key in REPEATABLE:
            items = value if isinstance(value, list) else [value]
            for i, v in enumerate(items):
                if not isinstance(v, str) or not v.strip():
                    raise self.fail(f"{where}[{i}]" if isinstance(value, list) else where,
                                    f"{_show(v)}: give the --{key.replace('_', '-')} SPEC as a "
                                    "string")  # fmt: skip
            return list(items)
        v = self.scalar(where, value)
        if options is not None and key in options:
            takes = options[key]
            if takes and isinstance(v, bool):
                raise self.fail(
                    where, f"{_show(v)}: {option_name(key)} takes a value, not true/false"
                )
            if not takes and not isinstance(v, bool):
                raise self.fail(
                    where, f"{_show(v)}: {option_name(key)} is a flag: give true or false"
                )
        if key in ("gait_file", "machine") and isinstance(v, str):
            self.read_file(where, key, v)
        return v

    def read_file(self, where: str, key: str, value: str) -> None:
        if key == "machine" and value in BUILTIN_MACHINES:
            return
        path = (self.path.parent / value) if not Path(value).is_absolute() else Path(value)
        try:
            text = path.read_text()
        except OSError as exc:
            what = "machine description" if key == "machine" else "gait file"
            raise self.fail(
                where,
                f"{value!r} is neither a built-in machine ({', '.join(BUILTIN_MACHINES)}) nor a "
                f"readable {what}: {exc.strerror}"
                if key == "machine"
                else f"cannot read {what} {str(path)!r}: {exc.strerror}",
            ) from None
        if key == "machine":
            try:
                legs = json.loads(text)["legs"]
                if not isinstance(legs, list) or not legs:
                    raise ValueError
            except (ValueError, KeyError, TypeError):
                raise self.fail(
                    where, f"{str(path)!r} is not a machine description (no 'legs' list)"
                ) from None
        self.files[value] = text

    def check_key(self, where: str, key: str, options: dict[str, bool] | None) -> None:
        if not re.fullmatch(r"[a-z][a-z0-9_]*", key):
            raise self.fail(where, f"{key!r} is not an option name (lower case, '_' for '-')")
        if key in FORBIDDEN:
            raise self.fail(where, f"{option_name(key)} cannot be given: {FORBIDDEN[key]}")
        if key in SPECIAL:
            return
        if options is not None and key not in options:
            takes = probe_option(self.host_sim, key) if self.host_sim else None
            if takes is not None:
                options[key] = takes
                return
            raise self.fail(
                where,
                f"host_sim has no option {option_name(key)} (host_sim --help lists its "
                "options; TOML keys use '_' for '-')",
            )

    def formula(self, where: str, value: Any, grid: bool) -> list[dict[str, Any]]:
        """gait_formula: a table of beta, phi and/or phi_3 (lists of alternatives in a grid);
        every combination checked with locomata.theory."""
        if not isinstance(value, dict):
            raise self.fail(where, f"{_show(value)}: give a table with beta and phi or phi_3")
        unknown = sorted(set(value) - set(FORMULA_FIELDS))
        if unknown:
            raise self.fail(f"{where}.{unknown[0]}", "not a formula field (beta, phi, phi_3)")
        if "beta" not in value:
            raise self.fail(where, "a gait formula needs beta (and phi or phi_3)")
        if ("phi" in value) == ("phi_3" in value):
            raise self.fail(
                where, "give either phi (phi_2..phi_k) or phi_3 (a symmetric quadruped gait)"
            )
        axes: list[tuple[str, list[Any]]] = []
        for f in FORMULA_FIELDS:
            if f not in value:
                continue
            v = value[f]
            if grid:
                if not isinstance(v, list) or not v:
                    raise self.fail(f"{where}.{f}", f"{_show(v)}: give a list of alternatives")
                alts = v
            else:
                alts = [v]
            for i, a in enumerate(alts):
                self.formula_value(f"{where}.{f}" + (f"[{i}]" if grid else ""), f, a)
            axes.append((f, alts))
        combos: list[dict[str, Any]] = [{}]
        for f, alts in axes:
            combos = [{**c, f: a} for c in combos for a in alts]
        for c in combos:
            try:
                formula_gait(c)
            except ValueError as exc:
                raise self.fail(where, f"{_formula_label(c)}: {exc}") from None
        return combos

    def formula_value(self, where: str, f: str, v: Any) -> None:
        def number(w: str, x: Any) -> None:
            if isinstance(x, bool) or not isinstance(x, int | float | str):
                raise self.fail(w, f"{_show(x)} is not a number (p/q, an integer or a decimal)")
            try:
                _fraction(x)
            except ValueError:
                raise self.fail(
                    w, f"{_show(x)} is not a number (p/q, an integer or a decimal)"
                ) from None

        if f == "phi":
            if not isinstance(v, list) or not v:
                raise self.fail(where, f"{_show(v)}: give phi_2..phi_k as a list")
            for i, x in enumerate(v):
                number(f"{where}[{i}]", x)
        elif f == "beta" and isinstance(v, list):
            for i, x in enumerate(v):
                number(f"{where}[{i}]", x)
        else:
            number(where, v)

    def generator(self, where: str, value: Any) -> Generator:
        if not isinstance(value, dict):
            raise self.fail(
                where,
                f"{_show(value)}: give a generator table ({{ uniform = [A, B] }}, "
                '{ integer = [A, B] }, { choice = [...] } or { template = "...{f}...", f = '
                "GENERATOR }); constants go in [fixed]",
            )
        kinds = [k for k in ("uniform", "integer", "choice", "template") if k in value]
        if len(kinds) != 1:
            raise self.fail(
                where,
                "a generator has exactly one of uniform, integer, choice, template"
                + (f" (found {', '.join(kinds)})" if kinds else ""),
            )
        kind = kinds[0]
        arg = value[kind]
        rest = {k: v for k, v in value.items() if k != kind}
        if kind in ("uniform", "integer"):
            allowed = {"digits", "legs"} if kind == "uniform" else {"legs"}
            bad = sorted(set(rest) - allowed)
            if bad:
                raise self.fail(f"{where}.{bad[0]}", f"not a field of a {kind} generator")
            if (
                not isinstance(arg, list)
                or len(arg) != 2
                or not all(_is_number(x, integer=kind == "integer") for x in arg)
            ):
                what = "integers" if kind == "integer" else "numbers"
                raise self.fail(f"{where}.{kind}", f"{_show(arg)}: give [LOW, HIGH], two {what}")
            lo, hi = float(arg[0]), float(arg[1])
            if not lo <= hi:
                raise self.fail(f"{where}.{kind}", f"{_show(arg)}: LOW must not exceed HIGH")
            digits = rest.get("digits", 4)
            if not _is_number(digits, integer=True) or not 0 <= digits <= 12:
                raise self.fail(f"{where}.digits", f"{_show(digits)}: give 0..12 decimals")
            legs = rest.get("legs")
            if legs is not None and (not _is_number(legs, integer=True) or not 1 <= legs <= 8):
                raise self.fail(f"{where}.legs", f"{_show(legs)}: give 1..8 legs")
            return Generator(kind, lo=lo, hi=hi, digits=int(digits), legs=legs)
        if kind == "choice":
            if rest:
                raise self.fail(f"{where}.{sorted(rest)[0]}", "not a field of a choice generator")
            if not isinstance(arg, list) or not arg:
                raise self.fail(f"{where}.choice", f"{_show(arg)}: give a non-empty list")
            return Generator(
                kind,
                values=tuple(self.scalar(f"{where}.choice[{i}]", v) for i, v in enumerate(arg)),
            )
        if not isinstance(arg, str):
            raise self.fail(f"{where}.template", f"{_show(arg)}: give a string with {{field}}s")
        names = re.findall(r"\{([^{}]*)\}", arg)
        for n in names:
            if not re.fullmatch(r"[a-z_][a-z0-9_]*", n):
                raise self.fail(f"{where}.template", f"{{{n}}} is not a field name")
            if n not in rest:
                raise self.fail(where, f"template field {{{n}}} has no generator ({n} = ...)")
        unused = sorted(set(rest) - set(names))
        if unused:
            raise self.fail(f"{where}.{unused[0]}", "not a field of the template")
        fields = tuple((n, self.generator(f"{where}.{n}", rest[n])) for n in sorted(set(names)))
        for n, g in fields:
            if g.kind == "template":
                raise self.fail(f"{where}.{n}", "a template field cannot be a template")
        return Generator(kind, text=arg, fields=fields)


def _is_number(x: Any, integer: bool = False) -> bool:
    if isinstance(x, bool):
        return False
    if integer:
        return isinstance(x, int)
    return isinstance(x, int | float) and math.isfinite(x)


def _show(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _kind(value: Any) -> str:
    if isinstance(value, dict):
        return "table"
    if isinstance(value, list):
        return "list"
    return type(value).__name__


def _fraction(x: Any) -> Fraction:
    if isinstance(x, bool):
        raise ValueError("not a number")
    if isinstance(x, int | float):
        return Fraction(str(x)) if isinstance(x, float) else Fraction(x)
    from locomata.theory.core import parse_fraction

    return parse_fraction(str(x))


def _formula_label(c: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {_show(v)}" for k, v in c.items())


def formula_gait(c: dict[str, Any]) -> tuple[dict[str, Any], str]:
    """A gait_formula combination -> (the gait file, as `locomata theory convert --json`
    prints it, and its text).  ValueError (a GaitError) for a formula that is no gait."""
    from locomata.theory import hildebrand as hb
    from locomata.theory.core import Formula, exact_json, exact_list_json

    if "phi_3" in c:
        b = c["beta"]
        if isinstance(b, list):
            raise ValueError("with phi_3 (a symmetric quadruped gait) beta is one number")
        f = hb.formula(_fraction(b), _fraction(c["phi_3"]))
    else:
        phi = [_fraction(x) for x in c["phi"]]
        b = c["beta"]
        beta = [_fraction(x) for x in b] if isinstance(b, list) else [_fraction(b)] * (len(phi) + 1)
        f = Formula.make(beta, phi)
    tau = Fraction(f.min_whole_tau())
    u = f.realize(tau)
    doc = {
        "beta": exact_list_json(f.beta),
        "phi": exact_list_json(f.phi),
        "tau": exact_json(tau),
        "matrix": u.matrix.strings(),
        "durations": exact_list_json(u.durations),
        "smallest_whole_tau": f.min_whole_tau(),
    }
    return doc, json.dumps(doc, indent=2) + "\n"


def load(path: Path, host_sim: Path | None = None) -> Study:
    """Read and check the study ``path``; ``host_sim`` overrides the study's program."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SweepError(f"{path}: cannot read the study: {exc.strerror}") from None
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SweepError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: TOML syntax: {exc}") from None
    return parse(doc, path, host_sim)


def parse(doc: dict[str, Any], path: Path, host_sim: Path | None = None) -> Study:
    r = _Reader(path)
    known = {"study", "fixed", "grid", "cells", "random", "plot"}
    for k in doc:
        if k not in known:
            raise r.fail(k, f"unknown section (sections: {', '.join(sorted(known))})")
    for k in known - {"cells", "plot"}:
        if k in doc and not isinstance(doc[k], dict):
            raise r.fail(k, f"{_show(doc[k])}: [{k}] is a table")
    head = doc.get("study", {})
    head_keys = {"name", "description", "seed", "keep", "host_sim", "timeout_s"}
    for k in head:
        if k not in head_keys:
            raise r.fail(f"study.{k}", f"unknown key (keys: {', '.join(sorted(head_keys))})")
    name = head.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        raise r.fail("study.name", f"{_show(name)}: give a non-empty string")
    description = head.get("description", "")
    if not isinstance(description, str):
        raise r.fail("study.description", f"{_show(description)}: give a string")
    seed = head.get("seed", 0)
    if not _is_number(seed, integer=True) or not 0 <= seed < 2**64:
        raise r.fail("study.seed", f"{_show(seed)}: give a whole number 0..2^64-1")
    keep_raw = head.get("keep", list(DEFAULT_KEEP))
    if not isinstance(keep_raw, list) or not all(isinstance(k, str) for k in keep_raw):
        raise r.fail("study.keep", f"{_show(keep_raw)}: give a list of summary key names")
    for i, k in enumerate(keep_raw):
        if not re.fullmatch(r"[a-z][a-z0-9_]*", k):
            raise r.fail(f"study.keep[{i}]", f"{k!r} is not a summary key name")
        if k in RESERVED_COLUMNS:
            raise r.fail(f"study.keep[{i}]", f"{k!r} is a column of every row already")
        if keep_raw.index(k) != i:
            raise r.fail(f"study.keep[{i}]", f"{k!r} is listed twice")
    keep = tuple(keep_raw)
    if host_sim is None:
        hs = head.get("host_sim")
        if hs is None:
            host_sim = DEFAULT_HOST_SIM
        elif not isinstance(hs, str) or not hs:
            raise r.fail("study.host_sim", f"{_show(hs)}: give the program's path")
        else:
            p = Path(hs).expanduser()
            host_sim = p if p.is_absolute() else (path.parent / p)
    host_sim = Path(host_sim).absolute()
    timeout = head.get("timeout_s", DEFAULT_TIMEOUT_S)
    if not _is_number(timeout) or not timeout > 0:
        raise r.fail("study.timeout_s", f"{_show(timeout)}: give a positive number of seconds")
    options = host_sim_options(host_sim)
    if options is not None:
        options = dict(options)  # options probed for this study are added to the copy
        r.host_sim = host_sim

    seen: dict[str, str] = {}

    def claim(key: str, where: str) -> None:
        section = where.split(".")[0].split("[")[0]
        if key in seen and seen[key] != section:
            raise r.fail(where, f"{key!r} is also in [{seen[key]}]: give a key in one section")
        seen[key] = section

    fixed: dict[str, Any] = {}
    for k, v in doc.get("fixed", {}).items():
        where = f"fixed.{k}"
        r.check_key(where, k, options)
        claim(k, where)
        if k == "gait_formula":
            fixed[k] = r.formula(where, v, grid=False)[0]
        else:
            if isinstance(v, list) and k not in REPEATABLE:
                raise r.fail(where, f"{_show(v)}: one value in [fixed] (lists go in [grid])")
            fixed[k] = r.option_value(where, k, v, options)

    grid: list[tuple[str, list[Any]]] = []
    for k, v in doc.get("grid", {}).items():
        where = f"grid.{k}"
        r.check_key(where, k, options)
        claim(k, where)
        if k == "gait_formula":
            grid.append((k, r.formula(where, v, grid=True)))
            continue
        if not isinstance(v, list) or not v:
            raise r.fail(where, f"{_show(v)}: give a non-empty list of values")
        grid.append((k, [r.option_value(f"{where}[{i}]", k, a, options) for i, a in enumerate(v)]))

    cells: list[list[dict[str, Any]]] = []
    raw_cells = doc.get("cells", [])
    if not isinstance(raw_cells, list) or not all(isinstance(c, dict) for c in raw_cells):
        raise r.fail("cells", "give [[cells]] tables")
    for ci, cell in enumerate(raw_cells):
        if not cell:
            raise r.fail(f"cells[{ci}]", "an empty cell")
        combos: list[dict[str, Any]] = [{}]
        for k, v in cell.items():
            where = f"cells[{ci}].{k}"
            r.check_key(where, k, options)
            claim(k, where)
            if k == "gait_formula":
                alts = r.formula(where, v, grid=True)
            elif isinstance(v, list):
                if not v:
                    raise r.fail(where, "an empty list of values")
                alts = [r.option_value(f"{where}[{i}]", k, a, options) for i, a in enumerate(v)]
            else:
                alts = [r.option_value(where, k, v, options)]
            combos = [{**c, k: a} for c in combos for a in alts]
        cells.append(combos)

    samples = 0
    draws: dict[str, Generator] = {}
    rnd = doc.get("random", {})
    if rnd:
        if "samples" not in rnd:
            raise r.fail("random", "give samples = N (the number of random samples)")
        samples = rnd["samples"]
        if not _is_number(samples, integer=True) or not 1 <= samples <= 10_000_000:
            raise r.fail("random.samples", f"{_show(samples)}: give a whole number 1..10000000")
        for k, v in rnd.items():
            if k == "samples":
                continue
            where = f"random.{k}"
            r.check_key(where, k, options)
            if k in REPEATABLE or k in SPECIAL or k in ("gait_file", "machine"):
                raise r.fail(where, f"{k} cannot be drawn at random (use [grid] or [[cells]])")
            claim(k, where)
            draws[k] = r.generator(where, v)
        if not draws:
            raise r.fail("random", "no generator: samples alone would repeat the same run")

    study = Study(
        path=path,
        name=name,
        description=description,
        seed=int(seed),
        keep=keep,
        host_sim=host_sim,
        timeout_s=float(timeout),
        fixed=fixed,
        grid=[(k, v) for k, v in grid],
        cells=cells,
        samples=int(samples),
        draws=draws,
        file_texts=dict(r.files),
    )
    gait_sources = [k for k in GAIT_KEYS if k in seen]
    if len(gait_sources) > 1 and not all(seen[k] == "cells" for k in gait_sources):
        raise r.fail(
            " and ".join(f"{seen[k]}.{k}" for k in gait_sources),
            "give the gait one way (gait, gait_file or gait_formula)",
        )
    for cj, cell in enumerate(cells):
        for opts in cell:
            here = [k for k in GAIT_KEYS if k in opts]
            if len(here) > 1:
                raise r.fail(f"cells[{cj}]", f"both {here[0]} and {here[1]}: give one gait")
    cols = study.varied_columns()
    for i, k in enumerate(keep):
        if k in cols:
            raise r.fail(
                f"study.keep[{i}]",
                f"{k!r} is also an argument column (it is varied); keep another key",
            )
    study.plots = _plots(r, doc.get("plot", []), study)
    check_keep(study)
    return study


def _plots(r: _Reader, raw: Any, study: Study) -> list[PlotSpec]:
    if not isinstance(raw, list) or not all(isinstance(p, dict) for p in raw):
        raise r.fail("plot", "give [[plot]] tables")
    cols = study.columns()
    out: list[PlotSpec] = []
    allowed = {"kind", "x", "y", "key", "aggregate", "condition", "where", "file", "title"}
    for i, p in enumerate(raw):
        w = f"plot[{i}]"
        bad = sorted(set(p) - allowed)
        if bad:
            raise r.fail(f"{w}.{bad[0]}", f"unknown key (keys: {', '.join(sorted(allowed))})")
        kind = p.get("kind", "heatmap")
        if kind not in PLOT_KINDS:
            raise r.fail(f"{w}.kind", f"{_show(kind)}: give heatmap or success")
        for axis in ("x", "y"):
            v = p.get(axis)
            if not isinstance(v, str) or v not in cols:
                raise r.fail(
                    f"{w}.{axis}", f"{_show(v)}: give a column ({', '.join(_axis_cols(study))})"
                )
        key = p.get("key")
        cond = p.get("condition")
        agg = p.get("aggregate", "mean")
        if kind == "heatmap":
            if not isinstance(key, str) or key not in cols:
                raise r.fail(f"{w}.key", f"{_show(key)}: give a kept summary key or a column")
            if agg not in AGGREGATES:
                raise r.fail(f"{w}.aggregate", f"{_show(agg)}: give one of {', '.join(AGGREGATES)}")
            if cond is not None:
                raise r.fail(f"{w}.condition", "a heatmap has a key, a success map a condition")
        else:
            if not isinstance(cond, str):
                raise r.fail(f"{w}.condition", f"{_show(cond)}: give a condition string")
            if key is not None:
                raise r.fail(f"{w}.key", "a success map has a condition, not a key")
        from locomata.sweep import plots

        for what in ("condition", "where"):
            text = p.get(what)
            if text is None:
                continue
            if not isinstance(text, str):
                raise r.fail(f"{w}.{what}", f"{_show(text)}: give a condition string")
            try:
                plots.parse_condition(text, cols)
            except ValueError as exc:
                raise r.fail(f"{w}.{what}", f"{text!r}: {exc}") from None
        default = f"{kind}_{key + '_' if key else ''}{p['x']}_{p['y']}.png"
        fname = p.get("file", default)
        if not isinstance(fname, str) or "/" in fname or not fname:
            raise r.fail(f"{w}.file", f"{_show(fname)}: give a file name (no directory)")
        from locomata import pictures

        try:
            pictures.picture_format(fname, f"{w}.file")
        except pictures.PictureError as exc:
            raise r.fail(f"{w}.file", str(exc)) from None
        title = p.get("title")
        if title is not None and not isinstance(title, str):
            raise r.fail(f"{w}.title", f"{_show(title)}: give a string")
        out.append(PlotSpec(kind, p["x"], p["y"], key, agg, cond, p.get("where"), fname, title))
    return out


def _axis_cols(study: Study) -> list[str]:
    return [c for c in study.columns() if c not in ("hash", "argv", "error", "worker")]
