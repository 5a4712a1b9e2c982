"""The grid model, the muexact-grid/1 format and the checker (library side)."""

from __future__ import annotations

import copy
import json
from fractions import Fraction as F
from typing import Any

import jsonschema
import pytest

from muexact import (
    InputError,
    Solution,
    check_solution,
    evaluate_path,
    grid_to_json,
    load_grid,
    p_coll,
    parse_grid,
)
from muexact.errors import FormatError, PathError
from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import loads_grid
from muexact.schemas import load_schema

BASE: dict[str, Any] = {
    "format": "muexact-grid/1",
    "width": 7, "height": 5,
    "static": [[3, 0], [3, 2], [3, 4]],
    "footprint": [[0, 0]],
    "start": [0, 0],
    "goal": [[6, 4]],
    "maps": [
        {"scenarios": [{"p": "1/10", "obstacles": [[[3, 3]]]}, {"p": 0.9, "obstacles": []}]},
        {"scenarios": [{"p": "0.5", "obstacles": [[[3, 1]]]},
                       {"p": "1/2", "obstacles": [[[5, 3]]]}]},
    ],
    "p_max": "1/4",
}


def doc(**changes: Any) -> dict[str, Any]:
    d = copy.deepcopy(BASE)
    d.update(changes)
    return d


def test_parse_exact_probabilities() -> None:
    prob = loads_grid(json.dumps(BASE))
    assert prob.maps[0].scenarios[1].p == F(9, 10)
    assert prob.maps[1].scenarios[0].p == F(1, 2)
    assert prob.p_max == F(1, 4)
    # 0.15 as a JSON number is exactly 3/20, never a float
    d = doc(p_max=0.15)
    assert loads_grid(json.dumps(d)).p_max == F(3, 20)


def test_roundtrip_and_schema() -> None:
    prob = loads_grid(json.dumps(BASE))
    out = grid_to_json(prob)
    assert out["p_max"] == "1/4"
    assert out["maps"][0]["scenarios"][1]["p"] == "9/10"
    assert parse_grid(json.loads(json.dumps(out))) == prob
    schema = load_schema("muexact-grid-1")
    jsonschema.validate(out, schema)
    jsonschema.validate(BASE, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc(format="other"), schema)


def test_extra_fields_kept() -> None:
    prob = parse_grid(doc(name="x", metadata={"k": [1, 2]}))
    out = grid_to_json(prob)
    assert out["name"] == "x" and out["metadata"] == {"k": [1, 2]}


