"""The chance-constraint checker: memo against recomputation from scratch, counts, refusals."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.errors import InputError, ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.planners.hybrid_astar import hybrid_astar
from muexact.planning.planners.rrt import rrt
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table
from muexact.sequential.table import DecisionTable

FOOT = ((0.0, 0.0), (0.628, 0.0), (0.628, 0.3), (0.0, 0.3))
OMEGAS = tuple(np.deg2rad([0, 22.5, 45, 67.5, 90, -22.5, -45, -67.5, -90]))


def small_scene(maps: tuple = (), start=(5.0, 0.2, np.pi / 2)) -> Scene:
    return Scene(region=(0, 0, 10, 10), footprint=FOOT, forward_speed=0.8, angular_speeds=OMEGAS,
                 duration=0.6, step_cost=0.48, start=start, goal_box=((4.5, 5.5), (8.0, 9.0)),
                 maps=maps)


class FromScratch(ChanceConstraintChecker):
    """The same draws and decisions, but every sample's path result recomputed with no memo.

    It runs as the plain-Python engine with its test replaced: the whole path from the start is
    collided with each drawn world afresh, so a wrong memo state, a wrong OR short cut or a
    wrong walk of the tree in either engine makes the trees or counts differ.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, engine="python", **kwargs)

    def _test_python(self, row: int, draws: np.ndarray) -> tuple[bool, int, int, int]:
        self.scratch_tests += 1
        chain = []
        i = row
        while i >= 0:  # the candidate's row is not an accepted node yet: read the store
            off, ln = int(self._store.seg_off[i]), int(self._store.seg_len[i])
            chain.append(self._store.segs[off:off + ln])
            i = int(self._store.parent[i])
        poses = np.concatenate(chain[::-1])
        drawn = hits = 0
        for cp, verdict in zip(self._checkpoints, self._verdicts, strict=True):
            hits += int(self.pool.collides(poses, draws[drawn:cp]).sum())
            drawn = cp
            if verdict[hits] != 0:
                return bool(verdict[hits] > 0), drawn, 0, 0
        raise AssertionError

    scratch_tests = 0


def _run(cls, engine, problem="MG-HU", planner="hybrid", seed=3, iters=120, mode="endpoints",
         p_max=0.1):
    scene = builtin_scene(problem)
    rng = np.random.default_rng(seed)
    pool = WorldPool(scene, 300, rng)
    kwargs = {} if cls is FromScratch else {"engine": engine}
    c = cls(scene, pool, decision_table("sprt", p_max), rng=rng, mode=mode, **kwargs)
    res = rrt(c, rng, iters) if planner == "rrt" else hybrid_astar(c, iters)
    return c, res


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["rrt", "hybrid"])
@pytest.mark.parametrize("mode", ["endpoints", "swept"])
def test_memo_matches_recomputation_from_scratch(planner: str, mode: str) -> None:
    runs = [_run(ChanceConstraintChecker, "compiled", planner=planner, mode=mode),
            _run(ChanceConstraintChecker, "python", planner=planner, mode=mode),
            _run(FromScratch, None, planner=planner, mode=mode)]
    trees = [[(n.parent, n.primitive) for n in c.nodes] for c, _ in runs]
    assert len(trees[0]) > 20
    assert trees[0] == trees[1] == trees[2]
    assert [r.iterations for _, r in runs] == [runs[0][1].iterations] * 3
    (a, _), (b, _), (s, _) = runs
    assert a.checks == b.checks and a.tests == b.tests == s.tests and a.samples == s.samples
    assert a.memo_misses == b.memo_misses >= a.checks
    assert a.refused_test == s.refused_test > 0
    assert s.scratch_tests == s.tests and s.checks == 0  # the override ran, not the memo
    # every memoised result equals the path's collision recomputed from scratch in that world
    for node in a.nodes[1:]:
        known, result = a.known_results(node.index)
        k2, r2 = b.known_results(node.index)
        assert np.array_equal(known, k2) and np.array_equal(result, r2)
        path = np.concatenate([a.segment(i) for i in _ancestry(a, node.index)])
        ws = np.flatnonzero(known)
        assert np.array_equal(result[ws], a.pool.collides(path, ws))


def _ancestry(c: ChanceConstraintChecker, i: int) -> list[int]:
    out = []
    while i >= 0:
        out.append(i)
        i = c.nodes[i].parent
    return out[::-1]


def test_checks_count_only_evaluations() -> None:
    """A check is one segment against one world actually evaluated: never more than the pairs
    (node, world) that became known with a free prefix, and re-asking costs nothing."""
    c, _ = _run(ChanceConstraintChecker, "compiled", iters=60)
    free_known = 0
    for node in c.nodes:
        known, _res = c.known_results(node.index)
        if node.parent < 0:
            free_known += int(known.sum())
        else:
            pk, pr = c.known_results(node.parent)
            free_known += int((known & ~pr).sum())
    assert 0 < free_known <= c.checks  # refused candidates' checks come on top
    # memo misses: every (node, world) result filled in, checked or settled by its prefix
    filled = sum(int(c.known_results(nd.index)[0].sum()) for nd in c.nodes)
    assert c.checks <= c.memo_misses and filled <= c.memo_misses
    before = (c.checks, c.tests, c.samples)
    for node in c.nodes[:10]:
        for k in range(c.n_primitives):
            c.extend(node, k)
    fresh = c.tests - before[1]
    assert c.repeats > 0
    assert fresh <= 10 * c.n_primitives


