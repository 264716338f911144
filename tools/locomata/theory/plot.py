"""Drawing of Hildebrand's partition of the (beta, phi_3) square (matplotlib, Agg backend)."""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from locomata import pictures
from locomata.theory.hildebrand import (
    CRITICAL_LINES,
    HildebrandGait,
    Line,
    face_polygon,
)


def _segment(ln: Line) -> tuple[list[float], list[float]]:
    """The part of a critical line inside the closed unit square, as two end points."""
    pts: list[tuple[Fraction, Fraction]] = []
    zero, one = Fraction(0), Fraction(1)
    if ln.c == 0:
        b = ln.rhs / ln.b
        pts = [(b, zero), (b, one)]
    else:
        for beta in (zero, one):
            phi = (ln.rhs - ln.b * beta) / ln.c
            if 0 <= phi <= 1:
                pts.append((beta, phi))
        for phi in (zero, one):
            if ln.b != 0:
                beta = (ln.rhs - ln.c * phi) / ln.b
                if 0 <= beta <= 1:
                    pts.append((beta, phi))
    pts = sorted(set(pts))
    return [float(pts[0][0]), float(pts[-1][0])], [float(pts[0][1]), float(pts[-1][1])]


def _flip(y: Any) -> Any:
    """phi_3 <-> Hildebrand phase h = 1 - phi_3 (its own inverse), for the right-hand axis."""
    return 1 - y


#: Size of :func:`plot_hildebrand`'s figure in inches (a .png is this x dpi pixels).
FIGSIZE_IN = (10, 10)
#: Default resolution of :func:`plot_hildebrand` (``theory hildebrand --dpi``).
DEFAULT_DPI = pictures.HILDEBRAND_DPI


def plot_hildebrand(gaits: Sequence[HildebrandGait], path: str, dpi: int = DEFAULT_DPI) -> None:
    """Write a picture of the square partitioned into the regions, lines and points of the
    regular symmetric quadruped gaits, each labelled with its number (as in
    ``locomata theory hildebrand``); the format from ``path``'s suffix (.png, .svg, .pdf,
    :mod:`locomata.pictures`), checked before drawing."""
    pictures.picture_format(path, "--plot")
    plt = pictures.pyplot()
    fig, ax = plt.subplots(figsize=FIGSIZE_IN)
    try:
        draw_hildebrand(ax, gaits)
        fig.tight_layout()
        pictures.save_figure(fig, path, dpi)
    finally:
        plt.close(fig)


def draw_hildebrand(ax: Any, gaits: Sequence[HildebrandGait], fontsize: float = 15) -> None:
    """Draw the partitioned square of :func:`plot_hildebrand` on a matplotlib Axes (also
    used by ``locomata diagram`` to place a measured gait on it)."""
    import matplotlib.pyplot as plt

    cmap = plt.get_cmap("tab20")
    for i, g in enumerate(x for x in gaits if x.dimension == 2):
        poly = face_polygon(g.beta, g.phi)
        xs = [float(p[0]) for p in poly]
        ys = [float(p[1]) for p in poly]
        ax.fill(xs, ys, color=cmap(i % 20), alpha=0.45, linewidth=0)
        cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
        ax.text(cx, cy, str(g.number), ha="center", va="center", fontsize=fontsize, weight="bold")
    for ln in CRITICAL_LINES:
        xs, ys = _segment(ln)
        ax.plot(xs, ys, color="black", linewidth=1.2)
    for g in gaits:
        if g.dimension == 1:
            ax.text(
                float(g.beta),
                float(g.phi),
                str(g.number),
                ha="center",
                va="center",
                fontsize=8,
                color="navy",
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "navy", "lw": 0.5},
            )
        elif g.dimension == 0:
            ax.plot([float(g.beta)], [float(g.phi)], "o", color="darkred", markersize=5)
            ax.annotate(
                str(g.number),
                (float(g.beta), float(g.phi)),
                textcoords="offset points",
                xytext=(6, 6),
                fontsize=8,
                color="darkred",
            )
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xlabel("duty factor beta (all legs)")
    ax.set_ylabel("phi_3: left hind phase relative to left fore (Hildebrand phase h = 1 - phi_3)")
    n_conn = sum(g.connected for g in gaits)
    ax.set_title(
        f"Regular symmetric quadruped gaits: {len(gaits)} gait matrices, {n_conn} connected "
        "(regions, bold);\nlines: boxed numbers, points: red numbers "
        "(see `locomata theory hildebrand`)",
        fontsize=11,
    )
    secondary = ax.secondary_yaxis(
        "right",
        functions=(_flip, _flip),
    )
    secondary.set_ylabel("Hildebrand phase h")
