"""Benchmark of the collision hot path (WorldPool.collides) against shapely.

Run: python benchmarks/bench_geometry.py [--repeats 7]

Reports, per built-in problem (pool of 1000 worlds, seed 0):
- the typical planner call: one pose, 250 drawn worlds (median microseconds per call);
- the call overhead: one pose, no world;
- ns per (pose, world, obstacle piece) in a large call (16 poses as in a swept primitive, all
  1000 worlds), for poses uniform in the region (mostly box rejections) and for poses on the
  obstacles' mean outlines (the separating-axis test runs);
- shapely 2 (vectorised ``intersects``) on the same near pairs, ns per pair, and the ratio.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np
from tqdm import tqdm


def _median_time(fn, repeats: int, inner: int) -> float:  # type: ignore[no-untyped-def]
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        ts.append((time.perf_counter() - t) / inner)
    return statistics.median(ts)


def _sat_pairs(a: np.ndarray, b: np.ndarray, bn: np.ndarray) -> int:
    return int(_SAT_PAIRS(a, b, bn))


def _compile_pairs():  # type: ignore[no-untyped-def]
    from numba import njit

    from muexact.planning.native.kernels import convex_hit as _convex_hit

    @njit(cache=False)
    def pairs(a, b, bn):  # type: ignore[no-untyped-def]
        hits = 0
        for k in range(a.shape[0]):
            hits += _convex_hit(a[k], a.shape[1], b[k], bn[k])
        return hits

    return pairs


_SAT_PAIRS = None


def main() -> None:
    global _SAT_PAIRS
    _SAT_PAIRS = _compile_pairs()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()

    from muexact.planning.scenes.sceneio import BUILTIN

    rows = [_bench_problem(name, args.repeats) for name in tqdm(BUILTIN, desc="problems")]
    print("\n| problem | typical call us (1 pose, 250 worlds) | overhead us (0 worlds) | "
          "ns per (pose, world, piece), uniform poses | same, poses on obstacle edges | "
          "SAT ns/pair (boxes overlap) | shapely ns/pair | shapely / SAT |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, typ, emp, far, nr, sat, sh in rows:
        print(f"| {name} | {typ:.2f} | {emp:.2f} | {far:.2f} | {nr:.2f} | {sat:.1f} | "
              f"{sh:.0f} | {sh / sat:.0f}x |")


def _bench_problem(name: str, repeats: int) -> tuple[Any, ...]:
    """All figures of one problem (see the module docstring)."""
    import shapely

    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.geometry import Footprint
    from muexact.planning.scenes.sceneio import builtin_scene

    scene = builtin_scene(name)
    pool = WorldPool(scene, 1000, 0)
    rng = np.random.default_rng(1)
    n = 400
    poses = np.column_stack([rng.uniform(0, 10, n), rng.uniform(0, 10, n),
                             rng.uniform(-np.pi, np.pi, n)])
    draws = rng.integers(0, 1000, size=(n, 250)).astype(np.int64)
    none = np.zeros(0, dtype=np.int64)
    pool.collides(poses[:1], draws[0])  # compile / load the cache
    k = [0]

    def typical() -> None:
        i = k[0] = (k[0] + 1) % n
        pool.collides(poses[i:i + 1], draws[i])

    def empty() -> None:
        i = k[0] = (k[0] + 1) % n
        pool.collides(poses[i:i + 1], none)

    t_typ = _median_time(typical, repeats, 2000)
    t_empty = _median_time(empty, repeats, 2000)
    all_w = np.arange(1000, dtype=np.int64)
    pieces = len(pool.pieces.nv)
    # far: uniform poses; near: poses whose footprint centre sits on a mean obstacle edge
    sweeps_far = [poses[i:i + 16] for i in range(0, n - 16, 16)]
    fp = Footprint(scene.footprint)
    edge_pts = []
    for ob in pool.prepared:
        outline = ob.place(np.asarray(ob.obstacle.mean)[None])[0].reshape(-1, 2)
        for a, b in zip(outline, np.roll(outline, -1, axis=0), strict=True):
            for t in np.linspace(0, 1, 8, endpoint=False):
                edge_pts.append(a + t * (b - a) - fp.centroid)
    edge_pts = np.array(edge_pts)
    near = np.column_stack([edge_pts, rng.uniform(-np.pi, np.pi, len(edge_pts))])
    sweeps_near = [near[rng.integers(0, len(near), 16)] for _ in range(24)]
    j = [0]

    def big_far() -> None:
        j[0] = (j[0] + 1) % len(sweeps_far)
        pool.collides(sweeps_far[j[0]], all_w)

    def big_near() -> None:
        j[0] = (j[0] + 1) % len(sweeps_near)
        pool.collides(sweeps_near[j[0]], all_w)

    t_far = _median_time(big_far, repeats, 20)
    t_near = _median_time(big_near, repeats, 20)
    per_far = (t_far - t_empty) / (16 * pieces) * 1e9
    per_near = (t_near - t_empty) / (16 * pieces) * 1e9
    # one pair at a time, both sides on the same pairs: near footprints x pieces whose
    # boxes overlap (so the separating-axis test really runs)
    placed = fp.place(near)[0]
    fbox = np.concatenate([placed.min(axis=1), placed.max(axis=1)], axis=1)
    pb = pool.pieces.aabb
    ii, pp = np.nonzero((fbox[:, None, 0] <= pb[None, :, 2])
                        & (fbox[:, None, 2] >= pb[None, :, 0])
                        & (fbox[:, None, 1] <= pb[None, :, 3])
                        & (fbox[:, None, 3] >= pb[None, :, 1]))
    ii, pp = ii[:20000], pp[:20000]
    a = np.ascontiguousarray(placed[ii])
    b = np.ascontiguousarray(pool.pieces.verts[pp])
    bn = np.ascontiguousarray(pool.pieces.nv[pp])
    _sat_pairs(a, b, bn)
    t_sat = _median_time(lambda: _sat_pairs(a, b, bn), repeats, 3) / len(ii) * 1e9
    fa, fb = shapely.polygons(a), shapely.polygons(b)
    t_shapely = _median_time(lambda: shapely.intersects(fa, fb), repeats, 1) \
        / len(ii) * 1e9
    return (name, t_typ * 1e6, t_empty * 1e6, per_far, per_near, t_sat, t_shapely)


if __name__ == "__main__":
    main()
