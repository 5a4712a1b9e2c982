"""The ``muexact-grid/1`` JSON format: reading and exact writing (see docs/formats.md).

The maps part is :mod:`muexact.mapsio`'s (shared with scenes); the rules are
:class:`~muexact.exact.grid.GridProblem`'s, checked when the problem is built.
"""

from __future__ import annotations

import os
from typing import Any, cast

from muexact import jsonio, mapsio
from muexact.errors import InputError
from muexact.exact.grid import Cell, GridObstacle, GridProblem, check_cells
from muexact.jsonio import expect_array as _list

FORMAT = "muexact-grid/1"
_KNOWN = {"format", "width", "height", "static", "footprint", "start", "goal", "maps", "p_max"}


def _cell(value: Any, where: str) -> Cell:
    v = _list(value, where)
    if len(v) != 2:
        raise InputError(where, f"a cell is [x, y], got {jsonio.show(value)}")
    return (jsonio.integer(v[0], f"{where}/0"), jsonio.integer(v[1], f"{where}/1"))


def _cells(value: Any, where: str) -> tuple[Cell, ...]:
    """A JSON list of cells, in file order (the model checks them and names the index)."""
    out: list[Cell] = []
    for k, item in enumerate(_list(value, where)):
        # the common case at once: [int, int] (bool is not int by type); anything else by _cell
        if type(item) is list and len(item) == 2 and type(item[0]) is int and type(
                item[1]) is int:
            out.append((item[0], item[1]))
        else:
            out.append(_cell(item, f"{where}/{k}"))
    return tuple(out)


def _obstacle(value: Any, where: str) -> GridObstacle:
    cells = _cells(value, where)
    return mapsio.within(where, GridObstacle, cells, rename={"cells": ""})


def _pin_cell(exc: InputError, doc: dict[str, Any], width: int, height: int) -> InputError:
    """An obstacle's cells are a set in the model, so its error names the obstacle; this names
    the offending cell by its index in the file instead (``.../obstacles/0/3``)."""
    parts = exc.where.split("/")
    if len(parts) != 7 or parts[1] != "maps" or parts[3] != "scenarios" or parts[5] != "obstacles":
        return exc
    i, j, k = (int(parts[n]) for n in (2, 4, 6))
    listed = doc["maps"][i]["scenarios"][j]["obstacles"][k]
    try:
        check_cells(_cells(listed, exc.where), exc.where, (width, height))
    except InputError as pinned:
        return pinned
    return exc


def parse_grid(data: Any) -> GridProblem:
    """Read a parsed ``muexact-grid/1`` document and build the problem (which checks it).

    Errors name the JSON pointer of the offending field, e.g. ``/maps/1/scenarios/0/p``.
    """
    doc = mapsio.header(data, FORMAT)
    for key in ("width", "height", "start", "goal"):
        mapsio.required(doc, key, "")
    w = jsonio.integer(doc["width"], "/width")
    h = jsonio.integer(doc["height"], "/height")
    static = _cells(doc.get("static", []), "/static")
    footprint = _cells(doc.get("footprint", [[0, 0]]), "/footprint")
    start = _cell(doc["start"], "/start")
    goal = _cells(doc["goal"], "/goal")
    maps = mapsio.read_maps(doc.get("maps", []), "/maps", _obstacle)
    p_max = mapsio.read_number(mapsio.required(doc, "p_max", ""), "/p_max")
    try:
        return GridProblem(
            # a tuple of cells: the problem checks them in order (errors name the index) and
            # keeps a frozenset
            width=w, height=h, start=start, goal=goal, maps=maps,
            static=cast(frozenset[Cell], static),
            footprint=footprint, p_max=p_max, extra=mapsio.extra_fields(doc, _KNOWN),
        )
    except InputError as exc:
        raise _pin_cell(exc, doc, w, h) from None


def load_grid(path: str | os.PathLike[str]) -> GridProblem:
    """Read a ``muexact-grid/1`` file; errors name the file and the JSON pointer."""
    return mapsio.load(path, parse_grid)


def loads_grid(text: str) -> GridProblem:
    """Parse ``muexact-grid/1`` JSON text."""
    return parse_grid(jsonio.loads(text))


def _sorted_cells(cells: Any) -> list[list[int]]:
    return [[x, y] for x, y in sorted(cells, key=lambda c: (c[1], c[0]))]


def grid_to_json(problem: GridProblem) -> dict[str, Any]:
    """The ``muexact-grid/1`` document of a problem (probabilities as exact fraction strings)."""
    doc: dict[str, Any] = {
        "format": FORMAT,
        "width": problem.width,
        "height": problem.height,
        "static": _sorted_cells(problem.static),
        "footprint": [list(c) for c in problem.footprint],
        "start": list(problem.start),
        "goal": [list(g) for g in problem.goal],
        "maps": mapsio.write_maps(problem.maps, lambda o: _sorted_cells(o.cells)),
        "p_max": mapsio.write_probability(problem.p_max),
    }
    return mapsio.add_extra(doc, problem.extra)


def dump_grid(problem: GridProblem, path: str | os.PathLike[str] | None = None) -> str:
    """Serialise a problem to ``muexact-grid/1`` text; write it to ``path`` if given."""
    text = jsonio.dumps(grid_to_json(problem))
    if path is not None:
        jsonio.write_text(path, text)
    return text
