"""The sped-up compiled test gives the same whole results as the plain-Python engine (issue 15).

``kernels.test_batch`` was made cheaper (the broad phase written out in the tree walk instead of
a call, a branch-free walk up, the kernel's arguments cached between calls, end poses kept as
Python floats). The oracle is ``engine="python"``: :func:`muexact.planning.check.memo.python_test`
walks the tree with numpy and asks :meth:`WorldPool.collides` (``kernels.collide_worlds``, its
own loops and grid), so it runs none of the changed code. Equal plans for the same seed (the
tree, the path's poses, every count, iterations, the estimated ``p_coll``) on all four built-in
problems, both planners and both modes, show that no answer and no count changed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from muexact.planning.planner_api import PlanResult, plan

PROBLEMS = ("BL", "MG-SU", "MG-HU", "HG-HU")
PLANNERS = ("rrt", "hybrid-astar")
MODES = ("endpoints", "swept")
#: wall-clock fields: the only ones allowed to differ
TIMES = ("time_s", "setup_s", "certify_s", "gate_s")


def _whole(r: PlanResult) -> dict[str, Any]:
    """Everything a plan reports except its times, plus its search tree."""
    out = {k: v for k, v in r.to_json().items() if k not in TIMES}
    assert r.tree is not None
    out["tree"] = (r.tree.poses.tolist(), r.tree.parents.tolist(), r.tree.primitives.tolist())
    return out


def _both(problem: str, planner: str, mode: str, seed: int, **kw: Any) -> list[dict[str, Any]]:
    return [_whole(plan(problem, planner=planner, seed=seed, mode=mode, guarantee="none",
                        engine=engine, **kw))
            for engine in ("compiled", "python")]


# small runs (the Python engine is 10-20 times slower): a few hundred tests each
QUICK = {"rrt": dict(p_max="0.25", pool=100, max_iterations=300, mc_samples=200),
         "hybrid-astar": dict(p_max="0.25", pool=60, max_iterations=40, mc_samples=200)}


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("problem", PROBLEMS)
def test_compiled_equals_python_engine(problem: str, planner: str, mode: str) -> None:
    compiled, python = _both(problem, planner, mode, seed=1, **QUICK[planner])
    assert compiled["checks"] > 0 and compiled["tests"] > 0
    assert compiled == python


@pytest.mark.parametrize("mode", MODES)
def test_solved_paths_and_p_coll_agree(mode: str) -> None:
    """Cases that reach the goal: the same poses and the same estimated p_coll."""
    for problem, seed in (("MG-SU", 1), ("HG-HU", 0)):
        compiled, python = _both(problem, "rrt", mode, seed=seed, **QUICK["rrt"])
        assert compiled["solved"] and compiled["p_coll"] is not None
        assert len(compiled["poses"]) > 2
        assert compiled == python


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("problem", PROBLEMS)
def test_compiled_equals_python_engine_paper_sizes(problem: str, planner: str,
                                                   mode: str) -> None:
    """Three seeds at the paper's pool size and a tighter bound."""
    for seed in range(3):
        compiled, python = _both(problem, planner, mode, seed=seed, p_max="0.1", pool=1000,
                                 max_iterations=600 if planner == "rrt" else 150,
                                 mc_samples=500)
        assert compiled["checks"] > 0
        assert compiled == python


def test_child_poses_are_the_successor_rows() -> None:
    """A child's pose is its parent's successor row, float for float (the checker now reads
    it from a cached list instead of converting the array's entries one by one)."""
    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.planners.hybrid_astar import hybrid_astar
    from muexact.planning.scenes.sceneio import builtin_scene
    from muexact.sequential import decision_table

    scene = builtin_scene("MG-HU")
    rng = np.random.default_rng(4)
    c = ChanceConstraintChecker(scene, WorldPool(scene, 100, rng), decision_table("sprt", 0.25),
                                rng=rng, mode="swept")
    hybrid_astar(c, 30)
    assert len(c.nodes) > 20
    for n in c.nodes[1:]:
        row = c.successors(c.nodes[n.parent])[n.primitive]
        assert n.pose == (float(row[0]), float(row[1]), float(row[2]))
        assert all(type(v) is float for v in n.pose)
