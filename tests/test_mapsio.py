"""The shared map codec, and the rule that the model classes check and the readers translate.

The same mistake made through the library API and through a file must be refused by the same
rule; a file's error names the field by its JSON path, in the file's own order.
"""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction
from typing import Any

import pytest

from muexact import mapsio
from muexact.errors import FormatError, InputError
from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.gridio import grid_to_json, parse_grid
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.scenes.sceneio import builtin_scene, parse_scene, scene_to_json

GRID: dict[str, Any] = {"format": "muexact-grid/1", "width": 4, "height": 2, "start": [0, 0],
                        "goal": [[3, 0]], "p_max": "1/2"}
SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
BOWTIE = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]


def _grid_with(obstacle_cells: list[list[int]]) -> dict[str, Any]:
    return {**GRID, "maps": [{"scenarios": [{"p": 1, "obstacles": [obstacle_cells]}]}]}


def _where(call: Any, *args: Any, **kwargs: Any) -> str:
    with pytest.raises(InputError) as info:
        call(*args, **kwargs)
    return info.value.where


def test_an_outside_obstacle_cell_is_named_by_its_place_in_the_file() -> None:
    # the model keeps an obstacle's cells as a set; the reader names the listed position
    assert _where(parse_grid, _grid_with([[0, 1], [1, 1], [4, 0]])) \
        == "/maps/0/scenarios/0/obstacles/0/2"
    assert _where(parse_grid, _grid_with([[2, 1], [2, 1]])) == "/maps/0/scenarios/0/obstacles/0/1"


def test_the_library_and_the_file_refuse_the_same_grid() -> None:
    wall = Map((Scenario(Fraction(1), (GridObstacle({(5, 0)}),)),))
    assert _where(GridProblem, width=4, height=2, start=(0, 0), goal=((3, 0),), maps=(wall,)) \
        == "/maps/0/scenarios/0/obstacles/0"
    assert _where(GridProblem, width=4, height=2, start=(0, 0), goal=((3, 0),),
                  static=[(1, 1), (9, 0)]) == "/static/1"
    assert _where(parse_grid, {**GRID, "static": [[1, 1], [9, 0]]}) == "/static/1"
    assert _where(GridProblem, width=4, height=2, start=(0, 0), goal=((3, 0), (3, 0))) \
        == "/goal/1"
    assert _where(GridObstacle, [(1, 0), (1, 0)]) == "cells/1"


def test_the_library_and_the_file_refuse_the_same_obstacle() -> None:
    # a self-intersecting polygon was refused only inside a Scene; now by Obstacle itself
    assert _where(Obstacle, BOWTIE, (0.0, 0.0, 0.0)) == "polygon"
    doc = scene_to_json(builtin_scene("BL"))
    doc["maps"] = [{"scenarios": [{"p": 1, "obstacles": [
        {"polygon": [list(p) for p in BOWTIE], "mean": [5, 5, 0]}]}]}]
    assert _where(parse_scene, doc) == "/maps/0/scenarios/0/obstacles/0/polygon"
    # bounds come before the covariance arithmetic, so a huge entry is refused, not overflowed
    huge = ((1e200, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert _where(Obstacle, SQUARE, (0.0, 0.0, 0.0), huge) == "cov/0/0"
    assert _where(Obstacle.with_diagonal, SQUARE, (0.0, 0.0, 0.0), (1.0, -1.0, 0.0)) \
        == "cov_diag/1"


def test_names_and_probabilities_round_trip_in_both_formats() -> None:
    scen = (Scenario(Fraction(1, 3), (GridObstacle({(1, 1)}),), name="door shut"),
            Scenario(Fraction(2, 3), name="door open"))
    problem = GridProblem(width=4, height=2, start=(0, 0), goal=((3, 0),),
                          maps=(Map(scen, name="door"),), p_max=Fraction(1, 7))
    doc = json.loads(json.dumps(grid_to_json(problem)))
    assert doc["maps"] == [{"name": "door", "scenarios": [
        {"p": "1/3", "obstacles": [[[1, 1]]], "name": "door shut"},
        {"p": "2/3", "obstacles": [], "name": "door open"}]}]
    assert parse_grid(doc) == problem
    bl = builtin_scene("BL", p_max="0.05")
    named = Map(tuple(Scenario(s.p, s.obstacles, name=f"s{j}")
                      for j, s in enumerate(bl.maps[0].scenarios)), name="m")
    scene = dataclasses.replace(bl, maps=(named,))
    scene_doc = json.loads(json.dumps(scene_to_json(scene)))
    assert scene_doc["p_max"] == "1/20"
    assert scene_doc["maps"][0]["name"] == "m"
    assert [s["name"] for s in scene_doc["maps"][0]["scenarios"]] == \
        [f"s{j}" for j in range(len(named.scenarios))]
    assert parse_scene(scene_doc) == scene


def test_within_keeps_the_error_type_and_renames() -> None:
    def bad() -> None:
        raise FormatError("cells/2", "x")

    with pytest.raises(FormatError) as info:
        mapsio.within("/a/0", bad, rename={"cells": ""})
    assert info.value.where == "/a/0/2"
    with pytest.raises(InputError) as info2:
        mapsio.within("/maps/3", Map, (Scenario(Fraction(1, 2)),))
    assert (info2.value.where, info2.value.problem) == \
        ("/maps/3/scenarios", "probabilities sum to 1/2, not exactly 1")
