"""The certified collision probability of a path (Eqs. (1)-(2) with per-obstacle bounds).

Interface (stable)::

    certify_path(scene, poses (n, 3), mode="swept" | "endpoints", confidence=0.99, rng=None,
                 mc_samples=10000, samples=SAMPLES, resolution=SWEPT_RESOLUTION,
                 motion="unicycle")
        -> CertifiedPCollision(estimate, lower, upper, confidence, mc, mode, ...)

Method. For every uncertain obstacle ``k`` (of scenario ``j`` of map ``i``) its hit
probability ``p^k_ij`` (the footprint along the path touches the obstacle at its Gaussian pose)
is estimated from ``samples`` poses drawn for that obstacle alone: ``h`` hits give the estimate
``h / N`` and an exact
Clopper-Pearson interval at level ``1 - (1 - confidence) / K`` (Bonferroni over the ``K`` random
obstacles), so all ``K`` intervals hold together with probability at least ``confidence``. Eqs.
(1)-(2) are monotone in each ``p^k_ij`` (and use each once), so evaluating them on the intervals
(exactly, in rationals, rounded outwards) gives ``[lower, upper]`` holding at ``confidence``.
An obstacle with a zero covariance is placed once and counts exactly (0 or 1), decided with a
tolerance band (:data:`BAND`): the footprint must touch the obstacle shrunk by ``BAND`` to count
in the lower bound, and misses it only if it misses the obstacle grown by ``BAND`` (upper bound);
a footprint within the band of touching counts out for the lower and in for the upper bound, so
floating-point geometry never silently decides a touching case. When every obstacle is fixed,
``exact_lower`` / ``exact_upper`` are Eqs. (1)-(2) on those hit sets as exact fractions. Beside
it, ``mc`` is the paper's plain Monte Carlo estimate: the fraction of ``mc_samples`` fresh worlds
hit.

Inside :func:`muexact.interrupt.deferred`, a Ctrl-C makes :func:`certify_path` raise
``KeyboardInterrupt`` at its next obstacle (between compiled calls, never inside one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact import interrupt
from muexact.errors import InputError, ParameterError
from muexact.interval import Interval
from muexact.planning.check.worlds import MAX_DRAWS, PreparedObstacle, WorldPool, as_generator
from muexact.planning.native import jitcache
from muexact.planning.scenes.primitives import SWEPT_RESOLUTION, arc_between
from muexact.planning.scenes.scene import MAX_COORDINATE, Scene
from muexact.probability import collision_probability
from muexact.sequential.binomial import clopper_pearson

#: Default number of pose samples per obstacle for the interval.
SAMPLES = 20000

#: Most poses a path may check (its poses in endpoints mode, its whole sweep in swept mode).
MAX_CHECKED_POSES = 1_000_000

MODES = ("swept", "endpoints")

#: The touching tolerance (m) of fixed obstacles: a footprint closer than this to touching, or
#: overlapping by less, is "in the band" (out for the lower bound, in for the upper one). It is
#: the geometry's own epsilon, far above the rounding error of placing polygons (coordinates up to
#: 1e3 m; beyond that the band still holds but with relatively fewer digits to spare).
BAND = 1e-8


@dataclass(frozen=True)
class CertifiedPCollision:
    """A path's collision probability: point estimate, ``[lower, upper]`` at ``confidence``, MC.

    ``estimate`` is Eqs. (1)-(2) on the per-obstacle frequencies; ``mc`` the fraction of
    ``mc_samples`` fresh worlds in which the path collides; ``checked_poses`` how many poses
    were tested (all given poses in ``endpoints`` mode, the sweep in ``swept`` mode).
    """

    estimate: float
    lower: float
    upper: float
    confidence: float
    mc: float
    mode: str
    samples: int
    mc_samples: int
    random_obstacles: int
    checked_poses: int
    exact_lower: Fraction | None = None
    exact_upper: Fraction | None = None
    band_obstacles: int = 0

    def to_json(self) -> dict[str, Any]:
        """The JSON object (the ``p_coll`` field of ``muexact plan --json``).

        ``exact_lower`` / ``exact_upper`` (fraction strings) appear only when every obstacle is
        fixed; ``band_obstacles`` counts the fixed obstacles within :data:`BAND` of touching.
        """
        doc: dict[str, Any] = {
            "estimate": self.estimate, "lower": self.lower, "upper": self.upper,
            "confidence": self.confidence, "mc": self.mc, "mode": self.mode,
            "samples": self.samples, "mc_samples": self.mc_samples,
            "random_obstacles": self.random_obstacles, "checked_poses": self.checked_poses,
            "band_obstacles": self.band_obstacles}
        if self.exact_lower is not None and self.exact_upper is not None:
            doc["exact_lower"] = str(self.exact_lower)
            doc["exact_upper"] = str(self.exact_upper)
        return doc

    @property
    def exact(self) -> bool:
        """Whether the scene is deterministic, so ``exact_lower`` / ``exact_upper`` are set."""
        return self.exact_lower is not None


def checked_poses(scene: Scene, poses: Any, mode: str = "swept",
                  resolution: float = SWEPT_RESOLUTION, legal: bool = True,
                  motion: str = "unicycle") -> np.ndarray:
    """The poses a mode checks along a path: the given ones, or also the sweep between them.

    In the swept mode ``motion`` says how consecutive poses are joined (one of
    :data:`muexact.planning.scenes.motions.MOTIONS`; default ``unicycle``, the robot's own arcs
    within 1e-6 m); anything else is refused in one line naming the step.

    With ``legal`` (default), every checked pose must keep the footprint in the region and off
    the static polygons (the trusted map), else :class:`InputError` names the path step.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> from muexact.planning.scenes.primitives import apply_primitives
    >>> s = builtin_scene("BL"); p0 = np.array(s.start)
    >>> checked_poses(s, [p0, apply_primitives(p0, s)[0]], "swept").shape
    (11, 3)
    """
    from muexact.planning.scenes.geometry import footprint_in_region

    if mode not in MODES:
        raise ParameterError("mode", f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    try:
        p = np.asarray(poses, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("poses", "expected a list of [x, y, theta] poses") from None
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise InputError("poses", "expected a non-empty list of [x, y, theta] poses")
    if len(p) > MAX_CHECKED_POSES:
        raise InputError("poses", f"{len(p)} poses, above the limit of {MAX_CHECKED_POSES}")
    if not np.all(np.isfinite(p)):
        k = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise InputError(f"poses/{k}", "pose has a NaN or infinite number")
    if not np.all(np.abs(p) <= MAX_COORDINATE):
        k = int(np.flatnonzero(~np.all(np.abs(p) <= MAX_COORDINATE, axis=1))[0])
        raise InputError(f"poses/{k}", f"a pose component is beyond the supported magnitude of "
                                       f"{MAX_COORDINATE:.0f}")
    from muexact.planning.scenes.motions import MOTIONS, path_poses

    if motion not in MOTIONS:
        raise ParameterError("motion", f"motion must be one of {', '.join(MOTIONS)}, got "
                                       f"{motion!r}")
    if mode == "endpoints" or len(p) == 1:
        out = np.ascontiguousarray(p)
        step = np.arange(len(p))
    elif motion != "unicycle":
        out, step = path_poses(scene, p, motion, resolution)
        if len(out) > MAX_CHECKED_POSES:
            raise InputError("poses", f"the sweep checks {len(out)} poses, above the limit of "
                                      f"{MAX_CHECKED_POSES}; use the endpoints mode or a "
                                      "shorter path")
    else:
        parts = [p[:1]]
        steps = [np.zeros(1, dtype=np.int64)]
        total = 1
        for k in range(1, len(p)):
            try:
                arc = arc_between(p[k - 1], p[k], scene, resolution)
            except InputError as exc:
                raise InputError(f"poses/{k}", exc.problem) from None
            total += len(arc)
            if total > MAX_CHECKED_POSES:
                raise InputError(f"poses/{k}", f"the sweep up to this pose checks more than "
                                               f"{MAX_CHECKED_POSES} poses; use the endpoints "
                                               "mode or a shorter path")
            parts.append(arc)
            steps.append(np.full(len(arc), k, dtype=np.int64))
        out = np.ascontiguousarray(np.concatenate(parts))
        step = np.concatenate(steps)
    if legal:
        ok = footprint_in_region(scene, out)
        if not ok.all():
            k = int(step[int(np.argmin(ok))])
            where = "at this pose" if mode == "endpoints" or k == 0 else "on the way to this pose"
            raise InputError(f"poses/{k}", f"the footprint leaves the region or hits a static "
                                           f"obstacle {where}")
    return out


def obstacle_hits(scene: Scene, poses: np.ndarray, ob: PreparedObstacle, n: int,
                  rng: np.random.Generator) -> int:
    """How many of ``n`` sampled poses of one obstacle the footprint at ``poses`` touches.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> s = builtin_scene("BL"); wall = PreparedObstacle.of(s.maps[0].scenarios[0].obstacles[0])
    >>> obstacle_hits(s, np.array([[5.0, 2.0, 0.0]]), wall, 100, np.random.default_rng(0))
    92
    """
    from muexact.planning.native import kernels
    from muexact.planning.scenes.polygons import Footprint

    fp = Footprint(scene.footprint)
    samples = np.ascontiguousarray(ob.sample(n, rng))
    p = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
    return int(kernels.sample_hits(p, fp.verts, fp.nv, fp.centroid, samples, ob.verts, ob.nv,
                                   ob.centroid))


def _offset(ob: PreparedObstacle, distance: float) -> list[PreparedObstacle]:
    """A fixed obstacle grown (``distance > 0``) or shrunk by ``|distance|``, in the world frame.

    Mitre joins: the grown polygon contains every point within ``distance`` of the obstacle and
    the shrunk one only points at least ``|distance|`` deep inside it, so both are conservative.
    A shrink may leave several pieces (a non-convex obstacle with a thin neck) or none.
    """
    from shapely.geometry import Polygon
    from shapely.geometry.polygon import orient

    from muexact.model import Obstacle
    from muexact.planning.scenes.polygons import place_points

    o = ob.obstacle
    local = np.asarray(o.polygon, dtype=np.float64) - ob.centroid
    placed = place_points(local, np.asarray(o.mean, dtype=np.float64)[None], ob.centroid)[0]
    shape = Polygon(placed).buffer(distance, join_style="mitre", mitre_limit=10.0)
    parts = [g for g in getattr(shape, "geoms", [shape]) if not g.is_empty and g.area > 0]
    return [PreparedObstacle.of(Obstacle(tuple(list(orient(g).exterior.coords)[:-1]),
                                         (0.0, 0.0, 0.0))) for g in parts]


def fixed_hit_band(scene: Scene, poses: np.ndarray, ob: PreparedObstacle,
                   hit: int | None = None) -> tuple[int, int]:
    """``(lower, upper)`` hit of a fixed obstacle: touches it shrunk / grown by :data:`BAND`.

    ``hit`` is the plain kernel answer on the obstacle itself (computed when not given). A miss
    is confirmed on the obstacle grown by the band, a hit on the obstacle shrunk by it; so
    ``lower <= upper`` and they differ only when the footprint is within the band of touching
    (rounding can move the plain answer only within it).
    """
    rng = np.random.default_rng(0)  # a fixed obstacle's sample is its mean: nothing is drawn
    if hit is None:
        hit = obstacle_hits(scene, poses, ob, 1, rng)
    if hit:
        return int(any(obstacle_hits(scene, poses, q, 1, rng) for q in _offset(ob, -BAND))), 1
    return 0, int(any(obstacle_hits(scene, poses, q, 1, rng) for q in _offset(ob, BAND)))


def fixed_hits(scene: Scene, poses: np.ndarray) -> dict[tuple[int, int, int], tuple[int, int]]:
    """``(map, scenario, obstacle) -> (lower, upper)`` hits of every fixed obstacle at ``poses``.

    ``poses`` are checked poses (:func:`checked_poses`); see :func:`fixed_hit_band`.
    """
    pts = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
    out = {}
    for i, j, k, o in scene.obstacles():
        ob = PreparedObstacle.of(o)
        if not ob.random:
            out[(i, j, k)] = fixed_hit_band(scene, pts, ob)
    return out


def _down(x: Fraction) -> float:
    f = float(x)
    return max(0.0, math.nextafter(f, -math.inf)) if Fraction(f) > x else f


def _up(x: Fraction) -> float:
    f = float(x)
    return min(1.0, math.nextafter(f, math.inf)) if Fraction(f) < x else f


def certify_path(scene: Scene, poses: Any, mode: str = "swept", confidence: float = 0.99,
                 rng: Any = 0, mc_samples: int = 10000, samples: int = SAMPLES,
                 resolution: float = SWEPT_RESOLUTION,
                 motion: str = "unicycle") -> CertifiedPCollision:
    """Certified collision probability of the path through ``poses`` (see the module docstring).

    Parameters
    ----------
    scene
        The scene whose obstacles the path is certified against.
    poses
        The path, an ``(n, 3)`` array-like of ``(x, y, heading)``.
    mode
        ``swept`` (the poses between the given ones checked too) or ``endpoints``.
    confidence
        The level at which ``[lower, upper]`` holds, strictly between 0 and 1.
    rng
        A seed, ``SeedSequence`` or ``Generator`` (default seed 0), split into two independent
        streams: the per-obstacle samples and the Monte Carlo worlds.
    mc_samples
        Fresh worlds of the Monte Carlo estimate ``mc``.
    samples
        Pose samples drawn per uncertain obstacle for its interval.
    resolution
        The swept mode's largest distance (m) a footprint point moves between checked poses.
    motion
        The swept mode's way of joining consecutive poses
        (:data:`muexact.planning.scenes.motions.MOTIONS`;
        default ``unicycle``, the robot's arcs), see :func:`checked_poses`.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> s = builtin_scene("BL")
    >>> r = certify_path(s, [s.start], mode="endpoints", rng=0)
    >>> (r.lower, r.mc, r.lower <= r.estimate <= r.upper)
    (0.0, 0.0, True)
    """
    if isinstance(confidence, bool) or not isinstance(confidence, (int, float)) \
            or not 0 < confidence < 1:
        raise ParameterError("confidence", f"must be strictly between 0 and 1, got {confidence!r}")
    for name, v in (("samples", samples), ("mc_samples", mc_samples)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise ParameterError(name, f"must be a positive integer, got {v!r}")
        if v > MAX_DRAWS:
            raise ParameterError(name, f"{v} exceeds the limit of {MAX_DRAWS}")
    gen = as_generator(rng)
    pts = checked_poses(scene, poses, mode, resolution, motion=motion)
    jitcache.notice_if_cold(jitcache.certify_kernels(scene))
    g_obst, g_mc = gen.spawn(2)
    prepared = [(i, j, k, PreparedObstacle.of(o)) for i, j, k, o in scene.obstacles()]
    n_random = sum(1 for *_, ob in prepared if ob.random)
    alpha = (1 - confidence) / max(1, n_random)
    point: dict[tuple[int, int, int], Fraction] = {}
    bounds: dict[tuple[int, int, int], Interval] = {}
    band = 0
    for i, j, k, ob in prepared:
        if interrupt.requested():  # Ctrl-C inside a deferred region: stop between kernel calls
            raise KeyboardInterrupt
        if ob.random:
            h = obstacle_hits(scene, pts, ob, int(samples), g_obst)
            lo, hi = clopper_pearson(h, int(samples), alpha)
            point[(i, j, k)] = Fraction(h, int(samples))
            bounds[(i, j, k)] = Interval(Fraction(lo), Fraction(hi))
        else:
            h = obstacle_hits(scene, pts, ob, 1, g_obst)  # (drawn as before: same streams)
            lo_hit, hi_hit = fixed_hit_band(scene, pts, ob, h)
            band += lo_hit != hi_hit
            point[(i, j, k)] = Fraction(h)
            bounds[(i, j, k)] = Interval(Fraction(lo_hit), Fraction(hi_hit))
    est_terms = []
    int_terms = []
    for i, m in enumerate(scene.maps):
        est_terms.append([(s.p, [point[(i, j, k)] for k in range(len(s.obstacles))])
                          for j, s in enumerate(m.scenarios)])
        int_terms.append([(s.p, [bounds[(i, j, k)] for k in range(len(s.obstacles))])
                          for j, s in enumerate(m.scenarios)])
    estimate = collision_probability(est_terms, Fraction(1))
    interval = collision_probability(int_terms, Interval(Fraction(1), Fraction(1)))
    if not isinstance(interval, Interval):  # no maps at all
        interval = Interval(Fraction(interval), Fraction(interval))
    exact_lower = exact_upper = None
    if n_random == 0:  # deterministic scene: the interval is exact (zero-width but for the band)
        exact_lower, exact_upper = Fraction(interval.lower), Fraction(interval.upper)
    if interrupt.requested():
        raise KeyboardInterrupt
    mc_pool = WorldPool(scene, int(mc_samples), g_mc)
    mc = float(np.count_nonzero(mc_pool.collides_all(pts))) / int(mc_samples)
    return CertifiedPCollision(
        estimate=float(estimate), lower=_down(Fraction(interval.lower)),
        upper=_up(Fraction(interval.upper)), confidence=float(confidence), mc=mc, mode=mode,
        samples=int(samples), mc_samples=int(mc_samples), random_obstacles=n_random,
        checked_poses=len(pts), exact_lower=exact_lower, exact_upper=exact_upper,
        band_obstacles=band)
