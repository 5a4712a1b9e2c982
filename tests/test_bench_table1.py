"""``muexact bench table1``: a tiny sweep end to end (files, columns, resume after a kill or a
Ctrl-C, identical results whatever the executor), refusals, and the aggregation's rules."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

import pytest
from datapaths import ANCHORS

from muexact import interrupt
from muexact.cli import main
from muexact.experiments.table1.sweep import RUN_COLUMNS, RunsFile, SweepSpec
from muexact.experiments.table1.tables import aggregate, anchors, table_markdown
from muexact.planning.planner_api import plan

ROOT = Path(__file__).parents[1]
#: two cells of three instances each (BL runs only at 0.25)
TINY = ["--instances", "3", "--problems", "MG-SU,BL", "--planners", "hybrid-astar",
        "--p-max", "0.25", "--tests", "sprt", "--no-plots"]
#: the columns the issue names for runs.csv
ISSUE_RUN_COLUMNS = {"problem", "planner", "test", "guarantee", "p_max", "mode", "instance",
                     "seed", "solved", "certified_safe", "certified_unsafe", "iterations",
                     "checks", "memo_misses", "time_s", "setup_s", "cost", "p_coll_lower",
                     "p_coll_upper", "p_coll_estimate", "p_coll_mc", "certify_s"}
TIMINGS = {"time_s", "setup_s", "certify_s", "gate_s"}


@pytest.fixture(autouse=True)
def _no_request_left() -> None:
    interrupt.clear()
    yield
    interrupt.clear()


def _exit_code(argv: list[str]) -> int:
    """What the command returns, or the code argparse exits with (usage errors)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _rows(folder: Path, name: str = "runs.csv") -> list[dict[str, str]]:
    with open(folder / name, newline="") as fh:
        return list(csv.DictReader(fh))


def _results(folder: Path) -> list[tuple[tuple[str, str], ...]]:
    """Every row without its timings, in a canonical order."""
    return sorted(tuple((k, v) for k, v in r.items() if k not in TIMINGS)
                  for r in _rows(folder))


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "sweep"
    assert main(["bench", "table1", "--out", str(out), *TINY]) == 0
    return out


