"""Hybrid A*'s compiled parts: the cells of end poses, and the whole search loop on the checker's
arrays (:func:`compiled_search`).

:func:`compiled_search` runs :func:`~muexact.planning.planners.hybrid_astar.hybrid_astar`'s loop
(rules ``"muexact"`` or ``"published"``) in one compiled function, :func:`_search`, that grows
the tree through the checker's own kernels (``kernels.successors``, ``kernels.test_batch``) on
the arrays of a :class:`~muexact.planning.native.kernel_binding.KernelBinding`. It returns to Python
every :data:`POP_BUDGET` pops (to see a Ctrl-C), when the checker must draw worlds or make
room, and at a goal candidate (for the gate), so the same tree, draws, counts and answers come
out as from the Python loop (tests/test_hybrid_astar_loop.py). :func:`distance` is the
heuristic of both loops.

Example::

    found = compiled_search(checker, checker.kernel_binding(), 5000, 0.25, math.pi / 2, 4)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from muexact import interrupt
from muexact.planning.contract import SearchResult
from muexact.planning.native.compiled import njit
from muexact.planning.native.kernel_arrays import (
    CHECKS,
    DPOS,
    LOG,
    MEMO_MISSES,
    NODES,
    REFUSED_STATIC,
    REFUSED_TEST,
    SAMPLES,
    SEG_END,
    TESTS,
    HybridConsts,
    HybridGrid,
    HybridState,
    LoopArrays,
    placeholder,
)
from muexact.planning.native.kernel_binding import grown
from muexact.planning.native.kernels import successors, test_batch


def cell_of(x: float, y: float, t: float, xy: float, th: float, nth: int) -> tuple[int, int, int]:
    """The cell of a configuration (heading bins taken modulo a full turn)."""
    return (math.floor(x / xy), math.floor(y / xy), math.floor(t / th) % nth)


@njit(cache=True)
def end_cells(ends, xy, th, nth, up):
    """Cells of end poses (k, 3) as an int array (k, 3), and their (x, y) (k, 2).

    ``up`` 0: x, y cells ``floor(x / xy)``, heading ``floor(t / th) mod nth`` (ours); 1: the
    published rule, ``ceil(x / xy)`` and ``floor((t mod 2 pi) / th)``.
    """
    k = ends.shape[0]
    out = np.empty((k, 3), dtype=np.int64)
    pts = np.empty((k, 2))
    for i in range(k):
        if up:
            out[i, 0] = np.ceil(ends[i, 0] / xy)
            out[i, 1] = np.ceil(ends[i, 1] / xy)
            out[i, 2] = np.floor((ends[i, 2] % (2 * np.pi)) / th)
        else:
            out[i, 0] = np.floor(ends[i, 0] / xy)
            out[i, 1] = np.floor(ends[i, 1] / xy)
            out[i, 2] = np.floor(ends[i, 2] / th) % nth
        pts[i, 0] = ends[i, 0]
        pts[i, 1] = ends[i, 1]
    return out, pts


def distance(dx: float, dy: float) -> float:
    """The heuristic's Euclidean distance, ``sqrt(dx * dx + dy * dy)``.

    One formula for the Python and the compiled loops (``math.hypot`` differs from the C
    library's ``hypot`` in the last bit for about one pair in six, and between Python versions).
    """
    return math.sqrt(dx * dx + dy * dy)


#: what the compiled loop returns: exhausted (or out of iterations), solved, a goal candidate
#: for the gate, more world draws needed, more room needed, its budget of pops spent
_FAIL, _SOLVED, _GOAL, _DRAWS, _SPACE, _YIELD = range(6)
#: slots of the loop's own int64 state ``iv``
(_HEAP, _COUNTER, _ITERS, _CUR, _NWAIT, _ARG0, _ARG1, _ARG2, _ARG3, _MAXIT, _BUDGET, _RULES,
 _SAVED_LEN) = range(13)
#: pops between two returns to Python (to see a Ctrl-C): a few milliseconds of search
POP_BUDGET = 256
#: the largest cell grid the compiled loop allocates (int8 + float64 per cell); beyond it the
#: Python loop runs
MAX_GRID = 1 << 24


@njit(cache=True, inline="always")
def _before(hk, hi, a, b):
    """Heap order of entries a, b: by their keys ``hk`` in turn, then insertion counter (the
    Python tuples': ``f, h`` under our rules, ``f, cx, cy, heading`` under the published)."""
    for j in range(hk.shape[1]):
        if hk[a, j] != hk[b, j]:
            return hk[a, j] < hk[b, j]
    return hi[a, 0] < hi[b, 0]


@njit(cache=True, inline="always")
def _swap(hk, hi, a, b):
    for j in range(hk.shape[1]):
        t = hk[a, j]
        hk[a, j] = hk[b, j]
        hk[b, j] = t
    for j in range(3):
        u = hi[a, j]
        hi[a, j] = hi[b, j]
        hi[b, j] = u


@njit(cache=True)
def _search(ls, grid, fv, arrays):
    """Hybrid A*'s loop, compiled; returns a status (``_FAIL``...).

    ``ls`` a :class:`HybridState`, ``grid`` a :class:`HybridGrid`, ``fv`` the :class:`HybridConsts`,
    ``arrays`` the binding's :class:`~muexact.planning.native.kernel_arrays.LoopArrays`. Resumable:
    a return for draws or room leaves the expansion in ``ls``.
    """
    iv, hk, hi, closed, best, wk, wc = ls.iv, ls.hk, ls.hi, ls.closed, ls.best, ls.wk, ls.wc
    tree = arrays.tree
    ck = arrays.checker
    cv, tpose, tcost, tdepth, tprim, log = (tree.counters, tree.pose, tree.cost, tree.depth,
                                            tree.prim, tree.log)
    scene = ck.scene
    memo, table, pfp, pool = ck.memo, ck.table, ck.footprint, ck.pool  # read once, not per test
    local, sfp, region, sst = scene.prims.local, scene.footprint, scene.region, scene.static
    sfpv, sfpn, sfpc = sfp.verts, sfp.nv, sfp.centroid
    sstart, sverts, snv, saabb = sst.start, sst.verts, sst.nv, sst.aabb
    off, lens = scene.prims.off, scene.prims.lens
    state, segs, lv = memo.state, memo.segs, memo.lv
    draws, cps = table.draws, table.cps
    xy = fv.xy_cell
    th = fv.theta_cell
    nh = grid.headings
    nth = grid.nth
    published = iv[_RULES] != 0
    step = fv.step
    nmax = cps[cps.shape[0] - 1]
    nprim = off.shape[0] - 1
    batch = np.empty(nprim, dtype=np.int64)
    todo = np.empty(nprim, dtype=np.int64)
    rowbuf = np.empty(nprim, dtype=np.int64)
    rest = np.empty(nprim, dtype=np.int64)
    won = np.empty((nprim, 3), dtype=np.int64)  # the cells the round's passing children took
    pops = 0
    have = -1  # the node whose successors are in ends / cat / inside
    ends = np.empty((0, 3))
    cat = np.empty((0, 3))
    inside = np.empty(0, dtype=np.bool_)
    while True:
        node = iv[_CUR]
        if node < 0:
            if iv[_HEAP] == 0 or iv[_ITERS] >= iv[_MAXIT]:
                return _FAIL
            if pops >= iv[_BUDGET]:
                return _YIELD
            pops += 1
            # pop the heap's top
            n = iv[_HEAP] - 1
            _swap(hk, hi, 0, n)
            iv[_HEAP] = n
            i = 0
            while True:
                a = 2 * i + 1
                if a >= n:
                    break
                b = a + 1
                if b < n and _before(hk, hi, b, a):
                    a = b
                if _before(hk, hi, a, i):
                    _swap(hk, hi, a, i)
                    i = a
                else:
                    break
            node = hi[n, 1]
            cell = hi[n, 2]
            if closed[cell]:
                continue
            closed[cell] = 1
            iv[_ITERS] += 1
            px = tpose[node, 0]
            py = tpose[node, 1]
            if fv.goal_x0 <= px < fv.goal_x1 and fv.goal_y0 <= py < fv.goal_y1:
                iv[_ARG0] = node
                iv[_ARG1] = cell
                return _SOLVED if fv.stop_at_goal != 0.0 else _GOAL
            g = tcost[node] + step
            ends, cat, inside = successors(px, py, tpose[node, 2], local, off, sfpv, sfpn, sfpc,
                                           region, sstart, sverts, snv, saabb)
            have = node
            cells, _ = end_cells(ends, xy, th, nth, 1 if published else 0)
            nw = 0
            for k in range(nprim):
                cx = cells[k, 0] - grid.x0
                cy = cells[k, 1] - grid.y0
                lin = -1
                if 0 <= cx < grid.nx and 0 <= cy < grid.ny and 0 <= cells[k, 2] < nh:
                    lin = (cx * grid.ny + cy) * nh + cells[k, 2]
                    # ours: only a child the search could keep; published: every child
                    if not published and (closed[lin] or not g < best[lin]):
                        continue
                wk[nw] = k
                wc[nw, 0] = cells[k, 0]
                wc[nw, 1] = cells[k, 1]
                wc[nw, 2] = cells[k, 2]
                wc[nw, 3] = lin
                nw += 1
            if nw == 0:
                continue
            iv[_CUR] = node
            iv[_NWAIT] = nw
        # one round of the current expansion: the first waiting child of each cell
        if have != node:  # resumed after a return to Python
            ends, cat, inside = successors(tpose[node, 0], tpose[node, 1], tpose[node, 2],
                                           local, off, sfpv, sfpn, sfpc, region, sstart,
                                           sverts, snv, saabb)
            have = node
        g = tcost[node] + step
        nw = iv[_NWAIT]
        nb = nr = m = poses = 0
        for i in range(nw):
            dup = False
            for j in range(nb):
                q = batch[j]
                if wc[q, 0] == wc[i, 0] and wc[q, 1] == wc[i, 1] and wc[q, 2] == wc[i, 2]:
                    dup = True
                    break
            if dup:
                rest[nr] = i
                nr += 1
            else:
                batch[nb] = i
                nb += 1
                if inside[wk[i]]:
                    todo[m] = wk[i]
                    m += 1
                    poses += lens[wk[i]]
        if m > 0:
            nn = cv[NODES]
            if (nn + m > state.shape[0] or cv[SEG_END] + poses > segs.shape[0]
                    or tdepth[node] + 2 > lv.shape[0] or cv[LOG] + nb > log.shape[0]
                    or iv[_HEAP] + m > hk.shape[0] or nn + m > tpose.shape[0]):
                iv[_ARG0] = nn + m
                iv[_ARG1] = poses
                iv[_ARG2] = tdepth[node] + 1
                iv[_ARG3] = nb
                return _SPACE
            if cv[DPOS] + m * nmax > draws.shape[0]:
                iv[_ARG0] = m
                return _DRAWS
        elif cv[LOG] + nb > log.shape[0]:
            iv[_ARG0] = cv[NODES]
            iv[_ARG1] = 0
            iv[_ARG2] = tdepth[node] + 1
            iv[_ARG3] = nb
            return _SPACE
        # the answers, in the Python path's order: refused by the region first, then tested
        nlog = cv[LOG]
        for j in range(nb):
            k = wk[batch[j]]
            if not inside[k]:
                cv[REFUSED_STATIC] += 1
                log[nlog, 0] = node
                log[nlog, 1] = k
                log[nlog, 2] = -1
                nlog += 1
        nwon = 0
        if m > 0:
            rows = rowbuf[:m]
            drawn, checks, fills = test_batch(rows, cv[NODES], node, todo[:m], cat, off,
                                              cv[DPOS], memo, table, pfp, pool)
            cv[DPOS] += drawn
            cv[SAMPLES] += drawn
            cv[CHECKS] += checks
            cv[MEMO_MISSES] += fills
            cv[TESTS] += m
            grown = 0
            t = 0
            for j in range(m):
                k = todo[j]
                r = rows[j]
                log[nlog, 0] = node
                log[nlog, 1] = k
                log[nlog, 2] = r
                nlog += 1
                if r >= 0:
                    tpose[r, 0] = ends[k, 0]
                    tpose[r, 1] = ends[k, 1]
                    tpose[r, 2] = ends[k, 2]
                    tcost[r] = g
                    tdepth[r] = tdepth[node] + 1
                    tprim[r] = k
                    grown += lens[k]
                    cv[NODES] += 1
                else:
                    cv[REFUSED_TEST] += 1
            cv[SEG_END] += grown
            # push the passing children, in the batch's order
            for j in range(nb):
                i = batch[j]
                k = wk[i]
                if not inside[k]:
                    continue
                r = rows[t]
                t += 1
                if r < 0:
                    continue
                won[nwon, 0] = wc[i, 0]
                won[nwon, 1] = wc[i, 1]
                won[nwon, 2] = wc[i, 2]
                nwon += 1
                lin = wc[i, 3]
                dx = ends[k, 0] - fv.goal_x
                dy = ends[k, 1] - fv.goal_y
                h = np.sqrt(dx * dx + dy * dy)
                f = g + h
                e = iv[_HEAP]
                if published:  # kept only into an open cell it improves (by f)
                    if lin < 0 or closed[lin] or not f < best[lin]:
                        continue
                    best[lin] = f
                    hk[e, 1] = wc[i, 0]
                    hk[e, 2] = wc[i, 1]
                    hk[e, 3] = wc[i, 2]
                else:
                    if lin >= 0:
                        best[lin] = g
                    hk[e, 1] = h
                    hk[e, 2] = 0.0
                    hk[e, 3] = 0.0
                iv[_COUNTER] += 1
                hk[e, 0] = f
                hi[e, 0] = iv[_COUNTER]
                hi[e, 1] = r
                hi[e, 2] = lin
                iv[_HEAP] = e + 1
                while e > 0:  # sift up
                    up = (e - 1) // 2
                    if _before(hk, hi, e, up):
                        _swap(hk, hi, e, up)
                        e = up
                    else:
                        break
        cv[LOG] = nlog
        # the children still waiting: later ones into a cell no sibling won yet
        nw2 = 0
        for j in range(nr):
            i = rest[j]
            taken = False
            for q in range(nwon):
                if won[q, 0] == wc[i, 0] and won[q, 1] == wc[i, 1] and won[q, 2] == wc[i, 2]:
                    taken = True
                    break
            if not taken:
                wk[nw2] = wk[i]
                wc[nw2, 0] = wc[i, 0]
                wc[nw2, 1] = wc[i, 1]
                wc[nw2, 2] = wc[i, 2]
                wc[nw2, 3] = wc[i, 3]
                nw2 += 1
        iv[_NWAIT] = nw2
        if nw2 == 0:
            iv[_CUR] = -1


def compiled_search(checker: Any, binding: Any, max_iterations: int, xy_cell: float,
                    theta_cell: float, nth: int, rules: str = "muexact") -> SearchResult | None:
    """Hybrid A*'s loop run compiled (:func:`_search`) on a checker's arrays (``binding``),
    under ``rules`` ``"muexact"`` or ``"published"``.

    Returns None (run the Python loop) when the cell grid would be too large. The grid covers
    every cell a node can take: a node's footprint lies in the region, so its pose lies within
    the footprint's radius of it; a child lies within a primitive's reach of its parent.
    """
    scene = binding.arrays().checker.scene
    local, sfp, sfpc = scene.prims.local, scene.footprint.verts, scene.footprint.centroid
    reach = float(np.sqrt((local[:, 0] ** 2 + local[:, 1] ** 2).max())) if local.size else 0.0
    radius = float(np.sqrt((sfp[..., 0] ** 2 + sfp[..., 1] ** 2).max())) if sfp.size else 0.0
    radius += float(np.sqrt(sfpc[0] ** 2 + sfpc[1] ** 2))
    margin = reach + radius + xy_cell
    rx0, ry0, rx1, ry1 = checker.region
    x0, y0 = math.floor((rx0 - margin) / xy_cell) - 1, math.floor((ry0 - margin) / xy_cell) - 1
    nx = math.floor((rx1 + margin) / xy_cell) + 2 - x0
    ny = math.floor((ry1 + margin) / xy_cell) + 2 - y0
    published = rules == "published"
    # heading bins: ours modulo nth; the published floor((t mod 2 pi) / theta_cell)
    nh = math.floor(2 * math.pi / theta_cell) + 1 if published else nth
    if not (0 < nx * ny * nh <= MAX_GRID):
        return None
    grid = HybridGrid(x0, y0, nx, ny, nh, nth)
    closed = np.zeros(nx * ny * nh, dtype=np.int8)
    best = np.full(nx * ny * nh, math.inf)
    gx, gy, _ = checker.goal_centre
    gx0, gx1, gy0, gy1 = binding.goal_box
    fv = HybridConsts(float(gx0), float(gx1), float(gy0), float(gy1), float(gx), float(gy),
                float(checker.step_cost), float(xy_cell), float(theta_cell),
                0.0 if binding.gated else 1.0)
    root = checker.root
    x, y, t = root.pose
    h0 = distance(x - gx, y - gy)
    cap = max(64, 2 * checker.n_primitives)
    hk = np.zeros((cap, 4))
    hi = np.zeros((cap, 3), dtype=np.int64)
    if published:
        rc, _ = end_cells(np.asarray([root.pose], dtype=float), xy_cell, theta_cell, nth, 1)
        cx, cy, ct = (int(v) for v in rc[0])
        hk[0] = (h0, cx, cy, ct)
    else:
        cx, cy, ct = cell_of(x, y, t, xy_cell, theta_cell, nth)
        hk[0] = (h0, h0, 0.0, 0.0)
    c0 = ((cx - x0) * ny + (cy - y0)) * nh + ct
    hi[0] = (0, root.index, c0)
    best[c0] = h0 if published else 0.0
    iv = np.zeros(_SAVED_LEN, dtype=np.int64)
    iv[_RULES] = int(published)
    iv[_HEAP] = 1
    iv[_CUR] = -1
    iv[_MAXIT] = max_iterations
    iv[_BUDGET] = POP_BUDGET
    wk = np.zeros(checker.n_primitives, dtype=np.int64)
    wc = np.zeros((checker.n_primitives, 4), dtype=np.int64)
    requested = interrupt.requested
    while True:
        if requested():  # Ctrl-C inside a deferred region: seen between two kernel calls
            binding.adopt()
            return SearchResult(False, None, int(iv[_ITERS]), interrupted=True,
                                stop_reason="interrupted")
        status = _search(HybridState(iv, hk, hi, closed, best, wk, wc), grid, fv, binding.arrays())
        if status == _YIELD:
            continue
        if status == _DRAWS:
            binding.reserve_draws(int(iv[_ARG0]))
            continue
        if status == _SPACE:
            binding.reserve_space(int(iv[_ARG0]), int(iv[_ARG1]), int(iv[_ARG2]),
                                  int(iv[_ARG3]))
            hk = grown(hk, int(iv[_HEAP]) + checker.n_primitives)
            hi = grown(hi, hk.shape[0])
            continue
        binding.adopt()
        iterations = int(iv[_ITERS])
        if status == _FAIL:  # the heap ran empty, or the iterations ran out (empty first)
            return SearchResult(False, None, iterations, stop_reason="exhausted" if iv[_HEAP] == 0
                                else "iteration-limit")
        node = binding.node(int(iv[_ARG0]))
        if checker.goal_reached(node):
            return SearchResult(True, node, iterations, stop_reason="goal")
        # a goal candidate the gate refused: a dead end; another path into its cell may pass
        closed[iv[_ARG1]] = 0
        best[iv[_ARG1]] = math.inf


def warm_up_args() -> tuple[HybridState, HybridGrid, HybridConsts, LoopArrays]:
    """Arguments of :func:`_search` of the types a search passes (each group's
    :func:`~muexact.planning.native.kernel_arrays.placeholder`), one element each, on which it
    returns ``_FAIL`` at once: no expansion under way, an empty heap (it reads nothing else and
    writes nothing; tested)."""
    iv = np.zeros(_SAVED_LEN, dtype=np.int64)
    iv[_CUR] = -1
    return (HybridState(iv, *placeholder(HybridState)[1:]), placeholder(HybridGrid),
            placeholder(HybridConsts), placeholder(LoopArrays))


def warm_up() -> None:
    """Load (or compile) the compiled parts, so a timed search does not pay for them."""
    end_cells(np.zeros((1, 3)), 0.25, math.pi / 2, 4, 0)
    _search(*warm_up_args())
