"""Reachability and cost cuts: flood fills that turn "no path within these scenarios" into clauses.

:func:`layered_cuts` floods the :class:`~muexact.exact.solvers.graph.NodeGraph` from the start
through the placements a hit set allows and returns, layer by layer, scenario sets one of which
every start-goal path must hit (see ``docs/solvers.md``); :func:`cost_cuts` does the same for paths
shorter than a bound on the :class:`~muexact.exact.solvers.graph.CellGraph`.
"""

from __future__ import annotations

import heapq
from collections import deque
from dataclasses import dataclass

from muexact.exact.solvers.common import INF
from muexact.exact.solvers.graph import CellGraph, NodeGraph


@dataclass(frozen=True)
class Flood:
    """What :func:`layered_cuts` found.

    ``reached``: the goal was reached after opening ``opened`` (a superset of the given hit set);
    ``cuts``: scenario masks, each a valid reachability clause "every path hits one of these";
    ``conflict``: when not reached, a cut lying inside ``excluded`` (all its literals are false).
    """

    reached: bool
    opened: int
    cuts: tuple[int, ...]
    conflict: int | None


def layered_cuts(g: NodeGraph, hit: int, excluded: int = 0) -> Flood:
    """Flood from the start through nodes whose scenarios are in ``hit``, cutting layer by layer.

    Each time the region stops growing, its exits give one cut: the scenarios outside ``hit`` of
    every exit from which the goal can still be reached without re-entering the region (exits
    that lead nowhere are left out). Any region around the start gives a valid cut this way, so
    the region then grows through those exit placements only (their scenarios stay closed
    elsewhere) and the flood goes on: one call yields the whole sequence of cuts between start
    and goal. An exit with an ``excluded`` scenario is never passed; it adds only its excluded
    scenarios to later cuts, and when nothing else is left the last cut is a conflict.

    >>> from fractions import Fraction as F
    >>> from muexact.exact.grid import GridObstacle, GridProblem
    >>> from muexact.model import Map, Scenario
    >>> m = Map((Scenario(F(1, 2), (GridObstacle({(1, 0)}),)), Scenario(F(1, 2))))
    >>> prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(m,))
    >>> layered_cuts(NodeGraph(CellGraph(prob)), 0).cuts
    (1,)
    """
    mask, adj = g.mask, g.adj
    n = len(mask)
    t = [INF] * n
    layer = 0
    goals = g.goals
    reached = False
    opened = hit
    layer_exits: list[list[int]] = []
    stack: list[int] = []
    exits: set[int] = set()
    s = g.start
    if mask[s] & ~hit:
        exits.add(s)
    else:
        t[s] = 0
        stack.append(s)
    while True:
        while stack:
            v = stack.pop()
            if v in goals:
                reached = True
            for u in adj[v]:
                if t[u] == INF:
                    if mask[u] & ~hit:
                        exits.add(u)
                    else:
                        t[u] = layer
                        stack.append(u)
        if reached:
            break
        layer_exits.append(list(exits))
        layer += 1
        still: set[int] = set()
        for u in exits:
            if mask[u] & excluded:
                still.add(u)
            else:
                t[u] = layer
                opened |= mask[u]
                stack.append(u)
        if not stack:
            break
        exits = still
    # b[v]: the best, over paths v -> goal, of the smallest layer index on the path.
    b = [-1] * n
    heap: list[tuple[int, int]] = []
    for q in goals:
        b[q] = t[q]
        heap.append((-t[q], q))
    heapq.heapify(heap)
    while heap:
        nb, v = heapq.heappop(heap)
        bv = -nb
        if bv != b[v]:
            continue
        for u in adj[v]:
            c = t[u] if t[u] < bv else bv
            if c > b[u]:
                b[u] = c
                heapq.heappush(heap, (-c, u))
    cuts: list[int] = []
    for j, ex in enumerate(layer_exits):
        cut = 0
        for u in ex:
            if b[u] > j:
                miss = mask[u] & ~hit
                cut |= (miss & excluded) or miss
        cuts.append(cut)
    # Not reached: the last region's exits are all shut by excluded scenarios, so its cut lies
    # inside ``excluded`` (it is empty when no exit leads on to the goal at all).
    conflict = None if reached else cuts[-1]
    return Flood(reached, opened, tuple(cuts), conflict)


def cost_cuts(cg: CellGraph, h: int, bound: int, layers: int = 1) -> list[int]:
    """Cost cuts: scenario sets one of which every path of fewer than ``bound`` moves must hit,
    given that no such path exists within ``h``.

    For a region ``R`` around the start with no path to the goal shorter than ``bound`` inside it,
    a short path leaves ``R`` at some blocked placement ``u`` after a neighbour ``v`` with
    ``dist_R(v) + 1 + dist_to_goal(u) < bound``; the scenarios outside ``h`` of all such ``u`` form
    one cut. As with reachability cuts, the region then grows through those placements and the
    next cut follows, up to ``layers`` cuts (or until a short path appears). One layer is the
    default: on the 64 x 64 benchmark grids more layers gave weaker cuts and more rounds (seed 1:
    476 rounds with 1 layer, 434 with 2 but slower, 1034 with 8).
    """
    hg = cg.goal_dist()
    mask, adj = cg.mask, cg.adj
    n = len(mask)
    s = cg.start
    passed: set[int] = set()
    cuts: list[int] = []
    goals = cg.goals
    for _ in range(layers):
        if mask[s] & ~h and s not in passed:
            cuts.append(mask[s] & ~h)  # every path occupies the start
            passed.add(s)
            continue
        dist = [INF] * n
        dist[s] = 0
        q = deque([s])
        while q:
            v = q.popleft()
            d = dist[v] + 1
            for u in adj[v]:
                if dist[u] == INF and (not (mask[u] & ~h) or u in passed):
                    dist[u] = d
                    q.append(u)
        if any(dist[g] < bound for g in goals):
            break  # a short path through the placements passed so far: no further valid cut
        cut = 0
        new: set[int] = set()
        for v, dv in enumerate(dist):
            if dv == INF or dv + 2 > bound:
                continue
            for u in adj[v]:
                if dist[u] == INF and dv + 1 + hg[u] < bound:
                    cut |= mask[u] & ~h
                    new.add(u)
        cuts.append(cut)
        if not new:
            break  # the empty cut: no path shorter than bound exists at all
        passed |= new
    return cuts
