"""Issue 13 item 2: the ideal machine's static stability (locomata theory stability) against what
host_sim does, for every catalog gait on both machines, with fresh runs (20 s at the defaults,
under the synchronous controller, and the asynchronous one where the gait is connected).

Every gait predicted stable by more than 5 mm walks (no fault, no fall, the commanded matrix
observed, a positive measured margin); every gait predicted unstable by more than 5 mm is
refused before the walk (exit 2: a row with fewer than three feet down) or stopped by a fault
in the safe state, and never falls.  docs/theory.md ("Prediction against measurement") has
the table (bench/stability_table.py)."""

from __future__ import annotations

import json
import subprocess
from functools import cache
from pathlib import Path

import pytest

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
BAND_M = 0.005


def catalog_gaits(legs: int) -> list[str]:
    data = json.loads(
        (ROOT / "tools" / "locomata" / "data" / "catalog.json").read_text()
    )
    entries = data["gaits"] if isinstance(data, dict) else data
    return [str(g["name"]) for g in entries if len(g["matrix"][0]) == legs]


@cache
def predicted_m(machine: str, gait: str) -> float:
    p = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "locomata"), "theory", "stability", "--machine",
         machine, "--gait", gait, "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return float(json.loads(p.stdout)["min_static_margin_m"])


CELLS = [("quadruped", g) for g in catalog_gaits(4)] + [
    ("hexapod", g) for g in catalog_gaits(6)
]


def run(machine: str, gait: str, controller: str) -> tuple[int, dict[str, object]]:
    p = subprocess.run(
        [str(built()), "--no-progress", "--json", "--machine", machine, "--gait", gait,
         "--controller", controller, "--duration", "20"],
        capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    return p.returncode, json.loads(p.stdout)


def test_the_catalog_has_gaits_for_both_machines() -> None:
    assert "crawl" in catalog_gaits(4) and "hexapod_tripod" in catalog_gaits(6)
    assert len(CELLS) == len(catalog_gaits(4)) + len(catalog_gaits(6)) >= 26


@pytest.mark.parametrize(("machine", "gait"), CELLS, ids=lambda v: str(v))
def test_prediction_and_outcome_agree(machine: str, gait: str) -> None:
    pred = predicted_m(machine, gait)
    if abs(pred) <= BAND_M:
        pytest.skip(
            f"predicted margin {pred * 1000:+.1f} mm: within 5 mm of 0, no claim"
        )
    for controller in ("sync", "async"):
        code, s = run(machine, gait, controller)
        if code == 2 and (
            "not connected" in str(s["error"]) or "Markov" in str(s["error"])
        ):
            continue  # the controller cannot run the gait at all: no claim about stability
        if pred > BAND_M:
            assert code == 0, s
            assert not s["fell"] and s["faults_total"] == 0, s["faults"]
            assert s["observed_matches_commanded"] is True
            assert float(s["min_stability_margin_m"]) > 0  # type: ignore[arg-type]
        else:
            if code == 2:
                assert "feet down" in str(s["error"]), s["error"]
                continue
            assert code == 0
            assert not s["fell"]
            assert s["faults_walking"], "predicted unstable, walked without a fault"


def test_the_doc_tables_classification() -> None:
    from bench import stability_table as st

    assert (st.claim(0.03), st.claim(-0.02), st.claim(0.004)) == (
        "stable",
        "unstable",
        "marginal",
    )
    walks = {"outcome": "walks", "min_stability_margin_m": 0.02}
    safe = {
        "outcome": "safe",
        "min_stability_margin_m": -0.08,
        "first_fault": {"name": "contact"},
    }
    markov = {"outcome": "refused", "refusal": "it is not Markov (Definition 15)"}
    feet = {"outcome": "refused", "refusal": "row 0110: 2 feet down"}
    assert st.agrees("stable", [walks, markov]) and not st.agrees(
        "stable", [walks, safe]
    )
    assert st.agrees("unstable", [safe, feet, markov]) and not st.agrees(
        "unstable", [walks]
    )
    assert not st.agrees("unstable", [{"outcome": "falls"}])
    assert st.cell_text(safe) == "safe (contact), -80 mm" and st.cell_text(feet) == (
        "refused: < 3 feet"
    )
