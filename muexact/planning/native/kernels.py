"""The compiled layer (numba): every collision and chance-constraint kernel of the planners.

Python code calls these through thin wrappers (``geometry``, ``worlds``, ``certify``,
``checker``), which check and convert the arguments; a kernel trusts its arrays. All arrays are
C-contiguous; ``f8`` is float64, ``i8`` int64, ``i1`` int8, ``b1`` bool. Convex polygons are
counter-clockwise, padded to a common vertex count by repeating the last vertex (``nv`` holds the
true counts); polygons are closed sets, so touching is a hit.

Shared arrays:

- footprint ``fp`` (F, V, 2) f8 convex pieces about its centroid, ``fpnv`` (F,) i8, ``fpc`` (2,) f8;
- placed footprint ``fw`` (m, F, V, 2) f8 and piece boxes ``fbox`` (m, F, 4) f8
  (``x_min, y_min, x_max, y_max``), one row per pose;
- obstacle pieces by world (CSR): ``start`` (W + 1,) i8, ``verts`` (P, V, 2) f8, ``nv`` (P,) i8,
  ``aabb`` (P, 4) f8; world ``w`` owns pieces ``start[w]:start[w + 1]``;
- poses ``(m, 3)`` f8 ``x, y, theta``.

Kernels:

- ``convex_hit(av, na, bv, nb) -> bool``: separating-axis test of two convex polygons (inline).
- ``convex_hit_pair(av, bv) -> bool``: the same on two unpadded (k, 2) arrays.
- ``place_point(c, s, tx, ty, lx, ly) -> (x, y)``: the one rigid transform of a local vertex
  (rotation ``(c, s)``, then translation), used for footprints and obstacles alike (inline).
- ``place_footprint(poses, fp, fpnv, fpc, fw, fbox)``: fills ``fw`` and ``fbox``.
- ``segment_hits_world(w, start, verts, nv, aabb, fw, fbox, fpnv, lo, hi, ux0, uy0, ux1, uy1)
  -> bool``: does the footprint placed at rows ``lo:hi`` (whose union box is ``ux0..uy1``) touch
  a piece of world ``w``? The one collision inner loop (inline).
- ``collide_worlds(poses, worlds (n,) i8, fp, fpnv, fpc, start, verts, nv, aabb) -> (n,) i1``:
  1 where the footprint at any pose hits world ``worlds[i]`` (IndexError for a bad index).
- ``sample_hits(poses, fp, fpnv, fpc, samples (n, 3), ov (P, V, 2), onv (P,), oc (2,)) -> int``:
  how many obstacle poses ``samples`` make one obstacle (pieces about its centroid) touch.
- ``in_region(poses, fp, fpnv, fpc, region (4,), start, verts, nv, aabb) -> (m,) b1``: inside
  the closed region box and touching no piece of world 0 (the static map).
- ``successors(x, y, t, local (M, 3), off (k + 1,) i8, fp, fpnv, fpc, region, start, verts, nv,
  aabb) -> (ends (k, 3), checked (M, 3), inside (k,) b1)``: the primitives' checked poses from a
  pose, and whether each primitive stays inside (a ``SceneArrays``' fields).
- ``test_batch(rows (c,) i8, first, par, cand (c,) i8, cat (M, 3), off, dpos, memo, table, fp,
  pool) -> (drawn, checks, fills)``: sequential tests of candidate children, one after another
  (groups of a :class:`~muexact.planning.native.kernel_arrays.CheckerArrays`; memo states
  :data:`UNKNOWN`, :data:`FREE`, :data:`HIT`).
"""

from __future__ import annotations

import numpy as np

from muexact.planning.native import jitcache
from muexact.planning.native.compiled import njit

jitcache.load_numba_np()  # before the first kernel loads: numba without scipy.linalg

#: memo states of a (node, world) pair: not known yet, path free of that world, path hits it
UNKNOWN, FREE, HIT = 0, 1, 2

