"""Static stability of an ideal walking machine over a gait cycle (McGhee & Frank 1968).

The ideal machine: massless legs (the centre of mass is the torso's), a body moving at
constant speed, every supporting foot fixed on the ground, so that relative to the body it
moves rearward at constant speed from its landing position to its lift position over its
support time beta_i * tau; a foot in transfer is off the ground and not in the support
polygon.  Leg i lands at phi_i * tau (Definition 8: phases are measured from leg 1's landing).

Geometry (the machine description host_sim reads, machines/*.json, docs/simulator.md):
body frame x forward, y left, origin at the centre of mass (the torso's, ``torso.
com_ahead_of_hips_m`` ahead of the hips' midpoint), so hip i is at
(``hip_x_m - com_ahead_of_hips_m``, ``hip_y_m``), exactly as host_sim places it.  The foot cam
keeps the foot at the constant depth L = thigh + shank below the hip, so at hip angle theta
(positive: foot rearward) the foot is L tan(theta) behind the hip; a support stroke runs from
``hip.h1_rad`` (landing, foot ahead) to ``hip.h3_rad`` (lift): stride L (tan h3 - tan h1).

Margins (signs as host_sim's ``sim_stability_margin``, so predictions and measurements
compare): the static margin is the shortest distance from the centre of mass to an edge of
the support polygon (the convex hull of the feet down), positive inside; outside, with one or
two feet or with collinear feet it is minus the distance to the hull (point, segment); with no
foot down -1.  The longitudinal margin is the distance along the direction of travel (x) from
the centre of mass to the polygon's front and rear boundary, the smaller of the two (negative
when the centre of mass is ahead of or behind the polygon); it is None when there is no
polygon (fewer than three feet, collinear feet) or the line y = 0 misses it.

Events: a foot lifting at time t is off from t on, a foot landing at t is on from t on; every
event is evaluated on both sides (the row ending, at its limit, and the row starting).
Between events the supporting set is fixed and every foot moves linearly in time; for a
regular gait (one duty factor) the feet move together, the polygon translates, and the
margin is a concave function of time (minus the signed distance of a moving point to a convex
set), so its minimum over each row is at one of the row's two ends: the evaluation at the
events is then exact.  For a gait with unequal duty factors the polygon deforms and the
margins are also sampled at ``samples`` evenly spaced instants of the cycle.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from locomata.theory.core import Realization, exact_json, exact_list_json

#: The built-in machine descriptions (host_sim's --machine NAME), in the repository.
MACHINES_DIR = Path(__file__).resolve().parents[3] / "machines"
BUILTIN_MACHINES = ("quadruped", "hexapod")
#: Default number of evenly spaced samples per cycle (besides both sides of every event).
DEFAULT_SAMPLES = 1000

Point = tuple[float, float]


class MachineError(ValueError):
    """A machine description that cannot be read; the message names the file and field."""


@dataclass(frozen=True)
class Machine:
    """The ideal machine's geometry, lengths in metres, body frame at the centre of mass."""

    name: str
    source: str
    leg_names: tuple[str, ...]
    hips: tuple[Point, ...]
    leg_length_m: float
    h1_rad: float
    h3_rad: float

    @property
    def legs(self) -> int:
        return len(self.hips)

    @property
    def reach_ahead_m(self) -> float:
        """How far ahead of its hip a foot lands: -L tan(h1)."""
        return -self.leg_length_m * math.tan(self.h1_rad)

    @property
    def reach_behind_m(self) -> float:
        """How far behind its hip a foot lifts: L tan(h3)."""
        return self.leg_length_m * math.tan(self.h3_rad)

    @property
    def stride_m(self) -> float:
        """L (tan h3 - tan h1): the distance a supporting foot travels relative to the body."""
        return self.reach_ahead_m + self.reach_behind_m


