"""The certificate checker against independent oracles: the risk rule at exactly ``p_max``
(a forged certificate, a brute-force count of the only path's risk), the checker's own grid graph
against a networkx grid graph, and an ``infeasible`` answer that carries a path."""

from __future__ import annotations

import dataclasses
from fractions import Fraction as F
from typing import Any

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact import check_solution
from muexact import strategies as mst
from muexact.exact.certificate import PlacementGraph
from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
from muexact.model import Map, Scenario
from muexact.names import CERTIFICATE_FORMAT
from reductions import CNF, reduce_cnf


def _forged_infeasible(variables: list[list[int]], clauses: list[dict[str, Any]]) -> Solution:
    cert = {"format": CERTIFICATE_FORMAT, "claim": "infeasible", "method": "forged",
            "variables": variables, "clauses": clauses,
            "proof": {"format": "drup", "steps": ["0"]}}
    return Solution(status="infeasible", objective="feasible", certificate=cert)


@pytest.mark.parametrize("p1, p2", [(F(1, 2), None), (F(1, 3), None), (F(2, 7), F(1, 5)),
                                    (F(1, 10**30), F(3, 4))])
def test_a_risk_clause_at_exactly_p_max_is_not_too_risky(p1: F, p2: F | None) -> None:
    """A corridor through one or two doors: its only path has p_coll exactly p_max, so the
    instance is feasible and "hitting every door is too risky" is false; with ``>=`` in place of
    ``>`` the forged certificate (reach: some door is hit; risk: not all doors) would pass."""
    doors = [p for p in (p1, p2) if p is not None]
    width = 2 * len(doors) + 1
    maps = tuple(Map((Scenario(p, (GridObstacle({(2 * k + 1, 0)}),)), Scenario(1 - p)))
                 for k, p in enumerate(doors))
    # oracle: the corridor's one path crosses every door, blocked independently
    free = F(1)
    for p in doors:
        free *= 1 - p
    truth = 1 - free
    prob = GridProblem(width=width, height=1, start=(0, 0), goal=((width - 1, 0),), maps=maps,
                       p_max=truth)
    n = len(doors)
    # every path hits each door (reach clauses), and hitting all of them is "too risky" (forged)
    clauses = [*({"kind": "reach", "lits": [v]} for v in range(1, n + 1)),
               {"kind": "risk", "lits": [-v for v in range(1, n + 1)]}]
    forged = _forged_infeasible([[k, 0] for k in range(n)], clauses)
    report = check_solution(prob, forged)
    assert not report.valid
    assert any(c.claim.startswith("1 risk clauses hold") and not c.holds
               for c in report.claims), report.claims
    # the path itself is feasible at p_max: the check of a feasible answer agrees
    path = tuple((x, 0) for x in range(width))
    assert check_solution(prob, Solution("feasible", path=path, p_coll=truth)).valid
    # a hair below the path's risk, the same certificate is genuine
    assert check_solution(dataclasses.replace(prob, p_max=truth - F(1, 10**40)), forged).valid


def _nx_graph(problem: GridProblem) -> nx.Graph:
    """The grid graph of legal placements, built here from the problem's definition alone."""
    legal = {(x, y) for x in range(problem.width) for y in range(problem.height)
             if problem.is_legal((x, y))}
    g = nx.Graph()
    g.add_nodes_from(legal)
    g.add_edges_from(((x, y), (x + dx, y + dy)) for x, y in legal
                     for dx, dy in ((1, 0), (0, 1)) if (x + dx, y + dy) in legal)
    return g


@settings(max_examples=80, deadline=None)
@given(mst.grid_problems(max_side=6, max_maps=3, max_scenarios=3, max_obstacles=2,
                         max_footprint=3, static_density=0.25), st.data())
