"""``check_solution``'s claims one by one, each against a hand-built answer whose truth is known
from the construction (a door's probability, a corridor's only path): the verdict and its words."""

from __future__ import annotations

import dataclasses
from fractions import Fraction as F

from muexact import check_solution
from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
from muexact.model import Map, Scenario
from reductions import CNF, reduce_cnf

SHORT = ((0, 0), (1, 0), (2, 0))
LONG = ((0, 0), (0, 1), (1, 1), (2, 1), (2, 0))


def _two_doors(p_short: F, p_long: F, p_max: F = F(1)) -> GridProblem:
    """The short way (2 moves) crosses a door of probability ``p_short``, the long way (4
    moves) one of ``p_long``; each door is its own map, so a path's p_coll is its door's."""
    short = Map((Scenario(p_short, (GridObstacle({(1, 0)}),)), Scenario(1 - p_short)))
    long = Map((Scenario(p_long, (GridObstacle({(1, 1)}),)), Scenario(1 - p_long)))
    return GridProblem(width=3, height=2, start=(0, 0), goal=((2, 0),), maps=(short, long),
                       p_max=p_max)


def test_a_feasible_answer_without_a_path_fails() -> None:
    prob = _two_doors(F(1, 2), F(1, 4))
    report = check_solution(prob, Solution("feasible", path=None))
    assert not report.valid and report.status == "invalid"
    assert [(c.claim, c.holds) for c in report.claims] == \
        [("a feasible answer carries a path", False)]


def test_a_feasible_answer_over_p_max_fails() -> None:
    prob = _two_doors(F(1, 2), F(1, 4), p_max=F(1, 3))
    for objective in ("feasible", "min-cost"):
        over = check_solution(prob, Solution("feasible", objective, path=SHORT, p_coll=F(1, 2)))
        assert not over.valid
        bad = [c for c in over.claims if not c.holds]
        assert [c.claim for c in bad] == ["p_coll <= p_max"] and "1/2 > p_max 1/3" in bad[0].detail
        assert check_solution(prob, Solution("feasible", objective, path=LONG)).valid
    # min-risk has no budget: p_max plays no part
    assert check_solution(prob, Solution("feasible", "min-risk", path=SHORT)).valid


def test_the_recomputed_optimum_is_named_in_the_failure() -> None:
    prob = _two_doors(F(1, 2), F(1, 4))
    claim = Solution("feasible", "min-risk", path=SHORT, p_coll=F(1, 2), cost=2, optimal=True)
    report = check_solution(prob, claim)
    bad = [c for c in report.claims if not c.holds]
    assert [c.claim for c in bad] == ["optimality (min-risk) holds (optimum recomputed)"]
    assert bad[0].detail == "the path has p_coll 1/2, the optimum 1/4"
    good = dataclasses.replace(claim, path=LONG, p_coll=F(1, 4), cost=4)
    assert check_solution(prob, good).status == "valid"


def test_an_illegal_path_says_why() -> None:
    prob = _two_doors(F(1, 2), F(1, 4))
    jump = ((0, 0), (2, 0))
    report = check_solution(prob, Solution("feasible", path=jump))
    legal = report.claims[0]
    assert legal.claim == "path is legal" and not legal.holds and legal.detail
    assert report.status == "invalid"


def test_plain_answers_carry_no_notes() -> None:
    prob = _two_doors(F(1, 2), F(1, 4))
    report = check_solution(prob, Solution("feasible", path=LONG, p_coll=F(1, 4), cost=4))
    assert report.status == "valid" and report.notes == () and report.unverified == ()


def test_optimal_on_an_infeasible_answer_is_a_note() -> None:
    prob = reduce_cnf(CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))))
    sol = solve(prob, "min-cost", "sat")
    assert sol.status == "infeasible" and not sol.optimal
    plain = check_solution(prob, sol)
    assert plain.status == "valid" and not any("means nothing" in n for n in plain.notes)
    flagged = check_solution(prob, dataclasses.replace(sol, optimal=True))
    assert flagged.status == "valid"
    assert any("means nothing for an infeasible answer" in n for n in flagged.notes)