def test_demo_path_exact() -> None:
    prob = demo_grid()
    ev = evaluate_path(prob, demo_path())
    assert ev.legal and ev.cost == 10
    assert ev.p_coll == F(1, 10)
    assert ev.hit_scenarios == frozenset({(0, 0)})
    # the lower door: 1/2 through map 1
    lower = [(0, 0), (1, 0), (2, 0), (2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (6, 2), (6, 3),
             (6, 4)]
    assert p_coll(prob, lower) == F(1, 2)
    # upper door then straight through (5, 3): 1 - 9/10 * 1/2
    risky = [(0, 0), (0, 1), (0, 2), (0, 3), (1, 3), (2, 3), (3, 3), (4, 3), (5, 3), (6, 3),
             (6, 4)]
    assert p_coll(prob, risky) == F(11, 20)


def test_multi_cell_footprint() -> None:
    d = doc(width=4, height=2, static=[], footprint=[[0, 0], [1, 0]], start=[0, 0],
            goal=[[2, 1]],
            maps=[{"scenarios": [{"p": "1/3", "obstacles": [[[3, 0]]]},
                                 {"p": "2/3", "obstacles": [[[1, 1]]]}]}])
    prob = parse_grid(d)
    assert not prob.is_legal((3, 0))  # the second cell would leave the grid
    ev = evaluate_path(prob, [[0, 0], [1, 0], [2, 0], [2, 1]])
    assert ev.legal and ev.p_coll == F(1, 3)  # (3, 0) covered at anchor (2, 0)
    ev2 = evaluate_path(prob, [[0, 0], [0, 1], [1, 1], [2, 1]])
    assert ev2.legal and ev2.p_coll == F(2, 3)


def test_zero_move_path_and_revisits() -> None:
    prob = parse_grid(doc(goal=[[0, 0], [6, 4]]))
    ev = evaluate_path(prob, [[0, 0]])
    assert ev.legal and ev.cost == 0 and ev.p_coll == 0
    ev = evaluate_path(prob, [[0, 0], [1, 0], [0, 0]])
    assert ev.legal and ev.cost == 2


@pytest.mark.parametrize(
    "path, reason",
    [
        ([], "empty"),
        ([[1, 0], [0, 0]], "starts at"),
        ([[0, 0], [1, 1]], "4-neighbour"),
        ([[0, 0], [1, 0], [2, 0], [3, 0]], "not legal"),
        ([[0, 0], [-1, 0]], "not legal"),
        ([[0, 0], [1, 0]], "not a goal"),
        ([[0, 0], [0.5, 0]], "not an [x, y] cell"),
    ],
)
def test_illegal_paths(path: list[list[int]], reason: str) -> None:
    prob = demo_grid()
    ev = evaluate_path(prob, path)
    assert not ev.legal and reason in (ev.reason or "")
    with pytest.raises(PathError):
        p_coll(prob, path)


def _check(sol: Solution) -> tuple[bool, dict[str, bool]]:
    rep = check_solution(demo_grid(), sol)
    return rep.valid, {c.claim: c.holds for c in rep.claims}


def test_checker_claims() -> None:
    path = tuple(demo_path())
    ok, claims = _check(Solution("feasible", path=path, p_coll=F(1, 10), cost=10))
    assert ok and all(claims.values())
    ok, claims = _check(Solution("feasible", path=path, p_coll=F(1, 11)))
    assert not ok and claims["stated p_coll equals the recomputed one"] is False
    ok, claims = _check(Solution("feasible", path=path, cost=9))
    assert not ok and claims["stated cost equals the recomputed one"] is False
    lower = ((0, 0), (1, 0), (2, 0), (2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (6, 2), (6, 3), (6, 4))
    ok, claims = _check(Solution("feasible", path=lower))
    assert not ok and claims["p_coll <= p_max"] is False
    # min-risk: p_max plays no part
    ok, _ = _check(Solution("feasible", objective="min-risk", path=lower))
    assert ok
    ok, claims = _check(Solution("feasible", path=None))
    assert not ok
    ok, claims = _check(Solution("infeasible"))
    assert not ok and claims["infeasibility is certified"] is False
    rep = check_solution(demo_grid(), Solution("feasible", path=path, optimal=True,
                                               objective="min-cost"))
    assert rep.valid and any("not certified" in n for n in rep.notes)
    ok, _ = _check(Solution("unknown", path=path))
    assert ok


def test_p_max_edges() -> None:
    path = demo_path()
    zero = parse_grid(doc(p_max="0"))
    assert not check_solution(zero, Solution("feasible", path=tuple(path))).valid
    one = parse_grid(doc(p_max=1))
    lower = ((0, 0), (1, 0), (2, 0), (2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (6, 2), (6, 3), (6, 4))
    assert check_solution(one, Solution("feasible", path=lower)).valid


BAD = [
    (doc(format="muexact-grid/2"), "/format", "expected"),
    (doc(width=0), "/width", "at least 1"),
    (doc(width=7.0), "/width", "integer"),
    (doc(width=True), "/width", "integer"),
    (doc(width=2_000_000), "/width", "limit"),
    (doc(width=100_000, height=1000), "/width", "limit"),
    (doc(start=[0.0, 0]), "/start/0", "integer"),
    (doc(start=[3, 0]), "/start", "not a legal placement"),
    (doc(start=[0]), "/start", "[x, y]"),
    (doc(goal=[]), "/goal", "empty"),
    (doc(goal=[[3, 0]]), "/goal/0", "not a legal placement"),
    (doc(goal=[[6, 4], [6, 4]]), "/goal/1", "twice"),
    (doc(footprint=[]), "/footprint", "empty"),
    (doc(footprint=[[0, 0], [0, 0]]), "/footprint/1", "twice"),
    (doc(static=[[7, 0]]), "/static/0", "outside"),
    (doc(static=[[1, 1], [1, 1]]), "/static/1", "twice"),
    (doc(p_max="5/4"), "/p_max", "above 1"),
    (doc(p_max=-0.1), "/p_max", "negative"),
    (doc(p_max="abc"), "/p_max", "not a number"),
    (doc(p_max=None), "/p_max", "expected a number"),
    (doc(maps=[{"scenarios": [{"p": "1/2"}, {"p": "1/3"}]}]), "/maps/0/scenarios", "not exactly 1"),
    (doc(maps=[{"scenarios": [{"p": "-1/2"}, {"p": "3/2"}]}]), "/maps/0/scenarios/0/p", "negative"),
    (doc(maps=[{"scenarios": [{"p": [1]}]}]), "/maps/0/scenarios/0/p", "expected a number"),
    (doc(maps=[{"scenarios": []}]), "/maps/0/scenarios", "at least one"),
    (doc(maps=[{"scenarios": [{"p": 1, "obstacles": [[[9, 9]]]}]}]),
     "/maps/0/scenarios/0/obstacles/0/0", "outside"),
    (doc(maps=[{"scenarios": [{"p": 1, "obstacles": [[[1, 1], [1, 1]]]}]}]),
     "/maps/0/scenarios/0/obstacles/0/1", "twice"),
    (doc(maps=[{"scenarios": [{"p": 1, "obstacles": [[]]}]}]),
     "/maps/0/scenarios/0/obstacles/0", "at least one cell"),
    (doc(maps=[{"scenarios": [{"obstacles": []}]}]), "/maps/0/scenarios/0/p", "missing"),
    (doc(maps={}), "/maps", "array"),
]


@pytest.mark.parametrize("bad, where, words", BAD)
def test_bad_input_names_the_field(bad: dict[str, Any], where: str, words: str) -> None:
    with pytest.raises(InputError) as info:
        parse_grid(bad)
    assert info.value.where == where
    assert words in info.value.problem


def test_bad_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match="no such file"):
        load_grid(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": ')
    with pytest.raises(FormatError, match="not valid JSON"):
        load_grid(broken)
    nan = tmp_path / "nan.json"
    nan.write_text(json.dumps(BASE).replace('"1/4"', "NaN"))
    with pytest.raises(FormatError, match="NaN"):
        load_grid(nan)
    pointer = tmp_path / "p.json"
    pointer.write_text(json.dumps(doc(p_max="2")))
    with pytest.raises(InputError, match=r"p\.json: /p_max: probability 2 is above 1"):
        load_grid(pointer)


def test_obstacles_on_static_and_shared_cells() -> None:
    d = doc(maps=[{"scenarios": [{"p": "1/2", "obstacles": [[[3, 0]], [[1, 0]]]},
                                 {"p": "1/2", "obstacles": [[[1, 0]]]}]}])
    prob = parse_grid(d)
    ev = evaluate_path(prob, [[0, 0], [1, 0], [2, 0], [2, 1], [3, 1], [4, 1], [5, 1], [6, 1],
                              [6, 2], [6, 3], [6, 4]])
    assert ev.p_coll == 1


def test_problem_does_not_share_nested_metadata() -> None:
    meta = {"k": [1, 2]}
    prob = parse_grid(doc(metadata=meta))
    meta["k"].append(3)
    out = grid_to_json(prob)
    assert prob.extra["metadata"] == {"k": [1, 2]}
    out["metadata"]["k"].append(4)
    assert grid_to_json(prob)["metadata"] == {"k": [1, 2]}


def test_p_coll_of_hits_against_every_joint_scenario() -> None:
    """``p_coll_of_hits`` (only the maps it touches) equals the mass of the joint outcomes
    (one scenario per map) that draw a hit scenario, summed outright; names that are not
    scenarios of the problem count for nothing."""
    import itertools

    maps = [{"scenarios": [{"p": p, "obstacles": []} for p in ps]}
            for ps in (["1/10", "9/10"], ["1/2", "1/3", "1/6"], ["1"], ["2/7", "5/7"])]
    problem = parse_grid(doc(maps=maps))
    names = [(i, j) for i, m in enumerate(problem.maps) for j in range(len(m.scenarios))]
    for r in range(len(names) + 1):
        for hits in itertools.combinations([*names, (9, 0), (-1, 0), (0, 5)], r):
            if r > 4 and hash(hits) % 7:
                continue  # a sample of the larger sets keeps the test fast
            expected = F(0)
            for outcome in itertools.product(*(range(len(m.scenarios)) for m in problem.maps)):
                if any((i, j) in hits for i, j in enumerate(outcome)):
                    mass = F(1)
                    for i, j in enumerate(outcome):
                        mass *= problem.maps[i].scenarios[j].p
                    expected += mass
            got = problem.p_coll_of_hits(hits)
            assert got == expected and isinstance(got, F), hits


def test_copy_json_equals_deepcopy_and_shares_nothing_mutable() -> None:
    """The fast copy of a problem's extra data: equal to ``copy.deepcopy``, no list or dict in
    common with the original; a cycle (not JSON) still copies, by deepcopy."""
    from muexact.exact.grid import copy_json

    data: dict[str, Any] = {"a": [1, [2, {"b": (3, [4])}]], "p": F(1, 3), "n": None}
    out = copy_json(data)
    assert out == copy.deepcopy(data)

    def mutables(x: Any) -> list[int]:
        if isinstance(x, dict):
            return [id(x), *(i for v in x.values() for i in mutables(v))]
        if isinstance(x, (list, tuple)):
            return [id(x)] * isinstance(x, list) + [i for v in x for i in mutables(v)]
        return []
    assert not set(mutables(out)) & set(mutables(data))
    loop: dict[str, Any] = {}
    loop["me"] = loop
    again = copy_json(loop)
    assert again is not loop and again["me"] is again
