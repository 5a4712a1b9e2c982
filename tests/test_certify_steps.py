"""``muexact certify`` certifies only paths the robot can drive, and notes a path that does not
start at the scene's start or end in its goal box (issue 21, item 15)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from muexact.cli import main
from muexact.planning.planner_api import plan
from muexact.planning.scenes.primitives import STEP_TOLERANCE, apply_primitives, primitive_steps
from muexact.planning.scenes.sceneio import builtin_scene

CHEAP = ["--samples", "300", "--mc-samples", "200"]


@pytest.fixture(scope="module")
def planned() -> dict[str, list[list[float]]]:
    """Paths the planners found (endpoints mode, so the sweep is not the question here)."""
    out = {}
    for planner in ("rrt", "hybrid-astar"):
        r = plan("MG-SU", planner=planner, p_max="0.1", seed=2, mode="endpoints", pool=300,
                 certify=False, guarantee="none")
        assert r.solved
        out[planner] = [list(p) for p in r.poses]
    return out


def _write(tmp_path: Path, poses: object, mode: str = "endpoints") -> Path:
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"poses": poses, "mode": mode, "scene": "MG-SU"}))
    return f


def test_planned_paths_are_primitive_steps_and_certify_quietly(
        planned: dict[str, list[list[float]]], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    s = builtin_scene("MG-SU")
    for poses in planned.values():
        assert (primitive_steps(s, poses) >= 0).all()
        capsys.readouterr()
        assert main(["certify", "MG-SU", str(_write(tmp_path, poses)), *CHEAP]) == 0
        assert capsys.readouterr().err == ""  # starts at the start, ends in the goal box


def test_a_jump_no_robot_could_drive_is_refused(planned: dict[str, list[list[float]]],
                                                tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    s = builtin_scene("MG-SU")
    reach = s.forward_speed * s.duration  # an arc's chord is at most its length
    poses = [list(p) for p in planned["hybrid-astar"]]
    jumped = poses[:3] + [[poses[2][0], poses[2][1] + 5.5, poses[2][2]]]
    assert math.dist(jumped[2][:2], jumped[3][:2]) > reach
    for mode in ("endpoints", "swept"):
        f = _write(tmp_path, jumped, mode)
        assert main(["certify", "MG-SU", str(f), *CHEAP]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "p.json: /poses/3:" in err
        assert "cannot drive this step of 5.5 m" in err
    # the poses as given, on request
    assert main(["certify", "MG-SU", str(_write(tmp_path, jumped)), "--any-steps", *CHEAP]) == 0
    assert "goal box" in capsys.readouterr().err


def test_the_tolerance_is_the_stated_one(planned: dict[str, list[list[float]]]) -> None:
    s = builtin_scene("MG-SU")
    poses = np.asarray(planned["rrt"])
    rng = np.random.default_rng(0)
    for k in range(1, len(poses)):
        for scale, ok in ((0.4, True), (3.0, False)):
            q = poses.copy()
            axis = int(rng.integers(0, 3))
            q[k, axis] += scale * STEP_TOLERANCE * rng.choice([-1, 1])
            steps = primitive_steps(s, q)
            assert (steps[k - 1] >= 0) == ok, (k, axis, scale)
    # a heading a full turn away is the same heading
    q = poses.copy()
    q[3, 2] += 2 * math.pi
    assert (primitive_steps(s, q) >= 0).all()


def test_start_and_goal_mismatches_are_noted(planned: dict[str, list[list[float]]],
                                             tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    s = builtin_scene("MG-SU")
    poses = planned["hybrid-astar"]
    short = poses[: len(poses) // 2]  # stops before the goal box
    assert not s.in_goal(*short[-1][:2])
    assert main(["certify", "MG-SU", str(_write(tmp_path, short)), *CHEAP]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "does not end in the goal box" in err[0]
    # the same drive begun half a metre east of the start
    moved = [np.add(s.start, (0.5, 0.0, 0.0))]
    for _ in range(3):
        moved.append(apply_primitives(moved[-1], s)[0])
    assert main(["certify", "MG-SU", str(_write(tmp_path, [list(p) for p in moved])),
                 *CHEAP]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "does not start at the scene's start" in err[0]
    assert "goal box" in err[1]
