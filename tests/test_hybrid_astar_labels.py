"""Hybrid A* with risk labels: complete and optimal on a lattice, against an exhaustive search.

The lattice scenes here are written in the test: a small grid of free, static and uncertain
cells (each uncertain cell belongs to an obstacle present with an exact probability, independent
of the others), a car on it that moves one cell per step (ahead, ahead-left turning left,
ahead-right turning right), and a checker whose answers are an exact function of the obstacles a
path has hit (risk ``1 - prod(1 - p_i)`` over the obstacles hit, in Fractions). So every pose of
a (cell, heading) bin is the same pose, and the planner must be exact: a path within ``p_max``
iff the breadth-first search over (cell, heading, obstacles hit) finds one, and of its length.
"""

from __future__ import annotations

import math
from collections import deque
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.errors import ParameterError
from muexact.planning.contract import Node, SearchResult
from muexact.planning.planners.hybrid_astar_labels import hybrid_astar_labels

#: headings 0..3 (east, north, west, south) as unit steps
DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))
FREE, STATIC = -1, -2


class LatticeChecker:
    """The planner contract on a grid lattice, answering exactly (see the module docstring).

    ``cells[y][x]``: FREE, STATIC or an obstacle id; ``probs[i]`` obstacle ``i``'s probability.
    Poses are cell centres with headings at the middle of their pi/2 bins.
    """

    def __init__(self, cells: list[list[int]], probs: list[Fraction], p_max: Fraction,
                 start: tuple[int, int, int], goal: tuple[int, int], jump: bool = False) -> None:
        self.cells, self.probs, self.p_max = cells, probs, p_max
        self.h, self.w = len(cells), len(cells[0])
        self.goal = goal
        self.region = (0.0, 0.0, float(self.w), float(self.h))
        self.goal_centre = (goal[0] + 0.5, goal[1] + 0.5, math.pi / 2)
        self.n_primitives = 4 if jump else 3
        # a jump covers two cells: a step costs 2 then, so that h (the distance) stays admissible
        self.step_cost = 2.0 if jump else 1.0
        self.states: list[tuple[int, int, int, int]] = []  # node -> (x, y, heading, hit mask)
        self.nodes: list[Node] = []
        self._asked: dict[tuple[int, int], Node | None] = {}
        self.tests = 0
        self.root = self._node(start[0], start[1], start[2], 0, -1, -1, 0)

    def _node(self, x: int, y: int, d: int, mask: int, parent: int, k: int, depth: int) -> Node:
        node = Node(len(self.nodes), (x + 0.5, y + 0.5, (d + 0.5) * math.pi / 2), parent, k,
                    depth, depth * self.step_cost)
        self.nodes.append(node)
        self.states.append((x, y, d, mask))
        return node

    def _cells(self, node: Node, k: int) -> list[tuple[int, int, int]]:
        """The cells primitive ``k`` passes, its end last (k 3, with ``jump``: two ahead)."""
        x, y, d, _ = self.states[node.index]
        nd = (d + (0, 1, -1, 0)[k]) % 4
        return [(x + i * DIRS[nd][0], y + i * DIRS[nd][1], nd) for i in range(1, 2 + (k == 3))]

    def successors(self, node: Node) -> np.ndarray:
        return np.asarray([(x + 0.5, y + 0.5, (d + 0.5) * math.pi / 2)
                           for x, y, d in (self._cells(node, k)[-1]
                                           for k in range(self.n_primitives))])

    def extend(self, node: Node, k: int) -> Node | None:
        key = (node.index, k)
        if key not in self._asked:
            self.tests += 1
            child = None
            mask = self.states[node.index][3]
            passed = self._cells(node, k)
            for x, y, _ in passed:
                if not (0 <= x < self.w and 0 <= y < self.h) or self.cells[y][x] == STATIC:
                    break
                if self.cells[y][x] >= 0:
                    mask |= 1 << self.cells[y][x]
            else:
                if risk(mask, self.probs) <= self.p_max:
                    x, y, d = passed[-1]
                    child = self._node(x, y, d, mask, node.index, k, node.depth + 1)
            self._asked[key] = child
        return self._asked[key]

    def extend_many(self, node: Node, ks: list[int]) -> list[Node | None]:
        return [self.extend(node, k) for k in ks]

    def in_goal(self, pose: tuple[float, float, float]) -> bool:
        return (math.floor(pose[0]), math.floor(pose[1])) == self.goal

    def goal_reached(self, node: Node) -> bool:
        return self.in_goal(node.pose)

    def hit_set(self, node: Node) -> int:
        return self.states[node.index][3]


