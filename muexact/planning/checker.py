"""The chance-constraint checker: a state-validity checker for paths under mixed uncertainty.

A planner asks :meth:`ChanceConstraintChecker.extend` to grow a node of its search by one motion
primitive and gets a child :class:`Node` or ``None`` (refused). The checker does all probability:
it runs a compiled sequential test (a ``muexact.sequential`` ``DecisionTable``) on the whole path
from the start to the child, drawing world indices uniformly (with replacement) from a
:class:`~muexact.planning.worlds.WorldPool`. So a planner is an ordinary deterministic algorithm.

Memo. Every accepted node keeps one ``int8`` row over the pool: unknown, free or hit (the path
from the start to the node collides in world ``w``). A child's result in ``w`` is its parent's
OR its own new segment's; when the parent does not know ``w`` yet, the missing prefix segments
are evaluated for ``w`` (top down, stopping in each world at its first hit) and memoised in every
node on the way. A *check* is one footprint segment (its end pose, or its swept poses) evaluated
against one world sample; looked-up results are not checks; ``memo_misses`` counts the results
filled in (checks plus those settled by a colliding prefix), the paper's measure. Each ``(node,
primitive)`` pair is tested at most once: asking again returns the first answer without a new
test (a second test of the same prefix would bias the search towards lucky draws).

The test itself runs compiled (numba), one call per batch of candidates, on the foundation's
separating-axis kernels (``muexact.planning.geometry``); ``engine="python"`` runs the same
algorithm with numpy and ``WorldPool.collides``, as a reference.

Example::

    from muexact.planning.sceneio import builtin_scene
    from muexact.planning.worlds import WorldPool
    from muexact.sequential import decision_table
    rng = np.random.default_rng(0)
    scene = builtin_scene("MG-SU")
    checker = ChanceConstraintChecker(scene, WorldPool(scene, 1000, rng),
                                      decision_table("sprt", 0.1), rng=rng, mode="endpoints")
    child = checker.extend(checker.root, 0)   # straight ahead from the start
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from muexact.errors import ParameterError
from muexact.planning.contract import Node
from muexact.planning.geometry import _convex_hit, _in_region_kernel, _place_kernel

#: the two collision-checking modes: end poses of the primitives only (as the paper), or swept
MODES = ("swept", "endpoints")

#: memo states of a (node, world) pair
UNKNOWN, FREE, HIT = 0, 1, 2

#: how the test runs: one compiled call per test (default), or the numpy reference
ENGINES = ("compiled", "python")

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


class ChanceConstraintChecker:
    """Extend nodes by primitives; accept a child iff the sequential test says its path is safe.

    ``scene`` gives kinematics, region and goal; ``pool`` answers ``collides(poses, worlds)``;
    ``table`` is the compiled test (``checkpoints``, ``verdict``); ``mode`` is ``"swept"`` or
    ``"endpoints"``; ``rng`` (a ``numpy.random.Generator``) supplies the world draws.

    Example::

        checker = ChanceConstraintChecker(scene, pool, table, rng=np.random.default_rng(1))
        kids = [checker.extend(checker.root, k) for k in range(checker.n_primitives)]
    """

    def __init__(self, scene: Any, pool: Any, table: Any, *, rng: np.random.Generator,
                 mode: str = "swept", resolution: float | None = None,
                 engine: str = "compiled") -> None:
        from muexact.planning import geometry, primitives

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
        cap = 256
        #: memo: per node row and world, UNKNOWN, FREE (path misses every obstacle) or HIT
        self._state = np.zeros((cap, self._size), dtype=np.int8)
        self._parent_arr = np.full(cap, -1, dtype=np.int64)
        self._seg_off = np.zeros(cap, dtype=np.int64)
        self._seg_len = np.zeros(cap, dtype=np.int64)
        self._segs = np.zeros((cap * 4, 3))
        fp = pool.footprint
        self._place = geometry._place_kernel
        self._pfw = np.zeros((cap * 4,) + fp.verts.shape)
        self._pbox = np.zeros((cap * 4, fp.verts.shape[0], 4))
        self._ubox = np.zeros((cap, 4))
        nmax = cps[-1]
        self._scratch_mark = np.zeros(self._size, dtype=bool)
        self._scratch_lv = np.zeros((64, nmax), dtype=np.int64)
        self._scratch_nodes = np.zeros((64, 2), dtype=np.int64)
        self.nodes: list[Node] = []
        self._succ: dict[int, tuple[np.ndarray, list[bool] | None]] = {}
        self._tested: dict[tuple[int, int], Node | None] = {}
        self.checks = 0
        #: (node, world) results filled in, as the paper's memo misses (checks + short cuts)
        self.memo_misses = 0
        self.tests = 0
        self.samples = 0
        self.refused_static = 0
        self.refused_test = 0
        self.repeats = 0
        start = tuple(float(v) for v in scene.start)
        seg = np.asarray([start], dtype=float)
        if not bool(np.all(self._in_region(scene, seg))):
            from muexact.errors import InputError
            raise InputError("start", "the robot's footprint at the start leaves the region "
                                      "or hits a static obstacle")
        self._store_segment(0, seg)
        self._place_row(0)
        self._seg_end = len(seg)  # end of the accepted nodes' poses in _segs
        self.root = Node(0, start, -1, -1, 0, 0.0)  # type: ignore[arg-type]
        self.nodes.append(self.root)

    # ------------------------------------------------------------------ geometry helpers
    def _successors(self, node: Node) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[bool]]:
        """(end poses (k, 3), checked poses of all primitives (M, 3), offsets (k + 1), inside)."""
        s = self._succ.get(node.index)
        if s is None:
            # the unicycle commutes with rigid motions: rotate the primitives' checked poses
            # from the origin by the node's heading and add its position
            g = self._geometry
            fp, st = g.footprint, g.static
            ends, cat, inside = _successor_kernel(node.pose[0], node.pose[1], node.pose[2],
                                            self._local, self._local_off, fp.verts, fp.nv,
                                            fp.centroid, g.region, st.start, st.verts, st.nv,
                                            st.aabb)
            s = (ends, cat, self._local_off, inside.tolist())
            self._succ[node.index] = s
        return s

    def successors(self, node: Node) -> np.ndarray:
        """End poses of the ``n_primitives`` primitives from ``node`` as a (k, 3) array."""
        return self._successors(node)[0]

    def in_goal(self, pose: Any) -> bool:
        """Whether a configuration's (x, y) lies in the half-open goal box."""
        x0, x1, y0, y1 = self._goal
        return x0 <= pose[0] < x1 and y0 <= pose[1] < y1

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
        off, ln = int(self._seg_off[index]), int(self._seg_len[index])
        return self._segs[off:off + ln].copy()

    def known_results(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """Copies of node ``index``'s memo rows ``(known, result)`` over the pool."""
        if not 0 <= index < len(self.nodes):
            raise ParameterError("index", f"no accepted node {index}")
        row = self._state[index]
        return row != UNKNOWN, row == HIT

    def stats(self) -> CheckerStats:
        """The counters so far."""
        return CheckerStats(self.checks, self.memo_misses, self.tests, self.samples,
                            len(self.nodes) - 1, self.refused_static, self.refused_test,
                            self.repeats)

    def warm_up(self) -> None:
        """Load (or compile) the compiled test now, on copies, leaving the checker unchanged.

        Called by :func:`muexact.planning.plan` during set-up, so the search time excludes it.
        """
        if self.engine != "compiled":
            return
        self._run_batch(0, np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(1, np.int64))

    # ------------------------------------------------------------------ the memo
    def _grow(self) -> None:
        n = self._state.shape[0]
        cap = 2 * n
        new = np.zeros((cap, self._size), dtype=np.int8)
        new[:n] = self._state
        self._state = new
        self._parent_arr = np.resize(self._parent_arr, cap)
        self._seg_off = np.resize(self._seg_off, cap)
        self._seg_len = np.resize(self._seg_len, cap)
        self._ubox = np.resize(self._ubox, (cap, 4))

    def _store_segment(self, idx: int, seg: np.ndarray) -> None:
        """Keep node row ``idx``'s poses and its footprint placed at each of them."""
        off = int(self._seg_off[idx - 1] + self._seg_len[idx - 1]) if idx else 0
        need = off + len(seg)
        if need > self._segs.shape[0]:
            cap = max(need, 2 * self._segs.shape[0])
            for name in ("_segs", "_pfw", "_pbox"):
                old = getattr(self, name)
                new = np.zeros((cap,) + old.shape[1:])
                new[:off] = old[:off]
                setattr(self, name, new)
        self._segs[off:need] = seg
        self._seg_off[idx] = off
        self._seg_len[idx] = len(seg)

    def _place_row(self, idx: int) -> None:
        """Place the footprint at node row ``idx``'s poses (the compiled test does this itself)."""
        off, ln = int(self._seg_off[idx]), int(self._seg_len[idx])
        fp = self.pool.footprint
        self._place(self._segs[off:off + ln], fp.verts, fp.nv, fp.centroid,
                    self._pfw[off:off + ln], self._pbox[off:off + ln])
        box = self._pbox[off:off + ln].reshape(-1, 4)
        self._ubox[idx] = (box[:, 0].min(), box[:, 1].min(), box[:, 2].max(), box[:, 3].max())

    def _reserve(self, tests: int) -> None:
        """Make sure ``tests`` tests can draw up to ``N_max`` worlds each from the current block."""
        need = tests * self._checkpoints[-1]
        if self._dpos + need > self._draws.size:
            rest = self._draws[self._dpos:]
            fresh = self._rng.integers(0, self._size, size=max(DRAW_BLOCK, need))
            self._draws = np.concatenate([rest, fresh])
            self._dpos = 0

    def _ensure(self, idx: int, worlds: np.ndarray) -> None:
        """Make node ``idx`` know its path result in each of ``worlds`` (unique indices).

        Reference implementation in numpy of what ``_test_row`` does compiled.
        """
        state, parent = self._state, self._parent_arr
        chain = []
        cur = idx
        m = worlds
        while cur >= 0:
            m = m[state[cur, m] == UNKNOWN]
            if m.size == 0:
                break
            chain.append((cur, m))
            cur = int(parent[cur])
        for cur, m in reversed(chain):
            par = int(parent[cur])
            if par >= 0:
                pres = state[par, m] == HIT
                state[cur, m[pres]] = HIT
                need = m[~pres]
            else:
                need = m
            if need.size:
                off, ln = self._seg_off[cur], self._seg_len[cur]
                hit = self.pool.collides(self._segs[off:off + ln], need)
                state[cur, need] = np.where(hit, HIT, FREE)
                self.checks += int(need.size)
            self.memo_misses += int(m.size)

    def _test_python(self, idx: int) -> bool:
        drawn = 0
        hits = 0
        row = self._state[idx]
        for cp, verdict in zip(self._checkpoints, self._verdicts, strict=True):
            w = self._draws[self._dpos + drawn:self._dpos + cp]
            drawn = cp
            self._ensure(idx, np.unique(w))
            hits += int(np.count_nonzero(row[w] == HIT))
            v = verdict[hits]
            if v != 0:
                self._dpos += drawn
                self.samples += drawn
                return bool(v > 0)
        raise AssertionError("the last verdict row has no 0")  # pragma: no cover

    def _capacity(self, rows: int, poses: int, depth: int) -> None:
        while self._state.shape[0] < rows:
            self._grow()
        end = self._seg_end
        if end + poses > self._segs.shape[0]:
            cap = max(end + poses, 2 * self._segs.shape[0])
            for name in ("_segs", "_pfw", "_pbox"):
                old = getattr(self, name)
                new = np.zeros((cap,) + old.shape[1:])
                new[:end] = old[:end]
                setattr(self, name, new)
        if depth + 1 > self._scratch_lv.shape[0]:
            n = max(depth + 1, 2 * self._scratch_lv.shape[0])
            self._scratch_lv = np.zeros((n, self._checkpoints[-1]), dtype=np.int64)
            self._scratch_nodes = np.zeros((n, 2), dtype=np.int64)

    def _run_batch(self, parent: int, cand: np.ndarray, cat: np.ndarray,
                   off: np.ndarray) -> np.ndarray:
        """Test candidates (children of ``parent`` by primitives ``cand``) one after another.

        Returns each candidate's new row, or -1 if refused; accepted rows are consecutive from
        ``len(self.nodes)``.
        """
        first = len(self.nodes)
        if self._dpos + len(cand) * self._nmax > self._draws.size:
            self._reserve(len(cand))
        if self.engine == "python":
            rows = np.full(len(cand), -1, dtype=np.int64)
            row = first
            for j, k in enumerate(cand):
                self._parent_arr[row] = parent
                self._store_segment(row, cat[off[k]:off[k + 1]])
                self._place_row(row)
                if self._test_python(row):
                    rows[j] = row
                    row += 1
                else:
                    self._state[row] = UNKNOWN
            return rows
        fp, ps = self.pool.footprint, self.pool.pieces
        rows, drawn, checks, misses = _batch_kernel(
            first, parent, cand, cat, off, self._state, self._parent_arr,
            self._seg_off, self._seg_len, self._segs, fp.verts, fp.centroid, self._pfw,
            self._pbox, self._ubox, self._draws, self._dpos, self._cp_arr, self._verdict_arr,
            fp.nv, ps.start, ps.verts, ps.nv, ps.aabb, self._scratch_lv, self._scratch_nodes,
            self._scratch_mark)
        self._dpos += drawn
        self.samples += drawn
        self.checks += checks
        self.memo_misses += misses
        return rows

    # ------------------------------------------------------------------ the planner's call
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
        ends, cat, off, inside = self._successors(node)
        out: list[Node | None] = []
        todo: list[int] = []
        slots: list[int] = []
        later: list[tuple[int, tuple[int, int]]] = []
        pending = set()
        tested = self._tested
        nidx = node.index
        for k in primitives:
            if type(k) is not int:
                if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
                    raise ParameterError("primitive", f"expected an integer, got {k!r}")
                k = int(k)
            if not 0 <= k < self.n_primitives:
                raise ParameterError("primitive", f"expected 0..{self.n_primitives - 1}, got "
                                                  f"{k!r}")
            key = (nidx, k)
            out.append(None)
            if key in tested or key in pending:
                self.repeats += 1
                later.append((len(out) - 1, key))
            elif not inside[k]:
                self.refused_static += 1
                tested[key] = None
            else:
                pending.add(key)
                todo.append(k)
                slots.append(len(out) - 1)
        if todo:
            n = len(self.nodes)
            lens = self._local_len
            m = len(todo)
            poses = 0
            for k in todo:
                poses += lens[k]
            if (n + m > self._state.shape[0] or self._seg_end + poses > self._segs.shape[0]
                    or node.depth + 2 > self._scratch_lv.shape[0]):
                self._capacity(n + m, poses, node.depth + 1)
            cand = np.array(todo, dtype=np.int64)
            if self.engine == "python":
                rows = self._run_batch(nidx, cand, cat, off).tolist()
            else:
                if self._dpos + m * self._nmax > self._draws.size:
                    self._reserve(m)
                fp, ps = self._fp, self._ps
                r, drawn, checks, misses = _batch_kernel(
                    n, nidx, cand, cat, off, self._state, self._parent_arr, self._seg_off,
                    self._seg_len, self._segs, fp.verts, fp.centroid, self._pfw, self._pbox,
                    self._ubox, self._draws, self._dpos, self._cp_arr, self._verdict_arr,
                    fp.nv, ps.start, ps.verts, ps.nv, ps.aabb, self._scratch_lv,
                    self._scratch_nodes, self._scratch_mark)
                self._dpos += drawn
                self.samples += drawn
                self.checks += checks
                self.memo_misses += misses
                rows = r.tolist()
            self.tests += m
            depth = node.depth + 1
            cost = node.cost + self.step_cost
            nodes = self.nodes
            for j, k in enumerate(todo):
                key = (nidx, k)
                if rows[j] >= 0:
                    e = ends[k]
                    child = Node(rows[j], (float(e[0]), float(e[1]), float(e[2])), nidx, k,
                                 depth, cost)
                    nodes.append(child)
                    tested[key] = child
                    out[slots[j]] = child
                    self._seg_end += lens[k]
                else:
                    self.refused_test += 1
                    tested[key] = None
        for slot, key in later:
            out[slot] = self._tested[key]
        return out


# ---------------------------------------------------------------------- the compiled test
@njit(cache=True, inline="always")
def seg_hit(node, w, seg_off, seg_len, pfw, pbox, ubox, fpn, start, verts,  # noqa: ANN001
            nv, aabb):
    """Does node's segment (footprint placed at each of its poses) hit a piece of world w?"""
    ux0 = ubox[node, 0]
    uy0 = ubox[node, 1]
    ux1 = ubox[node, 2]
    uy1 = ubox[node, 3]
    o = seg_off[node]
    m = seg_len[node]
    nf = pfw.shape[1]
    for p in range(start[w], start[w + 1]):
        bx0 = aabb[p, 0]
        by0 = aabb[p, 1]
        bx1 = aabb[p, 2]
        by1 = aabb[p, 3]
        if bx0 > ux1 or bx1 < ux0 or by0 > uy1 or by1 < uy0:
            continue
        for i in range(o, o + m):
            for f in range(nf):
                if (bx0 > pbox[i, f, 2] or bx1 < pbox[i, f, 0]
                        or by0 > pbox[i, f, 3] or by1 < pbox[i, f, 1]):
                    continue
                if _convex_hit(pfw[i, f], fpn[f], verts[p], nv[p]):
                    return True
    return False

@njit(cache=True)
def _successor_kernel(x, y, t, local, off, fpv, fpn, fpc, region, start, verts,  # noqa: ANN001
                      nv, aabb):
    """Checked poses of every primitive from pose (x, y, t) and whether each stays inside."""
    c = np.cos(t)
    s = np.sin(t)
    cat = np.empty(local.shape)
    for i in range(local.shape[0]):
        cat[i, 0] = x + c * local[i, 0] - s * local[i, 1]
        cat[i, 1] = y + s * local[i, 0] + c * local[i, 1]
        cat[i, 2] = t + local[i, 2]
    ok = _in_region_kernel(cat, fpv, fpn, fpc, region, start, verts, nv, aabb)
    inside = np.ones(off.shape[0] - 1, dtype=np.bool_)
    ends = np.empty((off.shape[0] - 1, 3))
    for k in range(off.shape[0] - 1):
        ends[k] = cat[off[k + 1] - 1]
        for i in range(off[k], off[k + 1]):
            if not ok[i]:
                inside[k] = False
                break
    return ends, cat, inside


@njit(cache=True, inline="always")
def _test_row(idx, state, parent, seg_off, seg_len, pfw, pbox, ubox,  # noqa: ANN001
              draws, dpos, cps, verdict, fpn, start, verts, nv, aabb, lv, nodes, mark):
    """One sequential test of the path ending at row ``idx``: (outcome, drawn, checks).

    Mirrors ``ChanceConstraintChecker._test_python``: for the new draws of each check point,
    the worlds the candidate does not know are walked up the tree to the first node that
    knows them, then down, evaluating a segment only where its prefix is still free.
    """
    checks = 0
    fills = 0
    drawn = 0
    hits = 0
    for c in range(cps.shape[0]):
        cp = cps[c]
        # the new draws the candidate does not know, once each: level 0 of the walk
        nu = 0
        for j in range(drawn, cp):
            w = draws[dpos + j]
            if state[idx, w] == 0 and not mark[w]:
                mark[w] = True
                lv[0, nu] = w
                nu += 1
        for i in range(nu):
            mark[lv[0, i]] = False
        # walk up: level l holds the worlds still unknown at the l-th node of the chain
        levels = 0
        if nu > 0:
            nodes[0, 0] = idx
            nodes[0, 1] = nu
            levels = 1
            nsrc = nu
            cur = parent[idx]
            while cur >= 0:
                k = 0
                for i in range(nsrc):
                    w = lv[levels - 1, i]
                    if state[cur, w] == 0:
                        lv[levels, k] = w
                        k += 1
                if k == 0:
                    break
                nodes[levels, 0] = cur
                nodes[levels, 1] = k
                nsrc = k
                levels += 1
                cur = parent[cur]
        # walk down: evaluate each segment only in the worlds where the prefix is free
        for lvl in range(levels - 1, -1, -1):
            node = nodes[lvl, 0]
            k = nodes[lvl, 1]
            par = parent[node]
            fills += k
            for i in range(k):
                w = lv[lvl, i]
                if par >= 0 and state[par, w] == 2:
                    state[node, w] = 2
                else:
                    state[node, w] = 2 if seg_hit(node, w, seg_off, seg_len, pfw, pbox, ubox,
                                                  fpn, start, verts, nv, aabb) else 1
                    checks += 1
        for j in range(drawn, cp):
            if state[idx, draws[dpos + j]] == 2:
                hits += 1
        drawn = cp
        v = verdict[c, hits]
        if v != 0:
            return v, drawn, checks, fills
    return -1, drawn, checks, fills


@njit(cache=True)
def _compiled_batch(first, par, cand, cat, off, state, parent, seg_off,  # noqa: ANN001
                    seg_len, segs, fpv, fpc, pfw, pbox, ubox, draws, dpos, cps, verdict, fpn,
                    start, verts, nv, aabb, lv, nodes, mark):
    """Test the candidates one after another (see ``ChanceConstraintChecker._run_batch``)."""
    rows = np.full(cand.shape[0], -1, dtype=np.int64)
    row = first
    drawn = 0
    checks = 0
    fills = 0
    for j in range(cand.shape[0]):
        k = cand[j]
        o = seg_off[row - 1] + seg_len[row - 1]
        m = off[k + 1] - off[k]
        parent[row] = par
        seg_off[row] = o
        seg_len[row] = m
        segs[o:o + m] = cat[off[k]:off[k + 1]]
        _place_kernel(segs[o:o + m], fpv, fpn, fpc, pfw[o:o + m], pbox[o:o + m])
        ubox[row, 0] = np.inf
        ubox[row, 1] = np.inf
        ubox[row, 2] = -np.inf
        ubox[row, 3] = -np.inf
        for i in range(o, o + m):
            for f in range(pbox.shape[1]):
                ubox[row, 0] = min(ubox[row, 0], pbox[i, f, 0])
                ubox[row, 1] = min(ubox[row, 1], pbox[i, f, 1])
                ubox[row, 2] = max(ubox[row, 2], pbox[i, f, 2])
                ubox[row, 3] = max(ubox[row, 3], pbox[i, f, 3])
        v, d, c, f = _test_row(row, state, parent, seg_off, seg_len, pfw, pbox, ubox, draws,
                            dpos + drawn, cps, verdict, fpn, start, verts, nv, aabb, lv, nodes,
                            mark)
        drawn += d
        checks += c
        fills += f
        if v > 0:
            rows[j] = row
            row += 1
        else:
            state[row, :] = 0
    return rows, drawn, checks, fills


def _batch_kernel(*args: Any) -> tuple[np.ndarray, int, int, int]:
    """The compiled batch of tests (compiled on first use, then cached on disk by numba)."""
    return _compiled_batch(*args)  # type: ignore[no-any-return]
