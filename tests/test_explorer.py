"""The teaching explorer (``muexact explain``) without a browser: the numbers it embeds against
oracles written here (clause truth from the formula, risk by enumerating worlds), and the page's
promises (self-contained, the documented attributes, bad input). tests/test_explorer_browser.py
clicks the same pages in chromium."""

from __future__ import annotations

import itertools
import json
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from muexact.exact.grid import GridProblem
from reductions import CNF, assignment_to_path, reduce_cnf
from reductions.explorer import MAX_FULL_VARS, grid_explorer
from reductions.explorer_page import demo_section, explain_page

FORMULAS = [
    CNF(3, ((1, -2, -3), (-1, -2, 3))),  # the paper's example
    CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))),  # unsatisfiable
    CNF(3, ((2,), (-1, -1, 3), (1, -1))),  # unit clause, repeated literal, tautology
    CNF(2, ()),  # no clauses
    CNF(1, ((1,), (-1,))),  # unsatisfiable, units
]


def world_risk(problem: GridProblem, cells: list[tuple[int, int]]) -> Fraction:
    """p_coll by brute force over the worlds: each map draws one scenario; the path collides
    when it visits a cell of a drawn scenario's obstacle (the definition, not Eqs. (1)-(2))."""
    visited = set(cells)
    total = Fraction(0)
    for world in itertools.product(*(range(len(m.scenarios)) for m in problem.maps)):
        weight = Fraction(1)
        hit = False
        for m, j in zip(problem.maps, world, strict=True):
            s = m.scenarios[j]
            weight *= s.p
            hit = hit or any(c in visited for o in s.obstacles for c in o.cells)
        total += weight if hit else 0
    return total


def truth(cnf: CNF, values: tuple[bool, ...]) -> tuple[bool, ...]:
    return tuple(any(values[abs(lit) - 1] == (lit > 0) for lit in c) for c in cnf.clauses)


def page_data(text: str) -> dict:
    m = re.search(r'<script type="application/json" id="explorer-data">(.*?)</script>', text,
                  re.S)
    assert m
    return json.loads(m.group(1).replace("<\\/", "</"))


@pytest.mark.parametrize("cnf", FORMULAS, ids=lambda c: f"{c.num_vars}v{c.num_clauses}c")
def test_every_state_against_the_oracles(cnf: CNF) -> None:
    problem = reduce_cnf(cnf)
    ex = grid_explorer(cnf)
    assert ex.complete and len(ex.states) == 2 ** cnf.num_vars
    keys = set()
    for s in ex.states:
        values = tuple(ch == "1" for ch in s.key)
        keys.add(s.key)
        assert s.clauses == truth(cnf, values)
        cells = [(int(x), int(y)) for k in s.segments for x, y in ex.segments[k]]
        model = all(s.clauses)
        if model:
            assert cells == list(assignment_to_path(problem, values))
            assert all(values[abs(lit) - 1] == (lit > 0) for lit in s.doors)
            assert s.decoded == "v " + " ".join(
                str(v if b else -v) for v, b in enumerate(values, 1)) + " 0"
        else:
            assert s.decoded.startswith("none: ")
        assert s.p_coll == world_risk(problem, cells)
        assert s.p_safe == 1 - s.p_coll
        assert s.safe == (s.p_coll <= problem.p_max) == model  # the reduction's iff
    assert len(keys) == len(ex.states)


def test_the_eq2_terms_name_the_hit_scenarios() -> None:
    cnf = FORMULAS[0]
    ex = grid_explorer(cnf)
    s = next(s for s in ex.states if s.key == "110")  # falsifies c2: hits x1 and ¬x1
    t = ex.terms[(0, s.masks[0])]
    assert t.hit == ("x1", "¬x1") and t.p_map == 1 and s.p_coll == 1
    assert ex.terms[(1, s.masks[1])].hit == ("x2",)


def test_an_empty_clause_has_no_path() -> None:
    ex = grid_explorer(CNF(1, ((1,), ())))
    assert ex.no_path and "c2" in ex.no_path
    assert all(s.p_coll is None and not s.safe and s.decoded.startswith("none") and not s.segments
               for s in ex.states)


def test_larger_formulas_carry_a_documented_subset() -> None:
    n = MAX_FULL_VARS + 1
    cnf = CNF(n, tuple((v, -(v % n + 1)) for v in range(1, n + 1)))  # models: all equal
    ex = grid_explorer(cnf)
    assert not ex.complete
    keys = {s.key for s in ex.states}
    assert "0" * n in keys and "1" * n in keys  # both models, found by python-sat
    assert all("0" * k + "1" + "0" * (n - k - 1) in keys for k in range(n))
    assert len(keys) == n + 2
    text = explain_page(cnf)
    assert "not carried" in text and f"{n + 2} of the 2^{n} assignments" in text


