"""Ctrl-C and --time-limit on ``muexact solve`` as a real process: exit codes, whole files.

The instance is the reduction of the pigeonhole formula PHP(10): one SAT call of many seconds
for both back ends, and a search far beyond reach for ``bnb``. SIGINT comes after the process
has read it; the promise under test is exit 130, the best answer so far written as complete JSON
(to ``-o`` and to stdout), no temporary file left, no traceback. ``--time-limit`` is a promise
about time, so those tests bound the elapsed time (generously: the machine may be loaded).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pysat.examples.genhard import PHP

from muexact.exact.gridio import dump_grid
from reductions import reduce_cnf
from reductions.dimacs import CNF

MUEXACT = [sys.executable, "-m", "muexact", "solve"]


@pytest.fixture(scope="module")
def php10(tmp_path_factory: pytest.TempPathFactory) -> Path:
    php = PHP(10)
    path = tmp_path_factory.mktemp("php") / "php10.json"
    dump_grid(reduce_cnf(CNF(php.nv, tuple(tuple(c) for c in php.clauses))), path)
    return path


def _interrupted(args: list[str], delay: float = 1.5) -> tuple[int, str, str, float]:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    t0 = time.monotonic()
    proc = subprocess.Popen([*MUEXACT, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err, time.monotonic() - t0


def _no_leftovers(folder: Path, expected: set[str]) -> None:
    assert {p.name for p in folder.iterdir()} == expected  # no .tmp file beside the output


@pytest.mark.slow
@pytest.mark.parametrize("extra", [
    ["--sat-solver", "cadical195"],
    ["--sat-solver", "glucose4", "--time-limit", "60"],
    ["--sat-solver", "glucose4"],
    ["--sat-solver", "cadical195", "--time-limit", "60"],
    ["--method", "bnb"],
    ["--method", "bnb", "--objective", "min-cost"],
], ids=["cadical", "glucose-time-limit", "glucose", "cadical-time-limit", "bnb-dfs",
        "bnb-labels"])
def test_ctrl_c_exits_130_with_a_whole_answer(php10: Path, tmp_path: Path,
                                               extra: list[str]) -> None:
    out = tmp_path / "sol.json"
    rc, stdout, err, elapsed = _interrupted([str(php10), "--json", "-o", str(out), *extra])
    assert rc == 130, err
    assert "Traceback" not in err and "error" not in err
    assert "interrupted" in err
    doc = json.loads(out.read_text())
    assert json.loads(stdout) == doc
    assert doc["status"] == "unknown" and doc["stats"]["stopped"] == "interrupted"
    _no_leftovers(tmp_path, {"sol.json"})
    assert elapsed < 30  # stopped soon after the signal, not when the search ended


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["cadical195", "glucose4"])
def test_time_limit_is_honoured_in_a_long_sat_call(php10: Path, tmp_path: Path,
                                                   solver: str) -> None:
    out = tmp_path / "sol.json"
    t0 = time.monotonic()
    res = subprocess.run([*MUEXACT, str(php10), "--time-limit", "1", "--sat-solver", solver,
                          "-o", str(out)], capture_output=True, text=True, timeout=60)
    elapsed = time.monotonic() - t0
    assert res.returncode == 1, res.stderr
    assert elapsed < 1 + 3  # S + 0.5 s promised; generous for a loaded machine
    doc = json.loads(out.read_text())
    assert doc["status"] == "unknown" and doc["stats"]["stopped"] == "time-limit"
    assert res.stderr == ""
