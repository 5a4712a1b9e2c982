"""Solution documents: what ``muexact solve --json`` prints and ``muexact check`` verifies."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from muexact import jsonio, rationals
from muexact.errors import InputError
from muexact.names import OBJECTIVES, STATUSES


@dataclass(frozen=True)
class Solution:
    """A claimed answer to a grid problem.

    ``path`` is the list of anchors from start to goal (or None); ``p_coll`` and ``cost`` are
    claims that ``muexact check`` recomputes; ``certificate`` backs an ``infeasible`` or an
    ``optimal`` claim (see ``muexact.exact.certificate``).
    """

    status: str
    objective: str = "feasible"
    path: tuple[tuple[int, int], ...] | None = None
    p_coll: Fraction | None = None
    cost: int | None = None
    method: str | None = None
    optimal: bool = False
    certificate: dict[str, Any] | None = None
    stats: dict[str, Any] = field(default_factory=dict, compare=False)
    extra: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise InputError(
                "/status", f"must be one of {', '.join(STATUSES)}; got {self.status!r}"
            )
        if self.objective not in OBJECTIVES:
            raise InputError(
                "/objective", f"must be one of {', '.join(OBJECTIVES)}; got {self.objective!r}"
            )
        if self.p_coll is not None:  # the claim is exact: a float here would leak into the file
            if isinstance(self.p_coll, bool) or not isinstance(self.p_coll, (int, Fraction)):
                raise InputError("/p_coll", f"must be an exact rational (Fraction), got "
                                            f"{jsonio.show(self.p_coll)}")
            object.__setattr__(self, "p_coll", Fraction(self.p_coll))

    def to_json(self) -> dict[str, Any]:
        """The JSON document (fractions as strings)."""
        doc: dict[str, Any] = dict(self.extra)
        doc.update({
            "status": self.status,
            "objective": self.objective,
            "method": self.method,
            "path": None if self.path is None else [list(a) for a in self.path],
            "p_coll": None if self.p_coll is None else rationals.fraction_to_str(self.p_coll),
            "cost": self.cost,
            "optimal": self.optimal,
        })
        if self.certificate is not None:
            doc["certificate"] = self.certificate
        if self.stats:
            doc["stats"] = self.stats
        return doc


_KNOWN = {"status", "objective", "method", "path", "p_coll", "cost", "optimal", "certificate",
          "stats"}


def parse_solution(data: Any) -> Solution:
    """Validate a parsed solution document; the path's legality is left to the checker."""
    if not isinstance(data, dict):
        raise InputError("/", "a solution is a JSON object")
    if "status" not in data:
        raise InputError("/status", "missing required field")
    status = jsonio.string(data["status"], "/status")
    objective = jsonio.string(data.get("objective", "feasible"), "/objective")
    path_val = data.get("path")
    path = None
    if path_val is not None:
        if not isinstance(path_val, list):
            raise InputError("/path", "must be an array of [x, y] cells or null")
        cells = []
        for k, a in enumerate(path_val):
            if not isinstance(a, list) or len(a) != 2:
                raise InputError(f"/path/{k}", "a path step is [x, y]")
            x = jsonio.integer(a[0], f"/path/{k}/0")
            cells.append((x, jsonio.integer(a[1], f"/path/{k}/1")))
        path = tuple(cells)
    pc = data.get("p_coll")
    p_coll = None if pc is None else jsonio.fraction(pc, "/p_coll")
    cost_val = data.get("cost")
    cost = None if cost_val is None else jsonio.integer(cost_val, "/cost")
    optimal = jsonio.boolean(data.get("optimal", False), "/optimal")
    cert = data.get("certificate")
    if cert is not None and not isinstance(cert, dict):
        raise InputError("/certificate", "must be a JSON object")
    method = data.get("method")
    raw_stats = data.get("stats")
    stats: dict[str, Any] = raw_stats if isinstance(raw_stats, dict) else {}
    return Solution(
        status=status, objective=objective, path=path, p_coll=p_coll, cost=cost,
        method=method if isinstance(method, str) else None, optimal=optimal, certificate=cert,
        stats=stats, extra={k: v for k, v in data.items() if k not in _KNOWN},
    )


def load_solution(path: str | os.PathLike[str]) -> Solution:
    """Read a solution file."""
    data = jsonio.read_json(path)
    try:
        return parse_solution(data)
    except InputError as exc:
        raise type(exc)(f"{path}: {exc.where}", exc.problem) from None