@pytest.mark.parametrize("scene", [False, True], ids=["grid", "scene"])
def test_the_page_is_self_contained_and_carries_the_contract(scene: bool) -> None:
    cnf = FORMULAS[0]
    text = explain_page(cnf, scene=scene)
    # nothing to fetch: no links, sources, imports or remote urls (the SVG namespace is a name)
    assert not re.search(r"\bsrc\s*=", text)
    assert set(re.findall(r'\bhref\s*=\s*"([^"]*)"', text)) <= {"#fp"}  # inside the page
    assert len(re.findall(r"\bhref\s*=", text)) == text.count('href="#fp"')
    assert "@import" not in text and "<link" not in text
    assert set(re.findall(r"https?://[^\"' )]+", text)) <= {"http://www.w3.org/2000/svg"}
    assert set(re.findall(r"url\(([^)]*)\)", text)) <= {f"#neg{v}" for v in (1, 2, 3)}
    for v in (1, 2, 3):
        assert len(re.findall(rf'\sdata-var="{v}"', text)) == 1
    for j in (1, 2):
        assert len(re.findall(rf'\sdata-clause="{j}"', text)) == 1
    for role in ("p-coll", "verdict", "decoded", "path"):
        assert len(re.findall(rf'\sdata-role="{role}"', text)) == 1
    data = page_data(text)
    assert len(data["states"]) == 8
    risk = "7/8" if not scene else "397/1728"
    assert data["states"]["101"][1] == risk and data["states"]["101"][6] == "v 1 -2 3 0"


def test_scene_states_against_the_combinatorial_risk() -> None:
    from muexact.planning.check.certify import certify_path
    from reductions.explorer_scene import scene_explorer
    from reductions.sat_to_scene import scene_witness

    cnf = CNF(2, ((1, 2), (-1, -2), (1, -2)))  # one model: x1 = 1, x2 = 0
    ex, reduced, _ = scene_explorer(cnf)
    q = reduced.probabilities.q
    for s in ex.states:
        values = tuple(ch == "1" for ch in s.key)
        assert s.clauses == truth(cnf, values)
        # the risk from the doors taken, by counting: a variable with both literals hit has 2q
        mass = [sum(q for lit in set(s.doors) if abs(lit) == v) for v in (1, 2)]
        assert s.p_coll == 1 - (1 - mass[0]) * (1 - mass[1])
        assert s.safe == all(s.clauses) == (s.p_coll <= reduced.scene.p_max)
        if all(s.clauses):
            r = certify_path(reduced.scene, scene_witness(reduced, values), mc_samples=10)
            assert r.exact_upper == s.p_coll and s.decoded == "v 1 -2 0"
        else:
            assert s.decoded.startswith("none: ")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "muexact", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_writes_the_page_and_refuses_bad_input(tmp_path: Path) -> None:
    f = tmp_path / "f.cnf"
    f.write_text("p cnf 3 3\n1 -2 -3 0\n-1 -2 3 0\n")  # one clause fewer than declared
    page = tmp_path / "f.html"
    r = run("explain", str(f), "-o", str(page))
    assert r.returncode == 0, r.stderr
    assert "all 8 assignments" in r.stdout and "warning" in r.stderr
    assert page_data(page.read_text())["states"]["000"][6] == "v -1 -2 -3 0"
    bad = tmp_path / "bad.cnf"
    bad.write_text("p cnf 2 1\n1 3 0\n")
    big = tmp_path / "big.cnf"
    big.write_text("p cnf 300 0\n")
    for args in ((str(bad), "-o", str(tmp_path / "x.html")),
                 (str(tmp_path / "none.cnf"), "-o", str(tmp_path / "x.html")),
                 (str(big), "-o", str(tmp_path / "x.html")),
                 (str(f), "-o", str(f))):
        r = run("explain", *args)
        assert r.returncode == 2 and r.stdout == "", (args, r)
        assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith("muexact explain: "), r
    assert not (tmp_path / "x.html").exists()
    assert f.read_text().startswith("p cnf 3 3")
    r = run("explain", str(big), "--scene", "-o", str(tmp_path / "x.html"))
    assert r.returncode == 2 and "walls" in r.stderr and len(r.stderr.splitlines()) == 1


def test_demo_section_writes_the_explorer(tmp_path: Path) -> None:
    from muexact.commands import demo

    assert "reductions.explorer_page:demo_section" in demo.SECTIONS  # muexact demo runs it
    said: list[str] = []
    assert demo_section(tmp_path, said.append) == 0
    text = (tmp_path / "explorer.html").read_text()
    assert page_data(text)["states"]["101"][6] == "v 1 -2 3 0"
    assert "explorer.html" in "".join(said)
