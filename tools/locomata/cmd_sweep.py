"""``locomata sweep SPEC.toml -o DIR``: a study of many host_sim runs on Dask distributed, and
``locomata sweep-plot DIR``: heatmaps and success maps of its table.  See docs/studies.md and
:mod:`locomata.sweep`.

Only the standard library and light locomata modules are imported at module level: Dask,
pyarrow, matplotlib and numpy are imported when a command runs.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import sys
from pathlib import Path
from typing import Any

from locomata import pictures
from locomata.cli import UsageError, json_error

#: ``--workers`` default: the machine's cores (os.cpu_count()).
WORKERS_HELP = "worker processes of the local cluster, 1..256 (default: the machine's cores)"


def _positive_workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 1 <= n <= 256:
        raise argparse.ArgumentTypeError(f"{n} is outside 1..256")
    return n


def _failed(args: argparse.Namespace, message: str, status: int = 1, **context: Any) -> int:
    print(f"locomata: {message}", file=sys.stderr)
    if args.json:
        json_error(message, **context)
    return status


def cmd_sweep(args: argparse.Namespace) -> int:
    from locomata.sweep import SweepError
    from locomata.sweep import expand as ex
    from locomata.sweep import spec as sp

    path = Path(args.spec)
    try:
        study = sp.load(path, Path(args.host_sim) if args.host_sim else None)
        runs = ex.expand(study)
    except SweepError as exc:
        raise UsageError(str(exc), file=args.spec) from None
    if args.workers is not None and args.scheduler is not None:
        raise UsageError("--workers sets the local cluster's size; with --scheduler the "
                         "cluster has the workers started for it")  # fmt: skip
    if args.dry_run:
        return _dry_run(args, study, runs)
    if args.output is None:
        raise UsageError("give -o DIR (the sweep's results directory), or --dry-run")
    if args.scheduler is None and not os.access(study.host_sim, os.X_OK):
        raise UsageError(
            f"host_sim not found at {study.host_sim} (build it with `make sim`, or give "
            "--host-sim or [study] host_sim)",
            file=args.spec,
        )
    if args.scheduler is not None and "://" not in args.scheduler:
        raise UsageError(f"--scheduler {args.scheduler!r}: give an address such as tcp://HOST:8786")
    out = Path(args.output)
    try:
        out.mkdir(parents=True, exist_ok=True)
        _write_inputs(out, path, runs)
    except OSError as exc:
        raise UsageError(f"-o {args.output}: {exc.strerror}") from None
    return _sweep(args, study, runs, out)


def _write_inputs(out: Path, spec_path: Path, runs: list[Any]) -> None:
    shutil.copyfile(spec_path, out / "study.toml")
    files = {name: text for r in runs for name, text in r.files.items()}
    if files:
        (out / "files").mkdir(exist_ok=True)
        for name, text in files.items():
            (out / "files" / name).write_text(text)


def _sweep(args: argparse.Namespace, study: Any, runs: list[Any], out: Path) -> int:
    from locomata.sweep import SweepError, execute, results

    show = not args.json and not args.no_progress and sys.stderr.isatty()
    interrupted = False
    # SIGTERM ends a sweep as SIGINT does (the local cluster's worker processes stopped, the
    # tables written); exit 128 + the signal
    stopped_by = [signal.SIGINT]

    def on_term(signum: int, frame: Any) -> None:
        stopped_by[0] = signal.SIGTERM
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        outcome = execute.run_study(
            study,
            runs,
            out,
            scheduler=args.scheduler,
            workers=args.workers,
            resume=not args.no_resume,
            progress=show,
        )
        interrupted = outcome.interrupted
    except SweepError as exc:
        return _failed(args, str(exc), file=args.spec)
    except KeyboardInterrupt:
        interrupted = True
        outcome = None
    except OSError as exc:  # runs.jsonl cannot be read or appended to
        return _failed(args, f"{out / results.RECORDS}: {exc.strerror or exc}", file=args.spec)
    finally:
        signal.signal(signal.SIGTERM, previous)
    try:
        records = results.load_records(out / results.RECORDS)
        rows = results.rows(study, runs, records)
        results.write_tables(out, results.table(study, rows))
        drawn = [] if interrupted else _study_plots(study, rows, out)
    except OSError as exc:
        where = exc.filename or out
        return _failed(args, f"cannot write the results: {where}: {exc.strerror or exc}")
    if outcome is None or interrupted:
        name = "SIGTERM" if stopped_by[0] == signal.SIGTERM else "SIGINT"
        return _failed(
            args,
            f"interrupted by {name}: {len(rows)} of {len(runs)} runs recorded in "
            f"{out / results.RECORDS} (run the same command again to resume)",
            128 + int(stopped_by[0]),
        )
    doc = {
        "study": study.name,
        "dir": str(out),
        "runs": outcome.runs,
        "unique_runs": outcome.unique,
        "skipped": outcome.skipped,
        "ran": outcome.ran,
        "ok": outcome.ok,
        "failed": outcome.failed,
        "errors": outcome.errors,
        "recorded": len(rows),
        "wall_time_s": outcome.wall_s,
        "run_rate_hz": outcome.ran / outcome.wall_s if outcome.wall_s > 0 else None,
        "workers": outcome.workers,
        "scheduler": outcome.scheduler,
        "host_sim": str(study.host_sim),
        "records": str(out / results.RECORDS),
        "parquet": str(out / results.PARQUET),
        "csv": str(out / results.CSV),
        "plots": drawn,
        "error_messages": outcome.error_messages,
    }
    failure = (
        f"{outcome.errors} runs could not be made (status error; a resumed sweep runs them again)"
        if outcome.errors
        else None
    )
    if failure is not None:
        # under --json an exit 1 carries "error" too (docs/json.md), beside what was done
        doc = {"error": failure, **doc}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        rate = f", {doc['run_rate_hz']:.2f} runs/s" if doc["run_rate_hz"] else ""
        head = f"{study.name}: {outcome.runs} runs ({outcome.unique} distinct), "
        if outcome.ran == 0 and not outcome.errors:
            print(head + f"all {outcome.skipped} already recorded: nothing to run")
        else:
            print(
                head + f"{outcome.skipped} already recorded, {outcome.ran} run now on "
                f"{outcome.workers} workers in {outcome.wall_s:.1f} s{rate}: {outcome.ok} ok, "
                f"{outcome.failed} failed (host_sim exit 2/3), {outcome.errors} errors"
            )
        print(f"results: {doc['parquet']}, {doc['csv']}")
        for p in drawn:
            print(f"plot: {p}")
    if failure is not None:
        for m in outcome.error_messages:
            print(f"locomata: {m}", file=sys.stderr)
        print(f"locomata: {failure}", file=sys.stderr)
        return 1
    return 0


def _study_plots(study: Any, rows: list[dict[str, Any]], out: Path) -> list[str]:
    from locomata.sweep import plots

    drawn: list[str] = []
    if not study.plots:
        return drawn
    (out / "plots").mkdir(exist_ok=True)
    cols = study.columns()
    for p in study.plots:
        target = out / "plots" / p.file
        try:
            plots.draw(
                rows,
                target,
                x=p.x,
                y=p.y,
                key=p.key,
                aggregate=p.aggregate,
                condition=p.condition,
                where=p.where,
                columns=cols,
                title=p.title or study.name,
            )
        except ValueError as exc:  # e.g. no run meets its where
            print(f"locomata: plot {p.file}: {exc}", file=sys.stderr)
            continue
        drawn.append(str(target))
    return drawn


def _dry_run(args: argparse.Namespace, study: Any, runs: list[Any]) -> int:
    import shlex

    unique = len({r.hash for r in runs})
    if args.json:
        doc = {
            "study": study.name,
            "runs": len(runs),
            "unique_runs": unique,
            "host_sim": str(study.host_sim),
            "columns": study.columns(),
            "items": [
                {
                    "run": r.index,
                    "hash": r.hash,
                    "sample": r.sample,
                    "cell": r.cell,
                    "columns": r.columns,
                    "argv": list(r.argv),
                    "files": sorted(r.files),
                }
                for r in runs
            ],
        }
        print(json.dumps(doc, indent=2))
        return 0
    what = "1 run" if len(runs) == 1 else f"{len(runs)} runs"
    print(f"# {study.name}: {what} ({unique} distinct) of {study.host_sim}")
    for r in runs:
        print(f"{r.index}\t{r.hash}\t{shlex.join(r.argv)}")
    return 0


def cmd_sweep_plot(args: argparse.Namespace) -> int:
    from locomata.sweep import plots, results

    try:
        pictures.picture_format(args.output, "-o")
    except pictures.PictureError as exc:
        raise UsageError(str(exc)) from None
    if (args.key is None) == (args.success is None):
        raise UsageError("give --key KEY (a heatmap) or --success CONDITION (a success map)")
    if args.success is not None and args.aggregate is not None:
        raise UsageError("--aggregate goes with --key, not with --success")
    d = Path(args.dir)
    if not (d / results.PARQUET).is_file():
        raise UsageError(f"{d / results.PARQUET}: no such file (run `locomata sweep` first)",
                         file=args.dir)  # fmt: skip
    try:
        tbl = results.read_table(d)
    except Exception as exc:  # pyarrow's errors: a file that is not Parquet
        raise UsageError(f"{d / results.PARQUET}: cannot read: {exc}", file=args.dir) from None
    meta = tbl.schema.metadata or {}
    title = (meta.get(b"study") or b"").decode() or d.name
    try:
        info = plots.draw(
            tbl.to_pylist(),
            Path(args.output),
            x=args.x,
            y=args.y,
            key=args.key,
            aggregate=args.aggregate or "mean",
            condition=args.success,
            where=args.where,
            columns=tbl.column_names,
            title=title,
            dpi=args.dpi,
        )
    except ValueError as exc:
        raise UsageError(f"{d / results.PARQUET}: {exc}", file=args.dir) from None
    except OSError as exc:
        raise UsageError(f"cannot write {args.output!r}: {exc.strerror}") from None
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        what = (
            f"success map of {args.success!r}"
            if args.success
            else f"{info['aggregate']} of {args.key}"
        )
        print(
            f"wrote {info['output']}: {what} over {args.x} ({len(info['x_values'])}) x "
            f"{args.y} ({len(info['y_values'])}), {info['runs']} runs"
        )
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a study (a TOML file of host_sim runs: grid, cells, random samples) on Dask "
        "distributed; results as Parquet and CSV",
        description="Expand the study SPEC (docs/studies.md) into host_sim runs and run them on "
        "Dask distributed: an in-process LocalCluster by default, or the cluster of "
        "--scheduler. Each run is host_sim ... --json --no-progress (and --time-every 0 unless "
        "the study sets it) in a temporary directory holding the run's gait and machine files. "
        "Every finished run is appended to DIR/runs.jsonl at once; runs already recorded there "
        "(same hash of the argv and files) are skipped, so the same command resumes an "
        "interrupted sweep. At the end: DIR/results.parquet, DIR/results.csv (one row per "
        "run) and the study's [[plot]]s in DIR/plots/. Exit status: 0 every run recorded "
        "(a run host_sim refused, exit 2/3, is a row with status failed), 1 some runs could "
        "not be made (status error: host_sim missing on a worker, a timeout, exit 1), 2 a bad "
        "study or option, 130/143 interrupted by SIGINT/SIGTERM (the rows recorded are kept).",
    )
    p.add_argument("spec", metavar="SPEC.toml", help="the study (docs/studies.md)")
    p.add_argument("-o", "--output", metavar="DIR", help="results directory (created)")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://HOST:8786 (`dask scheduler`, `dask worker "
        "ADDRESS`); every worker needs host_sim at the same path (default: a local cluster)",
    )
    p.add_argument("--workers", type=_positive_workers, metavar="N", help=WORKERS_HELP)
    p.add_argument(
        "--host-sim",
        metavar="PATH",
        help="the host_sim program (default: the study's [study] host_sim, else this "
        "repository's host_sim/host_sim, as an absolute path)",
    )
    p.add_argument(
        "--no-resume",
        action="store_true",
        help="forget DIR/runs.jsonl and run every run again (default: skip recorded runs)",
    )
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the runs (number, hash, host_sim arguments) and run nothing",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (it is shown on stderr only when stderr is a terminal and "
        "without --json)",
    )
    p.add_argument("--json", action="store_true", help="print what was done as JSON")
    p.set_defaults(func=cmd_sweep)

    q = sub.add_parser(
        "sweep-plot",
        help="draw a heatmap or a success map of a sweep's results over two columns",
        description="Read DIR/results.parquet (locomata sweep) and draw one picture over two "
        "columns X and Y (each distinct value a cell; numbers, also p/q text, ascending): "
        "with --key, KEY aggregated over the runs of each cell (the other columns pooled); "
        "with --success, the fraction of each cell's runs that meet CONDITION (a run without "
        "a summary never does). CONDITION: terms joined with and / or, each COLUMN, not "
        "COLUMN or COLUMN OP VALUE (OP == != < <= > >=), e.g. 'not fell and "
        "observed_matches_commanded'.",
    )
    q.add_argument("dir", metavar="DIR", help="a sweep's results directory")
    q.add_argument("-x", "--x", required=True, metavar="COLUMN", help="column along x")
    q.add_argument("-y", "--y", required=True, metavar="COLUMN", help="column along y")
    q.add_argument("--key", metavar="COLUMN", help="the column to aggregate (a heatmap)")
    q.add_argument(
        "--aggregate",
        choices=("mean", "median", "min", "max", "sum", "count", "std"),
        help="how a cell's runs are combined (default mean; booleans count as 0/1, so the "
        "mean of fell is the fraction that fell)",
    )
    q.add_argument(
        "--success", metavar="CONDITION", help="draw the fraction of runs meeting CONDITION"
    )
    q.add_argument("--where", metavar="CONDITION", help="only the runs meeting CONDITION")
    q.add_argument(
        "-o", "--output", required=True, help=f"picture to write ({pictures.accepted()})"
    )
    pictures.add_picture_args(q, default_dpi=110)
    q.add_argument("--json", action="store_true", help="print what was drawn as JSON")
    q.set_defaults(func=cmd_sweep_plot)
