"""Ctrl-C on planning (a polled request, never an exception inside a kernel) and the one-line
notice while numba compiles (stderr only)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from muexact import interrupt
from muexact.cli import main
from muexact.planning.check.checker import ChanceConstraintChecker
from muexact.planning.check.worlds import WorldPool
from muexact.planning.native import jitcache
from muexact.planning.planners.hybrid_astar import hybrid_astar
from muexact.planning.planners.rrt import rrt
from muexact.planning.scenes.sceneio import builtin_scene
from muexact.schemas import load_schema
from muexact.sequential import decision_table

ROOT = Path(__file__).parents[1]


@pytest.fixture(autouse=True)
def _no_request_left() -> None:
    interrupt.clear()
    yield
    interrupt.clear()


def _checker(name: str = "MG-SU") -> ChanceConstraintChecker:
    scene = builtin_scene(name)
    rng = np.random.default_rng(0)
    return ChanceConstraintChecker(scene, WorldPool(scene, 300, rng), decision_table("sprt", 0.1),
                                   rng=rng, mode="endpoints")


def _request_after(checker: ChanceConstraintChecker, calls: int) -> list[int]:
    """Make the checker press Ctrl-C (a request) on its ``calls``-th call; count the calls."""
    count = [0]
    original = checker.extend_many

    def extend_many(node, primitives):  # type: ignore[no-untyped-def]
        count[0] += 1
        if count[0] == calls:
            interrupt.request()
        return original(node, primitives)

    checker.extend_many = extend_many  # type: ignore[method-assign]
    return count


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_a_request_stops_the_search_at_its_next_iteration(planner: str) -> None:
    checker = _checker()
    count = _request_after(checker, 20)
    with interrupt.deferred():
        if planner == "rrt":
            res = rrt(checker, np.random.default_rng(1), max_iterations=100_000)
        else:
            res = hybrid_astar(checker, max_iterations=100_000)
    assert res.interrupted and not res.solved and res.goal is None
    assert count[0] == 20  # not one call to the checker after the request
    # without a request the same search runs on (and solves MG-SU)
    interrupt.clear()
    free = _checker()
    done = (rrt(free, np.random.default_rng(1), max_iterations=100_000) if planner == "rrt"
            else hybrid_astar(free, max_iterations=100_000))
    assert done.solved and not done.interrupted and done.iterations > res.iterations


def test_a_request_stops_the_compiled_hybrid_astar_loop_at_its_next_return(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The compiled loop returns to Python every POP_BUDGET pops; a request is seen there and
    the loop is not entered again."""
    from muexact.planning.native import hybrid_astar_loop as loop

    monkeypatch.setattr(loop, "POP_BUDGET", 3)
    original = loop._search
    calls = [0]

    def search(*args):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 12:
            interrupt.request()
        return original(*args)

    monkeypatch.setattr(loop, "_search", search)
    checker = _checker()
    assert checker.kernel_binding() is not None  # the compiled loop runs
    with interrupt.deferred():
        res = hybrid_astar(checker, max_iterations=100_000)
    assert res.interrupted and not res.solved and res.goal is None
    assert calls[0] == 12  # no kernel call after the request
    assert 0 < res.iterations <= 12 * 3
    # the checker holds the tree grown so far, consistently
    assert checker.stats().accepted == len(checker.nodes) - 1 > 0
    interrupt.clear()
    done = hybrid_astar(_checker(), max_iterations=100_000)
    assert done.solved and not done.interrupted and done.iterations > res.iterations


def test_certify_path_stops_between_kernels_on_a_request() -> None:
    from muexact.planning.check.certify import certify_path

    s = builtin_scene("MG-SU")
    with interrupt.deferred():
        interrupt.request()
        with pytest.raises(KeyboardInterrupt):
            certify_path(s, [s.start], mode="endpoints", samples=100, mc_samples=100)


def test_plan_returns_an_interrupted_result(monkeypatch: pytest.MonkeyPatch) -> None:
    from muexact.planning import planner_api

    calls = [0]
    original = ChanceConstraintChecker.extend_many

    def extend_many(self, node, primitives):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 5:
            interrupt.request()
        return original(self, node, primitives)

    monkeypatch.setattr(ChanceConstraintChecker, "extend_many", extend_many)
    with interrupt.deferred():
        r = planner_api.plan("MG-SU", planner="hybrid-astar", p_max="0.1", mode="endpoints",
                             max_iterations=100_000)
    assert r.interrupted and not r.solved and r.p_coll is None and r.poses == ()
    assert r.to_json()["interrupted"] is True


