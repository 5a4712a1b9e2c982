"""Benchmark: the paper's Table I rerun with muexact's checker, RRT and Hybrid A*.

Run: ``python benchmarks/bench_table1.py [--seeds 20] [--baselines 10]
[--swept 10] [--profile] [--out DIR]``. Protocol as the paper (its settings in
``benchmarks/data/paper_scenarios.json``):
end-pose mode, a fresh pool of 1000 worlds per instance, the paper's SPRT and z-test settings
per ``p_max``, 5000 iterations, one plan at a time. Per instance: search time (``time_s``),
set-up, checks, and the certified ``p_coll`` of the returned path (interval at 0.99 and Monte
Carlo over 10 000 fresh worlds, end poses). Writes into ``--out`` (default ``table1-out/`` in the
current directory, so a quick check never touches the committed ``benchmarks/results/``; give
``--out benchmarks/results`` to replace them): ``table1_runs.csv`` (one row per plan),
``table1_cells.csv`` and ``table1.md`` (one row per cell), ``baselines.md``,
``swept.md`` (the default swept mode with the SPRT on the four problems), and with
``--profile`` a per-cell split of the search time and a cProfile summary
``table1_profile.txt``.

Speed is compared with the paper's own code: the medians measured on this kind of machine where
the issue gives them (p_max = 0.1 with the SPRT; BL at 0.25), else the paper's published means.
"""

from __future__ import annotations

import argparse
import cProfile
import csv
import io
import math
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

#: the paper's code timed on this kind of machine (median search seconds), from issue 6
MEASURED_HERE = {
    ("0.1", "MG-SU", "RRT", "SPRT"): 25.7, ("0.1", "MG-SU", "HA*", "SPRT"): 37.5,
    ("0.1", "MG-HU", "RRT", "SPRT"): 70.3, ("0.1", "MG-HU", "HA*", "SPRT"): 71.8,
    ("0.1", "HG-HU", "RRT", "SPRT"): 57.2, ("0.1", "HG-HU", "HA*", "SPRT"): 48.4,
    ("0.25", "BL", "RRT", "SPRT"): 36.0, ("0.25", "BL", "HA*", "SPRT"): 78.3,
}
PLANNER = {"RRT": "rrt", "HA*": "hybrid-astar"}
TEST = {"SPRT": "sprt", "MC": "ztest"}


def mean_sd(values: list[float]) -> str:
    """``mean ± sd`` of a cell's values; the single value for one, ``-`` for none (never nan)."""
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.fmean(values):.3f} ± {statistics.pstdev(values):.3f}"


def mean_or_blank(values: list[float]) -> float | str:
    """The mean, or an empty CSV field when there is nothing to average."""
    return statistics.fmean(values) if values else ""


def anchors(path: Path) -> list[dict[str, str]]:
    """Table I as published, one dict per row."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def run_one(row: dict[str, str], seed: int) -> dict[str, object]:
    """One planning instance of a Table I cell."""
    r = plan(row["problem"], planner=PLANNER[row["planner"]], test=TEST[row["test"]],
             p_max=row["p_max"], seed=seed, pool=1000, max_iterations=5000, mode="endpoints")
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


def summarise(row: dict[str, str], runs: list[dict[str, object]]) -> dict[str, object]:
    """One Table I cell: ours beside the paper's."""
    n = len(runs)
    solved = [r for r in runs if r["solved"]]
    times = [float(r["time_s"]) for r in runs]  # type: ignore[arg-type]
    ours = len(solved) / n
    paper = float(row["solved_percent"]) / 100
    # two-sample sampling error of a difference in proportions (ours: n runs, paper: 200)
    pbar = (len(solved) + paper * 200) / (n + 200)
    se = math.sqrt(max(pbar * (1 - pbar), 1e-12) * (1 / n + 1 / 200))
    z = (ours - paper) / se
    key = (row["p_max"], row["problem"], row["planner"], row["test"])
    ref = MEASURED_HERE.get(key, float(row["time_s_mean"]))
    med = statistics.median(times)
    checks = [int(r["checks"]) for r in runs]  # type: ignore[call-overload]
    misses = [int(r["memo_misses"]) for r in runs]  # type: ignore[call-overload]
    est = [float(r["p_estimate"]) for r in solved]  # type: ignore[arg-type]
    mc = [float(r["p_mc"]) for r in solved]  # type: ignore[arg-type]
    upper = [float(r["p_upper"]) for r in solved]  # type: ignore[arg-type]
    return {
        "p_max": row["p_max"], "problem": row["problem"], "planner": row["planner"],
        "test": row["test"], "runs": n, "solved_pct": 100 * ours,
        "paper_solved_pct": 100 * paper, "solved_z": z,
        "median_s": med, "worst_s": max(times),
        "setup_median_s": statistics.median(float(r["setup_s"]) for r in runs),  # type: ignore
        "checks_mean": statistics.fmean(checks),
        "misses_mean": statistics.fmean(misses),
        "paper_checks": float(row["checks_1e6_mean"]) * 1e6,
        "checks_per_s": sum(checks) / max(sum(times), 1e-12),
        "p_estimate_mean": mean_or_blank(est),
        "p_estimate_std": statistics.pstdev(est) if len(est) > 1 else "",
        "p_estimate_cell": mean_sd(est),
        "p_upper_mean": mean_or_blank(upper),
        "p_mc_mean": mean_or_blank(mc),
        "paper_p_coll": f"{row['p_coll_mean']} ± {row['p_coll_std']}",
        "paper_time_s": ref, "paper_time_kind": "median here" if key in MEASURED_HERE else "mean",
        "speedup": ref / med if med > 0 else float("inf"),
    }


