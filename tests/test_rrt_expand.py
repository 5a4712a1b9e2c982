"""The RRT's ``expand="all"`` against an independent reference written from the published code.

The reference below follows the paper's ``rrt_search`` as it reads (each tree entry caches the
passing children of its own expansion, repeats of a node are separate entries expanded on their
own), written against the planner contract only, in plain numpy. The built-in planner shares
one cache per node and never re-asks the checker; the checker answers a repeated ask with its
first answer, so both must make the same tree, path and counts from the same seed.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.errors import ParameterError
from muexact.planning.contract import Node, PlannerChecker, SearchResult
from muexact.planning.planner_api import plan
from muexact.planning.planners.rrt import nearest_entry
from muexact.planning.registry import register_planner

GOAL_BIAS = 0.3


def _closest(poses: np.ndarray, qx: float, qy: float, qt: float) -> int:
    """The published nearest rule: 0.5 d^2 / max d^2 + 0.5 (1 - cos)^2 / max (1 - cos)^2, the
    first candidate if either maximum is below 1e-5."""
    d = (poses[:, 0] - qx) ** 2 + (poses[:, 1] - qy) ** 2
    a = (1.0 - np.cos(poses[:, 2] - qt)) ** 2
    if d.max() < 1e-5 or a.max() < 1e-5:
        return 0
    return int(np.argmin(0.5 * d / d.max() + 0.5 * a / a.max()))


def reference_expand_all(checker: PlannerChecker, rng: np.random.Generator,
                         max_iterations: int, retest: bool = False) -> SearchResult:
    """The published expansion, entry by entry (targets: four uniforms per iteration).

    ``retest``: as the published code, an entry repeating a node expanded before has the
    node's primitives tested again (the checker told to forget its answers first).
    """
    x0, y0, x1, y1 = checker.region
    gx, gy, gt = checker.goal_centre
    root = checker.root
    if checker.goal_reached(root):
        return SearchResult(True, root, 0)
    everything = range(checker.n_primitives)
    tree: list[Node] = [root]
    poses = np.empty((max_iterations + 1, 3))
    poses[0] = root.pose
    actions: list[list[Node] | None] = [None]  # None: this entry was never expanded
    refused: set[int] = set()  # goal candidates the checker's gate turned down
    for it in range(1, max_iterations + 1):
        r = rng.random(4)
        if r[0] < GOAL_BIAS:
            qx, qy, qt = gx, gy, gt
        else:
            qx, qy = x0 + (x1 - x0) * r[1], y0 + (y1 - y0) * r[2]
            qt = -math.pi + 2.0 * math.pi * r[3]
        live = [i for i, a in enumerate(actions) if a is None or a]
        if not live:
            return SearchResult(False, None, it)
        i = live[_closest(poses[live], qx, qy, qt)]
        if actions[i] is None:
            if retest and any(a is not None and tree[e].index == tree[i].index
                              for e, a in enumerate(actions) if e != i):
                checker.retest(tree[i])  # type: ignore[attr-defined]
            actions[i] = [c for c in checker.extend_many(tree[i], everything)
                          if c is not None and c.index not in refused]
        kids = actions[i]
        if not kids:
            continue
        new = kids[_closest(np.array([c.pose for c in kids]), qx, qy, qt)]
        if checker.goal_reached(new):
            return SearchResult(True, new, it)
        if checker.in_goal(new.pose):  # refused: out of every entry's children
            refused.add(new.index)
            for a in actions:
                if a is not None and new in a:
                    a.remove(new)
            continue
        poses[len(tree)] = new.pose
        tree.append(new)
        actions.append(None)
    return SearchResult(False, None, max_iterations)


register_planner("test-reference-expand-all", reference_expand_all, replace=True)
register_planner("test-reference-published",
                 lambda c, rng, n: reference_expand_all(c, rng, n, retest=True), replace=True)


coord = st.floats(-10, 10, allow_nan=False)
angle = st.floats(-4, 4, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coord, coord, angle), min_size=1, max_size=12),
       st.tuples(coord, coord, angle), st.booleans())
def test_nearest_entry_is_the_published_rule(entries, target, aligned) -> None:
    poses = np.array(entries, dtype=float)
    if aligned:  # every heading the target's: the maximum of the heading term is 0 (< 1e-5)
        poses[:, 2] = target[2]
    got = nearest_entry(poses[:, 0], poses[:, 1], poses[:, 2], *target)
    want = _closest(poses, *target)
    if got != want:  # only a float tie may differ: the two scores are then equal to 1e-12
        d = (poses[:, 0] - target[0]) ** 2 + (poses[:, 1] - target[1]) ** 2
        a = (1.0 - np.cos(poses[:, 2] - target[2])) ** 2
        score = 0.5 * d / d.max() + 0.5 * a / a.max()
        assert abs(score[got] - score[want]) < 1e-12
    if aligned:
        assert got == 0


def _same(a, b) -> None:
    assert (a.solved, a.iterations, a.poses) == (b.solved, b.iterations, b.poses)
    assert (a.checks, a.memo_misses, a.tests, a.samples, a.nodes) == \
        (b.checks, b.memo_misses, b.tests, b.samples, b.nodes)
    assert np.array_equal(a.tree.poses, b.tree.poses)
    assert np.array_equal(a.tree.parents, b.tree.parents)
    assert a.gate_tries == b.gate_tries


@pytest.mark.parametrize(("problem", "p_max", "seed", "mode", "guarantee"), [
    ("MG-SU", "0.1", 0, "endpoints", "none"),
    ("MG-HU", "0.25", 1, "endpoints", "none"),
    ("MG-SU", "0.01", 2, "endpoints", "certified"),  # goal candidates refused by the gate
    ("HG-HU", "0.1", 3, "swept", "none"),
])
@pytest.mark.parametrize("expand", ["all", "published"])
def test_expand_all_matches_the_reference(problem: str, p_max: str, seed: int, mode: str,
                                          guarantee: str, expand: str) -> None:
    kw = dict(test="sprt", p_max=p_max, seed=seed, pool=200, max_iterations=1500, mode=mode,
              guarantee=guarantee, certify=False, mc_samples=200)
    ours = plan(problem, planner="rrt", planner_options={"expand": expand}, **kw)
    reference = "test-reference-expand-all" if expand == "all" else "test-reference-published"
    ref = plan(problem, planner=reference, **kw)
    _same(ours, ref)
    if expand == "all":
        assert ours.gate_tries >= 2 if guarantee == "certified" else ours.solved
    assert ours.planner_options == {"expand": expand} and ref.planner_options == {}
    if expand == "published":  # the re-tests change the search: more tests than "all"
        plain = plan(problem, planner="rrt", planner_options={"expand": "all"}, **kw)
        assert ours.tests > plain.tests
    one = plan(problem, planner="rrt", **kw)
    # a different search: the nine-at-once expansion tests more of each node
    assert (one.tests, one.poses) != (ours.tests, ours.poses)


class _Spy:
    """The contract's members of a checker, recording every ask."""

    def __init__(self, checker: PlannerChecker) -> None:
        self._c = checker
        self.asked: list[tuple[int, tuple[int, ...]]] = []
        for name in ("root", "region", "goal_centre", "n_primitives", "step_cost"):
            setattr(self, name, getattr(checker, name))

    def successors(self, node: Node) -> np.ndarray:
        return self._c.successors(node)

    def extend(self, node: Node, k: int) -> Node | None:
        self.asked.append((node.index, (k,)))
        return self._c.extend(node, k)

    def extend_many(self, node: Node, ks) -> list:
        ks = tuple(ks)
        self.asked.append((node.index, ks))
        return self._c.extend_many(node, ks)

    def goal_reached(self, node: Node) -> bool:
        return self._c.goal_reached(node)

    def in_goal(self, pose) -> bool:
        return self._c.in_goal(pose)


