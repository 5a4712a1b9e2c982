"""The ``muexact-scene/1`` JSON format and the paper's four problems by name.

Interface (stable)::

    builtin_scene(name, p_max=None) -> Scene     # "MG-HU", "MG-SU", "HG-HU", "BL"
    load_scene(path_or_name) -> Scene            # a built-in name or a scene file
    parse_scene(doc) -> Scene                    # a parsed JSON document
    scene_to_json(scene) -> dict                 # the document (round-trips through parse_scene)
    dump_scene(scene, path=None) -> str

The built-in problems are rebuilt from the paper's published settings (``paper_scenarios.json``,
shipped in ``muexact/planning/data/``); the format is documented in ``docs/formats.md``. The maps
part is :mod:`muexact.mapsio`'s (shared with grids); every rule is checked by the model classes
(:class:`~muexact.model.Obstacle`, :class:`~muexact.planning.scenes.scene.Scene`), and this reader
puts the JSON path in front of the field they name.
"""

from __future__ import annotations

import functools
import json
import math
import os
from fractions import Fraction
from importlib import resources
from typing import Any

from muexact import jsonio, mapsio
from muexact.errors import InputError
from muexact.jsonio import expect_array as _list
from muexact.jsonio import expect_object as _obj
from muexact.mapsio import required as _required
from muexact.model import Obstacle
from muexact.planning.scenes.scene import Scene

FORMAT = "muexact-scene/1"

#: The paper's four problems (Section VI), in the order of Table I.
BUILTIN: tuple[str, ...] = ("MG-HU", "MG-SU", "HG-HU", "BL")


def finite_number(value: Any, where: str) -> float:
    """A finite float from a JSON number (decimal literals are read exactly, then rounded once);
    the scene and poses readers share it, so both refuse the same values the same way."""
    if isinstance(value, bool) or not isinstance(value, (int, float, jsonio.JsonDecimal)):
        raise InputError(where, f"expected a number, got {jsonio.show(value)}")
    try:
        f = float(value)
    except OverflowError:  # an integer too long for a float
        raise InputError(where, f"{jsonio.show(value)} is beyond the supported magnitude of "
                                "1e6") from None
    except ValueError:
        raise InputError(where, f"expected a number, got {jsonio.show(value)}") from None
    if not math.isfinite(f):
        raise InputError(where, f"expected a finite number, got {jsonio.show(value)}")
    return f


def _nums(value: Any, n: int | None, where: str) -> list[float]:
    v = _list(value, where)
    if n is not None and len(v) != n:
        raise InputError(where, f"expected {n} numbers, got {len(v)}")
    return [finite_number(x, f"{where}/{k}") for k, x in enumerate(v)]


def _polygon(value: Any, where: str) -> list[tuple[float, float]]:
    pts = _list(value, where)
    xys = [_nums(p, 2, f"{where}/{k}") for k, p in enumerate(pts)]
    return [(x, y) for x, y in xys]  # each checked to be 2 numbers


def _interval(value: Any, where: str) -> tuple[float, float]:
    a, b = _nums(value, 2, where)
    return (a, b)


def _obstacle(value: Any, where: str) -> Obstacle:
    """One obstacle: its JSON shape here, its rules in :class:`~muexact.model.Obstacle`."""
    o = _obj(value, where)
    polygon = _polygon(_required(o, "polygon", where), f"{where}/polygon")
    mean = _nums(_required(o, "mean", where), 3, f"{where}/mean")
    if "cov" in o and "cov_diag" in o:
        raise InputError(f"{where}/cov", "give either cov or cov_diag, not both")
    if "cov" in o:
        rows = _list(o["cov"], f"{where}/cov")
        if len(rows) != 3:
            raise InputError(f"{where}/cov", "covariance must be 3 x 3")
        cov = tuple(tuple(_nums(r, 3, f"{where}/cov/{a}")) for a, r in enumerate(rows))
        return mapsio.within(where, Obstacle, tuple(polygon), tuple(mean), cov)
    diag = _nums(o.get("cov_diag", [0, 0, 0]), 3, f"{where}/cov_diag")
    return mapsio.within(where, Obstacle.with_diagonal, tuple(polygon), tuple(mean), diag)


