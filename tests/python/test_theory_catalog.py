"""The catalog (tools/locomata/data/catalog.json) and nearest-gait search."""

from __future__ import annotations

import json
import math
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
from locomata.theory.catalog import (
    CATALOG_PATH,
    HEXAPOD_LEGS,
    CatalogEntry,
    catalog_json,
)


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
    rest = cat[5:21]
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


# ---- the hexapod gaits (ids 21..25) ------------------------------------------------------
# Legs 1 L1, 2 R1, 3 L2, 4 R2, 5 L3, 6 R3 (front to back, odd = left); a row is written leg 1
# leftmost, 1 = raised.  The facts below are issue 11's, checked here without the theory's
# own property functions (is_connected, markov) so that a wrong fact or a wrong function fails.

HEXAPOD_NAMES = [
    "hexapod_wave",
    "hexapod_wave_singular",
    "hexapod_ripple",
    "hexapod_tetrapod",
    "hexapod_tripod",
]


def _hexapods() -> dict[str, CatalogEntry]:
    return {e.name: e for e in load_catalog() if e.realization.legs == 6}


def _connected(rows: list[str]) -> bool:
    """Every row differs from the one before it (cyclically) in exactly one leg."""
    return all(
        sum(a != b for a, b in zip(rows[r], rows[r - 1], strict=True)) == 1
        for r in range(len(rows))
    )


def _markov(rows: list[str]) -> bool:
    """Every state that occurs has one predecessor state (Definition 15), counted here."""
    preds: dict[str, set[str]] = {}
    for r, row in enumerate(rows):
        preds.setdefault(row, set()).add(rows[r - 1])
    return all(len(p) == 1 for p in preds.values())


def test_hexapod_gaits_are_appended_as_ids_21_to_25_after_the_quadrupeds() -> None:
    cat = load_catalog()
    assert len(cat) == 26
    assert [e.name for e in cat[21:]] == HEXAPOD_NAMES
    assert [e.id for e in cat[21:]] == [21, 22, 23, 24, 25]
    assert all(e.realization.legs == 4 for e in cat[:21])
    assert all(e.realization.legs == 6 for e in cat[21:])


def test_hexapod_tripod_rows_reasoned_by_hand() -> None:
    # beta = 1/2, phi_2..phi_6 = 1/2, 1/2, 0, 0, 1/2: legs 1 (L1), 4 (R2), 5 (L3) land at 0 and
    # lift at 1/2; legs 2 (R1), 3 (L2), 6 (R3) land at 1/2 and lift at 1.  In [0, 1/2) the
    # second tripod is raised: 0 1 1 0 0 1; in [1/2, 1) the first: 1 0 0 1 1 0.  tau = 2.
    e = _hexapods()["hexapod_tripod"]
    assert e.matrix.strings() == ["011001", "100110"]
    assert [int(t) for t in e.realization.durations] == [1, 1]
    assert _markov(e.matrix.strings()) and not _connected(e.matrix.strings())


def test_hexapod_tetrapod_rows_reasoned_by_hand() -> None:
    # beta = 2/3, phi = 2/3, 2/3, 1/3, 1/3, 0: pairs by landing phase 0 {L1, R3},
    # 1/3 {R2, L3}, 2/3 {R1, L2}; a pair landing at p is raised in [p - 1/3, p) mod 1.
    # [0, 1/3): {R2, L3} = legs 4, 5 raised: 000110; [1/3, 2/3): legs 2, 3: 011000;
    # [2/3, 1): legs 1, 6: 100001.  tau = 3, each row one tick.
    e = _hexapods()["hexapod_tetrapod"]
    assert e.matrix.strings() == ["000110", "011000", "100001"]
    assert [int(t) for t in e.realization.durations] == [1, 1, 1]
    assert _markov(e.matrix.strings()) and not _connected(e.matrix.strings())


def test_hexapod_wave_is_twelve_rows_connected_not_markov() -> None:
    # Landings at sixths in the order L3 L2 L1 R3 R2 R1: L3 2/3, L2 5/6, L1 0, R3 1/6, R2 1/3,
    # R1 1/2; with beta = 11/12 each leg is raised for the twelfth before its landing, and all
    # six feet are down in between: 000000 alternates with one raised leg, in the order
    # R3 (1/12), R2 (3/12), R1 (5/12), L3 (7/12), L2 (9/12), L1 (11/12).  tau = 12.
    e = _hexapods()["hexapod_wave"]
    raised = ["000001", "000100", "010000", "000010", "001000", "100000"]
    assert e.matrix.strings() == [r for x in raised for r in ("000000", x)]
    assert [int(t) for t in e.realization.durations] == [1] * 12
    rows = e.matrix.strings()
    assert len(rows) == 12 and _connected(rows) and not _markov(rows)
    f = e.formula
    order = sorted(range(1, 7), key=lambda leg: (f.phase(leg) - Fraction(2, 3)) % 1)
    assert [HEXAPOD_LEGS[leg - 1] for leg in order] == [
        "L3",
        "L2",
        "L1",
        "R3",
        "R2",
        "R1",
    ]


