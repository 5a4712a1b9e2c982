"""The exact-solver section of ``muexact demo``: solve the demo grid, check every certificate."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path


def section(out_dir: Path, write: Callable[[str], None]) -> int:
    """Solve ``demo_grid()`` for all three objectives and an infeasible variant; 0 when all check.

    Each answer is written to ``out_dir`` and verified by ``muexact.exact.check`` (certificates
    included: flood fills, exact risk, the RUP check of the DRUP proof).
    """
    from muexact import jsonio
    from muexact.exact.check import check_solution
    from muexact.exact.examples import demo_grid
    from muexact.exact.gridio import dump_grid
    from muexact.exact.solvers import solve
    from muexact.exact.solvers.clauses import describe_proof

    problem = demo_grid()
    tight = dataclasses.replace(problem, p_max=Fraction(1, 20))
    write("== exact solvers: muexact solve on the demo grid, every answer checked\n")
    status = 0
    runs = [(problem, "feasible", "demo-solve-feasible.json", "feasible"),
            (problem, "min-cost", "demo-solve-min-cost.json", "feasible"),
            (problem, "min-risk", "demo-solve-min-risk.json", "feasible"),
            (tight, "feasible", "demo-solve-infeasible.json", "infeasible")]
    dump_grid(tight, out_dir / "demo-grid-tight.json")
    for prob, objective, name, expected in runs:
        sol = solve(prob, objective=objective, method="auto")
        report = check_solution(prob, sol)
        jsonio.write_text(out_dir / name, jsonio.dumps(sol.to_json()))
        what = (f"{sol.cost} moves, p_coll = {sol.p_coll}" if sol.path is not None
                else "no path")
        cert = sol.certificate
        cert_text = (f"; certificate: {len(cert['clauses'])} clauses, "
                     f"{describe_proof(cert)}" if cert else "")
        write(f"   {objective:8s} p_max = {prob.p_max}: {sol.status} ({sol.method}), {what}"
              f"{', optimal' if sol.optimal else ''}{cert_text}\n")
        for c in report.claims:
            mark = "ok  " if c.holds else "FAIL"
            write(f"      {mark} {c.claim}{': ' + c.detail if c.detail else ''}\n")
        for n in report.notes:
            write(f"      note {n}\n")
        if not report.valid or sol.status != expected:
            status = 1
    write(f"   wrote {out_dir / 'demo-grid-tight.json'} and the four solutions "
          f"{out_dir / 'demo-solve-*.json'}\n")
    return status
