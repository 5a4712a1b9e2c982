"""Every JSON field of every format, given a value of each JSON type: the reader accepts it or
raises our InputError naming a field (issue 21, item 1). The oracle is the type of what escapes
the reader, nothing else: a TypeError, KeyError or AttributeError is the bug this guards against.

Formats: ``muexact-grid/1`` (also as a reduced instance, decoded), solutions with their
certificates (read and checked), ``muexact-scene/1`` (also as a reduced scene), ``muexact-poses/1``
and the suite's ``answers.json``. Hypothesis picks the field (a path into a valid document) and
the type; the exhaustive sweep over every field and type is the slow test at the end.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from fuzzing_ii import field_paths, replaced
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact import jsonio
from muexact.errors import InputError

#: one value of each JSON type (a decimal literal is what the reader gives for ``0.5``)
JSON_TYPES: list[Any] = [None, True, False, 7, -1, jsonio.JsonDecimal("0.5"), "x", "", [], {},
                         [1], [[0, 0]], {"a": 1}]


def _paths(doc: Any) -> list[tuple[Any, ...]]:
    """Every path into ``doc`` (object keys; the first four items of each array), root too."""
    return field_paths(doc, items=4)


def _json(doc: Any) -> Any:
    """A document as the reader sees it (decimal numbers as JsonDecimal)."""
    return jsonio.loads(jsonio.dumps(doc))


def _documents(tmp: Path) -> dict[str, tuple[Any, Callable[[Any], object]]]:
    """format name -> (a valid document, the reader that takes it)."""
    from muexact.exact.check import check_solution
    from muexact.exact.examples import demo_grid
    from muexact.exact.gridio import grid_to_json, parse_grid
    from muexact.exact.solution import parse_solution
    from muexact.exact.solvers import solve
    from muexact.oracle.suite import load_suite
    from muexact.planning.scenes.posesio import parse_poses
    from muexact.planning.scenes.sceneio import parse_scene
    from reductions import CNF, reduce_cnf
    from reductions.sat_to_grid import decode_path, reduction_info
    from reductions.sat_to_scene import reduce_cnf_to_scene, scene_reduction

    demo = demo_grid()
    unsat = reduce_cnf(CNF(1, ((1,), (-1,))), name="unsat")
    reduced = reduce_cnf(CNF(2, ((1, -2), (-1, 2))), name="small")
    feasible = solve(demo, "min-risk", "sat").to_json()
    infeasible = solve(unsat, "feasible", "sat").to_json()
    assert infeasible["status"] == "infeasible" and "certificate" in infeasible
    witness = solve(reduced, "feasible", "sat")

    def check_on(problem: Any) -> Callable[[Any], object]:
        return lambda doc: check_solution(problem, parse_solution(doc))

    def decode(doc: Any) -> object:
        problem = parse_grid(doc)
        reduction_info(problem)
        return decode_path(problem, witness.path or ())

    (tmp / "i.json").write_text(jsonio.dumps(grid_to_json(demo)))
    answers = {"format": "muexact-suite/1", "instances": [
        {"name": "i", "file": "i.json", "kind": "random", "p_max": "1/5", "feasible": True,
         "min_cost": 8, "min_risk": "1/10", "solutions": {"min-cost": "i.min-cost.json"}}]}

    def suite(doc: Any) -> object:
        (tmp / "answers.json").write_text(jsonio.dumps(doc))
        return load_suite(tmp)

    poses = {"format": "muexact-poses/1", "scene": "scene.json",
             "poses": [[3.0, 0.2, 1.5], [3.0, 0.6, 1.5]], "solved": True, "interrupted": False,
             "planner": "hybrid-astar", "test": "sprt", "p_max": "1/4", "seed": 1,
             "mode": "endpoints", "cost": 0.48}
    import fuzzing

    return {
        "grid": (grid_to_json(demo), parse_grid),
        "reduced-grid": (grid_to_json(reduced), decode),
        "solution": (feasible, check_on(demo)),
        "certificate": (infeasible, check_on(unsat)),
        "scene": (fuzzing.TWO_BOXES, parse_scene),
        "reduced-scene": (reduce_cnf_to_scene(CNF(1, ((1,),))).document(), scene_reduction),
        "poses": (poses, parse_poses),
        "suite": (answers, suite),
    }


@pytest.fixture(scope="module")
def documents(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Any, Any]]:
    return {k: (_json(doc), read)
            for k, (doc, read) in _documents(tmp_path_factory.mktemp("docs")).items()}


def _accepts_or_refuses(read: Callable[[Any], object], doc: Any) -> None:
    try:
        read(doc)
    except InputError as exc:
        assert str(exc) and "\n" not in str(exc)


FORMATS = ("grid", "reduced-grid", "solution", "certificate", "scene", "reduced-scene", "poses",
           "suite")


def test_every_seed_document_is_valid(documents: dict[str, tuple[Any, Any]]) -> None:
    """The unchanged documents are accepted: else the properties would test refusal only."""
    for name in FORMATS:
        doc, read = documents[name]
        read(doc)


@pytest.mark.parametrize("name", FORMATS)
@settings(max_examples=60, deadline=None, database=None)
@given(data=st.data())
def test_any_field_of_any_type_is_accepted_or_refused_in_one_line(
        documents: dict[str, tuple[Any, Any]], name: str, data: st.DataObject) -> None:
    doc, read = documents[name]
    path = data.draw(st.sampled_from(_paths(doc)), label="field")
    value = data.draw(st.sampled_from(JSON_TYPES), label="value")
    _accepts_or_refuses(read, replaced(doc, path, value))


def test_a_certificate_clause_kind_of_the_wrong_type_is_refused(
        documents: dict[str, tuple[Any, Any]]) -> None:
    """The campaign's case: ``kind`` a list or an object (unhashable) is a failed claim, named."""
    doc, read = documents["certificate"]
    for value in ([], ["risk"], {"risk": 1}, 1, None):
        bad = replaced(doc, ("certificate", "clauses", 0, "kind"), value)
        report = read(bad)
        failed = [c for c in report.claims if not c.holds]  # type: ignore[attr-defined]
        assert failed and "/certificate/clauses/0" in failed[0].detail, failed


def test_the_typed_accessors_name_the_field() -> None:
    for call in (lambda: jsonio.string(3, "/a"), lambda: jsonio.boolean("true", "/a"),
                 lambda: jsonio.choice({"x": 1}, "/a", ("x",)),
                 lambda: jsonio.choice(["x"], "/a", ("x",))):
        with pytest.raises(InputError, match="^/a: expected"):
            call()
    assert jsonio.choice("x", "/a", ("x", "y")) == "x" and jsonio.boolean(False, "/a") is False
    assert jsonio.fraction("1/3", "/a") == Fraction(1, 3)


@pytest.mark.slow
def test_every_field_of_every_format_with_every_type(
        documents: dict[str, tuple[Any, Any]]) -> None:
    """The exhaustive sweep: every path, every type, every format."""
    for name in FORMATS:
        doc, read = documents[name]
        for path in _paths(doc):
            for value in JSON_TYPES:
                _accepts_or_refuses(read, replaced(doc, path, value))

