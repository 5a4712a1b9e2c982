"""Large grids: the numpy graph building agrees with the Python one, and the clock is honoured.

Grids above ``graph.NUMPY_BFS_CELLS`` cells are built with numpy (legality by array shifts, masks
only where obstacles are, ``scipy.ndimage.label`` for the mask-0 components, level-by-level
floods). The agreement test lowers the threshold to 0 so that small random grids take that path,
and compares each method with ``brute`` on the Python path (the reference of test_solvers.py).
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_solvers import grids

from muexact import check_solution
from muexact.exact.grid import GridProblem
from muexact.exact.solvers import graph, large, solve

MUEXACT = [sys.executable, "-m", "muexact", "solve"]


@contextmanager
def _numpy_graphs(astar: bool) -> Iterator[None]:
    saved = graph.NUMPY_BFS_CELLS, large.ASTAR_EXPANSIONS
    graph.NUMPY_BFS_CELLS = 0
    if not astar:  # every shortest path by the level-by-level numpy flood
        large.ASTAR_EXPANSIONS = 0
    try:
        yield
    finally:
        graph.NUMPY_BFS_CELLS, large.ASTAR_EXPANSIONS = saved


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grids(), st.sampled_from(["feasible", "min-cost", "min-risk"]), st.booleans())
def test_numpy_graphs_agree_with_brute(problem: GridProblem, objective: str,
                                       astar: bool) -> None:
    ref = solve(problem, objective, "brute")
    with _numpy_graphs(astar):
        assert graph.CellGraph(problem).large
        runs = [solve(problem, objective, m) for m in ("sat", "bnb", "auto")]
        runs.append(solve(problem, objective, "bnb", bnb_shape="labels"))
        runs.append(solve(problem, objective, "brute"))
    for sol in runs:
        assert sol.status == ref.status, (sol.method, sol.status, ref.status)
        report = check_solution(problem, sol)
        assert report.valid, [c for c in report.claims if not c.holds]
        if ref.status == "feasible":
            if objective == "min-cost":
                assert sol.cost == ref.cost
            elif objective == "min-risk":
                assert sol.p_coll == ref.p_coll
            else:
                assert sol.p_coll is not None and sol.p_coll <= problem.p_max


def _grid_file(path: Path, side: int, **extra: object) -> Path:
    doc = {"format": "muexact-grid/1", "width": side, "height": side, "start": [0, 0],
           "goal": [[side - 1, side - 1]], "maps": [], "p_max": "0", **extra}
    path.write_text(json.dumps(doc))
    return path


def _timed(args: list[str]) -> tuple[subprocess.CompletedProcess[str], float]:
    """Run the command; the seconds it used are its CPU time (user + system), which the other
    processes of a loaded machine do not inflate as they do its wall time: a command that ignored
    its time limit would keep computing and use far more."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = subprocess.run([*MUEXACT, *args], capture_output=True, text=True, timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return res, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def test_empty_4096_grid_is_solved_within_the_time_limit(tmp_path: Path) -> None:
    inst = _grid_file(tmp_path / "empty.json", 4096)
    out = tmp_path / "sol.json"
    res, elapsed = _timed([str(inst), "--time-limit", "2", "-o", str(out)])
    assert elapsed < 2 + 3, elapsed  # S + 0.5 s promised; generous for a loaded machine
    doc = json.loads(out.read_text())
    if res.returncode == 0:  # the expected answer on an unloaded machine
        assert doc["status"] == "feasible" and doc["cost"] == 2 * 4095
    else:
        assert res.returncode == 1 and doc["stats"]["stopped"] == "time-limit"


@pytest.mark.parametrize("objective", ["min-cost", "min-risk"])
def test_time_limit_holds_while_building_large_graphs(tmp_path: Path, objective: str) -> None:
    # one obstacle scenario near the start; min-cost needs the per-cell lists (many seconds to
    # build at 2^24 cells), so the limit must stop the building itself
    maps = [{"scenarios": [{"p": "1/2", "obstacles": [[[1, 0], [1, 1], [0, 2]]]},
                           {"p": "1/2", "obstacles": []}]}]
    inst = _grid_file(tmp_path / "one.json", 4096, maps=maps, p_max="1/2")
    res, elapsed = _timed([str(inst), "--objective", objective, "--time-limit", "1"])
    assert elapsed < 1 + 3, elapsed
    assert res.returncode in (0, 1), res.stderr
    assert "Traceback" not in res.stderr
