"""Collision geometry for the hot path: convex separating-axis tests compiled with numba.

Interface (stable)::

    footprint_in_region(scene, poses (m, 3)) -> bool (m,)   # inside region, off static polygons
    Footprint(polygon_local)            # prepared robot polygon: .place(poses) -> list of (m, v, 2)
    convex_pieces(polygon) -> list of (v, 2) arrays (counter-clockwise convex parts)
    polygons_intersect(a, b) -> bool    # any two simple polygons (world coordinates)
    PieceSet                            # packed convex obstacle pieces grouped by world (CSR)
    collide_worlds(footprint, poses, pieces, worlds) -> bool (len(worlds),)

Semantics: polygons are closed sets, so touching counts as intersecting (as shapely's
``intersects``). The test is exact up to floating-point rounding: it agrees with shapely except
when the two polygons are within ``EPSILON`` metres of touching (see docs/planning_model.md).
Non-convex polygons are split into convex pieces (constrained Delaunay triangles, via shapely,
off the hot path); a convex polygon stays one piece.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from muexact.errors import ParameterError
from muexact.planning.scene import Scene

#: Width (m) of the band around touching where the kernel and shapely may disagree.
EPSILON = 1e-8


# ----------------------------------------------------------------------------- preparation


def polygon_centroid(polygon: Any) -> np.ndarray:
    """Area centroid of a simple polygon (shoelace formula).

    >>> polygon_centroid([(0, 0), (2, 0), (2, 1), (0, 1)]).tolist()
    [1.0, 0.5]
    """
    p = np.asarray(polygon, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = cross.sum() / 2
    return np.array([((x + xn) * cross).sum() / (6 * a), ((y + yn) * cross).sum() / (6 * a)])


def _clean(polygon: Any) -> np.ndarray:
    """Counter-clockwise vertices without the closing point, repeated or collinear vertices.

    The tolerances are relative to the polygon's own extent (not to its distance from the
    origin), so a small polygon far out keeps its corners. May return fewer than 3 vertices for
    a degenerate polygon (see :func:`clean_polygon`).
    """
    p = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    if len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]
    if len(p) < 3:
        return p.copy()
    x, y = p[:, 0], p[:, 1]
    if (x * np.roll(y, -1) - np.roll(x, -1) * y).sum() < 0:
        p = p[::-1]
    scale = float(max(np.ptp(p[:, 0]), np.ptp(p[:, 1])))
    atol = 1e-14 * scale
    pts: list[np.ndarray] = []
    for q in p:  # repeated vertices (against the last one kept, so runs collapse to one)
        if not (pts and abs(q[0] - pts[-1][0]) <= atol and abs(q[1] - pts[-1][1]) <= atol):
            pts.append(q)
    while len(pts) > 1 and abs(pts[0][0] - pts[-1][0]) <= atol \
            and abs(pts[0][1] - pts[-1][1]) <= atol:
        pts.pop()
    removed = True
    while removed and len(pts) >= 3:  # collinear vertices, against the neighbours kept
        removed = False
        keep: list[np.ndarray] = []
        n = len(pts)
        for i in range(n):
            a = keep[-1] if keep else pts[i - 1]
            b, c = pts[i], pts[(i + 1) % n]
            cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
            if abs(cross) <= atol * scale:
                removed = True
                continue
            keep.append(b)
        pts = keep
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def clean_polygon(polygon: Any) -> np.ndarray:
    """:func:`_clean`, refusing a polygon left with fewer than 3 vertices (a sliver or a segment).

    Scenes refuse such polygons at load (``muexact.planning.scene.check_polygon``); this is the
    kernels' own guard for polygons that reach them another way.

    >>> clean_polygon([(0, 0), (1, 0), (2, 0)])
    Traceback (most recent call last):
    muexact.errors.ParameterError: polygon: degenerate (its vertices are collinear)
    """
    p = _clean(polygon)
    if len(p) < 3:
        raise ParameterError("polygon", "degenerate (its vertices are collinear)")
    return p


def is_convex(polygon: Any) -> bool:
    """Whether a simple polygon is convex (collinear vertices allowed).

    >>> is_convex([(0, 0), (2, 0), (1, 1)]), is_convex([(0, 0), (2, 0), (2, 2), (1, 1), (0, 2)])
    (True, False)
    """
    p = clean_polygon(polygon)
    d = np.roll(p, -1, axis=0) - p
    cross = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
    return bool(np.all(cross >= 0))


def convex_pieces(polygon: Any) -> list[np.ndarray]:
    """Split a simple polygon into convex counter-clockwise pieces (itself if already convex).

    >>> [len(q) for q in convex_pieces([(0, 0), (2, 0), (2, 2), (1, 1), (0, 2)])]
    [3, 3, 3]
    """
    p = clean_polygon(polygon)
    if is_convex(p):
        return [p]
    import shapely
    from shapely.geometry import Polygon

    tris = shapely.constrained_delaunay_triangles(Polygon(p))
    out = []
    for t in shapely.get_parts(tris):
        q = _clean(np.asarray(t.exterior.coords))
        if len(q) >= 3:
            out.append(q)
    return out


def _pack(pieces: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Pad pieces into ``(P, V, 2)`` (repeating the last vertex) with their vertex counts."""
    vmax = max((len(q) for q in pieces), default=3)
    verts = np.zeros((len(pieces), vmax, 2), dtype=np.float64)
    nv = np.zeros(len(pieces), dtype=np.int64)
    for k, q in enumerate(pieces):
        verts[k, : len(q)] = q
        verts[k, len(q):] = q[-1]
        nv[k] = len(q)
    return verts, nv


