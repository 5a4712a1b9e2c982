"""An obstacle that touches the robot's footprint on one side only is hit, whichever side.

The compiled test culls obstacle pieces by the union box of the footprint's placements: a box
built from the wrong corners (say its right edge from the pieces' left edges) silently drops
the collisions near one side. The oracle is shapely's intersection of the placed footprint
(rotated about its centroid, then translated: docs/planning_model.md) with the obstacle.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import Polygon, box

from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.scenes.primitives import apply_primitives
from muexact.planning.scenes.scene import Scene
from muexact.sequential.table import DecisionTable

FOOT = ((0.0, 0.0), (0.628, 0.0), (0.628, 0.3), (0.0, 0.3))
START = (5.0, 3.0, 0.6)  # a heading off the axes, so no side of the box is a side of the robot


def scene_with(post: list[tuple[float, float]] | None) -> Scene:
    maps = () if post is None else (Map((Scenario(Fraction(1), (
        Obstacle.with_diagonal(post, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),)),)),)
    return Scene(region=(0, 0, 10, 10), footprint=FOOT, forward_speed=0.8,
                 angular_speeds=(0.0, 0.5), duration=0.6, step_cost=0.48, start=START,
                 goal_box=((8.0, 9.0), (8.0, 9.0)), maps=maps)


def placed(pose: np.ndarray) -> Polygon:
    shape = affinity.rotate(Polygon(FOOT), float(pose[2]), origin="centroid", use_radians=True)
    return affinity.translate(shape, float(pose[0]), float(pose[1]))


def first_sample_refuses() -> DecisionTable:
    """Refuse on one hit in one sample, accept a free sample."""
    return DecisionTable((1,), (np.array([1, -1], dtype=np.int8),))


@pytest.mark.parametrize("engine", ["compiled", "python"])
@pytest.mark.parametrize("side", ["left", "bottom", "right", "top"])
def test_a_post_at_one_side_of_the_end_pose_is_hit(side: str, engine: str) -> None:
    end = apply_primitives(np.array(START), scene_with(None))[0]
    foot = placed(end)
    # the footprint's extreme vertex on that side, and a small post covering it 0.02 m deep
    vx, vy = {"left": min, "bottom": min, "right": max, "top": max}[side](
        foot.exterior.coords, key=lambda p: p[0] if side in ("left", "right") else p[1])
    d = {"left": (-1, 0), "right": (1, 0), "bottom": (0, -1), "top": (0, 1)}[side]
    cx, cy = vx + 0.03 * d[0], vy + 0.03 * d[1]
    post = box(cx - 0.05, cy - 0.05, cx + 0.05, cy + 0.05)
    assert foot.intersects(post)  # the oracle: this placement collides
    scene = scene_with([tuple(p) for p in list(post.exterior.coords)[:-1]])
    rng = np.random.default_rng(0)
    checker = ChanceConstraintChecker(scene, WorldPool(scene, 4, rng), first_sample_refuses(),
                                      rng=rng, mode="endpoints", engine=engine)
    assert checker.extend(checker.root, 0) is None
    # and the same post moved 0.2 m further out is not hit (the test can fail the other way)
    far = affinity.translate(post, 0.2 * d[0], 0.2 * d[1])
    assert not foot.intersects(far)
    scene = scene_with([tuple(p) for p in list(far.exterior.coords)[:-1]])
    checker = ChanceConstraintChecker(scene, WorldPool(scene, 4, rng), first_sample_refuses(),
                                      rng=rng, mode="endpoints", engine=engine)
    assert checker.extend(checker.root, 0) is not None
