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
