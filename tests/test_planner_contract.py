"""The planner contract: the protocol is all the built-in planners use; the registry runs any."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import numpy as np
import pytest

from muexact.cli import main
from muexact.errors import ParameterError
from muexact.planning import plan, register_planner
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.contract import (
    COMPILED_CHECKER_MEMBERS,
    PLANNER_CHECKER_MEMBERS,
    CompiledChecker,
    PlannerChecker,
    SearchResult,
)
from muexact.planning.native import hybrid_astar_loop, rrt_loop
from muexact.planning.registry import PLANNERS, get_planner, planner_names
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.sequential import decision_table


class OnlyTheProtocol:
    """A checker seen through :class:`PlannerChecker` alone: any other member is an error."""

    def __init__(self, checker: ChanceConstraintChecker) -> None:
        object.__setattr__(self, "_inner", checker)

    def __getattr__(self, name: str) -> Any:
        if name not in PLANNER_CHECKER_MEMBERS:
            raise AssertionError(f"a planner used checker.{name}, outside the contract")
        return getattr(object.__getattribute__(self, "_inner"), name)


def _checker(seed: int = 4) -> ChanceConstraintChecker:
    scene = builtin_scene("MG-SU")
    rng = np.random.default_rng(seed)
    return ChanceConstraintChecker(scene, WorldPool(scene, 300, rng),
                                   decision_table("sprt", 0.1), rng=rng, mode="endpoints")


def test_protocol_lists_its_members() -> None:
    members = {n for n in vars(PlannerChecker) if not n.startswith("_")}
    assert members == set(PLANNER_CHECKER_MEMBERS)
    assert all(hasattr(_checker(), n) for n in PLANNER_CHECKER_MEMBERS)


@pytest.mark.parametrize("name", PLANNERS)
def test_builtin_planners_use_only_the_protocol(name: str) -> None:
    search = get_planner(name).search
    free, bare = _checker(), _checker()
    a = search(free, np.random.default_rng(1), 150)
    b = search(OnlyTheProtocol(bare), np.random.default_rng(1), 150)  # type: ignore[arg-type]
    assert isinstance(b, SearchResult) and b.iterations > 0
    assert (a.solved, a.iterations, a.goal) == (b.solved, b.iterations, b.goal)
    assert [(n.parent, n.primitive) for n in free.nodes] == \
        [(n.parent, n.primitive) for n in bare.nodes]


def test_a_user_planner_joins_in_one_line() -> None:
    calls: list[tuple[Any, int]] = []

    def straight_on(checker: PlannerChecker, rng: np.random.Generator, n: int) -> SearchResult:
        calls.append((rng, n))
        node = checker.root
        for it in range(1, n + 1):
            child = checker.extend(node, 0)  # primitive 0 drives straight ahead
            if child is None:
                return SearchResult(False, None, it)
            node = child
            if checker.in_goal(node.pose):
                return SearchResult(True, node, it)
        return SearchResult(False, None, n)

    register_planner("test-straight-on", straight_on)
    assert "test-straight-on" in planner_names()
    r = plan("MG-SU", planner="test-straight-on", p_max="0.1", mode="endpoints", seed=0,
             max_iterations=40, certify=False)
    assert len(calls) == 1 and isinstance(calls[0][0], np.random.Generator)
    assert calls[0][1] == 40
    assert r.planner == "test-straight-on"
    # every accepted node is the previous one driven straight on: one chain of primitive 0
    assert r.tree is not None and r.nodes == len(r.tree) >= 2
    assert r.tree.parents.tolist() == list(range(-1, r.nodes - 1))
    assert set(r.tree.primitives.tolist()[1:]) == {0}


def test_greedy_through_plan_matches_the_function() -> None:
    from muexact.planning.planners.examples_greedy import greedy_best_first

    r = plan("MG-SU", planner="greedy", p_max="0.1", mode="endpoints", seed=3, certify=False)
    assert r.solved and r.planner == "greedy"
    c = _checker(0)
    assert greedy_best_first(c).solved  # the docs' own call still works


def test_greedy_through_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["plan", "MG-SU", "--p-max", "0.1", "--mode", "endpoints", "--planner", "greedy",
               "--seed", "1", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["solved"] is True and doc["planner"] == "greedy"
    assert doc["p_coll"]["lower"] <= doc["p_coll"]["upper"]


def test_unknown_and_taken_names() -> None:
    with pytest.raises(ParameterError, match="greedy"):  # the message lists the choices
        plan("MG-SU", planner="no-such-planner", p_max="0.1")
    with pytest.raises(ParameterError, match="taken"):
        register_planner("rrt", lambda c, rng, n: SearchResult(False, None, 0))
    with pytest.raises(ParameterError):
        register_planner("", lambda c, rng, n: SearchResult(False, None, 0))


def test_plan_help_lists_greedy_without_numpy() -> None:
    code = ("import sys, contextlib, io\n"
            "from muexact.cli import main\n"
            "buf = io.StringIO()\n"
            "with contextlib.redirect_stdout(buf):\n"
            "    try:\n"
            "        main(['plan', '--help'])\n"
            "    except SystemExit:\n"
            "        pass\n"
            "assert 'greedy' in buf.getvalue(), buf.getvalue()\n"
            "heavy = [m for m in ('numpy', 'numba') if m in sys.modules]\n"
            "assert not heavy, heavy\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


class ThroughBothContracts:
    """A checker seen through :class:`PlannerChecker` and :class:`CompiledChecker` alone, by
    delegation: not a ChanceConstraintChecker, yet its class offers the compiled contract."""

    def __init__(self, checker: ChanceConstraintChecker) -> None:
        object.__setattr__(self, "_inner", checker)

    def __getattr__(self, name: str) -> Any:
        if name not in PLANNER_CHECKER_MEMBERS + COMPILED_CHECKER_MEMBERS:
            raise AssertionError(f"a planner used checker.{name}, outside the contracts")
        return getattr(object.__getattribute__(self, "_inner"), name)


for _name in COMPILED_CHECKER_MEMBERS:  # the class offers them (the binding asks the class)
    setattr(ThroughBothContracts, _name,
            (lambda n: lambda self, *a: getattr(self._inner, n)(*a))(_name))


def test_compiled_protocol_lists_its_members() -> None:
    members = {n for n in vars(CompiledChecker) if not n.startswith("_")}
    assert members == set(COMPILED_CHECKER_MEMBERS)
    assert issubclass(ChanceConstraintChecker, CompiledChecker)
    assert not issubclass(OnlyTheProtocol, CompiledChecker)


@pytest.mark.parametrize(("name", "loop"), [("rrt", rrt_loop), ("hybrid-astar", hybrid_astar_loop),
                                            ("hybrid-astar-published", hybrid_astar_loop)])
def test_the_compiled_loops_run_on_the_protocol_not_on_our_class(
        name: str, loop: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """A stand-in offering the two contracts gets the compiled loop (the planners test the
    protocol, not the class) and the same search as our checker through the Python loop."""
    kernel = "_rrt_search" if loop is rrt_loop else "_search"
    calls = [0]
    original = getattr(loop, kernel)

    def counted(*args: Any) -> int:
        calls[0] += 1
        return original(*args)

    monkeypatch.setattr(loop, kernel, counted)
    search = get_planner(name).search
    ref, wrapped = _checker(), _checker()
    a = search(ref, np.random.default_rng(1), 150, loop="python")  # type: ignore[call-arg]
    assert calls[0] == 0
    b = search(ThroughBothContracts(wrapped), np.random.default_rng(1), 150)  # type: ignore[arg-type]
    assert calls[0] > 0
    assert (a.solved, a.iterations, a.goal) == (b.solved, b.iterations, b.goal)
    assert ref.snapshot() == wrapped.snapshot()


def test_the_planner_lists_agree_with_the_records() -> None:
    """One record per built-in planner: every list of planners elsewhere is that list."""
    from muexact.experiments.table1 import tables as table1
    from muexact.experiments.table1.names import SWEEP_PLANNERS
    from muexact.planning.native import jitcache
    from muexact.planning.registry import BUILTIN_PLANNERS, sweep_planners

    names = [b.name for b in BUILTIN_PLANNERS]
    assert list(PLANNERS) == names and len(set(names)) == len(names)
    assert set(names) >= {"rrt", "hybrid-astar", "greedy", "hybrid-astar-published",
                          "hybrid-astar-labels"}
    assert SWEEP_PLANNERS == sweep_planners() == tuple(table1.PLANNER_SPELLING)
    for b in BUILTIN_PLANNERS:
        entry = get_planner(b.name)
        assert entry.options == b.options and (entry.warm_up is None) == (not b.warm_up)
        assert jitcache.PLANNER_KERNELS.get(b.name, ()) == b.kernels
        assert set(b.kernels) <= set(jitcache.ALL_KERNELS)
        for option, _field in b.sweep_options:
            assert option in b.options
        for warm in b.warm_plans:  # the build's plans pass only options the planner takes
            assert set(warm) <= set(b.options)
        if b.kernels:  # a planner with kernels of its own has a plan in the build's warm-up
            assert b.warm_plans or any(o.kernels == b.kernels and o.warm_plans
                                       for o in BUILTIN_PLANNERS), b.name
