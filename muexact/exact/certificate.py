"""Verify a solver's certificate without trusting the solver (``muexact check`` calls this).

A certificate (format ``muexact-certificate/1``, fields in ``docs/solvers.md``) lists clauses over
"the path hits scenario (i, j)" variables and a DRUP refutation of them. Each clause is checked
against the problem on its own: a ``reach`` clause by a flood fill from the start that avoids the
named scenarios and must not reach a goal; a ``risk`` clause by exact arithmetic (hitting all the
named scenarios is too risky); a ``cost`` clause by a breadth-first search that avoids the named
scenarios and must find no path cheaper than the answer. The refutation is then checked by
``muexact.exact.rup``. Valid clauses plus a valid refutation mean no path can satisfy them all: no
feasible path (claim ``infeasible``), none less risky (``min-risk``) or none cheaper (``min-cost``).
"""

from __future__ import annotations

import base64
import binascii
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact import jsonio, rationals
from muexact.exact.claims import Claim
from muexact.exact.grid import Cell, GridProblem, evaluate_path
from muexact.exact.rup import Clock, OutOfTime, check_refutation, parse_binary_drup
from muexact.exact.solution import Solution
from muexact.names import CERTIFICATE_CLAIMS as CLAIMS
from muexact.names import CERTIFICATE_FORMAT as FORMAT

_SIGN = {"reach": 1, "cost": 1, "risk": -1}


class _Bad(Exception):
    """A malformed certificate (the message says where)."""


#: reach clauses checked together by one flood fill (bits of one int per component)
_BATCH = 4096


