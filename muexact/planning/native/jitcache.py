"""Whether numba still has to compile the planning kernels, and one line on stderr saying so.

The kernels are compiled on first use and kept in numba's on-disk cache (``cache=True``), so
the first ``muexact plan``, ``certify`` or ``demo`` after an install (or after an edit of a
kernel's module) is silent for 10-25 s. :func:`notice_if_cold` looks for each kernel's cache
index, valid for the current source (numba's own check: the module's modification time and
size), and says so in one line on stderr, never on stdout, so ``--json`` output stays clean.
The search (:func:`~muexact.planning.planner_api.plan`) and
:func:`~muexact.planning.check.certify.certify_path` call it just before their first kernel; it
writes only after :func:`enable` (the command line's ``plan``, ``certify`` and ``demo`` do).
The small region-check kernels load silently before (a second or two when cold).

A kernel counts as cold when its index is missing, stale or empty; when numba's cache cannot be
inspected at all (a numba version without these internals), nothing is printed.
:data:`ALL_KERNELS` and :func:`loaded` serve ``muexact warmup``; :func:`load_numba_np` keeps
numba's start-up from importing all of ``scipy.linalg`` (``kernels`` calls it at import).

Example::

    enable()
    notice_if_cold(search_kernels("rrt"))
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Iterable
from typing import TextIO

from muexact.planning.native import compiled
from muexact.planning.registry import BUILTIN_PLANNERS

#: the search's kernels (the checker's test and successors), compiled at the search's start
SEARCH_KERNELS = (
    "muexact.planning.native.kernels:test_batch",
    "muexact.planning.native.kernels:successors",
)
#: each built-in planner's own kernels (a planner not listed has none): from its record
PLANNER_KERNELS = {b.name: b.kernels for b in BUILTIN_PLANNERS if b.kernels}
#: the kernels of a certification: per-obstacle samples, Monte Carlo worlds
CERTIFY_KERNELS = (
    "muexact.planning.native.kernels:sample_hits",
    "muexact.planning.native.kernels:collide_worlds",
)

MESSAGE = ("muexact: compiling the collision kernels once for this installation (about 20 s, "
           "then a faster-starting build in the background; later runs load them from the "
           "cache)...\n")

_enabled = False
_told = False


def enable(on: bool = True) -> None:
    """Let :func:`notice_if_cold` write (the command line turns it on; the library is quiet)."""
    global _enabled, _told
    _enabled = on
    _told = False


def is_cold(spec: str) -> bool:
    """Whether the kernel ``"module:function"`` has no valid entry in numba's on-disk cache.

    False when it is compiled in this process already, or when the cache cannot be inspected.
    """
    modname, _, name = spec.partition(":")
    try:
        dispatcher = getattr(importlib.import_module(modname), name)
        if dispatcher.signatures:  # compiled (or loaded) in this process already
            return False
        index = dispatcher._cache._cache_file._load_index()
    except Exception:  # numba internals differ: better silent than a wrong message
        return False
    return not index


def notice_if_cold(kernels: Iterable[str], stream: TextIO | None = None) -> bool:
    """If enabled, write :data:`MESSAGE` once (default to stderr) when one of ``kernels`` is cold.

    Called right before the kernels are first used, after the arguments are checked, so the
    line never precedes a one-line error. Returns whether the line was written.
    """
    global _told
    if not _enabled or _told or not any(is_cold(k) for k in kernels):
        return False
    out = sys.stderr if stream is None else stream
    out.write(MESSAGE)
    out.flush()
    _told = True
    return True


def search_kernels(planner: str) -> tuple[str, ...]:
    """The kernels a search with ``planner`` loads: the checker's and the planner's own."""
    return SEARCH_KERNELS + PLANNER_KERNELS.get(planner, ())


def certify_kernels(scene: object) -> tuple[str, ...]:
    """The kernels :func:`~muexact.planning.check.certify.certify_path` loads on ``scene``."""
    has_obstacles = bool(scene.obstacles())  # type: ignore[attr-defined]
    return CERTIFY_KERNELS if has_obstacles else CERTIFY_KERNELS[1:]


#: every compiled entry point a command can reach (``muexact warmup`` loads them all)
ALL_KERNELS = SEARCH_KERNELS + tuple(dict.fromkeys(
    k for b in BUILTIN_PLANNERS for k in b.kernels)) + CERTIFY_KERNELS + (
    "muexact.planning.native.kernels:in_region",
    "muexact.planning.native.kernels:place_footprint",
    "muexact.planning.native.kernels:convex_hit_pair",
)


def loaded(spec: str) -> bool:
    """Whether the kernel ``"module:function"`` is compiled or loaded in this process.

    Always true when the kernels come from the ahead-of-time build (:mod:`.compiled`).
    """
    modname, _, name = spec.partition(":")
    kernel = getattr(importlib.import_module(modname), name)
    return compiled.active() or bool(kernel.signatures)


def load_numba_np() -> None:
    """Load numba's numpy support without importing ``scipy.linalg`` (0.2 s of every run).

    numba imports ``scipy.linalg.cython_blas`` once, when its target first loads, only to check
    that a BLAS is there; that import runs all of ``scipy.linalg``. While numba checks, a bare
    ``scipy.linalg`` package (its real folder, none of its ``__init__``) stands in, so only the
    small ``cython_blas`` module loads; then every ``scipy.linalg`` entry is removed again, so a
    later ``import scipy.linalg`` is the real one. Without scipy, or when numba's numpy support
    or ``scipy.linalg`` is loaded already, or the kernels come from the ahead-of-time build
    (no numba at all), this does nothing.
    """
    if ("numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules
            or compiled.active()):
        return
    import importlib.util
    import types

    try:
        import scipy
        spec = importlib.util.find_spec("scipy.linalg")
    except ImportError:
        return
    if spec is None or not spec.submodule_search_locations:
        return
    stub = types.ModuleType("scipy.linalg")
    stub.__path__ = list(spec.submodule_search_locations)
    sys.modules["scipy.linalg"] = stub
    try:
        importlib.import_module("numba.np.arraymath")
    finally:
        for name in [m for m in sys.modules if m == "scipy.linalg" or
                     m.startswith("scipy.linalg.")]:
            del sys.modules[name]
        if vars(scipy).get("linalg") is stub:
            delattr(scipy, "linalg")