def risk(mask: int, probs: list[Fraction]) -> Fraction:
    """Exact collision probability of a path hitting the obstacles of ``mask``."""
    free = Fraction(1)
    for i, p in enumerate(probs):
        if mask >> i & 1:
            free *= 1 - p
    return 1 - free


def exhaustive(cells: list[list[int]], probs: list[Fraction], p_max: Fraction,
               start: tuple[int, int, int], goal: tuple[int, int],
               jump: bool = False) -> int | None:
    """Fewest steps of a lattice path from ``start`` into ``goal`` with risk <= p_max, or None.

    Breadth first over every (x, y, heading, obstacles hit): all paths of the lattice up to
    what they hit, so nothing is pruned but exact repeats. ``jump``: also two cells straight
    ahead in one step (hitting both).
    """
    h, w = len(cells), len(cells[0])
    first = (start[0], start[1], start[2], 0)
    seen = {first}
    todo = deque([(first, 0)])
    while todo:
        (x, y, d, mask), n = todo.popleft()
        if (x, y) == goal:
            return n
        for turn, far in ((0, 1), (1, 1), (-1, 1), *(((0, 2),) if jump else ())):
            nd = (d + turn) % 4
            nm = mask
            for n_ahead in range(1, far + 1):
                nx, ny = x + n_ahead * DIRS[nd][0], y + n_ahead * DIRS[nd][1]
                if not (0 <= nx < w and 0 <= ny < h) or cells[ny][nx] == STATIC:
                    break
                nm |= 1 << cells[ny][nx] if cells[ny][nx] >= 0 else 0
            else:
                if risk(nm, probs) <= p_max and (nx, ny, nd, nm) not in seen:
                    seen.add((nx, ny, nd, nm))
                    todo.append(((nx, ny, nd, nm), n + 1))
    return None


@st.composite
def lattice_scenes(draw: st.DrawFn) -> tuple:
    """Small grids with several obstacles, each worth one or two hits within ``p_max``: the
    cases where the first path into a bin is not the one to keep (about 2 % of them)."""
    w = draw(st.integers(4, 8))
    h = draw(st.integers(2, 4))
    n_obs = draw(st.integers(2, 5))
    kinds = st.sampled_from([FREE, FREE, FREE, STATIC, *range(n_obs), *range(n_obs)])
    cells = [[draw(kinds) for _ in range(w)] for _ in range(h)]
    sy, gy = draw(st.integers(0, h - 1)), draw(st.integers(0, h - 1))
    cells[sy][0] = FREE
    probs = [draw(st.sampled_from([Fraction(1, 4), Fraction(1, 2)])) for _ in range(n_obs)]
    p_max = draw(st.sampled_from([Fraction(1, 4), Fraction(1, 2), Fraction(3, 5)]))
    return cells, probs, p_max, (0, sy, 0), (w - 1, gy)


def _path_ok(c: LatticeChecker, goal: Node) -> bool:
    """The returned path, replayed on the grid: legal moves, ends in the goal, within p_max."""
    chain = []
    i = goal.index
    while i >= 0:
        chain.append(c.states[i])
        i = c.nodes[i].parent
    chain.reverse()
    mask = 0
    for (x, y, d, _), (nx, ny, nd, _) in zip(chain, chain[1:], strict=False):
        turn = (nd - d) % 4
        far = 2 if c.n_primitives == 4 and turn == 0 and (nx - x, ny - y) == (
            2 * DIRS[nd][0], 2 * DIRS[nd][1]) else 1
        if turn not in (0, 1, 3) or (nx - x, ny - y) != (far * DIRS[nd][0], far * DIRS[nd][1]):
            return False
        for i in range(1, far + 1):  # the cells passed, the end last
            cx, cy = x + i * DIRS[nd][0], y + i * DIRS[nd][1]
            if c.cells[cy][cx] == STATIC:
                return False
            mask |= 1 << c.cells[cy][cx] if c.cells[cy][cx] >= 0 else 0
    return (chain[-1][0], chain[-1][1]) == c.goal and risk(mask, c.probs) <= c.p_max


