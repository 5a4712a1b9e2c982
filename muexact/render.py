"""Pictures of grid instances like the paper's Fig. 4 (matplotlib, SVG or PNG by file suffix).

Static cells are grey, each scenario's obstacle cells are coloured by map (one hue per map,
hatched differently per scenario) and labelled when the instance names its scenarios; start and
goal are marked and an optional path is overlaid.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from muexact.errors import InputError
from muexact.grid import GridProblem

_HATCHES = ("", "//", "\\\\", "xx", "..", "oo", "--", "||")


def render_grid(
    problem: GridProblem,
    out: str | os.PathLike[str],
    path: Sequence[Sequence[int]] | None = None,
    labels: dict[tuple[int, int], str] | None = None,
    title: str | None = None,
) -> None:
    """Draw ``problem`` (and ``path``) into ``out`` (``.svg`` or ``.png``).

    ``labels`` maps ``(map, scenario)`` to the text written in that scenario's cells (for
    example a literal of a reduced formula); by default a scenario's name is used when short.
    """
    suffix = os.path.splitext(str(out))[1].lower()
    if suffix not in (".svg", ".png"):
        raise InputError(str(out), "the picture must be a .svg or .png file")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle

    w, h = problem.width, problem.height
    scale = min(0.45, 14.0 / max(w, 1), 10.0 / max(h, 1))
    fig, ax = plt.subplots(figsize=(max(4.0, w * scale + 1.5), max(3.0, h * scale + 1.2)))
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_aspect("equal")
    small = w * h <= 4000
    if small:
        ax.set_xticks(range(w + 1), minor=True)
        ax.set_yticks(range(h + 1), minor=True)
        ax.grid(which="minor", color="#dddddd", linewidth=0.5)
    for x, y in problem.static:
        ax.add_patch(Rectangle((x, y), 1, 1, facecolor="#9a9a9a", edgecolor="none"))
    cmap = plt.get_cmap("tab10" if len(problem.maps) <= 10 else "tab20")
    legend: list[Any] = [Patch(facecolor="#9a9a9a", label="static")]
    show_labels = labels is not None or small
    for i, m in enumerate(problem.maps):
        colour = cmap(i % cmap.N)
        for j, s in enumerate(m.scenarios):
            hatch = _HATCHES[j % len(_HATCHES)]
            text = None
            if labels is not None:
                text = labels.get((i, j))
            elif s.name and len(s.name) <= 4:
                text = s.name
            for o in s.obstacles:
                for x, y in o.cells:
                    ax.add_patch(Rectangle((x, y), 1, 1, facecolor=colour, alpha=0.55,
                                           hatch=hatch, edgecolor="black", linewidth=0.3))
                    if text and show_labels:
                        ax.text(x + 0.5, y + 0.5, text, ha="center", va="center",
                                fontsize=max(4.0, min(9.0, 60 * scale)))
            if len(legend) < 25:
                name = m.name or f"map {i}"
                sname = s.name or f"scenario {j}"
                legend.append(Patch(facecolor=colour, alpha=0.55, hatch=hatch,
                                    label=f"{name}: {sname} (p={s.p})"))
    sx, sy = problem.start
    ax.plot(sx + 0.5, sy + 0.5, marker="^", markersize=10, color="black", linestyle="none",
            label="start")
    for gx, gy in problem.goal:
        ax.plot(gx + 0.5, gy + 0.5, marker="*", markersize=13, color="gold",
                markeredgecolor="black", linestyle="none")
    if path:
        xs = [a[0] + 0.5 for a in path]
        ys = [a[1] + 0.5 for a in path]
        ax.plot(xs, ys, color="crimson", linewidth=2, label="path")
    ax.set_title(title or str(problem.extra.get("name", "muexact grid instance")), fontsize=10)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=legend + handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              fontsize=7, frameon=False)
    fig.tight_layout()
    try:
        fig.savefig(out, dpi=120)
    except OSError as exc:
        raise InputError(str(out), exc.strerror or str(exc)) from None
    finally:
        plt.close(fig)
