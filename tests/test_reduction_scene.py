"""The 3-SAT -> scene reduction: verdicts against python-sat, witnesses certified exactly, every
route through the doors decoded (or refused) as its literal choices say, the command line."""

from __future__ import annotations

import itertools
import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pysat.solvers import Solver

from muexact.cli import main
from muexact.planning.check.certify import certify_path
from reductions import CNF
from reductions.sat_to_scene import (
    decode_scene_path,
    reduce_cnf_to_scene,
    scene_probabilities,
    scene_route,
    scene_witness,
)


def _sat(cnf: CNF) -> list[int] | None:
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return s.get_model() if s.solve() else None


def _confirms(cnf: CNF, literals: tuple[int, ...]) -> bool:
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return bool(s.solve(assumptions=list(literals)))


@st.composite
def formulas(draw: st.DrawFn) -> CNF:
    n = draw(st.integers(1, 3))
    lit = st.integers(1, n).flatmap(lambda v: st.sampled_from([v, -v]))
    clauses = draw(st.lists(st.lists(lit, min_size=1, max_size=3), max_size=4))
    return CNF(n, tuple(tuple(c) for c in clauses))  # unit clauses, repeats, tautologies


def _route_risk(reduced, lanes) -> Fraction:
    """Eqs. (1)-(2) from the literals a route's doors stand for (the combinatorial oracle)."""
    q = reduced.probabilities.q
    chosen = {dict(s.doors)[t] for s, t in zip(reduced.strips, lanes, strict=True)}
    safe = Fraction(1)
    for v in range(1, reduced.cnf.num_vars + 1):
        safe *= 1 - q * ((v in chosen) + (-v in chosen))
    return 1 - safe


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), st.randoms(use_true_random=False))
def test_routes_decode_exactly_when_consistent(cnf: CNF, rnd) -> None:
    reduced = reduce_cnf_to_scene(cnf)
    scene = reduced.scene
    model = _sat(cnf)
    if model is not None:
        w = scene_witness(reduced, model)
        r = certify_path(scene, w, mode="swept", mc_samples=10)
        assert r.exact and r.exact_lower == r.exact_upper == reduced.probabilities.witness
        assert r.exact_upper <= scene.p_max
        d = decode_scene_path(reduced, w)
        assert d.ok and d.assignment is not None and _confirms(cnf, d.assignment.literals())
    choices = [[t for t, _ in s.doors] for s in reduced.strips]
    assert all(choices) == all(cnf.clauses)  # an empty clause is a solid wall: no route at all
    for _ in range(2 if all(choices) else 0):
        lanes = [rnd.choice(c) for c in choices]
        chosen = {dict(s.doors)[t] for s, t in zip(reduced.strips, lanes, strict=True)}
        consistent = not any(-lit in chosen for lit in chosen)
        d = decode_scene_path(reduced, scene_route(reduced, lanes))
        assert d.p_coll == _route_risk(reduced, lanes)
        assert d.ok == consistent
        assert (d.p_coll <= scene.p_max) == consistent
        if consistent:
            assert model is not None and _confirms(cnf, d.assignment.literals())


def test_unsatisfiable_formula_every_route_is_refused() -> None:
    cnf = CNF(2, ((1, 2), (-1, 2), (1, -2), (-1, -2)))
    assert _sat(cnf) is None
    reduced = reduce_cnf_to_scene(cnf)
    pr = reduced.probabilities
    for lanes in itertools.product(*[[t for t, _ in s.doors] for s in reduced.strips]):
        d = decode_scene_path(reduced, scene_route(reduced, list(lanes)))
        assert not d.ok and d.p_coll is not None and d.p_coll >= pr.nonwitness > reduced.scene.p_max


@pytest.mark.parametrize("n", range(1, 11))
def test_probabilities_stay_in_the_tests_range(n: int) -> None:
    pr = scene_probabilities(n)
    assert pr.witness < pr.p_max < pr.nonwitness and pr.p_max < Fraction(3, 10)
    q = Fraction(1, 4 * max(n, 2))
    assert pr.witness == 1 - (1 - q) ** n
    assert pr.nonwitness == 1 - (1 - 2 * q) * (1 - q) ** (n - 1)


def test_a_path_that_stops_short_or_scrapes_a_wall_is_refused() -> None:
    reduced = reduce_cnf_to_scene(CNF(2, ((1, -2),)))
    w = scene_witness(reduced, [1, 2])
    assert "goal box" in (decode_scene_path(reduced, w[:-4]).reason or "")
    bent = w.copy()
    bent[1:, 1] += 0.5  # drives into the static part of the first wall
    assert "illegal" in (decode_scene_path(reduced, bent).reason or "")
    assert "start" in (decode_scene_path(reduced, w[1:]).reason or "")


