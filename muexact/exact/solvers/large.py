"""The numpy path of the placement graph, for grids above ``graph.NUMPY_BFS_CELLS`` cells.

A placement index is a position in a padded grid (one blocked column on the right, a blocked row
above and below), so the 4 neighbours of an inside position ``q`` are ``q +- 1`` and
``q +- (width + 1)``. Legality is one array shift per footprint cell, scenario masks are kept only
for the placements that touch an obstacle, floods run level by level in numpy, and the mask-0
placements are merged into nodes by ``scipy.ndimage.label``. numpy and scipy are imported here
only, and only when a large grid is built (small grids would pay more for the import than for
the whole solve).
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from typing import Any

from muexact.exact.grid import Cell, GridProblem
from muexact.exact.solvers.common import INF
from muexact.exact.solvers.risk import Scenarios

#: A* expansions before a large grid's shortest path switches to the numpy flood
ASTAR_EXPANSIONS = 400_000

#: placements per chunk when the Python adjacency lists are built (the budget is looked at
#: between chunks)
_CHUNK = 1 << 16


class LargeCells:
    """The legal placements of a large grid as numpy arrays over the padded grid.

    ``legal0``: every legal placement; ``free0``: the legal placements of mask 0; ``masks``:
    position -> scenario mask, for the placements that touch an obstacle only. ``check`` (a
    budget's check) is called between steps, so a time limit or Ctrl-C stops the work too.
    """

    def __init__(self, problem: GridProblem, scen: Scenarios, check: Callable[[], None]) -> None:
        import numpy as np

        self.check = check
        w, h = problem.width, problem.height
        self.height = h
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
            check()
            ok = np.zeros((h, w), dtype=bool)  # anchor (x, y): cell (x + dx, y + dy) usable
            x0, x1 = max(0, -dx), min(w, w - dx)
            y0, y1 = max(0, -dy), min(h, h - dy)
            if x0 < x1 and y0 < y1:
                ok[y0:y1, x0:x1] = ~blocked[y0 + dy:y1 + dy, x0 + dx:x1 + dx]
            inner &= ok
        del blocked
        flat = legal.ravel()
        self.legal0 = flat
        self.n = int(flat.size)
        check()
        masks: dict[int, int] = {}
        fp = np.array(problem.footprint, dtype=np.int64)
        for k, (i, j) in enumerate(scen.keys):
            cells = [c for o in problem.maps[i].scenarios[j].obstacles for c in o.cells]
            if not cells:
                continue
            check()
            c = np.array(cells, dtype=np.int64)
            ax = (c[:, 0][:, None] - fp[:, 0][None, :]).ravel()
            ay = (c[:, 1][:, None] - fp[:, 1][None, :]).ravel()
            inside = (ax >= 0) & (ax < w) & (ay >= 0) & (ay < h)
            q = (ay[inside] + 1) * pw + ax[inside]
            bit = 1 << k
            for v in np.unique(q[flat[q]]).tolist():
                masks[v] = masks.get(v, 0) | bit
        self.masks = masks
        free0 = flat.copy()
        if masks:
            free0[np.fromiter(masks, dtype=np.int64, count=len(masks))] = False
        self.free0 = free0
        sx, sy = problem.start
        self.start = (sy + 1) * pw + sx
        self.goals = frozenset((gy + 1) * pw + gx for gx, gy in problem.goal)

    def adjacency(self) -> list[list[int]]:
        """``adj[q]``: the legal placements one move from ``q``, as Python lists (in chunks)."""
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
        return adj

    def free(self, allowed: int) -> Any:
        """The padded grid of placements whose scenarios all lie in ``allowed``."""
        import numpy as np

        free = self.free0.copy()
        ok = [v for v, m in self.masks.items() if not (m & ~allowed)]
        if ok:
            free[np.array(ok, dtype=np.int64)] = True
        return free

    def bfs(self, free: Any, sources: list[int],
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
        """Static move distance from every position to the nearest goal (INF if none)."""
        import numpy as np

        dist, seen = self.bfs(self.legal0.copy(), sorted(self.goals), None)
        self.check()
        out: list[int] = np.where(seen, dist.astype(np.int64), INF).tolist()
        return out

    def shortest_path(self, allowed: int) -> list[int] | None:
        """A shortest path within ``allowed``: A* first (Manhattan distance to the nearest goal,
        deeper first among ties: on an open grid it expands little more than the path), a numpy
        flood when A* expands too much."""
        free = self.free(allowed)
        path = self.astar(free.tobytes())
        if path is not False and path is not True:
            return path
        dist, seen = self.bfs(free, [self.start], self.goals)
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

    def astar(self, free: bytes) -> list[int] | None | bool:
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

    def path_cells(self, path: list[int]) -> tuple[Cell, ...]:
        """Anchors of a path of padded positions."""
        pw = self.pwidth
        return tuple((q % pw, q // pw - 1) for q in path)


def merge_nodes(lc: LargeCells) -> tuple[list[int], list[list[int]], Callable[[int], int]]:
    """Merge adjacent placements of equal mask: ``(node masks, node adjacency, node_of)``.

    The mask-0 placements form connected components found by ``scipy.ndimage.label`` (an empty
    4096 x 4096 grid is one node), nodes ``0 .. k-1``; only the placements that touch obstacles
    are merged in Python. ``node_of(q)`` is the node of placement ``q``.
    """
    import numpy as np
    from scipy import ndimage  # type: ignore[import-untyped, unused-ignore]

    h, pw = lc.height, lc.pwidth
    lab, k = ndimage.label(lc.free0.reshape(h + 2, pw))
    lab = lab.ravel()
    lc.check()
    masks: list[int] = [0] * k
    adj_sets: list[set[int]] = [set() for _ in range(k)]
    cm = lc.masks
    nz = sorted(cm)
    comp: dict[int, int] = {}  # obstacle placement -> node
    if nz:
        q = np.array(nz, dtype=np.int64)
        nbq = np.stack([q + 1, q - 1, q + pw, q - pw], axis=1)
        nb_legal = lc.legal0[nbq].tolist()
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
    lc.check()

    def node_of(v: int) -> int:
        got = comp.get(v)
        return got if got is not None else int(lab[v]) - 1

    return masks, [sorted(a) for a in adj_sets], node_of
