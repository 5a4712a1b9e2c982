"""``muexact certify SCENE POSES.json``: the certified collision probability of a given path."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from muexact.rationals import float_arg, int_arg

HELP = "certify a path's collision probability: [lower, upper] at a confidence, and Monte Carlo"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="a built-in problem (MG-HU, MG-SU, HG-HU, BL) or a scene file")
    p.add_argument("poses", help='a muexact-poses/1 file (muexact plan -o), or any JSON object '
                                 '{"poses": [[x, y, theta], ...]}')
    p.add_argument("--mode", choices=("swept", "endpoints"), default=None,
                   help="check the sweep between poses or the given poses only (default: the "
                        "mode the poses file records, else swept)")
    p.add_argument("--motion", choices=("unicycle", "se2", "dubins", "poses"), default=None,
                   help="how the swept mode joins consecutive poses: the robot's arcs, straight "
                        "SE2 segments, Dubins curves, or poses at most 0.05 m apart (default: "
                        "the poses file's motion, else unicycle)")
    p.add_argument("--confidence", type=float_arg, default=0.99,
                   help="joint confidence of [lower, upper] (default 0.99)")
    p.add_argument("--samples", type=int_arg, default=None,
                   help="pose samples per obstacle for the interval (default 20000)")
    p.add_argument("--mc-samples", type=int_arg, default=10000,
                   help="fresh worlds for the Monte Carlo estimate (default 10000)")
    p.add_argument("--seed", type=int_arg, default=0, help="random seed (default 0)")
    p.add_argument("--any-steps", action="store_true",
                   help="certify the poses as given, also steps the robot cannot drive (by "
                        "default each step must be one motion primitive of the scene's robot)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


#: library parameter -> the flag a user types
FLAGS = {"confidence": "--confidence", "samples": "--samples", "mc_samples": "--mc-samples",
         "seed": "--seed", "mode": "--mode", "motion": "--motion"}


def choose_motion(given: str | None, recorded: str | None) -> str:
    """The motion model: ``--motion`` if given, else the poses file's, else ``unicycle``;
    a ``--motion`` contradicting the file's is refused in one line.

    >>> choose_motion(None, "se2"), choose_motion("dubins", None), choose_motion(None, None)
    ('se2', 'dubins', 'unicycle')
    """
    from muexact.errors import InputError

    if given is not None and recorded is not None and given != recorded:
        raise InputError("--motion", f"{given} contradicts the poses file, whose poses are "
                                     f"joined by {recorded} motions (its \"motion\")")
    return given or recorded or "unicycle"


def choose_mode(given: str | None, recorded: str | None) -> str:
    """The mode to certify in: ``--mode`` if given, else the poses file's, else ``swept``.

    A ``--mode`` that contradicts the file's recorded mode is refused (one line naming it).

    >>> choose_mode(None, "endpoints"), choose_mode("swept", None), choose_mode(None, None)
    ('endpoints', 'swept', 'swept')
    """
    from muexact.errors import InputError

    if given is not None and recorded is not None and given != recorded:
        raise InputError("--mode", f"{given} contradicts the poses file, whose path was planned "
                                   f"in the {recorded} mode (its \"mode\"); leave --mode out to "
                                   "certify in that mode")
    return given or recorded or "swept"


def check_path(scene: Any, poses: Any, where: str, any_steps: bool = False) -> list[str]:
    """Refuse (InputError naming ``where: /poses/k``) a step no primitive of the robot drives within
    :data:`~muexact.planning.scenes.primitives.STEP_TOLERANCE`, unless ``any_steps``; the notes (one
    line each) on a path that does not start at the scene's start or end in its goal box."""
    import math

    import numpy as np

    from muexact.errors import InputError
    from muexact.planning.scenes.primitives import STEP_TOLERANCE, primitive_steps, step_errors

    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if not any_steps and len(p) > 1:
        bad = np.flatnonzero(primitive_steps(scene, p) < 0)
        if bad.size:
            k = int(bad[0]) + 1
            off = float(step_errors(scene, p[k - 1:k + 1]).min())
            jump = math.hypot(*(p[k, :2] - p[k - 1, :2]))
            raise InputError(f"{where}: /poses/{k}", f"the robot cannot drive this step of "
                             f"{jump:.3g} m: no motion primitive from the previous pose ends "
                             f"within {STEP_TOLERANCE:g} of it (the nearest is {off:.3g} off); "
                             "--any-steps certifies the poses as given")
    notes = []
    s0 = np.asarray(scene.start, dtype=np.float64)
    d = np.abs(p[0] - s0)
    d[2] = abs((d[2] + math.pi) % (2 * math.pi) - math.pi)
    if float(d.max()) > STEP_TOLERANCE:
        notes.append(f"the path does not start at the scene's start {tuple(s0.tolist())} "
                     f"(its first pose is {tuple(p[0].tolist())})")
    if not scene.in_goal(float(p[-1, 0]), float(p[-1, 1])):
        notes.append(f"the path does not end in the goal box {scene.goal_box} (its last pose "
                     f"is {tuple(p[-1].tolist())})")
    return notes