def parse_scene(data: Any) -> Scene:
    """Validate a parsed ``muexact-scene/1`` document and build the :class:`Scene`.

    Errors name the JSON pointer of the offending field, e.g. ``/maps/0/scenarios/1/p``.

    Parameters
    ----------
    data
        The document as ``json`` (or :func:`muexact.jsonio.loads`, exact numbers kept) reads it.

    >>> s = parse_scene(scene_to_json(builtin_scene("MG-SU")))
    >>> s == builtin_scene("MG-SU")
    True
    """
    doc = mapsio.header(data, FORMAT)
    reg = _obj(_required(doc, "region", ""), "/region")
    x_min, y_min, x_max, y_max = (finite_number(_required(reg, k, "/region"), f"/region/{k}")
                                  for k in ("x_min", "y_min", "x_max", "y_max"))
    region = (x_min, y_min, x_max, y_max)
    robot = _obj(_required(doc, "robot", ""), "/robot")
    footprint = _polygon(_required(robot, "footprint", "/robot"), "/robot/footprint")
    forward_speed = finite_number(_required(robot, "forward_speed", "/robot"),
                                  "/robot/forward_speed")
    if "angular_speeds" in robot and "angular_speeds_deg" in robot:
        raise InputError("/robot/angular_speeds", "give angular_speeds or angular_speeds_deg")
    if "angular_speeds_deg" in robot:
        omegas = [math.radians(w) for w in _nums(robot["angular_speeds_deg"], None,
                                                  "/robot/angular_speeds_deg")]
    else:
        omegas = _nums(_required(robot, "angular_speeds", "/robot"), None,
                       "/robot/angular_speeds")
    duration = finite_number(_required(robot, "duration", "/robot"), "/robot/duration")
    step_cost = finite_number(_required(robot, "step_cost", "/robot"), "/robot/step_cost")
    start = _nums(_required(doc, "start", ""), 3, "/start")
    gb = _obj(_required(doc, "goal_box", ""), "/goal_box")
    gx = _interval(_required(gb, "x", "/goal_box"), "/goal_box/x")
    gy = _interval(_required(gb, "y", "/goal_box"), "/goal_box/y")
    if gb.get("theta", "any") != "any":
        raise InputError("/goal_box/theta", "only \"any\" is supported (any heading)")
    static = [_polygon(p, f"/static/{k}") for k, p in enumerate(_list(doc.get("static", []),
                                                                        "/static"))]
    maps = mapsio.read_maps(doc.get("maps", []), "/maps", _obstacle)
    p_max = (mapsio.read_number(doc["p_max"], "/p_max") if doc.get("p_max") is not None
             else None)
    description = doc.get("description")
    try:
        return Scene(
            region=region,
            footprint=tuple(footprint),
            forward_speed=forward_speed,
            angular_speeds=tuple(omegas),
            duration=duration,
            step_cost=step_cost,
            start=(start[0], start[1], start[2]),
            goal_box=(gx, gy),
            maps=maps,
            p_max=p_max,
            static=tuple(tuple(p) for p in static),
            name=mapsio.name_of(doc),
            description=description if isinstance(description, str) else None,
        )
    except InputError as exc:
        speeds = "angular_speeds_deg" if "angular_speeds_deg" in robot else "angular_speeds"
        where = {"footprint": "robot/footprint", "forward_speed": "robot/forward_speed",
                 "angular_speeds": f"robot/{speeds}", "duration": "robot/duration",
                 "step_cost": "robot/step_cost"}
        head, _, tail = exc.where.partition("/")
        if head == "region" and tail in ("0", "1", "2", "3"):
            tail = ("x_min", "y_min", "x_max", "y_max")[int(tail)]
        mapped = where.get(head, head) + (f"/{tail}" if tail else "")
        raise type(exc)(f"/{mapped}", exc.problem) from None


def _f(x: float) -> float | int:
    return int(x) if float(x).is_integer() and abs(x) < 2**53 else float(x)


def _obstacle_to_json(o: Obstacle) -> dict[str, Any]:
    od: dict[str, Any] = {"polygon": [[_f(x), _f(y)] for x, y in o.polygon],
                          "mean": [_f(v) for v in o.mean]}
    if all(o.cov[a][b] == 0 for a in range(3) for b in range(3) if a != b):
        od["cov_diag"] = [_f(o.cov[a][a]) for a in range(3)]
    else:
        od["cov"] = [[_f(v) for v in row] for row in o.cov]
    return od


def scene_to_json(scene: Scene) -> dict[str, Any]:
    """The ``muexact-scene/1`` document of a scene (floats written so they read back exactly).

    Parameters
    ----------
    scene
        The scene to write (its ``p_max``, if it has one, written exactly).

    >>> scene_to_json(builtin_scene("BL"))["goal_box"]
    {'x': [4.5, 5.5], 'y': [8, 9]}
    """
    x0, y0, x1, y1 = scene.region
    maps = mapsio.write_maps(scene.maps, _obstacle_to_json)
    doc: dict[str, Any] = {"format": FORMAT}
    if scene.name is not None:
        doc["name"] = scene.name
    if scene.description is not None:
        doc["description"] = scene.description
    doc.update({
        "region": {"x_min": _f(x0), "y_min": _f(y0), "x_max": _f(x1), "y_max": _f(y1)},
        "static": [[[_f(x), _f(y)] for x, y in p] for p in scene.static],
        "robot": {"footprint": [[_f(x), _f(y)] for x, y in scene.footprint],
                  "forward_speed": _f(scene.forward_speed),
                  "angular_speeds": [_f(w) for w in scene.angular_speeds],
                  "duration": _f(scene.duration),
                  "step_cost": _f(scene.step_cost)},
        "start": [_f(v) for v in scene.start],
        "goal_box": {"x": [_f(v) for v in scene.goal_box[0]],
                     "y": [_f(v) for v in scene.goal_box[1]]},
        "maps": maps,
    })
    if scene.p_max is not None:
        doc["p_max"] = mapsio.write_probability(scene.p_max)
    return doc


