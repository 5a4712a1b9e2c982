"""The world pool: scenario frequencies, pose moments, reproducibility, the hot path vs shapely."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from muexact.errors import ParameterError
from muexact.planning.check.worlds import WorldPool
from muexact.planning.scenes.scene import placed_polygon
from muexact.planning.scenes.sceneio import builtin_scene

N = 40000


@pytest.fixture(scope="module")
def big() -> WorldPool:
    return WorldPool(builtin_scene("MG-HU"), size=N, rng=12345)


def test_scenario_frequencies_match_the_model(big: WorldPool) -> None:
    for i, m in enumerate(big.scene.maps):
        for j, s in enumerate(m.scenarios):
            p = float(s.p)
            freq = float(np.mean(big.scenario[:, i] == j))
            assert abs(freq - p) <= 5 * math.sqrt(p * (1 - p) / N) + 1e-12, (i, j, freq)


def test_pose_moments_match_the_model(big: WorldPool) -> None:
    for g, (i, j, k) in enumerate(big.obstacle_ids):
        ob = big.scene.maps[i].scenarios[j].obstacles[k]
        poses = big.obstacle_poses[g]
        n = len(poses)
        assert n == int(np.sum(big.scenario[:, i] == j))
        var = np.diag(ob.cov)
        assert np.all(np.abs(poses.mean(axis=0) - ob.mean) <= 5 * np.sqrt(var / n))
        assert np.all(np.abs(poses.var(axis=0) / var - 1) <= 5 * math.sqrt(2 / n))
        assert np.all(np.abs(np.corrcoef(poses.T)[np.triu_indices(3, 1)]) <= 5 / math.sqrt(n))


def test_reproducible_from_a_seed() -> None:
    scene = builtin_scene("HG-HU")
    a, b, c = (WorldPool(scene, 300, s) for s in (7, 7, 8))
    assert np.array_equal(a.scenario, b.scenario) and np.array_equal(a.pieces.verts, b.pieces.verts)
    assert not np.array_equal(a.pieces.verts, c.pieces.verts)
    g1 = np.random.default_rng(3)
    g2 = np.random.default_rng(3)
    assert np.array_equal(WorldPool(scene, 50, g1).pieces.verts,
                          WorldPool(scene, 50, g2).pieces.verts)
    fresh = a.sample_fresh(300, 9)
    assert fresh.size == 300 and not np.array_equal(fresh.pieces.verts, a.pieces.verts)


@pytest.mark.parametrize("name", ["MG-HU", "MG-SU", "HG-HU", "BL"])
def test_collides_matches_shapely(name: str) -> None:
    scene = builtin_scene(name)
    pool = WorldPool(scene, 60, 4)
    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(0.5, 9.5, 40), rng.uniform(0.5, 9.5, 40),
                             rng.uniform(-4, 4, 40)])
    worlds = rng.integers(0, pool.size, 200)
    hits = 0
    for q in range(0, 40, 2):
        got = pool.collides(poses[q:q + 2], worlds)
        feet = [placed_polygon(scene.footprint, p) for p in poses[q:q + 2]]
        for w, g in zip(worlds, got, strict=True):
            obs = [placed_polygon(pool.prepared[o].obstacle.polygon, pose)
                   for o, pose in pool.present(int(w))]
            want = any(f.intersects(o) for f in feet for o in obs)
            close = any(f.distance(o) < 1e-9 for f in feet for o in obs)
            if not close or want:
                assert g == want
            hits += int(want)
    assert hits > 0


def test_many_poses_is_the_or_of_single_poses() -> None:
    pool = WorldPool(builtin_scene("MG-SU"), 500, 2)
    poses = np.array([[1.5, 3.5, 0.0], [4.0, 5.0, 1.0], [6.0, 6.4, -0.3]])
    w = np.arange(500)
    combined = pool.collides(poses, w)
    single = np.logical_or.reduce([pool.collides(p[None], w) for p in poses])
    assert np.array_equal(combined, single) and combined.any() and not combined.all()
    assert np.array_equal(pool.collides_all(poses), combined)
    assert pool.collides(poses, np.array([3, 3, 3])).tolist() == [combined[3]] * 3
    assert pool.collides(poses, np.zeros(0, dtype=np.int64)).shape == (0,)


def test_outlines_and_present_agree() -> None:
    pool = WorldPool(builtin_scene("BL"), 20, 0)
    for g, ws in enumerate(pool.obstacle_worlds):
        outlines = pool.outlines(g)
        assert outlines.shape[0] == len(ws)
        for w, outline in zip(ws[:3], outlines[:3], strict=False):
            pose = dict(pool.present(int(w)))[g]
            ref = placed_polygon(pool.prepared[g].obstacle.polygon, pose)
            assert math.isclose(Polygon(outline).area, ref.area, rel_tol=1e-9)
            assert Polygon(outline).symmetric_difference(ref).area < 1e-9


def test_bad_parameters() -> None:
    scene = builtin_scene("BL")
    with pytest.raises(ParameterError):
        WorldPool(scene, 0)
    pool = WorldPool(scene, 10, 1)
    with pytest.raises(ParameterError, match="outside"):
        pool.collides(np.array([[5.0, 5.0, 0.0]]), np.array([10]))
