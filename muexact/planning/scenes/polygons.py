"""Polygon preparation for the kernels (off the hot path): cleaning, convex pieces, packing.

- :func:`clean_polygon`, :func:`is_convex`, :func:`convex_pieces` (constrained Delaunay
  triangles via shapely for a non-convex polygon), :func:`polygon_centroid`;
- :func:`pack_pieces`: pieces padded into one ``(P, V, 2)`` array with their vertex counts;
- :class:`Footprint` (the robot's pieces about its centroid), :class:`PieceSet` (pieces grouped
  by world, CSR), the layouts :mod:`muexact.planning.native.kernels` reads;
- :func:`place_points`: the rigid transform of local vertices to poses (numpy; the kernels'
  ``place_point`` does the same arithmetic in the same order).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import ParameterError

__all__ = ["polygon_centroid", "clean_polygon", "is_convex", "convex_pieces", "pack_pieces",
           "place_points", "Footprint", "PieceSet"]


def place_points(local: Any, poses: Any, centre: Any = (0.0, 0.0)) -> np.ndarray:
    """Local vertices ``(..., 2)`` about ``centre`` placed at each pose (n, 3): ``(n, ..., 2)``.

    Rotation by the pose's heading, then translation by its (x, y) plus ``centre``.

    >>> place_points([[1.0, 0.0]], [[0.0, 0.0, np.pi / 2]], (1.0, 1.0)).round(12).tolist()
    [[[1.0, 2.0]]]
    """
    u = np.asarray(local, dtype=np.float64)
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    shape = (-1,) + (1,) * (u.ndim - 1)
    c = np.cos(p[:, 2]).reshape(shape)
    s = np.sin(p[:, 2]).reshape(shape)
    tx = (p[:, 0] + centre[0]).reshape(shape)
    ty = (p[:, 1] + centre[1]).reshape(shape)
    lx, ly = u[None, ..., 0], u[None, ..., 1]
    return np.stack([c * lx - s * ly + tx, s * lx + c * ly + ty], axis=-1)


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

    Scenes refuse such polygons at load (``muexact.planning.scenes.scene.check_polygon``); this is
    the kernels' own guard for polygons that reach them another way.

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


def pack_pieces(pieces: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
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
        self.verts, self.nv = pack_pieces(pieces)

    def place(self, poses: Any) -> list[np.ndarray]:
        """World vertices of each convex piece at each pose: a list of ``(m, v, 2)`` arrays."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        return [place_points(self.verts[k, : self.nv[k]], p, self.centroid)
                for k in range(len(self.nv))]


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
        verts, nv = pack_pieces(pieces) if pieces else (np.zeros((0, 3, 2)), np.zeros(0, np.int64))
        return PieceSet.build(verts, nv, np.zeros(len(nv), dtype=np.int64), 1)
