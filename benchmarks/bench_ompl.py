"""Benchmark: OMPL planners under muexact's guarantee, beside Hybrid A* and RRT, judged by a truth.

Run: ``python benchmarks/bench_ompl.py [--seeds 2] [--worlds 20000] [--iterations 1500]
[--time-limit 10] [--out DIR]``. Per cell of the calibration benchmark's protocol (MG-HU, MG-SU,
HG-HU at ``p_max`` 0.01, 0.1, 0.25; BL at 0.25), one plan per seed and planner: ``muexact.ompl``
RRTConnect, RRTstar and PRMstar on the SE2 and Dubins spaces (``--iterations`` motion checks,
``--time-limit`` seconds), and our ``hybrid-astar`` and ``rrt`` (swept mode, 5000 iterations),
all with the certified guarantee on a pool of 1000 worlds. Every returned path is judged by the
calibration benchmark's independent truth (``tests/shapely_truth.py``: ``--worlds`` fresh worlds,
numpy + shapely, none of muexact's kernels; OMPL paths at their 0.05 m poses, ours at their
swept poses): *above* when the truth's Clopper-Pearson lower bound (99.9 %) exceeds ``p_max``.

Then the validity check's cost: the mean time of one OMPL state-validity call (footprint legal
and its pool worlds, ``muexact.ompl``'s rule) over random poses of each problem, against our
checker's cost per check (a Hybrid A* search's time over its checks) measured in the same run.
Writes ``ompl_runs.csv`` and ``ompl.md`` (the tables docs/ompl.md quotes) into ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from collections import defaultdict
from fractions import Fraction
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from shapely_truth import true_p_coll  # noqa: E402

import muexact.ompl as mo  # noqa: E402
from muexact.planning.check.certify import checked_poses  # noqa: E402
from muexact.planning.check.worlds import WorldPool  # noqa: E402
from muexact.planning.planner_api import plan  # noqa: E402
from muexact.planning.registry import register_planner  # noqa: E402
from muexact.planning.scenes.sceneio import builtin_scene  # noqa: E402
from muexact.sequential.binomial import clopper_pearson  # noqa: E402

PROBLEMS = {"0.01": ("MG-HU", "MG-SU", "HG-HU"), "0.1": ("MG-HU", "MG-SU", "HG-HU"),
            "0.25": ("MG-HU", "MG-SU", "HG-HU", "BL")}
OMPL = [(n, s) for n in ("RRTConnect", "RRTstar", "PRMstar") for s in ("se2", "dubins")]
OURS = ("hybrid-astar", "rrt")


def run_cell(label: str, problem: str, p_max: str, seed: int, args: argparse.Namespace
             ) -> dict[str, object]:
    """One plan and its truth."""
    if label in OURS:
        r = plan(problem, planner=label, p_max=p_max, seed=seed, mode="swept")
        poses = checked_poses(builtin_scene(problem), r.poses, "swept") if r.solved else None
    else:
        r = plan(problem, planner=label, p_max=p_max, seed=seed, mode="swept",
                 max_iterations=args.iterations)
        poses = np.asarray(r.poses) if r.solved else None
    row: dict[str, object] = {"planner": label, "problem": problem, "p_max": p_max,
                              "seed": seed, "solved": r.solved, "time_s": r.time_s,
                              "gate_tries": r.gate_tries, "stop_reason": r.stop_reason,
                              "truth": "", "truth_lower": "", "above": ""}
    if poses is not None:
        t = true_p_coll(builtin_scene(problem), poses, worlds=args.worlds, seed=1000 + seed)
        lo, _ = clopper_pearson(t.hits, t.worlds, 0.001)
        row.update(truth=t.estimate, truth_lower=lo, above=Fraction(lo) > Fraction(p_max))
    return row


def validity_cost(problem: str, calls: int = 2000) -> tuple[float, float]:
    """(µs per OMPL validity call, µs per check of our checker) on ``problem``, same run."""
    from muexact.ompl import state_valid  # the rule of muexact.ompl's validity checker

    scene = builtin_scene(problem)
    pool = WorldPool(scene, 1000, 0)
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = scene.region
    poses = np.column_stack([rng.uniform(x0 + 0.5, x1 - 0.5, calls),
                             rng.uniform(y0 + 0.5, y1 - 0.5, calls),
                             rng.uniform(-np.pi, np.pi, calls)])
    state_valid(scene, pool, poses[0], 0.1)
    t0 = time.perf_counter()
    for p in poses:
        state_valid(scene, pool, p, 0.1)
    per_call = (time.perf_counter() - t0) / calls * 1e6
    r = plan(problem, planner="hybrid-astar", p_max="0.1", seed=0, mode="swept")
    return per_call, r.time_s / max(1, r.checks) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--worlds", type=int, default=20000)
    ap.add_argument("--iterations", type=int, default=1500)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--out", default="ompl-out")
    ap.add_argument("--from-csv", default=None, metavar="ompl_runs.csv",
                    help="only the tables, from the rows of an earlier (possibly stopped) run")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    labels = list(OURS)
    for name, space in OMPL:
        label = f"ompl:{name}/{space}"
        register_planner(label, mo.planner(name, space=space, time_limit=args.time_limit),
                         replace=True)
        labels.append(label)
    rows: list[dict[str, object]] = []
    cells = [(p, q) for p, qs in PROBLEMS.items() for q in qs]
    if args.from_csv is not None:
        with open(args.from_csv, newline="") as f:
            for r in csv.DictReader(f):
                r["solved"] = r["solved"] == "True"
                r["above"] = r["above"] == "True"
                rows.append(r)
        seeds = max(int(r["seed"]) for r in rows) + 1
        rows = [r for r in rows if sum(1 for q in rows if q["seed"] == r["seed"])
                == len(cells) * len(labels)]  # complete seeds only
        print(f"{len(rows)} rows of complete seeds (of {seeds} started)")
        args.seeds = 0
    if args.from_csv is None:
        with open(out / "ompl_runs.csv", "w", newline="") as f:  # row by row: a stopped run counts
            w = None
            for seed in range(args.seeds):
                for p_max, problem in cells:
                    for label in labels:
                        row = run_cell(label, problem, p_max, seed, args)
                        rows.append(row)
                        if w is None:
                            w = csv.DictWriter(f, fieldnames=list(row))
                            w.writeheader()
                        w.writerow(row)
                        f.flush()
                        print(row, flush=True)
    by = defaultdict(list)
    for r in rows:
        by[r["planner"]].append(r)
    lines = ["| planner | runs | solved | above budget (truth) | median time per plan (s) |",
             "| --- | --- | --- | --- | --- |"]
    for label in labels:
        rs = by[label]
        solved = [r for r in rs if r["solved"]]
        above = sum(1 for r in solved if r["above"] is True)
        med = statistics.median(float(r["time_s"]) for r in rs)
        lines.append(f"| {label} | {len(rs)} | {len(solved)} | {above} of {len(solved)} | "
                     f"{med:.2f} |")
    lines += ["", "| planner | " + " | ".join(f"{q} at {p}" for p, q in cells) + " |",
              "| --- |" + " --- |" * len(cells)]
    for label in labels:
        cols = []
        for p_max, problem in cells:
            rs = [r for r in by[label] if r["problem"] == problem and r["p_max"] == p_max]
            cols.append(f"{sum(1 for r in rs if r['solved'])}/{len(rs)}")
        lines.append(f"| {label} | " + " | ".join(cols) + " |")
    lines += ["", "| problem | OMPL validity call (µs) | per pose and pool world (µs) | "
                  "our checker per check (µs) | ratio per call | ratio per world |",
              "| --- | --- | --- | --- | --- | --- |"]
    for problem in ("MG-HU", "MG-SU", "HG-HU", "BL"):
        a, b = validity_cost(problem)
        lines.append(f"| {problem} | {a:.1f} | {a / 1000:.3f} | {b:.2f} | {a / b:.0f}x | "
                     f"{a / 1000 / b:.2f}x |")
    (out / "ompl.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