class Footprint:
    """A robot polygon prepared for the kernels: convex pieces centred on its area centroid.

    >>> fp = Footprint([(0, 0), (0.628, 0), (0.628, 0.3), (0, 0.3)])
    >>> fp.place(np.array([[0.0, 0.0, 0.0]]))[0][0].round(3).tolist()
    [[0.0, 0.0], [0.628, 0.0], [0.628, 0.3], [0.0, 0.3]]
    """

    def __init__(self, polygon_local: Any) -> None:
        self.polygon = np.asarray(polygon_local, dtype=np.float64)
        self.centroid = polygon_centroid(self.polygon)
        pieces = [q - self.centroid for q in convex_pieces(self.polygon)]
        self.verts, self.nv = _pack(pieces)

    def place(self, poses: Any) -> list[np.ndarray]:
        """World vertices of each convex piece at each pose: a list of ``(m, v, 2)`` arrays."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
        out = []
        for k in range(len(self.nv)):
            u = self.verts[k, : self.nv[k]]
            x = c * u[None, :, 0] - s * u[None, :, 1] + (p[:, 0:1] + self.centroid[0])
            y = s * u[None, :, 0] + c * u[None, :, 1] + (p[:, 1:2] + self.centroid[1])
            out.append(np.stack([x, y], axis=-1))
        return out


@dataclass(frozen=True)
class PieceSet:
    """Convex world-frame pieces grouped by world: world ``w`` owns ``start[w]:start[w + 1]``.

    ``verts`` (P, V, 2) padded vertices, ``nv`` (P,) vertex counts, ``aabb`` (P, 4) boxes
    ``x_min, y_min, x_max, y_max``, ``start`` (W + 1,) offsets.
    """

    verts: np.ndarray
    nv: np.ndarray
    aabb: np.ndarray
    start: np.ndarray

    @property
    def worlds(self) -> int:
        """Number of worlds (groups)."""
        return len(self.start) - 1

    @staticmethod
    def build(verts: np.ndarray, nv: np.ndarray, world: np.ndarray, worlds: int) -> PieceSet:
        """Group pieces ``verts`` (P, V, 2) with owners ``world`` (P,) into ``worlds`` groups."""
        order = np.argsort(world, kind="stable")
        verts = np.array(verts[order], dtype=np.float64)
        nv = np.ascontiguousarray(nv[order], dtype=np.int64)
        if len(nv):  # the kernels need counter-clockwise pieces (padding adds no area)
            x, y = verts[:, :, 0], verts[:, :, 1]
            twice_area = (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)
            for p in np.flatnonzero(twice_area < 0):
                verts[p, : nv[p]] = verts[p, : nv[p]][::-1].copy()
        counts = np.bincount(world, minlength=worlds) if len(world) else np.zeros(worlds, int)
        start = np.zeros(worlds + 1, dtype=np.int64)
        np.cumsum(counts, out=start[1:])
        aabb = np.empty((len(nv), 4), dtype=np.float64)
        if len(nv):
            aabb[:, 0] = verts[:, :, 0].min(axis=1)
            aabb[:, 1] = verts[:, :, 1].min(axis=1)
            aabb[:, 2] = verts[:, :, 0].max(axis=1)
            aabb[:, 3] = verts[:, :, 1].max(axis=1)
        return PieceSet(verts, nv, aabb, start)

    @staticmethod
    def single(polygons: Sequence[Any]) -> PieceSet:
        """All convex pieces of ``polygons`` (world coordinates) in one world (e.g. static map)."""
        pieces = [q for p in polygons for q in convex_pieces(p)]
        verts, nv = _pack(pieces) if pieces else (np.zeros((0, 3, 2)), np.zeros(0, np.int64))
        return PieceSet.build(verts, nv, np.zeros(len(nv), dtype=np.int64), 1)


# ----------------------------------------------------------------------------- kernels


@njit(cache=True, inline="always")
def _separates(av: np.ndarray, na: int, bv: np.ndarray, nb: int) -> bool:
    """Whether the line through an edge of convex ``a`` has all of ``b`` strictly outside.

    ``a`` is counter-clockwise, so ``(ey, -ex)`` is an edge's outward normal and ``a`` lies on
    the inner side of every edge line; by the separating-axis theorem two convex polygons are
    disjoint exactly when such an edge exists on one of them. A zero-length (padding) edge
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
def _convex_hit(av: np.ndarray, na: int, bv: np.ndarray, nb: int) -> bool:
    """Separating-axis test of two convex polygons (closed: touching is a hit)."""
    return not (_separates(av, na, bv, nb) or _separates(bv, nb, av, na))


