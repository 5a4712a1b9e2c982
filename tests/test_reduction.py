"""The CNF -> MUFPP-S reduction: satisfiable(F) == feasible(reduce(F)), witness maps both ways.

Feasibility comes from an exhaustive search written here from the grid semantics only (no use of
the reduction's layout): it enumerates the maximal scenario sets a path may hit within p_max and
runs a BFS over the cells whose scenarios all lie in the set.
"""

from __future__ import annotations

import copy
import itertools
import json
import random
import re
import subprocess
import sys
from collections import deque
from fractions import Fraction
from pathlib import Path

import pytest
from datapaths import SATLIB
from hypothesis import given, settings
from hypothesis import strategies as st
from pysat.solvers import Solver

from muexact import jsonio
from muexact.errors import InputError, ParameterError, PathError
from muexact.exact.check import check_solution
from muexact.exact.examples import demo_grid
from muexact.exact.grid import GridProblem, evaluate_path
from muexact.exact.gridio import dump_grid, grid_to_json, load_grid, loads_grid, parse_grid
from muexact.exact.solution import Solution
from reductions import (
    CNF,
    Assignment,
    assignment_to_path,
    decode_path,
    load_dimacs,
    path_to_assignment,
    reduce_cnf,
    reduction_info,
    witness_solution,
)

Cell = tuple[int, int]
MOVES4 = [(1, 0), (-1, 0), (0, 1), (0, -1)]


