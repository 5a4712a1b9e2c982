"""Lazy re-exports for package ``__init__`` modules: heavy submodules load on first use.

It imports nothing beyond what the interpreter has loaded at start (``typing`` only for the
type checker), so ``import muexact`` stays near free and the command line's Ctrl-C guard
(:mod:`muexact.__main__`) is in place a few milliseconds after the interpreter starts.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False
if TYPE_CHECKING:  # pragma: no cover
    from collections.abc import Callable
    from typing import Any


def lazy_exports(
    package: str, exports: dict[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` serving ``exports`` (name -> "module:attribute").

    A resolved name is stored in ``namespace`` (the package's globals), so it loads once.
    """

    def getattr_(name: str) -> Any:
        target = exports.get(name)
        if target is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        modname, attr = target.split(":")
        value = getattr(importlib.import_module(modname), attr)
        namespace[name] = value
        return value

    def dir_() -> list[str]:
        return sorted(namespace.get("__all__", exports))

    return getattr_, dir_
