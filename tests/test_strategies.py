"""The public hypothesis strategies draw valid objects that round-trip through the format."""

from __future__ import annotations

from hypothesis import given, settings

from muexact import grid_to_json, parse_grid
from muexact import strategies as mst
from muexact.grid import GridProblem


@settings(max_examples=60, deadline=None)
@given(mst.grid_problems(max_side=5, max_footprint=3))
def test_grid_problems_valid_and_roundtrip(problem: GridProblem) -> None:
    assert problem.is_legal(problem.start)
    assert all(problem.is_legal(g) for g in problem.goal)
    assert all(sum(s.p for s in m.scenarios) == 1 for m in problem.maps)
    assert parse_grid(grid_to_json(problem)) == problem


@settings(max_examples=40, deadline=None)
@given(mst.cnf_formulas())
def test_cnf_literals_in_range(f: tuple[int, tuple[tuple[int, ...], ...]]) -> None:
    n, clauses = f
    assert all(1 <= abs(lit) <= n for c in clauses for lit in c)
