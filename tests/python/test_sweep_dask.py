"""Issue 13 item 6: real distributed processes.  A ``dask scheduler`` and two ``dask worker``
processes (the venv's dask CLI, random free ports, stopped even when the test fails) run a
40-run study through ``locomata sweep --scheduler``; every row is compared with the same
study on the default LocalCluster and with host_sim run directly (the deterministic keys:
everything but locomata.sweep.TIMING_KEYS)."""

from __future__ import annotations

import json
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from locomata.sweep import PLACEMENT_COLUMNS, TIMING_KEYS
from locomata.sweep import expand as ex
from locomata.sweep import results as res
from locomata.sweep import spec as sp

from bench.sweep_cluster import local_processes
from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / ".venv" / "bin"

# 4 cells x 2 controllers x 5 cycle times = 40 runs of 4 s walking: the crawl, the hexapod's
# ripple, a gait made from a formula (its file travels with the task) and the crawl with
# frames dropped at random (seeded).
STUDY = """
[study]
name = "dask40"
keep = ["distance_m", "fell", "observed_matches_commanded", "faults_walking", "frames",
        "min_stability_margin_m", "observed_matrix"]

[fixed]
duration = 4

[[cells]]
machine = "quadruped"
gait = "crawl"

[[cells]]
machine = "hexapod"
gait = "hexapod_ripple"

[[cells]]
machine = "quadruped"
gait_formula = { beta = ["5/6"], phi_3 = ["1/4"] }

[[cells]]
machine = "quadruped"
gait = "crawl"
inject = [["drop:rate=0.05@1"]]

[grid]
controller = ["sync", "async"]
cycle_time = [2, 3, 4, 5, 6]
"""


@pytest.fixture(scope="module")
def cluster(
    tmp_path_factory: pytest.TempPathFactory,
) -> Iterator[tuple[str, list[str]]]:
    """A scheduler and two workers on localhost: (the scheduler's address, the workers')."""
    with local_processes(2, tmp_path_factory.mktemp("dask")) as got:
        yield got


def _locomata_modules() -> list[str]:
    import sys

    return sorted(
        m for m in sys.modules if m == "locomata" or m.startswith("locomata.")
    )


def sweep(spec: Path, out: Path, *extra: str) -> dict[str, Any]:
    done = subprocess.run(
        [str(BIN / "locomata"), "sweep", str(spec), "-o", str(out), "--json", *extra],
        capture_output=True, text=True, timeout=600, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    doc: dict[str, Any] = json.loads(done.stdout)
    return doc


def deterministic(rec: dict[str, Any]) -> dict[str, Any]:
    summary = rec["summary"]
    return {
        "status": rec["status"],
        "exit_status": rec["exit_status"],
        "error": rec["error"],
        "argv": rec["argv"],
        "summary": None
        if summary is None
        else {k: v for k, v in summary.items() if k not in TIMING_KEYS},
    }


def test_scheduler_and_two_workers_give_the_rows_of_a_local_cluster_and_of_direct_runs(
    cluster: tuple[str, list[str]], tmp_path: Path
) -> None:
    built()
    address, workers = cluster
    spec = tmp_path / "dask40.toml"
    spec.write_text(STUDY)
    runs = ex.expand(sp.load(spec))
    assert len(runs) == 40 and len({r.hash for r in runs}) == 40
    remote = sweep(spec, tmp_path / "remote", "--scheduler", address)
    assert (remote["ran"], remote["workers"], remote["scheduler"]) == (40, 2, address)
    local = sweep(spec, tmp_path / "local")
    assert local["ran"] == 40 and local["workers"] == (os.cpu_count() or 1)
    assert local["scheduler"] != address
    rrec = res.load_records(tmp_path / "remote" / res.RECORDS)
    lrec = res.load_records(tmp_path / "local" / res.RECORDS)
    # both workers ran runs, and only they did
    assert {rrec[r.hash]["worker"] for r in runs} == set(workers)
    statuses = {rrec[r.hash]["status"] for r in runs}
    assert "ok" in statuses and "error" not in statuses
    # run alone where the docs say a row can be repeated: in DIR/files, with the row's argv
    alone_dir = tmp_path / "remote" / "files"
    assert sorted(p.name for p in alone_dir.iterdir()) == sorted(
        {n for r in runs for n in r.files}
    )
    for r in runs:
        assert deterministic(rrec[r.hash]) == deterministic(lrec[r.hash]), r.index
        done = subprocess.run(
            [str(built()), *r.argv], capture_output=True, text=True, cwd=alone_dir,
            timeout=300, check=False,
        )  # fmt: skip
        alone = {
            "status": "ok" if done.returncode == 0 else "failed",
            "exit_status": done.returncode,
            "error": None if done.returncode == 0 else json.loads(done.stdout)["error"],
            "argv": list(r.argv),
            "summary": json.loads(done.stdout) if done.returncode == 0 else None,
        }
        assert deterministic(rrec[r.hash]) == deterministic(alone), r.index
    # the tables are the same apart from where and how long each run ran
    rt = res.read_table(tmp_path / "remote").to_pylist()
    lt = res.read_table(tmp_path / "local").to_pylist()
    assert len(rt) == len(lt) == 40

    def strip(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
        return [
            {k: v for k, v in row.items() if k not in PLACEMENT_COLUMNS} for row in rows
        ]

    assert strip(rt) == strip(lt)
    # the formula gait's file reached the workers: its runs walked a gait-file gait
    formula = [r for r in runs if r.cell == 2]
    assert {
        (row["gait_beta"], row["gait_phi_3"]) for row in rt if row["cell"] == 2
    } == {("5/6", "1/4")}
    assert all(rrec[r.hash]["summary"]["gait"].startswith("gait-") for r in formula)
    # the task module travelled by value: the workers never imported locomata
    from distributed import Client

    client = Client(address, timeout="30s")
    try:
        # a lambda travels by value (a function of this module would need it on the workers)
        loaded = client.run(
            lambda: sorted(
                m for m in __import__("sys").modules if m.split(".")[0] == "locomata"
            )
        )
    finally:
        client.close()
    assert loaded == {w: [] for w in workers}
    # resuming through the scheduler runs nothing again
    again = sweep(spec, tmp_path / "remote", "--scheduler", address)
    assert (again["ran"], again["skipped"]) == (0, 40)
