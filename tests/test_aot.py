"""The ahead-of-time build of the kernels (``native.compiled`` / ``aot``) against numba's JIT.

The slow test makes a real build the way a user's first run does (a ``muexact plan`` process
starts it in the background), then runs the same plans and certifications with the kernels from
the build and from the JIT, each in its own process, and compares every output field but the
timings. The quick ones check the choice of engine: a stale or broken file, or ``MUEXACT_AOT=0``,
means the JIT.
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

from muexact.planning.native import aot, compiled

TIMINGS = {"time_s", "setup_s", "certify_s", "gate_s"}


def _env(cache: Path, on: bool) -> dict[str, str]:
    env = dict(os.environ)
    env["MUEXACT_AOT"] = "1" if on else "0"
    env["MUEXACT_CACHE_DIR"] = str(cache)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).resolve().parents[1]),
                                         env.get("PYTHONPATH", "")])
    return env


def _muexact(args: list[str], env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "muexact", *args], capture_output=True,
                          text=True, env=env, timeout=300, check=False)


def _without_timings(text: str) -> dict[str, object]:
    data = json.loads(text)
    return {k: v for k, v in data.items() if k not in TIMINGS}


@pytest.mark.slow
def test_a_first_run_builds_ahead_of_time_and_the_build_gives_the_jit_s_answers(
        tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    first = _muexact(["plan", "MG-SU", "--planner", "rrt", "--p-max", "0.1", "--json"],
                     _env(cache, True))
    assert first.returncode == 0, first.stderr
    built = sorted((cache / "aot").glob("_muexact_kernels_*"))
    assert any(p.name.endswith(".attempt") for p in built), built  # the build was started
    deadline = time.monotonic() + 240
    probe = ("import sys; from muexact.planning.native import compiled, kernels; "
             "print(compiled.active(), 'numba' in sys.modules, compiled.build_path().name)")
    while True:
        out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                             env=_env(cache, True), check=True).stdout.split()
        if out[0] == "True" or time.monotonic() > deadline:
            break
        time.sleep(2)
    assert out[:2] == ["True", "False"], out  # loaded from the build, numba never imported
    assert (cache / "aot" / out[2]).is_file()
    assert subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          env=_env(cache, False), check=True).stdout.split()[:2] == \
        ["False", "True"]

    runs = [["MG-HU", "rrt", "0.1", "swept"], ["MG-SU", "hybrid-astar", "0.1", "swept"],
            ["HG-HU", "hybrid-astar", "0.01", "endpoints"], ["BL", "rrt", "0.25", "endpoints"],
            ["MG-SU", "rrt", "0.25", "endpoints"], ["BL", "hybrid-astar", "0.25", "swept"]]
    for problem, planner, p_max, mode in runs:
        args = ["plan", problem, "--planner", planner, "--p-max", p_max, "--mode", mode,
                "--seed", "3", "--json"]
        built_run, jit_run = _muexact(args, _env(cache, True)), _muexact(args, _env(cache, False))
        assert built_run.returncode == jit_run.returncode, (built_run.stderr, jit_run.stderr)
        assert built_run.returncode in (0, 1) and built_run.stderr == ""
        assert _without_timings(built_run.stdout) == _without_timings(jit_run.stdout), args
    poses = tmp_path / "poses.json"
    assert _muexact(["plan", "MG-SU", "--planner", "rrt", "--p-max", "0.1", "-o", str(poses)],
                    _env(cache, False)).returncode == 0
    certified = [_muexact(["certify", "MG-SU", str(poses), "--json"], _env(cache, on))
                 for on in (True, False)]
    assert certified[0].returncode == certified[1].returncode == 0
    assert _without_timings(certified[0].stdout) == _without_timings(certified[1].stdout)

    # Ctrl-C inside a search whose kernels are the build's: exit 130, the file says interrupted
    out = tmp_path / "long.json"
    long_run = subprocess.Popen([sys.executable, "-m", "muexact", "plan", "BL", "--p-max", "0.25",
                                 "--max-iterations", "10000000", "-o", str(out)],
                                env=_env(cache, True), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    long_run.send_signal(signal.SIGINT)
    _, stderr = long_run.communicate(timeout=60)
    assert long_run.returncode == 130 and "Traceback" not in stderr, stderr
    assert json.loads(out.read_text())["interrupted"] is True


def test_the_jit_is_used_when_the_build_is_turned_off_missing_stale_or_broken(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "_loaded", {})
    monkeypatch.setenv("MUEXACT_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("MUEXACT_AOT", "1")
    assert compiled.build() is None  # nothing built in this cache
    path = compiled.build_path()
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not an extension module")
    monkeypatch.setattr(compiled, "_loaded", {})
    assert compiled.build() is None  # broken: the JIT, silently
    monkeypatch.setattr(compiled, "_loaded", {})
    monkeypatch.setenv("MUEXACT_AOT", "0")
    assert not compiled.enabled() and compiled.build() is None
    assert not aot.make_build_later()  # turned off: no background build either


def test_the_build_s_file_name_follows_the_sources_and_the_cache_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MUEXACT_CACHE_DIR", str(tmp_path))
    key = compiled.source_key()
    assert compiled.build_path().parent == tmp_path / "aot"
    assert compiled.module_name(key) in compiled.build_path().name
    monkeypatch.setattr(compiled, "MODULES", compiled.MODULES[:-1])  # other sources, other key
    assert compiled.source_key() != key


def test_a_recent_attempt_is_not_started_again(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "_loaded", {})
    monkeypatch.setenv("MUEXACT_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("MUEXACT_AOT", "1")
    target = compiled.build_path()
    target.parent.mkdir(parents=True)
    target.with_name(target.name + ".attempt").write_text("1 0\n")
    started: list[object] = []
    monkeypatch.setattr(aot.subprocess, "Popen", lambda *a, **k: started.append(a))
    assert not aot.make_build_later() and not started
    os.utime(target.with_name(target.name + ".attempt"), (0, 0))  # an hour and more ago
    assert aot.make_build_later() and len(started) == 1


def test_njit_here_is_numba_s_when_there_is_no_build() -> None:
    from numba.core.registry import CPUDispatcher

    @compiled.njit(cache=False)
    def twice(x: int) -> int:
        return 2 * x

    assert isinstance(twice, CPUDispatcher) and twice(21) == 42
    with pytest.raises(TypeError, match="keyword"):
        compiled.njit("int64(int64)")
