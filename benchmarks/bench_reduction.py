"""Benchmark: build and write the MUFPP-S instance of a random 3-SAT formula (target: 250
variables, 1065 clauses in under 1 s), plus a size sweep showing linear growth.

Run: ``python benchmarks/bench_reduction.py [--repeats 15] [--seed 0]``.
Prints a markdown table of medians (seconds) for: reading the DIMACS file, ``reduce_cnf``,
writing the ``muexact-grid/1`` file, and the three together; then the ``muexact reduce`` command
end to end (a fresh Python process, so interpreter start-up included).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from muexact.exact.gridio import dump_grid
from reductions import CNF, load_dimacs, predicted_size, reduce_cnf


def random_3sat(n: int, m: int, rng: np.random.Generator) -> CNF:
    """``m`` clauses of 3 distinct variables with random signs (the SATLIB uniform model)."""
    clauses = []
    for _ in range(m):
        vs = rng.choice(n, size=3, replace=False) + 1
        signs = rng.choice((-1, 1), size=3)
        clauses.append(tuple(int(v * s) for v, s in zip(vs, signs, strict=True)))
    return CNF(n, tuple(clauses))


def time_once(cnf_path: Path, out: Path) -> tuple[float, float, float]:
    t0 = time.perf_counter()
    cnf = load_dimacs(cnf_path)
    t1 = time.perf_counter()
    problem = reduce_cnf(cnf)
    t2 = time.perf_counter()
    dump_grid(problem, out)
    t3 = time.perf_counter()
    return t1 - t0, t2 - t1, t3 - t2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    sizes = [(50, 213), (100, 426), (250, 1065), (500, 2130), (1000, 4260)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        bar = tqdm(total=len(sizes) * args.repeats, desc="reduce+write", unit="run")
        for n, m in sizes:
            cnf = random_3sat(n, m, rng)
            cnf_path = tmpd / f"r{n}.cnf"
            cnf_path.write_text(cnf.to_dimacs())
            out = tmpd / f"r{n}.json"
            times = []
            for _ in range(args.repeats):
                times.append(time_once(cnf_path, out))
                bar.update()
            med = [statistics.median(t[k] for t in times) for k in range(3)]
            total = statistics.median(sum(t) for t in times)
            w, h = predicted_size(cnf)
            rows.append((n, m, w, h, out.stat().st_size, *med, total))
        bar.close()
        # the command end to end, target size only
        n, m = 250, 1065
        cnf_path = tmpd / f"r{n}.cnf"
        cli = []
        for _ in tqdm(range(max(3, args.repeats // 3)), desc="muexact reduce", unit="run"):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "muexact", "reduce", str(cnf_path), "-o",
                            str(tmpd / "cli.json")], check=True, capture_output=True)
            cli.append(time.perf_counter() - t0)
    print(f"\nrandom 3-SAT, seed {args.seed}, medians of {args.repeats} runs (seconds)\n")
    print("| variables | clauses | grid | file bytes | read DIMACS | reduce_cnf | write JSON "
          "| total |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for n, m, w, h, size, r, b, wr, tot in rows:
        print(f"| {n} | {m} | {w} x {h} | {size} | {r:.4f} | {b:.4f} | {wr:.4f} | {tot:.4f} |")
    print(f"\n`muexact reduce` (250 variables, 1065 clauses, new process each run): median "
          f"{statistics.median(cli):.3f} s over {len(cli)} runs")
    target = next(r for r in rows if r[0] == 250)
    verdict = "met" if target[-1] < 1.0 else "NOT met"
    print(f"target (build and write 250/1065 in under 1 s): {verdict}, {target[-1]:.4f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
