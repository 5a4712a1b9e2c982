"""Certificates: valid ones pass ``check_solution``; tampered or malformed ones fail it."""

from __future__ import annotations

import base64
import copy
import dataclasses
from fractions import Fraction as F
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from pysat.solvers import Solver
from test_solvers import grids

from muexact import check_solution
from muexact.examples import demo_grid
from muexact.grid import GridProblem
from muexact.solution import Solution
from muexact.solvers import solve
from reductions import CNF, reduce_cnf

#: (x1 | x2)(x1 | -x2)(-x1 | x2)(-x1 | -x2): minimally unsatisfiable
MINIMAL_UNSAT = CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2)))


def _with_cert(sol: Solution, cert: Any) -> Solution:
    return dataclasses.replace(sol, certificate=cert)


def _valid(problem: GridProblem, sol: Solution) -> bool:
    return check_solution(problem, sol).valid


def _satisfiable(clauses: list[list[int]]) -> bool:
    with Solver(name="cadical195", bootstrap_with=clauses) as s:
        return bool(s.solve())


@pytest.fixture(scope="module")
def unsat() -> tuple[GridProblem, Solution]:
    prob = reduce_cnf(MINIMAL_UNSAT)
    sol = solve(prob, "feasible", "sat")
    assert sol.status == "infeasible" and _valid(prob, sol)
    return prob, sol


def test_removing_a_needed_clause_fails(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    cert = sol.certificate
    assert cert is not None
    needed = 0
    for k in range(len(cert["clauses"])):
        bad = copy.deepcopy(cert)
        del bad["clauses"][k]
        if _satisfiable([c["lits"] for c in bad["clauses"]]):
            needed += 1
            assert not _valid(prob, _with_cert(sol, bad)), k
    assert needed >= 4  # at least the four clause barriers


def test_changed_probability_fails(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    risk = next(c for c in bad["clauses"] if c["kind"] == "risk")
    risk["p_coll"] = "1/2"
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid
    assert any("recomputed" in c.detail for c in report.claims if not c.holds)


def test_risk_clause_that_is_not_too_risky_fails(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    risk = next(c for c in bad["clauses"] if c["kind"] == "risk")
    risk["lits"] = risk["lits"][:1]
    risk["p_coll"] = "1/2"  # consistent, but 1/2 <= p_max = 3/4
    assert not _valid(prob, _with_cert(sol, bad))


def test_reach_clause_with_an_escape_fails(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    reach = next(c for c in bad["clauses"] if c["kind"] == "reach" and len(c["lits"]) > 1)
    reach["lits"] = reach["lits"][:1]  # the other opening is an escape
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid
    assert any(c.claim.endswith("(flood fills)") and not c.holds for c in report.claims)


def test_bad_proofs_fail(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    for steps in (["0"], [], ["1 2 0", "0"], "not a list", [7], ["d 1 2 0", "0"]):
        bad = copy.deepcopy(sol.certificate)
        assert bad is not None
        bad["proof"] = {"format": "drup", "steps": steps}
        assert not _valid(prob, _with_cert(sol, bad)), steps
    cert = sol.certificate
    assert cert is not None and cert["proof"]["format"] == "drup-binary"
    raw = base64.b64decode(cert["proof"]["base64"])
    for data in (raw[:-1], raw[: len(raw) // 2], b"x" + raw, b""):
        bad = copy.deepcopy(cert)
        bad["proof"]["base64"] = base64.b64encode(data).decode()
        assert not _valid(prob, _with_cert(sol, bad))
    bad = copy.deepcopy(cert)
    bad["proof"]["base64"] = "not base64!"
    assert not _valid(prob, _with_cert(sol, bad))


@pytest.mark.parametrize("edit", [
    lambda c: c.update(format="other/1"),
    lambda c: c.update(claim="maybe"),
    lambda c: c["variables"].append([99, 0]),
    lambda c: c["variables"].append(c["variables"][0]),
    lambda c: c["clauses"].append({"kind": "reach", "lits": [-1]}),
    lambda c: c["clauses"].append({"kind": "risk", "lits": [1]}),
    lambda c: c["clauses"].append({"kind": "reach", "lits": [10_000]}),
    lambda c: c["clauses"].append({"kind": "magic", "lits": [1]}),
    lambda c: c.update(proof={"format": "lrat", "steps": []}),
])
def test_malformed_certificates_fail_without_crashing(
    unsat: tuple[GridProblem, Solution], edit: Any
) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    edit(bad)
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid


def test_certificate_for_another_claim_fails(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    feasible = solve(reduce_cnf(CNF(2, ((1, 2),))), "feasible", "sat")
    other = reduce_cnf(CNF(2, ((1, 2),)))
    assert not _valid(other, _with_cert(feasible, sol.certificate))


def test_min_risk_certificate_does_not_cover_a_worse_path() -> None:
    prob = demo_grid()
    sol = solve(prob, "min-risk", "sat")
    assert sol.optimal and _valid(prob, sol)
    # the lower door: legal, p_coll 1/2 > 1/10; the certificate proves nothing below 1/2
    lower = ((0, 0), (1, 0), (2, 0), (2, 1), (3, 1), (4, 1), (4, 2), (4, 3), (4, 4), (5, 4),
             (6, 4))
    worse = dataclasses.replace(sol, path=lower, p_coll=F(1, 2), cost=10)
    report = check_solution(prob, worse)
    assert report.claims[0].holds  # the path itself is fine
    assert not report.valid


def test_min_cost_certificate_does_not_cover_a_longer_path() -> None:
    prob = demo_grid()
    sol = solve(prob, "min-cost", "sat")
    assert sol.optimal and _valid(prob, sol) and sol.path is not None
    longer = ((0, 0), (1, 0), (0, 0), *sol.path[1:])
    worse = dataclasses.replace(sol, path=longer, cost=sol.cost + 2)  # type: ignore[operator]
    assert check_solution(prob, worse).claims[0].holds
    assert not _valid(prob, worse)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grids())
def test_tampering_random_infeasible_certificates(problem: GridProblem) -> None:
    sol = solve(problem, "feasible", "sat")
    if sol.status != "infeasible":
        return
    cert = sol.certificate
    assert cert is not None and _valid(problem, sol)
    for k in range(len(cert["clauses"])):
        bad = copy.deepcopy(cert)
        del bad["clauses"][k]
        if _satisfiable([c["lits"] for c in bad["clauses"]]):
            assert not _valid(problem, _with_cert(sol, bad))
    for k, c in enumerate(cert["clauses"]):
        if c["kind"] == "risk":
            bad = copy.deepcopy(cert)
            bad["clauses"][k]["p_coll"] = str(F(c["p_coll"]) / 2)
            assert not _valid(problem, _with_cert(sol, bad))
