"""Everything the theory says about a gait matrix (and optionally a realization) in one place,
as used by ``locomata theory classify`` and by the log-analysis tools."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from locomata.theory.core import GaitMatrix, Realization, exact_json, exact_list_json
from locomata.theory.properties import (
    MarkovResult,
    RealizationProperties,
    is_connected,
    is_singular,
    markov,
    realization_properties,
)
from locomata.theory.realize import (
    Witness,
    regular_realization,
    symmetric_partitions,
    symmetric_realization,
)


@dataclass(frozen=True)
class Classification:
    """Properties of a gait matrix (Definitions 13-16, Theorems 4, 7, 8) and, when durations
    were given, of the realization (Definitions 10-12)."""

    matrix: GaitMatrix
    connected: bool
    singular: bool
    markov: MarkovResult
    regular_witness: Witness | None
    symmetric_witness: Witness | None
    partitions: list[tuple[tuple[int, int], ...]]
    realization: Realization | None = None
    realized: RealizationProperties | None = None

    @property
    def regularly_realizable(self) -> bool:
        return self.regular_witness is not None

    @property
    def symmetrically_realizable(self) -> bool:
        return self.symmetric_witness is not None

    def to_json(self) -> dict[str, Any]:
        m = self.markov
        out: dict[str, Any] = {
            "matrix": self.matrix.strings(),
            "legs": self.matrix.legs,
            "rows": self.matrix.n,
            "canonical": self.matrix.is_canonical(),
            "canonical_matrix": self.matrix.canonical().strings(),
            "connected": self.connected,
            "singular": self.singular,
            "markov": m.markov,
            "markov_next": [[s, n] for s, n in m.successor.items()] if m.markov else None,
            "markov_witness": (
                {"state": m.witness, "predecessors": list(m.predecessors or ())}
                if not m.markov
                else None
            ),
            "regularly_realizable": self.regularly_realizable,
            "regular_witness": _witness_json(self.regular_witness, "objective_8"),
            "symmetrically_realizable": self.symmetrically_realizable,
            "symmetric_witness": _witness_json(self.symmetric_witness, "objective_13"),
            "symmetric_partitions": [[list(p) for p in part] for part in self.partitions],
        }
        if self.realization is not None and self.realized is not None:
            f = self.realized.formula
            out["durations"] = exact_list_json(self.realization.durations)
            out["beta"] = exact_list_json(f.beta)
            out["phi"] = exact_list_json(f.phi)
            out["tau"] = exact_json(self.realized.tau)
            out["regular"] = self.realized.regular
            out["symmetric"] = self.realized.symmetric
            out["symmetric_pairs"] = (
                [list(p) for p in self.realized.symmetric_pairs]
                if self.realized.symmetric_pairs
                else None
            )
        return out


def _witness_json(w: Witness | None, objective: str) -> dict[str, Any] | None:
    if w is None:
        return None
    f = w.formula
    return {
        "durations": exact_list_json(w.realization.durations),
        "normalized": exact_list_json(w.normalized),
        "min_duration": exact_json(w.slack),
        objective: exact_json(w.objective),
        "beta": exact_list_json(f.beta),
        "phi": exact_list_json(f.phi),
        "tau": exact_json(w.realization.tau),
        "pairs": [list(p) for p in w.pairs] if w.pairs else None,
    }


def classify_matrix(g: GaitMatrix) -> Classification:
    """Matrix-only properties: connected, singular, Markov, Theorems 7 and 8."""
    return Classification(
        matrix=g,
        connected=is_connected(g),
        singular=is_singular(g),
        markov=markov(g),
        regular_witness=regular_realization(g),
        symmetric_witness=symmetric_realization(g),
        partitions=symmetric_partitions(g),
    )


def classify_realization(u: Realization) -> Classification:
    """:func:`classify_matrix` plus the realization's formula, regular and symmetric."""
    c = classify_matrix(u.matrix)
    return Classification(
        matrix=c.matrix,
        connected=c.connected,
        singular=c.singular,
        markov=c.markov,
        regular_witness=c.regular_witness,
        symmetric_witness=c.symmetric_witness,
        partitions=c.partitions,
        realization=u,
        realized=realization_properties(u),
    )
