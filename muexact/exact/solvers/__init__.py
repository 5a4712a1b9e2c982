"""Exact solvers for MUFPP-S (``feasible``), MUMCPP-S (``min-cost``) and ``min-risk`` on grids.

``solve(problem, objective, method, time_limit)`` returns a
:class:`muexact.exact.solution.Solution`.
Methods: ``sat`` (lazy reachability cuts and exact risk clauses over scenario variables, DRUP
certificates), ``bnb`` (depth-first over scenario decisions for ``feasible`` / ``min-risk``, with
the same certificates; label-setting with dominance for ``min-cost``), ``brute`` (every hit set;
the reference), ``auto`` (``sat``, except ``min-cost``: labels find the optimum, then ``sat``
certifies it; labels give up for ``sat`` alone when they multiply, as on reduced formulas). See
``docs/solvers.md``.
"""

from __future__ import annotations

from typing import Any

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.exact.grid import GridProblem, evaluate_path
from muexact.exact.solution import Solution
from muexact.exact.solvers.common import Budget, Incumbent, Stop
from muexact.exact.solvers.result import Answer
from muexact.names import BNB_SHAPES, METHODS, OBJECTIVES, SAT_SOLVERS
from muexact.rationals import fraction_to_str


def solve(
    problem: GridProblem,
    objective: str = "feasible",
    method: str = "auto",
    time_limit: float | None = None,
    *,
    node_limit: int | None = None,
    certify: bool = True,
    bnb_shape: str = "auto",
    sat_solver: str = "auto",
) -> Solution:
    """Solve ``problem`` exactly; ``unknown`` (with the best path so far) on a limit or Ctrl-C.

    ``certify`` asks for certificates (DRUP proofs) where the method can give them;
    ``bnb_shape`` picks the ``bnb`` search (``dfs`` or ``labels``); ``sat_solver`` names the
    python-sat solver: ``cadical195`` (fastest; run in slices of a conflict budget so that the
    deadline and Ctrl-C are seen between slices), ``glucose4`` (interrupted in the middle of a
    call) or ``auto`` (cadical195). Ctrl-C inside ``solve`` (main thread) is a stop request.

    >>> from muexact.exact.examples import demo_grid
    >>> sol = solve(demo_grid(), objective="min-cost")
    >>> sol.status, sol.cost, str(sol.p_coll), sol.optimal
    ('feasible', 10, '1/10', True)
    """
    if objective not in OBJECTIVES:
        raise ParameterError("objective", f"must be one of {', '.join(OBJECTIVES)}; "
                                          f"got {objective!r}")
    if method not in METHODS:
        raise ParameterError("method", f"must be one of {', '.join(METHODS)}; got {method!r}")
    if bnb_shape not in BNB_SHAPES:
        raise ParameterError("bnb_shape", f"must be one of {', '.join(BNB_SHAPES)}; "
                                          f"got {bnb_shape!r}")
    if sat_solver not in SAT_SOLVERS:
        raise ParameterError("sat_solver", f"must be {_one_of(SAT_SOLVERS)}; got {sat_solver!r}")
    if sat_solver == "auto":
        sat_solver = "cadical195"  # sliced, so it honours the deadline and Ctrl-C too
    budget = Budget(time_limit, node_limit)
    inc = Incumbent()
    used = method
    stopped: str | None = None
    ans: Answer | None = None
    try:
        with interrupt.deferred():  # Ctrl-C becomes a polled request: see muexact.interrupt
            ans, used = _dispatch(problem, objective, method, budget, inc, certify, bnb_shape,
                                  sat_solver)
    except Stop as exc:
        stopped = exc.reason
    except KeyboardInterrupt:  # outside the main thread, or a caller's own interrupt
        stopped = "interrupted"
    stats: dict[str, Any] = {"requested": method, "time_s": round(budget.elapsed(), 6)}
    if ans is None:
        stats["stopped"] = stopped
        stats["bounds"] = _bounds(problem, objective, inc)
        path = inc.path
        if objective == "feasible" and (inc.p_coll is None or inc.p_coll > problem.p_max):
            path = None
        ev = evaluate_path(problem, path) if path is not None else None
        return Solution(
            status="unknown", objective=objective, method=used, path=path,
            p_coll=ev.p_coll if ev else None, cost=ev.cost if ev else None, optimal=False,
            certificate=None, stats=stats,
        )
    stats.update(ans.stats)
    stats.setdefault("certified", ans.certificate is not None or (
        ans.status == "feasible" and not ans.optimal))
    p_coll, cost = ans.p_coll, ans.cost
    if ans.path is not None:
        ev = evaluate_path(problem, ans.path)
        if not ev.legal or ev.p_coll != ans.p_coll or ev.cost != ans.cost:
            raise AssertionError(f"solver {used} produced a path that does not re-check: {ev}")
        p_coll, cost = ev.p_coll, ev.cost
    return Solution(
        status=ans.status, objective=objective, method=used, path=ans.path, p_coll=p_coll,
        cost=cost, optimal=ans.optimal, certificate=ans.certificate, stats=stats,
    )


