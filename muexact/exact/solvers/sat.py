"""The ``sat`` method: scenario variables, reachability by lazily added cuts, risk by exact clauses.

A boolean per scenario says "the path may hit it". A model ``H`` is checked by a flood fill over
the placements whose scenarios all lie in ``H``: if the goal is cut off, :func:`layered_cuts` adds
reachability clauses (many per flood); if a path exists but its hit set is too risky, a clause
over a minimal too-risky subset (exact ``Fraction`` arithmetic) is added. UNSAT means no answer,
and the DRUP proof of the solver over exactly the logged clauses is the certificate.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from fractions import Fraction
from typing import Any

from muexact.exact.grid import GridProblem
from muexact.exact.solvers.clauses import ClauseLog
from muexact.exact.solvers.common import INF, Budget, Incumbent, sat_solve
from muexact.exact.solvers.graph import CellGraph, NodeGraph
from muexact.exact.solvers.reach import cost_cuts, layered_cuts
from muexact.exact.solvers.result import Answer
from muexact.exact.solvers.risk import Scenarios


class _Sat:
    """One incremental SAT solver plus the clause log that mirrors it."""

    def __init__(self, scen: Scenarios, name: str, proof: bool) -> None:
        from pysat.solvers import Solver  # type: ignore[import-untyped, unused-ignore]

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

    >>> from muexact.exact.examples import demo_grid
    >>> a = solve_sat(demo_grid(), "feasible", Budget(), Incumbent())
    >>> a.status, a.p_coll
    ('feasible', Fraction(1, 10))
    """
    cg = cells if cells is not None else CellGraph(problem, check=budget.check)
    ng = NodeGraph(cg)
    sat = _Sat(cg.scen, solver, proof)
    try:
        kind = {"feasible": _Feasible, "min-risk": _MinRisk}.get(objective, _MinCost)
        return _loop(kind(problem, cg, ng, sat, inc), budget)
    finally:
        sat.close()


def _loop(obj: _Objective, budget: Budget) -> Answer:
    """The one SAT loop: flood with the model ``H``, add cuts or let ``obj`` judge the path.

    Round 1 floods with ``H`` empty, each later round with the solver's model. A goal cut off
    adds the layered cuts (a static cut, the goal unreachable with everything opened, ends the
    loop); a goal reached hands the path's scenarios to ``obj``, which answers or adds clauses.
    UNSAT ends the loop too, and ``obj.finish`` turns what it kept into the answer.
    """
    ng, sat = obj.ng, obj.sat
    if obj.initial_risk:
        _initial_risk(sat, obj.scen, obj.too_risky)
    h: int | None = 0
    while h is not None:
        obj.rounds += 1
        budget.check()
        fl = layered_cuts(ng, h)
        if fl.cuts:
            _add_cuts(sat, fl.cuts)
            if not fl.reached:
                break  # a static cut: the goal is not reachable at all
            done = obj.opened(fl.opened)
        else:
            done = obj.within(h)
        if done is not None:
            return done
        h = sat.model(budget)
    return obj.finish()


class _Objective(ABC):
    """What the SAT loop's objectives differ in: the "too risky" rule, what a reached goal means,
    and the answer at UNSAT. Subclasses fill in the three hooks."""

    #: add the single-scenario and same-map pair risk clauses before the first round
    initial_risk = True

    def __init__(self, problem: GridProblem, cg: CellGraph, ng: NodeGraph, sat: _Sat,
                 inc: Incumbent) -> None:
        self.problem, self.cg, self.ng, self.sat, self.inc = problem, cg, ng, sat, inc
        self.scen = cg.scen
        self.rounds = 0

    def too_risky(self, p: Fraction) -> bool:
        """The risk rule of the objective's clauses."""
        return p > self.problem.p_max

    @abstractmethod
    def opened(self, opened: int) -> Answer | None:
        """The flood reached the goal after its cuts opened the scenarios ``opened``."""

    @abstractmethod
    def within(self, h: int) -> Answer | None:
        """The goal is reachable within the model ``h`` (no cut was needed)."""

    @abstractmethod
    def finish(self) -> Answer:
        """The answer once the clauses are unsatisfiable."""

    def _unsat(self) -> Answer:
        return Answer("infeasible", None, None, None, False, self.sat.certificate("infeasible"),
                      _stats(self.sat, self.rounds))


