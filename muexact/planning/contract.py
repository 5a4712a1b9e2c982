"""The planner contract: what a planner may use of the checker, and what it hands back.

A planner is an ordinary deterministic search (its own random numbers come from the generator
it is given); all probability stays behind :class:`PlannerChecker`. The protocol lists exactly
the members the built-in planners (``rrt``, ``hybrid_astar``, ``examples_greedy``,
``hybrid_astar_labels``) use, and the tests run every registered built-in planner against a checker
that exposes nothing else. :class:`~muexact.planning.check.checker.ChanceConstraintChecker`
satisfies it; the caller of a planner (:func:`~muexact.planning.plan`) also reads
``checker.path(node)`` and the counters, which are not the planner's business.

A planner has the shape of :class:`Planner` and joins :func:`muexact.planning.plan` (and so
``muexact plan --planner``) through :func:`muexact.planning.registry.register_planner`.

This module imports nothing heavy (no numpy), so the command line may import it to list names.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np

    from muexact.planning.native.kernel_arrays import CheckerArrays

__all__ = ["Node", "SearchResult", "PlannerChecker", "CompiledChecker", "Planner",
           "STOP_REASONS"]

#: why a search stopped (``SearchResult.stop_reason``): it reached a goal the checker accepted;
#: its frontier ran out (open list exhausted, nothing left to expand); it used all its
#: iterations; it ran out of time; a Ctrl-C stopped it; it hit a documented limit of its own
#: (labels per cell, memory); ``plan()`` adds "goal-refused" when a planner stopped on a goal
#: box pose (``in_goal``) whose path the certification gate then refused
STOP_REASONS = ("goal", "exhausted", "iteration-limit", "time-limit", "interrupted", "limit",
                "goal-refused")


@dataclass(frozen=True, slots=True)
class Node:
    """One configuration of a search tree: the end of the path start -> ... -> this node.

    ``index`` is the checker's id of the node, ``parent`` the parent's id (-1 for the root),
    ``primitive`` the primitive that produced it (-1 for the root), ``cost`` the travelled length.
    """

    index: int
    pose: tuple[float, float, float]
    parent: int
    primitive: int
    depth: int
    cost: float


@dataclass(frozen=True)
class SearchResult:
    """What a search returns: the goal node (``None`` if not solved) and iterations used.

    ``interrupted``: the search stopped early on a Ctrl-C (see :mod:`muexact.interrupt`).
    ``stop_reason``: one of :data:`STOP_REASONS`, or ``None`` when the planner does not say
    (the caller then infers it from ``solved``, ``interrupted`` and ``iterations``).
    """

    solved: bool
    goal: Node | None
    iterations: int
    interrupted: bool = False
    stop_reason: str | None = None


class PlannerChecker(Protocol):
    """The checker as a planner sees it (OMPL's state-validity checker and motion validator).

    - ``root``: the start node; ``region``: ``(x_min, y_min, x_max, y_max)``;
      ``goal_centre``: ``(x, y, heading)`` of the goal box centre; ``n_primitives``: how many
      motion primitives a node has; ``step_cost``: the length of one primitive;
    - ``successors(node)``: the primitives' end poses from ``node``, a ``(n_primitives, 3)`` array;
    - ``extend(node, k)``: the child by primitive ``k`` if its whole path passes the chance
      constraint, else ``None`` (asking again returns the first answer);
      ``extend_many(node, ks)``: the same for several primitives of one node, in order;
    - ``goal_reached(node)``: whether ``node`` ends the search (its pose is in the goal box
      and, in the certified mode, fresh samples certify its path: see
      :mod:`muexact.planning.check.gate`); the goal test a planner should use;
    - ``in_goal(pose)``: whether a pose's (x, y) lies in the goal box (geometry only; a planner
      that stops on it instead of ``goal_reached`` has its goal gated once by ``plan()``);
    - ``hit_set(node)``: what ``node``'s path collides with, as an int bit set (our checker:
      bit ``w`` for pool world ``w``); a path whose set is a subset of another's is at least as
      safe, which ``hybrid-astar-labels`` prunes on.
    """

    @property
    def root(self) -> Node: ...

    @property
    def region(self) -> tuple[float, float, float, float]: ...

    @property
    def goal_centre(self) -> tuple[float, float, float]: ...

    @property
    def n_primitives(self) -> int: ...

    @property
    def step_cost(self) -> float: ...

    def successors(self, node: Node) -> np.ndarray: ...

    def extend(self, node: Node, primitive: int) -> Node | None: ...

    def extend_many(self, node: Node, primitives: Iterable[int]) -> list[Node | None]: ...

    def goal_reached(self, node: Node) -> bool: ...

    def in_goal(self, pose: Sequence[float]) -> bool: ...

    def hit_set(self, node: Node) -> int: ...


#: the members of :class:`PlannerChecker`, for tests that hide everything else
PLANNER_CHECKER_MEMBERS = ("root", "region", "goal_centre", "n_primitives", "step_cost",
                           "successors", "extend", "extend_many", "goal_reached", "in_goal",
                           "hit_set")


@runtime_checkable
class CompiledChecker(Protocol):
    """Optional, beside :class:`PlannerChecker`: a checker whose state a compiled planner loop
    may grow in place.

    The built-in planners run their loops compiled on a checker whose class offers these
    methods (read through a :class:`~muexact.planning.native.kernel_binding.KernelBinding`, which
    tests the class, never the instance), and in Python, through :class:`PlannerChecker`
    alone, on any other; both give the same search (tested). The loop must do exactly what
    ``extend_many`` would: the same kernels on the same arrays, the same draws, answers and
    counts.

    - ``kernel_ready()``: whether a compiled loop may run now (else the planner's calls must be
      made, e.g. a subclass overrides them);
    - ``kernel_arrays()``: the live arrays (a :class:`~muexact.planning.native.kernel_arrays
      .CheckerArrays`), asked again after each reserve;
    - ``kernel_nodes()``: the accepted nodes, by index;
    - ``kernel_goal()``: the goal box ``(x_min, x_max, y_min, y_max)``, half-open as
      ``in_goal`` reads it, and whether a goal candidate must be put to ``goal_reached`` (a
      gate) rather than end the search;
    - ``kernel_counters()``: the counters a loop advances, by name (``dpos``, ``seg_end``,
      ``nodes``, ``checks``, ``memo_misses``, ``tests``, ``samples``, ``refused_static``,
      ``refused_test``);
    - ``adopt_kernel_run(nodes, answers, counters)``: take back the nodes a loop accepted, its
      answers ``(parent, primitive, child index or -1)`` and its counters;
    - ``reserve_draws(tests, dpos) -> dpos`` and ``reserve_space(rows, poses, depth, seg_end)``:
      room in the draws and the arrays, as ``extend_many`` makes it.
    """

    def kernel_ready(self) -> bool: ...

    def kernel_arrays(self) -> CheckerArrays: ...

    def kernel_nodes(self) -> Sequence[Node]: ...

    def kernel_goal(self) -> tuple[tuple[float, float, float, float], bool]: ...

    def kernel_counters(self) -> dict[str, int]: ...

    def adopt_kernel_run(self, nodes: list[Node], answers: list[tuple[int, int, int]],
                         counters: dict[str, int]) -> None: ...

    def reserve_draws(self, tests: int, dpos: int) -> int: ...

    def reserve_space(self, rows: int, poses: int, depth: int, seg_end: int) -> None: ...


#: the members of :class:`CompiledChecker`
COMPILED_CHECKER_MEMBERS = ("kernel_ready", "kernel_arrays", "kernel_nodes", "kernel_goal",
                            "kernel_counters", "adopt_kernel_run", "reserve_draws",
                            "reserve_space")


class Planner(Protocol):
    """A search: ``planner(checker, rng, max_iterations) -> SearchResult``.

    ``rng`` is the planner's own stream (a deterministic search ignores it); the search stops
    after at most ``max_iterations`` iterations and should poll
    :func:`muexact.interrupt.requested` once per iteration to stop on a Ctrl-C.
    """

    def __call__(self, checker: PlannerChecker, rng: np.random.Generator,
                 max_iterations: int, /) -> SearchResult: ...