def _check_exact(scene: tuple, heuristic: str, ties: str = "first", weight: float = 1.0,
                 jump: bool = False) -> None:
    """Complete (a path iff the exhaustive search finds one) whatever the order; optimal when
    the heuristic is not inflated (``weight`` 1)."""
    cells, probs, p_max, start, goal = scene
    best = exhaustive(cells, probs, p_max, start, goal, jump)
    c = LatticeChecker(cells, probs, p_max, start, goal, jump)
    r = hybrid_astar_labels(c, 100_000, xy_cell=1.0, heuristic=heuristic, labels_per_cell=64,
                            ties=ties, weight=weight)
    assert r.solved == (best is not None), (best, r)
    if best is None:
        assert r.stop_reason == "exhausted"
        return
    assert r.stop_reason == "goal" and r.goal is not None
    steps = r.goal.cost / c.step_cost
    assert steps == best if weight == 1 else steps >= best
    assert _path_ok(c, r.goal)


@settings(max_examples=100, deadline=None)
@given(lattice_scenes(), st.sampled_from(["centre", "zero"]))
def test_complete_and_optimal_on_the_lattice(scene: tuple, heuristic: str) -> None:
    _check_exact(scene, heuristic)


@settings(max_examples=60, deadline=None)
@given(lattice_scenes(), st.sampled_from(["centre", "zero"]))
def test_optimal_when_a_bin_is_reached_from_two_cells(scene: tuple, heuristic: str) -> None:
    # with a two-cell jump the parents of a bin lie in different cells (a step costs 2, so the
    # distance stays an admissible h); the eviction of a costlier label made first is pinned
    # by test_a_cheaper_label_made_later_evicts_a_costlier_one
    _check_exact(scene, heuristic, jump=True)


@settings(max_examples=40, deadline=None)
@given(lattice_scenes(), st.sampled_from(["first", "last"]), st.sampled_from([1.0, 2.0, 5.0]))
def test_complete_whatever_the_ties_and_weight(scene: tuple, ties: str, weight: float) -> None:
    _check_exact(scene, "centre", ties, weight)


@pytest.mark.slow
@settings(max_examples=1500, deadline=None)
@given(lattice_scenes(), st.sampled_from(["centre", "zero"]))
def test_complete_and_optimal_on_many_lattices(scene: tuple, heuristic: str) -> None:
    _check_exact(scene, heuristic)


def _trap() -> tuple:
    """A scene where the cheapest way into a bin is the wrong one: the short route through
    obstacle 0 reaches cell (3, 0) heading east first (3 steps), but only the longer route round
    it (5 steps) may pass obstacle 1 afterwards (both: risk 3/4 > p_max = 1/2)."""
    cells = [[FREE, 0, FREE, FREE, 1, FREE],
             [FREE, FREE, FREE, STATIC, STATIC, STATIC]]
    return cells, [Fraction(1, 2), Fraction(1, 2)], Fraction(1, 2), (0, 0, 0), (5, 0)


def test_a_cheaper_riskier_label_does_not_close_the_cell() -> None:
    cells, probs, p_max, start, goal = _trap()
    best = exhaustive(cells, probs, p_max, start, goal)
    assert best == 7
    c = LatticeChecker(cells, probs, p_max, start, goal)
    r = hybrid_astar_labels(c, 10_000, xy_cell=1.0, labels_per_cell=64)
    assert r.solved and r.goal is not None and r.goal.cost == best and _path_ok(c, r.goal)


def test_limits_and_stop_reasons() -> None:
    cells, probs, p_max, start, goal = _trap()
    one = LatticeChecker(cells, probs, p_max, start, goal)
    r = hybrid_astar_labels(one, 10_000, xy_cell=1.0, labels_per_cell=1)
    assert not r.solved and r.stop_reason == "limit"  # the second label of a cell was dropped
    few = LatticeChecker(cells, probs, p_max, start, goal)
    r = hybrid_astar_labels(few, 10_000, xy_cell=1.0, max_labels=3)
    assert not r.solved and r.stop_reason == "limit" and len(few.nodes) - 1 <= 3 + 2
    short = LatticeChecker(cells, probs, p_max, start, goal)
    r = hybrid_astar_labels(short, 2, xy_cell=1.0)
    assert (r.solved, r.iterations, r.stop_reason) == (False, 2, "iteration-limit")
    walled = [[FREE, STATIC, FREE]]
    r = hybrid_astar_labels(LatticeChecker(walled, [], Fraction(0), (0, 0, 0), (2, 0)), 99,
                            xy_cell=1.0)
    assert (r.solved, r.stop_reason) == (False, "exhausted")
    for bad in ({"labels_per_cell": 0}, {"max_labels": True}, {"heuristic": "manhattan"},
                {"xy_cell": 0.0}, {"ties": "random"}, {"weight": 0.5}, {"weight": True}):
        with pytest.raises(ParameterError, match=next(iter(bad)).split("_")[0]):
            hybrid_astar_labels(one, 10, **bad)  # type: ignore[arg-type]


