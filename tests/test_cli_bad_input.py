"""Bad input on every finished subcommand: one line on stderr naming the problem, exit code 2.

Each case runs the command line (:func:`muexact.cli.main`, in this process; two of them also as
``python -m muexact``) on realistic mistakes (missing or empty files, JSON of the wrong shape,
absurd numbers, unwritable or clashing outputs, special files, bad options) and checks that no
traceback appears and that none of the files the user had changed.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from muexact.cli import main
from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import dump_grid, grid_to_json
from reductions import CNF, reduce_cnf

GRID = {"format": "muexact-grid/1", "width": 3, "height": 1, "start": [0, 0], "goal": [[2, 0]],
        "p_max": "1/2", "maps": []}


def _grid(**change: object) -> str:
    return json.dumps({**GRID, **change})


def _reduced_with(**change: object) -> str:
    doc = grid_to_json(reduce_cnf(CNF(3, ((1, -2, 3), (-1, 2)))))
    doc["reduction"] = {**doc["reduction"], **change}
    return json.dumps(doc, default=str)


#: name -> file content, written into the case directory
FILES: dict[str, str] = {
    "inst.json": "",  # filled by the fixture (the demo grid)
    "sol.json": json.dumps({"status": "feasible", "path": [list(a) for a in demo_path()]}),
    "f.cnf": "p cnf 3 2\n1 -2 3 0\n-1 2 0\n",
    "empty.json": "",
    "list.json": "[1, 2]",
    "mal.json": "{not json",
    # one straight primitive of MG-HU (0.48 m): a path the robot can drive (issue 21, item 15)
    "poses.json": json.dumps({"format": "muexact-poses/1", "poses": [[1, 1, 0], [1.48, 1, 0]]}),
    "longint.json": '{"format": "muexact-grid/1", "width": ' + "9" * 5000 + "}",
    "infinity.json": '{"format": "muexact-grid/1", "p_max": Infinity}',
    "hugeexp.json": _grid(p_max=None).replace('"p_max": null', '"p_max": 1e999999999'),
    "hugeexp_sol.json": '{"status": "feasible", "path": [[0, 0]], "p_coll": "1e-999999999"}',
    "negw.json": _grid(width=-3),
    "strw.json": _grid(width="3"),
    "nanp.json": _grid(p_max="NaN"),
    "trunc.cnf": "p cnf 3 5\n1 -2 3 0\n-1 2 0\n",
    "badlit.cnf": "p cnf 3 1\n1 4 0\n",
    "red.json": _reduced_with(),
    "red_huge.json": _reduced_with(variables=10**30),
    "poses_nan.json": '{"poses": [[0, 0, "NaN"]]}',
    "poses_inf.json": '{"poses": [[0, 0, 1e400]]}',
    "huge.cnf": "p cnf 100000 1\n1 0\n",  # 20 bytes that once meant minutes of work
}

# (argv with {d} for the case directory, words the one-line message must contain)
CASES: list[tuple[str, str]] = [
    # check
    ("check {d}/missing.json {d}/sol.json", "missing.json: no such file"),
    ("check {d} {d}/sol.json", "is a directory"),
    ("check {d}/empty.json {d}/sol.json", "not valid JSON"),
    ("check {d}/list.json {d}/sol.json", "expected a JSON object"),
    ("check {d}/longint.json {d}/sol.json", "longint.json is not valid JSON"),
    ("check {d}/infinity.json {d}/sol.json", "infinity.json is not valid JSON (Infinity"),
    ("check {d}/hugeexp.json {d}/sol.json", "/p_max: '1e999999999' is not a number"),
    ("check {d}/negw.json {d}/sol.json", "/width: must be at least 1"),
    ("check {d}/strw.json {d}/sol.json", "/width: expected an integer"),
    ("check {d}/nanp.json {d}/sol.json", "/p_max: 'NaN' is not a number"),
    ("check {d}/inst.json {d}/hugeexp_sol.json", "/p_coll: '1e-999999999' is not a number"),
    ("check {d}/inst.json {d}/mal.json", "mal.json is not valid JSON"),
    # reduce
    ("reduce {d}/badlit.cnf -o {d}/out.json", "literal 4 is beyond the 3 declared variables"),
    ("reduce {d}/f.cnf -o {d}/f.cnf", "refusing to overwrite an input file"),
    ("reduce {d}/f.cnf -o {d}/no/dir/x.json", "does not exist"),
    ("reduce {d}/f.cnf -o {d}/out.json --render {d}/no/dir/x.svg", "does not exist"),
    ("reduce {d}/f.cnf -o {d}/out.json --render {d}/out.json", "refusing to overwrite"),
    ("reduce {d}/f.cnf -o {d}/out.json --render {d}/x.txt", "must be a .svg or .png"),
    # decode
    ("decode {d}/inst.json {d}/sol.json", "inst.json: /reduction: not a reduced instance"),
    ("decode {d}/red_huge.json {d}/sol.json", "red_huge.json: /width: a reduced instance"),
    ("decode {d}/red.json {d}/missing.json", "missing.json: no such file"),
    ("decode {d}/red.json {d}/list.json", "list.json: /: a solution is a JSON object"),
    # render
    ("render {d}/inst.json -o {d}/inst.json", "refusing to overwrite an input file"),
    ("render {d}/inst.json -o {d}/inst-link.svg", "refusing to overwrite an input file"),
    ("render {d}/inst.json --solution {d}/sol.json -o {d}/sol.json", "refusing to overwrite"),
    ("render {d}/inst.json -o {d}/no/dir/x.svg", "does not exist"),
    ("render {d}/inst.json -o {d}", "is a directory"),
    ("render {d}/inst.json -o {d}/x.svg --panels 0", "--panels: must be at least 1"),
    # oc
    ("oc --p-max 2 --true-p 0.1", "--p-max: must lie strictly between 0 and 1"),
    ("oc --p-max abc --true-p 0.1", "--p-max: 'abc' is not a number"),
    ("oc --p-max 1e999999999 --true-p 0.1", "--p-max: '1e999999999' is not a number"),
    ("oc --p-max 0.1 --true-p 1e-999999999", "'1e-999999999' is not a number"),
    ("oc --p-max 0.1 --true-p -0.1", "--true-p: must lie in [0, 1]"),
    ("oc --p-max 0.1 --true-p nan", "'nan' is not a number"),
    ("oc --p-max 0.1 --true-p 0.1 --half-width 0", "--half-width: must be positive"),
    ("oc --p-max 0.1 --true-p 0.1 --max-samples 100000000", "--max-samples: 100000000 exceeds"),
    ("oc --test designed --p-max 0.1 --true-p 0.1 --max-samples 100000", "exceeds the limit"),
    ("oc --p-max 0.1 --true-p 0.1 --region around", "not an option of the sprt test"),
    # plan (every case fails before any search)
    ("plan NOPE --p-max 0.1", "nor a built-in problem"),
    ("plan {d}/inst.json --p-max 0.1", '/format: expected "muexact-scene/1"'),
    ("plan MG-HU --p-max nan", "--p-max: 'nan' is not a number"),
    ("plan MG-HU --p-max 0.1 --seed -1", "seed: must be a non-negative integer"),
    ("plan MG-HU --p-max 0.1 --pool 0", "pool: must be a positive integer"),
    ("plan MG-HU --p-max 0.1 --pool 999999999999", "pool: 999999999999 worlds exceed"),
    ("plan MG-HU --p-max 0.1 --max-iterations 0", "--max-iterations: must be a positive integer"),
    ("plan MG-HU --p-max 0.1 -o {d}/no/dir/x.json", "does not exist"),
    ("plan MG-HU --p-max 0.1 -o {d}/p.png --plot {d}/p.png", "refusing to overwrite"),
    ("plan MG-HU --p-max 0.1 --plot {d}/no/dir/x.png", "does not exist"),
    # certify
    ("certify MG-HU {d}/poses.json --confidence 1.5", "confidence: must be strictly between"),
    ("certify MG-HU {d}/poses.json --seed -1", "seed: must be a non-negative integer"),
    ("certify MG-HU {d}/poses.json --samples 999999999999", "samples: 999999999999 exceeds"),
    ("certify MG-HU {d}/poses.json --mc-samples 999999999999", "--mc-samples: 999999999999"),
    ("certify MG-HU {d}/poses_nan.json", "/poses/0/2: expected a number"),
    ("certify MG-HU {d}/poses_inf.json", "/poses/0/2: expected a finite number"),
    ("certify MG-HU {d}/list.json", "expected a JSON object"),
    # special files: an input must be a regular file; an output never replaces one
    ("check {d}/fifo {d}/sol.json", "fifo: is not a regular file (a FIFO)"),
    ("check /dev/zero {d}/sol.json", "/dev/zero: is not a regular file (a character device)"),
    ("reduce {d}/fifo -o {d}/out.json", "fifo: is not a regular file"),
    ("reduce {d}/f.cnf -o {d}/fifo", "fifo: is a FIFO with no reader"),
    ("reduce {d}/f.cnf -o {d}/sock", "sock: is a socket; refusing to write into it"),
    ("render {d}/inst.json -o {d}/fifo.svg", "fifo.svg: is a FIFO with no reader"),
    ("plan MG-HU --p-max 0.1 -o {d}/fifo", "is a FIFO with no reader"),
    ("reduce {d}/f.cnf -o {d}/loop/x.json", "Too many levels of symbolic links"),
    # demo
    ("demo --out {d}/f.cnf", "exists and is not a directory"),
    ("demo --out {d}/f.cnf/sub", "cannot create the directory"),
    # issue 21: names the file system refuses, huge declared sizes, lenient numbers
    ("demo --out {d}/" + "x" * 300, "File name too long"),
    ("suite --out {d}/" + "x" * 300 + " --count 1", "File name too long"),
    ("oracle --suite {d}/" + "x" * 300 + " --planner muexact.oracle.examples:exact_planner",
     "File name too long"),
    ("reduce {d}/huge.cnf -o {d}/out.json", "declares 100000 variables, above the limit"),
    ("reduce {d}/huge.cnf --scene -o {d}/out.json", "declares 100000 variables"),
    ("suite --out {d}/s --count 1_0", "invalid int value: '1_0'"),
    ("solve {d}/inst.json --time-limit 1e400", "invalid number: '1e400'"),
    # argparse-level mistakes are one line and exit 2 as well
    ("plan MG-HU --p-max 0.1 --seed abc", "invalid int value"),
    ("", "muexact: error: a command is required"),
]

#: cases also run as a whole process (interpreter start, ``python -m``, exit status)
PROCESS_CASES = [CASES[0], CASES[-2]]


@pytest.fixture(scope="module")
def case_dir(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    d = tmp_path_factory.mktemp("bad")
    for name, text in FILES.items():
        (d / name).write_text(text)
    dump_grid(demo_grid(), d / "inst.json")
    (d / "inst-link.svg").hardlink_to(d / "inst.json")  # a picture written here would wreck it
    os.mkfifo(d / "fifo")  # no reader: reading or writing it would wait for ever
    os.mkfifo(d / "fifo.svg")
    (d / "loop").symlink_to("loop")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(d / "sock"))
    yield d
    sock.close()


def _digest(d: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in d.iterdir() if p.is_file()}


def _check_outcome(d: Path, before: dict[str, str], code: object, err: str, words: str) -> None:
    """The promise for bad input: exit 2, one line naming the problem, no file changed or left."""
    left = (d / "out.json").exists()
    (d / "out.json").unlink(missing_ok=True)  # so one failing case does not fail the next
    assert code == 2, (code, err)
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert words in err, err
    after = _digest(d)
    assert {k: after.get(k) for k in before} == before, "an input file changed"
    assert not left, "a failed command left an output behind"
    for name in ("fifo", "fifo.svg"):
        assert (d / name).is_fifo(), f"{name} was replaced"
    assert (d / "sock").is_socket() and (d / "loop").is_symlink()


@pytest.mark.parametrize("argv, words", CASES, ids=[c[0].replace("{d}/", "") for c in CASES])
def test_bad_input_is_one_line_and_exit_2(case_dir: Path, capsys: pytest.CaptureFixture[str],
                                          argv: str, words: str) -> None:
    before = _digest(case_dir)
    capsys.readouterr()
    try:
        code: object = main(argv.format(d=case_dir).split())
    except SystemExit as exc:  # argparse's own exit
        code = exc.code
    _check_outcome(case_dir, before, code, capsys.readouterr().err, words)


@pytest.mark.parametrize("argv, words", PROCESS_CASES, ids=["check-missing", "argparse-int"])
def test_bad_input_as_a_whole_process(case_dir: Path, argv: str, words: str) -> None:
    before = _digest(case_dir)
    r = subprocess.run([sys.executable, "-m", "muexact", *argv.format(d=case_dir).split()],
                       capture_output=True, text=True, timeout=60)
    _check_outcome(case_dir, before, r.returncode, r.stderr, words)


def test_truncated_dimacs_is_a_warning_not_an_error(tmp_path: Path) -> None:
    """Issue 3's contract: a clause count that differs from the header is a warning."""
    cnf = tmp_path / "trunc.cnf"
    cnf.write_text("p cnf 3 5\n1 -2 3 0\n-1 2 0\n")
    r = subprocess.run([sys.executable, "-m", "muexact", "reduce", str(cnf), "-o",
                        str(tmp_path / "out.json")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "warning" in r.stderr and "declares 5 clauses, the file holds 2 (truncated?)" in r.stderr
