"""The chance-constraint checker: a state-validity checker for paths under mixed uncertainty.

A planner asks :meth:`ChanceConstraintChecker.extend` to grow a node of its search by one motion
primitive and gets a child :class:`Node` or ``None`` (refused). The checker does all probability:
it runs a compiled sequential test (a ``muexact.sequential`` ``DecisionTable``) on the whole path
from the start to the child, drawing world indices uniformly (with replacement) from a
:class:`~muexact.planning.check.worlds.WorldPool`: a planner is a deterministic algorithm.

Memo. Every accepted node keeps one ``int8`` row over the pool: unknown, free or hit (the path
from the start to the node collides in world ``w``). A child's result in ``w`` is its parent's
OR its own new segment's; when the parent does not know ``w`` yet, the missing prefix segments
are evaluated for ``w`` (top down, stopping in each world at its first hit) and memoised in every
node on the way. A *check* is one footprint segment (its end pose, or its swept poses) evaluated
against one world sample; looked-up results are not checks; ``memo_misses`` counts the results
filled in (checks plus those settled by a colliding prefix), the paper's measure. Each ``(node,
primitive)`` pair is tested at most once: asking again returns the first answer without a new
test (a second test of the same prefix would bias the search towards lucky draws).

The test itself runs compiled (numba), one call per batch of candidates
(:func:`muexact.planning.native.kernels.test_batch`); ``engine="python"`` runs the same
algorithm with numpy and ``WorldPool.collides``, as a reference (``memo.python_test``).
The node arrays live in one :class:`~muexact.planning.check.memo.NodeStore`.

Example::

    from muexact.planning.scenes.sceneio import builtin_scene
    from muexact.planning.check.worlds import WorldPool
    from muexact.sequential import decision_table
    rng = np.random.default_rng(0)
    scene = builtin_scene("MG-SU")
    checker = ChanceConstraintChecker(scene, WorldPool(scene, 1000, rng),
                                      decision_table("sprt", 0.1), rng=rng, mode="endpoints")
    child = checker.extend(checker.root, 0)   # straight ahead from the start
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import InputError, ParameterError
from muexact.names import ENGINES, MODES
from muexact.planning.check.checker_arrays import CheckerArraysMixin
from muexact.planning.check.memo import HIT, UNKNOWN, NodeStore, python_test
from muexact.planning.contract import Node
from muexact.planning.native import kernels
from muexact.planning.native.kernel_arrays import (
    CheckerArrays,
    FootprintArrays,
    PieceArrays,
    PrimitiveArrays,
    SceneArrays,
)
from muexact.planning.native.kernel_binding import KernelBinding

__all__ = ["ChanceConstraintChecker", "CheckerStats", "Node", "MODES", "ENGINES", "DRAW_BLOCK"]

#: world indices drawn from the generator at a time (one block of draws, consumed in order)
DRAW_BLOCK = 1 << 16


@dataclass(frozen=True)
class CheckerStats:
    """Counters of a checker: what the search cost in tests, draws and collision checks."""

    checks: int
    memo_misses: int
    tests: int
    samples: int
    accepted: int
    refused_static: int
    refused_test: int
    repeats: int
    goal_tries: int = 0
    refused_goal: int = 0


class ChanceConstraintChecker(CheckerArraysMixin):
    """Extend nodes by primitives; accept a child iff the sequential test says its path is safe.

    ``scene`` gives kinematics, region and goal; ``pool`` answers ``collides(poses, worlds)``;
    ``table`` is the compiled test (``checkpoints``, ``verdict``); ``mode`` is ``"swept"`` or
    ``"endpoints"``; ``rng`` (a ``numpy.random.Generator``) supplies the world draws;
    ``goal_gate`` (optional, e.g. :class:`muexact.planning.check.gate.CertificationGate`) is
    asked once per goal candidate by :meth:`goal_reached` whether its path may end the search.

    Example::

        checker = ChanceConstraintChecker(scene, pool, table, rng=np.random.default_rng(1))
        kids = [checker.extend(checker.root, k) for k in range(checker.n_primitives)]
    """

    def __init__(self, scene: Any, pool: Any, table: Any, *, rng: np.random.Generator,
                 mode: str = "swept", resolution: float | None = None,
                 engine: str = "compiled",
                 goal_gate: Callable[[list[tuple[float, float, float]]], bool] | None = None
                 ) -> None:
        from muexact.planning.scenes import geometry, primitives

        if mode not in MODES:
            raise ParameterError("mode", f"expected one of {', '.join(MODES)}, got {mode!r}")
        if engine not in ENGINES:
            raise ParameterError("engine", f"expected one of {', '.join(ENGINES)}, got {engine!r}")
        if not isinstance(rng, np.random.Generator):
            raise ParameterError("rng", "expected a numpy.random.Generator")
        self.scene = scene
        self.pool = pool
        self.mode = mode
        self.engine = engine
        self._resolution = primitives.SWEPT_RESOLUTION if resolution is None else resolution
        self._apply = primitives.apply_primitives
        self._swept = primitives.swept_poses
        self._in_region = geometry.footprint_in_region
        self._rng = rng
        self._size = int(pool.size)
        cps = [int(c) for c in table.checkpoints]
        if not cps or any(b <= a for a, b in zip(cps, cps[1:], strict=False)) or cps[0] < 1:
            raise ParameterError("table", "checkpoints must be strictly increasing and positive")
        self._checkpoints = cps
        self._verdicts = [np.asarray(v, dtype=np.int8) for v in table.verdict]
        if (len(self._verdicts) != len(cps)
                or any(v.shape != (c + 1,) for v, c in zip(self._verdicts, cps, strict=False))
                or np.any(self._verdicts[-1] == 0)):
            raise ParameterError("table", "one verdict row of checkpoint + 1 entries per "
                                          "checkpoint; the last row has no 0")
        self._cp_arr = np.asarray(cps, dtype=np.int64)
        self._nmax = cps[-1]
        self._verdict_arr = np.full((len(cps), cps[-1] + 1), -1, dtype=np.int8)
        for i, v in enumerate(self._verdicts):
            self._verdict_arr[i, :v.size] = v
        self.omegas = tuple(float(w) for w in scene.angular_speeds)
        # the poses each primitive checks, from the origin: its end pose, or its sweep
        ends0 = np.asarray(self._apply(np.zeros(3), scene), dtype=float)
        if mode == "endpoints":
            parts = [ends0[k:k + 1] for k in range(len(ends0))]
        else:
            parts = [np.asarray(self._swept(np.zeros(3), w, scene, self._resolution), dtype=float)
                     for w in self.omegas]
            for k, part in enumerate(parts):
                part[-1] = ends0[k]
        self._local = np.ascontiguousarray(np.concatenate(parts))
        self._local_off = np.zeros(len(parts) + 1, dtype=np.int64)
        np.cumsum([len(q) for q in parts], out=self._local_off[1:])
        self._local_len = [len(q) for q in parts]
        self._geometry = geometry.scene_geometry(scene)
        self._fp, self._ps = pool.footprint, pool.pieces
        g = self._geometry
        self._scene_arrays = SceneArrays(
            PrimitiveArrays(self._local, self._local_off,
                            np.asarray(self._local_len, dtype=np.int64)),
            FootprintArrays(g.footprint.verts, g.footprint.nv, g.footprint.centroid), g.region,
            PieceArrays(g.static.start, g.static.verts, g.static.nv, g.static.aabb))
        self._pool_arrays = (FootprintArrays(self._fp.verts, self._fp.nv, self._fp.centroid),
                             PieceArrays(self._ps.start, self._ps.verts, self._ps.nv,
                                         self._ps.aabb))
        self.n_primitives = len(self.omegas)
        self.step_cost = float(scene.step_cost)
        (gx0, gx1), (gy0, gy1) = scene.goal_box
        self._goal = (float(gx0), float(gx1), float(gy0), float(gy1))
        self.goal_centre = (0.5 * (gx0 + gx1), 0.5 * (gy0 + gy1), math.pi / 2)
        rg = scene.region
        self.region = (float(rg[0]), float(rg[1]), float(rg[2]), float(rg[3]))
        # world draws, one block at a time
        self._draws = rng.integers(0, self._size, size=DRAW_BLOCK)
        self._dpos = 0
        # node storage: accepted nodes, plus one row for the candidate under test
        self._store = NodeStore(self._size, pool.footprint, cps[-1])
        self._kernel_arrays: CheckerArrays | None = None  # see kernel_arrays
        self.nodes: list[Node] = []
        #: node index -> (end poses, checked poses, offsets, inside, end poses as tuples' lists)
        self._succ: dict[int, tuple[Any, ...]] = {}
        self._tested: dict[tuple[int, int], Node | None] = {}
        #: node index -> its complete hit row as bits (see :meth:`hit_set`)
        self._hit_bits: dict[int, int] = {}
        self.checks = 0
        #: (node, world) results filled in, as the paper's memo misses (checks + short cuts)
        self.memo_misses = 0
        self.tests = 0
        self.samples = 0
        self.refused_static = 0
        self.refused_test = 0
        self.repeats = 0
        self.goal_gate = goal_gate
        #: node index -> the gate's answer (False: refused; such a node grows no children)
        self._gated: dict[int, bool] = {}
        #: (parent index, primitive) -> the gate's answer: one try per path, re-tests included
        self._gated_paths: dict[tuple[int, int], bool] = {}
        self.refused_goal = 0
        start = tuple(float(v) for v in scene.start)
        seg = np.asarray([start], dtype=float)
        if not bool(np.all(self._in_region(scene, seg))):
            raise InputError("start", "the robot's footprint at the start leaves the region "
                                      "or hits a static obstacle")
        self._store.store_segment(0, seg)
        self._store.seg_end = len(seg)
        self.root = Node(0, start, -1, -1, 0, 0.0)  # type: ignore[arg-type]
        self.nodes.append(self.root)

    # ------------------------------------------------------------------ geometry helpers
    def _successors(self, node: Node) -> tuple[Any, ...]:
        """(end poses (k, 3), checked poses of all primitives (M, 3), offsets (k + 1), inside,
        end poses as lists of floats)."""
        s = self._succ.get(node.index)
        if s is None:
            # the unicycle commutes with rigid motions: rotate the primitives' checked poses
            # from the origin by the node's heading and add its position
            sa, fp, st = self._scene_arrays, self._scene_arrays.footprint, self._scene_arrays.static
            ends, cat, inside = kernels.successors(node.pose[0], node.pose[1], node.pose[2],
                                                   sa.prims.local, sa.prims.off, fp.verts,
                                                   fp.nv, fp.centroid, sa.region, st.start,
                                                   st.verts, st.nv, st.aabb)
            s = (ends, cat, self._local_off, inside.tolist(), ends.tolist())
            self._succ[node.index] = s
        return s

    def successors(self, node: Node) -> np.ndarray:
        """End poses of the ``n_primitives`` primitives from ``node`` as a (k, 3) array."""
        return self._successors(node)[0]

    def in_goal(self, pose: Any) -> bool:
        """Whether a configuration's (x, y) lies in the half-open goal box."""
        x0, x1, y0, y1 = self._goal
        return x0 <= pose[0] < x1 and y0 <= pose[1] < y1

    def goal_reached(self, node: Node) -> bool:
        """Whether ``node`` ends the search: its pose is in the goal box and, with a goal gate,
        the gate admits its path (asked once per node; a refused node is marked and every
        extension from it is refused, so the search goes on elsewhere).
        """
        if not self.in_goal(node.pose):
            return False
        gate = self.goal_gate
        if gate is None:
            return True
        answer = self._gated.get(node.index)
        if answer is None:
            pair = (node.parent, node.primitive)
            answer = self._gated_paths.get(pair)
            if answer is None:
                answer = self._gated_paths[pair] = bool(gate(self.path(node)))
                if not answer:
                    self.refused_goal += 1
            self._gated[node.index] = answer
        return answer

    def path(self, node: Node) -> list[tuple[float, float, float]]:
        """The configurations from the start to ``node``."""
        out = []
        i = node.index
        while i >= 0:
            out.append(self.nodes[i].pose)
            i = self.nodes[i].parent
        return out[::-1]

    def segment(self, index: int) -> np.ndarray:
        """The poses checked for accepted node ``index`` (its end pose, or its swept poses)."""
        if not 0 <= index < len(self.nodes):
            raise ParameterError("index", f"no accepted node {index}")
        return self._store.segment(index)

    def known_results(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """Copies of node ``index``'s memo rows ``(known, result)`` over the pool."""
        if not 0 <= index < len(self.nodes):
            raise ParameterError("index", f"no accepted node {index}")
        row = self._store.state[index]
        return row != UNKNOWN, row == HIT

    def hit_set(self, node: Node) -> int:
        """Every pool world ``node``'s path collides in, as an int (bit ``w`` set: world ``w``).

        For planners that compare paths by what they hit (a path hitting a subset of another's
        worlds is at least as safe in every world). Fills the node's memo row (and its
        ancestors') over the whole pool (:mod:`muexact.planning.native.hit_rows`): no draws, no
        change to any test's answer; the segments evaluated count in ``checks`` and
        ``memo_misses``. Asking again costs nothing.
        """
        bits = self._hit_bits.get(node.index)
        if bits is not None:
            return bits
        from muexact.planning.native import hit_rows

        st = self._store
        chain = []
        i = node.index
        while i >= 0 and i not in self._hit_bits:
            chain.append(i)
            i = self.nodes[i].parent
        chain.reverse()
        if self.engine == "python":
            checks, fills = hit_rows.fill_rows_python(chain, st, self.pool)
        else:
            fp, ps = self._fp, self._ps
            checks, fills = hit_rows.fill_rows(np.asarray(chain, dtype=np.int64), st.state,
                                               st.parent, st.seg_off, st.seg_len, st.pfw,
                                               st.pbox, st.ubox, fp.nv, ps.start, ps.verts,
                                               ps.nv, ps.aabb)
        self.checks += int(checks)
        self.memo_misses += int(fills)
        for i in chain:
            self._hit_bits[i] = hit_rows.row_bits(st.state[i])
        return self._hit_bits[node.index]

    def stats(self) -> CheckerStats:
        """The counters so far."""
        return CheckerStats(self.checks, self.memo_misses, self.tests, self.samples,
                            len(self.nodes) - 1, self.refused_static, self.refused_test,
                            self.repeats, len(self._gated), self.refused_goal)

    def warm_up(self) -> None:
        """Load (or compile) the compiled test now, on copies, leaving the checker unchanged.

        Called by :func:`muexact.planning.plan` during set-up, so the search time excludes it.
        """
        if self.engine != "compiled":
            return
        self._run_batch(0, np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(1, np.int64))

    # ------------------------------------------------------------------ the memo
    def _reserve(self, tests: int) -> None:
        """Make sure ``tests`` tests can draw up to ``N_max`` worlds each from the current block."""
        need = tests * self._checkpoints[-1]
        if self._dpos + need > self._draws.size:
            rest = self._draws[self._dpos:]
            fresh = self._rng.integers(0, self._size, size=max(DRAW_BLOCK, need))
            self._draws = np.concatenate([rest, fresh])
            self._dpos = 0

    def _test_python(self, row: int, draws: np.ndarray) -> tuple[bool, int, int, int]:
        """The reference engine's test of row ``row``: (accepted, drawn, checks, fills)."""
        return python_test(self._store, row, draws, self._checkpoints, self._verdicts, self.pool)

    def _run_batch(self, parent: int, cand: np.ndarray, cat: np.ndarray,
                   off: np.ndarray) -> list[int]:
        """Test candidates (children of ``parent`` by primitives ``cand``) one after another.

        Returns each candidate's new row, or -1 if refused; accepted rows are consecutive from
        ``len(self.nodes)``. The one place either engine runs.
        """
        first = len(self.nodes)
        if self._dpos + len(cand) * self._nmax > self._draws.size:
            self._reserve(len(cand))
        st = self._store
        if self.engine == "python":
            rows = [-1] * len(cand)
            row = first
            drawn = checks = fills = 0
            for j, k in enumerate(cand):
                st.parent[row] = parent
                st.store_segment(row, cat[off[k]:off[k + 1]])
                ok, d, c, f = self._test_python(row, self._draws[self._dpos + drawn:])
                drawn += d
                checks += c
                fills += f
                if ok:
                    rows[j] = row
                    row += 1
                else:
                    st.state[row] = UNKNOWN
        else:
            r, a = np.empty(len(cand), dtype=np.int64), self.kernel_arrays()
            drawn, checks, fills = kernels.test_batch(r, first, parent, cand, cat, off, self._dpos,
                                                      a.memo, a.table, a.footprint, a.pool)
            rows = r.tolist()
        self._dpos += drawn
        self.samples += drawn
        self.checks += checks
        self.memo_misses += fills
        return rows

    # ------------------------------------------------------------------ compiled planners
    # The optional compiled-checker contract (muexact.planning.contract.CompiledChecker): what a
    # compiled planner loop reads and hands back, through a KernelBinding.
    def kernel_ready(self) -> bool:
        """Whether a compiled loop may run on :meth:`kernel_arrays` now: the compiled engine,
        no answer given yet (a loop tests every pair it asks, without looking up earlier
        answers), and none of a planner's calls replaced (a subclass or an instance overriding
        ``extend_many``, ``extend``, ``successors`` or ``in_goal`` wants them called)."""
        if self.engine != "compiled" or self._tested:  # a loop never consults earlier answers
            return False
        own = vars(self)
        return not any(name in own or getattr(type(self), name) is not method
                       for name, method in _PLANNER_CALLS.items())

    def kernel_binding(self) -> KernelBinding | None:
        """The checker as a compiled planner's loop calls it (:class:`KernelBinding`), or None
        where :meth:`kernel_ready` says no."""
        return KernelBinding(self) if self.kernel_ready() else None

    # ------------------------------------------------------------------ the planner's call
    def retest(self, node: Node) -> None:
        """Forget the answers about ``node``'s children: asked again, they are tested afresh.

        For a faithful rerun of the paper's published RRT, which does this without saying so:
        a node that entered its tree twice has all its primitives tested again, on fresh world
        draws, the first time its second entry is picked (docs/table1.md). Each child that
        passes again is a new node with its own memo row, so its checks count again. A goal
        candidate the gate refused stays refused (the gate answers once per parent and
        primitive), so a re-test buys no second try at the guarantee.
        """
        nidx = node.index
        for k in range(self.n_primitives):
            self._tested.pop((nidx, k), None)

    def extend(self, node: Node, primitive: int) -> Node | None:
        """The child of ``node`` by ``primitive`` if its path passes the test, else ``None``.

        A pair asked before gets its first answer again (no second test of the same prefix).

        Example::

            child = checker.extend(checker.root, 0)
            path = checker.path(child) if child is not None else None
        """
        return self.extend_many(node, (primitive,))[0]

    def extend_many(self, node: Node, primitives: Any) -> list[Node | None]:
        """:meth:`extend` for several primitives of one node, in order, in one compiled call.

        Same answers, draws and counts as calling :meth:`extend` for each in turn.

        Example::

            kids = checker.extend_many(checker.root, range(checker.n_primitives))
            accepted = [k for k in kids if k is not None]
        """
        nidx = node.index
        succ = self._succ.get(nidx)
        if succ is None:
            succ = self._successors(node)
        _, cat, off, inside, ends = succ
        out: list[Node | None] = []
        todo: list[int] = []  # the primitives to test now (pending: never a repeat of these)
        slots: list[int] = []
        later: list[tuple[int, tuple[int, int]]] = []
        tested = self._tested
        dead = self._gated.get(nidx) is False  # a goal candidate the gate refused
        nprim = self.n_primitives
        for k in primitives:
            if type(k) is not int:
                if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
                    raise ParameterError("primitive", f"expected an integer, got {k!r}")
                k = int(k)
            if not 0 <= k < nprim:
                raise ParameterError("primitive", f"expected 0..{nprim - 1}, got {k!r}")
            key = (nidx, k)
            if key in tested or k in todo:
                self.repeats += 1
                later.append((len(out), key))
            elif not inside[k]:
                self.refused_static += 1
                tested[key] = None
            elif dead:
                tested[key] = None
            else:
                todo.append(k)
                slots.append(len(out))
            out.append(None)
        if todo:
            n = len(self.nodes)
            lens = self._local_len
            m = len(todo)
            poses = 0
            for k in todo:
                poses += lens[k]
            st = self._store
            if (n + m > st.state.shape[0] or st.seg_end + poses > st.segs.shape[0]
                    or node.depth + 2 > st.lv.shape[0]):
                st.reserve(n + m, poses, node.depth + 1)
            rows = self._run_batch(nidx, np.array(todo, dtype=np.int64), cat, off)
            self.tests += m
            depth = node.depth + 1
            cost = node.cost + self.step_cost
            nodes = self.nodes
            refused = grown = 0
            for j, k in enumerate(todo):
                r = rows[j]
                if r >= 0:
                    # the end pose as a list of Python floats: the same values as the array's
                    child = Node(r, tuple(ends[k]), nidx, k, depth, cost)  # type: ignore[arg-type]
                    nodes.append(child)
                    tested[nidx, k] = child
                    out[slots[j]] = child
                    grown += lens[k]
                else:
                    refused += 1
                    tested[nidx, k] = None
            st.seg_end += grown
            self.refused_test += refused
        for slot, key in later:
            out[slot] = self._tested[key]
        return out


#: the checker's methods a compiled planner's loop does the work of (see ``kernel_binding``)
_PLANNER_CALLS = {name: getattr(ChanceConstraintChecker, name)
                  for name in ("extend_many", "extend", "successors", "in_goal")}
