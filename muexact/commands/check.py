"""``muexact check INSTANCE SOLUTION``: independently verify every claim of a solution."""

from __future__ import annotations

import argparse
import sys

HELP = "verify a solution's claims against a grid instance (exit 0 valid, 1 a claim fails)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file")
    p.add_argument("solution", help="a solution file (as muexact solve --json writes)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.check import check_solution
    from muexact.gridio import load_grid
    from muexact.solution import load_solution

    problem = load_grid(args.instance)
    solution = load_solution(args.solution)
    report = check_solution(problem, solution)
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(report.to_json()))
    else:
        for c in report.claims:
            mark = "ok  " if c.holds else "FAIL"
            sys.stdout.write(f"{mark} {c.claim}{': ' + c.detail if c.detail else ''}\n")
        for n in report.notes:
            sys.stdout.write(f"note {n}\n")
        if report.p_coll is not None:
            sys.stdout.write(f"p_coll = {report.p_coll}, cost = {report.cost}\n")
        sys.stdout.write("valid\n" if report.valid else "INVALID\n")
    return 0 if report.valid else 1
