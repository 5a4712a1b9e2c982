"""Benchmark: are returned paths within their budget? The paper's protocol against a shapely truth.

Run: ``python benchmarks/bench_calibration.py [--seeds 30] [--worlds 100000] [--out DIR]
[--docs docs/ground-truth.md]`` (``--alternatives``: the variants of the guarantee compared in
docs/planning.md instead). Per cell of the paper's protocol (MG-HU, MG-SU, HG-HU at
``p_max`` 0.01, 0.1, 0.25; BL at 0.25; RRT and Hybrid A*; the SPRT, the z-test and the designed
test; ``--guarantee none`` and ``certified``), one plan per seed (end poses, a pool of 1000
worlds, 5000 iterations), and for every returned path its true ``p_coll`` from ``--worlds``
fresh worlds drawn and checked by ``tests/shapely_truth.py`` (numpy + shapely, none of muexact's
kernels; its standard error is reported). A run *violates* when its path's truth exceeds
``p_max``. Writes ``calibration_runs.csv`` and ``calibration.md`` into ``--out`` (default
``calibration-out/``), and with ``--docs`` the section "Calibration of returned paths" of that
page (other sections are kept) and its plot ``calibration.png`` beside it.
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
import time
import zlib
from collections import defaultdict
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from scipy.stats import binomtest
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from shapely_truth import true_p_coll  # noqa: E402

from muexact.errors import ParameterError  # noqa: E402
from muexact.planning.planner_api import plan  # noqa: E402

ROOT = Path(__file__).resolve().parent
ANCHORS = ROOT / "data" / "anchors" / "table1_paper.csv"
SECTION = "## Calibration of returned paths"
PROBLEMS = {"0.01": ("MG-HU", "MG-SU", "HG-HU"), "0.1": ("MG-HU", "MG-SU", "HG-HU"),
            "0.25": ("MG-HU", "MG-SU", "HG-HU", "BL")}
PLANNERS = ("rrt", "hybrid-astar")
TESTS = ("sprt", "ztest", "designed")
GUARANTEES = ("none", "certified")
CONFIDENCE = 0.99
SHORT = {"rrt": "RRT", "hybrid-astar": "HA*", "sprt": "SPRT", "ztest": "MC"}


def cells(quick: bool = False) -> list[tuple[str, str, str, str, str]]:
    """``(p_max, problem, planner, test, guarantee)`` of the protocol (a small slice if quick)."""
    out = []
    for p_max, problems in PROBLEMS.items():
        for problem in problems:
            for planner in PLANNERS:
                for test in TESTS:
                    for g in GUARANTEES:
                        out.append((p_max, problem, planner, test, g))
    if quick:
        keep = {("0.1", "HG-HU"), ("0.25", "BL")}
        out = [c for c in out if (c[0], c[1]) in keep and c[3] != "ztest"]
    return out


def run_one(cell: tuple[str, str, str, str, str], seed: int, worlds: int,
            **variant: Any) -> dict[str, Any]:
    """One plan of a cell (``variant``: more ``plan`` options) and, if solved, its truth."""
    p_max, problem, planner, test, g = cell
    r = plan(problem, planner=planner, test=test, p_max=p_max, seed=seed, mode="endpoints",
             guarantee=g, confidence=CONFIDENCE, **variant)
    row: dict[str, Any] = {"p_max": p_max, "problem": problem, "planner": planner, "test": test,
                           "guarantee": g, "seed": seed, "solved": int(r.solved),
                           "time_s": r.time_s, "gate_s": r.gate_s, "certify_s": r.certify_s,
                           "gate_tries": r.gate_tries, "certified_safe": int(r.certified_safe),
                           "certified_unsafe": int(r.certified_unsafe), "upper": "", "lower": "",
                           "truth": "", "truth_se": "", "violation": 0}
    if r.solved:
        key = zlib.crc32(f"{p_max}|{problem}|{planner}|{test}|{g}|{seed}".encode())
        t = true_p_coll(r.scene, r.poses, worlds, seed=key)
        row.update(upper=r.p_coll.upper, lower=r.p_coll.lower, truth=t.estimate,
                   truth_se=t.stderr, violation=int(t.estimate > float(p_max)))
    return row


#: the alternatives measured for the choice of the guarantee (docs/planning.md, "The guarantee")
VARIANTS = {
    "none (the paper)": ("none", {}),
    "none, pool of 10 000": ("none", {"pool": 10_000}),
    "gate": ("certified", {}),
    "gate, search margin 0.2": ("certified", {"margin": "0.2"}),
    "gate, search margin 0.4": ("certified", {"margin": "0.4"}),
}
HARD = [(p, prob, pl, t) for p, t in (("0.01", "sprt"), ("0.01", "designed"), ("0.1", "designed"))
        for prob in ("MG-HU", "HG-HU") for pl in PLANNERS]


def alternatives(seeds: int, worlds: int, out: Path) -> str:
    """Violation share, solved share and time of each variant on the hard cells (markdown)."""
    todo = [(c, name, s) for s in range(seeds) for c in HARD for name in VARIANTS]
    rows = []
    skipped: set[tuple[str, str, str]] = set()
    for (p_max, problem, planner, test), name, seed in tqdm(todo, desc="alternatives",
                                                             unit="plan"):
        g, opts = VARIANTS[name]
        try:
            row = run_one((p_max, problem, planner, test, g), seed, worlds, **opts)
        except ParameterError:  # e.g. no designed test of 300 draws at p_max 0.01 (1 - 0.4)
            skipped.add((name, p_max, test))
            continue
        row["variant"] = name
        rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "alternatives_runs.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["| variant | runs | solved % | violating runs | of returned | median s | "
             "mean gate tries |", "|" + " --- |" * 7]
    for name in VARIANTS:
        rs = [r for r in rows if r["variant"] == name]
        solved = sum(r["solved"] for r in rs)
        bad = sum(r["violation"] for r in rs)
        lines.append(f"| {name} | {len(rs)} | {100 * solved / len(rs):.0f} | {bad} "
                     f"({_pct(bad, len(rs))}) | {_pct(bad, solved)} | "
                     f"{statistics.median(r['time_s'] for r in rs):.3f} | "
                     f"{statistics.fmean(r['gate_tries'] for r in rs):.1f} |")
    for name, p_max, test in sorted(skipped):
        lines.append(f"\n{name}: no {test} test exists at p_max {p_max} (refused, not run)")
    text = "\n".join(lines) + "\n"
    (out / "alternatives.md").write_text(text)
    return text


def paper_solved() -> dict[tuple[str, str, str, str], float]:
    """The paper's solved % per (p_max, problem, planner, test) for the SPRT and the z-test."""
    names = {"RRT": "rrt", "HA*": "hybrid-astar", "SPRT": "sprt", "MC": "ztest"}
    out = {}
    with ANCHORS.open() as fh:
        for r in csv.DictReader(fh):
            out[(r["p_max"], r["problem"], names[r["planner"]], names[r["test"]])] = \
                float(r["solved_percent"])
    return out


