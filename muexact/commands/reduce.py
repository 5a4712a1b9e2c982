"""``muexact reduce FORMULA.cnf [--scene] -o OUT.json [--render FILE]``: CNF -> MUFPP-S instance.

Without ``--scene`` a ``muexact-grid/1`` instance (the paper's Appendix, Fig. 4); with it a
``muexact-scene/1`` scene for the paper's robot (``reductions.sat_to_scene``).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the command imports its heavy modules in run()
    from reductions.dimacs import CNF

HELP = ("reduce a DIMACS CNF formula to a MUFPP-S grid instance (the paper's Appendix, Fig. 4) "
        "or, with --scene, to a continuous scene for the paper's robot")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("formula", help="a DIMACS CNF file")
    p.add_argument("-o", "--output", required=True,
                   help="the muexact-grid/1 (or, with --scene, muexact-scene/1) file to write")
    p.add_argument("--scene", action="store_true",
                   help="build a continuous scene (walls with literal doors) instead of a grid")
    p.add_argument("--render", metavar="FILE", help="also draw the instance (.svg or .png)")


def run(args: argparse.Namespace) -> int:
    import os

    from muexact import jsonio
    from muexact.errors import InputError
    from reductions import load_dimacs

    jsonio.check_output(args.output, protect=[args.formula])
    if args.render:
        jsonio.check_output(args.render, protect=[args.formula, args.output])
        if os.path.splitext(args.render)[1].lower() not in (".svg", ".png"):
            raise InputError(args.render, "the picture must be a .svg or .png file")
    cnf = load_dimacs(args.formula)
    name = os.path.basename(args.formula)
    if args.scene:
        _scene(args, cnf, name)
    else:
        _grid(args, cnf, name)
    for w in cnf.warnings:  # after the work: a failed run says one line, its error, and no more
        sys.stderr.write(f"muexact reduce: warning: {w}\n")
    return 0


def _grid(args: argparse.Namespace, cnf: CNF, name: str) -> None:
    from muexact import jsonio
    from muexact.exact.gridio import grid_to_json
    from reductions import reduce_cnf

    problem = reduce_cnf(cnf, name=f"{name} reduced to MUFPP-S")
    jsonio.write_text(args.output, jsonio.dumps(grid_to_json(problem)), protect=[args.formula])
    sys.stdout.write(
        f"wrote {args.output}: {problem.width} x {problem.height} grid, {len(problem.maps)} maps, "
        f"{len(problem.extra['reduction']['clauses'])} clause barriers, "
        f"p_max = {jsonio.brief(problem.p_max)}\n"
    )
    if args.render:
        from reductions.picture import render as render_grid

        render_grid(problem, args.render)
        sys.stdout.write(f"wrote {args.render}\n")


def _scene(args: argparse.Namespace, cnf: CNF, name: str) -> None:
    from muexact import jsonio
    from reductions.sat_to_scene import reduce_cnf_to_scene

    reduced = reduce_cnf_to_scene(cnf, name=f"{name} reduced to a scene")
    jsonio.write_text(args.output, jsonio.dumps_pretty(reduced.document()),
                      protect=[args.formula])
    x0, y0, x1, y1 = reduced.scene.region
    pr = reduced.probabilities
    sys.stdout.write(
        f"wrote {args.output}: {x1 - x0:.2f} x {y1 - y0:.2f} m scene, {len(reduced.strips)} "
        f"walls, {len(reduced.lanes)} lanes, {len(reduced.scene.maps)} maps, p_max = "
        f"{jsonio.brief(pr.p_max)} (witness risk {float(pr.witness):.4f}, every other path "
        f">= {float(pr.nonwitness):.4f})\n")
    if args.render:
        from reductions.scene_picture import render_scene

        render_scene(reduced, args.render)
        sys.stdout.write(f"wrote {args.render}\n")