class PlacementGraph:
    """The checker's own graph of the problem's legal placements (4-neighbour moves), their hit
    sets, and components of equal hit sets: what the clause checks search (public so that tests
    compare it with an independently built graph)."""

    def __init__(self, problem: GridProblem, clock: Clock | None = None) -> None:
        clock = clock or Clock()
        self.problem = problem
        index: dict[Cell, int] = {}
        anchors: list[Cell] = []
        w, h, static = problem.width, problem.height, problem.static
        fp = problem.footprint
        for y in range(h):  # GridProblem.is_legal, inlined: every footprint cell in, not static
            clock.spend(w, "building the grid graph")
            for x in range(w):
                for dx, dy in fp:
                    cx, cy = x + dx, y + dy
                    if not (0 <= cx < w and 0 <= cy < h) or (cx, cy) in static:
                        break
                else:
                    index[(x, y)] = len(anchors)
                    anchors.append((x, y))
        self.anchors = anchors
        if len(fp) == 1:  # a one-cell footprint hits the scenarios of its cell
            cs, (dx, dy), none = problem.cell_scenarios, fp[0], frozenset[tuple[int, int]]()
            self.hits = [frozenset(cs.get((x + dx, y + dy), none)) for x, y in anchors]
        else:
            self.hits = [problem.placement_hits(a) for a in anchors]
        self.adj: list[list[int]] = []
        for x, y in anchors:
            nb = [index[c] for c in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)) if c in index]
            self.adj.append(nb)
        self.start = index[problem.start]
        self.goals = {index[g] for g in problem.goal}
        # Components of adjacent placements with the same hit set pass or block together.
        comp = [-1] * len(anchors)
        self.comp_hits: list[frozenset[tuple[int, int]]] = []
        for s in range(len(anchors)):
            if comp[s] >= 0:
                continue
            c = len(self.comp_hits)
            self.comp_hits.append(self.hits[s])
            comp[s] = c
            stack = [s]
            while stack:
                v = stack.pop()
                for u in self.adj[v]:
                    if comp[u] < 0 and self.hits[u] == self.hits[s]:
                        comp[u] = c
                        stack.append(u)
        cadj: list[set[int]] = [set() for _ in self.comp_hits]
        for v, nb in enumerate(self.adj):
            for u in nb:
                if comp[u] != comp[v]:
                    cadj[comp[v]].add(comp[u])
        self.comp_adj = [list(a) for a in cadj]
        self.comp_start = comp[self.start]
        self.comp_goals = {comp[g] for g in self.goals}

    def reaches_goal_avoiding(self, avoid: frozenset[tuple[int, int]]) -> bool:
        """Whether some start-goal path touches no scenario of ``avoid``."""
        hits = self.comp_hits
        if hits[self.comp_start] & avoid:
            return False
        seen = {self.comp_start}
        stack = [self.comp_start]
        while stack:
            v = stack.pop()
            if v in self.comp_goals:
                return True
            for u in self.comp_adj[v]:
                if u not in seen and not (hits[u] & avoid):
                    seen.add(u)
                    stack.append(u)
        return False

    def reaches_goal_avoiding_each(self, avoids: list[frozenset[tuple[int, int]]],
                                   clock: Clock | None = None) -> list[bool]:
        """:meth:`reaches_goal_avoiding` for every set of ``avoids`` in one flood fill.

        Bit ``k`` of a component's int says "reached from the start avoiding ``avoids[k]``"; a
        component passes on the bits of the sets it touches none of, until nothing changes
        (a monotone fixpoint: the same reachability, each set at once, in C-speed int ops).
        """
        out: list[bool] = []
        for lo in range(0, len(avoids), _BATCH):
            out.extend(self._reach_batch(avoids[lo:lo + _BATCH], clock or Clock()))
        return out

    def _reach_batch(self, avoids: list[frozenset[tuple[int, int]]], clock: Clock) -> list[bool]:
        by_scenario: dict[tuple[int, int], int] = {}
        for k, avoid in enumerate(avoids):
            for s in avoid:
                by_scenario[s] = by_scenario.get(s, 0) | (1 << k)
        full = (1 << len(avoids)) - 1
        allow = []
        for hits in self.comp_hits:
            blocked = 0
            for s in hits:
                blocked |= by_scenario.get(s, 0)
            allow.append(full & ~blocked)
        reach = [0] * len(allow)
        adj = self.comp_adj
        start = self.comp_start
        reach[start] = allow[start]
        queued = [False] * len(allow)
        queued[start] = True
        todo = deque([start])
        while todo:
            v = todo.popleft()
            queued[v] = False
            r = reach[v]
            nb = adj[v]
            clock.spend(len(nb) + 1, "checking the reach clauses")
            for u in nb:
                new = reach[u] | (r & allow[u])
                if new != reach[u]:
                    reach[u] = new
                    if not queued[u]:
                        queued[u] = True
                        todo.append(u)
        at_goal = 0
        for g in self.comp_goals:
            at_goal |= reach[g]
        return [bool(at_goal >> k & 1) for k in range(len(avoids))]

    def shortest_avoiding(self, avoid: frozenset[tuple[int, int]]) -> int | None:
        """Fewest moves of a start-goal path touching no scenario of ``avoid`` (None: no path)."""
        hits = self.hits
        if hits[self.start] & avoid:
            return None
        dist = {self.start: 0}
        q = deque([self.start])
        while q:
            v = q.popleft()
            if v in self.goals:
                return dist[v]
            for u in self.adj[v]:
                if u not in dist and not (hits[u] & avoid):
                    dist[u] = dist[v] + 1
                    q.append(u)
        return None


#: claim, variables, clauses, and the proof: text steps, or the bytes of a binary proof (decoded
#: after the clauses are checked, so that a clause that fails is decided before a long decoding)
_Parsed = tuple[str, list[tuple[int, int]], list[dict[str, Any]], list[Any] | bytes]


