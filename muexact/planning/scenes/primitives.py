"""Differential-drive (unicycle) motion primitives in closed form, vectorised over poses.

Interface (stable)::

    apply_primitives(pose, scene) -> (k, 3)                # end poses, one per angular speed
    apply_primitives_many(poses (n, 3), scene) -> (n, k, 3)
    unicycle(poses (n, 3), v, omega, t) -> (n, 3)          # the closed form (omega scalar or (n,))
    swept_poses(pose, omega, scene, resolution=SWEPT_RESOLUTION) -> (m, 3)  # ends with the end pose
    swept_poses_many(poses (n, 3), omega, scene, resolution) -> (n, m, 3)
    sweep_count(omega, scene, resolution) -> m             # at most MAX_SWEEP_POSES
    arc_between(p0, p1, scene, resolution) -> (m, 3)       # sweep of a path step (for certify)

A primitive drives ``x' = v cos(theta), y' = v sin(theta), theta' = omega`` for ``duration``
seconds from the configuration. Since a pose rotates the footprint about its own centroid, the
footprint's centroid follows the same arc shifted by a constant. Headings are not wrapped.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from muexact.errors import InputError
from muexact.planning.scenes.scene import Scene

#: Default swept-mode resolution (m): no footprint point moves more than this between checks.
SWEPT_RESOLUTION = 0.05

#: Most poses one swept primitive, or one step of a path being certified, may check (at 0.05 m,
#: a sweep of 500 m): beyond it the memory of a search or a certification would be unbounded.
MAX_SWEEP_POSES = 10_000


def unicycle(poses: Any, v: float, omega: Any, t: Any) -> np.ndarray:
    """Closed-form unicycle: the poses reached after driving ``(v, omega)`` for time ``t``.

    Uses the chord form ``L = v t sinc(omega t / 2)`` along heading ``theta + omega t / 2``, which
    is exact and stable as ``omega -> 0``. Broadcasts over ``poses`` (n, 3), ``omega`` and ``t``.

    >>> unicycle([[0.0, 0.0, 0.0]], 1.0, 0.0, 2.0).tolist()
    [[2.0, 0.0, 0.0]]
    """
    p = np.asarray(poses, dtype=np.float64)
    dth = np.asarray(omega, dtype=np.float64) * np.asarray(t, dtype=np.float64)
    chord = v * np.asarray(t, dtype=np.float64) * np.sinc(dth / (2 * np.pi))
    heading = p[..., 2] + dth / 2
    out = np.empty(np.broadcast_shapes(p.shape, np.shape(heading) + (3,)), dtype=np.float64)
    out[..., 0] = p[..., 0] + chord * np.cos(heading)
    out[..., 1] = p[..., 1] + chord * np.sin(heading)
    out[..., 2] = p[..., 2] + dth
    return out


def apply_primitives(pose: Any, scene: Scene) -> np.ndarray:
    """End poses of every primitive (one per ``scene.angular_speeds``, in order) from one pose.

    Parameters
    ----------
    pose
        ``(x, y, heading)``, the heading in radians.
    scene
        Its kinematics (speed, angular speeds, duration) give the primitives.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> apply_primitives((0.0, 0.0, 0.0), builtin_scene("BL"))[0].round(3).tolist()
    [0.48, 0.0, 0.0]
    """
    p = np.asarray(pose, dtype=np.float64).reshape(1, 3)
    om = np.asarray(scene.angular_speeds, dtype=np.float64)
    return unicycle(np.broadcast_to(p, (om.size, 3)), scene.forward_speed, om, scene.duration)


def apply_primitives_many(poses: Any, scene: Scene) -> np.ndarray:
    """End poses of every primitive from each of ``poses`` (n, 3): an array (n, k, 3).

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> apply_primitives_many([[0, 0, 0], [1, 1, 0]], builtin_scene("BL")).shape
    (2, 9, 3)
    """
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 1, 3)
    om = np.asarray(scene.angular_speeds, dtype=np.float64).reshape(1, -1)
    k = om.shape[1]
    return unicycle(np.broadcast_to(p, (p.shape[0], k, 3)), scene.forward_speed, om,
                    scene.duration)


#: how far (metres in x and y, radians in heading, the heading compared modulo a full turn) a
#: pose of a path may be from the end of a primitive driven from the previous pose
STEP_TOLERANCE = 1e-6


def primitive_steps(scene: Scene, poses: Any, tol: float = STEP_TOLERANCE) -> np.ndarray:
    """For each step ``poses[k-1] -> poses[k]`` the primitive that drives it, or -1 when none
    ends within ``tol`` of ``poses[k]`` (the robot cannot drive that step); an array (n - 1,).

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> s = builtin_scene("BL"); p0 = (0.0, 0.0, 0.0)
    >>> primitive_steps(s, [p0, apply_primitives(p0, s)[4], (5.5, 0.0, 0.0)]).tolist()
    [4, -1]
    """
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if len(p) < 2:
        return np.zeros(0, dtype=np.int64)
    err = step_errors(scene, p)
    return np.where(err.min(axis=1) <= tol, err.argmin(axis=1), -1).astype(np.int64)


def step_errors(scene: Scene, poses: Any) -> np.ndarray:
    """``(n - 1, k)``: how far ``poses[i + 1]`` is from the end of primitive ``j`` driven from
    ``poses[i]``, the largest of the x, y and (modulo a full turn) heading differences."""
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    ends = apply_primitives_many(p[:-1], scene)
    d = np.abs(ends - p[1:, None, :])
    d[..., 2] = np.abs(np.remainder(d[..., 2] + math.pi, 2 * math.pi) - math.pi)
    return np.asarray(d.max(axis=2))


def _reach(scene: Scene) -> float:
    """The largest distance from the footprint's centroid to one of its vertices."""
    cx, cy = scene.footprint_centroid
    return max(math.hypot(x - cx, y - cy) for x, y in scene.footprint)


