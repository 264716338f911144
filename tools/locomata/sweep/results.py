"""A sweep's results in its directory DIR:

* ``runs.jsonl`` -- one JSON object per finished run, appended (and flushed) as each run
  completes: its hash, status, exit status, error, argv, worker, elapsed time and the whole
  summary.  An interrupted sweep loses nothing already recorded; a resumed one reads it.
* ``results.parquet``, ``results.csv`` -- the table, one row per run of the study in run
  order (:meth:`Study.columns`), written when the sweep ends (also after an interruption).
* ``study.toml`` -- the study as it was run; ``files/`` -- the gait and machine files the
  runs name, so ``cd DIR/files && host_sim ARGV`` repeats any row.

Column types: numbers (ints and floats mixed: float64; ints only: int64), booleans, strings;
lists and tables (``hip_speed_scale``, ``faults``, a list of --inject specs) as JSON text.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import IO, Any

from locomata.sweep.expand import Run
from locomata.sweep.spec import Study

RECORDS = "runs.jsonl"
PARQUET = "results.parquet"
CSV = "results.csv"
#: statuses of a run a resumed sweep does not run again
DONE_STATUSES = ("ok", "failed")


def load_records(path: Path) -> dict[str, dict[str, Any]]:
    """The records of ``runs.jsonl`` by hash (a later record of a hash replaces an earlier
    one); a line that is not a whole record (the last one of a killed sweep) is skipped with
    a warning on stderr."""
    out: dict[str, dict[str, Any]] = {}
    if not path.exists():
        return out
    with path.open() as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                if not isinstance(rec, dict) or not isinstance(rec.get("hash"), str):
                    raise ValueError
            except ValueError:
                print(f"locomata: {path}:{n}: not a run record, skipped", file=sys.stderr)
                continue
            out[rec["hash"]] = rec
    return out


def make_record(run: Run, outcome: dict[str, Any], study: str) -> dict[str, Any]:
    return {
        "hash": run.hash,
        "study": study,
        "status": outcome["status"],
        "exit_status": outcome["exit_status"],
        "error": outcome["error"],
        "argv": list(run.argv),
        "worker": outcome.get("worker"),
        "elapsed_s": outcome.get("elapsed_s"),
        "summary": outcome.get("summary"),
    }


def append(f: IO[str], record: dict[str, Any]) -> None:
    f.write(json.dumps(record, separators=(",", ":")) + "\n")
    f.flush()


def rows(study: Study, runs: list[Run], records: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The result rows of the runs that have a record, in run order."""
    import shlex

    out: list[dict[str, Any]] = []
    varied = study.varied_columns()
    for run in runs:
        rec = records.get(run.hash)
        if rec is None:
            continue
        summary = rec.get("summary") or {}
        row: dict[str, Any] = {
            "run": run.index,
            "hash": run.hash,
            "status": rec["status"],
            "exit_status": rec["exit_status"],
            "error": rec["error"],
        }
        if study.samples:
            row["sample"] = run.sample
        if study.cells:
            row["cell"] = run.cell
        for c in varied:
            row[c] = run.columns.get(c)
        for k in study.keep:
            row[k] = summary.get(k)
        row["argv"] = shlex.join(run.argv)
        row["worker"] = rec.get("worker")
        row["elapsed_s"] = rec.get("elapsed_s")
        out.append(row)
    return out


def _column_type(values: list[Any]) -> str:
    present = [v for v in values if v is not None]
    if not present:
        return "string"
    if all(isinstance(v, bool) for v in present):
        return "bool"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return "int"
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return "float"
    return "string"


def _as_text(v: Any) -> str | None:
    if v is None:
        return None
    if isinstance(v, str):
        return v
    return json.dumps(v, separators=(",", ":"))


def table(study: Study, result_rows: list[dict[str, Any]]) -> Any:
    """The rows as a pyarrow Table with the study's columns (types above)."""
    import pyarrow as pa

    cols = study.columns()
    arrays = []
    fields = []
    types = {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(), "string": pa.string()}
    for c in cols:
        values = [r.get(c) for r in result_rows]
        kind = _column_type(values)
        if kind == "float":
            values = [None if v is None else float(v) for v in values]
        elif kind == "string":
            values = [_as_text(v) for v in values]
        fields.append(pa.field(c, types[kind]))
        arrays.append(pa.array(values, type=types[kind]))
    meta = {"study": study.name, "description": study.description}
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=meta))


def _replace(path: Path, write: Any) -> None:
    tmp = path.with_name(path.name + f".tmp.{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_tables(out_dir: Path, tbl: Any) -> None:
    """``results.parquet`` and ``results.csv`` (each written whole, then renamed)."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    _replace(out_dir / PARQUET, lambda p: pq.write_table(tbl, p))
    _replace(out_dir / CSV, lambda p: pacsv.write_csv(tbl, p))


def read_table(out_dir: Path) -> Any:
    """The sweep's table (``results.parquet``)."""
    import pyarrow.parquet as pq

    return pq.read_table(out_dir / PARQUET)


def read_csv(out_dir: Path, schema: Any) -> Any:
    """``results.csv`` read back with the Parquet table's column types."""
    import pyarrow.csv as pacsv

    return pacsv.read_csv(
        out_dir / CSV,
        convert_options=pacsv.ConvertOptions(
            column_types={f.name: f.type for f in schema},
            strings_can_be_null=True,
            quoted_strings_can_be_null=False,
        ),
    )
