"""The RRT's compiled parts: the nearest-node and primitive kernels, and its default loop
(``expand="one"``, untried primitives first) compiled on the checker's arrays.

:func:`compiled_rrt` runs :func:`~muexact.planning.planners.rrt.rrt`'s default loop in one compiled
function, :func:`_rrt_search`: the same targets (drawn by Python from the planner's generator,
in the same blocks), nearest node, primitive choice and one test per iteration through the
checker's own kernels (``kernels.successors``, ``kernels.test_batch``) on the arrays of a
:class:`~muexact.planning.native.kernel_binding.KernelBinding`. It returns to Python every
:data:`ITERATION_BUDGET` iterations (to see a Ctrl-C), for the next block of targets, when the
checker must draw worlds or make room, and at a goal candidate (for the gate), so the tree,
draws, counts and answers are the Python loop's (tests/test_rrt_loop.py).

Example::

    found = compiled_rrt(checker, checker.kernel_binding(), rng, 5000, 0.3, False, True)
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
    LoopArrays,
    RRTConsts,
    RRTSuccessors,
    RRTTree,
    placeholder,
)
from muexact.planning.native.kernel_binding import grown
from muexact.planning.native.kernels import successors, test_batch


@njit(cache=True)
def nearest_kernel(xs, ys, cs, sn, alive, n, qx, qy, qt, scratch):
    """The metric's argmin over the first ``n`` nodes still ``alive`` (-1 if none)."""
    cq = np.cos(qt)
    sq = np.sin(qt)
    mx = 0.0
    ma = 0.0
    for i in range(n):
        if not alive[i]:
            continue
        dx = xs[i] - qx
        dy = ys[i] - qy
        d = dx * dx + dy * dy
        a = 1.0 - (cs[i] * cq + sn[i] * sq)  # 1 - cos(theta_i - qt)
        a *= a
        scratch[i, 0] = d
        scratch[i, 1] = a
        mx = max(mx, d)
        ma = max(ma, a)
    sx = 0.5 / mx if mx > 0 else 0.0
    sa = 0.5 / ma if ma > 0 else 0.0
    best = -1
    bscore = np.inf
    for i in range(n):
        if not alive[i]:
            continue
        score = sx * scratch[i, 0] + sa * scratch[i, 1]
        if score < bscore:
            bscore = score
            best = i
    return best


@njit(cache=True)
def pick_primitive(ends, mask, qx, qy, qt, metric):
    """The primitive whose end pose is nearest to the target, among bits not set in ``mask``.

    ``metric`` False: squared distance in the plane; True: the nearest-node metric, normalised
    over the candidates.
    """
    n = ends.shape[0]
    dd = np.empty(n)
    aa = np.empty(n)
    mx = 0.0
    ma = 0.0
    for k in range(n):
        dx = ends[k, 0] - qx
        dy = ends[k, 1] - qy
        a = 1.0 - np.cos(ends[k, 2] - qt)
        dd[k] = dx * dx + dy * dy
        aa[k] = a * a
        if not mask >> k & 1:
            mx = max(mx, dd[k])
            ma = max(ma, aa[k])
    sx = 1.0
    sa = 0.0
    if metric:
        sx = 0.5 / mx if mx > 0 else 0.0
        sa = 0.5 / ma if ma > 0 else 0.0
    best = -1
    bd = np.inf
    for k in range(n):
        if mask >> k & 1:
            continue
        d = sx * dd[k] + sa * aa[k]
        if d < bd:
            bd = d
            best = k
    return best


