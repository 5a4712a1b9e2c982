"""``muexact explain FORMULA.cnf -o PAGE.html [--scene]``: a teaching explorer page.

One self-contained HTML file (inline SVG, CSS and script; nothing fetched): the formula, its
reduction drawn like the paper's Fig. 4, one toggle per variable, and for each assignment its
path, the clauses it satisfies, the path's exact ``p_coll`` with the Eqs. (1)-(2) terms, the
verdict against ``p_max`` and the decode (``reductions.explorer_page``, ``docs/explorer.md``).
"""

from __future__ import annotations

import argparse
import sys

HELP = ("write a self-contained HTML page that explains the reduction of a DIMACS CNF formula: "
        "flip variables, see the path, its exact p_coll (Eqs. (1)-(2)) and the decode")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("formula", help="a DIMACS CNF file")
    p.add_argument("-o", "--output", required=True, help="the HTML page to write")
    p.add_argument("--scene", action="store_true",
                   help="explain the continuous reduction (walls with literal doors) instead of "
                        "the grid")
    p.add_argument("--title", help="the page's title (default: the formula's file name)")


def run(args: argparse.Namespace) -> int:
    import os

    from muexact import jsonio
    from reductions import load_dimacs
    from reductions.explorer import carried_assignments
    from reductions.explorer_page import write_explain_page

    jsonio.check_output(args.output, protect=[args.formula])
    cnf = load_dimacs(args.formula)
    name = os.path.basename(args.formula)
    kind = "scene" if args.scene else "grid"
    title = args.title or f"{name}: 3-SAT reduced to a {kind}, explained"
    write_explain_page(cnf, args.output, scene=args.scene, title=title,
                       protect=[args.formula])
    _, _, carried = carried_assignments(cnf)
    sys.stdout.write(f"wrote {args.output}: explorer of the {kind} reduction of {name} "
                     f"({cnf.num_vars} variables, {cnf.num_clauses} clauses); it carries "
                     f"{carried}\n")
    for w in cnf.warnings:  # after the work, as muexact reduce does
        sys.stderr.write(f"muexact explain: warning: {w}\n")
    return 0