@njit(cache=True)
def _convex_hit_py(av: np.ndarray, bv: np.ndarray) -> bool:
    return _convex_hit(av, av.shape[0], bv, bv.shape[0])


@njit(cache=True)
def _place_kernel(poses: np.ndarray, fp: np.ndarray, fpnv: np.ndarray, fpc: np.ndarray,
                  fw: np.ndarray, fbox: np.ndarray) -> None:
    """Footprint pieces at each pose into ``fw`` (m, F, V, 2) and their boxes ``fbox`` (m, F, 4)."""
    for i in range(poses.shape[0]):
        c = np.cos(poses[i, 2])
        s = np.sin(poses[i, 2])
        tx = poses[i, 0] + fpc[0]
        ty = poses[i, 1] + fpc[1]
        for f in range(fp.shape[0]):
            x0 = np.inf
            y0 = np.inf
            x1 = -np.inf
            y1 = -np.inf
            for v in range(fp.shape[1]):
                lx = fp[f, v, 0]
                ly = fp[f, v, 1]
                wx = c * lx - s * ly + tx
                wy = s * lx + c * ly + ty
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


#: Above this many placed footprint pieces, a query goes through a uniform grid over them.
GRID_MIN = 12


@njit(cache=True)
def _union_box(fbox: np.ndarray) -> np.ndarray:
    """The bounding box of all placed footprint pieces."""
    u = np.array([np.inf, np.inf, -np.inf, -np.inf])
    for i in range(fbox.shape[0]):
        for f in range(fbox.shape[1]):
            u[0] = min(u[0], fbox[i, f, 0])
            u[1] = min(u[1], fbox[i, f, 1])
            u[2] = max(u[2], fbox[i, f, 2])
            u[3] = max(u[3], fbox[i, f, 3])
    return u


