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

Layout: the preparation of polygons lives in :mod:`muexact.planning.scenes.polygons` (re-exported
here), the compiled kernels in :mod:`muexact.planning.native.kernels`; this module holds the checked
public calls and the per-scene cache of prepared static geometry.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.planning.native import kernels
from muexact.planning.scenes.polygons import (
    Footprint,
    PieceSet,
    clean_polygon,
    convex_pieces,
    is_convex,
    pack_pieces,
    place_points,
    polygon_centroid,
)
from muexact.planning.scenes.scene import Scene

__all__ = ["EPSILON", "GRID_MIN", "Footprint", "PieceSet", "clean_polygon", "convex_pieces",
           "is_convex", "pack_pieces", "place_points", "polygon_centroid", "convex_intersect",
           "polygons_intersect", "collide_worlds", "SceneGeometry", "scene_geometry",
           "footprint_in_region"]

#: Width (m) of the band around touching where the kernel and shapely may disagree.
EPSILON = 1e-8

#: Above this many placed footprint pieces, a query goes through a uniform grid over them.
GRID_MIN = kernels.GRID_MIN


def convex_intersect(a: Any, b: Any) -> bool:
    """Separating-axis test of two convex polygons given by their vertices (either orientation).

    The kernels need counter-clockwise vertices; this wrapper orients (and cleans) them first.

    >>> convex_intersect([(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 1), (2, 1), (2, 2)])
    True
    """
    return bool(kernels.convex_hit_pair(np.ascontiguousarray(clean_polygon(a)),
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
        res = kernels.collide_worlds(p, w, footprint.verts, footprint.nv, footprint.centroid,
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
        return kernels.in_region(p, fp.verts, fp.nv, fp.centroid, self.region,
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

    Parameters
    ----------
    scene
        Its region, footprint and static polygons.
    poses
        An ``(m, 3)`` array-like of ``(x, y, heading)``.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> footprint_in_region(builtin_scene("BL"), [[5.0, 0.2, 1.57], [9.9, 5.0, 0.0]]).tolist()
    [True, False]
    """
    return scene_geometry(scene).in_region(poses)
