"""The one memoiser of the sequential package: configurations and designs repeat across runs."""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Any, TypeVar

__all__ = ["memoised", "clear"]

C = TypeVar("C")


@lru_cache(maxsize=512)
def _memo(builder: Callable[..., Any], p_max: Any, options: tuple[tuple[str, Any], ...]) -> Any:
    return builder(p_max, **dict(options))


def memoised(builder: Callable[..., C], p_max: Any, options: dict[str, Any]) -> C:
    """``builder(p_max, **options)``, memoised for hashable arguments (runs repeat them)."""
    try:
        result: C = _memo(builder, p_max, tuple(sorted(options.items())))
    except TypeError:  # unhashable argument
        result = builder(p_max, **options)
    return result


def clear() -> None:
    """Forget every memoised result (for measurements of cold costs)."""
    _memo.cache_clear()
