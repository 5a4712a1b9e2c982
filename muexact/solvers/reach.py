"""Integer views of a grid problem for the exact solvers: scenario bitmasks, graphs, flood fills.

Scenario ``k`` (in map order) is bit ``1 << k``; a set of scenarios is a Python int. The
:class:`CellGraph` has one node per legal placement; the :class:`NodeGraph` merges adjacent
placements that hit exactly the same scenarios (one free corridor becomes one node), which is what
the reachability reasoning runs on. :func:`layered_cuts` is the flood fill that turns "the goal is
not reachable with these scenarios hit" into reachability clauses (see ``docs/solvers.md``).
"""

from __future__ import annotations

import heapq
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from fractions import Fraction

from muexact.grid import Cell, GridProblem

INF = 1 << 60


def bits(mask: int) -> Iterator[int]:
    """The indices of the set bits of ``mask``, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


class Scenarios:
    """The scenarios of a problem as indices, with exact, cached ``p_coll`` of hit sets."""

    def __init__(self, problem: GridProblem) -> None:
        keys: list[tuple[int, int]] = []
        probs: list[Fraction] = []
        map_of: list[int] = []
        for i, m in enumerate(problem.maps):
            for j, s in enumerate(m.scenarios):
                keys.append((i, j))
                probs.append(s.p)
                map_of.append(i)
        self.keys = tuple(keys)
        self.probs = tuple(probs)
        self.map_of = tuple(map_of)
        self.n_maps = len(problem.maps)
        self.n = len(keys)
        self.index = {k: n for n, k in enumerate(keys)}
        self._cache: dict[int, Fraction] = {}

    def p_coll(self, mask: int) -> Fraction:
        """Exact Eqs. (1)-(2) for a path hitting exactly the scenarios in ``mask``."""
        got = self._cache.get(mask)
        if got is not None:
            return got
        mass: dict[int, Fraction] = {}
        for k in bits(mask):
            i = self.map_of[k]
            mass[i] = mass.get(i, Fraction(0)) + self.probs[k]
        safe = Fraction(1)
        for v in mass.values():
            safe *= 1 - v
        p = 1 - safe
        if len(self._cache) < 1_000_000:
            self._cache[mask] = p
        return p

    def keys_of(self, mask: int) -> frozenset[tuple[int, int]]:
        """The ``(i, j)`` pairs of a mask."""
        return frozenset(self.keys[k] for k in bits(mask))

    def minimal_subset(self, mask: int, too_risky: Callable[[Fraction], bool]) -> int:
        """A subset of ``mask`` that is still ``too_risky`` and loses that when any bit is dropped.

        Greedy: try to drop the least probable scenarios first, so the clause keeps few, heavy
        scenarios. ``p_coll`` is monotone in the hit set, so one pass gives a minimal subset.
        Each trial updates one map's factor of ``prod (1 - mass_i)`` (exact), not the whole sum.
        """
        acc = RiskSum(self, mask)
        cur = mask
        for k in sorted(bits(mask), key=lambda k: self.probs[k]):
            if too_risky(acc.p_without(k)):
                acc.remove(k)
                cur &= ~(1 << k)
        return cur


class RiskSum:
    """``p_coll`` of a hit set kept as per-map masses, for cheap exact one-scenario changes."""

    def __init__(self, scen: Scenarios, mask: int) -> None:
        self.scen = scen
        self.mass: dict[int, Fraction] = {}
        for k in bits(mask):
            i = scen.map_of[k]
            self.mass[i] = self.mass.get(i, Fraction(0)) + scen.probs[k]
        self.zeros = 0  # maps whose factor 1 - mass is 0
        self.prod = Fraction(1)  # product of the nonzero factors
        for m in self.mass.values():
            if m == 1:
                self.zeros += 1
            else:
                self.prod *= 1 - m

    def p(self) -> Fraction:
        """The current ``p_coll``."""
        return Fraction(1) if self.zeros else 1 - self.prod

    def _with(self, i: int, new_mass: Fraction) -> tuple[int, Fraction]:
        old = self.mass.get(i, Fraction(0))
        zeros, prod = self.zeros, self.prod
        if old == 1:
            zeros -= 1
        else:
            prod = prod / (1 - old)
        if new_mass == 1:
            zeros += 1
        else:
            prod = prod * (1 - new_mass)
        return zeros, prod

    def p_with(self, k: int) -> Fraction:
        """``p_coll`` after adding scenario ``k`` (not in the set)."""
        i = self.scen.map_of[k]
        zeros, prod = self._with(i, self.mass.get(i, Fraction(0)) + self.scen.probs[k])
        return Fraction(1) if zeros else 1 - prod

    def p_without(self, k: int) -> Fraction:
        """``p_coll`` after removing scenario ``k`` (in the set)."""
        i = self.scen.map_of[k]
        zeros, prod = self._with(i, self.mass[i] - self.scen.probs[k])
        return Fraction(1) if zeros else 1 - prod

    def remove(self, k: int) -> None:
        """Remove scenario ``k`` (in the set)."""
        i = self.scen.map_of[k]
        new = self.mass[i] - self.scen.probs[k]
        self.zeros, self.prod = self._with(i, new)
        self.mass[i] = new


class CellGraph:
    """One node per legal placement (anchor), with its scenario mask and its 4-neighbours."""

    def __init__(self, problem: GridProblem, scen: Scenarios | None = None) -> None:
        self.problem = problem
        self.scen = scen if scen is not None else Scenarios(problem)
        w, h = problem.width, problem.height
        self.width, self.height = w, h
        static = problem.static
        fp = problem.footprint
        size = w * h
        if fp == ((0, 0),):
            legal = bytearray(b"\x01") * size
            for x, y in static:
                legal[y * w + x] = 0
        else:
            legal = bytearray(size)
            for y in range(h):
                for x in range(w):
                    if problem.is_legal((x, y)):
                        legal[y * w + x] = 1
        pos = [p for p in range(size) if legal[p]]
        idx = [-1] * size
        for k, p in enumerate(pos):
            idx[p] = k
        anchors: list[Cell] = [(p % w, p // w) for p in pos]
        self.idx = idx
        self.anchors = anchors
        n = len(anchors)
        mask = [0] * n
        for k, (i, j) in enumerate(self.scen.keys):
            bit = 1 << k
            for o in problem.maps[i].scenarios[j].obstacles:
                for cx, cy in o.cells:
                    for dx, dy in fp:
                        ax, ay = cx - dx, cy - dy
                        if 0 <= ax < w and 0 <= ay < h:
                            a = idx[ay * w + ax]
                            if a >= 0:
                                mask[a] |= bit
        self.mask = mask
        # neighbour index lists by direction (-1: none), then merged; comprehensions are fast
        last = w - 1
        east = [idx[p + 1] if p % w != last else -1 for p in pos]
        west = [idx[p - 1] if p % w else -1 for p in pos]
        north = [idx[p + w] if p + w < size else -1 for p in pos]
        south = [idx[p - w] if p >= w else -1 for p in pos]
        adj = [[j for j in t if j >= 0] for t in zip(east, west, north, south, strict=True)]
        self.adj = adj
        sx, sy = problem.start
        self.start = idx[sy * w + sx]
        self.goals = frozenset(idx[gy * w + gx] for gx, gy in problem.goal)
        self._goal_dist: list[int] | None = None

    def goal_dist(self) -> list[int]:
        """Static move distance from every placement to the nearest goal (INF if none)."""
        if self._goal_dist is None:
            dist = [INF] * len(self.anchors)
            q: deque[int] = deque()
            for g in self.goals:
                dist[g] = 0
                q.append(g)
            adj = self.adj
            while q:
                v = q.popleft()
                d = dist[v] + 1
                for u in adj[v]:
                    if dist[u] == INF:
                        dist[u] = d
                        q.append(u)
            self._goal_dist = dist
        return self._goal_dist

    def shortest_path(self, allowed: int) -> list[int] | None:
        """A shortest path (cell indices) through placements whose scenarios lie in ``allowed``."""
        mask, adj = self.mask, self.adj
        s = self.start
        if mask[s] & ~allowed:
            return None
        parent = {s: -1}
        q: deque[int] = deque([s])
        goals = self.goals
        while q:
            v = q.popleft()
            if v in goals:
                path = []
                while v != -1:
                    path.append(v)
                    v = parent[v]
                return path[::-1]
            for u in adj[v]:
                if u not in parent and not (mask[u] & ~allowed):
                    parent[u] = v
                    q.append(u)
        return None

    def distances(self, allowed: int) -> list[int]:
        """Move distance from the start through placements within ``allowed`` (INF if cut off)."""
        mask, adj = self.mask, self.adj
        dist = [INF] * len(self.anchors)
        s = self.start
        if mask[s] & ~allowed:
            return dist
        dist[s] = 0
        q: deque[int] = deque([s])
        while q:
            v = q.popleft()
            d = dist[v] + 1
            for u in adj[v]:
                if dist[u] == INF and not (mask[u] & ~allowed):
                    dist[u] = d
                    q.append(u)
        return dist

    def path_cells(self, path: list[int]) -> tuple[Cell, ...]:
        """Anchors of a path of cell indices."""
        return tuple(self.anchors[v] for v in path)

    def path_mask(self, path: list[int]) -> int:
        """Scenarios hit along a path of cell indices."""
        m = 0
        for v in path:
            m |= self.mask[v]
        return m


class NodeGraph:
    """The placement graph with adjacent placements of equal scenario mask merged into one node."""

    def __init__(self, cells: CellGraph) -> None:
        self.cells = cells
        cm, cadj = cells.mask, cells.adj
        n = len(cm)
        comp = [-1] * n
        masks: list[int] = []
        adj_sets: list[set[int]] = []
        for s in range(n):
            if comp[s] >= 0:
                continue
            c = len(masks)
            m = cm[s]
            masks.append(m)
            edges: set[int] = set()
            adj_sets.append(edges)
            comp[s] = c
            stack = [s]
            while stack:
                v = stack.pop()
                for u in cadj[v]:
                    cu = comp[u]
                    if cu < 0:
                        if cm[u] == m:
                            comp[u] = c
                            stack.append(u)
                    elif cu != c:
                        # u's component was built before: record the edge both ways now
                        edges.add(cu)
                        adj_sets[cu].add(c)
        self.comp = comp
        self.mask = masks
        self.adj = [sorted(a) for a in adj_sets]
        self.start = comp[cells.start]
        self.goals = frozenset(comp[g] for g in cells.goals)

    def __len__(self) -> int:
        return len(self.mask)

    def path_mask(self, allowed: int) -> int | None:
        """Scenarios hit by some node path start -> goal within ``allowed`` (None if there is none).

        A breadth-first path; its hit set is a subset of ``allowed``.
        """
        mask, adj = self.mask, self.adj
        s = self.start
        if mask[s] & ~allowed:
            return None
        parent = {s: -1}
        q: deque[int] = deque([s])
        goals = self.goals
        while q:
            v = q.popleft()
            if v in goals:
                hit = 0
                while v != -1:
                    hit |= mask[v]
                    v = parent[v]
                return hit
            for u in adj[v]:
                if u not in parent and not (mask[u] & ~allowed):
                    parent[u] = v
                    q.append(u)
        return None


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
    >>> from muexact.grid import GridObstacle, GridProblem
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