def _bounds(problem: GridProblem, objective: str, inc: Incumbent) -> dict[str, Any]:
    """Bounds on the objective known at a stop: the incumbent above, a proven value below."""
    if objective == "min-risk":
        return {"p_coll_upper": None if inc.p_coll is None else fraction_to_str(inc.p_coll),
                "p_coll_lower": fraction_to_str(inc.lower) if inc.lower is not None else "0"}
    if objective == "min-cost":
        return {"cost_upper": inc.cost, "cost_lower": inc.lower}
    return {}


def _dispatch(problem: GridProblem, objective: str, method: str, budget: Budget,
              inc: Incumbent, certify: bool, bnb_shape: str,
              sat_solver: str) -> tuple[Answer, str]:
    from muexact.exact.solvers.graph import CellGraph

    if method == "brute":
        from muexact.exact.solvers.brute import solve_brute

        return solve_brute(problem, objective, budget, inc), "brute"
    cg = CellGraph(problem, check=budget.check)
    inc.lower = _static_lower(cg, objective)
    if method == "bnb":
        shape = bnb_shape
        if shape == "auto":
            shape = "labels" if objective == "min-cost" else "dfs"
        if shape == "labels" or objective == "min-cost":
            from muexact.exact.solvers.labels import solve_labels

            first = solve_labels(problem, objective, budget, inc, cells=cg)
            if first.status == "infeasible" and certify:
                # labels cannot certify "no path": the depth-first shape proves it (DRUP)
                from muexact.exact.solvers.bnb import solve_bnb

                goal = "min-risk" if objective == "min-risk" else "feasible"
                ans = solve_bnb(problem, goal, budget, inc, cells=cg)
                if ans.status != "infeasible":
                    raise AssertionError("labels found no path, the depth-first search did")
                return ans, "bnb/labels+dfs"
            return first, "bnb/labels"
        from muexact.exact.solvers.bnb import solve_bnb

        return solve_bnb(problem, objective, budget, inc, cells=cg), "bnb/dfs"
    from muexact.exact.solvers.sat import solve_sat

    if method == "auto" and objective == "min-cost":
        from muexact.exact.solvers.labels import MAX_SETTLED, TooManyLabels, solve_labels

        try:
            first = solve_labels(problem, objective, budget, inc, cells=cg,
                                 max_settled=MAX_SETTLED)
        except TooManyLabels as exc:  # exponentially many labels (a reduced formula): sat alone
            ans = solve_sat(problem, objective, budget, inc, solver=sat_solver, proof=certify,
                            cells=cg)
            note = {"auto": f"labels gave up ({exc}); sat alone"}
            return Answer(ans.status, ans.path, ans.p_coll, ans.cost, ans.optimal,
                          ans.certificate, {**ans.stats, **note}), "sat"
        if first.status == "feasible":
            inc.lower = first.cost
        if not certify:
            return first, "bnb/labels"
        try:
            ans = solve_sat(problem, objective, budget, inc, solver=sat_solver, cells=cg)
        except (Stop, KeyboardInterrupt) as exc:
            why = exc.reason if isinstance(exc, Stop) else "interrupted"
            note = {"certification": f"stopped ({why}); optimality is claimed, not certified"}
            if why == "interrupted":
                note["stopped"] = why
            return Answer(first.status, first.path, first.p_coll, first.cost, first.optimal,
                          None, {**first.stats, **note}), "bnb/labels"
        if ans.cost != first.cost:
            raise AssertionError(f"labels found cost {first.cost}, sat certified {ans.cost}")
        return ans, "bnb/labels+sat"
    return solve_sat(problem, objective, budget, inc, solver=sat_solver, proof=certify,
                     cells=cg), "sat"


def _static_lower(cg: Any, objective: str) -> Any:
    """A proven lower bound before any search: the static shortest distance for ``min-cost``."""
    if objective == "min-cost":
        from muexact.exact.solvers.common import INF

        d = cg.goal_dist()[cg.start]
        return None if d == INF else d
    return None


def _one_of(names: tuple[str, ...]) -> str:
    """``"a, b or c"``: the wording of the sat_solver message."""
    return f"{', '.join(names[:-1])} or {names[-1]}"


__all__ = ["BNB_SHAPES", "METHODS", "solve"]
