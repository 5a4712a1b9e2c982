"""The ahead-of-time build of the planning kernels: every entry point compiled into one extension.

:func:`make_build` runs the small plans of :func:`warm_up` with numba's JIT, so every entry point
of :data:`~muexact.planning.native.compiled.MODULES` has its one signature, then compiles those same
functions with those signatures into an extension module (``numba.pycc``, tuned for this CPU) at
:func:`~muexact.planning.native.compiled.build_path`. A later process loads that file and never
imports numba (:mod:`muexact.planning.native.compiled`). The file is written under a temporary name
and renamed, so a reader never sees half of it and two builds at once do no harm.
:func:`make_build_later` starts the build in a detached process, once, after a command that compiled
with the JIT (the first run after an install, or after an edit of a kernel's module).
``python -m muexact.planning.native.aot`` makes the build in the foreground.

Example::

    path = make_build()   # about 15 s, once per installation
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

from muexact.errors import MuexactError
from muexact.planning.native import compiled

#: a build attempt younger than this (seconds) is not started again (running, or it failed)
RETRY_AFTER = 3600.0


def warm_up() -> None:
    """Every code path that reaches a kernel, on the smallest built-in problem (BL)."""
    from muexact.names import MODES
    from muexact.planning.check.certify import certify_path
    from muexact.planning.planner_api import plan
    from muexact.planning.registry import BUILTIN_PLANNERS
    from muexact.planning.scenes import geometry
    from muexact.planning.scenes.sceneio import builtin_scene

    scene = builtin_scene("BL")
    for planner in BUILTIN_PLANNERS:  # each record's plans reach each of its kernels
        for option in planner.warm_plans:
            for mode in MODES:
                plan(scene, planner=planner.name, p_max="0.25", pool=50, max_iterations=20,
                     mode=mode, guarantee="none", certify=False, planner_options=option or None)
    for mode in MODES:
        certify_path(scene, [scene.start, scene.start], mode=mode, samples=100, mc_samples=100)
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    geometry.convex_intersect(square, [(x + 0.5, y) for x, y in square])


def entry_points() -> dict[str, object]:
    """Each JIT-compiled function of the kernel modules by its export name (after a warm-up).

    A function called only from other kernels may have no signature of its own here (numba's
    cache links it into its callers), and is left out. Raises :class:`MuexactError` when one of
    the entry points Python calls (:data:`~muexact.planning.native.jitcache.ALL_KERNELS`) has no
    compiled signature, or when a function has more than one: the build would not cover a run.
    """
    from numba.core.registry import CPUDispatcher

    from muexact.planning.native import jitcache

    found: dict[str, object] = {}
    for short in compiled.MODULES:
        module = importlib.import_module(f"{compiled.PACKAGE}.{short}")
        for obj in vars(module).values():
            if not isinstance(obj, CPUDispatcher) or obj.py_func.__module__ != module.__name__:
                continue
            name = obj.py_func.__name__
            signatures = obj.nopython_signatures
            if len(signatures) > 1:
                raise MuexactError(f"{short}.{name} has {len(signatures)} compiled signatures; "
                                   "the ahead-of-time build needs one")
            if signatures:
                found[compiled.export_name(module.__name__, name)] = obj
    unreached = [spec for spec in jitcache.ALL_KERNELS
                 if compiled.export_name(*spec.split(":")) not in found]
    if unreached:
        raise MuexactError(f"not compiled by the warm-up: {', '.join(unreached)}")
    return found


def make_build() -> Path:
    """Compile the kernels ahead of time into the cache; returns the file's path.

    Must run in a process whose kernels come from numba's JIT (``compiled.active()`` false).
    """
    if compiled.active():
        return compiled.build_path()
    warm_up()
    from numba.pycc import CC

    key = compiled.source_key()
    target = compiled.build_path(key)
    target.parent.mkdir(parents=True, exist_ok=True)
    name = compiled.module_name(key)
    cc = CC(name)
    cc.target_cpu = "host"  # this machine's cache: code for this CPU, as numba's JIT makes it
    for export, dispatcher in entry_points().items():
        signature = dispatcher.nopython_signatures[0]  # type: ignore[attr-defined]
        cc.export(export, signature)(dispatcher.py_func)  # type: ignore[attr-defined]
    work = Path(tempfile.mkdtemp(prefix=".build-", dir=target.parent))
    try:
        cc.output_dir = str(work)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numba.pycc's pending-deprecation notice
            cc.compile()
        built = [p for p in work.iterdir() if p.name.startswith(name) and p.suffix != ".o"]
        if len(built) != 1:
            raise MuexactError(f"the ahead-of-time build wrote {len(built)} modules in {work}")
        os.replace(built[0], target)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return target


def _attempt_marker(target: Path) -> Path:
    return target.with_name(target.name + ".attempt")


def make_build_later() -> bool:
    """Start :func:`make_build` in a detached process unless a build is there or was tried lately.

    Returns whether one was started. Its output goes nowhere; a failed build (no C compiler,
    say) leaves the JIT in use, and is retried after :data:`RETRY_AFTER` seconds.
    """
    if not compiled.enabled() or compiled.active():
        return False
    try:
        target = compiled.build_path()
        if target.is_file():
            return False
        marker = _attempt_marker(target)
        if marker.exists() and time.time() - marker.stat().st_mtime < RETRY_AFTER:
            return False
        target.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(f"{os.getpid()} {time.time():.0f}\n")
        subprocess.Popen([sys.executable, "-m", "muexact.planning.native.aot", "--quiet"],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True, close_fds=True)
    except OSError:  # a read-only cache, no fork: stay with the JIT, silently
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    """``python -m muexact.planning.native.aot [--quiet]``: make the build now, say where it is."""
    args = sys.argv[1:] if argv is None else argv
    try:
        path = make_build()
    except Exception as exc:  # one line, whatever failed (numba, the compiler)
        reason = str(exc).strip().splitlines()
        sys.stderr.write(f"muexact: the ahead-of-time build failed ({type(exc).__name__}: "
                         f"{reason[0] if reason else ''})\n")
        return 2
    if "--quiet" not in args:
        sys.stdout.write(f"{path}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
