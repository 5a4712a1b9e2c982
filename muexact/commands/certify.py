"""``muexact certify SCENE POSES.json``: the certified collision probability of a given path."""

from __future__ import annotations

import argparse
import sys

HELP = "certify a path's collision probability: [lower, upper] at a confidence, and Monte Carlo"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="a built-in problem (MG-HU, MG-SU, HG-HU, BL) or a scene file")
    p.add_argument("poses", help='a JSON file {"poses": [[x, y, theta], ...]} (muexact plan -o)')
    p.add_argument("--mode", choices=("swept", "endpoints"), default="swept",
                   help="check the sweep between poses (default) or the given poses only")
    p.add_argument("--confidence", type=float, default=0.99,
                   help="joint confidence of [lower, upper] (default 0.99)")
    p.add_argument("--samples", type=int, default=None,
                   help="pose samples per obstacle for the interval (default 20000)")
    p.add_argument("--mc-samples", type=int, default=10000,
                   help="fresh worlds for the Monte Carlo estimate (default 10000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def read_poses(path: str) -> tuple[list[list[float]], object]:
    """The poses of a POSES.json file and its optional ``scene`` entry (errors name the field)."""
    import math

    from muexact import jsonio
    from muexact.errors import InputError

    data = jsonio.read_json(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: /", "expected a JSON object with a \"poses\" array")
    if "poses" not in data:
        raise InputError(f"{path}: /poses", "missing required field")
    raw = data["poses"]
    if not isinstance(raw, list) or not raw:
        raise InputError(f"{path}: /poses", "expected a non-empty array of [x, y, theta]")
    poses = []
    for k, p in enumerate(raw):
        if not isinstance(p, list) or len(p) != 3:
            raise InputError(f"{path}: /poses/{k}", "a pose is [x, y, theta]")
        row = []
        for a, v in enumerate(p):
            if isinstance(v, bool) or not isinstance(v, (int, jsonio.JsonDecimal)):
                raise InputError(f"{path}: /poses/{k}/{a}", f"expected a number, got {v!r}")
            f = float(v)
            if not math.isfinite(f):
                raise InputError(f"{path}: /poses/{k}/{a}", f"expected a finite number, got {v}")
            row.append(f)
        poses.append(row)
    return poses, data.get("scene")


def run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.errors import InputError
    from muexact.planning.certify import SAMPLES, certify_path
    from muexact.planning.sceneio import load_scene

    scene = load_scene(args.scene)
    poses, named = read_poses(args.poses)
    if isinstance(named, str) and scene.name and named.upper() != scene.name.upper():
        sys.stderr.write(f"muexact certify: note: the poses name scene {named!r}, "
                         f"certifying on {scene.name!r}\n")
    try:
        result = certify_path(scene, poses, mode=args.mode, confidence=args.confidence,
                              rng=args.seed, mc_samples=args.mc_samples,
                              samples=SAMPLES if args.samples is None else args.samples)
    except InputError as exc:
        if exc.where.startswith("poses"):
            raise InputError(f"{args.poses}: /{exc.where}", exc.problem) from None
        raise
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
    return 0
