"""Hybrid A* over motion primitives, written against the chance-constraint checker only.

Configurations are binned into cells of ``xy_cell`` metres and ``theta_cell`` radians (0.25 m and
pi/2 in the protocol); each cell is expanded at most once. The priority is ``g + h`` with ``g`` the
travelled length (``checker.step_cost`` per primitive) and ``h`` the Euclidean distance from (x, y)
to the goal box centre. A child is sent to the checker only if its cell is still open and its ``g``
beats the best known for that cell, so no test is spent on a child the search would throw away;
of several children of one node in the same cell, the next is tested only if the earlier ones
were refused (the children of one expansion go to the checker in one batch per round). An
iteration is one expansion; the search stops when an expanded node ends it
(``checker.goal_reached``: in the goal box and, in the certified mode, admitted by the gate; a
refused goal candidate is not expanded and its cell reopens), when the queue is empty, after
``max_iterations`` expansions, or on a Ctrl-C inside :func:`muexact.interrupt.deferred` (marked
``interrupted``). Ties break on ``h``, then on
insertion order, so a run is a deterministic function of the checker's answers.

Example::

    result = hybrid_astar(checker, max_iterations=5000)
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.planning.compiled import njit
from muexact.planning.contract import PlannerChecker, SearchResult

XY_CELL = 0.25
THETA_CELL = math.pi / 2


def _cell(x: float, y: float, t: float, xy: float, th: float, nth: int) -> tuple[int, int, int]:
    """The cell of a configuration (heading bins taken modulo a full turn)."""
    return (math.floor(x / xy), math.floor(y / xy), math.floor(t / th) % nth)


@njit(cache=True)
def _cells(ends, xy, th, nth):  # noqa: ANN001, ANN202
    """Cells of end poses (k, 3) as an int array (k, 3), and their (x, y) (k, 2)."""
    k = ends.shape[0]
    out = np.empty((k, 3), dtype=np.int64)
    pts = np.empty((k, 2))
    for i in range(k):
        out[i, 0] = np.floor(ends[i, 0] / xy)
        out[i, 1] = np.floor(ends[i, 1] / xy)
        out[i, 2] = np.floor(ends[i, 2] / th) % nth
        pts[i, 0] = ends[i, 0]
        pts[i, 1] = ends[i, 1]
    return out, pts


def warm_up() -> None:
    """Load (or compile) the compiled helper, so a timed search does not pay for it."""
    _cells(np.zeros((1, 3)), XY_CELL, THETA_CELL, 4)


def hybrid_astar(checker: PlannerChecker, max_iterations: int = 5000,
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
    inf = math.inf
    gx, gy, _ = checker.goal_centre
    step = checker.step_cost
    root = checker.root
    x, y, t = root.pose
    open_heap: list[tuple[float, float, int, object, tuple[int, int, int]]] = []
    counter = 0
    h0 = math.hypot(x - gx, y - gy)
    c0 = _cell(x, y, t, xy_cell, theta_cell, nth)
    heapq.heappush(open_heap, (h0, h0, counter, root, c0))
    best_g = {c0: 0.0}
    closed: set[tuple[int, int, int]] = set()
    iterations = 0
    pop, push, hypot = heapq.heappop, heapq.heappush, math.hypot
    successors, extend_many = checker.successors, checker.extend_many
    goal_reached, in_goal = checker.goal_reached, checker.in_goal
    requested = interrupt.requested
    while open_heap and iterations < max_iterations:
        if requested():  # Ctrl-C inside a deferred region: stop between kernel calls
            return SearchResult(False, None, iterations, interrupted=True)
        _, _, _, node, cell = pop(open_heap)
        if cell in closed:
            continue
        closed.add(cell)
        iterations += 1
        if goal_reached(node):
            return SearchResult(True, node, iterations)  # type: ignore[arg-type]
        if in_goal(node.pose):  # a goal candidate the checker refused: a dead end; another
            closed.discard(cell)  # path into its cell may still be admitted
            best_g.pop(cell, None)
            continue
        g = node.cost + step  # type: ignore[attr-defined]
        ends = successors(node)
        cells, xy = _cells(ends, xy_cell, theta_cell, nth)
        # the children worth a test: open cell, better g; one per cell per round (a later
        # primitive into the same cell is tested only if the earlier ones were refused)
        waiting = []
        for k, c in enumerate(map(tuple, cells.tolist())):
            if c not in closed and g < best_g.get(c, inf):
                waiting.append((k, c))
        if not waiting:
            continue
        xy = xy.tolist()
        while waiting:
            batch, rest, taken = [], [], set()
            for kc in waiting:
                (rest if kc[1] in taken else batch).append(kc)
                taken.add(kc[1])
            children = extend_many(node, [k for k, _ in batch])
            won = set()
            for (k, c), child in zip(batch, children, strict=True):
                if child is None:
                    continue
                won.add(c)
                best_g[c] = g
                h = hypot(xy[k][0] - gx, xy[k][1] - gy)
                counter += 1
                push(open_heap, (g + h, h, counter, child, c))
            waiting = [kc for kc in rest if kc[1] not in won] if rest else rest
    return SearchResult(False, None, iterations)


def search(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int) -> SearchResult:
    """:func:`hybrid_astar` in the registry's shape (deterministic: ``rng`` is not used)."""
    return hybrid_astar(checker, max_iterations)
