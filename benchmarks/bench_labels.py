"""Benchmark: Hybrid A* with risk labels against Hybrid A* (reduced 3-SAT scenes, four problems).

Run (from the repository root)::

    python benchmarks/bench_labels.py reduced [--sat 40] [--unsat 20] [--settings paper,fine]
        [--planners hybrid-astar-labels] [--weight 2] [--pick 7]
    python benchmarks/bench_labels.py problems [--seeds 30] [--worlds 20000] [--tests sprt]

``reduced``: random 3-CNF formulas of 3-6 variables (satisfiable and not, by python-sat; seed 0),
each reduced to a scene (``reductions.sat_to_scene``) and planned once (seed 0, swept mode, the
certified guarantee, ``--max-iterations`` 200 000) by ``hybrid-astar-labels`` and
``hybrid-astar`` with the tests' ``paper`` settings (pool 1000, the SPRT's defaults) and ``fine``
ones (pool 4000, at most 4000 samples per test). A satisfiable formula counts as solved when the
path decodes (``decode_scene_path``) to an assignment python-sat confirms; an unsatisfiable one
must return nothing. Prints one markdown table, with the time per formula.

``problems``: the Table I protocol's cells (MG-HU, MG-SU, HG-HU at ``p_max`` 0.01, 0.1, 0.25, BL
at 0.25; end poses, pool 1000, 5000 iterations), the certified guarantee, ``--seeds`` plans per
cell and planner on the same seeds, each returned path's true ``p_coll`` from the calibration
benchmark's independent shapely truth (``tests/shapely_truth.py``). Prints per cell: solved
share of each planner and the paper's SPRT shares (``benchmarks/data/anchors``), paths above
``p_max`` by the truth, the median cost ratio on instances both solved, the median time per
plan of each (seed by seed, the planners in turn) and their ratio. ``--no-truth`` skips the
truth (a timing run).
"""

from __future__ import annotations

import argparse
import collections
import csv
import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

PLANNERS = ("hybrid-astar-labels", "hybrid-astar")
SETTINGS = {"paper": {"pool": 1000}, "fine": {"pool": 4000, "max_samples": 4000}}


def formulas(n_sat: int, n_unsat: int, seed: int = 0) -> tuple[list, list]:
    """Random 3-CNF formulas of 3-6 variables: ``n_sat`` satisfiable, ``n_unsat`` not."""
    from pysat.solvers import Solver

    from reductions import CNF

    rng = random.Random(seed)
    sat: list = []
    unsat: list = []
    while len(sat) < n_sat or len(unsat) < n_unsat:
        n = rng.randint(3, 6)
        want_sat = len(sat) < n_sat and (len(unsat) >= n_unsat or rng.random() < 0.5)
        m = rng.randint(n, 2 * n) if want_sat else rng.randint(5 * n, 7 * n)
        cnf = CNF(n, tuple(tuple(v if rng.random() < 0.5 else -v
                                 for v in rng.sample(range(1, n + 1), 3)) for _ in range(m)))
        with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
            ok = s.solve()
        if ok and len(sat) < n_sat:
            sat.append(cnf)
        elif not ok and len(unsat) < n_unsat:
            unsat.append(cnf)
    return sat, unsat


