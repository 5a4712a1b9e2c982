"""The uncertainty model of Section III-A as frozen, validated dataclasses.

A :class:`Map` is a categorical distribution over :class:`Scenario` s (probabilities are exact
``Fraction`` s summing to exactly 1); a scenario is a set of obstacles that exist together. The
obstacle type is generic: :class:`Obstacle` (a polygon with a Gaussian pose) in continuous space,
``muexact.exact.grid.GridObstacle`` (a set of cells, no pose noise) on grids.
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


def _finite(values: Sequence[float], where: str) -> None:
    for k, v in enumerate(values):
        try:
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        except OverflowError:  # an int beyond the float range
            ok = False
        if not ok:
            raise InputError(f"{where}/{k}", f"expected a finite number, got {jsonio.show(v)}")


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
            raise InputError("scenarios", f"scenario probabilities sum to {jsonio.brief(total)}, "
                                          "not exactly 1")


@dataclass(frozen=True)
class Obstacle:
    """A rigid polygon whose pose ``(x, y, theta)`` is Gaussian ``N(mean, cov)``.

    Pose convention (``shared/scenarios/README.md``): the local polygon is rotated by ``theta``
    about its own centroid, then translated by ``(x, y)``.
    """

    polygon: tuple[Point, ...]
    mean: Pose
    cov: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),) * 3

    def __post_init__(self) -> None:
        poly = tuple((float(x), float(y)) for x, y in self.polygon)
        if len(poly) < 3:
            raise InputError("polygon", "a polygon needs at least 3 vertices")
        for k, pt in enumerate(poly):
            _finite(pt, f"polygon/{k}")
        object.__setattr__(self, "polygon", poly)
        if len(self.mean) != 3:
            raise InputError("mean", "a pose has 3 components (x, y, theta)")
        _finite(self.mean, "mean")
        object.__setattr__(self, "mean", tuple(float(v) for v in self.mean))
        cov = tuple(tuple(float(v) for v in row) for row in self.cov)
        if len(cov) != 3 or any(len(r) != 3 for r in cov):
            raise InputError("cov", "covariance must be 3 x 3")
        for k, row in enumerate(cov):
            _finite(row, f"cov/{k}")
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
        d = list(cov_diag)
        if len(d) != 3:
            raise InputError("cov_diag", "needs 3 variances (x, y, theta)")
        cov = tuple(tuple(d[a] if a == b else 0.0 for b in range(3)) for a in range(3))
        return Obstacle(tuple(polygon), mean, cov)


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
