"""Every lazily exported public name resolves, and ``__all__`` lists exactly the exports.

Lazy exports are ``"module:attr"`` strings, checked by nothing at import time: a renamed module
or attribute would only fail when a user touched the name (as hypothesis asserts its own
``__all__``, this keeps the strings honest).
"""

from __future__ import annotations

import importlib

import pytest


@pytest.mark.parametrize("package", ["muexact", "muexact.planning"])
def test_every_lazy_export_resolves(package: str) -> None:
    mod = importlib.import_module(package)
    exports: dict[str, str] = mod._EXPORTS
    assert set(mod.__all__) - {"__version__"} == set(exports)
    for name, target in exports.items():
        modname, attr = target.split(":")
        value = getattr(mod, name)
        assert value is getattr(importlib.import_module(modname), attr), name
        assert name in dir(mod)


def test_an_unknown_name_is_an_attribute_error() -> None:
    import muexact

    with pytest.raises(AttributeError, match="no attribute 'Environment'"):
        muexact.Environment  # noqa: B018  (removed: it was never used)