@njit(cache=True)
def closest_kernel(xs, ys, cs, sn, alive, n, qx, qy, qt, scratch):
    """The published code's nearest rule over the first ``n`` entries still ``alive``.

    The metric of :func:`nearest_kernel`, except that when either maximum is below ``1e-5``
    the first alive entry wins (-1 if none is alive).
    """
    cq = np.cos(qt)
    sq = np.sin(qt)
    mx = 0.0
    ma = 0.0
    first = -1
    for i in range(n):
        if not alive[i]:
            continue
        if first < 0:
            first = i
        dx = xs[i] - qx
        dy = ys[i] - qy
        d = dx * dx + dy * dy
        a = 1.0 - (cs[i] * cq + sn[i] * sq)
        a *= a
        scratch[i, 0] = d
        scratch[i, 1] = a
        mx = max(mx, d)
        ma = max(ma, a)
    if first < 0 or mx < 1e-5 or ma < 1e-5:
        return first
    sx = 0.5 / mx
    sa = 0.5 / ma
    best = first
    bscore = np.inf
    for i in range(first, n):
        if not alive[i]:
            continue
        score = sx * scratch[i, 0] + sa * scratch[i, 1]
        if score < bscore:
            bscore = score
            best = i
    return best



#: what the compiled loop returns
(_DONE_TARGETS, _EXHAUSTED, _SOLVED, _GOAL, _DRAWS, _SPACE, _YIELD) = range(7)
#: slots of the loop's int64 state ``iv``
(_N, _IT, _POS, _BLEN, _PJ, _PK, _ARG0, _ARG1, _ARG2, _BUDGET, _PRUNE, _METRIC, _FULL,
 _LEN) = range(14)
#: iterations between two returns to Python (to see a Ctrl-C): a few milliseconds
ITERATION_BUDGET = 512
#: targets drawn from the planner's generator at a time (as
# :func:`muexact.planning.planners.rrt._targets`)
TARGET_BLOCK = 4096


