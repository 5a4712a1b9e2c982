"""Two planners to show the oracle at work: an exact one (passes) and a broken one (caught).

``most_likely_planner`` is the classic mistake the oracle exists to catch: it takes each map's
most likely scenario as the truth, plans the shortest path around those obstacles only, and
ignores every other scenario's risk.
"""

from __future__ import annotations

from collections import deque
from fractions import Fraction

from muexact.exact.grid import Cell, GridProblem
from muexact.exact.solvers import solve


def exact_planner(problem: GridProblem, p_max: Fraction, seed: int) -> list[list[int]] | None:
    """The cheapest path with ``p_coll <= p_max`` (exact labels; no certificate), or None."""
    del seed  # deterministic
    sol = solve(problem, "min-cost", "bnb", certify=False)
    return None if sol.path is None else [list(a) for a in sol.path]


def most_likely_planner(problem: GridProblem, p_max: Fraction,
                        seed: int) -> list[list[int]] | None:
    """Broken on purpose: the shortest path avoiding each map's most likely scenario's cells."""
    del p_max, seed
    blocked: set[Cell] = set()
    for m in problem.maps:
        top = max(range(len(m.scenarios)), key=lambda j: m.scenarios[j].p)
        for o in m.scenarios[top].obstacles:
            blocked.update(o.cells)

    def free(a: Cell) -> bool:
        return not any(c in blocked for c in problem.placement(a))

    if not free(problem.start):
        return None
    prev: dict[Cell, Cell | None] = {problem.start: None}
    queue = deque([problem.start])
    while queue:
        a = queue.popleft()
        if a in problem.goal_set:
            path = []
            cur: Cell | None = a
            while cur is not None:
                path.append([cur[0], cur[1]])
                cur = prev[cur]
            return path[::-1]
        for b in problem.neighbours(a):
            if b not in prev and free(b):
                prev[b] = a
                queue.append(b)
    return None
