"""Why a search stopped, and paths not certified safe (issue 21, items 19 and 16): every
built-in planner fills ``SearchResult.stop_reason``, ``plan()`` infers it for a user's planner
that leaves it ``None``, and ``muexact plan`` prints it; under ``--guarantee none`` a path whose
certified interval holds ``p_max`` is warned about as clearly as a certified unsafe one."""

from __future__ import annotations

import json
from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from muexact.cli import main
from muexact.errors import ParameterError
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.contract import STOP_REASONS, SearchResult
from muexact.planning.planner_api import plan
from muexact.planning.planners.examples_greedy import greedy_best_first
from muexact.planning.registry import register_planner
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table

FAST = ["--mode", "endpoints", "--planner", "hybrid-astar"]


def _checker(problem: str, p_max: float) -> ChanceConstraintChecker:
    rng = np.random.default_rng(3)
    scene = builtin_scene(problem)
    return ChanceConstraintChecker(scene, WorldPool(scene, 400, rng), decision_table("sprt", p_max),
                                   rng=rng, mode="endpoints")


def test_greedy_says_why_it_stopped() -> None:
    done = greedy_best_first(_checker("MG-SU", 0.1))
    assert done.solved and done.stop_reason == "goal"
    capped = greedy_best_first(_checker("MG-SU", 0.1), max_iterations=3)
    assert not capped.solved and capped.iterations == 3 and capped.stop_reason == "iteration-limit"
    empty = greedy_best_first(_checker("BL", 0.001))
    assert not empty.solved and empty.iterations < 5000 and empty.stop_reason == "exhausted"


@pytest.mark.parametrize("expand", ["all", "published"])
def test_the_rrt_expansions_say_why_they_stopped(expand: str) -> None:
    from muexact.planning.planners.rrt import rrt

    capped = rrt(_checker("MG-SU", 0.1), np.random.default_rng(1), 30, expand=expand)
    assert not capped.solved and capped.stop_reason == "iteration-limit"
    done = rrt(_checker("MG-SU", 0.1), np.random.default_rng(1), 5000, expand=expand)
    assert done.solved and done.stop_reason == "goal"


def _user(name: str, fn: Any) -> str:
    register_planner(name, fn, replace=True)
    return name


@pytest.mark.parametrize(("returned", "reason"), [
    (lambda c, n: SearchResult(False, None, n), "iteration-limit"),
    (lambda c, n: SearchResult(False, None, 2), "exhausted"),
    (lambda c, n: SearchResult(False, None, 2, interrupted=True), "interrupted"),
    (lambda c, n: SearchResult(False, None, 2, stop_reason="time-limit"), "time-limit"),
    # stopped on a pose that is not in the goal box: the certification gate refuses it
    (lambda c, n: SearchResult(True, c.root, 1), "goal-refused"),
])
def test_plan_infers_or_keeps_a_user_planners_reason(returned: Any, reason: str) -> None:
    name = _user("h21b-user", lambda c, rng, n: returned(c, n))
    r = plan("MG-SU", planner=name, p_max="0.1", max_iterations=50, mode="endpoints", pool=200)
    assert r.stop_reason == reason and r.to_json()["stop_reason"] == reason
    assert reason in STOP_REASONS and not r.solved


def test_a_solved_user_search_stops_at_the_goal() -> None:
    name = _user("h21b-greedy", lambda c, rng, n: SearchResult(
        *(lambda g: (g.solved, g.goal, g.iterations))(greedy_best_first(c, n))))
    r = plan("MG-SU", planner=name, p_max="0.1", mode="endpoints", pool=400)
    assert r.solved and r.stop_reason == "goal"


def test_an_unknown_reason_is_refused() -> None:
    name = _user("h21b-bad", lambda c, rng, n: SearchResult(False, None, 1, stop_reason="bored"))
    with pytest.raises(ParameterError, match="stop_reason.*bored"):
        plan("MG-SU", planner=name, p_max="0.1", max_iterations=5, mode="endpoints", pool=200)


@pytest.mark.parametrize(("argv", "reason", "words"), [
    (["BL", "--p-max", "0.01"], "exhausted", "open list exhausted"),
    (["BL", "--p-max", "0.1", "--max-iterations", "200"], "iteration-limit",
     "iteration limit reached"),
])
def test_muexact_plan_says_why_it_stopped(argv: list[str], reason: str, words: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", *argv, *FAST]) == 1
    out = capsys.readouterr().out
    assert "NOT solved after" in out and f"iterations: {words}" in out
    assert main(["plan", *argv, *FAST, "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["stop_reason"] == reason and doc["solved"] is False
    assert (doc["iterations"] == doc["max_iterations"]) == (reason == "iteration-limit")


def test_a_path_not_certified_safe_is_warned_about(capsys: pytest.CaptureFixture[str]) -> None:
    # the z-test's path on HG-HU (seed 3) at p_max = 1/50: certified [0.0164, 0.0218]
    args = ["plan", "HG-HU", "--p-max", "0.02", "--test", "ztest", "--seed", "3",
            "--guarantee", "none", *FAST]
    assert main([*args, "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    lo, hi = Fraction(doc["p_coll"]["lower"]), Fraction(doc["p_coll"]["upper"])
    assert lo <= Fraction(1, 50) < hi  # the interval holds p_max: neither safe nor unsafe
    assert doc["certification"] == "undecided"
    assert not doc["certified_safe"] and not doc["certified_unsafe"]
    assert captured.err.count("\n") == 1 and "NOT certified safe" in captured.err
    assert main(args) == 0
    assert "NOT certified safe" in capsys.readouterr().err
    # a path certified safe gets no warning
    assert main(["plan", "MG-SU", "--p-max", "0.1", "--seed", "2", "--guarantee", "none",
                 *FAST, "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["certification"] == "safe" and captured.err == ""
