"""Each command imports only what it needs (issue 25, item 3): the parser is built for the one
command that runs, and ``check``, ``solve`` and every ``--help`` load none of the heavy
libraries. Seen in real processes (``sys.modules`` when the command ends): an import budget,
not a timing."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from muexact.cli import SUBCOMMANDS, build_parser, command_named
from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import dump_grid

EXE = shutil.which("muexact", path=str(Path(sys.executable).parent))
HEAVY = ("numpy", "numba", "scipy", "matplotlib", "shapely", "networkx", "llvmlite", "tqdm")


#: runs the command line as the console script does, then lists sys.modules at exit
RUN = """
import atexit, json, sys
out, sys.argv = sys.argv[1], ["muexact", *sys.argv[2:]]
atexit.register(lambda: open(out, "w").write(json.dumps(sorted(sys.modules))))
from muexact.__main__ import main
raise SystemExit(main())
"""


def _imported(args: list[str], folder: Path) -> tuple[int, set[str]]:
    """The exit code of ``muexact ARGS`` and every module loaded when it ended."""
    listing = folder / "modules.json"
    out = subprocess.run([sys.executable, "-c", RUN, str(listing), *args], capture_output=True,
                         text=True, timeout=120)
    mods = set(json.loads(listing.read_text()))
    assert "muexact.cli" in mods, out.stderr[-500:]
    return out.returncode, mods


@pytest.fixture(scope="module")
def grid_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, str]:
    folder = tmp_path_factory.mktemp("grid")
    inst, sol = folder / "g.json", folder / "s.json"
    dump_grid(demo_grid(), inst)
    sol.write_text('{"status": "feasible", "path": %s}' % [list(a) for a in demo_path()])
    return str(inst), str(sol)


def _heavy(mods: set[str]) -> list[str]:
    return sorted(m for m in mods if m.split(".")[0] in HEAVY)


def _commands(mods: set[str]) -> list[str]:
    return sorted(m for m in mods if m.startswith("muexact.commands."))


def test_check_help_imports_only_the_check_command(tmp_path: Path) -> None:
    code, mods = _imported(["check", "--help"], tmp_path)
    assert code == 0
    assert _heavy(mods) == []
    assert _commands(mods) == ["muexact.commands.check"]


def test_a_small_check_and_solve_import_no_heavy_library(grid_files: tuple[str, str],
                                                        tmp_path: Path) -> None:
    code, mods = _imported(["check", *grid_files], tmp_path)
    assert code == 0 and _heavy(mods) == [] and "pysat" not in {m.split(".")[0] for m in mods}
    code, mods = _imported(["solve", grid_files[0]], tmp_path)
    assert code == 0 and _heavy(mods) == []


def test_the_top_level_help_lists_every_command_and_loads_no_library(tmp_path: Path) -> None:
    code, mods = _imported(["--help"], tmp_path)
    assert code == 0 and _heavy(mods) == []
    out = subprocess.run([EXE or sys.executable, *([] if EXE else ["-m", "muexact"]), "--help"],
                         capture_output=True, text=True, timeout=60).stdout
    for name in SUBCOMMANDS:
        assert f"    {name} " in out or f"    {name}\n" in out, name


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_the_one_command_parser_is_the_full_parsers_part(name: str) -> None:
    # the parser built for one command has that command's arguments exactly as the full one
    full, one = build_parser(), build_parser(name)

    def options(parser: object, command: str) -> list[tuple[object, ...]]:
        sub = next(a for a in parser._actions if a.dest == "command")  # type: ignore[attr-defined]
        p = sub.choices[command]
        return [(tuple(a.option_strings), a.dest, a.default, a.required, a.help)
                for a in p._actions]

    assert options(one, name) == options(full, name)
    assert set(next(a for a in one._actions if a.dest == "command").choices) == set(SUBCOMMANDS)


def test_the_command_is_the_first_word_that_is_not_an_option() -> None:
    assert command_named(["check", "--json", "a", "b"]) == "check"
    assert command_named(["--", "solve", "g.json"]) == "solve"
    assert command_named(["--help"]) is None and command_named([]) is None
