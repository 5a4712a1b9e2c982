"""Hardening II (issue 21): numeric flags, long and strange names, output folders, concurrent
sweeps and huge declared sizes, each refused in one line with exit 2 where it lives."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import pytest

from muexact import rationals
from muexact.cli import build_parser, main


def _actions(parser: argparse.ArgumentParser, prefix: str = "muexact") -> list[tuple[str, Any]]:
    out = []
    for action in parser._actions:  # argparse keeps its actions there; no public accessor
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out += _actions(sub, f"{prefix} {name}")
        else:
            out.append((f"{prefix} {'/'.join(action.option_strings) or action.dest}", action))
    return out


def test_every_numeric_flag_goes_through_the_number_reader() -> None:
    """Item 5's audit, on the real parser: no flag is read by Python's lenient ``int``/``float``
    (which take ``1_000``, ``٣``, ``nan``, ``1e400``); the number types are rationals'."""
    typed = [(name, a.type) for name, a in _actions(build_parser()) if a.type is not None]
    lenient = [name for name, t in typed if t in (int, float)]
    assert not lenient, lenient
    assert {t for _, t in typed} <= {rationals.int_arg, rationals.float_arg}, typed
    assert len(typed) >= 25  # the audit saw the flags (seeds, counts, seconds of every command)


@pytest.mark.parametrize("text", ["1_000", "٣", " ", "", "0x10", "+", "1.0", "1e3",
                                  "9" * 41, "\ud800"])
def test_an_integer_flag_refuses_what_int_would_read_or_choke_on(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match="^invalid int value: "):
        rationals.int_arg(text)


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "1e400", "1e-99999", "1/0", "0x1",
                                  "1e13", "٣"])
def test_a_real_flag_refuses_what_float_would_read(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match="^invalid number: "):
        rationals.float_arg(text)


def test_the_number_types_read_what_they_should() -> None:
    assert [rationals.int_arg(t) for t in ("0", "-3", " 12 ", "9" * 40)] == [0, -3, 12,
                                                                             10**40 - 1]
    assert [rationals.float_arg(t) for t in ("0.5", "1/4", "1e-9999", "-2")] == [0.5, 0.25, 0.0,
                                                                                  -2.0]


#: (argv, words the one line must contain)
FLAG_CASES = [
    ("bench table1 --out {d}/t --instances 1 --problems BL --primitive-duration 1e-9999",
     "--primitive-duration: '1e-9999': exponent -9999 beyond +-100"),
    ("bench table1 --out {d}/t --instances 1 --problems BL --primitive-duration 1e-5",
     "must lie in [0.001, 10] seconds"),
    ("bench table1 --out {d}/t --instances 1 --problems BL --p-max 1e-9999", "--p-max"),
    ("plan MG-HU --p-max 0.1 --seed 1_0", "argument --seed: invalid int value: '1_0'"),
    ("suite --out {d}/s --count ٣", "argument --count: invalid int value"),
    ("solve {d}/g.json --time-limit 1e400", "argument --time-limit: invalid number: '1e400'"),
    ("oracle --generate 1 --planner muexact.oracle.examples:exact_planner --timeout nan",
     "argument --timeout: invalid number: 'nan'"),
    ("check {d}/g.json {d}/g.json --budget inf", "argument --budget: invalid number: 'inf'"),
    ("certify MG-HU {d}/p.json --confidence nan", "argument --confidence: invalid number"),
    # found by the "sizes" fuzz kind: an OverflowError deep in multiprocessing, and two hangs
    ("bench table1 --out {d}/t --instances 1 --problems BL --workers 99999999999",
     "--workers: 99999999999 is above the limit of 1024"),
    ("suite --out {d}/s --count 99999999999", "--count: 99999999999 is above the limit of"),
    ("suite --out {d}/s --max-side 1000000", "--max-side: 1000000 is above the limit of 64"),
]


