"""A checker's state as arrays for a compiled planner loop, and the way back to the checker.

:func:`binding_for` makes one for a checker that offers the optional compiled-checker contract
(:class:`~muexact.planning.contract.CompiledChecker`);
:mod:`muexact.planning.native.hybrid_astar_loop`
and :mod:`muexact.planning.native.rrt_loop` run on it. It reads and writes the checker only through
that contract's public members, so nothing is copied per call.

Example::

    binding = binding_for(checker)   # None: the checker has no arrays (run the Python loop)
    arrays = binding.arrays()        # hand to the compiled loop; then binding.adopt()
"""

from __future__ import annotations

from typing import Any

import numpy as np

from muexact.planning.contract import CompiledChecker, Node
from muexact.planning.native.kernel_arrays import (
    COUNTERS,
    DPOS,
    LOG,
    NODES,
    SEG_END,
    LoopArrays,
    TreeArrays,
)

__all__ = ["KernelBinding", "binding_for", "grown"]


def binding_for(checker: object) -> KernelBinding | None:
    """A :class:`KernelBinding` on ``checker`` where a compiled loop may run on its arrays
    (the checker offers :class:`~muexact.planning.contract.CompiledChecker` and its
    ``kernel_ready()`` says yes), else None."""
    # the class is asked, never the instance (a stand-in may refuse unknown attributes)
    if issubclass(type(checker), CompiledChecker) and checker.kernel_ready():  # type: ignore[attr-defined]
        return KernelBinding(checker)  # type: ignore[arg-type]
    return None


class KernelBinding:
    """A checker's state as arrays for a compiled planner loop, and the way back.

    The loop receives :meth:`arrays` (a :class:`~muexact.planning.native.kernel_arrays.LoopArrays`),
    grows the tree in them exactly as the checker's ``extend_many`` would (the same kernels,
    draws and counts) and returns to Python whenever the checker must act: for more world draws
    (:meth:`reserve_draws`), more room (:meth:`reserve_space`), or a goal candidate. Before any
    Python call on the checker, :meth:`adopt` turns the new rows into :class:`Node` objects and
    answers, and hands them and the counters back. The loop never reads the test's meaning: it
    passes the checker's arrays to ``kernels.test_batch`` untouched.

    ``tree.counters`` (int64) holds the checker's counters while the loop runs, at the indices of
    :data:`~muexact.planning.native.kernel_arrays.COUNTERS`; the rest of ``tree`` one row per node.
    """

    def __init__(self, checker: CompiledChecker) -> None:
        self.checker = checker
        cap = checker.kernel_arrays().memo.state.shape[0]
        self.counters = np.zeros(len(COUNTERS), dtype=np.int64)
        self.tpose = np.zeros((cap, 3))
        self.tcost = np.zeros(cap)
        self.tdepth = np.zeros(cap, dtype=np.int64)
        self.tprim = np.full(cap, -1, dtype=np.int64)
        for node in checker.kernel_nodes():
            self._put(node)
        self.log = np.zeros((max(64, 4 * cap), 3), dtype=np.int64)
        self._load()

    def _put(self, node: Node) -> None:
        i = node.index
        self.tpose[i] = node.pose
        self.tcost[i] = node.cost
        self.tdepth[i] = node.depth
        self.tprim[i] = node.primitive

    def _load(self) -> None:
        """The checker's counters into ``counters`` (the log starts empty)."""
        values = self.checker.kernel_counters()
        self.counters[:] = [values[name] for name in COUNTERS[:LOG]] + [0]

    def _counter_values(self) -> dict[str, int]:
        return dict(zip(COUNTERS[:LOG], self.counters[:LOG].tolist(), strict=True))

    @property
    def goal_box(self) -> tuple[float, float, float, float]:
        """The goal box ``(x_min, x_max, y_min, y_max)``, half-open as ``in_goal`` reads it."""
        return self.checker.kernel_goal()[0]

    @property
    def gated(self) -> bool:
        """Whether a goal candidate must be put to the checker's goal gate."""
        return self.checker.kernel_goal()[1]

    def arrays(self) -> LoopArrays:
        """What the loop takes; asked again after every reserve (arrays may be replaced)."""
        return LoopArrays(TreeArrays(self.counters, self.tpose, self.tcost, self.tdepth,
                                     self.tprim, self.log), self.checker.kernel_arrays())

    def node(self, index: int) -> Node:
        """Accepted node ``index`` (after :meth:`adopt`)."""
        return self.checker.kernel_nodes()[index]

    def adopt(self) -> None:
        """Make the checker what the Python calls would have made it: nodes, answers, counters."""
        c = self.checker
        cv = self.counters
        n = int(cv[NODES])
        have = len(c.kernel_nodes())
        new = []
        if n > have:
            par = c.kernel_arrays().memo.parent[have:n].tolist()
            poses = self.tpose[have:n].tolist()
            prims = self.tprim[have:n].tolist()
            depths = self.tdepth[have:n].tolist()
            costs = self.tcost[have:n].tolist()
            new = [Node(i, tuple(poses[j]), par[j], prims[j], depths[j],  # type: ignore[arg-type]
                        costs[j]) for j, i in enumerate(range(have, n))]
        answers = [(p, k, r) for p, k, r in self.log[:int(cv[LOG])].tolist()]
        cv[LOG] = 0
        c.adopt_kernel_run(new, answers, self._counter_values())

    def reserve_draws(self, tests: int) -> None:
        """More world draws for ``tests`` tests, as the checker takes them (same condition,
        same block): the stream is the Python path's."""
        self.counters[DPOS] = self.checker.reserve_draws(tests, int(self.counters[DPOS]))

    def reserve_space(self, rows: int, poses: int, depth: int, answers: int) -> None:
        """Room for ``rows`` node rows, ``poses`` more poses, a walk ``depth`` deep (as the
        Python path reserves it) and ``answers`` more log rows."""
        self.checker.reserve_space(rows, poses, depth, int(self.counters[SEG_END]))
        cap = self.checker.kernel_arrays().memo.state.shape[0]
        self.tpose, self.tcost, self.tdepth = (grown(a, cap)
                                               for a in (self.tpose, self.tcost, self.tdepth))
        self.tprim = grown(self.tprim, cap, -1)
        self.log = grown(self.log, int(self.counters[LOG]) + answers)


def grown(a: np.ndarray, rows: int, fill: Any = 0) -> np.ndarray:
    """``a`` itself if it has ``rows`` rows, else a copy with at least ``rows`` (doubling), the
    new rows ``fill``.

    >>> grown(np.arange(2), 3).tolist()
    [0, 1, 0, 0]
    """
    if a.shape[0] >= rows:
        return a
    out = np.full((max(rows, 2 * a.shape[0]),) + a.shape[1:], fill, dtype=a.dtype)
    out[:a.shape[0]] = a
    return out
