"""locomata sweep (docs/studies.md): the study format and every error, the expansion of grids,
cells and random samples, run hashes, resume, failed runs, the Parquet and CSV tables and the
plots.  The sweeps here run short host_sim runs on a local cluster of one or two workers; the
real scheduler and workers are in test_sweep_dask.py."""

from __future__ import annotations

import fcntl
import json
import os
import pty
import re
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path
from typing import Any

import pytest
from locomata.sweep import TIMING_KEYS, SweepError
from locomata.sweep import expand as ex
from locomata.sweep import results as res
from locomata.sweep import spec as sp

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
LOCOMATA = ROOT / ".venv" / "bin" / "locomata"
EXAMPLE = ROOT / "studies" / "example.toml"
NO_HOST_SIM = Path("/nonexistent/host_sim")  # options not checked against --help


def study_of(
    tmp_path: Path, text: str, name: str = "s.toml", host_sim: Path | None = None
) -> Any:
    p = tmp_path / name
    p.write_text(text)
    return sp.load(p, host_sim)


def locomata(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LOCOMATA), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


# ---- the example study and the expansion ---------------------------------------------------


def test_example_expands_to_six_canonical_runs() -> None:
    study = sp.load(EXAMPLE)
    runs = ex.expand(study)
    assert len(runs) == 6
    assert study.host_sim == ROOT / "host_sim" / "host_sim"
    # the first key of [grid] varies slowest
    assert [(r.columns["cycle_time"], r.columns["controller"]) for r in runs] == [
        (3, "sync"), (3, "async"), (4.5, "sync"), (4.5, "async"), (6, "sync"), (6, "async"),
    ]  # fmt: skip
    assert runs[2].argv == (
        "--controller", "sync", "--cycle-time", "4.5", "--duration", "20", "--gait", "crawl",
        "--machine", "quadruped", "--time-every", "0", "--json", "--no-progress",
    )  # fmt: skip
    assert study.columns() == [
        "run", "hash", "status", "exit_status", "error", "cycle_time", "controller",
        "distance_m", "mean_speed_mps", "fell", "observed_matches_commanded", "faults_walking",
        "min_stability_margin_m", "cycles", "argv", "worker", "elapsed_s",
    ]  # fmt: skip


def test_hash_is_stable_and_names_argv_and_files_only(tmp_path: Path) -> None:
    # a literal: the hash of a run must not change between versions (resume depends on it)
    runs = ex.expand(sp.load(EXAMPLE))
    assert runs[0].hash == ex.run_hash(list(runs[0].argv), {})
    assert runs[0].hash == "d623ffe4dd48a519"
    # the same run written another way: key order, sections, another host_sim path
    a = study_of(tmp_path, '[fixed]\nduration = 20\ncycle_time = 3\ncontroller = "sync"\n'
                 'gait = "crawl"\nmachine = "quadruped"\n')  # fmt: skip
    b = study_of(tmp_path, '[grid]\ncontroller = ["sync"]\n[fixed]\nmachine = "quadruped"\n'
                 'gait = "crawl"\ncycle_time = 3\nduration = 20\n', host_sim=NO_HOST_SIM)  # fmt: skip
    assert ex.expand(a)[0].hash == ex.expand(b)[0].hash == runs[0].hash
    # another value, another hash; --time-every given replaces the default 0
    c = study_of(tmp_path, "[fixed]\ntime_every = 1\n")
    d = study_of(tmp_path, "[fixed]\nseed = 1\n")
    assert ex.expand(c)[0].argv == ("--time-every", "1", "--json", "--no-progress")
    assert ex.expand(c)[0].hash != ex.expand(d)[0].hash


def test_gait_file_content_travels_and_is_hashed(tmp_path: Path) -> None:
    g = tmp_path / "g.json"
    g.write_text('{"matrix": ["0000", "1000"], "durations": [3, 1]}\n')
    s1 = study_of(tmp_path, '[fixed]\ngait_file = "g.json"\n')
    r1 = ex.expand(s1)[0]
    (name,) = r1.files
    assert r1.files[name] == g.read_text()
    assert r1.argv[:2] == ("--gait-file", name) and name.startswith("gait-")
    g.write_text('{"matrix": ["0000", "0100"], "durations": [3, 1]}\n')
    r2 = ex.expand(study_of(tmp_path, '[fixed]\ngait_file = "g.json"\n'))[0]
    assert r2.hash != r1.hash


def test_gait_formula_is_what_theory_convert_prints(tmp_path: Path) -> None:
    s = study_of(
        tmp_path,
        '[grid]\ngait_formula = { beta = ["3/4", "11/12"], phi_3 = ["1/4", "1/2"] }\n',
    )
    runs = ex.expand(s)
    assert s.varied_columns() == ["gait_beta", "gait_phi_3"]
    assert [(r.columns["gait_beta"], r.columns["gait_phi_3"]) for r in runs] == [
        ("3/4", "1/4"), ("3/4", "1/2"), ("11/12", "1/4"), ("11/12", "1/2"),
    ]  # fmt: skip
    for r in runs:
        b, p3 = r.columns["gait_beta"], r.columns["gait_phi_3"]
        phi = {"1/4": "1/2,1/4,3/4", "1/2": "1/2,1/2,0"}[p3]
        done = locomata(
            "theory", "convert", "--beta", ",".join([b] * 4), "--phi", phi, "--json"
        )
        assert done.returncode == 0, done.stderr
        (text,) = r.files.values()
        assert json.loads(text) == json.loads(done.stdout)


