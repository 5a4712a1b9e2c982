"""Hybrid A* over motion primitives, written against the chance-constraint checker only.

Configurations are binned into cells of ``xy_cell`` metres and ``theta_cell`` radians (0.25 m and
pi/2 in the protocol); each cell is expanded at most once. The priority is ``g + h`` with ``g`` the
travelled length (``checker.step_cost`` per primitive) and ``h`` the Euclidean distance from (x, y)
to the goal box centre. A child is sent to the checker only if its cell is still open and its ``g``
beats the best known for that cell, so no test is spent on a child the search would throw away;
of several children of one node in the same cell, the next is tested only if the earlier ones
were refused (the children of one expansion go to the checker in one batch per round). An
iteration is one expansion; the search stops when an expanded node ends it
(``checker.goal_reached``: in the goal box and, in the certified mode, admitted by the gate; a
refused goal candidate is not expanded and its cell reopens), when the queue is empty, after
``max_iterations`` expansions, or on a Ctrl-C inside :func:`muexact.interrupt.deferred` (marked
``interrupted``). Ties break on ``h``, then on
insertion order, so a run is a deterministic function of the checker's answers.

``rules="published"`` (:func:`published_hybrid_astar`, planner ``hybrid-astar-published``) runs
the rules of the paper's published code instead; docs/hybrid_astar_vs_paper.md lists the
differences and what they do to Table I.

Example::

    result = hybrid_astar(checker, max_iterations=5000)
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.names import HASTAR_RULES
from muexact.planning.contract import PlannerChecker, SearchResult
from muexact.planning.native import hybrid_astar_loop
from muexact.planning.native.hybrid_astar_loop import cell_of, compiled_search, distance, end_cells
from muexact.planning.native.kernel_binding import binding_for

XY_CELL = 0.25
THETA_CELL = math.pi / 2
#: where the search's loop runs (:func:`hybrid_astar`'s ``loop``)
LOOPS = ("compiled", "python")


def warm_up() -> None:
    """Load (or compile) the compiled parts, so a timed search does not pay for it."""
    hybrid_astar_loop.warm_up()


def hybrid_astar(checker: PlannerChecker, max_iterations: int = 5000,
                 xy_cell: float = XY_CELL, theta_cell: float = THETA_CELL,
                 rules: str = "muexact", loop: str = "compiled") -> SearchResult:
    """Best-first search on (cell, heading) bins from ``checker.root`` to the goal box.

    ``rules``: ``"muexact"`` (the default, the module docstring) or ``"published"`` (the
    published code's rules, :func:`published_hybrid_astar`). ``loop``: ``"compiled"`` runs the
    search's loop compiled on the checker's arrays when the checker offers them
    (:class:`~muexact.planning.contract.CompiledChecker`), else in
    Python; ``"python"`` always in Python against the checker's methods. Both give the same
    search, answers, draws and counts (tested).

    Example::

        res = hybrid_astar(checker)
        cost = res.goal.cost if res.solved else None
    """
    if max_iterations < 0:
        raise ParameterError("max_iterations", "must be >= 0")
    if not (xy_cell > 0 and theta_cell > 0):
        raise ParameterError("xy_cell", "cell sizes must be positive")
    if rules not in HASTAR_RULES:
        raise ParameterError("rules", f"unknown Hybrid A* rules {rules!r}; choose one of "
                                      f"{', '.join(HASTAR_RULES)}")
    if loop not in LOOPS:
        raise ParameterError("loop", f"expected one of {', '.join(LOOPS)}, got {loop!r}")
    nth = max(1, round(2 * math.pi / theta_cell))
    if rules == "published":
        return published_hybrid_astar(checker, max_iterations, xy_cell, theta_cell, loop)
    found = _compiled(checker, loop, max_iterations, xy_cell, theta_cell, nth, rules)
    if found is not None:
        return found
    inf = math.inf
    gx, gy, _ = checker.goal_centre
    step = checker.step_cost
    root = checker.root
    x, y, t = root.pose
    open_heap: list[tuple[float, float, int, object, tuple[int, int, int]]] = []
    counter = 0
    h0 = distance(x - gx, y - gy)
    c0 = cell_of(x, y, t, xy_cell, theta_cell, nth)
    heapq.heappush(open_heap, (h0, h0, counter, root, c0))
    best_g = {c0: 0.0}
    closed: set[tuple[int, int, int]] = set()
    iterations = 0
    pop, push = heapq.heappop, heapq.heappush
    successors, extend_many = checker.successors, checker.extend_many
    goal_reached, in_goal = checker.goal_reached, checker.in_goal
    requested = interrupt.requested
    while open_heap and iterations < max_iterations:
        if requested():  # Ctrl-C inside a deferred region: stop between kernel calls
            return SearchResult(False, None, iterations, interrupted=True,
                                stop_reason="interrupted")
        _, _, _, node, cell = pop(open_heap)
        if cell in closed:
            continue
        closed.add(cell)
        iterations += 1
        if goal_reached(node):
            return SearchResult(True, node, iterations,  # type: ignore[arg-type]
                                stop_reason="goal")
        if in_goal(node.pose):  # a goal candidate the checker refused: a dead end; another
            closed.discard(cell)  # path into its cell may still be admitted
            best_g.pop(cell, None)
            continue
        g = node.cost + step  # type: ignore[attr-defined]
        ends = successors(node)
        cells, xy = end_cells(ends, xy_cell, theta_cell, nth, 0)
        # the children worth a test: open cell, better g; one per cell per round (a later
        # primitive into the same cell is tested only if the earlier ones were refused)
        waiting = []
        for k, c in enumerate(map(tuple, cells.tolist())):
            if c not in closed and g < best_g.get(c, inf):
                waiting.append((k, c))
        if not waiting:
            continue
        xy = xy.tolist()
        while waiting:
            batch, rest, taken = [], [], set()
            for kc in waiting:
                (rest if kc[1] in taken else batch).append(kc)
                taken.add(kc[1])
            children = extend_many(node, [k for k, _ in batch])
            won = set()
            for (k, c), child in zip(batch, children, strict=True):
                if child is None:
                    continue
                won.add(c)
                best_g[c] = g
                h = distance(xy[k][0] - gx, xy[k][1] - gy)
                counter += 1
                push(open_heap, (g + h, h, counter, child, c))
            waiting = [kc for kc in rest if kc[1] not in won] if rest else rest
    return SearchResult(False, None, iterations,
                        stop_reason="iteration-limit" if open_heap else "exhausted")


def _compiled(checker: PlannerChecker, loop: str, max_iterations: int, xy_cell: float,
              theta_cell: float, nth: int, rules: str) -> SearchResult | None:
    """The search by the compiled loop, or None where it cannot run (then the Python loop).

    The compiled loop needs the checker's arrays (:class:`~muexact.planning.contract
    .CompiledChecker`); a checker exposing just :class:`PlannerChecker` runs the Python loop.
    """
    binding = binding_for(checker) if loop == "compiled" else None
    if binding is None:
        return None
    return compiled_search(checker, binding, max_iterations, xy_cell, theta_cell, nth, rules)


def published_hybrid_astar(checker: PlannerChecker, max_iterations: int = 5000,
                           xy_cell: float = XY_CELL, theta_cell: float = THETA_CELL,
                           loop: str = "compiled") -> SearchResult:
    """Hybrid A* under the rules of the paper's published code (docs/hybrid_astar_vs_paper.md).

    Differs from :func:`hybrid_astar` in four rules: x, y cells are ``ceil(x / xy_cell)`` (so a
    coordinate on a multiple of ``xy_cell`` joins the cell below it), heading bins
    ``floor((t mod 2 pi) / theta_cell)``; a passing child replaces the queued node of its cell
    when its ``g + h`` is smaller (at equal ``g``, the one nearer the goal wins); equal ``g + h``
    break on the cell (x, then y, then heading, smallest first); every child is tested, except
    one into a cell a passing sibling already took, and a passing child is dropped afterwards
    when its cell is closed or queued with a ``g + h`` at most its own (it still takes its cell
    from the later siblings). Same stopping rules and iteration count as :func:`hybrid_astar`,
    and the same ``loop`` choice.
    """
    if max_iterations < 0:
        raise ParameterError("max_iterations", "must be >= 0")
    if not (xy_cell > 0 and theta_cell > 0):
        raise ParameterError("xy_cell", "cell sizes must be positive")
    if loop not in LOOPS:
        raise ParameterError("loop", f"expected one of {', '.join(LOOPS)}, got {loop!r}")
    nth = max(1, round(2 * math.pi / theta_cell))
    found = _compiled(checker, loop, max_iterations, xy_cell, theta_cell, nth, "published")
    if found is not None:
        return found
    inf = math.inf
    gx, gy, _ = checker.goal_centre
    step = checker.step_cost
    root = checker.root
    rc, _ = end_cells(np.asarray([root.pose], dtype=float), xy_cell, theta_cell, nth, 1)
    c0 = tuple(rc[0].tolist())
    x, y, _ = root.pose
    f0 = distance(x - gx, y - gy)
    # entries (f, cx, cy, ct, counter, node); a replaced entry has a larger f than its
    # replacement, so it pops after the cell has closed and is skipped
    heap: list[tuple] = [(f0, *c0, 0, root)]
    best_f = {c0: f0}
    closed: set[tuple[int, int, int]] = set()
    counter = iterations = 0
    pop, push = heapq.heappop, heapq.heappush
    requested = interrupt.requested
    while heap and iterations < max_iterations:
        if requested():
            return SearchResult(False, None, iterations, interrupted=True,
                                stop_reason="interrupted")
        entry = pop(heap)
        node = entry[5]
        cell = (entry[1], entry[2], entry[3])
        if cell in closed:
            continue
        closed.add(cell)
        iterations += 1
        if checker.goal_reached(node):
            return SearchResult(True, node, iterations,  # type: ignore[arg-type]
                                stop_reason="goal")
        if checker.in_goal(node.pose):  # a goal candidate the gate refused (certified mode)
            closed.discard(cell)
            best_f.pop(cell, None)
            continue
        g = node.cost + step  # type: ignore[attr-defined]
        cells, xy = end_cells(checker.successors(node), xy_cell, theta_cell, nth, 1)
        xy = xy.tolist()
        untested = list(enumerate(map(tuple, cells.tolist())))
        while untested:  # one round: the first untested child of each cell not yet taken
            batch, later, seen = [], [], set()
            for kc in untested:
                (later if kc[1] in seen else batch).append(kc)
                seen.add(kc[1])
            taken = set()
            for (k, c), child in zip(batch, checker.extend_many(node, [k for k, _ in batch]),
                                     strict=True):
                if child is None:
                    continue
                taken.add(c)
                f = g + distance(xy[k][0] - gx, xy[k][1] - gy)
                if c not in closed and f < best_f.get(c, inf):
                    best_f[c] = f
                    counter += 1
                    push(heap, (f, *c, counter, child))
            untested = [kc for kc in later if kc[1] not in taken]
    return SearchResult(False, None, iterations,
                        stop_reason="iteration-limit" if heap else "exhausted")


def search(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int,
           rules: str = "muexact", loop: str = "compiled") -> SearchResult:
    """:func:`hybrid_astar` in the registry's shape (deterministic: ``rng`` is not used)."""
    return hybrid_astar(checker, max_iterations, rules=rules, loop=loop)


def search_published(checker: PlannerChecker, rng: np.random.Generator,
                     max_iterations: int, loop: str = "compiled") -> SearchResult:
    """:func:`published_hybrid_astar` in the registry's shape (``rng`` is not used)."""
    return published_hybrid_astar(checker, max_iterations, loop=loop)
