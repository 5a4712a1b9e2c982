"""``muexact warmup``: compile every planning kernel once, so later runs start warm.

First numba's JIT compiles each kernel into its on-disk cache (about 20 s on a cold cache), then
the same kernels are built ahead of time into one extension module (about 15 s more), which later
processes load without importing numba (:mod:`muexact.planning.native.compiled`). A CI job runs this
once before calling ``muexact plan`` many times; warm, it takes a fraction of a second.
"""

from __future__ import annotations

import argparse
import sys

HELP = ("compile the planning kernels once (numba's cache and an ahead-of-time build), "
        "so later runs start fast")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="print nothing when all went well")
    p.add_argument("--jit-only", action="store_true",
                   help="fill numba's cache only, without the ahead-of-time build")


def run(args: argparse.Namespace) -> int:
    """Run tiny plans with each built-in planner in both modes and a certification, then build."""
    import time

    from muexact.errors import MuexactError
    from muexact.planning.native import aot, compiled, jitcache

    t0 = time.perf_counter()
    jitcache.enable()
    jitcache.notice_if_cold(jitcache.ALL_KERNELS)
    aot.warm_up()
    missing = [k for k in jitcache.ALL_KERNELS if not jitcache.loaded(k)]
    if missing:  # a kernel no warm-up path reached: a fault of ours, said plainly
        raise MuexactError(f"kernels not reached by the warm-up: {', '.join(missing)}")
    where = "numba's cache"
    if compiled.active():
        where = f"the ahead-of-time build {compiled.build_path()}"
    elif compiled.enabled() and not args.jit_only:
        if not args.quiet:
            sys.stderr.write("muexact: building the kernels ahead of time (about 15 s)...\n")
        try:
            where = f"the ahead-of-time build {aot.make_build()}"
        except Exception as exc:  # the JIT works; say why the build did not
            reason = str(exc).strip().splitlines()
            sys.stderr.write("muexact warmup: the ahead-of-time build failed "
                             f"({type(exc).__name__}: {reason[0] if reason else ''}); "
                             "runs use numba's cache\n")
    if not args.quiet:
        sys.stdout.write(f"muexact warmup: {len(jitcache.ALL_KERNELS)} kernels ready in "
                         f"{time.perf_counter() - t0:.2f} s ({where})\n")
    return 0
