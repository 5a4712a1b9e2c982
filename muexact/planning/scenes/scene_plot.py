"""Pictures of a scene (matplotlib, like the paper's Figs. 1-3): obstacle samples, path footprints.

Interface (stable)::

    plot_scene(scene, pool=None, poses=None, ax=None, samples=60, title=None) -> Axes
    write_plot(path, scene, pool=None, poses=None, title=None, samples=60) -> None

``plot_scene`` draws the region, static polygons, the goal box, the start footprint, the outlines
of up to ``samples`` pool samples per obstacle (translucent, one colour per map, one line style
per scenario, the mean pose drawn solid), and optionally the footprints of a path. It returns the
axes so callers can draw more (e.g. a planner's tree) before saving.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from muexact import files
from muexact.errors import InputError
from muexact.planning.check.worlds import WorldPool
from muexact.planning.scenes.polygons import Footprint, place_points
from muexact.planning.scenes.scene import Scene

#: One colour per map (cycled).
MAP_COLOURS = ("tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive")
#: One line style per scenario of a map (cycled).
SCENARIO_STYLES = ("-", "--", ":", "-.")


def _outline(ax: Any, pts: np.ndarray, **kw: Any) -> None:
    closed = np.vstack([pts, pts[:1]])
    ax.plot(closed[:, 0], closed[:, 1], **kw)


def plot_scene(scene: Scene, pool: WorldPool | None = None, poses: Any = None, ax: Any = None,
               samples: int = 60, title: str | None = None) -> Any:
    """Draw ``scene`` with its pool's obstacle samples and a path's footprints on ``ax``.

    Returns the axes.

    Parameters
    ----------
    scene
        The scene to draw.
    pool
        Whose world samples to draw; a pool of 200 worlds (seed 0) is drawn when none is given.
    poses
        A path's ``(n, 3)`` poses, its footprints drawn; ``None`` draws no path.
    ax
        The matplotlib axes to draw on; ``None`` makes a new figure.
    samples
        How many of the pool's worlds to draw.
    title
        The axes' title (default the scene's name).

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> ax = plot_scene(builtin_scene("BL"), samples=5)
    >>> [float(v) for v in ax.get_xlim()]
    [-0.2, 10.2]
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    if ax is None:
        fig = Figure(figsize=(6.4, 6.4))
        ax = fig.add_subplot(1, 1, 1)
    if pool is None:
        pool = WorldPool(scene, 200, 0)
    x0, y0, x1, y1 = scene.region
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="black", lw=1.5))
    for poly in scene.static:
        p = np.asarray(poly)
        ax.fill(p[:, 0], p[:, 1], color="0.35", alpha=0.9, lw=0)
    for g, (i, j, k) in enumerate(pool.obstacle_ids):
        colour = MAP_COLOURS[i % len(MAP_COLOURS)]
        style = SCENARIO_STYLES[j % len(SCENARIO_STYLES)]
        p_ij = scene.maps[i].scenarios[j].p
        outlines = pool.outlines(g)[:samples]
        for pts in outlines:
            _outline(ax, pts, color=colour, ls=style, lw=0.6, alpha=0.25)
        ob = pool.prepared[g]
        mean = np.asarray(ob.obstacle.mean, dtype=np.float64)[None]
        label = f"map {i}, scenario {j} (p = {p_ij})" if k == 0 else None
        _outline(ax, _mean_outline(ob, mean), color=colour, ls=style, lw=1.6, alpha=0.9,
                 label=label)
    (gx0, gx1), (gy0, gy1) = scene.goal_box
    ax.add_patch(Rectangle((gx0, gy0), gx1 - gx0, gy1 - gy0, facecolor="tab:green", alpha=0.25,
                           edgecolor="tab:green", lw=1.2, label="goal box"))
    fp = Footprint(scene.footprint)
    start = np.asarray(scene.start, dtype=np.float64)[None]
    for piece in fp.place(start):
        _outline(ax, piece[0], color="tab:blue", lw=1.6, label="start")
    if poses is not None:
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        for f, piece in enumerate(fp.place(p)):
            for q, pts in enumerate(piece):
                _outline(ax, pts, color="tab:blue", lw=0.8, alpha=0.7,
                         label="path footprints" if q == 0 and f == 0 else None)
        cx, cy = fp.centroid
        ax.plot(p[:, 0] + cx, p[:, 1] + cy, color="tab:blue", lw=1.0, alpha=0.9)
    pad = 0.02 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title is None:
        title = scene.name or "scene"
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    return ax


def _mean_outline(ob: Any, mean: np.ndarray) -> np.ndarray:
    poly = np.asarray(ob.obstacle.polygon, dtype=np.float64) - ob.centroid
    return place_points(poly, mean[:1], ob.centroid)[0]


def write_plot(path: str | os.PathLike[str], scene: Scene, pool: WorldPool | None = None,
               poses: Any = None, title: str | None = None, samples: int = 60) -> None:
    """Draw the scene (see :func:`plot_scene`) and save it to ``path`` (format from the suffix).

    >>> import tempfile, pathlib
    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "bl.png"
    >>> write_plot(out, builtin_scene("BL"), samples=3); out.stat().st_size > 0
    True
    """
    p = os.fspath(path)
    suffix = os.path.splitext(p)[1].lower()
    if suffix not in (".png", ".svg", ".pdf"):
        raise InputError(p, "the picture's name must end in .png, .svg or .pdf")
    files.check_output(p)
    ax = plot_scene(scene, pool=pool, poses=poses, samples=samples, title=title)
    with files.open_output(p) as f:  # atomic; special files respected
        ax.figure.savefig(f, format=suffix[1:], dpi=120, bbox_inches="tight")
