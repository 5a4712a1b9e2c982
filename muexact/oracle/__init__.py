"""The oracle: check planners and sequential tests against exact ground truth (docs/oracle.md).

Module map (heavy submodules load on first use of a name):

- ``suite``: certified instance suites (``generate``, ``load_suite``, ``exact_answers``);
  ``instances`` draws the seeded random grids and 3-SAT formulas.
- ``check``: ``check_planner`` / ``assert_planner_ok`` and the ``OracleReport``; ``runner``
  calls a planner (a function or a ``CommandPlanner``); ``stats`` the exact binomial bounds.
- ``tests``: ``check_test``, the real error rates of a sequential test.
- ``grid_planner``: ``plan_grid``, our grid sampling planner; ``agreement``: its per-test check.
- ``examples``: an exact planner and a broken one, for the worked examples.
- ``scene_suite``, ``scene_check``, ``scene_examples``: the continuous oracle (scene instances
  with their answers, a path judged by certify's rules, four planners showing the verdicts).
"""

from __future__ import annotations

from muexact._lazy import lazy_exports

#: public name -> "module:attribute", imported on first use
_EXPORTS: dict[str, str] = {
    "Answers": "muexact.oracle.suite:Answers",
    "SuiteInstance": "muexact.oracle.suite:SuiteInstance",
    "exact_answers": "muexact.oracle.suite:exact_answers",
    "generate": "muexact.oracle.suite:generate",
    "load_suite": "muexact.oracle.suite:load_suite",
    "InstanceRow": "muexact.oracle.check:InstanceRow",
    "OracleReport": "muexact.oracle.check:OracleReport",
    "answers_of": "muexact.oracle.check:answers_of",
    "assert_planner_ok": "muexact.oracle.check:assert_planner_ok",
    "check_planner": "muexact.oracle.check:check_planner",
    "run_seed": "muexact.oracle.check:run_seed",
    "CommandPlanner": "muexact.oracle.runner:CommandPlanner",
    "RunOutcome": "muexact.oracle.runner:RunOutcome",
    "load_planner": "muexact.oracle.runner:load_planner",
    "TestReport": "muexact.oracle.tests:TestReport",
    "check_test": "muexact.oracle.tests:check_test",
    "GridPlanResult": "muexact.oracle.grid_planner:GridPlanResult",
    "GridWorldPool": "muexact.oracle.grid_planner:GridWorldPool",
    "plan_grid": "muexact.oracle.grid_planner:plan_grid",
    "grid_sampling_planner": "muexact.oracle.grid_planner:grid_sampling_planner",
    "sampling_planner": "muexact.oracle.grid_planner:sampling_planner",
    "Agreement": "muexact.oracle.agreement:Agreement",
    "SceneInstance": "muexact.oracle.scene_suite:SceneInstance",
    "make_scene_instance": "muexact.oracle.scene_suite:make_scene_instance",
    "PathJudgement": "muexact.oracle.scene_check:PathJudgement",
    "judge_path": "muexact.oracle.scene_check:judge_path",
    "SpecPlanner": "muexact.oracle.scene_check:SpecPlanner",
}

__all__ = list(_EXPORTS)

__getattr__, __dir__ = lazy_exports("muexact.oracle", _EXPORTS, globals())