def dump_scene(scene: Scene, path: str | os.PathLike[str] | None = None) -> str:
    """Serialise a scene to ``muexact-scene/1`` text; write it to ``path`` if given.

    Parameters
    ----------
    scene
        The scene to write.
    path
        Where to write the text (atomically, :func:`muexact.jsonio.write_text`); ``None``
        only returns it.
    """
    text = json.dumps(scene_to_json(scene), indent=1) + "\n"
    if path is not None:
        jsonio.write_text(path, text)
    return text


def loads_scene(text: str) -> Scene:
    """Parse ``muexact-scene/1`` JSON text."""
    return parse_scene(jsonio.loads(text))


def _paper() -> Any:
    text = resources.files("muexact.planning").joinpath("data/paper_scenarios.json").read_text(
        encoding="utf-8")
    return jsonio.loads(text, what="paper_scenarios.json")


def _paper_doc(name: str) -> dict[str, Any]:
    """The ``muexact-scene/1`` document of one of the paper's problems (from the shipped copy)."""
    paper = _paper()
    prob = paper["problems"][name]
    robot = paper["robot"]
    maps = []
    for m in prob["maps"]:
        scen = []
        for s in m["scenarios"]:
            scen.append({"p": s["p"], "obstacles": [
                {"polygon": o["polygon_local"], "mean": o["mean"], "cov_diag": o["cov_diag"]}
                for o in s["obstacles"]]})
        maps.append({"scenarios": scen})
    return {
        "format": FORMAT,
        "name": name,
        "description": prob.get("description"),
        "region": paper["region"],
        "static": [],
        "robot": {"footprint": robot["footprint_local"],
                  "forward_speed": robot["forward_speed"],
                  "angular_speeds_deg": robot["angular_speeds_deg"],
                  "duration": robot["primitive_duration"],
                  "step_cost": robot["primitive_cost"]},
        "start": prob["start"],
        "goal_box": {"x": prob["goal_box"]["x"], "y": prob["goal_box"]["y"]},
        "maps": maps,
    }


@functools.cache
def _builtin(name: str) -> Scene:
    return parse_scene(_paper_doc(name))


def builtin_scene(name: str, p_max: Fraction | int | str | None = None) -> Scene:
    """One of the paper's problems by name (``MG-HU``, ``MG-SU``, ``HG-HU``, ``BL``).

    Parameters
    ----------
    name
        The problem's name, in any case.
    p_max
        An exact collision bound (``Fraction(1, 10)``, ``"0.1"``) attached to the scene if given.

    >>> s = builtin_scene("MG-HU")
    >>> s.start, len(s.maps), [str(sc.p) for sc in s.maps[1].scenarios]
    ((8.0, 0.3, 3.141592653589793), 2, ['3/10', '7/10'])
    """
    key = name.upper() if isinstance(name, str) else name
    if key not in BUILTIN:
        raise InputError("problem", f"unknown built-in problem {name!r} (one of "
                                    f"{', '.join(BUILTIN)})")
    scene = _builtin(key)
    if p_max is not None:
        import dataclasses

        # an int (or a bool, refused) goes to the Scene as given: it checks the range and type
        exact: Any = (p_max if isinstance(p_max, (int, Fraction))
                      else jsonio.fraction(p_max, "p_max"))
        scene = dataclasses.replace(scene, p_max=exact)  # the Scene checks the range
    return scene


def load_scene(path_or_name: str | os.PathLike[str]) -> Scene:
    """A built-in problem by name, or a ``muexact-scene/1`` file (errors name file and field).

    Parameters
    ----------
    path_or_name
        A built-in problem's name (``MG-HU``, ``MG-SU``, ``HG-HU``, ``BL``, any case) or the path
        of a scene file.

    >>> load_scene("HG-HU").name
    'HG-HU'
    """
    if isinstance(path_or_name, str) and path_or_name.upper() in BUILTIN:
        return builtin_scene(path_or_name)
    if not os.path.exists(path_or_name):
        raise InputError(str(path_or_name), f"no such file, nor a built-in problem "
                                            f"({', '.join(BUILTIN)})")
    return mapsio.load(path_or_name, parse_scene)
