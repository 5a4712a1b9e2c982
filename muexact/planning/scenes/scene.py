"""The continuous planning problem as one frozen, validated :class:`Scene`.

Interface (stable; other modules rely on it)::

    Scene(region, footprint, forward_speed, angular_speeds, duration, step_cost, start, goal_box,
          maps=(), p_max=None, static=(), name=None, description=None)

Pose convention (``docs/planning_model.md``): a polygon given in local coordinates is placed at
a pose ``(x, y, theta)`` by rotating it by ``theta`` about its own (area) centroid, then
translating it by ``(x, y)``. The robot's configuration is the pose applied to ``footprint``; the
goal is reached when the configuration's ``(x, y)`` lies in the half-open ``goal_box``; the
footprint must stay inside ``region`` and off the ``static`` polygons at every checked pose.

Bounds (refused with one line naming the field, so that no later float overflows or allocation
blows up): every coordinate, pose component and goal-box bound within ``MAX_COORDINATE`` (1e6)
in magnitude; ``forward_speed``, ``duration`` positive and at most ``MAX_SPEED`` / ``MAX_DURATION``
(1e6); angular speeds within ``MAX_SPEED`` rad/s; ``step_cost`` in ``[0, MAX_COORDINATE]``;
covariance entries within ``MAX_VARIANCE`` (1e12, a standard deviation of 1e6); polygons not
thinner than ``MIN_THINNESS`` (area at least 1e-9 times the square of their extent).
"""

from __future__ import annotations

import math  # noqa: F401 (the doctests use it)
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact.errors import InputError
from muexact.model import (  # the bounds and checks live with the model; re-exported here
    MAX_COORDINATE,
    MAX_DURATION,
    MAX_SPEED,
    MAX_VARIANCE,
    MIN_THINNESS,
    Map,
    Obstacle,
    Point,
    Pose,
    check_covariance,
    check_number,
    check_numbers,
    check_polygon,
    check_pose,
    check_probability,
)

__all__ = [
    "Scene", "GoalBox", "placed_polygon", "MAX_COORDINATE", "MAX_DURATION", "MAX_SPEED",
    "MAX_VARIANCE", "MIN_THINNESS", "check_covariance", "check_number", "check_numbers",
    "check_polygon", "check_pose",
]

#: ``((x_min, x_max), (y_min, y_max))``, half-open: ``min <= v < max``.
GoalBox = tuple[tuple[float, float], tuple[float, float]]

def placed_polygon(points: Sequence[Point], pose: Sequence[float]) -> Any:
    """The shapely polygon of ``points`` placed at ``pose`` under the scene convention (reference).

    >>> round(placed_polygon([(0, 0), (2, 0), (2, 1), (0, 1)], (1, 0, math.pi / 2)).bounds[0], 6)
    1.5
    """
    from shapely import affinity
    from shapely.geometry import Polygon

    shape = Polygon(points)
    rotated = affinity.rotate(shape, float(pose[2]), origin="centroid", use_radians=True)
    return affinity.translate(rotated, float(pose[0]), float(pose[1]))


