"""muexact.ompl: OMPL's planners under muexact's guarantee, judged by an independent truth.

OMPL is the ``[ompl]`` extra. CI installs it (.ci/run), and there a missing ompl FAILS these
tests; locally they skip only when ompl does not import and CI is unset.
"""

from __future__ import annotations

import math
import os
from fractions import Fraction

import numpy as np
import pytest
from shapely_truth import true_p_coll

import muexact.ompl as mo
from muexact.errors import ParameterError
from muexact.planning import plan
from muexact.planning.registry import register_planner
from muexact.planning.scenes import motions
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential.binomial import clopper_pearson


@pytest.fixture(autouse=True)
def _needs_ompl(request: pytest.FixtureRequest) -> None:
    if request.node.name in NO_OMPL_NEEDED or mo.available():
        return
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail("CI: the ompl extra is not installed (.ci/run installs '.[ompl]')")
    pytest.skip("ompl is not installed (pip install '.[ompl]')")


def _run(name: str, problem: str, p_max: str, seed: int, **options):
    register_planner(f"test-ompl-{name}", mo.planner(name, **options), replace=True)
    return plan(problem, planner=f"test-ompl-{name}", p_max=p_max, seed=seed,
                max_iterations=3000)


#: tests that run without ompl too
NO_OMPL_NEEDED = {"test_unknown_names_are_refused_in_one_line"}


def test_unknown_names_are_refused_in_one_line() -> None:
    with pytest.raises(ParameterError, match="unknown OMPL planner 'Nope'; try RRTConnect"):
        mo.planner("Nope")
    with pytest.raises(ParameterError, match="space"):
        mo.planner("RRTConnect", space="torus")
    with pytest.raises(ParameterError, match="time_limit"):
        mo.planner("RRTConnect", time_limit=0)


def _assert_a_certified_path(r, p_max: Fraction, spacing: float = 0.05) -> None:
    scene = builtin_scene(r.problem)
    poses = np.asarray(r.poses)
    assert r.solved and r.certified_safe and r.guarantee == "certified"
    assert np.allclose(poses[0], scene.start)
    assert scene.in_goal(*poses[-1, :2])
    reach = motions.footprint_reach(scene)
    steps = [motions.travel(a, b, reach) for a, b in zip(poses[:-1], poses[1:], strict=True)]
    assert max(steps) <= spacing + 1e-9
    # the independent truth (shapely over fresh worlds): not above budget beyond its own error
    truth = true_p_coll(scene, poses, worlds=20_000, seed=99)
    lo, _ = clopper_pearson(truth.hits, truth.worlds, 0.001)
    assert Fraction(lo) <= p_max


@pytest.mark.parametrize("name, space", [("RRTConnect", "se2"), ("RRTConnect", "dubins"),
                                         pytest.param("PRMstar", "se2", marks=pytest.mark.slow)])
def test_a_returned_path_is_certified_and_below_budget_by_the_truth(name: str,
                                                                    space: str) -> None:
    r = _run(name, "MG-SU", "1/10", 0, space=space)
    _assert_a_certified_path(r, Fraction(1, 10))
    assert r.gate_tries >= 1 and r.stop_reason == "goal"


def test_dubins_poses_drive_forward_at_the_turning_radius() -> None:
    r = _run("RRTConnect", "MG-SU", "1/10", 1, space="dubins")
    poses = np.asarray(r.poses)
    rho = motions.turning_radius(builtin_scene("MG-SU"))
    step = np.diff(poses[:, :2], axis=0)
    dth = np.abs(np.remainder(np.diff(poses[:, 2]) + math.pi, 2 * math.pi) - math.pi)
    assert np.all(dth <= np.hypot(step[:, 0], step[:, 1]) / rho * (1 + 1e-3) + 1e-9)


@pytest.mark.slow
def test_an_unsafe_rule_is_caught_by_the_guarantee() -> None:
    # BL's wall exists with p = 0.15 across the whole region: no path has p_coll <= 0.1. With a
    # risk rule that lets everything through (threshold 1), OMPL finds paths across the wall;
    # the path-level test and the gate must refuse every one of them.
    r = _run("RRTConnect", "BL", "1/10", 0, threshold=1.0, time_limit=20)
    assert not r.solved and r.poses == ()
    assert r.stop_reason in ("exhausted", "iteration-limit", "time-limit")


@pytest.mark.slow
def test_a_refused_path_makes_it_replan() -> None:
    # a rule letting everything through first: refused paths, then re-plans with a stricter rule
    # until one is certified (MG-HU at 0.1)
    pl = mo.planner("RRTConnect", threshold=1.0, time_limit=60)
    register_planner("test-ompl-replan", pl, replace=True)
    r = plan("MG-HU", planner="test-ompl-replan", p_max="1/10", seed=0, max_iterations=3000)
    outcomes = [a["outcome"] for a in pl.attempts]
    assert len(outcomes) >= 2 and outcomes[-1] == "certified"
    assert all(o != "certified" for o in outcomes[:-1])
    thresholds = [a["threshold"] for a in pl.attempts]
    assert thresholds == sorted(thresholds, reverse=True) and thresholds[0] == 1.0
    _assert_a_certified_path(r, Fraction(1, 10))


def test_ompl_planners_need_the_certified_guarantee() -> None:
    register_planner("test-ompl-none", mo.planner("RRTConnect"), replace=True)
    with pytest.raises(ParameterError, match="certified guarantee"):
        plan("MG-SU", planner="test-ompl-none", p_max="1/10", guarantee="none")


def test_our_dubins_curves_are_ompls() -> None:
    from ompl import base as ob

    rng = np.random.default_rng(5)
    space = ob.DubinsStateSpace(0.7)
    a, b = space.allocState(), space.allocState()
    for _ in range(300):
        p0, p1 = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        a.setX(p0[0]), a.setY(p0[1]), a.setYaw(p0[2])
        b.setX(p1[0]), b.setY(p1[1]), b.setYaw(p1[2])
        assert motions.dubins_path(p0, p1, 0.7).length == pytest.approx(space.distance(a, b),
                                                                          abs=1e-9)


def test_the_poses_document_of_an_ompl_plan_certifies_as_poses(tmp_path) -> None:
    import json

    from muexact.cli import main
    from muexact.planning.scenes.posesio import poses_document

    r = _run("RRTConnect", "MG-SU", "1/10", 3)
    doc = poses_document(r, "MG-SU")
    assert doc["motion"] == "poses"
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc))
    assert main(["certify", "MG-SU", str(f), "--samples", "2000", "--mc-samples", "500"]) == 0
    ours = plan("MG-SU", planner="hybrid-astar", p_max="1/10", seed=0, mode="endpoints")
    assert "motion" not in poses_document(ours, "MG-SU")  # the robot's own steps: as before
