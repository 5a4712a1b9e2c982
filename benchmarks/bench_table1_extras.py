"""Benchmark: beside Table I, the paper's baselines, the swept mode and a profile of the search.

Table I itself is ``muexact bench table1`` (``benchmarks/bench_table1.py`` calls it). This script
keeps the three side tables of docs/planning.md:
``python benchmarks/bench_table1_extras.py [--baselines 10] [--swept 10] [--profile]
[--out DIR]``. Writes into ``--out`` only (default ``table1-out/``; the committed files are
rewritten only with ``--out benchmarks/results``): ``baselines.md`` (all-real and most-likely
beside the SPRT), ``swept.md`` (the default swept mode with the SPRT on the four problems) and,
with ``--profile``, a per-cell split of the search time and a cProfile summary
``table1_profile.txt`` (one seed per Table I cell).
"""

from __future__ import annotations

import argparse
import cProfile
import csv
import io
import pstats
import statistics
import sys
import time
from pathlib import Path

from tqdm import tqdm

from muexact.planning.planner_api import plan

ROOT = Path(__file__).resolve().parent
DEFAULT_OUT = Path("table1-out")
ANCHORS = ROOT / "data" / "anchors" / "table1_paper.csv"

PLANNER = {"RRT": "rrt", "HA*": "hybrid-astar"}
TEST = {"SPRT": "sprt", "MC": "ztest"}


