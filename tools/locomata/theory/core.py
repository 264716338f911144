"""Gait tables, validation (Definition 3), canonical form (Definition 4) and Theorem 3.

Conventions (docs/theory.md):

* k legs numbered 1..k; a row of a gait matrix is stored as a bitmask, leg i = bit i-1, and
  written as a string of k characters '0'/'1' with leg 1 leftmost.
* A leg's state is 0 in the support phase (foot down) and 1 in the transfer phase (raised),
  Definition 1.
* Row r lasts ``durations[r] > 0`` (Definition 5); the first row follows the last.
* Phases are measured from leg 1's 1-to-0 transition (Definition 8).  A gait formula lists
  beta_1..beta_k and phi_2..phi_k (equation 4).

Everything is exact: durations, duty factors and phases are :class:`fractions.Fraction`.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

#: Most legs a gait may have (the firmware's LM_GAIT_MAX_LEGS; the theory itself has no bound).
MAX_LEGS = 8

_NUMBER = re.compile(r"^[+-]?(\d+(/\d+)?|\d*\.\d+|\d+\.\d*)$")

Number = Fraction | int | str


class GaitError(ValueError):
    """A table or formula that is not a gait (Definitions 3-5, 9) or a malformed value.

    ``code`` names the rule broken, spelled like the firmware's lm_err values and
    tests/vectors/theory.json: ``legs_range``, ``rows_range``, ``row_bits``, ``zero_duration``,
    ``equal_neighbours``, ``leg_never_changes``, ``leg_changes_twice``, ``bad_formula``,
    ``not_representable``; Python-only: ``row_format`` (a row string of the wrong length or
    with a character other than '0'/'1'), ``durations_length``, ``bad_number``.  ``row`` is a
    0-based row index and ``leg`` a 1-based leg number, or None when they do not apply.
    """

    def __init__(
        self, code: str, message: str, *, row: int | None = None, leg: int | None = None
    ) -> None:
        super().__init__(message)
        self.code = code
        self.row = row
        self.leg = leg


def max_digits() -> int:
    """The most digits :func:`parse_fraction` reads in one integer (a numerator, a
    denominator, or a decimal's digits): Python's integer-string limit
    (``sys.get_int_max_str_digits()``, 4300 by default; 0 = no limit)."""
    get = getattr(sys, "get_int_max_str_digits", None)
    return int(get()) if get is not None else 0


def parse_fraction(text: str, what: str = "number") -> Fraction:
    """Parse ``p/q``, an integer or a finite decimal (``0.75``) exactly.

    Raises GaitError(code ``bad_number``) naming ``what`` and the text for anything else
    (including a zero denominator).
    """
    s = text.strip()
    if not _NUMBER.match(s):
        raise GaitError(
            "bad_number",
            f"{what} {text!r} is not a number (use p/q, an integer or a decimal such as 1.2)",
        )
    digits = max(len(re.sub(r"\D", "", part)) for part in s.split("/"))
    limit = max_digits()
    if limit and digits > limit:
        shown = text if len(text) <= 24 else text[:20] + "..."
        raise GaitError(
            "bad_number",
            f"{what} {shown!r}: too many digits ({digits}; at most {limit} in a numerator "
            "or denominator)",
        )
    try:
        return Fraction(s)
    except ZeroDivisionError:
        raise GaitError("bad_number", f"{what} {text!r} has a zero denominator") from None


def as_fraction(value: Number | float, what: str = "number") -> Fraction:
    """Convert an int, Fraction, float (its exact binary value) or string to a Fraction."""
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise GaitError("bad_number", f"{what} {value!r} is not a number")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise GaitError("bad_number", f"{what} {value!r} is not finite")
        return Fraction(value)
    return parse_fraction(value, what)


def frac_str(x: Fraction) -> str:
    """``"p/q"`` (or ``"p"`` for an integer): the text spelling of an exact fraction."""
    return str(x)


def exact_json(x: Fraction) -> int | str:
    """The JSON spelling of one exact number (docs/json.md): an integer when it is whole,
    otherwise a ``"p/q"`` string."""
    return int(x) if x.denominator == 1 else str(x)


def exact_list_json(xs: Sequence[Fraction]) -> list[int] | list[str]:
    """The JSON spelling of a list of exact numbers (docs/json.md): integers when every
    element is whole, otherwise ``"p/q"`` strings for all of them (one element type per
    list)."""
    if all(x.denominator == 1 for x in xs):
        return [int(x) for x in xs]
    return [str(x) for x in xs]


def row_string(mask: int, legs: int) -> str:
    """Row bitmask -> string, leg 1 leftmost (bit 0 is the first character)."""
    return "".join("1" if (mask >> i) & 1 else "0" for i in range(legs))


def parse_row(text: str, legs: int, row: int) -> int:
    """Row string (leg 1 leftmost) -> bitmask; GaitError ``row_format`` names the row."""
    if len(text) != legs:
        raise GaitError(
            "row_format",
            f"row {row + 1} {text!r} has {len(text)} characters, expected {legs} (one per leg)",
            row=row,
        )
    mask = 0
    for i, ch in enumerate(text):
        if ch == "1":
            mask |= 1 << i
        elif ch != "0":
            raise GaitError(
                "row_format",
                f"row {row + 1} {text!r}: character {ch!r} for leg {i + 1} is not '0' or '1'",
                row=row,
                leg=i + 1,
            )
    return mask


def validate(legs: int, rows: Sequence[int], durations: Sequence[Fraction] | None = None) -> None:
    """Check a table against Definition 3 (and Definition 5 when durations are given).

    Checks run in the firmware's order (gait.h, lm_gait_validate) so that both report the same
    first error: legs_range, rows_range, row_bits, zero_duration, equal_neighbours,
    leg_never_changes, leg_changes_twice.  Raises GaitError; returns None for a valid gait.
    """
    if not 1 <= legs <= MAX_LEGS:
        raise GaitError("legs_range", f"{legs} legs: a gait needs 1..{MAX_LEGS} legs")
    n = len(rows)
    if not 1 <= n <= 2 * legs:
        raise GaitError(
            "rows_range",
            f"{n} rows: a {legs}-legged gait has 1..{2 * legs} rows (Theorem 2)",
        )
    for r, mask in enumerate(rows):
        if mask < 0 or mask >> legs:
            raise GaitError(
                "row_bits", f"row {r + 1} has a bit set beyond leg {legs}: {mask:#x}", row=r
            )
    if durations is not None:
        if len(durations) != n:
            raise GaitError(
                "durations_length",
                f"{len(durations)} durations for {n} rows (one per row needed)",
            )
        for r, t in enumerate(durations):
            if t <= 0:
                raise GaitError(
                    "zero_duration",
                    f"duration t_{r + 1} = {t} of row {r + 1} is not positive (Definition 5)",
                    row=r,
                )
    for r in range(n):
        if rows[r] == rows[r - 1]:
            prev = (r - 1) % n
            raise GaitError(
                "equal_neighbours",
                f"row {r + 1} {row_string(rows[r], legs)} equals row {prev + 1}, the row before "
                "it (the first row follows the last): a gait matrix lists successive distinct "
                "states (Definition 4)",
                row=r,
            )
    changes = [_leg_changes(rows, leg) for leg in range(legs)]
    for leg, (ups, downs) in enumerate(changes):
        if ups == 0 and downs == 0:
            state = (rows[0] >> leg) & 1
            raise GaitError(
                "leg_never_changes",
                f"leg {leg + 1} stays {state} in every row: Definition 3 requires each leg to "
                "change exactly once from 0 to 1 and once from 1 to 0 per cycle",
                leg=leg + 1,
            )
    for leg, (ups, _downs) in enumerate(changes):
        if ups > 1:
            lifts = [r for r in range(n) if (rows[r] >> leg) & 1 and not (rows[r - 1] >> leg) & 1]
            raise GaitError(
                "leg_changes_twice",
                f"leg {leg + 1} changes from 0 to 1 {ups} times per cycle (rows "
                f"{', '.join(str(r + 1) for r in lifts)}): Definition 3 requires exactly once",
                row=lifts[1],
                leg=leg + 1,
            )


def _leg_changes(rows: Sequence[int], leg: int) -> tuple[int, int]:
    """(number of 0->1, number of 1->0) changes of ``leg`` (0-based) around the cycle."""
    ups = downs = 0
    for r in range(len(rows)):
        before = (rows[r - 1] >> leg) & 1
        now = (rows[r] >> leg) & 1
        if before == 0 and now == 1:
            ups += 1
        elif before == 1 and now == 0:
            downs += 1
    return ups, downs


def _parse_rows(rows: Sequence[str], legs: int | None) -> tuple[int, tuple[int, ...]]:
    """(legs, row masks) of rows given as '0'/'1' strings, leg 1 leftmost; ``legs``
    defaults to the first row's length.  Not yet validated as a gait."""
    if legs is None:
        if not rows:
            raise GaitError("rows_range", "no rows: a gait matrix has at least one row")
        legs = len(rows[0])
    if not 1 <= legs <= MAX_LEGS:
        raise GaitError("legs_range", f"{legs} legs: a gait needs 1..{MAX_LEGS} legs")
    return legs, tuple(parse_row(s, legs, r) for r, s in enumerate(rows))


@dataclass(frozen=True)
class GaitMatrix:
    """A gait matrix G (Definition 4): ``legs`` columns, rows as bitmasks (leg i = bit i-1).

    Construct with :meth:`from_strings` or :meth:`from_masks`; both validate (Definition 3).
    """

    legs: int
    rows: tuple[int, ...]

    @classmethod
    def from_masks(cls, legs: int, rows: Iterable[int]) -> GaitMatrix:
        rs = tuple(rows)
        validate(legs, rs)
        return cls(legs, rs)

    @classmethod
    def from_strings(cls, rows: Sequence[str], legs: int | None = None) -> GaitMatrix:
        """Rows as '0'/'1' strings, leg 1 leftmost.  ``legs`` defaults to the first row's length."""
        legs, masks = _parse_rows(rows, legs)
        validate(legs, masks)
        return cls(legs, masks)

    @property
    def n(self) -> int:
        """Number of rows."""
        return len(self.rows)

    def strings(self) -> list[str]:
        """Rows as strings, leg 1 leftmost."""
        return [row_string(m, self.legs) for m in self.rows]

    def state(self, row: int, leg: int) -> int:
        """State (0 support, 1 transfer) of ``leg`` (1-based) in ``row`` (0-based, cyclic)."""
        return (self.rows[row % self.n] >> (leg - 1)) & 1

    def landing_row(self, leg: int) -> int:
        """The row at whose start ``leg`` (1-based) changes 1 -> 0 (is placed on the ground)."""
        for r in range(self.n):
            if self.state(r - 1, leg) == 1 and self.state(r, leg) == 0:
                return r
        raise AssertionError("valid gait: every leg lands once")  # pragma: no cover

    def lift_row(self, leg: int) -> int:
        """The row at whose start ``leg`` (1-based) changes 0 -> 1 (is raised)."""
        for r in range(self.n):
            if self.state(r - 1, leg) == 0 and self.state(r, leg) == 1:
                return r
        raise AssertionError("valid gait: every leg lifts once")  # pragma: no cover

    def canonical_offset(self) -> int:
        """Index of the row that becomes row 0 in canonical form (leg 1's landing row)."""
        return self.landing_row(1)

    def is_canonical(self) -> bool:
        """Definition 4: the first row begins with 0 and the last row begins with 1."""
        return self.state(0, 1) == 0 and self.state(self.n - 1, 1) == 1

    def rotated(self, offset: int) -> GaitMatrix:
        """The same gait started at row ``offset``."""
        o = offset % self.n
        return GaitMatrix(self.legs, self.rows[o:] + self.rows[:o])

    def canonical(self) -> GaitMatrix:
        """Canonical form (Definition 4): the unique rotation starting at leg 1's landing."""
        return self.rotated(self.canonical_offset())

    def permuted(self, order: Sequence[int]) -> GaitMatrix:
        """Columns permuted: new leg j+1 is old leg ``order[j]`` (1-based); not re-canonicalised."""
        rows = []
        for m in self.rows:
            new = 0
            for j, old in enumerate(order):
                if (m >> (old - 1)) & 1:
                    new |= 1 << j
            rows.append(new)
        return GaitMatrix(self.legs, tuple(rows))


@dataclass(frozen=True)
class Formula:
    """A gait formula g (Definition 9, equation 4): beta_1..beta_k, phi_2..phi_k.

    Construct with :meth:`make`, which validates beta_i in (0,1) and phi_i in [0,1).
    """

    beta: tuple[Fraction, ...]
    phi: tuple[Fraction, ...]

    @classmethod
    def make(cls, beta: Sequence[Number | float], phi: Sequence[Number | float]) -> Formula:
        b = tuple(as_fraction(x, f"beta_{i + 1}") for i, x in enumerate(beta))
        p = tuple(as_fraction(x, f"phi_{i + 2}") for i, x in enumerate(phi))
        k = len(b)
        if not 1 <= k <= MAX_LEGS:
            raise GaitError("legs_range", f"{k} duty factors: a gait needs 1..{MAX_LEGS} legs")
        if len(p) != k - 1:
            raise GaitError(
                "bad_formula",
                f"{len(p)} phases for {k} legs: give phi_2..phi_{k} ({k - 1} values), equation (4)",
            )
        for i, x in enumerate(b):
            if not 0 < x < 1:
                raise GaitError(
                    "bad_formula",
                    f"duty factor beta_{i + 1} = {x} is outside the open interval (0,1)",
                    leg=i + 1,
                )
        for i, x in enumerate(p):
            if not 0 <= x < 1:
                raise GaitError(
                    "bad_formula",
                    f"phase phi_{i + 2} = {x} is outside the half-open interval [0,1)",
                    leg=i + 2,
                )
        return cls(b, p)

    @property
    def legs(self) -> int:
        return len(self.beta)

    def phase(self, leg: int) -> Fraction:
        """phi_leg (1-based), with phi_1 = 0."""
        return Fraction(0) if leg == 1 else self.phi[leg - 2]

    def min_whole_tau(self) -> int:
        """Smallest integer cycle time making every duration whole: lcm of all denominators."""
        return math.lcm(*(x.denominator for x in (*self.beta, *self.phi)))

    def matrix(self) -> GaitMatrix:
        """The canonical gait matrix this formula implies (Corollary 1)."""
        return self.realize(Fraction(1)).matrix

    def realize(self, tau: Number | float, whole: bool = False) -> Realization:
        """Theorem 3, formula + cycle time -> canonical {G, t}.

        Time 0 is leg 1's 1-to-0 transition; leg i lands at phi_i*tau, lifts at
        (phi_i + beta_i)*tau (mod tau); every such instant starts a new row.
        With ``whole`` the durations must be integers: GaitError ``not_representable`` when
        some beta_i*tau or phi_i*tau is not a whole number.
        """
        t = as_fraction(tau, "tau")
        if t <= 0:
            raise GaitError("bad_formula", f"cycle time tau = {t} is not positive")
        if whole:
            if t.denominator != 1:
                raise GaitError("not_representable", f"cycle time tau = {t} is not whole")
            for name, x in [(f"beta_{i + 1}", b) for i, b in enumerate(self.beta)] + [
                (f"phi_{i + 2}", p) for i, p in enumerate(self.phi)
            ]:
                if (x * t).denominator != 1:
                    raise GaitError(
                        "not_representable",
                        f"{name} * tau = {x} * {t} = {x * t} is not a whole number of ticks "
                        f"(smallest whole tau: {self.min_whole_tau()})",
                    )
        k = self.legs
        events = {Fraction(0)}
        for leg in range(1, k + 1):
            land = self.phase(leg)
            events.add(land)
            events.add((land + self.beta[leg - 1]) % 1)
        times = sorted(events)
        rows: list[int] = []
        for start in times:
            mask = 0
            for leg in range(1, k + 1):
                # Position within leg's own cycle, measured from its landing.
                pos = (start - self.phase(leg)) % 1
                if pos >= self.beta[leg - 1]:
                    mask |= 1 << (leg - 1)
            rows.append(mask)
        ends = [*times[1:], Fraction(1)]
        durations = tuple((e - s) * t for s, e in zip(times, ends, strict=True))
        g = GaitMatrix.from_masks(k, rows)
        return Realization(g, durations)

    def strings(self) -> tuple[list[str], list[str]]:
        """(beta, phi) as ``"p/q"`` strings."""
        return [frac_str(x) for x in self.beta], [frac_str(x) for x in self.phi]


@dataclass(frozen=True)
class Realization:
    """A gait realization {G, t} (Definition 6).  Construct with :meth:`make` (validates)."""

    matrix: GaitMatrix
    durations: tuple[Fraction, ...]

    @classmethod
    def make(
        cls,
        rows: Sequence[str] | GaitMatrix,
        durations: Sequence[Number | float],
        legs: int | None = None,
    ) -> Realization:
        ts = tuple(as_fraction(x, f"duration t_{i + 1}") for i, x in enumerate(durations))
        if isinstance(rows, GaitMatrix):
            validate(rows.legs, rows.rows, ts)
            return cls(rows, ts)
        legs, masks = _parse_rows(rows, legs)
        validate(legs, masks, ts)
        return cls(GaitMatrix(legs, masks), ts)

    @property
    def legs(self) -> int:
        return self.matrix.legs

    @property
    def tau(self) -> Fraction:
        """Cycle time, equation (1)."""
        return sum(self.durations, Fraction(0))

    def row_start(self, row: int) -> Fraction:
        """Time from the start of row 0 to the start of ``row``."""
        return sum(self.durations[:row], Fraction(0))

    def support_time(self, leg: int) -> Fraction:
        """tau_0 of ``leg`` (1-based): total duration of the rows where it is 0 (Definition 7)."""
        return sum(
            (t for r, t in enumerate(self.durations) if self.matrix.state(r, leg) == 0),
            Fraction(0),
        )

    def formula(self) -> Formula:
        """Theorem 3, {G, t} -> g: beta_i = tau0_i / tau, phi_i = d_i / tau (any rotation)."""
        tau = self.tau
        beta = tuple(self.support_time(leg) / tau for leg in range(1, self.legs + 1))
        land1 = self.row_start(self.matrix.landing_row(1))
        phi = tuple(
            ((self.row_start(self.matrix.landing_row(leg)) - land1) % tau) / tau
            for leg in range(2, self.legs + 1)
        )
        return Formula(beta, phi)

    def canonical(self) -> Realization:
        """Rows and durations rotated into canonical form (Definition 4)."""
        o = self.matrix.canonical_offset()
        return Realization(self.matrix.rotated(o), self.durations[o:] + self.durations[:o])

    def scaled_to_integers(self) -> Realization:
        """The same gait formula with the smallest positive integer durations (t / gcd)."""
        den = math.lcm(*(t.denominator for t in self.durations))
        ints = [int(t * den) for t in self.durations]
        g = math.gcd(*ints)
        return Realization(self.matrix, tuple(Fraction(x // g) for x in ints))

    def duration_strings(self) -> list[str]:
        return [frac_str(t) for t in self.durations]
