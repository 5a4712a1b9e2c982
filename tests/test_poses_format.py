"""``muexact-poses/1``: the schema, the reader's checks, and certify using the file's mode."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from muexact import jsonio
from muexact.cli import main
from muexact.errors import FormatError, InputError
from muexact.planning.scenes.posesio import parse_poses, read_poses
from muexact.planning.scenes.sceneio import builtin_scene, dump_scene
from muexact.schemas import load_schema

SCHEMA = load_schema("muexact-poses-1")
FAST = ["--planner", "hybrid-astar", "--p-max", "0.1", "--seed", "2"]
GOOD = {"format": "muexact-poses/1", "scene": "MG-SU", "poses": [[3, 5, 0], [3.48, 5, 0]],
        "solved": True, "interrupted": False, "planner": "rrt", "test": "sprt",
        "p_max": "1/10", "seed": 0, "mode": "endpoints", "cost": 0.48}


@pytest.fixture(scope="module")
def endpoints_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A path planned in the endpoints mode on MG-SU and written with -o."""
    out = tmp_path_factory.mktemp("poses") / "p.json"
    assert main(["plan", "MG-SU", *FAST, "--mode", "endpoints", "-o", str(out)]) == 0
    return out


def test_plan_writes_a_document_the_schema_and_the_reader_accept(endpoints_path: Path) -> None:
    doc = json.loads(endpoints_path.read_text())
    jsonschema.validate(doc, SCHEMA)
    read = read_poses(endpoints_path)
    assert read.mode == "endpoints" and read.solved is True and read.interrupted is False
    assert [list(p) for p in read.poses] == doc["poses"] and len(read.poses) > 10


