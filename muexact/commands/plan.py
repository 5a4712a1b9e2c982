"""``muexact plan PROBLEM``: plan a path under mixed uncertainty and certify its collision risk."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

from muexact.rationals import int_arg

HELP = "plan with RRT or Hybrid A* under a chance constraint (exit 0 solved, 1 not solved)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("problem", help="a built-in problem (MG-HU, MG-SU, HG-HU, BL) or a scene file")
    from muexact.names import GUARANTEES, MODES, PLAN_TESTS, RRT_EXPANSIONS
    from muexact.planning.registry import PLANNERS  # plain names: no numpy, no numba

    p.add_argument("--planner", default="rrt", metavar="SPEC",
                   help=f"the search: {', '.join(PLANNERS)} (default rrt; greedy is the docs' "
                        "example), ompl:NAME, MODULE:FUNC, FILE.py:FUNC or a muexact.planners "
                        "entry point (docs/planning.md)")
    p.add_argument("--rrt-expand", choices=RRT_EXPANSIONS, default=None,
                   help="--planner rrt only: ask one primitive per iteration (default), test "
                        "all of the nearest node's at once (all), or that and a repeated node's "
                        "again on fresh draws, as the paper's code (published)")
    p.add_argument("--test", choices=PLAN_TESTS,
                   default="sprt", help="the chance-constraint test or a baseline (default sprt)")
    p.add_argument("--p-max", default=None,
                   help="the collision probability bound, e.g. 0.1 or 1/10 (default: the "
                        "scene's p_max)")
    p.add_argument("--alpha", default=None, help="type-I error rate (default: the paper's)")
    p.add_argument("--beta", default=None, help="type-II error rate (default: the paper's)")
    p.add_argument("--half-width", default=None,
                   help="half width of the indifference region (default: the paper's)")
    p.add_argument("--max-samples", type=int_arg, default=None,
                   help="most world samples per test (default: the paper's)")
    p.add_argument("--seed", type=int_arg, default=0, help="random seed (default 0)")
    p.add_argument("--pool", type=int_arg, default=1000, help="world samples in the pool (1000)")
    p.add_argument("--max-iterations", type=int_arg, default=5000,
                   help="iteration cap of the planner (default 5000)")
    p.add_argument("--mode", choices=MODES, default="swept",
                   help="check the swept footprint (default) or end poses only (as the paper)")
    p.add_argument("--guarantee", choices=GUARANTEES, default="certified",
                   help="certified (default): a path is returned only if fresh samples certify "
                        "p_coll <= p_max at --confidence; none: the paper's protocol")
    p.add_argument("--confidence", default="0.99",
                   help="confidence of the certification (default 0.99)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("-o", "--output", default=None, metavar="POSES.json",
                   help="write the path as a muexact-poses/1 file (read by muexact certify)")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="write a picture (PNG, SVG or PDF by extension) with the tree")


#: library parameter -> the flag a user types (errors name the flag, not the parameter)
FLAGS = {"p_max": "--p-max", "alpha": "--alpha", "beta": "--beta", "half_width": "--half-width",
         "max_samples": "--max-samples", "seed": "--seed", "pool": "--pool",
         "max_iterations": "--max-iterations", "mode": "--mode", "planner": "--planner",
         "test": "--test", "guarantee": "--guarantee", "confidence": "--confidence",
         "planner_options": "--rrt-expand", "expand": "--rrt-expand"}


@contextmanager
def named_flags(flags: dict[str, str]) -> Iterator[None]:
    """Re-raise a library error about parameter ``p_max`` as one about the flag ``--p-max``."""
    from muexact.errors import InputError

    try:
        yield
    except InputError as exc:
        flag = flags.get(exc.where)
        if flag is None:
            raise
        raise type(exc)(flag, exc.problem) from None


#: the text of each stop reason (muexact.planning.contract.STOP_REASONS) in the output
STOPPED = {"goal": "goal reached", "exhausted": "open list exhausted (nothing left to expand)",
           "iteration-limit": "iteration limit reached (--max-iterations)",
           "time-limit": "time limit reached", "interrupted": "interrupted (Ctrl-C)",
           "limit": "a limit of the planner reached",
           "goal-refused": "the planner stopped on a goal candidate the certification refused"}
#: an RRT has no open list: its tree stops growing when every node's every primitive was asked
RRT_EXHAUSTED = "the tree cannot grow (every primitive of every node asked)"


def stop_text(reason: str | None, planner: str) -> str:
    """The words for ``reason`` in ``muexact plan``'s text output."""
    if reason == "exhausted" and planner.startswith("rrt"):
        return RRT_EXHAUSTED
    return STOPPED.get(reason or "", reason or "reason unknown")


def _confidence(text: str) -> float:
    """``--confidence`` read exactly (``parse_rational``), handed on as the float it rounds to."""
    from muexact.errors import InputError
    from muexact.rationals import parse_rational

    try:
        value = parse_rational(text)
    except (ValueError, ZeroDivisionError) as exc:
        raise InputError("--confidence", f"{text!r} is not a number ({exc})") from None
    if not 0 < value < 1:
        raise InputError("--confidence", f"must lie strictly between 0 and 1, got {text}")
    return float(value)