# ------------------------------------------------------------------ independent ground truth
def sat_model(cnf: CNF) -> list[int] | None:
    """A model from python-sat, or None if unsatisfiable."""
    if any(len(c) == 0 for c in cnf.clauses):
        return None
    with Solver(name="m22", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return s.get_model() if s.solve() else None


def is_model(cnf: CNF, values: tuple[bool, ...]) -> bool:
    return all(any(values[abs(x) - 1] == (x > 0) for x in c) for c in cnf.clauses)


def risk(problem: GridProblem, hit: set[tuple[int, int]]) -> Fraction:
    """Eqs. (1)-(2) for deterministic obstacles, computed here from the maps."""
    safe = Fraction(1)
    for i, m in enumerate(problem.maps):
        safe *= 1 - sum((s.p for j, s in enumerate(m.scenarios) if (i, j) in hit), Fraction(0))
    return 1 - safe


def maximal_allowed_sets(problem: GridProblem) -> list[frozenset[tuple[int, int]]]:
    """Every inclusion-maximal scenario set whose risk is <= p_max (risk is monotone, so a
    partial choice already above p_max is pruned)."""
    out: list[frozenset[tuple[int, int]]] = []
    maps = problem.maps
    one = Fraction(1)

    def rec(i: int, safe: Fraction, masses: list[Fraction], hit: list[tuple[int, int]]) -> None:
        if 1 - safe > problem.p_max:
            return
        if i == len(maps):
            for k, m in enumerate(maps):
                rest = safe / (1 - masses[k])  # 1 - masses[k] > 0, else safe would be 0
                for j, sc in enumerate(m.scenarios):
                    if (k, j) not in hit and 1 - rest * (1 - masses[k] - sc.p) <= problem.p_max:
                        return  # (k, j) could be added: not maximal
            out.append(frozenset(hit))
            return
        js = range(len(maps[i].scenarios))
        for r in range(len(js), -1, -1):
            for sub in itertools.combinations(js, r):
                mass = sum((maps[i].scenarios[j].p for j in sub), Fraction(0))
                rec(i + 1, safe * (1 - mass), [*masses, mass], [*hit, *((i, j) for j in sub)])

    rec(0, one, [], [])
    return out


def cell_scenarios(problem: GridProblem) -> dict[Cell, set[tuple[int, int]]]:
    """Cell -> the (map, scenario) pairs with an obstacle on it, read from the written
    ``muexact-grid/1`` document, so this oracle shares nothing with ``GridProblem``'s own index."""
    acc: dict[Cell, set[tuple[int, int]]] = {}
    for i, m in enumerate(grid_to_json(problem)["maps"]):
        for j, s in enumerate(m["scenarios"]):
            for cells in s["obstacles"]:
                for x, y in cells:
                    acc.setdefault((x, y), set()).add((i, j))
    return acc


def bfs(problem: GridProblem, allowed: frozenset[tuple[int, int]],
        cs: dict[Cell, set[tuple[int, int]]]) -> dict[Cell, Cell | None]:
    """Parents of the cells reachable from the start over free cells whose scenarios all lie in
    ``allowed`` (single-cell footprint, 4-connected moves)."""

    def ok(c: Cell) -> bool:
        return (0 <= c[0] < problem.width and 0 <= c[1] < problem.height
                and c not in problem.static and cs.get(c, set()) <= allowed)

    if not ok(problem.start):
        return {}
    par: dict[Cell, Cell | None] = {problem.start: None}
    q = deque([problem.start])
    while q:
        x, y = q.popleft()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (x + dx, y + dy)
            if n not in par and ok(n):
                par[n] = (x, y)
                q.append(n)
    return par


def walk_to(par: dict[Cell, Cell | None], c: Cell) -> list[Cell]:
    out: list[Cell] = []
    cur: Cell | None = c
    while cur is not None:
        out.append(cur)
        cur = par[cur]
    return out[::-1]


def feasible_path(problem: GridProblem) -> list[Cell] | None:
    """A legal path with risk <= p_max, found by exhaustive search, or None if none exists."""
    assert problem.footprint == ((0, 0),)
    cs = cell_scenarios(problem)
    for allowed in maximal_allowed_sets(problem):
        par = bfs(problem, allowed, cs)
        for g in problem.goal:
            if g in par:
                return walk_to(par, g)
    return None


def wandering_path(problem: GridProblem, allowed: frozenset[tuple[int, int]],
                   rng: random.Random) -> list[Cell] | None:
    """A path that visits every cell reachable inside ``allowed`` (a DFS tour, going back and
    forth in random order) before walking to the goal: the worst case for a decoder."""
    par = bfs(problem, allowed, cell_scenarios(problem))
    goal = next((g for g in problem.goal if g in par), None)
    if goal is None:
        return None
    seen = {problem.start}
    tour = [problem.start]
    stack = [(problem.start, iter(rng.sample(MOVES4, 4)))]
    while stack:  # iterative DFS: walk into every new cell and back out of it
        c, it = stack[-1]
        step = next(it, None)
        if step is None:
            stack.pop()
            if stack:
                tour.append(stack[-1][0])
            continue
        n = (c[0] + step[0], c[1] + step[1])
        if n in par and n not in seen:
            seen.add(n)
            tour.append(n)
            stack.append((n, iter(rng.sample(MOVES4, 4))))
    return tour + walk_to(par, goal)[1:]


# ------------------------------------------------------------------ random formulas
@st.composite
def formulas(draw: st.DrawFn, max_vars: int = 8) -> CNF:
    """Random CNF with clause counts from none through the 3-SAT phase transition and beyond."""
    n = draw(st.integers(1, max_vars))
    ratio = draw(st.sampled_from([0, 1, 2, 3, 4, 4.3, 5, 6, 8]))
    m = draw(st.integers(max(0, int(ratio * n) - 2), int(ratio * n) + 2))
    lit = st.integers(1, n).flatmap(lambda v: st.sampled_from((v, -v)))
    length = st.sampled_from([1, 2, 3, 3, 3, 3, 3, 4])
    clauses = [tuple(draw(st.lists(lit, min_size=k, max_size=k))) for k in
               draw(st.lists(length, min_size=m, max_size=m))]
    if draw(st.integers(0, 24)) == 0:
        clauses.insert(draw(st.integers(0, len(clauses))), ())
    return CNF(n, tuple(clauses))


@pytest.mark.slow
@settings(max_examples=45, deadline=None)
@given(formulas(), st.randoms(use_true_random=False))
def test_satisfiable_iff_feasible(cnf: CNF, rng: random.Random) -> None:
    problem = reduce_cnf(cnf)
    model = sat_model(cnf)
    path = feasible_path(problem)
    assert (model is not None) == (path is not None)
    if path is not None:
        ev = evaluate_path(problem, path)
        assert ev.legal and ev.p_coll is not None and ev.p_coll <= problem.p_max
        a = path_to_assignment(problem, path)
        assert is_model(cnf, a.values)
        # a path that wanders over everything it may touch still decodes to a model
        allowed = rng.choice(maximal_allowed_sets(problem))
        tour = wandering_path(problem, allowed, rng)
        if tour is not None:
            ev = evaluate_path(problem, tour)
            assert ev.legal and ev.p_coll is not None and ev.p_coll <= problem.p_max
            assert is_model(cnf, path_to_assignment(problem, tour).values)


@settings(max_examples=30, deadline=None)
@given(formulas(max_vars=7))
def test_every_assignment_maps_or_is_refused(cnf: CNF) -> None:
    problem = reduce_cnf(cnf)
    for values in itertools.product((False, True), repeat=cnf.num_vars):
        if is_model(cnf, values):
            sol = witness_solution(problem, values)
            report = check_solution(problem, sol)
            assert report.valid, report.claims
            assert report.p_coll == problem.p_max  # exactly one scenario per map is hit
            assert path_to_assignment(problem, sol.path).values == values
        else:
            with pytest.raises(ParameterError, match="falsifies clause"):
                assignment_to_path(problem, values)


@settings(max_examples=40, deadline=None)
@given(formulas())
def test_shape_and_uncertainty(cnf: CNF) -> None:
    problem = reduce_cnf(cnf)
    n = cnf.num_vars
    distinct = [set(c) for c in cnf.clauses]
    total = sum(len(c) for c in distinct)
    assert (problem.width, problem.height) == (1 + 6 * n + 2 * cnf.num_clauses + 2 * total, 3)
    assert problem.p_max == 1 - Fraction(1, 2**n)
    assert problem.footprint == ((0, 0),)
    assert len(problem.maps) == n
    for v, m in enumerate(problem.maps, start=1):
        assert [s.p for s in m.scenarios] == [Fraction(1, 2)] * 2
        assert [s.name for s in m.scenarios] == [f"x{v}", f"-x{v}"]
        for s, lit in zip(m.scenarios, (v, -v), strict=True):
            assert all(len(o.cells) == 1 for o in s.obstacles)
            assert len(s.obstacles) == 1 + sum(lit in c for c in distinct)
    cells = [c for m in problem.maps for s in m.scenarios for o in s.obstacles for c in o.cells]
    assert len(cells) == len(set(cells))  # every opening belongs to exactly one scenario
    assert not set(cells) & problem.static


# ------------------------------------------------------------------ the documented corner cases
def test_paper_example() -> None:
    cnf = CNF(3, ((1, -2, -3), (-1, -2, 3)))
    problem = reduce_cnf(cnf)
    assert (problem.width, problem.height, problem.p_max) == (35, 3, Fraction(7, 8))
    models = {vals for vals in itertools.product((False, True), repeat=3) if is_model(cnf, vals)}
    assert len(models) == 6
    for vals in models:
        assert path_to_assignment(problem, assignment_to_path(problem, vals)).values == vals
    path = feasible_path(problem)
    assert path is not None and path_to_assignment(problem, path).values in models


def test_empty_clause_is_infeasible() -> None:
    problem = reduce_cnf(CNF(2, ((1, 2), ())))
    assert feasible_path(problem) is None
    with pytest.raises(ParameterError, match="falsifies clause 2"):
        assignment_to_path(problem, [True, True])


def test_no_clauses_and_no_variables() -> None:
    problem = reduce_cnf(CNF(2, ()))
    assert (problem.width, problem.height) == (13, 3)
    for vals in itertools.product((False, True), repeat=2):
        assert path_to_assignment(problem, assignment_to_path(problem, vals)).values == vals
    empty = reduce_cnf(CNF(0, ()))
    assert (empty.width, empty.height, empty.p_max) == (1, 3, 0)
    assert assignment_to_path(empty, []) == ((0, 1),)
    assert path_to_assignment(empty, [(0, 1)]).dimacs() == "v 0"
    assert feasible_path(reduce_cnf(CNF(0, ((),)))) is None


def test_repeated_literal_and_tautology() -> None:
    rep = reduce_cnf(CNF(2, ((1, 1, -2, 1),)))
    assert rep.width == reduce_cnf(CNF(2, ((1, -2),))).width
    assert len(rep.maps[0].scenarios[0].obstacles) == 2  # once in the gadget, once in the clause
    taut = reduce_cnf(CNF(1, ((1, -1),)))
    assert [len(s.obstacles) for s in taut.maps[0].scenarios] == [2, 2]
    for vals in ((False,), (True,)):
        sol = witness_solution(taut, vals)
        assert check_solution(taut, sol).valid
        assert path_to_assignment(taut, sol.path).values == vals


def test_unused_variable_still_has_a_map() -> None:
    problem = reduce_cnf(CNF(3, ((1,),)))
    assert len(problem.maps) == 3
    assert [len(s.obstacles) for s in problem.maps[2].scenarios] == [1, 1]
    path = assignment_to_path(problem, [1, -2, 3])
    assert path_to_assignment(problem, path).dimacs() == "v 1 -2 3 0"


def test_hitting_both_literals_is_refused() -> None:
    problem = reduce_cnf(CNF(1, ((1,),)))
    path = list(assignment_to_path(problem, [True]))
    k = path.index((2, 2))  # just above the x1 opening of the variable gadget
    detour = [(3, 2), (4, 2), (4, 1), (4, 2), (3, 2), (2, 2)]  # dip into the -x1 opening
    bad = path[: k + 1] + detour + path[k + 1:]
    d = decode_path(problem, bad)
    assert not d.ok and d.p_coll == 1 and "p_coll 1 > p_max 1/2" in (d.reason or "")
    with pytest.raises(PathError, match="p_max"):
        path_to_assignment(problem, bad)
    assert "illegal" in (decode_path(problem, path[:-1]).reason or "")


def test_assignment_forms() -> None:
    problem = reduce_cnf(CNF(2, ((1, -2),)))
    p1 = assignment_to_path(problem, Assignment((True, True)))
    assert p1 == assignment_to_path(problem, [True, True]) == assignment_to_path(problem, [1, 2])
    with pytest.raises(ParameterError, match="both values"):
        assignment_to_path(problem, [1, -1, 2])
    with pytest.raises(ParameterError, match="assigns 1 variables"):
        assignment_to_path(problem, [True])
    with pytest.raises(InputError, match="not a reduced instance"):
        assignment_to_path(demo_grid(), [True])
    with pytest.raises(ParameterError):
        reduce_cnf([[1, 2]])  # type: ignore[arg-type]


def test_round_trip_through_json_and_tampering() -> None:
    cnf = CNF(3, ((1, -2, -3), (-1, -2, 3)))
    problem = reduce_cnf(cnf)
    doc = json.loads(jsonio.dumps(grid_to_json(problem)))
    assert doc["reduction"]["variables"] == 3
    assert doc["reduction"]["maps"][1] == {"variable": 2, "scenarios": [2, -2]}
    assert doc["reduction"]["clauses"] == [[1, -2, -3], [-1, -2, 3]]
    loaded = parse_grid(doc)
    assert reduction_info(loaded).cnf == cnf
    path = assignment_to_path(loaded, [True, True, True])
    assert path_to_assignment(loaded, path).values == (True, True, True)
    doc = copy.deepcopy(doc)  # parse_grid keeps nested objects of the document it read
    doc["reduction"]["clauses"][0] = [-1, 2, 3]  # a recorded formula the path does not satisfy
    d = decode_path(parse_grid(doc), assignment_to_path(loaded, [True, False, False]))
    assert not d.ok and d.falsified_clause == 0 and "falsifies clause 1" in (d.reason or "")
    for key, value, msg in (("kind", "other", "kind"), ("variables", "3", "variables"),
                            ("maps", [], "maps"), ("clauses", [[9]], "beyond")):
        bad = json.loads(jsonio.dumps(grid_to_json(problem)))
        bad["reduction"][key] = value
        with pytest.raises(InputError, match=msg):
            reduction_info(loads_grid(json.dumps(bad)))


# ------------------------------------------------------------------ SATLIB
def satlib(folder: str) -> list[Path]:
    return sorted((SATLIB / folder).glob("*.cnf"),
                  key=lambda p: int(re.findall(r"\d+", p.stem)[-1]))


@pytest.mark.slow
def test_uf20_all_reduce_to_feasible_checked_instances() -> None:
    files = satlib("uf20-91")
    assert len(files) == 100 and files[0].name == "uf20-01.cnf"
    for f in files:
        cnf = load_dimacs(f)
        problem = reduce_cnf(cnf)
        model = sat_model(cnf)
        assert model is not None
        sol = witness_solution(problem, model)
        report = check_solution(problem, sol)
        assert report.valid, (f, report.claims)
        decoded = path_to_assignment(problem, sol.path)
        assert decoded == Assignment.from_model(model, 20)


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "muexact", *args], capture_output=True,
                          text=True, timeout=120)


