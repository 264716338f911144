"""What the reconstruction finds: its options and its results (plain data, no numpy)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from locomata.tracks import LegTrack


@dataclass(frozen=True)
class MergedRow:
    """A row shorter than the merge threshold that was merged away."""

    start_s: float
    duration_s: float
    row: str
    #: The transitions it separated: (leg, new state, original time).
    events: tuple[tuple[int, int, float], ...]
    merged_at_s: float


@dataclass(frozen=True)
class Row:
    """One observed row: the leg states from one event time to the next."""

    start_s: float
    duration_s: float
    row: str


@dataclass(frozen=True)
class Cycle:
    """One leg-1 landing to the next.  ``status``: valid | invalid | uncertain | incomplete."""

    index: int
    start_s: float
    end_s: float
    status: str
    reason: str = ""
    matrix: tuple[str, ...] = ()
    durations: tuple[float, ...] = ()

    @property
    def tau(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class Stat:
    mean: float
    std: float

    def as_json(self) -> dict[str, float]:
        return {"mean": self.mean, "std": self.std}


@dataclass(frozen=True)
class Segment:
    """Consecutive valid cycles with the same canonical matrix."""

    matrix: tuple[str, ...]
    cycles: list[Cycle]
    durations: tuple[float, ...]
    tau: float
    beta: tuple[float, ...]
    phi: tuple[float, ...]
    stats_beta: tuple[Stat, ...]
    stats_phi: tuple[Stat, ...]
    stats_tau: Stat
    properties: dict[str, Any]
    nearest: dict[str, Any] | None

    @property
    def start_s(self) -> float:
        return self.cycles[0].start_s

    @property
    def end_s(self) -> float:
        return self.cycles[-1].end_s

    @property
    def catalog_name(self) -> str | None:
        """The catalog gait this segment *is*: the nearest catalog gait when it has the same
        canonical matrix and its formula is within the tolerance of the measured one
        (``nearest.distance``); None otherwise (not a catalog gait)."""
        n = self.nearest
        tol = self.properties.get("tolerance", 0.0)
        if n is None or not n["same_matrix"] or n["distance"] > tol:
            return None
        return str(n["name"])


@dataclass(frozen=True)
class Transition:
    """A change between two consecutive segments (docs/tools.md, "Segments and
    transitions").  ``last_cycle_end_s``: the end of the first segment's last cycle;
    ``first_cycle_start_s``: the start of the second's first cycle; ``started_s`` and
    ``completed_s``: the same instants moved over the rows that still continue the first
    gait (forward) and already continue the second (backward); ``rows``: the rows observed
    between ``started_s`` and ``completed_s`` (what `theory transition` plans)."""

    before: Segment
    after: Segment
    kind: str  # "gait" (the matrix changes) or "speed" (same matrix, tau steps)
    last_cycle_end_s: float
    first_cycle_start_s: float
    started_s: float
    completed_s: float
    rows: tuple[Row, ...]
    #: Cycles between the two segments that are neither's (invalid, uncertain, or of the
    #: same matrix in the middle of a speed change), by status.
    between: dict[str, int]
    #: Transient segments (fewer than Options.min_cycles cycles) inside the transition.
    through: tuple[Segment, ...] = ()


@dataclass
class Options:
    """Thresholds of the reconstruction; every one is stated in the report."""

    #: Runs shorter than this (seconds) are contact chatter.
    debounce_s: float = 0.010
    #: Rows shorter than this are merged: seconds, or a fraction of the median cycle time
    #: when ``merge_is_fraction``.
    merge: float = 0.02
    merge_is_fraction: bool = True
    #: Tolerance on beta and phi when judging a measured realization regular or symmetric.
    tolerance: float = 0.02
    #: A step in the cycle time larger than this (relative) starts a new segment (same
    #: matrix, new speed); math.inf: never.
    tau_change: float = 0.10
    #: Segments of fewer cycles between two longer ones are transient: part of the
    #: transition between those (reconstruct.transitions).
    min_cycles: int = 2


@dataclass
class Analysis:
    legs: int
    options: Options
    window: tuple[float, float]
    debounce_removed: dict[int, list[float]]
    merge_threshold_s: float
    median_cycle_s: float | None
    merged_rows: list[MergedRow]
    cancelled: list[tuple[int, float]]
    cycles: list[Cycle]
    partial: list[tuple[float, float]]
    segments: list[Segment]
    uncertain: dict[int, list[tuple[float, float]]]
    #: All valid cycles grouped by matrix (over every segment), most cycles first.
    gaits: list[Segment] = field(default_factory=list)
    #: The state functions after debouncing, by leg (what the diagrams draw).
    tracks: dict[int, LegTrack] = field(default_factory=dict)
    #: Every row observed after merging (start, duration, row), in time order.
    rows: list[Row] = field(default_factory=list)
    #: The changes between consecutive segments.
    transitions: list[Transition] = field(default_factory=list)

    @property
    def primary(self) -> Segment | None:
        """The gait with the most valid cycles over the whole log (the earliest of equals):
        the answer ``analyze`` reports, its statistics taken over all those cycles."""
        return self.gaits[0] if self.gaits else None

    def count(self, status: str) -> int:
        return sum(1 for c in self.cycles if c.status == status)


class NoCycleError(ValueError):
    """The data holds no complete, valid gait cycle (the message says why)."""
