"""Closed intervals [lower, upper] that propagate through the monotone Eqs. (1)-(2).

Eqs. (1)-(2) use each per-obstacle probability once, and only through ``+``, ``*`` (of
non-negative numbers) and ``1 - x``; interval arithmetic on such an expression gives the exact
range, so bounds on obstacle hit probabilities become exact bounds on ``p_coll``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Interval:
    """A closed interval of probabilities (or any non-negative numbers), ``lower <= upper``."""

    lower: Any
    upper: Any

    def __post_init__(self) -> None:
        if self.lower > self.upper:
            raise ValueError(f"interval lower bound {self.lower} exceeds upper bound {self.upper}")

    @staticmethod
    def _lift(x: Any) -> Interval:
        return x if isinstance(x, Interval) else Interval(x, x)

    def __add__(self, other: Any) -> Interval:
        o = Interval._lift(other)
        return Interval(self.lower + o.lower, self.upper + o.upper)

    __radd__ = __add__

    def __sub__(self, other: Any) -> Interval:
        o = Interval._lift(other)
        return Interval(self.lower - o.upper, self.upper - o.lower)

    def __rsub__(self, other: Any) -> Interval:
        return Interval._lift(other) - self

    def __mul__(self, other: Any) -> Interval:
        o = Interval._lift(other)
        products = (
            self.lower * o.lower,
            self.lower * o.upper,
            self.upper * o.lower,
            self.upper * o.upper,
        )
        return Interval(min(products), max(products))

    __rmul__ = __mul__

    def __contains__(self, x: Any) -> bool:
        return self.lower <= x <= self.upper

    @property
    def width(self) -> Any:
        """``upper - lower``."""
        return self.upper - self.lower
