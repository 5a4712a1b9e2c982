"""The ``brute`` method: every set of hit scenarios, each checked by a breadth-first search.

For a hit set ``H`` the placements whose scenarios lie in ``H`` form a graph; a shortest path in
it has cost ``d(H)`` and risk at most ``p_coll(H)``. The best path for any objective is a
shortest path of the best ``H``, so trying all ``2^n`` sets is exact. The reference for tiny
instances; it refuses more than :data:`MAX_SCENARIOS` scenarios.
"""

from __future__ import annotations

from fractions import Fraction

from muexact.errors import ParameterError
from muexact.exact.grid import GridProblem
from muexact.exact.solvers.common import Budget, Incumbent
from muexact.exact.solvers.graph import CellGraph
from muexact.exact.solvers.result import Answer

MAX_SCENARIOS = 20
#: Largest number of scenarios for which an infeasible verdict gets a certificate.
MAX_CERTIFIED = 12


def solve_brute(problem: GridProblem, objective: str, budget: Budget, inc: Incumbent) -> Answer:
    """Exhaustive search over hit sets (uncertified, but the reference the others are tested on).

    >>> from muexact.exact.examples import demo_grid
    >>> a = solve_brute(demo_grid(), "min-cost", Budget(), Incumbent())
    >>> a.status, a.cost, a.p_coll
    ('feasible', 10, Fraction(1, 10))
    """
    cg = CellGraph(problem, check=budget.check)
    scen = cg.scen
    if scen.n > MAX_SCENARIOS:
        raise ParameterError("method", f"brute handles at most {MAX_SCENARIOS} scenarios, "
                                       f"this problem has {scen.n}")
    best: tuple[object, ...] | None = None
    best_path = None
    for h in range(1 << scen.n):
        budget.tick()
        p_h = scen.p_coll(h)
        if objective != "min-risk" and p_h > problem.p_max:
            continue
        path = cg.shortest_path(h)
        if path is None:
            continue
        p: Fraction = scen.p_coll(cg.path_mask(path))
        key = (p, len(path)) if objective == "min-risk" else (len(path), p)
        if best is None or key < best:
            best, best_path = key, path
            inc.offer(cg.path_cells(best_path), p, objective)
            if objective == "feasible":
                break
    stats: dict[str, object] = {"hit_sets": budget.nodes, "certified": False}
    if best_path is None:
        cert = None
        if scen.n <= MAX_CERTIFIED:
            cert = _certificate(problem, cg, objective != "min-risk")
            stats["certified"] = True
        return Answer("infeasible", None, None, None, False, cert, stats)
    cells = cg.path_cells(best_path)
    p = scen.p_coll(cg.path_mask(best_path))
    return Answer("feasible", cells, p, len(cells) - 1, objective != "feasible", None, stats)


def _certificate(problem: GridProblem, cg: CellGraph, risk: bool) -> dict[str, object]:
    """One clause per hit set (the reason it failed) and a full decision-tree DRUP refutation.

    A hit set ``H`` fails either on risk (clause "not all of ``H``") or on reachability (clause
    "hit one of the others": no path stays inside ``H``). Each lemma of the proof negates a
    partial assignment; leaves are refuted by their own clause.
    """
    from muexact.exact.solvers.clauses import ClauseLog

    scen = cg.scen
    n = scen.n
    full = (1 << n) - 1
    log = ClauseLog(scen)
    for h in range(1 << n):
        if risk and scen.p_coll(h) > problem.p_max:
            log.risk(h)
        else:
            log.reach(full & ~h)
    steps: list[str] = []

    def tree(depth: int, lits: list[int]) -> None:
        if depth == n:
            return
        for lit in (depth + 1, -(depth + 1)):
            tree(depth + 1, [*lits, lit])
        steps.append(" ".join([*(str(-v) for v in lits), "0"]))

    tree(0, [])
    return log.certificate("infeasible", steps, "brute")