def test_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cnf, scene, poses = tmp_path / "f.cnf", tmp_path / "s.json", tmp_path / "w.json"
    cnf.write_text("p cnf 3 2\n1 -2 -3 0\n-1 -2 3 0\n")
    model, bad = tmp_path / "m.txt", tmp_path / "bad.txt"
    model.write_text("v 1 -2 3 0\n")
    bad.write_text("v 1 2 -3 0\n")
    assert main(["reduce", str(cnf), "--scene", "-o", str(scene)]) == 0
    doc = json.loads(scene.read_text())
    assert doc["format"] == "muexact-scene/1" and doc["extra"]["reduction"]["variables"] == 3
    assert all(o["cov_diag"] == [0, 0, 0] for m in doc["maps"] for s in m["scenarios"]
               for o in s["obstacles"])
    assert main(["witness", str(scene), str(model), "-o", str(poses)]) == 0
    pdoc = json.loads(poses.read_text())
    assert pdoc["mode"] == "swept" and pdoc["poses"][0] == doc["start"]
    capsys.readouterr()
    assert main(["certify", str(scene), str(poses), "--json", "--mc-samples", "10"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert Fraction(out["exact_upper"]) <= Fraction(doc["p_max"])
    assert main(["decode", str(scene), str(poses)]) == 0
    assert capsys.readouterr().out == "v 1 -2 3 0\n"
    assert main(["witness", str(scene), str(bad), "-o", str(tmp_path / "x.json")]) == 2
    assert "falsifies clause 2" in capsys.readouterr().err
    pdoc["poses"] = pdoc["poses"][:-5]
    short = tmp_path / "short.json"
    short.write_text(json.dumps(pdoc))
    assert main(["decode", str(scene), str(short)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "goal box" in err
    # the grid reduction has the same two maps
    grid, sol = tmp_path / "g.json", tmp_path / "g.sol.json"
    assert main(["reduce", str(cnf), "-o", str(grid)]) == 0
    assert main(["witness", str(grid), str(model), "-o", str(sol)]) == 0
    capsys.readouterr()
    assert main(["decode", str(grid), str(sol)]) == 0
    assert capsys.readouterr().out == "v 1 -2 3 0\n"
    # an edited scene is refused as bad input
    doc["static"] = doc["static"][1:]
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    assert main(["decode", str(edited), str(poses)]) == 2


def test_every_path_hits_each_wall() -> None:
    # the walls span the region: the sweep of the witness meets every strip's x-range
    reduced = reduce_cnf_to_scene(CNF(2, ((1, 2), (-2,))))
    x0, y0, x1, y1 = reduced.scene.region
    for s in reduced.strips:
        pieces = [p for p in reduced.scene.static if p[0][0] == s.x0]
        door_h = sum(1 for _ in s.doors) * 0.9
        wall_h = sum(p[2][1] - p[0][1] for p in pieces)
        assert np.isclose(wall_h + door_h, y1 - y0)


def test_command_line_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cnf, scene, pic = tmp_path / "f.cnf", tmp_path / "s.json", tmp_path / "s.png"
    cnf.write_text("p cnf 2 1\n1 2 0\n")
    assert main(["reduce", str(cnf), "--scene", "-o", str(scene), "--render", str(pic)]) == 0
    assert pic.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plain = tmp_path / "plain.json"
    doc = json.loads(scene.read_text())
    del doc["extra"]
    plain.write_text(json.dumps(doc))
    model = tmp_path / "m.txt"
    model.write_text("c a comment\ns SATISFIABLE\nv -1 2 0\n")
    out = str(tmp_path / "o.json")
    for argv in (["witness", str(plain), str(model), "-o", out],
                 ["witness", str(scene), str(tmp_path / "none.txt"), "-o", out],
                 ["witness", str(scene), str(cnf), "-o", out],
                 ["witness", str(scene), str(model), "-o", str(scene)],
                 ["decode", str(plain), str(scene)],
                 ["decode", str(scene), str(cnf)]):
        capsys.readouterr()
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
    assert json.loads(scene.read_text())["extra"]["reduction"]["variables"] == 2  # not overwritten
    assert main(["witness", str(scene), str(model), "-o", str(tmp_path / "w.json")]) == 0
    capsys.readouterr()
    assert main(["decode", str(scene), str(tmp_path / "w.json")]) == 0
    assert capsys.readouterr().out == "v -1 2 0\n"
