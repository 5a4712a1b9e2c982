"""CI slice of benchmarks/bench_calibration.py: guaranteed paths against the shapely truth."""

from __future__ import annotations

import sys
from fractions import Fraction
from math import comb
from pathlib import Path

from scipy.stats import beta

sys.path.insert(0, str(Path(__file__).resolve().parent))
from shapely_truth import true_p_coll  # noqa: E402

from muexact.planning import plan  # noqa: E402

CELLS = [("HG-HU", "rrt", "sprt", "0.1"), ("MG-SU", "rrt", "sprt", "0.25"),
         ("HG-HU", "rrt", "ztest", "0.25")]
SEEDS = range(3)
WORLDS = 10_000


def _critical(n: int, risk: Fraction, level: Fraction) -> int:
    """Smallest ``k`` with ``P(Bin(n, risk) > k) <= level``, exactly."""
    tail = Fraction(1)
    for k in range(n + 1):
        tail -= comb(n, k) * risk**k * (1 - risk) ** (n - k)
        if tail <= level:
            return k
    return n


def test_guaranteed_paths_keep_their_budget_against_an_independent_truth() -> None:
    runs = violations = 0
    for problem, planner, test, p_max in CELLS:
        for seed in SEEDS:
            r = plan(problem, planner=planner, test=test, p_max=p_max, seed=seed,
                     mode="endpoints")
            runs += 1
            if not r.solved:
                continue
            assert r.certified_safe
            t = true_p_coll(r.scene, r.poses, WORLDS, seed=1000 + seed)
            # the truth is clearly over budget when its exact 99.9 % lower bound is above p_max
            low = beta.ppf(0.001, t.hits, WORLDS - t.hits + 1) if t.hits else 0.0
            violations += low > float(p_max)
    # with the guarantee a run violates with probability <= 1 - c = 0.01; more violations than
    # the exact binomial 0.1 % critical value would refute it
    assert violations <= _critical(runs, Fraction(1, 100), Fraction(1, 1000))


def test_the_truth_agrees_with_muexacts_certification() -> None:
    # two implementations that share nothing but the scene: the shapely truth must fall in
    # certify_path's 0.99 interval (widened by four of the truth's standard errors)
    from muexact.planning.check.certify import certify_path
    from muexact.planning.scenes.sceneio import builtin_scene

    s = builtin_scene("BL")
    assert true_p_coll(s, [s.start], 5000, seed=3).hits == 0  # nothing near the start
    path = [(4.7, 1.6, 0.3), (5.0, 2.1, 0.0), (3.4, 5.3, 1.2)]  # through the wall, the block
    t = true_p_coll(s, path, WORLDS, seed=4)
    c = certify_path(s, path, mode="endpoints", rng=5, mc_samples=1000)
    assert 0.05 < t.estimate < 0.95
    assert c.lower - 4 * t.stderr <= t.estimate <= c.upper + 4 * t.stderr
