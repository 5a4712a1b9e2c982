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


def random_cnf(n: int, m: int, rng: random.Random):  # noqa: ANN201
    from reductions import CNF

    return CNF(n, tuple(tuple(v if rng.random() < 0.5 else -v
                              for v in rng.sample(range(1, n + 1), 3)) for _ in range(m)))


def formulas(count: int, seed: int) -> tuple[list, list]:  # noqa: ANN001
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

    from muexact.planning.certify import certify_path
    from muexact.planning.planner_api import plan
    from reductions.sat_to_scene import decode_scene_path, reduce_cnf_to_scene, scene_witness

    sat, unsat = formulas(args.formulas, args.seed)
    combos = [(p, t) for p in ("rrt", "hybrid-astar") for t in ("sprt", "ztest", "designed")]
    stats = {c: {"sat_runs": 0, "sat_ok": 0, "unsat_runs": 0, "unsat_err": 0, "bad_decode": 0,
                 "time": []} for c in combos}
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
                if res.solved and res.p_coll is not None:
                    exact = res.p_coll.exact_upper
                    calib.append((float(exact), res.p_coll.lower, res.p_coll.upper,
                                  res.p_coll.mc, "planned"))
                if verdict == "unsat":
                    st["unsat_runs"] += 1
                    st["unsat_err"] += bool(res.solved)
                    continue
                st["sat_runs"] += 1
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
    print("| planner | test | success on sat (runs) | planning errors on unsat (runs) | "
          "bad decodes | median s per run |")
    print("| --- | --- | --- | --- | --- | --- |")
    for (p, t), st in stats.items():
        print(f"| {p} | {t} | {st['sat_ok']}/{st['sat_runs']} | {st['unsat_err']}/"
              f"{st['unsat_runs']} | {st['bad_decode']} | {statistics.median(st['time']):.2f} |")
    inside = sum(lo <= e <= hi for e, lo, hi, _, _ in calib)
    worst = max((abs(mc - e) for e, _, _, mc, _ in calib), default=0.0)
    print(f"\nCertified interval contains the exact risk: {inside}/{len(calib)} paths; largest "
          f"|Monte Carlo (2000 worlds) - exact|: {worst:.4f}.")
    if args.out:
        _plot(calib, Path(args.out) / "ground_truth_continuous.png", today)
        print(f"\nPlot: {Path(args.out) / 'ground_truth_continuous.png'}")
    return 0


def _plot(calib: list, path: Path, today: str) -> None:  # noqa: ANN001
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 5.0))
    ax = fig.add_subplot(1, 1, 1)
    for kind, colour in (("witness", "tab:blue"), ("planned", "tab:red")):
        rows = [c for c in calib if c[4] == kind]
        if rows:
            ax.scatter([r[0] for r in rows], [r[3] for r in rows], s=14, color=colour,
                       label=f"{kind} paths: Monte Carlo (2000 worlds)")
            ax.errorbar([r[0] for r in rows], [(r[1] + r[2]) / 2 for r in rows],
                        yerr=[[(r[2] - r[1]) / 2 for r in rows]] * 2, fmt="none",
                        color=colour, alpha=0.5, lw=2)
    lim = [0, max([c[0] for c in calib] + [0.01]) * 1.15]
    ax.plot(lim, lim, color="0.4", lw=1, ls="--", label="exact")
    ax.set_xlabel("exact p_coll (Eqs. (1)-(2) on geometric hit sets)")
    ax.set_ylabel("certify: interval (bars) and Monte Carlo (dots)")
    ax.set_title(f"certify on reduced 3-SAT scenes ({today})", fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    raise SystemExit(main())