def test_cells_grid_and_samples_multiply(tmp_path: Path) -> None:
    s = study_of(
        tmp_path,
        "[study]\nseed = 5\n[random]\nsamples = 3\nseed = { integer = [0, 1000] }\n"
        '[[cells]]\nmachine = "quadruped"\ngait = "crawl"\n'
        '[[cells]]\nmachine = "hexapod"\ngait = ["hexapod_ripple", "hexapod_wave"]\n'
        '[grid]\ncontroller = ["sync", "async"]\n',
    )
    runs = ex.expand(s)
    assert len(runs) == 3 * (1 + 2) * 2
    assert [r.cell for r in runs[:6]] == [0, 0, 1, 1, 1, 1]
    assert [r.sample for r in runs[::6]] == [0, 1, 2]
    # within a sample every cell and grid point has the same draw
    for k in range(3):
        assert len({r.columns["seed"] for r in runs[6 * k : 6 * k + 6]}) == 1
    assert s.columns()[5:10] == ["sample", "cell", "machine", "gait", "controller"]


RATES = """
[study]
name = "rates"
seed = 2026
keep = ["fell", "observed_matches_commanded", "faults_walking"]

[fixed]
duration = 60

[random]
samples = SAMPLES
hip_rate_profile = { template = "walk:lo=0.5,hi=2,sigma=0.15,dt=1,seed={seed}", seed = { integer = [0, 4294967295] } }
transfer_speed_scale = { uniform = [0.5, 2.0], legs = 6, digits = 3 }

[[cells]]
machine = "quadruped"
gait = "crawl"

[[cells]]
machine = "hexapod"
gait = ["hexapod_ripple", "hexapod_wave"]

[grid]
controller = ["sync", "async"]
"""


def test_rate_study_draws(tmp_path: Path) -> None:
    """Issue 13 item 5's shape: every sample's profile and transfer scales are the same in
    every cell (sync and async see the same profiles); a quadruped takes legs 1-4 of the six
    drawn scales."""
    s = study_of(tmp_path, RATES.replace("SAMPLES", "50"), host_sim=NO_HOST_SIM)
    runs = ex.expand(s)
    assert len(runs) == 50 * 3 * 2
    seeds = set()
    for k in range(50):
        group = runs[6 * k : 6 * k + 6]
        profiles = {r.columns["hip_rate_profile"] for r in group}
        assert len(profiles) == 1
        (profile,) = profiles
        head, seed = profile.rsplit(",seed=", 1)
        assert head == "walk:lo=0.5,hi=2,sigma=0.15,dt=1"
        assert 0 <= int(seed) <= 4294967295
        seeds.add(seed)
        quad = group[0].columns["transfer_speed_scale"]
        hexa = group[2].columns["transfer_speed_scale"]
        assert hexa.startswith(quad + ",")
        pairs = [p.split(":") for p in hexa.split(",")]
        assert [int(leg) for leg, _ in pairs] == [1, 2, 3, 4, 5, 6]
        assert all(
            0.5 <= float(v) <= 2.0 and len(v.split(".")[-1]) <= 3 for _, v in pairs
        )
        # the strings are the host_sim arguments
        for r in group:
            i = r.argv.index("--hip-rate-profile")
            assert r.argv[i + 1] == profile
            j = r.argv.index("--transfer-speed-scale")
            assert r.argv[j + 1] == r.columns["transfer_speed_scale"]
        assert [r.columns["controller"] for r in group] == ["sync", "async"] * 3
    assert len(seeds) == 50
    # deterministic; sample k does not depend on the number of samples; another seed differs
    again = ex.expand(
        study_of(tmp_path, RATES.replace("SAMPLES", "7"), host_sim=NO_HOST_SIM)
    )
    assert [r.argv for r in again] == [r.argv for r in runs[: 7 * 6]]
    other = ex.expand(
        study_of(
            tmp_path,
            RATES.replace("SAMPLES", "7").replace("2026", "2027"),
            host_sim=NO_HOST_SIM,
        )
    )
    assert all(a.argv != b.argv for a, b in zip(other, again, strict=True))


def test_uniform_choice_and_draw_bounds(tmp_path: Path) -> None:
    s = study_of(
        tmp_path,
        "[random]\nsamples = 200\ncycle_time = { uniform = [2, 8], digits = 2 }\n"
        'controller = { choice = ["sync", "async"] }\n'
        "hip_speed_scale = { integer = [1, 3], legs = 4 }\n",
    )
    runs = ex.expand(s)
    ct = [r.columns["cycle_time"] for r in runs]
    assert all(2 <= x <= 8 and round(x, 2) == x for x in ct)
    assert min(ct) < 2.5 and max(ct) > 7.5
    assert {r.columns["controller"] for r in runs} == {"sync", "async"}
    assert {r.columns["hip_speed_scale"].split(",")[0] for r in runs} == {
        "1:1",
        "1:2",
        "1:3",
    }


# ---- every error names the file, the key and the value ---------------------------------------

