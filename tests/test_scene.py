"""Scenes and the muexact-scene/1 format: the paper's problems, round trips, bad input."""

from __future__ import annotations

import copy
import json
import math
from fractions import Fraction
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from datapaths import PAPER_SCENARIOS

from muexact.errors import FormatError, InputError
from muexact.planning.scenes.scene import Scene, placed_polygon
from muexact.planning.scenes.sceneio import (
    BUILTIN,
    builtin_scene,
    dump_scene,
    load_scene,
    parse_scene,
    scene_to_json,
)
from muexact.schemas import load_schema


def doc(**changes: Any) -> dict[str, Any]:
    d = copy.deepcopy(scene_to_json(builtin_scene("MG-HU")))
    d.update(changes)
    return d


@pytest.mark.parametrize("name", BUILTIN)
def test_builtins_round_trip_and_match_the_schema(name: str, tmp_path: Path) -> None:
    scene = builtin_scene(name)
    d = scene_to_json(scene)
    jsonschema.validate(d, load_schema("muexact-scene-1"))
    assert parse_scene(d) == scene
    path = tmp_path / "s.json"
    dump_scene(scene, path)
    assert load_scene(path) == scene
    assert load_scene(name.lower()) is scene


def test_shipped_copy_matches_the_shared_settings() -> None:
    shipped = Path(__file__).parents[1] / "muexact/planning/data/paper_scenarios.json"
    assert json.loads(shipped.read_text()) == json.loads(PAPER_SCENARIOS.read_text())


def test_paper_conventions() -> None:
    mghu = builtin_scene("MG-HU")
    assert mghu.footprint_centroid == pytest.approx((0.314, 0.15))
    first = mghu.maps[0].scenarios[0].obstacles[0]
    assert placed_polygon(first.polygon, first.mean).bounds == pytest.approx((7, 2, 10, 5))
    assert [s.p for s in mghu.maps[1].scenarios] == [Fraction(3, 10), Fraction(7, 10)]
    assert mghu.goal_box == ((8.0, 9.0), (8.0, 9.0))
    bl = builtin_scene("BL")
    assert bl.maps[0].scenarios[0].p == Fraction(3, 20)
    assert bl.maps[0].scenarios[1].obstacles[0].cov[0][0] == 0.25
    assert bl.in_goal(4.5, 8.0) and not bl.in_goal(5.5, 8.5)
    assert len(bl.angular_speeds) == 9 and bl.step_cost == 0.48
    assert builtin_scene("BL", "0.25").p_max == Fraction(1, 4)


def test_angular_speeds_in_degrees_or_radians() -> None:
    d = doc()
    d["robot"] = dict(d["robot"])
    del d["robot"]["angular_speeds"]
    d["robot"]["angular_speeds_deg"] = [0, 90]
    assert parse_scene(d).angular_speeds == (0.0, math.pi / 2)
    d["robot"]["angular_speeds"] = [0.0]
    with pytest.raises(InputError, match="/robot/angular_speeds"):
        parse_scene(d)


def _bad(d: dict[str, Any], where: str) -> None:
    with pytest.raises(InputError) as exc:
        parse_scene(d)
    assert exc.value.where == where, str(exc.value)


def _obstacle(d: dict[str, Any]) -> dict[str, Any]:
    return d["maps"][0]["scenarios"][0]["obstacles"][0]


