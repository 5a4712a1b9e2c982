"""``muexact plan PROBLEM``: plan a path under mixed uncertainty and certify its collision risk."""

from __future__ import annotations

import argparse
import sys

HELP = "plan with RRT or Hybrid A* under a chance constraint (exit 0 solved, 1 not solved)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("problem", help="a built-in problem (MG-HU, MG-SU, HG-HU, BL) or a scene file")
    p.add_argument("--planner", choices=("rrt", "hybrid-astar"), default="rrt",
                   help="the search algorithm (default rrt)")
    p.add_argument("--test", choices=("sprt", "ztest", "designed", "all-real", "most-likely"),
                   default="sprt", help="the chance-constraint test or a baseline (default sprt)")
    p.add_argument("--p-max", default=None,
                   help="the collision probability bound, e.g. 0.1 or 1/10 (default: the "
                        "scene's p_max)")
    p.add_argument("--alpha", default=None, help="type-I error rate (default: the paper's)")
    p.add_argument("--beta", default=None, help="type-II error rate (default: the paper's)")
    p.add_argument("--half-width", default=None,
                   help="half width of the indifference region (default: the paper's)")
    p.add_argument("--max-samples", type=int, default=None,
                   help="most world samples per test (default: the paper's)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--pool", type=int, default=1000, help="world samples in the pool (1000)")
    p.add_argument("--max-iterations", type=int, default=5000,
                   help="iteration cap of the planner (default 5000)")
    p.add_argument("--mode", choices=("swept", "endpoints"), default="swept",
                   help="check the swept footprint (default) or end poses only (as the paper)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("-o", "--output", default=None, metavar="POSES.json",
                   help="write the path as a muexact-poses/1 file (read by muexact certify)")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="write a picture (PNG, SVG or PDF by extension) with the tree")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from muexact import jsonio
    from muexact.errors import InputError
    from muexact.planning.planner_api import plan
    from muexact.planning.sceneio import BUILTIN

    options = {"alpha": args.alpha, "beta": args.beta, "half_width": args.half_width,
               "max_samples": args.max_samples}
    options = {k: v for k, v in options.items() if v is not None}
    inputs = [] if args.problem.upper() in BUILTIN else [args.problem]
    if args.output is not None:
        jsonio.check_output(args.output, protect=inputs)
    if args.plot is not None:
        jsonio.check_output(args.plot, protect=inputs + [args.output] if args.output else inputs)
    if args.plot is not None and Path(args.plot).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError(args.plot, "the picture's name must end in .png, .svg or .pdf")
    result = plan(args.problem, planner=args.planner, test=args.test, p_max=args.p_max,
                  seed=args.seed, pool=args.pool, max_iterations=args.max_iterations,
                  mode=args.mode, **options)
    if args.output is not None:
        doc = {"format": "muexact-poses/1", "scene": args.problem,
               "poses": [list(p) for p in result.poses], "solved": result.solved,
               "planner": result.planner, "test": result.test, "p_max": str(result.p_max),
               "seed": result.seed, "mode": result.mode, "cost": result.cost}
        jsonio.write_text(args.output, jsonio.dumps_pretty(doc), protect=inputs)
    if args.plot is not None:
        from muexact.planning.plot_plan import write_plan_plot

        write_plan_plot(args.plot, result, protect=inputs)
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(result.to_json()))
    else:
        head = (f"{result.problem}: {result.planner} with {result.test} at p_max = "
                f"{result.p_max} ({result.mode}, seed {result.seed})")
        if result.solved:
            pc = result.p_coll
            sys.stdout.write(
                f"{head}: solved, {len(result.poses)} poses, cost {result.cost:.3f} m\n"
                f"   {result.iterations} iterations, {result.tests} tests, {result.checks} "
                f"collision checks, search {result.time_s:.3f} s (set-up {result.setup_s:.3f} "
                f"s)\n   p_coll: estimate {pc.estimate:.4g}, certified [{pc.lower:.4g}, "
                f"{pc.upper:.4g}] at confidence {pc.confidence:g}, Monte Carlo {pc.mc:.4g}\n")
        else:
            sys.stdout.write(
                f"{head}: NOT solved after {result.iterations} iterations ({result.tests} "
                f"tests, {result.checks} collision checks, search {result.time_s:.3f} s)\n")
    return 0 if result.solved else 1