def anchors(path: Path) -> list[dict[str, str]]:
    """Table I as published, one dict per row."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def run_one(row: dict[str, str], seed: int, loop: str = "compiled") -> dict[str, object]:
    """One planning instance of a Table I cell (``loop``: where the planner's loop runs)."""
    r = plan(row["problem"], planner=PLANNER[row["planner"]], test=TEST[row["test"]],
             p_max=row["p_max"], seed=seed, pool=1000, max_iterations=5000, mode="endpoints",
             planner_options={"loop": loop})
    pc = r.p_coll
    return {
        "p_max": row["p_max"], "problem": row["problem"], "planner": row["planner"],
        "test": row["test"], "seed": seed, "solved": int(r.solved), "time_s": r.time_s,
        "setup_s": r.setup_s, "certify_s": r.certify_s, "checks": r.checks,
        "memo_misses": r.memo_misses, "tests": r.tests,
        "samples": r.samples, "iterations": r.iterations, "nodes": r.nodes,
        "cost": "" if r.cost is None else r.cost,
        "p_estimate": "" if pc is None else pc.estimate,
        "p_lower": "" if pc is None else pc.lower, "p_upper": "" if pc is None else pc.upper,
        "p_mc": "" if pc is None else pc.mc,
    }


def baselines(seeds: int, bar: tqdm) -> str:
    """all-real and most-likely on the four problems (p_max 0.1; BL at 0.25)."""
    out = ["| problem | p_max | planner | baseline | solved % | median s | p_coll certified "
           "mean [mean upper] | share of paths with certified lower > p_max |",
           "|" + "---|" * 8]
    for problem, pm in (("MG-HU", "0.1"), ("MG-SU", "0.1"), ("HG-HU", "0.1"), ("BL", "0.25")):
        for planner in ("rrt", "hybrid-astar"):
            for base in ("all-real", "most-likely", "sprt"):
                rs = []
                for seed in range(seeds):
                    rs.append(plan(problem, planner=planner, test=base, p_max=pm, seed=seed,
                                   mode="endpoints"))
                    bar.update(1)
                ok = [r for r in rs if r.solved]
                est = [r.p_coll.estimate for r in ok]
                up = [r.p_coll.upper for r in ok]
                bad = sum(1 for r in ok if r.p_coll.lower > float(pm))
                out.append(
                    f"| {problem} | {pm} | {planner} | {base} | {100 * len(ok) / seeds:.0f} | "
                    f"{statistics.median(r.time_s for r in rs):.3f} | "
                    + (f"{statistics.fmean(est):.3f} [{statistics.fmean(up):.3f}] | "
                       f"{bad}/{len(ok)} |" if ok else "- | - |"))
    return "\n".join(out) + "\n"


def swept(seeds: int, bar: tqdm) -> str:
    """The default (swept) mode on the four problems with the SPRT: cost of the stricter check."""
    out = ["| problem | p_max | planner | solved % | median s | worst s | checks | p_coll swept "
           "certified mean [mean upper] |", "|" + "---|" * 8]
    for problem, pm in (("MG-HU", "0.1"), ("MG-SU", "0.1"), ("HG-HU", "0.1"), ("BL", "0.25")):
        for planner in ("rrt", "hybrid-astar"):
            rs = []
            for seed in range(seeds):
                rs.append(plan(problem, planner=planner, test="sprt", p_max=pm, seed=seed,
                               mode="swept"))
                bar.update(1)
            ok = [r for r in rs if r.solved]
            times = [r.time_s for r in rs]
            est = (f"{statistics.fmean(r.p_coll.estimate for r in ok):.3f} "
                   f"[{statistics.fmean(r.p_coll.upper for r in ok):.3f}]") if ok else "-"
            out.append(f"| {problem} | {pm} | {planner} | {100 * len(ok) / seeds:.0f} | "
                       f"{statistics.median(times):.3f} | {max(times):.3f} | "
                       f"{statistics.fmean(r.checks for r in rs) / 1e6:.2f}M | {est} |")
    return "\n".join(out) + "\n"


def profile(rows: list[dict[str, str]], out: Path) -> None:
    """Where the search time goes: compiled tests vs Python, per cell; and a cProfile summary."""
    from muexact.planning.native import kernels

    spent = [0.0]
    kernel = kernels.test_batch  # the checker calls it through the module: patch it there

    def timed(*a: object) -> object:
        t = time.perf_counter()
        out = kernel(*a)
        spent[0] += time.perf_counter() - t
        return out

    lines = ["| p_max | problem | planner | test | search s (5 seeds) | in compiled tests | "
             "share |", "|" + "---|" * 7]
    kernels.test_batch = timed  # type: ignore[assignment]
    try:
        bar = tqdm(total=len(rows), desc="split", unit="cell")
        for row in rows:
            spent[0] = 0.0
            total = 0.0
            for seed in range(1000, 1005):
                # the Python loops: the compiled ones call the kernel inside, out of reach
                total += float(run_one(row, seed, "python")["time_s"])  # type: ignore[arg-type]
            lines.append(f"| {row['p_max']} | {row['problem']} | {row['planner']} | "
                         f"{row['test']} | {total:.3f} | {spent[0]:.3f} | "
                         f"{100 * spent[0] / max(total, 1e-12):.0f} % |")
            bar.update(1)
        bar.close()
    finally:
        kernels.test_batch = kernel  # type: ignore[assignment]
    prof = cProfile.Profile()
    bar = tqdm(total=len(rows), desc="profile", unit="plan")
    for row in rows:
        prof.enable()
        run_one(row, 2000)
        prof.disable()
        bar.update(1)
    bar.close()
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf)
    st.sort_stats("tottime").print_stats(25)
    text = "\n".join(lines) + "\n\n" + buf.getvalue()
    (out / "table1_profile.txt").write_text(text)
    sys.stdout.write(text[:6000])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baselines", type=int, default=10,
                    help="instances per baseline row (0: skip)")
    ap.add_argument("--swept", type=int, default=10,
                    help="instances per row of the swept-mode table (0: skip)")
    ap.add_argument("--profile", action="store_true", help="also profile one seed per cell")
    ap.add_argument("--cells", default="", help="profile only cells whose 'p_max,problem' "
                                                "contains this")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT,
                    help="folder for the results (default table1-out/; the committed ones are "
                         "rewritten only with --out benchmarks/results)")
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    plan("MG-SU", planner="rrt", p_max="0.1", seed=0, max_iterations=10, mode="endpoints")
    if args.baselines:
        bar = tqdm(total=4 * 2 * 3 * args.baselines, desc="baselines", unit="plan")
        text = baselines(args.baselines, bar)
        bar.close()
        (out / "baselines.md").write_text(text)
        sys.stdout.write("\n" + text)
    if args.swept:
        bar = tqdm(total=8 * args.swept, desc="swept", unit="plan")
        text = swept(args.swept, bar)
        bar.close()
        (out / "swept.md").write_text(text)
        sys.stdout.write("\n" + text)
    if args.profile:
        rows = [r for r in anchors(ANCHORS)
                if args.cells in f"{r['p_max']},{r['problem']},{r['planner']},{r['test']}"]
        profile(rows, out)
    print(f"results in {out}/", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
