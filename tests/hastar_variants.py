"""A Hybrid A* written against the planner contract only, every rule that differs between
muexact's built-in search and the published code a switch (benchmarks/bench_hastar_variants.py
describes the switches and runs the variants).

The tests' independent reference for both rule sets (tests/test_hybrid_astar_rules.py): its
``ours`` switches make the built-in default search, its ``published`` ones the built-in
``rules="published"`` search, with the same answers from the checker in the same order.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

from muexact.planning.contract import Node, PlannerChecker, SearchResult

XY, TH = 0.25, math.pi / 2


@dataclass(frozen=True)
class Rules:
    """One combination of the four switches (see the module docstring)."""

    cells: str = "floor"
    replace: str = "g"
    ties: str = "h"
    tests: str = "lean"


VARIANTS = {
    "ours": Rules(),
    "ours+ceil": Rules(cells="ceil"),
    "ours+replace-f": Rules(replace="f"),
    "ours+ties-cells": Rules(ties="cells"),
    "ours+test-all": Rules(tests="all"),
    "published": Rules("ceil", "f", "cells", "all"),
    "published-floor": Rules("floor", "f", "cells", "all"),
    "published-replace-g": Rules("ceil", "g", "cells", "all"),
    "published-ties-h": Rules("ceil", "f", "h", "all"),
}


def _euclid(dx: float, dy: float) -> float:
    """The heuristic's distance as both searches compute it, ``sqrt(dx * dx + dy * dy)``
    (``math.hypot`` rounds differently in the last bit)."""
    return math.sqrt(dx * dx + dy * dy)


def _cell(pose: tuple[float, float, float], rounding: str) -> tuple[int, int, int]:
    x, y, t = pose
    r = math.ceil if rounding == "ceil" else math.floor
    return (r(x / XY), r(y / XY), math.floor((t % (2 * math.pi)) / TH))


def variant_hastar(checker: PlannerChecker, max_iterations: int, rules: Rules) -> SearchResult:
    """Hybrid A* under ``rules``: best first on ``g + h``, one node per cell, goal test on pop."""
    gx, gy, _ = checker.goal_centre
    step = checker.step_cost
    root = checker.root
    heap: list[tuple] = []
    counter = 0
    queued: dict[tuple[int, int, int], tuple[float, float, int]] = {}  # cell -> (f, g, id)
    closed: set[tuple[int, int, int]] = set()

    def push(node: Node, cell: tuple[int, int, int], g: float, h: float) -> None:
        nonlocal counter
        counter += 1
        f = g + h
        key = (f, *cell) if rules.ties == "cells" else (f, h, counter)
        queued[cell] = (f, g, counter)
        heapq.heappush(heap, (*key, counter, node, cell))

    x, y, _ = root.pose
    push(root, _cell(root.pose, rules.cells), 0.0, _euclid(x - gx, y - gy))
    iterations = 0
    while heap and iterations < max_iterations:
        *_, cid, node, cell = heapq.heappop(heap)
        if cell in closed or queued.get(cell, (0, 0, -1))[2] != cid:
            continue  # a replaced entry
        del queued[cell]
        closed.add(cell)
        iterations += 1  # the goal test's pop counts, as in the built-in search
        if checker.goal_reached(node):
            return SearchResult(True, node, iterations)
        if checker.in_goal(node.pose):  # a refused goal candidate (certified mode): reopen
            closed.discard(cell)
            continue
        g = node.cost + step
        ends = checker.successors(node)
        kids = []
        for k in range(len(ends)):
            e = (float(ends[k, 0]), float(ends[k, 1]), float(ends[k, 2]))
            h = _euclid(e[0] - gx, e[1] - gy)
            kids.append((k, _cell(e, rules.cells), h))

        def keeps(c: tuple[int, int, int], h: float, g: float = g) -> bool:
            """Whether the search would keep a passing child into ``c``."""
            if c in closed:
                return False
            q = queued.get(c)
            if q is None:
                return True
            return g + h < q[0] if rules.replace == "f" else g < q[1]

        if rules.tests == "lean":
            kids = [kc for kc in kids if keeps(kc[1], kc[2])]
        taken: set[tuple[int, int, int]] = set()  # cells a passing sibling took
        while kids:
            batch, rest, seen = [], [], set()
            for kc in kids:  # the first untested child of each cell, in primitive order
                (rest if kc[1] in seen else batch).append(kc)
                seen.add(kc[1])
            children = checker.extend_many(node, [k for k, _, _ in batch])
            for (_, c, h), child in zip(batch, children, strict=True):
                if child is None:
                    continue
                taken.add(c)
                if keeps(c, h):
                    push(child, c, g, h)
            kids = [kc for kc in rest if kc[1] not in taken]
            if rules.tests == "lean":
                kids = [kc for kc in kids if keeps(kc[1], kc[2])]
    return SearchResult(False, None, iterations)
