"""Theorems 7 and 8 decided exactly: regular and symmetric realizability of a gait matrix.

Both properties ask whether some duration vector t with every t_i > 0 satisfies a set of
*linear* equations in t (the paper states them as quadratic programs (8) and (13) whose minimum
must be 0; a sum of squares is 0 exactly when every square is 0, so the minimum is 0 exactly
when the linear system has a solution in the feasible set).  The strict inequality t_i > 0 is
decided exactly with the linear program

    maximize s   subject to   the equations,  s <= t_i <= 1 (i = 1..n),

solved over the rationals by :mod:`locomata.theory.lp`: the gait is realizable exactly when the
optimum s* is positive, and the optimal vertex is a witness with every t_i >= s* > 0.

* Theorem 7 (regular, Definition 10): normalise the transfer time of every leg to 1,
  sum_i t_i g_ij = 1 for every column j.  The paper's cube t_i <= 1 costs nothing: a row in
  which some leg is raised lasts at most that leg's transfer time 1, and a row with every leg
  down appears in no equation, so it can be made as short as needed.
* Theorem 8 (symmetric, Definitions 11-12), normalised to tau = 1 (equation 14), decided two
  equivalent ways:
    - :func:`symmetric_realization`: over every pairing of the legs, each pair (a, b) with
      equal support time (tau0_a = tau0_b) and b landing exactly 1/2 after a.  The time from
      a's landing (the start of its landing row) to b's landing is a cyclic sum of durations,
      which is linear in t.
    - :func:`symmetric_realization_by_partition`: the paper's route, over every column
      permutation that puts G into symmetrically partitioned form (Definition 16), then the
      same equations.  The paper's objective (13) only constrains the landings; equal duty
      factors must be added (docs/theory.md gives a 2-leg counterexample), and
      :func:`paper_objective_13_feasible` solves the literal (13)-(14) for comparison.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from locomata.theory.core import Formula, GaitMatrix, Realization
from locomata.theory.lp import maximize
from locomata.theory.properties import pairings

Equation = tuple[list[Fraction], Fraction]


@dataclass(frozen=True)
class Witness:
    """A realization found by the LP.

    ``normalized``: the optimal vertex (tau_1 = 1 per leg for Theorem 7, tau = 1 for
    Theorem 8), every entry >= ``slack`` > 0; ``realization``: the same gait with the
    smallest positive integer durations; ``objective``: the paper's quadratic objective
    ((8) or (13)) at ``normalized`` (0 when correct); ``pairs``: the symmetric pairing used
    (legs 1-based), if any.
    """

    normalized: tuple[Fraction, ...]
    slack: Fraction
    realization: Realization
    objective: Fraction
    pairs: tuple[tuple[int, int], ...] | None = None

    @property
    def formula(self) -> Formula:
        return self.realization.formula()


def _max_min_slack(n: int, equations: Sequence[Equation]) -> tuple[Fraction, list[Fraction]] | None:
    """Maximize s subject to the equations and s <= t_i <= 1; None if infeasible or s* <= 0
    (no solution with every t_i > 0).

    Solved with the substitution t_i = s + u_i (u_i >= 0), which turns s <= t_i into the
    sign constraint of u_i and leaves only the n rows u_i + s <= 1.
    """
    width = n + 1
    c = [Fraction(0)] * n + [Fraction(1)]
    a_ub: list[list[Fraction]] = []
    for i in range(n):
        row = [Fraction(0)] * width
        row[i] = Fraction(1)
        row[n] = Fraction(1)
        a_ub.append(row)
    b_ub = [Fraction(1)] * n
    a_eq = [[*coeffs, sum(coeffs, Fraction(0))] for coeffs, _ in equations]
    b_eq = [rhs for _, rhs in equations]
    res = maximize(c, a_ub, b_ub, a_eq, b_eq)
    if res.status != "optimal" or res.x is None or res.value is None or res.value <= 0:
        return None
    slack = res.value
    return slack, [u + slack for u in res.x[:n]]


def _support_indicator(g: GaitMatrix, leg: int) -> list[Fraction]:
    return [Fraction(1 - g.state(r, leg)) for r in range(g.n)]


def _transfer_indicator(g: GaitMatrix, leg: int) -> list[Fraction]:
    return [Fraction(g.state(r, leg)) for r in range(g.n)]


def landing_interval(g: GaitMatrix, a: int, b: int) -> list[Fraction]:
    """Indicator of the rows from a's landing row up to (not including) b's landing row,
    cyclically: dot it with t to get the time from a's landing to b's landing."""
    ra, rb = g.landing_row(a), g.landing_row(b)
    out = [Fraction(0)] * g.n
    r = ra
    while r != rb:
        out[r] = Fraction(1)
        r = (r + 1) % g.n
    return out


def objective_8(g: GaitMatrix, t: Sequence[Fraction]) -> Fraction:
    """The paper's objective (8): sum_j (sum_i t_i g_ij - 1)^2."""
    total = Fraction(0)
    for leg in range(1, g.legs + 1):
        tau1 = sum(
            (ti for ti, gi in zip(t, _transfer_indicator(g, leg), strict=True) if gi), Fraction(0)
        )
        total += (tau1 - 1) ** 2
    return total


