"""``muexact render INSTANCE [--solution S.json | --poses P.json] -o FILE``: draw without planning.

A grid instance (``muexact-grid/1``) is drawn like the paper's Fig. 4 with a solution's path; a
scene (a built-in problem name or a ``muexact-scene/1`` file) like the paper's Figs. 1-3, with
the footprints of a ``muexact-poses/1`` path (a reduced scene with its doors' literals).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from muexact.rationals import int_arg

HELP = ("draw a grid instance like the paper's Fig. 4 (with a solution's path), or a scene "
        "like its Figs. 1-3 (with a poses file's path)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file, or a scene: a built-in problem "
                                    "(MG-HU, MG-SU, HG-HU, BL) or a muexact-scene/1 file")
    p.add_argument("--solution", metavar="SOLUTION.json",
                   help="grids: overlay this solution's path")
    p.add_argument("--poses", metavar="POSES.json",
                   help="scenes: overlay this muexact-poses/1 path (muexact plan -o)")
    p.add_argument("-o", "--output", required=True,
                   help="the picture to write (.svg or .png; a scene also .pdf)")
    p.add_argument("--title", help="the picture's title (default: the instance's name)")
    p.add_argument("--panels", type=int_arg, help="grids: cut the grid into this many panels")


def _scene_document(instance: str) -> Any:
    """The instance's JSON when it is a scene (a built-in name: ``True``), else None."""
    from muexact import jsonio
    from muexact.planning.scenes.sceneio import BUILTIN, FORMAT

    if instance.upper() in BUILTIN:
        return True
    try:
        doc = jsonio.read_json(instance)
    except Exception:  # not JSON: the grid reader reports it
        return None
    return doc if isinstance(doc, dict) and doc.get("format") == FORMAT else None


def _render_scene(args: argparse.Namespace, doc: Any) -> None:
    from muexact.errors import InputError
    from muexact.planning.scenes.posesio import read_poses
    from muexact.planning.scenes.scene_plot import write_plot
    from muexact.planning.scenes.sceneio import load_scene

    for flag, value in (("--solution", args.solution), ("--panels", args.panels)):
        if value is not None:
            raise InputError(flag, "applies to grid instances; a scene's path is --poses")
    poses = None
    if args.poses:
        got = read_poses(args.poses)
        poses = list(got.poses) or None
        if poses is None:
            sys.stderr.write("muexact render: note: the poses file carries no path\n")
    extra = doc.get("extra") if isinstance(doc, dict) else None
    if isinstance(extra, dict) and "reduction" in extra:  # doors labelled with their literals
        from reductions.sat_to_scene import scene_reduction
        from reductions.scene_picture import render_scene

        try:
            reduced, _ = scene_reduction(doc)
        except InputError as exc:
            raise InputError(f"{args.instance}: {exc.where}", exc.problem) from None
        render_scene(reduced, args.output, poses=poses, title=args.title)
        return
    scene = load_scene(args.instance)
    write_plot(args.output, scene, poses=poses, title=args.title or scene.name)


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.errors import InputError, ParameterError
    from muexact.exact.gridio import load_grid
    from muexact.exact.solution import load_solution
    from reductions.picture import render as render_grid

    inputs = [args.instance] + [f for f in (args.solution, args.poses) if f]
    jsonio.check_output(args.output, protect=inputs)
    doc = _scene_document(args.instance)
    if doc is not None:
        _render_scene(args, doc)
        sys.stdout.write(f"wrote {args.output}\n")
        return 0
    if args.poses:
        raise InputError("--poses", "applies to scenes; a grid instance's path is --solution")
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
