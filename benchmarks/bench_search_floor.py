"""The search's floor (issue 15): checks needed x the cost of one check in the compiled kernel.

Run: ``python benchmarks/bench_search_floor.py [--seeds 30] [--cells all] [--against DIR]``.
For each cell (the issue's two quiet rows; ``--cells all`` adds its three other rows) in the
paper's protocol (``--mode endpoints --guarantee none``) it plans ``--seeds`` seeds twice:
once plain (the search's wall time, ``PlanResult.time_s``, and its CPU time, the thread's
``time.thread_time`` around the planner's search), once with every call of the compiled test
(``kernels.test_batch``, dispatch included) timed; the built-in planners run that pass with
their Python loops (their compiled loops call the kernel inside), whose median is printed
too. The cost of one check is the kernel's total time, less the price of its calls from
Python (an empty call's time, times the calls), over its total checks; a plan's floor is its
checks times that cost; the median search is compared with the floor and with the paper's
code.

``--against DIR`` (another checkout, e.g. the code before a change) runs the CPU-time pass in
fresh processes, alternately with ``PYTHONPATH=DIR`` and with this checkout, ``--rounds`` times,
and prints the ratio of the CPU medians: on a shared machine a load-independent comparison of
the two versions (both see the same load), where wall times are not.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

#: (problem, planner, test, p_max) -> the paper's code, median search seconds on this machine
#: (docs/planning.md; the first two quiet, the other three from issue 15's table, loaded)
CELLS: dict[tuple[str, str, str, str], float] = {
    ("MG-SU", "rrt", "sprt", "0.1"): 28.34,
    ("HG-HU", "hybrid-astar", "sprt", "0.01"): 23.99,
}
MORE_CELLS: dict[tuple[str, str, str, str], float] = {
    ("MG-HU", "hybrid-astar", "sprt", "0.1"): 82.5,
    ("BL", "hybrid-astar", "sprt", "0.25"): 123.1,
    ("HG-HU", "rrt", "ztest", "0.1"): 75.9,
}


def _cells(which: str) -> dict[tuple[str, str, str, str], float]:
    return {**CELLS, **MORE_CELLS} if which == "all" else dict(CELLS)


def run_cell(cell: tuple[str, str, str, str], seeds: int, kernel: bool) -> dict[str, Any]:
    """Plan ``seeds`` seeds of one cell: per seed the search's wall and CPU seconds and checks;
    with ``kernel``, also the seconds spent in the compiled test (wall and CPU)."""
    from muexact.planning.native import kernels
    from muexact.planning.planner_api import plan
    from muexact.planning.registry import get_planner, register_planner

    problem, planner, test, p_max = cell
    orig = get_planner(planner)
    cpu = [0.0]

    def search(checker: Any, rng: Any, iters: int, **kw: Any) -> Any:
        t0 = time.thread_time()
        try:
            return orig.search(checker, rng, iters, **kw)
        finally:
            cpu[0] = time.thread_time() - t0

    register_planner(planner, search, warm_up=orig.warm_up, replace=True, options=orig.options)
    inner = kernels.test_batch
    spent = [0.0, 0.0]
    calls: list[Any] = [0, None]  # calls, the last call's arguments

    def timed(*a: Any) -> Any:
        t0, c0 = time.perf_counter(), time.thread_time()
        out = inner(*a)
        spent[0] += time.perf_counter() - t0
        spent[1] += time.thread_time() - c0
        calls[0] += 1
        calls[1] = a
        return out

    opts = dict(planner=planner, test=test, p_max=p_max, mode="endpoints", guarantee="none",
                certify=False)
    out: dict[str, list[float]] = {"wall": [], "cpu": [], "checks": [], "kwall": [],
                                   "kcpu": [], "pywall": []}
    # the kernel is timed where Python calls it: a compiled loop calls it inside, so that
    # pass runs the planner's Python loop (the same search, tests/test_hybrid_astar_loop.py)
    py_loop = {"planner_options": {"loop": "python"}} if "loop" in orig.options else {}
    try:
        plan(problem, seed=10**6, **opts)  # load the kernels, untimed
        for seed in range(seeds):
            r = plan(problem, seed=seed, **opts)
            out["wall"].append(r.time_s)
            out["cpu"].append(cpu[0])
            out["checks"].append(r.checks)
        if kernel:
            kernels.test_batch = timed
            for seed in range(seeds):
                spent[0] = spent[1] = 0.0
                r = plan(problem, seed=seed, **opts, **py_loop)
                out["pywall"].append(r.time_s)
                out["kwall"].append(spent[0])
                out["kcpu"].append(spent[1])
            out["calls"] = [float(calls[0])]
            out["loops"] = [float(bool(py_loop))]
            out["dispatch"] = [_dispatch(inner, calls[1])]
    finally:
        kernels.test_batch = inner
        register_planner(planner, orig.search, warm_up=orig.warm_up, replace=True,
                         options=orig.options)
    return out


def _dispatch(kernel: Any, args: tuple[Any, ...]) -> float:
    """Seconds of one call of the kernel that tests nothing (the same arrays, no candidate):
    the price of a call from Python, the least of 300."""
    import numpy as np

    empty = (*args[:3], np.zeros(0, dtype=np.int64), *args[4:])  # rows, first, par; no cand
    best = float("inf")
    for _ in range(300):
        t0 = time.perf_counter()
        kernel(*empty)
        best = min(best, time.perf_counter() - t0)
    return best


def _name(cell: tuple[str, str, str, str]) -> str:
    problem, planner, test, p_max = cell
    return f"{problem} {planner} {test} {p_max}"


def report(which: str, seeds: int) -> None:
    """The floor table of this checkout, one line per cell."""
    from tqdm import tqdm

    for cell, paper in tqdm(_cells(which).items(), desc="cells", leave=False):
        r = run_cell(cell, seeds, kernel=True)
        med, cpu = statistics.median(r["wall"]), statistics.median(r["cpu"])
        checks = statistics.median(r["checks"])
        # the kernel's time less the price of its calls from Python, per check
        per = (sum(r["kwall"]) - r["calls"][0] * r["dispatch"][0]) / sum(r["checks"])
        per_cpu = (sum(r["kcpu"]) - r["calls"][0] * r["dispatch"][0]) / sum(r["checks"])
        floor = checks * per
        loop = (f" (with the Python loop {statistics.median(r['pywall']) * 1e3:.1f} ms)"
                if r["pywall"] and r.get("loops") else "")
        print(f"{_name(cell)}: median search {med * 1e3:.1f} ms{loop} (CPU {cpu * 1e3:.1f} ms) "
              f"over {seeds} seeds; median checks {checks:.0f}; {per * 1e9:.1f} ns per check in "
              f"the kernel (CPU {per_cpu * 1e9:.1f}; {r['dispatch'][0] * 1e6:.2f} us a call of it "
              f"from Python, not counted); floor {floor * 1e3:.1f} ms; median / floor "
              f"{med / floor:.2f}; "
              f"paper's code {paper} s / median = {paper / med:.0f}x", flush=True)


def against(other: str, which: str, seeds: int, rounds: int) -> None:
    """CPU medians of ``other`` and this checkout, measured alternately in fresh processes."""
    from tqdm import tqdm

    here = str(Path(__file__).resolve().parents[1])
    meds: dict[str, dict[str, list[float]]] = {"other": {}, "this": {}}
    jobs = [(r, side, path) for r in range(rounds)
            for side, path in (("other", other), ("this", here))]
    for _r, side, path in tqdm(jobs, desc="rounds", leave=False):
        env = {**os.environ, "PYTHONPATH": path}
        res = subprocess.run([sys.executable, __file__, "--worker", "--cells", which,
                              "--seeds", str(seeds)], env=env, capture_output=True, text=True,
                             check=True)
        for name, cpu in json.loads(res.stdout.splitlines()[-1]).items():
            meds[side].setdefault(name, []).append(statistics.median(cpu))
    for name in meds["this"]:
        a, b = statistics.median(meds["other"][name]), statistics.median(meds["this"][name])
        print(f"{name}: median search CPU {a * 1e3:.1f} ms ({other}) vs {b * 1e3:.1f} ms "
              f"(this checkout), {rounds} alternating rounds of {seeds} seeds: "
              f"{a / b:.2f}x", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--cells", choices=("two", "all"), default="two")
    ap.add_argument("--against", metavar="DIR", help="another checkout to compare CPU times")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        out = {_name(c): run_cell(c, args.seeds, kernel=False)["cpu"] for c in _cells(args.cells)}
        print(json.dumps(out))
    elif args.against:
        against(args.against, args.cells, args.seeds, args.rounds)
    else:
        print(f"load average {os.getloadavg()[0]:.2f} at the start", flush=True)
        report(args.cells, args.seeds)
        print(f"load average {os.getloadavg()[0]:.2f} at the end", flush=True)


if __name__ == "__main__":
    main()