def test_bad_input_names_the_field() -> None:
    _bad(doc(format="muexact-grid/1"), "/format")
    _bad(doc(start=[5.0, 5.0]), "/start")
    _bad(doc(start=[-1.0, 5.0, 0.0]), "/start")  # leaves the region
    _bad(doc(start=[5.0, "x", 0.0]), "/start/1")
    _bad(doc(goal_box={"x": [9, 8], "y": [8, 9]}), "/goal_box/x")
    _bad(doc(goal_box={"x": [8, 9], "y": [3, 3]}), "/goal_box/y")
    _bad(doc(goal_box={"x": [11, 12], "y": [8, 9]}), "/goal_box")
    # inside the region, but the footprint (centroid offset (0.314, 0.15)) cannot fit there
    _bad(doc(goal_box={"x": [9.6, 10], "y": [8, 9]}), "/goal_box")
    assert parse_scene(doc(goal_box={"x": [9.5, 10], "y": [8, 9]})).goal_box[0] == (9.5, 10)
    _bad(doc(p_max="3/2"), "/p_max")
    _bad(doc(p_max=-0.1), "/p_max")
    _bad(doc(static=[[[7.5, 0], [9, 0], [9, 1], [7.5, 1]]]), "/start")  # start hits it
    _bad(doc(static=[[[1, 1], [2, 2], [1, 2], [2, 1]]]), "/static/0")  # self-intersecting
    _bad(doc(region={"x_min": 0, "y_min": 0, "x_max": 0, "y_max": 10}), "/region")
    d = doc()
    d["robot"]["footprint"] = [[0, 0], [1, 1], [2, 2]]
    _bad(d, "/robot/footprint")
    d = doc()
    d["robot"]["forward_speed"] = 0
    _bad(d, "/robot/forward_speed")
    d = doc()
    _obstacle(d)["polygon"] = [[0, 0], [1, 1], [1, 0], [0, 1]]
    _bad(d, "/maps/0/scenarios/0/obstacles/0/polygon")
    d = doc()
    _obstacle(d)["cov_diag"] = [0.1, -0.1, 0.0]
    _bad(d, "/maps/0/scenarios/0/obstacles/0/cov_diag/1")
    d = doc()
    del _obstacle(d)["cov_diag"]
    _obstacle(d)["cov"] = [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]
    _bad(d, "/maps/0/scenarios/0/obstacles/0/cov")
    _obstacle(d)["cov"] = [[1, 2, 0], [2, 1, 0], [0, 0, 1]]  # symmetric, not PSD
    _bad(d, "/maps/0/scenarios/0/obstacles/0/cov")
    d = doc()
    _obstacle(d)["mean"] = [1e999, 0, 0]  # reads as infinity
    _bad(d, "/maps/0/scenarios/0/obstacles/0/mean/0")
    d = doc()
    d["maps"][1]["scenarios"][0]["p"] = "2/10"
    _bad(d, "/maps/1/scenarios")
    d = doc()
    del d["robot"]
    _bad(d, "/robot")


def test_non_finite_numbers_in_text_and_in_python() -> None:
    text = json.dumps(doc()).replace('"start": [8', '"start": [NaN')
    with pytest.raises(FormatError):
        from muexact.planning.scenes.sceneio import loads_scene

        loads_scene(text)
    base = builtin_scene("BL")
    with pytest.raises(InputError) as exc:
        Scene(region=base.region, footprint=base.footprint, forward_speed=0.8,
              angular_speeds=(0.0, math.nan), duration=0.6, step_cost=0.48, start=base.start,
              goal_box=base.goal_box)
    assert exc.value.where == "angular_speeds/1"
    with pytest.raises(InputError, match="p_max"):
        Scene(region=base.region, footprint=base.footprint, forward_speed=0.8,
              angular_speeds=(0.0,), duration=0.6, step_cost=0.48, start=base.start,
              goal_box=base.goal_box, p_max=0.1)  # type: ignore[arg-type]  # a float


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc(p_max="2")))
    with pytest.raises(InputError, match=r"bad\.json: /p_max"):
        load_scene(path)
    with pytest.raises(InputError, match="no such file"):
        load_scene(tmp_path / "missing.json")
    with pytest.raises(InputError, match="unknown built-in"):
        builtin_scene("XX")


def test_the_documented_example_parses() -> None:
    import re

    from muexact.planning.scenes.sceneio import loads_scene

    text = (Path(__file__).parents[1] / "docs/formats.md").read_text()
    section = text[text.index("## `muexact-scene/1`"):]
    block = re.search(r"```json\n(.*?)```", section, re.S)
    assert block is not None
    jsonschema.validate(json.loads(block.group(1)), load_schema("muexact-scene-1"))
    scene = loads_scene(block.group(1))
    assert scene.p_max == Fraction(1, 10) and scene.maps[0].name == "camera"


