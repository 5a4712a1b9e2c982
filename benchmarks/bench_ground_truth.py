"""Benchmark: the grid sampling planner against exact ground truth (docs/ground-truth.md).

Two levels, kept apart:

* per test: every test the planner runs is recorded with its prefix's pool probability ``q`` and
  exact ``p_coll``; the number of safe verdicts is compared with the sum of the exact OCs at ``q``
  (martingale z-score, see ``muexact.oracle.agreement``), overall and per bin of ``p_coll``;
* per returned path: on a generated suite (random and reduced instances), the share of returned
  paths with exact ``p_coll > p_max``, how often a path comes back on exactly infeasible
  instances, how often one is found on feasible ones and at what cost against ``min_cost``, for
  pool sizes 100, 1000, 10000 and the tests sprt, ztest, designed.

Run: ``python benchmarks/bench_ground_truth.py [--count N] [--seed S] [--out DIR]`` (about five
minutes on two cores with the defaults); writes ``ground_truth.json`` and two figures.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
from tqdm import tqdm

from muexact.exact.grid import evaluate_path
from muexact.oracle import generate, run_seed
from muexact.oracle.agreement import EMPTY, agreement, exact_oc
from muexact.oracle.grid_planner import cached_table, plan_grid
from muexact.oracle.suite import TARGETS

TESTS = ("sprt", "ztest", "designed")
POOLS = (100, 1000, 10000)


def _bin(p_coll: Fraction, p_max: Fraction) -> str:
    if p_coll <= p_max / 2:
        return "p_coll <= p_max/2"
    return "p_max/2 < p_coll <= p_max" if p_coll <= p_max else "p_coll > p_max"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    ap.add_argument("--figures", type=Path, default=Path("docs"))
    args = ap.parse_args()
    insts = generate(args.count, seed=args.seed)
    results: dict = {"count": args.count, "seed": args.seed, "configs": []}
    calib: dict[str, list[tuple[float, bool]]] = {t: [] for t in TESTS}
    risks: dict[str, list[float]] = {t: [] for t in TESTS}
    bar = tqdm(total=len(TESTS) * len(POOLS) * len(insts), desc="plans")
    for test in TESTS:
        for pool in POOLS:
            t0 = time.perf_counter()
            agree = EMPTY
            bins = {b: EMPTY for b in ("p_coll <= p_max/2", "p_max/2 < p_coll <= p_max",
                                       "p_coll > p_max")}
            paths = viol = inf_paths = inf_n = feas_n = found = 0
            ratios = []
            # per (kind, target): instances, paths returned, paths within p_max, violations
            groups: dict[str, list[int]] = {}
            for i, inst in enumerate(insts):
                p = inst.problem
                table = cached_table(test, p.p_max)
                res = plan_grid(p, test=test, pool_size=pool, seed=run_seed(args.seed, i, pool),
                                record=True)
                agree += agreement(res.tests, table)
                for r in res.tests:
                    bins[_bin(r.p_coll, p.p_max)] += agreement([r], table)
                    if pool == 1000:
                        calib[test].append((float(exact_oc(table, r.pool_probability)), r.safe))
                if inst.answers.feasible:
                    feas_n += 1
                else:
                    inf_n += 1
                g = groups.setdefault(f"{inst.kind}/{TARGETS[i % 3]}", [0, 0, 0, 0])
                g[0] += 1
                if res.path is not None:
                    ev = evaluate_path(p, res.path)
                    assert ev.legal and ev.p_coll is not None and ev.cost is not None
                    paths += 1
                    g[1] += 1
                    g[2] += ev.p_coll <= p.p_max
                    g[3] += ev.p_coll > p.p_max
                    viol += ev.p_coll > p.p_max
                    if pool == 1000:
                        risks[test].append(float(ev.p_coll / p.p_max))
                    if inst.answers.feasible:
                        found += ev.p_coll <= p.p_max
                        ratios.append(ev.cost / (inst.answers.min_cost or 1))
                    else:
                        inf_paths += 1
                bar.update()
            results["configs"].append({
                "test": test, "pool": pool, "tests": agree.tests, "safe": agree.safe,
                "expected_safe": float(agree.expected), "z": agree.z,
                "bins": {b: {"tests": a.tests, "safe": a.safe, "expected": float(a.expected),
                             "z": a.z} for b, a in bins.items()},
                "paths": paths, "violations": viol, "infeasible_instances": inf_n,
                "paths_on_infeasible": inf_paths, "feasible_instances": feas_n,
                "found_within_p_max": found,
                "groups": {k: dict(zip(("instances", "paths", "within", "violations"), v,
                                       strict=True)) for k, v in sorted(groups.items())},
                "cost_ratio_median": statistics.median(ratios) if ratios else None,
                "seconds": time.perf_counter() - t0,
            })
    bar.close()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "ground_truth.json").write_text(json.dumps(results, indent=1) + "\n")
    _figures(calib, risks, args.figures)
    for c in results["configs"]:
        print(f"{c['test']:8s} pool {c['pool']:5d}: tests {c['tests']:5d} safe {c['safe']:5d} "
              f"E {c['expected_safe']:8.1f} z {c['z']:+.2f} | paths {c['paths']:3d} viol "
              f"{c['violations']:3d} on-infeasible {c['paths_on_infeasible']}/"
              f"{c['infeasible_instances']} found {c['found_within_p_max']}/"
              f"{c['feasible_instances']} cost x{c['cost_ratio_median']} "
              f"({c['seconds']:.0f} s)")
        print("    " + "; ".join(f"{k} {v['paths']}/{v['instances']} (viol {v['violations']})"
                                 for k, v in c["groups"].items()))


def _figures(calib: dict[str, list[tuple[float, bool]]], risks: dict[str, list[float]],
             out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    edges = np.linspace(0, 1, 11)
    for test, pts in calib.items():
        if not pts:
            continue
        oc = np.array([p for p, _ in pts])
        safe = np.array([s for _, s in pts], dtype=float)
        k = np.clip(np.digitize(oc, edges) - 1, 0, 9)
        xs, ys = [], []
        for b in range(10):
            m = k == b
            if m.sum() >= 5:
                xs.append(oc[m].mean())
                ys.append(safe[m].mean())
        ax.plot(xs, ys, "o-", label=test)
    ax.plot([0, 1], [0, 1], "k:", lw=1)
    ax.set_xlabel("exact OC at the pool probability (bin mean)")
    ax.set_ylabel("share declared safe")
    ax.set_title("per-test calibration (pool 1000)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "ground_truth_calibration.png", dpi=110)
    fig, ax = plt.subplots(figsize=(5, 4))
    for test, r in risks.items():
        if r:
            ax.hist(r, bins=np.linspace(0, 1.3, 27), histtype="step", label=f"{test} ({len(r)})")
    ax.axvline(1, color="k", ls=":", lw=1)
    ax.set_xlabel("exact p_coll / p_max of the returned path")
    ax.set_ylabel("paths")
    ax.set_title("returned-path risk (pool 1000)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "ground_truth_risk.png", dpi=110)


if __name__ == "__main__":
    main()
