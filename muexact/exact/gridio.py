"""The ``muexact-grid/1`` JSON format: validated reading and exact writing (see docs/formats.md)."""

from __future__ import annotations

import copy
import os
from typing import Any

from muexact import jsonio, rationals
from muexact.errors import FormatError, InputError
from muexact.exact.grid import MAX_CELLS, MAX_SIDE, Cell, GridObstacle, GridProblem
from muexact.jsonio import expect_array as _list
from muexact.jsonio import expect_object as _obj
from muexact.model import Map, Scenario

FORMAT = "muexact-grid/1"
_KNOWN = {"format", "width", "height", "static", "footprint", "start", "goal", "maps", "p_max"}


def _cell(value: Any, where: str) -> Cell:
    v = _list(value, where)
    if len(v) != 2:
        raise InputError(where, f"a cell is [x, y], got {jsonio.show(value)}")
    return (jsonio.integer(v[0], f"{where}/0"), jsonio.integer(v[1], f"{where}/1"))


def _cells(value: Any, where: str, w: int, h: int, inside: bool = True) -> list[Cell]:
    out: list[Cell] = []
    seen: set[Cell] = set()
    for k, item in enumerate(_list(value, where)):
        c = _cell(item, f"{where}/{k}")
        if inside and not (0 <= c[0] < w and 0 <= c[1] < h):
            raise InputError(f"{where}/{k}",
                             f"cell {jsonio.show(list(c))} is outside the {w} x {h} grid")
        if c in seen:
            raise InputError(f"{where}/{k}", f"cell {jsonio.show(list(c))} appears twice")
        seen.add(c)
        out.append(c)
    return out


def parse_grid(data: Any) -> GridProblem:
    """Validate a parsed ``muexact-grid/1`` document and build the problem.

    Errors name the JSON pointer of the offending field, e.g. ``/maps/1/scenarios/0/p``.
    """
    doc = _obj(data, "")
    fmt = doc.get("format")
    if fmt != FORMAT:
        raise FormatError("/format", f"expected \"{FORMAT}\", got {jsonio.show(fmt)}")
    for key in ("width", "height", "start", "goal"):
        if key not in doc:
            raise InputError(f"/{key}", "missing required field")
    w = jsonio.integer(doc["width"], "/width")
    h = jsonio.integer(doc["height"], "/height")
    for name, v in (("width", w), ("height", h)):
        if v < 1:
            raise InputError(f"/{name}", f"must be at least 1, got {jsonio.brief(v)}")
        if v > MAX_SIDE:
            raise InputError(f"/{name}", f"{jsonio.brief(v)} exceeds the limit of {MAX_SIDE}")
    if w * h > MAX_CELLS:
        raise InputError("/width", f"{w} x {h} cells exceed the limit of {MAX_CELLS}")
    static = frozenset(_cells(doc.get("static", []), "/static", w, h))
    footprint = _cells(doc.get("footprint", [[0, 0]]), "/footprint", w, h, inside=False)
    if not footprint:
        raise InputError("/footprint", "the footprint is empty")
    start = _cell(doc["start"], "/start")
    goal = _cells(doc["goal"], "/goal", w, h, inside=False)
    if not goal:
        raise InputError("/goal", "the goal list is empty")
    maps = []
    for i, m in enumerate(_list(doc.get("maps", []), "/maps")):
        mp = f"/maps/{i}"
        mo = _obj(m, mp)
        if "scenarios" not in mo:
            raise InputError(f"{mp}/scenarios", "missing required field")
        scenarios = []
        for j, s in enumerate(_list(mo["scenarios"], f"{mp}/scenarios")):
            sp = f"{mp}/scenarios/{j}"
            so = _obj(s, sp)
            if "p" not in so:
                raise InputError(f"{sp}/p", "missing required field")
            p = jsonio.probability(so["p"], f"{sp}/p")
            obstacles = []
            for k, o in enumerate(_list(so.get("obstacles", []), f"{sp}/obstacles")):
                cells = _cells(o, f"{sp}/obstacles/{k}", w, h)
                if not cells:
                    raise InputError(f"{sp}/obstacles/{k}", "an obstacle needs at least one cell")
                obstacles.append(GridObstacle(frozenset(cells)))
            name = so.get("name")
            scenarios.append(Scenario(p, tuple(obstacles), name if isinstance(name, str) else None))
        if not scenarios:
            raise InputError(f"{mp}/scenarios", "a map needs at least one scenario")
        total = sum(s.p for s in scenarios)
        if total != 1:
            raise InputError(f"{mp}/scenarios",
                             f"probabilities sum to {jsonio.brief(total)}, not exactly 1")
        name = mo.get("name")
        maps.append(Map(tuple(scenarios), name if isinstance(name, str) else None))
    p_max = jsonio.probability(doc["p_max"], "/p_max") if "p_max" in doc else None
    if p_max is None:
        raise InputError("/p_max", "missing required field")
    extra = {k: v for k, v in doc.items() if k not in _KNOWN}
    return GridProblem(
        width=w, height=h, start=start, goal=tuple(goal), maps=tuple(maps), static=static,
        footprint=tuple(footprint), p_max=p_max, extra=extra,
    )


def load_grid(path: str | os.PathLike[str]) -> GridProblem:
    """Read a ``muexact-grid/1`` file; errors name the file and the JSON pointer."""
    data = jsonio.read_json(path)
    try:
        return parse_grid(data)
    except InputError as exc:
        raise type(exc)(f"{path}: {exc.where}" if exc.where else str(path), exc.problem) from None


def loads_grid(text: str) -> GridProblem:
    """Parse ``muexact-grid/1`` JSON text."""
    return parse_grid(jsonio.loads(text))


def _sorted_cells(cells: Any) -> list[list[int]]:
    return [[x, y] for x, y in sorted(cells, key=lambda c: (c[1], c[0]))]


def grid_to_json(problem: GridProblem) -> dict[str, Any]:
    """The ``muexact-grid/1`` document of a problem (probabilities as exact fraction strings)."""
    maps = []
    for m in problem.maps:
        scen = []
        for s in m.scenarios:
            d: dict[str, Any] = {"p": rationals.fraction_to_str(s.p),
                                 "obstacles": [_sorted_cells(o.cells) for o in s.obstacles]}
            if s.name is not None:
                d["name"] = s.name
            scen.append(d)
        md: dict[str, Any] = {"scenarios": scen}
        if m.name is not None:
            md["name"] = m.name
        maps.append(md)
    doc: dict[str, Any] = {
        "format": FORMAT,
        "width": problem.width,
        "height": problem.height,
        "static": _sorted_cells(problem.static),
        "footprint": [list(c) for c in problem.footprint],
        "start": list(problem.start),
        "goal": [list(g) for g in problem.goal],
        "maps": maps,
        "p_max": rationals.fraction_to_str(problem.p_max),
    }
    for k, v in problem.extra.items():
        doc.setdefault(k, copy.deepcopy(v))
    return doc


def dump_grid(problem: GridProblem, path: str | os.PathLike[str] | None = None) -> str:
    """Serialise a problem to ``muexact-grid/1`` text; write it to ``path`` if given."""
    text = jsonio.dumps(grid_to_json(problem))
    if path is not None:
        jsonio.write_text(path, text)
    return text