BAD = [
    ("[fixed\nduration = 1\n", "TOML syntax: ", "line 1"),
    ("[sweep]\n", "sweep: unknown section", ""),
    ("[study]\nnme = 'x'\n", "study.nme: unknown key", ""),
    ("[study]\nseed = -1\n", "study.seed: -1", ""),
    ("[study]\nkeep = 'fell'\n", "study.keep: 'fell'", "list of summary key names"),
    ("[study]\nkeep = ['fell', 'fell']\n", "study.keep[1]: 'fell' is listed twice", ""),
    ("[study]\nkeep = ['hash']\n", "study.keep[0]: 'hash' is a column", ""),
    ("[study]\nkeep = ['fell', 'distnce_m']\n",
     "study.keep[1]: 'distnce_m' is not a key of host_sim's --json summary", ""),
    ("[study]\ntimeout_s = 0\n", "study.timeout_s: 0", "positive"),
    ("[grid]\ncontroller = ['sync']\n[study]\nkeep = ['controller']\n",
     "study.keep[0]: 'controller' is also an argument column", ""),
    ("[fixed]\ncycle_tme = 3\n", "fixed.cycle_tme: host_sim has no option --cycle-tme", ""),
    ("[fixed]\nlog = 'x.log'\n", "fixed.log: --log cannot be given", ""),
    ("[fixed]\njson = true\n", "fixed.json: --json cannot be given", ""),
    ("[fixed]\ncycle_time = [3, 4]\n", "fixed.cycle_time: [3, 4]", "lists go in [grid]"),
    ("[fixed]\ncycle_time = true\n", "fixed.cycle_time: true", "takes a value"),
    ("[fixed]\nbench = 1\n", "fixed.bench: 1", "is a flag"),
    ("[fixed]\ncycle_time = { a = 1 }\n", "fixed.cycle_time: {\"a\": 1} is a table", ""),
    ("[fixed]\ninject = [1]\n", "fixed.inject[0]: 1", "SPEC as a string"),
    ("[fixed]\nmachine = 'nosuch.json'\n", "fixed.machine: 'nosuch.json' is neither", ""),
    ("[fixed]\ngait_file = 'nosuch.json'\n", "fixed.gait_file: cannot read gait file", ""),
    ("[grid]\ncycle_time = 3\n", "grid.cycle_time: 3", "non-empty list"),
    ("[grid]\ncycle_time = []\n", "grid.cycle_time: []", "non-empty list"),
    ("[grid]\ncycle_time = [3, nan]\n", "grid.cycle_time[1]: nan is not a finite number", ""),
    ("[fixed]\nseed = 1\n[grid]\nseed = [1, 2]\n", "grid.seed: 'seed' is also in [fixed]", ""),
    ("[fixed]\ngait = 'crawl'\n[grid]\ngait_formula = { beta = ['3/4'], phi_3 = ['1/4'] }\n",
     "fixed.gait and grid.gait_formula", "give the gait one way"),
    ("[grid]\ngait_formula = { beta = ['3/4'] }\n", "grid.gait_formula: ", "give either phi"),
    ("[grid]\ngait_formula = { beta = ['x'], phi_3 = ['1/4'] }\n",
     "grid.gait_formula.beta[0]: 'x' is not a number", ""),
    ("[grid]\ngait_formula = { beta = ['5/4'], phi_3 = ['1/4'] }\n",
     "grid.gait_formula: beta = '5/4', phi_3 = '1/4': duty factor", "(0,1)"),
    ("[grid]\ngait_formula = { beta = ['3/4'], phi_3 = ['1/4'], tau = [4] }\n",
     "grid.gait_formula.tau: not a formula field", ""),
    ("[[cells]]\n[[cells]]\ngait = 'crawl'\n", "cells[0]: an empty cell", ""),
    ("[[cells]]\ngait = 'crawl'\ngait_file = 'g.json'\n", "cells[0].gait_file: cannot read", ""),
    ("[random]\nseed = { integer = [0, 9] }\n", "random: give samples = N", ""),
    ("[random]\nsamples = 0\nseed = { integer = [0, 9] }\n", "random.samples: 0", ""),
    ("[random]\nsamples = 2\n", "random: no generator", ""),
    ("[random]\nsamples = 2\nseed = 5\n", "random.seed: 5", "constants go in [fixed]"),
    ("[random]\nsamples = 2\nseed = { integer = [0, 9], uniform = [0, 1] }\n",
     "random.seed: a generator has exactly one of", "found uniform, integer"),
    ("[random]\nsamples = 2\nduration = { uniform = [5, 1] }\n",
     "random.duration.uniform: [5, 1]: LOW must not exceed HIGH", ""),
    ("[random]\nsamples = 2\nseed = { integer = [0, 9.5] }\n",
     "random.seed.integer: [0, 9.5]", "two integers"),
    ("[random]\nsamples = 2\ncycle_time = { uniform = [1, 2], digits = 20 }\n",
     "random.cycle_time.digits: 20", ""),
    ("[random]\nsamples = 2\nhip_speed_scale = { uniform = [1, 2], legs = 9 }\n",
     "random.hip_speed_scale.legs: 9", ""),
    ("[random]\nsamples = 2\ninject = { choice = ['drop:rate=0.1@1'] }\n",
     "random.inject: inject cannot be drawn", ""),
    ("[random]\nsamples = 2\nseed = { template = '{x}' }\n",
     "random.seed: template field {x} has no generator", ""),
    ("[random]\nsamples = 2\nseed = { template = 'a', x = { integer = [0, 1] } }\n",
     "random.seed.x: not a field of the template", ""),
    ("[[plot]]\nx = 'cycle_time'\ny = 'run'\nkey = 'distance_m'\n",
     "plot[0].x: 'cycle_time': give a column", ""),
    ("[grid]\ncycle_time = [3]\n[[plot]]\nx = 'cycle_time'\ny = 'run'\nkey = 'nope'\n",
     "plot[0].key: 'nope'", ""),
    (("[grid]\ncycle_time = [3]\n[[plot]]\nx = 'cycle_time'\ny = 'run'\nkey = 'fell'\n"
     "aggregate = 'avg'\n"), "plot[0].aggregate: 'avg'", "mean, median"),
    (("[grid]\ncycle_time = [3]\n[[plot]]\nkind = 'success'\nx = 'cycle_time'\ny = 'run'\n"
     "condition = 'not flel'\n"), "plot[0].condition: 'not flel': no column 'flel'", ""),
    (("[grid]\ncycle_time = [3]\n[[plot]]\nx = 'cycle_time'\ny = 'run'\nkey = 'fell'\n"
     "file = 'a.gif'\n"), "plot[0].file: ", ".gif"),
    ("[grid]\ncycle_time = [3]\n[[plot]]\nkind = 'bar'\nx = 'cycle_time'\ny = 'run'\n",
     "plot[0].kind: 'bar'", ""),
]  # fmt: skip


