"""A grid sampling planner built from our own sampling machinery, to be checked by the oracle.

A* over placements of a ``GridProblem`` (cost: moves; heuristic: Manhattan distance to the
nearest goal, admissible). Each extension's whole path from the start is accepted or refused by a
``muexact.sequential`` decision table (``sprt``, ``ztest`` or ``designed``) run by the continuous
checker's own engine, :func:`muexact.planning.check.memo.python_test`, over the memo rows of a
:class:`muexact.planning.check.memo.NodeStore` and a :class:`GridWorldPool` of sampled worlds (one
scenario per map, drawn by its exact probability). World indices are drawn uniformly with
replacement from the pool, a block at a time, as the checker does. Like the continuous planners,
each (node, move) is tested once and the first accepted prefix to reach a placement closes it.

With ``record=True`` every test is kept with what the oracle needs: the tested prefix's pool
probability (the exact share of pool worlds it hits) and its exact ``p_coll``, both computed from
the prefix's hit scenarios, independently of the memo.
"""

from __future__ import annotations

import bisect
import heapq
import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from functools import partial
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.exact.grid import Cell, GridProblem
from muexact.names import SEQUENTIAL_TESTS
from muexact.planning.check.checker import DRAW_BLOCK
from muexact.planning.check.memo import UNKNOWN, NodeStore, python_test
from muexact.planning.scenes.polygons import Footprint
from muexact.sequential import DecisionTable, decision_table

#: a unit square: the NodeStore places it at each checked pose (the grid pool does not use it)
_CELL = Footprint([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])


class GridWorldPool:
    """``size`` worlds of a grid problem: per map one scenario, drawn exactly by its probability.

    A map's probabilities are integers over their common denominator ``D``; a uniform integer in
    ``[0, D)`` picks the scenario (no float rounding). ``collides(poses, worlds)`` answers the
    memo's queries: poses are ``(x, y, 0)`` anchors.
    """

    def __init__(self, problem: GridProblem, size: int, rng: np.random.Generator) -> None:
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise ParameterError("pool_size", f"must be a positive integer, got {size!r}")
        self.problem = problem
        self.size = int(size)
        self.scenario = np.zeros((self.size, len(problem.maps)), dtype=np.int64)
        for i, m in enumerate(problem.maps):
            den = math.lcm(*(s.p.denominator for s in m.scenarios))
            cum = list(itertools.accumulate(int(s.p * den) for s in m.scenarios))
            if den < 2**62:
                u = rng.integers(0, den, size=self.size)
                self.scenario[:, i] = np.searchsorted(np.array(cum, dtype=np.int64), u,
                                                      side="right")
            else:  # huge denominators: exact uniform integers by rejection over random bytes
                self.scenario[:, i] = [bisect.bisect_right(cum, _uniform_below(den, rng))
                                       for _ in range(self.size)]
        self._masks: dict[Cell, np.ndarray] = {}

    def worlds_hit(self, hits: frozenset[tuple[int, int]]) -> np.ndarray:
        """Bool per world: whether a path that hits exactly the scenarios ``hits`` collides."""
        out = np.zeros(self.size, dtype=bool)
        for i, j in hits:
            out |= self.scenario[:, i] == j
        return out

    def mask(self, anchor: Cell) -> np.ndarray:
        """Bool per world: whether the footprint at ``anchor`` hits an obstacle of that world."""
        m = self._masks.get(anchor)
        if m is None:
            m = self._masks[anchor] = self.worlds_hit(self.problem.placement_hits(anchor))
        return m

    def collides(self, poses: np.ndarray, worlds: np.ndarray) -> np.ndarray:
        """True where the footprint at any of ``poses`` hits an obstacle of that world."""
        out = np.zeros(len(worlds), dtype=bool)
        for x, y, _ in np.asarray(poses).reshape(-1, 3):
            out |= self.mask((int(round(x)), int(round(y))))[worlds]
        return out

    def pool_probability(self, hits: frozenset[tuple[int, int]]) -> Fraction:
        """The exact share of pool worlds that a path with hit set ``hits`` collides in."""
        return Fraction(int(np.count_nonzero(self.worlds_hit(hits))), self.size)