def test_certify_uses_the_mode_the_file_records(endpoints_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    args = ["certify", "MG-SU", str(endpoints_path), "--json", "--samples", "2000",
            "--mc-samples", "1000"]
    assert main(args) == 0
    out = capsys.readouterr()
    n = len(json.loads(endpoints_path.read_text())["poses"])
    doc = json.loads(out.out)
    assert doc["mode"] == "endpoints" and doc["checked_poses"] == n
    assert out.err == ""  # no note: the file names the scene certified on
    assert main([*args, "--mode", "endpoints"]) == 0  # agreeing with the file is fine
    capsys.readouterr()
    assert main([*args, "--mode", "swept"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--mode" in err and "endpoints" in err


def test_a_file_without_a_mode_is_certified_swept(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    from muexact.planning.scenes.primitives import apply_primitives

    s = builtin_scene("MG-HU")
    p0 = (3.0, 5.0, 0.0)
    f = tmp_path / "hand.json"
    f.write_text(json.dumps({"poses": [list(p0), apply_primitives(p0, s)[0].tolist()]}))
    assert main(["certify", "MG-HU", str(f), "--json", "--samples", "500",
                 "--mc-samples", "500"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["mode"] == "swept" and doc["checked_poses"] > 2


def test_no_spurious_scene_note_after_plan_on_a_scene_file(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]
                                                           ) -> None:
    scene = tmp_path / "mgsu.json"
    dump_scene(builtin_scene("MG-SU"), scene)
    out = tmp_path / "p.json"
    assert main(["plan", str(scene), *FAST, "--mode", "endpoints", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["scene"] == str(scene)
    capsys.readouterr()
    assert main(["certify", str(scene), str(out), "--samples", "500", "--mc-samples", "500"]) == 0
    assert capsys.readouterr().err == ""
    # a file naming another built-in problem still gets the note
    doc = json.loads(out.read_text())
    doc["scene"] = "BL"
    out.write_text(json.dumps(doc))
    assert main(["certify", str(scene), str(out), "--samples", "500", "--mc-samples", "500"]) == 0
    assert "note: the poses name scene 'BL'" in capsys.readouterr().err


def _set(path: str, value: Any) -> dict[str, Any]:
    d = copy.deepcopy(GOOD)
    *parents, last = path.split("/")
    node: Any = d
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return d


BAD = [
    ("format", "muexact-grid/1", "/format"),
    ("poses", {"x": 1}, "/poses"),
    ("poses/1", [1, 2], "/poses/1"),
    ("poses/1/2", "0", "/poses/1/2"),
    ("poses/1/0", True, "/poses/1/0"),
    ("poses/0/1", 1e300, "/poses/0/1"),  # beyond the scene bounds
    ("mode", "sideways", "/mode"),
    ("solved", "yes", "/solved"),
    ("interrupted", 1, "/interrupted"),
    ("seed", -1, "/seed"),
    ("seed", 1.5, "/seed"),
    ("p_max", 0.1, "/p_max"),  # a float is not the exact text the writer uses
    ("scene", 3, "/scene"),
    ("scene", 3.5, "/scene"),  # read as decimal text: still a number, not a string
    ("planner", ["rrt"], "/planner"),
    ("cost", "1", "/cost"),
]


@pytest.mark.parametrize(("path", "value", "where"), BAD, ids=[f"{p}={v!r}" for p, v, _ in BAD])
def test_schema_and_reader_refuse_the_same_documents(path: str, value: Any, where: str) -> None:
    doc = _set(path, value)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc, SCHEMA)
    with pytest.raises(InputError) as exc:
        parse_poses(jsonio.loads(json.dumps(doc)))  # as read from a file
    assert exc.value.where == where, str(exc.value)


def test_good_documents_pass_both() -> None:
    for doc in (GOOD, {"poses": []}, {"poses": [[0, 0, 0]], "cost": None},
                _set("p_max", "0.25"), _set("mode", "swept")):
        jsonschema.validate(doc, SCHEMA)
        parse_poses(jsonio.loads(json.dumps(doc)))


def test_reader_names_the_file_and_the_pointer(tmp_path: Path) -> None:
    f = tmp_path / "p.json"
    f.write_text(json.dumps(_set("format", "other")))
    with pytest.raises(FormatError, match=r"p\.json: /format"):
        read_poses(f)
    f.write_text('{"poses": [[0, 0, ' + "9" * 400 + "]]}")
    with pytest.raises(InputError,
                       match=r"p\.json: /poses/0/2: 9+\.\.\.( \(400 digits\))? is beyond"):
        read_poses(f)


def test_certify_refuses_extreme_poses_in_one_line(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "far.json"
    cases = [
        ({"poses": [[1, 1, 0], [1e300, 1, 0]]}, "/poses/1/0", "beyond the supported magnitude"),
        ({"poses": [[1, 1, 0], [10**400, 1, 0]]}, "/poses/1/0", "beyond the supported"),
        ({"poses": [[-9e5, 1, 0], [9e5, 1, 0]]}, "/poses/1", "the robot cannot drive"),
        ({"poses": [[-9e5, 1, 0], [9e5, 1, 0]]}, "/poses/1", "use the endpoints mode"),
        ({"poses": [], "solved": False}, "/poses", "found no path"),
    ]
    for doc, where, words in cases:
        f.write_text(json.dumps(doc))
        extra = ["--any-steps"] if words == "use the endpoints mode" else []
        assert main(["certify", "BL", str(f), *extra]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"far.json: {where}:" in err and words in err, err


def test_too_many_checked_poses_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    from muexact.planning.check import certify
    from muexact.planning.scenes.primitives import apply_primitives

    s = builtin_scene("MG-HU")
    path = [(3.0, 5.0, 0.0)]
    for _ in range(4):
        path.append(tuple(apply_primitives(path[-1], s)[0]))
    assert len(certify.checked_poses(s, path)) > 25
    monkeypatch.setattr(certify, "MAX_CHECKED_POSES", 25)
    with pytest.raises(InputError, match="more than 25 poses") as exc:
        certify.checked_poses(s, path)
    assert exc.value.where.startswith("poses/")


def test_the_documented_example_passes_the_schema_and_the_reader() -> None:
    import re

    text = (Path(__file__).parents[1] / "docs/formats.md").read_text()
    section = text[text.index("### `muexact-poses/1`"):]
    block = re.search(r"```json\n(.*?)```", section, re.S)
    assert block is not None
    doc = json.loads(block.group(1))
    jsonschema.validate(doc, SCHEMA)
    read = parse_poses(jsonio.loads(block.group(1)))
    assert read.mode == "endpoints" and len(read.poses) == 2
