"""The oracle judges planners against exact answers: correct ones pass, broken ones are caught."""

from __future__ import annotations

import json
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, settings
from scipy.stats import beta

from muexact import strategies as mst
from muexact.cli import main
from muexact.errors import ParameterError
from muexact.exact.solution import Solution
from muexact.oracle import CommandPlanner, assert_planner_ok, check_planner, generate, stats
from muexact.oracle.examples import exact_planner, most_likely_planner
from muexact.oracle.tests import check_test
from muexact.sequential import decision_table, run_table

INSTANCES = generate(12, seed=5)


def test_the_exact_planner_passes() -> None:
    rep = assert_planner_ok(exact_planner, INSTANCES, runs=2, min_success_rate=Fraction(9, 10))
    assert rep.violations == 0 and rep.successes == rep.feasible_runs > 0
    assert rep.cost_ratio_median == 1.0


def test_the_most_likely_planner_is_caught() -> None:
    insts = generate(12, seed=1)  # as in docs/oracle.md
    rep = check_planner(most_likely_planner, insts, runs=1)
    assert not rep.passed and rep.violations > 0
    assert any("exceed p_max" in r for r in rep.reasons)
    with pytest.raises(AssertionError, match="rejects the planner"):
        assert_planner_ok(most_likely_planner, insts, runs=1)


def test_illegal_paths_failures_and_false_claims_fail() -> None:
    def jumper(problem, p_max, seed):
        return [list(problem.start), list(problem.start)]  # standing still is not a move

    def crasher(problem, p_max, seed):
        raise RuntimeError("boom")

    def pessimist(problem, p_max, seed):
        return Solution(status="infeasible")

    rep = check_planner(jumper, INSTANCES, runs=1)
    assert not rep.passed and rep.illegal == len(INSTANCES)
    rep = check_planner(crasher, INSTANCES, runs=1)
    assert not rep.passed and rep.failed == len(INSTANCES) and "boom" in rep.summary()
    rep = check_planner(pessimist, INSTANCES, runs=1)
    feasible = sum(i.answers.feasible for i in INSTANCES)
    assert not rep.passed and rep.false_infeasible == feasible > 0


def test_numpy_paths_are_read_as_integers() -> None:
    import numpy as np

    def numpy_planner(problem, p_max, seed):
        path = exact_planner(problem, p_max, seed)
        return None if path is None else np.array(path, dtype=np.int64)

    assert check_planner(numpy_planner, INSTANCES[:4], runs=1).passed


def test_misses_are_judged_only_when_asked() -> None:
    def idle(problem, p_max, seed):
        return None

    assert check_planner(idle, INSTANCES, runs=1).passed
    rep = check_planner(idle, INSTANCES, runs=1, min_success_rate="0.5")
    assert not rep.passed and rep.successes == 0


@settings(max_examples=15, deadline=None)
@given(mst.grid_problems(max_side=4, max_maps=2))
def test_the_exact_planner_passes_on_hypothesis_instances(problem) -> None:
    assert_planner_ok(exact_planner, [problem], runs=1)


@pytest.mark.parametrize(("k", "n", "rate"), [(0, 10, "0"), (1, 10, "0"), (3, 50, "0.02"),
                                              (10, 40, "0.1"), (2, 200, "0.05"), (40, 40, "0.9")])
def test_clopper_pearson_decisions_match_the_beta_quantiles(k: int, n: int, rate: str) -> None:
    c = Fraction(99, 100)
    r = Fraction(rate)
    low = beta.ppf(0.01, k, n - k + 1) if k else 0.0
    high = beta.ppf(0.99, k + 1, n - k) if k < n else 1.0
    assert stats.lower_bound_exceeds(k, n, r, c) == (low > float(r))
    assert stats.upper_bound_below(k, n, r, c) == (high < float(r))
    assert stats.cp_lower(k, n, c) == pytest.approx(low)


def test_command_planners_in_any_language(tmp_path: Path) -> None:
    py = sys.executable
    solver = CommandPlanner(f"{py} -m muexact solve {{instance}} --objective min-cost "
                            "-o {solution}")
    assert check_planner(solver, INSTANCES[:4], runs=1).passed
    for cmd, why in ((f"{py} -c 'import sys; sys.exit(3)'", "exit code 3"),
                     ("sleep 5", "timed out"), ("echo '{' > {solution}", "unreadable")):
        rep = check_planner(CommandPlanner(cmd, timeout=0.5), INSTANCES[:1], runs=1)
        assert rep.failed == 1 and not rep.passed and why in rep.summary()


def test_the_command_line(tmp_path: Path, capsys) -> None:
    report = tmp_path / "r.json"
    args = ["oracle", "--generate", "6", "--runs", "1", "-o", str(report)]
    assert main([*args, "--planner", "muexact.oracle.examples:exact_planner"]) == 0
    doc = json.loads(report.read_text())
    assert doc["format"] == "muexact-oracle/1" and doc["verdict"] == "pass"
    assert len(doc["instances"]) == 6
    capsys.readouterr()
    assert main(["oracle", "--generate", "30", "--runs", "1", "--json", "--planner",
                 "muexact.oracle.examples:most_likely_planner"]) == 1
    assert json.loads(capsys.readouterr().out)["verdict"] == "fail"
    for bad in (["--planner", "no.such.module:f"], ["--planner", "nocolon"],
                ["--planner", "muexact.oracle.examples:nothing"],
                ["--command", "x {nope}"], ["--command", "x", "--confidence", "1"],
                ["--command", "x", "--runs", "0"]):
        assert main(["oracle", "--generate", "2", *bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("muexact oracle: error:")


def test_a_planner_file_with_workers(tmp_path: Path) -> None:
    f = tmp_path / "myplanner.py"
    f.write_text("from muexact.oracle.examples import exact_planner as plan\n")
    rep = check_planner(f"{f}:plan", INSTANCES[:4], runs=2, workers=2)
    assert rep.passed and rep.runs == 8
    with pytest.raises(ParameterError, match="MODULE:FUNC"):
        check_planner(lambda p, m, s: None, INSTANCES[:1], workers=2)


def test_check_test_exact_and_simulated_agree() -> None:
    table = decision_table("ztest", "0.1")
    exact = check_test(table, "0.1", "0.05")
    assert exact.exact and not exact.ok  # the naive z-test's type-I error is above alpha
    assert check_test(decision_table("designed", "0.1"), "0.1", "0.05").ok
    sim = check_test(lambda model, rng: run_table(table, model, rng), "0.1", "0.05", runs=400,
                     points=[], confidence="0.999")
    for e, s in ((exact.type_one, sim.type_one), (exact.power, sim.power)):
        assert s.low <= float(e.p_safe) <= s.high


def test_every_lazy_export_resolves() -> None:
    import importlib

    import muexact.oracle as mo

    assert set(mo.__all__) == set(mo._EXPORTS)
    for name, target in mo._EXPORTS.items():
        modname, attr = target.split(":")
        assert getattr(mo, name) is getattr(importlib.import_module(modname), attr), name
