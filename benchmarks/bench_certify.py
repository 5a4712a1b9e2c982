"""Benchmark of certify_path: the certified interval plus the 10 000-world Monte Carlo.

Run: python benchmarks/bench_certify.py [--repeats 5] [--seeds 4]

For each built-in problem, paths returned by the planners (``muexact.planning.plan``, RRT and
Hybrid A*, seeds 0..SEEDS-1, SPRT at p_max 0.1, BL at 0.25; certification switched off there)
are certified in both modes. The paths are planned in swept mode: a path planned on end poses may
cut a corner of a static obstacle between them, which swept certification refuses (it is not a
path in that mode), while a swept path is a path in both modes, so both rows certify the same
paths. Defaults: 20 000 pose samples per
obstacle, confidence 0.99, 10 000 fresh worlds. Without the planners, greedy primitives towards
the goal stand in. Reported: median and worst seconds over paths and repeats, the Monte Carlo
part alone (pool of 10 000 worlds + one query), and the first call in the process (numba cache
load, scipy import). Target: under 0.2 s per path.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np
from tqdm import tqdm


def greedy_path(scene: Any, steps: int = 40) -> np.ndarray:
    """Primitives chosen greedily towards the goal centre (obstacles ignored), in the region."""
    from muexact.planning.scenes.geometry import footprint_in_region
    from muexact.planning.scenes.primitives import apply_primitives

    gx, gy = scene.goal_centre
    path = [np.asarray(scene.start, dtype=np.float64)]
    for _ in range(steps):
        ends = apply_primitives(path[-1], scene)
        ok = footprint_in_region(scene, ends)
        d = np.hypot(ends[:, 0] - gx, ends[:, 1] - gy) + np.where(ok, 0, 1e9)
        path.append(ends[int(np.argmin(d))])
        if scene.in_goal(path[-1][0], path[-1][1]):
            break
    return np.array(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args()

    from muexact.planning.check.certify import certify_path, checked_poses
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.sceneio import BUILTIN, builtin_scene

    scene0 = builtin_scene("BL")
    t = time.perf_counter()
    certify_path(scene0, greedy_path(scene0), rng=0)
    first = time.perf_counter() - t
    rows = []
    for name in tqdm(BUILTIN, desc="problems"):
        scene = builtin_scene(name)
        paths, source = planned_paths(name, args.seeds)
        for mode in ("endpoints", "swept"):
            totals, mcs, results, poses = [], [], [], []
            for path in paths:
                pts = checked_poses(scene, path, mode)
                poses.append(len(pts))
                for r in range(args.repeats):
                    t = time.perf_counter()
                    results.append(certify_path(scene, path, mode=mode, rng=r))
                    totals.append(time.perf_counter() - t)
                    t = time.perf_counter()
                    WorldPool(scene, 10000, r).collides_all(pts)
                    mcs.append(time.perf_counter() - t)
            rows.append((name, mode, source, len(paths), statistics.median(poses),
                         statistics.median(totals), max(totals), statistics.median(mcs),
                         statistics.median(r.upper - r.lower for r in results),
                         max(abs(r.mc - r.estimate) for r in results)))
    print(f"\nfirst call in the process (numba cache load, scipy import): {first:.3f} s\n")
    print("| problem | mode | paths | median checked poses | median s | worst s | MC part s | "
          "median upper - lower | max abs(mc - estimate) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, mode, source, n, m, med, worst, mc, width, gap in rows:
        print(f"| {name} | {mode} | {n} {source} | {m:.0f} | {med:.3f} | {worst:.3f} | "
              f"{mc:.3f} | {width:.4f} | {gap:.4f} |")


def planned_paths(name: str, seeds: int) -> tuple[list[np.ndarray], str]:
    """Solved paths of RRT and Hybrid A* on a problem, or greedy stand-ins without planners."""
    from muexact.planning.scenes.sceneio import builtin_scene

    try:
        from muexact.planning.planner_api import plan
    except ImportError:
        return [greedy_path(builtin_scene(name))], "greedy"
    p_max = "0.25" if name == "BL" else "0.1"
    paths = []
    for planner in ("rrt", "hybrid-astar"):
        for seed in range(seeds):
            r = plan(name, planner=planner, test="sprt", p_max=p_max, seed=seed,
                     mode="swept", certify=False)
            if r.solved:
                paths.append(np.asarray(r.poses))
    if not paths:
        return [greedy_path(builtin_scene(name))], "greedy"
    return paths, "planned"


if __name__ == "__main__":
    main()
