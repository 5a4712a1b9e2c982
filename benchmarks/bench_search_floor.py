"""The search's floor (issue 15): checks needed x the cost of one check in the compiled kernel.

Run: ``python benchmarks/bench_search_floor.py [--seeds 30]``. For the two cells of the issue's
quiet rows (the paper's protocol: ``--mode endpoints --guarantee none``) it plans ``--seeds``
seeds, timing every call of the compiled test (``kernels.test_batch``, wrapped here, dispatch
included). The cost of one check is the kernel's total time over its total checks; a plan's
floor is its checks times that cost; the median search time is compared with the median floor
and with the paper's code (its quiet medians from the issue: 28.7 s and 24.7 s).
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

from tqdm import tqdm

from muexact.planning import kernels
from muexact.planning.planner_api import plan

#: (problem, planner, p_max) -> the paper's code, quiet median search seconds (issue 15)
CELLS = {("MG-SU", "rrt", "0.1"): 28.7, ("HG-HU", "hybrid-astar", "0.01"): 24.7}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=30)
    args = ap.parse_args()
    inner = kernels.test_batch
    spent = [0.0]

    def timed(*a: Any) -> Any:
        t0 = time.perf_counter()
        out = inner(*a)
        spent[0] += time.perf_counter() - t0
        return out

    for (problem, planner, p_max), paper in CELLS.items():
        opts = dict(planner=planner, p_max=p_max, mode="endpoints", guarantee="none",
                    certify=False)
        plan(problem, seed=10**6, **opts)  # load the kernels, untimed
        kernels.test_batch = timed
        try:
            times, checks, kernel = [], [], []
            for seed in tqdm(range(args.seeds), desc=f"{problem} {planner}", leave=False):
                spent[0] = 0.0
                r = plan(problem, seed=seed, **opts)
                times.append(r.time_s)
                checks.append(r.checks)
                kernel.append(spent[0])
        finally:
            kernels.test_batch = inner
        per_check = sum(kernel) / sum(checks)
        floor = statistics.median(checks) * per_check
        med = statistics.median(times)
        print(f"{problem} {planner} SPRT {p_max}: median search {med * 1000:.1f} ms over "
              f"{args.seeds} seeds; median checks {statistics.median(checks):.0f}; "
              f"{per_check * 1e9:.1f} ns per check in the kernel; floor {floor * 1000:.1f} ms; "
              f"median / floor {med / floor:.2f}; in the kernel {sum(kernel) / sum(times):.0%}; "
              f"paper's code {paper} s / median = {paper / med:.0f}x", flush=True)


if __name__ == "__main__":
    main()
