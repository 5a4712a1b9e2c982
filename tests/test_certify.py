"""Certified collision probability: the interval against a very large Monte Carlo, exact cases."""

from __future__ import annotations

import functools
import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from muexact.cli import main
from muexact.errors import InputError, ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.certify import certify_path, checked_poses, clopper_pearson
from muexact.planning.check.worlds import WorldPool
from muexact.planning.scenes.primitives import apply_primitives
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene


def chain(scene: Scene, start: tuple[float, float, float], turns: list[int]) -> np.ndarray:
    """The poses of a path of primitives (indices into ``scene.angular_speeds``)."""
    path = [np.asarray(start, dtype=np.float64)]
    for k in turns:
        path.append(apply_primitives(path[-1], scene)[k])
    return np.array(path)


PATHS = [
    ("MG-HU", (3.0, 5.0, 0.0), [0] * 12),
    ("HG-HU", (1.0, 4.3, 0.0), [0] * 6 + [1, 0, 5, 0, 0, 0, 6, 1]),
]


@functools.cache
def _big_pool(name: str) -> WorldPool:
    """200 000 worlds of a built-in scene, built once per scene (not once per mode)."""
    return WorldPool(builtin_scene(name), 200_000, 99)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "start", "turns"), PATHS)
@pytest.mark.parametrize("mode", ["endpoints", "swept"])
def test_interval_contains_a_very_large_monte_carlo(name, start, turns, mode) -> None:
    scene = builtin_scene(name)
    poses = chain(scene, start, turns)
    res = certify_path(scene, poses, mode=mode, rng=2024)
    big = _big_pool(name)
    reference = float(big.collides_all(checked_poses(scene, poses, mode)).mean())
    assert 0.01 < reference < 0.99  # a path of real interest, not a trivial one
    assert res.lower <= reference <= res.upper
    assert res.lower <= res.estimate <= res.upper
    assert abs(res.mc - reference) <= 5 * math.sqrt(reference * (1 - reference) / 10_000)
    assert res.upper - res.lower < 0.05
    assert res.random_obstacles == sum(len(s.obstacles) for m in scene.maps for s in m.scenarios)


def test_reproducible_from_a_seed() -> None:
    scene = builtin_scene("MG-HU")
    poses = chain(scene, (3.0, 5.0, 0.0), [0] * 12)
    a = certify_path(scene, poses, rng=5, samples=3000, mc_samples=2000)
    b = certify_path(scene, poses, rng=np.random.default_rng(5), samples=3000, mc_samples=2000)
    c = certify_path(scene, poses, rng=6, samples=3000, mc_samples=2000)
    assert a == b
    assert (a.estimate, a.mc) != (c.estimate, c.mc)


def test_swept_is_at_least_endpoints_with_the_same_samples() -> None:
    scene = builtin_scene("HG-HU")
    poses = chain(scene, (1.0, 4.3, 0.0), [0] * 6 + [1, 0, 5, 0, 0, 0, 6, 1])
    e = certify_path(scene, poses, mode="endpoints", rng=3, samples=5000, mc_samples=3000)
    s = certify_path(scene, poses, mode="swept", rng=3, samples=5000, mc_samples=3000)
    assert s.estimate >= e.estimate and s.mc >= e.mc and s.upper >= e.upper
    assert s.checked_poses > e.checked_poses == len(poses)


def _tiny_robot_scene(cov: float) -> Scene:
    """A 0.1 m robot driving 0.48 m per step, and a thin wall between two end poses."""
    wall = ((0.0, 0.0), (0.05, 0.0), (0.05, 2.0), (0.0, 2.0))
    maps = (Map((Scenario(Fraction(3, 10), (Obstacle.with_diagonal(wall, (3.2, 4.0, 0.0),
                                                                   [cov, cov, 0.0]),)),
                 Scenario(Fraction(7, 10), ()))),)
    return Scene(region=(0, 0, 10, 10), footprint=((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1)),
                 forward_speed=0.8, angular_speeds=(0.0,), duration=0.6, step_cost=0.48,
                 start=(1.0, 5.0, 0.0), goal_box=((8, 9), (4, 6)), maps=maps)


