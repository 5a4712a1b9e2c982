"""``muexact demo [--out DIR]``: the main job on built-in examples, end to end."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

HELP = "run the built-in examples: exact risk, checked paths, pictures written to --out"

#: Further demo sections, "module:function"; each takes (out_dir: Path, write) and returns 0 or 1.
SECTIONS = (
    "muexact.commands.demo:grid_section",
    "reductions.demo:section",
    "muexact.exact.solvers.demo:section",
    "muexact.planning.demo:section",
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="demo-out", help="directory for pictures and files")


def grid_section(out: Path, write) -> int:  # type: ignore[no-untyped-def]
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


def run(args: argparse.Namespace) -> int:
    from muexact.errors import InputError
    from muexact.planning import jitcache

    jitcache.enable()  # one line on stderr if the planning section must compile its kernels

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(out), f"cannot create the directory ({exc.strerror or exc})") from None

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