def reduced(args: argparse.Namespace) -> None:
    import numpy as np
    from pysat.solvers import Solver

    from muexact.planning.planner_api import plan
    from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene

    sat, unsat = formulas(args.sat, args.unsat)
    if args.pick:  # only these satisfiable formulas (indices into the 40), no unsatisfiable
        sat, unsat = [sat[int(i)] for i in args.pick.split(",")], []
    rows = []
    for name in args.settings.split(","):
        for planner in args.planners.split(","):
            got = {"sat": 0, "unsat_err": 0, "bad": 0, "t_sat": [], "t_unsat": [], "it": [],
                   "stops": collections.Counter()}
            for verdict, fs in (("sat", sat), ("unsat", unsat)):
                for cnf in fs:
                    red = reduce_cnf_to_scene(cnf)
                    opts = ({"labels_per_cell": args.labels_per_cell,
                             "max_labels": args.max_labels, "weight": args.weight,
                             "ties": args.ties}
                            if planner == "hybrid-astar-labels" else None)
                    r = plan(red.scene, planner=planner, seed=0, max_iterations=args.iterations,
                             planner_options=opts, **SETTINGS[name])
                    got["t_" + verdict].append(r.time_s)
                    got["stops"][f"{verdict} {r.stop_reason}"] += 1
                    print(f"{name} {planner} {verdict} n={cnf.num_vars} m={len(cnf.clauses)}: "
                          f"solved={r.solved} stop={r.stop_reason} iterations={r.iterations} "
                          f"time={r.time_s:.2f} s",
                          file=sys.stderr, flush=True)
                    if verdict == "sat":
                        got["it"].append(r.iterations)
                    if not r.solved:
                        continue
                    if verdict == "unsat":
                        got["unsat_err"] += 1
                        continue
                    dec = decode_scene_path(red, np.asarray(r.poses))
                    lits = list(dec.assignment.literals()) if dec.ok else None
                    with Solver(name="glucose4",
                                bootstrap_with=[list(c) for c in cnf.clauses]) as s:
                        ok = lits is not None and s.solve(assumptions=lits)
                    got["sat" if ok else "bad"] += 1
            rows.append((name, planner, got))
            print(f"{name} {planner}: {got['sat']}/{len(sat)} sat solved, "
                  f"{got['unsat_err']}/{len(unsat)} unsat returned", file=sys.stderr)
    print(f"| settings | planner | satisfiable solved (of {len(sat)}) | bad decodes | "
          f"unsatisfiable with a path (of {len(unsat)}) | median time, sat (s) | max (s) | "
          "median time, unsat (s) | median iterations, sat | stop reasons |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for name, planner, g in rows:
        print(f"| {name} | {planner} | {g['sat']} | {g['bad']} | {g['unsat_err']} | "
              f"{statistics.median(g['t_sat']) if g['t_sat'] else 0:.2f} | "
              f"{max(g['t_sat'], default=0):.2f} | "
              f"{statistics.median(g['t_unsat']) if g['t_unsat'] else 0:.2f} | "
              f"{statistics.median(g['it']) if g['it'] else 0:.0f} | "
              + ", ".join(f"{k}: {v}" for k, v in sorted(g["stops"].items())) + " |")


def _anchors() -> dict[tuple[str, str, str], float]:
    path = Path(__file__).resolve().parent / "data" / "anchors" / "table1_paper.csv"
    with path.open() as fh:
        return {(r["p_max"], r["problem"], r["planner"]): float(r["solved_percent"])
                for r in csv.DictReader(fh) if r["test"] == "SPRT"}


def run_one(cell: tuple[str, str, str, str], seed: int, worlds: int,
            labels_per_cell: int | None = None, truth: bool = True) -> dict:
    """One certified plan of a cell and, if solved, its truth (as ``bench_calibration``'s)."""
    import zlib

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from shapely_truth import true_p_coll

    from muexact.planning.planner_api import plan

    p_max, problem, planner, test = cell
    opts = ({"labels_per_cell": labels_per_cell}
            if labels_per_cell and planner == "hybrid-astar-labels" else None)
    r = plan(problem, planner=planner, test=test, p_max=p_max, seed=seed, mode="endpoints",
             guarantee="certified", confidence=0.99, planner_options=opts)
    row = {"solved": int(r.solved), "time_s": r.time_s, "cost": r.cost, "violation": 0,
           "truth": None, "se": None}
    if r.solved and truth:
        key = zlib.crc32(f"{p_max}|{problem}|{planner}|{test}|certified|{seed}".encode())
        t = true_p_coll(r.scene, r.poses, worlds, seed=key)
        row.update(truth=t.estimate, se=t.stderr, violation=int(t.estimate > float(p_max)))
    return row


def problems(args: argparse.Namespace) -> None:
    from bench_calibration import PROBLEMS

    paper = _anchors()
    out = []
    t0 = time.time()
    for p_max in args.p_max.split(","):
        for problem in PROBLEMS[p_max]:
            for test in args.tests.split(","):
                res: dict = {pl: [] for pl in PLANNERS}
                for s in range(args.seeds):  # the planners in turn, so load drifts hit both
                    for pl in PLANNERS:
                        res[pl].append(run_one((p_max, problem, pl, test), s, args.worlds,
                                               args.labels_per_cell, not args.no_truth))
                out.append(_cell_row(p_max, problem, test, res, paper))
                print(out[-1], f"({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    print("| p_max | problem | test | labels solved | HA* solved | paper HA* SPRT | paper RRT "
          "SPRT | labels above p_max | HA* above p_max | cost labels / HA* (median, both "
          "solved) | time labels (median s) | time HA* (median s) | time ratio |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: "
          "| ---: |")
    for row in out:
        print(row)


def _cell_row(p_max: str, problem: str, test: str, res: dict, paper: dict) -> str:
    """One markdown row of the ``problems`` table."""
    lab, ha = res[PLANNERS[0]], res[PLANNERS[1]]
    n = len(lab)
    ratios = [a["cost"] / b["cost"] for a, b in zip(lab, ha, strict=True)
              if a["solved"] and b["solved"]]
    ratio = f"{statistics.median(ratios):.3f} ({len(ratios)})" if ratios else "-"
    t_lab = statistics.median(r["time_s"] for r in lab)
    t_ha = statistics.median(r["time_s"] for r in ha)
    return (f"| {p_max} | {problem} | {test} | "
            f"{100 * sum(r['solved'] for r in lab) / n:.0f} % "
            f"| {100 * sum(r['solved'] for r in ha) / n:.0f} % | "
            f"{paper.get((p_max, problem, 'HA*'), float('nan')):.0f} % | "
            f"{paper.get((p_max, problem, 'RRT'), float('nan')):.0f} % | "
            f"{sum(r['violation'] for r in lab)} | {sum(r['violation'] for r in ha)} | "
            f"{ratio} | {t_lab:.3f} | {t_ha:.3f} | {t_lab / t_ha:.1f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="part", required=True)
    r = sub.add_parser("reduced")
    r.add_argument("--sat", type=int, default=40)
    r.add_argument("--unsat", type=int, default=20)
    r.add_argument("--settings", default="paper,fine")
    r.add_argument("--planners", default=",".join(PLANNERS))
    r.add_argument("--iterations", type=int, default=200_000)
    r.add_argument("--labels-per-cell", type=int, default=64,
                   help="the label planner's labels_per_cell (default 64 here)")
    r.add_argument("--max-labels", type=int, default=200_000,
                   help="the label planner's max_labels (default 200 000, the planner's)")
    r.add_argument("--weight", type=float, default=1.0,
                   help="the label planner's weight on h (default 1: optimal on its lattice)")
    r.add_argument("--ties", default="first", help="the label planner's ties (first, last)")
    r.add_argument("--pick", default="",
                   help="comma-separated indices of satisfiable formulas to plan alone")
    p = sub.add_parser("problems")
    p.add_argument("--seeds", type=int, default=30)
    p.add_argument("--worlds", type=int, default=20_000)
    p.add_argument("--tests", default="sprt")
    p.add_argument("--p-max", default="0.01,0.1,0.25", help="the cells' p_max, in this order")
    p.add_argument("--labels-per-cell", type=int, default=None,
                   help="the label planner's labels_per_cell (default: the planner's)")
    p.add_argument("--no-truth", action="store_true",
                   help="skip the independent truth (the above-p_max columns then read 0)")
    args = ap.parse_args(argv)
    (reduced if args.part == "reduced" else problems)(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
