"""The exact pipeline against CaDiCaL on the formula (issue 25, item 4), both sides in one run.

Run: ``python benchmarks/bench_pipeline.py [--sizes 50,100,150,200] [--count 20] [--seed 25]
[--commands 5] [--out FILE.json]`` (sizes already in ``--out`` and not run are kept).

Random 3-SAT at the phase transition (ratio 4.26, seeded; ``bench_solvers.random_3sat``), drawn
until each size has ``--count`` satisfiable and ``--count`` unsatisfiable formulas (the first
``--count`` of each kind are kept). Per formula, in this process, one after the other:

- ``cadical``: read the DIMACS file (python-sat's ``CNF``), build cadical195, solve;
- ``solve``: read the reduction's ``muexact-grid/1`` file, ``solve(..., "feasible", "sat")`` (the
  certificate included: the proof logged and packed), and the solution document as JSON text;
- ``check``: read the solution back and ``check_solution`` it (clauses and the RUP proof);

and, for the first ``--commands`` formulas of each kind, the four commands as whole processes
(``muexact reduce F.cnf -o R.json``, ``solve R.json -o S.json``, ``check R.json S.json``,
``decode R.json S.json``), their sum. Every verdict is compared with cadical's and every check
must pass. Prints medians per size and kind; raw numbers go to ``--out`` (default
``pipeline-out/pipeline.json``; the committed run is ``--out benchmarks/results/pipeline.json``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_solvers import _dimacs, random_3sat  # noqa: E402

from muexact import jsonio  # noqa: E402
from muexact.commands.solve import solution_document  # noqa: E402
from muexact.exact.check import check_solution  # noqa: E402
from muexact.exact.gridio import dump_grid, load_grid  # noqa: E402
from muexact.exact.solution import load_solution  # noqa: E402
from muexact.exact.solvers import solve  # noqa: E402
from reductions import reduce_cnf  # noqa: E402

#: seconds the check may take (in process and as ``check --budget``): every proof decided
BUDGET = 3600

#: the four commands, ``{d}`` the formula's folder
COMMANDS = (("reduce", ["reduce", "{d}/f.cnf", "-o", "{d}/r.json"]),
            ("solve", ["solve", "{d}/r.json", "-o", "{d}/s.json"]),
            ("check", ["check", "{d}/r.json", "{d}/s.json", "--budget", str(BUDGET)]),
            ("decode", ["decode", "{d}/r.json", "{d}/s.json"]))


def _med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def in_process(cnf_path: Path, inst: Path, sol_path: Path) -> dict[str, Any]:
    """Both sides on one formula: cadical on the DIMACS file, muexact on its reduction."""
    from pysat.formula import CNF as PCNF
    from pysat.solvers import Solver

    t0 = time.perf_counter()
    f = PCNF(from_file=str(cnf_path))
    with Solver(name="cadical195", bootstrap_with=f.clauses) as s:
        sat = bool(s.solve())
    t1 = time.perf_counter()
    problem = load_grid(inst)
    sol = solve(problem, "feasible", "sat")
    text = jsonio.dumps(solution_document(sol))
    t2 = time.perf_counter()
    sol_path.write_text(text)
    t3 = time.perf_counter()
    report = check_solution(problem, load_solution(sol_path), budget=BUDGET)
    t4 = time.perf_counter()
    return {"sat": sat, "cadical_s": t1 - t0, "solve_s": t2 - t1, "check_s": t4 - t3,
            "right": sol.status == ("feasible" if sat else "infeasible"),
            "checked": bool(report.valid), "sat_solver_s": sol.stats.get("sat_time_s")}


def as_commands(folder: Path) -> dict[str, float]:
    """Whole-process seconds of each of the four commands (decode exits 1 on an UNSAT one)."""
    out: dict[str, float] = {}
    for name, argv in COMMANDS:
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "muexact",
                            *(a.format(d=folder) for a in argv)], capture_output=True,
                           cwd=folder)
        out[name] = time.perf_counter() - t0
        if r.returncode not in (0, 1):
            raise RuntimeError(f"muexact {name} failed: {r.stderr.decode()[-400:]}")
    out["four"] = sum(out[name] for name, _ in COMMANDS)
    return out


def run_size(n: int, count: int, seed: int, commands: int, tmp: Path) -> dict[str, Any]:
    """``count`` SAT and ``count`` UNSAT formulas of ``n`` variables (drawn in order)."""
    rng = np.random.default_rng(1000 * seed + n)
    rows: dict[bool, list[dict[str, Any]]] = {True: [], False: []}
    bar = tqdm(total=2 * count, desc=f"pipeline n={n}", leave=False)
    k = 0
    while min(len(rows[True]), len(rows[False])) < count:
        cnf = random_3sat(n, rng)
        folder = tmp / f"n{n}-{k}"
        folder.mkdir()
        k += 1
        (folder / "f.cnf").write_text(_dimacs(cnf))
        dump_grid(reduce_cnf(cnf), folder / "inst.json")
        row = in_process(folder / "f.cnf", folder / "inst.json", folder / "sol.json")
        kind = rows[row["sat"]]
        if len(kind) >= count:
            continue
        if len(kind) < commands:
            row["commands"] = as_commands(folder)
        kind.append(row)
        bar.update(1)
    bar.close()
    out: dict[str, Any] = {"formulas_drawn": k}
    for sat, name in ((True, "sat"), (False, "unsat")):
        rs = rows[sat]
        med = {key: _med([r[key] for r in rs]) for key in ("cadical_s", "solve_s", "check_s")}
        with_cmd = [r["commands"] for r in rs if "commands" in r]
        out[name] = {
            "formulas": len(rs), "all_right": all(r["right"] for r in rs),
            "all_checked": all(r["checked"] for r in rs),
            "median_cadical_s": med["cadical_s"], "median_solve_s": med["solve_s"],
            "median_check_s": med["check_s"],
            "solve_over_cadical": med["solve_s"] / med["cadical_s"],
            "check_over_solve": med["check_s"] / med["solve_s"],
            "median_sat_solver_s": _med([r["sat_solver_s"] or 0.0 for r in rs]),
            "commands_runs": len(with_cmd),
            "median_commands_s": {c: _med([w[c] for w in with_cmd])
                                  for c in (*(c for c, _ in COMMANDS), "four")},
            "rows": rs,
        }
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="50,100,150,200")
    ap.add_argument("--count", type=int, default=20, help="formulas of each kind per size")
    ap.add_argument("--seed", type=int, default=25)
    ap.add_argument("--commands", type=int, default=5,
                    help="formulas of each kind per size also run as four processes")
    ap.add_argument("--out", type=Path, default=Path("pipeline-out") / "pipeline.json")
    args = ap.parse_args()
    res: dict[str, Any] = {"ratio": 4.26, "seed": args.seed, "sizes": {}}
    if args.out.exists():  # sizes not run keep the figures already there
        res = json.loads(args.out.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sizes.split(",")):
            res["sizes"][str(n)] = r = run_size(n, args.count, args.seed, args.commands,
                                                Path(tmp))
            r["count"], r["commands_per_kind"] = args.count, args.commands
            for kind in ("sat", "unsat"):
                x = r[kind]
                c = x["median_commands_s"]
                print(f"n={n} {kind:5}: cadical {x['median_cadical_s'] * 1e3:.1f} ms, solve "
                      f"{x['median_solve_s'] * 1e3:.1f} ms ({x['solve_over_cadical']:.1f}x), "
                      f"check {x['median_check_s'] * 1e3:.1f} ms "
                      f"({x['check_over_solve']:.2f}x the solve); commands "
                      + ", ".join(f"{k} {v:.3f}" for k, v in c.items())
                      + f" s ({x['commands_runs']} runs); right {x['all_right']}, checked "
                      f"{x['all_checked']}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=1) + "\n")
    print(f"results in {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
