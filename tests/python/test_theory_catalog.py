"""The catalog (tools/locomata/data/catalog.json) and nearest-gait search."""

from __future__ import annotations

import json
from fractions import Fraction

from locomata.theory import (
    GaitMatrix,
    Realization,
    hildebrand_gaits,
    is_connected,
    load_catalog,
    markov,
    nearest_catalog_gait,
)
from locomata.theory.catalog import CATALOG_PATH, catalog_json


def test_committed_catalog_is_the_generated_one() -> None:
    assert CATALOG_PATH.read_text("utf-8") == catalog_json()


def test_first_five_are_fig1_crawl_eq6_trot_eq7_slow_trot_walk_pace() -> None:
    cat = load_catalog()
    assert [e.name for e in cat[:5]] == ["crawl", "trot", "slow_trot", "walk", "pace"]
    crawl, trot, slow, walk, pace = cat[:5]
    assert crawl.matrix.strings() == [
        "0000",
        "0001",
        "0000",
        "0100",
        "0000",
        "0010",
        "0000",
        "1000",
    ]
    assert [int(t) for t in crawl.realization.durations] == [2, 1, 2, 1, 2, 1, 2, 1]
    assert trot.matrix.strings() == ["0110", "1001"]
    assert slow.matrix.strings() == ["0000", "0110", "0000", "1001"]
    assert (
        is_connected(walk.matrix) and markov(walk.matrix).markov
    )  # Theorem 6's example
    f = pace.formula
    assert f.phase(3) == 0 and f.phase(4) == f.phase(2) == Fraction(
        1, 2
    )  # laterals in phase
    assert pace.matrix.n == 2


def test_ids_are_positions_and_entries_are_canonical_with_integer_durations() -> None:
    doc = json.loads(CATALOG_PATH.read_text("utf-8"))
    for i, item in enumerate(doc["gaits"]):
        assert item["id"] == i
        u = Realization.make(item["matrix"], item["durations"])
        assert u.matrix.is_canonical()
        assert all(isinstance(t, int) and t > 0 for t in item["durations"])
        f = u.formula()
        assert item["beta"] == [str(x) for x in f.beta]
        assert item["phi"] == [str(x) for x in f.phi]
        assert isinstance(item["tau"], int) and item["tau"] == u.tau  # docs/json.md
        for key in ("name", "source", "description", "legs", "connected", "markov"):
            assert key in item


def test_the_16_regular_symmetric_connected_gaits_follow_in_hildebrand_order() -> None:
    cat = load_catalog()
    faces = [h for h in hildebrand_gaits() if h.connected]
    rest = cat[5:]
    assert len(rest) == 16 == len(faces)
    for e, h in zip(rest, faces, strict=True):
        assert e.matrix == h.matrix
        f = e.formula
        assert len(set(f.beta)) == 1  # regular
        assert f.phi[0] == Fraction(1, 2) and (f.phi[2] - f.phi[1]) % 1 == Fraction(
            1, 2
        )
        assert e.name.startswith("rs_")


def test_nearest_gait_of_the_crawl_is_the_crawl_at_distance_0() -> None:
    g = GaitMatrix.from_strings(
        ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]
    )
    m = nearest_catalog_gait(g, ["11/12"] * 4, ["1/2", "3/4", "1/4"])
    assert m is not None
    assert m.entry.name == "crawl" and m.same_matrix and m.distance == 0


def test_nearest_gait_prefers_same_matrix_then_formula_distance() -> None:
    # A slightly perturbed measured crawl (floats) with the crawl's matrix rotated.
    rows = ["0100", "0000", "0010", "0000", "1000", "0000", "0001", "0000"]
    m = nearest_catalog_gait(rows, [0.9, 0.91, 0.92, 0.9], [0.5, 0.74, 0.26])
    assert m is not None and m.same_matrix
    # Both "crawl" (beta 11/12) and rs_walk_lateral_43 (beta 7/8) share this matrix;
    # beta near 0.91 is closer to 11/12 = 0.9167 than to 0.875.
    assert m.entry.name == "crawl"
    m2 = nearest_catalog_gait(rows, [0.87, 0.88, 0.875, 0.875], [0.5, 0.75, 0.25])
    assert m2 is not None and m2.entry.name == "rs_walk_lateral_43"


def test_nearest_gait_without_matrix_uses_the_circular_phase_distance() -> None:
    # phi_3 = 0.99 is 0.01 from phi_3 = 0 on the phase circle: the pace.
    m = nearest_catalog_gait(None, ["1/2"] * 4, ["1/2", "99/100", "49/100"])
    assert m is not None and m.entry.name == "pace" and m.distance == Fraction(1, 100)
    assert not m.same_matrix


def test_nearest_gait_for_other_leg_counts_is_none() -> None:
    assert nearest_catalog_gait(None, ["1/2", "1/2"], ["1/2"]) is None
