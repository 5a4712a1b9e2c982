"""The world-sample pool: pre-drawn worlds and the planners' collision hot path.

Interface (stable)::

    pool = WorldPool(scene, size=1000, rng=seed_or_generator)
    pool.size                                   # number of worlds
    pool.collides(poses (m, 3), worlds (int array)) -> bool (len(worlds),)
    pool.collides_all(poses) -> bool (size,)
    pool.sample_fresh(n, rng) -> WorldPool      # a new, independent pool (for Monte Carlo)
    pool.scenario                               # (size, maps) int: the scenario drawn per map
    pool.present(w) -> list of (obstacle id, pose)   # obstacles of world w and their poses

A world draws, for each independent map, one scenario (categorical with the map's exact
probabilities, rounded to float only to sample), then one Gaussian pose per obstacle of that
scenario. The obstacles' world-frame convex pieces are computed once, so a collision query is a
single compiled loop (``muexact.planning.scenes.geometry``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.model import Obstacle
from muexact.planning.native import kernels
from muexact.planning.scenes.polygons import (
    Footprint,
    PieceSet,
    convex_pieces,
    pack_pieces,
    place_points,
    polygon_centroid,
)
from muexact.planning.scenes.scene import Scene

#: Most worlds (or pose samples) drawn at once: far above the paper's pools, short of memory.
MAX_DRAWS = 1_000_000


def as_generator(rng: Any) -> np.random.Generator:
    """A numpy Generator from a Generator, an int seed, a SeedSequence or None (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng < 0:
        raise ParameterError("seed", f"must be a non-negative integer, got {rng}")
    return np.random.default_rng(rng)


def pose_factor(cov: Any) -> np.ndarray:
    """A matrix ``L`` with ``L L^T = cov`` for a symmetric PSD covariance (eigen-decomposition)."""
    c = np.asarray(cov, dtype=np.float64)
    vals, vecs = np.linalg.eigh((c + c.T) / 2)
    return vecs * np.sqrt(np.clip(vals, 0.0, None))


@dataclass(frozen=True)
class PreparedObstacle:
    """An obstacle ready for placement: convex pieces centred on its centroid, pose factor."""

    obstacle: Obstacle
    centroid: np.ndarray
    verts: np.ndarray  # (P, V, 2) local pieces relative to the centroid
    nv: np.ndarray
    factor: np.ndarray

    @staticmethod
    def of(obstacle: Obstacle) -> PreparedObstacle:
        """Prepare one obstacle (convex decomposition off the hot path)."""
        c = polygon_centroid(obstacle.polygon)
        verts, nv = pack_pieces([q - c for q in convex_pieces(obstacle.polygon)])
        return PreparedObstacle(obstacle, c, verts, nv, pose_factor(obstacle.cov))

    @property
    def random(self) -> bool:
        """Whether the pose has any noise (a zero covariance means a fixed pose)."""
        return bool(np.any(self.factor != 0))

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` Gaussian poses (n, 3)."""
        z = rng.standard_normal((n, 3))
        return np.asarray(self.obstacle.mean) + z @ self.factor.T

    def place(self, poses: np.ndarray) -> np.ndarray:
        """World vertices of every piece at every pose: (n, P, V, 2)."""
        return place_points(self.verts, poses, self.centroid)


def pieces_of_samples(ob: PreparedObstacle, poses: np.ndarray,
                      owners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World vertices, vertex counts and owner world of every piece of ``ob`` at ``poses``."""
    n, npieces = len(poses), len(ob.nv)
    verts = ob.place(poses).reshape(n * npieces, ob.verts.shape[1], 2)
    nv = np.tile(ob.nv, n)
    own = np.repeat(owners, npieces)
    return verts, nv, own


def _pad_to(verts: np.ndarray, v: int) -> np.ndarray:
    if verts.shape[1] == v:
        return verts
    pad = np.repeat(verts[:, -1:, :], v - verts.shape[1], axis=1)
    return np.concatenate([verts, pad], axis=1)


def merge_pieces(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                 worlds: int) -> tuple[PieceSet, np.ndarray]:
    """Pack pieces from several obstacles into one :class:`PieceSet`; also the sort order."""
    if not parts:
        return PieceSet.build(np.zeros((0, 3, 2)), np.zeros(0, np.int64),
                              np.zeros(0, np.int64), worlds), np.zeros(0, np.int64)
    vmax = max(p[0].shape[1] for p in parts)
    verts = np.concatenate([_pad_to(p[0], vmax) for p in parts])
    nv = np.concatenate([p[1] for p in parts])
    own = np.concatenate([p[2] for p in parts]).astype(np.int64)
    order = np.argsort(own, kind="stable")
    return PieceSet.build(verts, nv, own, worlds), order


class WorldPool:
    """``size`` pre-drawn worlds of a scene, with their obstacle pieces in world coordinates.

    ``rng`` is a seed, a SeedSequence or a numpy Generator (default seed 0: reproducible).

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> pool = WorldPool(builtin_scene("BL"), size=100, rng=1)
    >>> pool.collides(np.array([[5.0, 0.2, 1.57]]), np.arange(100)).any()
    np.False_
    """

    def __init__(self, scene: Scene, size: int = 1000, rng: Any = 0) -> None:
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise ParameterError("size", f"the pool needs a positive integer size, got {size!r}")
        if size > MAX_DRAWS:
            raise ParameterError("size", f"{size} worlds exceed the limit of {MAX_DRAWS}")
        gen = as_generator(rng)
        self.scene = scene
        self.size = int(size)
        self.footprint = Footprint(scene.footprint)
        #: (map, scenario, index) of each obstacle id, in document order
        self.obstacle_ids: list[tuple[int, int, int]] = []
        self.prepared: list[PreparedObstacle] = []
        for i, j, k, o in scene.obstacles():
            self.obstacle_ids.append((i, j, k))
            self.prepared.append(PreparedObstacle.of(o))
        n = self.size
        self.scenario = np.zeros((n, len(scene.maps)), dtype=np.int64)
        for i, m in enumerate(scene.maps):
            cum = np.cumsum([float(s.p) for s in m.scenarios])
            u = gen.random(n)
            self.scenario[:, i] = np.minimum(np.searchsorted(cum, u, side="right"),
                                             len(m.scenarios) - 1)
        #: per obstacle id: the worlds it is present in and its pose there
        self.obstacle_worlds: list[np.ndarray] = []
        self.obstacle_poses: list[np.ndarray] = []
        parts = []
        owner_ids = []
        for g, ((i, j, _k), ob) in enumerate(zip(self.obstacle_ids, self.prepared, strict=True)):
            ws = np.flatnonzero(self.scenario[:, i] == j)
            poses = ob.sample(len(ws), gen)
            self.obstacle_worlds.append(ws)
            self.obstacle_poses.append(poses)
            parts.append(pieces_of_samples(ob, poses, ws))
            owner_ids.append(np.full(len(ws) * len(ob.nv), g, dtype=np.int64))
        self.pieces, order = merge_pieces(parts, n)
        ids = np.concatenate(owner_ids) if owner_ids else np.zeros(0, np.int64)
        #: obstacle id of each packed piece
        self.piece_obstacle = ids[order]
        self._all = np.arange(n, dtype=np.int64)

    def collides(self, poses: np.ndarray, worlds: np.ndarray) -> np.ndarray:
        """True where the footprint at ANY of ``poses`` (m, 3) hits ANY obstacle of that world.

        ``worlds`` is an integer array of pool indices (repeats allowed); the result is a bool
        array of the same length. This is the planners' hot path (one compiled call).
        """
        p = poses if (isinstance(poses, np.ndarray) and poses.dtype == np.float64
                      and poses.ndim == 2 and poses.flags.c_contiguous) \
            else np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
        w = worlds if (isinstance(worlds, np.ndarray) and worlds.dtype == np.int64) \
            else np.ascontiguousarray(worlds, dtype=np.int64)
        fp, ps = self.footprint, self.pieces
        try:
            res = kernels.collide_worlds(p, w, fp.verts, fp.nv, fp.centroid, ps.start, ps.verts,
                                  ps.nv, ps.aabb)
        except IndexError:
            raise ParameterError("worlds", f"a world index is outside 0..{self.size - 1}") \
                from None
        return res.view(np.bool_)

    def collides_all(self, poses: np.ndarray) -> np.ndarray:
        """:meth:`collides` over every world of the pool."""
        return self.collides(poses, self._all)

    def sample_fresh(self, n: int, rng: Any) -> WorldPool:
        """A new pool of ``n`` worlds of the same scene, drawn from ``rng`` (e.g. for Monte Carlo).

        ``rng`` is required: a fresh pool must not silently reuse the seed of this one.
        """
        return WorldPool(self.scene, n, rng)

    def present(self, world: int) -> list[tuple[int, np.ndarray]]:
        """The obstacles present in ``world`` as ``(obstacle id, pose)``, in id order."""
        out = []
        for g, ws in enumerate(self.obstacle_worlds):
            k = np.searchsorted(ws, world)
            if k < len(ws) and ws[k] == world:
                out.append((g, self.obstacle_poses[g][k]))
        return out

    def outlines(self, obstacle_id: int) -> np.ndarray:
        """World-frame outlines of one obstacle over all worlds it is present in: (n, v, 2)."""
        ob = self.prepared[obstacle_id]
        poses = self.obstacle_poses[obstacle_id]
        poly = np.asarray(ob.obstacle.polygon, dtype=np.float64) - ob.centroid
        return place_points(poly, poses, ob.centroid)
