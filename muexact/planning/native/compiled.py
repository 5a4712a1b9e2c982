"""Where the planning kernels' machine code comes from: an ahead-of-time build, or numba's JIT.

The kernel modules (:data:`MODULES`) decorate their compiled functions with :func:`njit` from here
instead of numba's. When the cache holds an ahead-of-time (AOT) build of exactly these sources
(:func:`build_path`, made by :mod:`muexact.planning.native.aot`, e.g. by ``muexact warmup``), every
entry point is the build's function and numba is not imported at all: a process that plans starts
about 0.4 s sooner (numba's import and the set-up of its compiler are most of a warm ``muexact
plan``). Otherwise numba compiles them as before, with its own on-disk cache.
Both run the same functions, compiled by the same numba from the same source, and give the
same answers (tested). ``MUEXACT_AOT=0`` turns the build off (the tests run that way, except
those comparing the two); ``MUEXACT_CACHE_DIR`` moves the cache.

Example::

    from muexact.planning.native.compiled import njit

    @njit(cache=True)
    def twice(x):
        return 2 * x
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import sys
import sysconfig
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

from muexact.cachedir import cache_dir

#: the modules whose ``@njit`` functions the build holds (in :data:`PACKAGE`)
MODULES = ("kernels", "rrt_loop", "hybrid_astar_loop", "hit_rows")
#: the modules declaring the kernels' argument types (part of the build's key, no kernels)
TYPES = ("kernel_arrays",)
PACKAGE = "muexact.planning.native"
#: ``MUEXACT_AOT=0``: never load (or make) the ahead-of-time build
ENV = "MUEXACT_AOT"

_loaded: dict[str, ModuleType | None] = {}


def enabled() -> bool:
    """Whether the ahead-of-time build may be used here (``MUEXACT_AOT`` is not ``0``)."""
    return os.environ.get(ENV, "1").strip() != "0"


def source_key() -> str:
    """A digest of what the build depends on: the kernel sources, Python, numpy, the machine."""
    import numpy

    digest = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for name in (*MODULES, *TYPES):
        digest.update(name.encode())
        digest.update((here / f"{name}.py").read_bytes())
    for part in (sys.version, numpy.__version__, platform.machine(), platform.system()):
        digest.update(part.encode())
    return digest.hexdigest()[:16]


def module_name(key: str) -> str:
    """The extension module's import name for the sources of ``key``."""
    return f"_muexact_kernels_{key}"


def build_path(key: str | None = None) -> Path:
    """Where the build of the current sources (or of ``key``) is, or would be, kept."""
    key = source_key() if key is None else key
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return cache_dir() / "aot" / f"{module_name(key)}{suffix}"


def export_name(module: str, name: str) -> str:
    """The name under which the build exports ``module.name`` (e.g. ``kernels__test_batch``)."""
    return f"{module.rsplit('.', 1)[-1]}__{name}"


def build() -> ModuleType | None:
    """The loaded build of the current sources, or None (none there, turned off, or unloadable).

    Decided once per process, at the first kernel module's import, so every kernel of a process
    comes from the same place.
    """
    if "module" in _loaded:
        return _loaded["module"]
    module = None
    if enabled():
        try:
            key = source_key()
            path = build_path(key)
            if path.is_file():
                name = module_name(key)
                loader = importlib.machinery.ExtensionFileLoader(name, str(path))
                spec = importlib.util.spec_from_file_location(name, path, loader=loader)
                if spec is not None:
                    module = importlib.util.module_from_spec(spec)
                    loader.exec_module(module)
        except (OSError, ImportError):  # a broken or foreign file: numba compiles instead
            module = None
    _loaded["module"] = module
    return module


def active() -> bool:
    """Whether this process's kernels come from the ahead-of-time build."""
    return build() is not None


def njit(*args: Any, **options: Any) -> Any:
    """numba's ``njit`` (same arguments), or the build's function when the build is loaded.

    A function the build does not export (one only ever called from other kernels) becomes a
    :class:`LazyJit`: numba compiles it if Python ever calls it.
    """

    def decorate(func: Callable[..., Any]) -> Any:
        module = build()
        if module is not None:
            built = getattr(module, export_name(func.__module__, func.__name__), None)
            return built if built is not None else LazyJit(func, options)
        from numba import njit as numba_njit

        return numba_njit(**options)(func)

    if len(args) == 1 and callable(args[0]) and not options:
        return decorate(args[0])
    if args:
        raise TypeError("njit takes only keyword options here (no signatures)")
    return decorate


class LazyJit:
    """A kernel the build does not hold: compiled by numba's JIT on its first call from Python.

    Functions called only from other kernels are inside the build's functions already and are
    never called this way; the stand-in keeps any other call compiled and correct.
    """

    def __init__(self, func: Callable[..., Any], options: dict[str, Any]) -> None:
        self.py_func = func
        self._options = options
        self._compiled: Any = None

    def __call__(self, *args: Any) -> Any:
        if self._compiled is None:
            from numba import njit as numba_njit

            self._compiled = numba_njit(**self._options)(self.py_func)
        return self._compiled(*args)
