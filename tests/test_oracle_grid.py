"""The grid sampling planner: its tests agree with the exact OC, and the oracle judges its paths."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from muexact.exact.grid import GridObstacle, GridProblem, evaluate_path
from muexact.model import Map, Scenario
from muexact.oracle import check_planner, generate
from muexact.oracle.agreement import EMPTY, agreement, exact_oc
from muexact.oracle.grid_planner import GridWorldPool, plan_grid, sampling_planner
from muexact.oracle.stats import lower_bound_exceeds
from muexact.sequential import decision_table, operating_characteristic

INSTANCES = generate(12, seed=11)


@pytest.mark.parametrize("test", ["sprt", "ztest"])
def test_safe_verdicts_agree_with_the_exact_oc(test: str) -> None:
    total, low, high = EMPTY, EMPTY, EMPTY
    for k, inst in enumerate(INSTANCES):
        p = inst.problem
        table = decision_table(test, p.p_max)
        for run in range(2):
            res = plan_grid(p, test=test, pool_size=200, seed=[k, run], record=True)
            total += agreement(res.tests, table)
            low += agreement([r for r in res.tests if r.p_coll <= p.p_max], table)
            high += agreement([r for r in res.tests if r.p_coll > p.p_max], table)
    assert total.tests >= 100
    for part in (total, low, high):
        assert abs(part.z) < 4, part


def test_the_oc_cache_follows_the_table_not_its_id() -> None:
    # a bug found by the agreement test: a cache keyed by id(table) served a dead table's OC to
    # a new table that reused its id
    q = Fraction(1, 10)
    for k in range(6):
        table = decision_table(("sprt", "ztest")[k % 2], Fraction(1, 10) + Fraction(k, 100))
        assert exact_oc(table, q) == operating_characteristic(table, q).p_safe
        del table


def test_the_pool_draws_scenarios_by_their_exact_probabilities() -> None:
    m = Map((Scenario(Fraction(1, 7), (GridObstacle({(1, 0)}),)), Scenario(Fraction(6, 7))))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(m,))
    pool = GridWorldPool(prob, 1000, np.random.default_rng(0))
    hit = int(np.count_nonzero(pool.scenario[:, 0] == 0))
    for rate in (Fraction(1, 7),):  # the share is not credibly above or below 1/7
        assert not lower_bound_exceeds(hit, 1000, rate, Fraction(999, 1000))
        assert not lower_bound_exceeds(1000 - hit, 1000, 1 - rate, Fraction(999, 1000))
    assert pool.pool_probability(prob.placement_hits((1, 0))) == Fraction(hit, 1000)
    assert pool.collides(np.array([[1.0, 0.0, 0.0]]), np.arange(1000)).sum() == hit


def test_returned_paths_are_legal_and_the_sprt_planner_passes_the_oracle() -> None:
    # documented verdict (docs/ground-truth.md): with the SPRT, whose real type-I error is far
    # below its nominal alpha, the planner keeps a 5% violation tolerance at 99% confidence
    rep = check_planner(sampling_planner("sprt", 200), INSTANCES, runs=1,
                        max_violation_rate="0.05")
    assert rep.illegal == 0 and rep.failed == 0 and rep.false_infeasible == 0
    assert rep.passed, rep.summary()


def test_a_safe_corridor_is_found_and_a_certain_collision_refused() -> None:
    wall = Map((Scenario(Fraction(1, 2), (GridObstacle({(1, 1)}),)), Scenario(Fraction(1, 2))))
    prob = GridProblem(width=3, height=3, start=(0, 1), goal=((2, 1),), maps=(wall,),
                       p_max=Fraction(1, 10))
    res = plan_grid(prob, test="sprt", pool_size=300, seed=0)
    assert res.path is not None
    ev = evaluate_path(prob, res.path)
    assert ev.legal and ev.p_coll == 0  # around the 50% cell
    blocked = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),),
                          maps=(Map((Scenario(Fraction(1), (GridObstacle({(1, 0)}),)),)),),
                          p_max=Fraction(1, 10))
    assert plan_grid(blocked, test="ztest", pool_size=100, seed=0).path is None


def test_huge_denominators_are_drawn_exactly() -> None:
    third = Fraction(1, 3 * 2**70)
    m = Map((Scenario(third, (GridObstacle({(1, 0)}),)), Scenario(1 - third)))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(m,))
    pool = GridWorldPool(prob, 50, np.random.default_rng(1))
    assert set(pool.scenario[:, 0].tolist()) == {1}  # the 2^-71 scenario does not show up
    half = Map((Scenario(Fraction(1, 2) - third, ()), Scenario(Fraction(1, 2) + third)))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(half,))
    drawn = GridWorldPool(prob, 200, np.random.default_rng(2)).scenario[:, 0]
    assert 60 < int(np.count_nonzero(drawn == 0)) < 140 and set(drawn.tolist()) == {0, 1}
