"""The compiled test alone: one plan's ``kernels.test_batch`` calls recorded, then replayed.

Run: ``python benchmarks/bench_check_kernel.py [--cell HG-HU] [--repeat 7] [--against DIR]``.
It plans one seed of a cell (the paper's protocol), recording the arguments of every call of
the compiled test and its outputs, then replays the calls ``--repeat`` times on fresh copies of
the node store (large enough from the start) and reports the thread's CPU time per check (the
minimum over the replays; dispatch included), checking that every call returns what it
returned in the plan. ``--against DIR`` also replays them on the ``kernels.py`` of another
checkout (copied to a temporary folder first, so nothing is written there), alternating with
this one: the ratio is the kernel's speed-up, independent of the planner's Python and, being
CPU time, of most of the machine's load.
"""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from muexact.planning.native import kernels
from muexact.planning.native.kernel_arrays import MemoArrays
from muexact.planning.planner_api import plan

#: cell name -> (problem, planner, p_max)
CELLS = {"HG-HU": ("HG-HU", "hybrid-astar", "0.01"), "MG-SU": ("MG-SU", "rrt", "0.1"),
         "BL": ("BL", "hybrid-astar", "0.25"), "MG-HU": ("MG-HU", "hybrid-astar", "0.1")}
def record(problem: str, planner: str, p_max: str, seed: int) -> tuple[list[Any], int]:
    """The calls of one plan: (arguments with the store's arrays left out, outputs), checks."""
    # the loops bound to the real kernel before it is patched: their compiled loops call it,
    # and may compile now
    from muexact.planning.native import hybrid_astar_loop, rrt_loop  # noqa: F401
    inner = kernels.test_batch
    calls: list[Any] = []

    def rec(rows: Any, first: int, par: int, cand: Any, cat: Any, off: Any, dpos: int,
            memo: Any, *rest: Any) -> Any:
        if not calls:  # the store as the search starts (the root's row filled in)
            calls.append([np.array(x) for x in memo])
        # the per-call arguments copied; the draws, the table and the pool are never written
        args = (first, par, np.array(cand), np.array(cat), off, dpos, rest)
        out = inner(rows, first, par, cand, cat, off, dpos, memo, *rest)
        shapes = [x.shape for x in memo]
        calls.append((args, (np.array(rows), *out), shapes))
        return out

    kernels.test_batch = rec
    try:
        # the Python loops: the compiled ones call the kernel inside, out of the recorder's
        # reach (the same calls, tests/test_hybrid_astar_loop.py, tests/test_rrt_loop.py)
        r = plan(problem, planner=planner, p_max=p_max, seed=seed, mode="endpoints",
                 guarantee="none", certify=False, planner_options={"loop": "python"})
    finally:
        kernels.test_batch = inner
    return calls, r.checks


def replay(fn: Any, calls: list[Any]) -> float:
    """CPU seconds of ``fn`` over the recorded calls (on a fresh store); checks the outputs.

    ``fn`` takes this checkout's named groups (the rows out first), or the 27 positional
    arrays of the layout before them (``first, par, cand, cat, off, dpos``, the store's 11,
    draws, check points, verdicts, the footprint's 3, the pool's 4)."""
    init, rest = calls[0], calls[1:]
    store = []
    for i, x in enumerate(init):
        shape = max((c[2][i] for c in rest), key=lambda s: s[0])
        y = np.full(shape, -1, dtype=x.dtype) if i == 1 else np.zeros(shape, dtype=x.dtype)
        y[:x.shape[0]] = x
        store.append(y)
    memo = MemoArrays(*store)
    flat = len(inspect.signature(fn.py_func).parameters) > 11
    spent = 0.0
    for (first, par, cand, cat, off, dpos, (table, fp, pool)), want, _ in rest:
        rows = np.empty(len(cand), dtype=np.int64)
        t0 = time.thread_time()
        if flat:
            got = fn(first, par, cand, cat, off, dpos, *memo, *table, *fp, *pool)
        else:
            got = (rows, *fn(rows, first, par, cand, cat, off, dpos, memo, table, fp, pool))
        spent += time.thread_time() - t0
        if not (np.array_equal(got[0], want[0]) and tuple(got[1:]) == tuple(want[1:])):
            raise SystemExit("the replayed kernel returned something else: not the same answers")
    return spent


def other_kernels(checkout: str) -> Any:
    """``test_batch`` of another checkout's ``kernels.py``, loaded from a temporary copy."""
    tmp = Path(tempfile.mkdtemp(prefix="bench-kernels-"))
    src = tmp / "kernels_against.py"
    old, new = (Path(checkout) / "muexact" / "planning" / p for p in ("kernels.py",
                                                                        "native/kernels.py"))
    shutil.copy(new if new.exists() else old, src)  # either layout of muexact/planning
    spec = importlib.util.spec_from_file_location("kernels_against", src)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["kernels_against"] = mod
    spec.loader.exec_module(mod)
    return mod.test_batch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cell", choices=sorted(CELLS), default="HG-HU")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--against", metavar="DIR", help="another checkout's kernels to compare")
    args = ap.parse_args()
    calls, checks = record(*CELLS[args.cell], args.seed)
    fns = {"this checkout": kernels.test_batch}
    if args.against:
        fns = {args.against: other_kernels(args.against), **fns}
    best = {}
    for name, fn in fns.items():
        replay(fn, calls)  # compile or load
        best[name] = []
    for _ in range(args.repeat):
        for name, fn in fns.items():
            best[name].append(replay(fn, calls))
    print(f"{args.cell} seed {args.seed}: {len(calls) - 1} calls, {checks} checks")
    for name, t in best.items():
        print(f"  {name}: {min(t) * 1e3:.2f} ms CPU, {min(t) / checks * 1e9:.1f} ns per check "
              f"(min of {args.repeat})")
    if args.against:
        a, b = min(best[args.against]), min(best["this checkout"])
        print(f"  ratio {a / b:.2f}x")


if __name__ == "__main__":
    main()
