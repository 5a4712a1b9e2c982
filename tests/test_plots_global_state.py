"""A library call never changes matplotlib's global state (issue 21, item 18): every plotting
module draws on a ``matplotlib.figure.Figure``, with no pyplot and no backend switch."""

from __future__ import annotations

import ast
from pathlib import Path

import matplotlib
import pytest

from muexact.experiments.table1.plots import write_table1_plot

ROOT = Path(__file__).resolve().parent.parent


def _cell(test: str, solved: float) -> dict[str, object]:
    return {"test": test, "solved_percent": solved, "instances": 20, "p_max": "0.1",
            "problem": "BL", "planner": "rrt", "paper_solved_percent": 50.0,
            "paper_p_coll_mean": 0.05, "p_coll_mean": 0.06, "p_coll_std": 0.01,
            "time_s_mean": 0.2, "paper_time_s_mean": 3.0}


def test_write_table1_plot_keeps_the_callers_backend_and_settings(tmp_path: Path) -> None:
    before = matplotlib.rcParams["backend"]
    try:
        matplotlib.use("pdf")  # a backend the user chose (a notebook's would be inline)
        params = dict(matplotlib.rcParams)
        out = tmp_path / "t.png"
        write_table1_plot(out, [_cell("SPRT", 40.0), _cell("Z-test", 70.0)])
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert matplotlib.get_backend() == "pdf"
        assert dict(matplotlib.rcParams) == params
    finally:
        matplotlib.use(before)


def _global_calls(path: Path) -> list[str]:
    """``matplotlib.use(...)``, ``pyplot`` imports and ``rcParams`` writes in one source file."""
    bad = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and node.func.attr in ("use", "rc", "rcdefaults") \
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "matplotlib":
            bad.append(f"line {node.lineno}: matplotlib.{node.func.attr}()")
        elif isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
            if any("pyplot" in n or n == "pylab" for n in names):
                bad.append(f"line {node.lineno}: imports pyplot")
        elif isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store) \
                and isinstance(node.value, ast.Attribute) and node.value.attr == "rcParams":
            bad.append(f"line {node.lineno}: writes rcParams")
    return bad


def test_the_checker_sees_a_backend_switch(tmp_path: Path) -> None:
    f = tmp_path / "m.py"
    f.write_text("import matplotlib\nmatplotlib.use('Agg')\nfrom matplotlib import pyplot\n"
                 "matplotlib.rcParams['font.size'] = 3\n")
    assert len(_global_calls(f)) == 3


@pytest.mark.parametrize("package", ["muexact", "reductions"])
def test_no_library_module_touches_matplotlibs_global_state(package: str) -> None:
    bad = {str(p.relative_to(ROOT)): b for p in sorted((ROOT / package).rglob("*.py"))
           if (b := _global_calls(p))}
    assert not bad, bad