def markdown(cells: list[dict[str, object]]) -> str:
    """The per-cell table for docs/planning.md."""
    head = ("| p_max | problem | planner | test | solved % (paper) | z | median s | worst s | "
            "set-up s | checks / memo misses (paper's misses) | checks/s | "
            "p_coll certified mean ± sd [mean upper] (paper) | paper s | speedup |\n|"
            + "---|" * 14 + "\n")
    lines = []
    for c in cells:
        lines.append(
            f"| {c['p_max']} | {c['problem']} | {c['planner']} | {c['test']} | "
            f"{c['solved_pct']:.0f} ({c['paper_solved_pct']:.0f}) | {c['solved_z']:+.1f} | "
            f"{c['median_s']:.3f} | {c['worst_s']:.3f} | {c['setup_median_s']:.3f} | "
            f"{c['checks_mean'] / 1e6:.2f}M / {c['misses_mean'] / 1e6:.2f}M "
            f"({c['paper_checks'] / 1e6:.2f}M) | "
            f"{c['checks_per_s'] / 1e6:.1f}M | {c['p_estimate_cell']}"
            + ("" if c["p_upper_mean"] == "" else f" [{c['p_upper_mean']:.3f}]")
            + f" ({c['paper_p_coll']}) | "
            f"{c['paper_time_s']:.1f}{'*' if c['paper_time_kind'] == 'median here' else ''} | "
            f"{c['speedup']:.0f}x |")
    return head + "\n".join(lines) + "\n"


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
    from muexact.planning import checker as checker_mod

    spent = [0.0]
    kernel = checker_mod._batch_kernel

    def timed(*a: object) -> object:
        t = time.perf_counter()
        out = kernel(*a)
        spent[0] += time.perf_counter() - t
        return out

    lines = ["| p_max | problem | planner | test | search s (5 seeds) | in compiled tests | "
             "share |", "|" + "---|" * 7]
    checker_mod._batch_kernel = timed  # type: ignore[assignment]
    try:
        bar = tqdm(total=len(rows), desc="split", unit="cell")
        for row in rows:
            spent[0] = 0.0
            total = 0.0
            for seed in range(1000, 1005):
                total += float(run_one(row, seed)["time_s"])  # type: ignore[arg-type]
            lines.append(f"| {row['p_max']} | {row['problem']} | {row['planner']} | "
                         f"{row['test']} | {total:.3f} | {spent[0]:.3f} | "
                         f"{100 * spent[0] / max(total, 1e-12):.0f} % |")
            bar.update(1)
        bar.close()
    finally:
        checker_mod._batch_kernel = kernel  # type: ignore[assignment]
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
    ap.add_argument("--seeds", type=int, default=20, help="instances per cell (default 20)")
    ap.add_argument("--baselines", type=int, default=10,
                    help="instances per baseline row (0: skip)")
    ap.add_argument("--swept", type=int, default=10,
                    help="instances per row of the swept-mode table (0: skip)")
    ap.add_argument("--profile", action="store_true", help="also profile one seed per cell")
    ap.add_argument("--cells", default="", help="only cells whose 'p_max,problem' contains this")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT,
                    help="folder for the results (default table1-out/; the committed ones are "
                         "rewritten only with --out benchmarks/results)")
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    rows = [r for r in anchors(ANCHORS)
            if args.cells in f"{r['p_max']},{r['problem']},{r['planner']},{r['test']}"]
    plan("MG-SU", planner="rrt", p_max="0.1", seed=0, max_iterations=10, mode="endpoints")
    runs: list[dict[str, object]] = []
    cells = []
    bar = tqdm(total=len(rows) * args.seeds, desc="Table I", unit="plan")
    t0 = time.perf_counter()
    for row in rows:
        mine = []
        for seed in range(args.seeds):
            mine.append(run_one(row, seed))
            bar.update(1)
        runs.extend(mine)
        cells.append(summarise(row, mine))
    bar.close()
    wall = time.perf_counter() - t0
    with open(out / "table1_runs.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(runs[0]))
        w.writeheader()
        w.writerows(runs)
    with open(out / "table1_cells.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(cells[0]))
        w.writeheader()
        w.writerows(cells)
    md = markdown(cells)
    times = [float(r["time_s"]) for r in runs]  # type: ignore[arg-type]
    summary = (f"\n{len(runs)} plans in {wall:.0f} s wall; search time median "
               f"{statistics.median(times):.3f} s, worst {max(times):.3f} s; plans over 1 s: "
               f"{sum(t > 1 for t in times)}; smallest speedup "
               f"{min(float(c['speedup']) for c in cells):.0f}x; cells with |z| > 2 on solved %: "
               f"{sum(abs(float(c['solved_z'])) > 2 for c in cells)} of {len(cells)}\n")
    (out / "table1.md").write_text(md + summary)
    sys.stdout.write(md + summary)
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
        profile(rows, out)
    print(f"results in {out}/", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
