"""Geometry kernels against shapely, the reference (property-based, off an epsilon band)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Polygon, box

from muexact.errors import ParameterError
from muexact.planning.scenes.geometry import (
    EPSILON,
    Footprint,
    PieceSet,
    collide_worlds,
    convex_intersect,
    convex_pieces,
    footprint_in_region,
    is_convex,
    polygon_centroid,
    polygons_intersect,
)
from muexact.planning.scenes.scene import Scene, placed_polygon
from muexact.planning.scenes.sceneio import builtin_scene

coord = st.floats(-3, 3, allow_nan=False, allow_infinity=False)


@st.composite
def convex(draw: st.DrawFn) -> Polygon:
    """The hull of 3 to 8 random points (a fixed triangle when it has no area, or when GEOS
    returns a ring that is not simple: seen for points 1e-203 apart)."""
    pts = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=8))
    hull = MultiPoint(pts).convex_hull
    if not isinstance(hull, Polygon) or hull.area < 1e-3 or not hull.is_valid:
        hull = Polygon([(pts[0][0], pts[0][1]), (pts[0][0] + 1, pts[0][1]),
                        (pts[0][0], pts[0][1] + 0.7)])
    return hull


@st.composite
def star(draw: st.DrawFn) -> Polygon:
    """A star-shaped (often non-convex) simple polygon around a random centre."""
    n = draw(st.integers(3, 9))
    cx, cy = draw(coord), draw(coord)
    radii = draw(st.lists(st.floats(0.2, 2.0), min_size=n, max_size=n))
    offset = draw(st.floats(0, 2 * math.pi))
    pts = [(cx + r * math.cos(offset + 2 * math.pi * k / n),
            cy + r * math.sin(offset + 2 * math.pi * k / n)) for k, r in enumerate(radii)]
    return Polygon(pts)


def near_touching(a: Polygon, b: Polygon) -> bool:
    """Whether the pair lies in the documented band where the answer may differ."""
    return a.buffer(EPSILON).intersects(b) != a.buffer(-EPSILON).intersects(b)


def _coords(p: Polygon) -> np.ndarray:
    return np.asarray(p.exterior.coords)[:-1]


@settings(max_examples=300, deadline=None)
@given(a=convex(), b=convex())
def test_convex_sat_agrees_with_shapely(a: Polygon, b: Polygon) -> None:
    assume(not near_touching(a, b))
    assert convex_intersect(_coords(a), _coords(b)) == a.intersects(b)


@settings(max_examples=150, deadline=None)
@given(a=star(), b=star())
def test_non_convex_via_decomposition_agrees_with_shapely(a: Polygon, b: Polygon) -> None:
    assume(not near_touching(a, b))
    assert polygons_intersect(_coords(a), _coords(b)) == a.intersects(b)


@settings(max_examples=80, deadline=None)
@given(p=star())
def test_convex_pieces_tile_the_polygon(p: Polygon) -> None:
    pieces = convex_pieces(_coords(p))
    assert all(is_convex(q) for q in pieces)
    assert math.isclose(sum(Polygon(q).area for q in pieces), p.area, rel_tol=1e-9)
    assert (len(pieces) == 1) == is_convex(_coords(p))


def test_touching_counts_as_a_hit_and_a_gap_does_not() -> None:
    sq = [(0, 0), (1, 0), (1, 1), (0, 1)]
    assert convex_intersect(sq, [(1, 0), (2, 0), (2, 1), (1, 1)])
    assert not convex_intersect(sq, [(1 + 1e-6, 0), (2, 0), (2, 1), (1 + 1e-6, 1)])
    assert convex_intersect(sq, [(0.2, 0.2), (0.4, 0.2), (0.3, 0.4)])  # containment


def test_centroid_matches_shapely() -> None:
    p = [(0, 0), (4, 0), (4, 1), (1, 3), (0, 1)]
    c = Polygon(p).centroid
    assert np.allclose(polygon_centroid(p), [c.x, c.y])


@settings(max_examples=60, deadline=None)
@given(x=coord, y=coord, th=st.floats(-7, 7))
def test_footprint_placement_follows_the_pose_convention(x: float, y: float, th: float) -> None:
    poly = [(0, 0), (2, 0), (2, 1), (1, 2), (0, 1)]  # non-convex is fine: pieces are placed
    fp = Footprint(poly)
    ref = placed_polygon(poly, (x, y, th))
    placed = [Polygon(q[0]) for q in fp.place(np.array([[x, y, th]]))]
    assert math.isclose(sum(q.area for q in placed), ref.area, rel_tol=1e-9)
    assert all(ref.buffer(1e-9).covers(q) for q in placed)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_collide_worlds_matches_shapely(data: st.DataObject) -> None:
    rng = np.random.default_rng(data.draw(st.integers(0, 10**6)))
    worlds = 6
    obstacles = [data.draw(convex()) for _ in range(8)]
    owners = rng.integers(0, worlds, size=len(obstacles))
    pieces = [_coords(o) for o in obstacles]
    vmax = max(len(q) for q in pieces)
    verts = np.array([np.vstack([q, np.repeat(q[-1:], vmax - len(q), axis=0)]) for q in pieces])
    ps = PieceSet.build(verts, np.array([len(q) for q in pieces]), owners, worlds)
    poly = [(0, 0), (0.628, 0), (0.628, 0.3), (0, 0.3)]
    fp = Footprint(poly)
    poses = np.column_stack([rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3), rng.uniform(-4, 4, 3)])
    got = collide_worlds(fp, poses, ps, np.arange(worlds))
    for w in range(worlds):
        mine = [o for o, k in zip(obstacles, owners, strict=True) if k == w]
        placed = [placed_polygon(poly, p) for p in poses]
        if any(near_touching(f, o) for f in placed for o in mine):
            continue
        assert got[w] == any(f.intersects(o) for f in placed for o in mine)
    with pytest.raises(ParameterError):
        collide_worlds(fp, poses, ps, np.array([worlds]))


def test_footprint_in_region_matches_shapely() -> None:
    base = builtin_scene("BL")
    scene = Scene(region=base.region, footprint=base.footprint, forward_speed=0.8,
                  angular_speeds=base.angular_speeds, duration=0.6, step_cost=0.48,
                  start=base.start, goal_box=base.goal_box,
                  static=(((2.0, 6.0), (4.0, 6.0), (3.0, 8.0)), ((6, 6), (9, 6), (9, 9), (8, 7))))
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-0.5, 10, 3000), rng.uniform(-0.5, 10, 3000),
                             rng.uniform(-4, 4, 3000)])
    got = footprint_in_region(scene, poses)
    region = box(0, 0, 10, 10)
    statics = [Polygon(p) for p in scene.static]
    checked = 0
    for p, g in zip(poses, got, strict=True):
        f = placed_polygon(scene.footprint, p)
        e = EPSILON
        edge = box(-e, -e, 10 + e, 10 + e).covers(f) != box(e, e, 10 - e, 10 - e).covers(f)
        if edge or any(near_touching(f, s) for s in statics):
            continue
        want = region.covers(f) and not any(f.intersects(s) for s in statics)
        assert g == want
        checked += 1
    assert checked > 2900 and got.any() and not got.all()


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), m=st.integers(12, 60))
def test_grid_path_for_many_poses_agrees_with_single_pose_calls(seed: int, m: int) -> None:
    rng = np.random.default_rng(seed)
    worlds = 40
    centres = rng.uniform(0, 6, size=(worlds * 2, 2))
    sizes = rng.uniform(0.05, 1.5, size=(worlds * 2, 2))
    zero = np.zeros(len(sizes))
    verts = np.stack([centres, centres + np.column_stack([sizes[:, 0], zero]),
                      centres + sizes, centres + np.column_stack([zero, sizes[:, 1]])], axis=1)
    ps = PieceSet.build(verts, np.full(len(verts), 4), np.repeat(np.arange(worlds), 2), worlds)
    fp = Footprint([(0, 0), (0.628, 0), (0.628, 0.3), (0, 0.3)])
    # a wandering path, like a swept plan: small steps, so the grid has real work to do
    steps = rng.normal(0, 0.15, size=(m, 3))
    poses = np.cumsum(steps, axis=0) + [3.0, 3.0, 0.0]
    got = collide_worlds(fp, poses, ps, np.arange(worlds))
    single = np.logical_or.reduce([collide_worlds(fp, p[None], ps, np.arange(worlds))
                                   for p in poses])
    assert np.array_equal(got, single)
    feet = [placed_polygon(fp.polygon, p) for p in poses]
    for w in range(worlds):
        obs = [Polygon(verts[k]) for k in (2 * w, 2 * w + 1)]
        if any(near_touching(f, o) for f in feet for o in obs):
            continue
        assert got[w] == any(f.intersects(o) for f in feet for o in obs)


def test_small_polygons_far_from_the_origin_keep_their_corners() -> None:
    """Cleaning tolerances are relative to a polygon's size, not to its distance from 0."""
    x0 = y0 = 999_999.9
    square = [(x0, y0), (x0 + 0.05, y0), (x0 + 0.05, y0 + 0.05), (x0, y0 + 0.05)]
    (piece,) = convex_pieces(square)
    assert len(piece) == 4
    near = [(x0 + 0.04, y0 + 0.04), (x0 + 0.2, y0 + 0.04), (x0 + 0.2, y0 + 0.2)]
    apart = [(x0 + 0.06, y0), (x0 + 0.2, y0), (x0 + 0.2, y0 + 0.1)]
    for other in (near, apart):
        assert polygons_intersect(square, other) == Polygon(square).intersects(Polygon(other))
    fp = Footprint([(0, 0), (0.05, 0), (0.05, 0.05), (0, 0.05)])
    ps = PieceSet.single([near])
    assert collide_worlds(fp, np.array([[x0, y0, 0.0]]), ps, np.array([0])).tolist() == [True]


def test_near_duplicate_vertices_collapse_to_one_corner() -> None:
    # two vertices 6e-27 apart: one corner, not two removed (the shape is kept, a triangle)
    tri = [(0, 0), (0, 1), (1, 6.06e-27), (1, 0)]
    (piece,) = convex_pieces(tri)
    assert len(piece) == 3
    assert Polygon(piece).area == pytest.approx(0.5)


def test_a_collinear_polygon_is_refused_by_the_kernels_guard() -> None:
    with pytest.raises(ParameterError, match="degenerate"):
        convex_pieces([(0, 0), (1, 0), (2, 0), (3, 0)])
    with pytest.raises(ParameterError, match="degenerate"):
        Footprint([(0, 0), (1, 0), (0.5, 1e-18)])