def _number(obj: Any, key: str, where: str, src: str) -> float:
    if not isinstance(obj, dict) or key not in obj:
        raise MachineError(f"{src}: field '{where}': missing")
    v = obj[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise MachineError(f"{src}: field '{where}': expected a number")
    return float(v)


def machine_path(arg: str) -> Path:
    """``quadruped``/``hexapod`` -> machines/NAME.json (a built-in name wins, as in host_sim),
    anything else is a file."""
    return MACHINES_DIR / f"{arg}.json" if arg in BUILTIN_MACHINES else Path(arg)


def load_machine(arg: str) -> Machine:
    """Read a machine description (the fields this model uses); MachineError names the
    file and the field of anything missing or wrong."""
    path = machine_path(arg)
    src = str(path) if arg not in BUILTIN_MACHINES else f"machines/{arg}.json"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        extra = (
            ""
            if arg in BUILTIN_MACHINES
            else f" (not a built-in machine either: {', '.join(BUILTIN_MACHINES)})"
        )
        raise MachineError(f"--machine {arg}: cannot open: {exc.strerror}{extra}") from exc
    except UnicodeDecodeError as exc:
        raise MachineError(f"{src}: not UTF-8 text ({exc.reason})") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MachineError(f"{src}: line {exc.lineno}: not valid JSON ({exc.msg})") from exc
    if not isinstance(data, dict):
        raise MachineError(f"{src}: expected a JSON object")
    legs = data.get("legs")
    if not isinstance(legs, list) or not 1 <= len(legs) <= 8:
        raise MachineError(f"{src}: field 'legs': expected an array of 1..8 legs")
    torso = data.get("torso")
    com_ahead = _number(torso, "com_ahead_of_hips_m", "torso.com_ahead_of_hips_m", src)
    names: list[str] = []
    hips: list[Point] = []
    for i, leg in enumerate(legs):
        if not isinstance(leg, dict):
            raise MachineError(f"{src}: field 'legs[{i}]': expected an object")
        name = leg.get("name")
        if not isinstance(name, str):
            raise MachineError(f"{src}: field 'legs[{i}].name': expected a string")
        names.append(name)
        x = _number(leg, "hip_x_m", f"legs[{i}].hip_x_m", src)
        y = _number(leg, "hip_y_m", f"legs[{i}].hip_y_m", src)
        hips.append((x - com_ahead, y))
    thigh = _number(data.get("thigh"), "length_m", "thigh.length_m", src)
    shank = _number(data.get("shank"), "length_m", "shank.length_m", src)
    if thigh <= 0 or shank <= 0:
        raise MachineError(f"{src}: field 'thigh.length_m'/'shank.length_m': must be positive")
    hip = data.get("hip")
    h1 = _number(hip, "h1_rad", "hip.h1_rad", src)
    h3 = _number(hip, "h3_rad", "hip.h3_rad", src)
    if not -math.pi / 2 < h1 < h3 < math.pi / 2:
        raise MachineError(
            f"{src}: field 'hip.h1_rad': need -pi/2 < h1_rad < h3_rad < pi/2 (got {h1}, {h3})"
        )
    mname = data.get("name")
    return Machine(
        name=mname if isinstance(mname, str) else path.stem,
        source=src,
        leg_names=tuple(names),
        hips=tuple(hips),
        leg_length_m=thigh + shank,
        h1_rad=h1,
        h3_rad=h3,
    )


# ---- margins of one support set ---------------------------------------------------------


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _seg_dist(p: Point, a: Point, b: Point) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    d2 = dx * dx + dy * dy
    s = 0.0 if d2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / d2))
    return math.hypot(p[0] - a[0] - s * dx, p[1] - a[1] - s * dy)


def convex_hull(points: Sequence[Point]) -> list[Point]:
    """Andrew's monotone chain, counter-clockwise, collinear points dropped (as host_sim)."""
    pts = sorted(points)
    if len(pts) < 3:
        return list(pts)
    lower: list[Point] = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[Point] = []
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def static_margin(feet: Sequence[Point], com: Point = (0.0, 0.0)) -> float:
    """host_sim's sim_stability_margin: distance to the nearest edge of the support polygon,
    positive inside; -distance to the hull with 1-2 or collinear feet or outside; -1 with no
    foot down."""
    n = len(feet)
    if n == 0:
        return -1.0
    if n == 1:
        return -math.hypot(com[0] - feet[0][0], com[1] - feet[0][1])
    if n == 2:
        return -_seg_dist(com, feet[0], feet[1])
    hull = convex_hull(feet)
    if len(hull) < 3:
        pts = sorted(feet)
        return -min(_seg_dist(com, pts[i], pts[i + 1]) for i in range(n - 1))
    inside = all(_cross(hull[i], hull[(i + 1) % len(hull)], com) >= 0 for i in range(len(hull)))
    best = min(_seg_dist(com, hull[i], hull[(i + 1) % len(hull)]) for i in range(len(hull)))
    return best if inside else -best


