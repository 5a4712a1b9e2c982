"""The muexact command line: --help/--version, demo, check exit codes and one-line errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import dump_grid


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "muexact", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


@pytest.fixture()
def files(tmp_path: Path) -> tuple[Path, Path]:
    inst = tmp_path / "inst.json"
    dump_grid(demo_grid(), inst)
    sol = tmp_path / "sol.json"
    sol.write_text(json.dumps({"status": "feasible", "path": [list(a) for a in demo_path()],
                               "p_coll": "1/10", "cost": 10}))
    return inst, sol


def test_help_and_version() -> None:
    r = run("--help")
    assert r.returncode == 0 and "check" in r.stdout and "demo" in r.stdout
    r = run("--version")
    assert r.returncode == 0 and r.stdout.startswith("muexact ")


def test_check_valid(files: tuple[Path, Path]) -> None:
    inst, sol = files
    r = run("check", str(inst), str(sol))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "valid" in r.stdout
    r = run("check", str(inst), str(sol), "--json")
    out = json.loads(r.stdout)
    assert out["valid"] is True and out["p_coll"] == "1/10" and out["cost"] == 10
    assert {c["claim"] for c in out["claims"]} >= {"path is legal", "p_coll <= p_max"}


def test_check_failing_claim(files: tuple[Path, Path], tmp_path: Path) -> None:
    inst, _ = files
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"status": "feasible", "path": [[0, 0], [1, 1]]}))
    r = run("check", str(inst), str(bad), "--json")
    assert r.returncode == 1
    out = json.loads(r.stdout)
    assert out["valid"] is False
    assert out["claims"][0] == {"claim": "path is legal", "holds": False,
                                "detail": "step 1: [0, 0] -> [1, 1] is not a move to a 4-neighbour"}
    inf = tmp_path / "inf.json"
    inf.write_text(json.dumps({"status": "infeasible", "path": None}))
    r = run("check", str(inst), str(inf))
    assert r.returncode == 1 and "infeasibility is certified" in r.stdout


@pytest.mark.parametrize("content, words", [
    ("{not json", "not valid JSON"),
    ('{"format": "muexact-grid/9"}', "/format"),
    ('{"format": "muexact-grid/1", "width": 3, "height": 1, "start": [0, 0], "goal": [[2, 0]],'
     ' "p_max": "1/2", "maps": [{"scenarios": [{"p": "1/2"}]}]}', "/maps/0/scenarios"),
])
def test_check_bad_instance_one_line_exit_2(files: tuple[Path, Path], tmp_path: Path,
                                            content: str, words: str) -> None:
    _, sol = files
    inst = tmp_path / "x.json"
    inst.write_text(content)
    before = inst.read_text()
    r = run("check", str(inst), str(sol))
    assert r.returncode == 2
    assert words in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert inst.read_text() == before


def test_check_missing_file_and_bad_solution(files: tuple[Path, Path], tmp_path: Path) -> None:
    inst, _ = files
    r = run("check", str(inst), str(tmp_path / "nope.json"))
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr
    sol = tmp_path / "s.json"
    sol.write_text(json.dumps({"status": "maybe"}))
    r = run("check", str(inst), str(sol))
    assert r.returncode == 2 and "/status" in r.stderr
    r = run("check", str(inst))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_demo_writes_pictures(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    r = run("demo", "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "exact p_coll = 1/10" in r.stdout
    for name in ("demo-grid.json", "demo-grid.svg", "demo-grid.png", "demo-path.json"):
        assert (out / name).stat().st_size > 0
    # what demo wrote is itself checkable
    r = run("check", str(out / "demo-grid.json"), str(out / "demo-path.json"))
    assert r.returncode == 0


def test_demo_out_is_a_file(tmp_path: Path) -> None:
    f = tmp_path / "file"
    f.write_text("keep me")
    r = run("demo", "--out", str(f))
    assert r.returncode == 2 and f.read_text() == "keep me"


def test_no_command_is_one_line_on_stderr_and_exit_2() -> None:
    r = run()
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and "muexact: error: a command is required" in r.stderr
    assert "check" in r.stderr  # names the commands


ROOT = Path(__file__).resolve().parent.parent


def run_to(stdout: object, *args: str) -> subprocess.CompletedProcess[str]:
    """Run the command line with its standard output on ``stdout`` (a file or descriptor)."""
    return subprocess.run([sys.executable, "-m", "muexact", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, cwd=ROOT, timeout=120)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("which", ["help", "check", "solve", "demo"])
def test_full_stdout_is_one_line_and_exit_2(files: tuple[Path, Path], tmp_path: Path,
                                            which: str) -> None:
    inst, sol = files
    args = {"help": ["--help"], "check": ["check", str(inst), str(sol), "--json"],
            "solve": ["solve", str(inst), "--json"],
            "demo": ["demo", "--out", str(tmp_path / "d")]}[which]
    with open("/dev/full", "w") as full:
        r = run_to(full, *args)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1, r.stderr  # no traceback, no "Exception ignored"
    assert "cannot write to standard output (No space left on device)" in r.stderr


def test_closed_pipe_is_exit_1_silently(files: tuple[Path, Path]) -> None:
    inst, sol = files
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone, as after ``| head`` has read enough
    try:
        r = run_to(write_end, "solve", str(inst), "--json")
    finally:
        os.close(write_end)
    assert r.returncode == 1 and r.stderr == ""


def test_solution_to_dev_stdout(files: tuple[Path, Path], tmp_path: Path) -> None:
    inst, _ = files
    out = tmp_path / "out.txt"
    with open(out, "w") as f:
        r = run_to(f, "solve", str(inst), "-o", "/dev/stdout")
    assert r.returncode == 0, r.stderr
    text = out.read_text()  # the document, then the summary, in order, nothing overwritten
    doc, _, rest = text.partition("\n")
    assert json.loads(doc)["status"] == "feasible"
    assert rest.startswith("status: feasible") and "wrote /dev/stdout" in rest


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_output_to_a_device_writes_into_it(files: tuple[Path, Path], tmp_path: Path) -> None:
    inst, _ = files
    full, null = tmp_path / "full", tmp_path / "null"  # links here: a faulty writer would
    full.symlink_to("/dev/full")                        # replace them, not the devices
    null.symlink_to("/dev/null")
    r = run("solve", str(inst), "-o", str(full))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "full: No space left on device" in r.stderr
    r = run("solve", str(inst), "-o", str(null))
    assert r.returncode == 0, r.stderr
    assert full.is_symlink() and null.is_symlink()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []
