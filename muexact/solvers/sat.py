"""The ``sat`` method: scenario variables, reachability by lazily added cuts, risk by exact clauses.

A boolean per scenario says "the path may hit it". A model ``H`` is checked by a flood fill over
the placements whose scenarios all lie in ``H``: if the goal is cut off, :func:`layered_cuts` adds
reachability clauses (many per flood); if a path exists but its hit set is too risky, a clause
over a minimal too-risky subset (exact ``Fraction`` arithmetic) is added. UNSAT means no answer,
and the DRUP proof of the solver over exactly the logged clauses is the certificate.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from fractions import Fraction
from typing import Any

from muexact.grid import GridProblem
from muexact.solvers.clauses import ClauseLog
from muexact.solvers.common import INF, Budget, Incumbent, sat_solve
from muexact.solvers.graph import CellGraph, NodeGraph
from muexact.solvers.reach import cost_cuts, layered_cuts
from muexact.solvers.result import Answer
from muexact.solvers.risk import Scenarios


class _Sat:
    """One incremental SAT solver plus the clause log that mirrors it."""

    def __init__(self, scen: Scenarios, name: str, proof: bool) -> None:
        from pysat.solvers import Solver

        self.solver = Solver(name=name, with_proof=proof)
        self.interruptible = name != "cadical195"
        self.log = ClauseLog(scen)
        self.proof = proof
        self.n = scen.n
        self.calls = 0
        self.has_empty = False
        self.sat_time = 0.0

    def add(self, lits: list[int] | None) -> None:
        if lits is None:
            return
        if not lits:
            self.has_empty = True  # the solver is not told: the refutation is the clause itself
        else:
            self.solver.add_clause(lits)

    def model(self, budget: Budget) -> int | None:
        """The hit mask of a model, or None when the clauses are unsatisfiable."""
        self.calls += 1
        if self.has_empty:
            return None
        t0 = time.perf_counter()
        try:
            if not sat_solve(self.solver, budget, self.interruptible):
                return None
        finally:
            self.sat_time += time.perf_counter() - t0
        n = self.n
        h = 0
        for v in self.solver.get_model() or ():
            if 0 < v <= n:
                h |= 1 << (v - 1)
        return h

    def certificate(self, claim: str) -> dict[str, Any] | None:
        if not self.proof:
            return None
        if self.has_empty:
            return self.log.certificate(claim, ["0"], "sat")
        raw = self._binary_proof()
        if raw is not None:
            return self.log.certificate(claim, raw, "sat")
        return self.log.certificate(claim, list(self.solver.get_proof() or []), "sat")

    def _binary_proof(self) -> bytes | None:
        """CaDiCaL's proof as the binary DRUP bytes it wrote (python-sat's own conversion to
        text is a byte-by-byte Python loop, slower than the whole solve on large proofs)."""
        inner = getattr(self.solver, "solver", None)
        prfile = getattr(inner, "prfile", None)
        prfp = getattr(inner, "prfp", None)
        if getattr(inner, "cadical", None) is None or prfile is None or prfp is None:
            return None
        import pysolvers  # type: ignore[import-not-found]

        pysolvers.flushpr(prfp)
        prfile.seek(0)
        data: bytes = prfile.read()
        return data

    def close(self) -> None:
        self.solver.delete()


def _initial_risk(sat: _Sat, scen: Scenarios, too_risky: Callable[[Fraction], bool]) -> None:
    """Cheap up-front risk clauses: single scenarios and pairs within one map."""
    by_map: dict[int, list[int]] = {}
    for k in range(scen.n):
        if too_risky(scen.p_coll(1 << k)):
            sat.add(sat.log.risk(1 << k))
        else:
            by_map.setdefault(scen.map_of[k], []).append(k)
    for ks in by_map.values():
        if len(ks) > 64:
            continue  # left to the lazy clauses
        for a in range(len(ks)):
            for b in range(a + 1, len(ks)):
                m = (1 << ks[a]) | (1 << ks[b])
                if too_risky(scen.p_coll(m)):
                    sat.add(sat.log.risk(m))


def _add_cuts(sat: _Sat, cuts: tuple[int, ...]) -> None:
    for c in cuts:
        sat.add(sat.log.reach(c))


def _stats(sat: _Sat, rounds: int, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    st: dict[str, Any] = {"rounds": rounds, "sat_calls": sat.calls,
                          "sat_time_s": round(sat.sat_time, 6), **sat.log.counts}
    if extra:
        st.update(extra)
    return st


def solve_sat(
    problem: GridProblem,
    objective: str,
    budget: Budget,
    inc: Incumbent,
    *,
    solver: str = "cadical195",
    proof: bool = True,
    cells: CellGraph | None = None,
) -> Answer:
    """Solve ``objective`` exactly with the lazy-cut SAT loop.

    >>> from muexact.examples import demo_grid
    >>> a = solve_sat(demo_grid(), "feasible", Budget(), Incumbent())
    >>> a.status, a.p_coll
    ('feasible', Fraction(1, 10))
    """
    cg = cells if cells is not None else CellGraph(problem, check=budget.check)
    ng = NodeGraph(cg)
    sat = _Sat(cg.scen, solver, proof)
    try:
        if objective == "feasible":
            return _feasible(problem, cg, ng, sat, budget, inc)
        if objective == "min-risk":
            return _min_risk(cg, ng, sat, budget, inc)
        return _min_cost(problem, cg, ng, sat, budget, inc)
    finally:
        sat.close()


def _feasible(problem: GridProblem, cg: CellGraph, ng: NodeGraph, sat: _Sat, budget: Budget,
              inc: Incumbent) -> Answer:
    scen = cg.scen
    p_max = problem.p_max

    def too_risky(p: Fraction) -> bool:
        return p > p_max

    _initial_risk(sat, scen, too_risky)
    h: int | None = 0
    rounds = 0
    while h is not None:
        rounds += 1
        budget.check()
        fl = layered_cuts(ng, h)
        if fl.cuts:
            _add_cuts(sat, fl.cuts)
            if not fl.reached:
                break  # a static cut: the goal is not reachable at all
            hit = ng.path_mask(fl.opened)
            if hit is not None and not too_risky(scen.p_coll(hit)):
                return _found(cg, hit, "feasible", sat, rounds, inc)
        else:
            hit = ng.path_mask(h)
            assert hit is not None
            if not too_risky(scen.p_coll(hit)):
                return _found(cg, hit, "feasible", sat, rounds, inc)
            sat.add(sat.log.risk(scen.minimal_subset(hit, too_risky)))
        h = sat.model(budget)
    return Answer("infeasible", None, None, None, False, sat.certificate("infeasible"),
                  _stats(sat, rounds))


def _found(cg: CellGraph, hit: int, objective: str, sat: _Sat, rounds: int,
           inc: Incumbent) -> Answer:
    path = cg.shortest_path(hit)
    assert path is not None
    cells = cg.path_cells(path)
    p = cg.scen.p_coll(cg.path_mask(path))
    inc.offer(cells, p, objective)
    return Answer("feasible", cells, p, len(cells) - 1, False, None, _stats(sat, rounds))


def _min_risk(cg: CellGraph, ng: NodeGraph, sat: _Sat, budget: Budget, inc: Incumbent) -> Answer:
    scen = cg.scen
    best: Fraction | None = None
    best_hit = 0

    def too_risky(p: Fraction) -> bool:
        return best is not None and p >= best

    h: int | None = 0
    rounds = 0
    reached_once = False
    while h is not None:
        rounds += 1
        budget.check()
        fl = layered_cuts(ng, h)
        candidates = []
        if fl.cuts:
            _add_cuts(sat, fl.cuts)
            if not fl.reached:
                break
            hit = ng.path_mask(fl.opened)
            if hit is not None:
                candidates.append(hit)
        else:
            hit = ng.path_mask(h)
            assert hit is not None
            candidates.append(hit)
        for hit in candidates:
            reached_once = True
            p = scen.p_coll(hit)
            if best is None or p < best:
                path = cg.shortest_path(hit)
                assert path is not None
                best_hit = cg.path_mask(path)
                best = scen.p_coll(best_hit)
                inc.offer(cg.path_cells(path), best, "min-risk")
        if not fl.cuts:
            sat.add(sat.log.risk(scen.minimal_subset(candidates[0], too_risky)))
        h = sat.model(budget)
    if best is None:
        if reached_once:  # pragma: no cover - a reached goal always sets best
            raise AssertionError("min-risk lost its incumbent")
        return Answer("infeasible", None, None, None, False, sat.certificate("infeasible"),
                      _stats(sat, rounds))
    # Risk clauses logged before the last improvement hold with the final (smaller) bound too.
    path = cg.shortest_path(best_hit)
    assert path is not None
    cells = cg.path_cells(path)
    p = scen.p_coll(cg.path_mask(path))
    inc.offer(cells, p, "min-risk")
    inc.lower = p
    return Answer("feasible", cells, p, len(cells) - 1, True, sat.certificate("min-risk"),
                  _stats(sat, rounds))


def _min_cost(problem: GridProblem, cg: CellGraph, ng: NodeGraph, sat: _Sat, budget: Budget,
              inc: Incumbent) -> Answer:
    scen = cg.scen
    p_max = problem.p_max

    def too_risky(p: Fraction) -> bool:
        return p > p_max

    _initial_risk(sat, scen, too_risky)
    best_cost = INF if inc.path is None or inc.p_coll is None or inc.p_coll > p_max else inc.cost
    assert best_cost is not None
    h: int | None = 0
    rounds = 0
    while h is not None:
        rounds += 1
        budget.check()
        fl = layered_cuts(ng, h)
        if fl.cuts:
            _add_cuts(sat, fl.cuts)
            if not fl.reached:
                break
            path = cg.shortest_path(fl.opened)
            if path is not None and len(path) - 1 < best_cost:
                pm = cg.path_mask(path)
                if not too_risky(scen.p_coll(pm)):
                    best_cost = len(path) - 1
                    inc.offer(cg.path_cells(path), scen.p_coll(pm), "min-cost")
        else:
            path = cg.shortest_path(h)
            assert path is not None
            d = len(path) - 1
            pm = cg.path_mask(path)
            if d < best_cost:
                if too_risky(scen.p_coll(pm)):
                    sat.add(sat.log.risk(scen.minimal_subset(pm, too_risky)))
                    h = sat.model(budget)
                    continue
                best_cost = d
                inc.offer(cg.path_cells(path), scen.p_coll(pm), "min-cost")
            for cut in cost_cuts(cg, h, best_cost):
                sat.add(sat.log.cost(cut))
        h = sat.model(budget)
    if inc.path is None or best_cost == INF:
        return Answer("infeasible", None, None, None, False, sat.certificate("infeasible"),
                      _stats(sat, rounds))
    inc.lower = inc.cost
    return Answer("feasible", inc.path, inc.p_coll, inc.cost, True, sat.certificate("min-cost"),
                  _stats(sat, rounds))
