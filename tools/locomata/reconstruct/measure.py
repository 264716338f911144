"""Measured gaits against the exact theory and the catalog.

A segment's summary (:func:`summarize`): the mean duration of each row, tau, beta and phi of
that mean realization (exactly, by :mod:`locomata.theory`), the mean and standard deviation
over its cycles of beta_i, phi_i and tau, the matrix's exact properties, regular/symmetric
for the measured numbers within the tolerance, and the nearest catalog gait.  Measured
durations enter the theory as fractions of whole microseconds (the resolution of candump).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from locomata import theory
from locomata.reconstruct.model import Cycle, Options, Segment, Stat
from locomata.theory.properties import pairings

#: Resolution of every measured time (candump -l writes microseconds).
RESOLUTION_S = 1e-6


def _us(x: float) -> Fraction:
    """A measured time as an exact fraction of whole microseconds."""
    return Fraction(round(x / RESOLUTION_S), round(1 / RESOLUTION_S))


def _r6(x: float) -> float:
    """Rounded to the measurement resolution (so every log format gives the same numbers)."""
    return round(x, 6)


def _stat(values: Sequence[float]) -> Stat:
    """Mean and sample standard deviation (ddof 1; 0 for a single value)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return Stat(math.nan, math.nan)
    std = float(v.std(ddof=1)) if v.size > 1 else 0.0
    return Stat(_r6(float(v.mean())), _r6(std))


def _phase_stat(values: Sequence[float], centre: float) -> Stat:
    """Phases are on a circle: unwrap around ``centre`` before mean and deviation."""
    d = np.mod(np.asarray(values, dtype=np.float64) - centre + 0.5, 1.0) - 0.5
    s = _stat(d.tolist())
    return Stat(_r6((centre + s.mean) % 1.0), s.std)


def formula_of(
    matrix: Sequence[str], durations: Sequence[float]
) -> tuple[list[float], list[float]]:
    """beta_1..beta_k and phi_2..phi_k of a measured realization, via the exact theory."""
    u = theory.Realization.make(list(matrix), [_us(t) for t in durations])
    f = u.formula()
    return [float(b) for b in f.beta], [float(p) for p in f.phi]


def measured_regular(beta: Sequence[float], tol: float) -> bool:
    """Definition 10 for measured numbers: all duty factors within ``tol`` of each other."""
    return max(beta) - min(beta) <= tol


def measured_symmetric_pairs(
    beta: Sequence[float], phi: Sequence[float], tol: float
) -> tuple[tuple[int, int], ...] | None:
    """Definitions 11-12 within ``tol``: a pairing of the legs with equal duty factors and
    phase difference 1/2 (any pairing, as the theory tries them)."""
    k = len(beta)
    if k % 2:
        return None
    phases = [0.0, *phi]

    def ok(i: int, j: int) -> bool:
        d = (phases[i - 1] - phases[j - 1]) % 1.0
        return abs(beta[i - 1] - beta[j - 1]) <= tol and abs(d - 0.5) <= tol

    for pairing in pairings(list(range(1, k + 1))):
        if all(ok(i, j) for i, j in pairing):
            return pairing
    return None


@functools.lru_cache(maxsize=64)
def matrix_properties(matrix: tuple[str, ...]) -> dict[str, bool]:
    """Properties of G alone, exactly, from the theory: connected and singular (Definitions
    13-14, Theorem 4), Markov (Definition 15), regularly and symmetrically realizable
    (Theorems 7 and 8).  For realizability a catalog gait with the same matrix whose
    realization is regular (symmetric) is itself the witness; otherwise the theory's exact
    linear programs decide."""
    g = theory.GaitMatrix.from_strings(list(matrix))
    reg: bool | None = None
    sym: bool | None = None
    for e in theory.load_catalog():
        if e.matrix.legs == g.legs and e.matrix.canonical() == g.canonical():
            f = e.formula
            reg = True if theory.is_regular(f) else reg
            sym = True if theory.is_symmetric(f) else sym
    if reg is None:
        reg = theory.regular_realization(g) is not None
    if sym is None:
        sym = theory.symmetric_realization(g) is not None
    return {
        "connected": theory.is_connected(g),
        "singular": theory.is_singular(g),
        "markov": theory.markov(g).markov,
        "regularly_realizable": reg,
        "symmetrically_realizable": sym,
    }


