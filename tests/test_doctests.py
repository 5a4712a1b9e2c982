"""Every docstring example in the library runs and gives the output it shows."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import muexact
import reductions

#: not imported here: the pyro adapter needs its extra (its examples run in its own tests), and
#: importing __main__ runs the command line
OPTIONAL = {"muexact.pyro_model", "muexact.__main__"}


def _modules() -> list[str]:
    names = []
    for pkg in (muexact, reductions):
        names.append(pkg.__name__)
        for info in pkgutil.walk_packages(pkg.__path__, prefix=pkg.__name__ + "."):
            if info.name not in OPTIONAL and ".commands." not in info.name:
                names.append(info.name)
    return sorted(names)


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"
