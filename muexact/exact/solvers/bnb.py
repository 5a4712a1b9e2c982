"""The depth-first shape of ``bnb``: decisions on scenarios, reachability as the propagator.

A node fixes some scenarios as hit (``I``) and some as not hit (``X``). Propagation, to a fixpoint:
a scenario whose addition to ``I`` is too risky joins ``X`` (a risk clause); a layered flood fill
from the start through ``I`` (never through ``X``) yields reachability cuts, and a cut with a single
undecided scenario forces it into ``I``; a cut inside ``X`` (no path is left) or a too-risky ``I``
prunes the node at once. A path within budget found by the flood ends the search. Otherwise the
search branches on a scenario of the smallest cut, "hit" first.

Every propagation step is a logged clause, so the refuted tree is a DRUP proof: each refuted
node contributes the lemma "not all of its decisions", and the root's is the empty clause. The
certificate therefore has the same form as the ``sat`` method's and is checked the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

from muexact.exact.grid import GridProblem
from muexact.exact.solvers.clauses import ClauseLog
from muexact.exact.solvers.common import Budget, Incumbent
from muexact.exact.solvers.graph import CellGraph, NodeGraph
from muexact.exact.solvers.reach import layered_cuts
from muexact.exact.solvers.result import Answer
from muexact.exact.solvers.risk import RiskSum, Scenarios, bits


class _Dfs:
    """One depth-first refutation attempt for a fixed "too risky" rule."""

    def __init__(self, cg: CellGraph, ng: NodeGraph, too_risky: Callable[[Fraction], bool],
                 budget: Budget) -> None:
        self.cg, self.ng, self.scen = cg, ng, cg.scen
        self.too_risky = too_risky
        self.risk_matters = too_risky(Fraction(1))
        self.budget = budget
        self.log = ClauseLog(cg.scen)
        self.proof: list[str] = []
        self.nodes = 0
        self.all = (1 << cg.scen.n) - 1

    def _lemma(self, decisions: list[int]) -> None:
        self.proof.append(" ".join([*(str(-d) for d in decisions), "0"]))

    def _propagate(self, hit: int, out: int) -> tuple[str, int, int, tuple[int, ...]]:
        """``("conflict", ...)``, ``("found", hit_of_path, ...)`` or ``("open", I, X, cuts)``."""
        scen: Scenarios = self.scen
        while True:
            if self.risk_matters:
                acc = RiskSum(scen, hit)
                if self.too_risky(acc.p()):
                    self.log.risk(scen.minimal_subset(hit, self.too_risky))
                    return ("conflict", 0, 0, ())
                free = self.all & ~hit & ~out
                for k in bits(free):
                    if self.too_risky(acc.p_with(k)):
                        out |= 1 << k
                        self.log.risk(scen.minimal_subset(hit | (1 << k), self.too_risky))
            fl = layered_cuts(self.ng, hit, out)
            if not fl.reached:
                assert fl.conflict is not None
                self.log.reach(fl.conflict)
                return ("conflict", 0, 0, ())
            if not fl.cuts:
                path_hit = self.ng.path_mask(hit)
                assert path_hit is not None
                return ("found", path_hit, out, ())
            path_hit = self.ng.path_mask(fl.opened)
            if path_hit is not None and not self.too_risky(scen.p_coll(path_hit)):
                return ("found", path_hit, out, ())
            changed = False
            for c in fl.cuts:
                free_c = c & ~out
                if free_c and not (free_c & (free_c - 1)):
                    self.log.reach(c)
                    hit |= free_c
                    changed = True
            if not changed:
                return ("open", hit, out, fl.cuts)

    def run(self) -> int | None:
        """The hit set of a path within budget, or None when the whole tree is refuted.

        Depth first with an explicit stack (no recursion limit to raise, whatever the number of
        scenarios): a node is propagated when entered; an open node branches on ``k``, "hit"
        first; a refuted node logs the lemma "not all of my decisions", and a node both of whose
        children are refuted is refuted in turn. A path found anywhere ends the search.
        """
        stack: list[_Open] = []
        node: tuple[int, int, list[int]] | None = (0, 0, [])  # the node to enter next
        while True:
            if node is not None:
                hit, out, decisions = node
                self.nodes += 1
                self.budget.tick()
                kind, hit, out, cuts = self._propagate(hit, out)
                if kind == "found":
                    return hit
                if kind == "open":
                    best = min(cuts, key=lambda c: ((c & ~out).bit_count(), c & ~out))
                    k = min(bits(best & ~out), key=lambda k: (self.scen.probs[k], k))
                    stack.append(_Open(hit, out, decisions, k))
                    node = (hit | (1 << k), out, [*decisions, k + 1])
                    continue
                self._lemma(decisions)  # a conflict
            node = None
            while stack:  # the last entered node is refuted: go back up
                top = stack[-1]
                if not top.tried_out:
                    top.tried_out = True
                    k = top.k
                    node = (top.hit, top.out | (1 << k), [*top.decisions, -(k + 1)])
                    break
                stack.pop()
                self._lemma(top.decisions)
            if node is None:
                return None


@dataclass
class _Open:
    """A node of the depth-first search whose children are being tried: ``k`` hit, then not."""

    hit: int
    out: int
    decisions: list[int]
    k: int
    tried_out: bool = False


def solve_bnb(problem: GridProblem, objective: str, budget: Budget, inc: Incumbent,
              cells: CellGraph | None = None) -> Answer:
    """Depth-first branch-and-bound for ``feasible`` and ``min-risk``, with a DRUP certificate.

    >>> from muexact.exact.examples import demo_grid
    >>> a = solve_bnb(demo_grid(), "min-risk", Budget(), Incumbent())
    >>> a.status, a.p_coll, a.optimal, a.certificate["claim"]
    ('feasible', Fraction(1, 10), True, 'min-risk')
    """
    cg = cells if cells is not None else CellGraph(problem, check=budget.check)
    ng = NodeGraph(cg)
    scen = cg.scen
    total_nodes = 0
    best: Fraction | None = None
    while True:
        dfs = _Dfs(cg, ng, _rule(objective, problem.p_max, best), budget)
        hit = dfs.run()
        total_nodes += dfs.nodes
        stats = {"nodes": total_nodes, **dfs.log.counts}
        if hit is None:
            cert_claim = "infeasible" if best is None else "min-risk"
            cert = dfs.log.certificate(cert_claim, dfs.proof, "bnb")
            if best is None:
                return Answer("infeasible", None, None, None, False, cert, stats)
            assert inc.path is not None
            inc.lower = inc.p_coll
            return Answer("feasible", inc.path, inc.p_coll, inc.cost, True, cert, stats)
        path = cg.shortest_path(hit)
        assert path is not None
        cells_path = cg.path_cells(path)
        p = scen.p_coll(cg.path_mask(path))
        inc.offer(cells_path, p, objective)
        if objective != "min-risk":
            return Answer("feasible", cells_path, p, len(cells_path) - 1, False, None, stats)
        best = p if best is None or p < best else best


def _rule(objective: str, p_max: Fraction, best: Fraction | None) -> Callable[[Fraction], bool]:
    """The "too risky" test: above ``p_max``, or (min-risk) not below the best so far."""
    if objective == "min-risk":
        return lambda p: best is not None and p >= best
    return lambda p: p > p_max