def test_a_fixed_obstacle_counts_exactly_and_the_sweep_sees_it() -> None:
    scene = _tiny_robot_scene(0.0)
    poses = chain(scene, scene.start, [0] * 10)
    ends = certify_path(scene, poses, mode="endpoints", rng=1, mc_samples=4000)
    swept = certify_path(scene, poses, mode="swept", rng=1, mc_samples=4000)
    assert (ends.lower, ends.estimate, ends.upper, ends.mc) == (0.0, 0.0, 0.0, 0.0)
    assert swept.estimate == 0.3
    assert Fraction(swept.lower) <= Fraction(3, 10) <= Fraction(swept.upper)  # outward rounding
    assert swept.upper - swept.lower <= 1e-16
    assert swept.random_obstacles == 0
    assert abs(swept.mc - 0.3) <= 5 * math.sqrt(0.21 / 4000)


def test_clopper_pearson_edges() -> None:
    lo, hi = clopper_pearson(0, 50, 0.01)
    assert lo == 0.0 and math.isclose(hi, 1 - 0.005 ** (1 / 50), rel_tol=1e-9)
    lo, hi = clopper_pearson(50, 50, 0.01)
    assert hi == 1.0 and math.isclose(lo, 0.005 ** (1 / 50), rel_tol=1e-9)


def test_bad_arguments() -> None:
    scene = builtin_scene("BL")
    with pytest.raises(ParameterError, match="confidence"):
        certify_path(scene, [scene.start], confidence=1.0)
    with pytest.raises(ParameterError, match="mode"):
        certify_path(scene, [scene.start], mode="fast")
    with pytest.raises(ParameterError, match="samples"):
        certify_path(scene, [scene.start], samples=0)
    with pytest.raises(InputError) as exc:
        certify_path(scene, [scene.start, [5.0, math.nan, 0.0]])
    assert exc.value.where == "poses/1"
    with pytest.raises(InputError) as exc:
        certify_path(scene, [scene.start, [6.0, 0.2, 1.5707963267948966]])
    assert exc.value.where == "poses/1"
    with pytest.raises(InputError, match="a list of"):
        certify_path(scene, [scene.start, [1.0, 2.0]])
    leaving = chain(scene, (8.5, 5.0, 0.0), [0, 0, 0])  # drives east out of the region
    with pytest.raises(InputError, match="leaves the region") as exc:
        certify_path(scene, leaving, mode="endpoints")
    assert exc.value.where == "poses/2"
    with pytest.raises(InputError, match="on the way") as exc:
        certify_path(scene, leaving)
    assert exc.value.where == "poses/2"


def test_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = builtin_scene("MG-HU")
    poses = chain(scene, (3.0, 5.0, 0.0), [0] * 6)
    f = tmp_path / "poses.json"
    f.write_text(json.dumps({"poses": poses.tolist(), "scene": "MG-HU"}))
    assert main(["certify", "MG-HU", str(f), "--json", "--samples", "2000",
                 "--mc-samples", "1000", "--mode", "endpoints"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lower"] <= out["estimate"] <= out["upper"] and out["mode"] == "endpoints"
    assert out["confidence"] == 0.99 and out["checked_poses"] == 7
    assert main(["certify", "MG-HU", str(f), "--samples", "2000", "--mc-samples", "1000"]) == 0
    assert "certified [" in capsys.readouterr().out
    f.write_text(json.dumps({"poses": [[1, 2, "x"]]}))
    assert main(["certify", "MG-HU", str(f)]) == 2
    assert "/poses/0/2" in capsys.readouterr().err
    f.write_text(json.dumps({"poses": [[3, 5, 0], [3, 5.5, 0]]}))
    assert main(["certify", "MG-HU", str(f)]) == 2
    assert "poses.json: /poses/1" in capsys.readouterr().err
    assert main(["certify", "NOPE", str(f)]) == 2


def test_fused_sample_kernel_matches_shapely() -> None:
    from muexact.planning.check.certify import obstacle_hits
    from muexact.planning.check.worlds import PreparedObstacle
    from muexact.planning.scenes.scene import placed_polygon

    scene = builtin_scene("HG-HU")
    poses = checked_poses(scene, chain(scene, (1.0, 4.3, 0.0), [0] * 6 + [1, 0, 5]), "swept")
    ob = PreparedObstacle.of(scene.maps[0].scenarios[1].obstacles[0])
    n = 400
    hits = obstacle_hits(scene, poses, ob, n, np.random.default_rng(8))
    samples = ob.sample(n, np.random.default_rng(8))
    feet = [placed_polygon(scene.footprint, p) for p in poses]
    want = 0
    for s in samples:
        o = placed_polygon(ob.obstacle.polygon, s)
        want += any(f.intersects(o) for f in feet)
    assert hits == want and 0 < hits < n
