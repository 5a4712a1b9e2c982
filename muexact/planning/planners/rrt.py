"""RRT over motion primitives, written against the chance-constraint checker only.

Each iteration samples a target (with probability ``goal_bias`` the goal box centre with heading
pi/2, else a uniform configuration of the region), picks the tree node nearest to it under the
protocol's metric (``0.5 d_xy^2 / max d_xy^2 + 0.5 (1 - cos dtheta)^2 / max (1 - cos)^2``, the
maxima taken over the tree), and asks the checker for that node's child by the primitive whose end
pose is nearest to the target under the same metric (maxima over the candidates), among the
primitives of that node not asked yet. The search stops when an accepted child ends it
(``checker.goal_reached``: in the goal box and, in the certified mode, admitted by the gate; a
refused goal candidate stays out of the tree), or after ``max_iterations`` iterations, or at
the first iteration after a Ctrl-C inside :func:`muexact.interrupt.deferred` (the result is then
marked ``interrupted``). No probability appears here.

``expand="all"`` grows the tree as the paper's published code does instead: the nearest node
(the metric's maxima over the nodes that may still grow; if either maximum is below ``1e-5``,
the first such node) has all its primitives tested at once, the first time it is picked; its
passing children stay with it. Each iteration adds the passing child nearest the target (same
metric, same rule, over those children) as a new tree entry, even if that child is in the tree
already (a repeat costs the iteration; it is never picked while its first copy can grow). A
node with no passing child, and each of its repeats once picked, leaves the nearest-node search.
``expand="published"`` adds the one step of the published code this leaves out: a repeat is an
entry of its own, and the first time it is picked its node's primitives are tested again, on
fresh world draws (``checker.retest``), so a dead end gets another try per repeat.

Example::

    result = rrt(checker, np.random.default_rng(0), max_iterations=5000)
    poses = checker.path(result.goal) if result.solved else []
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.names import RRT_EXPANSIONS
from muexact.planning.contract import Node, PlannerChecker, SearchResult
from muexact.planning.native import rrt_loop
from muexact.planning.native.kernel_binding import binding_for
from muexact.planning.native.rrt_loop import (
    closest_kernel,
    compiled_rrt,
    nearest_kernel,
    pick_primitive,
)

__all__ = ["rrt", "nearest_node", "nearest_entry", "pick_primitive", "warm_up", "GOAL_BIAS",
           "METRIC_PICK", "LOOPS"]

GOAL_BIAS = 0.3
#: where the default loop runs (:func:`rrt`'s ``loop``)
LOOPS = ("compiled", "python")
#: choose the primitive by the nearest-node metric over the candidates (True) or plane distance
METRIC_PICK = True


def nearest_node(xs: np.ndarray, ys: np.ndarray, ts: np.ndarray, qx: float, qy: float,
                 qt: float) -> int:
    """Index of the node nearest to ``(qx, qy, qt)`` under the protocol's normalised metric.

    ``0.5 * d^2 / max d^2 + 0.5 * (1 - cos dtheta)^2 / max (1 - cos dtheta)^2`` (a term whose
    maximum over the tree is 0 drops out); the first index wins ties.

    >>> nearest_node(np.array([0.0, 1.0]), np.array([0.0, 0.0]), np.zeros(2), 0.9, 0.0, 0.0)
    1
    """
    n = len(xs)
    if n == 0 or len(ys) != n or len(ts) != n:
        raise ParameterError("xs", "needs one or more nodes, with equal-length coordinates")
    t = np.asarray(ts, float)
    return int(nearest_kernel(np.asarray(xs, float), np.asarray(ys, float), np.cos(t), np.sin(t),
                        np.ones(n, dtype=np.bool_), n, qx, qy, qt, np.empty((n, 2))))


def nearest_entry(xs: np.ndarray, ys: np.ndarray, ts: np.ndarray, qx: float, qy: float,
                  qt: float) -> int:
    """Index of the entry nearest to ``(qx, qy, qt)`` by the published code's rule.

    The metric of :func:`nearest_node`, except that when either maximum over the entries is
    below ``1e-5`` the first entry wins (``expand="all"`` uses this rule).

    >>> nearest_entry(np.array([0.0, 1.0]), np.array([0.0, 0.0]), np.zeros(2), 0.9, 0.0, 0.0)
    0
    """
    n = len(xs)
    if n == 0 or len(ys) != n or len(ts) != n:
        raise ParameterError("xs", "needs one or more entries, with equal-length coordinates")
    t = np.asarray(ts, float)
    return int(closest_kernel(np.asarray(xs, float), np.asarray(ys, float), np.cos(t), np.sin(t),
                        np.ones(n, dtype=np.bool_), n, qx, qy, qt, np.empty((n, 2))))


def warm_up() -> None:
    """Load (or compile) the RRT's compiled parts, so a timed search does not pay for them."""
    rrt_loop.warm_up()
    nearest_node(np.zeros(1), np.zeros(1), np.zeros(1), 0.0, 0.0, 0.0)
    pick_primitive(np.zeros((1, 3)), 0, 0.0, 0.0, 0.0, False)
    closest_kernel(np.zeros(1), np.zeros(1), np.ones(1), np.zeros(1),
                   np.ones(1, dtype=np.bool_), 1, 0.0, 0.0, 0.0, np.empty((1, 2)))


