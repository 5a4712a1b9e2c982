"""A picture of a reduced scene: walls, doors labelled with their literals, optionally a path."""

from __future__ import annotations

import os
from typing import Any

from muexact.errors import InputError
from reductions.sat_to_scene import WALL, ReducedScene


def render_scene(reduced: ReducedScene, path: str | os.PathLike[str], poses: Any = None,
                 title: str | None = None) -> None:
    """Draw ``reduced`` (and the footprints of ``poses``) to a ``.png`` or ``.svg`` file.

    A wide figure (the corridor is long); each door carries its literal, each strip its name.
    """
    from matplotlib.figure import Figure

    from muexact import files
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.scene_plot import plot_scene

    p = os.fspath(path)
    suffix = os.path.splitext(p)[1].lower()
    if suffix not in (".png", ".svg"):
        raise InputError(p, "the picture must be a .svg or .png file")
    files.check_output(p)
    scene = reduced.scene
    x0, y0, x1, y1 = scene.region
    width = min(24.0, max(6.0, 0.9 * (x1 - x0)))
    fig = Figure(figsize=(width, max(2.5, width * (y1 - y0) / (x1 - x0) + 1.2)))
    ax = fig.add_subplot(1, 1, 1)
    plot_scene(scene, pool=WorldPool(scene, 1, 0), poses=poses, ax=ax, samples=0,
               title=title or scene.name)
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()
    for s in reduced.strips:
        for lane, lit in s.doors:
            y = reduced.lanes[lane] + 0.15
            ax.text(s.x0 + WALL / 2, y, f"x{lit}" if lit > 0 else f"¬x{-lit}", ha="center",
                    va="center", rotation=90, fontsize=7,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 0.5})
        name = f"x{s.index}" if s.kind == "variable" else f"c{s.index + 1}"
        ax.text(s.x0 + WALL / 2, y0 - 0.05, name, ha="center", va="top", fontsize=7)
    with files.open_output(p) as f:
        fig.savefig(f, format=suffix[1:], dpi=110, bbox_inches="tight")
