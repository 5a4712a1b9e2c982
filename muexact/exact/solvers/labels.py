"""The label-setting shape of ``bnb``: labels (placement, hit set) with subset dominance.

A label is a partial path's end placement and the scenarios it hit. A label is dropped when an
earlier one at the same placement hit a subset of its scenarios at no higher cost (and, for
``min-risk``, no higher risk). ``min-cost`` and ``feasible`` run A* in cost order with the static
distance to the goal as heuristic; ``min-risk`` runs in order of exact ``p_coll``. Labels over the
risk budget are pruned. Exact, not certified: on a reduced instance it keeps about ``2^|U|``
incomparable labels, so ``auto`` gives labels up (:class:`TooManyLabels`) once one placement
holds more than ``max_settled`` of them and lets ``sat`` answer alone.
"""

from __future__ import annotations

import heapq
from fractions import Fraction
from typing import Any

from muexact.exact.grid import GridProblem
from muexact.exact.solvers.common import INF, Budget, Incumbent
from muexact.exact.solvers.graph import CellGraph
from muexact.exact.solvers.result import Answer

#: incomparable settled labels at one placement beyond which ``auto`` gives labels up: the
#: 40 generated suite instances needed at most 32, the random 64 x 64 grids 13; a reduced
#: formula's labels double at each variable (the dominance scan is quadratic in them)
MAX_SETTLED = 64


class TooManyLabels(Exception):
    """Raised by :func:`solve_labels` when one placement holds more than ``max_settled``
    incomparable labels (the search would keep about ``2^|U|`` of them)."""

    def __init__(self, labels: int, settled: int) -> None:
        self.labels = labels
        self.settled = settled
        super().__init__(f"{settled} incomparable labels at one placement ({labels} in all)")


def solve_labels(problem: GridProblem, objective: str, budget: Budget, inc: Incumbent,
                 cells: CellGraph | None = None, max_settled: int | None = None) -> Answer:
    """Label-setting search; ``optimal`` is a claim (``muexact check`` notes it as uncertified).

    ``max_settled``: raise :class:`TooManyLabels` when one placement holds more settled labels
    (None: no limit).

    >>> from muexact.exact.examples import demo_grid
    >>> a = solve_labels(demo_grid(), "min-cost", Budget(), Incumbent())
    >>> a.status, a.cost, a.p_coll
    ('feasible', 10, Fraction(1, 10))
    """
    cg = cells if cells is not None else CellGraph(problem, check=budget.check)
    scen = cg.scen
    p_max = problem.p_max
    risk_order = objective == "min-risk"
    hg = cg.goal_dist()
    mask, adj, goals = cg.mask, cg.adj, cg.goals
    pc = scen.p_coll
    s = cg.start
    stats: dict[str, object] = {"labels": 0, "certified": False}
    if hg[s] == INF or (not risk_order and pc(mask[s]) > p_max):
        stats["labels"] = 0
        return Answer("infeasible", None, None, None, False, None, stats)
    # label id -> (placement, parent label id)
    lab_node: list[int] = [s]
    lab_parent: list[int] = [-1]
    closed: dict[int, list[int]] = {}  # placement -> hit masks of settled labels
    heap: list[tuple[Any, ...]] = []
    counter = 0

    def key(g: int, v: int, m: int) -> tuple[Any, ...]:
        if risk_order:
            return (pc(m), g + hg[v])
        return (g + hg[v], pc(m))

    heapq.heappush(heap, (*key(0, s, mask[s]), 0, counter, mask[s], 0))
    found = -1
    found_g = 0
    while heap:
        budget.tick()
        _k1, _k2, g, _c, m, lab = heapq.heappop(heap)
        v = lab_node[lab]
        settled = closed.setdefault(v, [])
        if any(not (o & ~m) for o in settled):
            continue  # dominated: an earlier label here hit a subset at no higher cost/risk
        settled.append(m)
        if max_settled is not None and len(settled) > max_settled:
            raise TooManyLabels(len(lab_node), len(settled))
        if v in goals:
            found, found_g = lab, g
            break
        g1 = g + 1
        for u in adj[v]:
            if hg[u] == INF:
                continue
            m1 = m | mask[u]
            if not risk_order and m1 != m and pc(m1) > p_max:
                continue
            cu = closed.get(u)
            if cu and any(not (o & ~m1) for o in cu):
                continue
            lab_node.append(u)
            lab_parent.append(lab)
            counter += 1
            heapq.heappush(heap, (*key(g1, u, m1), g1, counter, m1, len(lab_node) - 1))
    stats["labels"] = len(lab_node)
    if found < 0:
        return Answer("infeasible", None, None, None, False, None, stats)
    path = []
    lab = found
    while lab >= 0:
        path.append(lab_node[lab])
        lab = lab_parent[lab]
    path.reverse()
    cells_path = cg.path_cells(path)
    p: Fraction = pc(cg.path_mask(path))
    assert len(cells_path) - 1 == found_g
    inc.offer(cells_path, p, objective)
    return Answer("feasible", cells_path, p, found_g, objective != "feasible", None, stats)
