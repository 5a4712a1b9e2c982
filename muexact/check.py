"""An independent checker of the claims a solution makes about a grid problem.

It trusts nothing the solver says: the path is replayed move by move, ``p_coll`` and the cost are
recomputed exactly, and certificates are verified by ``muexact.certificate`` (which in turn uses
only flood fills, exact arithmetic and a RUP proof checker).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from muexact.grid import GridProblem, evaluate_path
from muexact.solution import Solution


@dataclass(frozen=True)
class Claim:
    """One claim of a solution and whether it holds (``detail`` says why, when it does not)."""

    claim: str
    holds: bool
    detail: str = ""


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
            "p_coll": None if self.p_coll is None else str(self.p_coll),
            "cost": self.cost,
            "claims": [
                {"claim": c.claim, "holds": c.holds, **({"detail": c.detail} if c.detail else {})}
                for c in self.claims
            ],
            "notes": list(self.notes),
        }


def _certificate_claims(problem: GridProblem, solution: Solution) -> tuple[list[Claim], list[str]]:
    """Delegate certificate verification to ``muexact.certificate`` when that module exists."""
    try:
        from muexact import certificate
    except ImportError:
        missing = Claim("certificate is verified", False, "this muexact has no certificate checker")
        return [missing], []
    verified: tuple[list[Claim], list[str]] = certificate.verify(problem, solution)
    return verified


def check_solution(problem: GridProblem, solution: Solution) -> CheckReport:
    """Check every claim of ``solution`` against ``problem``; see ``docs/formats.md``."""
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
                    "" if same else f"stated {solution.p_coll}, recomputed {p_coll}",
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
            claims.append(Claim(
                "p_coll <= p_max", ok, "" if ok else f"p_coll {p_coll} > p_max {problem.p_max}"
            ))
    elif solution.status == "infeasible":
        if solution.path is not None:
            claims.append(Claim("an infeasible answer carries no path", False, "a path is given"))
    if solution.certificate is not None:
        cert_claims, cert_notes = _certificate_claims(problem, solution)
        claims.extend(cert_claims)
        notes.extend(cert_notes)
    elif solution.status == "infeasible":
        claims.append(Claim("infeasibility is certified", False, "no certificate given"))
    if solution.optimal and not any(c.claim.startswith("optimality") for c in claims):
        notes.append(f"optimality ({solution.objective}) is claimed but not certified")
    valid = all(c.holds for c in claims)
    return CheckReport(valid, p_coll, cost, tuple(claims), tuple(notes))
