"""The internal answer of one solver run, turned into a :class:`muexact.exact.solution.Solution`."""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact.exact.grid import Cell


@dataclass(frozen=True)
class Answer:
    """A solver's verdict: status, path and exact risk, optimality, certificate, statistics."""

    status: str
    path: tuple[Cell, ...] | None
    p_coll: Fraction | None
    cost: int | None
    optimal: bool
    certificate: dict[str, Any] | None
    stats: dict[str, Any] = field(default_factory=dict)
