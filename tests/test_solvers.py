"""Exact solvers: sat, bnb (both shapes) and brute agree on random small grids; answers check."""

from __future__ import annotations

import dataclasses
import glob
from fractions import Fraction as F

import pytest
from datapaths import SATLIB
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from muexact import check_solution
from muexact import strategies as mst
from muexact.errors import ParameterError
from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.solvers import solve
from muexact.model import Map, Scenario
from reductions import CNF, load_dimacs, reduce_cnf


@st.composite
def grids(draw: st.DrawFn) -> GridProblem:
    """The public strategy (multi-cell footprints, shared obstacle cells, obstacles on static
    cells) with a p_max that is often exactly some hit set's p_coll: the boundary of every
    risk rule."""
    probe = draw(mst.grid_problems(max_side=6, max_maps=3, max_scenarios=3, max_obstacles=2,
                                   max_footprint=3, static_density=0.25))
    keys = [(i, j) for i, m in enumerate(probe.maps) for j in range(len(m.scenarios))]
    subset = draw(st.lists(st.sampled_from(keys), max_size=3)) if keys else []
    p_max = draw(st.sampled_from([probe.p_coll_of_hits(subset), F(0), F(1, 3), F(1),
                                  probe.p_max]))
    return dataclasses.replace(probe, p_max=p_max)


def _check(problem: GridProblem, sol: object) -> None:
    report = check_solution(problem, sol)  # type: ignore[arg-type]
    assert report.valid, [c for c in report.claims if not c.holds]


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grids(), st.sampled_from(["feasible", "min-cost", "min-risk"]))
def test_methods_agree_and_check(problem: GridProblem, objective: str) -> None:
    ref = solve(problem, objective, "brute")
    _check(problem, ref)
    runs = [solve(problem, objective, m) for m in ("sat", "bnb", "auto")]
    runs.append(solve(problem, objective, "bnb", bnb_shape="labels"))
    if objective != "min-cost":
        runs.append(solve(problem, objective, "sat", sat_solver="glucose4"))
    for sol in runs:
        assert sol.status == ref.status, (sol.method, sol.status, ref.status)
        _check(problem, sol)
        if ref.status == "feasible":
            if objective == "min-cost":
                assert sol.cost == ref.cost and sol.optimal
            if objective == "min-risk":
                assert sol.p_coll == ref.p_coll and sol.optimal
            if objective == "feasible":
                assert sol.p_coll is not None and sol.p_coll <= problem.p_max
        if sol.status == "infeasible":
            assert sol.certificate is not None and sol.certificate["claim"] == "infeasible"
        if sol.optimal and sol.method in ("sat", "bnb/dfs", "bnb/labels+sat"):
            assert sol.certificate is not None and sol.certificate["claim"] == objective


def test_labels_infeasible_uncertified_unless_certified_by_dfs() -> None:
    m = Map((Scenario(F(1), (GridObstacle({(1, 0)}),)),))
    prob = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(m,), p_max=F(1, 2))
    sol = solve(prob, "feasible", "bnb", bnb_shape="labels", certify=False)
    assert sol.status == "infeasible" and sol.certificate is None
    assert sol.stats["certified"] is False
    assert not check_solution(prob, sol).valid  # an infeasible claim without a certificate
    sol = solve(prob, "feasible", "bnb", bnb_shape="labels")
    assert sol.method == "bnb/labels+dfs" and check_solution(prob, sol).valid


def _instances(folder: str, count: int) -> list[str]:
    return sorted(glob.glob(f"{SATLIB}/{folder}/*.cnf"))[:count]


@pytest.mark.parametrize("path", _instances("uf20-91", 4))
@pytest.mark.parametrize("method", ["sat", "bnb"])
def test_reduced_satisfiable(path: str, method: str) -> None:
    prob = reduce_cnf(load_dimacs(path))
    sol = solve(prob, "feasible", method)
    assert sol.status == "feasible"
    _check(prob, sol)


@pytest.mark.parametrize("path", _instances("uuf50-218", 2))
def test_reduced_unsatisfiable_certified(path: str) -> None:
    prob = reduce_cnf(load_dimacs(path))
    sol = solve(prob, "feasible", "sat")
    assert sol.status == "infeasible"
    _check(prob, sol)


def test_minimal_unsat_formula_bnb_certificate() -> None:
    prob = reduce_cnf(CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))))
    sol = solve(prob, "feasible", "bnb")
    assert sol.status == "infeasible" and sol.method == "bnb/dfs"
    _check(prob, sol)
    # min-risk: a legal path always exists here; the least risky one hits one literal per variable
    # and both literals of one variable at least once (every clause is a barrier)
    risk = solve(prob, "min-risk", "sat")
    assert risk.status == "feasible" and risk.optimal
    assert risk.p_coll == solve(prob, "min-risk", "bnb").p_coll
    _check(prob, risk)


def test_time_limit_gives_unknown_with_best_so_far() -> None:
    prob = reduce_cnf(load_dimacs(_instances("uf50-218", 1)[0]))
    sol = solve(prob, "min-risk", "sat", time_limit=1e-9)
    assert sol.status == "unknown" and sol.stats["stopped"] == "time-limit"
    sol = solve(prob, "feasible", "bnb", node_limit=1)
    assert sol.status == "unknown" and sol.stats["stopped"] == "node-limit"


