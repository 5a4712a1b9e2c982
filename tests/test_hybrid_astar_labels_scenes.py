"""Hybrid A* with risk labels on our checker: its hit sets, the 3-SAT scenes, the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pysat.solvers import Solver

from muexact.cli import main
from muexact.planning import plan
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.planners.hybrid_astar import hybrid_astar
from muexact.planning.planners.hybrid_astar_labels import hybrid_astar_labels
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table
from reductions import CNF
from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene

#: test settings fine enough for the reduced scenes' narrow margin below p_max (the paper's
#: SPRT, 250 samples at most, accepts a path at the witness risk 0.23 < p_max 0.264 in 0.3 % of
#: tests: docs/ground-truth.md)
FINE = {"pool": 4000, "max_samples": 4000, "max_iterations": 200_000,
        "planner_options": {"labels_per_cell": 64}}
#: enough for 1-2 variables (a wider margin), and quicker to set up
COARSER = {**FINE, "pool": 2000, "max_samples": 2000}


def _checker(engine: str, seed: int = 2) -> ChanceConstraintChecker:
    scene = builtin_scene("MG-SU")
    rng = np.random.default_rng(seed)
    return ChanceConstraintChecker(scene, WorldPool(scene, 200, rng),
                                   decision_table("sprt", 0.1), rng=rng, mode="endpoints",
                                   engine=engine)


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_hit_set_is_every_world_the_path_hits(engine: str) -> None:
    c = _checker(engine)
    hybrid_astar_labels(c, 40)
    pool = c.pool
    every = np.arange(pool.size)
    for node in c.nodes[:: max(1, len(c.nodes) // 25)]:
        hit = np.zeros(pool.size, dtype=bool)
        i = node.index
        while i >= 0:  # the independent answer: every segment of the path against every world
            hit |= pool.collides(c.segment(i), every)
            i = c.nodes[i].parent
        assert c.hit_set(node) == sum(1 << int(w) for w in np.flatnonzero(hit))


def test_hit_sets_change_no_answer_of_the_checker() -> None:
    plain, filled = _checker("compiled"), _checker("compiled")
    many = filled.extend_many

    def extend_and_fill(node, ks):
        kids = many(node, ks)
        for kid in kids:
            if kid is not None:
                filled.hit_set(kid)
        return kids

    filled.extend_many = extend_and_fill  # type: ignore[method-assign]
    a, b = hybrid_astar(plain, 300, loop="python"), hybrid_astar(filled, 300, loop="python")
    assert (a.solved, a.iterations) == (b.solved, b.iterations)
    assert [(n.parent, n.primitive) for n in plain.nodes] == \
        [(n.parent, n.primitive) for n in filled.nodes]
    assert plain.samples == filled.samples and filled.checks > plain.checks


def _sat(cnf: CNF) -> bool:
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return bool(s.solve())


def _is_model(cnf: CNF, literals: list[int]) -> bool:
    with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return bool(s.solve(assumptions=literals))


def _plan_reduced(cnf: CNF, settings: dict = FINE) -> tuple[bool, object]:
    reduced = reduce_cnf_to_scene(cnf)
    r = plan(reduced.scene, planner="hybrid-astar-labels", seed=0, **settings)
    if not r.solved:
        return False, r
    assert r.certified_safe
    decoding = decode_scene_path(reduced, np.asarray(r.poses))
    assert decoding.ok, decoding.reason
    assert _is_model(cnf, list(decoding.assignment.literals()))
    return True, r


def test_reduced_scenes_a_model_and_none() -> None:
    solved, _ = _plan_reduced(CNF(2, ((1, -2), (-1,))), COARSER)
    assert solved
    solved, r = _plan_reduced(CNF(1, ((1,), (-1,))), COARSER)
    assert not solved and r.gate_tries == 0  # type: ignore[attr-defined]


def _cnfs() -> st.SearchStrategy[CNF]:
    lit = st.integers(1, 3).flatmap(lambda v: st.sampled_from([v, -v]))
    clause = st.lists(lit, min_size=1, max_size=3).map(tuple)
    return st.lists(clause, min_size=1, max_size=5).map(lambda cs: CNF(3, tuple(cs)))


@pytest.mark.slow
@settings(max_examples=8, deadline=None)
@given(_cnfs())
def test_reduced_scenes_solved_iff_satisfiable(cnf: CNF) -> None:
    solved, _ = _plan_reduced(cnf)
    assert solved == _sat(cnf)


@pytest.mark.slow
def test_plan_and_decode_on_the_command_line(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    cnf = tmp_path / "f.cnf"
    cnf.write_text("p cnf 3 2\n1 -2 -3 0\n-1 -2 3 0\n")
    scene, poses = tmp_path / "s.json", tmp_path / "p.json"
    assert main(["reduce", str(cnf), "--scene", "-o", str(scene)]) == 0
    rc = main(["plan", str(scene), "--planner", "hybrid-astar-labels", "--pool", "4000",
               "--max-samples", "4000", "--max-iterations", "200000", "-o", str(poses),
               "--json"])
    capsys.readouterr()
    assert rc == 0 and poses.exists()
    assert main(["decode", str(scene), str(poses)]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    literals = [int(v) for v in line.split()[1:-1]]
    assert _is_model(CNF(3, ((1, -2, -3), (-1, -2, 3))), literals)


def test_the_planner_on_a_builtin_problem(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["plan", "MG-SU", "--p-max", "0.1", "--mode", "endpoints", "--planner",
               "hybrid-astar-labels", "--seed", "1", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["planner"] == "hybrid-astar-labels" and doc["solved"] is True
    assert doc["certified_safe"] is True
