"""``muexact reduce FORMULA.cnf -o INSTANCE.json [--render FILE]``: CNF -> MUFPP-S instance."""

from __future__ import annotations

import argparse
import sys

HELP = "reduce a DIMACS CNF formula to a MUFPP-S grid instance (the paper's Appendix, Fig. 4)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("formula", help="a DIMACS CNF file")
    p.add_argument("-o", "--output", required=True, help="the muexact-grid/1 file to write")
    p.add_argument("--render", metavar="FILE", help="also draw the instance (.svg or .png)")


def run(args: argparse.Namespace) -> int:
    import os

    from muexact import jsonio
    from muexact.errors import InputError
    from muexact.exact.gridio import grid_to_json
    from reductions import load_dimacs, reduce_cnf

    jsonio.check_output(args.output, protect=[args.formula])
    if args.render:
        jsonio.check_output(args.render, protect=[args.formula, args.output])
        if os.path.splitext(args.render)[1].lower() not in (".svg", ".png"):
            raise InputError(args.render, "the picture must be a .svg or .png file")
    cnf = load_dimacs(args.formula)
    problem = reduce_cnf(cnf, name=f"{os.path.basename(args.formula)} reduced to MUFPP-S")
    jsonio.write_text(args.output, jsonio.dumps(grid_to_json(problem)), protect=[args.formula])
    sys.stdout.write(
        f"wrote {args.output}: {problem.width} x {problem.height} grid, {len(problem.maps)} maps, "
        f"{cnf.num_clauses} clause barriers, p_max = {jsonio.brief(problem.p_max)}\n"
    )
    if args.render:
        from reductions.picture import render as render_grid

        render_grid(problem, args.render)
        sys.stdout.write(f"wrote {args.render}\n")
    for w in cnf.warnings:  # after the work: a failed run says one line, its error, and no more
        sys.stderr.write(f"muexact reduce: warning: {w}\n")
    return 0