#: Above this many placed footprint pieces, a query goes through a uniform grid over them.
GRID_MIN = 12


@njit(cache=True, inline="always")
def _separates(av, na, bv, nb):
    """Whether an edge line of convex ``a`` has all of ``b`` strictly outside (``a`` CCW).

    ``(ey, -ex)`` is an edge's outward normal; by the separating-axis theorem two convex polygons
    are disjoint exactly when such an edge exists on one of them. A zero-length (padding) edge
    never separates.
    """
    for i in range(na):
        j = i + 1 if i + 1 < na else 0
        ax = av[i, 0]
        ay = av[i, 1]
        nx = av[j, 1] - ay
        ny = ax - av[j, 0]
        outside = True
        for k in range(nb):
            if nx * (bv[k, 0] - ax) + ny * (bv[k, 1] - ay) <= 0.0:
                outside = False
                break
        if outside and (nx != 0.0 or ny != 0.0):
            return True
    return False


@njit(cache=True, inline="always")
def convex_hit(av, na, bv, nb):
    """Separating-axis test of two convex polygons (closed: touching is a hit)."""
    return not (_separates(av, na, bv, nb) or _separates(bv, nb, av, na))


@njit(cache=True)
def convex_hit_pair(av, bv):
    """:func:`convex_hit` of two unpadded counter-clockwise (k, 2) arrays."""
    return convex_hit(av, av.shape[0], bv, bv.shape[0])


@njit(cache=True, inline="always")
def place_point(c, s, tx, ty, lx, ly):
    """A local vertex rotated by ``(cos, sin) = (c, s)``, then moved by ``(tx, ty)``."""
    return c * lx - s * ly + tx, s * lx + c * ly + ty


@njit(cache=True)
def place_footprint(poses, fp, fpnv, fpc, fw, fbox):
    """Footprint pieces at each pose into ``fw`` (m, F, V, 2) and their boxes ``fbox`` (m, F, 4)."""
    for i in range(poses.shape[0]):
        c = np.cos(poses[i, 2])
        s = np.sin(poses[i, 2])
        tx = poses[i, 0] + fpc[0]
        ty = poses[i, 1] + fpc[1]
        for f in range(fp.shape[0]):
            x0 = y0 = np.inf
            x1 = y1 = -np.inf
            for v in range(fp.shape[1]):
                wx, wy = place_point(c, s, tx, ty, fp[f, v, 0], fp[f, v, 1])
                fw[i, f, v, 0] = wx
                fw[i, f, v, 1] = wy
                if v < fpnv[f]:
                    x0 = min(x0, wx)
                    y0 = min(y0, wy)
                    x1 = max(x1, wx)
                    y1 = max(y1, wy)
            fbox[i, f, 0] = x0
            fbox[i, f, 1] = y0
            fbox[i, f, 2] = x1
            fbox[i, f, 3] = y1


@njit(cache=True)
def union_box(fbox):
    """The bounding box ``[x_min, y_min, x_max, y_max]`` of all placed footprint pieces."""
    u = np.array([np.inf, np.inf, -np.inf, -np.inf])
    for i in range(fbox.shape[0]):
        for f in range(fbox.shape[1]):
            u[0] = min(u[0], fbox[i, f, 0])
            u[1] = min(u[1], fbox[i, f, 1])
            u[2] = max(u[2], fbox[i, f, 2])
            u[3] = max(u[3], fbox[i, f, 3])
    return u


@njit(cache=True, inline="always")
def _piece_hits_rows(verts, nv, aabb, p, fw, fbox, fpnv, lo, hi):
    """Does piece ``p`` touch the footprint placed at any of rows ``lo:hi``?"""
    bx0, by0, bx1, by1 = aabb[p, 0], aabb[p, 1], aabb[p, 2], aabb[p, 3]
    for i in range(lo, hi):
        for f in range(fw.shape[1]):
            if (bx0 > fbox[i, f, 2] or bx1 < fbox[i, f, 0]
                    or by0 > fbox[i, f, 3] or by1 < fbox[i, f, 1]):
                continue
            if convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                return True
    return False


