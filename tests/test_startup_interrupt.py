"""Ctrl-C during a process's start-up (while the command line and its modules are imported):
exit 130 with one line on stderr, never a ``KeyboardInterrupt`` traceback or death by SIGINT
(issue 21, item 8).

The guard is the entry point's first statement (muexact/__main__.py). What runs before it is
the interpreter's own start (``site``), which no program can guard; so a test waits until the
entry module has been imported, seen through Python's ``-X importtime`` lines on stderr
(``PYTHONPROFILEIMPORTTIME``), then sends SIGINT after a delay."""

from __future__ import annotations

import os
import select
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import dump_grid

#: the console script beside this Python, else what it runs (the same two lines)
EXE = shutil.which("muexact", path=str(Path(sys.executable).parent))
COMMAND = [EXE] if EXE else [sys.executable, "-c", "import sys; from muexact.__main__ import "
                                                   "main; sys.exit(main())"]


def _interrupt_after_guard(args: list[str], delay: float) -> tuple[int, list[str], float]:
    """Start ``muexact ARGS``, wait for its entry module, sleep ``delay``, send SIGINT.

    Returns the exit code, stderr's lines other than import times, and the seconds from the
    start to the signal."""
    env = {**os.environ, "PYTHONPROFILEIMPORTTIME": "1"}
    t0 = time.perf_counter()
    proc = subprocess.Popen([*COMMAND, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env)
    assert proc.stderr is not None
    seen = b""
    deadline = time.monotonic() + 60
    while not any(line.endswith(b"| muexact.__main__") for line in seen.splitlines()):
        assert time.monotonic() < deadline, seen[-500:]
        ready, _, _ = select.select([proc.stderr], [], [], 1.0)
        if ready:
            chunk = os.read(proc.stderr.fileno(), 65536)
            assert chunk, "the process ended before importing its entry point"
            seen += chunk
    time.sleep(delay)
    sent = time.perf_counter() - t0
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=60)
    lines = [ln for ln in (seen + rest).decode(errors="replace").splitlines()
             if not ln.startswith("import time:")]
    return proc.returncode, lines, sent


@pytest.fixture(scope="module")
def grid_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, str]:
    folder = tmp_path_factory.mktemp("grid")
    inst, sol = folder / "g.json", folder / "s.json"
    dump_grid(demo_grid(), inst)
    sol.write_text('{"status": "feasible", "path": %s}' % [list(a) for a in demo_path()])
    return str(inst), str(sol)


@pytest.mark.parametrize("delay", [0.0, 0.003])
def test_ctrl_c_right_after_the_entry_point_is_exit_130(grid_files: tuple[str, str],
                                                        delay: float) -> None:
    # the first milliseconds: the command line and the check command still being imported
    code, lines, _ = _interrupt_after_guard(["check", *grid_files], delay)
    assert code == 130, lines
    assert lines == ["muexact: interrupted"]


@pytest.mark.slow
@pytest.mark.parametrize("args", [["plan", "MG-SU", "--planner", "rrt", "--p-max", "0.1"],
                                  ["oracle", "--planner", "muexact.oracle.examples:exact_planner",
                                   "--generate", "3", "--runs", "1"],
                                  ["--help"]])
@pytest.mark.parametrize("delay", [0.0, 0.02, 0.06, 0.15])
def test_ctrl_c_while_importing_any_command_is_exit_130(args: list[str], delay: float) -> None:
    # plan imports numpy and the kernels, the oracle the exact solvers, --help every command
    # module: a signal at any of these moments, before any output, is one line and 130 (or,
    # for the quick --help, the help printed and exit 0 when it was done first)
    code, lines, _ = _interrupt_after_guard(args, delay)
    assert not any("Traceback" in ln or "KeyboardInterrupt" in ln for ln in lines), lines
    if args == ["--help"] and code == 0:
        return
    assert code == 130, lines
    # a first run on a fresh machine may say, first, that it compiles the kernels or designs a
    # test (the documented one-line notices); then the one interrupted line
    said = [ln for ln in lines if not ln.startswith(("muexact: compiling", "muexact: designing"))]
    assert len(said) == 1 and said[0].endswith("interrupted"), lines


def test_the_command_line_hands_sigint_back_to_python(grid_files: tuple[str, str],
                                                      capsys: pytest.CaptureFixture) -> None:
    # once its own try is in place, the command line lets Ctrl-C be a KeyboardInterrupt again
    # (which each command turns into its own clean stop), not the start-up guard's hard exit
    from muexact import cli

    previous = signal.getsignal(signal.SIGINT)
    try:
        from muexact import __main__ as entry

        signal.signal(signal.SIGINT, entry._interrupted_at_start)
        assert cli.main(["check", *grid_files]) == 0
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    assert capsys.readouterr().out.endswith("valid\n")
