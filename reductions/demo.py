"""The reduction's section of ``muexact demo``: the paper's example formula, end to end."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path


def section(out: Path, write: Callable[[str], None]) -> int:
    """Reduce ``c1 = x1 ∨ ¬x2 ∨ ¬x3, c2 = ¬x1 ∨ ¬x2 ∨ x3``, map a model to a checked path, decode
    it back, and draw it; returns 0 when every check passes.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:  # doctest: +SKIP
    ...     section(Path(d), print)
    0
    """
    from muexact import jsonio
    from muexact.exact.check import check_solution
    from muexact.exact.gridio import dump_grid
    from reductions import CNF, path_to_assignment, reduce_cnf, witness_solution
    from reductions.picture import render as render_grid

    cnf = CNF(3, ((1, -2, -3), (-1, -2, 3)))
    problem = reduce_cnf(cnf, name="the paper's example (Fig. 4)")
    write(f"== 3-SAT -> MUFPP-S: c1 = x1 ∨ ¬x2 ∨ ¬x3, c2 = ¬x1 ∨ ¬x2 ∨ x3 -> "
          f"{problem.width} x {problem.height} grid, {len(problem.maps)} maps, "
          f"p_max = {problem.p_max}\n")
    sol = witness_solution(problem, [1, -2, 3])
    report = check_solution(problem, sol)
    decoded = path_to_assignment(problem, sol.path or ())
    write(f"   model v 1 -2 3 0 -> path of {report.cost} moves, exact p_coll = {report.p_coll}: "
          f"{'valid' if report.valid else 'INVALID'}\n")
    write(f"   the path decodes to {decoded.dimacs()}\n")
    dump_grid(problem, out / "reduction-example.json")
    jsonio.write_text(out / "reduction-example.sol.json", jsonio.dumps_pretty(sol.to_json()))
    render_grid(problem, out / "reduction-example.png", path=sol.path,
                title="c1 = x1 ∨ ¬x2 ∨ ¬x3, c2 = ¬x1 ∨ ¬x2 ∨ x3; path of x1 = 1, x2 = 0, x3 = 1")
    write(f"   wrote {out / 'reduction-example.json'}, {out / 'reduction-example.sol.json'}, "
          f"{out / 'reduction-example.png'}\n")
    ok = report.valid and decoded.values == (True, False, True)
    return 0 if ok else 1
