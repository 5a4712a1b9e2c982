"""The chance-constraint checker: a state-validity checker for paths under mixed uncertainty.

A planner asks :meth:`ChanceConstraintChecker.extend` to grow a node of its search by one motion
primitive and gets a child :class:`Node` or ``None`` (refused). The checker does all probability:
it runs a compiled sequential test (a ``muexact.sequential`` ``DecisionTable``) on the whole path
from the start to the child, drawing world indices uniformly (with replacement) from a
:class:`~muexact.planning.worlds.WorldPool`. So a planner is an ordinary deterministic algorithm.

Memo. Every accepted node keeps two rows over the pool, ``known[w]`` and ``result[w]`` (the path
from the start to the node collides in world ``w``). A child's result in ``w`` is its parent's
OR its own new segment's; when the parent does not know ``w`` yet, the missing prefix segments
are evaluated for ``w`` (top down, stopping in each world at its first hit) and memoised in every
node on the way. A *check* is one footprint segment (its end pose, or its swept poses) evaluated
against one world sample; looked-up results are not checks. Each ``(node, primitive)`` pair is
tested at most once: asking again returns the first answer without a new test (a second test of
the same prefix would bias the search towards lucky draws).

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
from muexact.planning.geometry import _convex_hit, _place_kernel

#: the two collision-checking modes: end poses of the primitives only (as the paper), or swept
MODES = ("swept", "endpoints")

#: how the test runs: one compiled call per test (default), or the numpy reference
ENGINES = ("compiled", "python")

#: world indices drawn from the generator at a time (one block of draws, consumed in order)
DRAW_BLOCK = 1 << 16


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
class CheckerStats:
    """Counters of a checker: what the search cost in tests, draws and collision checks."""

    checks: int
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
        self._verdict_arr = np.full((len(cps), cps[-1] + 1), -1, dtype=np.int8)
        for i, v in enumerate(self._verdicts):
            self._verdict_arr[i, :v.size] = v
        self.omegas = tuple(float(w) for w in scene.angular_speeds)
        d = np.asarray(self._apply(np.zeros(3), scene), dtype=float)
        self._delta = (d[:, 0].copy(), d[:, 1].copy(), d[:, 2].copy())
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
        self._known = np.zeros((cap, self._size), dtype=bool)
        self._res = np.zeros((cap, self._size), dtype=bool)
        self._parent_arr = np.full(cap, -1, dtype=np.int64)
        self._seg_off = np.zeros(cap, dtype=np.int64)
        self._seg_len = np.zeros(cap, dtype=np.int64)
        self._segs = np.zeros((cap * 4, 3))
        fp = pool.footprint
        self._place = geometry._place_kernel
        self._pfw = np.zeros((cap * 4,) + fp.verts.shape)
        self._pbox = np.zeros((cap * 4, fp.verts.shape[0], 4))
        self._ubox = np.zeros((cap, 4))
        self._max_seg = 0
        nmax = cps[-1]
        self._scratch_mark = np.zeros(self._size, dtype=bool)
        self._scratch_uniq = np.zeros(nmax, dtype=np.int64)
        self._scratch_need = np.zeros(nmax, dtype=np.int64)
        self._scratch_lv = np.zeros((64, nmax), dtype=np.int64)
        self._scratch_nodes = np.zeros((64, 2), dtype=np.int64)
        self.nodes: list[Node] = []
        self._succ: dict[int, tuple[np.ndarray, list[bool] | None]] = {}
        self._tested: dict[tuple[int, int], Node | None] = {}
        self.checks = 0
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
        self._depth_of_candidate = 0
        self.root = Node(0, start, -1, -1, 0, 0.0)  # type: ignore[arg-type]
        self.nodes.append(self.root)

    # ------------------------------------------------------------------ geometry helpers
    def _successors(self, node: Node) -> tuple[np.ndarray, list[bool] | None]:
        s = self._succ.get(node.index)
        if s is None:
            # the unicycle commutes with rigid motions: rotate the primitives' displacements
            # from the origin by the node's heading and add its position
            x, y, t = node.pose
            c, si = math.cos(t), math.sin(t)
            dx, dy, dt = self._delta
            ends = np.empty((self.n_primitives, 3))
            ends[:, 0] = x + c * dx - si * dy
            ends[:, 1] = y + si * dx + c * dy
            ends[:, 2] = t + dt
            ok = ([bool(v) for v in self._in_region(self.scene, ends)]
                  if self.mode == "endpoints" else None)
            s = (ends, ok)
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
        return self._known[index].copy(), self._res[index].copy()

    def stats(self) -> CheckerStats:
        """The counters so far."""
        return CheckerStats(self.checks, self.tests, self.samples, len(self.nodes) - 1,
                            self.refused_static, self.refused_test, self.repeats)

    def warm_up(self) -> None:
        """Load (or compile) the compiled test now, on copies, leaving the checker unchanged.

        Called by :func:`muexact.planning.plan` during set-up, so the search time excludes it.
        """
        if self.engine != "compiled":
            return
        self._reserve()
        fp, ps = self.pool.footprint, self.pool.pieces
        _test_kernel(
            0, self._known.copy(), self._res.copy(), self._parent_arr.copy(), self._seg_off,
            self._seg_len, self._segs.copy(), fp.verts, fp.centroid, self._pfw.copy(),
            self._pbox.copy(), self._ubox.copy(), self._draws, self._dpos, self._cp_arr,
            self._verdict_arr, fp.nv, ps.start, ps.verts, ps.nv, ps.aabb, self._scratch_lv,
            self._scratch_nodes, self._scratch_mark.copy(), self._scratch_uniq,
            self._scratch_need)

    # ------------------------------------------------------------------ the memo
    def _grow(self) -> None:
        cap = self._known.shape[0] * 2
        n = self._known.shape[0]
        for name in ("_known", "_res"):
            old = getattr(self, name)
            new = np.zeros((cap, self._size), dtype=bool)
            new[:n] = old
            setattr(self, name, new)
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
        if len(seg) > self._max_seg:
            self._max_seg = len(seg)

    def _place_row(self, idx: int) -> None:
        """Place the footprint at node row ``idx``'s poses (the compiled test does this itself)."""
        off, ln = int(self._seg_off[idx]), int(self._seg_len[idx])
        fp = self.pool.footprint
        self._place(self._segs[off:off + ln], fp.verts, fp.nv, fp.centroid,
                    self._pfw[off:off + ln], self._pbox[off:off + ln])
        box = self._pbox[off:off + ln].reshape(-1, 4)
        self._ubox[idx] = (box[:, 0].min(), box[:, 1].min(), box[:, 2].max(), box[:, 3].max())

    def _reserve(self) -> None:
        """Make sure the next test can draw up to ``N_max`` worlds from the current block."""
        nmax = self._checkpoints[-1]
        if self._dpos + nmax > self._draws.size:
            rest = self._draws[self._dpos:]
            fresh = self._rng.integers(0, self._size, size=max(DRAW_BLOCK, nmax))
            self._draws = np.concatenate([rest, fresh])
            self._dpos = 0

    def _ensure(self, idx: int, worlds: np.ndarray) -> None:
        """Make node ``idx`` know its path result in each of ``worlds`` (unique indices).

        Reference implementation in numpy of what :func:`_test_kernel` does compiled.
        """
        known, res, parent = self._known, self._res, self._parent_arr
        chain = []
        cur = idx
        m = worlds
        while cur >= 0:
            m = m[~known[cur, m]]
            if m.size == 0:
                break
            chain.append((cur, m))
            cur = int(parent[cur])
        for cur, m in reversed(chain):
            par = int(parent[cur])
            if par >= 0:
                pres = res[par, m]
                res[cur, m] = pres
                need = m[~pres]
            else:
                need = m
            if need.size:
                off, ln = self._seg_off[cur], self._seg_len[cur]
                res[cur, need] = self.pool.collides(self._segs[off:off + ln], need)
                self.checks += int(need.size)
            known[cur, m] = True

    def _test_python(self, idx: int) -> bool:
        drawn = 0
        hits = 0
        res = self._res[idx]
        for cp, verdict in zip(self._checkpoints, self._verdicts, strict=True):
            w = self._draws[self._dpos + drawn:self._dpos + cp]
            drawn = cp
            self._ensure(idx, np.unique(w))
            hits += int(np.count_nonzero(res[w]))
            v = verdict[hits]
            if v != 0:
                self._dpos += drawn
                self.samples += drawn
                return bool(v > 0)
        raise AssertionError("the last verdict row has no 0")  # pragma: no cover

    def _test(self, idx: int) -> bool:
        """Run the sequential test on the path ending at node row ``idx``."""
        self.tests += 1
        self._reserve()
        if self.engine == "python":
            self._place_row(idx)
            return self._test_python(idx)
        depth = self._depth_of_candidate + 1
        if depth > self._scratch_lv.shape[0]:
            rows = max(depth, 2 * self._scratch_lv.shape[0])
            self._scratch_lv = np.zeros((rows, self._checkpoints[-1]), dtype=np.int64)
            self._scratch_nodes = np.zeros((rows, 2), dtype=np.int64)
        fp, ps = self.pool.footprint, self.pool.pieces
        outcome, drawn, checks = _test_kernel(
            idx, self._known, self._res, self._parent_arr, self._seg_off, self._seg_len,
            self._segs, fp.verts, fp.centroid, self._pfw, self._pbox, self._ubox, self._draws,
            self._dpos, self._cp_arr, self._verdict_arr, fp.nv, ps.start, ps.verts, ps.nv,
            ps.aabb, self._scratch_lv,
            self._scratch_nodes, self._scratch_mark, self._scratch_uniq, self._scratch_need)
        self._dpos += drawn
        self.samples += drawn
        self.checks += checks
        return bool(outcome > 0)

    # ------------------------------------------------------------------ the planner's call
    def extend(self, node: Node, primitive: int) -> Node | None:
        """The child of ``node`` by ``primitive`` if its path passes the test, else ``None``.

        A pair asked before gets its first answer again (no second test of the same prefix).
        """
        key = (node.index, primitive)
        if key in self._tested:
            self.repeats += 1
            return self._tested[key]
        if not 0 <= primitive < self.n_primitives:
            raise ParameterError("primitive", f"expected 0..{self.n_primitives - 1}, got "
                                              f"{primitive!r}")
        ends, ok = self._successors(node)
        end = ends[primitive]
        if ok is not None:
            seg = end[None, :]
            inside = ok[primitive]
        else:
            seg = np.asarray(self._swept(np.asarray(node.pose, dtype=float),
                                         self.omegas[primitive], self.scene, self._resolution),
                             dtype=float)
            inside = bool(np.all(self._in_region(self.scene, seg)))
        if not inside:
            self.refused_static += 1
            self._tested[key] = None
            return None
        idx = len(self.nodes)
        if idx >= self._known.shape[0]:
            self._grow()
        self._parent_arr[idx] = node.index
        self._store_segment(idx, seg)
        self._depth_of_candidate = node.depth + 1
        if self._test(idx):
            child = Node(idx, (float(end[0]), float(end[1]), float(end[2])), node.index, primitive,
                         node.depth + 1, node.cost + self.step_cost)
            self.nodes.append(child)
            self._tested[key] = child
            return child
        self._known[idx] = False
        self._res[idx] = False
        self.refused_test += 1
        self._tested[key] = None
        return None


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
def _compiled_test(idx, known, res, parent, seg_off, seg_len, segs, fpv, fpc, pfw,  # noqa: ANN001
                pbox, ubox, draws, dpos, cps, verdict, fpn, start, verts, nv, aabb, lv, nodes,
                mark, uniq, need):
    """One sequential test of the path ending at row ``idx``: (outcome, drawn, checks).

    Mirrors ``ChanceConstraintChecker._test_python``: for the new draws of each check point,
    the worlds the candidate does not know are walked up the tree to the first node that
    knows them, then down, evaluating a segment only where its prefix is still free.
    """
    o = seg_off[idx]
    m = seg_len[idx]
    _place_kernel(segs[o:o + m], fpv, fpn, fpc, pfw[o:o + m], pbox[o:o + m])
    ubox[idx, 0] = np.inf
    ubox[idx, 1] = np.inf
    ubox[idx, 2] = -np.inf
    ubox[idx, 3] = -np.inf
    for i in range(o, o + m):
        for f in range(pbox.shape[1]):
            ubox[idx, 0] = min(ubox[idx, 0], pbox[i, f, 0])
            ubox[idx, 1] = min(ubox[idx, 1], pbox[i, f, 1])
            ubox[idx, 2] = max(ubox[idx, 2], pbox[i, f, 2])
            ubox[idx, 3] = max(ubox[idx, 3], pbox[i, f, 3])
    checks = 0
    drawn = 0
    hits = 0
    for c in range(cps.shape[0]):
        cp = cps[c]
        nu = 0
        for j in range(drawn, cp):
            w = draws[dpos + j]
            if not known[idx, w] and not mark[w]:
                mark[w] = True
                uniq[nu] = w
                nu += 1
        for i in range(nu):
            mark[uniq[i]] = False
        # walk up: level l holds the worlds still unknown at the l-th node of the chain
        levels = 0
        cur = idx
        nsrc = nu
        while cur >= 0 and nsrc > 0:
            k = 0
            for i in range(nsrc):
                w = uniq[i] if levels == 0 else lv[levels - 1, i]
                if not known[cur, w]:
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
            for i in range(k):
                w = lv[lvl, i]
                if par >= 0 and res[par, w]:
                    res[node, w] = True
                else:
                    res[node, w] = seg_hit(node, w, seg_off, seg_len, pfw, pbox, ubox, fpn,
                                           start, verts, nv, aabb)
                    checks += 1
                known[node, w] = True
        for j in range(drawn, cp):
            if res[idx, draws[dpos + j]]:
                hits += 1
        drawn = cp
        v = verdict[c, hits]
        if v != 0:
            return v, drawn, checks
    return -1, drawn, checks



def _test_kernel(*args: Any) -> tuple[int, int, int]:
    """The compiled test (compiled on first use, then cached on disk by numba)."""
    return _compiled_test(*args)  # type: ignore[no-any-return]
