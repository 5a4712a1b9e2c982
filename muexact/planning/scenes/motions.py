"""Motions of any model: a pose, a motion between two poses, and a whole path, checked on the pool.

Interface (stable)::

    MOTIONS                                       # "unicycle", "se2", "dubins", "poses"
    turning_radius(scene) -> float                # forward_speed / max |angular speed|
    footprint_reach(scene) -> float               # centroid-to-vertex reach r of the footprint
    travel(p0, p1, reach) -> float                # d_xy + r |wrap(dtheta)|: any point's move
    dubins_path(p0, p1, radius) -> DubinsPath      # the shortest Dubins curve (closed forms)
    motion_poses(scene, p0, p1, motion, resolution) -> (m, 3)   # the poses checked, p1 last
    path_poses(scene, poses, motion, resolution) -> (checked (M, 3), step (M,))
    resample(scene, poses, motion, spacing=0.05) -> (n, 3)      # for a muexact-poses/1 file
    state_risk(scene, pool, pose) -> (legal, hit fraction)      # one pose (a per-state rule)
    motion_hits(scene, pool, p0, p1, motion) -> (legal, bool (size,))
    path_test(scene, pool, poses, table, rng, motion) -> PathTest  # the paper's path-level test

Interpolations. ``unicycle``: each step is one constant-control arc of the robot (the sweep of
:func:`muexact.planning.scenes.primitives.arc_between`, within 1e-6 m). ``se2``: x, y and the
heading change linearly (the heading along the shorter turn), as OMPL's SE2 space interpolates.
``dubins``: the shortest forward curve of straight lines and arcs of the robot's turning radius
(Dubins 1957; the six words LSL, RSR, LSR, RSL, RLR, LRL in closed form). ``poses``: the poses
are the checked poses themselves, each within ``resolution`` (+ :data:`SPACING_TOLERANCE`) of
the previous one by :func:`travel`.

Spacing and why it is safe. Along any of these motions a footprint point moves at most
``|v| + r |omega|`` per unit of time (translation plus rotation about the centroid, ``r`` the
reach), so a motion cut into pieces of ``(length + r |turn|) / m <= resolution`` moves no
footprint point more than ``resolution`` between two checked poses: the same standard as the
swept mode of the robot's own primitives (docs/planning_model.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import InputError, ParameterError
from muexact.planning.scenes.primitives import MAX_SWEEP_POSES, SWEPT_RESOLUTION, arc_between
from muexact.planning.scenes.scene import Scene

__all__ = ["MOTIONS", "SPACING_TOLERANCE", "DubinsPath", "turning_radius", "footprint_reach",
           "travel", "dubins_path", "motion_poses", "path_poses", "resample", "state_risk",
           "motion_hits", "PathTest", "path_test", "RESAMPLE_SPACING"]

#: the documented motion models (a muexact-poses/1 file's ``motion``)
MOTIONS = ("unicycle", "se2", "dubins", "poses")

#: slack (m) on a ``poses`` step's spacing: rounding of a file's decimal numbers
SPACING_TOLERANCE = 1e-6

#: the largest move (m) of any footprint point between two poses of a resampled path
RESAMPLE_SPACING = 0.05

_TAU = 2 * math.pi


def _wrap(a: float) -> float:
    return (a + math.pi) % _TAU - math.pi


def _mod(a: float) -> float:
    return a % _TAU


def turning_radius(scene: Scene) -> float:
    """The robot's tightest turning radius: ``forward_speed / max |angular speed|``.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> round(turning_radius(builtin_scene("BL")), 4)   # 0.8 m/s at 90 deg/s
    0.5093
    """
    w = max(abs(float(o)) for o in scene.angular_speeds)
    if w == 0:
        raise InputError("angular_speeds", "the robot cannot turn (every angular speed is 0): "
                                           "no Dubins curve joins poses of different headings")
    return float(scene.forward_speed) / w


def footprint_reach(scene: Scene) -> float:
    """The largest distance from the footprint's centroid to one of its vertices (m)."""
    cx, cy = scene.footprint_centroid
    return max(math.hypot(x - cx, y - cy) for x, y in scene.footprint)


def travel(p0: Any, p1: Any, reach: float) -> float:
    """``d_xy + reach |wrap(dtheta)|``: no footprint point moves more on the SE2 segment p0-p1.

    >>> travel((0, 0, 0), (3, 4, 0), 1.0)
    5.0
    """
    return math.hypot(float(p1[0]) - float(p0[0]), float(p1[1]) - float(p0[1])) \
        + reach * abs(_wrap(float(p1[2]) - float(p0[2])))


