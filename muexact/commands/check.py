"""``muexact check INSTANCE SOLUTION``: independently verify every claim of a solution."""

from __future__ import annotations

import argparse
import sys

from muexact.rationals import float_arg

HELP = ("verify a solution's claims against a grid instance (exit 0 valid, 1 a claim fails or "
        "is unverified within the budget)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file")
    p.add_argument("solution", help="a solution file (as muexact solve --json writes)")
    p.add_argument("--budget", type=float_arg, default=None, metavar="S",
                   help="seconds for all the checking beyond the path: certificates, "
                        "recomputing an uncertified optimum (default 10); a claim not decided "
                        "in time is reported unverified (exit 1)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    import math
    import time

    t0 = time.monotonic()  # the budget covers reading the files too

    from muexact import jsonio
    from muexact.errors import ParameterError
    from muexact.exact.check import DEFAULT_BUDGET, check_solution
    from muexact.exact.gridio import load_grid
    from muexact.exact.solution import load_solution
    from muexact.rationals import fraction_to_str

    budget = DEFAULT_BUDGET if args.budget is None else args.budget
    if not (budget >= 0 and math.isfinite(budget)):
        raise ParameterError("--budget", f"must be non-negative seconds, got {args.budget}")
    problem = load_grid(args.instance)
    solution = load_solution(args.solution)
    report = check_solution(problem, solution, budget=max(0.0, budget - (time.monotonic() - t0)))
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(report.to_json()))
    else:
        for c in report.claims:
            mark = "ok  " if c.holds else "FAIL"
            sys.stdout.write(f"{mark} {c.claim}{': ' + c.detail if c.detail else ''}\n")
        for c in report.unverified:
            sys.stdout.write(f"UNVERIFIED {c.claim}: {c.detail}\n")
        for n in report.notes:
            sys.stdout.write(f"note {n}\n")
        if report.p_coll is not None:
            sys.stdout.write(f"p_coll = {fraction_to_str(report.p_coll)}, cost = {report.cost}\n")
        last = {"valid": "valid", "invalid": "INVALID"}.get(report.status, "UNVERIFIED: budget")
        sys.stdout.write(last + "\n")
    return 0 if report.valid else 1
