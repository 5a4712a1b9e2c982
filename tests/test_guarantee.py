"""The per-path guarantee: the certification gate, its union bound, and honest results."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from muexact.errors import ParameterError
from muexact.planning import plan
from muexact.planning.check.certify import certify_path
from muexact.planning.check.gate import CertificationGate, try_confidence
from muexact.planning.scenes.sceneio import builtin_scene


def test_the_tries_spend_at_most_one_minus_c_in_all() -> None:
    for c in (Fraction(99, 100), Fraction(9, 10), Fraction(1, 2)):
        spent = sum(1 - Fraction(try_confidence(c, t)) for t in range(1, 3001))
        # exact telescoping sum of (1 - c) / (t (t + 1)) is (1 - c) (1 - 1 / (T + 1))
        assert spent <= (1 - c) * (1 - Fraction(1, 3001))
        assert all(try_confidence(c, t) < 1 for t in range(1, 3001))
    with pytest.raises(ParameterError):
        try_confidence(Fraction(99, 100), 0)


def test_each_try_uses_fresh_samples() -> None:
    scene = builtin_scene("BL")
    path = [scene.start, (scene.start[0] + 4.0, scene.start[1], scene.start[2])]
    c = Fraction(99, 100)
    gate = CertificationGate(scene, Fraction(1, 2), c, np.random.SeedSequence(5),
                             mode="endpoints", mc_samples=500)
    assert gate(path) and gate(path) and gate.tries == 2
    first, second = gate.certifications
    # try 1 is certify_path on the seed's first child stream at confidence 1 - (1 - c) / 2
    again = certify_path(scene, path, mode="endpoints", confidence=0.995 + 1e-16,
                         rng=np.random.default_rng(np.random.SeedSequence(5).spawn(1)[0]),
                         mc_samples=500)
    assert (first.lower, first.upper, first.mc) == (again.lower, again.upper, again.mc)
    # try 2 draws afresh (other samples, other estimate) at the smaller risk (1 - c) / 6
    assert (second.estimate, second.mc) != (first.estimate, first.mc)
    assert second.confidence == try_confidence(c, 2) > first.confidence


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_every_solved_result_is_certified_safe(planner: str) -> None:
    for seed in range(4):
        r = plan("HG-HU", planner=planner, p_max="0.1", seed=seed, mode="endpoints")
        assert r.guarantee == "certified"
        if r.solved:
            assert r.certified_safe and not r.certified_unsafe
            assert r.p_coll.upper <= 0.1 and r.gate_tries >= 1
            assert r.p_coll.confidence >= 0.99  # try t certifies at 1 - 0.01 / (t (t + 1))
        else:
            assert r.p_coll is None and not r.certified_safe
        assert 0.0 <= r.gate_s <= r.time_s


def test_a_planner_stopping_on_in_goal_is_gated_by_plan() -> None:
    # the docs' greedy planner stops on checker.in_goal (geometry only): plan() gates its goal
    for p_max in ("0.25", "0.1"):
        none = plan("BL", planner="greedy", test="most-likely", p_max=p_max, seed=0,
                    mode="endpoints", guarantee="none")
        r = plan("BL", planner="greedy", test="most-likely", p_max=p_max, seed=0,
                 mode="endpoints")
        assert none.solved and r.gate_tries == 1
        assert r.solved == r.certified_safe
        if p_max == "0.1":  # BL's wall (present in 15 % of the worlds) is above this budget
            assert none.certified_unsafe and not r.solved and r.p_coll is None


def test_guarantee_names_are_checked() -> None:
    with pytest.raises(ParameterError, match="guarantee"):
        plan("BL", p_max="0.25", guarantee="sometimes")
    with pytest.raises(ParameterError, match="confidence"):
        plan("BL", p_max="0.25", confidence=1.0)


def test_none_mode_is_the_paper_protocol_unchanged() -> None:
    a = plan("MG-SU", planner="hybrid-astar", p_max="0.1", seed=1, mode="endpoints",
             guarantee="none")
    assert a.gate_tries == 0 and a.gate_s == 0.0
    assert a.certified_safe == (a.p_coll.upper <= 0.1)
    assert a.certified_unsafe == (a.p_coll.lower > 0.1)
    doc = a.to_json()
    assert doc["guarantee"] == "none" and doc["certified_safe"] == a.certified_safe


def _checker(gate):
    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.worlds import WorldPool
    from muexact.sequential import decision_table

    scene = builtin_scene("MG-SU")
    rng = np.random.default_rng(3)
    return ChanceConstraintChecker(scene, WorldPool(scene, 300, rng), decision_table("sprt", 0.1),
                                   rng=rng, mode="endpoints", goal_gate=gate)


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_the_gate_is_only_a_goal_test(planner: str) -> None:
    from muexact.planning.registry import get_planner

    search = get_planner(planner).search
    plain = search(_checker(None), np.random.default_rng(1), 3000)
    asked: list[int] = []
    admit = search(_checker(lambda poses: asked.append(len(poses)) or True),
                   np.random.default_rng(1), 3000)
    # a gate that admits everything changes nothing, and is asked exactly once, at the end
    assert plain.solved and (admit.solved, admit.goal, admit.iterations) == \
        (plain.solved, plain.goal, plain.iterations)
    assert asked == [admit.goal.depth + 1]
    refuse_calls: list[int] = []
    checker = _checker(lambda poses: refuse_calls.append(1) and False)
    res = search(checker, np.random.default_rng(1), 3000)
    stats = checker.stats()
    # refusing everything: never solved, each goal candidate asked once, none grows children
    assert not res.solved and stats.goal_tries == stats.refused_goal == len(refuse_calls) >= 1
    for node in checker.nodes:
        if checker.in_goal(node.pose):
            assert not checker.goal_reached(node)
            assert all(c is None for c in checker.extend_many(node, range(checker.n_primitives)))
    assert checker.stats().goal_tries == len(refuse_calls)  # asking again asks the gate no more


def test_the_gate_admits_on_the_upper_bound_only() -> None:
    scene = builtin_scene("BL")
    path = [(4.7, 1.6, 0.3), (5.0, 2.1, 0.0)]  # through the wall (present in 15 % of worlds)
    c = Fraction(99, 100)
    first = certify_path(scene, path, mode="endpoints", confidence=try_confidence(c, 1),
                         rng=np.random.default_rng(np.random.SeedSequence(8).spawn(1)[0]),
                         mc_samples=200)
    assert first.lower < first.upper
    for p_max, admitted in ((Fraction(first.upper), True),
                            ((Fraction(first.lower) + Fraction(first.upper)) / 2, False),
                            (Fraction(first.lower) / 2, False)):
        gate = CertificationGate(scene, p_max, c, np.random.SeedSequence(8), mode="endpoints",
                                 mc_samples=200)
        assert gate(path) is admitted
        assert gate.certifications[0].upper == first.upper
        assert (gate.admitted is not None) is admitted
