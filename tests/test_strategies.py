"""The public hypothesis strategies draw valid instances and reach the cases a test needs.

Validity is judged from the written document with a legality rule and a reachability search of
this file's own (networkx over the grid), not with ``GridProblem``'s methods; reach is judged over
a fixed run of draws: a strategy that never drew a multi-cell footprint, an unreachable goal or a
reachable one would make every property test built on it weaker without a word.
"""

from __future__ import annotations

from fractions import Fraction

import networkx as nx
import pytest
from hypothesis import find, given, settings

from muexact import grid_to_json, parse_grid
from muexact import strategies as mst
from muexact.errors import ParameterError
from muexact.exact.grid import GridProblem


def _legal_anchors(doc: dict) -> set[tuple[int, int]]:
    w, h = doc["width"], doc["height"]
    static = {tuple(c) for c in doc["static"]}
    fp = [tuple(c) for c in doc["footprint"]]
    return {(x, y) for x in range(-3, w + 3) for y in range(-3, h + 3)
            if all(0 <= x + dx < w and 0 <= y + dy < h and (x + dx, y + dy) not in static
                   for dx, dy in fp)}


def _reachable(doc: dict) -> bool:
    """Some goal reachable from the start by legal 4-moves, ignoring the uncertain obstacles."""
    legal = _legal_anchors(doc)
    g = nx.Graph()
    g.add_nodes_from(legal)
    g.add_edges_from(((x, y), (x + 1, y)) for x, y in legal if (x + 1, y) in legal)
    g.add_edges_from(((x, y), (x, y + 1)) for x, y in legal if (x, y + 1) in legal)
    start = tuple(doc["start"])
    return any(nx.has_path(g, start, tuple(t)) for t in doc["goal"])


@settings(max_examples=60, deadline=None)
@given(mst.grid_problems(max_side=5, max_footprint=3))
def test_grid_problems_valid_and_roundtrip(problem: GridProblem) -> None:
    doc = grid_to_json(problem)
    legal = _legal_anchors(doc)
    assert tuple(doc["start"]) in legal
    assert all(tuple(g) in legal for g in doc["goal"])
    for m in doc["maps"]:
        assert sum(Fraction(s["p"]) for s in m["scenarios"]) == 1
    assert 0 <= Fraction(doc["p_max"]) <= 1
    assert parse_grid(doc) == problem


@settings(max_examples=30, deadline=None)
@given(mst.grid_problems(max_side=5, min_side=3))
def test_grid_problems_min_side(problem: GridProblem) -> None:
    doc = grid_to_json(problem)
    assert 3 <= doc["width"] <= 5 and 3 <= doc["height"] <= 5


def test_grid_problems_min_side_is_reached() -> None:
    # the floor is drawn, not only respected: the smallest grid of the range occurs
    small = find(mst.grid_problems(max_side=5, min_side=4),
                 lambda p: grid_to_json(p)["width"] == 4 and grid_to_json(p)["height"] == 4)
    assert (small.width, small.height) == (4, 4)


@pytest.mark.parametrize("kwargs, field", [
    ({"min_side": 0}, "min_side"),
    ({"min_side": True}, "min_side"),
    ({"min_side": 2.0}, "min_side"),
    ({"max_side": 0}, "max_side"),
    ({"min_side": 7, "max_side": 6}, "min_side"),
])
def test_grid_problems_refuses_bad_sides(kwargs: dict, field: str) -> None:
    with pytest.raises(ParameterError) as info:
        mst.grid_problems(**kwargs)  # at the call, before any draw
    assert info.value.where == field


@pytest.mark.slow
def test_grid_problems_reach_the_cases_tests_need() -> None:
    seen: set[str] = set()

    @settings(max_examples=300, database=None, derandomize=True, deadline=None)
    @given(mst.grid_problems(max_side=5, max_footprint=3))
    def collect(p: GridProblem) -> None:
        doc = grid_to_json(p)
        reachable = _reachable(doc)
        seen.update(name for name, hit in (
            ("multi-cell footprint", len(p.footprint) > 1),
            ("several uncertain maps", len(p.maps) >= 2
             and any(len(m.scenarios) >= 2 for m in p.maps)),
            ("goal unreachable", not reachable),
            ("goal reachable elsewhere", reachable and p.start not in p.goal),
            ("fractional p_max", 0 < p.p_max < 1),
        ) if hit)

    collect()
    assert seen == {"multi-cell footprint", "several uncertain maps", "goal unreachable",
                    "goal reachable elsewhere", "fractional p_max"}


@settings(max_examples=40, deadline=None)
@given(mst.cnf_formulas())
def test_cnf_literals_in_range(f: tuple[int, tuple[tuple[int, ...], ...]]) -> None:
    n, clauses = f
    assert all(1 <= abs(lit) <= n for c in clauses for lit in c)


def test_cnf_formulas_reach_satisfiable_and_unsatisfiable() -> None:
    from pysat.solvers import Solver

    def sat(f: tuple[int, tuple[tuple[int, ...], ...]]) -> bool:
        with Solver(name="minisat22", bootstrap_with=[list(c) for c in f[1]]) as s:
            return bool(s.solve())

    opts = settings(max_examples=2000, database=None)
    find(mst.cnf_formulas(), sat, settings=opts)
    find(mst.cnf_formulas(), lambda f: not sat(f), settings=opts)