def test_search_result_shape() -> None:
    cells, probs, p_max, start, goal = _trap()
    r = hybrid_astar_labels(LatticeChecker(cells, probs, p_max, start, goal), 10_000,
                            xy_cell=1.0)
    assert isinstance(r, SearchResult) and r.iterations > 0 and not r.interrupted


class GraphChecker:
    """The planner contract on an explicit graph of poses (unit steps, nothing hit), so the
    order in which best first makes labels can be set by where the poses lie."""

    def __init__(self, poses: dict[str, tuple[float, float]], moves: dict[str, list[str]],
                 start: str, goal: str) -> None:
        self.poses, self.moves, self.goal = poses, moves, goal
        self.region = (0.0, 0.0, 20.0, 20.0)
        self.goal_centre = (*poses[goal], 0.0)
        self.n_primitives = max(len(m) for m in moves.values())
        self.step_cost = 1.0
        self.nodes: list[Node] = []
        self.names: list[str] = []
        self._asked: dict[tuple[int, int], Node | None] = {}
        self.root = self._node(start, -1, -1, 0)

    def _node(self, name: str, parent: int, k: int, depth: int) -> Node:
        node = Node(len(self.nodes), (*self.poses[name], 0.1), parent, k, depth, float(depth))
        self.nodes.append(node)
        self.names.append(name)
        return node

    def _to(self, node: Node, k: int) -> str | None:
        out = self.moves[self.names[node.index]]
        return out[k] if k < len(out) else None

    def successors(self, node: Node) -> np.ndarray:
        return np.asarray([(*self.poses[t], 0.1) if t else (-5.0, -5.0, 0.1)
                           for t in (self._to(node, k) for k in range(self.n_primitives))])

    def extend(self, node: Node, k: int) -> Node | None:
        key = (node.index, k)
        if key not in self._asked:
            t = self._to(node, k)
            self._asked[key] = self._node(t, node.index, k, node.depth + 1) if t else None
        return self._asked[key]

    def extend_many(self, node: Node, ks: list[int]) -> list[Node | None]:
        return [self.extend(node, k) for k in ks]

    def in_goal(self, pose: tuple[float, float, float]) -> bool:
        gx, gy = self.poses[self.goal]
        return (math.floor(pose[0]), math.floor(pose[1])) == (math.floor(gx), math.floor(gy))

    def goal_reached(self, node: Node) -> bool:
        return self.in_goal(node.pose)

    def hit_set(self, node: Node) -> int:
        return 0


def test_a_cheaper_label_made_later_evicts_a_costlier_one() -> None:
    # h (the distance to G) orders the pops R, P, Q, S, so bin X first gets R-P-Q-X (3 steps),
    # then R-S-X (2 steps) with the same (empty) hits: the cheaper must evict the costlier, or
    # the search ends on R-P-Q-X-G (4) instead of R-S-X-G (3)
    poses = {"R": (0.5, 0.5), "P": (9.0, 1.5), "Q": (10.5, 1.2), "S": (10.5, 2.4),
             "X": (9.5, 0.5), "G": (10.5, 0.5)}
    moves = {"R": ["P", "S"], "P": ["Q"], "Q": ["X"], "S": ["X"], "X": ["G"], "G": []}
    depth, todo = {"R": 0}, deque(["R"])  # the oracle: breadth first over the graph
    while todo:
        a = todo.popleft()
        for b in moves[a]:
            if b not in depth:
                depth[b] = depth[a] + 1
                todo.append(b)
    c = GraphChecker(poses, moves, "R", "G")
    r = hybrid_astar_labels(c, 100, xy_cell=1.0)
    assert r.solved and r.goal is not None and r.goal.cost == depth["G"] == 3
    assert [c.names[i] for i in _chain(c, r.goal)] == ["R", "S", "X", "G"]


def _chain(c: GraphChecker, node: Node) -> list[int]:
    out = []
    i = node.index
    while i >= 0:
        out.append(i)
        i = c.nodes[i].parent
    return out[::-1]