def run(args: argparse.Namespace) -> int:
    """Certify inside :func:`muexact.interrupt.deferred`: a Ctrl-C stops at the next obstacle."""
    from muexact import interrupt

    interrupt.clear()
    with interrupt.deferred():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.commands.plan import named_flags
    from muexact.errors import InputError
    from muexact.planning.check.certify import SAMPLES, certify_path
    from muexact.planning.native import jitcache
    from muexact.planning.scenes.posesio import read_poses
    from muexact.planning.scenes.sceneio import BUILTIN, load_scene

    scene = load_scene(args.scene)
    doc = read_poses(args.poses)
    if not doc.poses:
        why = ("empty: the run that wrote this file found no path" if doc.solved is False
               else "expected a non-empty array of [x, y, theta]")
        raise InputError(f"{args.poses}: /poses", why)
    mode = choose_mode(args.mode, doc.mode)
    motion = choose_motion(args.motion, doc.motion)
    # another motion model than the robot's arcs defines its own legal steps (certify_path)
    notes = check_path(scene, doc.poses, args.poses, args.any_steps or motion != "unicycle")
    named = doc.scene
    # a note only when the file names another built-in problem (a scene file's path never
    # matches a scene's name, so comparing it would be a false alarm)
    if named is not None and named.upper() in BUILTIN \
            and named.upper() != (scene.name or "").upper():
        sys.stderr.write(f"muexact certify: note: the poses name scene {named!r}, "
                         f"certifying on {scene.name or args.scene!r}\n")
    jitcache.enable()
    try:
        with named_flags(FLAGS):
            result = certify_path(scene, list(doc.poses), mode=mode, confidence=args.confidence,
                                  rng=args.seed, mc_samples=args.mc_samples,
                                  samples=SAMPLES if args.samples is None else args.samples,
                                  motion=motion)
    except InputError as exc:
        if exc.where.startswith("poses"):
            raise InputError(f"{args.poses}: /{exc.where}", exc.problem) from None
        raise
    for note in notes:
        sys.stderr.write(f"muexact certify: note: {note}\n")
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(result.to_json()))
    else:
        sys.stdout.write(
            f"p_coll ({result.mode}, {result.checked_poses} checked poses): "
            f"estimate {result.estimate:.6g}, certified [{result.lower:.6g}, "
            f"{result.upper:.6g}] at confidence {result.confidence:g} "
            f"({result.samples} pose samples per obstacle, {result.random_obstacles} "
            f"uncertain obstacles); Monte Carlo over {result.mc_samples} fresh worlds: "
            f"{result.mc:.6g}\n")
        if result.exact_lower is not None:
            lo, hi = result.exact_lower, result.exact_upper
            exact = (f"exactly {lo}" if lo == hi else
                     f"in [{lo}, {hi}] ({result.band_obstacles} fixed obstacles within the "
                     f"touching band)")
            sys.stdout.write(f"deterministic scene: p_coll {exact}\n")
    return 0