@njit(cache=True, inline="always")
def segment_hits_world(w, start, verts, nv, aabb, fw, fbox, fpnv, lo, hi,
                       ux0, uy0, ux1, uy1):
    """Does the footprint placed at rows ``lo:hi`` (union box ``ux0..uy1``) touch world ``w``?"""
    for p in range(start[w], start[w + 1]):
        if aabb[p, 0] > ux1 or aabb[p, 2] < ux0 or aabb[p, 1] > uy1 or aabb[p, 3] < uy0:
            continue
        if _piece_hits_rows(verts, nv, aabb, p, fw, fbox, fpnv, lo, hi):
            return True
    return False


@njit(cache=True, _nrt=False)
def _segment_hits(w, start, verts, nv, aabb, fw, fbox, fpnv, lo, hi,
                  ux0, uy0, ux1, uy1):
    """:func:`segment_hits_world` as a call compiled without reference counts (narrow phase)."""
    return segment_hits_world(w, start, verts, nv, aabb, fw, fbox, fpnv, lo, hi, ux0, uy0, ux1, uy1)


@njit(cache=True)
def _pose_grid(fbox, u):
    """Bucket the placed pieces (items ``i * nf + f``) into a uniform grid over box ``u``.

    The cell side is the pieces' mean box side (so an item spans a few cells) but at most 128
    cells a side. Returns ``(cell, nx, ny, start, items)``, items of cell ``c`` being
    ``items[start[c]:start[c + 1]]``.
    """
    m, nf = fbox.shape[0], fbox.shape[1]
    size = 0.0
    for i in range(m):
        for f in range(nf):
            size += max(fbox[i, f, 2] - fbox[i, f, 0], fbox[i, f, 3] - fbox[i, f, 1])
    size /= m * nf
    cell = max(size, (u[2] - u[0]) / 128, (u[3] - u[1]) / 128, 1e-9)
    nx = int((u[2] - u[0]) / cell) + 1
    ny = int((u[3] - u[1]) / cell) + 1
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for rnd in range(2):  # count the items per cell, then fill them in
        fill = start[:-1].copy()
        items = np.empty(start[-1] if rnd else 0, dtype=np.int64)
        for i in range(m):
            for f in range(nf):
                cx0 = min(nx - 1, int((fbox[i, f, 0] - u[0]) / cell))
                cx1 = min(nx - 1, int((fbox[i, f, 2] - u[0]) / cell))
                cy0 = min(ny - 1, int((fbox[i, f, 1] - u[1]) / cell))
                cy1 = min(ny - 1, int((fbox[i, f, 3] - u[1]) / cell))
                for cy in range(cy0, cy1 + 1):
                    for cx in range(cx0, cx1 + 1):
                        c = cy * nx + cx
                        if rnd:
                            items[fill[c]] = i * nf + f
                            fill[c] += 1
                        else:
                            start[c + 1] += 1
        if not rnd:
            for c in range(nx * ny):
                start[c + 1] += start[c]
    return cell, nx, ny, start, items


