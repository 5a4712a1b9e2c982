"""Pictures of a planning run (like the paper's Figs. 1-3): scene, pool samples, path, tree.

Example::

    from muexact.planning import plan
    r = plan("HG-HU", planner="rrt", p_max=0.1, seed=2, mode="endpoints")
    write_plan_plot("hg-hu.png", r)
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

import numpy as np

from muexact import files
from muexact.errors import InputError


def tree_lines(result: Any, resolution: float = 0.1) -> list[np.ndarray]:
    """The tree's edges as polylines of the footprint centroid (one (m, 2) array per edge).

    >>> from muexact.planning import plan
    >>> r = plan("MG-SU", planner="rrt", p_max=0.25, seed=0, max_iterations=20, certify=False)
    >>> len(tree_lines(r)) == len(r.tree) - 1
    True
    """
    from muexact.planning.scenes.geometry import Footprint
    from muexact.planning.scenes.primitives import swept_poses

    tree = result.tree
    scene = result.scene
    if tree is None or scene is None:
        return []
    cx, cy = Footprint(scene.footprint).centroid
    out = []
    for i in range(len(tree)):
        par = int(tree.parents[i])
        if par < 0:
            continue
        start = tree.poses[par]
        omega = scene.angular_speeds[int(tree.primitives[i])]
        arc = np.vstack([start[None], swept_poses(start, omega, scene, resolution)])
        out.append(np.column_stack([arc[:, 0] + cx, arc[:, 1] + cy]))
    return out


def plot_plan(result: Any, ax: Any = None, tree: bool = True, samples: int = 60,
              title: str | None = None) -> Any:
    """Draw a :class:`~muexact.planning.planner_api.PlanResult`: scene, samples, path, tree.

    Returns the matplotlib axes.

    >>> from muexact.planning import plan
    >>> r = plan("BL", planner="rrt", p_max=0.25, seed=0, max_iterations=30, certify=False)
    >>> plot_plan(r, samples=3).get_title().startswith("BL")
    True
    """
    from matplotlib.collections import LineCollection

    from muexact.planning.scenes.scene_plot import plot_scene

    if result.scene is None:
        raise InputError("result", "the plan result carries no scene to draw")
    if title is None:
        state = (f"solved, cost {result.cost:.2f} m" if result.solved
                 else f"not solved in {result.iterations} iterations")
        title = (f"{result.problem}: {result.planner}, {result.test}, p_max = {result.p_max}"
                 f" ({state})")
    ax = plot_scene(result.scene, pool=result.world_pool, poses=result.poses or None, ax=ax,
                    samples=samples, title=title)
    if tree:
        lines = tree_lines(result)
        if lines:
            ax.add_collection(LineCollection(lines, colors="0.45", linewidths=0.4, alpha=0.6,
                                             label=f"tree ({len(lines) + 1} nodes)", zorder=1))
            ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    if result.solved and result.p_coll is not None:
        pc = result.p_coll
        ax.text(0.99, 0.01, f"p_coll in [{pc.lower:.3f}, {pc.upper:.3f}] ({pc.confidence:g}), "
                            f"MC {pc.mc:.3f}", transform=ax.transAxes, ha="right", va="bottom",
                fontsize=7, bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
    return ax


def write_plan_plot(path: str | os.PathLike[str], result: Any, tree: bool = True,
                    samples: int = 60, protect: Iterable[str | os.PathLike[str]] = ()) -> None:
    """Draw a plan (see :func:`plot_plan`) and save it to ``path`` (format from the suffix).

    >>> import tempfile, pathlib
    >>> from muexact.planning import plan
    >>> r = plan("MG-SU", planner="rrt", p_max=0.25, seed=0, max_iterations=30, certify=False)
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "p.png"
    >>> write_plan_plot(out, r, samples=3); out.stat().st_size > 0
    True
    """
    p = os.fspath(path)
    suffix = os.path.splitext(p)[1].lower()
    if suffix not in (".png", ".svg", ".pdf"):
        raise InputError(p, "the picture's name must end in .png, .svg or .pdf")
    files.check_output(p, protect)
    ax = plot_plan(result, tree=tree, samples=samples)
    with files.open_output(p, protect) as f:  # atomic; inputs and special files respected
        ax.figure.savefig(f, format=suffix[1:], dpi=130, bbox_inches="tight")
