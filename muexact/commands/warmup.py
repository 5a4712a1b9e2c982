"""``muexact warmup``: compile (or load) every planning kernel once, so later runs start warm.

numba keeps what it compiles in its on-disk cache; a CI job runs this once (about 20 s on a
cold cache, under a second warm) before timing or calling ``muexact plan`` many times.
"""

from __future__ import annotations

import argparse
import sys

HELP = "compile the planning kernels once into numba's cache (for CI; later runs start warm)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="print nothing when all went well")


def run(args: argparse.Namespace) -> int:
    """Run tiny plans with each built-in planner in both modes and a certification."""
    import time

    from muexact.errors import MuexactError
    from muexact.planning import jitcache

    t0 = time.perf_counter()
    jitcache.enable()
    jitcache.notice_if_cold(jitcache.ALL_KERNELS)
    warm_up()
    missing = [k for k in jitcache.ALL_KERNELS if not jitcache.loaded(k)]
    if missing:  # a kernel no warm-up path reached: a fault of ours, said plainly
        raise MuexactError(f"kernels not reached by the warm-up: {', '.join(missing)}")
    if not args.quiet:
        sys.stdout.write(f"muexact warmup: {len(jitcache.ALL_KERNELS)} kernels ready in "
                         f"{time.perf_counter() - t0:.2f} s\n")
    return 0


def warm_up() -> None:
    """Every code path that reaches a kernel, on the smallest built-in problem (BL)."""
    from muexact.names import MODES
    from muexact.planning.certify import certify_path
    from muexact.planning.planner_api import plan
    from muexact.planning.sceneio import builtin_scene

    scene = builtin_scene("BL")
    for planner in ("rrt", "hybrid-astar"):
        for mode in MODES:
            plan(scene, planner=planner, p_max="0.25", pool=50, max_iterations=20, mode=mode,
                 guarantee="none", certify=False)
    for mode in MODES:
        certify_path(scene, [scene.start, scene.start], mode=mode, samples=100, mc_samples=100)
