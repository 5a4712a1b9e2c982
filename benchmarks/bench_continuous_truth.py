"""Continuous planners and ``certify`` against exact ground truth: reduced 3-SAT scenes.

For random 3-CNF formulas (satisfiable and not, by python-sat) reduced to scenes
(``reductions.sat_to_scene``), run RRT and Hybrid A* with the SPRT, the z-test and the designed
test over several seeds (``muexact.planning.plan``), and report per (planner, test): the success
rate on satisfiable scenes (solved with exact risk <= p_max, decoded to a model python-sat
confirms), the planning-error rate on unsatisfiable ones (a path returned: its exact risk is
above p_max), and how the certified interval and Monte Carlo of every returned or witness path
compare with its exact risk. Writes a markdown table and a calibration plot.

    python benchmarks/bench_continuous_truth.py --formulas 20 --seeds 5 --out docs
"""

from __future__ import annotations

import argparse
import datetime
import random
import statistics
import sys
import time
from pathlib import Path

from tqdm import tqdm


def random_cnf(n: int, m: int, rng: random.Random):
    from reductions import CNF

    return CNF(n, tuple(tuple(v if rng.random() < 0.5 else -v
                              for v in rng.sample(range(1, n + 1), 3)) for _ in range(m)))


def formulas(count: int, seed: int) -> tuple[list, list]:
    """``count`` satisfiable and ``count`` unsatisfiable random 3-CNF, 3-8 variables."""
    from pysat.solvers import Solver

    rng = random.Random(seed)
    sat, unsat = [], []
    while len(sat) < count or len(unsat) < count:
        n = rng.randint(3, 8)
        want_sat = len(sat) < count and (len(unsat) >= count or rng.random() < 0.5)
        m = rng.randint(n, 2 * n) if want_sat else rng.randint(5 * n, 8 * n)
        cnf = random_cnf(n, m, rng)
        with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
            ok = s.solve()
        if ok and len(sat) < count:
            sat.append(cnf)
        elif not ok and len(unsat) < count:
            unsat.append(cnf)
    return sat, unsat


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--formulas", type=int, default=20, help="formulas of each verdict")
    ap.add_argument("--seeds", type=int, default=5, help="planner seeds per formula")
    ap.add_argument("--max-iterations", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0, help="seed of the random formulas")
    ap.add_argument("--out", default=None, help="directory for the plot (default: none)")
    args = ap.parse_args(argv)

    from pysat.solvers import Solver

    from muexact.planning.check.certify import certify_path
    from muexact.planning.planner_api import plan
    from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene, scene_witness

    sat, unsat = formulas(args.formulas, args.seed)
    combos = [(p, t) for p in ("rrt", "hybrid-astar") for t in ("sprt", "ztest", "designed")]
    stats = {c: {"sat_runs": 0, "sat_ok": 0, "sat_err": 0, "unsat_runs": 0, "unsat_err": 0,
                 "bad_decode": 0, "exhausted": 0, "time": []} for c in combos}
    calib: list[tuple[float, float, float, float, str]] = []  # exact, lower, upper, mc, kind
    t0 = time.time()
    jobs = [(cnf, verdict) for verdict, fs in (("sat", sat), ("unsat", unsat)) for cnf in fs]
    bar = tqdm(total=len(jobs) * len(combos) * args.seeds, desc="plans", file=sys.stderr)
    for cnf, verdict in jobs:
        reduced = reduce_cnf_to_scene(cnf)
        scene = reduced.scene
        if verdict == "sat":
            with Solver(name="glucose4", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
                s.solve()
                model = s.get_model()
            w = scene_witness(reduced, model)
            r = certify_path(scene, w, mode="swept", mc_samples=2000)
            calib.append((float(r.exact_upper), r.lower, r.upper, r.mc, "witness"))
        for combo in combos:
            for seed in range(args.seeds):
                t = time.time()
                res = plan(scene, planner=combo[0], test=combo[1], seed=seed,
                           max_iterations=args.max_iterations, mc_samples=2000)
                st = stats[combo]
                st["time"].append(time.time() - t)
                bar.update()
                exact = None
                st["exhausted"] += not res.solved and res.iterations < args.max_iterations
                if res.solved and res.p_coll is not None:
                    exact = res.p_coll.exact_upper
                    calib.append((float(exact), res.p_coll.lower, res.p_coll.upper,
                                  res.p_coll.mc, "planned"))
                if verdict == "unsat":
                    st["unsat_runs"] += 1
                    st["unsat_err"] += bool(res.solved)
                    continue
                st["sat_runs"] += 1
                st["sat_err"] += bool(res.solved and (exact is None or exact > scene.p_max))
                if res.solved and exact is not None and exact <= scene.p_max:
                    d = decode_scene_path(reduced, res.poses)
                    with Solver(name="glucose4",
                                bootstrap_with=[list(c) for c in cnf.clauses]) as s:
                        good = d.ok and d.assignment is not None and s.solve(
                            assumptions=list(d.assignment.literals()))
                    st["sat_ok"] += bool(good)
                    st["bad_decode"] += not good
    bar.close()
    elapsed = time.time() - t0
    today = datetime.date.today().isoformat()
    print(f"<!-- {today}: python benchmarks/bench_continuous_truth.py --formulas "
          f"{args.formulas} --seeds {args.seeds} --max-iterations {args.max_iterations} "
          f"--seed {args.seed}; {elapsed:.0f} s -->")
    sizes = [(c.num_vars, c.num_clauses) for c in sat + unsat]
    print(f"Formulas: {len(sat)} satisfiable, {len(unsat)} unsatisfiable; variables "
          f"{min(s[0] for s in sizes)}-{max(s[0] for s in sizes)}, clauses "
          f"{min(s[1] for s in sizes)}-{max(s[1] for s in sizes)}.\n")
    print("| planner | test | success on sat | unsafe path returned, sat | planning errors on "
          "unsat | bad decodes | search ended before the budget | median s per run |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (p, t), st in stats.items():
        runs = st["sat_runs"] + st["unsat_runs"]
        print(f"| {p} | {t} | {st['sat_ok']}/{st['sat_runs']} | {st['sat_err']}/{st['sat_runs']} "
              f"| {st['unsat_err']}/{st['unsat_runs']} | {st['bad_decode']} | "
              f"{st['exhausted']}/{runs} | {statistics.median(st['time']):.2f} |")
    _oc_table(sorted({c.num_vars for c in sat + unsat}))
    inside = sum(lo <= e <= hi for e, lo, hi, _, _ in calib)
    worst = max((abs(mc - e) for e, _, _, mc, _ in calib), default=0.0)
    print(f"\nCertified interval contains the exact risk: {inside}/{len(calib)} paths; largest "
          f"|Monte Carlo (2000 worlds) - exact|: {worst:.4f}.")
    if args.out:
        _plot(calib, stats, Path(args.out) / "ground_truth_continuous.png", today)
        print(f"\nPlot: {Path(args.out) / 'ground_truth_continuous.png'}")
    return 0


def _oc_table(sizes: list[int]) -> None:
    """One test's exact probability of deciding "safe" at a witness's and a non-witness's risk."""
    from muexact.sequential import decision_table
    from muexact.sequential.oc import p_safe
    from reductions.sat_to_scene import scene_probabilities

    print("\nOne test of one path (exact operating characteristic, paper's settings for p_max):\n")
    print("| variables | p_max | witness risk | P(safe) sprt / ztest / designed | non-witness "
          "risk | P(safe) sprt / ztest / designed |")
    print("| ---: | ---: | ---: | --- | ---: | --- |")
    for n in sizes:
        pr = scene_probabilities(n)
        tables = [decision_table(t, pr.p_max) for t in ("sprt", "ztest", "designed")]
        good = " / ".join(f"{p_safe(tb, float(pr.witness)):.3f}" for tb in tables)
        bad = " / ".join(f"{p_safe(tb, float(pr.nonwitness)):.4f}" for tb in tables)
        print(f"| {n} | {float(pr.p_max):.3f} | {float(pr.witness):.4f} | {good} | "
              f"{float(pr.nonwitness):.4f} | {bad} |")


def _plot(calib: list, stats: dict, path: Path, today: str) -> None:
    """Left: certify's interval and Monte Carlo against the exact risk; right: success rates."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 4.6))
    ax, bx = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for kind, colour in (("witness", "tab:blue"), ("planned", "tab:red")):
        rows = [c for c in calib if c[4] == kind]
        if rows:
            ax.scatter([r[0] for r in rows], [r[3] for r in rows], s=14, color=colour,
                       label=f"{kind} paths: Monte Carlo (2000 worlds)")
            ax.errorbar([r[0] for r in rows], [(r[1] + r[2]) / 2 for r in rows],
                        yerr=[[(r[2] - r[1]) / 2 for r in rows]] * 2, fmt="none",
                        color=colour, alpha=0.5, lw=2)
    lo = min([c[0] for c in calib] + [0.2]) * 0.9
    hi = max([c[0] for c in calib] + [0.3]) * 1.05
    ax.plot([lo, hi], [lo, hi], color="0.4", lw=1, ls="--", label="exact")
    ax.set_xlabel("exact p_coll (Eqs. (1)-(2) on geometric hit sets)")
    ax.set_ylabel("certify: interval (bars, exact here) and Monte Carlo (dots)")
    ax.set_title("certify on reduced 3-SAT scenes", fontsize=9)
    ax.legend(fontsize=7)
    label = {"hybrid-astar": "Hybrid A*", "rrt": "RRT"}
    names = [f"{label.get(p, p)}\n{t}" for p, t in stats]
    ok = [st["sat_ok"] / max(1, st["sat_runs"]) for st in stats.values()]
    err = [st["unsat_err"] / max(1, st["unsat_runs"]) for st in stats.values()]
    xs = range(len(names))
    bx.bar([x - 0.2 for x in xs], ok, width=0.4, color="tab:green",
           label="success rate, satisfiable")
    bx.bar([x + 0.2 for x in xs], err, width=0.4, color="tab:red",
           label="planning-error rate, unsatisfiable")
    bx.set_xticks(list(xs), names, fontsize=7)
    bx.set_ylim(0, 1)
    bx.set_ylabel("fraction of runs")
    bx.set_title(f"planners on reduced scenes ({today})", fontsize=9)
    bx.legend(fontsize=7)
    fig.savefig(path, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    raise SystemExit(main())