def test_expand_all_asks_all_primitives_of_a_node_once() -> None:
    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.planners.rrt import rrt
    from muexact.planning.scenes.sceneio import builtin_scene
    from muexact.sequential import decision_table

    scene = builtin_scene("MG-SU")
    rng = np.random.default_rng(7)
    spy = _Spy(ChanceConstraintChecker(scene, WorldPool(scene, 200, rng),
                                       decision_table("sprt", "0.25"), rng=rng,
                                       mode="endpoints"))
    r = rrt(spy, np.random.default_rng(8), 3000, expand="all")
    assert r.solved
    everything = tuple(range(spy.n_primitives))
    assert spy.asked and all(ks == everything for _, ks in spy.asked)
    asked = [i for i, _ in spy.asked]
    assert len(asked) == len(set(asked))  # never the same node twice
    # the goal's ancestors were each expanded (the root first)
    path = []
    i = r.goal.parent
    while i >= 0:
        path.append(i)
        i = spy._c.nodes[i].parent
    assert asked[0] == spy.root.index and set(path) <= set(asked)


def test_one_is_the_default() -> None:
    kw = dict(p_max="0.1", seed=2, pool=200, mode="endpoints", guarantee="none", certify=False)
    a = plan("HG-HU", planner="rrt", **kw)
    b = plan("HG-HU", planner="rrt", planner_options={"expand": "one"}, **kw)
    _same(a, b)


