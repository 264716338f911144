"""McGhee's gait theory (1968), exact with :class:`fractions.Fraction`.

Conventions (docs/theory.md): legs 1..k, front to back, odd = left
(quadruped: 1 LF, 2 RF, 3 LH, 4 RH; hexapod: 1 L1, 2 R1, 3 L2, 4 R2, 5 L3, 6 R3); a leg's state
is 0 in support, 1 in transfer; rows are '0'/'1' strings with leg 1 leftmost (bitmask: leg i
= bit i-1); phases are measured from leg 1's 1-to-0 transition; a formula is
beta_1..beta_k, phi_2..phi_k (equation 4).

Typical use (e.g. for a gait reconstructed from a CAN log)::

    from locomata.theory import Realization, classify_realization, nearest_catalog_gait

    u = Realization.make(["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"],
                         [2, 1, 2, 1, 2, 1, 2, 1])
    f = u.formula()                      # Theorem 3: beta (11/12 x4), phi (1/2, 3/4, 1/4)
    props = classify_realization(u)      # connected, Markov, regular, symmetric, ...
    match = nearest_catalog_gait(u.matrix, f.beta, f.phi)   # -> entry "crawl", distance 0

Invalid input raises :class:`GaitError` whose ``code`` names the broken rule.

Modules: core (tables, validation, canonical form, Theorem 3), properties (Definitions
10-15), lp (exact simplex), realize (Theorems 7 and 8), enumerate (Theorem 5), hildebrand
(the 44 regular symmetric quadruped matrices), catalog (named gaits, nearest gait), stability
(margins of the ideal machine), transition (gait transitions on it: plan_transition).
"""

from locomata.theory.catalog import (
    CatalogEntry,
    CatalogMatch,
    find,
    formula_distance,
    load_catalog,
    nearest_catalog_gait,
)
from locomata.theory.classify import (
    Classification,
    classify_matrix,
    classify_realization,
)
from locomata.theory.core import (
    MAX_LEGS,
    Formula,
    GaitError,
    GaitMatrix,
    Realization,
    as_fraction,
    exact_json,
    exact_list_json,
    frac_str,
    parse_fraction,
    row_string,
    validate,
)
from locomata.theory.enumerate import canonical_matrices, count, count_dp, theorem5_count
from locomata.theory.hildebrand import HildebrandGait
from locomata.theory.hildebrand import gaits as hildebrand_gaits
from locomata.theory.properties import (
    MarkovResult,
    is_connected,
    is_regular,
    is_singular,
    is_symmetric,
    markov,
    realization_properties,
    symmetric_pairs,
)
from locomata.theory.realize import (
    Witness,
    regular_realization,
    regular_symmetric_realization,
    symmetric_realization,
    symmetric_realization_by_partition,
)

__all__ = [
    "MAX_LEGS",
    "CatalogEntry",
    "CatalogMatch",
    "Classification",
    "Formula",
    "GaitError",
    "GaitMatrix",
    "HildebrandGait",
    "MarkovResult",
    "Realization",
    "Witness",
    "as_fraction",
    "canonical_matrices",
    "classify_matrix",
    "classify_realization",
    "count",
    "count_dp",
    "exact_json",
    "exact_list_json",
    "find",
    "formula_distance",
    "frac_str",
    "hildebrand_gaits",
    "is_connected",
    "is_regular",
    "is_singular",
    "is_symmetric",
    "load_catalog",
    "markov",
    "nearest_catalog_gait",
    "parse_fraction",
    "realization_properties",
    "regular_realization",
    "regular_symmetric_realization",
    "row_string",
    "symmetric_pairs",
    "symmetric_realization",
    "symmetric_realization_by_partition",
    "theorem5_count",
    "validate",
]
