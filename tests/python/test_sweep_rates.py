"""Issue 13 item 5, the small version CI runs: studies/rates_ci.toml (2 random rate profiles x
the crawl, the hexapod's wave and ripple x sync, async, async_robust: 18 runs of 60 s) through
``locomata sweep``.  The paper's claim: the asynchronous controllers keep the commanded
sequence whatever the rates -- no fall, no fault, the commanded gait in every steady cycle --
on every profile; every controller and gait walks the same profiles (the draws belong to the
sample), and the profiles stay inside the bounds of docs/simulator.md ("The bounds")."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from locomata.sweep import expand as ex
from locomata.sweep import results as res
from locomata.sweep import spec as sp

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "rates_ci.toml"
FULL = ROOT / "studies" / "rates.toml"


def test_the_small_study_is_the_full_one_with_fewer_samples() -> None:
    built()
    small, full = sp.load(STUDY), sp.load(FULL)
    assert (small.samples, full.samples) == (2, 1000)
    assert (small.seed, small.fixed, small.grid, small.cells, small.draws, small.keep) == (
        full.seed, full.fixed, full.grid, full.cells, full.draws, full.keep,
    )  # fmt: skip
    runs = ex.expand(small)
    assert [r.argv for r in runs] == [r.argv for r in ex.expand(full)[: len(runs)]]
    assert len(runs) == 18
    # what docs/studies.md shows of it
    assert " ".join(runs[0].argv) == (
        "--controller sync --cycle-time 6 --duration 60 --gait crawl --hip-rate-profile "
        "walk:lo=0.75,hi=1.3,sigma=0.1,dt=2,seed=1416409364 --machine quadruped --time-every 0 "
        "--transfer-speed-scale 1:0.876,2:1.042,3:0.815,4:0.814 --json --no-progress"
    )
    assert [r.columns["controller"] for r in runs[:3]] == [
        "sync",
        "async",
        "async_robust",
    ]
    assert runs[3].columns["gait"] == "hexapod_wave"
    assert runs[3].columns["transfer_speed_scale"] == (
        "1:0.876,2:1.042,3:0.815,4:0.814,5:1.198,6:0.814"
    )
    doc = (ROOT / "docs" / "studies.md").read_text()
    block = doc.split("The heart of `studies/rates.toml`:")[1].split("```toml\n")[1]
    block = block.split("```")[0]
    text = FULL.read_text()
    for part in block.strip().split("\n\n"):
        assert part in text, part


def test_async_controllers_walk_every_rate_profile(tmp_path: Path) -> None:
    built()
    out = tmp_path / "rates"
    done = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "locomata"), "sweep", str(STUDY), "-o", str(out),
         "--json"],
        capture_output=True, text=True, timeout=900, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["ok"] == 18
    rows = res.read_table(out).to_pylist()
    for sample in (0, 1):
        group = [r for r in rows if r["sample"] == sample]
        assert len(group) == 9
        assert len({r["hip_rate_profile"] for r in group}) == 1
        assert len({r["transfer_speed_scale"].split(",")[0] for r in group}) == 1
    for r in rows:
        assert (
            0.75 <= r["hip_rate_min"] <= r["hip_rate_mean"] <= r["hip_rate_max"] <= 1.3
        )
        scales = [float(p.split(":")[1]) for p in r["transfer_speed_scale"].split(",")]
        assert len(scales) == (4 if r["gait"] == "crawl" else 6)
        assert all(0.8 <= s <= 1.2 for s in scales)
        if r["controller"] in ("async", "async_robust"):
            walked = (
                not r["fell"]
                and r["faults_walking"] == 0
                and r["observed_matches_commanded"]
                and r["steady_cycles"] >= 5
                and r["matching_cycles"] == r["steady_cycles"]
            )
            assert walked, r
