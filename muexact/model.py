"""The uncertainty model of Section III-A as frozen, validated dataclasses.

A :class:`Map` is a categorical distribution over :class:`Scenario` s (probabilities are exact
``Fraction`` s summing to exactly 1); a scenario is a set of obstacles that exist together. The
obstacle type is generic: :class:`Obstacle` (a polygon with a Gaussian pose) in continuous space,
``muexact.exact.grid.GridObstacle`` (a set of cells, no pose noise) on grids.

Each rule on these objects is checked once, in their constructors; the file readers
(``muexact.mapsio`` and the grid and scene codecs) only read the JSON shape and put the JSON path
in front of the field an error names. The numeric bounds of continuous inputs live here too
(``MAX_COORDINATE`` and friends; ``muexact.planning.scenes.scene`` re-exports them).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Generic, TypeVar

from muexact import jsonio
from muexact.errors import InputError

Obs = TypeVar("Obs")

Point = tuple[float, float]
Pose = tuple[float, float, float]

#: Largest magnitude of a coordinate (m), a pose component (m or rad) and ``step_cost``.
MAX_COORDINATE = 1e6
#: Largest ``forward_speed`` (m/s) and magnitude of an angular speed (rad/s).
MAX_SPEED = 1e6
#: Largest primitive ``duration`` (s).
MAX_DURATION = 1e6
#: Largest magnitude of a covariance entry (m^2, rad^2, m rad).
MAX_VARIANCE = 1e12
#: Smallest ``area / extent^2`` of a polygon (``extent`` the larger side of its bounding box).
MIN_THINNESS = 1e-9


def _show(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _power(limit: float) -> str:
    """A bound as ``1e6`` rather than ``1e+06``."""
    return f"{limit:.0e}".replace("e+0", "e").replace("e+", "e")


def check_number(v: Any, where: str, limit: float = MAX_COORDINATE) -> float:
    """``v`` as a finite float of magnitude at most ``limit`` (else InputError naming ``where``).

    >>> check_number(2e6, "start/0")
    Traceback (most recent call last):
    muexact.errors.InputError: start/0: 2000000.0 is beyond the supported magnitude of 1e6
    """
    if isinstance(v, bool) or not isinstance(v, (int, float, Fraction)):
        raise InputError(where, f"expected a number, got {_show(v)}")
    try:
        f = float(v)
    except OverflowError:
        f = math.inf
    if not math.isfinite(f):
        raise InputError(where, f"expected a finite number, got {_show(v)}")
    if abs(f) > limit:
        raise InputError(where, f"{_show(v)} is beyond the supported magnitude of {_power(limit)}")
    return f


def check_numbers(vs: Any, n: int | None, where: str,
                  limit: float = MAX_COORDINATE) -> tuple[float, ...]:
    """A list of ``n`` (any count if None) numbers, each checked by :func:`check_number`."""
    vs = _seq(vs)
    if not isinstance(vs, (tuple, list)):
        raise InputError(where, f"expected a list of numbers, got {_show(vs)}")
    if n is not None and len(vs) != n:
        raise InputError(where, f"expected {n} numbers, got {len(vs)}")
    return tuple(check_number(v, f"{where}/{k}", limit) for k, v in enumerate(vs))


def check_pose(pose: Any, where: str) -> tuple[float, float, float]:
    """A pose ``(x, y, theta)`` of finite numbers within ``MAX_COORDINATE`` (InputError if not).

    >>> check_pose([1, 2, 0.5], "start")
    (1.0, 2.0, 0.5)
    """
    x, y, t = check_numbers(pose, 3, where)
    return (x, y, t)


def check_covariance(cov: Any, where: str) -> None:
    """Refuse a 3 x 3 covariance with an entry beyond ``MAX_VARIANCE`` (or not finite)."""
    if not isinstance(cov, (tuple, list)) or len(cov) != 3:
        raise InputError(where, "covariance must be 3 x 3")
    for a, row in enumerate(cov):
        check_numbers(row, 3, f"{where}/{a}", MAX_VARIANCE)


def check_polygon(points: Any, where: str) -> tuple[Point, ...]:
    """Return ``points`` as a tuple of finite ``(x, y)`` after checking it is a simple polygon.

    Degenerate (fewer than 3 vertices, zero area or a sliver thinner than ``MIN_THINNESS``)
    and self-intersecting polygons are refused, as are coordinates beyond ``MAX_COORDINATE``.

    >>> check_polygon([[0, 0], [1, 0], [0, 1]], "footprint")
    ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))
    >>> check_polygon([[0, 0], [1, 0], [0.5, 1e-14]], "s")
    Traceback (most recent call last):
    muexact.errors.InputError: s: polygon is degenerate (a sliver: area 5e-15 for an extent of 1)
    """
    from shapely.geometry import Polygon

    points = _seq(points)
    if not isinstance(points, (tuple, list)) or len(points) < 3:
        raise InputError(where, "a polygon needs at least 3 vertices")
    xys = [check_numbers(p, 2, f"{where}/{k}") for k, p in enumerate(points)]
    poly = tuple((x, y) for x, y in xys)  # each checked to be 2 numbers
    shape = Polygon(poly)
    if not shape.is_valid:
        raise InputError(where, "polygon is self-intersecting or otherwise not simple")
    if not shape.area > 0:
        raise InputError(where, "polygon is degenerate (zero area)")
    x0, y0, x1, y1 = shape.bounds
    extent = max(x1 - x0, y1 - y0)
    if shape.area < MIN_THINNESS * extent * extent:
        raise InputError(where, f"polygon is degenerate (a sliver: area {shape.area:.3g} for an "
                                f"extent of {extent:.3g})")
    return poly



def check_probability(p: Any, where: str) -> Fraction:
    """Return ``p`` as a Fraction in [0, 1], or raise :class:`InputError` naming ``where``."""
    if isinstance(p, bool) or not isinstance(p, (int, Fraction)):
        raise InputError(where, f"probability must be an exact rational, got {jsonio.show(p)}")
    p = Fraction(p)
    if p < 0:
        raise InputError(where, f"probability {jsonio.brief(p)} is negative")
    if p > 1:
        raise InputError(where, f"probability {jsonio.brief(p)} is above 1")
    return p


@dataclass(frozen=True)
class Scenario(Generic[Obs]):
    """One possible truth of a map: obstacles that all exist together, with probability ``p``."""

    p: Fraction
    obstacles: tuple[Obs, ...] = ()
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "p", check_probability(self.p, "p"))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))


@dataclass(frozen=True)
class Map(Generic[Obs]):
    """An independent map: a categorical distribution over scenarios (exactly one is true)."""

    scenarios: tuple[Scenario[Obs], ...]
    name: str | None = None

    def __post_init__(self) -> None:
        scenarios = tuple(self.scenarios)
        object.__setattr__(self, "scenarios", scenarios)
        if not scenarios:
            raise InputError("scenarios", "a map needs at least one scenario")
        total = sum((s.p for s in scenarios), Fraction(0))
        if total != 1:
            raise InputError("scenarios", f"probabilities sum to {jsonio.brief(total)}, "
                                          "not exactly 1")


@dataclass(frozen=True)
class Obstacle:
    """A rigid polygon whose pose ``(x, y, theta)`` is Gaussian ``N(mean, cov)``.

    Pose convention (``docs/planning_model.md``): the local polygon is rotated by ``theta`` about
    its own centroid, then translated by ``(x, y)``. Every rule on an obstacle is checked here
    (a simple polygon, bounded pose and covariance, covariance symmetric and positive
    semi-definite), so the library API and the scene files refuse the same obstacles; errors name
    the field (``polygon/2/0``, ``mean``, ``cov/1/2``).
    """

    polygon: tuple[Point, ...]
    mean: Pose
    cov: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),) * 3

    def __post_init__(self) -> None:
        object.__setattr__(self, "polygon", check_polygon(_seq(self.polygon), "polygon"))
        object.__setattr__(self, "mean", check_pose(_seq(self.mean), "mean"))
        rows = _seq(self.cov)
        if not isinstance(rows, (tuple, list)) or len(rows) != 3:
            raise InputError("cov", "covariance must be 3 x 3")
        # bounds before the arithmetic below, so that no product overflows
        cov = tuple(check_numbers(_seq(r), 3, f"cov/{a}", MAX_VARIANCE) for a, r in enumerate(rows))
        for a in range(3):
            for b in range(3):
                if abs(cov[a][b] - cov[b][a]) > 1e-12 * (1 + abs(cov[a][b])):
                    raise InputError("cov", "covariance is not symmetric")
        if not _is_psd(cov):
            raise InputError("cov", "covariance is not positive semi-definite")
        object.__setattr__(self, "cov", cov)

    @staticmethod
    def with_diagonal(polygon: Sequence[Point], mean: Pose, cov_diag: Sequence[float]) -> Obstacle:
        """An obstacle with independent pose components of variances ``cov_diag``."""
        d = _seq(cov_diag)
        if not isinstance(d, (tuple, list)) or len(d) != 3:
            raise InputError("cov_diag", "needs 3 variances (x, y, theta)")
        for a, v in enumerate(d):
            check_number(v, f"cov_diag/{a}", MAX_VARIANCE)
            if v < 0:
                raise InputError(f"cov_diag/{a}", f"a variance cannot be negative ({v})")
        cov = ((d[0], 0.0, 0.0), (0.0, d[1], 0.0), (0.0, 0.0, d[2]))
        return Obstacle(tuple(polygon), mean, cov)


def _seq(value: Any) -> Any:
    """A tuple of any non-text iterable (a numpy row, a generator); anything else unchanged."""
    if isinstance(value, (str, bytes, tuple, list)):
        return value
    try:
        return tuple(value)
    except TypeError:
        return value


def _is_psd(c: tuple[tuple[float, ...], ...]) -> bool:
    """Sylvester-style PSD check of a symmetric 3x3 matrix via all principal minors >= -eps."""
    eps = 1e-12 * max(1.0, max(abs(v) for row in c for v in row))
    minors1 = [c[0][0], c[1][1], c[2][2]]
    minors2 = [
        c[0][0] * c[1][1] - c[0][1] * c[1][0],
        c[0][0] * c[2][2] - c[0][2] * c[2][0],
        c[1][1] * c[2][2] - c[1][2] * c[2][1],
    ]
    det = (
        c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
        - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
        + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])
    )
    return all(m >= -eps for m in minors1) and all(m >= -eps for m in minors2) and det >= -eps
