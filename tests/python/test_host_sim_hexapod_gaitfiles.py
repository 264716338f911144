"""Hexapod gaits from --gait-file that are not the catalog's (issue 11: "also for hexapod gaits
from --gait-file that are statically stable on the machine"): other duty factors and other
phase arrangements, each made from its gait formula by the theory (Theorem 3) and walked
under every controller its properties allow.  "Walks" is issue 11's criterion (not fallen,
least static margin > 0, the observed matrix the commanded one in >= 90 % of the steady
cycles, >= 80 % of the kinematic prediction).  The arrangements that do not walk on this
machine are in docs/simulator.md ("Hexapod gaits from files"), with why."""

from __future__ import annotations

import json
import subprocess
from fractions import Fraction as F
from pathlib import Path
from typing import Any

import pytest
from locomata.theory.core import Formula
from locomata.theory.properties import is_connected, markov

from tests.python.host_sim_binary import built

#: name -> (beta, phi_2..phi_6), legs L1 R1 L2 R2 L3 R3; none of them a catalog gait
GAITS = {
    # the tripod with overlap: all six feet down between the tripods' transfers (4 rows)
    "tripod_7_12": (F(7, 12), (F(1, 2), F(1, 2), 0, 0, F(1, 2))),
    # a ripple whose pairs are a quarter cycle apart (4 rows, singular, Markov)
    "ripple_quarters": (F(3, 4), (F(1, 2), F(1, 4), F(3, 4), 0, F(1, 2))),
    # the beta = 5/6 wave landing in another order (6 rows, singular, Markov)
    "wave_5_6_other_order": (F(5, 6), (F(1, 2), F(1, 3), F(5, 6), F(2, 3), F(1, 6))),
    # two legs up at a time, never two of one side's neighbours (6 rows, singular, Markov)
    "beta_2_3_mixed": (F(2, 3), (F(1, 2), F(1, 3), F(5, 6), F(2, 3), F(1, 6))),
}


def realization(beta: F, phi: tuple[Any, ...]) -> tuple[list[str], list[int]]:
    f = Formula.make([beta] * 6, list(phi))
    u = f.realize(f.min_whole_tau(), whole=True)
    return u.matrix.strings(), [int(d) for d in u.durations]


def controllers(rows: list[str]) -> list[str]:
    from locomata.theory.core import GaitMatrix

    g = GaitMatrix.from_strings(rows)
    out = ["sync"]
    if markov(g).markov:
        out.append("combinational")
    if is_connected(g):
        out += ["async", "async_robust"]
    return out


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(built()), "--no-progress", "--json", "--machine", "hexapod", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )


@pytest.mark.parametrize("name", sorted(GAITS))
def test_other_hexapod_gaits_from_files_walk_under_every_controller_they_allow(
    name: str, tmp_path: Path
) -> None:
    rows, durations = realization(*GAITS[name])
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps({"matrix": rows, "durations": durations}))
    allowed = controllers(rows)
    for ctrl in ("sync", "combinational", "async", "async_robust"):
        proc = run("--gait-file", str(p), "--controller", ctrl, "--duration", "40")
        if ctrl not in allowed:
            # refused before the walk, with the theory's reason
            assert proc.returncode == 2, (ctrl, proc.stdout)
            assert f"--controller {ctrl} refuses gait" in proc.stderr
            continue
        assert proc.returncode == 0, (ctrl, proc.stderr)
        s = json.loads(proc.stdout)
        where = f"{name} under {ctrl}"
        assert s["fell"] is False, where
        assert s["min_stability_margin_m"] > 0, where
        assert s["steady_cycles"] >= 3, where
        assert s["matching_cycles"] >= 0.9 * s["steady_cycles"], where
        assert s["distance_ratio"] >= 0.8, where
        assert [f for f in s["faults"] if f.get("walking")] == [], where


def test_the_files_are_what_their_formulas_say() -> None:
    # the tripod with overlap: three legs at a time, all six down between
    rows, durations = realization(*GAITS["tripod_7_12"])
    assert rows == ["000000", "011001", "000000", "100110"]
    assert durations == [1, 5, 1, 5]
    assert controllers(rows) == ["sync"]  # singular, and 000000 has two predecessors
    rows, _ = realization(*GAITS["ripple_quarters"])
    assert len(rows) == 4 and controllers(rows) == ["sync", "combinational"]
