"""``muexact decode INSTANCE SOLUTION``: read a satisfying assignment off a path.

On a reduced grid the solution file carries a path; on a reduced scene (``muexact reduce
--scene``) it is a ``muexact-poses/1`` file, checked in the swept mode, the mode of the
reduction's "if and only if".
"""

from __future__ import annotations

import argparse
import sys

HELP = ("decode a path on a reduced instance (grid or scene) into a truth assignment (prints "
        "'v 1 -2 3 0'; exit 0 a model, 1 not)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 or muexact-scene/1 file written by "
                                    "muexact reduce")
    p.add_argument("solution", help="a solution file carrying a path (grid), or a "
                                    "muexact-poses/1 file (scene)")


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio

    doc = jsonio.read_json(args.instance)
    if isinstance(doc, dict) and doc.get("format") == "muexact-scene/1":
        return _scene(args, doc)
    return _grid(args)


def _report(d: object) -> int:
    ok = getattr(d, "ok", False)
    assignment = getattr(d, "assignment", None)
    if not ok or assignment is None:
        sys.stderr.write(f"muexact decode: {getattr(d, 'reason', 'the path does not decode')}\n")
        return 1
    sys.stdout.write(assignment.dimacs() + "\n")
    return 0


def _scene(args: argparse.Namespace, doc: object) -> int:
    from muexact import interrupt
    from muexact.errors import InputError
    from muexact.planning.native import jitcache
    from muexact.planning.scenes.posesio import read_poses
    from reductions.sat_to_scene import decode_scene_path, scene_reduction

    try:
        reduced, _ = scene_reduction(doc)
    except InputError as exc:
        raise InputError(f"{args.instance}: {exc.where}", exc.problem) from None
    poses = read_poses(args.solution)
    if not poses.poses:
        sys.stderr.write("muexact decode: the poses file carries no path\n")
        return 1
    jitcache.enable()
    interrupt.clear()
    with interrupt.deferred():
        return _report(decode_scene_path(reduced, list(poses.poses)))


def _grid(args: argparse.Namespace) -> int:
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
    return _report(decode_path(problem, solution.path))
