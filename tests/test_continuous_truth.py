"""Planner paths on reduced scenes against the exact ground truth: every path a planner drives
(arbitrary primitives, not the witness map's) hits a door of every wall, so its exact risk is at
least the witness risk, above ``p_max`` on unsatisfiable formulas; every returned path within
``p_max`` decodes to a model python-sat confirms; ``certify`` brackets the exact value."""

from __future__ import annotations

import pytest
from pysat.solvers import Solver

from muexact.planning.planner_api import plan
from reductions import CNF
from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene


def _confirms(cnf: CNF, literals: tuple[int, ...]) -> bool:
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return bool(s.solve(assumptions=list(literals)))


@pytest.mark.parametrize(("clauses", "satisfiable"), [
    (((-1, 2), (1, -2)), True),
    (((1, 2), (-1, 2), (1, -2), (-1, -2)), False),
])
def test_planned_paths_against_the_exact_risk(clauses, satisfiable) -> None:
    cnf = CNF(2, clauses)
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        assert s.solve() == satisfiable
    reduced = reduce_cnf_to_scene(cnf)
    scene, pr = reduced.scene, reduced.probabilities
    solved = 0
    # a generous p_max lets the planner return paths that are not witnesses too
    for p_max, test, seed in (("9/10", "ztest", 0), ("9/10", "ztest", 1), (None, "ztest", 0)):
        r = plan(scene, planner="hybrid-astar", test=test, p_max=p_max, seed=seed,
                 max_iterations=3000, mc_samples=500)
        if not r.solved:
            continue
        solved += 1
        c = r.p_coll
        assert c is not None and c.exact and c.exact_lower == c.exact_upper
        assert c.lower <= float(c.exact_upper) <= c.upper
        exact = c.exact_upper
        assert exact >= pr.witness  # it crossed every wall through some door
        d = decode_scene_path(reduced, r.poses)
        assert d.p_coll == exact
        if not satisfiable:
            assert exact >= pr.nonwitness > scene.p_max and not d.ok
        elif exact <= scene.p_max:
            assert d.ok and d.assignment is not None and _confirms(cnf, d.assignment.literals())
        else:
            assert not d.ok and exact >= pr.nonwitness
    assert solved >= 2  # the generous runs find paths: the checks above did run