def test_the_command_writes_a_valid_file_and_exits_130(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    original = ChanceConstraintChecker.extend_many
    calls = [0]

    def extend_many(self, node, primitives):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 5:
            interrupt.request()
        return original(self, node, primitives)

    monkeypatch.setattr(ChanceConstraintChecker, "extend_many", extend_many)
    out = tmp_path / "p.json"
    assert main(["plan", "BL", "--p-max", "0.25", "--max-iterations", "1000000", "-o",
                 str(out), "--json"]) == 130
    cap = capsys.readouterr()
    assert json.loads(cap.out)["interrupted"] is True
    assert cap.err == f"muexact plan: interrupted; wrote {out}\n"
    doc = json.loads(out.read_text())
    jsonschema.validate(doc, load_schema("muexact-poses-1"))
    assert doc["interrupted"] is True and doc["solved"] is False and doc["poses"] == []
    assert not interrupt.requested()  # the command forgets the request it answered


@pytest.mark.slow
def test_sigint_on_a_long_run_exits_130_without_a_traceback(tmp_path: Path) -> None:
    """Real Ctrl-C on real processes, at staggered moments (set-up, search), run side by side."""
    delays = (0.8, 1.4, 2.0, 2.6)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = []
    for k in range(len(delays)):
        out = tmp_path / f"p{k}.json"
        # RRT on BL never reaches the goal: 10^7 iterations would take minutes
        argv = [sys.executable, "-m", "muexact", "plan", "BL", "--p-max", "0.25",
                "--max-iterations", "10000000", "-o", str(out)]
        procs.append((subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                       stderr=subprocess.PIPE, text=True), out))
    t0 = time.monotonic()
    for (p, _), delay in zip(procs, delays, strict=True):
        time.sleep(max(0.0, t0 + delay - time.monotonic()))
        p.send_signal(signal.SIGINT)
    written = 0
    for p, out in procs:
        stdout, stderr = p.communicate(timeout=120)
        assert p.returncode == 130, (p.returncode, stdout, stderr)
        assert "Traceback" not in stderr and "Error" not in stderr, stderr
        assert not list(tmp_path.glob(f".{out.name}.tmp*"))  # no half-written temporary file
        if out.exists():  # written only when the signal came inside the run, and then whole
            doc = json.loads(out.read_text())
            jsonschema.validate(doc, load_schema("muexact-poses-1"))
            assert doc["interrupted"] is True and doc["poses"] == []
            assert "interrupted" in stdout
            written += 1
        else:
            assert stderr.strip() == "muexact: interrupted", stderr
    assert written >= 1


def test_compile_notice_goes_to_stderr_only_and_only_when_cold(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["plan", "MG-SU", "--p-max", "0.1", "--planner", "hybrid-astar", "--mode",
            "endpoints", "--seed", "2", "--json"]
    monkeypatch.setattr(jitcache, "is_cold", lambda spec: True)
    assert main(args) == 0
    cap = capsys.readouterr()
    assert cap.err == jitcache.MESSAGE
    json.loads(cap.out)  # stdout is still the JSON document alone
    # an argument error comes before any kernel: one line, the error, and no notice
    assert main(["plan", "MG-SU", "--p-max", "0.1", "--max-iterations", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "compiling" not in err
    monkeypatch.setattr(jitcache, "is_cold", lambda spec: False)
    assert main(args) == 0
    assert capsys.readouterr().err == ""


def test_cold_detection_reads_numba_s_cache_index(tmp_path: Path) -> None:
    """An empty cache directory is cold for every kernel; the warm cache is not."""
    from muexact.planning.planner_api import plan

    plan("MG-SU", planner="hybrid-astar", p_max="0.1", mode="endpoints", seed=2)  # fills it
    code = ("from muexact.planning.native import jitcache as j; "
            "ks = j.search_kernels('hybrid-astar') + j.CERTIFY_KERNELS; "
            "print([j.is_cold(k) for k in ks])")
    n = len(jitcache.search_kernels("hybrid-astar") + jitcache.CERTIFY_KERNELS)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    warm = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)
    cold = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          env={**env, "NUMBA_CACHE_DIR": str(tmp_path)}, timeout=120)
    assert warm.stdout.strip() == str([False] * n), warm.stderr
    assert cold.stdout.strip() == str([True] * n), cold.stderr