@dataclass(frozen=True)
class Scene:
    """Region, static polygons, robot footprint and kinematics, start, goal box, maps, ``p_max``.

    Angular speeds are in rad/s; each primitive drives at ``forward_speed`` with one angular speed
    for ``duration`` seconds and costs ``step_cost``.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> builtin_scene("BL").goal_box
    ((4.5, 5.5), (8.0, 9.0))
    """

    region: tuple[float, float, float, float]
    footprint: tuple[Point, ...]
    forward_speed: float
    angular_speeds: tuple[float, ...]
    duration: float
    step_cost: float
    start: Pose
    goal_box: GoalBox
    maps: tuple[Map[Obstacle], ...] = ()
    p_max: Fraction | None = None
    static: tuple[tuple[Point, ...], ...] = field(default_factory=tuple)
    name: str | None = None
    description: str | None = None

    def __post_init__(self) -> None:
        region = check_numbers(self.region, 4, "region")
        x0, y0, x1, y1 = region
        if not (x0 < x1 and y0 < y1):
            raise InputError("region", "needs x_min < x_max and y_min < y_max")
        object.__setattr__(self, "region", region)
        object.__setattr__(self, "footprint", check_polygon(self.footprint, "footprint"))
        v = check_number(self.forward_speed, "forward_speed", MAX_SPEED)
        if v <= 0:
            raise InputError("forward_speed", f"must be positive, got {v}")
        object.__setattr__(self, "forward_speed", v)
        if not isinstance(self.angular_speeds, (tuple, list)) or not self.angular_speeds:
            raise InputError("angular_speeds", "needs at least one angular speed")
        object.__setattr__(self, "angular_speeds",
                           check_numbers(self.angular_speeds, None, "angular_speeds", MAX_SPEED))
        t = check_number(self.duration, "duration", MAX_DURATION)
        if t <= 0:
            raise InputError("duration", f"must be positive, got {t}")
        object.__setattr__(self, "duration", t)
        c = check_number(self.step_cost, "step_cost")
        if c < 0:
            raise InputError("step_cost", f"must be non-negative, got {c}")
        object.__setattr__(self, "step_cost", c)
        start = check_pose(self.start, "start")
        object.__setattr__(self, "start", start)
        gb = self.goal_box
        if not isinstance(gb, (tuple, list)) or len(gb) != 2:
            raise InputError("goal_box", "is ((x_min, x_max), (y_min, y_max))")
        gx = check_numbers(gb[0], 2, "goal_box/x")
        gy = check_numbers(gb[1], 2, "goal_box/y")
        if not (gx[0] < gx[1]):
            raise InputError("goal_box/x", f"empty: x_min {gx[0]} >= x_max {gx[1]}")
        if not (gy[0] < gy[1]):
            raise InputError("goal_box/y", f"empty: y_min {gy[0]} >= y_max {gy[1]}")
        if gx[1] <= x0 or gx[0] >= x1 or gy[1] <= y0 or gy[0] >= y1:
            raise InputError("goal_box", "lies outside the region: no configuration can reach it")
        object.__setattr__(self, "goal_box", (gx, gy))
        maps = tuple(self.maps)
        for i, m in enumerate(maps):
            if not isinstance(m, Map):
                raise InputError(f"maps/{i}", "expected a muexact.model.Map")
            for j, s in enumerate(m.scenarios):
                for k, o in enumerate(s.obstacles):
                    if not isinstance(o, Obstacle):  # an Obstacle has passed its own checks
                        raise InputError(f"maps/{i}/scenarios/{j}/obstacles/{k}",
                                         "expected a muexact.model.Obstacle")
        object.__setattr__(self, "maps", maps)
        if self.p_max is not None:
            object.__setattr__(self, "p_max", check_probability(self.p_max, "p_max"))
        static = tuple(check_polygon(p, f"static/{k}") for k, p in enumerate(self.static))
        object.__setattr__(self, "static", static)
        self._check_start()
        self._check_goal()

    def _check_goal(self) -> None:
        """Refuse a goal box where no configuration, at any heading, keeps the footprint inside."""
        import numpy as np

        from muexact.planning.scenes.polygons import place_points

        pts = np.asarray(self.footprint, dtype=np.float64)
        c = np.asarray(self.footprint_centroid)
        turns = np.zeros((720, 3))
        turns[:, 2] = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
        placed = place_points(pts - c, turns, c)  # the footprint about its centroid, every turn
        wx, wy = placed[..., 0], placed[..., 1]
        x0, y0, x1, y1 = self.region
        (gx0, gx1), (gy0, gy1) = self.goal_box
        lox = np.maximum(x0 - wx.min(axis=1), gx0)
        hix = np.minimum(x1 - wx.max(axis=1), gx1)
        loy = np.maximum(y0 - wy.min(axis=1), gy0)
        hiy = np.minimum(y1 - wy.max(axis=1), gy1)
        fits = (lox <= hix) & (lox < gx1) & (loy <= hiy) & (loy < gy1)
        if not fits.any():
            raise InputError("goal_box", "unreachable: at no configuration in the goal box does "
                                         "the footprint fit inside the region")

    def _check_start(self) -> None:
        from shapely.geometry import Polygon, box

        fp = placed_polygon(self.footprint, self.start)
        x0, y0, x1, y1 = self.region
        if not box(x0, y0, x1, y1).covers(fp):
            raise InputError("start", "the footprint at the start leaves the region")
        for k, p in enumerate(self.static):
            if fp.intersects(Polygon(p)):
                raise InputError("start", f"the footprint at the start hits static obstacle {k}")

    @property
    def footprint_centroid(self) -> Point:
        """The area centroid of the local footprint (the point the robot turns about)."""
        from shapely.geometry import Polygon

        c = Polygon(self.footprint).centroid
        return (float(c.x), float(c.y))

    @property
    def goal_centre(self) -> Point:
        """The centre of the goal box."""
        (a, b), (c, d) = self.goal_box
        return ((a + b) / 2, (c + d) / 2)

    def in_goal(self, x: float, y: float) -> bool:
        """Whether a configuration's ``(x, y)`` lies in the half-open goal box."""
        (a, b), (c, d) = self.goal_box
        return a <= x < b and c <= y < d

    def obstacles(self) -> list[tuple[int, int, int, Obstacle]]:
        """Every uncertain obstacle as ``(map, scenario, index, obstacle)``, in document order."""
        return [(i, j, k, o) for i, m in enumerate(self.maps)
                for j, s in enumerate(m.scenarios) for k, o in enumerate(s.obstacles)]