def _parse(problem: GridProblem, cert: Any) -> _Parsed:
    if not isinstance(cert, dict):
        raise _Bad("the certificate is not a JSON object")
    if cert.get("format") != FORMAT:
        raise _Bad(f"/certificate/format: expected {FORMAT!r}, got "
                   f"{jsonio.show(cert.get('format'))}")
    claim = cert.get("claim")
    if claim not in CLAIMS:
        raise _Bad(f"/certificate/claim: expected one of {', '.join(CLAIMS)}, got "
                   f"{jsonio.show(claim)}")
    raw_vars = cert.get("variables")
    if not isinstance(raw_vars, list):
        raise _Bad("/certificate/variables: expected an array of [map, scenario] pairs")
    variables: list[tuple[int, int]] = []
    for k, v in enumerate(raw_vars):
        ok = (isinstance(v, list) and len(v) == 2
              and all(isinstance(t, int) and not isinstance(t, bool) for t in v))
        if ok:
            i, j = v
            ok = 0 <= i < len(problem.maps) and 0 <= j < len(problem.maps[i].scenarios)
        if not ok:
            raise _Bad(f"/certificate/variables/{k}: {jsonio.show(v)} is not a scenario of the "
                       "problem")
        variables.append((v[0], v[1]))
    if len(set(variables)) != len(variables):
        raise _Bad("/certificate/variables: a scenario is listed twice")
    raw_clauses = cert.get("clauses")
    if not isinstance(raw_clauses, list):
        raise _Bad("/certificate/clauses: expected an array")
    clauses: list[dict[str, Any]] = []
    nv = len(variables)
    for k, c in enumerate(raw_clauses):
        where = f"/certificate/clauses/{k}"
        if not isinstance(c, dict) or not isinstance(c.get("kind"), str) or c["kind"] not in _SIGN:
            raise _Bad(f"{where}: expected {{\"kind\": reach|risk|cost, \"lits\": [...]}}")
        lits = c.get("lits")
        if not isinstance(lits, list) or not all(
            isinstance(v, int) and not isinstance(v, bool) and 0 < abs(v) <= nv for v in lits
        ):
            raise _Bad(f"{where}/lits: expected literals between -{nv} and {nv}, not 0")
        sign = _SIGN[c["kind"]]
        if any((v > 0) != (sign > 0) for v in lits):
            raise _Bad(f"{where}/lits: a {c['kind']} clause has only "
                       f"{'positive' if sign > 0 else 'negative'} literals")
        clauses.append(c)
    proof = cert.get("proof")
    if isinstance(proof, dict) and proof.get("format") == "drup" and isinstance(
        proof.get("steps"), list
    ):
        return claim, variables, clauses, proof["steps"]
    if isinstance(proof, dict) and proof.get("format") == "drup-binary" and isinstance(
        proof.get("base64"), str
    ):
        try:
            return claim, variables, clauses, base64.b64decode(proof["base64"], validate=True)
        except (ValueError, binascii.Error) as exc:
            raise _Bad(f"/certificate/proof/base64: not a binary DRUP proof ({exc})") from None
    raise _Bad("/certificate/proof: expected {\"format\": \"drup\", \"steps\": [...]} or "
               "{\"format\": \"drup-binary\", \"base64\": \"...\"}")


@dataclass(frozen=True)
class Verdict:
    """What a certificate check decided: ``claims`` (each holds or fails), ``notes``, and the
    claims left ``unverified`` because the deadline passed first (each with the reason)."""

    claims: list[Claim]
    notes: list[str]
    unverified: list[Claim] = field(default_factory=list)


def verify(problem: GridProblem, solution: Solution) -> tuple[list[Claim], list[str]]:
    """Check ``solution.certificate`` against ``problem``, without a deadline; claims and notes.

    >>> from muexact.exact.examples import demo_grid
    >>> from muexact.exact.solvers import solve
    >>> prob = demo_grid()
    >>> sol = solve(prob, objective="min-risk", method="sat")
    >>> claims, notes = verify(prob, sol)
    >>> [c.claim for c in claims][-1], all(c.holds for c in claims)
    ('optimality (min-risk) is certified', True)
    """
    verdict = verify_within(problem, solution, Clock())
    return verdict.claims, verdict.notes


