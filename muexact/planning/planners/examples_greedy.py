"""A new planner written against the checker: greedy best-first search (the docs' example).

The planner never sees a probability: it asks ``checker.extend(node, k)`` and gets a child or
``None``. Everything about worlds, tests and memo stays inside the checker.

Example::

    from muexact.planning import plan  # for the set-up; or build a checker yourself
    result = greedy_best_first(checker, max_iterations=2000)
"""

from __future__ import annotations

import heapq
import math
from typing import Any

from muexact.planning.contract import PlannerChecker, SearchResult


def greedy_best_first(checker: PlannerChecker, max_iterations: int = 5000,
                      cell: float = 0.25) -> SearchResult:
    """Always expand the open node nearest to the goal centre; one visit per (x, y) cell.

    >>> import numpy as np
    >>> from muexact.planning.check.checker import ChanceConstraintChecker
    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> from muexact.planning.check.worlds import WorldPool
    >>> from muexact.sequential import decision_table
    >>> s = builtin_scene("MG-SU"); rng = np.random.default_rng(0)
    >>> c = ChanceConstraintChecker(s, WorldPool(s, 1000, rng), decision_table("sprt", 0.1),
    ...                             rng=rng, mode="endpoints")
    >>> greedy_best_first(c).solved
    True
    """
    gx, gy, _ = checker.goal_centre
    heap = [(0.0, 0, checker.root)]
    seen = set()
    count = 0
    for it in range(1, max_iterations + 1):
        if not heap:
            return SearchResult(False, None, it - 1, stop_reason="exhausted")
        _, _, node = heapq.heappop(heap)
        if checker.in_goal(node.pose):
            return SearchResult(True, node, it, stop_reason="goal")
        for k, (x, y, _t) in enumerate(checker.successors(node).tolist()):
            key = (math.floor(x / cell), math.floor(y / cell))
            if key in seen:
                continue
            child = checker.extend(node, k)  # the chance constraint is the checker's business
            if child is not None:
                seen.add(key)
                count += 1
                heapq.heappush(heap, (math.hypot(x - gx, y - gy), count, child))
    return SearchResult(False, None, max_iterations, stop_reason="iteration-limit")


def search(checker: PlannerChecker, rng: Any, max_iterations: int) -> SearchResult:
    """:func:`greedy_best_first` in the registry's shape (``plan(..., planner="greedy")``).

    The one line that made it a planner of ``plan()``; a user's own planner joins the same way::

        register_planner("greedy", lambda checker, rng, n: greedy_best_first(checker, n))
    """
    return greedy_best_first(checker, max_iterations)
