"""The paper's naive checks as public functions (``check.baselines``), against shapely."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import shapely
from shapely_truth import place

from muexact.planning import (
    WorldPool,
    builtin_scene,
    free_in_most_likely_world,
    most_likely_world,
    per_state_risk,
    per_state_rule,
)


@pytest.mark.parametrize("name", ["MG-SU", "HG-HU", "BL", "MG-HU"])
def test_most_likely_world_is_the_likeliest_scenario_at_its_mean(name: str) -> None:
    scene = builtin_scene(name)
    world = most_likely_world(scene)
    for m, w in zip(scene.maps, world.maps, strict=True):
        best = max(m.scenarios, key=lambda s: s.p)
        (only,) = w.scenarios
        assert only.p == 1
        assert [o.mean for o in only.obstacles] == [o.mean for o in best.obstacles]
        assert all(np.all(np.asarray(o.cov) == 0) for o in only.obstacles)


def test_free_in_most_likely_world_agrees_with_shapely() -> None:
    scene = builtin_scene("MG-SU")
    rng = np.random.default_rng(4)
    poses = np.column_stack([rng.uniform(1, 9, 300), rng.uniform(1, 9, 300),
                             rng.uniform(-3, 3, 300)])
    obstacles = [shapely.Polygon(place(np.asarray(o.polygon), np.asarray([o.mean]))[0])
                 for m in most_likely_world(scene).maps for o in m.scenarios[0].obstacles]
    feet = place(np.asarray(scene.footprint), poses)
    agree = 0
    for k in range(len(poses)):
        foot = shapely.Polygon(feet[k])
        truth = not any(foot.intersects(o) for o in obstacles)
        agree += free_in_most_likely_world(scene, poses[k:k + 1]) == truth
    assert agree == len(poses)


def test_per_state_rule_is_each_pose_alone() -> None:
    scene = builtin_scene("HG-HU")
    pool = WorldPool(scene, 500, 2)
    line = np.column_stack([np.full(40, 1.25), np.linspace(0.5, 9.5, 40), np.full(40, 1.57)])
    risk = per_state_risk(pool, line)
    union = pool.collides_all(line).mean()
    assert risk.max() <= union  # the path's worlds include every pose's
    assert per_state_rule(pool, line, Fraction(risk.max()).limit_denominator(500))
    assert not per_state_rule(pool, line, Fraction(risk.max()).limit_denominator(500)
                              - Fraction(1, 500))
