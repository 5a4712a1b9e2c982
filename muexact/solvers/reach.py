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
from typing import Any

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


#: Above this many placements :meth:`CellGraph.shortest_path` and :meth:`CellGraph.goal_dist`
#: run level by level in numpy; below, a plain breadth-first search over Python lists is faster
#: (a reduced formula is a long thin strip: thousands of levels of one or two cells each).
NUMPY_BFS_CELLS = 1 << 18

#: A* expansions before a large grid's shortest path switches to the numpy flood
ASTAR_EXPANSIONS = 400_000

#: placements per chunk when the Python adjacency lists are built (the budget is looked at
#: between chunks)
_CHUNK = 1 << 16


def _never() -> None:
    """A budget check that never stops."""


class CellGraph:
    """One node per legal placement (anchor), with its scenario mask and its 4-neighbours.

    Built with numpy, so that 2^24 cells take about a second: legality is a few array shifts,
    scenario masks are kept only for the placements that touch an obstacle (``masks``: index ->
    mask; every other placement has mask 0), and the padded grid (``free0``, one blocked column
    and a blocked row above and below) serves the numpy flood fills. The per-placement Python
    lists ``mask`` and ``adj`` that the label search and the cost cuts walk are built on first
    use. ``check`` (a budget's :meth:`~muexact.solvers.common.Budget.check`) is called between
    steps, so a time limit or Ctrl-C stops the building too.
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
        self.check()
        if self.large:
            self._build_large()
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

    def _build_large(self) -> None:
        """numpy arrays over the padded grid, whose flat positions are the placement indices.

        The padding (one blocked column on the right, a blocked row above and below) means that
        the 4 neighbours of an inside position ``q`` are ``q +- 1`` and ``q +- (width + 1)``.
        """
        import numpy as np

        problem = self.problem
        w, h = problem.width, problem.height
        pw = w + 1
        self.pwidth = pw
        blocked = np.zeros((h, w), dtype=bool)
        if problem.static:
            st = np.array(sorted(problem.static), dtype=np.int64)
            blocked[st[:, 1], st[:, 0]] = True
        legal = np.zeros((h + 2, pw), dtype=bool)
        inner = legal[1:h + 1, :w]
        inner[...] = True
        for dx, dy in problem.footprint:
            self.check()
            ok = np.zeros((h, w), dtype=bool)  # anchor (x, y): cell (x + dx, y + dy) usable
            x0, x1 = max(0, -dx), min(w, w - dx)
            y0, y1 = max(0, -dy), min(h, h - dy)
            if x0 < x1 and y0 < y1:
                ok[y0:y1, x0:x1] = ~blocked[y0 + dy:y1 + dy, x0 + dx:x1 + dx]
            inner &= ok
        del blocked
        legal = legal.ravel()
        self.legal0 = legal  # every legal placement
        self.n = int(legal.size)
        self.check()
        masks: dict[int, int] = {}
        fp = np.array(problem.footprint, dtype=np.int64)
        for k, (i, j) in enumerate(self.scen.keys):
            cells = [c for o in problem.maps[i].scenarios[j].obstacles for c in o.cells]
            if not cells:
                continue
            self.check()
            c = np.array(cells, dtype=np.int64)
            ax = (c[:, 0][:, None] - fp[:, 0][None, :]).ravel()
            ay = (c[:, 1][:, None] - fp[:, 1][None, :]).ravel()
            inside = (ax >= 0) & (ax < w) & (ay >= 0) & (ay < h)
            q = (ay[inside] + 1) * pw + ax[inside]
            bit = 1 << k
            for v in np.unique(q[legal[q]]).tolist():
                masks[v] = masks.get(v, 0) | bit
        self.masks = masks
        free0 = legal.copy()
        if masks:
            free0[np.fromiter(masks, dtype=np.int64, count=len(masks))] = False
        self.free0 = free0  # legal placements of mask 0
        sx, sy = problem.start
        self.start = (sy + 1) * pw + sx
        self.goals = frozenset((gy + 1) * pw + gx for gx, gy in problem.goal)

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
            import numpy as np

            legal, pw, n = self.legal0, self.pwidth, self.n
            adj: list[list[int]] = [[] for _ in range(pw)]  # the padding row below
            for lo in range(pw, n - pw, _CHUNK):
                self.check()
                q = np.arange(lo, min(lo + _CHUNK, n - pw), dtype=np.int64)
                ok = legal[q]
                cols = [np.where(ok & legal[q + d], q + d, -1).tolist() for d in (1, -1, pw, -pw)]
                adj.extend([j for j in t if j >= 0] for t in zip(*cols, strict=True))
            adj.extend([] for _ in range(pw))  # the padding row above
            self._adj = adj
        return self._adj

    def _free(self, allowed: int) -> Any:
        """The padded grid of placements whose scenarios all lie in ``allowed``."""
        import numpy as np

        free = self.free0.copy()
        ok = [v for v, m in self.masks.items() if not (m & ~allowed)]
        if ok:
            free[np.array(ok, dtype=np.int64)] = True
        return free

    def _bfs(self, free: Any, sources: list[int],
             targets: frozenset[int] | None) -> tuple[Any, Any]:
        """Level-by-level numpy flood over the padded grid ``free`` (consumed) from ``sources``.

        Returns ``(dist, seen)``: ``dist[q]`` is meaningful where ``seen[q]``. Stops after the
        level that reaches one of ``targets``, or floods everything when ``targets`` is None.
        """
        import numpy as np

        pw = self.pwidth
        seen = np.zeros(free.size, dtype=bool)
        dist = np.empty(free.size, dtype=np.int32)  # read only where seen
        front = np.array(sources, dtype=np.int64)
        front = front[free[front]]
        free[front] = False
        seen[front] = True
        dist[front] = 0
        goal = None
        if targets is not None:
            goal = np.zeros(free.size, dtype=bool)
            goal[np.array(sorted(targets), dtype=np.int64)] = True
            if goal[front].any():
                return dist, seen
        stamps = np.arange(1 << 16, dtype=np.int32)
        level = 0
        while front.size:
            self.check()
            level += 1
            nb = np.concatenate((front + 1, front - 1, front + pw, front - pw))
            nb = nb[free[nb]]
            free[nb] = False
            seen[nb] = True
            if nb.size > stamps.size:
                stamps = np.arange(2 * nb.size, dtype=np.int32)
            ar = stamps[:nb.size]
            dist[nb] = ar  # one stamp per cell keeps one copy of each: a cheap dedupe
            nb = nb[dist[nb] == ar]
            dist[nb] = level
            front = nb
            if goal is not None and goal[nb].any():
                break
        return dist, seen

    def goal_dist(self) -> list[int]:
        """Static move distance from every placement to the nearest goal (INF if none)."""
        if self._goal_dist is None:
            if self.large:
                import numpy as np

                dist, seen = self._bfs(self.legal0.copy(), sorted(self.goals), None)
                self.check()
                self._goal_dist = np.where(seen, dist.astype(np.int64), INF).tolist()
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
        if self.large:
            return self._shortest_path_np(allowed)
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

    def _shortest_path_np(self, allowed: int) -> list[int] | None:
        """A* first (Manhattan distance to the nearest goal, deeper first among ties: on an open
        grid it expands little more than the path); a numpy flood when A* expands too much."""
        free = self._free(allowed)
        path = self._astar(free.tobytes())
        if path is not False:
            return path
        dist, seen = self._bfs(free, [self.start], self.goals)
        best = None
        for g in self.goals:
            if seen[g] and (best is None or int(dist[g]) < best[0]):
                best = (int(dist[g]), g)
        if best is None:
            return None
        d, q = best
        pw = self.pwidth
        rev = [q]
        while d > 0:  # walk back through a neighbour one level closer to the start
            d -= 1
            for step in (1, -1, pw, -pw):
                if seen[q + step] and dist[q + step] == d:
                    q += step
                    break
            rev.append(q)
        return rev[::-1]

    def _astar(self, free: bytes) -> list[int] | None | bool:
        """A shortest path by A* over the padded grid, None if there is none, or False when it
        would expand more than :data:`ASTAR_EXPANSIONS` placements (or the goals are many)."""
        pw = self.pwidth
        goals = self.goals
        if len(goals) > 16:
            return False
        gxy = [(g % pw, g // pw) for g in goals]

        def hval(q: int) -> int:
            x, y = q % pw, q // pw
            return min(abs(x - gx) + abs(y - gy) for gx, gy in gxy)

        s = self.start
        gbest = {s: 0}
        parent = {s: -1}
        heap = [(hval(s), 0, s)]
        expanded = 0
        steps = (1, -1, pw, -pw)
        while heap:
            _, ng, v = heapq.heappop(heap)
            g = -ng
            if g != gbest[v]:
                continue
            if v in goals:
                path = []
                while v != -1:
                    path.append(v)
                    v = parent[v]
                return path[::-1]
            expanded += 1
            if expanded > ASTAR_EXPANSIONS:
                return False
            if not expanded & 4095:
                self.check()
            g1 = g + 1
            for d in steps:
                u = v + d
                if free[u] and g1 < gbest.get(u, INF):
                    gbest[u] = g1
                    parent[u] = v
                    heapq.heappush(heap, (g1 + hval(u), -g1, u))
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
        if self.large:
            pw = self.pwidth
            return tuple((q % pw, q // pw - 1) for q in path)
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

    Small grids are merged by a Python flood over the cell lists. On large grids the mask-0
    placements form connected components found by ``scipy.ndimage.label`` (an empty 4096 x 4096
    grid is one node) and only the placements that touch obstacles are merged in Python; nodes
    ``0 .. k-1`` are then the mask-0 components.
    """

    def __init__(self, cells: CellGraph) -> None:
        self.cells = cells
        cells.check()
        if cells.large:
            self._build_large(cells)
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

    def _build_large(self, cells: CellGraph) -> None:
        import numpy as np
        from scipy import ndimage

        h, pw = cells.height, cells.pwidth
        lab, k = ndimage.label(cells.free0.reshape(h + 2, pw))
        lab = lab.ravel()
        cells.check()
        masks: list[int] = [0] * k
        adj_sets: list[set[int]] = [set() for _ in range(k)]
        cm = cells.masks
        nz = sorted(cm)
        comp: dict[int, int] = {}  # obstacle placement -> node
        if nz:
            q = np.array(nz, dtype=np.int64)
            nbq = np.stack([q + 1, q - 1, q + pw, q - pw], axis=1)
            nb_legal = cells.legal0[nbq].tolist()
            nb_lab = lab[nbq].tolist()
            nb_pos = nbq.tolist()
            row = {v: r for r, v in enumerate(nz)}
            for r0, s in enumerate(nz):
                if s in comp:
                    continue
                c = len(masks)
                m = cm[s]
                masks.append(m)
                edges: set[int] = set()
                adj_sets.append(edges)
                comp[s] = c
                stack = [r0]
                while stack:
                    r = stack.pop()
                    for u, ok, zl in zip(nb_pos[r], nb_legal[r], nb_lab[r], strict=True):
                        if not ok:
                            continue
                        if zl > 0:  # a mask-0 placement
                            edges.add(zl - 1)
                            adj_sets[zl - 1].add(c)
                            continue
                        cu = comp.get(u)
                        if cu is None:
                            if cm[u] == m:
                                comp[u] = c
                                stack.append(row[u])
                        elif cu != c:
                            edges.add(cu)
                            adj_sets[cu].add(c)
        cells.check()
        self.mask = masks
        self.adj = [sorted(a) for a in adj_sets]

        def node(v: int) -> int:
            got = comp.get(v)
            return got if got is not None else int(lab[v]) - 1

        self.start = node(cells.start)
        self.goals = frozenset(node(g) for g in cells.goals)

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