def objective_13(
    g: GaitMatrix, t: Sequence[Fraction], pairs: Sequence[tuple[int, int]]
) -> Fraction:
    """The paper's objective (13): sum over pairs of (1/2 - time between the pair's landings)^2,
    the landings taken in row order (r_j the first landing row of the pair, s_j the second)."""
    total = Fraction(0)
    for a, b in pairs:
        first, second = (a, b) if g.landing_row(a) <= g.landing_row(b) else (b, a)
        d = sum(
            (ti for ti, w in zip(t, landing_interval(g, first, second), strict=True) if w),
            Fraction(0),
        )
        total += (Fraction(1, 2) - d) ** 2
    return total


def _witness(
    g: GaitMatrix,
    found: tuple[Fraction, list[Fraction]],
    objective: Fraction,
    pairs: tuple[tuple[int, int], ...] | None,
) -> Witness:
    s, t = found
    u = Realization(g, tuple(t)).scaled_to_integers()
    return Witness(tuple(t), s, u, objective, pairs)


def regular_realization(g: GaitMatrix) -> Witness | None:
    """Theorem 7: a regular realization of G, or None when there is none."""
    eqs: list[Equation] = [
        (_transfer_indicator(g, leg), Fraction(1)) for leg in range(1, g.legs + 1)
    ]
    found = _max_min_slack(g.n, eqs)
    if found is None:
        return None
    return _witness(g, found, objective_8(g, found[1]), None)


def _pair_equations(g: GaitMatrix, pairs: Sequence[tuple[int, int]]) -> list[Equation] | None:
    eqs: list[Equation] = [([Fraction(1)] * g.n, Fraction(1))]  # equation (14): tau = 1
    for a, b in pairs:
        if g.landing_row(a) == g.landing_row(b):
            return None  # they land together: phase difference 0, never 1/2
        eqs.append((landing_interval(g, a, b), Fraction(1, 2)))
        sa, sb = _support_indicator(g, a), _support_indicator(g, b)
        eqs.append(([x - y for x, y in zip(sa, sb, strict=True)], Fraction(0)))
    return eqs


def symmetric_realization_for(g: GaitMatrix, pairs: Sequence[tuple[int, int]]) -> Witness | None:
    """A realization in which the given pairs (1-based legs) are symmetric pairs, or None."""
    eqs = _pair_equations(g, pairs)
    if eqs is None:
        return None
    found = _max_min_slack(g.n, eqs)
    if found is None:
        return None
    p = tuple(pairs)
    return _witness(g, found, objective_13(g, found[1], p), p)