# ---------------------------------------------------------------------- Dubins curves
@dataclass(frozen=True)
class DubinsPath:
    """A Dubins curve: ``word`` (e.g. "LSR"), the three lengths in metres, the radius."""

    start: tuple[float, float, float]
    word: str
    lengths: tuple[float, float, float]
    radius: float

    @property
    def length(self) -> float:
        """Total length (m)."""
        return float(sum(self.lengths))

    def at(self, s: Any) -> np.ndarray:
        """Poses at arc lengths ``s`` (array) along the curve: (len(s), 3)."""
        ss = np.clip(np.atleast_1d(np.asarray(s, dtype=np.float64)), 0.0, self.length)
        out = np.empty((ss.size, 3))
        x, y, th = self.start
        done = 0.0
        ends = []
        for c, seg in zip(self.word, self.lengths, strict=True):
            ends.append((done, seg, c, x, y, th))
            x, y, th = _drive(x, y, th, c, seg, self.radius)
            done += seg
        for i, si in enumerate(ss.tolist()):
            for j, (d0, seg, c, x0, y0, t0) in enumerate(ends):
                if si <= d0 + seg or j == 2:
                    out[i] = _drive(x0, y0, t0, c, min(max(si - d0, 0.0), seg), self.radius)
                    break
        return out


def _drive(x: float, y: float, th: float, c: str, s: float, r: float
           ) -> tuple[float, float, float]:
    """Drive ``s`` metres from (x, y, th): straight ("S"), left ("L") or right ("R") at radius r."""
    if c == "S":
        return x + s * math.cos(th), y + s * math.sin(th), th
    sign = 1.0 if c == "L" else -1.0
    dth = sign * s / r
    chord = 2 * r * math.sin(s / (2 * r))
    mid = th + dth / 2
    return x + chord * math.cos(mid), y + chord * math.sin(mid), th + dth


def _words(d: float, a: float, b: float) -> list[tuple[str, float, float, float]]:
    """The six Dubins words for normalised distance ``d`` and headings ``a``, ``b`` (relative to
    the chord): ``(word, t, p, q)`` in units of the radius, those that exist."""
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    cab = math.cos(a - b)
    # one arc alone (LSL / RSR with no straight part, whose direction is then ill-defined)
    out = [("LSL", _mod(b - a), 0.0, 0.0), ("RSR", _mod(a - b), 0.0, 0.0)]
    sq = 2 + d * d - 2 * cab + 2 * d * (sa - sb)  # LSL
    if sq >= 0:
        phi = math.atan2(cb - ca, d + sa - sb)
        out.append(("LSL", _mod(phi - a), math.sqrt(sq), _mod(b - phi)))
    sq = 2 + d * d - 2 * cab + 2 * d * (sb - sa)  # RSR
    if sq >= 0:
        phi = math.atan2(ca - cb, d - sa + sb)
        out.append(("RSR", _mod(a - phi), math.sqrt(sq), _mod(phi - b)))
    sq = -2 + d * d + 2 * cab + 2 * d * (sa + sb)  # LSR
    if sq >= 0:
        p = math.sqrt(sq)
        phi = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out.append(("LSR", _mod(phi - a), p, _mod(phi - b)))
    sq = -2 + d * d + 2 * cab - 2 * d * (sa + sb)  # RSL
    if sq >= 0:
        p = math.sqrt(sq)
        phi = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out.append(("RSL", _mod(a - phi), p, _mod(b - phi)))
    c = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8  # RLR
    if abs(c) <= 1:
        p = _mod(_TAU - math.acos(c))
        t = _mod(a - math.atan2(ca - cb, d - sa + sb) + p / 2)
        out.append(("RLR", t, p, _mod(a - b - t + p)))
    c = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8  # LRL
    if abs(c) <= 1:
        p = _mod(_TAU - math.acos(c))
        t = _mod(-a - math.atan2(ca - cb, d + sa - sb) + p / 2)
        out.append(("LRL", t, p, _mod(b - a - t + p)))
    return out


