"""``muexact bench table1 --out DIR``: the paper's Table I at its scale, resumable, in parallel."""

from __future__ import annotations

import argparse
import sys

from muexact.rationals import int_arg

HELP = "benchmarks: 'table1' reruns the paper's Table I (resumable, local processes or Dask)"

TABLE1_HELP = ("rerun the paper's Table I protocol into DIR (runs.csv, table1.csv, table1.md, "
               "table1.png); a rerun with the same arguments resumes")


def _list(text: str) -> tuple[str, ...]:
    return tuple(v.strip() for v in text.split(",") if v.strip())


def add_arguments(p: argparse.ArgumentParser) -> None:
    from muexact.experiments.table1.names import EXECUTORS
    from muexact.names import HASTAR_RULES, MODES, RRT_EXPANSIONS

    sub = p.add_subparsers(dest="benchmark", metavar="BENCHMARK")
    t = sub.add_parser("table1", help=TABLE1_HELP, description=TABLE1_HELP)
    t.add_argument("--out", required=True, metavar="DIR",
                   help="folder for every output (created; nothing is written elsewhere)")
    t.add_argument("--instances", type=int_arg, default=200,
                   help="planning instances per cell (default 200, as the paper)")
    t.add_argument("--problems", default="MG-HU,MG-SU,HG-HU,BL",
                   help="comma-separated problems (default all four; BL only at p_max 0.25)")
    t.add_argument("--planners", default="rrt,hybrid-astar",
                   help="comma-separated planners (default rrt,hybrid-astar): built-in names "
                        "or any planner spec (ompl:NAME, MODULE:FUNC, FILE.py:FUNC, an entry "
                        "point)")
    t.add_argument("--tests", default=None,
                   help="comma-separated tests: sprt, ztest, designed (default sprt,ztest; "
                        "with --preset paper all three)")
    t.add_argument("--p-max", default="0.01,0.1,0.25",
                   help="comma-separated collision bounds (default 0.01,0.1,0.25)")
    t.add_argument("--guarantee", default=None,
                   help="comma-separated: none, certified (default none; with --preset paper "
                        "both)")
    t.add_argument("--preset", choices=("paper",), default=None,
                   help="paper: sprt and ztest with guarantee none (the paper's 40 cells) and "
                        "designed with certified (20 cells), the planners as the paper's code "
                        "runs them (--rrt-expand published --hastar-rules published "
                        "--primitive-duration 0.5); --tests/--guarantee filter it")
    t.add_argument("--mode", choices=MODES, default="endpoints",
                   help="check end poses only (default, as the paper) or the swept footprint")
    t.add_argument("--rrt-expand", choices=RRT_EXPANSIONS, default=None,
                   help="the RRT's expansion: one primitive per iteration (default); all of "
                        "the nearest node's at once; published: all, and a repeated node's "
                        "retested, as the paper's code (default with --preset paper)")
    t.add_argument("--hastar-rules", choices=HASTAR_RULES, default=None,
                   help="Hybrid A*'s rules: muexact's (default) or the paper's code's "
                        "(default with --preset paper; docs/hybrid_astar_vs_paper.md)")
    t.add_argument("--primitive-duration", default=None, metavar="S",
                   help="seconds each motion primitive drives (default: the scene's 0.6 s; "
                        "0.5 with --preset paper, what the paper's code drives)")
    t.add_argument("--seed", type=int_arg, default=0, help="base seed of the sweep (default 0)")
    t.add_argument("--workers", type=int_arg, default=1,
                   help="worker processes (default 1: plans run in this process)")
    t.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local processes (default) or a dask.distributed cluster")
    t.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="the Dask scheduler (default: a LocalCluster of --workers processes)")
    t.add_argument("--no-plots", action="store_true", help="skip table1.png")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark; Ctrl-C keeps every finished plan and exits 130."""
    from muexact import interrupt
    from muexact.errors import ParameterError

    if args.benchmark is None:
        raise ParameterError("BENCHMARK", "name one: table1")
    interrupt.clear()
    with interrupt.deferred():
        status = _table1(args)
    if interrupt.requested():
        interrupt.clear()
        sys.stderr.write(f"muexact bench table1: interrupted; finished plans are in "
                         f"{args.out}/runs.csv, the same command resumes\n")
        return 130
    return status


def _table1(args: argparse.Namespace) -> int:
    import contextlib
    import os

    from muexact.experiments.table1.sweep import SweepSpec
    from muexact.experiments.table1.sweep_exec import run_sweep, runs_path
    from muexact.experiments.table1.tables import write_tables
    from muexact.planning.native import jitcache

    preset = args.preset or "none"
    tests = args.tests or ("sprt,ztest,designed" if preset == "paper" else "sprt,ztest")
    guarantee = args.guarantee or ("none,certified" if preset == "paper" else "none")
    expand = args.rrt_expand or ("published" if preset == "paper" else "one")
    rules = args.hastar_rules or ("published" if preset == "paper" else "muexact")
    duration = args.primitive_duration or ("0.5" if preset == "paper" else "")
    spec = SweepSpec(instances=args.instances,
                     problems=tuple(p.upper() for p in _list(args.problems)),
                     planners=_list(args.planners), tests=_list(tests),
                     guarantees=_list(guarantee), p_max=_list(args.p_max), preset=preset,
                     mode=args.mode, seed=args.seed, rrt_expand=expand, hastar_rules=rules,
                     primitive_duration=duration)
    jitcache.enable()
    with contextlib.ExitStack() as hold:  # the folder stays held until the tables are written
        outcome = run_sweep(spec, args.out, workers=args.workers, executor=args.executor,
                            scheduler=args.scheduler, hold=hold)
        from muexact.experiments.table1.sweep import RunsFile

        runs = RunsFile(runs_path(args.out))
        rows = runs.rows
        if runs.duplicates:
            sys.stderr.write(f"muexact bench table1: warning: runs.csv repeats {runs.duplicates} "
                             "plans; each is counted once (its first row)\n")
        cells = write_tables(args.out, rows)
        if cells and not args.no_plots:
            from muexact.experiments.table1.plots import write_table1_plot

            write_table1_plot(os.path.join(args.out, "table1.png"), cells)
    rate = outcome.ran / outcome.wall_s if outcome.wall_s > 0 and outcome.ran else 0.0
    outside = sum(c["agrees"] == 0 for c in cells)
    compared = sum(c["agrees"] is not None for c in cells)
    sys.stdout.write(
        f"table1: {outcome.ran} plans run now ({rate:.1f} plans/s over {outcome.wall_s:.1f} s "
        f"wall), {outcome.before} there before, {outcome.missing} missing; {len(cells)} cells "
        f"in {os.path.join(args.out, 'table1.md')} ({outside} of {compared} outside the "
        "paper's sampling error)\n")
    return 0
