"""``muexact suite``: certified instance folders whose answers an independent solver confirms."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from muexact.cli import main
from muexact.exact.check import check_solution
from muexact.exact.gridio import load_grid
from muexact.exact.solution import load_solution
from muexact.exact.solvers import solve
from muexact.oracle.suite import TOP, budget_for, load_suite


def _suite(tmp_path: Path, *extra: str) -> tuple[Path, dict]:
    out = tmp_path / "suite"
    assert main(["suite", "--out", str(out), "--count", "6", "--seed", "3", *extra]) == 0
    return out, json.loads((out / "answers.json").read_text())


def test_answers_agree_with_the_brute_force_solver_and_the_proofs_check(tmp_path: Path) -> None:
    out, doc = _suite(tmp_path)
    assert doc["format"] == "muexact-suite/1"
    entries = doc["instances"]
    assert len(entries) == 6
    feasible = sum(e["feasible"] for e in entries)
    assert 2 <= feasible <= 4  # at least a third of each
    assert {e["kind"] for e in entries} == {"random", "reduced"}
    for e in entries:
        prob = load_grid(out / e["file"])
        assert str(prob.p_max) == e["p_max"]
        if e["kind"] == "random":  # small enough for the reference solver
            cost = solve(prob, "min-cost", "brute")
            risk = solve(prob, "min-risk", "brute")
            assert (cost.status == "feasible") == e["feasible"]
            assert cost.cost == e["min_cost"]
            assert (None if risk.p_coll is None else str(risk.p_coll)) == e["min_risk"]
        for obj, name in e["solutions"].items():
            sol = load_solution(out / name)
            assert sol.objective == obj
            assert check_solution(prob, sol, budget=0).valid
            if sol.status == "infeasible" or sol.optimal:
                assert sol.certificate is not None


def test_a_suite_is_reproducible_and_loads(tmp_path: Path) -> None:
    out, doc = _suite(tmp_path)
    again = tmp_path / "again"
    assert main(["suite", "--out", str(again), "--count", "6", "--seed", "3"]) == 0
    assert (again / "answers.json").read_text() == (out / "answers.json").read_text()
    insts = load_suite(out)
    assert [i.answers.feasible for i in insts] == [e["feasible"] for e in doc["instances"]]


def test_one_budget_for_all(tmp_path: Path) -> None:
    _, doc = _suite(tmp_path, "--p-max", "0.3", "--kinds", "random")
    assert {e["p_max"] for e in doc["instances"]} == {"3/10"}
    assert {e["kind"] for e in doc["instances"]} == {"random"}


def test_a_non_empty_folder_is_refused_without_force(tmp_path: Path, capsys) -> None:
    out = tmp_path / "suite"
    out.mkdir()
    (out / "mine.txt").write_text("user data")
    assert main(["suite", "--out", str(out), "--count", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--force" in err
    assert main(["suite", "--out", str(out), "--count", "2", "--force"]) == 0
    assert (out / "mine.txt").read_text() == "user data"


def test_bad_options_are_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    for bad in (["--kinds", "random,weird"], ["--p-max", "1.5"], ["--p-max", "x"],
                ["--count", "0"], ["--max-side", "2"]):
        assert main(["suite", "--out", str(tmp_path / "s"), *bad]) == 2
        assert capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "s").exists()


@given(st.fractions(min_value=0, max_value=1, max_denominator=1000))
def test_the_budget_rule_meets_its_targets(min_risk: Fraction) -> None:
    for target in ("tight", "loose"):
        p = budget_for(min_risk, target)
        if p is not None:
            assert min_risk <= p <= TOP and p > 0
    p = budget_for(min_risk, "infeasible")
    if p is not None:
        assert 0 < p < min_risk
    if 0 < min_risk <= TOP:
        assert budget_for(min_risk, "tight") is not None
        assert budget_for(min_risk, "infeasible") is not None
