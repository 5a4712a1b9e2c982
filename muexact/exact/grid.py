"""The MUFPP-S / MUMCPP-S grid problem of Section III-C, with exact path evaluation.

Cells are ``(x, y)`` with ``0 <= x < width`` and ``0 <= y < height``. The robot is a set of
footprint offsets from its anchor; a placement (an anchor) is legal when every footprint cell is
inside the grid and not static. A move shifts the anchor by one cell in one of four directions.
Obstacles are deterministic sets of cells, so each scenario is either hit or not, and ``p_coll``
is Eqs. (1)-(2) with every ``p^k`` in {0, 1}, computed in exact ``Fraction`` arithmetic.
"""

from __future__ import annotations

import copy
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from types import MappingProxyType
from typing import Any

from muexact import jsonio
from muexact.errors import InputError, PathError
from muexact.model import Map, check_probability

Cell = tuple[int, int]

#: immutable leaves that a copy may share (what :func:`copy.deepcopy` returns as they are)
_LEAVES = (str, int, float, bool, type(None), Fraction)


class _Deep(Exception):
    """Nesting deeper than :func:`copy_json` walks (perhaps a cycle): deepcopy does it."""


def copy_json(value: Any) -> Any:
    """A deep copy of JSON-shaped data (dicts, lists, tuples, scalars), about 3x faster than
    :func:`copy.deepcopy` (no memo); anything else, or nesting past 200 levels, goes to
    deepcopy (a reduction's record of thousands of clauses is copied per problem built).

    >>> a = {"k": [1, [2]], "t": (3,)}
    >>> b = copy_json(a)
    >>> b == a and b["k"] is not a["k"] and b["k"][1] is not a["k"][1]
    True
    """
    try:
        return _copy(value, 0)
    except _Deep:
        return copy.deepcopy(value)


def _copy(value: Any, depth: int) -> Any:
    if isinstance(value, _LEAVES):
        return value
    if depth > 200:
        raise _Deep
    t = type(value)
    if t is list:
        return [v if isinstance(v, _LEAVES) else _copy(v, depth + 1) for v in value]
    if t is dict:
        return {k: v if isinstance(v, _LEAVES) else _copy(v, depth + 1) for k, v in value.items()}
    if t is tuple:
        return tuple(_copy(v, depth + 1) for v in value)
    raise _Deep

#: Largest accepted width or height, and largest accepted number of cells (width * height).
MAX_SIDE = 1_000_000
MAX_CELLS = 1 << 24

MOVES: tuple[Cell, ...] = ((1, 0), (-1, 0), (0, 1), (0, -1))


def check_cells(cells: Iterable[Cell], where: str, grid: tuple[int, int] | None = None) -> None:
    """Refuse a cell listed twice, or (given ``grid = (width, height)``) outside the grid.

    A list names the offending cell by its index (``where/3``); a set, having no order and no
    repeats, names ``where`` itself and the smallest offending cell (so the error is the same
    from run to run).
    """
    if isinstance(cells, (set, frozenset)):
        if grid is not None:
            w, h = grid
            outside = [c for c in cells if not (0 <= c[0] < w and 0 <= c[1] < h)]
            if outside:
                x, y = min(outside)
                raise InputError(where, f"cell {jsonio.show([x, y])} is outside the {w} x {h} grid")
        return
    seen: set[Cell] = set()
    for k, c in enumerate(cells):
        x, y = c
        if grid is not None and not (0 <= x < grid[0] and 0 <= y < grid[1]):
            raise InputError(f"{where}/{k}", f"cell {jsonio.show([x, y])} is outside the "
                                             f"{grid[0]} x {grid[1]} grid")
        if c in seen:
            raise InputError(f"{where}/{k}", f"cell {jsonio.show([x, y])} appears twice")
        seen.add(c)


def _listed(cells: Iterable[Cell]) -> Collection[Cell]:
    """A set as it is, any other iterable as a tuple in its own order (checked by index)."""
    return cells if isinstance(cells, (set, frozenset)) else tuple(cells)


@dataclass(frozen=True)
class GridObstacle:
    """A deterministic obstacle: a set of grid cells (it exists whenever its scenario is true).

    ``cells`` may be given as a list (a repeated cell is refused, naming its index) or a set.
    """

    cells: frozenset[Cell]
    name: str | None = None

    def __post_init__(self) -> None:
        cells = _listed(self.cells)
        check_cells(cells, "cells")
        object.__setattr__(self, "cells", frozenset(cells))
        if not self.cells:
            raise InputError("cells", "an obstacle needs at least one cell")


