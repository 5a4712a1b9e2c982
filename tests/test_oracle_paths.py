"""The oracle's files and names (issue 21, items 3, 12, 13, 14): ``-o`` never replaces an input,
``--command`` runs where the caller stands and shows a failure's stderr, planners import the way
``python -m`` and pytest do, and every rate names its denominator."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

from muexact.cli import main
from muexact.exact.grid import GridProblem
from muexact.loader import load_function
from muexact.oracle import CommandPlanner, check_planner, generate
from muexact.oracle.check import run_seed
from muexact.oracle.examples import exact_planner, most_likely_planner

INSTANCES = generate(6, seed=3)


@pytest.fixture(scope="module")
def suite_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("s") / "suite"
    assert main(["suite", "--count", "2", "--out", str(out)]) == 0
    return out


def test_oracle_output_never_replaces_an_input(suite_dir: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    planner = tmp_path / "p.py"
    planner.write_text("from muexact.oracle.examples import exact_planner as plan\n")
    inputs = [suite_dir / "answers.json", *sorted(suite_dir.glob("000?-*.json"))[:1]]
    assert all(p.is_file() for p in inputs)
    link = tmp_path / "answers-link.json"
    link.symlink_to(suite_dir / "answers.json")
    before = {p: p.read_bytes() for p in [*inputs, planner]}
    capsys.readouterr()
    for out, who in [*((p, "muexact.oracle.examples:exact_planner") for p in inputs),
                     (link, "muexact.oracle.examples:exact_planner"),
                     (planner, f"{planner}:plan")]:
        code = main(["oracle", "--planner", who, "--suite", str(suite_dir), "--runs", "1",
                     "-o", str(out)])
        err = capsys.readouterr().err
        assert code == 2, out
        assert err.count("\n") == 1 and "refusing to overwrite an input file" in err, err
    assert {p: p.read_bytes() for p in before} == before
    # a file of the suite folder that the oracle does not read may be the report
    ok = suite_dir / "report.json"
    assert main(["oracle", "--planner", "muexact.oracle.examples:exact_planner", "--suite",
                 str(suite_dir), "--runs", "1", "-o", str(ok)]) == 0
    assert json.loads(ok.read_text())["verdict"] == "pass"
    ok.unlink()


def test_a_command_runs_in_the_callers_folder(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    script = tmp_path / "my_planner.sh"
    script.write_text(f"#!/bin/sh\nexec {sys.executable} -m muexact solve \"$1\" "
                      "--objective min-cost -o \"$2\"\n")
    script.chmod(0o755)
    monkeypatch.chdir(tmp_path)
    rep = check_planner(CommandPlanner("./my_planner.sh {instance} {solution}"),
                        INSTANCES[:2], runs=1)
    assert rep.passed and rep.failed == 0, rep.summary()


def test_a_failed_command_shows_the_end_of_its_stderr() -> None:
    noisy = ("import sys\n"
             "for i in range(40): print('line', i, file=sys.stderr)\n"
             "sys.exit(4)\n")
    rep = check_planner(CommandPlanner(f"{sys.executable} -c \"{noisy}\""), INSTANCES[:1],
                        runs=1)
    reason = rep.rows[0].reasons[0]
    assert "exit code 4" in reason
    assert "line 39" in reason and "line 35" in reason and "line 34" not in reason
    assert "\n" not in reason and "\n" not in rep.reasons[0]
    slow = "echo started >&2; echo still working >&2; sleep 5"
    rep = check_planner(CommandPlanner(slow, timeout=0.5), INSTANCES[:1], runs=1)
    assert "timed out" in rep.rows[0].reasons[0]
    assert rep.rows[0].reasons[0].endswith("stderr: started | still working")


def test_module_planners_import_from_the_current_folder(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "cwd_planner_h21.py").write_text(
        "from muexact.oracle.examples import exact_planner as plan\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", ".", str(tmp_path))])
    assert load_function("cwd_planner_h21:plan") is exact_planner
    assert check_planner("cwd_planner_h21:plan", INSTANCES[:2], runs=1).passed


def test_file_planners_import_the_files_beside_them(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "elsewhere"
    folder.mkdir()
    (folder / "helper_h21.py").write_text(
        "from muexact.oracle.examples import exact_planner\nKIND = 'beside'\n")
    (folder / "entry.py").write_text(
        "import helper_h21\n\ndef plan(problem, p_max, seed):\n"
        "    return helper_h21.exact_planner(problem, p_max, seed)\n")
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p != str(folder)])
    monkeypatch.chdir(tmp_path)  # not the file's folder
    fn = load_function(f"{folder / 'entry.py'}:plan")
    assert sys.modules["helper_h21"].KIND == "beside"
    assert check_planner(fn, INSTANCES[:2], runs=1).passed
    assert main(["oracle", "--planner", "elsewhere/entry.py:plan", "--generate", "2",
                 "--runs", "1"]) == 0


def test_every_rate_names_its_denominator() -> None:
    # illegal on even seeds, the most likely scenario's path on odd ones
    def half_illegal(problem: GridProblem, p_max: object, seed: int) -> object:
        if seed % 2 == 0:
            return [[-7, -7]]
        return most_likely_planner(problem, p_max, seed)

    insts = generate(9, seed=1)
    rep = check_planner(half_illegal, insts, runs=2)
    seeds = [run_seed(0, i, r) for i in range(len(insts)) for r in range(2)]
    returned = sum(most_likely_planner(x.problem, x.problem.p_max, run_seed(0, i, r)) is not None
                   for i, x in enumerate(insts) for r in range(2) if run_seed(0, i, r) % 2)
    evens = sum(s % 2 == 0 for s in seeds)
    doc = rep.to_json()
    assert doc["illegal"] == evens and doc["legal_paths"] == returned
    assert doc["paths"] == evens + returned and doc["violation_rate_of"] == "legal_paths"
    assert doc["violations"] > 0
    assert doc["violation_rate"] == pytest.approx(doc["violations"] / returned)
    f_runs = 2 * sum(x.answers.feasible for x in insts)
    assert doc["feasible_runs"] == f_runs and doc["success_rate_of"] == "feasible_runs"
    assert doc["miss_rate"] == pytest.approx(doc["misses"] / f_runs)
    text = rep.summary()
    assert f"{doc['violations']} of the {returned} legal paths violate p_max" in text
    assert f"misses {doc['misses']} of {f_runs} feasible runs" in text
    assert "rate" in text and "of legal paths" in text and "of feasible runs" in text


def test_the_loader_refuses_in_one_line(tmp_path: Path) -> None:
    from muexact.errors import InputError
    bad = tmp_path / "broken.py"
    bad.write_text("raise RuntimeError('boom')\n")
    for spec, why in (("nocolon", "expected MODULE:FUNC"), (f"{bad}:plan", "boom"),
                      (f"{tmp_path / 'none.py'}:plan", "no such file"),
                      ("os:no_such_function", "no function")):
        with pytest.raises(InputError, match=why) as e:
            load_function(spec)
        assert "\n" not in str(e.value) and str(e.value).startswith("--planner")
    bad.write_text("def plan(problem, p_max, seed):\n    return None\n")
    assert callable(load_function(f"{bad}:plan"))  # a failed import is not cached
    assert os.path.isfile(bad)
