"""Pictures of grid instances like the paper's Fig. 4 (matplotlib, SVG or PNG by file suffix).

Static cells are grey, each scenario's obstacle cells are coloured by map (one hue per map, the
second and later scenarios of a map lighter and hatched) and labelled when the instance names
its scenarios; an :class:`Annotation` (``reductions.picture`` makes one for a reduced CNF
instance) gives literal labels (``x1``, ``¬x1``) and gadgets named under the strip. Start
and goal are marked and an optional path is overlaid. A wide grid is cut into column panels
stacked top to bottom, so that a long strip stays readable.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from muexact import files
from muexact.errors import InputError
from muexact.exact.grid import GridProblem

_HATCHES = ("", "//", "\\\\", "xx", "..", "oo", "--", "||")
#: Widest figure drawn, in inches; panels and cell size adapt to it.
_MAX_FIG_W = 15.0
#: Most panels a wide grid is cut into.
_MAX_PANELS = 12


def _rgba(colour: Any) -> tuple[float, float, float, float]:
    """An RGBA array (numpy) as the tuple of floats matplotlib's Patch is typed for."""
    r, g, b, a = (float(v) for v in colour)
    return (r, g, b, a)


def auto_panels(width: int, height: int) -> int:
    """How many column panels to cut a ``width x height`` grid into (1 unless it is very wide).

    >>> auto_panels(35, 3), auto_panels(849, 3)
    (1, 7)
    """
    if width <= 60 or width <= 12 * height:
        return 1
    return max(1, min(_MAX_PANELS, math.ceil(math.sqrt(width / (6 * height)))))


@dataclass(frozen=True)
class Caption:
    """A named column range ``[x0, x0 + width)`` captioned under the strip (a reduction's
    gadget): ``long`` where it fits, else ``short``."""

    x0: int
    width: int
    short: str
    long: str


@dataclass(frozen=True)
class Annotation:
    """What code above the exact side (a reduction) adds to a picture: per-scenario labels that
    replace the scenario legend, and gadgets captioned under the strip."""

    labels: dict[tuple[int, int], str]
    gadgets: tuple[Caption, ...] = ()


def _drawable(text: str) -> str:
    """``text`` with every lone surrogate (a byte that was not UTF-8 in a file name or argument,
    or a ``"\\ud800"`` escape in JSON) shown as U+FFFD: matplotlib cannot draw a surrogate.

    >>> _drawable("a\\udc80b")
    'a\ufffdb'
    """
    return "".join("\ufffd" if "\ud800" <= ch <= "\udfff" else ch for ch in text)


def _caption(gadget: Caption, room_pt: float, font: float) -> str:
    """A gadget's long caption when it fits in ``room_pt`` points, else its short one."""
    return gadget.long if len(gadget.long) * 0.6 * font <= room_pt else gadget.short


def _panel_bounds(width: int, panels: int, cuts: Sequence[int]) -> list[int]:
    """Column bounds of ``panels`` panels; each inner bound snaps to the nearest preferred cut
    (a gadget's first column) so that no gadget is split between panels."""
    bounds = [0]
    for k in range(1, panels):
        target = round(k * width / panels)
        best = min((c for c in cuts if c > bounds[-1]), key=lambda c: abs(c - target),
                   default=target)
        if abs(best - target) > width / (2 * panels):
            best = target
        if bounds[-1] < best < width:
            bounds.append(best)
    bounds.append(width)
    return bounds