def rrt(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int = 5000,
        goal_bias: float = GOAL_BIAS, untried: bool = True,
        prune: bool = False, metric: bool = METRIC_PICK, expand: str = "one",
        loop: str = "compiled") -> SearchResult:
    """Grow a tree from ``checker.root`` until a node reaches the goal box.

    ``expand``: ``"one"`` (default) asks one primitive per iteration as below; ``"all"`` tests
    every primitive of the nearest node at once, as the paper's code (module docstring;
    ``untried``, ``prune`` and ``metric`` then do not apply).

    ``untried`` (default): a node's primitives are offered once each, the nearest to the target
    among those not asked yet (else the nearest of all, whose repeat is a wasted iteration);
    ``prune``: a node whose primitives were all asked leaves the nearest-node search;
    ``metric`` (default): "nearest" primitive under the protocol's metric normalised over the
    candidates, else by distance in the plane.

    ``loop``: ``"compiled"`` runs the default loop (``expand="one"``, ``untried``) compiled on
    the checker's arrays when the checker offers them
    (:class:`~muexact.planning.contract.CompiledChecker`, :mod:`muexact.planning.native.rrt_loop`),
    else in Python; ``"python"`` always in Python. Both
    give the same tree, answers, draws and counts (tested).

    Example::

        res = rrt(checker, np.random.default_rng(3))
    """
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) \
            or max_iterations < 0:
        raise ParameterError("max_iterations", "must be a non-negative integer")
    if not 0.0 <= goal_bias <= 1.0:
        raise ParameterError("goal_bias", "must lie in [0, 1]")
    if expand not in RRT_EXPANSIONS:
        raise ParameterError("expand", f"unknown expansion {expand!r}; choose one of "
                                       f"{', '.join(RRT_EXPANSIONS)}")
    if expand in ("all", "published"):
        return _rrt_all(checker, rng, int(max_iterations), goal_bias,
                        retest=expand == "published")
    if loop not in LOOPS:
        raise ParameterError("loop", f"expected one of {', '.join(LOOPS)}, got {loop!r}")
    root = checker.root
    if checker.goal_reached(root):
        return SearchResult(True, root, 0, stop_reason="goal")
    # the compiled loop keeps a node's asked primitives in an int64 bit mask
    binding = (binding_for(checker) if loop == "compiled" and untried
               and checker.n_primitives <= 62 else None)
    if binding is not None:
        return compiled_rrt(checker, binding, rng, int(max_iterations), goal_bias, prune, metric)
    cap = 1024
    xs = np.empty(cap)
    ys = np.empty(cap)
    cs = np.empty(cap)
    sn = np.empty(cap)
    alive = np.ones(cap, dtype=np.bool_)
    scratch = np.empty((cap, 2))
    tried = [0] * cap  # bit k set: primitive k of that tree node was asked
    nodes: list[Node] = [root]
    xs[0], ys[0] = root.pose[0], root.pose[1]
    cs[0], sn[0] = math.cos(root.pose[2]), math.sin(root.pose[2])
    n = 1
    seen = {root.index}
    full = (1 << checker.n_primitives) - 1
    requested = interrupt.requested
    targets = _targets(checker, rng, max_iterations, goal_bias)
    for it, (qx, qy, qt) in enumerate(targets, start=1):
        if requested():  # Ctrl-C inside a deferred region: stop between kernel calls
            return SearchResult(False, None, it - 1, interrupted=True,
                                stop_reason="interrupted")
        j = nearest_kernel(xs, ys, cs, sn, alive, n, qx, qy, qt, scratch)
        if j < 0:  # every node's every primitive was asked: the tree cannot grow
            return SearchResult(False, None, it, stop_reason="exhausted")
        near = nodes[j]
        ends = checker.successors(near)
        if untried:
            k = pick_primitive(ends, tried[j], qx, qy, qt, metric)
            if k < 0:
                continue  # every primitive of this node was asked already
            tried[j] |= 1 << k
            if prune and tried[j] == full:
                alive[j] = False
        else:
            k = pick_primitive(ends, 0, qx, qy, qt, metric)
        child = checker.extend(near, k)
        if child is None or child.index in seen:
            continue  # refused, or a repeat of a pair asked before (already in the tree)
        seen.add(child.index)
        reached = checker.goal_reached(child)
        if not reached and checker.in_goal(child.pose):
            continue  # a goal candidate the checker refused: a dead end, kept out of the tree
        if n == cap:
            cap *= 2
            xs, ys, cs, sn = (np.resize(v, cap) for v in (xs, ys, cs, sn))
            alive = np.resize(alive, cap)
            scratch = np.empty((cap, 2))
            tried.extend([0] * (cap - len(tried)))
        nodes.append(child)
        px, py, pt = child.pose
        xs[n], ys[n], cs[n], sn[n] = px, py, math.cos(pt), math.sin(pt)
        alive[n] = True
        n += 1
        if reached:
            return SearchResult(True, child, it, stop_reason="goal")
    return SearchResult(False, None, max_iterations, stop_reason="iteration-limit")