def test_cli_reduce_check_decode(tmp_path: Path) -> None:
    for f in satlib("uf20-91")[:3]:
        inst = tmp_path / f"{f.stem}.json"
        r = run_cli("reduce", str(f), "-o", str(inst))
        assert r.returncode == 0 and "849 x 3 grid" in r.stdout, r.stderr
        problem = load_grid(inst)
        model = sat_model(reduction_info(problem).cnf)
        assert model is not None
        sol = tmp_path / f"{f.stem}.sol.json"
        jsonio.write_text(sol, jsonio.dumps(witness_solution(problem, model).to_json()))
        r = run_cli("check", str(inst), str(sol))
        assert r.returncode == 0 and r.stdout.rstrip().endswith("valid"), r.stdout
        r = run_cli("decode", str(inst), str(sol))
        assert r.returncode == 0
        assert r.stdout == Assignment.from_model(model, 20).dimacs() + "\n"


def test_cli_decode_failures(tmp_path: Path) -> None:
    problem = reduce_cnf(CNF(1, ((1,),)))
    inst = tmp_path / "inst.json"
    dump_grid(problem, inst)
    good = list(assignment_to_path(problem, [True]))

    def sol(path: list[Cell] | None, name: str) -> str:
        p = tmp_path / name
        jsonio.write_text(p, jsonio.dumps(Solution("feasible", path=None if path is None
                                                   else tuple(path)).to_json()))
        return str(p)

    r = run_cli("decode", str(inst), sol(good, "good.json"))
    assert (r.returncode, r.stdout) == (0, "v 1 0\n")
    r = run_cli("decode", str(inst), sol(good[:-1], "short.json"))
    assert r.returncode == 1 and "not a goal" in r.stderr
    k = good.index((2, 2))
    risky = good[: k + 1] + [(3, 2), (4, 2), (4, 1), (4, 2), (3, 2), (2, 2)] + good[k + 1:]
    r = run_cli("decode", str(inst), sol(risky, "risky.json"))
    assert r.returncode == 1 and "p_coll 1 > p_max 1/2" in r.stderr
    r = run_cli("decode", str(inst), sol(None, "nopath.json"))
    assert r.returncode == 1 and "no path" in r.stderr
    doc = copy.deepcopy(grid_to_json(problem))  # grid_to_json shares the problem's extra
    doc["reduction"]["clauses"] = [[-1]]
    tampered = tmp_path / "tampered.json"
    jsonio.write_text(tampered, jsonio.dumps(doc))
    r = run_cli("decode", str(tampered), sol(good, "good.json"))
    assert r.returncode == 1 and "falsifies clause 1" in r.stderr
    other = tmp_path / "demo.json"
    dump_grid(demo_grid(), other)
    for args in ((str(other), sol(good, "good.json")), (str(inst), str(tmp_path / "none.json"))):
        r = run_cli("decode", *args)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_cli_reduce_render_and_protection(tmp_path: Path) -> None:
    cnf = tmp_path / "ex.cnf"
    cnf.write_text("c paper example\np cnf 3 1\n1 -2 -3 0\n-1 -2 3 0\n")
    inst, pic = tmp_path / "ex.json", tmp_path / "ex.png"
    r = run_cli("reduce", str(cnf), "-o", str(inst), "--render", str(pic))
    assert r.returncode == 0, r.stderr
    assert "warning" in r.stderr and "declares 1 clauses" in r.stderr
    assert pic.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert load_grid(inst).width == 35
    before = cnf.read_text()
    r = run_cli("reduce", str(cnf), "-o", str(cnf))
    assert r.returncode == 2 and "overwrite" in r.stderr and cnf.read_text() == before
    r = run_cli("reduce", str(cnf), "-o", str(inst), "--render", str(tmp_path / "x.jpg"))
    assert r.returncode == 2 and ".svg or .png" in r.stderr


