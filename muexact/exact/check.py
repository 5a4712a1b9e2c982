"""An independent checker of the claims a solution makes about a grid problem.

It trusts nothing the solver says: the path is replayed move by move, ``p_coll`` and the cost are
recomputed exactly, and certificates are verified by ``muexact.exact.certificate`` (which in
turn uses only flood fills, exact arithmetic and a RUP proof checker).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from muexact.exact import certificate
from muexact.exact.claims import Claim
from muexact.exact.grid import GridProblem, evaluate_path
from muexact.exact.rup import Clock
from muexact.exact.solution import Solution
from muexact.jsonio import brief
from muexact.rationals import fraction_to_str

#: ``CheckReport.status`` values: every claim holds; a claim fails; none fails but some claim
#: was not decided within the budget (it must not read as verified)
STATUSES = ("valid", "invalid", "unverified: budget")


@dataclass(frozen=True)
class CheckReport:
    """The checker's verdict: ``valid`` when every claim was decided and holds.

    ``unverified`` lists the claims left undecided when the budget ran out (each with the
    reason); with any of them and no failed claim, ``status`` is ``"unverified: budget"`` and
    ``valid`` is False: a claim not verified never reads as verified.
    """

    valid: bool
    p_coll: Fraction | None
    cost: int | None
    claims: tuple[Claim, ...]
    notes: tuple[str, ...] = ()
    unverified: tuple[Claim, ...] = ()

    @property
    def verified(self) -> bool:
        """Whether every claim was decided (held or failed) within the budget."""
        return not self.unverified

    @property
    def status(self) -> str:
        """One of :data:`STATUSES`: a failed claim wins over an undecided one."""
        if not all(c.holds for c in self.claims):
            return "invalid"
        return "valid" if self.verified else "unverified: budget"

    def to_json(self) -> dict[str, Any]:
        """``{"valid", "verified", "status", "p_coll", "cost", "claims": [{"claim", "holds"}...],
        "unverified": [{"claim", "reason"}...], "notes"}``."""
        return {
            "valid": self.valid,
            "verified": self.verified,
            "status": self.status,
            "p_coll": None if self.p_coll is None else fraction_to_str(self.p_coll),
            "cost": self.cost,
            "claims": [
                {"claim": c.claim, "holds": c.holds, **({"detail": c.detail} if c.detail else {})}
                for c in self.claims
            ],
            "unverified": [{"claim": c.claim, "reason": c.detail} for c in self.unverified],
            "notes": list(self.notes),
        }


#: default seconds ``check_solution`` may spend in all (certificates, recomputed optima)
DEFAULT_BUDGET = 10.0


def _recomputed_optimum(problem: GridProblem, solution: Solution, p_coll: Fraction, cost: int,
                        deadline: float) -> Claim | None:
    """Decide an uncertified ``optimal: true`` by solving the instance again (exactly, until
    ``deadline``, a ``time.monotonic()`` instant); None when the time runs out first."""
    left = deadline - time.monotonic()
    if left <= 0 or solution.objective not in ("min-cost", "min-risk"):
        return None
    from muexact.exact.solvers import solve

    ref = solve(problem, solution.objective, "auto", time_limit=left, certify=False)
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

    ``budget`` (seconds) bounds all the work beyond replaying the path: checking a certificate
    and, for an ``optimal: true`` without one, recomputing the optimum with an exact solver. A
    claim not decided when it runs out is reported ``unverified`` (status
    ``"unverified: budget"``, not valid); the clock is read every slice of work
    (:data:`muexact.exact.rup.CLOCK_EVERY` units), so a small certificate is decided even at 0.
    """
    deadline = time.monotonic() + max(0.0, budget)
    claims: list[Claim] = []
    notes: list[str] = []
    unverified: list[Claim] = []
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
        verdict = certificate.verify_within(problem, solution, Clock(deadline))
        claims.extend(verdict.claims)
        notes.extend(verdict.notes)
        unverified.extend(verdict.unverified)
    elif solution.status == "infeasible":
        claims.append(Claim("infeasibility is certified", False, "no certificate given"))

    def decided(prefix: str) -> bool:
        return any(c.claim.startswith(prefix) for c in (*claims, *unverified))

    optimality = f"optimality ({solution.objective})"
    if solution.optimal and solution.objective == "feasible":
        notes.append("optimal: true means nothing for the objective feasible (any path within "
                     "p_max is optimal); not checked")
    elif (solution.optimal and p_coll is not None and cost is not None
            and solution.status == "feasible" and not decided("optimality")):
        found = _recomputed_optimum(problem, solution, p_coll, cost, deadline)
        if found is not None:
            claims.append(found)
            if found.holds:
                notes.append(f"{optimality} is not certified by the solution; the optimum "
                             "recomputed by check agrees")
        else:
            unverified.append(Claim(f"{optimality} holds", False,
                                    f"not certified, and the optimum was not recomputed within "
                                    f"the budget of {budget:g} s"))
    elif solution.optimal and solution.status == "feasible" and not decided("optimality"):
        unverified.append(Claim(f"{optimality} holds", False,
                                "claimed for an answer without a legal path"))
    elif solution.optimal and not decided("optimality"):
        notes.append(f"optimal: true means nothing for an {solution.status} answer; not checked")
    valid = all(c.holds for c in claims) and not unverified
    return CheckReport(valid, p_coll, cost, tuple(claims), tuple(notes), tuple(unverified))
