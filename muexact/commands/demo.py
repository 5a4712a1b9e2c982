"""``muexact demo [--out DIR]``: the main job on built-in examples, end to end."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from pathlib import Path

HELP = "run the built-in examples: exact risk, checked paths, pictures written to --out"

#: Further demo sections, "module:function"; each takes (out_dir: Path, write) and returns 0 or 1.
SECTIONS = (
    "muexact.commands.demo:grid_section",
    "reductions.demo:section",
    "reductions.explorer_page:demo_section",
    "muexact.commands.demo:scene_reduction_section",
    "muexact.exact.solvers.demo:section",
    "muexact.planning.planners.demo:section",
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="demo-out",
                   help="directory for pictures and files (created; a non-empty one that an "
                        "earlier demo did not write needs --force)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder (its other files are left alone)")


def grid_section(out: Path, write: Callable[[str], object]) -> int:
    """The MUFPP-S example: a known path, checked, its exact p_coll, a picture."""
    from muexact import jsonio
    from muexact.exact.check import check_solution
    from muexact.exact.examples import demo_grid, demo_path
    from muexact.exact.gridio import dump_grid
    from muexact.exact.render import render_grid
    from muexact.exact.solution import Solution

    problem = demo_grid()
    path = demo_path()
    write(f"== MUFPP-S example: {problem.extra['name']} ({problem.width} x {problem.height}, "
          f"{len(problem.maps)} maps, p_max = {problem.p_max})\n")
    for i, m in enumerate(problem.maps):
        for j, s in enumerate(m.scenarios):
            cells = sorted(c for o in s.obstacles for c in o.cells)
            write(f"   map {i} ({m.name}) scenario {j} p={s.p}: {s.name}, cells {cells}\n")
    dump_grid(problem, out / "demo-grid.json")
    sol = Solution(status="feasible", path=tuple(path), method="hand-made")
    report = check_solution(problem, sol)
    full = Solution(status="feasible", path=tuple(path), p_coll=report.p_coll, cost=report.cost,
                    method="hand-made")
    jsonio.write_text(out / "demo-path.json", jsonio.dumps_pretty(full.to_json()))
    write(f"   path ({report.cost} moves): {[list(a) for a in path]}\n")
    for c in report.claims:
        write(f"   {'ok  ' if c.holds else 'FAIL'} {c.claim}\n")
    write(f"   exact p_coll = {report.p_coll}  (p_max = {problem.p_max})\n")
    render_grid(problem, out / "demo-grid.svg", path=path, title="demo: two doors, a safe path")
    render_grid(problem, out / "demo-grid.png", path=path, title="demo: two doors, a safe path")
    write(f"   wrote {out / 'demo-grid.json'}, {out / 'demo-path.json'}, "
          f"{out / 'demo-grid.svg'}, {out / 'demo-grid.png'}\n")
    return 0 if report.valid else 1


def scene_reduction_section(out: Path, write: Callable[[str], object]) -> int:
    """Reduce ``(¬x1 ∨ x2) ∧ (x1 ∨ ¬x2)`` to a scene, let Hybrid A* (z-test) find a safe path
    (the witness map's path if it finds none), decode it back to a model and draw it; 0 when the
    path is exactly within ``p_max`` and decodes to a model.
    """
    from muexact import jsonio
    from muexact.planning.check.certify import certify_path
    from muexact.planning.planner_api import plan
    from reductions import CNF
    from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene, scene_witness
    from reductions.scene_picture import render_scene

    cnf = CNF(2, ((-1, 2), (1, -2)))
    title = "(¬x1 ∨ x2) ∧ (x1 ∨ ¬x2)"
    reduced = reduce_cnf_to_scene(cnf, name=f"{title} as a scene")
    scene = reduced.scene
    x0, y0, x1, y1 = scene.region
    write(f"== 3-SAT -> scene: {title} -> {x1 - x0:.1f} x {y1 - y0:.1f} m, "
          f"{len(reduced.strips)} walls, p_max = {scene.p_max} (a witness has exact risk "
          f"{reduced.probabilities.witness}, any other path >= "
          f"{reduced.probabilities.nonwitness})\n")
    found = plan(scene, planner="hybrid-astar", test="ztest", seed=0, max_iterations=3000,
                 mc_samples=1000)
    if found.solved and found.poses:
        poses, who = found.poses, f"Hybrid A* with the z-test ({found.iterations} iterations)"
    else:
        poses = tuple(tuple(p) for p in scene_witness(reduced, [1, 2]))
        who = f"the witness map (Hybrid A* found no path in {found.iterations} iterations)"
    r = certify_path(scene, poses, mode="swept", mc_samples=1000)
    d = decode_scene_path(reduced, poses)
    write(f"   path by {who}: {len(poses) - 1} primitives, exact p_coll (swept) = "
          f"{r.exact_upper}\n")
    decoded = d.assignment.dimacs() if d.ok and d.assignment else f"nothing: {d.reason}"
    write(f"   the path decodes to {decoded}\n")
    jsonio.write_text(out / "reduction-scene.json", jsonio.dumps_pretty(reduced.document()))
    render_scene(reduced, out / "reduction-scene.png", poses=poses, title=f"{title}: {who}")
    write(f"   wrote {out / 'reduction-scene.json'}, {out / 'reduction-scene.png'}\n")
    ok = d.ok and d.assignment is not None and cnf.first_falsified(d.assignment.values) is None
    return 0 if (ok and r.exact_upper is not None and scene.p_max is not None
                 and r.exact_upper <= scene.p_max) else 1


def run(args: argparse.Namespace) -> int:
    from muexact import files
    from muexact.planning.native import jitcache

    # the rule of every output folder: a user's non-empty folder is refused without --force
    out = Path(files.output_folder(args.out, "demo", force=args.force))
    jitcache.enable()  # one line on stderr if the planning section must compile its kernels

    def write(text: str) -> None:
        sys.stdout.write(text)
        sys.stdout.flush()

    status = 0
    for spec in SECTIONS:
        modname, fname = spec.split(":")
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name and modname.startswith(exc.name):
                continue  # that layer is not installed in this build
            raise
        status |= getattr(mod, fname)(out, write)
    write("demo finished: " + ("all checks passed\n" if status == 0 else "a check FAILED\n"))
    return status
