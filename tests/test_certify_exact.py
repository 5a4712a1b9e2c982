"""Exact risk on deterministic scenes against an independent evaluation (shapely, hit sets,
Fractions), including footprints within the touching band; and the interval's coverage on a
Gaussian scene against an independent 200 000-world Monte Carlo written with shapely."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.stats import binom
from shapely.geometry import Polygon

from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.certify import BAND, certify_path
from muexact.planning.scenes.primitives import swept_poses
from muexact.planning.scenes.scene import Scene, placed_polygon

FOOT = ((0.0, 0.0), (0.628, 0.0), (0.628, 0.3), (0.0, 0.3))
OMEGAS = tuple(math.radians(w) for w in (0, 22.5, 45, 67.5, 90, -22.5, -45, -67.5, -90))


def _scene(maps: tuple[Map[Obstacle], ...]) -> Scene:
    return Scene(region=(0.0, 0.0, 10.0, 10.0), footprint=FOOT, forward_speed=0.8,
                 angular_speeds=OMEGAS, duration=0.6, step_cost=0.48, start=(0.5, 0.5, 0.0),
                 goal_box=((8.0, 9.0), (8.0, 9.0)), maps=maps)


def _oracle(scene: Scene, poses: np.ndarray) -> tuple[Fraction, Fraction, int]:
    """Eqs. (1)-(2) from shapely hit sets: (risk counting clear hits, risk counting also the
    touching band, number of obstacles in the band). A clear hit overlaps the obstacle shrunk by
    twice the band; a clear miss stays farther than twice the band."""
    feet = [placed_polygon(scene.footprint, p) for p in poses]
    safe_lo = safe_hi = Fraction(1)
    band = 0
    for m in scene.maps:
        mass_lo = mass_hi = Fraction(0)
        for s in m.scenarios:
            clear = near = False
            for o in s.obstacles:
                ob = placed_polygon(o.polygon, o.mean)
                inner = ob.buffer(-2 * BAND)
                if any(f.intersects(inner) for f in feet):
                    clear = True
                elif min(f.distance(ob) for f in feet) <= 2 * BAND:
                    near = True
                    band += 1
            mass_lo += s.p if clear else 0
            mass_hi += s.p if clear or near else 0
        safe_lo *= 1 - mass_lo
        safe_hi *= 1 - mass_hi
    return 1 - safe_lo, 1 - safe_hi, band


def _rect(x: float, y: float, w: float, h: float) -> tuple[tuple[float, float], ...]:
    return ((x, y), (x + w, y), (x + w, y + h), (x, y + h))


probs = st.sampled_from([(Fraction(1, 2), Fraction(1, 2)), (Fraction(1, 10), Fraction(9, 10)),
                         (Fraction(3, 7), Fraction(4, 7))])
boxes = st.tuples(st.floats(0.5, 8.0), st.floats(0.5, 8.0), st.floats(0.2, 2.0),
                  st.floats(0.2, 2.0), st.floats(-3.2, 3.2))
poses_st = st.lists(st.tuples(st.floats(0.5, 8.5), st.floats(0.5, 8.5), st.floats(-3.2, 3.2)),
                    min_size=1, max_size=4)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(probs, boxes, boxes), min_size=1, max_size=3), poses_st)
def test_exact_risk_equals_the_shapely_hit_sets(spec, poses) -> None:
    maps = tuple(Map((Scenario(p, (Obstacle(_rect(*a[:4]), (a[0], a[1], a[4])),)),
                      Scenario(q, (Obstacle(_rect(*b[:4]), (b[0], b[1], b[4])),))))
                 for (p, q), a, b in spec)
    scene = _scene(maps)
    p = np.array(poses)
    lo, hi, band = _oracle(scene, p)
    assume(band == 0)
    r = certify_path(scene, p, mode="endpoints", mc_samples=10)
    assert r.exact and r.random_obstacles == 0
    assert r.exact_lower == r.exact_upper == lo == hi
    assert r.to_json()["exact_lower"] == str(lo)
    assert r.lower <= float(lo) <= r.upper


@pytest.mark.parametrize("gap", [0.0, BAND / 10, -BAND / 10, 3 * BAND, -3 * BAND, 1e-3, -1e-3])
def test_touching_cases_are_banded_not_decided(gap: float) -> None:
    # the footprint at heading 0 spans x in [1, 1.628]; the obstacle begins at 1.628 + gap
    front = 1.0 + 0.628
    wall = Obstacle(_rect(front + gap, 0.0, 0.5, 5.0), (0.0, 0.0, 0.0))
    scene = _scene((Map((Scenario(Fraction(1, 3), (wall,)), Scenario(Fraction(2, 3), ()))),))
    r = certify_path(scene, [[1.0, 1.0, 0.0]], mode="endpoints", mc_samples=10)
    lo, hi, band = _oracle(scene, np.array([[1.0, 1.0, 0.0]]))
    assert r.exact_lower is not None and r.exact_upper is not None
    assert lo <= r.exact_lower <= r.exact_upper <= hi  # never narrower than the truth allows
    if abs(gap) < BAND / 2:  # within the band: counted out below, in above
        assert (r.exact_lower, r.exact_upper, r.band_obstacles) == (0, Fraction(1, 3), 1)
    if abs(gap) > 2 * BAND:  # outside it: decided, and decided right
        assert band == 0 and r.exact_lower == r.exact_upper == lo


def test_swept_mode_is_exact_for_the_documented_sweep() -> None:
    # a chain of primitives; the oracle's sweep comes from swept_poses, not from certify
    scene = _scene(())
    pose = np.array([1.0, 4.0, 0.0])
    poses, sweep = [pose], [pose[None]]
    for k in (0, 4, 0, 8, 0, 1, 0):
        part = swept_poses(poses[-1], OMEGAS[k], scene)
        sweep.append(part)
        poses.append(part[-1])
    allp = np.concatenate(sweep)
    rng = np.random.default_rng(5)
    maps = []
    for _ in range(6):
        x, y = rng.uniform(1, 6), rng.uniform(3, 6)
        maps.append(Map((Scenario(Fraction(1, 4), (Obstacle(_rect(x, y, 0.3, 0.3), (0, 0, 0.0)),)),
                         Scenario(Fraction(3, 4), ()))))
    scene = _scene(tuple(maps))
    lo, hi, band = _oracle(scene, allp)
    assert band == 0 and lo > 0
    r = certify_path(scene, np.array(poses), mode="swept", mc_samples=10)
    assert r.exact_lower == r.exact_upper == lo


def _mc_truth(scene: Scene, poses: np.ndarray, n: int, seed: int) -> float:
    """Independent Monte Carlo: numpy draws of scenario and pose, shapely intersections."""
    rng = np.random.default_rng(seed)
    feet = shapely.union_all([placed_polygon(scene.footprint, p) for p in poses])
    hit = np.zeros(n, dtype=bool)
    for m in scene.maps:
        cum = np.cumsum([float(s.p) for s in m.scenarios])
        pick = np.searchsorted(cum, rng.random(n), side="right")
        for j, s in enumerate(m.scenarios):
            for o in s.obstacles:
                idx = np.flatnonzero(pick == j)
                d = rng.multivariate_normal(o.mean, o.cov, size=len(idx))
                base = np.asarray(o.polygon)
                c = np.asarray(Polygon(o.polygon).centroid.coords[0])
                ct, st_ = np.cos(d[:, 2]), np.sin(d[:, 2])
                rel = base - c
                xs = c[0] + ct[:, None] * rel[:, 0] - st_[:, None] * rel[:, 1] + d[:, :1]
                ys = c[1] + st_[:, None] * rel[:, 0] + ct[:, None] * rel[:, 1] + d[:, 1:2]
                polys = shapely.polygons(np.stack([xs, ys], axis=-1))
                hit[idx] |= shapely.intersects(polys, feet)
    return float(hit.mean())


def test_gaussian_coverage_at_the_stated_confidence() -> None:
    ob = Obstacle.with_diagonal(_rect(0, 0, 1.0, 1.0), (1.65, 0.9, 0.0), (0.04, 0.04, 0.02))
    scene = _scene((Map((Scenario(Fraction(3, 5), (ob,)), Scenario(Fraction(2, 5), ()))),))
    poses = np.array([[1.0, 1.0, 0.0]])
    truth = _mc_truth(scene, poses, 200_000, 11)
    assert 0.05 < truth < 0.55  # a path of real interest
    runs, confidence, covered = 40, 0.9, 0
    for seed in range(runs):
        r = certify_path(scene, poses, mode="endpoints", confidence=confidence, rng=seed,
                         samples=1000, mc_samples=10)
        covered += r.lower <= truth <= r.upper
        assert not r.exact
    # at least `confidence` coverage: reject only if so few covered is implausible (p < 0.001)
    assert binom.cdf(covered, runs, confidence) > 1e-3
