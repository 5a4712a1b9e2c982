"""Where muexact keeps what it computes once per machine: the kernels' ahead-of-time build and
the designed tests (one rule, so one variable moves both)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CACHE_ENV", "cache_dir"]

#: the environment variable that names the cache folder (tests point it at a temporary one)
CACHE_ENV = "MUEXACT_CACHE_DIR"


def cache_dir() -> Path:
    """``$MUEXACT_CACHE_DIR``, else ``$XDG_CACHE_HOME/muexact``, else ``~/.cache/muexact``."""
    chosen = os.environ.get(CACHE_ENV)
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME")
    return (Path(base) if base else Path.home() / ".cache") / "muexact"
