"""Benchmark: does the RRT's expansion rule explain its gap to the paper's Table I (docs/table1.md)?

Two RRTs on the same cells, seeds and checker, end poses, ``--guarantee none``:

- ``rrt``: muexact's built-in RRT (one primitive asked per iteration: the untried one nearest the
  target);
- ``expand-all``: every primitive of the nearest node is tested once (its passing children are
  kept with the node), the passing child nearest the target joins the tree, and a node with no
  passing child leaves the nearest-node search. This is the behaviour of the published code as
  we read it (its expansion tests all children of the chosen node); it is written here against
  the planner contract only (``muexact.planning.contract``), like any user's planner.

Prints, per cell and planner, the solved share, the mean Monte Carlo ``p_coll`` of solved paths
and the mean memo misses ("checks"), beside the paper's. Run::

    python benchmarks/bench_rrt_expansion.py --seeds 20
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path

import numpy as np
from tqdm import tqdm

from muexact.planning.contract import Node, PlannerChecker, SearchResult
from muexact.planning.planner_api import plan
from muexact.planning.registry import planner_names, register_planner

CELLS = (("MG-HU", "0.1"), ("MG-SU", "0.1"), ("HG-HU", "0.1"), ("BL", "0.25"),
         ("MG-SU", "0.25"), ("HG-HU", "0.01"))
GOAL_BIAS = 0.3
PAPER = Path(__file__).resolve().parent / "data" / "anchors" / "table1_paper.csv"


def _nearest(poses: np.ndarray, qx: float, qy: float, qt: float) -> int:
    """The protocol's normalised metric's argmin (maxima over the candidates)."""
    d = (poses[:, 0] - qx) ** 2 + (poses[:, 1] - qy) ** 2
    a = (1.0 - np.cos(poses[:, 2] - qt)) ** 2
    md, ma = float(d.max()), float(a.max())
    if md < 1e-5 or ma < 1e-5:
        return 0
    return int(np.argmin(0.5 * d / md + 0.5 * a / ma))


def expand_all_rrt(checker: PlannerChecker, rng: np.random.Generator,
                   max_iterations: int) -> SearchResult:
    """RRT whose expansion tests every primitive of the nearest node (see the module docstring)."""
    x0, y0, x1, y1 = checker.region
    gx, gy, _ = checker.goal_centre
    tree: list[Node] = [checker.root]
    passing: dict[int, list[Node]] = {}
    everything = list(range(checker.n_primitives))
    for it in range(max_iterations):
        if rng.random() <= GOAL_BIAS:
            qx, qy, qt = gx, gy, math.pi / 2
        else:
            qx, qy = x0 + rng.random() * (x1 - x0), y0 + rng.random() * (y1 - y0)
            qt = rng.random() * 2 * math.pi
        alive = [n for n in tree if n.index not in passing or passing[n.index]]
        if not alive:
            return SearchResult(False, None, it)
        near = alive[_nearest(np.array([n.pose for n in alive]), qx, qy, qt)]
        if near.index not in passing:
            passing[near.index] = [c for c in checker.extend_many(near, everything)
                                   if c is not None]
        children = passing[near.index]
        if children:
            new = children[_nearest(np.array([c.pose for c in children]), qx, qy, qt)]
            tree.append(new)
            if checker.in_goal(new.pose) and checker.goal_reached(new):
                return SearchResult(True, new, it + 1)
    return SearchResult(False, None, max_iterations)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    if "expand-all" not in planner_names():
        register_planner("expand-all", expand_all_rrt)
    with open(PAPER, newline="") as fh:
        paper = {(r["problem"], r["p_max"]): r for r in csv.DictReader(fh)
                 if r["planner"] == "RRT" and r["test"] == "SPRT"}
    print("| problem | p_max | planner | solved % | p_coll MC mean | checks 1e6 |")
    print("|---|---|---|---|---|---|")
    bar = tqdm(total=len(CELLS) * 2 * args.seeds, unit="plan", desc="rrt expansion")
    for problem, pm in CELLS:
        for planner in ("expand-all", "rrt"):
            rs = []
            for s in range(args.seeds):
                rs.append(plan(problem, planner=planner, test="sprt", p_max=pm, seed=5000 + s,
                               mode="endpoints", guarantee="none"))
                bar.update(1)
            ok = [r for r in rs if r.solved]
            mean = f"{statistics.fmean(r.p_coll.mc for r in ok):.4f}" if ok else "-"
            checks = statistics.fmean(r.memo_misses for r in rs) / 1e6
            tqdm.write(f"| {problem} | {pm} | {planner} | {100 * len(ok) / args.seeds:.0f} | "
                       f"{mean} | {checks:.2f} |")
        p = paper.get((problem, pm))
        if p:
            tqdm.write(f"| {problem} | {pm} | paper | {p['solved_percent']} | "
                       f"{p['p_coll_mean']} | {p['checks_1e6_mean']} |")
    bar.close()


if __name__ == "__main__":
    main()
