"""The checker's state as arrays for a compiled planner loop, and the way back to the checker.

:meth:`ChanceConstraintChecker.kernel_binding <muexact.planning.checker.ChanceConstraintChecker
.kernel_binding>` makes one; :mod:`muexact.planning.hybrid_astar_loop` and
:mod:`muexact.planning.rrt_loop` run on it. It reads and
writes the checker's own arrays and counters (the checker's private state, on purpose: it is
the checker's other face, for compiled callers), so nothing is copied per call.

Example::

    binding = checker.kernel_binding()
    arrays = binding.arrays()   # hand to the compiled loop; then binding.adopt()
"""

from __future__ import annotations

from typing import Any

import numpy as np

from muexact.planning.contract import Node

__all__ = ["KernelBinding", "grown", "typed_arrays"]


class KernelBinding:
    """A checker's state as arrays for a compiled planner loop, and the way back.

    The loop receives :meth:`arrays` (in the order of :data:`ARRAYS`), grows the tree in them
    exactly as :meth:`ChanceConstraintChecker.extend_many` would (the same kernels, draws and
    counts) and returns to Python whenever the checker must act: for more world draws
    (:meth:`reserve_draws`, the same condition and block size as the Python path, so the random
    stream is unchanged), more room (:meth:`reserve_space`), or a goal candidate. Before any
    Python call on the checker, :meth:`adopt` turns the new rows into :class:`Node` objects and
    answers, and copies the counters back. The loop never reads the test's meaning: it passes
    the table and the pool to ``kernels.test_batch`` untouched.

    ``cv`` (int64) holds the checker's counters while the loop runs, at the indices of
    :data:`COUNTERS`; ``tpose``, ``tcost``, ``tdepth``, ``tprim`` (one row per node) the accepted
    nodes' end pose, cost, depth and primitive; ``log`` (rows ``parent, primitive, child row or
    -1``) every answer given, in the order the Python path records them.
    """

    #: the counters in ``cv``, by index
    COUNTERS = ("dpos", "seg_end", "nodes", "checks", "memo_misses", "tests", "samples",
                "refused_static", "refused_test", "log")
    #: what :meth:`arrays` returns, in order
    ARRAYS = ("cv", "tpose", "tcost", "tdepth", "tprim", "log", "lens", "local", "off", "sfp",
              "sfpn", "sfpc", "region", "sstart", "sverts", "snv", "saabb", "state", "parent",
              "seg_off", "seg_len", "segs", "pfw", "pbox", "ubox", "lv", "chain", "mark",
              "draws", "cps", "verdict", "fpv", "fpn", "fpc", "pstart", "pverts", "pnv", "paabb")

    def __init__(self, checker: Any) -> None:  # a ChanceConstraintChecker (imports one way)
        self.checker = checker
        st = checker._store
        cap = st.state.shape[0]
        self.cv = np.zeros(len(self.COUNTERS), dtype=np.int64)
        self.tpose = np.zeros((cap, 3))
        self.tcost = np.zeros(cap)
        self.tdepth = np.zeros(cap, dtype=np.int64)
        self.tprim = np.full(cap, -1, dtype=np.int64)
        for node in checker.nodes:
            self._put(node)
        self.log = np.zeros((max(64, 4 * cap), 3), dtype=np.int64)
        self.lens = np.asarray(checker._local_len, dtype=np.int64)
        self._load()

    def _put(self, node: Node) -> None:
        i = node.index
        self.tpose[i] = node.pose
        self.tcost[i] = node.cost
        self.tdepth[i] = node.depth
        self.tprim[i] = node.primitive

    def _load(self) -> None:
        """The checker's counters into ``cv`` (the log starts empty)."""
        c = self.checker
        self.cv[:] = (c._dpos, c._store.seg_end, len(c.nodes), c.checks, c.memo_misses, c.tests,
                      c.samples, c.refused_static, c.refused_test, 0)

    @property
    def goal_box(self) -> tuple[float, float, float, float]:
        """The goal box ``(x_min, x_max, y_min, y_max)``, half-open as :meth:`in_goal` reads it."""
        return self.checker._goal

    @property
    def gated(self) -> bool:
        """Whether a goal candidate must be put to the checker's goal gate."""
        return self.checker.goal_gate is not None

    def arrays(self) -> tuple[Any, ...]:
        """The arrays the loop takes (:data:`ARRAYS`); asked again after every reserve."""
        c = self.checker
        g = c._geometry
        fp, sst = g.footprint, g.static
        pfp, ps = c._fp, c._ps
        return (self.cv, self.tpose, self.tcost, self.tdepth, self.tprim, self.log, self.lens,
                c._local, c._local_off, fp.verts, fp.nv, fp.centroid, g.region, sst.start,
                sst.verts, sst.nv, sst.aabb, *c._store.arrays(), c._draws, c._cp_arr,
                c._verdict_arr, pfp.verts, pfp.nv, pfp.centroid, ps.start, ps.verts, ps.nv,
                ps.aabb)

    def node(self, index: int) -> Node:
        """Accepted node ``index`` (after :meth:`adopt`)."""
        return self.checker.nodes[index]

    def adopt(self) -> None:
        """Make the checker what the Python calls would have made it: nodes, answers, counters."""
        c = self.checker
        cv = self.cv
        n = int(cv[2])
        nodes = c.nodes
        if n > len(nodes):
            par = c._store.parent[len(nodes):n].tolist()
            poses = self.tpose[len(nodes):n].tolist()
            prims = self.tprim[len(nodes):n].tolist()
            depths = self.tdepth[len(nodes):n].tolist()
            costs = self.tcost[len(nodes):n].tolist()
            for j, i in enumerate(range(len(nodes), n)):
                nodes.append(Node(i, tuple(poses[j]), par[j], prims[j], depths[j],  # type: ignore[arg-type]
                                  costs[j]))
        tested = c._tested
        for p, k, r in self.log[:int(cv[9])].tolist():
            tested[p, k] = nodes[r] if r >= 0 else None
        cv[9] = 0
        (c._dpos, c._store.seg_end, _, c.checks, c.memo_misses, c.tests, c.samples,
         c.refused_static, c.refused_test) = cv[:9].tolist()

    def reserve_draws(self, tests: int) -> None:
        """More world draws for ``tests`` tests, as :meth:`ChanceConstraintChecker._run_batch`
        takes them (same condition, same block): the stream is the Python path's."""
        c = self.checker
        c._dpos = int(self.cv[0])
        c._reserve(tests)
        self.cv[0] = c._dpos

    def reserve_space(self, rows: int, poses: int, depth: int, answers: int) -> None:
        """Room for ``rows`` node rows, ``poses`` more poses, a walk ``depth`` deep (as the
        Python path reserves it) and ``answers`` more log rows."""
        c = self.checker
        st = c._store
        st.seg_end = int(self.cv[1])
        if (rows > st.state.shape[0] or st.seg_end + poses > st.segs.shape[0]
                or depth + 1 > st.lv.shape[0]):
            st.reserve(rows, poses, depth)
        cap = st.state.shape[0]
        self.tpose, self.tcost, self.tdepth = (grown(a, cap)
                                               for a in (self.tpose, self.tcost, self.tdepth))
        self.tprim = grown(self.tprim, cap, -1)
        self.log = grown(self.log, int(self.cv[9]) + answers)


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


#: array type codes of :func:`typed_arrays`
_DTYPES = {"i8": np.int64, "f8": np.float64, "i1": np.int8, "b1": np.bool_}


def typed_arrays(spec: str) -> list[np.ndarray]:
    """One-element zero arrays of the types ``spec`` names (``"i8:1 f8:2 ..."``: dtype code and
    dimensions, in order), for a compiled loop's warm-up call (its signature, nothing more).

    >>> [a.shape for a in typed_arrays("i8:1 f8:3")]
    [(1,), (1, 1, 1)]
    """
    out = []
    for item in spec.split():
        code, _, ndim = item.partition(":")
        out.append(np.zeros((1,) * int(ndim), dtype=_DTYPES[code]))
    return out