@njit(cache=True)
def _rrt_search(iv, fv, rt, tr, sc, arrays):
    """The RRT's default loop, compiled; returns a status (``_DONE_TARGETS``...).

    ``iv`` the loop's state (slots ``_N``...), ``fv`` the :class:`RRTConsts`, ``rt`` the block of
    uniforms (4 per iteration), ``tr`` the :class:`RRTTree`, ``sc`` the :class:`RRTSuccessors`,
    ``arrays`` the binding's :class:`~muexact.planning.native.kernel_arrays.LoopArrays`. A return
    for draws or room leaves the iteration's choice in ``_PJ``, ``_PK``.
    """
    xs, ys, cs, sn, alive, scratch, tried, entry = (tr.xs, tr.ys, tr.cs, tr.sn, tr.alive,
                                                     tr.scratch, tr.tried, tr.entry)
    have, sc_ends, sc_inside, sc_cat = sc.have, sc.ends, sc.inside, sc.cat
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
    nmax = cps[cps.shape[0] - 1]
    step = fv.step
    todo = np.empty(1, dtype=np.int64)
    rows = np.empty(1, dtype=np.int64)
    done = 0
    while True:
        if iv[_PJ] < 0:
            if iv[_POS] >= iv[_BLEN]:
                return _DONE_TARGETS
            if done >= iv[_BUDGET]:
                return _YIELD
            done += 1
            p = iv[_POS]
            iv[_POS] = p + 1
            iv[_IT] += 1
            if rt[p, 0] < fv.goal_bias:
                qx = fv.goal_x
                qy = fv.goal_y
                qt = fv.goal_t
            else:
                qx = fv.x0 + (fv.x1 - fv.x0) * rt[p, 1]
                qy = fv.y0 + (fv.y1 - fv.y0) * rt[p, 2]
                qt = -math.pi + 2.0 * math.pi * rt[p, 3]
            j = nearest_kernel(xs, ys, cs, sn, alive, iv[_N], qx, qy, qt, scratch)
            if j < 0:
                return _EXHAUSTED
            node = entry[j]
            if not have[node]:
                e, c, ins = successors(tpose[node, 0], tpose[node, 1], tpose[node, 2], local,
                                       off, sfpv, sfpn, sfpc, region, sstart, sverts, snv,
                                       saabb)
                sc_ends[node] = e
                sc_cat[node] = c
                sc_inside[node] = ins
                have[node] = 1
            k = pick_primitive(sc_ends[node], tried[j], qx, qy, qt, iv[_METRIC] != 0)
            if k < 0:
                continue
            tried[j] |= 1 << k
            if iv[_PRUNE] != 0 and tried[j] == iv[_FULL]:
                alive[j] = False
            iv[_PJ] = j
            iv[_PK] = k
        j = iv[_PJ]
        k = iv[_PK]
        node = entry[j]
        if not sc_inside[node, k]:  # refused by the region (or the static map): no test
            if cv[LOG] + 1 > log.shape[0]:
                iv[_ARG0] = cv[NODES]
                iv[_ARG1] = 0
                iv[_ARG2] = tdepth[node] + 1
                return _SPACE
            cv[REFUSED_STATIC] += 1
            log[cv[LOG], 0] = node
            log[cv[LOG], 1] = k
            log[cv[LOG], 2] = -1
            cv[LOG] += 1
            iv[_PJ] = -1
            continue
        nn = cv[NODES]
        if (nn + 1 > state.shape[0] or cv[SEG_END] + lens[k] > segs.shape[0]
                or tdepth[node] + 2 > lv.shape[0] or cv[LOG] + 1 > log.shape[0]
                or nn + 1 > tpose.shape[0] or nn + 1 > have.shape[0]
                or iv[_N] + 1 > xs.shape[0]):
            iv[_ARG0] = nn + 1
            iv[_ARG1] = lens[k]
            iv[_ARG2] = tdepth[node] + 1
            return _SPACE
        if cv[DPOS] + nmax > draws.shape[0]:
            return _DRAWS
        todo[0] = k
        drawn, checks, fills = test_batch(rows, nn, node, todo, sc_cat[node], off, cv[DPOS],
                                          memo, table, pfp, pool)
        cv[DPOS] += drawn
        cv[SAMPLES] += drawn
        cv[CHECKS] += checks
        cv[MEMO_MISSES] += fills
        cv[TESTS] += 1
        r = rows[0]
        log[cv[LOG], 0] = node
        log[cv[LOG], 1] = k
        log[cv[LOG], 2] = r
        cv[LOG] += 1
        iv[_PJ] = -1
        if r < 0:
            cv[REFUSED_TEST] += 1
            continue
        px = sc_ends[node, k, 0]
        py = sc_ends[node, k, 1]
        pt = sc_ends[node, k, 2]
        tpose[r, 0] = px
        tpose[r, 1] = py
        tpose[r, 2] = pt
        tcost[r] = tcost[node] + step
        tdepth[r] = tdepth[node] + 1
        tprim[r] = k
        have[r] = 0
        cv[SEG_END] += lens[k]
        cv[NODES] += 1
        if fv.goal_x0 <= px < fv.goal_x1 and fv.goal_y0 <= py < fv.goal_y1:
            iv[_ARG0] = r
            return _SOLVED if fv.stop_at_goal != 0.0 else _GOAL
        n = iv[_N]
        xs[n] = px
        ys[n] = py
        cs[n] = np.cos(pt)
        sn[n] = np.sin(pt)
        alive[n] = True
        tried[n] = 0
        entry[n] = r
        iv[_N] = n + 1


