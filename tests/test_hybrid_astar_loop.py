"""Hybrid A*'s compiled loop against its Python loop: the same search, tree, answers and draws.

The Python loop (``loop="python"``) drives the checker through its public calls; the compiled one
(:mod:`muexact.planning.native.hybrid_astar_loop`) runs on the checker's arrays. Two checkers built
alike must end in the same state, node for node and draw for draw, also when the compiled loop has
to come back to Python at every turn (a budget of one pop, tiny draw blocks, a store that grows from
two rows) and when a goal gate refuses candidates.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from muexact.planning.check import checker as checker_mod
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.memo import NodeStore
from muexact.planning.check.worlds import WorldPool
from muexact.planning.native import hybrid_astar_loop
from muexact.planning.native.kernel_arrays import leaves as _leaves
from muexact.planning.planner_api import plan
from muexact.planning.planners.hybrid_astar import hybrid_astar, published_hybrid_astar
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table


def _checker(problem: str, seed: int, p_max: float, mode: str,
             gate: Callable[[list[Any]], bool] | None = None) -> ChanceConstraintChecker:
    rng = np.random.default_rng(seed)
    scene = builtin_scene(problem)
    return ChanceConstraintChecker(scene, WorldPool(scene, 400, rng), decision_table("sprt", p_max),
                                   rng=rng, mode=mode, goal_gate=gate)


def _state(c: ChanceConstraintChecker, res: Any) -> dict[str, Any]:
    """Everything a search leaves behind that a caller or a later call can see."""
    return {
        "result": (res.solved, res.iterations, res.interrupted,
                   c.path(res.goal) if res.goal is not None else None),
        "stop_reason": res.stop_reason,
        **c.snapshot(),
    }


def _both(make: Callable[[], ChanceConstraintChecker], iterations: int = 5000,
          rules: str = "muexact") -> tuple[dict[str, Any], dict[str, Any]]:
    a, b = make(), make()
    assert b.kernel_binding() is not None
    ra = hybrid_astar(a, iterations, rules=rules, loop="python")
    rb = hybrid_astar(b, iterations, rules=rules)
    return _state(a, ra), _state(b, rb)


@pytest.mark.parametrize("rules", ["muexact", "published"])
@pytest.mark.parametrize("problem", ["MG-SU", "HG-HU", "MG-HU", "BL"])
@pytest.mark.parametrize("mode", ["endpoints", "swept"])
def test_the_compiled_loop_grows_the_python_loop_s_tree(problem: str, mode: str,
                                                         rules: str) -> None:
    py, comp = _both(lambda: _checker(problem, 3, 0.1, mode), 1500, rules)
    assert py == comp
    assert py["stats"].tests > 50  # a real search, not an empty one


@pytest.mark.parametrize("rules", ["muexact", "published"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_issue_s_cell_hg_hu_at_0_01(seed: int, rules: str) -> None:
    py, comp = _both(lambda: _checker("HG-HU", seed, 0.01, "endpoints"), rules=rules)
    assert py == comp


@pytest.mark.parametrize("rules", ["muexact", "published"])
@pytest.mark.parametrize(("problem", "p_max", "iterations", "reason"), [
    ("MG-SU", 0.1, 5000, "goal"), ("MG-SU", 0.1, 30, "iteration-limit"),
    ("BL", 0.01, 5000, "exhausted"), ("HG-HU", 0.001, 5000, "exhausted")])
def test_both_loops_say_why_they_stopped(problem: str, p_max: float, iterations: int,
                                         reason: str, rules: str) -> None:
    py, comp = _both(lambda: _checker(problem, 3, p_max, "endpoints"), iterations, rules)
    assert py == comp and py["stop_reason"] == reason
    solved, its = py["result"][:2]
    assert solved == (reason == "goal")
    assert (its == iterations) == (reason == "iteration-limit")  # exhausted: before the cap


def test_the_published_rules_at_other_cell_sizes() -> None:
    """Heading bins that do not divide a full turn (the published rule's last bin is short)."""
    for theta in (1.0, math.pi / 3):
        a, b = _checker("MG-SU", 4, 0.1, "endpoints"), _checker("MG-SU", 4, 0.1, "endpoints")
        ra = published_hybrid_astar(a, 600, 0.3, theta, loop="python")
        rb = published_hybrid_astar(b, 600, 0.3, theta)
        assert _state(a, ra) == _state(b, rb)


def test_every_return_to_python_resumes_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """One pop per call, 300-draw blocks, a store of two rows: every status is met many times."""
    monkeypatch.setattr(hybrid_astar_loop, "POP_BUDGET", 1)
    monkeypatch.setattr(checker_mod, "DRAW_BLOCK", 300)
    monkeypatch.setattr(checker_mod, "NodeStore",
                        lambda size, fp, nmax: NodeStore(size, fp, nmax, cap=2))
    calls = [0]
    original = hybrid_astar_loop._search

    def counted(*args: Any) -> int:
        calls[0] += 1
        return original(*args)

    monkeypatch.setattr(hybrid_astar_loop, "_search", counted)
    for problem, mode, rules in (("MG-SU", "endpoints", "muexact"), ("HG-HU", "swept", "muexact"),
                                 ("HG-HU", "endpoints", "published")):
        calls[0] = 0
        py, comp = _both(lambda p=problem, m=mode: _checker(p, 5, 0.1, m), 400, rules)
        assert py == comp
        assert calls[0] > py["result"][1]  # at least one call per iteration


@pytest.mark.parametrize("rules", ["muexact", "published"])
def test_a_refusing_gate_reopens_the_cell_in_both_loops(rules: str) -> None:
    """A gate refusing the first three goal candidates: the search goes on, identically."""
    def make() -> ChanceConstraintChecker:
        asked: list[int] = []

        def gate(path: list[Any]) -> bool:
            asked.append(len(path))
            return len(asked) > 3

        return _checker("MG-SU", 2, 0.1, "endpoints", gate)

    py, comp = _both(make, rules=rules)
    assert py == comp
    assert py["stats"].refused_goal == 3 and py["result"][0]


def test_plans_agree_with_the_certified_guarantee() -> None:
    fields = ("solved", "iterations", "poses", "cost", "p_coll", "checks", "memo_misses",
              "tests", "samples", "gate_tries")
    for problem, planner in (("HG-HU", "hybrid-astar"), ("MG-SU", "hybrid-astar"),
                             ("HG-HU", "hybrid-astar-published")):
        runs = [plan(problem, planner=planner, p_max="0.05", seed=4, mode="endpoints",
                     guarantee="certified", planner_options={"loop": loop}).to_json()
                for loop in ("python", "compiled")]
        assert {f: runs[0][f] for f in fields} == {f: runs[1][f] for f in fields}


def test_a_grid_too_large_falls_back_to_the_python_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(hybrid_astar_loop, "MAX_GRID", 1)

    def refuse(*args: Any) -> int:
        raise AssertionError("the compiled loop ran")

    monkeypatch.setattr(hybrid_astar_loop, "_search", refuse)
    py, comp = _both(lambda: _checker("BL", 0, 0.25, "endpoints"), 300)
    assert py == comp


def test_no_binding_where_the_python_calls_must_run() -> None:
    c = _checker("BL", 0, 0.25, "endpoints")
    assert c.kernel_binding() is not None
    c.extend_many = c.extend_many  # type: ignore[method-assign]
    assert c.kernel_binding() is None  # an instance's own extend_many wants calling

    class Logged(ChanceConstraintChecker):
        def successors(self, node: Any) -> Any:
            return super().successors(node)

    rng = np.random.default_rng(0)
    scene = builtin_scene("BL")
    sub = Logged(scene, WorldPool(scene, 50, rng), decision_table("sprt", 0.25), rng=rng)
    assert sub.kernel_binding() is None
    ref = ChanceConstraintChecker(scene, WorldPool(scene, 50, rng), decision_table("sprt", 0.25),
                                  rng=rng, engine="python")
    assert ref.kernel_binding() is None


def test_the_warm_up_compiles_the_signature_a_search_uses() -> None:
    """One signature after the warm-up and real searches in both modes (else the warm-up's
    argument types are off, and the ahead-of-time build would refuse two signatures)."""
    hybrid_astar_loop.warm_up()
    for mode in ("endpoints", "swept"):
        hybrid_astar(_checker("BL", 1, 0.25, mode), 50)
    signatures = getattr(hybrid_astar_loop._search, "nopython_signatures", None)
    assert signatures is not None and len(signatures) == 1  # MUEXACT_AOT=0 in the tests


def test_the_warm_up_call_reads_and_writes_nothing() -> None:
    """The warm-up's one-element arrays are not a tree: the loop must return before using them
    (an out-of-bounds write there once crashed a sweep's workers)."""
    args = hybrid_astar_loop.warm_up_args()
    before = copy.deepcopy(args)
    assert hybrid_astar_loop._search(*args) == hybrid_astar_loop._FAIL
    assert all(np.array_equal(a, b) for a, b in zip(_leaves(args), _leaves(before), strict=True))


def test_a_search_after_other_calls_starts_from_the_checker_s_counters() -> None:
    """The binding loads the checker's counters, not zeros: ``hit_set`` counts checks and memo
    misses before the search, and both loops end alike."""
    a, b = _checker("HG-HU", 6, 0.1, "endpoints"), _checker("HG-HU", 6, 0.1, "endpoints")
    for c in (a, b):
        c.hit_set(c.root)
    assert b.stats().checks > 0 and b.kernel_binding() is not None
    ra, rb = hybrid_astar(a, 300, loop="python"), hybrid_astar(b, 300)
    assert _state(a, ra) == _state(b, rb)


@pytest.mark.parametrize("planner", ["hybrid-astar", "rrt"])
def test_a_second_search_on_the_same_checker_asks_no_pair_twice(planner: str) -> None:
    """A compiled loop does not consult earlier answers, so a checker that has given some
    offers no binding: a second search (the first stopped by its cap) asks each (node,
    primitive) pair once, as the Python loop does (it once re-tested 185 pairs)."""
    from muexact.planning.registry import get_planner

    search = get_planner(planner).search
    a, b = _checker("HG-HU", 6, 0.1, "endpoints"), _checker("HG-HU", 6, 0.1, "endpoints")
    for n in (40, 400):
        ra = search(a, np.random.default_rng(n), n, loop="python")  # type: ignore[call-arg]
        rb = search(b, np.random.default_rng(n), n)
        assert _state(a, ra) == _state(b, rb)
    assert b.kernel_binding() is None and b.stats().repeats > 0
