"""Hildebrand's gait diagram of a reconstructed gait, and its point on the (beta, phi) square.

Left: one horizontal bar per leg for every support phase (state 0, the foot on the ground),
over a few consecutive cycles of the reported gait, the legs top to bottom in the order
:func:`leg_order` gives (quadrupeds and other k: leg 1 at the top, LF RF LH RH, the gait
matrix's column order; six and eight legs: grouped by side as insect gait diagrams are, left
side front to back then right side front to back, L1 L2 L3 R1 R2 R3, so that each side's
back-to-front wave reads as a staircase); the bottom axis is time
in seconds (from the log's first frame), the top axis the same time in cycles (fractions of
the mean cycle time tau, 0 at the first leg-1 landing drawn).  Dashed lines mark the cycle
boundaries (leg 1 landings, Definition 8's reference).  The bars are the state functions as
analyze reconstructed them (after debouncing).

When the log changes gait or speed (analyze's transitions), the window runs from ``cycles``
cycles before the first transition to ``cycles`` cycles after the last, every segment in
between is labelled above the bars (its gait and tau), and every transition is a shaded
span from its switch to its entry (a solid line where the two coincide) labelled below the
bars with the gaits on either side; the top axis (cycles of one tau) is then left out.

Right (quadrupeds): Hildebrand's partition of the square of regular symmetric gaits, drawn by
:func:`locomata.theory.plot.draw_hildebrand`, with the measured gait at (mean beta, phi_3) and
error bars of one standard deviation over its cycles.
"""

from __future__ import annotations

from typing import Any

from locomata import pictures, reconstruct, theory
from locomata.theory.plot import draw_hildebrand

QUADRUPED_NAMES = {1: "LF", 2: "RF", 3: "LH", 4: "RH"}
#: ``diagram --leg-order`` choices: auto (sides for 6 and 8 legs, numbers otherwise).
LEG_ORDERS = ("auto", "numbers", "sides")
#: Picture suffixes :func:`draw` writes (:mod:`locomata.pictures`).
FORMATS = tuple(pictures.FORMATS)
#: Default resolution of a .png diagram (``diagram --dpi``).
DEFAULT_DPI = pictures.DIAGRAM_DPI


def leg_name(leg: int, legs: int) -> str:
    """The leg's name: LF RF LH RH on a quadruped, L<n>/R<n> (pair n from the front, odd =
    left) on six or eight legs, the number otherwise."""
    if legs == 4:
        return QUADRUPED_NAMES[leg]
    if legs in (6, 8):
        return f"{'L' if leg % 2 else 'R'}{(leg + 1) // 2}"
    return str(leg)


def leg_order(legs: int, order: str = "auto") -> list[int]:
    """Leg numbers top to bottom.  ``numbers``: 1..k (the gait matrix's column order);
    ``sides`` (k even): the left legs front to back, then the right legs front to back
    (1, 3, 5, ..., 2, 4, 6, ...: L1 L2 L3 R1 R2 R3 for a hexapod); ``auto``: ``sides`` for
    six and eight legs, ``numbers`` otherwise (so a quadruped stays LF RF LH RH)."""
    if order not in LEG_ORDERS:
        raise ValueError(f"leg order {order!r} is not one of {', '.join(LEG_ORDERS)}")
    if order == "auto":
        order = "sides" if legs in (6, 8) else "numbers"
    if order == "sides":
        if legs % 2:
            raise ValueError(
                f"--leg-order sides needs an even number of legs; this gait has {legs}"
            )
        return [*range(1, legs + 1, 2), *range(2, legs + 1, 2)]
    return list(range(1, legs + 1))


def _window(
    g: reconstruct.Segment, a: reconstruct.Analysis, cycles: int
) -> list[reconstruct.Cycle]:
    """The first ``cycles`` consecutive valid cycles of the gait (from its longest segment)."""
    best: list[reconstruct.Cycle] = []
    for seg in a.segments:
        if seg.matrix == g.matrix and len(seg.cycles) > len(best):
            best = seg.cycles
    return best[:cycles]


BAR_MEANING = {
    "contact": "support (foot on the ground, state 0)",
    "footfall": "support (touchdown to liftoff, state 0)",
    "command": "support commanded by the controller (state 0)",
    "hbits": "support from the hip bits (state 0)",
}


