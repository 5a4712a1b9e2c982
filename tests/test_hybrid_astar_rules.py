"""Hybrid A* under the published code's rules against the contract-level reference.

The reference is ``tests/hastar_variants.py``'s ``variant_hastar``: one search with
every rule a switch, written against the planner contract only. Its ``ours`` switches must make
the built-in default search (so the reference itself is tied to a search of its own tests), and
its ``published`` switches the built-in ``rules="published"`` one: the same answers from the
checker in the same order, so the same path, iterations and memo misses.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from muexact.errors import ParameterError
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.planner_api import plan
from muexact.planning.planners.hybrid_astar import hybrid_astar, published_hybrid_astar
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hastar_variants as bench  # noqa: E402


def _checker(problem: str, seed: int, duration: float | None = None) -> ChanceConstraintChecker:
    scene = builtin_scene(problem)
    if duration is not None:
        scene = dataclasses.replace(scene, duration=duration)
    rng = np.random.default_rng(seed)
    return ChanceConstraintChecker(scene, WorldPool(scene, 300, rng), decision_table("sprt", 0.1),
                                   rng=rng, mode="endpoints")


def _same(a, b) -> None:
    assert a.solved == b.solved and a.iterations == b.iterations


CASES = [("MG-SU", 1, None), ("HG-HU", 2, 0.5), ("BL", 3, None), ("MG-HU", 4, 0.5)]


@pytest.mark.parametrize(("problem", "seed", "duration"), CASES)
def test_published_rules_match_the_reference(problem: str, seed: int, duration) -> None:
    c1, c2 = _checker(problem, seed, duration), _checker(problem, seed, duration)
    mine = hybrid_astar(c1, 400, rules="published")
    ref = bench.variant_hastar(c2, 400, bench.VARIANTS["published"])
    _same(mine, ref)
    assert c1.memo_misses == c2.memo_misses and c1.tests == c2.tests
    if mine.solved:
        assert c1.path(mine.goal) == c2.path(ref.goal)


@pytest.mark.parametrize(("problem", "seed", "duration"), CASES[:2])
def test_reference_with_our_switches_is_the_default_search(problem: str, seed: int,
                                                           duration) -> None:
    c1, c2 = _checker(problem, seed, duration), _checker(problem, seed, duration)
    _same(hybrid_astar(c1, 400), bench.variant_hastar(c2, 400, bench.VARIANTS["ours"]))
    assert c1.memo_misses == c2.memo_misses


def test_published_rules_test_children_the_default_skips() -> None:
    """Every child is tested under the published rules, so at least as many tests as ours."""
    c1, c2 = _checker("MG-SU", 5), _checker("MG-SU", 5)
    hybrid_astar(c1, 150)
    published_hybrid_astar(c2, 150)
    assert c2.tests > c1.tests


def test_published_planner_by_name_solves_a_free_scene() -> None:
    scene = dataclasses.replace(builtin_scene("MG-SU"), maps=())
    r = plan(scene, planner="hybrid-astar-published", test="sprt", p_max="0.1", seed=0,
             mode="endpoints", guarantee="none", certify=False)
    assert r.solved
    x0, x1, y0, y1 = 4.5, 5.5, 8.0, 9.0
    assert x0 <= r.poses[-1][0] < x1 and y0 <= r.poses[-1][1] < y1


def test_unknown_rules_are_refused_by_name() -> None:
    with pytest.raises(ParameterError) as e:
        hybrid_astar(_checker("MG-SU", 0), 10, rules="nope")
    assert e.value.where == "rules"
