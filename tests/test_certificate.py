"""Certificates: valid ones pass ``check_solution``; tampered or malformed ones fail it."""

from __future__ import annotations

import base64
import copy
import dataclasses
from fractions import Fraction as F
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from pysat.solvers import Solver
from test_solvers import grids

from muexact import check_solution
from muexact.exact.examples import demo_grid
from muexact.exact.grid import GridProblem
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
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


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(grids())
def test_tampering_random_infeasible_certificates(problem: GridProblem) -> None:
    sol = solve(problem, "feasible", "sat")
    assume(sol.status == "infeasible")  # only infeasible answers carry a certificate to tamper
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


# ----------------------------------------------------------- tiny tampered certificates (issue 9)
def _text_steps(cert: dict[str, Any]) -> list[str]:
    """The certificate's binary proof written as DRUP text steps (decoded independently)."""
    raw = base64.b64decode(cert["proof"]["base64"])
    steps = []
    for chunk in raw.split(b"\x00")[:-1]:
        lits, value, shift = [], 0, 0
        for byte in chunk[1:]:
            value |= (byte & 0x7F) << shift
            shift += 7
            if not byte & 0x80:
                lits.append(-(value >> 1) if value & 1 else value >> 1)
                value = shift = 0
        steps.append(("d " if chunk[:1] == b"d" else "") + " ".join(map(str, [*lits, 0])))
    return steps


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        low, n = n & 0x7F, n >> 7
        out.append(low | (0x80 if n else 0))
        if not n:
            return bytes(out)


def test_text_proof_decoded_from_the_binary_one_is_valid(
    unsat: tuple[GridProblem, Solution],
) -> None:
    prob, sol = unsat
    assert sol.certificate is not None
    good = copy.deepcopy(sol.certificate)
    good["proof"] = {"format": "drup", "steps": _text_steps(sol.certificate)}
    assert _valid(prob, _with_cert(sol, good))


@pytest.mark.parametrize("first", [
    "300000000 0",                     # the issue's 7 GB step
    "-300000000 1 0",
    "9" * 5000 + " 0",                 # longer than Python's int() accepts
    "NEXT 0",                          # one above the certificate's variables
])
def test_a_literal_beyond_the_certificate_variables_makes_the_proof_invalid(
    unsat: tuple[GridProblem, Solution], first: str
) -> None:
    prob, sol = unsat
    assert sol.certificate is not None
    nv = len(sol.certificate["variables"])
    assert nv == 4  # two maps of two scenarios
    bad = copy.deepcopy(sol.certificate)
    first = first.replace("NEXT", str(nv + 1))
    bad["proof"] = {"format": "drup", "steps": [first, *_text_steps(sol.certificate)]}
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid
    rup = next(c for c in report.claims if c.claim.startswith("the DRUP proof"))
    assert not rup.holds and f"beyond the {nv} variables" in rup.detail
    assert len(rup.detail) < 200  # a 5000-digit literal is not echoed


@pytest.mark.parametrize("lit", [5, 300_000_000, 2**61])
def test_a_binary_literal_beyond_the_variables_makes_the_proof_invalid(
    unsat: tuple[GridProblem, Solution], lit: int
) -> None:
    prob, sol = unsat
    cert = sol.certificate
    assert cert is not None
    raw = base64.b64decode(cert["proof"]["base64"])
    bad = copy.deepcopy(cert)
    bad["proof"]["base64"] = base64.b64encode(b"a" + _varint(2 * lit) + b"\x00" + raw).decode()
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid
    assert any("beyond the 4 variables" in c.detail for c in report.claims if not c.holds)


def test_an_endless_binary_literal_is_refused(unsat: tuple[GridProblem, Solution]) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    bad["proof"]["base64"] = base64.b64encode(b"a" + b"\xff" * 200_000 + b"\x01\x00").decode()
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid and not report.claims[0].holds  # not a binary DRUP proof


@pytest.mark.parametrize("steps", [
    ["-0 0", "0"], ["0 0"], ["d 0", "0"], ["1_0 0", "0"], ["+1 0", "0"], ["1e3 0", "0"],
    [[True, 2]], [[1.5]], [{"a": 1}], [[[1]]], [None], ["\u0661 0", "0"],
])
def test_weird_proof_steps_fail_without_crashing(
    unsat: tuple[GridProblem, Solution], steps: list[Any]
) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    bad["proof"] = {"format": "drup", "steps": steps}
    assert not _valid(prob, _with_cert(sol, bad))


@pytest.mark.parametrize("stated", ["1e999999999", "1e-999999999", "1/0", "9" * 300_000, "-1",
                                    "0", "1e10000"])
def test_absurd_stated_risk_is_refused_quickly(
    unsat: tuple[GridProblem, Solution], stated: str
) -> None:
    prob, sol = unsat
    bad = copy.deepcopy(sol.certificate)
    assert bad is not None
    risk = next(c for c in bad["clauses"] if c["kind"] == "risk")
    risk["p_coll"] = stated
    report = check_solution(prob, _with_cert(sol, bad))
    assert not report.valid
    failed = [c for c in report.claims if not c.holds]
    assert any("recomputed" in c.detail for c in failed)
    assert all(len(c.detail) < 300 for c in failed)


def _cli_check(tmp_path: Any, prob: GridProblem, sol_doc: dict[str, Any] | str,
               capsys: Any) -> tuple[int, str, str]:
    from muexact import jsonio
    from muexact.cli import main
    from muexact.exact.gridio import dump_grid

    inst, out = tmp_path / "inst.json", tmp_path / "sol.json"
    dump_grid(prob, inst)
    out.write_text(sol_doc if isinstance(sol_doc, str) else jsonio.dumps(sol_doc))
    code = main(["check", str(inst), str(out)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_check_command_on_tampered_certificates(
    unsat: tuple[GridProblem, Solution], tmp_path: Any, capsys: Any
) -> None:
    prob, sol = unsat
    doc = sol.to_json()
    code, out, err = _cli_check(tmp_path, prob, doc, capsys)
    assert (code, err) == (0, "") and out.endswith("valid\n")
    for edit in (
        lambda d: next(c for c in d["certificate"]["clauses"] if c["kind"] == "risk").update(
            p_coll="1e999999999"),
        lambda d: d["certificate"].update(proof={"format": "drup", "steps": ["300000000 0"]}),
        lambda d: d["certificate"].update(proof={"format": "drup", "steps": ["-1" * 3000 + " 0"]}),
    ):
        bad = copy.deepcopy(doc)
        edit(bad)
        code, out, err = _cli_check(tmp_path, prob, bad, capsys)
        assert (code, err) == (1, "") and out.endswith("INVALID\n")
    # unreadable, not a false claim: a JSON integer literal beyond the limit is exit 2, one line
    text = jsonio_dumps_with_long_literal(doc)
    code, out, err = _cli_check(tmp_path, prob, text, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "digits" in err


def jsonio_dumps_with_long_literal(doc: dict[str, Any]) -> str:
    """``doc`` as JSON with a 5000-digit integer literal as a proof literal."""
    from muexact import jsonio

    bad = copy.deepcopy(doc)
    bad["certificate"]["proof"] = {"format": "drup", "steps": [["@"], "0"]}
    return jsonio.dumps(bad).replace('["@"]', "[" + "7" * 5000 + "]")
