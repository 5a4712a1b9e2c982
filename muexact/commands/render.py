"""``muexact render INSTANCE.json [--solution SOLUTION.json] -o FILE.svg|FILE.png``."""

from __future__ import annotations

import argparse
import sys

from muexact.rationals import int_arg

HELP = "draw a grid instance like the paper's Fig. 4, with a solution's path overlaid"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file")
    p.add_argument("--solution", metavar="SOLUTION.json", help="overlay this solution's path")
    p.add_argument("-o", "--output", required=True, help="the picture to write (.svg or .png)")
    p.add_argument("--title", help="the picture's title (default: the instance's name)")
    p.add_argument("--panels", type=int_arg, help="cut the grid into this many column panels")


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.errors import InputError, ParameterError
    from muexact.exact.gridio import load_grid
    from muexact.exact.solution import load_solution
    from reductions.picture import render as render_grid

    inputs = [args.instance] + ([args.solution] if args.solution else [])
    jsonio.check_output(args.output, protect=inputs)
    if args.panels is not None and args.panels < 1:
        raise ParameterError("--panels", f"must be at least 1, got {args.panels}")
    problem = load_grid(args.instance)
    path = None
    if args.solution:
        path = load_solution(args.solution).path
        if path is None:
            sys.stderr.write("muexact render: note: the solution carries no path\n")
        elif any(not (0 <= x < problem.width and 0 <= y < problem.height) for x, y in path):
            raise InputError(f"{args.solution}: /path", "the path leaves the grid")
    render_grid(problem, args.output, path=path, title=args.title, panels=args.panels)
    sys.stdout.write(f"wrote {args.output}\n")
    return 0