@dataclass(frozen=True)
class PathEvaluation:
    """What an independent re-evaluation of a path finds: legality, hits, exact risk, cost."""

    legal: bool
    reason: str | None
    cost: int | None
    hit_scenarios: frozenset[tuple[int, int]]
    p_coll: Fraction | None


@dataclass(frozen=True)
class GridProblem:
    """A MUFPP-S instance (and MUMCPP-S, with cost = number of moves).

    Every rule of an instance is checked here, on construction, with errors naming the field as
    a JSON pointer (``/goal/1``), so the library API and ``muexact-grid/1`` files get the same
    checks; ``static`` and ``goal`` given as lists are checked in their order, by index.
    """

    width: int
    height: int
    start: Cell
    goal: tuple[Cell, ...]
    maps: tuple[Map[GridObstacle], ...] = ()
    static: frozenset[Cell] = frozenset()
    footprint: tuple[Cell, ...] = ((0, 0),)
    p_max: Fraction = Fraction(0)
    extra: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        # every rule of the grid format lives here; errors name the JSON pointer of the field
        for name in ("width", "height"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int):
                raise InputError(f"/{name}", f"expected an integer, got {jsonio.show(v)}")
            if v < 1:
                raise InputError(f"/{name}", f"must be at least 1, got {jsonio.brief(v)}")
            if v > MAX_SIDE:
                raise InputError(f"/{name}", f"{jsonio.brief(v)} exceeds the limit of {MAX_SIDE}")
        if self.width * self.height > MAX_CELLS:
            raise InputError(
                "/width", f"{self.width} x {self.height} cells exceed the limit of {MAX_CELLS}"
            )
        size = (self.width, self.height)
        static = _listed(self.static)
        check_cells(static, "/static", size)
        object.__setattr__(self, "static", frozenset(static))
        object.__setattr__(self, "footprint", tuple(self.footprint))
        object.__setattr__(self, "goal", tuple(self.goal))
        object.__setattr__(self, "maps", tuple(self.maps))
        if not self.footprint:
            raise InputError("/footprint", "the footprint is empty")
        check_cells(self.footprint, "/footprint")
        for i, m in enumerate(self.maps):
            for j, s in enumerate(m.scenarios):
                for k, o in enumerate(s.obstacles):
                    check_cells(o.cells, f"/maps/{i}/scenarios/{j}/obstacles/{k}", size)
        if not self.is_legal(self.start):
            raise InputError("/start", f"start {list(self.start)} is not a legal placement")
        if not self.goal:
            raise InputError("/goal", "the goal list is empty")
        check_cells(self.goal, "/goal")
        for k, g in enumerate(self.goal):
            if not self.is_legal(g):
                raise InputError(f"/goal/{k}", f"goal {list(g)} is not a legal placement")
        object.__setattr__(self, "p_max", check_probability(self.p_max, "/p_max"))
        # a deep copy: nested metadata must not change under the problem when a caller edits it
        object.__setattr__(self, "extra", MappingProxyType(copy_json(dict(self.extra))))

    # ---------------------------------------------------------------- placements and moves
    def placement(self, anchor: Cell) -> list[Cell]:
        """The cells covered by the footprint at ``anchor`` (possibly outside the grid)."""
        ax, ay = anchor
        return [(ax + dx, ay + dy) for dx, dy in self.footprint]

    def is_legal(self, anchor: Cell) -> bool:
        """True when every footprint cell is inside the grid and not static."""
        w, h, static = self.width, self.height, self.static
        for x, y in self.placement(anchor):
            if not (0 <= x < w and 0 <= y < h) or (x, y) in static:
                return False
        return True

    def neighbours(self, anchor: Cell) -> list[Cell]:
        """Legal placements one move away from ``anchor``."""
        ax, ay = anchor
        return [(ax + dx, ay + dy) for dx, dy in MOVES if self.is_legal((ax + dx, ay + dy))]

    @cached_property
    def goal_set(self) -> frozenset[Cell]:
        """The goal anchors as a set."""
        return frozenset(self.goal)

    # ---------------------------------------------------------------- uncertainty
    @cached_property
    def scenario_probs(self) -> tuple[tuple[Fraction, ...], ...]:
        """``scenario_probs[i][j] = p_ij``."""
        return tuple(tuple(s.p for s in m.scenarios) for m in self.maps)

    @cached_property
    def cell_scenarios(self) -> Mapping[Cell, frozenset[tuple[int, int]]]:
        """For each cell on some obstacle, the scenarios ``(i, j)`` that a visit to it hits."""
        acc: dict[Cell, set[tuple[int, int]]] = {}
        for i, m in enumerate(self.maps):
            for j, s in enumerate(m.scenarios):
                for o in s.obstacles:
                    for c in o.cells:
                        acc.setdefault(c, set()).add((i, j))
        return MappingProxyType({c: frozenset(v) for c, v in acc.items()})

    def placement_hits(self, anchor: Cell) -> frozenset[tuple[int, int]]:
        """Scenarios hit by the footprint at ``anchor``."""
        cs = self.cell_scenarios
        out: set[tuple[int, int]] = set()
        for c in self.placement(anchor):
            hs = cs.get(c)
            if hs:
                out.update(hs)
        return frozenset(out)

    def p_coll_of_hits(self, hits: Iterable[tuple[int, int]]) -> Fraction:
        """Exact ``p_coll`` of any path that hits exactly the scenarios ``hits``."""
        probs = self.scenario_probs
        touched: dict[int, Fraction] = {}  # a map none of whose scenarios is hit has factor 1
        for i, j in set(hits):
            if 0 <= i < len(probs) and 0 <= j < len(probs[i]):
                touched[i] = touched.get(i, Fraction(0)) + probs[i][j]
        safe = Fraction(1)
        for mass in touched.values():
            safe *= 1 - mass
        return 1 - safe

    @property
    def num_scenarios(self) -> int:
        """Total number of scenarios over all maps."""
        return sum(len(m.scenarios) for m in self.maps)


