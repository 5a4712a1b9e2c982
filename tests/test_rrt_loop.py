"""The RRT's compiled loop against its Python loop: the same tree, answers, draws and targets.

The Python loop (``loop="python"``) drives the checker through its public calls; the compiled
one (:mod:`muexact.planning.native.rrt_loop`) runs on the checker's arrays. Two checkers and two
planner generators built alike must end in the same state, node for node and draw for draw,
also when the compiled loop comes back to Python at every turn (one iteration per call, small
blocks of targets and of world draws, a store that grows from two rows) and when a goal gate
refuses candidates.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from muexact import interrupt
from muexact.planning.check import checker as checker_mod
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.memo import NodeStore
from muexact.planning.check.worlds import WorldPool
from muexact.planning.native import rrt_loop
from muexact.planning.native.kernel_arrays import leaves as _leaves
from muexact.planning.planner_api import plan
from muexact.planning.planners.rrt import rrt
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table


def _checker(problem: str, seed: int, p_max: float, mode: str,
             gate: Callable[[list[Any]], bool] | None = None) -> ChanceConstraintChecker:
    rng = np.random.default_rng(seed)
    scene = builtin_scene(problem)
    return ChanceConstraintChecker(scene, WorldPool(scene, 400, rng), decision_table("sprt", p_max),
                                   rng=rng, mode=mode, goal_gate=gate)


def _state(c: ChanceConstraintChecker, res: Any, g: np.random.Generator) -> dict[str, Any]:
    """Everything a search leaves behind that a caller or a later call can see."""
    return {
        "result": (res.solved, res.iterations, res.interrupted,
                   c.path(res.goal) if res.goal is not None else None),
        "stop_reason": res.stop_reason,
        **c.snapshot(),
        "planner_rng": g.bit_generator.state,
    }


def _both(make: Callable[[], ChanceConstraintChecker], iterations: int = 5000,
          **options: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    a, b = make(), make()
    assert b.kernel_binding() is not None
    ga, gb = np.random.default_rng(77), np.random.default_rng(77)
    ra = rrt(a, ga, iterations, loop="python", **options)
    rb = rrt(b, gb, iterations, **options)
    return _state(a, ra, ga), _state(b, rb, gb)


@pytest.mark.parametrize("problem", ["MG-SU", "HG-HU", "MG-HU", "BL"])
@pytest.mark.parametrize("mode", ["endpoints", "swept"])
def test_the_compiled_loop_grows_the_python_loop_s_tree(problem: str, mode: str) -> None:
    py, comp = _both(lambda: _checker(problem, 3, 0.1, mode), 2500)
    assert py == comp
    assert py["stats"].tests > 50


@pytest.mark.parametrize("options", [{"prune": True}, {"metric": False},
                                     {"goal_bias": 0.0}, {"goal_bias": 1.0}])
def test_the_options_the_compiled_loop_takes(options: dict[str, Any]) -> None:
    py, comp = _both(lambda: _checker("MG-SU", 1, 0.1, "endpoints"), 1500, **options)
    assert py == comp


@pytest.mark.parametrize(("problem", "p_max", "iterations", "options", "reason"), [
    ("MG-SU", 0.1, 5000, {}, "goal"), ("MG-SU", 0.1, 40, {}, "iteration-limit"),
    ("BL", 0.005, 5000, {"prune": True}, "exhausted")])
def test_both_loops_say_why_they_stopped(problem: str, p_max: float, iterations: int,
                                         options: dict[str, Any], reason: str) -> None:
    py, comp = _both(lambda: _checker(problem, 3, p_max, "endpoints"), iterations, **options)
    assert py == comp and py["stop_reason"] == reason
    solved, its = py["result"][:2]
    assert solved == (reason == "goal")
    assert (its == iterations) == (reason == "iteration-limit")


def test_every_return_to_python_resumes_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """One iteration per call, 7 targets and 300 world draws a block, a store of two rows."""
    monkeypatch.setattr(rrt_loop, "ITERATION_BUDGET", 1)
    monkeypatch.setattr(rrt_loop, "TARGET_BLOCK", 7)
    monkeypatch.setattr(checker_mod, "DRAW_BLOCK", 300)
    monkeypatch.setattr(checker_mod, "NodeStore",
                        lambda size, fp, nmax: NodeStore(size, fp, nmax, cap=2))
    for problem, mode in (("MG-SU", "endpoints"), ("HG-HU", "swept")):
        a, b = _checker(problem, 5, 0.1, mode), _checker(problem, 5, 0.1, mode)
        ga, gb = np.random.default_rng(3), np.random.default_rng(3)
        # the Python loop draws its targets in blocks of 4096: the stream is the same
        # uniforms in the same order, so the trees agree (the generator's state need not)
        ra = rrt(a, ga, 600, loop="python")
        rb = rrt(b, gb, 600)
        pa, pb = _state(a, ra, ga), _state(b, rb, gb)
        pa.pop("planner_rng")
        pb.pop("planner_rng")
        assert pa == pb


def test_a_refusing_gate_keeps_the_candidate_out_of_both_trees() -> None:
    def make() -> ChanceConstraintChecker:
        asked: list[int] = []

        def gate(path: list[Any]) -> bool:
            asked.append(len(path))
            return len(asked) > 2

        return _checker("MG-SU", 2, 0.1, "endpoints", gate)

    py, comp = _both(make)
    assert py == comp
    assert py["stats"].refused_goal == 2 and py["result"][0]


def test_plans_agree_with_the_certified_guarantee() -> None:
    fields = ("solved", "iterations", "poses", "cost", "p_coll", "checks", "memo_misses",
              "tests", "samples", "gate_tries")
    for problem in ("HG-HU", "BL"):
        runs = [plan(problem, planner="rrt", p_max="0.1", seed=6, mode="swept",
                     guarantee="certified", planner_options={"loop": loop}).to_json()
                for loop in ("python", "compiled")]
        assert {f: runs[0][f] for f in fields} == {f: runs[1][f] for f in fields}


def test_the_python_loop_runs_where_the_compiled_one_cannot() -> None:
    """Asked pairs again (``untried=False``), the published expansions, the reference engine."""
    def refuse(*args: Any) -> int:
        raise AssertionError("the compiled loop ran")

    original = rrt_loop._rrt_search
    rrt_loop._rrt_search = refuse
    try:
        for options in ({"untried": False}, {"expand": "all"}, {"expand": "published"}):
            rrt(_checker("BL", 0, 0.25, "endpoints"), np.random.default_rng(0), 200, **options)
    finally:
        rrt_loop._rrt_search = original


def test_a_request_stops_the_compiled_loop_at_its_next_return(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(rrt_loop, "ITERATION_BUDGET", 5)
    original = rrt_loop._rrt_search
    calls = [0]

    def search(*args: Any) -> int:
        calls[0] += 1
        if calls[0] == 10:
            interrupt.request()
        return original(*args)

    monkeypatch.setattr(rrt_loop, "_rrt_search", search)
    interrupt.clear()
    try:
        with interrupt.deferred():
            res = rrt(_checker("MG-SU", 0, 0.1, "endpoints"), np.random.default_rng(1), 100_000)
    finally:
        interrupt.clear()
    assert res.interrupted and not res.solved and calls[0] == 10
    assert res.stop_reason == "interrupted"
    assert 0 < res.iterations <= 50


def test_the_warm_up_compiles_the_signature_a_search_uses() -> None:
    rrt_loop.warm_up()
    for mode in ("endpoints", "swept"):
        rrt(_checker("BL", 1, 0.25, mode), np.random.default_rng(0), 50)
    signatures = getattr(rrt_loop._rrt_search, "nopython_signatures", None)
    assert signatures is not None and len(signatures) == 1  # MUEXACT_AOT=0 in the tests


def test_the_warm_up_call_reads_and_writes_nothing() -> None:
    args = rrt_loop.warm_up_args()
    before = copy.deepcopy(args)
    assert rrt_loop._rrt_search(*args) == rrt_loop._DONE_TARGETS
    assert all(np.array_equal(a, b) for a, b in zip(_leaves(args), _leaves(before), strict=True))