def test_the_checkers_graph_is_the_grid_graph(problem: GridProblem, data: st.DataObject) -> None:
    ours = PlacementGraph(problem)
    ref = _nx_graph(problem)
    edges = {(ours.anchors[v], ours.anchors[u]) for v, nb in enumerate(ours.adj) for u in nb}
    assert edges == {*ref.edges, *((b, a) for a, b in ref.edges)}
    keys = [(i, j) for i, m in enumerate(problem.maps) for j in range(len(m.scenarios))]
    for _ in range(3):
        avoid = frozenset(data.draw(st.lists(st.sampled_from(keys), max_size=4))) if keys \
            else frozenset()
        sub = ref.subgraph([a for a in ref if not problem.placement_hits(a) & avoid])
        dists = [nx.shortest_path_length(sub, problem.start, g) for g in problem.goal
                 if problem.start in sub and g in sub and nx.has_path(sub, problem.start, g)]
        assert ours.reaches_goal_avoiding(avoid) == bool(dists)
        assert ours.shortest_avoiding(avoid) == (min(dists) if dists else None)


def test_the_west_move_is_in_the_graph() -> None:
    """A goal due west of the start behind a door: only a path that moves west avoids it. A
    second map's obstacle on the way around gives each stretch its own hit set, so the path
    needs a west move between components too."""
    door = Map((Scenario(F(1, 2), (GridObstacle({(1, 0)}),)), Scenario(F(1, 2))))
    bump = Map((Scenario(F(1, 100), (GridObstacle({(1, 1)}),)), Scenario(F(99, 100))))
    prob = GridProblem(width=3, height=2, start=(2, 0), goal=((0, 0),), maps=(door, bump),
                       p_max=F(1, 4))
    forged = _forged_infeasible([[0, 0]], [{"kind": "reach", "lits": [1]},
                                           {"kind": "risk", "lits": [-1]}])
    report = check_solution(prob, forged)
    assert not report.valid  # (2,0) (2,1) (1,1) (0,1) (0,0) avoids the door
    assert any(c.claim.startswith("1 reachability") and not c.holds for c in report.claims)


def test_an_infeasible_answer_that_carries_a_path_fails() -> None:
    prob = reduce_cnf(CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))))
    sol = solve(prob, "feasible", "sat")
    risky = solve(prob, "min-risk", "sat")  # a legal path, too risky (the instance is infeasible)
    assert sol.status == "infeasible" and risky.path is not None
    assert risky.p_coll is not None and risky.p_coll > prob.p_max
    assert check_solution(prob, sol).valid
    for extra in ({"path": risky.path}, {"path": risky.path, "p_coll": risky.p_coll,
                                          "cost": risky.cost}):
        report = check_solution(prob, dataclasses.replace(sol, **extra))
        assert not report.valid and report.status == "invalid"
        assert [c.claim for c in report.claims if not c.holds] == \
            ["an infeasible answer carries no path"]


@pytest.mark.parametrize("variable", [[-1, 0], [0, -1], [1, 0], [0, 2], [-2, -1]])
def test_a_variable_outside_the_problem_is_ill_formed(variable: list[int]) -> None:
    """Python would read ``maps[-1]`` as the last map: a negative index is not a scenario."""
    door = Map((Scenario(F(1, 2), (GridObstacle({(1, 0)}),)), Scenario(F(1, 2))))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(door,),
                       p_max=F(1, 4))
    forged = _forged_infeasible([variable], [{"kind": "reach", "lits": [1]}])
    report = check_solution(prob, forged)
    first = report.claims[0]
    assert (first.claim, first.holds) == ("certificate is well-formed", False)
    assert "is not a scenario of the problem" in first.detail
    genuine = _forged_infeasible([[0, 0]], [{"kind": "reach", "lits": [1]},
                                            {"kind": "risk", "lits": [-1]}])
    assert check_solution(prob, genuine).valid  # the one path hits the door: 1/2 > 1/4


@pytest.mark.parametrize("kind, lits, sign", [("reach", [-1], "positive"),
                                              ("risk", [1], "negative"),
                                              ("cost", [-1], "positive")])
def test_a_clause_of_the_wrong_sign_is_ill_formed(kind: str, lits: list[int], sign: str) -> None:
    door = Map((Scenario(F(1, 2), (GridObstacle({(1, 0)}),)), Scenario(F(1, 2))))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(door,),
                       p_max=F(1, 4))
    report = check_solution(prob, _forged_infeasible([[0, 0]], [{"kind": kind, "lits": lits}]))
    first = report.claims[0]
    assert (first.claim, first.holds) == ("certificate is well-formed", False)
    assert f"a {kind} clause has only {sign} literals" in first.detail
