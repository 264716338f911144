"""Pictures of a sweep's table: a heatmap of one column aggregated over two chosen columns,
and a success map (the fraction of runs meeting a condition).

Conditions (``--success``, ``--where``, a study's ``condition``/``where``): terms joined with
``and`` / ``or`` (``and`` binds tighter), each ``COLUMN`` (true), ``not COLUMN`` or
``COLUMN OP VALUE`` with OP one of ``== != < <= > >=`` and VALUE a number, ``true``,
``false``, ``null`` or a word / quoted string, e.g.
``not fell and observed_matches_commanded and faults_walking == 0``.  A run with no summary
(status failed or error) has null summary columns: ``COLUMN`` and comparisons are false for
null, so it never counts as a success.
"""

from __future__ import annotations

import math
import re
import statistics
from collections.abc import Callable, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

Row = dict[str, Any]
Predicate = Callable[[Row], bool]

_TOKEN = re.compile(
    r"\s*(?:(?P<op>==|!=|<=|>=|<|>)|(?P<str>\"[^\"]*\"|'[^']*')|(?P<word>[A-Za-z0-9_.+\-/:]+))"
)
_OPS: dict[str, Callable[[Any, Any], bool]] = {
    "==": lambda a, b: bool(a == b),
    "!=": lambda a, b: bool(a != b),
    "<": lambda a, b: bool(a < b),
    "<=": lambda a, b: bool(a <= b),
    ">": lambda a, b: bool(a > b),
    ">=": lambda a, b: bool(a >= b),
}


def _tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            rest = text[pos:].strip()
            hint = " (compare with ==)" if rest.startswith("=") else ""
            raise ValueError(f"cannot read the condition at {rest!r}{hint}")
        kind = m.lastgroup or ""
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


def _value(kind: str, text: str) -> Any:
    if kind == "str":
        return text[1:-1]
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("null", "none"):
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_condition(text: str, columns: Sequence[str]) -> Predicate:
    """A condition over a row; ValueError naming what cannot be read or an unknown column."""
    toks = _tokens(text)
    if not toks:
        raise ValueError("an empty condition")
    pos = 0

    def peek() -> tuple[str, str] | None:
        return toks[pos] if pos < len(toks) else None

    def column(tok: tuple[str, str] | None) -> str:
        if tok is None or tok[0] != "word" or tok[1] in ("and", "or", "not"):
            got = "the end" if tok is None else repr(tok[1])
            raise ValueError(f"expected a column name, got {got}")
        if tok[1] not in columns:
            raise ValueError(f"no column {tok[1]!r} (columns: {', '.join(columns)})")
        return tok[1]

    def term() -> Predicate:
        nonlocal pos
        tok = peek()
        if tok == ("word", "not"):
            pos += 1
            name = column(peek())
            pos += 1
            return lambda r: r.get(name) is not None and not r.get(name)
        name = column(tok)
        pos += 1
        nxt = peek()
        if nxt is not None and nxt[0] == "op":
            pos += 1
            vt = peek()
            if vt is None or vt[0] == "op":
                raise ValueError(f"expected a value after {name} {nxt[1]}")
            pos += 1
            value = _value(*vt)
            fn = _OPS[nxt[1]]

            def compare(r: Row) -> bool:
                v = r.get(name)
                if nxt[1] in ("==", "!=") and value is None:
                    return fn(v, None)
                if v is None:
                    return False
                try:
                    return fn(v, value)
                except TypeError:
                    return False

            return compare
        return lambda r: bool(r.get(name))

    def conj() -> Predicate:
        nonlocal pos
        parts = [term()]
        while peek() == ("word", "and"):
            pos += 1
            parts.append(term())
        return lambda r: all(p(r) for p in parts)

    parts = [conj()]
    while peek() == ("word", "or"):
        pos += 1
        parts.append(conj())
    if pos != len(toks):
        raise ValueError(f"unexpected {toks[pos][1]!r} (join terms with and / or)")
    return lambda r: any(p(r) for p in parts)


def _sort_key(v: Any) -> tuple[int, Any]:
    if v is None:
        return (2, "")
    if isinstance(v, bool):
        return (0, Fraction(int(v)))
    if isinstance(v, int | float):
        return (0, Fraction(v) if math.isfinite(v) else Fraction(0))
    try:
        return (0, Fraction(str(v)))
    except (ValueError, ZeroDivisionError):
        return (1, "")


def axis_values(values: Sequence[Any]) -> list[Any]:
    """The distinct values of an axis: numbers (also "p/q" text) ascending, other text in
    order of first appearance (the study's order), null last."""
    seen: list[Any] = []
    for v in values:
        if v not in seen:
            seen.append(v)
    numeric = all(_sort_key(v)[0] != 1 for v in seen)
    if numeric:
        return sorted(seen, key=_sort_key)
    return [v for v in seen if v is not None] + ([None] if None in seen else [])


def _aggregate(values: list[Any], how: str) -> float | None:
    xs = [float(v) for v in values if v is not None and not isinstance(v, str)]
    if how == "count":
        return float(len(xs))
    if not xs:
        return None
    if how == "mean":
        return statistics.fmean(xs)
    if how == "median":
        return float(statistics.median(xs))
    if how == "min":
        return min(xs)
    if how == "max":
        return max(xs)
    if how == "sum":
        return math.fsum(xs)
    if how == "std":
        return statistics.pstdev(xs)
    raise ValueError(f"unknown aggregate {how!r}")