def _properties(
    matrix: Sequence[str], beta: Sequence[float], phi: Sequence[float], tol: float
) -> dict[str, Any]:
    """The matrix's exact properties plus regular/symmetric for the measured realization
    within ``tol``."""
    pairs = measured_symmetric_pairs(beta, phi, tol)
    return {
        **matrix_properties(tuple(matrix)),
        "regular": measured_regular(beta, tol),
        "symmetric": pairs is not None,
        "symmetric_pairs": [list(p) for p in pairs] if pairs else None,
        "tolerance": tol,
    }


def _nearest(
    matrix: Sequence[str], beta: Sequence[float], phi: Sequence[float]
) -> dict[str, Any] | None:
    m = theory.nearest_catalog_gait(list(matrix), beta, phi)
    if m is None:
        return None
    g = theory.GaitMatrix.from_strings(list(matrix)).canonical()
    same = [
        e.name
        for e in theory.load_catalog()
        if e.matrix.legs == g.legs and e.matrix.canonical() == g
    ]
    return {
        "name": m.entry.name,
        "same_matrix_names": same,
        "id": m.entry.id,
        "source": m.entry.source,
        "same_matrix": m.same_matrix,
        "distance": float(m.distance),
        "matrix": m.entry.matrix.strings(),
    }


def per_cycle_formulas(matrix: Sequence[str], durations: Any) -> tuple[Any, Any, Any]:
    """beta (cycles x k), phi (cycles x k-1) and tau (cycles) of many realizations of one
    canonical matrix, vectorized.  The theory supplies the structure — which rows are
    support rows of each leg (Definition 7) and each leg's landing row (Definition 8) — and
    numpy evaluates the sums for every cycle at once; tests check it against
    :meth:`locomata.theory.Realization.formula` cycle by cycle."""
    g = theory.GaitMatrix.from_strings(list(matrix))
    d = np.asarray(durations, dtype=np.float64)
    tau = d.sum(axis=1)
    support = np.array(
        [[g.state(r, leg) == 0 for r in range(g.n)] for leg in range(1, g.legs + 1)], dtype=float
    )
    beta = (d @ support.T) / tau[:, None]
    starts = np.concatenate((np.zeros((d.shape[0], 1)), np.cumsum(d, axis=1)[:, :-1]), axis=1)
    land = [g.landing_row(leg) for leg in range(1, g.legs + 1)]
    ref = starts[:, land[0]]
    phi = (
        np.stack([np.mod(starts[:, land[i]] - ref, tau) / tau for i in range(1, g.legs)], axis=1)
        if g.legs > 1
        else np.zeros((d.shape[0], 0))
    )
    return beta, phi, tau


def summarize(cycles: list[Cycle], options: Options) -> Segment:
    """The summary of consecutive or grouped valid cycles of one matrix (the module
    docstring)."""
    matrix = cycles[0].matrix
    n = len(matrix)
    # The mean of each row's durations (math.fsum / n, exactly as statistics.fmean).
    columns = list(zip(*(c.durations for c in cycles), strict=True))
    durations = tuple(_r6(math.fsum(col) / len(col)) for col in columns)
    assert len(durations) == n
    beta, phi = formula_of(matrix, durations)
    cb, cp, _ = per_cycle_formulas(matrix, [c.durations for c in cycles])
    k = len(beta)
    stats_beta = tuple(_stat(cb[:, i].tolist()) for i in range(k))
    stats_phi = tuple(_phase_stat(cp[:, i].tolist(), phi[i]) for i in range(k - 1))
    stats_tau = _stat([c.tau for c in cycles])
    props = _properties(matrix, beta, phi, options.tolerance)
    nearest = _nearest(matrix, beta, phi)
    return Segment(
        matrix=matrix,
        cycles=cycles,
        durations=durations,
        tau=_r6(sum(durations)),
        beta=tuple(_r6(b) for b in beta),
        phi=tuple(_r6(p) for p in phi),
        stats_beta=stats_beta,
        stats_phi=stats_phi,
        stats_tau=stats_tau,
        properties=props,
        nearest=nearest,
    )
