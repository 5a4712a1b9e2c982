"""Benchmark of the exact solvers against the speed targets of issue 4 (figures in docs/solvers.md).

Run: ``python benchmarks/bench_solvers.py [--parts uf20,uf50,scaling,grids] [--out FILE.json]
[--plot FILE.png]``.

- ``uf20``: the 100 SATLIB uf20-91 formulas reduced; ``bnb`` and ``sat`` in-process (solve only,
  and reduce + solve), every verdict and every answer checked.
- ``uf50``: uf50-218 and uuf50-218 reduced and written as files; the whole ``muexact solve INST
  -o SOL`` process timed; every verdict checked and every uuf certificate verified
  (``check_solution``, timed separately).
- ``scaling``: random 3-SAT at ratio 4.26 (seeded), 100 / 150 / 200 variables x 20 formulas:
  cadical195 on the formula (read the DIMACS file, build, solve) against ``sat`` on the reduced
  instance (read the instance file, build, solve), both in-process in the same run; ``bnb`` too,
  with a per-instance time limit. Draws ``solvers_scaling.png`` beside ``--out`` (or ``--plot``).
- ``grids``: 20 seeded 64 x 64 grids (``benchmarks/random_grids.py``), ``min-cost``: ``bnb``
  (labels, exact) and ``auto`` (labels, then a ``sat`` certificate of optimality).

Raw numbers go to ``--out`` (default ``solvers-out/solvers.json`` in the current directory, so a
quick check never touches the committed results; the committed run is ``--out
benchmarks/results/solvers.json --plot docs/solvers_scaling.png``). Parts not run keep the figures
already in that file.
"""

from __future__ import annotations

import argparse
import glob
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

from muexact.exact.check import check_solution
from muexact.exact.gridio import dump_grid, load_grid
from muexact.exact.solution import load_solution
from muexact.exact.solvers import solve
from reductions import CNF, load_dimacs, reduce_cnf

ROOT = Path(__file__).resolve().parent.parent
SATLIB = Path(__file__).resolve().parent / "data" / "satlib"
sys.path.insert(0, str(ROOT / "benchmarks"))


def _med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def _check(problem: Any, sol: Any) -> bool:
    return bool(check_solution(problem, sol).valid)


def part_uf20() -> dict[str, Any]:
    files = sorted(glob.glob(str(SATLIB / "uf20-91" / "*.cnf")))
    out: dict[str, Any] = {"instances": len(files)}
    for method in ("bnb", "sat"):
        solve_t, total_t, ok = [], [], 0
        for f in tqdm(files, desc=f"uf20-91 {method}", leave=False):
            t0 = time.perf_counter()
            prob = reduce_cnf(load_dimacs(f))
            t1 = time.perf_counter()
            sol = solve(prob, "feasible", method)
            t2 = time.perf_counter()
            solve_t.append(t2 - t1)
            total_t.append(t2 - t0)
            ok += sol.status == "feasible" and _check(prob, sol)
        out[method] = {"all_feasible_and_checked": ok == len(files), "ok": ok,
                       "median_solve_s": _med(solve_t), "median_reduce_solve_s": _med(total_t),
                       "max_solve_s": max(solve_t)}
    return out


def part_uf50() -> dict[str, Any]:
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        jobs = []
        for folder, expect in (("uf50-218", "feasible"), ("uuf50-218", "infeasible")):
            for f in sorted(glob.glob(str(SATLIB / folder / "*.cnf"))):
                inst = tmpd / (Path(f).stem + ".json")
                dump_grid(reduce_cnf(load_dimacs(f)), inst)
                jobs.append((folder, expect, inst))
        proc_t: dict[str, list[float]] = {"uf50-218": [], "uuf50-218": []}
        check_t: list[float] = []
        right = 0
        certified = 0
        for folder, expect, inst in tqdm(jobs, desc="uf50/uuf50 muexact solve", leave=False):
            sol_path = inst.with_suffix(".sol.json")
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "muexact", "solve", str(inst), "-o",
                                str(sol_path)], capture_output=True)
            proc_t[folder].append(time.perf_counter() - t0)
            sol = load_solution(sol_path)
            right += r.returncode == 0 and sol.status == expect
            if expect == "infeasible":
                prob = load_grid(inst)
                t1 = time.perf_counter()
                certified += _check(prob, sol)
                check_t.append(time.perf_counter() - t1)
        both = proc_t["uf50-218"] + proc_t["uuf50-218"]
        out = {"instances": len(jobs), "verdicts_right": right,
               "uuf_certificates_checked": certified,
               "median_process_s": _med(both),
               "median_process_uf50_s": _med(proc_t["uf50-218"]),
               "median_process_uuf50_s": _med(proc_t["uuf50-218"]),
               "max_process_s": max(both), "median_certificate_check_s": _med(check_t)}
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        out["python_startup_s"] = time.perf_counter() - t0
    return out