def test_interrupt_keeps_the_best_path(monkeypatch: pytest.MonkeyPatch) -> None:
    from muexact.exact.examples import demo_grid
    from muexact.exact.solvers import sat

    def interrupt(*args: object) -> list[int]:
        raise KeyboardInterrupt  # as if Ctrl-C came right after the first path was found

    monkeypatch.setattr(sat, "cost_cuts", interrupt)
    prob = dataclasses.replace(demo_grid(), p_max=F(1, 2))
    sol = solve(prob, "min-cost", "sat")
    assert sol.status == "unknown" and sol.stats["stopped"] == "interrupted"
    assert sol.path is not None and sol.cost is not None
    assert check_solution(prob, sol).valid


def test_bad_parameters() -> None:
    from muexact.exact.examples import demo_grid

    with pytest.raises(ParameterError):
        solve(demo_grid(), "fastest")
    with pytest.raises(ParameterError):
        solve(demo_grid(), method="magic")
    with pytest.raises(ParameterError):
        solve(demo_grid(), time_limit=0)


@pytest.mark.slow
def test_glucose_call_is_interrupted_at_the_deadline() -> None:
    # the reduction of the pigeonhole formula PHP(9): a single long SAT call
    from pysat.examples.genhard import PHP

    php = PHP(9)
    prob = reduce_cnf(CNF(php.nv, tuple(tuple(c) for c in php.clauses)))
    sol = solve(prob, "feasible", "sat", time_limit=1.0)
    assert sol.stats["requested"] == "sat"
    assert sol.status == "unknown" and sol.stats["stopped"] == "time-limit"


def test_benchmark_grid_generator_is_seeded_and_to_spec() -> None:
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
    from random_grids import random_grid

    a, b = random_grid(3), random_grid(3)
    assert a == b and a != random_grid(4)
    assert (a.width, a.height, a.start, a.goal, a.p_max) == (64, 64, (0, 0), ((63, 63),), F(3, 10))
    assert len(a.static) == 410 and a.footprint == ((0, 0),) and len(a.maps) == 20
    for m in a.maps:
        assert 2 <= len(m.scenarios) <= 4
        for s in m.scenarios:
            assert 1 <= len(s.obstacles) <= 3
            for o in s.obstacles:
                assert 5 <= len(o.cells) <= 30
                seen, todo = set(), [next(iter(o.cells))]
                while todo:  # 4-connected
                    x, y = todo.pop()
                    if (x, y) in seen or (x, y) not in o.cells:
                        continue
                    seen.add((x, y))
                    todo += [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]
                assert seen == o.cells


def test_bnb_search_is_deep_without_recursion() -> None:
    # Map i blocks column 2i + 1: its light scenario (1/3) one row, its heavy one (2/3) the other,
    # alternating; the spacer columns between let a path change rows. Only the path through every
    # light scenario is within p_max, and the search decides the maps one by one: about n levels.
    import inspect
    import sys

    n = 120
    maps = tuple(Map((Scenario(F(1, 3), (GridObstacle({(2 * i + 1, i % 2)}),)),
                      Scenario(F(2, 3), (GridObstacle({(2 * i + 1, 1 - i % 2)}),))))
                 for i in range(n))
    prob = GridProblem(width=2 * n + 2, height=2, start=(0, 0), goal=((2 * n + 1, 0),),
                       maps=maps, p_max=1 - F(2, 3) ** n)
    saved = sys.getrecursionlimit()
    low = len(inspect.stack()) + 80  # far below n nested calls of a recursive search
    sys.setrecursionlimit(low)
    try:
        sol = solve(prob, "feasible", "bnb")
        after = sys.getrecursionlimit()
    finally:
        sys.setrecursionlimit(saved)
    assert after == low  # no global side effect
    assert sol.status == "feasible" and sol.p_coll == prob.p_max
    assert sol.stats["nodes"] >= n - 1
    _check(prob, sol)


def test_binary_proof_read_is_the_proof_python_sat_reports() -> None:
    # _binary_proof reads CaDiCaL's proof file through python-sat internals (pinned in
    # pyproject.toml); it must be exactly the proof python-sat's public get_proof() decodes.
    from pysat.examples.genhard import PHP

    from muexact.exact.examples import demo_grid
    from muexact.exact.rup import parse_binary_drup
    from muexact.exact.solvers import sat
    from muexact.exact.solvers.risk import Scenarios

    s = sat._Sat(Scenarios(demo_grid()), "cadical195", True)
    try:
        for c in PHP(4).clauses:
            s.solver.add_clause(c)
        assert s.solver.solve() is False
        raw = s._binary_proof()
        text = s.solver.get_proof()
    finally:
        s.close()
    assert raw is not None and text
    steps = [(t.startswith("d "), [int(x) for x in t.removeprefix("d ").split()[:-1]])
             for t in text]
    assert parse_binary_drup(raw) == steps