def _uniform_below(n: int, rng: np.random.Generator) -> int:
    """An exactly uniform integer in ``[0, n)`` for any ``n >= 1`` (rejection sampling)."""
    bits = n.bit_length()
    nbytes = (bits + 7) // 8
    while True:
        x = int.from_bytes(rng.bytes(nbytes), "little") >> (8 * nbytes - bits)
        if x < n:
            return x


@dataclass(frozen=True)
class TestRecord:
    """One test the planner ran: the prefix's pool probability and exact risk, the verdict."""

    __test__ = False  # not a pytest class

    pool_probability: Fraction
    p_coll: Fraction
    safe: bool
    samples: int


@dataclass(frozen=True)
class GridPlanResult:
    """The planner's answer: a path (or None), its tests (when recorded), search counters."""

    path: tuple[Cell, ...] | None
    tests: tuple[TestRecord, ...]
    n_tests: int
    samples: int
    checks: int
    expanded: int


def plan_grid(problem: GridProblem, p_max: Any = None, *, test: str | DecisionTable = "sprt",
              pool_size: int = 1000, seed: Any = 0, max_tests: int = 20000,
              record: bool = False) -> GridPlanResult:
    """A* over placements, each extension accepted by the sequential test (module docstring).

    ``p_max`` defaults to the problem's (it must lie strictly in (0, 1) for a test to exist);
    ``seed`` (an int or a SeedSequence) gives the pool, then the draws; ``max_tests`` bounds the
    search (None is returned when it runs out).
    """
    pm = problem.p_max if p_max is None else Fraction(p_max)
    table = test if isinstance(test, DecisionTable) else _table(test, pm)
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    pool_ss, draw_ss = ss.spawn(2)
    pool = GridWorldPool(problem, pool_size, np.random.default_rng(pool_ss))
    rng = np.random.default_rng(draw_ss)
    cps = [int(c) for c in table.checkpoints]
    verdicts = [np.asarray(v, dtype=np.int8) for v in table.verdict]
    nmax = cps[-1]
    draws = rng.integers(0, pool.size, size=max(DRAW_BLOCK, nmax))
    dpos = 0
    store = NodeStore(pool.size, _CELL, nmax)
    goals = problem.goal
    start = problem.start

    def h(a: Cell) -> int:
        return min(abs(a[0] - g[0]) + abs(a[1] - g[1]) for g in goals)

    # node k: anchor, parent node, moves, hit scenarios of its path (for the records only)
    anchors: list[Cell] = [start]
    parents: list[int] = [-1]
    depth: list[int] = [0]
    hitsets: list[frozenset[tuple[int, int]]] = [problem.placement_hits(start)
                                                 if record else frozenset()]
    store.reserve(1, 1, 1)
    store.parent[0] = -1
    store.state[0] = UNKNOWN
    store.store_segment(0, np.array([[start[0], start[1], 0.0]]))
    store.seg_end = 1
    records: list[TestRecord] = []
    n_tests = samples = checks = expanded = 0
    # the start itself is a one-pose path: test it too (its scenarios may carry risk)
    ok, used, c = _test(store, 0, draws, dpos, cps, verdicts, pool)
    dpos += used
    n_tests, samples, checks = 1, used, c
    if record:
        records.append(_record(problem, pool, hitsets[0], ok, used))
    heap: list[tuple[int, int, int]] = [(h(start), 0, 0)] if ok else []
    closed: set[Cell] = set()
    tick = 1
    while heap and n_tests < max_tests:
        _, _, k = heapq.heappop(heap)
        a = anchors[k]
        if a in closed:
            continue
        if a in problem.goal_set:
            return GridPlanResult(_path(anchors, parents, k), tuple(records), n_tests, samples,
                                  checks, expanded)
        closed.add(a)
        expanded += 1
        for b in problem.neighbours(a):
            if b in closed or n_tests >= max_tests:
                continue
            idx = len(anchors)  # the candidate's row: the first free one
            store.reserve(idx + 1, 1, depth[k] + 2)
            store.parent[idx] = k
            store.state[idx] = UNKNOWN
            store.store_segment(idx, np.array([[b[0], b[1], 0.0]]))
            if dpos + nmax > len(draws):
                draws = rng.integers(0, pool.size, size=max(DRAW_BLOCK, nmax))
                dpos = 0
            ok, used, c = _test(store, idx, draws, dpos, cps, verdicts, pool)
            dpos += used
            n_tests += 1
            samples += used
            checks += c
            hs = hitsets[k] | problem.placement_hits(b) if record else frozenset()
            if record:
                records.append(_record(problem, pool, hs, ok, used))
            if not ok:
                continue
            anchors.append(b)
            parents.append(k)
            depth.append(depth[k] + 1)
            hitsets.append(hs)
            store.seg_end = idx + 1
            heapq.heappush(heap, (depth[k] + 1 + h(b), tick, idx))
            tick += 1
    return GridPlanResult(None, tuple(records), n_tests, samples, checks, expanded)


