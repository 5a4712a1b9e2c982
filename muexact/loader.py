"""Loading a user's function from ``MODULE:FUNC`` or ``FILE.py:FUNC``, the way Python does.

``MODULE:FUNC`` imports as ``python -m MODULE`` would: the current folder comes first on
``sys.path``, so a module beside the caller is found. ``FILE.py:FUNC`` imports the file as pytest
does: the file's own folder comes first on ``sys.path``, so the file's ``import helper`` finds
``helper.py`` beside it. The folder stays on ``sys.path`` (added once), because a function may
import lazily when it is called. One loader for every command that takes a user's function
(``muexact oracle --planner`` today).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from muexact.errors import InputError, MuexactError


def _first_on_path(folder: str) -> None:
    """Put ``folder`` at the front of ``sys.path`` unless it is already there."""
    real = os.path.realpath(folder)
    if not any(os.path.realpath(p or os.curdir) == real for p in sys.path):
        sys.path.insert(0, folder)


def _module_of_file(path: Path, flag: str) -> ModuleType:
    """The module of ``path`` (loaded once per resolved path, under a name of its own)."""
    real = path.resolve()
    name = "muexact_user_" + hashlib.sha256(str(real).encode()).hexdigest()[:16]
    module = sys.modules.get(name)
    if module is not None:
        return module
    _first_on_path(str(real.parent))
    spec = importlib.util.spec_from_file_location(name, real)
    if spec is None or spec.loader is None:
        raise InputError(flag, f"{path}: cannot be loaded as Python")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]  # a failed import is not cached: a fixed file loads next time
        raise
    return module


def load_function(spec: str, flag: str = "--planner") -> Any:
    """``MODULE:FUNC`` or ``FILE.py:FUNC`` -> the callable; InputError naming ``flag`` when the
    text is malformed, the module or file does not import, or it has no such function.

    A target ending in ``.py`` or holding a path separator is a file; anything else a module.
    """
    if not isinstance(spec, str) or ":" not in spec:
        raise InputError(flag, f"expected MODULE:FUNC or FILE.py:FUNC, got {spec!r}")
    target, _, func = spec.rpartition(":")
    if not target or not func.isidentifier():
        raise InputError(flag, f"expected MODULE:FUNC or FILE.py:FUNC, got {spec!r}")
    try:
        if target.endswith(".py") or os.sep in target or (os.altsep and os.altsep in target):
            path = Path(target)
            if not path.is_file():
                raise InputError(flag, f"{target}: no such file")
            module = _module_of_file(path, flag)
        else:
            _first_on_path(os.getcwd())
            module = importlib.import_module(target)
    except MuexactError:
        raise
    except Exception as exc:  # the user's module failed to import: bad input
        raise InputError(flag, f"cannot import {target}: {type(exc).__name__}: {exc}") from None
    fn = getattr(module, func, None)
    if not callable(fn):
        raise InputError(flag, f"{target} has no function {func}")
    return fn


__all__ = ["load_function"]
