"""An independent truth for a path's collision probability: shapely over fresh Monte Carlo worlds.

Shared by ``tests/test_calibration.py`` and ``benchmarks/bench_calibration.py``. It reads the
scene's data (maps, scenario probabilities, obstacle polygons, Gaussian poses, the footprint) and
nothing else of muexact: worlds are drawn here with numpy, polygons placed here by the scene's
pose convention (rotate about the polygon's own area centroid, then translate), and collisions
decided by shapely's ``intersects`` (closed sets: touching collides). A circle test on the
centroids (obstacle radius + footprint radius) skips pairs that cannot touch before shapely runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon


@dataclass(frozen=True)
class Truth:
    """``estimate`` = hits / worlds, with its standard error ``sqrt(p (1 - p) / worlds)``."""

    estimate: float
    stderr: float
    hits: int
    worlds: int


def _centroid(points: np.ndarray) -> np.ndarray:
    c = Polygon(points).centroid
    return np.array([c.x, c.y])


def place(points: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Vertices (n, v, 2) of the local polygon ``points`` (v, 2) at ``poses`` (n, 3)."""
    c = _centroid(points)
    rel = points - c
    cos, sin = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = cos * rel[None, :, 0] - sin * rel[None, :, 1]
    y = sin * rel[None, :, 0] + cos * rel[None, :, 1]
    return np.stack([x + c[0] + poses[:, :1], y + c[1] + poses[:, 1:2]], axis=-1)


def true_p_coll(scene: Any, poses: Any, worlds: int = 100_000, seed: int = 0,
                block: int = 50_000) -> Truth:
    """The share of ``worlds`` fresh worlds in which the footprint at some pose of ``poses``
    touches a present obstacle (end poses only, as the paper's protocol checks)."""
    rng = np.random.default_rng(seed)
    fp = np.asarray(scene.footprint, dtype=float)
    path = np.asarray(poses, dtype=float).reshape(-1, 3)
    feet = place(fp, path)
    path_geom = shapely.union_all(shapely.polygons(feet))
    shapely.prepare(path_geom)
    centres = feet.mean(axis=1)  # any interior point serves for the circle test
    fp_radius = float(np.max(np.linalg.norm(feet - centres[:, None, :], axis=2)))
    tree = cKDTree(centres)
    hits = 0
    done = 0
    while done < worlds:
        n = min(block, worlds - done)
        hit = np.zeros(n, dtype=bool)
        for m in scene.maps:
            cum = np.cumsum([float(s.p) for s in m.scenarios])
            pick = np.minimum(np.searchsorted(cum, rng.random(n), side="right"),
                              len(m.scenarios) - 1)
            for j, sc in enumerate(m.scenarios):
                where = np.flatnonzero(pick == j)
                for ob in sc.obstacles:
                    pts = np.asarray(ob.polygon, dtype=float)
                    mean = np.asarray(ob.mean, dtype=float)
                    cov = np.asarray(ob.cov, dtype=float)
                    # mean + L z, L L^T = cov by eigh (singular covariances are fine)
                    vals, vecs = np.linalg.eigh(cov)
                    root = vecs * np.sqrt(np.clip(vals, 0.0, None))
                    z = rng.standard_normal((len(where), 3))
                    ob_poses = mean + z @ root.T
                    verts = place(pts, ob_poses)
                    mid = verts.mean(axis=1)
                    radius = float(np.max(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
                    near, _ = tree.query(mid, k=1)
                    cand = np.flatnonzero(near <= radius + fp_radius + 1e-6)
                    if len(cand) == 0:
                        continue
                    geoms = shapely.polygons(verts[cand])
                    touched = shapely.intersects(path_geom, geoms)
                    hit[where[cand[touched]]] = True
        hits += int(np.count_nonzero(hit))
        done += n
    p = hits / worlds
    return Truth(p, math.sqrt(max(p * (1 - p), 0.0) / worlds), hits, worlds)