def sweep_count(omega: float, scene: Scene, resolution: float = SWEPT_RESOLUTION,
                speed: float | None = None) -> int:
    """Number of checked poses of a swept primitive: ``ceil(T (v + |omega| r) / resolution)``.

    ``r`` is the footprint's reach from its centroid, so consecutive checked poses move no
    footprint point by more than ``resolution``.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> sweep_count(0.0, builtin_scene("BL"))
    10
    """
    count = _sweep_bound(omega, scene, resolution, speed)
    if not count <= MAX_SWEEP_POSES:
        raise InputError("robot/duration", f"a primitive sweeps {count:.3g} poses at the "
                                           f"{resolution:g} m resolution, above the limit of "
                                           f"{MAX_SWEEP_POSES}: shorten the duration, lower "
                                           "the speeds, or use the endpoints mode")
    return max(1, math.ceil(count))


def _sweep_bound(omega: float, scene: Scene, resolution: float, speed: float | None) -> float:
    """``T (v + |omega| r) / resolution`` as a float (possibly huge; never raises on size)."""
    if not (resolution > 0 and math.isfinite(resolution)):
        raise InputError("resolution", f"must be a positive number, got {resolution}")
    v = scene.forward_speed if speed is None else abs(speed)
    bound = scene.duration * (v + abs(omega) * _reach(scene))
    return bound / resolution - 1e-9


def swept_poses(pose: Any, omega: float, scene: Scene,
                resolution: float = SWEPT_RESOLUTION) -> np.ndarray:
    """Intermediate poses of one primitive at ``resolution``, the end pose last, start excluded.

    Parameters
    ----------
    pose
        The start ``(x, y, heading)``.
    omega
        The primitive's angular speed (rad/s).
    scene
        Its speed and duration drive the primitive.
    resolution
        The largest distance (m) any footprint point moves between consecutive poses.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> s = swept_poses((0.0, 0.0, 0.0), 0.0, builtin_scene("BL"))
    >>> s.shape, s[-1].round(3).tolist()
    ((10, 3), [0.48, 0.0, 0.0])
    """
    m = sweep_count(omega, scene, resolution)
    t = scene.duration * np.arange(1, m + 1) / m
    p = np.broadcast_to(np.asarray(pose, dtype=np.float64).reshape(1, 3), (m, 3))
    return unicycle(p, scene.forward_speed, omega, t)


def swept_poses_many(poses: Any, omega: float, scene: Scene,
                     resolution: float = SWEPT_RESOLUTION) -> np.ndarray:
    """:func:`swept_poses` from each of ``poses`` (n, 3): an array (n, m, 3).

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> swept_poses_many([[0, 0, 0], [1, 0, 0]], 0.0, builtin_scene("BL")).shape
    (2, 10, 3)
    """
    m = sweep_count(omega, scene, resolution)
    t = (scene.duration * np.arange(1, m + 1) / m).reshape(1, m)
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 1, 3)
    return unicycle(np.broadcast_to(p, (p.shape[0], m, 3)), scene.forward_speed, omega, t)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def arc_between(p0: Any, p1: Any, scene: Scene, resolution: float = SWEPT_RESOLUTION,
                tol: float = 1e-6) -> np.ndarray:
    """The swept poses from ``p0`` to ``p1`` along the unicycle arc that joins them.

    The arc has constant controls over ``scene.duration``: ``omega = wrap(dtheta) / T`` and the
    speed that matches the chord. Raises :class:`InputError` when no such arc joins the poses
    (within ``tol`` metres). Start excluded, ``p1`` last.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> s = builtin_scene("BL")
    >>> arc_between((0, 0, 0), apply_primitives((0, 0, 0), s)[3], s).shape
    (15, 3)
    """
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    dth = _wrap(float(b[2] - a[2]))
    t = scene.duration
    omega = dth / t
    dx, dy = float(b[0] - a[0]), float(b[1] - a[1])
    mid = float(a[2]) + dth / 2
    along = dx * math.cos(mid) + dy * math.sin(mid)
    across = -dx * math.sin(mid) + dy * math.cos(mid)
    if abs(across) > tol:
        raise InputError("poses", "consecutive poses are not joined by a unicycle arc "
                                  f"(off by {abs(across):.3g} m); use the endpoints mode")
    speed = along / (t * float(np.sinc(dth / (2 * np.pi))))
    count = _sweep_bound(omega, scene, resolution, speed)
    if not count <= MAX_SWEEP_POSES:
        raise InputError("poses", f"the step from the previous pose is {math.hypot(dx, dy):.3g} "
                                  f"m long: its sweep needs {count:.3g} poses at the "
                                  f"{resolution:g} m resolution, above the limit of "
                                  f"{MAX_SWEEP_POSES}; use the endpoints mode")
    m = max(1, math.ceil(count))
    ts = t * np.arange(1, m + 1) / m
    out = unicycle(np.broadcast_to(a.reshape(1, 3), (m, 3)), speed, omega, ts)
    out[-1] = b
    return out