@pytest.mark.parametrize("argv, words", FLAG_CASES, ids=[c[0][:60] for c in FLAG_CASES])
def test_bad_numeric_flags_are_one_line_and_exit_2(tmp_path: Path, argv: str, words: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "g.json").write_text("{}")
    (tmp_path / "p.json").write_text("{}")
    capsys.readouterr()
    try:
        code: object = main(argv.format(d=tmp_path).split())
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err, (code, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.json", "p.json"]


# --- item 2: names the file system refuses; item 7: names that would split a line ---------------

LONG = "x" * 300  # above NAME_MAX (255 bytes) of every common Linux file system

#: commands whose path arguments are each given a name too long for the file system
LONG_NAME_CASES = [
    "demo --out {d}/" + LONG,
    "demo --out {d}/" + LONG + "/sub",
    "suite --out {d}/" + LONG + " --count 1",
    "bench table1 --out {d}/" + LONG + " --instances 1 --problems BL",
    "oracle --suite {d}/" + LONG + " --planner muexact.oracle.examples:exact_planner",
    "oracle --generate 1 --planner muexact.oracle.examples:exact_planner -o {d}/" + LONG,
    "check {d}/" + LONG + " {d}/" + LONG,
    "solve {d}/g.json -o {d}/" + LONG,
    "reduce {d}/" + LONG + " -o {d}/x.json",
    "render {d}/g.json -o {d}/" + LONG + ".svg",
    "plan MG-HU --p-max 0.1 --max-iterations 5 -o {d}/" + LONG,
    "certify MG-HU {d}/" + LONG,
    "witness {d}/" + LONG + " {d}/" + LONG + " -o {d}/x.json",
]


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[object, str]:
    capsys.readouterr()
    try:
        code: object = main(argv)
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("argv", LONG_NAME_CASES, ids=[c.split()[0] + "-" + str(i)
                                                       for i, c in enumerate(LONG_NAME_CASES)])
def test_a_name_too_long_is_one_line_and_exit_2(tmp_path: Path, argv: str,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    from muexact.exact.examples import demo_grid
    from muexact.exact.gridio import dump_grid

    dump_grid(demo_grid(), tmp_path / "g.json")
    code, err = _run(argv.format(d=tmp_path).split(), capsys)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, (code, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.json"]


#: names that would split a line or hide in it: newline, carriage return, tab, quotes, a line
#: separator (a byte that is not UTF-8 is the whole-process test below)
ODD_NAMES = ["a\nb.json", "a\rb.json", "a\tb.json", "it's.json", 'say "x".json',
             "line\u2028sep.json"]


@pytest.mark.parametrize("name", ODD_NAMES, ids=[ascii(n) for n in ODD_NAMES])
def test_a_strange_name_stays_on_one_line_and_is_quoted(tmp_path: Path, name: str,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    import os

    from muexact import errors

    d = str(tmp_path)
    os.mkdir(os.path.join(d, "sub" + name))  # a folder of that name, for the missing-file case
    for argv in (["check", f"{d}/{name}", f"{d}/{name}"],
                 ["solve", f"{d}/{name}", "-o", f"{d}/x.json"],
                 ["reduce", f"{d}/f.cnf", "-o", f"{d}/no{name}/x.json"],
                 ["certify", "MG-HU", f"{d}/sub{name}"],
                 ["demo", "--out", f"{d}/sub{name}/deeper/" + LONG]):
        if argv[0] == "reduce":
            (tmp_path / "f.cnf").write_text("p cnf 1 1\n1 0\n")
        code, err = _run(argv, capsys)
        # failures reported in ASCII: pytest-xdist cannot send a lone surrogate between processes
        if not (code == 2 and err.count("\n") == 1 and err.endswith("\n")):
            pytest.fail(ascii(("not one line and exit 2", argv, code, err)), pytrace=False)
        if not err[:-1].isprintable():
            pytest.fail(ascii(("an unprintable character", err)), pytrace=False)
        if repr(name)[1:-1].replace("\\'", "'") not in err:
            pytest.fail(ascii(("the name is not shown quoted", name, err)), pytrace=False)
    assert errors.quote(name) != name  # every one of these names is quoted
    assert errors.quote("plain-name_1.json") == "plain-name_1.json"
    assert str(errors.InputError("x", "one\ntwo")) == "x: one\\ntwo"  # one line, escaped


def test_a_name_with_a_byte_that_is_not_utf8_is_one_line(tmp_path: Path) -> None:
    """As a shell passes it: the raw byte 0xff in argv, read back by Python as a lone surrogate,
    shown escaped (a whole process, so the bytes are real)."""
    import subprocess
    import sys

    bad = bytes(tmp_path) + b"/bad\xff\nname.json"
    for argv in ([b"check", bad, bad], [b"demo", b"--out", bad + b"/" + LONG.encode()]):
        r = subprocess.run([sys.executable.encode(), b"-m", b"muexact", *argv],
                           capture_output=True, timeout=120)
        assert r.returncode == 2 and r.stderr.count(b"\n") == 1, r.stderr
        assert b"bad\\udcff\\nname.json" in r.stderr and b"\xff" not in r.stderr, r.stderr


# --- item 11: one rule for every output folder ------------------------------------------------

def test_the_output_folder_rule(tmp_path: Path) -> None:
    """Missing: made (with its parents); empty: used; non-empty: refused unless forced, and a
    forced write leaves the other files alone; a resumable sweep folder is its caller's."""
    from muexact import files
    from muexact.errors import InputError

    new = tmp_path / "a" / "b"
    assert files.output_folder(new, "demo") == str(new) and new.is_dir()
    files.output_folder(new, "demo")  # still empty: used again
    (new / "demo-grid.json").write_text("{}")
    with pytest.raises(InputError, match="the folder is not empty; muexact demo refuses to "
                                         "write into it \\(use --force"):
        files.output_folder(new, "demo")
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("keep")
    with pytest.raises(InputError, match=r"\(use another folder\)"):
        files.output_folder(user, "bench table1", force=None, own="manifest.json")
    files.output_folder(user, "suite", force=True)
    assert (user / "notes.txt").read_text() == "keep"
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "manifest.json").write_text("{}")
    files.output_folder(sweep, "bench table1", force=None, own="manifest.json")
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="exists and is not a directory"):
        files.output_folder(tmp_path / "file", "demo")


@pytest.mark.parametrize("argv", [["demo", "--out"], ["suite", "--count", "1", "--out"],
                                  ["bench", "table1", "--instances", "1", "--problems", "BL",
                                   "--planners", "rrt", "--tests", "sprt", "--p-max", "0.25",
                                   "--no-plots", "--out"]],
                         ids=["demo", "suite", "bench"])
def test_no_command_writes_into_a_users_folder(tmp_path: Path, argv: list[str],
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """The campaign's case: ``demo --out DIR`` replaced a user's ``demo-grid.json``; now every
    folder command refuses a non-empty folder it did not write, before any work."""
    user = tmp_path / "mine"
    user.mkdir()
    for name in ("demo-grid.json", "answers.json", "table1.md"):  # names they write
        (user / name).write_text("the user's")
    code, err = _run([*argv, str(user)], capsys)
    assert code == 2 and err.count("\n") == 1 and "refuses to write into it" in err, err
    assert sorted(p.name for p in user.iterdir()) == ["answers.json", "demo-grid.json",
                                                      "table1.md"]
    assert all(p.read_text() == "the user's" for p in user.iterdir())


# --- item 4: two sweeps into one folder -------------------------------------------------------

BENCH = ["bench", "table1", "--instances", "2", "--problems", "BL", "--planners", "rrt",
         "--tests", "sprt", "--p-max", "0.25", "--no-plots", "--out"]

#: a second process that holds a folder as a running sweep does, until its stdin closes
HOLDER = ("import sys; from muexact import files\n"
          "with files.held_folder(sys.argv[1], 'bench table1'):\n"
          "    print('held', flush=True); sys.stdin.read()\n")


def _muexact(*argv: str) -> Any:
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "muexact", *argv], capture_output=True,
                          text=True, timeout=300)


def test_a_sweep_into_a_folder_held_by_another_process_is_refused(tmp_path: Path) -> None:
    """Two real processes: while one holds the folder, ``bench table1`` into it exits 2 in one
    line and appends nothing; once the holder ends (here killed with SIGKILL, the worst exit) the
    same command runs."""
    import signal
    import subprocess
    import sys

    out = tmp_path / "t1"
    first = _muexact(*BENCH, str(out))  # a sweep of 2 plans, its last row then dropped: the
    assert first.returncode == 0, first.stderr  # same command would resume with one plan
    lines = (out / "runs.csv").read_text().splitlines(keepends=True)
    (out / "runs.csv").write_text("".join(lines[:-1]))
    runs = (out / "runs.csv").read_bytes()
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        second = _muexact(*BENCH, str(out))
        assert second.returncode == 2, second.stderr
        assert second.stderr.count("\n") == 1 and "is in use by another muexact bench table1" \
            in second.stderr, second.stderr
        assert (out / "runs.csv").read_bytes() == runs
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    third = _muexact(*BENCH, str(out))
    assert third.returncode == 0 and "1 plans run now" in third.stdout, third.stderr
    keys = [tuple(r.split(",")[:7]) for r in (out / "runs.csv").read_text().splitlines()]
    assert keys == [tuple(r.split(",")[:7]) for r in lines]  # the same plans, each once


def test_held_folder_nests_in_one_process_and_refuses_another(tmp_path: Path) -> None:
    import subprocess
    import sys

    from muexact import files

    with files.held_folder(tmp_path, "bench table1"):
        with files.held_folder(tmp_path, "bench table1"):  # the same process: no self-deadlock
            r = subprocess.run([sys.executable, "-c", HOLDER, str(tmp_path)], input="",
                               capture_output=True, text=True, timeout=120)
            assert r.returncode == 1 and "is in use by another muexact" in r.stderr
    r = subprocess.run([sys.executable, "-c", HOLDER, str(tmp_path)], input="",
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout == "held\n", r.stderr


def test_the_table_counts_a_plan_once_even_in_a_runs_file_damaged_by_hand(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """runs.csv with every row repeated (as two interleaved sweeps wrote it before the lock)
    gives the table of the clean file, and a warning."""
    out = tmp_path / "t1"
    code, err = _run([*BENCH, str(out)], capsys)
    assert code == 0, err
    clean = (out / "table1.csv").read_text()
    lines = (out / "runs.csv").read_text().splitlines(keepends=True)
    (out / "runs.csv").write_text("".join(lines + lines[1:] + lines[1:2]))
    code, err = _run([*BENCH, str(out)], capsys)
    assert code == 0, err
    assert "runs.csv repeats 3 plans; each is counted once" in err
    assert (out / "table1.csv").read_text() == clean


# --- item 6: huge declared sizes ------------------------------------------------------------------

@pytest.mark.parametrize("header, words", [
    ("p cnf 100000 1", "declares 100000 variables, above the limit of 10000"),
    ("p cnf 3 99999999999", "declares 99999999999 clauses, above the limit of 20000"),
    ("p cnf " + "9" * 40 + " 1", "is not an integer"),
    ("p cnf 1_000 1", "is not an integer"),
])
@pytest.mark.parametrize("scene", [False, True], ids=["grid", "scene"])
def test_a_huge_declared_size_is_refused_before_any_work(
        tmp_path: Path, header: str, words: str, scene: bool,
        capsys: pytest.CaptureFixture[str]) -> None:
    """The campaign's 20-byte file declaring 100 000 variables ran for minutes: the header is
    checked against the documented limits before a clause is read."""
    (tmp_path / "f.cnf").write_text(header + "\n1 0\n")
    code, err = _run(["reduce", str(tmp_path / "f.cnf"), *(["--scene"] if scene else []),
                      "-o", str(tmp_path / "out.json")], capsys)
    assert code == 2 and err.count("\n") == 1 and "f.cnf: line 1: " in err and words in err, err
    assert not (tmp_path / "out.json").exists()


def test_the_limits_hold_in_the_library_too() -> None:
    from muexact.errors import InputError
    from reductions import CNF, reduce_cnf, sat_to_scene
    from reductions.dimacs import MAX_CLAUSES, MAX_VARIABLES

    with pytest.raises(InputError, match="10001 variables, above the limit of 10000"):
        reduce_cnf(CNF(MAX_VARIABLES + 1, ()))
    with pytest.raises(InputError, match="20001 clauses, above the limit of 20000"):
        reduce_cnf(CNF(1, ((1,),) * (MAX_CLAUSES + 1)))
    with pytest.raises(InputError, match="2001 clauses, above the limit of 2000"):
        sat_to_scene.reduce_cnf_to_scene(CNF(1, ((1,),) * (sat_to_scene.SCENE_MAX_CLAUSES + 1)))
    with pytest.raises(InputError, match="more than 20 distinct literals"):
        sat_to_scene.reduce_cnf_to_scene(CNF(21, (tuple(range(1, 22)),)))
    assert reduce_cnf(CNF(3, ((1, -2),) * 5)).width == 1 + 18 + 10 + 20  # below: built
