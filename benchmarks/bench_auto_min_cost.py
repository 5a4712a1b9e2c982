"""Benchmark: ``solve(..., "min-cost")`` on reduced SATLIB uf20 formulas, ``auto`` against ``sat``
and against label-setting alone (docs/solvers.md, issue 21 item 17).

Each formula is reduced (``reductions.reduce_cnf``, as ``muexact reduce`` does) and solved in
process: ``auto`` (labels give up once one placement holds more than ``MAX_SETTLED`` labels, then
``sat`` answers), ``sat``, and ``bnb`` (label setting, the old ``auto``'s first step) under a time
limit. Times are wall-clock seconds of ``solve`` alone; medians over the formulas.

Run: ``python benchmarks/bench_auto_min_cost.py --satlib DIR [--count N] [--labels-limit S]``
with ``DIR`` holding ``uf20-91/uf20-0*.cnf`` (SATLIB's uf20-91 set).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from muexact.exact.solvers import solve
from reductions import load_dimacs, reduce_cnf


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--satlib", required=True, help="folder holding uf20-91/")
    ap.add_argument("--count", type=int, default=10, help="formulas (default 10)")
    ap.add_argument("--labels-limit", type=float, default=20.0,
                    help="seconds given to label setting alone (default 20)")
    args = ap.parse_args()
    files = sorted((Path(args.satlib) / "uf20-91").glob("uf20-0*.cnf"),
                   key=lambda p: int(p.stem.split("-")[1]))[:args.count]
    auto_s, sat_s, lab_s, lab_done = [], [], [], 0
    for f in files:
        problem = reduce_cnf(load_dimacs(f))
        t = time.perf_counter()
        a = solve(problem, "min-cost", "auto")
        auto_s.append(time.perf_counter() - t)
        t = time.perf_counter()
        s = solve(problem, "min-cost", "sat")
        sat_s.append(time.perf_counter() - t)
        assert (a.status, a.cost) == (s.status, s.cost), f.name
        t = time.perf_counter()
        b = solve(problem, "min-cost", "bnb", time_limit=args.labels_limit, certify=False)
        lab_s.append(time.perf_counter() - t)
        lab_done += b.status != "unknown"
        print(f"{f.name}: {a.status} cost {a.cost}, auto {auto_s[-1]:.2f} s ({a.method}), "
              f"sat {sat_s[-1]:.2f} s, labels {b.status} after {lab_s[-1]:.1f} s", flush=True)
    print(f"{len(files)} formulas: auto median {statistics.median(auto_s):.2f} s (max "
          f"{max(auto_s):.2f}), sat median {statistics.median(sat_s):.2f} s (max "
          f"{max(sat_s):.2f}); labels alone answered {lab_done} of {len(files)} within "
          f"{args.labels_limit:g} s")


if __name__ == "__main__":
    main()
