"""``check`` decides an uncertified ``optimal: true`` by recomputing the optimum within a budget."""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction as F
from pathlib import Path

import pytest

from muexact import check_solution
from muexact.cli import main
from muexact.exact.examples import demo_grid
from muexact.exact.grid import GridObstacle, GridProblem, evaluate_path
from muexact.exact.gridio import dump_grid
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
from muexact.model import Map, Scenario


def _uncertified(objective: str, detour: bool):  # type: ignore[no-untyped-def]
    prob = demo_grid()
    sol = solve(prob, objective)
    path = list(sol.path or ())
    if detour:  # one step back and forth: the same hit set, two moves more
        path = [path[0], path[1], path[0], *path[1:]]
    ev = evaluate_path(prob, path)
    assert ev.legal
    return prob, dataclasses.replace(sol, path=tuple(path), cost=ev.cost, p_coll=ev.p_coll,
                                     certificate=None, optimal=True)


def test_false_min_cost_claim_fails() -> None:
    prob, sol = _uncertified("min-cost", detour=True)
    report = check_solution(prob, sol)
    assert not report.valid
    bad = [c for c in report.claims if not c.holds]
    assert bad and bad[0].claim.startswith("optimality (min-cost)")
    assert "optimum 10" in bad[0].detail


def test_true_claims_hold_without_a_certificate() -> None:
    for objective in ("min-cost", "min-risk"):
        prob, sol = _uncertified(objective, detour=False)
        report = check_solution(prob, sol)
        assert report.valid and len(report.notes) == 1 and "recomputed" in report.notes[0]
        assert any(c.claim.startswith(f"optimality ({objective})") and c.holds
                   for c in report.claims)


def test_false_min_risk_claim_fails() -> None:
    # the short way crosses a door blocked with probability 1/2, the long way is safe
    door = Map((Scenario(F(1, 2), (GridObstacle({(1, 0)}),)), Scenario(F(1, 2))))
    prob = GridProblem(width=3, height=2, start=(0, 0), goal=((2, 0),), maps=(door,),
                       p_max=F(1))
    short = Solution(status="feasible", objective="min-risk", path=((0, 0), (1, 0), (2, 0)),
                     p_coll=F(1, 2), cost=2, optimal=True)
    report = check_solution(prob, short)
    assert not report.valid
    assert any(c.claim.startswith("optimality (min-risk)") and not c.holds and "optimum 0"
               in c.detail for c in report.claims)
    safe = dataclasses.replace(short, path=((0, 0), (0, 1), (1, 1), (2, 1), (2, 0)),
                               p_coll=F(0), cost=4)
    assert check_solution(prob, safe).valid


def test_budget_zero_leaves_the_claim_unverified(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    prob, sol = _uncertified("min-cost", detour=True)
    report = check_solution(prob, sol, budget=0)
    assert not report.valid and not report.verified and report.status == "unverified: budget"
    assert [c.claim for c in report.unverified] == ["optimality (min-cost) holds"]
    assert all(c.holds for c in report.claims)  # nothing failed: undecided, not false
    inst, out = tmp_path / "g.json", tmp_path / "s.json"
    dump_grid(prob, inst)
    out.write_text(json.dumps(sol.to_json()))
    assert main(["check", str(inst), str(out), "--budget", "0"]) == 1
    text = capsys.readouterr().out
    assert "UNVERIFIED optimality (min-cost) holds" in text
    assert text.splitlines()[-1] == "UNVERIFIED: budget"
    assert main(["check", str(inst), str(out), "--budget", "0", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert (doc["valid"], doc["verified"], doc["status"]) == (False, False, "unverified: budget")
    assert doc["unverified"][0]["claim"] == "optimality (min-cost) holds"
    assert main(["check", str(inst), str(out)]) == 1
    text = capsys.readouterr().out
    assert "FAIL optimality (min-cost)" in text and text.splitlines()[-1] == "INVALID"
    assert main(["check", str(inst), str(out), "--budget", "-1"]) == 2


def _tiny_door(p_door: F) -> tuple[GridProblem, Solution]:
    """The short way crosses a door blocked with probability ``p_door``; the long way is safe.
    The short path claimed min-risk optimal: false by ``p_door`` (the optimum is 0)."""
    door = Map((Scenario(p_door, (GridObstacle({(1, 0)}),)), Scenario(1 - p_door)))
    prob = GridProblem(width=3, height=2, start=(0, 0), goal=((2, 0),), maps=(door,),
                       p_max=F(1))
    return prob, Solution(status="feasible", objective="min-risk", path=((0, 0), (1, 0), (2, 0)),
                          p_coll=p_door, cost=2, optimal=True)


def test_a_claim_off_by_1e30_never_reads_valid(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 21, item 10: at --budget 0 the false claim was 'valid (with a note)'."""
    prob, sol = _tiny_door(F(1, 10**30))
    zero = check_solution(prob, sol, budget=0)
    assert (zero.valid, zero.status) == (False, "unverified: budget")
    full = check_solution(prob, sol)
    assert (full.valid, full.status) == (False, "invalid")
    inst, out = tmp_path / "g.json", tmp_path / "s.json"
    dump_grid(prob, inst)
    out.write_text(json.dumps(sol.to_json()))
    for flags, code, last in (([], 1, "INVALID"), (["--budget", "0"], 1, "UNVERIFIED: budget")):
        assert main(["check", str(inst), str(out), *flags]) == code
        assert capsys.readouterr().out.splitlines()[-1] == last
    # a true claim is unverified at 0 too (not valid), and valid once recomputed
    safe = dataclasses.replace(sol, path=((0, 0), (0, 1), (1, 1), (2, 1), (2, 0)),
                               p_coll=F(0), cost=4)
    assert check_solution(prob, safe, budget=0).status == "unverified: budget"
    assert check_solution(prob, safe).status == "valid"


def test_optimal_means_nothing_for_the_feasible_objective() -> None:
    prob, sol = _tiny_door(F(1, 10**30))
    feas = dataclasses.replace(sol, objective="feasible")
    report = check_solution(prob, feas, budget=0)
    assert report.status == "valid" and any("means nothing" in n for n in report.notes)
