"""Property-based tests (hypothesis) of the theory's round trips and witnesses.

* Theorem 3 both ways: formula + tau -> canonical realization -> the same formula and tau;
  realization -> formula -> realization at the same tau -> the canonical form of the first.
* Canonical form (Definition 4): idempotent, canonical, and the same for every rotation of the
  rows (with the durations rotated along).
* Realizability witnesses (Theorems 7 and 8) re-checked exactly: a regular witness realizes
  the matrix with equal duty factors, a symmetric one with its pairs at equal duty factors and
  phases half a cycle apart; and a matrix built from a regular (symmetric) formula must get one.

Deterministic and fast: ``derandomize=True`` (examples from a fixed seed), no example
database, a fixed ``max_examples`` per test.
"""

from __future__ import annotations

from fractions import Fraction

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from locomata.theory import (
    Formula,
    GaitError,
    GaitMatrix,
    Realization,
    is_regular,
    regular_realization,
    symmetric_pairs,
    symmetric_realization,
)

FAST = settings(
    max_examples=150,
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
# The realizability tests solve a linear program per example: fewer of them.
LP = settings(FAST, max_examples=40)

DENOMS = st.sampled_from([2, 3, 4, 5, 6, 8, 12])


@st.composite
def fractions_in(draw: st.DrawFn, lo_open: bool) -> Fraction:
    """A fraction in (0, 1) (lo_open) or [0, 1), small denominator."""
    q = draw(DENOMS)
    p = draw(st.integers(1 if lo_open else 0, q - 1))
    return Fraction(p, q)


@st.composite
def formulas(draw: st.DrawFn, max_legs: int = 6) -> Formula:
    k = draw(st.integers(1, max_legs))
    beta = [draw(fractions_in(True)) for _ in range(k)]
    phi = [draw(fractions_in(False)) for _ in range(k - 1)]
    return Formula.make(beta, phi)


TAUS = st.builds(Fraction, st.integers(1, 50), st.integers(1, 7))


@st.composite
def realizations(draw: st.DrawFn, max_legs: int = 5) -> Realization:
    """Any valid {G, t}, not necessarily canonical: every leg lifts at one row and lands at
    another (Definition 3), rows rejected if two successive ones are equal."""
    k = draw(st.integers(1, max_legs))
    n = draw(st.integers(2, 2 * k))
    rows = [0] * n
    for leg in range(k):
        lift = draw(st.integers(0, n - 1))
        length = draw(st.integers(1, n - 1))  # rows in transfer
        for r in range(lift, lift + length):
            rows[r % n] |= 1 << leg
    durations = [
        Fraction(draw(st.integers(1, 9)), draw(st.integers(1, 4))) for _ in range(n)
    ]
    try:
        g = GaitMatrix.from_masks(k, rows)
        return Realization.make(g, durations)
    except GaitError:
        assume(False)
        raise  # unreachable: assume(False) raises


def rotate(u: Realization, r: int) -> Realization:
    o = r % u.matrix.n
    return Realization(u.matrix.rotated(o), u.durations[o:] + u.durations[:o])


# ---- Theorem 3 ----------------------------------------------------------------------------


@FAST
@given(formulas(), TAUS)
def test_formula_to_realization_and_back(f: Formula, tau: Fraction) -> None:
    u = f.realize(tau)
    assert u.matrix.is_canonical()
    assert u.tau == tau
    assert all(t > 0 for t in u.durations)
    assert u.formula() == f
    assert u.matrix == f.matrix()  # Corollary 1: the matrix does not depend on tau


@FAST
@given(realizations(), st.integers(0, 15))
def test_realization_to_formula_and_back(u: Realization, r: int) -> None:
    f = u.formula()
    back = f.realize(u.tau)
    assert back == u.canonical()
    # the formula does not depend on where a cycle starts
    assert rotate(u, r).formula() == f


@FAST
@given(formulas(max_legs=4))
def test_whole_realization_at_the_smallest_whole_tau(f: Formula) -> None:
    tau = f.min_whole_tau()
    u = f.realize(tau, whole=True)
    assert all(t.denominator == 1 for t in u.durations)
    assert u.formula() == f


# ---- canonical form -----------------------------------------------------------------------


@FAST
@given(realizations(), st.integers(0, 15))
def test_canonical_form_idempotent_and_rotation_invariant(
    u: Realization, r: int
) -> None:
    c = u.canonical()
    assert c.matrix.is_canonical()
    assert c.canonical() == c
    assert c.matrix == u.matrix.canonical()
    assert rotate(u, r).canonical() == c
    assert u.matrix.rotated(r).canonical() == u.matrix.canonical()
    assert sorted(c.durations) == sorted(u.durations) and c.tau == u.tau


# ---- realizability witnesses, re-checked exactly -------------------------------------------


@st.composite
def regular_formulas(draw: st.DrawFn) -> Formula:
    k = draw(st.integers(1, 4))
    b = draw(fractions_in(True))
    phi = [draw(fractions_in(False)) for _ in range(k - 1)]
    return Formula.make([b] * k, phi)


@st.composite
def symmetric_formulas(draw: st.DrawFn) -> Formula:
    """k = 2 or 4 legs in pairs (1,2), (3,4) with equal duty factors and phases 1/2 apart."""
    pairs = draw(st.integers(1, 2))
    beta: list[Fraction] = []
    phase: list[Fraction] = []
    for _ in range(pairs):
        b = draw(fractions_in(True))
        p = Fraction(0) if not phase else draw(fractions_in(False))
        beta += [b, b]
        phase += [p, (p + Fraction(1, 2)) % 1]
    return Formula.make(beta, phase[1:])


def check_regular_witness(g: GaitMatrix) -> bool:
    w = regular_realization(g)
    if w is None:
        return False
    assert w.realization.matrix == g
    assert all(t > 0 and t.denominator == 1 for t in w.realization.durations)
    assert w.slack > 0 and all(x >= w.slack for x in w.normalized)
    assert w.objective == 0
    f = w.realization.formula()
    assert is_regular(f) and len(set(f.beta)) == 1
    return True


def check_symmetric_witness(g: GaitMatrix) -> bool:
    w = symmetric_realization(g)
    if w is None:
        return False
    assert w.realization.matrix == g
    assert all(t > 0 and t.denominator == 1 for t in w.realization.durations)
    assert w.objective == 0 and w.pairs is not None
    f = w.realization.formula()
    legs = sorted(leg for pair in w.pairs for leg in pair)
    assert legs == list(range(1, g.legs + 1))  # a partition of the legs
    for a, b in w.pairs:
        assert f.beta[a - 1] == f.beta[b - 1]
        assert (f.phase(a) - f.phase(b)) % 1 == Fraction(1, 2)
    assert symmetric_pairs(f) is not None
    return True


@LP
@given(regular_formulas())
def test_regular_matrix_gets_an_exact_regular_witness(f: Formula) -> None:
    assert check_regular_witness(f.matrix())


@LP
@given(symmetric_formulas())
def test_symmetric_matrix_gets_an_exact_symmetric_witness(f: Formula) -> None:
    assert check_symmetric_witness(f.matrix())


@LP
@given(realizations(max_legs=4))
def test_any_witness_found_is_exact(u: Realization) -> None:
    g = u.matrix.canonical()
    found_regular = check_regular_witness(g)
    found_symmetric = check_symmetric_witness(g)
    # a realization that is itself regular (symmetric) proves one exists
    f = u.formula()
    if is_regular(f):
        assert found_regular
    if symmetric_pairs(f) is not None:
        assert found_symmetric
