"""Shared pieces of the exact solvers: time budgets, the best answer so far, SAT calls."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.exact.grid import Cell

#: an unreachable distance (larger than any path on a grid of at most 2^24 cells)
INF = 1 << 60


class Stop(Exception):
    """Raised inside a solver when its time or node budget runs out or Ctrl-C asks it to stop.

    ``reason``: ``time-limit``, ``node-limit`` or ``interrupted``.
    """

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

    def should_stop(self) -> str | None:
        """``interrupted`` after Ctrl-C (see :mod:`muexact.interrupt`), ``time-limit`` past the
        deadline, else None."""
        if interrupt.requested():
            return "interrupted"
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            return "time-limit"
        return None

    def check(self) -> None:
        """Raise :class:`Stop` after Ctrl-C or when the deadline has passed."""
        reason = self.should_stop()
        if reason is not None:
            raise Stop(reason)

    def tick(self, k: int = 1) -> None:
        """Count ``k`` search nodes and raise :class:`Stop` on any limit or Ctrl-C."""
        self.nodes += k
        if self.node_limit is not None and self.nodes > self.node_limit:
            raise Stop("node-limit")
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


#: seconds between two looks at the clock and at Ctrl-C while a SAT call runs
POLL_S = 0.05
#: CaDiCaL conflicts per slice: the first, and the bounds of the adaptive slice size
SLICE_FIRST, SLICE_MIN, SLICE_MAX = 5_000, 200, 50_000_000
#: the wall time one CaDiCaL slice aims at (the latency of Ctrl-C and of the deadline)
SLICE_TARGET_S = 0.25


def _run_beside(call: Callable[[], Any], budget: Budget, stop: Callable[[], None] | None) -> Any:
    """Run ``call`` in a worker thread while this thread watches the deadline and Ctrl-C.

    At the first stop reason ``stop`` (if given) is called once; either way the worker is waited
    for, so the call's value (or exception) is returned only once nothing uses the solver. The
    wait is on an Event set by the worker, never on ``Thread.join``: in Python 3.11 a
    KeyboardInterrupt inside ``join`` marks a still running thread as stopped (bpo-45274), and
    the solver was then freed under the running call (the segmentation fault of issue 9).
    """
    box: dict[str, Any] = {}
    done = threading.Event()

    def work() -> None:
        try:
            box["r"] = call()
        except BaseException as exc:  # re-raised in the caller's thread below
            box["e"] = exc
        finally:
            done.set()

    th = threading.Thread(target=work, name="muexact-sat", daemon=True)
    stopped = False
    with interrupt.deferred():
        th.start()
        while not done.wait(POLL_S):
            if not stopped and budget.should_stop() is not None:
                stopped = True
                if stop is not None:
                    stop()
        # the worker has ended here: nothing of the solver is in use any more
    if "e" in box:
        raise box["e"]
    return box.get("r")


def sat_solve(solver: Any, budget: Budget, interruptible: bool) -> bool:
    """One SAT call that respects the deadline and Ctrl-C; raises :class:`Stop` on either.

    The C call never runs on the main thread, so python-sat never installs its own SIGINT
    handler (which ``longjmp``s out of the solver: ``pysolvers.error: Caught keyboard
    interrupt``, with the solver left broken). An ``interruptible`` solver (glucose4) runs one
    ``solve_limited(expect_interrupt=True)``, which releases the GIL, and is interrupted at the
    deadline or on a stop request. cadical195 in python-sat can be neither interrupted nor run
    beside Python (it keeps the GIL for the whole call), so it runs in slices of a conflict
    budget (about :data:`SLICE_TARGET_S` seconds each, sized adaptively); between slices the
    deadline and Ctrl-C are looked at. Learnt clauses and the proof carry over between slices.
    """
    if interruptible:
        r = _run_beside(lambda: solver.solve_limited(expect_interrupt=True), budget,
                        solver.interrupt)
        if r is None:
            raise Stop(budget.should_stop() or "time-limit")
        return bool(r)
    conflicts = SLICE_FIRST
    while True:
        reason = budget.should_stop()
        if reason is not None:
            raise Stop(reason)
        solver.conf_budget(conflicts)
        t0 = time.perf_counter()
        r = _run_beside(solver.solve_limited, budget, None)
        if r is not None:
            return bool(r)
        took = time.perf_counter() - t0
        if took < SLICE_TARGET_S / 2:
            conflicts = min(SLICE_MAX, conflicts * 2)
        elif took > SLICE_TARGET_S * 1.5:
            conflicts = max(SLICE_MIN, conflicts // 2)