def compiled_rrt(checker: Any, binding: Any, rng: np.random.Generator, max_iterations: int,
                 goal_bias: float, prune: bool, metric: bool) -> SearchResult:
    """The RRT's default loop (``expand="one"``, ``untried=True``) run compiled on ``binding``.

    The caller has checked the arguments and that the root does not end the search.
    """
    root = checker.root
    nprim = checker.n_primitives
    x0, y0, x1, y1 = checker.region
    gx, gy, gt = checker.goal_centre
    bx0, bx1, by0, by1 = binding.goal_box
    fv = RRTConsts(*(float(v) for v in (goal_bias, x0, y0, x1, y1, gx, gy, gt, checker.step_cost,  # type: ignore[call-arg]
                                     bx0, bx1, by0, by1)), 0.0 if binding.gated else 1.0)
    cap = 1024
    xs, ys, cs, sn = (np.zeros(cap) for _ in range(4))
    alive = np.ones(cap, dtype=np.bool_)
    scratch = np.empty((cap, 2))
    tried = np.zeros(cap, dtype=np.int64)
    entry = np.zeros(cap, dtype=np.int64)
    xs[0], ys[0] = root.pose[0], root.pose[1]
    cs[0], sn[0] = math.cos(root.pose[2]), math.sin(root.pose[2])
    entry[0] = root.index
    arrays = binding.arrays()
    rows = arrays.tree.pose.shape[0]  # one row per node row of the store
    m = arrays.checker.scene.prims.local.shape[0]  # the checked poses of all primitives
    have = np.zeros(rows, dtype=np.int8)
    sc_ends = np.zeros((rows, nprim, 3))
    sc_inside = np.zeros((rows, nprim), dtype=np.bool_)
    sc_cat = np.zeros((rows, m, 3))
    iv = np.zeros(_LEN, dtype=np.int64)
    iv[_N] = 1
    iv[_PJ] = -1
    iv[_BUDGET] = ITERATION_BUDGET
    iv[_PRUNE] = int(prune)
    iv[_METRIC] = int(metric)
    iv[_FULL] = (1 << nprim) - 1
    block = max(1, min(max_iterations, TARGET_BLOCK))
    left = max_iterations
    rt = np.zeros((0, 4))
    requested = interrupt.requested
    while True:
        if iv[_POS] >= iv[_BLEN]:  # the next block of targets, as _targets draws it
            if left <= 0:
                binding.adopt()
                return SearchResult(False, None, max_iterations, stop_reason="iteration-limit")
            rt = np.ascontiguousarray(rng.random((block, 4))[:left])
            left -= block
            iv[_POS] = 0
            iv[_BLEN] = rt.shape[0]
        if requested() and iv[_PJ] < 0:  # Ctrl-C inside a deferred region
            binding.adopt()
            return SearchResult(False, None, int(iv[_IT]), interrupted=True,
                                stop_reason="interrupted")
        status = _rrt_search(iv, fv, rt, RRTTree(xs, ys, cs, sn, alive, scratch, tried, entry),
                             RRTSuccessors(have, sc_ends, sc_inside, sc_cat), binding.arrays())
        if status in (_YIELD, _DONE_TARGETS):
            continue
        if status == _DRAWS:
            binding.reserve_draws(1)
            continue
        if status == _SPACE:
            binding.reserve_space(int(iv[_ARG0]), int(iv[_ARG1]), int(iv[_ARG2]), 1)
            need = int(iv[_ARG0])
            have = grown(have, need)
            sc_ends, sc_inside, sc_cat = (grown(a, need) for a in (sc_ends, sc_inside, sc_cat))
            if iv[_N] + 1 > xs.shape[0]:
                xs, ys, cs, sn = (grown(a, iv[_N] + 1) for a in (xs, ys, cs, sn))
                alive = grown(alive, xs.shape[0], True)
                tried, entry = grown(tried, xs.shape[0]), grown(entry, xs.shape[0])
                scratch = np.empty((xs.shape[0], 2))
            continue
        binding.adopt()
        iterations = int(iv[_IT])
        if status == _EXHAUSTED:
            return SearchResult(False, None, iterations, stop_reason="exhausted")
        child = binding.node(int(iv[_ARG0]))
        if checker.goal_reached(child):
            return SearchResult(True, child, iterations, stop_reason="goal")
        # a goal candidate the gate refused: a dead end, kept out of the tree; go on


def warm_up_args() -> tuple[Any, ...]:
    """Arguments of :func:`_rrt_search` of the types a search passes (each group's
    :func:`~muexact.planning.native.kernel_arrays.placeholder`), one element each, on which it
    returns ``_DONE_TARGETS`` at once: no test pending, an empty block of targets (it reads nothing
    else and writes nothing; tested)."""
    iv = np.zeros(_LEN, dtype=np.int64)
    iv[_PJ] = -1
    return (iv, placeholder(RRTConsts), np.zeros((1, 4)), placeholder(RRTTree),
            placeholder(RRTSuccessors), placeholder(LoopArrays))


def warm_up() -> None:
    """Load (or compile) the loop, so a timed search does not pay for it."""
    _rrt_search(*warm_up_args())
