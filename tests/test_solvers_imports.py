"""The command line's option lists are the library's names (the import layout is checked in
``test_layout.py``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import muexact.exact.solvers

SOLVERS = Path(muexact.exact.solvers.__file__).parent


def test_names_come_from_one_place() -> None:
    from muexact import names
    from muexact.commands import solve as solve_cmd
    from muexact.exact.solvers import BNB_SHAPES, METHODS

    assert METHODS is names.METHODS and BNB_SHAPES is names.BNB_SHAPES
    import argparse

    p = argparse.ArgumentParser()
    solve_cmd.add_arguments(p)
    choices = {a.dest: tuple(a.choices) for a in p._actions if a.choices}
    assert choices == {"objective": names.OBJECTIVES, "method": names.METHODS,
                       "sat_solver": names.SAT_SOLVERS}


def test_the_command_line_reads_names_without_numpy() -> None:
    code = ("import sys, argparse; from muexact.commands import solve; "
            "solve.add_arguments(argparse.ArgumentParser()); "
            "print('numpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=Path(__file__).resolve().parent.parent)
    assert out.stdout.strip() == "False"


def test_certificate_format_written_is_the_one_read() -> None:
    # one definition (names.CERTIFICATE_FORMAT): what a solver writes is what the checker reads
    from fractions import Fraction

    from muexact import Map, Scenario, names
    from muexact.exact import certificate
    from muexact.exact.check import check_solution
    from muexact.exact.grid import GridObstacle, GridProblem
    from muexact.exact.solvers import solve

    wall = Map((Scenario(Fraction(1), (GridObstacle({(1, 0)}),)),))
    problem = GridProblem(width=3, height=1, start=(0, 0), goal=((2, 0),), maps=(wall,))
    sol = solve(problem, method="sat")
    assert sol.status == "infeasible" and sol.certificate is not None
    assert sol.certificate["format"] == names.CERTIFICATE_FORMAT == certificate.FORMAT
    assert check_solution(problem, sol).valid