def _same_target(a: str, b: str) -> bool:
    """Whether two output names are one file (the same path, a symlink or a hard link)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def run(args: argparse.Namespace) -> int:
    """Plan, write ``-o`` / ``--plot``, print; Ctrl-C stops the search and still writes them.

    The work runs inside :func:`muexact.interrupt.deferred`, so a Ctrl-C never lands inside a
    compiled kernel or an import: the search stops at its next iteration, the outputs are
    written (``interrupted: true``, the path only if one was found before) and the exit code is
    130.
    """
    from muexact import interrupt

    interrupt.clear()
    with interrupt.deferred():
        status = _run(args)
    if interrupt.requested():
        interrupt.clear()
        return 130
    return status


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from muexact import interrupt, jsonio
    from muexact.errors import InputError
    from muexact.planning.native import jitcache
    from muexact.planning.planner_api import plan
    from muexact.planning.scenes.posesio import poses_document
    from muexact.planning.scenes.sceneio import BUILTIN
    from muexact.sequential import store

    options = {"alpha": args.alpha, "beta": args.beta, "half_width": args.half_width,
               "max_samples": args.max_samples}
    options = {k: v for k, v in options.items() if v is not None}
    planner_options = None
    if args.rrt_expand is not None:
        if args.planner != "rrt":
            raise InputError("--rrt-expand", f"applies to --planner rrt only, not "
                                             f"{args.planner}")
        planner_options = {"expand": args.rrt_expand}
    builtin = args.problem.upper() in BUILTIN
    inputs = [] if builtin else [args.problem]
    target = args.planner.rpartition(":")[0]
    if target.endswith(".py") or os.sep in target:  # a FILE.py:FUNC planner is an input too
        inputs.append(target)
    if args.output is not None and args.plot is not None and _same_target(args.output,
                                                                           args.plot):
        raise InputError("--plot", f"names the same file as -o ({args.plot}): refusing to "
                                   "overwrite one output with the other")
    if args.output is not None:
        jsonio.check_output(args.output, protect=inputs)
    if args.plot is not None:
        jsonio.check_output(args.plot, protect=inputs)
    if args.plot is not None and Path(args.plot).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError(args.plot, "the picture's name must end in .png, .svg or .pdf")
    jitcache.enable()
    store.enable()  # a designed test designed now says so on stderr
    with named_flags(FLAGS):
        result = plan(args.problem, planner=args.planner, test=args.test, p_max=args.p_max,
                      seed=args.seed, pool=args.pool, max_iterations=args.max_iterations,
                      mode=args.mode, guarantee=args.guarantee,
                      confidence=_confidence(args.confidence),
                      planner_options=planner_options, **options)
    if args.output is not None:
        doc = poses_document(result, args.problem.upper() if builtin else args.problem)
        jsonio.write_text(args.output, jsonio.dumps_pretty(doc), protect=inputs)
    if args.plot is not None:
        from muexact.planning.scenes.plot_plan import write_plan_plot

        write_plan_plot(args.plot, result, protect=inputs)
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(result.to_json()))
    else:
        head = (f"{result.problem}: {result.planner} with {result.test} at p_max = "
                f"{result.p_max} ({result.mode}, seed {result.seed})")
        stopped = " (interrupted)" if result.interrupted else ""
        if result.solved:
            pc = result.p_coll
            sys.stdout.write(
                f"{head}: solved{stopped}, {len(result.poses)} poses, cost {result.cost:.3f} m\n"
                f"   {result.iterations} iterations, {result.tests} tests, {result.checks} "
                f"collision checks, search {result.time_s:.3f} s (set-up {result.setup_s:.3f} "
                "s)\n")
            if pc is None:
                sys.stdout.write("   p_coll: not certified (interrupted)\n")
            else:
                sys.stdout.write(
                    f"   p_coll: estimate {pc.estimate:.4g}, certified [{pc.lower:.4g}, "
                    f"{pc.upper:.4g}] at confidence {pc.confidence:g}, Monte Carlo "
                    f"{pc.mc:.4g}\n")
                if result.guarantee == "certified":
                    sys.stdout.write(f"   admitted by the gate at try {result.gate_tries} "
                                     f"(overall confidence {result.confidence:g}, gate "
                                     f"{result.gate_s:.3f} s of the search)\n")
        else:
            verb = "interrupted, NOT solved" if result.interrupted else "NOT solved"
            why = stop_text(result.stop_reason, result.planner)
            sys.stdout.write(
                f"{head}: {verb} after {result.iterations} iterations: {why}; {result.tests} "
                f"tests, {result.checks} collision checks, search {result.time_s:.3f} s\n")
            if result.gate_tries:
                sys.stdout.write(f"   {result.gate_tries} goal candidates refused by the gate "
                                 f"(certified p_coll not <= p_max on fresh samples)\n")
    sys.stdout.flush()
    pc = result.p_coll  # both verdicts below need one
    if result.solved and pc is not None and result.certified_unsafe:  # only --guarantee none
        sys.stderr.write(f"muexact plan: the returned path is certified UNSAFE: p_coll >= "
                         f"{pc.lower:.4g} > p_max = {result.p_max} at confidence "
                         f"{pc.confidence:g} (--guarantee none)\n")
    elif result.solved and pc is not None and result.certification == "undecided":
        sys.stderr.write(f"muexact plan: the returned path is NOT certified safe: certified "
                         f"p_coll in [{pc.lower:.4g}, {pc.upper:.4g}], "
                         f"whose upper bound is above p_max = {result.p_max} at confidence "
                         f"{pc.confidence:g} (--guarantee none)\n")  # only --guarantee none
    if result.interrupted or interrupt.requested():
        wrote = [f for f in (args.output, args.plot) if f is not None]
        sys.stderr.write("muexact plan: interrupted" + (f"; wrote {', '.join(wrote)}"
                                                        if wrote else "") + "\n")
        return 130
    return 0 if result.solved else 1
