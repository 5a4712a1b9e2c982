"""``muexact witness INSTANCE MODEL -o OUT``: the witness of a model on a reduced instance.

On a reduced scene (``muexact reduce --scene``) a ``muexact-poses/1`` path of primitives; on a
reduced grid (``muexact reduce``) a ``muexact-solution/1`` solution. ``MODEL`` holds a model line
``v 1 -2 3 0`` (as ``muexact decode`` prints it; ``c`` and ``s`` lines are ignored).
"""

from __future__ import annotations

import argparse
import sys

HELP = ("map a satisfying assignment to its witness on a reduced instance: a path of primitives "
        "on a scene, a solution on a grid")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-scene/1 or muexact-grid/1 file from muexact reduce")
    p.add_argument("model", help="a file holding a model line 'v 1 -2 3 0'")
    p.add_argument("-o", "--output", required=True,
                   help="the muexact-poses/1 (scene) or solution (grid) file to write")


def read_model(path: str) -> list[int]:
    """The literals of the ``v`` lines of a model file (up to the terminating 0).

    >>> import tempfile, os
    >>> with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
    ...     _ = f.write("s SATISFIABLE\\nv 1 -2\\nv 3 0\\n")
    >>> read_model(f.name); os.unlink(f.name)
    [1, -2, 3]
    """
    from muexact import jsonio
    from muexact.errors import InputError

    text = jsonio.read_text(path)
    literals: list[int] = []
    seen = done = False
    for no, line in enumerate(text.splitlines(), start=1):
        words = line.split()
        if not words or words[0] in ("c", "s"):
            if words[:2] == ["s", "UNSATISFIABLE"]:
                raise InputError(f"{path}: line {no}", "the file says UNSATISFIABLE: no model")
            continue
        if words[0] != "v":
            raise InputError(f"{path}: line {no}", "expected a model line 'v 1 -2 3 0'")
        seen = True
        for w in words[1:]:
            if done:
                raise InputError(f"{path}: line {no}", "literals after the terminating 0")
            try:
                lit = int(w)
            except ValueError:
                raise InputError(f"{path}: line {no}", f"{jsonio.show(w)} is not an integer "
                                                       "literal") from None
            if lit == 0:
                done = True
            else:
                literals.append(lit)
    if not seen:
        raise InputError(path, "no model line 'v 1 -2 3 0'")
    return literals


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.errors import InputError, ParameterError

    jsonio.check_output(args.output, protect=[args.instance, args.model])
    doc = jsonio.read_json(args.instance)
    model = read_model(args.model)
    fmt = doc.get("format") if isinstance(doc, dict) else None
    try:
        if fmt == "muexact-scene/1":
            return _scene(args, doc, model)
        return _grid(args, model)
    except ParameterError as exc:  # the model falsifies a clause: bad input
        raise InputError(args.model, exc.problem) from None


def _scene(args: argparse.Namespace, doc: object, model: list[int]) -> int:
    from muexact import jsonio
    from muexact.errors import InputError
    from muexact.planning.scenes.posesio import FORMAT
    from reductions.sat_to_scene import scene_reduction, scene_witness

    try:
        reduced, _ = scene_reduction(doc)
    except InputError as exc:
        raise InputError(f"{args.instance}: {exc.where}", exc.problem) from None
    poses = scene_witness(reduced, model)
    scene = reduced.scene
    out = {"format": FORMAT, "scene": args.instance, "poses": [list(map(float, p)) for p in poses],
           "solved": True, "interrupted": False, "planner": "witness", "mode": "swept",
           "p_max": str(scene.p_max), "cost": (len(poses) - 1) * scene.step_cost}
    jsonio.write_text(args.output, jsonio.dumps_pretty(out), protect=[args.instance, args.model])
    sys.stdout.write(f"wrote {args.output}: {len(poses) - 1} primitives from the start to the "
                     f"goal (swept mode)\n")
    return 0


def _grid(args: argparse.Namespace, model: list[int]) -> int:
    from muexact import jsonio
    from muexact.errors import InputError
    from muexact.exact.gridio import load_grid
    from reductions import reduction_info, witness_solution

    problem = load_grid(args.instance)
    try:
        reduction_info(problem)
    except InputError as exc:
        raise InputError(f"{args.instance}: {exc.where}", exc.problem) from None
    sol = witness_solution(problem, model)
    jsonio.write_text(args.output, jsonio.dumps_pretty(sol.to_json()),
                      protect=[args.instance, args.model])
    sys.stdout.write(f"wrote {args.output}: a path of {sol.cost} moves, p_coll = "
                     f"{jsonio.brief(sol.p_coll)}\n")
    return 0