def render_grid(
    problem: GridProblem,
    out: str | os.PathLike[str],
    path: Sequence[Sequence[int]] | None = None,
    labels: dict[tuple[int, int], str] | None = None,
    title: str | None = None,
    panels: int | None = None,
    annotation: Annotation | None = None,
) -> None:
    """Draw ``problem`` (and ``path``) into ``out`` (``.svg`` or ``.png``).

    ``labels`` maps ``(map, scenario)`` to the text written in that scenario's cells; by default
    the ``annotation``'s labels, else a scenario's name when short. ``annotation`` (see
    ``reductions.picture``) adds labelled scenarios and gadget captions. ``panels`` cuts
    the grid into that many column ranges (default: :func:`auto_panels`).

    >>> from muexact.exact.examples import demo_grid, demo_path
    >>> render_grid(demo_grid(), "/tmp/demo.svg", path=demo_path())  # doctest: +SKIP
    """
    suffix = os.path.splitext(str(out))[1].lower()
    if suffix not in (".svg", ".png"):
        raise InputError(str(out), "the picture must be a .svg or .png file")
    import matplotlib
    import numpy as np
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch, Rectangle

    w, h = problem.width, problem.height
    npan = auto_panels(w, h) if panels is None else panels
    if isinstance(npan, bool) or not isinstance(npan, int) or npan < 1:
        raise InputError("panels", f"must be a positive integer, got {panels!r}")
    lit_labels = annotation.labels if annotation else {}
    gadgets = list(annotation.gadgets) if annotation else []
    bounds = _panel_bounds(w, min(npan, w), [g.x0 for g in gadgets])
    npan = len(bounds) - 1
    span = max(bounds[k + 1] - bounds[k] for k in range(npan))
    if labels is None:
        labels = lit_labels or {
            (i, j): s.name
            for i, m in enumerate(problem.maps) for j, s in enumerate(m.scenarios)
            if s.name and len(s.name) <= 4
        }
    cell_in = min(0.5, _MAX_FIG_W / span, 9.0 / max(1, h * npan))
    cell_pt = cell_in * 72
    strip_in = h * cell_in + (0.35 if gadgets else 0.15)
    legend_below = span > 3 * h
    fig_w = max(4.0, span * cell_in + (0.6 if legend_below else 3.2))

    # the cell colours as one raster (fast for big grids): white free, grey static, map hues
    img = np.ones((h, w, 4))
    if problem.static:
        sx = np.fromiter((c[0] for c in problem.static), dtype=np.int64, count=len(problem.static))
        sy = np.fromiter((c[1] for c in problem.static), dtype=np.int64, count=len(problem.static))
        img[sy, sx] = to_rgba("#9a9a9a")
    cmap = matplotlib.colormaps["tab10" if len(problem.maps) <= 10 else "tab20"]
    legend: list[Any] = [Patch(facecolor="#9a9a9a", label="static")]
    hatched: list[tuple[int, int, str]] = []
    texts: list[tuple[int, int, str]] = []
    for i, m in enumerate(problem.maps):
        base = np.array(cmap(i % cmap.N))
        for j, s in enumerate(m.scenarios):
            shade = base if j == 0 else 0.55 * base + 0.45
            shade[3] = 1.0
            text = _drawable(str(labels.get((i, j)) or ""))
            for o in s.obstacles:
                for x, y in o.cells:
                    img[y, x] = shade
                    if j:
                        hatched.append((x, y, _HATCHES[j % len(_HATCHES)]))
                    if text:
                        texts.append((x, y, text))
            if len(legend) < 25 and not lit_labels and s.obstacles:
                legend.append(Patch(facecolor=_rgba(shade), hatch=_HATCHES[j % len(_HATCHES)],
                                    label=_drawable(f"{m.name or f'map {i}'}: "
                                                    f"{s.name or f'scenario {j}'} (p={s.p})")))
        if lit_labels and len(legend) < 13:
            light = 0.55 * base + 0.45
            for j, s in enumerate(m.scenarios[:2]):
                face = base if j == 0 else (light[0], light[1], light[2], 1.0)
                legend.append(Patch(facecolor=_rgba(face), hatch=_HATCHES[j],
                                    label=_drawable(f"map {i}, scenario "
                                                    f"{labels.get((i, j), j)} (p={s.p})")))
    if lit_labels and len(problem.maps) > 6:
        legend.append(Patch(facecolor="white", edgecolor="white",
                            label=f"... {len(problem.maps)} maps in all"))

    ncol = 4
    rows = math.ceil((len(legend) + 2 + (1 if path else 0)) / ncol)
    legend_h = 0.16 * rows + 0.15 if legend_below else 0.0
    fig_h = max(1.6, npan * strip_in + 0.5 + legend_h)
    fig = Figure(figsize=(fig_w, fig_h))  # no pyplot: the library never picks a backend
    axes = fig.subplots(npan, 1, squeeze=False)
    fine = cell_pt >= 7
    font = min(9.0, 0.38 * cell_pt)
    tick_font = max(4.0, min(8.0, font))
    for k in range(npan):
        ax = axes[k][0]
        lo, hi = bounds[k], bounds[k + 1]
        ax.imshow(img, origin="lower", extent=(0, w, 0, h), interpolation="nearest",
                  aspect="equal")
        ax.set_xlim(lo, lo + span)
        ax.set_ylim(0, h)
        ax.set_yticks([])
        ax.tick_params(length=0, labelsize=tick_font)
        if fine:
            ax.vlines(range(lo, hi + 1), 0, h, color="#cccccc", linewidth=0.5, zorder=1)
            ax.hlines(range(h + 1), lo, hi, color="#cccccc", linewidth=0.5, zorder=1)
            for x, y, hatch in hatched:
                if lo <= x < hi:
                    ax.add_patch(Rectangle((x, y), 1, 1, facecolor="none", hatch=hatch,
                                           edgecolor="#555555", linewidth=0.0))
        if font >= 3.5:
            for x, y, text in texts:
                if lo <= x < hi:
                    ax.text(x + 0.5, y + 0.5, text, ha="center", va="center", fontsize=font,
                            zorder=6, bbox={"boxstyle": "round,pad=0.15", "facecolor": "white",
                                            "alpha": 0.75, "linewidth": 0})
        ticks = [(g.x0 + g.width / 2, _caption(g, g.width * cell_pt, tick_font))
                 for g in gadgets if lo <= g.x0 + g.width / 2 < hi]
        # gadget captions only when every one fits under its gadget
        fits = all(len(_caption(g, g.width * cell_pt, tick_font)) * 0.6 * tick_font
                   <= g.width * cell_pt for g in gadgets)
        if ticks and fits:
            ax.set_xticks([t for t, _ in ticks], [s for _, s in ticks])
            for g in gadgets:
                if lo < g.x0 < hi:
                    ax.axvline(g.x0, color="#777777", linewidth=0.6, linestyle=":")
        else:
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True, nbins=10))
        for side in ("top", "right", "bottom", "left"):
            ax.spines[side].set_linewidth(0.6)
        if hi < lo + span:  # a shorter last panel: blank out what lies beyond its columns
            ax.add_patch(Rectangle((hi, -0.05 * h), lo + span - hi + 1, 1.1 * h,
                                   facecolor="white", edgecolor="none", zorder=10,
                                   clip_on=False))
            ax.spines["top"].set_bounds(lo, hi)
            ax.spines["bottom"].set_bounds(lo, hi)
            ax.spines["right"].set_position(("data", hi))
        mark = max(4.0, min(11.0, 0.7 * cell_pt))
        sx0, sy0 = problem.start
        ax.plot(sx0 + 0.5, sy0 + 0.5, marker="^", markersize=mark, color="black",
                linestyle="none", label="start" if k == 0 else None, zorder=5)
        gx = [g[0] + 0.5 for g in problem.goal]
        gy = [g[1] + 0.5 for g in problem.goal]
        ax.plot(gx, gy, marker="*", markersize=mark * 1.3, color="gold", markeredgecolor="black",
                linestyle="none", label="goal" if k == 0 else None, zorder=5)
        if path:
            xs = [a[0] + 0.5 for a in path]
            ys = [a[1] + 0.5 for a in path]
            ax.plot(xs, ys, color="crimson", linewidth=max(0.8, min(2.2, 0.18 * cell_pt)),
                    label="path" if k == 0 else None, zorder=4, solid_joinstyle="round")
    heading = title or str(problem.extra.get("name", "muexact grid instance"))
    axes[0][0].set_title(_drawable(heading), fontsize=10)
    handles, _ = axes[0][0].get_legend_handles_labels()
    if legend_below:
        fig.legend(handles=legend + handles, loc="lower center", ncol=ncol, fontsize=7,
                   frameon=False)
        fig.tight_layout(rect=(0, min(0.6, legend_h / fig_h), 1, 1))
    else:
        axes[0][0].legend(handles=legend + handles, loc="upper left",
                          bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        fig.tight_layout()
    # SVG keeps text as text (searchable, smaller files); PNG at a print-friendly resolution;
    # written atomically, or into a device or FIFO, never replacing one (muexact.files)
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "muexact"}), \
            files.open_output(out) as f:
        fig.savefig(f, format=suffix[1:], dpi=150 if suffix == ".png" else 100,
                    bbox_inches="tight", pad_inches=0.08,
                    metadata={"Date": None} if suffix == ".svg" else None)
