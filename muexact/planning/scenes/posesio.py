"""The ``muexact-poses/1`` format: a path, as ``muexact plan -o`` writes and ``certify`` reads it.

Interface (stable)::

    poses_document(result, scene) -> dict        # the document of a PlanResult
    parse_poses(doc) -> PosesFile                # a parsed JSON document (errors name the pointer)
    read_poses(path) -> PosesFile                # a file (errors name the file and the pointer)

Schema: ``muexact/schemas/muexact-poses-1.schema.json``; the format is documented in
``docs/formats.md``. Only ``poses`` is required, so a hand-written ``{"poses": [...]}`` reads
too; every other field, when present, must have its documented type. ``mode`` records the mode
the path was checked in, which ``muexact certify`` uses by default.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from muexact import jsonio
from muexact.errors import FormatError, InputError
from muexact.planning.scenes import sceneio
from muexact.planning.scenes.scene import MAX_COORDINATE

FORMAT = "muexact-poses/1"

#: the modes a path can be checked in (as ``muexact.planning.check.checker.MODES``)
MODES = ("swept", "endpoints")

#: how consecutive poses are joined (as ``muexact.planning.scenes.motions.MOTIONS``): the robot's
#: unicycle arcs (the default, as before the field), straight SE2 segments, Dubins curves at the
#: robot's turning radius, or poses at most 0.05 m apart (footprint travel) checked as given
MOTIONS = ("unicycle", "se2", "dubins", "poses")

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class PosesFile:
    """What a poses file holds; ``None`` for a field the file leaves out.

    ``poses`` is empty when the run that wrote the file found no path.
    """

    poses: tuple[Pose, ...]
    mode: str | None = None
    scene: str | None = None
    solved: bool | None = None
    interrupted: bool = False
    planner: str | None = None
    test: str | None = None
    p_max: Fraction | None = None
    seed: int | None = None
    cost: float | None = None
    motion: str | None = None


def poses_document(result: Any, scene: str) -> dict[str, Any]:
    """The ``muexact-poses/1`` document of a :class:`~muexact.planning.planner_api.PlanResult`.

    ``scene`` is what the run was asked to plan on (a built-in name or the scene file's path).
    A path whose steps are not the robot's primitives but poses at most 0.05 m apart (an OMPL
    planner's, :mod:`muexact.ompl`) gets ``"motion": "poses"``, so ``certify`` reads it as such.
    """
    doc = {"format": FORMAT, "scene": scene, "poses": [list(p) for p in result.poses],
           "solved": bool(result.solved), "interrupted": bool(result.interrupted),
           "planner": result.planner, "test": result.test, "p_max": str(result.p_max),
           "seed": int(result.seed), "mode": result.mode, "cost": result.cost}
    motion = _motion_of(result)
    if motion is not None:
        doc["motion"] = motion
    return doc


def _motion_of(result: Any) -> str | None:
    """``"poses"`` for a path of non-primitive steps at most 0.05 m apart, else None."""
    scene = getattr(result, "scene", None)
    if scene is None or len(result.poses) < 2:
        return None
    from muexact.planning.scenes import motions
    from muexact.planning.scenes.primitives import primitive_steps

    if bool((primitive_steps(scene, result.poses) >= 0).all()):
        return None
    reach = motions.footprint_reach(scene)
    gaps = (motions.travel(a, b, reach) for a, b in zip(result.poses, result.poses[1:],
                                                         strict=False))
    limit = motions.RESAMPLE_SPACING + motions.SPACING_TOLERANCE
    return "poses" if all(g <= limit for g in gaps) else None


def _coordinate(value: Any, where: str) -> float:
    f = sceneio.finite_number(value, where)
    if abs(f) > MAX_COORDINATE:
        raise InputError(where, f"{jsonio.show(value)} is beyond the supported magnitude of "
                                "1e6")
    return f


def _optional(doc: dict[str, Any], key: str, kinds: tuple[type, ...], what: str) -> Any:
    value = doc.get(key)
    if value is None:
        return None
    wrong = (isinstance(value, bool) and bool not in kinds
             or isinstance(value, jsonio.JsonDecimal) and jsonio.JsonDecimal not in kinds)
    if wrong or not isinstance(value, kinds):
        raise InputError(f"/{key}", f"expected {what}, got {jsonio.show(value)}")
    return value


def parse_poses(data: Any) -> PosesFile:
    """Check a parsed ``muexact-poses/1`` document and return its fields.

    Parameters
    ----------
    data
        The document as ``json`` reads it; errors name the JSON pointer of the field.

    >>> parse_poses({"format": FORMAT, "poses": [[1, 2, 0]], "mode": "endpoints"}).mode
    'endpoints'
    >>> parse_poses({"poses": [[1, 2]]})
    Traceback (most recent call last):
    muexact.errors.InputError: /poses/0: a pose is [x, y, theta]
    """
    if not isinstance(data, dict):
        raise InputError("/", 'expected a JSON object with a "poses" array')
    fmt = data.get("format")
    if fmt is not None and fmt != FORMAT:
        raise FormatError("/format", f'expected "{FORMAT}", got {jsonio.show(fmt)}')
    if "poses" not in data:
        raise InputError("/poses", "missing required field")
    raw = data["poses"]
    if not isinstance(raw, list):
        raise InputError("/poses", f"expected an array of [x, y, theta], got "
                                   f"{jsonio.show(raw)}")
    poses = []
    for k, p in enumerate(raw):
        if not isinstance(p, list) or len(p) != 3:
            raise InputError(f"/poses/{k}", "a pose is [x, y, theta]")
        x, y, t = (_coordinate(v, f"/poses/{k}/{a}") for a, v in enumerate(p))
        poses.append((x, y, t))
    mode = _optional(data, "mode", (str,), "a string")
    if mode is not None and mode not in MODES:
        raise InputError("/mode", f"expected one of {', '.join(MODES)}, got {jsonio.show(mode)}")
    motion = _optional(data, "motion", (str,), "a string")
    if motion is not None and motion not in MOTIONS:
        raise InputError("/motion", f"expected one of {', '.join(MOTIONS)}, got "
                                    f"{jsonio.show(motion)}")
    p_max = None
    if data.get("p_max") is not None:
        p_max = jsonio.probability(_optional(data, "p_max", (str,), 'a string such as "1/10"'),
                                   "/p_max")
    seed = _optional(data, "seed", (int,), "a non-negative integer")
    if seed is not None and seed < 0:
        raise InputError("/seed", f"expected a non-negative integer, got {seed}")
    cost = _optional(data, "cost", (int, jsonio.JsonDecimal, float), "a number or null")
    if cost is not None:
        cost = _coordinate(cost, "/cost")
    return PosesFile(
        poses=tuple(poses), mode=mode,
        scene=_optional(data, "scene", (str,), "a string"),
        solved=_optional(data, "solved", (bool,), "true or false"),
        interrupted=bool(_optional(data, "interrupted", (bool,), "true or false")),
        planner=_optional(data, "planner", (str,), "a string"),
        test=_optional(data, "test", (str,), "a string"),
        p_max=p_max, seed=seed, cost=cost, motion=motion)


def read_poses(path: str | os.PathLike[str]) -> PosesFile:
    """Read a poses file; errors name the file and the JSON pointer (``poses.json: /poses/3``).

    Parameters
    ----------
    path
        A ``muexact-poses/1`` file (as ``muexact plan -o`` writes it).
    """
    data = jsonio.read_json(path)
    try:
        return parse_poses(data)
    except InputError as exc:
        raise type(exc)(f"{path}: {exc.where}", exc.problem) from None
