"""``muexact decode INSTANCE.json SOLUTION.json``: read a satisfying assignment off a path."""

from __future__ import annotations

import argparse
import sys

HELP = ("decode a path on a reduced instance into a truth assignment (prints 'v 1 -2 3 0'; "
        "exit 0 a model, 1 not)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file written by muexact reduce")
    p.add_argument("solution", help="a solution file carrying a path")


def run(args: argparse.Namespace) -> int:
    from muexact.errors import InputError
    from muexact.exact.gridio import load_grid
    from muexact.exact.solution import load_solution
    from reductions import decode_path, reduction_info

    problem = load_grid(args.instance)
    try:
        reduction_info(problem)  # not a reduced instance: bad input, exit 2
    except InputError as exc:
        raise InputError(f"{args.instance}: {exc.where}", exc.problem) from None
    solution = load_solution(args.solution)
    if solution.path is None:
        sys.stderr.write("muexact decode: the solution carries no path\n")
        return 1
    d = decode_path(problem, solution.path)
    if not d.ok or d.assignment is None:
        sys.stderr.write(f"muexact decode: {d.reason}\n")
        return 1
    sys.stdout.write(d.assignment.dimacs() + "\n")
    return 0