def _label(v: Any) -> str:
    if v is None:
        return "(none)"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def grid_of(
    rows: list[Row],
    x: str,
    y: str,
    *,
    key: str | None = None,
    aggregate: str = "mean",
    success: Predicate | None = None,
) -> dict[str, Any]:
    """The cells of the picture: x and y values, the value and the number of runs of each."""
    xs = axis_values([r.get(x) for r in rows])
    ys = axis_values([r.get(y) for r in rows])
    values: list[list[float | None]] = []
    counts: list[list[int]] = []
    hits: list[list[int]] = []
    for yv in ys:
        vrow: list[float | None] = []
        crow: list[int] = []
        hrow: list[int] = []
        for xv in xs:
            cell = [r for r in rows if r.get(x) == xv and r.get(y) == yv]
            crow.append(len(cell))
            if success is not None:
                k = sum(1 for r in cell if success(r))
                hrow.append(k)
                vrow.append(k / len(cell) if cell else None)
            else:
                assert key is not None
                vrow.append(_aggregate([r.get(key) for r in cell], aggregate) if cell else None)
        values.append(vrow)
        counts.append(crow)
        hits.append(hrow)
    return {"x_values": xs, "y_values": ys, "values": values, "runs": counts, "hits": hits}


def draw(
    rows: list[Row],
    output: Path,
    *,
    x: str,
    y: str,
    key: str | None = None,
    aggregate: str = "mean",
    condition: str | None = None,
    where: str | None = None,
    columns: Sequence[str],
    title: str,
    dpi: int = 110,
) -> dict[str, Any]:
    """Draw a heatmap (``key``) or a success map (``condition``) to ``output``; what was
    drawn (for --json)."""
    from locomata import pictures

    total = len(rows)
    if where is not None:
        keep = parse_condition(where, columns)
        rows = [r for r in rows if keep(r)]
    success = parse_condition(condition, columns) if condition is not None else None
    if key is not None and key not in columns:
        raise ValueError(f"no column {key!r} (columns: {', '.join(columns)})")
    for axis in (x, y):
        if axis not in columns:
            raise ValueError(f"no column {axis!r} (columns: {', '.join(columns)})")
    if not rows:
        raise ValueError("no runs to draw" + (f" (none meets --where {where!r})" if where else ""))
    g = grid_of(rows, x, y, key=key, aggregate=aggregate, success=success)
    plt = pictures.pyplot()
    import numpy as np

    xs, ys = g["x_values"], g["y_values"]
    data = np.array([[np.nan if v is None else v for v in row] for row in g["values"]], dtype=float)
    width = min(16.0, max(5.0, 1.1 * len(xs) + 2.8))
    height = min(12.0, max(3.2, 0.6 * len(ys) + 2.2))
    fig, ax = plt.subplots(figsize=(width, height), layout="constrained")
    cmap = plt.get_cmap("RdYlGn" if success is not None else "viridis").copy()
    cmap.set_bad("#dddddd")
    if success is not None:
        im = ax.imshow(data, cmap=cmap, vmin=0.0, vmax=1.0, aspect="auto", origin="lower")
    else:
        im = ax.imshow(data, cmap=cmap, aspect="auto", origin="lower")
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs], rotation=45 if len(xs) > 8 else 0)
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    finite = data[np.isfinite(data)]
    mid = (float(finite.min()) + float(finite.max())) / 2 if finite.size else 0.0
    if len(xs) * len(ys) <= 400:
        for i in range(len(ys)):
            for j in range(len(xs)):
                n = g["runs"][i][j]
                v = data[i, j]
                if n == 0:
                    text = "no runs"
                elif success is not None:
                    text = f"{g['hits'][i][j]}/{n}"
                elif math.isnan(v):
                    text = f"n/a ({n})"
                else:
                    text = f"{v:.3g}"
                dark = success is None and not math.isnan(v) and v < mid
                ax.text(
                    j,
                    i,
                    text,
                    ha="center",
                    va="center",
                    fontsize=9,
                    color="white" if dark else "black",
                )
    if success is not None:
        label = "fraction of runs"
        head = f"{title}: success map of {condition}"
    else:
        label = f"{aggregate} of {key}"
        head = f"{title}: {aggregate} of {key}"
    bar = fig.colorbar(im, ax=ax)
    bar.set_label(label if len(label) <= 40 else label[:37] + "...")
    n_min = min(min(c) for c in g["runs"])
    n_max = max(max(c) for c in g["runs"])
    per = f"{n_min}" if n_min == n_max else f"{n_min}-{n_max}"
    sub = f"{len(rows)} runs" + (f" of {total} (where {where})" if where else "")
    if success is None and any(
        v is None and n
        for vr, cr in zip(g["values"], g["runs"], strict=True)
        for v, n in zip(vr, cr, strict=True)
    ):
        note = f"; n/a (N): N runs, none with a value of {key}"
    else:
        note = ""
    import textwrap

    wrapped = textwrap.fill(head, width=max(30, int(width * 9)))
    ax.set_title(f"{wrapped}\n{sub}, {per} per cell{note}", fontsize=10)
    pictures.save_figure(fig, str(output), dpi)
    plt.close(fig)
    return {
        "output": str(output),
        "kind": "success" if success is not None else "heatmap",
        "x": x,
        "y": y,
        "key": key,
        "aggregate": None if success is not None else aggregate,
        "condition": condition,
        "where": where,
        "runs": len(rows),
        "x_values": xs,
        "y_values": ys,
        "values": g["values"],
        "cell_runs": g["runs"],
    }
