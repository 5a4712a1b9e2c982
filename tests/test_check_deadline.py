"""``check``'s budget bounds all its work: a long proof past the deadline is *unverified*.

The proofs are inflated by construction (redundant lemmas, each a copy of a certificate clause,
before the solver's own proof), so they are valid: a check with time decides them valid, one
without time must say "unverified", never "valid" and never "invalid".
"""

from __future__ import annotations

import base64
import copy
import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import pytest

from muexact import check_solution
from muexact.cli import main
from muexact.exact.grid import GridProblem
from muexact.exact.gridio import dump_grid
from muexact.exact.rup import CLOCK_EVERY, Clock, OutOfTime, check_refutation
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
from reductions import CNF, reduce_cnf

#: more redundant steps than one slice of work (each costs at least two units)
STEPS = CLOCK_EVERY // 2 + 2000


def _code(lit: int) -> bytes:
    n, out = 2 * abs(lit) + (lit < 0), bytearray()
    while True:
        low, n = n & 0x7F, n >> 7
        out.append(low | (0x80 if n else 0))
        if not n:
            return bytes(out)


@pytest.fixture(scope="module")
def long_proof() -> tuple[GridProblem, Solution]:
    """An infeasible answer whose (valid) binary proof has STEPS redundant lemmas in front."""
    prob = reduce_cnf(CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))))
    sol = solve(prob, "feasible", "sat")
    assert sol.status == "infeasible" and sol.certificate is not None
    cert: dict[str, Any] = copy.deepcopy(sol.certificate)
    clauses = [c["lits"] for c in cert["clauses"]]
    extra = b"".join(b"a" + b"".join(map(_code, clauses[k % len(clauses)])) + b"\x00"
                     for k in range(STEPS))
    raw = base64.b64decode(cert["proof"]["base64"])
    cert["proof"] = {"format": "drup-binary", "base64": base64.b64encode(extra + raw).decode()}
    return prob, dataclasses.replace(sol, certificate=cert)


def test_a_long_valid_proof_is_unverified_without_time(
    long_proof: tuple[GridProblem, Solution],
) -> None:
    prob, sol = long_proof
    report = check_solution(prob, sol, budget=0)
    assert (report.valid, report.verified, report.status) == (False, False, "unverified: budget")
    assert [c.claim for c in report.unverified] == ["infeasibility is certified"]
    assert "within the budget" in report.unverified[0].detail
    assert all(c.holds for c in report.claims)
    done = check_solution(prob, sol, budget=600)
    assert done.status == "valid" and done.valid
    assert any(f"{STEPS}" in n or "lemmas checked" in n for n in done.notes)


def test_a_failed_part_wins_over_the_deadline(long_proof: tuple[GridProblem, Solution]) -> None:
    """A risk clause that fails (its stated p_coll is wrong) is decided before the proof runs
    out of time: the answer is invalid, not unverified."""
    prob, sol = long_proof
    assert sol.certificate is not None
    bad = copy.deepcopy(sol.certificate)
    risky = next(k for k, c in enumerate(bad["clauses"]) if c["kind"] == "risk")
    bad["clauses"][risky]["p_coll"] = "0"  # hitting scenarios of probability 1/2 has p_coll > 0
    report = check_solution(prob, dataclasses.replace(sol, certificate=bad), budget=0)
    assert report.status == "invalid" and not report.unverified
    assert any(not c.holds and "risk" in c.claim for c in report.claims)


def test_check_command_reports_unverified(long_proof: tuple[GridProblem, Solution],
                                          tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    prob, sol = long_proof
    inst, out = tmp_path / "g.json", tmp_path / "s.json"
    dump_grid(prob, inst)
    out.write_text(json.dumps(sol.to_json()))
    assert main(["check", str(inst), str(out), "--budget", "0", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert (doc["valid"], doc["verified"], doc["status"]) == (False, False, "unverified: budget")
    assert doc["unverified"][0]["claim"] == "infeasibility is certified"
    assert main(["check", str(inst), str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "valid"


def test_the_rup_checker_stops_at_its_deadline() -> None:
    cnf = [[1, 2], [-1, 2], [1, -2], [-1, -2]]
    proof = ["1 2 0"] * STEPS + ["1 0", "0"]
    assert check_refutation(cnf, proof, clock=Clock(None)).valid
    assert check_refutation(cnf, proof, clock=Clock(time.monotonic() + 600)).valid
    with pytest.raises(OutOfTime):
        check_refutation(cnf, proof, clock=Clock(time.monotonic() - 1))
    # a proof within one slice is decided even past the deadline (a small certificate)
    assert check_refutation(cnf, ["1 0", "0"], clock=Clock(time.monotonic() - 1)).valid