@pytest.mark.parametrize(("change", "where"), [
    # issue 9 item 7: a sliver, absurd kinematics, far coordinates, a 400-digit integer
    (lambda d: _obstacle(d).__setitem__("polygon", [[0, 0], [1, 0], [0.5, 1e-14]]),
     "/maps/0/scenarios/0/obstacles/0/polygon"),
    (lambda d: d["static"].append([[0, 9], [3, 9], [1.5, 9 + 1e-12]]), "/static/0"),
    (lambda d: d["robot"].__setitem__("duration", 1e300), "/robot/duration"),
    (lambda d: d["robot"].__setitem__("duration", 1e308), "/robot/duration"),
    (lambda d: d["robot"].__setitem__("forward_speed", 1e300), "/robot/forward_speed"),
    (lambda d: d["robot"].__setitem__("forward_speed", 10**400), "/robot/forward_speed"),
    (lambda d: d["robot"].__setitem__("step_cost", 1e308), "/robot/step_cost"),
    (lambda d: d["robot"].__setitem__("angular_speeds", [0, 1e308]), "/robot/angular_speeds/1"),
    (lambda d: (d["robot"].pop("angular_speeds"),
                d["robot"].__setitem__("angular_speeds_deg", [0, 1e300])),
     "/robot/angular_speeds_deg/1"),
    (lambda d: d.__setitem__("region", {"x_min": -1e300, "y_min": 0, "x_max": 10, "y_max": 10}),
     "/region/x_min"),
    (lambda d: d.__setitem__("start", [10**400, 0.3, 0]), "/start/0"),
    (lambda d: d.__setitem__("start", [8.0, 0.3, 1e7]), "/start/2"),
    (lambda d: d.__setitem__("goal_box", {"x": [8, 2e6], "y": [8, 9]}), "/goal_box/x/1"),
    (lambda d: _obstacle(d).__setitem__("mean", [1e300, 0, 0]),
     "/maps/0/scenarios/0/obstacles/0/mean/0"),
    (lambda d: _obstacle(d).__setitem__("cov_diag", [0.1, 1e300, 0]),
     "/maps/0/scenarios/0/obstacles/0/cov_diag/1"),
    (lambda d: (_obstacle(d).pop("cov_diag"),
                _obstacle(d).__setitem__("cov", [[1e300, 0, 0], [0, 1, 0], [0, 0, 1]])),
     "/maps/0/scenarios/0/obstacles/0/cov/0/0"),
    (lambda d: _obstacle(d).__setitem__("polygon", [[0, 0], [3e6, 0], [0, 1]]),
     "/maps/0/scenarios/0/obstacles/0/polygon/1/0"),
])
def test_extreme_numbers_are_refused_with_their_pointer(change: Any, where: str) -> None:
    d = doc()
    change(d)
    _bad(d, where)


def test_bounds_are_inclusive_and_thin_but_real_polygons_stay() -> None:
    # a wall 1 mm thick and 10 m long is far above the sliver bound (area / extent^2 = 1e-4)
    d = doc(static=[[[0, 9.5], [10, 9.5], [10, 9.501], [0, 9.501]]])
    assert len(parse_scene(d).static) == 1
    d = doc()
    d["robot"]["duration"] = 1e6
    d["robot"]["forward_speed"] = 1e6
    assert parse_scene(d).duration == 1e6  # at the bound: accepted (the sweep is checked later)


def test_the_package_exports_the_documented_scene_calls(tmp_path: Path) -> None:
    import muexact.planning as planning

    for name in planning.__all__:  # every lazy export resolves
        assert getattr(planning, name) is not None
    path = tmp_path / "s.json"
    text = planning.dump_scene(builtin_scene("BL"), path)  # as docs/formats.md names it
    assert path.read_text() == text and planning.load_scene(path) == builtin_scene("BL")