@njit(cache=True)
def _pose_grid(fbox: np.ndarray, u: np.ndarray) -> tuple[float, int, int, np.ndarray, np.ndarray]:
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
    for i in range(m):
        for f in range(nf):
            cx0 = min(nx - 1, int((fbox[i, f, 0] - u[0]) / cell))
            cx1 = min(nx - 1, int((fbox[i, f, 2] - u[0]) / cell))
            cy0 = min(ny - 1, int((fbox[i, f, 1] - u[1]) / cell))
            cy1 = min(ny - 1, int((fbox[i, f, 3] - u[1]) / cell))
            for cy in range(cy0, cy1 + 1):
                for cx in range(cx0, cx1 + 1):
                    start[cy * nx + cx + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(start[-1], dtype=np.int64)
    for i in range(m):
        for f in range(nf):
            cx0 = min(nx - 1, int((fbox[i, f, 0] - u[0]) / cell))
            cx1 = min(nx - 1, int((fbox[i, f, 2] - u[0]) / cell))
            cy0 = min(ny - 1, int((fbox[i, f, 1] - u[1]) / cell))
            cy1 = min(ny - 1, int((fbox[i, f, 3] - u[1]) / cell))
            for cy in range(cy0, cy1 + 1):
                for cx in range(cx0, cx1 + 1):
                    c = cy * nx + cx
                    items[fill[c]] = i * nf + f
                    fill[c] += 1
    return cell, nx, ny, start, items


@njit(cache=True, inline="always")
def _piece_hits(verts: np.ndarray, nv: np.ndarray, aabb: np.ndarray, p: int, fw: np.ndarray,
                fbox: np.ndarray, fpnv: np.ndarray, u: np.ndarray, grid: bool, cell: float,
                nx: int, ny: int, gstart: np.ndarray, gitems: np.ndarray) -> bool:
    """Does convex piece ``p`` (box ``aabb[p]``) touch the footprint at any placed pose?"""
    bx0 = aabb[p, 0]
    by0 = aabb[p, 1]
    bx1 = aabb[p, 2]
    by1 = aabb[p, 3]
    if bx0 > u[2] or bx1 < u[0] or by0 > u[3] or by1 < u[1]:
        return False
    nf = fw.shape[1]
    if not grid:
        for i in range(fw.shape[0]):
            for f in range(nf):
                if (bx0 > fbox[i, f, 2] or bx1 < fbox[i, f, 0]
                        or by0 > fbox[i, f, 3] or by1 < fbox[i, f, 1]):
                    continue
                if _convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                    return True
        return False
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
                if _convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                    return True
    return False


@njit(cache=True)
def _collide_kernel(poses: np.ndarray, worlds: np.ndarray, fp: np.ndarray, fpnv: np.ndarray,
                    fpc: np.ndarray, start: np.ndarray, verts: np.ndarray, nv: np.ndarray,
                    aabb: np.ndarray) -> np.ndarray:
    """For each requested world: does the footprint at any pose hit any of the world's pieces?

    Returns an int8 array (1 hit, 0 free); a world index out of range raises IndexError. Many poses
    (swept paths, certification) go through a uniform grid over the placed footprints.
    """
    m = poses.shape[0]
    nf = fp.shape[0]
    fw = np.empty((m, nf, fp.shape[1], 2))
    fbox = np.empty((m, nf, 4))
    _place_kernel(poses, fp, fpnv, fpc, fw, fbox)
    nw = start.shape[0] - 1
    out = np.zeros(worlds.shape[0], dtype=np.int8)
    if m * nf >= GRID_MIN:
        u = _union_box(fbox)
        cell, nx, ny, gstart, gitems = _pose_grid(fbox, u)
        for wi in range(worlds.shape[0]):
            w = worlds[wi]
            if w < 0 or w >= nw:
                raise IndexError("world index out of range")
            for p in range(start[w], start[w + 1]):
                if _piece_hits(verts, nv, aabb, p, fw, fbox, fpnv, u, True, cell, nx, ny,
                               gstart, gitems):
                    out[wi] = 1
                    break
        return out
    ux0 = np.inf
    uy0 = np.inf
    ux1 = -np.inf
    uy1 = -np.inf
    for i in range(m):
        for f in range(nf):
            ux0 = min(ux0, fbox[i, f, 0])
            uy0 = min(uy0, fbox[i, f, 1])
            ux1 = max(ux1, fbox[i, f, 2])
            uy1 = max(uy1, fbox[i, f, 3])
    for wi in range(worlds.shape[0]):
        w = worlds[wi]
        if w < 0 or w >= nw:
            raise IndexError("world index out of range")
        hit = False
        for p in range(start[w], start[w + 1]):
            bx0 = aabb[p, 0]
            by0 = aabb[p, 1]
            bx1 = aabb[p, 2]
            by1 = aabb[p, 3]
            if bx0 > ux1 or bx1 < ux0 or by0 > uy1 or by1 < uy0:
                continue
            for i in range(m):
                for f in range(nf):
                    if (bx0 > fbox[i, f, 2] or bx1 < fbox[i, f, 0]
                            or by0 > fbox[i, f, 3] or by1 < fbox[i, f, 1]):
                        continue
                    if _convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                        hit = True
                        break
                if hit:
                    break
            if hit:
                break
        out[wi] = 1 if hit else 0
    return out


@njit(cache=True)
def _sample_hits_kernel(poses: np.ndarray, fp: np.ndarray, fpnv: np.ndarray, fpc: np.ndarray,
                        samples: np.ndarray, ov: np.ndarray, onv: np.ndarray,
                        oc: np.ndarray) -> int:
    """How many obstacle poses ``samples`` (n, 3) make the obstacle touch the placed footprint.

    ``ov`` (P, V, 2) are the obstacle's convex pieces relative to its centroid ``oc``; each
    sample is placed on the fly (no world arrays are built).
    """
    m = poses.shape[0]
    nf = fp.shape[0]
    fw = np.empty((m, nf, fp.shape[1], 2))
    fbox = np.empty((m, nf, 4))
    _place_kernel(poses, fp, fpnv, fpc, fw, fbox)
    u = _union_box(fbox)
    grid = m * nf >= GRID_MIN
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
            b[0, 0] = np.inf
            b[0, 1] = np.inf
            b[0, 2] = -np.inf
            b[0, 3] = -np.inf
            pn[0] = onv[p]
            for v in range(onv[p]):
                x = c * ov[p, v, 0] - s * ov[p, v, 1] + tx
                y = s * ov[p, v, 0] + c * ov[p, v, 1] + ty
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
def _in_region_kernel(poses: np.ndarray, fp: np.ndarray, fpnv: np.ndarray, fpc: np.ndarray,
                      region: np.ndarray, start: np.ndarray, verts: np.ndarray, nv: np.ndarray,
                      aabb: np.ndarray) -> np.ndarray:
    """Per pose: all footprint vertices in the closed region box and no static piece touched."""
    m = poses.shape[0]
    nf = fp.shape[0]
    fw = np.empty((m, nf, fp.shape[1], 2))
    fbox = np.empty((m, nf, 4))
    _place_kernel(poses, fp, fpnv, fpc, fw, fbox)
    out = np.zeros(m, dtype=np.bool_)
    for i in range(m):
        ok = True
        for f in range(nf):
            if (fbox[i, f, 0] < region[0] or fbox[i, f, 1] < region[1]
                    or fbox[i, f, 2] > region[2] or fbox[i, f, 3] > region[3]):
                ok = False
                break
        if ok:
            for p in range(start[0], start[1]):
                for f in range(nf):
                    if (aabb[p, 0] > fbox[i, f, 2] or aabb[p, 2] < fbox[i, f, 0]
                            or aabb[p, 1] > fbox[i, f, 3] or aabb[p, 3] < fbox[i, f, 1]):
                        continue
                    if _convex_hit(fw[i, f], fpnv[f], verts[p], nv[p]):
                        ok = False
                        break
                if not ok:
                    break
        out[i] = ok
    return out


# ----------------------------------------------------------------------------- public calls


def convex_intersect(a: Any, b: Any) -> bool:
    """Separating-axis test of two convex polygons given by their vertices (either orientation).

    The kernels need counter-clockwise vertices; this wrapper orients (and cleans) them first.

    >>> convex_intersect([(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 1), (2, 1), (2, 2)])
    True
    """
    return bool(_convex_hit_py(np.ascontiguousarray(clean_polygon(a)),
                               np.ascontiguousarray(clean_polygon(b))))


def polygons_intersect(a: Any, b: Any) -> bool:
    """Whether two simple polygons (possibly non-convex) intersect, via their convex pieces.

    >>> notch = [(0, 0), (2, 0), (2, 2), (1, 1), (0, 2)]
    >>> polygons_intersect(notch, [(0.8, 1.5), (1.2, 1.5), (1, 2)])
    False
    """
    pa, pb = convex_pieces(a), convex_pieces(b)
    return any(convex_intersect(x, y) for x in pa for y in pb)


def collide_worlds(footprint: Footprint, poses: np.ndarray, pieces: PieceSet,
                   worlds: np.ndarray) -> np.ndarray:
    """Boolean per entry of ``worlds``: the footprint at any of ``poses`` hits a piece of it.

    >>> fp = Footprint([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> ps = PieceSet.single([[(0.5, 0.5), (3, 0.5), (3, 3)]])
    >>> collide_worlds(fp, np.array([[0.0, 0, 0], [5, 5, 0]]), ps, np.array([0])).tolist()
    [True]
    """
    p = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
    w = np.ascontiguousarray(worlds, dtype=np.int64)
    try:
        res = _collide_kernel(p, w, footprint.verts, footprint.nv, footprint.centroid,
                              pieces.start, pieces.verts, pieces.nv, pieces.aabb)
    except IndexError:
        raise ParameterError("worlds", f"a world index is outside 0..{pieces.worlds - 1}") \
            from None
    return res.view(np.bool_)


class SceneGeometry:
    """The static part of a scene prepared for the kernels: footprint, region, static pieces."""

    def __init__(self, scene: Scene) -> None:
        self.footprint = Footprint(scene.footprint)
        self.region = np.asarray(scene.region, dtype=np.float64)
        self.static = PieceSet.single(scene.static)

    def in_region(self, poses: Any) -> np.ndarray:
        """Per pose: footprint inside the region (closed) and not touching a static polygon."""
        p = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
        fp, st = self.footprint, self.static
        return _in_region_kernel(p, fp.verts, fp.nv, fp.centroid, self.region,
                                 st.start, st.verts, st.nv, st.aabb)


_PREPARED: dict[int, tuple[Scene, SceneGeometry]] = {}


def scene_geometry(scene: Scene) -> SceneGeometry:
    """The (cached) :class:`SceneGeometry` of a scene."""
    hit = _PREPARED.get(id(scene))
    if hit is not None and hit[0] is scene:
        return hit[1]
    geo = SceneGeometry(scene)
    if len(_PREPARED) > 64:
        _PREPARED.clear()
    _PREPARED[id(scene)] = (scene, geo)
    return geo


def footprint_in_region(scene: Scene, poses: Any) -> np.ndarray:
    """Per pose (m, 3): the footprint lies in the region and touches no static polygon.

    >>> from muexact.planning.sceneio import builtin_scene
    >>> footprint_in_region(builtin_scene("BL"), [[5.0, 0.2, 1.57], [9.9, 5.0, 0.0]]).tolist()
    [True, False]
    """
    return scene_geometry(scene).in_region(poses)
