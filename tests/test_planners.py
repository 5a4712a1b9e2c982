"""RRT, Hybrid A*, the greedy example and plan(): known answers, reproducibility, baselines."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from muexact.errors import InputError, ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.baselines import baseline_scene
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.planner_api import plan
from muexact.planning.planners.examples_greedy import greedy_best_first
from muexact.planning.planners.hybrid_astar import hybrid_astar
from muexact.planning.planners.rrt import nearest_node, rrt
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table

FOOT = ((0.0, 0.0), (0.628, 0.0), (0.628, 0.3), (0.0, 0.3))
OMEGAS = tuple(np.deg2rad([0, 22.5, 45, 67.5, 90, -22.5, -45, -67.5, -90]))


def small_scene(maps: tuple = ()) -> Scene:
    return Scene(region=(0, 0, 10, 10), footprint=FOOT, forward_speed=0.8, angular_speeds=OMEGAS,
                 duration=0.6, step_cost=0.48, start=(5.0, 0.2, np.pi / 2),
                 goal_box=((4.5, 5.5), (8.0, 9.0)), maps=maps)


WALL = Obstacle.with_diagonal([(0, 0), (10, 0), (10, 0.6), (0, 0.6)], (0.0, 4.0, 0.0),
                              (0.0, 0.0, 0.0))
BLOCKED = small_scene((Map((Scenario(Fraction(1), (WALL,)),)),))
FREE = small_scene()


def _checker(scene, seed=0, p_max=0.1, mode="swept"):
    rng = np.random.default_rng(seed)
    c = ChanceConstraintChecker(scene, WorldPool(scene, 200, rng), decision_table("sprt", p_max),
                                rng=rng, mode=mode)
    return c, rng


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_free_scene_always_solved(seed: int) -> None:
    c, rng = _checker(FREE, seed)
    r = rrt(c, rng, 5000)
    assert r.solved and c.in_goal(r.goal.pose)
    path = c.path(r.goal)
    assert path[0] == FREE.start and len(path) == r.goal.depth + 1
    c2, _ = _checker(FREE, seed)
    h = hybrid_astar(c2, 5000)
    # straight ahead is optimal: ceil((8 - 0.2) / 0.48) = 17 primitives of 0.48 m
    assert h.solved and h.goal.depth == 17 and h.goal.cost == pytest.approx(17 * 0.48)
    c3, _ = _checker(FREE, seed)
    assert greedy_best_first(c3, 5000).solved


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_blocked_scene_never_solved(planner: str) -> None:
    for seed in range(2):
        r = plan(BLOCKED, planner=planner, p_max=Fraction(1, 4), seed=seed, pool=100,
                 max_iterations=400, mode="endpoints")
        assert not r.solved and r.poses == () and r.cost is None and r.p_coll is None
        # nothing accepted may reach past the wall (y >= 4 for the configuration)
        assert r.tree is not None and float(r.tree.poses[:, 1].max()) < 4.0


def test_hybrid_astar_exhausts_a_closed_space() -> None:
    c, _ = _checker(BLOCKED, mode="endpoints")
    r = hybrid_astar(c, 100000)
    assert not r.solved and r.iterations < 100000  # the queue ran empty


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_plan_is_reproducible_from_a_seed(planner: str) -> None:
    kw = dict(planner=planner, p_max=0.1, mode="endpoints", mc_samples=2000)
    a = plan("MG-SU", seed=4, **kw)
    b = plan("MG-SU", seed=4, **kw)
    c = plan("MG-SU", seed=5, **kw)
    assert a.solved and b.solved
    assert a.poses == b.poses and a.checks == b.checks and a.iterations == b.iterations
    assert a.p_coll == b.p_coll
    assert (c.poses, c.checks) != (a.poses, a.checks)


def test_plan_result_fields_and_certified_bound() -> None:
    r = plan("HG-HU", planner="hybrid-astar", test="sprt", p_max="1/4", seed=0,
             mode="endpoints")
    assert r.solved and r.p_max == Fraction(1, 4)
    doc = r.to_json()
    for key in ("solved", "poses", "cost", "iterations", "checks", "time_s", "setup_s",
                "p_coll"):
        assert key in doc
    for key in ("estimate", "lower", "upper", "confidence", "mc"):
        assert key in doc["p_coll"]
    pc = r.p_coll
    assert pc.lower <= pc.estimate <= pc.upper and pc.upper < 0.26 + 0.05
    assert r.cost == pytest.approx(0.48 * (len(r.poses) - 1))
    assert r.checks > 0 and r.tests > 0 and r.samples >= r.tests
    # consecutive poses are joined by primitives
    for p, q in zip(r.poses, r.poses[1:], strict=False):
        assert math.hypot(q[0] - p[0], q[1] - p[1]) <= 0.48 + 1e-9


def test_baselines() -> None:
    blind = plan("BL", planner="hybrid-astar", test="all-real", p_max=0.25, seed=0,
                 mode="endpoints")
    assert not blind.solved  # the wall always exists: no path
    naive = plan("BL", planner="hybrid-astar", test="most-likely", p_max=0.1, seed=0,
                 mode="endpoints", guarantee="none")
    assert naive.solved  # the wall (p = 0.15) is ignored
    assert naive.p_coll.lower > 0.1  # and the path is unsafe at p_max = 0.1
    assert naive.certified_unsafe and not naive.certified_safe
    # with the guarantee, no path through the wall (present with probability 0.15 > 0.1) passes
    gated = plan("BL", planner="hybrid-astar", test="most-likely", p_max=0.1, seed=0,
                 mode="endpoints")
    assert not gated.solved and gated.gate_tries > 0 and gated.p_coll is None
    s = baseline_scene(builtin_scene("MG-SU"), "most-likely")
    assert [str(sc.p) for sc in s.maps[0].scenarios] == ["1"]
    assert s.maps[0].scenarios[0].obstacles == builtin_scene("MG-SU").maps[0].scenarios[1].obstacles
    with pytest.raises(ParameterError):
        baseline_scene(s, "optimistic")


def test_nearest_node_metric() -> None:
    xs = np.array([0.0, 3.0, 3.0])
    ys = np.zeros(3)
    ts = np.array([0.0, np.pi, 0.0])
    # node 2 is as far as node 1 in the plane but has the right heading
    assert nearest_node(xs, ys, ts, 3.0, 0.0, 0.0) == 2
    # normalised terms weigh alike: node 0 costs 0.5 * 0.01 / 8.41 + 0.5 (opposite heading),
    # node 1 costs 0.5 (farthest, same heading) + 0: node 1 wins by a hair
    assert nearest_node(xs, ys, ts, 0.1, 0.0, np.pi) == 1
    assert nearest_node(xs, ys, ts, 0.1, 0.0, 0.0) == 0
    with pytest.raises(ParameterError):
        nearest_node(np.zeros(0), np.zeros(0), np.zeros(0), 0, 0, 0)


def test_plan_bad_input() -> None:
    with pytest.raises(ParameterError):
        plan("BL", planner="prm", p_max=0.25)
    with pytest.raises(ParameterError):
        plan("BL", test="bayes", p_max=0.25)
    with pytest.raises(ParameterError):
        plan("BL", p_max=1.5)
    with pytest.raises(ParameterError):
        plan("BL")  # the built-in scene carries no p_max
    with pytest.raises(ParameterError):
        plan("BL", p_max=0.25, pool=0)
    with pytest.raises(ParameterError):
        plan("BL", p_max=0.25, seed=-1)
    with pytest.raises(ParameterError):
        plan("BL", p_max=0.25, alpha=0.7)
    with pytest.raises(InputError):
        plan("no-such-problem", p_max=0.25)


@pytest.mark.parametrize("test", ["sprt", "ztest", "designed", "all-real", "most-likely"])
def test_every_test_runs_through_plan(test: str) -> None:
    r = plan("MG-SU", planner="hybrid-astar", test=test, p_max="0.1", seed=3, mode="swept",
             mc_samples=2000)
    assert r.solved and r.test == test and r.p_coll.mode == "swept"
    assert r.p_coll.lower <= r.p_coll.estimate <= r.p_coll.upper
    if test in ("sprt", "designed", "all-real"):
        assert r.p_coll.lower <= 0.1 + 0.01


def test_primitive_pick_rules() -> None:
    from muexact.planning.planners.rrt import pick_primitive

    ends = np.array([[1.0, 0.0, 0.0], [1.1, 0.0, np.pi], [0.0, 5.0, 0.0]])
    # in the plane, the second end is nearest to (1.1, 0); with headings, the first one
    assert pick_primitive(ends, 0, 1.1, 0.0, 0.0, False) == 1
    assert pick_primitive(ends, 0, 1.1, 0.0, 0.0, True) == 0
    assert pick_primitive(ends, 0b001, 1.1, 0.0, 0.0, True) == 1  # asked primitives are skipped
    assert pick_primitive(ends, 0b111, 1.1, 0.0, 0.0, True) == -1
