"""``muexact plan``: exit codes, the JSON document, -o for muexact certify, --plot, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from muexact.cli import main
from muexact.planning.scenes.sceneio import builtin_scene, dump_scene

FAST = ["--mode", "endpoints", "--planner", "hybrid-astar"]


def test_solved_json_and_poses_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "poses.json"
    pic = tmp_path / "plan.png"
    rc = main(["plan", "MG-SU", "--p-max", "0.1", *FAST, "--seed", "2", "--json", "-o", str(out),
               "--plot", str(pic)])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("solved", "poses", "cost", "iterations", "checks", "time_s", "setup_s"):
        assert key in doc
    assert doc["solved"] is True and len(doc["poses"]) >= 17
    assert set(doc["p_coll"]) >= {"estimate", "lower", "upper", "confidence", "mc"}
    saved = json.loads(out.read_text())
    assert saved["format"] == "muexact-poses/1" and saved["scene"] == "MG-SU"
    assert saved["poses"] == doc["poses"]
    assert pic.stat().st_size > 10000
    # muexact certify reads the file
    assert main(["certify", "MG-SU", str(out), "--mode", "endpoints", "--json",
                 "--mc-samples", "2000"]) == 0
    cert = json.loads(capsys.readouterr().out)
    assert cert["lower"] <= cert["upper"] and cert["checked_poses"] == len(doc["poses"])


def test_not_solved_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["plan", "BL", "--p-max", "0.1", "--max-iterations", "200", *FAST])
    assert rc == 1
    assert "NOT solved" in capsys.readouterr().out


def test_options_reach_the_test(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["plan", "HG-HU", "--p-max", "0.25", *FAST, "--json", "--seed", "1"]
    assert main(args) == 0
    a = json.loads(capsys.readouterr().out)
    assert main([*args, "--max-samples", "120", "--alpha", "0.1"]) in (0, 1)
    b = json.loads(capsys.readouterr().out)
    assert (a["samples"], a["checks"]) != (b["samples"], b["checks"])


def test_scene_file_and_baseline(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "bl.json"
    dump_scene(builtin_scene("BL"), scene)
    assert main(["plan", str(scene), "--p-max", "0.25", *FAST, "--test", "all-real",
                 "--max-iterations", "300"]) == 1
    capsys.readouterr()
    # never overwrite the input
    before = scene.read_text()
    assert main(["plan", str(scene), "--p-max", "0.25", *FAST, "--test", "most-likely",
                 "-o", str(scene)]) == 2
    assert scene.read_text() == before
    assert "input" in capsys.readouterr().err


@pytest.mark.parametrize("args", [
    ["NO-SUCH-PROBLEM", "--p-max", "0.1"],
    ["BL", "--p-max", "1.5"],
    ["BL", "--p-max", "abc"],
    ["BL"],
    ["BL", "--p-max", "0.25", "--pool", "0"],
    ["BL", "--p-max", "0.25", "--max-iterations", "-3"],
    ["BL", "--p-max", "0.25", "--alpha", "0.9"],
    ["BL", "--p-max", "0.25", "--planner", "prm"],
    ["BL", "--p-max", "0.25", "--test", "bayes"],
    ["BL", "--p-max", "0.25", "--mode", "sideways"],
    ["BL", "--p-max", "0.25", "--plot", "out.gif"],
])
def test_bad_input_exits_2(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:  # argparse errors exit 2 by SystemExit
        raise SystemExit(main(["plan", *args, "--max-iterations", "50"]
                              if "--max-iterations" not in args else ["plan", *args]))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_bad_scene_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["plan", str(bad), "--p-max", "0.1"]) == 2
    doc = json.loads(json.dumps({"format": "muexact-scene/1"}))
    bad.write_text(json.dumps(doc))
    assert main(["plan", str(bad), "--p-max", "0.1"]) == 2
    assert main(["plan", "BL", "--p-max", "0.25", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 3


@pytest.mark.parametrize(("argv", "flag"), [
    (["plan", "BL", "--max-iterations", "50"], "--p-max"),  # BL has no p_max of its own
    (["plan", "BL", "--p-max", "nan"], "--p-max"),
    (["plan", "BL", "--p-max", "0.25", "--max-iterations", "0"], "--max-iterations"),
    (["plan", "BL", "--p-max", "0.25", "--pool", "0"], "--pool"),
    (["plan", "BL", "--p-max", "0.25", "--seed", "-1"], "--seed"),
    (["plan", "BL", "--p-max", "0.25", "--half-width", "0"], "--half-width"),
    (["plan", "BL", "--p-max", "0.25", "--max-samples", "100000000"], "--max-samples"),
    (["plan", "BL", "--p-max", "0.25", "--confidence", "1.5"], "--confidence"),
    (["plan", "BL", "--p-max", "0.25", "--confidence", "x"], "--confidence"),
    (["plan", "BL", "--p-max", "0.01", "--test", "designed", "--pool", "50"], "--pool"),
    (["oc", "--test", "designed", "--p-max", "0.01", "--true-p", "0.01", "--pool", "50"],
     "--pool"),
    (["oc", "--p-max", "0.01", "--true-p", "0.01", "--pool", "0"], "--pool"),
    (["certify", "BL", "{poses}", "--mc-samples", "0"], "--mc-samples"),
    (["certify", "BL", "{poses}", "--samples", "0"], "--samples"),
    (["certify", "BL", "{poses}", "--confidence", "1.5"], "--confidence"),
    (["certify", "BL", "{poses}", "--seed", "-2"], "--seed"),
])
def test_errors_name_the_flag_the_user_typed(argv: list[str], flag: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    poses = tmp_path / "p.json"
    poses.write_text(json.dumps({"poses": [list(builtin_scene("BL").start)]}))
    assert main([a.format(poses=poses) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"error: {flag}: " in err, err
    assert "p_max:" not in err and "_" not in err.split("error: ")[1].split(":")[0]


def test_output_and_plot_on_one_file_are_named_as_colliding_outputs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "x.png"
    link = tmp_path / "y.png"
    for a, b in ((target, target), (target, link)):
        if a != b:
            target.write_bytes(b"old")
            link.symlink_to(target)
        assert main(["plan", "BL", "--p-max", "0.25", "-o", str(a), "--plot", str(b)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--plot" in err and "-o" in err, err
        assert "input file" not in err
    assert target.read_bytes() == b"old"


def test_a_5000_digit_p_max_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    """Found by the fuzz campaign: the range error printed the whole number (Python refuses
    int-to-text beyond 4 300 digits), a traceback instead of one line."""
    from muexact.cli import main

    assert main(["plan", "MG-SU", "--p-max", "1" * 5000, "--max-iterations", "10"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "(5000 digits)" in err, err


def test_guarantee_fields_in_json_and_the_unsafe_line(capsys: pytest.CaptureFixture[str]) -> None:
    # the paper's protocol: the most-likely baseline ignores BL's wall (present in 15 % of the
    # worlds), so its path is certified above p_max = 0.1; solved, exit 0, and said so on stderr
    rc = main(["plan", "BL", "--p-max", "0.1", *FAST, "--test", "most-likely",
               "--guarantee", "none", "--json"])
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert rc == 0 and doc["solved"] and doc["guarantee"] == "none"
    assert doc["certified_unsafe"] is True and doc["certified_safe"] is False
    assert doc["p_coll"]["lower"] > 0.1
    assert captured.err.count("\n") == 1 and "certified UNSAFE" in captured.err
    # the default guarantee: a solved path is certified safe by the gate that admitted it
    rc = main(["plan", "MG-SU", "--p-max", "0.1", *FAST, "--seed", "2", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["guarantee"] == "certified" and doc["gate_tries"] >= 1
    assert doc["certified_safe"] is True and doc["certified_unsafe"] is False
    assert doc["p_coll"]["upper"] <= 0.1