def test_demo_section(tmp_path: Path) -> None:
    from reductions.demo import section

    lines: list[str] = []
    assert section(tmp_path, lines.append) == 0
    text = "".join(lines)
    assert "35 x 3 grid" in text and "p_coll = 7/8: valid" in text and "v 1 -2 3 0" in text
    problem = load_grid(tmp_path / "reduction-example.json")
    assert path_to_assignment(problem, assignment_to_path(problem, [1, -2, 3])).dimacs() == \
        "v 1 -2 3 0"
    assert (tmp_path / "reduction-example.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_reduce_at_the_variable_limit_round_trips(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """At the DIMACS limit of 10 000 variables, p_max = 1 - (1/2)^10000 has 3011 digits below the
    bar: written and read back exactly, and shown briefly."""
    from muexact.cli import main
    from reductions.dimacs import MAX_VARIABLES

    n = MAX_VARIABLES
    lines = [f"p cnf {n} {n}"] + [f"{v if v % 3 else -v} 0" for v in range(1, n + 1)]
    (tmp_path / "f.cnf").write_text("\n".join(lines) + "\n")
    assert main(["reduce", str(tmp_path / "f.cnf"), "-o", str(tmp_path / "f.json")]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and len(out) < 300
    assert f"({len(str(2**n))} digits below the bar)" in out
    prob = load_grid(tmp_path / "f.json")
    assert prob.p_max == 1 - Fraction(1, 2**n)
    assert (prob.width, prob.height, len(prob.maps)) == (1 + 6 * n + 2 * n + 2 * n, 3, n)
    assert all(s.p == Fraction(1, 2) for m in prob.maps[:50] for s in m.scenarios)


def test_a_formula_too_wide_for_the_grid_is_refused_before_any_work() -> None:
    """2 000 clauses of 250 distinct literals each (within the DIMACS limits of clauses and
    variables) make a 1 005 801 x 3 grid: wider than MAX_SIDE (10^6) though below MAX_CELLS
    (2^24); the side limit alone must refuse it, naming both limits."""
    from muexact.errors import InputError
    from muexact.exact.grid import MAX_CELLS, MAX_SIDE
    from reductions.sat_to_grid import predicted_size

    long_clause = tuple(range(1, 251))
    cnf = CNF(300, tuple(long_clause for _ in range(2_000)))
    w, h = predicted_size(cnf)
    assert w > MAX_SIDE and w * h < MAX_CELLS
    with pytest.raises(InputError, match="above the grid limits"):
        reduce_cnf(cnf)
