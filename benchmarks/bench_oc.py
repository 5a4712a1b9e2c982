"""Benchmark: exact OC of one configuration at one p, and the designed boundaries, N_max = 300.

Run: ``python benchmarks/bench_oc.py [--repeats R] [--pool 1000]``. Prints medians (ms) as
Markdown tables; targets: OC at one float p < 10 ms, designed boundaries < 1 s; with ``--pool``
also the effective OC on a pool (exact and float) and the design for the pool.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from fractions import Fraction

import numpy as np
from tqdm import tqdm

from muexact.sequential import (
    DecisionTable,
    decision_table,
    operating_characteristic,
    ztest_config,
)
from muexact.sequential.designed import design_uncached


def _median_ms(fn: Callable[[], object], repeats: int, bar: tqdm) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
        bar.update(1)
    return statistics.median(times)


def _widest() -> DecisionTable:
    """Every count goes on until N_max = 300: the DP carries all 301 counts (its worst case)."""
    cps = tuple(range(10, 301, 10))
    rows = [np.zeros(n + 1, dtype=np.int8) for n in cps[:-1]]
    rows.append(np.where(np.arange(301) <= 30, 1, -1).astype(np.int8))
    return DecisionTable(cps, tuple(rows), "fixed", ztest_config("0.1", max_samples=300))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=200, help="repeats of each OC timing")
    ap.add_argument("--design-repeats", type=int, default=7, help="repeats of each design")
    ap.add_argument("--pool", type=int, default=1000,
                    help="also time the effective OC on a pool of this size (0: skip)")
    ap.add_argument("--pool-repeats", type=int, default=3, help="repeats of each pool timing")
    args = ap.parse_args()
    tables = {
        "sprt p_max=0.01 (paper, N=300)": decision_table("sprt", "0.01"),
        "ztest p_max=0.01 (paper, N=300)": decision_table("ztest", "0.01"),
        "designed p_max=0.01 (N=300)": decision_table("designed", "0.01"),
        "sprt p_max=0.1, N=300": decision_table("sprt", "0.1", max_samples=300),
        "ztest p_max=0.25, N=300": decision_table("ztest", "0.25", max_samples=300),
        "fixed-sample test checked every 10, N=300 (widest live band)": _widest(),
        "designed p_max=0.1, N=300": decision_table("designed", "0.1", max_samples=300),
    }
    designs = {
        "designed p_max=0.01 (N=300)": dict(p_max="0.01"),
        "designed p_max=0.1, N=300": dict(p_max="0.1", max_samples=300),
        "designed p_max=0.25, N=300": dict(p_max="0.25", max_samples=300),
    }
    total = len(tables) * (2 * args.repeats + 5) + len(designs) * args.design_repeats
    rows = []
    with tqdm(total=total, desc="bench_oc") as bar:
        for name, t in tables.items():
            p = float(t.config.p_max) * 0.9
            fl = _median_ms(lambda t=t, p=p: operating_characteristic(t, p), args.repeats, bar)
            q = Fraction(t.config.p_max) * Fraction(9, 10)
            ex = _median_ms(lambda t=t, q=q: operating_characteristic(t, q), 5, bar)
            bar.update(args.repeats - 5)
            rows.append((name, fl, ex))
        drows = []
        for name, kw in designs.items():
            kw = dict(kw)
            p_max = kw.pop("p_max")
            ms = _median_ms(lambda p_max=p_max, kw=kw: design_uncached(p_max, **kw),
                            args.design_repeats, bar)
            drows.append((name, ms))
    print("| configuration | OC at one float p (ms) | exact Fraction p (ms) | exact / float |")
    print("| --- | ---: | ---: | ---: |")
    for name, fl, ex in rows:
        print(f"| {name} | {fl:.3f} | {ex:.1f} | {ex / fl:.0f}x |")
    print()
    print("| design | boundaries, exact certification included (ms) |")
    print("| --- | ---: |")
    for name, ms in drows:
        print(f"| {name} | {ms:.0f} |")
    if args.pool:
        pool_rows(args.pool, args.pool_repeats)


def pool_rows(n_pool: int, repeats: int) -> None:
    """The effective OC on a pool at p0 (exact and float) and the design for the pool."""
    from muexact.sequential import cache
    from muexact.sequential.pool import design_for_pool, pool_oc

    cases = [(t, p) for p in ("0.01", "0.1", "0.25") for t in ("sprt", "designed")]
    with tqdm(total=len(cases) * repeats * 3, desc="pool OC") as bar:
        out = []
        for test, p_max in cases:
            t = decision_table(test, p_max)
            p0 = Fraction(p_max) * Fraction(3, 2) if p_max == "0.01" else \
                Fraction(p_max) + Fraction(1, 100)
            ex = _median_ms(lambda t=t, p0=p0: pool_oc(t, p0, n_pool), repeats, bar)
            fl = _median_ms(lambda t=t, p0=p0: pool_oc(t, float(p0), n_pool), repeats, bar)

            def fresh(p_max: str = p_max) -> object:
                cache.clear()
                return design_for_pool(p_max, n_pool)

            ds = _median_ms(fresh, repeats, bar) if test == "designed" else float("nan")
            out.append((f"{test} p_max={p_max}", ex, fl, ds))
    print()
    print(f"| configuration, pool of {n_pool} | effective OC at p0, exact (ms) | float (ms) | "
          "design for the pool (ms) |")
    print("| --- | ---: | ---: | ---: |")
    for name, ex, fl, ds in out:
        print(f"| {name} | {ex:.0f} | {fl:.1f} | {'-' if ds != ds else f'{ds:.0f}'} |")


if __name__ == "__main__":
    main()
