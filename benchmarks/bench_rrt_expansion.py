"""Benchmark: how much of the RRT's gap to the paper's Table I does its expansion rule explain?

Three RRTs on the same cells, seeds and worlds, end poses, ``--guarantee none``, beside the paper:

- ``one``: muexact's built-in RRT, ``expand="one"`` (one primitive asked per iteration: the
  untried one nearest the target);
- ``all``: the built-in RRT, ``expand="all"`` (the published code's expansion: every primitive
  of the nearest node tested once, the passing child nearest the target joins the tree as a new
  entry, repeats included; see :mod:`muexact.planning.planners.rrt`);
- ``retest``: ``all`` plus the re-test of the published code, written here as a contract-level
  planner. There each tree entry, a repeat of a node included, caches the result of its *own*
  expansion, so when a node is exhausted (no passing child) each repeat of it, once picked, tests
  the same nine children again on fresh world draws. The checker answers a repeated ask with its
  first answer, so this variant has it forget them first (``checker.retest``); it is what the
  built-in ``expand="published"`` does.

Prints, per cell and variant, the solved share, the mean Monte Carlo ``p_coll`` of solved paths
with its z-score against the paper's (Welch, both sides' error), the mean memo misses
("checks"), and for ``retest`` how many expansions were repeats. Run::

    python benchmarks/bench_rrt_expansion.py --seeds 30
    python benchmarks/bench_rrt_expansion.py --seeds 30 --test ztest --cells MG-HU:0.1,HG-HU:0.25
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path

import numpy as np
from tqdm import tqdm

from muexact.planning.contract import Node, SearchResult
from muexact.planning.planner_api import plan
from muexact.planning.registry import planner_names, register_planner

CELLS = (("MG-HU", "0.1"), ("MG-SU", "0.1"), ("HG-HU", "0.1"), ("BL", "0.25"),
         ("MG-SU", "0.25"), ("HG-HU", "0.01"), ("MG-HU", "0.01"))
GOAL_BIAS = 0.3
PAPER = Path(__file__).resolve().parent / "data" / "anchors" / "table1_paper.csv"
#: expansions that were a repeat entry's own (the last plan's), for the report
REPEATS = [0, 0]


def _closest(poses: np.ndarray, qx: float, qy: float, qt: float) -> int:
    """The published nearest rule (the first candidate if either maximum is below 1e-5)."""
    d = (poses[:, 0] - qx) ** 2 + (poses[:, 1] - qy) ** 2
    a = (1.0 - np.cos(poses[:, 2] - qt)) ** 2
    if d.max() < 1e-5 or a.max() < 1e-5:
        return 0
    return int(np.argmin(0.5 * d / d.max() + 0.5 * a / a.max()))


def retest_rrt(checker, rng: np.random.Generator, max_iterations: int) -> SearchResult:
    """The published expansion with each entry's own expansion on fresh draws (docstring)."""
    x0, y0, x1, y1 = checker.region
    gx, gy, gt = checker.goal_centre
    root = checker.root
    everything = range(checker.n_primitives)
    tree: list[Node] = [root]
    poses = np.empty((max_iterations + 1, 3))
    poses[0] = root.pose
    actions: list[list[Node] | None] = [None]
    expanded: set[int] = set()
    REPEATS[:] = [0, 0]
    for it in range(1, max_iterations + 1):
        r = rng.random(4)
        if r[0] < GOAL_BIAS:
            qx, qy, qt = gx, gy, gt
        else:
            qx, qy = x0 + (x1 - x0) * r[1], y0 + (y1 - y0) * r[2]
            qt = -math.pi + 2.0 * math.pi * r[3]
        live = [i for i, a in enumerate(actions) if a is None or a]
        if not live:
            return SearchResult(False, None, it)
        i = live[_closest(poses[live], qx, qy, qt)]
        if actions[i] is None:
            node = tree[i]
            REPEATS[1] += 1
            if node.index in expanded:  # a repeat entry: its own test, on fresh draws
                REPEATS[0] += 1
                checker.retest(node)
            expanded.add(node.index)
            actions[i] = [c for c in checker.extend_many(node, everything) if c is not None]
        kids = actions[i]
        if not kids:
            continue
        new = kids[_closest(np.array([c.pose for c in kids]), qx, qy, qt)]
        if checker.goal_reached(new):
            return SearchResult(True, new, it)
        poses[len(tree)] = new.pose
        tree.append(new)
        actions.append(None)
    return SearchResult(False, None, max_iterations)


def _z(mean: float, std: float, n: int, p_mean: float, p_std: float, p_n: float) -> float:
    se = math.sqrt(std ** 2 / n + p_std ** 2 / p_n)
    return (mean - p_mean) / se if se > 0 else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--cells", default=None, help="e.g. MG-HU:0.1,BL:0.25 (default: seven)")
    ap.add_argument("--test", choices=("sprt", "ztest"), default="sprt")
    args = ap.parse_args()
    cells = CELLS if args.cells is None else tuple(tuple(c.split(":")) for c in
                                                    args.cells.split(","))
    if "retest" not in planner_names():
        register_planner("retest", retest_rrt)
    with open(PAPER, newline="") as fh:
        want = {"sprt": "SPRT", "ztest": "MC"}[args.test]
        paper = {(r["problem"], r["p_max"]): r for r in csv.DictReader(fh)
                 if r["planner"] == "RRT" and r["test"] == want}
    print("| problem | p_max | variant | solved % | p_coll MC mean | z vs paper | checks 1e6 | "
          "repeat expansions |")
    print("|---|---|---|---|---|---|---|---|")
    variants = (("one", "rrt", {"expand": "one"}), ("all", "rrt", {"expand": "all"}),
                ("retest", "retest", None))
    bar = tqdm(total=len(cells) * len(variants) * args.seeds, unit="plan", desc="rrt expansion")
    for problem, pm in cells:
        p = paper[(problem, pm)]
        p_n = float(p["solved_percent"]) * 2
        for name, planner, options in variants:
            rs, rep = [], [0, 0]
            for s in range(args.seeds):
                rs.append(plan(problem, planner=planner, test=args.test, p_max=pm, seed=5000 + s,
                               mode="endpoints", guarantee="none", planner_options=options))
                rep = [rep[0] + REPEATS[0], rep[1] + REPEATS[1]] if planner == "retest" else rep
                bar.update(1)
            ok = [r.p_coll.mc for r in rs if r.solved]
            mean = statistics.fmean(ok) if ok else float("nan")
            std = statistics.pstdev(ok) if len(ok) > 1 else 0.0
            z = _z(mean, std, len(ok), float(p["p_coll_mean"]), float(p["p_coll_std"]), p_n) \
                if ok else float("nan")
            checks = statistics.fmean(r.memo_misses for r in rs) / 1e6
            reps = f"{rep[0]} of {rep[1]}" if planner == "retest" else ""
            tqdm.write(f"| {problem} | {pm} | {name} | {100 * len(ok) / args.seeds:.0f} | "
                       f"{mean:.4f} | {z:+.1f} | {checks:.2f} | {reps} |")
        tqdm.write(f"| {problem} | {pm} | paper | {p['solved_percent']} | "
                   f"{p['p_coll_mean']} | | {p['checks_1e6_mean']} | |")
    bar.close()


if __name__ == "__main__":
    main()