@njit(cache=True, inline="always")
def _piece_hits(verts, nv, aabb, p, fw, fbox, fpnv, u, grid, cell, nx, ny,
                gstart, gitems):
    """Does piece ``p`` touch the footprint at any placed pose (through the grid if ``grid``)?"""
    bx0, by0, bx1, by1 = aabb[p, 0], aabb[p, 1], aabb[p, 2], aabb[p, 3]
    if bx0 > u[2] or bx1 < u[0] or by0 > u[3] or by1 < u[1]:
        return False
    if not grid:
        return _piece_hits_rows(verts, nv, aabb, p, fw, fbox, fpnv, 0, fw.shape[0])
    nf = fw.shape[1]
    cx0 = max(0, int((bx0 - u[0]) / cell))
    cx1 = min(nx - 1, int((bx1 - u[0]) / cell))
    cy0 = max(0, int((by0 - u[1]) / cell))
    cy1 = min(ny - 1, int((by1 - u[1]) / cell))
    for cy in range(cy0, cy1 + 1):
        for cx in range(cx0, cx1 + 1):
            c = cy * nx + cx
            for q in range(gstart[c], gstart[c + 1]):
                it = gitems[q]
                i = it // nf
                f = it - i * nf
                if (bx0 > fbox[i, f, 2] or bx1 < fbox[i, f, 0]
                        or by0 > fbox[i, f, 3] or by1 < fbox[i, f, 1]):
                    continue
                if convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                    return True
    return False


@njit(cache=True)
def _placed(poses, fp, fpnv, fpc):
    """The footprint placed at ``poses``: fresh ``fw`` and ``fbox`` arrays."""
    m = poses.shape[0]
    fw = np.empty((m, fp.shape[0], fp.shape[1], 2))
    fbox = np.empty((m, fp.shape[0], 4))
    place_footprint(poses, fp, fpnv, fpc, fw, fbox)
    return fw, fbox


@njit(cache=True)
def collide_worlds(poses, worlds, fp, fpnv, fpc, start, verts, nv, aabb):
    """For each requested world: does the footprint at any pose hit any of the world's pieces?

    Returns an int8 array (1 hit, 0 free); a world index out of range raises IndexError. Many
    poses (swept paths, certification) go through a uniform grid over the placed footprints.
    """
    fw, fbox = _placed(poses, fp, fpnv, fpc)
    nw = start.shape[0] - 1
    out = np.zeros(worlds.shape[0], dtype=np.int8)
    u = union_box(fbox)
    grid = poses.shape[0] * fp.shape[0] >= GRID_MIN
    if grid:
        cell, nx, ny, gstart, gitems = _pose_grid(fbox, u)
    for wi in range(worlds.shape[0]):
        w = worlds[wi]
        if w < 0 or w >= nw:
            raise IndexError("world index out of range")
        if grid:
            for p in range(start[w], start[w + 1]):
                if _piece_hits(verts, nv, aabb, p, fw, fbox, fpnv, u, True, cell, nx, ny,
                               gstart, gitems):
                    out[wi] = 1
                    break
        elif segment_hits_world(w, start, verts, nv, aabb, fw, fbox, fpnv, 0, poses.shape[0],
                                u[0], u[1], u[2], u[3]):
            out[wi] = 1
    return out


@njit(cache=True)
def sample_hits(poses, fp, fpnv, fpc, samples, ov, onv, oc):
    """How many obstacle poses ``samples`` (n, 3) make the obstacle touch the placed footprint.

    ``ov`` (P, V, 2) are the obstacle's convex pieces relative to its centroid ``oc``; each
    sample is placed on the fly (no world arrays are built).
    """
    fw, fbox = _placed(poses, fp, fpnv, fpc)
    u = union_box(fbox)
    grid = poses.shape[0] * fp.shape[0] >= GRID_MIN
    if grid:
        cell, nx, ny, gstart, gitems = _pose_grid(fbox, u)
    else:
        cell, nx, ny = 1.0, 1, 1
        gstart = np.zeros(2, dtype=np.int64)
        gitems = np.zeros(0, dtype=np.int64)
    pv = np.empty((1, ov.shape[1], 2))
    b = np.empty((1, 4))
    pn = np.empty(1, dtype=np.int64)
    hits = 0
    for k in range(samples.shape[0]):
        c = np.cos(samples[k, 2])
        s = np.sin(samples[k, 2])
        tx = samples[k, 0] + oc[0]
        ty = samples[k, 1] + oc[1]
        for p in range(ov.shape[0]):
            b[0, :2] = np.inf
            b[0, 2:] = -np.inf
            pn[0] = onv[p]
            for v in range(onv[p]):
                x, y = place_point(c, s, tx, ty, ov[p, v, 0], ov[p, v, 1])
                pv[0, v, 0] = x
                pv[0, v, 1] = y
                b[0, 0] = min(b[0, 0], x)
                b[0, 1] = min(b[0, 1], y)
                b[0, 2] = max(b[0, 2], x)
                b[0, 3] = max(b[0, 3], y)
            if _piece_hits(pv, pn, b, 0, fw, fbox, fpnv, u, grid, cell, nx, ny, gstart,
                           gitems):
                hits += 1
                break
    return hits


