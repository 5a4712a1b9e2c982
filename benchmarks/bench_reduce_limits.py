"""How long ``muexact reduce`` takes at its size limits (issue 21, item 6): a random 3-SAT formula
with as many variables and clauses as the limits allow, reduced to a grid and to a scene by the
command (a fresh process each run, start-up included); medians of ``--repeats`` runs.

Run: ``python benchmarks/bench_reduce_limits.py [--repeats 3] [--seed 0]``. Figures:
docs/reduction.md ("Limits").
"""

from __future__ import annotations

import argparse
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from reductions.dimacs import MAX_CLAUSES, MAX_VARIABLES
from reductions.sat_to_scene import SCENE_MAX_CLAUSES, SCENE_MAX_VARIABLES


def formula(n: int, m: int, rnd: random.Random) -> str:
    """DIMACS text of a uniform random 3-SAT formula (3 distinct variables a clause)."""
    lines = [f"p cnf {n} {m}"]
    for _ in range(m):
        vs = rnd.sample(range(1, n + 1), 3)
        lines.append(" ".join(str(v if rnd.random() < 0.5 else -v) for v in vs) + " 0")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rnd = random.Random(args.seed)
    cases = [("grid", MAX_VARIABLES, MAX_CLAUSES, []),
             ("scene", SCENE_MAX_VARIABLES, SCENE_MAX_CLAUSES, ["--scene"])]
    print("| reduction | variables | clauses | median s | runs (s) |")
    print("| --- | ---: | ---: | ---: | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for name, n, m, flags in cases:
            cnf = Path(tmp) / f"{name}.cnf"
            cnf.write_text(formula(n, m, rnd))
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                r = subprocess.run([sys.executable, "-m", "muexact", "reduce", str(cnf), *flags,
                                    "-o", str(Path(tmp) / f"{name}.json")],
                                   capture_output=True, text=True)
                times.append(time.perf_counter() - t0)
                if r.returncode != 0:
                    print(r.stderr, file=sys.stderr)
                    return 1
            print(f"| {name} | {n} | {m} | {statistics.median(times):.1f} | "
                  f"{', '.join(f'{t:.1f}' for t in times)} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