def draw(
    a: reconstruct.Analysis,
    path: str,
    *,
    cycles: int = 4,
    title: str = "",
    source: str = "contact",
    dpi: int = DEFAULT_DPI,
    order: str = "auto",
) -> dict[str, Any]:
    """Write the figure to ``path``, in the format its suffix names (.png, .svg, .pdf:
    :mod:`locomata.pictures`; ``dpi`` for .png); returns what was drawn.  Raises
    :class:`locomata.pictures.PictureError` (a ValueError) for another suffix, ValueError for
    an ``order`` that does not fit (:func:`leg_order`)."""
    pictures.picture_format(path, "-o")
    fig, info = _figure(a, cycles=cycles, title=title, source=source, order=order)
    try:
        pictures.save_figure(fig, path, dpi)
    finally:
        pictures.pyplot().close(fig)
    return {"output": path, **info}


def figure(
    a: reconstruct.Analysis,
    *,
    cycles: int = 4,
    title: str = "",
    source: str = "contact",
    order: str = "auto",
) -> Any:
    """The matplotlib figure :func:`draw` writes (the caller closes it)."""
    return _figure(a, cycles=cycles, title=title, source=source, order=order)[0]


def _label(s: reconstruct.Segment) -> str:
    if s.catalog_name is not None:
        return s.catalog_name
    return "~" + s.nearest["name"] if s.nearest else "?"