@njit(cache=True)
def in_region(poses, fp, fpnv, fpc, region, start, verts, nv, aabb):
    """Per pose: all footprint vertices in the closed region box and no static piece touched."""
    fw, fbox = _placed(poses, fp, fpnv, fpc)
    out = np.zeros(poses.shape[0], dtype=np.bool_)
    for i in range(poses.shape[0]):
        ux0 = uy0 = np.inf
        ux1 = uy1 = -np.inf
        ok = True
        for f in range(fp.shape[0]):
            if (fbox[i, f, 0] < region[0] or fbox[i, f, 1] < region[1]
                    or fbox[i, f, 2] > region[2] or fbox[i, f, 3] > region[3]):
                ok = False
                break
            ux0 = min(ux0, fbox[i, f, 0])
            uy0 = min(uy0, fbox[i, f, 1])
            ux1 = max(ux1, fbox[i, f, 2])
            uy1 = max(uy1, fbox[i, f, 3])
        if not ok:
            continue
        near = False  # the broad phase written out: see _test_row
        for p in range(start[0], start[1]):
            if not (aabb[p, 0] > ux1 or aabb[p, 2] < ux0 or aabb[p, 1] > uy1
                    or aabb[p, 3] < uy0):
                near = True
                break
        out[i] = not (near and _segment_hits(0, start, verts, nv, aabb, fw, fbox, fpnv, i,
                                             i + 1, ux0, uy0, ux1, uy1))
    return out


@njit(cache=True)
def successors(x, y, t, local, off, fpv, fpn, fpc, region, start, verts,
               nv, aabb):
    """Checked poses of every primitive from pose (x, y, t) and whether each stays inside.

    ``local`` holds the primitives' checked poses from the origin (primitive ``k`` owns rows
    ``off[k]:off[k + 1]``, its end pose last); the unicycle commutes with rigid motions.
    """
    c = np.cos(t)
    s = np.sin(t)
    cat = np.empty(local.shape)
    for i in range(local.shape[0]):  # composed as x + c lx - s ly (kept: it fixes the poses' bits)
        cat[i, 0] = x + c * local[i, 0] - s * local[i, 1]
        cat[i, 1] = y + s * local[i, 0] + c * local[i, 1]
        cat[i, 2] = t + local[i, 2]
    ok = in_region(cat, fpv, fpn, fpc, region, start, verts, nv, aabb)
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
def _test_row(idx, state, parent, seg_off, seg_len, pfw, pbox, ubox,
              draws, dpos, cps, verdict, fpn, start, verts, nv, aabb, lv, nodes, mark):
    """One sequential test of the path ending at row ``idx``: (outcome, drawn, checks, fills).

    Mirrors :func:`muexact.planning.check.memo.python_test`: for the new draws of each check
    point, the worlds the candidate does not know are walked up the tree to the first node that
    knows them, then down, evaluating a segment only where its prefix is still free."""
    checks = fills = drawn = hits = 0
    for c in range(cps.shape[0]):
        cp = cps[c]
        # the new draws the candidate does not know, once each: level 0 of the walk
        nu = 0
        for j in range(drawn, cp):
            w = draws[dpos + j]
            if state[idx, w] == UNKNOWN and not mark[w]:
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
                    lv[levels, k] = w  # kept only if unknown here (no branch to mispredict)
                    k += state[cur, w] == UNKNOWN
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
            o = seg_off[node]
            ux0, uy0, ux1, uy1 = ubox[node, 0], ubox[node, 1], ubox[node, 2], ubox[node, 3]
            for i in range(k):
                w = lv[lvl, i]
                if par >= 0 and state[par, w] == HIT:
                    state[node, w] = HIT
                    continue
                checks += 1
                near = False  # broad phase inline: a call costs 2 atomic refcounts per array
                for p in range(start[w], start[w + 1]):
                    if not (aabb[p, 0] > ux1 or aabb[p, 2] < ux0 or aabb[p, 1] > uy1
                            or aabb[p, 3] < uy0):
                        near = True
                        break
                hit = near and _segment_hits(w, start, verts, nv, aabb, pfw, pbox, fpn, o,
                                             o + seg_len[node], ux0, uy0, ux1, uy1)
                state[node, w] = HIT if hit else FREE
        for j in range(drawn, cp):
            if state[idx, draws[dpos + j]] == HIT:
                hits += 1
        drawn = cp
        v = verdict[c, hits]
        if v != 0:
            return v, drawn, checks, fills
    return -1, drawn, checks, fills


