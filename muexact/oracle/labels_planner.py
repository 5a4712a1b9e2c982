"""``hybrid-astar-labels`` on grid instances, in the oracle's form ``plan(problem, p_max, seed)``.

The oracle (docs/oracle.md) checks planners on grid instances with exact answers. Here the
label-setting search of :mod:`muexact.planning.planners.hybrid_astar_labels` runs, unchanged,
against :class:`GridChecker`: the planner contract on a :class:`~muexact.exact.grid.GridProblem`,
each move's whole path tested by the continuous checker's own engine
(:func:`muexact.planning.check.memo.python_test`) over a :class:`GridWorldPool`, as
:func:`~muexact.oracle.grid_planner.plan_grid` tests. Poses are the anchors ``(x, y, 0)``; one
primitive per move of :data:`muexact.exact.grid.MOVES`; the search runs on 1 x 1 cells with
``heuristic="zero"`` and 64 labels per cell. ``hit_set`` is the set of scenarios the path hits
(bit ``i * S + j`` for scenario ``j`` of map ``i``): exact, and a subset of scenarios is a subset
of worlds in every world.

    muexact oracle --planner muexact.oracle.labels_planner:labels_grid_planner --generate 12
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from muexact.exact.grid import MOVES, GridProblem
from muexact.oracle.grid_planner import GridWorldPool, cached_table
from muexact.planning.check.checker import DRAW_BLOCK
from muexact.planning.check.memo import UNKNOWN, NodeStore, python_test
from muexact.planning.contract import Node
from muexact.planning.planners.hybrid_astar_labels import hybrid_astar_labels
from muexact.planning.scenes.polygons import Footprint

__all__ = ["GridChecker", "labels_grid_planner"]

_CELL = Footprint([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])


class GridChecker:
    """The planner contract (:class:`~muexact.planning.contract.PlannerChecker`) on a grid."""

    def __init__(self, problem: GridProblem, p_max: Fraction, test: str, pool_size: int,
                 seed: int) -> None:
        self.problem = problem
        table = cached_table(test, Fraction(p_max))
        self._cps = [int(c) for c in table.checkpoints]
        self._verdicts = [np.asarray(v, dtype=np.int8) for v in table.verdict]
        pool_ss, draw_ss = np.random.SeedSequence(seed).spawn(2)
        self.pool = GridWorldPool(problem, pool_size, np.random.default_rng(pool_ss))
        self._rng = np.random.default_rng(draw_ss)
        self._draws = self._rng.integers(0, pool_size, size=max(DRAW_BLOCK, self._cps[-1]))
        self._dpos = 0
        self._store = NodeStore(pool_size, _CELL, self._cps[-1])
        self._width = max((len(m.scenarios) for m in problem.maps), default=1)
        self.region = (0.0, 0.0, float(problem.width), float(problem.height))
        g = problem.goal[0] if problem.goal else (0, 0)
        self.goal_centre = (float(g[0]), float(g[1]), 0.0)
        self.n_primitives = len(MOVES)
        self.step_cost = 1.0
        self.nodes: list[Node] = []
        self._hits: list[int] = []
        self._asked: dict[tuple[int, int], Node | None] = {}
        s = problem.start
        self.root = Node(0, (float(s[0]), float(s[1]), 0.0), -1, -1, 0, 0.0)
        self._add(self.root, -1, self._bits(problem.placement_hits(s)))
        #: the start alone is a path too: tested once, as ``plan_grid`` does
        self.start_ok = self._test(0)

    def _test(self, idx: int) -> bool:
        """The sequential test of row ``idx``'s path on the next draws."""
        if self._dpos + self._cps[-1] > len(self._draws):
            self._draws = self._rng.integers(0, self.pool.size,
                                             size=max(DRAW_BLOCK, self._cps[-1]))
            self._dpos = 0
        ok, used, _, _ = python_test(self._store, idx,
                                     self._draws[self._dpos:self._dpos + self._cps[-1]],
                                     self._cps, self._verdicts, self.pool)
        self._dpos += used
        return bool(ok)

    def _bits(self, hits: Any) -> int:
        return sum(1 << (i * self._width + j) for i, j in hits)

    def _add(self, node: Node, parent: int, bits: int) -> None:
        st, idx = self._store, node.index
        st.reserve(idx + 1, 1, node.depth + 2)
        st.parent[idx] = parent
        st.state[idx] = UNKNOWN
        st.store_segment(idx, np.array([node.pose]))
        st.seg_end = idx + 1
        self.nodes.append(node)
        self._hits.append(bits)

    def successors(self, node: Node) -> np.ndarray:
        x, y, _ = node.pose
        return np.asarray([(x + dx, y + dy, 0.0) for dx, dy in MOVES])

    def extend(self, node: Node, k: int) -> Node | None:
        key = (node.index, k)
        if key in self._asked:
            return self._asked[key]
        x, y = int(node.pose[0]) + MOVES[k][0], int(node.pose[1]) + MOVES[k][1]
        child = None
        if self.problem.is_legal((x, y)):
            idx = len(self.nodes)
            cand = Node(idx, (float(x), float(y), 0.0), node.index, k, node.depth + 1,
                        node.cost + 1.0)
            self._add(cand, node.index,
                      self._hits[node.index] | self._bits(self.problem.placement_hits((x, y))))
            if self._test(idx):
                child = cand
            else:  # the candidate's row is free again
                self.nodes.pop()
                self._hits.pop()
                self._store.seg_end = idx
        self._asked[key] = child
        return child

    def extend_many(self, node: Node, ks: Any) -> list[Node | None]:
        return [self.extend(node, int(k)) for k in ks]

    def in_goal(self, pose: Any) -> bool:
        return (int(round(pose[0])), int(round(pose[1]))) in self.problem.goal_set

    def goal_reached(self, node: Node) -> bool:
        return self.in_goal(node.pose)

    def hit_set(self, node: Node) -> int:
        return self._hits[node.index]

    def path(self, node: Node) -> list[list[int]]:
        out = []
        i = node.index
        while i >= 0:
            out.append([int(self.nodes[i].pose[0]), int(self.nodes[i].pose[1])])
            i = self.nodes[i].parent
        return out[::-1]


def labels_grid_planner(problem: GridProblem, p_max: Fraction, seed: int, *,
                        test: str = "sprt", pool_size: int = 1000,
                        max_iterations: int = 200_000,
                        labels_per_cell: int = 64) -> list[list[int]] | None:
    """The cheapest path the label search finds with each move's path test-accepted, or None."""
    c = GridChecker(problem, p_max, test, pool_size, seed)
    if not c.start_ok:
        return None
    r = hybrid_astar_labels(c, max_iterations, xy_cell=1.0, heuristic="zero",
                            labels_per_cell=labels_per_cell)
    return c.path(r.goal) if r.solved and r.goal is not None else None