def verify_within(problem: GridProblem, solution: Solution, clock: Clock) -> Verdict:
    """Check ``solution.certificate`` against ``problem`` within ``clock``'s deadline
    (:class:`muexact.exact.rup.Clock`); see :class:`Verdict`.

    When the deadline passes first, the certificate's final claim is left unverified, unless a
    claim decided before it already fails (then the final claim fails: a failed part is final).
    """
    claims: list[Claim] = []
    notes: list[str] = []
    cert = solution.certificate
    final = "certificate is checked"
    if isinstance(cert, dict) and cert.get("claim") in CLAIMS:
        final = ("infeasibility is certified" if cert["claim"] == "infeasible"
                 else f"optimality ({cert['claim']}) is certified")
    try:
        _verify(problem, solution, clock, claims, notes)
    except OutOfTime as exc:
        if all(c.holds for c in claims):
            return Verdict(claims, notes, [Claim(final, False, f"not decided within the budget "
                                                               f"(stopped {exc})")])
        claims.append(Claim(final, False, "a part of the certificate fails"))
    return Verdict(claims, notes)


def _verify(problem: GridProblem, solution: Solution, clock: Clock,
            claims: list[Claim], notes: list[str]) -> None:
    """The body of :func:`verify_within`: appends to ``claims`` and ``notes``; may raise
    OutOfTime."""
    try:
        claim, variables, clauses, proof = _parse(problem, solution.certificate)
    except _Bad as exc:
        claims.append(Claim("certificate is well-formed", False, str(exc)))
        return
    claims.append(Claim("certificate is well-formed", True))
    final = ("infeasibility is certified" if claim == "infeasible"
             else f"optimality ({claim}) is certified")

    expected = None
    if solution.status == "infeasible":
        expected = "infeasible"
    elif solution.status == "feasible" and solution.optimal and solution.objective != "feasible":
        expected = solution.objective
    match = expected == claim
    claims.append(Claim(
        "certificate claim matches the answer", match,
        "" if match else f"the certificate proves {claim!r}, the answer needs {expected!r}",
    ))
    if not match:
        claims.append(Claim(final, False, "the certificate is for another claim"))
        return

    bound_p: Fraction | None = None
    bound_cost: int | None = None
    if claim != "infeasible":
        ev = evaluate_path(problem, solution.path or [])
        if not ev.legal or ev.p_coll is None or ev.cost is None:
            claims.append(Claim(final, False, "an optimality certificate needs a legal path"))
            return
        bound_p, bound_cost = ev.p_coll, ev.cost

    # what a risk clause must exceed: p_max (strictly), or the answer's p_coll (min-risk)
    if claim == "min-risk":
        assert bound_p is not None
        limit = bound_p

        def too_risky(p: Fraction) -> bool:
            return p >= limit
        risk_rule = f"p_coll >= {jsonio.brief(limit)} (the answer's)"
    else:
        def too_risky(p: Fraction) -> bool:
            return p > problem.p_max
        risk_rule = f"p_coll > p_max = {jsonio.brief(problem.p_max)}"
    allowed_risk = not (claim == "infeasible" and solution.objective == "min-risk")

    graph = PlacementGraph(problem, clock)
    failures: dict[str, str] = {}
    counts = {"reach": 0, "risk": 0, "cost": 0}

    def fail(kind: str, k: int, why: str) -> None:
        failures.setdefault(kind, f"clause {k}: {why}")

    checks: dict[str, Callable[[int, frozenset[tuple[int, int]], dict[str, Any]], None]] = {}

    scens = [frozenset(variables[abs(v) - 1] for v in c["lits"]) for c in clauses]
    reach_ks = [k for k, c in enumerate(clauses) if c["kind"] == "reach"]
    passes: dict[int, bool] = {}

    def check_reach(k: int, scen: frozenset[tuple[int, int]], c: dict[str, Any]) -> None:
        if not passes:  # all of them in one flood fill, at the first
            each = graph.reaches_goal_avoiding_each([scens[j] for j in reach_ks], clock)
            passes.update(zip(reach_ks, each, strict=True))
        if passes[k]:
            fail("reach", k, f"a path avoids all of {sorted(scen)}")

    def check_risk(k: int, scen: frozenset[tuple[int, int]], c: dict[str, Any]) -> None:
        if not allowed_risk:
            fail("risk", k, "a claim of no legal path at all cannot rest on risk")
            return
        p = problem.p_coll_of_hits(scen)
        stated = c.get("p_coll")
        if stated is not None and (not isinstance(stated, str) or _frac(stated) != p):
            fail("risk", k, f"stated p_coll {jsonio.show(stated)}, recomputed "
                            f"{jsonio.brief(p)}")
        elif not too_risky(p):
            fail("risk", k, f"hitting {sorted(scen)} has p_coll {jsonio.brief(p)}, which is not "
                            f"{risk_rule}")

    def check_cost(k: int, scen: frozenset[tuple[int, int]], c: dict[str, Any]) -> None:
        if claim != "min-cost" or bound_cost is None:
            fail("cost", k, "cost clauses belong to min-cost certificates only")
            return
        d = graph.shortest_avoiding(scen)
        if d is not None and d < bound_cost:
            fail("cost", k, f"a path of {d} < {bound_cost} moves avoids all of {sorted(scen)}")

    checks = {"reach": check_reach, "risk": check_risk, "cost": check_cost}
    cnf: list[list[int]] = []
    for k, c in enumerate(clauses):
        try:  # each clause is a flood fill or a search over the graph
            clock.spend(len(graph.anchors) if c["kind"] == "cost" else len(graph.comp_hits),
                        f"checking clause {k}")
        except OutOfTime:
            for kind in failures:  # a clause that already fails is decided: report it
                claims.append(Claim(f"clause checks ({kind})", False, failures[kind]))
            raise
        counts[c["kind"]] += 1
        try:
            checks[c["kind"]](k, scens[k], c)
        except OutOfTime:
            for kind in failures:
                claims.append(Claim(f"clause checks ({kind})", False, failures[kind]))
            raise
        cnf.append(c["lits"])
    for kind, name in (("reach", "reachability clauses hold (flood fills)"),
                       ("risk", f"risk clauses hold ({risk_rule}, exact)"),
                       ("cost", "cost clauses hold (breadth-first searches)")):
        if counts[kind] or kind in failures:
            claims.append(Claim(f"{counts[kind]} {name}", kind not in failures,
                                failures.get(kind, "")))
    try:
        steps = parse_binary_drup(proof, clock) if isinstance(proof, bytes) else proof
    except ValueError as exc:  # the binary proof is not DRUP: the certificate is ill-formed
        claims[0] = Claim("certificate is well-formed", False,
                          f"/certificate/proof/base64: not a binary DRUP proof ({exc})")
        claims.append(Claim(final, False))
        return
    try:
        rup = check_refutation(cnf, steps, max_var=len(variables), clock=clock)
        detail = rup.reason
    except (TypeError, ValueError) as exc:
        rup = None
        detail = f"unreadable proof: {exc}"
    ok_rup = rup is not None and rup.valid
    claims.append(Claim("the DRUP proof refutes the clauses (RUP check)", ok_rup, detail))
    if rup is not None:
        notes.append(f"certificate: {counts['reach']} reach, {counts['risk']} risk, "
                     f"{counts['cost']} cost clauses; {rup.lemmas_checked} lemmas checked")
    claims.append(Claim(final, all(c.holds for c in claims)))


def _frac(text: str) -> Fraction | None:
    """The exact value of a stated ``p_coll`` (the limits of ``muexact.rationals``), or None."""
    try:
        return rationals.parse_rational(text)
    except (ValueError, ZeroDivisionError):
        return None