def symmetric_realization(g: GaitMatrix) -> Witness | None:
    """Theorem 8 via Definitions 11-12: over every pairing of the legs (any pairing), the first
    (lexicographic) that admits a symmetric realization; None when no pairing does or k is
    odd."""
    if g.legs % 2:
        return None
    for p in pairings(list(range(1, g.legs + 1))):
        w = symmetric_realization_for(g, p)
        if w is not None:
            return w
    return None


# Definition 16: the three change sequences of a symmetric pair, as (m_2J-1, m_2J) states.
PARTITION_TYPES: tuple[tuple[str, ...], ...] = (
    ("00", "01", "00", "10"),  # (10)
    ("01", "10"),  # (11)
    ("01", "11", "10", "11"),  # (12)
)


def pair_change_sequence(g: GaitMatrix, a: int, b: int) -> tuple[str, ...]:
    """The cyclic sequence of states of columns (a, b), consecutive repeats removed, starting
    at row 0."""
    seq = [f"{g.state(r, a)}{g.state(r, b)}" for r in range(g.n)]
    out: list[str] = []
    for s in seq:
        if not out or out[-1] != s:
            out.append(s)
    while len(out) > 1 and out[0] == out[-1]:
        out.pop()
    return tuple(out)


def is_partition_pair(g: GaitMatrix, a: int, b: int) -> bool:
    """Definition 16 for one column pair: type (10), (11) or (12) up to cyclic permutation."""
    seq = pair_change_sequence(g, a, b)
    for typ in PARTITION_TYPES:
        if len(typ) == len(seq) and any(seq == typ[i:] + typ[:i] for i in range(len(typ))):
            return True
    return False


def symmetric_partitions(g: GaitMatrix) -> list[tuple[tuple[int, int], ...]]:
    """Every pairing of the columns that puts G into symmetrically partitioned form
    (Definition 16).  A column permutation is one of these pairings with the pairs and the two
    columns of each pair in some order; swapping the two columns of a pair maps each of the
    three types onto a cyclic permutation of itself, so the pairing alone decides."""
    if g.legs % 2:
        return []
    return [
        p
        for p in pairings(list(range(1, g.legs + 1)))
        if all(is_partition_pair(g, a, b) for a, b in p)
    ]


def symmetric_realization_by_partition(g: GaitMatrix) -> Witness | None:
    """Theorem 8 the paper's way: only symmetrically partitioned column permutations are
    candidates (the necessary condition), then the exact LP for each."""
    for p in symmetric_partitions(g):
        w = symmetric_realization_for(g, p)
        if w is not None:
            return w
    return None


def paper_objective_13_feasible(g: GaitMatrix, pairs: Sequence[tuple[int, int]]) -> bool:
    """Whether the literal (13)-(14) (landings 1/2 apart, tau = 1, t > 0) has a solution for
    this partition, without requiring equal duty factors."""
    eqs: list[Equation] = [([Fraction(1)] * g.n, Fraction(1))]
    for a, b in pairs:
        if g.landing_row(a) == g.landing_row(b):
            return False
        eqs.append((landing_interval(g, a, b), Fraction(1, 2)))
    return _max_min_slack(g.n, eqs) is not None


def regular_symmetric_realization(
    g: GaitMatrix, pairs: Sequence[tuple[int, int]] | None = None
) -> Witness | None:
    """A realization that is regular and symmetric at once (the family Hildebrand studied),
    with the given pairs (1-based legs) or, by default, the first pairing that works."""
    if g.legs % 2:
        return None
    s1 = _support_indicator(g, 1)
    regular_eqs: list[Equation] = [
        ([x - y for x, y in zip(_support_indicator(g, leg), s1, strict=True)], Fraction(0))
        for leg in range(2, g.legs + 1)
    ]
    candidates = [tuple(pairs)] if pairs is not None else pairings(list(range(1, g.legs + 1)))
    for p in candidates:
        eqs = _pair_equations(g, p)
        if eqs is None:
            continue
        found = _max_min_slack(g.n, eqs + regular_eqs)
        if found is not None:
            return _witness(g, found, objective_13(g, found[1], p), tuple(p))
    return None