def dubins_path(p0: Any, p1: Any, radius: float) -> DubinsPath:
    """The shortest Dubins curve from ``p0`` to ``p1`` with turning radius ``radius``.

    Each candidate word is driven and kept only if it ends within 1e-9 m (and rad) of ``p1``,
    so a slip in a closed form can cost optimality, never correctness.

    >>> c = dubins_path((0, 0, 0), (4, 0, 0), 1.0)
    >>> c.word[1], round(c.length, 9)
    ('S', 4.0)
    """
    if not radius > 0:
        raise ParameterError("radius", f"must be positive, got {radius}")
    x0, y0, t0 = (float(v) for v in p0)
    x1, y1, t1 = (float(v) for v in p1)
    dx, dy = (x1 - x0) / radius, (y1 - y0) / radius
    d = math.hypot(dx, dy)
    chord = math.atan2(dy, dx) if d > 0 else 0.0
    a, b = _mod(t0 - chord), _mod(t1 - chord)
    best: DubinsPath | None = None
    for word, t, p, q in _words(d, a, b):
        cand = DubinsPath((x0, y0, t0), word, (t * radius, p * radius, q * radius), radius)
        end = cand.at(cand.length)[0]
        tol = 1e-9 * max(1.0, abs(x1), abs(y1), radius)
        if abs(end[0] - x1) > 1e-7 * max(1.0, radius + d * radius) + tol \
                or abs(end[1] - y1) > 1e-7 * max(1.0, radius + d * radius) + tol \
                or abs(_wrap(end[2] - t1)) > 1e-7:
            continue
        if best is None or cand.length < best.length:
            best = cand
    if best is None:  # pragma: no cover - one of LSL/RSR always exists
        raise InputError("poses", "no Dubins curve found between two poses")
    return best


# ---------------------------------------------------------------------- checked poses
def _count(length: float, resolution: float) -> int:
    if not (resolution > 0 and math.isfinite(resolution)):
        raise InputError("resolution", f"must be a positive number, got {resolution}")
    m = math.ceil(length / resolution - 1e-9)
    if m > MAX_SWEEP_POSES:
        raise InputError("poses", f"the step from the previous pose sweeps {m} poses at the "
                                  f"{resolution:g} m resolution, above the limit of "
                                  f"{MAX_SWEEP_POSES}; cut the path into shorter steps")
    return max(1, m)


def motion_poses(scene: Scene, p0: Any, p1: Any, motion: str,
                 resolution: float = SWEPT_RESOLUTION) -> np.ndarray:
    """The poses checked on the motion ``p0 -> p1`` under ``motion``, start excluded, ``p1`` last.

    Consecutive checked poses (and ``p0`` to the first) move no footprint point more than
    ``resolution`` (see the module docstring). ``poses``: ``p1`` alone, refused when further
    than ``resolution`` + :data:`SPACING_TOLERANCE` from ``p0`` by :func:`travel`.

    Parameters
    ----------
    scene
        The scene whose robot (footprint, turning radius) the motion drives.
    p0
        The pose the motion starts from, ``(x, y, heading)``.
    p1
        The pose it ends at.
    motion
        The motion model, one of :data:`MOTIONS`.
    resolution
        The largest distance (m) a footprint point moves between checked poses.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> motion_poses(builtin_scene("BL"), (1, 1, 0), (2, 1, 0), "se2").shape
    (20, 3)
    """
    a = np.asarray(p0, dtype=np.float64).reshape(3)
    b = np.asarray(p1, dtype=np.float64).reshape(3)
    r = footprint_reach(scene)
    if motion == "unicycle":
        return arc_between(a, b, scene, resolution)
    if motion == "poses":
        gap = travel(a, b, r)
        if gap > resolution + SPACING_TOLERANCE:
            raise InputError("poses", f"this pose is {gap:.3g} m (footprint travel) from the "
                                      f"previous one, above the spacing of {resolution:g} m "
                                      "the poses motion allows")
        return b.reshape(1, 3).copy()
    if motion == "se2":
        dth = _wrap(float(b[2] - a[2]))
        m = _count(travel(a, b, r), resolution)
        f = np.arange(1, m + 1, dtype=np.float64) / m
        out = np.empty((m, 3))
        out[:, 0] = a[0] + f * (b[0] - a[0])
        out[:, 1] = a[1] + f * (b[1] - a[1])
        out[:, 2] = a[2] + f * dth
        out[-1] = b
        return out
    if motion == "dubins":
        rho = turning_radius(scene)
        curve = dubins_path(a, b, rho)
        m = _count(curve.length * (1 + r / rho), resolution)
        out = curve.at(curve.length * np.arange(1, m + 1) / m)
        out[-1] = b
        return out
    raise ParameterError("motion", f"unknown motion {motion!r}; choose one of "
                                   f"{', '.join(MOTIONS)}")


def path_poses(scene: Scene, poses: Any, motion: str = "unicycle",
               resolution: float = SWEPT_RESOLUTION) -> tuple[np.ndarray, np.ndarray]:
    """Every checked pose of the path through ``poses`` under ``motion`` and the path step each
    belongs to (0 for the first pose). Errors name the step (``poses/k``)."""
    if motion not in MOTIONS:
        raise ParameterError("motion", f"unknown motion {motion!r}; choose one of "
                                       f"{', '.join(MOTIONS)}")
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    parts = [p[:1]]
    steps = [np.zeros(1, dtype=np.int64)]
    for k in range(1, len(p)):
        try:
            seg = motion_poses(scene, p[k - 1], p[k], motion, resolution)
        except InputError as exc:
            raise InputError(f"poses/{k}", exc.problem) from None
        parts.append(seg)
        steps.append(np.full(len(seg), k, dtype=np.int64))
    return np.ascontiguousarray(np.concatenate(parts)), np.concatenate(steps)


