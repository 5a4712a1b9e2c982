"""The public scene and pose-path strategies: valid scenes, primitive chains, the cases needed.

A drawn path's steps are checked against the unicycle's closed form (chord ``2 v / w sin(w T /
2)``, heading change ``w T``), not with the primitives module that built them.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, Phase, find, given, settings
from hypothesis import strategies as st

from muexact import strategies as mst
from muexact.oracle.scene_check import judge_path
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import dump_scene, loads_scene, scene_to_json

SCENE_AND_PATH = mst.scenes().flatmap(lambda s: mst.pose_paths(s, max_steps=12).map(
    lambda p: (s, p)))


@settings(max_examples=40, deadline=None)
@given(mst.scenes())
def test_scenes_are_valid_and_round_trip(scene: Scene) -> None:
    again = loads_scene(dump_scene(scene))
    assert scene_to_json(again) == scene_to_json(scene)
    assert scene.p_max is not None and 0 < scene.p_max < 1
    for m in scene.maps:
        assert sum(s.p for s in m.scenarios) == 1


@settings(max_examples=20, deadline=None)
@given(mst.scenes(deterministic=True, max_maps=2))
def test_deterministic_means_zero_covariance(scene: Scene) -> None:
    assert all(not np.any(np.asarray(o.cov)) for *_, o in scene.obstacles())


@settings(max_examples=60, deadline=None)
@given(SCENE_AND_PATH)
def test_pose_paths_chain_the_robot_s_primitives(case: tuple[Scene, np.ndarray]) -> None:
    scene, p = case
    assert np.array_equal(p[0], np.asarray(scene.start))
    v, T = scene.forward_speed, scene.duration
    for a, b in zip(p[:-1], p[1:], strict=True):
        dtheta = b[2] - a[2]
        w = min(scene.angular_speeds, key=lambda om: abs(om * T - dtheta))
        assert abs(w * T - dtheta) < 1e-9
        chord = v * T if w == 0 else abs(2 * v / w * math.sin(w * T / 2))
        assert math.isclose(math.hypot(b[0] - a[0], b[1] - a[1]), chord, abs_tol=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mst.scenes(deterministic=True).flatmap(
    lambda s: mst.pose_paths(s, max_steps=8).map(lambda p: (s, p))))
def test_composed_with_the_judge(case: tuple[Scene, np.ndarray]) -> None:
    """A legal verdict needs the path to end in the goal box (the judge's own rule)."""
    scene, p = case
    j = judge_path(scene, p, mc_samples=10)
    if j.legal:
        assert scene.in_goal(float(p[-1, 0]), float(p[-1, 1]))
        assert j.exact and j.status in ("safe", "unsafe", "undecided")
    else:
        assert j.reason


def test_the_strategies_reach_the_cases_tests_need() -> None:
    s = settings(max_examples=300, deadline=None, database=None, phases=[Phase.generate])
    find(mst.scenes(), lambda x: len(x.static) >= 1 and len(x.maps) >= 1, settings=s)
    find(mst.scenes(), lambda x: any(np.any(np.asarray(o.cov)) for *_, o in x.obstacles()),
         settings=s)
    find(mst.scenes(), lambda x: bool(x.obstacles()) and not any(
        np.any(np.asarray(o.cov)) for *_, o in x.obstacles()), settings=s)
    find(st.tuples(st.just(0), SCENE_AND_PATH), lambda c: len(c[1][1]) >= 10, settings=s)
