"""Benchmark: throughput of ``muexact bench table1`` per executor and worker count.

Run: ``python benchmarks/bench_table1_scaling.py [--instances 5] [--configs local:1,local:2,
dask:2,dask:4] [--repeats 1]``. Each configuration runs the same short sweep (``--instances`` per
cell of the 60 cells ``--tests sprt,ztest,designed --guarantee none``) as a whole process
(``python -m muexact bench table1``, start-up, warm-up and, for Dask, the LocalCluster
included) into a fresh temporary folder, and reports the wall time, plans per second, the
mean in-plan seconds (search + set-up + certification, from ``runs.csv``: it grows when
workers contend for cores) and the CPU seconds per plan of the whole process tree (user +
system of the waited-for children: the executor's overhead in a unit other sessions' load
hardly changes). The last two columns extrapolate to the 12 000 plans of the full sweep, from
the wall time measured and from the CPU time on 2 free cores. Prints a markdown table; writes
nothing else.
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
FULL = 12000


def one(executor: str, workers: int, instances: int,
        out: Path) -> tuple[float, int, float, float]:
    """Wall seconds, plans, mean in-plan seconds, CPU seconds of one whole-process run."""
    argv = [sys.executable, "-m", "muexact", "bench", "table1", "--out", str(out),
            "--instances", str(instances), "--tests", "sprt,ztest,designed", "--guarantee",
            "none", "--no-plots", "--workers", str(workers), "--executor", executor]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, env=env, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    inside = statistics.fmean(float(r["time_s"]) + float(r["setup_s"]) + float(r["certify_s"])
                              for r in rows)
    return wall, len(rows), inside, cpu


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=5, help="instances per cell (default 5)")
    ap.add_argument("--configs", default="local:1,local:2,dask:2,dask:4",
                    help="executor:workers, comma-separated")
    ap.add_argument("--repeats", type=int, default=1, help="runs per configuration (median)")
    args = ap.parse_args(argv)
    configs = [(c.split(":")[0], int(c.split(":")[1])) for c in args.configs.split(",")]
    results: dict[tuple[str, int], list[tuple[float, int, float, float]]] = {
        c: [] for c in configs}
    bar = tqdm(total=len(configs) * args.repeats, desc="configurations", unit="run")
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(args.repeats):  # interleaved, so a change of load hits every one
            for ex, w in configs:
                results[(ex, w)].append(one(ex, w, args.instances, Path(tmp) / f"{ex}{w}-{rep}"))
                bar.update(1)
    bar.close()
    print(f"| executor | workers | plans | wall s (median of {args.repeats}) | plans/s | "
          "in-plan s per plan | CPU s per plan | full sweep, min (from wall) | full sweep, min "
          "(from CPU, 2 free cores) |\n|---|---|---|---|---|---|---|---|---|")
    for (ex, w), rs in results.items():
        wall = statistics.median(r[0] for r in rs)
        n = rs[0][1]
        inside = statistics.median(r[2] for r in rs)
        cpu = statistics.median(r[3] for r in rs) / n
        print(f"| {ex} | {w} | {n} | {wall:.1f} | {n / wall:.1f} | {inside:.3f} | {cpu:.3f} | "
              f"{FULL / (n / wall) / 60:.1f} | {FULL * cpu / min(w, 2) / 60:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