def test_same_prefix_never_tested_twice() -> None:
    scene = builtin_scene("HG-HU")
    rng = np.random.default_rng(0)
    c = ChanceConstraintChecker(scene, WorldPool(scene, 200, rng), decision_table("sprt", 0.1),
                                rng=rng, mode="swept")
    first = [c.extend(c.root, k) for k in range(c.n_primitives)]
    counts = (c.tests, c.checks, c.samples)
    again = [c.extend(c.root, k) for k in range(c.n_primitives)]
    assert again == first
    assert (c.tests, c.checks, c.samples) == counts
    assert c.repeats == c.n_primitives


def _table(n: int) -> DecisionTable:
    """Safe iff none of n samples collides."""
    v = np.full(n + 1, -1, dtype=np.int8)
    v[0] = 1
    return DecisionTable((n,), (v,))


def test_certain_wall_refuses_and_free_space_accepts() -> None:
    wall = Obstacle.with_diagonal([(0, 0), (10, 0), (10, 0.5), (0, 0.5)], (0.0, 1.0, 0.0),
                                  (0.0, 0.0, 0.0))
    scene = small_scene((Map((Scenario(Fraction(1), (wall,)),)),))
    rng = np.random.default_rng(1)
    c = ChanceConstraintChecker(scene, WorldPool(scene, 50, rng), _table(20), rng=rng,
                                mode="swept")
    a = c.extend(c.root, 0)  # 0.48 m ahead: footprint reaches y ~ 1.31 > 1.0, the wall
    assert a is None and c.refused_test == 1
    free = small_scene()
    c2 = ChanceConstraintChecker(free, WorldPool(free, 50, rng), _table(20), rng=rng)
    kids = [c2.extend(c2.root, k) for k in range(c2.n_primitives)]
    assert all(k is not None for k in kids)
    assert c2.checks > 0 and c2.refused_test == 0
    assert kids[0].cost == pytest.approx(0.48) and kids[0].depth == 1


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**31), st.sampled_from(["sprt", "ztest"]),
       st.sampled_from([0.01, 0.1, 0.25]))
def test_engines_agree(seed: int, test: str, p_max: float) -> None:
    scene = builtin_scene("BL")
    out = []
    for engine in ("compiled", "python"):
        rng = np.random.default_rng(seed)
        c = ChanceConstraintChecker(scene, WorldPool(scene, 100, rng),
                                    decision_table(test, p_max), rng=rng, mode="endpoints",
                                    engine=engine)
        r = hybrid_astar(c, 25)
        out.append(([(n.parent, n.primitive) for n in c.nodes], r.iterations, c.checks,
                    c.samples))
    assert out[0] == out[1]


def test_region_refusal_is_static() -> None:
    scene = small_scene(start=(0.05, 5.0, np.pi))  # facing the left wall
    rng = np.random.default_rng(0)
    c = ChanceConstraintChecker(scene, WorldPool(scene, 20, rng), _table(5), rng=rng)
    assert c.extend(c.root, 0) is None
    assert c.refused_static == 1 and c.tests == 0


def test_bad_parameters() -> None:
    scene = builtin_scene("BL")
    rng = np.random.default_rng(0)
    pool = WorldPool(scene, 20, rng)
    table = decision_table("sprt", 0.25)
    with pytest.raises(ParameterError):
        ChanceConstraintChecker(scene, pool, table, rng=rng, mode="sideways")
    with pytest.raises(ParameterError):
        ChanceConstraintChecker(scene, pool, table, rng=rng, engine="gpu")
    with pytest.raises(ParameterError):
        ChanceConstraintChecker(scene, pool, table, rng=0)  # type: ignore[arg-type]
    c = ChanceConstraintChecker(scene, pool, table, rng=rng)
    with pytest.raises(ParameterError):
        c.extend(c.root, 9)
    with pytest.raises(ParameterError):
        c.segment(5)
    with pytest.raises(InputError):
        small_scene(start=(9.9, 5.0, 0.0))


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_extend_many_equals_extend_one_by_one(engine: str) -> None:
    scene = builtin_scene("MG-HU")
    runs = []
    for batched in (False, True):
        rng = np.random.default_rng(11)
        c = ChanceConstraintChecker(scene, WorldPool(scene, 300, rng),
                                    decision_table("sprt", 0.1), rng=rng, mode="swept",
                                    engine=engine)
        frontier = [c.root]
        for _ in range(3):
            nxt = []
            for node in frontier[:4]:
                ks = [0, 3, 3, 8, 1]  # a repeat inside one call is answered, not re-tested
                kids = (c.extend_many(node, ks) if batched
                        else [c.extend(node, k) for k in ks])
                assert kids[1] is kids[2]
                nxt += [k for k in kids if k is not None]
            frontier = nxt
        runs.append(([(n.parent, n.primitive, n.pose) for n in c.nodes],
                     c.stats(), c.known_results(len(c.nodes) - 1)[1].tolist()))
    assert runs[0] == runs[1]
