"""Shared pieces of the exact solvers: time budgets, the best answer so far, SAT calls."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact.errors import ParameterError
from muexact.grid import Cell


class Stop(Exception):
    """Raised inside a solver when its time or node budget runs out."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


class Budget:
    """A wall-clock deadline (and optional node limit) that solvers poll."""

    def __init__(self, time_limit: float | None = None, node_limit: int | None = None) -> None:
        if time_limit is not None and not time_limit > 0:
            raise ParameterError("time_limit", f"must be positive seconds, got {time_limit!r}")
        if node_limit is not None and node_limit < 1:
            raise ParameterError("node_limit", f"must be at least 1, got {node_limit!r}")
        self.start = time.perf_counter()
        self.deadline = None if time_limit is None else self.start + time_limit
        self.node_limit = node_limit
        self.nodes = 0

    def remaining(self) -> float | None:
        """Seconds left, or None without a deadline."""
        return None if self.deadline is None else self.deadline - time.perf_counter()

    def check(self) -> None:
        """Raise :class:`Stop` when the deadline has passed."""
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise Stop("time-limit")

    def tick(self, k: int = 1) -> None:
        """Count ``k`` search nodes and raise :class:`Stop` on either limit."""
        self.nodes += k
        if self.node_limit is not None and self.nodes > self.node_limit:
            raise Stop("node-limit")
        if self.deadline is not None:
            self.check()

    def elapsed(self) -> float:
        """Seconds since the budget was created."""
        return time.perf_counter() - self.start


@dataclass
class Incumbent:
    """The best answer found so far (kept up to date so a time-out never loses it)."""

    path: tuple[Cell, ...] | None = None
    p_coll: Fraction | None = None
    cost: int | None = None
    lower: Any = None  # a proven bound on the objective (cost or p_coll), when known
    stats: dict[str, Any] = field(default_factory=dict)

    def offer(self, path: tuple[Cell, ...], p: Fraction, objective: str) -> bool:
        """Keep ``path`` if it beats the current one for ``objective``; True when kept."""
        cost = len(path) - 1
        if self.path is not None:
            if objective == "min-risk" and (p, cost) >= (self.p_coll, self.cost):
                return False
            if objective != "min-risk" and (cost, p) >= (self.cost, self.p_coll):
                return False
        self.path, self.p_coll, self.cost = path, p, cost
        return True


def sat_solve(solver: Any, budget: Budget, interruptible: bool) -> bool:
    """One SAT call that respects the budget as far as the solver allows.

    An ``interruptible`` solver (glucose4) runs ``solve_limited`` in a worker thread, which
    releases the GIL; at the deadline or on Ctrl-C it is interrupted and :class:`Stop` or
    KeyboardInterrupt is raised at once. cadical195 in python-sat can be neither interrupted nor
    left running (it keeps the GIL for the whole call), so it is called directly and the budget is
    checked when it returns; Ctrl-C then takes effect as soon as the call ends.
    """
    if not interruptible:
        result = bool(solver.solve())
        budget.check()
        return result
    box: dict[str, Any] = {}

    def work() -> None:
        try:
            box["r"] = solver.solve_limited(expect_interrupt=True)
        except BaseException as exc:  # pragma: no cover - re-raised below
            box["e"] = exc

    th = threading.Thread(target=work, name="muexact-sat", daemon=True)
    th.start()
    try:
        while th.is_alive():
            rem = budget.remaining()
            if rem is not None and rem <= 0:
                raise Stop("time-limit")
            th.join(0.05 if rem is None else min(0.05, max(rem, 0.001)))
    except BaseException:
        solver.interrupt()
        th.join()
        raise
    if "e" in box:
        raise box["e"]
    if box.get("r") is None:
        raise Stop("time-limit")
    return bool(box["r"])