@pytest.mark.parametrize(("text", "where", "also"), BAD, ids=[b[1][:40] for b in BAD])
def test_bad_study(tmp_path: Path, text: str, where: str, also: str) -> None:
    built()
    with pytest.raises(SweepError) as err:
        study_of(tmp_path, text, name="bad.toml")
    msg = str(err.value)
    assert msg.startswith(f"{tmp_path / 'bad.toml'}: "), msg
    assert where in msg, msg
    assert also in msg, msg


def test_bad_per_leg_count_names_the_run(tmp_path: Path) -> None:
    with pytest.raises(SweepError, match=r"random\.hip_speed_scale: legs = 4 draws 4 values, "
                       r"but machine 'hexapod' \(run 0\) has 6 legs"):  # fmt: skip
        ex.expand(
            study_of(
                tmp_path,
                '[fixed]\nmachine = "hexapod"\n[random]\nsamples = 1\n'
                "hip_speed_scale = { uniform = [1, 2], legs = 4 }\n",
            )
        )


def test_cli_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\ncycle_time = 3\n")
    done = locomata("sweep", str(bad), "-o", str(tmp_path / "o"), "--json")
    assert done.returncode == 2
    doc = json.loads(done.stdout)
    assert doc["file"] == str(bad) and "grid.cycle_time: 3" in doc["error"]
    assert doc["error"] in done.stderr
    for args, text in [
        ((str(EXAMPLE), "--workers", "0"), "--workers: 0 is outside 1..256"),
        ((str(EXAMPLE), "--workers", "2", "--scheduler", "tcp://x:1"), "--workers sets"),
        ((str(EXAMPLE),), "give -o DIR"),
        ((str(EXAMPLE), "-o", str(tmp_path / "o"), "--host-sim", str(tmp_path / "nope")),
         "host_sim not found at"),
        ((str(tmp_path / "none.toml"), "--dry-run"), "cannot read the study"),
    ]:  # fmt: skip
        done = locomata("sweep", *args, "--json")
        assert done.returncode == 2, done.stderr
        assert text in json.loads(done.stdout)["error"], done.stdout


def test_dry_run_json() -> None:
    done = locomata("sweep", str(EXAMPLE), "--dry-run", "--json")
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    runs = ex.expand(sp.load(EXAMPLE))
    assert doc["runs"] == doc["unique_runs"] == 6
    assert list(doc) == ["study", "runs", "unique_runs", "host_sim", "columns", "items"]
    assert list(doc["items"][0]) == [
        "run",
        "hash",
        "sample",
        "cell",
        "columns",
        "argv",
        "files",
    ]
    assert [i["argv"] for i in doc["items"]] == [list(r.argv) for r in runs]
    assert [i["hash"] for i in doc["items"]] == [r.hash for r in runs]
    text = locomata("sweep", str(EXAMPLE), "--dry-run").stdout.splitlines()
    assert text[0].startswith("# example: 6 runs (6 distinct) of ")
    assert len(text) == 7


# ---- sweeps ----------------------------------------------------------------------------------


