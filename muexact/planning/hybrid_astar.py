"""Hybrid A* over motion primitives, written against the chance-constraint checker only.

Configurations are binned into cells of ``xy_cell`` metres and ``theta_cell`` radians (0.25 m and
pi/2 in the protocol); each cell is expanded at most once. The priority is ``g + h`` with ``g`` the
travelled length (``checker.step_cost`` per primitive) and ``h`` the Euclidean distance from (x, y)
to the goal box centre. A child is sent to the checker only if its cell is still open and its ``g``
beats the best known for that cell, so no test is spent on a child the search would throw away;
of several children of one node in the same cell, the next is tested only if the earlier ones
were refused (the children of one expansion go to the checker in one batch per round). An
iteration is one expansion; the search stops when an expanded node lies in the goal box, when the
queue is empty, or after ``max_iterations`` expansions. Ties break on ``h``, then on insertion
order, so a run is a deterministic function of the checker's answers.

Example::

    result = hybrid_astar(checker, max_iterations=5000)
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from muexact.errors import ParameterError
from muexact.planning.rrt import SearchResult

XY_CELL = 0.25
THETA_CELL = math.pi / 2


def _cell(x: float, y: float, t: float, xy: float, th: float, nth: int) -> tuple[int, int, int]:
    """The cell of a configuration (heading bins taken modulo a full turn)."""
    return (math.floor(x / xy), math.floor(y / xy), math.floor(t / th) % nth)


def hybrid_astar(checker, max_iterations: int = 5000,  # type: ignore[no-untyped-def]
                 xy_cell: float = XY_CELL, theta_cell: float = THETA_CELL) -> SearchResult:
    """Best-first search on (cell, heading) bins from ``checker.root`` to the goal box.

    Example::

        res = hybrid_astar(checker)
        cost = res.goal.cost if res.solved else None
    """
    if max_iterations < 0:
        raise ParameterError("max_iterations", "must be >= 0")
    if not (xy_cell > 0 and theta_cell > 0):
        raise ParameterError("xy_cell", "cell sizes must be positive")
    nth = max(1, round(2 * math.pi / theta_cell))
    cell_size = np.array([xy_cell, xy_cell, theta_cell])
    inf = math.inf
    gx, gy, _ = checker.goal_centre
    step = checker.step_cost
    root = checker.root
    x, y, t = root.pose
    open_heap: list[tuple[float, float, int, object]] = []
    counter = 0
    h0 = math.hypot(x - gx, y - gy)
    heapq.heappush(open_heap, (h0, h0, counter, root))
    best_g = {_cell(x, y, t, xy_cell, theta_cell, nth): 0.0}
    closed: set[tuple[int, int, int]] = set()
    iterations = 0
    while open_heap and iterations < max_iterations:
        _, _, _, node = heapq.heappop(open_heap)
        x, y, t = node.pose  # type: ignore[attr-defined]
        cell = _cell(x, y, t, xy_cell, theta_cell, nth)
        if cell in closed:
            continue
        closed.add(cell)
        iterations += 1
        if checker.in_goal(node.pose):  # type: ignore[attr-defined]
            return SearchResult(True, node, iterations)  # type: ignore[arg-type]
        g = node.cost + step  # type: ignore[attr-defined]
        ends = checker.successors(node)
        cells = np.floor(ends / cell_size).astype(np.int64)
        cells[:, 2] %= nth
        # the children worth a test: open cell, better g; one per cell per round (a later
        # primitive into the same cell is tested only if the earlier ones were refused)
        waiting = []
        for k, c in enumerate(map(tuple, cells.tolist())):
            if c not in closed and g < best_g.get(c, inf):
                waiting.append((k, c))
        while waiting:
            batch, rest, cells = [], [], set()
            for k, c in waiting:
                (rest if c in cells else batch).append((k, c))
                cells.add(c)
            children = checker.extend_many(node, [k for k, _ in batch])
            won = set()
            for (k, c), child in zip(batch, children, strict=True):
                if child is None:
                    continue
                won.add(c)
                best_g[c] = g
                h = math.hypot(ends[k, 0] - gx, ends[k, 1] - gy)
                counter += 1
                heapq.heappush(open_heap, (g + h, h, counter, child))
            waiting = [(k, c) for k, c in rest if c not in won]
    return SearchResult(False, None, iterations)
