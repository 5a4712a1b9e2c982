"""The continuous oracle judges a path by its motion model (issue 23): SE2 segments, poses at
0.05 m, OMPL's planners through ``check_planner``, a command writing a ``"motion"`` poses file."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from muexact import ompl as mo
from muexact.oracle import CommandPlanner, check_planner
from muexact.oracle.scene_check import SpecPlanner, judge_path
from muexact.oracle.scene_suite import SceneInstance, make_scene_instance
from muexact.planning.registry import register_planner
from muexact.planning.scenes import motions
from muexact.planning.scenes.primitives import primitive_steps


@pytest.fixture(scope="module")
def inst() -> SceneInstance:
    return make_scene_instance(1, "scene-reduced", seed=5)  # satisfiable, with its witness


def _gaps(scene, p) -> np.ndarray:
    r = motions.footprint_reach(scene)
    return np.array([motions.travel(a, b, r) for a, b in zip(p, p[1:], strict=False)])


def test_an_se2_path_is_legal_by_its_model_and_not_as_primitives(inst: SceneInstance) -> None:
    w = np.asarray(inst.witness)
    se2 = np.concatenate([w[:-1:3], w[-1:]])  # every third pose: straight SE2 segments apart
    assert (primitive_steps(inst.scene, se2) < 0).any()  # not the robot's primitives
    assert not judge_path(inst.scene, se2).legal  # so illegal as unicycle steps (the default)
    j = judge_path(inst.scene, se2, motion="se2")
    assert j.legal and j.motion == "se2" and j.exact, j.reason
    # the oracle's independent truth: the same risk as certify on the densified SE2 path
    dense = motions.resample(inst.scene, se2, "se2")
    assert judge_path(inst.scene, dense, motion="poses").upper == j.upper
    # a document's own motion is read as certify reads a poses file; a contradiction refused
    doc = {"poses": se2.tolist(), "motion": "se2"}
    assert judge_path(inst.scene, doc).legal
    assert "contradicts" in judge_path(inst.scene, doc, motion="poses").reason
    assert "unknown motion model" in judge_path(inst.scene, se2, motion="warp").reason


def test_a_poses_path_with_a_jump_and_a_teleport_are_illegal(inst: SceneInstance) -> None:
    dense = motions.resample(inst.scene, inst.witness, "unicycle")
    assert _gaps(inst.scene, dense).max() <= motions.RESAMPLE_SPACING + 1e-6
    ok = judge_path(inst.scene, dense, motion="poses")
    assert ok.legal and ok.upper == judge_path(inst.scene, inst.witness).upper
    # a 0.2 m jump: drop the poses between two that are ~0.2 m of footprint travel apart
    k = len(dense) // 2
    t = np.cumsum(_gaps(inst.scene, dense[k:]))
    m = k + 1 + int(np.searchsorted(t, 0.2))
    jumped = np.concatenate([dense[:k + 1], dense[m:]])
    assert 0.15 < _gaps(inst.scene, jumped).max() < 0.3
    j = judge_path(inst.scene, jumped, motion="poses")
    assert not j.legal and f"poses/{k + 1}" in j.reason and "spacing" in j.reason
    tele = [list(inst.scene.start), list(dense[-1])]  # start, then straight into the goal
    for model in ("unicycle", "poses"):
        assert not judge_path(inst.scene, tele, motion=model).legal
    # as a straight SE2 segment the teleport crosses the static walls of the corridor
    assert not judge_path(inst.scene, tele, motion="se2").legal


def test_a_command_s_se2_and_poses_files_are_judged_by_their_model(
        tmp_path: Path, inst: SceneInstance) -> None:
    w = np.asarray(inst.witness)
    se2 = np.concatenate([w[:-1:3], w[-1:]]).tolist()
    dense = motions.resample(inst.scene, w, "unicycle").tolist()
    files = {"se2": {"poses": se2, "motion": "se2"}, "poses": {"poses": dense, "motion": "poses"},
             "bare": {"poses": se2}, "jump": {"poses": dense[:40] + dense[48:],
                                              "motion": "poses"}}
    for name, doc in files.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(doc))
    seen = {}
    for name in files:
        plan = CommandPlanner(f"cp {tmp_path / (name + '.json')} {{solution}}")
        rep = check_planner(plan, [inst], runs=1)
        seen[name] = (rep.paths, rep.illegal)
    assert seen == {"se2": (1, 0), "poses": (1, 0), "bare": (1, 1), "jump": (1, 1)}
    # a function may return the document too (its motion kept)
    rep = check_planner(lambda s, p, seed: files["se2"], [inst], runs=1)
    assert rep.passed and rep.illegal == 0 and rep.paths == 1


@pytest.fixture()
def _needs_ompl() -> None:
    if mo.available():
        return
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail("CI: the ompl extra is not installed (.ci/run installs '.[ompl]')")
    pytest.skip("ompl is not installed (pip install '.[ompl]')")


@pytest.mark.usefixtures("_needs_ompl")
def test_an_ompl_planner_through_the_oracle_is_judged_by_its_poses() -> None:
    # a short time limit (the spec's default is 30 s a run); the same door as --search ompl:NAME
    register_planner("test-oracle-ompl", mo.planner("RRTConnect", time_limit=4.0), replace=True)
    spec = SpecPlanner("test-oracle-ompl", max_iterations=3000)
    insts = [make_scene_instance(i, "scene-paper") for i in (4, 5)]  # MG-SU at 0.1, 0.25
    insts.append(make_scene_instance(1, "scene-reduced", seed=5))
    answer = spec(insts[0].scene, insts[0].p_max, 0)
    assert isinstance(answer, dict) and answer["motion"] == "poses"  # resampled, 0.05 m apart
    assert not judge_path(insts[0].scene, answer["poses"]).legal  # not the robot's primitives
    assert judge_path(insts[0].scene, answer).status == "safe"
    rep = check_planner(spec, insts, runs=1)
    assert rep.passed and rep.paths >= 1 and rep.illegal == 0 and rep.violations == 0, \
        rep.summary()
