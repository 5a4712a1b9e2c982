"""The part of the JSON formats that grids and scenes share: maps, scenarios, probabilities.

Both ``muexact-grid/1`` and ``muexact-scene/1`` hold ``maps``, a list of
``{"scenarios": [{"p": "3/10", "obstacles": [...], "name": ...}], "name": ...}``; this module reads
and writes that part once, and the two format modules pass in how to read and write one obstacle
(cells on a grid, a Gaussian polygon in a scene). The reader checks JSON shape only (an object, an
array, a required field, text to an exact number); every rule on the values is checked by the model
classes' constructors, and :func:`within` puts the JSON path in front of the field they name.

>>> from muexact.exact.grid import GridObstacle
>>> maps = read_maps([{"scenarios": [{"p": "1/4", "obstacles": [[[1, 0]]]}, {"p": "0.75"}]}],
...                  "/maps", lambda o, at: GridObstacle(frozenset(map(tuple, o))))
>>> [str(s.p) for s in maps[0].scenarios]
['1/4', '3/4']
>>> read_maps([{"scenarios": [{"p": "1/2"}]}], "/maps", lambda o, at: o)
Traceback (most recent call last):
muexact.errors.InputError: /maps/0/scenarios: probabilities sum to 1/2, not exactly 1
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable, Collection, Iterable, Mapping
from fractions import Fraction
from typing import Any, TypeVar

from muexact import jsonio, rationals
from muexact.errors import FormatError, InputError
from muexact.model import Map, Scenario

Obs = TypeVar("Obs")
T = TypeVar("T")

#: reads one obstacle from its JSON value; the second argument is its JSON path
ReadObstacle = Callable[[Any, str], Obs]
#: writes one obstacle as its JSON value
WriteObstacle = Callable[[Obs], Any]


def within(where: str, build: Callable[..., T], *args: Any,
           rename: Mapping[str, str] | None = None) -> T:
    """``build(*args)``, with the JSON path ``where`` put in front of the field an error names.

    ``rename`` maps a field's first segment to its spelling in the file (``{"cells": ""}`` drops
    it: the obstacle *is* its cell list). The error keeps its type.

    >>> within("/maps/0", Map, ())
    Traceback (most recent call last):
    muexact.errors.InputError: /maps/0/scenarios: a map needs at least one scenario
    """
    try:
        return build(*args)
    except InputError as exc:
        head, sep, tail = exc.where.partition("/")
        if rename is not None and head in rename:
            head = rename[head]
        field = "/".join(part for part in (head, tail) if part) if sep else head
        raise type(exc)(f"{where}/{field}" if field else where, exc.problem) from None


def header(data: Any, fmt: str) -> dict[str, Any]:
    """The document as a JSON object, after checking its ``format`` tag is ``fmt``."""
    doc = jsonio.expect_object(data, "")
    tag = doc.get("format")
    if tag != fmt:
        raise FormatError("/format", f"expected \"{fmt}\", got {jsonio.show(tag)}")
    return doc


def required(obj: Mapping[str, Any], key: str, where: str) -> Any:
    """``obj[key]``, or an InputError naming ``where/key`` as a missing field."""
    if key not in obj:
        raise InputError(f"{where}/{key}", "missing required field")
    return obj[key]


def name_of(obj: Mapping[str, Any]) -> str | None:
    """The optional ``name`` of a map, scenario or document (anything but text is ignored)."""
    name = obj.get("name")
    return name if isinstance(name, str) else None


def read_number(value: Any, where: str) -> Fraction:
    """An exact rational from JSON (a number or text like ``"3/10"``); its range is the model's."""
    return jsonio.fraction(value, where)


def read_scenario(value: Any, where: str, read_obstacle: ReadObstacle[Obs]) -> Scenario[Obs]:
    """One ``{"p": ..., "obstacles": [...], "name": ...}`` object."""
    so = jsonio.expect_object(value, where)
    p = read_number(required(so, "p", where), f"{where}/p")
    obstacles = tuple(read_obstacle(o, f"{where}/obstacles/{k}") for k, o in
                      enumerate(jsonio.expect_array(so.get("obstacles", []), f"{where}/obstacles")))
    return within(where, Scenario, p, obstacles, name_of(so))


def read_maps(value: Any, where: str, read_obstacle: ReadObstacle[Obs]) -> tuple[Map[Obs], ...]:
    """The ``maps`` array at ``where``; errors name e.g. ``/maps/1/scenarios/0/p``."""
    maps = []
    for i, m in enumerate(jsonio.expect_array(value, where)):
        mp = f"{where}/{i}"
        mo = jsonio.expect_object(m, mp)
        rows = jsonio.expect_array(required(mo, "scenarios", mp), f"{mp}/scenarios")
        scenarios = tuple(read_scenario(s, f"{mp}/scenarios/{j}", read_obstacle)
                          for j, s in enumerate(rows))
        maps.append(within(mp, Map, scenarios, name_of(mo)))
    return tuple(maps)


def write_probability(p: Fraction) -> str:
    """A probability as its exact fraction text (``"3/10"``, ``"1"``), of any size."""
    return rationals.fraction_to_str(p)


def write_maps(maps: Iterable[Map[Obs]], write_obstacle: WriteObstacle[Obs]) -> list[Any]:
    """The ``maps`` array of a document (read back to equal maps by :func:`read_maps`)."""
    out = []
    for m in maps:
        scen = []
        for s in m.scenarios:
            sd: dict[str, Any] = {"p": write_probability(s.p),
                                  "obstacles": [write_obstacle(o) for o in s.obstacles]}
            if s.name is not None:
                sd["name"] = s.name
            scen.append(sd)
        md: dict[str, Any] = {"scenarios": scen}
        if m.name is not None:
            md["name"] = m.name
        out.append(md)
    return out


def extra_fields(doc: Mapping[str, Any], known: Collection[str]) -> dict[str, Any]:
    """The fields of ``doc`` its format does not define (kept, and written back unchanged)."""
    return {k: v for k, v in doc.items() if k not in known}


def add_extra(doc: dict[str, Any], extra: Mapping[str, Any]) -> dict[str, Any]:
    """``doc`` with deep copies of the ``extra`` fields it does not define itself."""
    for k, v in extra.items():
        doc.setdefault(k, copy.deepcopy(v))
    return doc


def load(path: str | os.PathLike[str], parse: Callable[[Any], T]) -> T:
    """Read the JSON file ``path`` and ``parse`` it; errors name the file and the JSON path."""
    data = jsonio.read_json(path)
    try:
        return parse(data)
    except InputError as exc:
        raise type(exc)(f"{path}: {exc.where}" if exc.where else str(path), exc.problem) from None
