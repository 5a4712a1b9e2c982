"""Benchmark: which difference between muexact's Hybrid A* and the published one moves Table I?

A Hybrid A* written against the planner contract only (``muexact.planning.contract``; it lives in
``tests/hastar_variants.py``, the tests' independent reference for both rule sets), whose
every rule that differs between muexact's built-in search and the published code (as we read
it, docs/hybrid_astar_vs_paper.md) is a switch:

- ``cells``: ``floor`` (ours: x cell ``[k d, (k + 1) d)``) or ``ceil`` (published: ``(k d - d,
  k d]``); they differ only for an x or y on a multiple of 0.25 m, which is where the start and
  every straight-ahead node of MG-SU, HG-HU and BL lie (x = 5.0);
- ``replace``: ``g`` (ours: a child into a queued cell replaces the queued node only if its
  travelled length is shorter) or ``f`` (published: if its ``g + h`` is smaller, so at equal
  ``g`` the child nearer the goal wins);
- ``ties``: ``h`` (ours: equal ``g + h`` break on ``h``, then on insertion order) or ``cells``
  (published: on the cell, lexicographically, x first);
- ``tests``: ``lean`` (ours: a child is tested only if the search could keep it) or ``all``
  (published: every child is tested, except one into a cell a passing sibling already took,
  and is thrown away afterwards if its cell is closed or queued with a better value; it costs
  checks, and a passing child that is thrown away still takes its cell from later siblings).

``ours`` (floor, g, h, lean) makes the same search as the built-in ``hybrid-astar``;
``published`` (ceil, f, cells, all) is the published one. Each variant flips one switch of one
of the two. Prints, per cell and variant, the solved share, the mean / std of the Monte Carlo
``p_coll`` (10 000 fresh worlds) of solved paths, the share of paths in the lower route family
(``p_coll`` < ``--split``), the mean memo misses ("checks") and the z of the mean against the
paper's (both sides' sampling error; then also the error of the paper's shared truth pool).
Run::

    python benchmarks/bench_hastar_variants.py --seeds 30
    python benchmarks/bench_hastar_variants.py --seeds 60 --variants ours@0.6,published@0.5

(``NAME@DURATION`` runs a variant with primitives of that duration: 0.5 s is what the published
code drives, docs/hybrid_astar_vs_paper.md.)
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import statistics
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from muexact.planning.planner_api import plan
from muexact.planning.registry import planner_names, register_planner
from muexact.planning.scenes.sceneio import builtin_scene

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from hastar_variants import VARIANTS, variant_hastar  # noqa: E402  (the search, shared with its test)

PAPER = Path(__file__).resolve().parent / "data" / "anchors" / "table1_paper.csv"
#: (problem, test, p_max): the 7 cells outside the paper's sampling error, then 3 inside
CELLS = (("HG-HU", "sprt", "0.01"), ("HG-HU", "sprt", "0.1"), ("BL", "sprt", "0.25"),
         ("BL", "ztest", "0.25"), ("MG-SU", "ztest", "0.1"), ("MG-SU", "sprt", "0.25"),
         ("MG-SU", "ztest", "0.25"), ("MG-HU", "sprt", "0.1"), ("HG-HU", "ztest", "0.1"),
         ("MG-SU", "sprt", "0.1"))


def _register(name: str) -> str:
    pname = f"hastar-{name}"
    if pname not in planner_names():
        rules = VARIANTS[name]
        register_planner(pname, lambda ch, rng, n: variant_hastar(ch, n, rules))
    return pname


def _paper() -> dict[tuple[str, str, str], dict[str, str]]:
    with open(PAPER, newline="") as fh:
        return {(r["problem"], r["test"], r["p_max"]): r for r in csv.DictReader(fh)
                if r["planner"] == "HA*"}


def z_mean(ours: list[float], mean: float, std: float, n_paper: int,
           truth_pool: int | None = None) -> float:
    """Welch z of our mean against the paper's (population sds, as docs/benchmarks/table1).

    ``truth_pool``: also count the error of the paper's one shared truth pool of that many
    worlds, ``mean (1 - mean) / truth_pool`` on the variance (an upper bound on it; see
    docs/hybrid_astar_vs_paper.md).
    """
    if len(ours) < 2 or n_paper < 2:
        return math.nan
    var = statistics.pvariance(ours) / (len(ours) - 1) + std ** 2 / (n_paper - 1)
    if truth_pool:
        var += mean * (1 - mean) / truth_pool
    return (statistics.fmean(ours) - mean) / math.sqrt(var) if var > 0 else math.nan


def _variant(token: str, default: float | None) -> tuple[str, float | None]:
    """``name`` or ``name@duration`` -> (name, duration or the default)."""
    name, _, dur = token.partition("@")
    if name not in VARIANTS and name != "builtin":
        raise SystemExit(f"bench_hastar_variants: unknown variant {name!r}")
    return name, float(dur) if dur else default


def plot_paths(path: str, scene, runs: dict[str, list], split: float) -> None:
    """One panel per variant: the returned paths (footprint centroids) over the scene."""
    from matplotlib.figure import Figure

    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.scene_plot import plot_scene

    fig = Figure(figsize=(4.2 * len(runs), 4.6))
    off = np.mean(np.asarray(scene.footprint, dtype=float), axis=0)
    for i, (label, rs) in enumerate(runs.items()):
        ax = fig.add_subplot(1, len(runs), i + 1)
        plot_scene(scene, pool=WorldPool(scene, 40, 0), ax=ax, samples=40)
        ok = [r for r in rs if r.solved]
        low = sum(r.p_coll.mc < split for r in ok)
        for r in ok:
            xy = np.asarray(r.poses)[:, :2] + off
            ax.plot(xy[:, 0], xy[:, 1], lw=0.8, alpha=0.6,
                    color="tab:blue" if r.p_coll.mc < split else "tab:red")
        ax.set_title(f"{label}: {low} of {len(ok)} paths with p_coll < {split}\n"
                     f"(blue), the others red", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--first-seed", type=int, default=5000)
    ap.add_argument("--variants", default="ours,published",
                    help=f"comma-separated NAME or NAME@DURATION, NAME of "
                         f"{', '.join(VARIANTS)}, builtin")
    ap.add_argument("--cells", default="all",
                    help="comma-separated indices into CELLS, all (CELLS), or rest (the paper's "
                         "other 10 Hybrid A* cells)")
    ap.add_argument("--split", type=float, default=0.02, help="lower route family: p_coll below")
    ap.add_argument("--duration", type=float, default=None,
                    help="primitive duration (s) instead of the protocol's 0.6 (0.5: what the "
                         "published code drives, see docs/hybrid_astar_vs_paper.md); the step "
                         "cost stays 0.48")
    ap.add_argument("--csv", help="also write one row per plan here (a new file)")
    ap.add_argument("--plot", help="draw the first cell's returned paths, one panel per variant")
    args = ap.parse_args()
    variants = [_variant(t, args.duration) for t in args.variants.split(",")]
    paper = _paper()
    tname = {"sprt": "SPRT", "ztest": "MC"}
    if args.cells == "all":
        cells = list(CELLS)
    elif args.cells == "rest":
        test_of = {v: k for k, v in tname.items()}
        cells = [(pr, test_of[t], pm) for pr, t, pm in paper if (pr, test_of[t], pm) not in CELLS]
    else:
        cells = [CELLS[int(i)] for i in args.cells.split(",")]
    rows, drawn = [], {}
    print("| problem | test | p_max | variant | duration s | solved % | p_coll MC mean ± std "
          "| low family % | checks 1e6 | z mean | z mean, truth pool |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    bar = tqdm(total=len(cells) * len(variants) * args.seeds, unit="plan", desc="hastar variants")
    for ci, (problem, test, pm) in enumerate(cells):
        p = paper[(problem, tname[test], pm)]
        for name, dur in variants:
            scene = builtin_scene(problem)
            if dur is not None:
                scene = dataclasses.replace(scene, duration=dur)
            planner = "hybrid-astar" if name == "builtin" else _register(name)
            rs = []
            for s in range(args.seeds):
                r = plan(scene, planner=planner, test=test, p_max=pm,
                         seed=args.first_seed + s, mode="endpoints", guarantee="none")
                rs.append(r)
                rows.append({"problem": problem, "test": test, "p_max": pm, "variant": name,
                             "duration": scene.duration, "seed": args.first_seed + s,
                             "solved": int(r.solved),
                             "p_coll_mc": r.p_coll.mc if r.solved else "",
                             "memo_misses": r.memo_misses, "cost": r.cost or ""})
                bar.update(1)
            if ci == 0:
                drawn[f"{name} ({scene.duration:g} s)"] = (scene, rs)
            ok = [r.p_coll.mc for r in rs if r.solved]
            mean = f"{statistics.fmean(ok):.3f} ± {statistics.pstdev(ok):.3f}" if ok else "-"
            low = f"{100 * sum(v < args.split for v in ok) / len(ok):.0f}" if ok else "-"
            n_paper = round(2 * float(p["solved_percent"]))
            pm_, ps_ = float(p["p_coll_mean"]), float(p["p_coll_std"])
            z, zp = z_mean(ok, pm_, ps_, n_paper), z_mean(ok, pm_, ps_, n_paper, 10_000)
            checks = statistics.fmean(r.memo_misses for r in rs) / 1e6
            tqdm.write(f"| {problem} | {test} | {pm} | {name} | {scene.duration:g} | "
                       f"{100 * len(ok) / args.seeds:.0f} | {mean} | {low} | {checks:.2f} | "
                       f"{z:+.1f} | {zp:+.1f} |")
        tqdm.write(f"| {problem} | {test} | {pm} | paper | | {p['solved_percent']} | "
                   f"{p['p_coll_mean']} ± {p['p_coll_std']} | | {p['checks_1e6_mean']} | | |")
    bar.close()
    if args.csv:
        with open(args.csv, "x", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    if args.plot:
        first = next(iter(drawn.values()))[0]
        plot_paths(args.plot, first, {k: v[1] for k, v in drawn.items()}, args.split)


if __name__ == "__main__":
    main()
