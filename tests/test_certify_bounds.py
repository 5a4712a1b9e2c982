"""The certified interval's two soundness pieces against scipy: the Clopper-Pearson ends over
many ``(hits, n, level)``, and the Bonferroni split over ``K`` random obstacles."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import beta, binom

from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.certify import certify_path, clopper_pearson
from muexact.planning.scenes.scene import Scene


def _reference(h: int, n: int, alpha: float) -> tuple[float, float]:
    """The exact Clopper-Pearson interval as beta quantiles (scipy)."""
    lo = 0.0 if h == 0 else float(beta.ppf(alpha / 2, h, n - h + 1))
    hi = 1.0 if h == n else float(beta.ppf(1 - alpha / 2, h + 1, n - h))
    return lo, hi


def _check(h: int, n: int, alpha: float) -> None:
    """Each end is the root of its binomial tail at alpha / 2 (scipy's binom, accurate in the
    far tails), on the conservative side; and, where scipy's beta quantiles are accurate
    (alpha >= 1e-6: below, scipy's ppf drifts by 1e-9 relative), equal to them."""
    lo, hi = clopper_pearson(h, n, alpha)
    assert 0.0 <= lo <= h / n <= hi <= 1.0
    if h > 0:  # P(K >= h | lo) = alpha / 2, increasing in p: lo a hair low at most
        tail = float(binom.sf(h - 1, n, lo))
        assert tail == pytest.approx(alpha / 2, rel=1e-6) and tail <= alpha / 2 * (1 + 1e-9)
    else:
        assert lo == 0.0
    if h < n:  # P(K <= h | hi) = alpha / 2, decreasing in p: hi a hair high at most
        tail = float(binom.cdf(h, n, hi))
        assert tail == pytest.approx(alpha / 2, rel=1e-6) and tail <= alpha / 2 * (1 + 1e-9)
    else:
        assert hi == 1.0
    if alpha >= 1e-6:
        ref_lo, ref_hi = _reference(h, n, alpha)
        assert lo == pytest.approx(ref_lo, rel=1e-8, abs=1e-300)
        assert hi == pytest.approx(ref_hi, rel=1e-8, abs=1e-300)


GRID = [(h, n) for n in (1, 2, 3, 7, 20, 100, 999, 20000)
        for h in sorted({0, 1, 2, n // 3, n // 2, n - 2, n - 1, n}) if 0 <= h <= n]


@pytest.mark.parametrize("alpha", [0.5, 0.05, 0.01, 1e-4, 1e-9])
def test_clopper_pearson_is_the_binomial_root(alpha: float) -> None:
    for h, n in GRID:
        _check(h, n, alpha)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 3000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))),
       st.floats(1e-10, 0.9))
def test_clopper_pearson_at_random_points(hn: tuple[int, int], alpha: float) -> None:
    _check(*hn, alpha)


def _far_obstacles_scene(k: int) -> Scene:
    """``k`` maps, each one always-present random obstacle far from the robot (never hit)."""
    box = ((0.0, 0.0), (0.2, 0.0), (0.2, 0.2), (0.0, 0.2))
    maps = tuple(Map((Scenario(Fraction(1), (Obstacle.with_diagonal(
        box, (6.0 + 0.5 * i, 8.0, 0.0), (0.0001, 0.0001, 0.0)),)),)) for i in range(k))
    return Scene(region=(0, 0, 10, 10), footprint=((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1)),
                 forward_speed=0.8, angular_speeds=(0.0,), duration=0.6, step_cost=0.48,
                 start=(1.0, 1.0, 0.0), goal_box=((8, 9), (4, 6)), maps=maps)


@pytest.mark.parametrize("k", [1, 3, 8])
def test_the_confidence_is_split_over_the_random_obstacles(k: int) -> None:
    """No obstacle is ever hit, so each interval is [0, u] with u the Clopper-Pearson upper end
    at level 1 - (1 - c) / K; the upper bound is 1 - (1 - u)^K (K independent maps)."""
    scene = _far_obstacles_scene(k)
    n, c = 2000, 0.95
    r = certify_path(scene, np.array([scene.start]), mode="endpoints", confidence=c, rng=3,
                     samples=n, mc_samples=100)
    assert r.random_obstacles == k and r.lower == 0.0 and r.estimate == 0.0
    u = float(beta.ppf(1 - (1 - c) / k / 2, 1, n))  # scipy, 0 hits of n
    want = 1 - (1 - u) ** k
    assert r.upper >= want * (1 - 1e-9)
    assert r.upper == pytest.approx(want, rel=1e-8)


def test_an_empty_path_is_refused() -> None:
    from muexact.errors import InputError

    scene = _far_obstacles_scene(1)
    for poses in (np.zeros((0, 3)), []):
        with pytest.raises(InputError, match="non-empty"):
            certify_path(scene, poses, mode="endpoints")


@pytest.mark.parametrize("confidence", [0, 0.0, 1, 1.0, -0.5, 2])
def test_a_confidence_outside_the_open_unit_interval_is_refused(confidence: float) -> None:
    from muexact.errors import ParameterError

    scene = _far_obstacles_scene(1)
    with pytest.raises(ParameterError, match="strictly between 0 and 1"):
        certify_path(scene, [scene.start], mode="endpoints", confidence=confidence)


def test_fixed_hits_are_the_fixed_obstacles_only() -> None:
    """A fixed box under the robot (hit, far from its edges: (1, 1)), a fixed box far away
    (missed: (0, 0)), and a random obstacle (not a fixed one: absent)."""
    from muexact.planning.check.certify import fixed_hits

    box = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
    under = Obstacle.with_diagonal(box, (0.6, 0.6, 0.0), (0.0, 0.0, 0.0))
    far = Obstacle.with_diagonal(box, (7.0, 7.0, 0.0), (0.0, 0.0, 0.0))
    rand = Obstacle.with_diagonal(box, (4.0, 4.0, 0.0), (0.01, 0.01, 0.0))
    scene = Scene(region=(0, 0, 10, 10), footprint=((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1)),
                  forward_speed=0.8, angular_speeds=(0.0,), duration=0.6, step_cost=0.48,
                  start=(1.0, 1.0, 0.0), goal_box=((8, 9), (4, 6)),
                  maps=(Map((Scenario(Fraction(1, 2), (under, far)),
                             Scenario(Fraction(1, 2), (rand,)))),))
    hits = fixed_hits(scene, np.array([[1.0, 1.0, 0.0], [1.05, 1.0, 0.0]]))
    assert hits == {(0, 0, 0): (1, 1), (0, 0, 1): (0, 0)}
