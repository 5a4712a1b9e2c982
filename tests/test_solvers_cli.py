"""``muexact solve``: JSON fields, -o, exit codes 0 / 1 / 2 / 130, and check on what it wrote."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from fractions import Fraction as F
from pathlib import Path

import pytest
from datapaths import SATLIB

from muexact.cli import main
from muexact.exact.examples import demo_grid
from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.gridio import dump_grid
from muexact.model import Map, Scenario
from muexact.rationals import int_from_digits
from reductions import load_dimacs, reduce_cnf

MUEXACT = [sys.executable, "-m", "muexact"]
UUF = str(SATLIB / "uuf50-218" / "uuf50-01.cnf")


@pytest.fixture()
def demo(tmp_path: Path) -> Path:
    path = tmp_path / "demo.json"
    dump_grid(demo_grid(), path)
    return path


def test_json_fields_and_output_file(demo: Path, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sol.json"
    assert main(["solve", str(demo), "--objective", "min-cost", "--json", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"status", "objective", "method", "path", "p_coll", "cost", "optimal"} <= set(doc)
    assert doc["status"] == "feasible" and doc["p_coll"] == "1/10" and doc["cost"] == 10
    assert doc["optimal"] is True and doc["certificate"]["claim"] == "min-cost"
    assert json.loads(out.read_text()) == doc
    assert main(["check", str(demo), str(out)]) == 0


def test_infeasible_exit_0_with_certificate_checked(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    inst = tmp_path / "uuf.json"
    dump_grid(reduce_cnf(load_dimacs(UUF)), inst)
    out = tmp_path / "uuf.sol.json"
    assert main(["solve", str(inst), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "status: infeasible" in text and "certificate: infeasible" in text
    assert main(["check", str(inst), str(out)]) == 0
    assert "infeasibility is certified" in capsys.readouterr().out


def test_min_risk_status_ignores_p_max(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst = tmp_path / "tight.json"
    prob = demo_grid()
    dump_grid(GridProblem(**{**prob.__dict__, "p_max": F(0)}), inst)
    assert main(["solve", str(inst), "--objective", "min-risk", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "feasible" and doc["p_coll"] == "1/10" and doc["optimal"]


def test_unknown_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst = tmp_path / "uuf.json"
    dump_grid(reduce_cnf(load_dimacs(UUF)), inst)
    assert main(["solve", str(inst), "--time-limit", "0.000001", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "unknown" and doc["stats"]["stopped"] == "time-limit"


def test_bad_input_exit_2(demo: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "muexact-grid/1", "width": 0}')
    assert main(["solve", str(bad)]) == 2
    assert main(["solve", str(tmp_path / "missing.json")]) == 2
    assert main(["solve", str(demo), "--time-limit", "-1"]) == 2
    before = demo.read_text()
    assert main(["solve", str(demo), "-o", str(demo)]) == 2  # never overwrite the input
    assert demo.read_text() == before


def _slow_instance(path: Path) -> None:
    """18 one-cell scenarios on an open grid: brute tries 2^18 hit sets (many seconds)."""
    maps = tuple(
        Map((Scenario(F(1, 3), (GridObstacle({(1 + k % 8, 1 + 2 * (k // 8))}),)),
             Scenario(F(2, 3), (GridObstacle({(1 + k % 8, 2 + 2 * (k // 8))}),))))
        for k in range(9)
    )
    prob = GridProblem(width=10, height=10, start=(0, 0), goal=((9, 9),), maps=maps, p_max=F(1))
    dump_grid(prob, path)


@pytest.mark.slow
def test_ctrl_c_exit_130_writes_best_so_far(tmp_path: Path) -> None:
    inst = tmp_path / "slow.json"
    _slow_instance(inst)
    out = tmp_path / "best.json"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([*MUEXACT, "solve", str(inst), "--method", "brute", "--objective",
                             "min-risk", "-o", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    doc = json.loads(out.read_text())
    assert doc["status"] == "unknown" and doc["stats"]["stopped"] == "interrupted"
    assert doc["path"] is not None  # the best path found before the interrupt
    check = subprocess.run([*MUEXACT, "check", str(inst), str(out)], capture_output=True)
    assert check.returncode == 0


@pytest.mark.slow
def test_p_coll_longer_than_4300_digits_is_printed_and_written(tmp_path: Path) -> None:
    # a corridor through 9 100 maps, each blocking its cell with probability 1/10: the exact
    # p_coll = 1 - (9/10)^9100 has 9 100 digits below the bar (Python's str() stops at 4 300)
    n = 9100
    maps = tuple(Map((Scenario(F(1, 10), (GridObstacle({(k + 1, 0)}),)), Scenario(F(9, 10))))
                 for k in range(n))
    prob = GridProblem(width=n + 2, height=1, start=(0, 0), goal=((n + 1, 0),), maps=maps,
                       p_max=F(1))
    inst, out = tmp_path / "corridor.json", tmp_path / "sol.json"
    dump_grid(prob, inst)
    res = subprocess.run([*MUEXACT, "solve", str(inst), "-o", str(out)], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    expected = 1 - F(9, 10) ** n
    doc = json.loads(out.read_text())
    num, den = doc["p_coll"].split("/")
    assert len(den) == n + 1 and den == "1" + "0" * n
    assert int_from_digits(num) == expected * 10 ** n
    assert f"p_coll = {doc['p_coll']}" in res.stdout
    check = subprocess.run([*MUEXACT, "check", str(inst), str(out)], capture_output=True,
                           text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
