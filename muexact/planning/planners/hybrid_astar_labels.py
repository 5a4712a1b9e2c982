"""Hybrid A* with risk labels (planner ``hybrid-astar-labels``): search states are (bin, hits).

Hybrid A* (:mod:`muexact.planning.planners.hybrid_astar`) expands each (cell, heading) bin once, so
the first path into a bin blocks every other, whatever it has hit: on the 3-SAT scenes
(docs/reduction.md) a closed bin forgets which door of a wall the path took, and at small ``p_max``
the first, often riskiest, path into a bin is the only one kept. Here the search state
is (bin, what the path has hit): a *label* is an accepted node with its cost ``g`` and its hit set
``checker.hit_set(node)`` (our checker: the pool worlds the path collides in, its complete memo
row, asked for only when a comparison needs it: a label alone in its bin costs no fill). A label
is pruned only when another label of the same bin costs no more **and** has hit a subset: that
one is at least as cheap and, in every world, at least as safe, so on a lattice (all poses of a
bin equal, e.g. the exactness tests' scenes) no path within ``p_max`` is lost.
This is the label setting of the exact grid solver (:mod:`muexact.exact.solvers.labels`) on the
continuous planner.

Search. Best first on ``g + h`` (ties: ``h``, then insertion order, the first made first or,
``ties="last"``, the last); ``h`` is the Euclidean distance to the goal box centre
(``heuristic="centre"``, Hybrid A*'s) times ``weight`` (1 by default; more often finds a path in
fewer expansions and gives up optimality, not completeness: pruning stays dominance only) or 0
(``"zero"``: Dijkstra, optimal on a lattice whatever the goal box). An iteration is one
expansion of a live label; the search stops when an expanded label ends it
(``checker.goal_reached``; a goal candidate the gate refused is dropped, and its bin takes other
labels again), when no live label is left (``exhausted``), after ``max_iterations`` expansions,
or on a Ctrl-C. A child is not tested when a label of its bin already costs no more and has hit
a subset of the *parent's* hits (the child hits at least those); children of one node into one
bin are tested one per round, the next only if the earlier ones left it undominated.

Limits (``stop_reason="limit"``): at most ``labels_per_cell`` live labels per bin (a further
undominated label is dropped, and a search that then runs out of labels reports ``limit``,
not ``exhausted``, as it may have dropped the way through), and at most ``max_labels``
accepted children in all (each is a checker node with a memo row of ``pool`` bytes: the
memory bound; the search stops there).

Example::

    result = hybrid_astar_labels(checker, max_iterations=5000)
    result.stop_reason            # "goal", "exhausted", "iteration-limit", "limit", ...
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.planning.contract import Node, PlannerChecker, SearchResult
from muexact.planning.native.hybrid_astar_loop import cell_of, distance, end_cells

__all__ = ["hybrid_astar_labels", "search", "warm_up", "LABELS_PER_CELL", "MAX_LABELS",
           "HEURISTICS", "TIES", "XY_CELL", "THETA_CELL"]

XY_CELL = 0.25
THETA_CELL = math.pi / 2
#: live labels a bin keeps at most (see the module docstring): 4 keeps the search within the
#: Table I protocol's 5000 iterations on the four problems at p_max 0.25 (64 did not on HG-HU:
#: docs/table1.md); the reduced 3-SAT scenes were solved with 64 (docs/ground-truth.md)
LABELS_PER_CELL = 4
#: accepted children a search makes at most (memory: one memo row of ``pool`` bytes each)
MAX_LABELS = 200_000
#: ``h``: Euclidean distance to the goal box centre, or none (Dijkstra)
HEURISTICS = ("centre", "zero")
#: among labels of equal ``g + h`` and ``h``: the first made first (breadth over hit sets) or the
#: last made first (one hit set followed to its end before the next: depth first over them)
TIES = ("first", "last")


class _Label:
    """One label: a node, its cost, its bin, its hit set and whether it is still live."""

    __slots__ = ("node", "cost", "cell", "bits", "alive")

    def __init__(self, node: Node, cell: tuple[int, int, int], bits: int | None) -> None:
        self.node = node
        self.cost = node.cost
        self.cell = cell
        self.bits = bits
        self.alive = True


def warm_up() -> None:
    """Load (or compile) the kernels this planner reaches beyond the checker's test."""
    from muexact.planning.native import hit_rows, hybrid_astar_loop

    hybrid_astar_loop.warm_up()
    hit_rows.fill_rows(np.zeros(0, dtype=np.int64), np.zeros((1, 1), dtype=np.int8),
                       np.full(1, -1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                       np.zeros(1, dtype=np.int64), np.zeros((1, 1, 3, 2)), np.zeros((1, 1, 4)),
                       np.zeros((1, 4)), np.full(1, 3, dtype=np.int64),
                       np.zeros(2, dtype=np.int64), np.zeros((0, 3, 2)),
                       np.zeros(0, dtype=np.int64), np.zeros((0, 4)))


def hybrid_astar_labels(checker: PlannerChecker, max_iterations: int = 5000,
                        xy_cell: float = XY_CELL, theta_cell: float = THETA_CELL,
                        labels_per_cell: int = LABELS_PER_CELL, max_labels: int = MAX_LABELS,
                        heuristic: str = "centre", ties: str = "first",
                        weight: float = 1.0) -> SearchResult:
    """Label-setting best-first search on (bin, hit set) from ``checker.root`` to the goal box.

    See the module docstring; ``stop_reason`` is always set.

    Example::

        res = hybrid_astar_labels(checker, heuristic="zero")
        cost = res.goal.cost if res.solved else None
    """
    if isinstance(max_iterations, bool) or max_iterations < 0:
        raise ParameterError("max_iterations", "must be >= 0")
    if not (xy_cell > 0 and theta_cell > 0):
        raise ParameterError("xy_cell", "cell sizes must be positive")
    for name, value in (("labels_per_cell", labels_per_cell), ("max_labels", max_labels)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ParameterError(name, f"must be a positive integer, got {value!r}")
    if heuristic not in HEURISTICS:
        raise ParameterError("heuristic", f"expected one of {', '.join(HEURISTICS)}, got "
                                          f"{heuristic!r}")
    if ties not in TIES:
        raise ParameterError("ties", f"expected one of {', '.join(TIES)}, got {ties!r}")
    tick = 1 if ties == "first" else -1
    if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not weight >= 1:
        raise ParameterError("weight", f"must be a number >= 1, got {weight!r}")
    nth = max(1, round(2 * math.pi / theta_cell))
    gx, gy, _ = checker.goal_centre
    use_h = heuristic == "centre"
    step = checker.step_cost
    root = checker.root
    x, y, t = root.pose
    h0 = weight * distance(x - gx, y - gy) if use_h else 0.0
    c0 = cell_of(x, y, t, xy_cell, theta_cell, nth)
    hit_set = checker.hit_set

    def bits_of(lab: _Label) -> int:
        """A label's hit set, asked of the checker the first time a comparison needs it."""
        b = lab.bits
        if b is None:
            b = lab.bits = hit_set(lab.node)
        return b

    first = _Label(root, c0, None)
    bins: dict[tuple[int, int, int], list[_Label]] = {c0: [first]}
    heap: list[tuple[float, float, int, _Label]] = [(h0, h0, 0, first)]
    counter = iterations = accepted = 0
    dropped = False  # a label refused for want of room: exhaustion is then the limit's doing
    pop, push = heapq.heappop, heapq.heappush
    requested = interrupt.requested
    goal_reached, in_goal = checker.goal_reached, checker.in_goal
    successors, extend_many = checker.successors, checker.extend_many
    no_labels: list[_Label] = []

    def undominated(kcs: list[tuple[int, tuple[int, int, int]]], g: float, parent: _Label,
                    pbits: int | None) -> tuple[list[tuple[int, tuple[int, int, int]]],
                                                int | None]:
        """The children ``(k, bin)`` of ``parent`` (cost ``g``) that no label of their bin
        dominates before their test (a label costs at most ``g`` and has hit a subset of the
        parent's hits ``pbits``, asked for the first time one is needed)."""
        out = []
        for kc in kcs:
            for old in bins.get(kc[1], no_labels):
                if old.cost <= g:
                    if pbits is None:
                        pbits = bits_of(parent)
                    ob = old.bits
                    if ob is None:
                        ob = bits_of(old)
                    if ob | pbits == pbits:
                        break
            else:
                out.append(kc)
        return out, pbits

    while heap and iterations < max_iterations:
        if requested():
            return SearchResult(False, None, iterations, interrupted=True,
                                stop_reason="interrupted")
        lab = pop(heap)[3]
        if not lab.alive:
            continue
        iterations += 1
        node = lab.node
        if goal_reached(node):
            return SearchResult(True, node, iterations, stop_reason="goal")
        if in_goal(node.pose):  # refused by the gate: a dead end that frees its bin
            lab.alive = False
            bins[lab.cell].remove(lab)
            continue
        g = node.cost + step
        cells, xy = end_cells(successors(node), xy_cell, theta_cell, nth, 0)
        waiting, pbits = undominated(list(enumerate(map(tuple, cells.tolist()))), g, lab,
                                     lab.bits)
        xyl = None
        while waiting:
            batch, rest, taken = [], [], set()
            for kc in waiting:
                (rest if kc[1] in taken else batch).append(kc)
                taken.add(kc[1])
            children = extend_many(node, [k for k, _ in batch])
            for (k, c), child in zip(batch, children, strict=True):
                if child is None:
                    continue
                accepted += 1
                here = bins.get(c)
                if here is None:
                    here = bins[c] = []
                bits = None
                if here:  # compared with the bin's labels: its hit set is needed now
                    bits = hit_set(child)
                    keep, gone = [], []
                    dominated = False
                    for old in here:
                        ob = old.bits
                        if ob is None:
                            ob = bits_of(old)
                        if old.cost <= g and ob | bits == bits:
                            dominated = True  # the bin is unchanged
                            break
                        (gone if g <= old.cost and ob | bits == ob else keep).append(old)
                    if dominated:
                        continue
                    for old in gone:  # the new label evicts those it dominates
                        old.alive = False
                    here[:] = keep
                    if len(keep) >= labels_per_cell:
                        dropped = True
                        continue
                new = _Label(child, c, bits)  # bits None: the bin was empty, found when needed
                here.append(new)
                if xyl is None:
                    xyl = xy.tolist()
                h = weight * distance(xyl[k][0] - gx, xyl[k][1] - gy) if use_h else 0.0
                counter += tick
                push(heap, (g + h, h, counter, new))
            if accepted >= max_labels:
                return SearchResult(False, None, iterations, stop_reason="limit")
            waiting, pbits = undominated(rest, g, lab, pbits)
    if heap and iterations >= max_iterations and any(e[3].alive for e in heap):
        return SearchResult(False, None, iterations, stop_reason="iteration-limit")
    return SearchResult(False, None, iterations, stop_reason="limit" if dropped else "exhausted")


def search(checker: PlannerChecker, rng: np.random.Generator, max_iterations: int,
           labels_per_cell: int = LABELS_PER_CELL, max_labels: int = MAX_LABELS,
           heuristic: str = "centre", xy_cell: float = XY_CELL,
           theta_cell: float = THETA_CELL, ties: str = "first",
           weight: float = 1.0) -> SearchResult:
    """:func:`hybrid_astar_labels` in the registry's shape (deterministic: ``rng`` is unused)."""
    return hybrid_astar_labels(checker, max_iterations, xy_cell, theta_cell, labels_per_cell,
                               max_labels, heuristic, ties, weight)
