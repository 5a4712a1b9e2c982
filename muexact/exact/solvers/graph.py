"""Placement graphs of a grid problem for the exact solvers: one node per legal placement, or one
per run of adjacent placements with the same scenarios.

The :class:`CellGraph` has one node per legal placement (anchor), with its scenario mask (see
:mod:`muexact.exact.solvers.risk`) and its 4-neighbours; the :class:`NodeGraph` merges adjacent
placements that hit exactly the same scenarios (one free corridor becomes one node), which is what
the reachability reasoning of :mod:`muexact.exact.solvers.reach` runs on. Small grids are plain
Python lists; grids above :data:`NUMPY_BFS_CELLS` cells use the numpy path of
:mod:`muexact.exact.solvers.large`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

from muexact.exact.grid import Cell, GridProblem
from muexact.exact.solvers.common import INF
from muexact.exact.solvers.large import LargeCells, merge_nodes
from muexact.exact.solvers.risk import Scenarios

#: Above this many placements the graphs are built and searched with numpy (module
#: :mod:`muexact.exact.solvers.large`); below, plain Python lists are faster (a reduced formula is a
#: long thin strip: thousands of levels of one or two cells each).
NUMPY_BFS_CELLS = 1 << 18


def _never() -> None:
    """A budget check that never stops."""


class CellGraph:
    """One node per legal placement (anchor), with its scenario mask and its 4-neighbours.

    ``masks`` (index -> mask) holds only the placements that touch an obstacle (every other
    placement has mask 0). The per-placement Python lists ``mask`` and ``adj`` that the label
    search and the cost cuts walk are built on first use on a large grid. ``check`` (a budget's
    :meth:`~muexact.exact.solvers.common.Budget.check`) is called between steps, so a time limit or
    Ctrl-C stops the building too.
    """

    def __init__(self, problem: GridProblem, scen: Scenarios | None = None,
                 check: Callable[[], None] | None = None) -> None:
        self.problem = problem
        self.check = check if check is not None else _never
        self.scen = scen if scen is not None else Scenarios(problem)
        self.width, self.height = problem.width, problem.height
        self.large = problem.width * problem.height > NUMPY_BFS_CELLS
        self._goal_dist: list[int] | None = None
        self._mask: list[int] | None = None
        self._adj: list[list[int]] | None = None
        self.np: LargeCells | None = None
        self.check()
        if self.large:
            self.np = lc = LargeCells(problem, self.scen, self.check)
            self.n, self.masks, self.start, self.goals = lc.n, lc.masks, lc.start, lc.goals
        else:
            self._build_small()

    def _build_small(self) -> None:
        """Plain Python lists: for small grids faster than importing numpy."""
        problem = self.problem
        w, h = problem.width, problem.height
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
        self.pos = pos
        self.n = n = len(pos)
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
        self._mask = mask
        self.masks = {v: m for v, m in enumerate(mask) if m}
        last = w - 1
        east = [idx[p + 1] if p % w != last else -1 for p in pos]
        west = [idx[p - 1] if p % w else -1 for p in pos]
        north = [idx[p + w] if p + w < size else -1 for p in pos]
        south = [idx[p - w] if p >= w else -1 for p in pos]
        self._adj = [[j for j in t if j >= 0] for t in zip(east, west, north, south, strict=True)]
        sx, sy = problem.start
        self.start = idx[sy * w + sx]
        self.goals = frozenset(idx[gy * w + gx] for gx, gy in problem.goal)

    @property
    def mask(self) -> list[int]:
        """``mask[v]``: the scenarios placement ``v`` hits (a Python list, built on first use)."""
        if self._mask is None:
            self.check()
            m = [0] * self.n
            for v, b in self.masks.items():
                m[v] = b
            self._mask = m
        return self._mask

    @property
    def adj(self) -> list[list[int]]:
        """``adj[v]``: the placements one move from ``v`` (Python lists, built on first use)."""
        if self._adj is None:
            assert self.np is not None
            self._adj = self.np.adjacency()
        return self._adj

    def goal_dist(self) -> list[int]:
        """Static move distance from every placement to the nearest goal (INF if none)."""
        if self._goal_dist is None:
            if self.np is not None:
                self._goal_dist = self.np.goal_dist()
                return self._goal_dist
            dist_l = [INF] * self.n
            q: deque[int] = deque()
            for g in self.goals:
                dist_l[g] = 0
                q.append(g)
            adj = self.adj
            while q:
                v = q.popleft()
                d1 = dist_l[v] + 1
                for u in adj[v]:
                    if dist_l[u] == INF:
                        dist_l[u] = d1
                        q.append(u)
            self._goal_dist = dist_l
        return self._goal_dist

    def shortest_path(self, allowed: int) -> list[int] | None:
        """A shortest path (cell indices) through placements whose scenarios lie in ``allowed``."""
        s = self.start
        if self.masks.get(s, 0) & ~allowed:
            return None
        if self.np is not None:
            return self.np.shortest_path(allowed)
        mask, adj = self.mask, self.adj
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
        dist = [INF] * self.n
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
        if self.np is not None:
            return self.np.path_cells(path)
        w, pos = self.width, self.pos
        return tuple((pos[v] % w, pos[v] // w) for v in path)

    def path_mask(self, path: list[int]) -> int:
        """Scenarios hit along a path of cell indices."""
        m = 0
        masks = self.masks
        for v in path:
            b = masks.get(v)
            if b:
                m |= b
        return m


class NodeGraph:
    """The placement graph with adjacent placements of equal scenario mask merged into one node.

    Small grids are merged by a Python flood over the cell lists, large ones by
    :func:`muexact.exact.solvers.large.merge_nodes` (nodes ``0 .. k-1`` are then the mask-0
    components).
    """

    def __init__(self, cells: CellGraph) -> None:
        self.cells = cells
        cells.check()
        if cells.np is not None:
            self.mask, self.adj, node_of = merge_nodes(cells.np)
            self.start = node_of(cells.start)
            self.goals = frozenset(node_of(g) for g in cells.goals)
        else:
            self._build_small(cells)

    def _build_small(self, cells: CellGraph) -> None:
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