class _Feasible(_Objective):
    """Any path within ``p_max``: the first one found is the answer."""

    def opened(self, opened: int) -> Answer | None:
        hit = self.ng.path_mask(opened)
        if hit is not None and not self.too_risky(self.scen.p_coll(hit)):
            return self._found(hit)
        return None

    def within(self, h: int) -> Answer | None:
        hit = self.ng.path_mask(h)
        assert hit is not None
        if not self.too_risky(self.scen.p_coll(hit)):
            return self._found(hit)
        self.sat.add(self.sat.log.risk(self.scen.minimal_subset(hit, self.too_risky)))
        return None

    def finish(self) -> Answer:
        return self._unsat()

    def _found(self, hit: int) -> Answer:
        cg = self.cg
        path = cg.shortest_path(hit)
        assert path is not None
        cells = cg.path_cells(path)
        p = cg.scen.p_coll(cg.path_mask(path))
        self.inc.offer(cells, p, "feasible")
        return Answer("feasible", cells, p, len(cells) - 1, False, None,
                      _stats(self.sat, self.rounds))


class _MinRisk(_Objective):
    """The least risky path: "too risky" means not below the best so far; UNSAT proves it."""

    initial_risk = False

    def __init__(self, problem: GridProblem, cg: CellGraph, ng: NodeGraph, sat: _Sat,
                 inc: Incumbent) -> None:
        super().__init__(problem, cg, ng, sat, inc)
        self.best: Fraction | None = None
        self.best_hit = 0
        self.reached_once = False

    def too_risky(self, p: Fraction) -> bool:
        return self.best is not None and p >= self.best

    def opened(self, opened: int) -> Answer | None:
        hit = self.ng.path_mask(opened)
        if hit is not None:
            self._candidate(hit)
        return None

    def within(self, h: int) -> Answer | None:
        hit = self.ng.path_mask(h)
        assert hit is not None
        self._candidate(hit)
        self.sat.add(self.sat.log.risk(self.scen.minimal_subset(hit, self.too_risky)))
        return None

    def _candidate(self, hit: int) -> None:
        cg = self.cg
        self.reached_once = True
        p = self.scen.p_coll(hit)
        if self.best is None or p < self.best:
            path = cg.shortest_path(hit)
            assert path is not None
            self.best_hit = cg.path_mask(path)
            self.best = self.scen.p_coll(self.best_hit)
            self.inc.offer(cg.path_cells(path), self.best, "min-risk")

    def finish(self) -> Answer:
        if self.best is None:
            if self.reached_once:  # pragma: no cover - a reached goal always sets best
                raise AssertionError("min-risk lost its incumbent")
            return self._unsat()
        # Risk clauses logged before the last improvement hold with the final (smaller) bound.
        cg = self.cg
        path = cg.shortest_path(self.best_hit)
        assert path is not None
        cells = cg.path_cells(path)
        p = self.scen.p_coll(cg.path_mask(path))
        self.inc.offer(cells, p, "min-risk")
        self.inc.lower = p
        return Answer("feasible", cells, p, len(cells) - 1, True, self.sat.certificate("min-risk"),
                      _stats(self.sat, self.rounds))


class _MinCost(_Objective):
    """The cheapest path within ``p_max``: cost cuts below the best cost; UNSAT proves it."""

    def __init__(self, problem: GridProblem, cg: CellGraph, ng: NodeGraph, sat: _Sat,
                 inc: Incumbent) -> None:
        super().__init__(problem, cg, ng, sat, inc)
        seeded = inc.path is not None and inc.p_coll is not None and inc.p_coll <= problem.p_max
        cost = inc.cost if seeded else INF
        assert cost is not None
        self.best_cost = cost

    def opened(self, opened: int) -> Answer | None:
        cg = self.cg
        path = cg.shortest_path(opened)
        if path is not None and len(path) - 1 < self.best_cost:
            pm = cg.path_mask(path)
            if not self.too_risky(self.scen.p_coll(pm)):
                self.best_cost = len(path) - 1
                self.inc.offer(cg.path_cells(path), self.scen.p_coll(pm), "min-cost")
        return None

    def within(self, h: int) -> Answer | None:
        cg, sat = self.cg, self.sat
        path = cg.shortest_path(h)
        assert path is not None
        d = len(path) - 1
        pm = cg.path_mask(path)
        if d < self.best_cost:
            if self.too_risky(self.scen.p_coll(pm)):
                sat.add(sat.log.risk(self.scen.minimal_subset(pm, self.too_risky)))
                return None
            self.best_cost = d
            self.inc.offer(cg.path_cells(path), self.scen.p_coll(pm), "min-cost")
        for cut in cost_cuts(cg, h, self.best_cost):
            sat.add(sat.log.cost(cut))
        return None

    def finish(self) -> Answer:
        inc = self.inc
        if inc.path is None or self.best_cost == INF:
            return self._unsat()
        inc.lower = inc.cost
        return Answer("feasible", inc.path, inc.p_coll, inc.cost, True,
                      self.sat.certificate("min-cost"), _stats(self.sat, self.rounds))
