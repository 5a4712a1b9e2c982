"""The exact solvers' modules import one another one way only (imports inside functions count),
each stays under 500 lines, and the command line's option lists are the library's names."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import muexact.solvers

SOLVERS = Path(muexact.solvers.__file__).parent


def _imports(path: Path) -> set[str]:
    """The ``muexact.solvers`` modules ``path`` imports anywhere (top level or in a function)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for n in names:
            if n == "muexact.solvers":
                out.add("__init__")
            elif n.startswith("muexact.solvers."):
                mod = n.split(".")[2]
                if (SOLVERS / f"{mod}.py").exists():
                    out.add(mod)
    out.discard(path.stem)
    return out


def test_no_import_cycles_between_solver_modules() -> None:
    graph = {p.stem: _imports(p) for p in SOLVERS.glob("*.py")}
    assert "risk" in graph["clauses"] and "graph" in graph["reach"]  # the parser sees imports
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(m: str, trail: list[str]) -> None:
        state[m] = 1
        for d in sorted(graph[m]):
            assert state.get(d) != 1, f"import cycle: {' -> '.join([*trail, m, d])}"
            if d not in state:
                visit(d, [*trail, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_solver_modules_are_short() -> None:
    long = {p.name: n for p in SOLVERS.glob("*.py")
            if (n := len(p.read_text().splitlines())) > 500}
    assert not long


def test_names_come_from_one_place() -> None:
    from muexact import names
    from muexact.commands import solve as solve_cmd
    from muexact.solvers import BNB_SHAPES, METHODS

    assert METHODS is names.METHODS and BNB_SHAPES is names.BNB_SHAPES
    import argparse

    p = argparse.ArgumentParser()
    solve_cmd.add_arguments(p)
    choices = {a.dest: tuple(a.choices) for a in p._actions if a.choices}
    assert choices == {"objective": names.OBJECTIVES, "method": names.METHODS,
                       "sat_solver": names.SAT_SOLVERS}


def test_the_command_line_reads_names_without_numpy() -> None:
    code = ("import sys, argparse; from muexact.commands import solve; "
            "solve.add_arguments(argparse.ArgumentParser()); "
            "print('numpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=Path(__file__).resolve().parent.parent)
    assert out.stdout.strip() == "False"


def test_certificate_format_written_is_the_one_read() -> None:
    # two definitions until the name lives in one module both can import (see the report)
    from muexact import certificate
    from muexact.solvers import clauses

    assert clauses.FORMAT == certificate.FORMAT
