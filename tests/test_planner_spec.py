"""One door for every planner: built-in names, MODULE:FUNC, FILE.py:FUNC, entry points, ompl:."""

from __future__ import annotations

import csv
import functools
import sys
import types
from pathlib import Path

import pytest

from muexact.cli import main
from muexact.errors import ParameterError
from muexact.experiments.table1.sweep import SweepSpec
from muexact.planning import plan
from muexact.planning.planner_spec import ENTRY_POINT_GROUP, resolve_planner, spec_kind
from muexact.planning.planners.examples_greedy import search as greedy_search

#: a planner file of the user's own: the docs' greedy search, delegated to
GREEDY_FILE = '''
from muexact.planning.planners.examples_greedy import greedy_best_first


def search(checker, rng, max_iterations):
    return greedy_best_first(checker, max_iterations)
'''
#: a planner claiming the root (never in the goal box) is a goal: the gate must refuse it
LIAR_FILE = '''
from muexact.planning.contract import SearchResult


def search(checker, rng, max_iterations):
    return SearchResult(True, checker.root, 1)
'''
FAST = {"p_max": "0.25", "mode": "endpoints", "pool": 200, "seed": 3, "max_iterations": 3000}


@functools.cache
def _reference() -> tuple[tuple[float, float, float], ...]:
    """The built-in greedy's path (the oracle: the same search through its built-in name)."""
    r = plan("MG-SU", planner="greedy", **FAST)
    assert r.solved
    return r.poses


def test_kinds() -> None:
    assert [spec_kind(s) for s in ("greedy", "ompl:PRM", "a.py:f", "mod:f", "thing")] == \
        ["name", "ompl", "function", "function", "entry-point"]


def test_module_and_file_specs_plan_as_the_built_in(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "my_greedy_mod.py").write_text(GREEDY_FILE)
    file = tmp_path / "sub" / "planner_file.py"
    file.parent.mkdir()
    file.write_text(GREEDY_FILE)
    monkeypatch.chdir(tmp_path)  # MODULE:FUNC imports from the current folder, as python -m
    ref = _reference()
    for spec in ("my_greedy_mod:search", f"{file}:search"):
        r = plan("MG-SU", planner=spec, **FAST)
        assert r.planner == spec and r.solved and r.certified_safe and r.guarantee == "certified"
        assert r.poses == ref


def test_the_gate_judges_a_user_planner(tmp_path: Path) -> None:
    file = tmp_path / "liar.py"
    file.write_text(LIAR_FILE)
    r = plan("MG-SU", planner=f"{file}:search", **FAST)
    assert not r.solved and r.stop_reason == "goal-refused" and r.poses == ()


def _dist(tmp_path: Path, name: str, target: str) -> Path:
    """A real installed distribution (a dist-info folder) declaring one planner entry point."""
    site = tmp_path / "site"
    info = site / "fake_planners-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-planners\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{name} = {target}\n")
    (site / "fake_planners_mod.py").write_text(GREEDY_FILE + "\nnot_a_planner = 42\n")
    return site


def test_an_entry_point_planner(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(_dist(tmp_path, "fake-greedy", "fake_planners_mod:search")))
    assert resolve_planner("fake-greedy").name == "fake-greedy"
    r = plan("MG-SU", planner="fake-greedy", **FAST)
    assert r.solved and r.certified_safe and r.poses == _reference()
    with pytest.raises(ParameterError, match="fake-greedy"):  # listed among the installed
        resolve_planner("fake-greedy-2")


def test_an_entry_point_that_is_not_a_planner(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(_dist(tmp_path, "bad-one", "fake_planners_mod:not_a_planner")))
    with pytest.raises(ParameterError, match="'bad-one'.*not a planner"):
        resolve_planner("bad-one")


def test_ompl_specs_go_to_muexact_ompl(monkeypatch: pytest.MonkeyPatch) -> None:
    asked: list[str] = []
    fake = types.ModuleType("muexact.ompl")
    fake.available = lambda: True  # type: ignore[attr-defined]

    def planner(name: str) -> object:
        asked.append(name)
        return greedy_search

    fake.planner = planner  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "muexact.ompl", fake)
    r = plan("MG-SU", planner="ompl:FakeRRT", **FAST)
    assert asked == ["FakeRRT"] and r.solved and r.poses == _reference()
    fake.available = lambda: False  # type: ignore[attr-defined]
    with pytest.raises(ParameterError, match="'ompl:FakeRRT'.*not installed"):
        resolve_planner("ompl:FakeRRT")


def test_an_absent_muexact_ompl_is_one_line(monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "muexact.ompl", None)  # import fails as if absent
    assert main(["plan", "MG-SU", "--planner", "ompl:RRTConnect"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--planner" in err and "ompl:RRTConnect" in err


@pytest.mark.parametrize("spec", ["no-such-planner", "nowhere/missing.py:search",
                                  "json:no_such_function", "no_such_module_xyz:f", "ompl:"])
def test_bad_specs_exit_2_naming_the_spec(spec: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "MG-SU", "--planner", spec]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--planner" in err and spec in err
    assert "Traceback" not in err


def test_plan_command_runs_a_file_planner(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "mine.py"
    file.write_text(GREEDY_FILE)
    before = file.read_text()
    assert main(["plan", "MG-SU", "--planner", f"{file}:search", "--p-max", "0.25", "--mode",
                 "endpoints", "--pool", "200", "--seed", "3"]) == 0
    assert "solved" in capsys.readouterr().out
    # -o never overwrites the planner's own file
    capsys.readouterr()
    assert main(["plan", "MG-SU", "--planner", f"{file}:search", "--p-max", "0.25", "--mode",
                 "endpoints", "--pool", "200", "-o", str(file)]) == 2
    assert "input" in capsys.readouterr().err and file.read_text() == before


def test_bench_takes_specs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # a relative spec: the plans' seeds derive from the spec's text, so a fixed text keeps the
    # test deterministic (an absolute temporary path gave other seeds, and greedy search misses
    # some of them)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.py").write_text(GREEDY_FILE)
    with pytest.raises(ParameterError, match="--planners.*'nope.py:f'"):
        SweepSpec(planners=("rrt", "nope.py:f"))
    out = tmp_path / "sweep"
    assert main(["bench", "table1", "--out", str(out), "--instances", "2", "--problems", "MG-SU",
                 "--planners", "mine.py:search", "--p-max", "0.25", "--tests", "sprt",
                 "--no-plots"]) == 0
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["planner"] for r in rows] == ["mine.py:search"] * 2
    assert all(r["solved"] in ("True", "true", "1") for r in rows)