def _figure(
    a: reconstruct.Analysis, *, cycles: int, title: str, source: str, order: str
) -> tuple[Any, dict[str, Any]]:
    g = a.primary
    if g is None:
        raise ValueError("no complete gait cycle to draw")
    top_down = leg_order(a.legs, order)
    plt = pictures.pyplot()
    changes = a.transitions
    if changes:
        first, last = changes[0].before, changes[-1].after
        t0 = first.cycles[-min(cycles, len(first.cycles))].start_s
        t1 = last.cycles[min(cycles, len(last.cycles)) - 1].end_s
        shown = [c for c in a.cycles if c.start_s >= t0 and c.end_s <= t1]
    else:
        shown = _window(g, a, cycles)
        t0, t1 = shown[0].start_s, shown[-1].end_s
    tau = g.tau
    quad = a.legs == 4
    fig = plt.figure(figsize=(15 if quad else (14 if changes else 11), 5.6))
    if quad:
        gs = fig.add_gridspec(1, 2, width_ratios=[2.1, 1])
        ax = fig.add_subplot(gs[0, 0])
        sq = fig.add_subplot(gs[0, 1])
    else:
        ax = fig.add_subplot(1, 1, 1)
        sq = None
    # Support bars.
    for pos, leg in enumerate(top_down):
        y = a.legs - 1 - pos
        bars = [
            (max(r.start, t0), min(r.end, t1) - max(r.start, t0))
            for r in a.tracks[leg].runs
            if r.state == 0 and r.end > t0 and r.start < t1
        ]
        ax.broken_barh(bars, (y - 0.32, 0.64), facecolors="#33527a", edgecolors="none")
    for c in shown:
        ax.axvline(c.start_s, color="#b03a2e", linestyle="--", linewidth=0.9)
    ax.axvline(shown[-1].end_s, color="#b03a2e", linestyle="--", linewidth=0.9)
    ax.set_yticks(range(a.legs))
    names = [leg_name(leg, a.legs) for leg in top_down]
    ax.set_yticklabels(
        [
            f"leg {leg}" + (f" {name}" if name != str(leg) else "")
            for leg, name in reversed(list(zip(top_down, names, strict=True)))
        ]
    )
    ax.set_xlim(t0, t1)
    meaning = BAR_MEANING.get(source, "support (state 0)")
    marks: list[dict[str, Any]] = []
    if changes:
        ax.set_ylim(-1.45, a.legs + 0.55)
        transient = {id(s) for t in changes for s in t.through}
        for seg in a.segments:
            lo, hi = max(seg.start_s, t0), min(seg.end_s, t1)
            if hi <= lo or id(seg) in transient:
                continue
            ax.annotate(
                f"{_label(seg)}\ntau {seg.tau:.3g} s",
                ((lo + hi) / 2, a.legs - 0.42),
                ha="center",
                va="bottom",
                fontsize=8.5,
                color="#1b2631",
                annotation_clip=False,
            )
        for t in changes:
            ax.axvspan(
                t.started_s, t.completed_s, color="#f5b041", alpha=0.45, zorder=0, gid="transition"
            )
            ax.axvline(t.started_s, color="#ca6f1e", linewidth=1.6)
            if t.completed_s > t.started_s:
                ax.axvline(t.completed_s, color="#ca6f1e", linewidth=1.6)
            mid = (t.started_s + t.completed_s) / 2
            ax.text(
                mid,
                -0.95,
                f"{_label(t.before)} → {_label(t.after)}\n"
                + (
                    f"{t.started_s:.2f}-{t.completed_s:.2f} s"
                    if t.completed_s > t.started_s
                    else f"at {t.started_s:.2f} s"
                ),
                ha="center",
                va="center",
                fontsize=8,
                color="#784212",
                bbox={"boxstyle": "round,pad=0.25", "fc": "#fdebd0", "ec": "#ca6f1e"},
            )
            marks.append(
                {
                    "kind": t.kind,
                    "from": t.before.catalog_name,
                    "to": t.after.catalog_name,
                    "started_s": round(t.started_s, 6),
                    "completed_s": round(t.completed_s, 6),
                }
            )
        ax.set_xlabel(
            f"time (s) — bars: {meaning}; dashed: leg 1 lands; orange: transition (switch to entry)"
        )
        ax.set_title(
            (title + "\n" if title else "")
            + f"gait diagram: {len(shown)} cycles, {len(changes)} transition(s): "
            + " → ".join(
                dict.fromkeys([_label(changes[0].before)] + [_label(t.after) for t in changes])
            ),
            fontsize=10,
        )
    else:
        ax.set_ylim(-0.6, a.legs - 0.4)
        ax.set_xlabel(f"time (s) — bars: {meaning}; dashed: leg 1 lands")

        def to_cycles(t: Any) -> Any:
            return (t - t0) / tau

        def to_seconds(c: Any) -> Any:
            return t0 + c * tau

        top = ax.secondary_xaxis("top", functions=(to_cycles, to_seconds))
        top.set_xlabel("time in cycles (t / tau from the first leg-1 landing shown)")
    name = g.nearest["name"] if g.nearest else "?"
    also = [x for x in (g.nearest or {}).get("same_matrix_names", []) if x != name]
    shown_name = name + (f" (same matrix: {', '.join(also)})" if also else "")
    if not changes:
        ax.set_title(
            (title + "\n" if title else "")
            + f"gait diagram: {len(shown)} of {len(g.cycles)} cycles, tau = {tau:.3f} s, "
            f"G = {','.join(g.matrix)}\nnearest catalog gait: {shown_name}",
            fontsize=10,
        )
    point: tuple[float, float] | None = None
    if sq is not None:
        draw_hildebrand(sq, theory.hildebrand_gaits(), fontsize=8)
        transient = {id(s) for t in changes for s in t.through}
        drawn = [s for s in a.segments if id(s) not in transient] if changes else [g]
        point = (sum(g.beta) / len(g.beta), g.phi[1])
        colours = ("crimson", "#1f618d", "#196f3d", "#7d3c98", "#b9770e")
        for si, seg in enumerate(drawn):
            beta = sum(seg.beta) / len(seg.beta)
            phi3 = seg.phi[1]
            colour = colours[si % len(colours)] if changes else "crimson"
            sq.errorbar(
                [beta],
                [phi3],
                xerr=[max(x.std for x in seg.stats_beta)],
                yerr=[seg.stats_phi[1].std],
                fmt="*",
                color=colour,
                markersize=16,
                markeredgecolor="black",
                capsize=4,
                zorder=10,
            )
            text = (
                f"{si + 1}. {_label(seg)}: beta {beta:.3f}, phi_3 {phi3:.3f}"
                if changes
                else f"measured: beta {beta:.3f}, phi_3 {phi3:.3f}"
            )
            sq.annotate(
                text,
                (beta, phi3),
                textcoords="offset points",
                xytext=(-12, -20 - 18 * si),
                ha="right",
                fontsize=9,
                color=colour,
                weight="bold",
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": colour, "alpha": 0.9},
                zorder=11,
            )
        sq.set_title(
            "Hildebrand's regions of regular symmetric gaits"
            + (": the segments, in order" if changes else ""),
            fontsize=10,
        )
        sq.xaxis.label.set_fontsize(8)
        sq.yaxis.label.set_fontsize(7)
    fig.tight_layout()
    return fig, {
        "cycles_drawn": len(shown),
        "from_s": round(t0, 6),
        "to_s": round(t1, 6),
        "matrix": list(g.matrix),
        "tau_s": tau,
        "name": name,
        "legs_top_to_bottom": names,
        "point": [round(point[0], 6), round(point[1], 6)] if point else None,
        "transitions": marks,
    }