def test_files_columns_and_values(reference: Path) -> None:
    runs = _rows(reference)
    assert len(runs) == 6
    assert ISSUE_RUN_COLUMNS <= set(runs[0])
    with open(ANCHORS / "table1_paper.csv", newline="") as fh:
        anchor_head = next(csv.reader(fh))
    with open(reference / "table1.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    head = list(table[0])
    assert [c for c in head if c in anchor_head] == anchor_head
    assert {"guarantee", "certified_unsafe", "time_s_median", "cost_mean", "p_coll_upper_mean",
            "p_coll_upper_std"} <= set(head)
    assert {(t["problem"], t["planner"], t["test"], t["guarantee"]) for t in table} == {
        ("MG-SU", "HA*", "SPRT", "none"), ("BL", "HA*", "SPRT", "none")}
    for t in table:
        mine = [r for r in runs if r["problem"] == t["problem"]]
        assert float(t["solved_percent"]) == pytest.approx(
            100 * sum(r["solved"] == "1" for r in mine) / 3)
    md = (reference / "table1.md").read_text()
    assert "green" in md and "nan" not in md and "| 0.25 | BL | HA* | SPRT | none | 3 |" in md
    # each row is the library's own plan with the row's seed (the protocol: pool 1000, 5000 its)
    r = runs[0]
    direct = plan(r["problem"], planner=r["planner"], test=r["test"], p_max=r["p_max"],
                  seed=int(r["seed"]), pool=1000, max_iterations=5000, mode=r["mode"],
                  guarantee=r["guarantee"])
    assert (r["solved"], r["checks"], r["memo_misses"]) == (
        str(int(direct.solved)), str(direct.checks), str(direct.memo_misses))
    assert float(r["p_coll_upper"]) == direct.p_coll.upper
    for r in runs:
        if r["solved"] == "1":
            assert (r["certified_safe"] == "1") == (Fraction(r["p_coll_upper"])
                                                    <= Fraction(r["p_max"]))


def test_rerun_adds_nothing(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "again"
    shutil.copytree(reference, out)
    before = (out / "runs.csv").read_bytes()
    assert main(["bench", "table1", "--out", str(out), *TINY]) == 0
    assert (out / "runs.csv").read_bytes() == before


def test_workers_and_dask_give_the_same_rows(reference: Path, tmp_path: Path) -> None:
    for extra in (["--workers", "2"], ["--executor", "dask", "--workers", "2"]):
        out = tmp_path / extra[-1] / extra[1]
        assert main(["bench", "table1", "--out", str(out), *TINY, *extra]) == 0
        assert _results(out) == _results(reference)


def _start(out: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "muexact", "bench", "table1", "--out",
                             str(out), *TINY], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for_rows(proc: subprocess.Popen[str], runs: Path, k: int) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if runs.exists() and runs.read_text().count("\n") >= 1 + k:
            return
        time.sleep(0.005)
    proc.kill()
    raise AssertionError("no rows appeared")


@pytest.mark.parametrize("how", ["kill", "ctrl-c"])
def test_stopped_midway_resumes_to_the_same_rows(reference: Path, tmp_path: Path,
                                                 how: str) -> None:
    out = tmp_path / how
    proc = _start(out)
    _wait_for_rows(proc, out / "runs.csv", 1)
    assert proc.poll() is None  # still running: the sweep really is cut short
    proc.send_signal(signal.SIGKILL if how == "kill" else signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    if how == "ctrl-c":
        assert proc.returncode == 130
        assert err.strip().splitlines()[-1].startswith("muexact bench table1: interrupted")
        assert "Traceback" not in err
        assert (out / "table1.csv").exists()  # the table of what finished
    assert 1 <= len(_rows(out)) < 6
    assert main(["bench", "table1", "--out", str(out), *TINY]) == 0
    assert _results(out) == _results(reference)


def test_a_cut_last_line_is_dropped(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    whole = ",".join(RUN_COLUMNS) + "\n" + ",".join(str(i) for i in range(len(RUN_COLUMNS)))
    path.write_text(whole + "\nMG-SU,rrt,sp")
    rf = RunsFile(path)
    assert len(rf.rows) == 1 and path.read_text() == whole + "\n"


def test_other_arguments_are_refused(reference: Path, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "other"
    shutil.copytree(reference, out)
    before = (out / "runs.csv").read_bytes()
    args = [a if a != "3" else "4" for a in TINY]
    capsys.readouterr()
    assert main(["bench", "table1", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "other arguments" in err and "--instances 3" in err
    assert (out / "runs.csv").read_bytes() == before


@pytest.mark.parametrize("bad", [
    ["--instances", "0"], ["--problems", "MG-XX"], ["--p-max", "2"], ["--p-max", "1/0"],
    ["--planners", "greedy"], ["--tests", "sprt,sprt"], ["--guarantee", "maybe"],
    ["--executor", "slurm"], ["--scheduler", "tcp://127.0.0.1:1"], ["--workers", "0"],
    ["--mode", "both"], ["--problems", "BL", "--p-max", "0.1"], ["--rrt-expand", "every"],
    ["--hastar-rules", "theirs"], ["--primitive-duration", "0"],
    ["--primitive-duration", "half"], ["--primitive-duration", "1/0"],
])
def test_bad_flags_exit_2_with_one_line(tmp_path: Path, bad: list[str],
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "bad"
    capsys.readouterr()
    assert _exit_code(["bench", "table1", "--out", str(out), "--instances", "1", *bad]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("muexact")
    assert not (out / "runs.csv").exists()


def test_rrt_expand_is_in_the_manifest_and_reaches_the_planner(
        reference: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import dataclasses
    import json

    from muexact.planning.scenes.sceneio import builtin_scene

    assert json.loads((reference / "manifest.json").read_text())["arguments"]["rrt_expand"] \
        == "one"
    out = tmp_path / "paper"
    cell = ["--instances", "1", "--problems", "MG-SU", "--planners", "rrt", "--p-max", "0.25",
            "--tests", "sprt", "--no-plots"]
    assert main(["bench", "table1", "--out", str(out), "--preset", "paper", *cell]) == 0
    assert json.loads((out / "manifest.json").read_text())["arguments"]["rrt_expand"] == \
        "published"
    (row,) = _rows(out)
    kw = dict(planner="rrt", test="sprt", p_max="0.25", seed=int(row["seed"]), mode="endpoints",
              guarantee="none", certify=False)
    half = dataclasses.replace(builtin_scene("MG-SU"), duration=0.5)  # the preset's primitives
    want = plan(half, planner_options={"expand": "published"}, **kw)
    other = plan(half, planner_options={"expand": "one"}, **kw)
    assert (row["iterations"], row["memo_misses"]) == (str(want.iterations),
                                                       str(want.memo_misses))
    assert (want.iterations, want.memo_misses) != (other.iterations, other.memo_misses)
    before = (out / "runs.csv").read_bytes()
    capsys.readouterr()
    assert main(["bench", "table1", "--out", str(out), "--preset", "paper", "--rrt-expand",
                 "one", *cell]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--rrt-expand published there, one here" in err
    assert (out / "runs.csv").read_bytes() == before


def test_the_paper_preset_runs_hybrid_astar_as_the_paper_s_code(tmp_path: Path) -> None:
    import dataclasses
    import json

    from muexact.planning.scenes.sceneio import builtin_scene

    out = tmp_path / "paper"
    assert main(["bench", "table1", "--out", str(out), "--preset", "paper", "--instances", "1",
                 "--problems", "MG-SU", "--planners", "hybrid-astar", "--p-max", "0.25",
                 "--tests", "sprt", "--no-plots"]) == 0
    args = json.loads((out / "manifest.json").read_text())["arguments"]
    assert (args["hastar_rules"], args["primitive_duration"]) == ("published", "1/2")
    (row,) = _rows(out)
    kw = dict(planner="hybrid-astar", test="sprt", p_max="0.25", seed=int(row["seed"]),
              mode="endpoints", guarantee="none", certify=False)
    half = dataclasses.replace(builtin_scene("MG-SU"), duration=0.5)
    want = plan(half, planner_options={"rules": "published"}, **kw)
    assert (row["iterations"], row["memo_misses"], row["cost"]) == (
        str(want.iterations), str(want.memo_misses), repr(want.cost))
    others = [plan("MG-SU", planner_options={"rules": "published"}, **kw),
              plan(half, planner_options={"rules": "muexact"}, **kw)]
    assert all((o.iterations, o.memo_misses) != (want.iterations, want.memo_misses)
               for o in others)


def test_the_p_coll_z_counts_the_paper_s_shared_truth_pool() -> None:
    # ours: 0.05 and 0.09 -> mean 0.07, population sd 0.02 over 2 paths; the paper's cell has its
    # spread over round(share * 200) paths plus the error of its one pool of 10 000 worlds
    (cell,) = aggregate([_run("MG-SU", 1, "0.05", "0.10"), _run("MG-SU", 1, "0.09", "0.12")])
    a = next(a for a in anchors() if (a["p_max"], a["problem"], a["planner"], a["test"]) ==
             ("0.1", "MG-SU", "RRT", "SPRT"))
    m2, s2 = float(a["p_coll_mean"]), float(a["p_coll_std"])
    n2 = round(float(a["solved_percent"]) / 100 * 200)
    var = 0.02 ** 2 / 1 + s2 ** 2 / (n2 - 1) + m2 * (1 - m2) / 10_000
    assert cell["p_coll_z"] == pytest.approx((0.07 - m2) / var ** 0.5)
    assert abs(cell["p_coll_z"]) < abs((0.07 - m2) / (var - m2 * (1 - m2) / 10_000) ** 0.5)


def test_bad_out_and_missing_benchmark(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for argv in (["bench", "table1", "--out", str(afile)], ["bench", "table1"], ["bench"]):
        capsys.readouterr()
        assert _exit_code(argv) == 2
        assert capsys.readouterr().err.count("\n") == 1
    assert afile.read_text() == "keep"


def test_guarantee_certified_rows_keep_their_budget(tmp_path: Path) -> None:
    out = tmp_path / "c"
    argv = ["bench", "table1", "--out", str(out), "--instances", "3", "--problems",
            "MG-SU", "--planners", "hybrid-astar", "--p-max", "0.25", "--tests", "designed",
            "--guarantee", "certified", "--no-plots"]
    assert main(argv) == 0
    rows = _rows(out)
    assert len(rows) == 3 and {r["guarantee"] for r in rows} == {"certified"}
    solved = [r for r in rows if r["solved"] == "1"]
    assert solved  # this cell solves nearly always (docs/ground-truth.md)
    for r in solved:
        assert r["certified_safe"] == "1" and r["certified_unsafe"] == "0"
        assert Fraction(r["p_coll_upper"]) <= Fraction(1, 4)


def test_a_plan_seed_does_not_depend_on_the_rest_of_the_sweep() -> None:
    small = SweepSpec(instances=2, problems=("MG-SU",), planners=("rrt",), tests=("sprt",))
    big = SweepSpec(instances=5, problems=("BL", "MG-SU"), planners=("hybrid-astar", "rrt"),
                    tests=("ztest", "sprt"))
    seeds = {p.key(): p.seed for p in big.plans()}
    assert all(seeds[p.key()] == p.seed for p in small.plans())
    assert len(set(seeds.values())) == len(seeds)
    assert len(small.plans()) == 2 * 3 and sum(p.problem == "BL" for p in big.plans()) == 20


def test_paper_preset_is_the_committed_set() -> None:
    spec = SweepSpec(instances=1, tests=("sprt", "ztest", "designed"),
                     guarantees=("none", "certified"), preset="paper")
    pairs = {(c[3], c[4]) for c in spec.cells()}
    assert pairs == {("sprt", "none"), ("ztest", "none"), ("designed", "certified")}
    assert len(spec.cells()) == 60 and len(SweepSpec(instances=1).cells()) == 40
    paper = SweepSpec(instances=1, tests=("sprt", "ztest", "designed"),
                      guarantees=("none", "certified"), preset="paper", rrt_expand="published",
                      hastar_rules="published", primitive_duration="0.5")
    how = {(p.test, p.rrt_expand, p.hastar_rules, p.primitive_duration) for p in paper.plans()}
    assert how == {("sprt", "published", "published", "1/2"),
                   ("ztest", "published", "published", "1/2"),
                   ("designed", "one", "muexact", "")}  # muexact's row: its own planners


def _run(problem: str, solved: int, mc: str, upper: str, lower: str = "0") -> dict[str, str]:
    row = dict.fromkeys(RUN_COLUMNS, "")
    row.update(problem=problem, planner="rrt", test="sprt", guarantee="none", p_max="0.1",
               mode="endpoints", solved=str(solved), memo_misses="1000000", time_s="0.5",
               certified_unsafe="1" if solved and float(lower) > 0.1 else "0")
    if solved:
        row.update(p_coll_mc=mc, p_coll_upper=upper, p_coll_lower=lower, cost="10")
    return row


def test_aggregation_colours_and_blanks() -> None:
    # MG-SU: MC p_coll 0.05 and 0.09 -> mean 0.07, pstdev 0.02: 0.09 <= 0.1, green;
    # certified uppers 0.10 and 0.12 -> 0.11 + 0.01 = 0.12 > 0.1 + 0.01: red; one unsafe path
    # HG-HU: MC 0.1 and 0.12 -> 0.11 + 0.01 = 0.12 > 0.11: red; uppers 0.105, 0.105: orange
    # MG-HU: nothing solved -> "-" everywhere, never nan
    runs = [_run("MG-SU", 1, "0.05", "0.10"), _run("MG-SU", 1, "0.09", "0.12", "0.101"),
            _run("MG-SU", 0, "", ""), _run("MG-SU", 0, "", ""),
            _run("HG-HU", 1, "0.1", "0.105"), _run("HG-HU", 1, "0.12", "0.105"),
            _run("MG-HU", 0, "", ""), _run("MG-HU", 0, "", "")]
    cells = {c["problem"]: c for c in aggregate(runs)}
    su, hg, hu = cells["MG-SU"], cells["HG-HU"], cells["MG-HU"]
    assert su["solved_percent"] == 50 and su["certified_unsafe"] == 1
    assert su["p_coll_mean"] == pytest.approx(0.07) and su["p_coll_std"] == pytest.approx(0.02)
    assert (su["colour"], su["colour_certified"]) == ("green", "red")
    assert (hg["colour"], hg["colour_certified"]) == ("red", "orange")
    assert hu["colour"] == "-" and hu["p_coll_mean"] is None
    paper = {(a["problem"], a["planner"], a["test"]): a for a in anchors() if a["p_max"] == "0.1"}
    assert su["paper_solved_percent"] == float(paper[("MG-SU", "RRT", "SPRT")]["solved_percent"])
    assert su["speedup"] == pytest.approx(float(paper[("MG-SU", "RRT", "SPRT")]["time_s_mean"])
                                          / 0.5)
    designed = aggregate([{**_run("MG-SU", 1, "0.05", "0.06"), "test": "designed"}])[0]
    assert designed["test"] == "DESIGNED" and designed["paper_solved_percent"] is None
    assert designed["paper_sprt_solved_percent"] == float(
        paper[("MG-SU", "RRT", "SPRT")]["solved_percent"])
    md = table_markdown(list(cells.values()))
    assert "nan" not in md and "| 0.1 | MG-HU | RRT | SPRT | none | 2 | 0 (" in md
    assert "- (" in md  # the empty cell beside the paper's value


def test_shipped_anchors_are_the_paper_table() -> None:
    with open(ANCHORS / "table1_paper.csv", newline="") as fh:
        assert anchors() == list(csv.DictReader(fh))