def _table(test: str, p_max: Fraction) -> DecisionTable:
    if test not in SEQUENTIAL_TESTS:
        raise ParameterError("test", f"must be one of {', '.join(SEQUENTIAL_TESTS)}; got {test!r}")
    if not 0 < p_max < 1:
        raise ParameterError("p_max", "a sampling test needs 0 < p_max < 1")
    return cached_table(test, p_max)


_TABLES: dict[tuple[str, Fraction], DecisionTable] = {}


def cached_table(test: str, p_max: Fraction) -> DecisionTable:
    """Decision tables built once per (test, p_max): the designed test takes a while to build."""
    t = _TABLES.get((test, p_max))
    if t is None:
        t = _TABLES[(test, p_max)] = decision_table(test, p_max)
    return t


def _test(store: NodeStore, idx: int, draws: np.ndarray, dpos: int, cps: list[int],
          verdicts: list[np.ndarray], pool: GridWorldPool) -> tuple[bool, int, int]:
    ok, drawn, checks, _fills = python_test(store, idx, draws[dpos:dpos + cps[-1]], cps,
                                            verdicts, pool)
    return ok, drawn, checks


def _record(problem: GridProblem, pool: GridWorldPool, hits: frozenset[tuple[int, int]],
            ok: bool, used: int) -> TestRecord:
    return TestRecord(pool.pool_probability(hits), problem.p_coll_of_hits(hits), ok, used)


def _path(anchors: list[Cell], parents: list[int], k: int) -> tuple[Cell, ...]:
    out = []
    while k >= 0:
        out.append(anchors[k])
        k = parents[k]
    return tuple(out[::-1])


def grid_sampling_planner(problem: GridProblem, p_max: Fraction, seed: int, *,
                          test: str = "sprt", pool_size: int = 1000) -> list[list[int]] | None:
    """The oracle's form ``plan(problem, p_max, seed) -> path | None`` of :func:`plan_grid`."""
    res = plan_grid(problem, p_max, test=test, pool_size=pool_size, seed=seed)
    return None if res.path is None else [list(a) for a in res.path]


def sampling_planner(test: str = "sprt", pool_size: int = 1000) -> Any:
    """:func:`grid_sampling_planner` with its test and pool size fixed (picklable, for workers)."""
    return partial(grid_sampling_planner, test=test, pool_size=pool_size)


def ztest_grid_planner(problem: GridProblem, p_max: Fraction, seed: int) -> list[list[int]] | None:
    """:func:`grid_sampling_planner` with the z-test (for ``--planner MODULE:FUNC``)."""
    return grid_sampling_planner(problem, p_max, seed, test="ztest")


def designed_grid_planner(problem: GridProblem, p_max: Fraction,
                          seed: int) -> list[list[int]] | None:
    """:func:`grid_sampling_planner` with the designed test (for ``--planner MODULE:FUNC``)."""
    return grid_sampling_planner(problem, p_max, seed, test="designed")
