"""``hybrid-astar-labels`` reached by the oracle: on grid instances with exact answers."""

from __future__ import annotations

from fractions import Fraction
from functools import partial

import pytest

from muexact.exact.grid import GridObstacle, GridProblem, evaluate_path
from muexact.model import Map, Scenario
from muexact.oracle import check_planner, generate
from muexact.oracle.labels_planner import labels_grid_planner


@pytest.mark.slow
def test_the_oracle_judges_the_label_planner() -> None:
    rep = check_planner(partial(labels_grid_planner, pool_size=200), generate(6, seed=11),
                        runs=1, max_violation_rate="0.05")
    assert rep.illegal == 0 and rep.failed == 0 and rep.false_infeasible == 0
    assert rep.passed, rep.summary()


def test_the_second_path_into_a_cell_is_kept() -> None:
    # the short way to (2, 0) hits the 1/2 obstacle at (1, 0), and then the one at (3, 0)
    # would break p_max = 7/10 (risk 3/4): only the way round (1, 0), through row 1, gets through
    half = [Map((Scenario(Fraction(1, 2), (GridObstacle({c}),)), Scenario(Fraction(1, 2))))
            for c in ((1, 0), (3, 0))]
    prob = GridProblem(width=5, height=2, start=(0, 0), goal=((4, 0),), maps=tuple(half),
                       static=frozenset({(3, 1), (4, 1)}), p_max=Fraction(7, 10))
    path = labels_grid_planner(prob, Fraction(7, 10), seed=0, pool_size=1000)
    assert path is not None
    ev = evaluate_path(prob, [tuple(a) for a in path])
    assert ev.legal and ev.p_coll == Fraction(1, 2) and (1, 0) not in map(tuple, path)
