"""The oracle: check planners and sequential tests against exact ground truth (docs/oracle.md).

``check_planner`` / ``assert_planner_ok`` judge a planner on instances with exact answers;
``check_test`` measures a sequential test's real error rates; ``generate`` / ``load_suite`` make
and read certified instance suites; ``grid_sampling_planner`` is our own sampling planner on grids.
"""

from muexact.oracle.check import (
    InstanceRow,
    OracleReport,
    answers_of,
    assert_planner_ok,
    check_planner,
    run_seed,
)
from muexact.oracle.runner import CommandPlanner, RunOutcome, load_planner
from muexact.oracle.suite import Answers, SuiteInstance, exact_answers, generate, load_suite

__all__ = [
    "Answers",
    "CommandPlanner",
    "InstanceRow",
    "OracleReport",
    "RunOutcome",
    "SuiteInstance",
    "answers_of",
    "assert_planner_ok",
    "check_planner",
    "exact_answers",
    "generate",
    "load_planner",
    "load_suite",
    "run_seed",
]
