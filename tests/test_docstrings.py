"""Every public entry point of the planning side documents each of its parameters in a
numpy-style ``Parameters`` section (names read from the signature, so a new parameter left out
of the docstring fails here)."""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable
from typing import Any

import pytest

import muexact
import muexact.planning

#: exported functions documented elsewhere this round, with the reason
EXEMPT: set[str] = set()


def documented_parameters(doc: str) -> list[str]:
    """The names of a docstring's ``Parameters`` section, in order (``**kw`` as ``kw``)."""
    lines = inspect.cleandoc(doc).splitlines()
    for i, line in enumerate(lines[:-1]):
        if line.strip() == "Parameters" and set(lines[i + 1].strip()) == {"-"}:
            indent = len(line) - len(line.lstrip())
            names = []
            for entry in lines[i + 2:]:
                if not entry.strip():
                    continue
                depth = len(entry) - len(entry.lstrip())
                if depth < indent or (depth == indent and entry.strip().startswith(">>>")):
                    break
                if depth == indent:
                    if set(entry.strip()) == {"-"}:  # the next section's underline
                        names.pop()
                        break
                    names.append(re.split(r"[\s:]", entry.strip().lstrip("*"))[0])
            return names
    return []


def _entry_points() -> dict[str, Callable[..., Any]]:
    out = {n: getattr(muexact.planning, n) for n in muexact.planning.__all__}
    out["muexact.plan"] = muexact.plan
    return {n: f for n, f in out.items() if inspect.isfunction(f) and n not in EXEMPT}


def test_the_section_reader() -> None:
    doc = """Summary.

    Parameters
    ----------
    a
        The first.
    b : int
        The second,
        over two lines.
    **rest
        Others.

    Returns
    -------
    int
    """
    assert documented_parameters(doc) == ["a", "b", "rest"]
    assert documented_parameters("Summary.\n\n    >>> f(1)\n") == []


@pytest.mark.parametrize("name", sorted(_entry_points()))
def test_every_parameter_is_documented(name: str) -> None:
    func = _entry_points()[name]
    wanted = [p.name for p in inspect.signature(func).parameters.values()]
    if wanted:
        assert documented_parameters(func.__doc__ or "") == wanted, name