def random_3sat(n: int, rng: np.random.Generator) -> CNF:
    """``round(4.26 n)`` clauses of 3 distinct variables with random signs."""
    clauses = []
    for _ in range(round(4.26 * n)):
        vs = rng.choice(n, size=3, replace=False) + 1
        signs = rng.choice((-1, 1), size=3)
        clauses.append(tuple(int(v * s) for v, s in zip(vs, signs, strict=True)))
    return CNF(n, tuple(clauses))


def _dimacs(cnf: CNF) -> str:
    lines = [f"p cnf {cnf.num_vars} {len(cnf.clauses)}"]
    lines += [" ".join(map(str, c)) + " 0" for c in cnf.clauses]
    return "\n".join(lines) + "\n"


def part_scaling(sizes: list[int], count: int, seed: int, bnb_limit: float) -> dict[str, Any]:
    from pysat.formula import CNF as PCNF
    from pysat.solvers import Solver

    out: dict[str, Any] = {"ratio": 4.26, "formulas_per_size": count, "seed": seed, "sizes": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        for n in sizes:
            rng = np.random.default_rng(1000 * seed + n)  # the same formulas whatever the sizes
            rows = []
            for k in tqdm(range(count), desc=f"random 3-SAT n={n}", leave=False):
                cnf = random_3sat(n, rng)
                cnf_path = tmpd / f"r{n}-{k}.cnf"
                cnf_path.write_text(_dimacs(cnf))
                inst = tmpd / f"r{n}-{k}.json"
                dump_grid(reduce_cnf(cnf), inst)
                t0 = time.perf_counter()
                f = PCNF(from_file=str(cnf_path))
                with Solver(name="cadical195", bootstrap_with=f.clauses) as s:
                    direct_sat = bool(s.solve())
                t1 = time.perf_counter()
                prob = load_grid(inst)
                t_load = time.perf_counter() - t1
                sol = solve(prob, "feasible", "sat")
                t2 = time.perf_counter()
                t_direct, t_sat = t1 - t0, t2 - t1
                right = sol.status == ("feasible" if direct_sat else "infeasible")
                t3 = time.perf_counter()
                prob = load_grid(inst)
                bsol = solve(prob, "feasible", "bnb", time_limit=bnb_limit)
                t_bnb = time.perf_counter() - t3
                checked = _check(prob, sol)
                rows.append({"sat": direct_sat, "direct_s": t_direct, "sat_s": t_sat,
                             "load_s": t_load, "sat_solver_s": sol.stats.get("sat_time_s"),
                             "bnb_s": t_bnb, "bnb_status": bsol.status, "right": right,
                             "checked": checked, "rounds": sol.stats.get("rounds")})
            med_d = _med([r["direct_s"] for r in rows])
            med_s = _med([r["sat_s"] for r in rows])
            bnb_done = [r["bnb_s"] for r in rows if r["bnb_status"] != "unknown"]
            out["sizes"][str(n)] = {
                "satisfiable": sum(r["sat"] for r in rows),
                "all_right": all(r["right"] for r in rows),
                "all_checked": all(r["checked"] for r in rows),
                "median_direct_s": med_d, "median_sat_s": med_s, "ratio": med_s / med_d,
                "median_load_s": _med([r["load_s"] for r in rows]),
                "median_sat_solver_s": _med([r["sat_solver_s"] or 0.0 for r in rows]),
                "median_bnb_s": _med([r["bnb_s"] for r in rows]),
                "bnb_finished": len(bnb_done), "bnb_time_limit_s": bnb_limit,
                "max_rounds": max(r["rounds"] or 0 for r in rows), "rows": rows,
            }
    return out


def count_of(res: dict[str, Any], n: int) -> int:
    """Number of formulas run at size ``n``."""
    return len(res["sizes"][str(n)]["rows"])


def plot_scaling(res: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = sorted(int(n) for n in res["sizes"])
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in (("median_direct_s", "cadical195 on the formula"),
                       ("median_sat_s", "muexact sat on the reduced instance")):
        ax.plot(sizes, [res["sizes"][str(n)][key] for n in sizes], marker="o", label=label)
    half = [n for n in sizes if 2 * res["sizes"][str(n)]["bnb_finished"] > count_of(res, n)]
    ax.plot(half, [res["sizes"][str(n)]["median_bnb_s"] for n in half], marker="o",
            label="muexact bnb on the reduced instance")
    capped = [n for n in sizes if n not in half]
    lim = res["sizes"][str(sizes[0])]["bnb_time_limit_s"]
    if capped:
        ax.plot(capped, [lim] * len(capped), "x", color="C2", ms=9,
                label="bnb: most runs hit the time limit")
    ax.axhline(lim, color="grey", lw=0.8, ls=":", label=f"bnb time limit ({lim:g} s)")
    ax.set_yscale("log")
    ax.set_xlabel("variables (random 3-SAT, ratio 4.26)")
    ax.set_ylabel("median time per formula (s)")
    ax.set_title(f"Exact MUFPP-S is as hard as 3-SAT ({res['formulas_per_size']} formulas/size)")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def part_grids(count: int) -> dict[str, Any]:
    from random_grids import random_grid

    rows = []
    for k in tqdm(range(count), desc="64x64 grids min-cost", leave=False):
        prob = random_grid(k)
        row: dict[str, Any] = {"seed": k}
        for method in ("bnb", "auto"):
            t0 = time.perf_counter()
            sol = solve(prob, "min-cost", method, time_limit=60)
            row[f"{method}_s"] = time.perf_counter() - t0
            row[f"{method}_status"] = sol.status
            row[f"{method}_cost"] = sol.cost
            row[f"{method}_certified"] = sol.certificate is not None
            row[f"{method}_checked"] = _check(prob, sol) if sol.status == "feasible" else None
        rows.append(row)
    return {
        "instances": count,
        "feasible": sum(r["bnb_status"] == "feasible" for r in rows),
        "agree": all(r["bnb_cost"] == r["auto_cost"] for r in rows),
        "median_bnb_labels_s": _med([r["bnb_s"] for r in rows]),
        "median_auto_certified_s": _med([r["auto_s"] for r in rows]),
        "max_bnb_labels_s": max(r["bnb_s"] for r in rows),
        "max_auto_certified_s": max(r["auto_s"] for r in rows),
        "rows": rows,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="uf20,uf50,scaling,grids")
    ap.add_argument("--sizes", default="100,150,200")
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--seed", type=int, default=4)
    ap.add_argument("--bnb-limit", type=float, default=10.0)
    ap.add_argument("--out", type=Path, default=Path("solvers-out") / "solvers.json",
                    help="JSON results file (default solvers-out/solvers.json)")
    ap.add_argument("--plot", type=Path, default=None,
                    help="picture of the scaling part (default: solvers_scaling.png beside --out)")
    args = ap.parse_args()
    plot_path: Path = args.plot or args.out.parent / "solvers_scaling.png"
    parts = args.parts.split(",")
    results: dict[str, Any] = {}
    if args.out.exists():
        results = json.loads(args.out.read_text())
    if "uf20" in parts:
        results["uf20"] = part_uf20()
        print("uf20-91:", json.dumps(results["uf20"]))
    if "uf50" in parts:
        results["uf50"] = part_uf50()
        print("uf50/uuf50:", json.dumps(results["uf50"]))
    if "scaling" in parts:
        sizes = [int(s) for s in args.sizes.split(",")]
        results["scaling"] = part_scaling(sizes, args.count, args.seed, args.bnb_limit)
        plot_path.parent.mkdir(parents=True, exist_ok=True)
        plot_scaling(results["scaling"], plot_path)
        for n, r in results["scaling"]["sizes"].items():
            print(f"n={n}: direct {r['median_direct_s']:.4f} s, sat {r['median_sat_s']:.4f} s "
                  f"(reading {r['median_load_s']:.4f} s, in the SAT solver "
                  f"{r['median_sat_solver_s']:.4f} s), "
                  f"ratio {r['ratio']:.2f}, bnb {r['median_bnb_s']:.3f} s "
                  f"({r['bnb_finished']}/{len(r['rows'])} finished), sat {r['satisfiable']}, "
                  f"right {r['all_right']}, checked {r['all_checked']}")
    if "grids" in parts:
        results["grids"] = part_grids(args.count)
        g = results["grids"]
        print("grids:", {k: v for k, v in g.items() if k != "rows"})
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(f"results in {args.out}" + (f", picture {plot_path}" if "scaling" in parts else ""),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
