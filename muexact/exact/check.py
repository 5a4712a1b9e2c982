"""An independent checker of the claims a solution makes about a grid problem.

It trusts nothing the solver says: the path is replayed move by move, ``p_coll`` and the cost are
recomputed exactly, and certificates are verified by ``muexact.exact.certificate`` (which in
turn uses only flood fills, exact arithmetic and a RUP proof checker).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from muexact.exact import certificate
from muexact.exact.claims import Claim
from muexact.exact.grid import GridProblem, evaluate_path
from muexact.exact.solution import Solution
from muexact.jsonio import brief
from muexact.rationals import fraction_to_str


@dataclass(frozen=True)
class CheckReport:
    """The checker's verdict: ``valid`` when every claim holds."""

    valid: bool
    p_coll: Fraction | None
    cost: int | None
    claims: tuple[Claim, ...]
    notes: tuple[str, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """``{"valid", "p_coll", "cost", "claims": [{"claim", "holds"}...], "notes"}``."""
        return {
            "valid": self.valid,
            "p_coll": None if self.p_coll is None else fraction_to_str(self.p_coll),
            "cost": self.cost,
            "claims": [
                {"claim": c.claim, "holds": c.holds, **({"detail": c.detail} if c.detail else {})}
                for c in self.claims
            ],
            "notes": list(self.notes),
        }


#: default seconds ``check_solution`` spends recomputing an uncertified optimum
DEFAULT_BUDGET = 10.0


def _recomputed_optimum(problem: GridProblem, solution: Solution, p_coll: Fraction, cost: int,
                        budget: float) -> Claim | None:
    """Decide an uncertified ``optimal: true`` by solving the instance again (exactly, within
    ``budget`` seconds); None when the budget runs out first."""
    if budget <= 0 or solution.objective not in ("min-cost", "min-risk"):
        return None
    from muexact.exact.solvers import solve

    ref = solve(problem, solution.objective, "auto", time_limit=budget, certify=False)
    if ref.status != "feasible" or not ref.optimal:
        return None  # unknown within the budget (the answer's own path rules out infeasible)
    name = f"optimality ({solution.objective}) holds (optimum recomputed)"
    if solution.objective == "min-cost":
        ok = cost == ref.cost
        return Claim(name, ok, "" if ok else f"the path has {cost} moves, the optimum {ref.cost}")
    ok = p_coll == ref.p_coll
    return Claim(name, ok, "" if ok else f"the path has p_coll {fraction_to_str(p_coll)}, the "
                                         f"optimum {fraction_to_str(ref.p_coll or 0)}")


def check_solution(problem: GridProblem, solution: Solution, *,
                   budget: float = DEFAULT_BUDGET) -> CheckReport:
    """Check every claim of ``solution`` against ``problem``; see ``docs/formats.md``.

    An ``optimal: true`` without a certificate is decided by recomputing the optimum with an
    exact solver for at most ``budget`` seconds; only when that runs out is it left as a note.
    """
    claims: list[Claim] = []
    notes: list[str] = []
    p_coll = None
    cost = None
    if solution.path is not None:
        ev = evaluate_path(problem, solution.path)
        claims.append(Claim("path is legal", ev.legal, ev.reason or ""))
        if ev.legal:
            p_coll, cost = ev.p_coll, ev.cost
            if solution.p_coll is not None:
                same = solution.p_coll == p_coll
                claims.append(Claim(
                    "stated p_coll equals the recomputed one", same,
                    "" if same else f"stated {brief(solution.p_coll)}, recomputed {brief(p_coll)}",
                ))
            if solution.cost is not None:
                claims.append(Claim(
                    "stated cost equals the recomputed one", solution.cost == cost,
                    "" if solution.cost == cost else f"stated {solution.cost}, recomputed {cost}",
                ))
    if solution.status == "feasible":
        if solution.path is None:
            claims.append(Claim("a feasible answer carries a path", False, "path is null"))
        elif p_coll is not None and solution.objective in ("feasible", "min-cost"):
            ok = p_coll <= problem.p_max
            why = "" if ok else f"p_coll {brief(p_coll)} > p_max {brief(problem.p_max)}"
            claims.append(Claim("p_coll <= p_max", ok, why))
    elif solution.status == "infeasible":
        if solution.path is not None:
            claims.append(Claim("an infeasible answer carries no path", False, "a path is given"))
    if solution.certificate is not None:
        cert_claims, cert_notes = certificate.verify(problem, solution)
        claims.extend(cert_claims)
        notes.extend(cert_notes)
    elif solution.status == "infeasible":
        claims.append(Claim("infeasibility is certified", False, "no certificate given"))
    if (solution.optimal and p_coll is not None and cost is not None
            and solution.status == "feasible"
            and not any(c.claim.startswith("optimality") for c in claims)):
        decided = _recomputed_optimum(problem, solution, p_coll, cost, budget)
        if decided is not None:
            claims.append(decided)
            if decided.holds:
                notes.append(f"optimality ({solution.objective}) is not certified by the "
                             "solution; the optimum recomputed by check agrees")
    if solution.optimal and not any(c.claim.startswith("optimality") for c in claims):
        notes.append(f"optimality ({solution.objective}) is claimed but not certified")
    valid = all(c.holds for c in claims)
    return CheckReport(valid, p_coll, cost, tuple(claims), tuple(notes))