def summarise(rows: list[dict[str, Any]]) -> dict[tuple[str, ...], dict[str, Any]]:
    """Per cell: runs, solved, violations, times, the worst truth / p_max."""
    by: dict[tuple[str, ...], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        by[(r["p_max"], r["problem"], r["planner"], r["test"], r["guarantee"])].append(r)
    out = {}
    for key, rs in by.items():
        solved = [r for r in rs if r["solved"]]
        out[key] = {
            "runs": len(rs), "solved": len(solved),
            "violations": sum(r["violation"] for r in rs),
            "unsafe": sum(r["certified_unsafe"] for r in solved),
            "time": statistics.median(r["time_s"] for r in rs),
            "search": statistics.median(r["time_s"] - r["gate_s"] for r in rs),
            "tries": statistics.fmean(r["gate_tries"] for r in rs),
            "worst": max((float(r["truth"]) / float(r["p_max"]) for r in solved), default=None),
        }
    return out


def _pct(k: int, n: int) -> str:
    return "-" if n == 0 else f"{100 * k / n:.0f} %" if k * 100 % n == 0 or k == 0 \
        else f"{100 * k / n:.1f} %"


def report(rows: list[dict[str, Any]], args: argparse.Namespace, wall: float) -> str:
    """The markdown section: verdict on the targets, summary by test, the per-cell table."""
    s = summarise(rows)
    paper = paper_solved()
    risk = 1 - CONFIDENCE
    lines = []
    worst_se = max((float(r["truth_se"]) for r in rows if r["truth_se"] != ""), default=0.0)
    cert = [r for r in rows if r["guarantee"] == "certified"]
    k_all = sum(r["violation"] for r in cert)
    p_all = binomtest(k_all, len(cert), risk, alternative="greater").pvalue if cert else 1.0
    cell_p = []
    for key, v in s.items():
        if key[4] == "certified":
            cell_p.append((binomtest(v["violations"], v["runs"], risk,
                                     alternative="greater").pvalue, key))
    n_cells = len(cell_p)
    worst_cell = min(cell_p) if cell_p else (1.0, ())
    lines.append(f"Command (from the repository root; {args.seeds} seeds per cell, "
                 f"{args.worlds} truth worlds per returned path; run "
                 f"{args.date or datetime.now(timezone.utc).strftime('%Y-%m-%d')}, {len(rows)} "
                 f"plans in {wall:.0f} s "
                 "wall on 2 shared cores):")
    lines.append("")
    lines.append("<!-- not-run: long benchmark -->")
    lines.append("```sh")
    lines.append(f"python benchmarks/bench_calibration.py --seeds {args.seeds} --worlds "
                 f"{args.worlds} --docs docs/ground-truth.md")
    lines.append("```")
    lines.append("")
    lines.append("The full protocol (30 seeds per cell, as the issue's measurement) is the same "
                 f"command with `--seeds 30` (about {30 / args.seeds:.0f} times longer; the "
                 "seeds are the same, so this run's plans are its first ones).")
    lines.append("")
    lines.append("Truth: `tests/shapely_truth.py` draws fresh worlds with numpy and decides "
                 "collisions with shapely (closed polygons, the scene's pose convention), sharing "
                 "no code with muexact's kernels or pools; its standard error per path is "
                 f"`sqrt(p (1 - p) / {args.worlds})`, at most {worst_se:.5f} here. A run "
                 "*violates* when it returns a path whose truth exceeds `p_max`.")
    lines.append("")
    lines.append("**Targets (guarantee on).** Share of runs returning a violating path: "
                 f"{k_all} of {len(cert)} ({_pct(k_all, len(cert))}); one-sided exact binomial "
                 f"test against {risk:g}: p = {p_all:.3g}. Smallest per-cell p-value "
                 f"{worst_cell[0]:.3g} against a Bonferroni level of 0.05 / {n_cells} = "
                 f"{0.05 / max(n_cells, 1):.2g}.")
    lines.append("")
    # summary like the issue's: violation share among returned paths per p_max, test, mode
    lines.append("Share of **returned** paths whose true `p_coll` exceeds `p_max` (all problems "
                 "and planners of a row together):")
    lines.append("")
    head = "| p_max | guarantee | " + " | ".join(SHORT.get(t, t) for t in TESTS) + " |"
    lines.append(head)
    lines.append("|" + " --- |" * (2 + len(TESTS)))
    for p_max in PROBLEMS:
        for g in GUARANTEES:
            cellsx = []
            for t in TESTS:
                vs = [v for k, v in s.items() if k[0] == p_max and k[3] == t and k[4] == g]
                k = sum(v["violations"] for v in vs)
                n = sum(v["solved"] for v in vs)
                cellsx.append(f"{_pct(k, n)} ({k}/{n})")
            lines.append(f"| {p_max} | {g} | " + " | ".join(cellsx) + " |")
    lines.append("")
    lines.append("Per cell: runs; solved % (the paper's, for the SPRT and the z-test); runs "
                 "that return a violating path (of all runs, of returned paths); returned paths "
                 "certified unsafe (lower bound above `p_max`; only possible without the "
                 "guarantee); the worst returned path's truth / `p_max`; median time per plan "
                 "(the search with the gate's certifications) and median search alone; mean "
                 "gate tries per run.")
    lines.append("")
    lines.append("| p_max | problem | planner | test | guarantee | runs | solved % (paper) | "
                 "violating runs | of returned | certified unsafe | worst truth / p_max | "
                 "median s | search s | tries |")
    lines.append("|" + " --- |" * 14)
    for key in sorted(s, key=lambda k: (float(k[0]), k[1], k[2], k[3], k[4])):
        v = s[key]
        p_max, problem, planner, test, g = key
        ref = paper.get((p_max, problem, planner, test))
        solved = f"{100 * v['solved'] / v['runs']:.0f}" + ("" if ref is None else f" ({ref:.0f})")
        worst = "-" if v["worst"] is None else f"{v['worst']:.2f}"
        lines.append(
            f"| {p_max} | {problem} | {SHORT[planner]} | {SHORT.get(test, test)} | {g} | "
            f"{v['runs']} | {solved} | {v['violations']} | {_pct(v['violations'], v['solved'])}"
            f" | {v['unsafe']} | {worst} | {v['time']:.3f} | {v['search']:.3f} | "
            f"{v['tries']:.1f} |")
    lines.append("")
    lines.extend(solved_vs_paper(s, paper))
    lines.append("")
    lines.append("![calibration](calibration.png)")
    lines.append("")
    lines.append("The plot: true `p_coll` of every returned path over its `p_max` (1 = on "
                 "budget; the bars are two standard errors), per `p_max`, without and with the "
                 "guarantee.")
    return "\n".join(lines) + "\n"


def solved_vs_paper(s: dict[tuple[str, ...], dict[str, Any]],
                    paper: dict[tuple[str, str, str, str], float]) -> list[str]:
    """Solved share of the designed test with the guarantee against the paper's SPRT, with z."""
    lines = ["Solved share at `p_max` 0.1 and 0.25: the designed test with the guarantee against "
             "the paper's SPRT (200 runs per cell in the paper; `z` is the two-sample z-score, "
             "|z| <= 2 within sampling error), and our SPRT without the guarantee:", "",
             "| p_max | problem | planner | designed, certified | paper's SPRT | z | "
             "SPRT, none (ours) |", "|" + " --- |" * 7]
    for key in sorted(s, key=lambda k: (float(k[0]), k[1], k[2])):
        p_max, problem, planner, test, g = key
        if p_max == "0.01" or test != "designed" or g != "certified":
            continue
        ref = paper.get((p_max, problem, planner, "sprt"))
        v = s[key]
        ours = v["solved"] / v["runs"]
        sprt = s.get((p_max, problem, planner, "sprt", "none"))
        z = "-"
        if ref is not None:
            q = ref / 100
            pooled = (v["solved"] + 200 * q) / (v["runs"] + 200)
            se = math.sqrt(max(pooled * (1 - pooled), 1e-12) * (1 / v["runs"] + 1 / 200))
            z = f"{(ours - q) / se:+.1f}"
        mine = "-" if sprt is None else f"{100 * sprt['solved'] / sprt['runs']:.0f} %"
        lines.append(f"| {p_max} | {problem} | {SHORT[planner]} | {100 * ours:.0f} % | "
                     f"{'-' if ref is None else f'{ref:.0f} %'} | {z} | {mine} |")
    return lines


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """True p_coll / p_max of returned paths against p_max, both guarantee modes."""
    import matplotlib

    matplotlib.use("Agg")  # a command line of its own: it may pick the backend
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    offsets = {"sprt": -0.12, "ztest": 0.0, "designed": 0.12}
    for ax, g in zip(axes, GUARANTEES, strict=True):
        for t in TESTS:
            pts = [r for r in rows if r["guarantee"] == g and r["test"] == t and r["solved"]]
            xs = [list(PROBLEMS).index(r["p_max"]) + offsets[t] for r in pts]
            ys = [float(r["truth"]) / float(r["p_max"]) for r in pts]
            es = [2 * float(r["truth_se"]) / float(r["p_max"]) for r in pts]
            ax.errorbar(xs, ys, yerr=es, fmt="o", ms=3, alpha=0.6, label=SHORT.get(t, t))
        ax.axhline(1.0, color="k", lw=1)
        ax.set_xticks(range(len(PROBLEMS)), [f"p_max {p}" for p in PROBLEMS])
        ax.set_title(f"--guarantee {g}")
        ax.set_ylabel("true p_coll / p_max")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_section(page: Path, body: str) -> None:
    """Replace (or add) this benchmark's section of ``page``, keeping every other section."""
    text = page.read_text() if page.exists() else "# Ground truth\n"
    start = text.find(SECTION)
    if start < 0:
        new = text.rstrip("\n") + "\n\n" + SECTION + "\n\n" + body
    else:
        nxt = text.find("\n## ", start + len(SECTION))
        tail = "" if nxt < 0 else text[nxt:]
        new = text[:start] + SECTION + "\n\n" + body + tail
    page.write_text(new)


def read_runs(path: Path) -> tuple[list[dict[str, Any]], float]:
    """The rows of a ``calibration_runs.csv`` with their types back, and the wall time noted."""
    ints = ("seed", "solved", "gate_tries", "certified_safe", "certified_unsafe", "violation")
    floats = ("time_s", "gate_s", "certify_s")
    rows = []
    with path.open() as fh:
        for r in csv.DictReader(fh):
            row: dict[str, Any] = dict(r)
            for k in ints:
                row[k] = int(r[k])
            for k in floats:
                row[k] = float(r[k])
            rows.append(row)
    wall_file = path.with_name("wall_s.txt")
    wall = float(wall_file.read_text()) if wall_file.exists() else float("nan")
    return rows, wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=30, help="plans per cell (default 30)")
    ap.add_argument("--worlds", type=int, default=100_000,
                    help="fresh truth worlds per returned path (default 100000)")
    ap.add_argument("--quick", action="store_true", help="a small slice of the cells")
    ap.add_argument("--date", default=None, help="the run's date for the report (default today)")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds first-seed.. (default 0)")
    ap.add_argument("--from-csv", type=Path, nargs="+", default=None,
                    help="rebuild the report from calibration_runs.csv files (their runs "
                         "together, wall times added) instead of planning")
    ap.add_argument("--alternatives", action="store_true",
                    help="instead: the guarantee's alternatives on the hard cells")
    ap.add_argument("--out", type=Path, default=Path("calibration-out"))
    ap.add_argument("--docs", type=Path, default=None,
                    help="the page whose calibration section (and plot) to rewrite")
    args = ap.parse_args(argv)
    if args.alternatives:
        print(alternatives(args.seeds, args.worlds, args.out))
        return 0
    if args.from_csv is not None:
        rows, wall = [], 0.0
        for path in args.from_csv:
            more, w = read_runs(path)
            rows += more
            wall += w
    else:
        seeds = range(args.first_seed, args.first_seed + args.seeds)
        todo = [(c, s) for s in seeds for c in cells(args.quick)]
        rows = []
        t0 = time.perf_counter()
        for cell, seed in tqdm(todo, desc="calibration", unit="plan"):
            rows.append(run_one(cell, seed, args.worlds))
        wall = time.perf_counter() - t0
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "calibration_runs.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (args.out / "wall_s.txt").write_text(f"{wall:.1f}\n")
    body = report(rows, args, wall)
    (args.out / "calibration.md").write_text(SECTION + "\n\n" + body)
    if args.docs is not None:
        plot(rows, args.docs.parent / "calibration.png")
        write_section(args.docs, body)
    else:
        plot(rows, args.out / "calibration.png")
    print(body)
    return 0 if all(math.isfinite(r["time_s"]) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
