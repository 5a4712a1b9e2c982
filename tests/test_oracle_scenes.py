"""The continuous oracle: scene suites with answers, path judgements, verdicts, the command line."""

from __future__ import annotations

import json
import stat
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from pysat.solvers import Solver

from muexact.cli import main
from muexact.oracle import check_planner, load_suite
from muexact.oracle.scene_check import judge_path
from muexact.oracle.scene_examples import (
    RiskBlindPlanner,
    WitnessPlanner,
    never_planner,
    teleporting_planner,
)
from muexact.oracle.scene_suite import SceneInstance, make_scene_instance
from reductions.sat_to_scene import scene_probabilities


@pytest.fixture(scope="module")
def reduced() -> list[SceneInstance]:
    return [make_scene_instance(i, "scene-reduced", seed=5) for i in range(6)]


def test_reduced_instances_answer_as_a_sat_solver_says(reduced: list[SceneInstance]) -> None:
    assert [i.feasible for i in reduced] == [False, True, True] * 2
    for inst in reduced:
        assert inst.cnf is not None
        with Solver(name="minisat22", bootstrap_with=[list(c) for c in inst.cnf.clauses]) as s:
            assert s.solve() == inst.feasible
        if inst.feasible:  # the witness's exact risk is the reduction's 1 - (1 - q)^n
            n = inst.cnf.num_vars
            assert inst.min_risk == 1 - (1 - Fraction(1, 4 * max(n, 2))) ** n
            j = judge_path(inst.scene, inst.witness)
            assert j.legal and j.exact and j.lower == j.upper == inst.min_risk
            assert j.status == "safe" and inst.p_max == scene_probabilities(n).p_max


def test_judge_path_refuses_what_certify_refuses(reduced: list[SceneInstance]) -> None:
    inst = reduced[1]
    w = np.asarray(inst.witness)
    assert judge_path(inst.scene, w[1:]).reason.startswith("does not start")
    assert judge_path(inst.scene, w[:-3]).reason.startswith("does not end in the goal")
    nudged = w.copy()
    nudged[5, 1] += 1e-3
    assert "poses/5" in judge_path(inst.scene, nudged).reason
    assert not judge_path(inst.scene, [[1, 2]]).legal


def test_the_four_planners_verdicts(reduced: list[SceneInstance]) -> None:
    three = reduced[:3]  # unsatisfiable, satisfiable, satisfiable
    ok = check_planner(WitnessPlanner.of(three), three, runs=1)
    assert ok.passed and ok.paths == 2 and ok.violations == ok.illegal == ok.misses == 0
    tele = check_planner(teleporting_planner, three, runs=1)
    assert not tele.passed and tele.illegal == 3 and "illegal" in tele.reasons[0]
    blind = check_planner(RiskBlindPlanner.of(three), three, runs=1)
    assert not blind.passed and blind.illegal == 0 and blind.violations >= 1
    assert [r.violations for r in blind.rows if not r.feasible] == [1]  # the unsatisfiable one
    never = check_planner(never_planner, three, runs=4)
    assert never.passed and never.misses == 8  # misses judged only when asked
    assert not check_planner(never_planner, three, runs=4, min_success_rate="0.5").passed


def test_paper_instances_are_unknown_and_judged_by_bounds() -> None:
    inst = make_scene_instance(5, "scene-paper")  # MG-SU at 0.25
    assert inst.feasible is None and inst.scene.name == "MG-SU" and inst.p_max == Fraction(1, 4)
    rep = check_planner(never_planner, [inst], runs=1, min_success_rate="0.9")
    assert rep.passed and rep.feasible_runs == 0 and rep.to_json()["instances"][0]["feasible"] \
        is None
    rep = check_planner(teleporting_planner, [inst], runs=1)
    assert not rep.passed and rep.illegal == 1


SHELL_NEVER = """#!/bin/sh
printf '{"format": "muexact-poses/1", "solved": false, "poses": []}' > "$1"
"""
#: a shell-script planner that teleports: it reads the start and goal from the scene file
SHELL_TELEPORT = """#!/bin/sh
python3 - "$1" "$2" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
g = s["goal_box"]
pose = [sum(g["x"]) / 2, sum(g["y"]) / 2, 0]
json.dump({"format": "muexact-poses/1", "poses": [s["start"], pose]}, open(sys.argv[2], "w"))
EOF
"""


def _script(path: Path, text: str) -> Path:
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return path


