"""Motions of any model (muexact.planning.scenes.motions): Dubins curves, the checked poses'
spacing, certify's motion option and the path-level test, against oracles of their own."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from shapely_truth import place

from muexact.errors import InputError, ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.check.certify import certify_path, checked_poses
from muexact.planning.check.worlds import WorldPool
from muexact.planning.scenes import motions
from muexact.planning.scenes.primitives import unicycle
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table


def _drive_numerically(start, word, lengths, radius, steps=4000):
    """Integrate the unicycle ODE with small Euler-free (closed-form) steps of each segment."""
    pose = np.asarray(start, dtype=float).reshape(1, 3)
    for c, seg in zip(word, lengths, strict=True):
        omega = 0.0 if c == "S" else (1.0 if c == "L" else -1.0) / radius
        for _ in range(steps):
            pose = unicycle(pose, 1.0, omega, seg / steps)
    return pose[0]


@pytest.mark.parametrize("p0, p1", [((0, 0, 0), (3, 1, 2)), ((1, 2, 3), (-2, 0.5, -1)),
                                    ((0, 0, 0), (0.1, 0.05, 3.0)), ((5, 5, 1), (5, 5, -2))])
def test_dubins_curve_ends_where_asked(p0, p1) -> None:
    c = motions.dubins_path(p0, p1, 0.7)
    end = _drive_numerically(p0, c.word, c.lengths, 0.7)
    assert np.allclose(end[:2], p1[:2], atol=1e-6)
    assert abs(math.remainder(end[2] - p1[2], 2 * math.pi)) < 1e-6
    assert all(seg >= 0 for seg in c.lengths)


def test_dubins_lengths_of_known_cases() -> None:
    # straight ahead: the distance; a quarter turn on the circle: radius * pi / 2; a pose behind
    # the start facing the same way needs more than the loop 2 pi r (a full turn) minus nothing
    assert motions.dubins_path((0, 0, 0), (4, 0, 0), 1.0).length == pytest.approx(4.0)
    quarter = motions.dubins_path((0, 0, 0), (1, 1, math.pi / 2), 1.0)
    assert quarter.length == pytest.approx(math.pi / 2)
    assert quarter.word[0] == "L" or quarter.word[2] == "L"
    back = motions.dubins_path((0, 0, 0), (-1, 0, 0), 1.0)
    assert back.length > 1.0 + 2 * math.pi * 0.5


def _max_vertex_move(scene: Scene, poses: np.ndarray, fine: int = 8) -> float:
    """The largest move of a footprint vertex between consecutive poses, joined by straight
    SE2 segments subsampled ``fine`` times (vertices placed by shapely_truth.place)."""
    fp = np.asarray(scene.footprint, dtype=float)
    worst = 0.0
    for a, b in zip(poses[:-1], poses[1:], strict=True):
        dth = math.remainder(b[2] - a[2], 2 * math.pi)
        f = np.linspace(0, 1, fine + 1)[:, None]
        seg = np.hstack([a[:2] + f * (b[:2] - a[:2]), a[2] + f * dth])
        v = place(fp, seg)
        worst = max(worst, float(np.linalg.norm(v - v[0], axis=2).max()))
    return worst


@pytest.mark.parametrize("motion", ["se2", "dubins"])
def test_checked_poses_move_the_footprint_at_most_the_resolution(motion: str) -> None:
    scene = builtin_scene("MG-SU")
    a, b = (2.0, 2.0, 0.3), (4.0, 3.0, 2.5)
    pts = np.vstack([a, motions.motion_poses(scene, a, b, motion, 0.05)])
    assert np.allclose(pts[-1], b)
    assert _max_vertex_move(scene, pts) <= 0.05 + 1e-9
    coarse = np.vstack([a, motions.motion_poses(scene, a, b, motion, 0.5)])
    assert len(coarse) < len(pts)


def test_dubins_checked_poses_lie_on_a_forward_curve_of_the_turning_radius() -> None:
    scene = builtin_scene("BL")
    rho = motions.turning_radius(scene)
    assert rho == pytest.approx(0.8 / math.radians(90))
    a, b = (2.0, 2.0, 0.0), (3.0, 4.0, math.pi)
    pts = np.vstack([a, motions.motion_poses(scene, a, b, "dubins", 0.01)])
    step = np.diff(pts[:, :2], axis=0)
    heading = pts[:-1, 2] + np.remainder(np.diff(pts[:, 2]) + math.pi, 2 * math.pi) / 2 \
        - math.pi / 2
    # each step moves forward along its mid heading (a unicycle arc), turning no tighter than rho
    along = step[:, 0] * np.cos(heading) + step[:, 1] * np.sin(heading)
    assert np.all(along > 0)
    dth = np.abs(np.remainder(np.diff(pts[:, 2]) + math.pi, 2 * math.pi) - math.pi)
    assert np.all(dth <= np.hypot(step[:, 0], step[:, 1]) / rho * (1 + 1e-4) + 1e-12)  # chord


def test_poses_motion_holds_to_its_spacing() -> None:
    scene = builtin_scene("BL")
    near = (1.0 + 0.04, 1.0, 0.0)
    assert motions.motion_poses(scene, (1, 1, 0), near, "poses").shape == (1, 3)
    with pytest.raises(InputError, match="spacing"):
        motions.motion_poses(scene, (1, 1, 0), (1.06, 1.0, 0.0), "poses")
    with pytest.raises(ParameterError, match="motion"):
        motions.motion_poses(scene, (1, 1, 0), near, "teleport")


def test_resample_keeps_the_poses_and_the_spacing() -> None:
    scene = builtin_scene("MG-SU")
    way = np.array([[5.0, 0.2, math.pi / 2], [5.0, 3.0, 1.0], [6.0, 5.0, 2.0]])
    for motion in ("se2", "dubins"):
        dense = motions.resample(scene, way, motion)
        assert all(any(np.allclose(w, d) for d in dense) for w in way)
        assert _max_vertex_move(scene, dense) <= 0.05 + 1e-9
        checked_poses(scene, dense, "swept", motion="poses")  # readable as a poses path


def _wall_scene() -> Scene:
    """A 0.1 m robot, and a static wall between two poses the straight SE2 segment joins."""
    wall = ((3.0, 3.0), (3.2, 3.0), (3.2, 7.0), (3.0, 7.0))
    maps = (Map((Scenario(Fraction(1), (Obstacle.with_diagonal(  # placed at x 6..6.2, y 0.5..9.5
        ((0.0, 0.5), (0.2, 0.5), (0.2, 9.5), (0.0, 9.5)), (6.0, 0.0, 0.0), [0.0, 0.0, 0.0]),)),)),)
    return Scene(region=(0, 0, 10, 10), footprint=((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1)),
                 forward_speed=0.8, angular_speeds=(0.0, 1.0, -1.0), duration=0.6,
                 step_cost=0.48, start=(1.0, 5.0, 0.0), goal_box=((8, 9), (4, 6)), maps=maps,
                 static=(wall,))


def test_certify_sweeps_each_motion_and_refuses_what_it_cannot_join() -> None:
    scene = _wall_scene()
    across = [(1.0, 5.0, 0.0), (5.0, 5.2, 0.5)]  # both ends legal; the segment crosses the wall
    with pytest.raises(InputError, match="poses/1"):
        checked_poses(scene, across, "swept", motion="se2")
    with pytest.raises(InputError, match="unicycle arc"):  # the robot's arcs: not one of them
        checked_poses(scene, across, "swept")
    assert len(checked_poses(scene, across, "endpoints", motion="se2")) == 2
    with pytest.raises(ParameterError, match="motion"):
        checked_poses(scene, across, "swept", motion="spline")
    # below the wall: legal; the SE2 sweep reaches x >= 6 and hits the certain obstacle
    free = [(1.0, 1.0, 0.0), (5.5, 1.0, 0.0)]
    hit = [(1.0, 1.0, 0.0), (7.0, 1.0, 0.0)]
    assert certify_path(scene, free, motion="se2", rng=0, mc_samples=100).exact_upper == 0
    assert certify_path(scene, hit, motion="se2", rng=0, mc_samples=100).exact_lower == 1
    # endpoints only of the same step miss it (the last pose stands beyond the obstacle)
    assert certify_path(scene, hit, mode="endpoints", rng=0, mc_samples=100).exact_upper == 0


def test_path_test_decides_as_the_pool_says() -> None:
    scene = builtin_scene("MG-HU")  # map 0: a certain obstacle around (7, 2)
    pool = WorldPool(scene, 1000, 3)
    table = decision_table("sprt", Fraction(1, 10))
    rng = np.random.default_rng(0)
    clear = [(1.0, 1.0, 0.0), (1.0, 1.5, 0.0)]
    through = [(5.5, 2.0, 0.0), (8.5, 2.0, 0.0)]
    assert not pool.collides_all(motions.path_poses(scene, clear, "se2")[0]).any()
    assert pool.collides_all(motions.path_poses(scene, through, "se2")[0]).mean() > 0.95
    ok = motions.path_test(scene, pool, clear, table, rng, "se2")
    bad = motions.path_test(scene, pool, through, table, rng, "se2")
    assert ok.accepted and ok.legal and ok.hits == 0
    assert not bad.accepted and bad.legal and bad.hits > 0.9 * bad.drawn
    outside = motions.path_test(scene, pool, [(1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)], table, rng,
                                "se2")
    assert not outside.legal and not outside.accepted and outside.drawn == 0
    legal, risk = motions.state_risk(scene, pool, through[0])
    assert legal and 0 <= risk <= 1


def test_certify_command_reads_the_motion_of_a_poses_file(tmp_path, capsys) -> None:
    import json

    from muexact.cli import main
    from muexact.planning.scenes import posesio

    assert posesio.MOTIONS == motions.MOTIONS
    way = [[5.0, 0.2, math.pi / 2], [5.0, 2.0, 1.2], [4.0, 3.0, 2.0]]  # no robot arc joins these
    f = tmp_path / "poses.json"
    f.write_text(json.dumps({"poses": way, "motion": "se2"}))
    args = ["certify", "MG-SU", str(f), "--json", "--samples", "500", "--mc-samples", "200"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    reach = motions.footprint_reach(builtin_scene("MG-SU"))
    want = 1 + sum(math.ceil(motions.travel(a, b, reach) / 0.05 - 1e-9)
                   for a, b in zip(way[:-1], way[1:], strict=True))
    assert out["checked_poses"] == want and out["mode"] == "swept"
    assert main([*args, "--motion", "dubins"]) == 2  # contradicts the file
    assert "--motion" in capsys.readouterr().err
    f.write_text(json.dumps({"poses": way}))
    assert main(args) == 2  # the robot's arcs: refused in one line naming the step
    err = capsys.readouterr().err
    assert "poses.json: /poses/1" in err and len(err.strip().splitlines()) == 1
    assert main([*args, "--motion", "dubins"]) == 0
    assert json.loads(capsys.readouterr().out)["checked_poses"] > want  # Dubins curves: longer
    f.write_text(json.dumps({"poses": way, "motion": "poses"}))  # 1.8 m apart: not a pose list
    assert main(args) == 2
    assert "spacing" in capsys.readouterr().err
    f.write_text(json.dumps({"poses": way, "motion": "bezier"}))
    assert main(args) == 2
    assert "/motion" in capsys.readouterr().err