@njit(cache=True, _nrt=False)
def test_batch(rows, first, par, cand, cat, off, dpos, memo, table, fp, pool):
    """Test the children of row ``par`` by primitives ``cand`` (checked poses ``cat``, first
    draw ``dpos``) in turn; candidate ``j``'s row (``first`` + accepted so far) or -1 into
    ``rows[j]``, a refused one's memo row cleared. Returns (drawn, checks, fills). No reference
    counts (it allocates nothing), so reading the groups' fields costs nothing."""
    parent, seg_off, seg_len, segs = memo.parent, memo.seg_off, memo.seg_len, memo.segs
    pfw, pbox, ubox, state = memo.pfw, memo.pbox, memo.ubox, memo.state
    lv, chain, mark = memo.lv, memo.chain, memo.mark
    draws, cps, verdict = table.draws, table.cps, table.verdict
    start, verts, nv, aabb = pool.start, pool.verts, pool.nv, pool.aabb
    row = first
    drawn = checks = fills = 0
    for j in range(cand.shape[0]):
        k = cand[j]
        o = seg_off[row - 1] + seg_len[row - 1]
        m = off[k + 1] - off[k]
        parent[row] = par
        seg_off[row] = o
        seg_len[row] = m
        for i in range(3 * m):
            segs[o + i // 3, i % 3] = cat[off[k] + i // 3, i % 3]
        place_footprint(segs[o:o + m], fp.verts, fp.nv, fp.centroid, pfw[o:o + m],
                        pbox[o:o + m])
        x0 = y0 = np.inf  # the union box, as union_box (which allocates) computes it
        x1 = y1 = -np.inf
        for i in range(o, o + m):
            for f in range(pbox.shape[1]):
                x0, y0 = min(x0, pbox[i, f, 0]), min(y0, pbox[i, f, 1])
                x1, y1 = max(x1, pbox[i, f, 2]), max(y1, pbox[i, f, 3])
        ubox[row, 0], ubox[row, 1], ubox[row, 2], ubox[row, 3] = x0, y0, x1, y1
        v, d, c, f = _test_row(row, state, parent, seg_off, seg_len, pfw, pbox, ubox, draws,
                               dpos + drawn, cps, verdict, fp.nv, start, verts, nv, aabb, lv,
                               chain, mark)
        drawn, checks, fills = drawn + d, checks + c, fills + f
        rows[j] = row if v > 0 else -1
        if v > 0:
            row += 1
        else:
            state[row, :] = UNKNOWN
    return drawn, checks, fills