class _Children:
    """A tree node's passing children (tested once, kept with the node) as the kernel reads them."""

    __slots__ = ("nodes", "xs", "ys", "cs", "sn", "alive", "left", "scratch")

    def __init__(self, nodes: list[Node]) -> None:
        self.nodes = nodes
        k = len(nodes)
        self.xs = np.array([c.pose[0] for c in nodes], dtype=float)
        self.ys = np.array([c.pose[1] for c in nodes], dtype=float)
        t = np.array([c.pose[2] for c in nodes], dtype=float)
        self.cs, self.sn = np.cos(t), np.sin(t)
        self.alive = np.ones(k, dtype=np.bool_)
        self.left = k
        self.scratch = np.empty((max(k, 1), 2))


def _rrt_all(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int,
             goal_bias: float, retest: bool = False) -> SearchResult:
    """:func:`rrt` with ``expand="all"``: the published code's expansion (module docstring).

    The targets come from the same stream, four numbers an iteration, as ``expand="one"``. A
    goal candidate the checker refuses (certified mode) leaves its parent's children for good.
    ``retest`` (``expand="published"``): every entry has children of its own, and an entry
    repeating a node expanded before has them tested again (``checker.retest``).
    """
    root = checker.root
    if checker.goal_reached(root):
        return SearchResult(True, root, 0, stop_reason="goal")
    everything = list(range(checker.n_primitives))
    cap = 1024
    xs = np.empty(cap)
    ys = np.empty(cap)
    cs = np.empty(cap)
    sn = np.empty(cap)
    alive = np.ones(cap, dtype=np.bool_)  # entry may still grow: not picked yet, or has children
    scratch = np.empty((cap, 2))
    entries: list[Node] = [root]  # the tree as a list of entries; a node may appear repeatedly
    xs[0], ys[0] = root.pose[0], root.pose[1]
    cs[0], sn[0] = math.cos(root.pose[2]), math.sin(root.pose[2])
    n = 1
    kids: dict[int, _Children] = {}  # node index (entry index with retest) -> passing children
    expanded: set[int] = set()  # with retest: the nodes expanded once already
    requested = interrupt.requested
    for it, (qx, qy, qt) in enumerate(_targets(checker, rng, max_iterations, goal_bias), start=1):
        if requested():
            return SearchResult(False, None, it - 1, interrupted=True,
                                stop_reason="interrupted")
        j = closest_kernel(xs, ys, cs, sn, alive, n, qx, qy, qt, scratch)
        if j < 0:  # no entry can grow: the tree is finished
            return SearchResult(False, None, it, stop_reason="exhausted")
        near = entries[j]
        slot = j if retest else near.index
        ch = kids.get(slot)
        if ch is None:
            if retest:
                if near.index in expanded:
                    checker.retest(near)  # type: ignore[attr-defined]  # ChanceConstraintChecker
                expanded.add(near.index)
            ch = kids[slot] = _Children(
                [c for c in checker.extend_many(near, everything) if c is not None])
        if ch.left == 0:
            alive[j] = False
            continue
        c = closest_kernel(ch.xs, ch.ys, ch.cs, ch.sn, ch.alive, len(ch.nodes), qx, qy, qt,
                     ch.scratch)
        child = ch.nodes[c]
        reached = checker.goal_reached(child)
        if not reached and checker.in_goal(child.pose):
            ch.alive[c] = False  # a goal candidate the checker refused: never offered again
            ch.left -= 1
            continue
        if n == cap:
            cap *= 2
            xs, ys, cs, sn = (np.resize(v, cap) for v in (xs, ys, cs, sn))
            alive = np.resize(alive, cap)
            scratch = np.empty((cap, 2))
        entries.append(child)
        px, py, pt = child.pose
        xs[n], ys[n], cs[n], sn[n] = px, py, math.cos(pt), math.sin(pt)
        alive[n] = True
        n += 1
        if reached:
            return SearchResult(True, child, it, stop_reason="goal")
    return SearchResult(False, None, max_iterations, stop_reason="iteration-limit")


def _targets(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int,
             goal_bias: float) -> Iterator[tuple[float, float, float]]:
    """The iterations' targets: the goal box centre with probability ``goal_bias``, else a
    uniform configuration of the region; four uniforms an iteration, drawn in blocks (the same
    stream as one draw at a time, in the same order)."""
    x0, y0, x1, y1 = checker.region
    goal = checker.goal_centre
    two_pi = 2.0 * math.pi
    block = max(1, min(max_iterations, 4096))
    left = max_iterations
    while left > 0:
        for r0, r1, r2, r3 in rng.random((block, 4)).tolist()[:left]:
            if r0 < goal_bias:
                yield goal
            else:
                yield x0 + (x1 - x0) * r1, y0 + (y1 - y0) * r2, -math.pi + two_pi * r3
        left -= block