def test_hexapod_wave_singular_is_six_rows_singular_markov() -> None:
    # The same phases with beta = 5/6: each leg is raised for the sixth before its landing,
    # which ends exactly as the next leg's transfer begins: one leg always raised.
    e = _hexapods()["hexapod_wave_singular"]
    assert e.matrix.strings() == [
        "000001",
        "000100",
        "010000",
        "000010",
        "001000",
        "100000",
    ]
    assert [int(t) for t in e.realization.durations] == [1] * 6
    rows = e.matrix.strings()
    assert _markov(rows) and not _connected(rows)
    assert e.formula.phi == _hexapods()["hexapod_wave"].formula.phi


def test_hexapod_ripple_is_twelve_rows_connected_and_markov() -> None:
    e = _hexapods()["hexapod_ripple"]
    rows = e.matrix.strings()
    assert len(rows) == 12 and len(set(rows)) == 12  # 12 distinct states: Markov
    assert _connected(rows) and _markov(rows)
    assert [int(t) for t in e.realization.durations] == [1] * 12
    # Never two legs of one side raised (odd legs left, even right), never more than two.
    for r in rows:
        assert r.count("1") <= 2
        assert r[0::2].count("1") <= 1 and r[1::2].count("1") <= 1
    f = e.formula
    assert set(f.beta) == {Fraction(3, 4)}
    assert list(f.phi) == [Fraction(x) for x in ("1/2", "2/3", "1/6", "1/3", "5/6")]


def test_hexapod_entries_state_their_formula_tau_and_properties() -> None:
    doc = json.loads(CATALOG_PATH.read_text("utf-8"))
    facts = {  # issue 11: rows, connected, Markov
        "hexapod_wave": (12, True, False),
        "hexapod_wave_singular": (6, False, True),
        "hexapod_ripple": (12, True, True),
        "hexapod_tetrapod": (3, False, True),
        "hexapod_tripod": (2, False, True),
    }
    for item in doc["gaits"][21:]:
        n, conn, mk = facts[item["name"]]
        assert item["legs"] == 6
        assert (len(item["matrix"]), item["connected"], item["markov"]) == (n, conn, mk)
        d = item["description"]
        assert f"beta = {item['beta'][0]}" in d and f"tau = {item['tau']}" in d
        assert f"phi = {', '.join(item['phi'])}" in d
        assert ("connected" if conn else "singular") in d
        assert ("not Markov" not in d) == mk
        assert "Wilson 1966" in item["source"] or "McGhee 1968" in item["source"]
    # Every hexapod duration is the smallest whole one: the durations have no common factor.
    for item in doc["gaits"][21:]:
        assert math.gcd(*item["durations"]) == 1


def test_nearest_gait_compares_only_gaits_with_the_same_leg_count() -> None:
    # A measured tripod (floats) finds the hexapod tripod; a quadruped query never a hexapod.
    rows = ["100110", "011001"]
    m = nearest_catalog_gait(
        rows, [0.49, 0.5, 0.51, 0.5, 0.5, 0.5], [0.5, 0.5, 0.0, 0.01, 0.5]
    )
    assert m is not None and m.entry.name == "hexapod_tripod" and m.same_matrix
    # Without a matrix, a formula near the ripple: the ripple.
    m = nearest_catalog_gait(None, ["3/4"] * 6, ["1/2", "2/3", "1/6", "1/3", "4/5"])
    assert m is not None and m.entry.name == "hexapod_ripple"
    assert m.distance == Fraction(1, 30)
    # The trot formula with four legs: a quadruped, although hexapod gaits exist.
    m = nearest_catalog_gait(None, ["1/2"] * 4, ["1/2", "1/2", "0"])
    assert m is not None and m.entry.realization.legs == 4 and m.entry.name == "trot"
    # Five legs: nothing in the catalog.
    assert nearest_catalog_gait(None, ["1/2"] * 5, ["1/2"] * 4) is None