def test_bad_options_are_refused() -> None:
    kw = dict(p_max="0.1", pool=50, mode="endpoints", guarantee="none", max_iterations=5)
    with pytest.raises(ParameterError, match="expand"):
        plan("MG-SU", planner="rrt", planner_options={"expand": "some"}, **kw)
    with pytest.raises(ParameterError, match="has no option 'expand'"):
        plan("MG-SU", planner="hybrid-astar", planner_options={"expand": "all"}, **kw)
    with pytest.raises(ParameterError, match="mapping"):
        plan("MG-SU", planner="rrt", planner_options=["all"], **kw)


@pytest.mark.parametrize("argv", [
    ["plan", "MG-SU", "--planner", "hybrid-astar", "--rrt-expand", "all"],
    ["plan", "MG-SU", "--rrt-expand", "every"],
    ["bench", "table1", "--out", "never-made", "--rrt-expand", "every"],
])
def test_cli_option_errors_are_one_line_exit_2(argv: list[str], tmp_path) -> None:
    p = subprocess.run([sys.executable, "-m", "muexact", *argv], capture_output=True, text=True,
                       cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "--rrt-expand" in p.stderr
    assert not (tmp_path / "never-made").exists()


def test_a_retest_makes_new_children_but_no_second_gate_try() -> None:
    import dataclasses

    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.sceneio import builtin_scene
    from muexact.sequential import decision_table

    base = builtin_scene("BL")  # every pose of the region is in this goal box
    scene = dataclasses.replace(base, goal_box=((base.region[0], base.region[2]),
                                                (base.region[1], base.region[3])))
    asked: list[int] = []

    def refuse(path: list) -> bool:
        asked.append(len(path))
        return False

    rng = np.random.default_rng(5)
    checker = ChanceConstraintChecker(scene, WorldPool(scene, 100, rng),
                                      decision_table("sprt", "0.25"), rng=rng,
                                      mode="endpoints", goal_gate=refuse)
    everything = range(checker.n_primitives)
    first = [c for c in checker.extend_many(checker.root, everything) if c is not None]
    assert first and checker.extend_many(checker.root, everything)[0] in (first[0], None)
    tests = checker.tests
    assert not any(checker.goal_reached(c) for c in first) and len(asked) == len(first)
    checker.retest(checker.root)
    again = [c for c in checker.extend_many(checker.root, everything) if c is not None]
    assert checker.tests > tests  # tested afresh, on new draws
    assert {c.index for c in again}.isdisjoint(c.index for c in first)  # new nodes
    assert not any(checker.goal_reached(c) for c in again)
    pairs = {(c.parent, c.primitive) for c in first}
    assert pairs & {(c.parent, c.primitive) for c in again}  # the same paths passed again
    # ... and the gate was asked once per path, not once per node
    assert len(asked) == len(pairs | {(c.parent, c.primitive) for c in again})