def resample(scene: Scene, poses: Any, motion: str, spacing: float = RESAMPLE_SPACING
             ) -> np.ndarray:
    """The path through ``poses`` under ``motion`` as poses at most ``spacing`` apart along it.

    Every given pose is kept; between two, the motion's checked poses at ``spacing``. So the
    result is a path of the ``poses`` motion model (a reader may join its poses by straight
    SE2 segments, each moving no footprint point more than ``spacing``), as ``muexact plan -o``
    writes a path that does not drive the robot's primitives.

    Parameters
    ----------
    scene
        The scene whose robot the path drives.
    poses
        The path's given poses, ``(n, 3)``.
    motion
        How consecutive given poses are joined, one of :data:`MOTIONS`.
    spacing
        The largest distance (m) a footprint point moves between returned poses.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> len(resample(builtin_scene("BL"), [(1, 1, 0), (2, 1, 0)], "se2"))
    21
    """
    return path_poses(scene, poses, motion, spacing)[0]


# ---------------------------------------------------------------------- risk on the pool
def state_risk(scene: Scene, pool: Any, pose: Any) -> tuple[bool, float]:
    """One pose: whether the footprint there is legal (in the region, off static polygons) and
    the fraction of the pool's worlds it collides in (a per-state rule's number)."""
    from muexact.planning.scenes.geometry import footprint_in_region

    p = np.ascontiguousarray(np.asarray(pose, dtype=np.float64).reshape(1, 3))
    if not bool(footprint_in_region(scene, p)[0]):
        return False, 1.0
    return True, float(np.count_nonzero(pool.collides_all(p))) / pool.size


def motion_hits(scene: Scene, pool: Any, p0: Any, p1: Any, motion: str,
                resolution: float = SWEPT_RESOLUTION) -> tuple[bool, np.ndarray]:
    """The motion ``p0 -> p1``: legal at every checked pose, and the pool worlds it collides in.

    Illegal motions (leaving the region, touching a static polygon) return ``(False, all hit)``.
    """
    from muexact.planning.scenes.geometry import footprint_in_region

    seg = motion_poses(scene, p0, p1, motion, resolution)
    if not bool(np.all(footprint_in_region(scene, seg))):
        return False, np.ones(pool.size, dtype=bool)
    return True, pool.collides_all(seg)


@dataclass(frozen=True)
class PathTest:
    """The path-level test's answer: ``accepted``, worlds ``drawn``, ``hits`` among them,
    ``legal`` (every checked pose in the region and off static polygons)."""

    accepted: bool
    drawn: int
    hits: int
    legal: bool


def path_test(scene: Scene, pool: Any, poses: Any, table: Any, rng: np.random.Generator,
              motion: str = "unicycle", resolution: float = SWEPT_RESOLUTION) -> PathTest:
    """The paper's path-level test: the sequential test ``table`` on the WHOLE path.

    World indices are drawn uniformly (with replacement) from the pool, and the path (every
    checked pose under ``motion``) is collision-checked against them in one compiled call per
    checkpoint; the verdict row at the checkpoint decides (accept, reject or go on), as the
    checker decides a node's path. An illegal path is refused without drawing.

    Parameters
    ----------
    scene
        The scene (its region and walls decide legality).
    pool
        The :class:`~muexact.planning.check.worlds.WorldPool` the draws index.
    poses
        The path's given poses, ``(n, 3)``.
    table
        The sequential test's decision table (:func:`muexact.sequential.decision_table`).
    rng
        The generator of the world draws.
    motion
        How consecutive poses are joined, one of :data:`MOTIONS`.
    resolution
        The largest distance (m) a footprint point moves between checked poses.
    """
    from muexact.planning.scenes.geometry import footprint_in_region

    pts, _ = path_poses(scene, poses, motion, resolution)
    if not bool(np.all(footprint_in_region(scene, pts))):
        return PathTest(False, 0, 0, False)
    drawn = hits = 0
    cps = [int(c) for c in table.checkpoints]
    draws = rng.integers(0, pool.size, size=cps[-1])
    for cp, verdict in zip(cps, table.verdict, strict=True):
        w = draws[drawn:cp]
        hits += int(np.count_nonzero(pool.collides(pts, w)))
        drawn = cp
        v = int(verdict[hits])
        if v != 0:
            return PathTest(v > 0, drawn, hits, True)
    raise AssertionError("the last verdict row has no 0")  # pragma: no cover
