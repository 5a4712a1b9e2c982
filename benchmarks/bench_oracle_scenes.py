"""Benchmark: the continuous oracle's verdicts on four planners (and ours through plan()).

Run (from the repository root)::

    python benchmarks/bench_oracle_scenes.py [--reduced 12] [--paper 4] [--runs 2] [--seed 0]
        [--with-labels N]

Builds a scene suite (``muexact.oracle.scene_suite``): ``--reduced`` reduced random 3-SAT scenes
(two in three satisfiable) and ``--paper`` of the paper's problems at their budgets, then checks
with :func:`muexact.oracle.check_planner` (``--runs`` runs per instance, confidence 0.99):

- ``witness``: a correct planner (the reduced instances' witnesses; nothing elsewhere);
- ``teleporting``: start, then the goal box centre;
- ``risk-blind``: a reduced scene's first door of every wall, risk ignored;
- ``never``: no path, ever;
- with ``--with-labels N``: ``hybrid-astar-labels`` through ``muexact.plan`` (the certified
  guarantee; pool 2000, at most 2000 samples per test) on the first ``N`` reduced instances
  and the paper's (whose paths are judged by Clopper-Pearson bounds).

Prints one markdown table: per planner the verdict, then the verdict with
``--min-success-rate 0.5``, runs, returned paths, illegal, violations, misses, undecided and the
median seconds per run; and the first reason of each failing strict verdict (the strict verdict
is judged on the same runs).
"""

from __future__ import annotations

import argparse
import sys
import time
from fractions import Fraction
from typing import Any


def _row(name: str, rep: Any, strict: Any) -> str:
    med = "-" if rep.seconds_median is None else f"{rep.seconds_median:.3g}"
    return (f"| {name} | {rep.verdict} | {strict.verdict} | {rep.runs} | {rep.paths} | "
            f"{rep.illegal} | {rep.violations} | {rep.misses} | {rep.undecided} | {med} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reduced", type=int, default=12)
    ap.add_argument("--paper", type=int, default=4)
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--with-labels", type=int, default=0, metavar="N")
    args = ap.parse_args(argv)

    from muexact.oracle import check_planner
    from muexact.oracle.check import judge
    from muexact.oracle.scene_check import SpecPlanner
    from muexact.oracle.scene_examples import (
        RiskBlindPlanner,
        WitnessPlanner,
        never_planner,
        teleporting_planner,
    )
    from muexact.oracle.scene_suite import make_scene_instance

    t0 = time.perf_counter()
    insts = [make_scene_instance(k, "scene-reduced", seed=args.seed) for k in range(args.reduced)]
    insts += [make_scene_instance(k, "scene-paper", seed=args.seed) for k in range(args.paper)]
    print(f"{args.reduced} reduced scenes ({sum(bool(i.feasible) for i in insts)} satisfiable), "
          f"{args.paper} paper problems, {args.runs} runs each; suite built in "
          f"{time.perf_counter() - t0:.1f} s")
    planners: list[tuple[str, Any, list[Any]]] = [
        ("witness", WitnessPlanner.of(insts), insts),
        ("teleporting", teleporting_planner, insts),
        ("risk-blind", RiskBlindPlanner.of(insts), insts),
        ("never", never_planner, insts),
    ]
    if args.with_labels:
        on = [i for i in insts if i.kind == "scene-reduced"][:args.with_labels]
        on += [i for i in insts if i.kind == "scene-paper"]
        planners.append(("hybrid-astar-labels via plan()", SpecPlanner("hybrid-astar-labels"),
                         on))
    print("| planner | verdict | with --min-success-rate 0.5 | runs | paths | illegal | "
          "violations | misses | undecided | s per run (median) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    notes = []
    for name, plan, on in planners:
        rep = check_planner(plan, on, runs=args.runs, seed=args.seed)
        strict = judge(rep.rows, rep.max_violation_rate, Fraction(1, 2), rep.confidence)
        print(_row(name, rep, strict), flush=True)
        if strict.reasons:
            notes.append(f"- {name}: {strict.reasons[0]}")
    print("\n".join(notes))
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
