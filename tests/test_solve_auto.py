"""``solve(..., method="auto")`` answers ``min-cost`` on reduced formulas, and a long solve shows
progress on a terminal (issue 21, item 17). Labels keep about ``2^|U|`` incomparable labels on a
reduced formula (SATLIB's uf20-01 ran 11.7 min); ``auto`` now gives them up for ``sat`` alone."""

from __future__ import annotations

import io
import threading

import numpy as np
import pytest
from pysat.solvers import Solver

from muexact.commands.solve import progress_ticker
from muexact.exact.check import check_solution
from muexact.exact.solvers import solve
from muexact.exact.solvers.common import Budget, Incumbent, Stop
from muexact.exact.solvers.labels import TooManyLabels, solve_labels
from muexact.oracle.instances import random_cnf
from reductions import reduce_cnf

#: pops of the label search: more than auto's labels take before they give up on a reduced
#: formula (6 897 even at 256 labels a placement; auto gives up at 64), far fewer than the label
#: search needs to finish one
NODE_LIMIT = 20_000


def _satisfiable(cnf: object) -> bool:
    with Solver(name="minisat22", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        return bool(s.solve())


@pytest.mark.parametrize("seed", [1, 2])
def test_auto_answers_min_cost_on_a_reduced_20_variable_formula(seed: int) -> None:
    cnf = random_cnf(np.random.default_rng(seed), 20, 91 / 20)  # uf20's size
    problem = reduce_cnf(cnf)
    sol = solve(problem, "min-cost", node_limit=NODE_LIMIT)
    assert sol.status == ("feasible" if _satisfiable(cnf) else "infeasible"), sol.stats
    assert sol.method == "sat" and "labels gave up" in sol.stats["auto"]
    assert check_solution(problem, sol).valid  # the independent checker, certificate included


@pytest.mark.slow
def test_labels_alone_do_not_finish_there() -> None:
    # the reason for the rule: the same search without the give-up runs out of pops
    problem = reduce_cnf(random_cnf(np.random.default_rng(1), 20, 91 / 20))
    with pytest.raises(Stop):
        solve_labels(problem, "min-cost", Budget(node_limit=NODE_LIMIT), Incumbent())
    with pytest.raises(TooManyLabels):
        solve_labels(problem, "min-cost", Budget(node_limit=NODE_LIMIT), Incumbent(),
                     max_settled=256)


def test_auto_keeps_labels_where_they_are_fast() -> None:
    from muexact.oracle import generate

    for inst in generate(9, seed=5):
        sol = solve(inst.problem, "min-cost")
        if sol.status == "feasible":
            assert sol.method == "bnb/labels+sat" and "auto" not in sol.stats
            assert sol.cost == inst.answers.min_cost


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_lines_on_a_terminal_only() -> None:
    tty, wrote = _Terminal(), threading.Event()
    with progress_ticker(tty, "min-cost (method auto)", every=0.01, written=wrote):
        assert wrote.wait(30)
    assert tty.getvalue().startswith("muexact solve: still solving min-cost (method auto) (")
    assert all(line.startswith("muexact solve: still solving") for line in
               tty.getvalue().splitlines())
    log = io.StringIO()  # a file or a pipe: not a terminal
    before = threading.active_count()
    with progress_ticker(log, "x", every=0.01, written=wrote):
        assert threading.active_count() == before  # no ticker started
    assert log.getvalue() == ""