def direct(
    argv: tuple[str, ...] | list[str], files: dict[str, str], cwd: Path
) -> dict[str, Any]:
    for name, content in files.items():
        (cwd / name).write_text(content)
    done = subprocess.run(
        [str(built()), *argv],
        capture_output=True,
        text=True,
        cwd=cwd,
        check=False,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def deterministic(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def counting_host_sim(tmp_path: Path) -> tuple[Path, Path]:
    """A host_sim that counts its invocations (one line each) and runs the real one."""
    count = tmp_path / "count"
    wrapper = tmp_path / "host_sim_counted"
    wrapper.write_text(f'#!/bin/sh\necho x >> "{count}"\nexec "{built()}" "$@"\n')
    wrapper.chmod(0o755)
    return wrapper, count


def invocations(count: Path) -> int:
    return len(count.read_text().splitlines()) if count.exists() else 0


@pytest.fixture(scope="module")
def example_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    built()
    out = tmp_path_factory.mktemp("example") / "out"
    done = locomata("sweep", str(EXAMPLE), "-o", str(out), "--workers", "2", "--json")
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert (doc["runs"], doc["ran"], doc["ok"], doc["skipped"], doc["workers"]) == (
        6,
        6,
        6,
        0,
        2,
    )
    assert doc["scheduler"].startswith("tcp://127.0.0.1:")
    assert list(doc) == [
        "study", "dir", "runs", "unique_runs", "skipped", "ran", "ok", "failed", "errors",
        "recorded", "wall_time_s", "run_rate_hz", "workers", "scheduler", "host_sim",
        "records", "parquet", "csv", "plots", "error_messages",
    ]  # fmt: skip
    assert doc["run_rate_hz"] == pytest.approx(6 / doc["wall_time_s"])
    assert doc["parquet"] == str(out / "results.parquet") and len(doc["plots"]) == 2
    return out


def test_example_sweep_rows_equal_direct_runs(
    example_dir: Path, tmp_path: Path
) -> None:
    tbl = res.read_table(example_dir)
    rows = tbl.to_pylist()
    study = sp.load(EXAMPLE)
    runs = ex.expand(study)
    assert tbl.column_names == study.columns()
    assert [r["hash"] for r in rows] == [r.hash for r in runs]
    records = res.load_records(example_dir / res.RECORDS)
    for run, row in zip(runs, rows, strict=True):
        assert (
            row["status"] == "ok" and row["exit_status"] == 0 and row["error"] is None
        )
        alone = direct(run.argv, run.files, tmp_path)
        assert deterministic(records[run.hash]["summary"]) == deterministic(alone)
        for k in study.keep:
            assert row[k] == alone[k], k
        assert row["argv"] == " ".join(run.argv)
    assert (example_dir / "study.toml").read_text() == EXAMPLE.read_text()


def test_parquet_and_csv_equal(example_dir: Path) -> None:
    tbl = res.read_table(example_dir)
    assert res.read_csv(example_dir, tbl.schema).to_pylist() == tbl.to_pylist()
    types = {f.name: str(f.type) for f in tbl.schema}
    assert types["cycle_time"] == "double" and types["controller"] == "string"
    assert types["fell"] == "bool" and types["faults_walking"] == "int64"


def test_study_plots_and_sweep_plot(example_dir: Path, tmp_path: Path) -> None:
    plots = sorted(p.name for p in (example_dir / "plots").iterdir())
    assert plots == [
        "heatmap_distance_m_cycle_time_controller.png",
        "success_cycle_time_controller.png",
    ]
    for name in plots:
        assert (example_dir / "plots" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = res.read_table(example_dir).to_pylist()
    out = tmp_path / "h.png"
    done = locomata("sweep-plot", str(example_dir), "-x", "cycle_time", "-y", "controller",
                    "--key", "distance_m", "-o", str(out), "--json")  # fmt: skip
    assert done.returncode == 0, done.stderr
    info = json.loads(done.stdout)
    assert info["x_values"] == [3, 4.5, 6] and info["y_values"] == ["sync", "async"]
    for i, c in enumerate(info["y_values"]):
        for j, t in enumerate(info["x_values"]):
            (d,) = [
                r["distance_m"]
                for r in rows
                if r["controller"] == c and r["cycle_time"] == t
            ]
            assert info["values"][i][j] == pytest.approx(d)
    assert out.read_bytes()[:4] == b"\x89PNG"
    # the mean over the pooled column: x = controller alone over the cycle times
    done = locomata("sweep-plot", str(example_dir), "-x", "controller", "-y", "controller",
                    "--key", "distance_m", "--aggregate", "max", "-o", str(out), "--json")  # fmt: skip
    info = json.loads(done.stdout)
    best = max(r["distance_m"] for r in rows if r["controller"] == "sync")
    assert info["values"][0][0] == pytest.approx(best) and info["cell_runs"][0][0] == 3
    # a success map with --where
    cond = "not fell and observed_matches_commanded"
    done = locomata("sweep-plot", str(example_dir), "-x", "cycle_time", "-y", "controller",
                    "--success", cond, "--where", "cycle_time >= 4.5", "-o", str(out), "--json")  # fmt: skip
    info = json.loads(done.stdout)
    assert info["x_values"] == [4.5, 6] and info["runs"] == 4
    for i, c in enumerate(info["y_values"]):
        for j, t in enumerate(info["x_values"]):
            (r,) = [r for r in rows if r["controller"] == c and r["cycle_time"] == t]
            assert info["values"][i][j] == float(
                not r["fell"] and r["observed_matches_commanded"]
            )
    for args, text in [
        (("--key", "distance_m", "--success", "fell"), "give --key KEY"),
        (("--key", "nope"), "no column 'nope'"),
        (("--success", "fell and"), "expected a column name"),
        (("--success", "fell", "--aggregate", "max"), "--aggregate goes with --key"),
        (("--key", "distance_m", "--where", "cycle_time > 100"), "no runs to draw"),
    ]:
        done = locomata("sweep-plot", str(example_dir), "-x", "cycle_time", "-y", "controller",
                        *args, "-o", str(out), "--json")  # fmt: skip
        assert done.returncode == 2 and text in json.loads(done.stdout)["error"], (
            done.stdout
        )
    done = locomata("sweep-plot", str(tmp_path), "-x", "a", "-y", "b", "--key", "c", "-o",
                    str(out))  # fmt: skip
    assert done.returncode == 2 and "results.parquet: no such file" in done.stderr
    done = locomata("sweep-plot", str(example_dir), "-x", "a", "-y", "b", "--key", "c", "-o",
                    str(tmp_path / "x.gif"))  # fmt: skip
    assert done.returncode == 2 and ".gif" in done.stderr


def test_resume_skips_recorded_runs(tmp_path: Path) -> None:
    host_sim, count = counting_host_sim(tmp_path)
    spec = tmp_path / "s.toml"
    spec.write_text("[fixed]\nduration = 3\n[grid]\ncycle_time = [3, 6]\n")
    out = tmp_path / "out"

    def sweep(*extra: str) -> dict[str, Any]:
        done = locomata("sweep", str(spec), "-o", str(out), "--workers", "1",
                        "--host-sim", str(host_sim), "--json", *extra)  # fmt: skip
        assert done.returncode == 0, done.stderr
        doc: dict[str, Any] = json.loads(done.stdout)
        return doc

    # every sweep also runs host_sim twice to check the study: --help (the options) and a
    # run of no walking time (the summary's keys, for [study] keep)
    check = 2
    first = sweep()
    assert (first["ran"], first["skipped"]) == (2, 0)
    assert invocations(count) == 2 + check
    again = sweep()
    assert (again["ran"], again["skipped"], again["recorded"]) == (0, 2, 2)
    assert (again["wall_time_s"], again["run_rate_hz"], again["scheduler"]) == (
        0,
        None,
        None,
    )
    assert invocations(count) == 2 + 2 * check  # no run made again
    spec.write_text("[fixed]\nduration = 3\n[grid]\ncycle_time = [3, 6, 9]\n")
    more = sweep()
    assert (more["ran"], more["skipped"]) == (1, 2)
    assert invocations(count) == 2 + 1 + 3 * check  # only the new run
    assert len(res.read_table(out)) == 3
    # a record cut short (a killed sweep) is skipped with a warning; its run is made again
    lines = (out / res.RECORDS).read_text().splitlines()
    (out / res.RECORDS).write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:40])
    cut = sweep()
    assert (cut["ran"], cut["skipped"]) == (1, 2)
    fresh = sweep("--no-resume")
    assert (fresh["ran"], fresh["skipped"]) == (3, 0)
    assert len((out / res.RECORDS).read_text().splitlines()) == 3


def test_failed_and_error_runs_are_rows(tmp_path: Path) -> None:
    built()
    spec = tmp_path / "s.toml"
    # combinational refuses the crawl (not Markov): host_sim exit 2, a result
    spec.write_text(
        '[fixed]\nduration = 3\n[grid]\ncontroller = ["sync", "combinational"]\n'
    )
    out = tmp_path / "out"
    done = locomata("sweep", str(spec), "-o", str(out), "--workers", "1", "--json")
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert (doc["ok"], doc["failed"], doc["errors"]) == (1, 1, 0)
    rows = res.read_table(out).to_pylist()
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert rows[1]["exit_status"] == 2
    assert rows[1]["error"].startswith(
        "--controller combinational refuses gait 'crawl'"
    )
    assert rows[1]["distance_m"] is None
    tbl = res.read_table(out)  # the error text (quotes, colons) survives the CSV
    assert res.read_csv(out, tbl.schema).to_pylist() == rows
    # a host_sim that is not there on the worker: status error, exit 1, made again on resume
    out2 = tmp_path / "out2"
    gone = tmp_path / "gone"
    gone.write_text("#!/bin/sh\nexit 0\n")
    gone.chmod(0o755)
    done = locomata("sweep", str(spec), "-o", str(out2), "--workers", "1",
                    "--host-sim", str(gone), "--json")  # fmt: skip
    assert done.returncode == 1
    doc = json.loads(done.stdout)
    assert doc["errors"] == 2 and "not a JSON summary" in doc["error_messages"][0]
    assert (
        doc["error"]
        == "2 runs could not be made (status error; a resumed sweep runs them again)"
    )
    assert doc["error"] in done.stderr
    assert [r["status"] for r in res.read_table(out2).to_pylist()] == ["error", "error"]
    done = locomata("sweep", str(spec), "-o", str(out2), "--workers", "1", "--json")
    doc = json.loads(done.stdout)
    assert done.returncode == 0 and (doc["ran"], doc["ok"], doc["failed"]) == (2, 1, 1)


def test_progress_only_on_a_terminal(tmp_path: Path) -> None:
    built()
    spec = tmp_path / "s.toml"
    spec.write_text("[fixed]\nduration = 2\n[grid]\nseed = [1, 2, 3]\n")
    done = locomata("sweep", str(spec), "-o", str(tmp_path / "a"), "--workers", "1")
    assert (
        done.returncode == 0 and "run/s" not in done.stderr and "3/3" not in done.stderr
    )
    main, sub = pty.openpty()
    fcntl.ioctl(sub, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    try:
        p = subprocess.run(
            [str(LOCOMATA), "sweep", str(spec), "-o", str(tmp_path / "b"), "--workers", "1"],
            stdout=subprocess.PIPE, stderr=sub, text=True, timeout=300, check=False,
        )  # fmt: skip
        os.close(sub)
        chunks = []
        while True:
            try:
                data = os.read(main, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
    finally:
        os.close(main)
    err = b"".join(chunks).decode(errors="replace")
    assert p.returncode == 0
    assert "3/3" in err and "run/s" in err
    for quiet in ("--json", "--no-progress"):
        assert "3/3" not in on_a_terminal(
            [str(LOCOMATA), "sweep", str(spec), "-o", str(tmp_path / "b"), "--workers", "1",
             "--no-resume", quiet]
        )  # fmt: skip


def on_a_terminal(cmd: list[str]) -> str:
    """What ``cmd`` writes on stderr when stderr is a terminal (100 columns)."""
    main, sub = pty.openpty()
    fcntl.ioctl(sub, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    try:
        p = subprocess.run(
            cmd, stdout=subprocess.PIPE, stderr=sub, timeout=300, check=False
        )
        os.close(sub)
        chunks = []
        while True:
            try:
                data = os.read(main, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
    finally:
        os.close(main)
    assert p.returncode == 0
    return b"".join(chunks).decode(errors="replace")


def test_help_states_the_defaults() -> None:
    text = locomata("sweep", "--help").stdout
    for s in ("--scheduler", "--workers", "default: the machine's cores", "--no-resume",
              "--dry-run", "--host-sim", "host_sim/host_sim", "--no-progress"):  # fmt: skip
        assert s in " ".join(text.split()), s
    assert sp.DEFAULT_HOST_SIM == ROOT / "host_sim" / "host_sim"
    text = " ".join(locomata("sweep-plot", "--help").stdout.split())
    assert "default mean" in text and "(default 110)" in text


def test_study_defaults(tmp_path: Path) -> None:
    s = study_of(tmp_path, "", name="plain.toml")
    assert (s.name, s.seed, s.timeout_s, s.description) == ("plain", 0, 600.0, "")
    assert s.keep == (
        "distance_m", "mean_speed_mps", "fell", "observed_matches_commanded", "faults_walking",
        "min_stability_margin_m", "cycles",
    )  # fmt: skip
    assert s.host_sim == ROOT / "host_sim" / "host_sim"
    (run,) = ex.expand(s)
    assert run.argv == ("--time-every", "0", "--json", "--no-progress")
    s = study_of(tmp_path, '[study]\nhost_sim = "bin/hs"\n', host_sim=None)
    assert s.host_sim == tmp_path / "bin" / "hs"
    # --host-sim (the argument of load) wins over the study's
    s = study_of(tmp_path, '[study]\nhost_sim = "bin/hs"\n', host_sim=NO_HOST_SIM)
    assert s.host_sim == NO_HOST_SIM
    # uniform draws keep 4 decimals by default
    s = study_of(
        tmp_path, "[random]\nsamples = 50\ncycle_time = { uniform = [1, 9] }\n"
    )
    assert all(
        round(r.columns["cycle_time"], 4) == r.columns["cycle_time"]
        for r in ex.expand(s)
    )
    assert any(
        round(r.columns["cycle_time"], 3) != r.columns["cycle_time"]
        for r in ex.expand(s)
    )


def test_timeout_is_an_error_row(tmp_path: Path) -> None:
    slow = tmp_path / "slow"
    slow.write_text('#!/bin/sh\ncase "$1" in --help) exit 0;; esac\nsleep 30\n')
    slow.chmod(0o755)
    spec = tmp_path / "s.toml"
    spec.write_text(
        f'[study]\nhost_sim = "{slow}"\ntimeout_s = 0.5\n[fixed]\nduration = 1\n'
    )
    done = locomata(
        "sweep", str(spec), "-o", str(tmp_path / "o"), "--workers", "1", "--json"
    )
    assert done.returncode == 1
    doc = json.loads(done.stdout)
    assert doc["errors"] == 1 and doc["error_messages"] == [
        "run 0: timed out after 0.5 s"
    ]


@pytest.mark.parametrize(
    ("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)]
)
def test_interrupted_sweep_keeps_its_rows_and_resumes(
    tmp_path: Path, sig: signal.Signals, status: int
) -> None:
    built()
    spec = tmp_path / "s.toml"
    spec.write_text(
        "[fixed]\nduration = 120\n[grid]\nseed = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"
    )
    out = tmp_path / "out"
    # SIGINT as a terminal's Ctrl-C gives it: a background job of a shell without job control
    # (e.g. `make test &` in a script) inherits it ignored, and Python then keeps it ignored
    # (through a launcher that sets SIGINT's default action and execs the sweep: exec keeps it)
    argv = [str(LOCOMATA), "sweep", str(spec), "-o", str(out), "--workers", "1"]
    launch = "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
    launch += "os.execv(sys.argv[1], sys.argv[1:])"
    p = subprocess.Popen(
        [sys.executable, "-c", launch, *argv],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        records = out / res.RECORDS
        deadline = time.monotonic() + 120
        while not (records.exists() and records.read_text().count("\n") >= 2):
            assert p.poll() is None and time.monotonic() < deadline, p.communicate()
            time.sleep(0.05)
        p.send_signal(sig)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == status, err
    assert (
        f"interrupted by {sig.name}: " in err
        and "run the same command again to resume" in err
    )
    assert "Traceback" not in err
    kept = res.read_table(out).to_pylist()
    assert 2 <= len(kept) < 10 and all(r["status"] == "ok" for r in kept)
    done = locomata("sweep", str(spec), "-o", str(out), "--workers", "1", "--json")
    doc = json.loads(done.stdout)
    assert (
        done.returncode == 0
        and doc["skipped"] == len(kept)
        and doc["ran"] == 10 - len(kept)
    )
    assert len(res.read_table(out)) == 10


def test_scheduler_that_is_not_there(tmp_path: Path) -> None:
    built()
    done = locomata("sweep", str(EXAMPLE), "-o", str(tmp_path / "o"), "--scheduler",
                    "tcp://127.0.0.1:9", "--json")  # fmt: skip
    assert done.returncode == 1
    assert json.loads(done.stdout)["error"] == (
        "cannot connect to the scheduler tcp://127.0.0.1:9: Connection refused"
    )
    done = locomata(
        "sweep", str(EXAMPLE), "-o", str(tmp_path / "o"), "--scheduler", "here"
    )
    assert (
        done.returncode == 2
        and "'here': give an address such as tcp://HOST:8786" in done.stderr
    )


def test_options_not_in_help_are_probed(tmp_path: Path) -> None:
    """host_sim takes --iterations without listing it in --help: asked directly, it is an
    option (one that takes a value); --bogus is not."""
    built()
    s = study_of(tmp_path, "[fixed]\niterations = 0\n[grid]\nbench = [true, false]\n")
    assert [r.argv[:3] for r in ex.expand(s)] == [
        ("--bench", "--iterations", "0"), ("--iterations", "0", "--time-every"),
    ]  # fmt: skip
    with pytest.raises(
        SweepError, match=r"fixed\.iterations: true: --iterations takes a value"
    ):
        study_of(tmp_path, "[fixed]\niterations = true\n")


def test_conditions() -> None:
    from locomata.sweep import plots

    cols = ["fell", "ok", "n", "name", "x"]
    rows = [
        {"fell": False, "ok": True, "n": 0, "name": "async", "x": 1.5},
        {"fell": True, "ok": True, "n": 2, "name": "sync", "x": None},
        {"fell": None, "ok": None, "n": None, "name": "sync", "x": None},  # no summary
    ]

    def hits(text: str) -> list[int]:
        p = plots.parse_condition(text, cols)
        return [i for i, r in enumerate(rows) if p(r)]

    assert hits("not fell") == [0]  # null is neither true nor false
    assert hits("fell") == [1]
    assert hits("not fell and ok") == [0]
    assert hits("fell or n == 0") == [0, 1]
    assert hits("n != 0") == [1]  # a comparison with null is false
    assert hits("n >= 0 and n < 2") == [0]
    assert hits("n > 0 or n <= 0") == [0, 1]
    assert hits("name == sync") == [1, 2]
    assert hits("name == 'async'") == [0]
    assert hits('name == "sync" and not fell') == []
    assert hits("x == null") == [1, 2]
    assert hits("ok == true and fell == false") == [0]
    for bad, msg in [
        ("", "an empty condition"),
        ("fel", "no column 'fel'"),
        ("fell and", "expected a column name, got the end"),
        ("n ==", "expected a value after n =="),
        ("fell ok", "unexpected 'ok'"),
        ("n = 0", "cannot read the condition at '= 0' (compare with ==)"),
    ]:
        with pytest.raises(ValueError, match=re.escape(msg)):
            plots.parse_condition(bad, cols)


def test_aggregates_and_axes() -> None:
    from locomata.sweep import plots

    rows = [
        {"a": "p", "b": "2/3", "v": 1.0},
        {"a": "p", "b": "2/3", "v": 3.0},
        {"a": "p", "b": "2/3", "v": None},
        {"a": "q", "b": "1/2", "v": True},
        {"a": "q", "b": "1/2", "v": False},
    ]
    # text in first-seen order, numbers (also p/q text) ascending
    assert plots.axis_values(["p", "q", "p"]) == ["p", "q"]
    assert plots.axis_values(["2/3", "1/2", 0.6]) == ["1/2", 0.6, "2/3"]
    assert plots.axis_values([3, None, 1]) == [1, 3, None]
    want = {
        "mean": (2.0, 0.5), "median": (2.0, 0.5), "min": (1.0, 0.0), "max": (3.0, 1.0),
        "sum": (4.0, 1.0), "count": (2.0, 2.0), "std": (1.0, 0.5),
    }  # fmt: skip
    assert set(want) == set(sp.AGGREGATES)
    for how, (p, q) in want.items():
        g = plots.grid_of(rows, "a", "b", key="v", aggregate=how)
        assert g["x_values"] == ["p", "q"] and g["y_values"] == ["1/2", "2/3"]
        assert g["values"] == [[None, q], [p, None]], how
        assert g["runs"] == [[0, 2], [3, 0]]


def test_inject_alternatives(tmp_path: Path) -> None:
    s = study_of(
        tmp_path,
        '[fixed]\ninject = "slow:leg=1,joint=hip,scale=0.5@2"\n',
    )
    assert ex.expand(s)[0].argv[:2] == ("--inject", "slow:leg=1,joint=hip,scale=0.5@2")
    s = study_of(
        tmp_path,
        '[grid]\ninject = ["drop:rate=0.1@5", ["stuck:leg=1,signal=h1,value=0@8", '
        '"drop:rate=0.1@5"]]\n',
    )
    a, b = (r.argv for r in ex.expand(s))
    assert a[:2] == ("--inject", "drop:rate=0.1@5")
    # the order given is kept (host_sim lists the injections in that order)
    assert b[:4] == (
        "--inject",
        "stuck:leg=1,signal=h1,value=0@8",
        "--inject",
        "drop:rate=0.1@5",
    )


def test_results_that_cannot_be_written(tmp_path: Path) -> None:
    built()
    spec = tmp_path / "s.toml"
    spec.write_text("[fixed]\nduration = 1\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.parquet").mkdir()  # a directory where the table goes
    done = locomata("sweep", str(spec), "-o", str(out), "--workers", "1", "--json")
    assert done.returncode == 1, done.stderr
    msg = json.loads(done.stdout)["error"]
    assert msg.startswith("cannot write the results: ") and "results.parquet" in msg
    assert "Traceback" not in done.stderr
    # the run itself was recorded
    assert len(res.load_records(out / res.RECORDS)) == 1
    f = tmp_path / "file"
    f.write_text("")
    done = locomata("sweep", str(spec), "-o", str(f), "--json")
    assert done.returncode == 2 and "-o " in json.loads(done.stdout)["error"]


@pytest.mark.parametrize(
    "path", sorted((ROOT / "studies").glob("*.toml")), ids=lambda p: p.name
)
def test_every_kept_study_reads_and_is_listed(path: Path) -> None:
    built()
    study = sp.load(path)
    assert ex.expand(study)
    assert f"]({path.name})" in (ROOT / "studies" / "README.md").read_text()


def test_doc_rate_study(tmp_path: Path) -> None:
    """The rate study's file in docs/studies.md is studies/rate_claim.toml (its sections) and
    expands to the runs the doc states."""
    built()
    doc = (ROOT / "docs" / "studies.md").read_text()
    block = doc.split("### Example: the rate study's file")[1].split("```toml\n")[1]
    block = block.split("```")[0]
    kept = (ROOT / "studies" / "rate_claim.toml").read_text()
    assert block == kept[kept.index("[study]") :]
    study = study_of(tmp_path, block, name="rates.toml")
    runs = ex.expand(study)
    assert len(runs) == 9000
    assert " ".join(runs[0].argv) == (
        "--controller sync --cycle-time 6 --duration 30 --gait crawl --hip-rate-profile "
        "walk:lo=0.75,hi=1.3,sigma=0.1,dt=2,seed=3246563638 --machine quadruped --time-every 0 "
        "--transfer-speed-scale 1:0.871,2:0.895,3:1.134,4:0.869 --json --no-progress"
    )
    assert [r.columns["controller"] for r in runs[:3]] == [
        "sync",
        "async",
        "async_robust",
    ]
    assert [r.argv[4:] for r in runs[1:3]] == [runs[0].argv[4:]] * 2
    assert runs[3].columns["gait"] == "hexapod_wave"
    assert runs[3].columns["transfer_speed_scale"] == (
        "1:0.871,2:0.895,3:1.134,4:0.869,5:0.804,6:0.926"
    )
