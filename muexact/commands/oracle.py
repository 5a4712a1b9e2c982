"""``muexact oracle``: check a planner (a Python function or any program) against exact answers."""

from __future__ import annotations

import argparse
import os
import sys

from muexact.rationals import float_arg, int_arg

HELP = ("check a planner against exact ground truth: legal paths, risk budget kept, misses "
        "(exit 0 pass, 1 fail, 2 bad input)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--planner", metavar="MODULE:FUNC",
                     help="a function plan(problem, p_max, seed) -> path or None "
                          "(MODULE or FILE.py, a colon, the function name); on scenes the "
                          "path is a list of [x, y, theta] poses")
    who.add_argument("--search", metavar="SPEC",
                     help="scene suites: any planner spec of muexact plan --planner (a "
                          "built-in, ompl:NAME, MODULE:FUNC, FILE.py:FUNC, an entry point), "
                          "run through muexact.plan with the certified guarantee")
    who.add_argument("--command", metavar="CMD", dest="shell_command",
                     help="a shell command line; {instance} {p_max} {seed} {solution} are "
                          "replaced; it writes a solution document (a grid) or a "
                          "muexact-poses/1 file (a scene; its \"motion\" says how its poses "
                          "are joined, as muexact certify reads it) to {solution}")
    on = p.add_mutually_exclusive_group(required=True)
    on.add_argument("--suite", metavar="DIR", help="a folder written by muexact suite")
    on.add_argument("--generate", type=int_arg, metavar="N",
                    help="generate N instances (as muexact suite --count N --seed S would)")
    p.add_argument("--kinds", default=None, metavar="K,...",
                   help="with --generate: the kinds, as muexact suite --kinds (default "
                        "random,reduced)")
    p.add_argument("--seed", type=int_arg, default=0, metavar="S",
                   help="seed of the runs (and of --generate) (default 0)")
    p.add_argument("--runs", type=int_arg, default=4, metavar="K",
                   help="runs per instance (default 4)")
    p.add_argument("--max-violation-rate", default="0", metavar="R",
                   help="the planner's declared tolerance of paths over p_max (default 0)")
    p.add_argument("--min-success-rate", default=None, metavar="S",
                   help="judge misses: fail when the success rate is credibly below S")
    p.add_argument("--confidence", default="0.99", metavar="C",
                   help="one-sided confidence of the Clopper-Pearson bounds (default 0.99)")
    p.add_argument("--timeout", type=float_arg, default=60.0, metavar="SECONDS",
                   help="time limit of one --command run (default 60)")
    p.add_argument("--workers", type=int_arg, default=1, metavar="W",
                   help="planner runs in parallel processes (default 1)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("-o", "--output", metavar="REPORT.json", help="write the report to this file")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from muexact import jsonio
    from muexact.errors import ParameterError
    from muexact.names import SCENE_KINDS
    from muexact.oracle import check, runner, stats, suite

    tol = stats.check_rate(args.max_violation_rate, "--max-violation-rate")
    need = None if args.min_success_rate is None else stats.check_rate(args.min_success_rate,
                                                                       "--min-success-rate")
    conf = stats.check_confidence(args.confidence, "--confidence")
    for flag, v in (("--runs", args.runs), ("--workers", args.workers)):
        if v < 1:
            raise ParameterError(flag, f"must be at least 1, got {v}")
    if args.seed < 0:
        raise ParameterError("--seed", f"must be a non-negative integer, got {args.seed}")
    # -o never replaces a file the oracle reads: the suite's answers and instances, the planner
    protect: list[str | os.PathLike[str]] = []
    if args.suite is not None:
        protect += suite.suite_files(args.suite)
    for spec in (args.planner, args.search):
        if spec is not None and ":" in spec:
            target = spec.rpartition(":")[0]
            if target.endswith(".py") or os.sep in target:
                protect.append(target)
    if args.output:
        jsonio.check_output(args.output, protect)
    if args.kinds is not None and args.generate is None:
        raise ParameterError("--kinds", "applies to --generate only (a suite has its kinds)")
    if args.shell_command is not None:
        plan: object = runner.CommandPlanner(args.shell_command, args.timeout)
    elif args.search is not None:
        from muexact.commands.plan import named_flags
        from muexact.oracle.scene_check import SpecPlanner
        from muexact.planning.planner_spec import resolve_planner

        with named_flags({"planner": "--search"}):
            resolve_planner(args.search)  # bad input is found before any work
        plan = SpecPlanner(args.search)
    else:
        runner.load_planner(args.planner)  # bad input is found before any work
        plan = args.planner
    if args.suite is not None:
        instances = suite.load_suite(args.suite)
    else:
        if args.generate < 1:
            raise ParameterError("--generate", f"must be at least 1, got {args.generate}")
        kinds = suite.SUITE_KINDS if args.kinds is None else \
            [k.strip() for k in args.kinds.split(",") if k.strip()]
        with tqdm(total=args.generate, desc="instances", disable=None) as bar:
            instances = suite.generate(args.generate, seed=args.seed, kinds=kinds,
                                       progress=bar.update)
    if args.search is not None and not all(i.kind in SCENE_KINDS for i in instances):
        raise ParameterError("--search", "runs on scene instances only (muexact suite --kinds "
                                         "scene-reduced,scene-paper); on grids use --planner")
    with tqdm(total=len(instances) * args.runs, desc="runs", disable=None) as bar:
        report = check.check_planner(plan, instances, runs=args.runs, max_violation_rate=tol,
                                     min_success_rate=need, confidence=conf, seed=args.seed,
                                     workers=args.workers, progress=bar.update)
    text = jsonio.dumps_pretty(report.to_json())
    if args.output:
        jsonio.write_text(args.output, text, protect)
    sys.stdout.write(text if args.json else report.summary() + "\n")
    return 0 if report.passed else 1