def test_suite_and_oracle_commands(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "suite"
    assert main(["suite", "--out", str(out), "--count", "3", "--seed", "5", "--kinds",
                 "scene-reduced"]) == 0
    doc = json.loads((out / "answers.json").read_text())
    assert [e["feasible"] for e in doc["instances"]] == [False, True, True]
    assert (out / "0001-scene-reduced.witness.json").exists()
    loaded = load_suite(out)
    assert [i.feasible for i in loaded] == [False, True, True]
    assert np.array_equal(loaded[1].witness, make_scene_instance(1, "scene-reduced",
                                                                 seed=5).witness)
    capsys.readouterr()
    never = _script(tmp_path / "never.sh", SHELL_NEVER)
    assert main(["oracle", "--suite", str(out), "--runs", "1", "--command",
                 f"{never} {{solution}}"]) == 0
    assert main(["oracle", "--suite", str(out), "--runs", "3", "--command",
                 f"{never} {{solution}}", "--min-success-rate", "0.9"]) == 1
    capsys.readouterr()
    tele = _script(tmp_path / "tele.sh", SHELL_TELEPORT)
    assert main(["oracle", "--suite", str(out), "--runs", "1", "--json", "--command",
                 f"{tele} {{instance}} {{solution}}"]) == 1
    shell = json.loads(capsys.readouterr().out)
    assert shell["illegal"] == 3 and "cannot drive" in shell["reasons"][0]
    mine = tmp_path / "mine.py"
    mine.write_text("from muexact.oracle.scene_examples import teleporting_planner as plan\n")
    assert main(["oracle", "--suite", str(out), "--runs", "1", "--json", "--planner",
                 f"{mine}:plan"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["illegal"] == 3 and report["verdict"] == "fail"
    witness = out / "0001-scene-reduced.witness.json"
    before = witness.read_text()
    assert main(["oracle", "--suite", str(out), "--runs", "1", "--planner", f"{mine}:plan",
                 "-o", str(witness)]) == 2  # never replaces a file the oracle reads
    assert witness.read_text() == before


@pytest.mark.parametrize("argv, flag", [
    (["--generate", "3", "--kinds", "random,scene-reduced", "--planner",
      "muexact.oracle.scene_examples:never_planner"], "--kinds"),
    (["--suite", "nowhere", "--kinds", "scene-reduced", "--planner", "x:y"], "--kinds"),
    (["--generate", "3", "--kinds", "scene-reduced", "--search", "no-such-planner"],
     "--search"),
    (["--generate", "3", "--search", "greedy"], "--search"),
])
def test_bad_oracle_input_is_one_line(argv: list[str], flag: str,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oracle", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err


@pytest.mark.slow
def test_hybrid_astar_labels_through_plan_passes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oracle", "--generate", "3", "--kinds", "scene-reduced", "--seed", "5",
                 "--runs", "1", "--search", "hybrid-astar-labels", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["paths"] == 2 and report["violations"] == 0 and report["misses"] == 0


def test_a_spec_planner_on_a_paper_problem_is_judged_by_bounds() -> None:
    from muexact.oracle import SpecPlanner

    inst = make_scene_instance(5, "scene-paper")  # MG-SU at 0.25
    rep = check_planner(SpecPlanner("hybrid-astar"), [inst], runs=1)
    assert rep.passed and rep.paths == 1 and rep.illegal == rep.violations == 0
    (risk,) = rep.rows[0].risks  # a certified upper bound, not an exact value
    assert 0 < risk <= inst.p_max and risk.denominator > 10**6


def test_satisfying_agrees_with_a_sat_solver() -> None:
    from muexact.oracle.instances import random_cnf
    from muexact.oracle.scene_suite import satisfying

    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(150):
        cnf = random_cnf(rng, 3, ratio=float(rng.uniform(1.5, 5.0)))
        model = satisfying(cnf)
        with Solver(name="minisat22", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
            assert (model is not None) == s.solve()
        if model is not None:
            assert all(any(lit in model for lit in c) for c in cnf.clauses)
        seen.add(model is None)
    assert seen == {True, False}


def test_a_command_s_poses_documents(tmp_path: Path, reduced: list[SceneInstance]) -> None:
    from muexact.oracle import CommandPlanner

    inst = reduced[1]
    w = json.dumps({"format": "muexact-poses/1", "poses": inst.witness.tolist()})
    (tmp_path / "w.json").write_text(w)
    (tmp_path / "bad.json").write_text(json.dumps({"poses": [[0, 0, 0]], "solved": False}))
    ok = CommandPlanner(f"cp {tmp_path / 'w.json'} {{solution}}").run(inst.scene, inst.p_max, 0)
    assert ok.outcome == "path" and np.allclose(ok.path, inst.witness)
    bad = CommandPlanner(f"cp {tmp_path / 'bad.json'} {{solution}}").run(inst.scene,
                                                                          inst.p_max, 0)
    assert bad.outcome == "failed" and "solved" in bad.reason
    # the instance the command reads is the scene itself, as a muexact-scene/1 file
    seen = CommandPlanner(f"cp {{instance}} {tmp_path / 'seen.json'}; cp {tmp_path / 'w.json'} "
                          "{solution}").run(inst.scene, inst.p_max, 0)
    assert seen.outcome == "path"
    from muexact.planning.scenes.sceneio import load_scene, scene_to_json
    assert scene_to_json(load_scene(tmp_path / "seen.json")) == scene_to_json(inst.scene)


def test_wrong_answers_are_contradicted(reduced: list[SceneInstance]) -> None:
    import dataclasses

    inst = reduced[1]
    plan = WitnessPlanner.of([inst])
    for wrong in (dataclasses.replace(inst, feasible=False),
                  dataclasses.replace(inst, min_risk=inst.min_risk + Fraction(1, 1000))):
        rep = check_planner(plan, [wrong], runs=1)
        assert not rep.passed and "contradict" in rep.reasons[0]
    assert check_planner(plan, [inst], runs=1).passed