def longitudinal_margin(feet: Sequence[Point], com: Point = (0.0, 0.0)) -> float | None:
    """McGhee & Frank's longitudinal stability margin: along the line through the centre of
    mass in the direction of travel (x), the distance to the polygon's front boundary and to
    its rear boundary, the smaller (negative when the centre of mass is outside, ahead or
    behind); None with no polygon (fewer than 3 feet, collinear) or when the line misses it."""
    if len(feet) < 3:
        return None
    hull = convex_hull(feet)
    if len(hull) < 3:
        return None
    xs: list[float] = []
    y = com[1]
    for i in range(len(hull)):
        (x0, y0), (x1, y1) = hull[i], hull[(i + 1) % len(hull)]
        if (y0 - y) * (y1 - y) > 0:
            continue
        if y0 == y1:
            xs += [x0, x1]
        else:
            xs.append(x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    if not xs:
        return None
    return min(max(xs) - com[0], com[0] - min(xs))


# ---- a cycle ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Sample:
    """The support set and margins at one instant; ``side`` says which side of an event:
    "start" (the row beginning at ``fraction``), "end" (the limit as the row ends there) or
    "inside"."""

    fraction: Fraction  # of the cycle, from the start of the realization's first row
    row: int  # 0-based row of G in effect (for "end": the row that is ending)
    side: str
    feet: tuple[tuple[int, Point], ...]  # (leg 1-based, foot position) of the feet down
    static_m: float
    longitudinal_m: float | None


@dataclass(frozen=True)
class Extremum:
    margin_m: float | None
    sample: Sample


@dataclass(frozen=True)
class StabilityResult:
    machine: Machine
    realization: Realization
    samples_per_cycle: int
    samples: tuple[Sample, ...]  # in time order
    min_static: Extremum
    min_longitudinal: Extremum
    regular: bool

    def row_samples(self, row: int) -> tuple[Sample, Sample]:
        """The (start, end) samples of a row."""
        start = next(s for s in self.samples if s.row == row and s.side == "start")
        end = next(s for s in self.samples if s.row == row and s.side == "end")
        return start, end


def _feet(
    machine: Machine,
    betas: dict[int, Fraction],
    elapsed: dict[int, Fraction],
    dt: Fraction,
) -> tuple[tuple[int, Point], ...]:
    """Feet down at ``dt`` (fraction of the cycle) after a row's start; ``elapsed``: the
    support time (fraction of the cycle) each foot down has had at the row's start."""
    out = []
    for leg, e0 in elapsed.items():
        s = float((e0 + dt) / betas[leg])  # 0 at landing, 1 at lift
        hx, hy = machine.hips[leg - 1]
        x = hx + machine.reach_ahead_m - s * machine.stride_m
        out.append((leg, (x, hy)))
    return tuple(out)


def analyse(machine: Machine, u: Realization, samples: int = DEFAULT_SAMPLES) -> StabilityResult:
    """Margins over one cycle of ``u`` on ``machine`` (both sides of every event plus
    ``samples`` evenly spaced instants); the machine must have the gait's number of legs."""
    if machine.legs != u.legs:
        raise MachineError(
            f"the gait has {u.legs} legs; the machine '{machine.name}' ({machine.source}) has "
            f"{machine.legs}"
        )
    if samples < 0:
        raise MachineError(f"samples {samples}: must be 0 or more")
    tau = u.tau
    g = u.matrix
    landing = {leg: u.row_start(g.landing_row(leg)) / tau for leg in range(1, u.legs + 1)}
    betas = {leg: u.support_time(leg) / tau for leg in range(1, u.legs + 1)}
    starts = [Fraction(0)]
    for t in u.durations[:-1]:
        starts.append(starts[-1] + t / tau)
    out: list[Sample] = []
    for r in range(g.n):
        start = starts[r]
        length = u.durations[r] / tau
        elapsed = {
            leg: (start - landing[leg]) % 1 for leg in range(1, u.legs + 1) if g.state(r, leg) == 0
        }
        points: list[tuple[Fraction, str]] = [(Fraction(0), "start")]
        if samples:
            k = math.ceil(start * samples)
            while Fraction(k, samples) < start + length:
                if Fraction(k, samples) > start:
                    points.append((Fraction(k, samples) - start, "inside"))
                k += 1
        points.append((length, "end"))
        for dt, side in points:
            feet = _feet(machine, betas, elapsed, dt)
            pts = [p for _, p in feet]
            out.append(
                Sample(
                    fraction=start + dt,
                    row=r,
                    side=side,
                    feet=feet,
                    static_m=static_margin(pts),
                    longitudinal_m=longitudinal_margin(pts),
                )
            )
    smin = min(out, key=lambda s: s.static_m)
    undefined = [s for s in out if s.longitudinal_m is None]
    if undefined:
        lmin = Extremum(None, undefined[0])
    else:
        first = min(out, key=lambda s: s.longitudinal_m if s.longitudinal_m is not None else 0.0)
        lmin = Extremum(first.longitudinal_m, first)
    return StabilityResult(
        machine=machine,
        realization=u,
        samples_per_cycle=samples,
        samples=tuple(out),
        min_static=Extremum(smin.static_m, smin),
        min_longitudinal=lmin,
        regular=len(set(betas.values())) == 1,
    )


def min_static_margin_events(machine: Machine, u: Realization) -> float:
    """The least static margin over a cycle from both sides of every event only (exact for a
    regular gait: the margin is concave between events); used by :func:`margin_map`."""
    return analyse(machine, u, samples=0).min_static.sample.static_m


# ---- JSON -------------------------------------------------------------------------------


def json_m(x: float) -> float:
    """A length in metres as the JSON gives it: rounded to the micrometre."""
    return round(x, 6)


def _where(s: Sample, u: Realization, tau_s: Fraction) -> dict[str, Any]:
    return {
        "fraction": exact_json(s.fraction),
        "time_s": float(s.fraction * tau_s),
        "row": u.matrix.strings()[s.row],
        "row_number": s.row + 1,
        "side": s.side,
        "feet_down": [leg for leg, _ in s.feet],
    }


def result_json(res: StabilityResult, tau_s: Fraction) -> dict[str, Any]:
    """The ``--json`` object of ``locomata theory stability`` (docs/theory.md)."""
    m = res.machine
    u = res.realization
    f = u.formula()
    rows = []
    for r in range(u.matrix.n):
        a, b = res.row_samples(r)
        rows.append(
            {
                "row": u.matrix.strings()[r],
                "start": exact_json(a.fraction),
                "end": exact_json(b.fraction),
                "feet_down": [leg for leg, _ in a.feet],
                "polygon_start_m": [
                    [json_m(x), json_m(y)] for x, y in convex_hull([p for _, p in a.feet])
                ],
                "polygon_end_m": [
                    [json_m(x), json_m(y)] for x, y in convex_hull([p for _, p in b.feet])
                ],
                "static_margin_start_m": json_m(a.static_m),
                "static_margin_end_m": json_m(b.static_m),
                "longitudinal_margin_start_m": None
                if a.longitudinal_m is None
                else json_m(a.longitudinal_m),
                "longitudinal_margin_end_m": None
                if b.longitudinal_m is None
                else json_m(b.longitudinal_m),
            }
        )
    beta = f.beta[0]
    return {
        "machine": m.name,
        "machine_file": m.source,
        "legs": [
            {"leg": i + 1, "name": n, "hip_x_m": json_m(h[0]), "hip_y_m": json_m(h[1])}
            for i, (n, h) in enumerate(zip(m.leg_names, m.hips, strict=True))
        ],
        "com_m": [0.0, 0.0],
        "leg_length_m": json_m(m.leg_length_m),
        "stride_m": json_m(m.stride_m),
        "matrix": u.matrix.strings(),
        "durations": exact_list_json(u.durations),
        "beta": exact_list_json(f.beta),
        "phi": exact_list_json(f.phi),
        "tau_s": float(tau_s),
        "regular": res.regular,
        "body_speed_mps": json_m(m.stride_m / float(beta * tau_s)) if res.regular else None,
        "samples_per_cycle": res.samples_per_cycle,
        "exact_at_events": res.regular,
        "min_static_margin_m": json_m(res.min_static.sample.static_m),
        "min_static_margin_at": _where(res.min_static.sample, u, tau_s),
        "statically_stable": res.min_static.sample.static_m > 0,
        "min_longitudinal_margin_m": None
        if res.min_longitudinal.margin_m is None
        else json_m(res.min_longitudinal.margin_m),
        "min_longitudinal_margin_at": _where(res.min_longitudinal.sample, u, tau_s),
        "rows": rows,
    }


# ---- the (beta, phi_3) map ----------------------------------------------------------------


#: Cells per axis of :func:`margin_map` (beta in [1/2, 1), phi_3 in [0, 1)).
MAP_GRID = 60


def margin_map(machine: Machine, grid: int = MAP_GRID) -> list[list[float]]:
    """The least static margin over a cycle of the regular symmetric quadruped gait at the
    centre of every cell of a grid x grid partition of beta in [1/2, 1) x phi_3 in [0, 1):
    ``out[j][i]`` at beta = 1/2 + (i + 1/2)/(2 grid), phi_3 = (j + 1/2)/grid."""
    from locomata.theory.hildebrand import formula

    if machine.legs != 4:
        raise MachineError(
            f"--map draws quadruped gaits; the machine '{machine.name}' has {machine.legs} legs"
        )
    out = []
    for j in range(grid):
        phi = Fraction(2 * j + 1, 2 * grid)
        row = []
        for i in range(grid):
            beta = Fraction(1, 2) + Fraction(2 * i + 1, 4 * grid)
            row.append(min_static_margin_events(machine, formula(beta, phi).realize(1)))
        out.append(row)
    return out


def plot_margin_map(machine: Machine, path: str, dpi: int, grid: int | None = None) -> None:
    """Two panels: the least static margin over (beta, phi_3) with the critical lines and the
    zero contour, and Hildebrand's partition beside it; the crawl marked on both."""
    from locomata import pictures
    from locomata.theory.hildebrand import CRITICAL_LINES, gaits
    from locomata.theory.plot import _segment, draw_hildebrand

    pictures.picture_format(path, "--map")
    grid = MAP_GRID if grid is None else grid
    values = margin_map(machine, grid)
    plt = pictures.pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(18, 9))
    try:
        mm = [[v * 1000 for v in row] for row in values]
        lim = max(abs(v) for row in mm for v in row)
        im = ax.imshow(
            mm,
            origin="lower",
            extent=(0.5, 1.0, 0.0, 1.0),
            aspect="auto",
            cmap="RdYlGn",
            vmin=-lim,
            vmax=lim,
        )
        fig.colorbar(im, ax=ax, label="least static margin over the cycle (mm)")
        xs = [0.5 + (i + 0.5) / (2 * grid) for i in range(grid)]
        ys = [(j + 0.5) / grid for j in range(grid)]
        ax.contour(xs, ys, mm, levels=[0.0], colors="black", linewidths=2)
        for ln in CRITICAL_LINES:
            lx, ly = _segment(ln)
            ax.plot(lx, ly, color="grey", linewidth=0.8)
        for a in (ax, bx):
            a.plot([11 / 12], [3 / 4], "*", color="blue", markersize=18, label="crawl")
            a.legend(loc="lower left")
        ax.set_xlim(0.5, 1.0)
        ax.set_ylim(0.0, 1.0)
        ax.set_xlabel("duty factor beta (all legs)")
        ax.set_ylabel("phi_3: left hind phase relative to left fore")
        ax.set_title(
            f"Least static margin, ideal machine '{machine.name}' (stride "
            f"{machine.stride_m:.4f} m), {grid} x {grid} grid;\nblack: margin 0, grey: "
            "Hildebrand's critical lines",
            fontsize=11,
        )
        draw_hildebrand(bx, gaits(), fontsize=11)
        fig.tight_layout()
        pictures.save_figure(fig, path, dpi)
    finally:
        plt.close(fig)