def evaluate_path(problem: GridProblem, path: Sequence[Sequence[int]]) -> PathEvaluation:
    """Re-check a path move by move and compute its exact ``p_coll`` and cost.

    >>> from muexact.exact.grid import GridProblem
    >>> prob = GridProblem(width=2, height=1, start=(0, 0), goal=((1, 0),))
    >>> evaluate_path(prob, [[0, 0], [1, 0]]).cost
    1
    """
    empty: frozenset[tuple[int, int]] = frozenset()
    if not path:
        return PathEvaluation(False, "the path is empty", None, empty, None)
    anchors: list[Cell] = []
    for k, a in enumerate(path):
        if (
            not isinstance(a, (list, tuple))
            or len(a) != 2
            or any(isinstance(v, bool) or not isinstance(v, int) for v in a)
        ):
            reason = f"step {k}: {a!r} is not an [x, y] cell"
            return PathEvaluation(False, reason, None, empty, None)
        anchors.append((a[0], a[1]))
    if anchors[0] != problem.start:
        return PathEvaluation(
            False,
            f"the path starts at {list(anchors[0])}, not at the start {list(problem.start)}",
            None, empty, None,
        )
    hits: set[tuple[int, int]] = set()
    prev: Cell | None = None
    w, h, static, cs = problem.width, problem.height, problem.static, problem.cell_scenarios
    fp = problem.footprint
    for k, a in enumerate(anchors):
        x, y = a
        for dx, dy in fp:  # is_legal and placement_hits, inlined (a path has thousands of steps)
            c = (x + dx, y + dy)
            if not (0 <= c[0] < w and 0 <= c[1] < h) or c in static:
                return PathEvaluation(
                    False, f"step {k}: placement {list(a)} is not legal", None, empty, None
                )
        if prev is not None and abs(x - prev[0]) + abs(y - prev[1]) != 1:
            return PathEvaluation(
                False,
                f"step {k}: {list(prev)} -> {list(a)} is not a move to a 4-neighbour",
                None, empty, None,
            )
        for dx, dy in fp:
            hs = cs.get((x + dx, y + dy))
            if hs:
                hits.update(hs)
        prev = a
    if anchors[-1] not in problem.goal_set:
        return PathEvaluation(
            False, f"the path ends at {list(anchors[-1])}, which is not a goal", None, empty, None
        )
    fh = frozenset(hits)
    return PathEvaluation(True, None, len(anchors) - 1, fh, problem.p_coll_of_hits(fh))


def p_coll(problem: GridProblem, path: Sequence[Sequence[int]]) -> Fraction:
    """Exact collision probability (Eqs. (1)-(2)) of a legal path; raises PathError otherwise.

    >>> from fractions import Fraction
    >>> from muexact import Map, Scenario
    >>> from muexact.exact.grid import GridObstacle, GridProblem
    >>> m = Map((Scenario(Fraction(1, 4), (GridObstacle({(1, 0)}),)), Scenario(Fraction(3, 4))))
    >>> prob = GridProblem(width=2, height=1, start=(0, 0), goal=((1, 0),), maps=(m,))
    >>> p_coll(prob, [[0, 0], [1, 0]])
    Fraction(1, 4)
    """
    ev = evaluate_path(problem, path)
    if not ev.legal or ev.p_coll is None:
        raise PathError(ev.reason or "illegal path")
    return ev.p_coll
