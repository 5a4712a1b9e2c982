"""RRT over motion primitives, written against the chance-constraint checker only.

Each iteration samples a target (with probability ``goal_bias`` the goal box centre with heading
pi/2, else a uniform configuration of the region), picks the tree node nearest to it under the
protocol's metric (``0.5 * d_xy^2 / max d_xy^2 + 0.5 * (1 - cos dtheta)^2 / max (1 - cos)^2``, the
maxima taken over the tree), and asks the checker for that node's child by the primitive whose end
pose is nearest to the target in the plane. The search stops when an accepted child's (x, y) lies
in the goal box, or after ``max_iterations`` iterations. No probability appears here.

Example::

    result = rrt(checker, np.random.default_rng(0), max_iterations=5000)
    poses = checker.path(result.goal) if result.solved else []
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.planning.checker import Node

GOAL_BIAS = 0.3


@dataclass(frozen=True)
class SearchResult:
    """What a search returns: the goal node (``None`` if not solved) and iterations used."""

    solved: bool
    goal: Node | None
    iterations: int


def nearest_node(xs: np.ndarray, ys: np.ndarray, ts: np.ndarray, qx: float, qy: float,
                 qt: float) -> int:
    """Index of the node nearest to ``(qx, qy, qt)`` under the protocol's normalised metric.

    ``0.5 * d^2 / max d^2 + 0.5 * (1 - cos dtheta)^2 / max (1 - cos dtheta)^2`` (a term whose
    maximum over the tree is 0 drops out); the first index wins ties.

    >>> nearest_node(np.array([0.0, 1.0]), np.array([0.0, 0.0]), np.zeros(2), 0.9, 0.0, 0.0)
    1
    """
    n = len(xs)
    if n == 0 or len(ys) != n or len(ts) != n:
        raise ParameterError("xs", "needs one or more nodes, with equal-length coordinates")
    return int(_nearest_kernel()(np.asarray(xs, float), np.asarray(ys, float),
                                 np.asarray(ts, float), n, qx, qy, qt))


_NEAREST: Any = None


def _nearest_kernel() -> Any:
    global _NEAREST
    if _NEAREST is None:
        from numba import njit

        @njit(cache=True)
        def kernel(xs, ys, ts, n, qx, qy, qt):  # noqa: ANN001, ANN202
            mx = 0.0
            ma = 0.0
            for i in range(n):
                dx = xs[i] - qx
                dy = ys[i] - qy
                d = dx * dx + dy * dy
                a = 1.0 - np.cos(ts[i] - qt)
                a *= a
                mx = max(mx, d)
                ma = max(ma, a)
            sx = 0.5 / mx if mx > 0 else 0.0
            sa = 0.5 / ma if ma > 0 else 0.0
            best = 0
            bscore = np.inf
            for i in range(n):
                dx = xs[i] - qx
                dy = ys[i] - qy
                a = 1.0 - np.cos(ts[i] - qt)
                score = sx * (dx * dx + dy * dy) + sa * a * a
                if score < bscore:
                    bscore = score
                    best = i
            return best

        _NEAREST = kernel
    return _NEAREST


def rrt(checker, rng: np.random.Generator, max_iterations: int = 5000,  # type: ignore[no-untyped-def]
        goal_bias: float = GOAL_BIAS) -> SearchResult:
    """Grow a tree from ``checker.root`` until a node reaches the goal box.

    Example::

        res = rrt(checker, np.random.default_rng(3))
    """
    if max_iterations < 0:
        raise ParameterError("max_iterations", "must be >= 0")
    if not 0.0 <= goal_bias <= 1.0:
        raise ParameterError("goal_bias", "must lie in [0, 1]")
    nearest = _nearest_kernel()
    root = checker.root
    if checker.in_goal(root.pose):
        return SearchResult(True, root, 0)
    x0, y0, x1, y1 = checker.region
    gx, gy, gt = checker.goal_centre
    cap = 1024
    xs = np.empty(cap)
    ys = np.empty(cap)
    ts = np.empty(cap)
    nodes: list[Node] = [root]
    xs[0], ys[0], ts[0] = root.pose
    n = 1
    seen = {root.index}
    # random numbers in blocks (same stream as one draw at a time, in the same order)
    block = 4 * max(1, min(max_iterations, 4096))
    u = rng.random((block, 4))
    ui = 0
    for it in range(1, max_iterations + 1):
        if ui == block:
            u = rng.random((block, 4))
            ui = 0
        r = u[ui]
        ui += 1
        if r[0] < goal_bias:
            qx, qy, qt = gx, gy, gt
        else:
            qx = x0 + (x1 - x0) * r[1]
            qy = y0 + (y1 - y0) * r[2]
            qt = -np.pi + 2.0 * np.pi * r[3]
        near = nodes[nearest(xs, ys, ts, n, qx, qy, qt)]
        ends = checker.successors(near).tolist()
        k = min(range(len(ends)), key=lambda i: (ends[i][0] - qx) ** 2 + (ends[i][1] - qy) ** 2)
        child = checker.extend(near, k)
        if child is None or child.index in seen:
            continue  # refused, or a repeat of a pair asked before (already in the tree)
        seen.add(child.index)
        if n == cap:
            cap *= 2
            xs = np.resize(xs, cap)
            ys = np.resize(ys, cap)
            ts = np.resize(ts, cap)
        nodes.append(child)
        xs[n], ys[n], ts[n] = child.pose
        n += 1
        if checker.in_goal(child.pose):
            return SearchResult(True, child, it)
    return SearchResult(False, None, max_iterations)
