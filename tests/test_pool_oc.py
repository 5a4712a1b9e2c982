"""The exact OC on a finite pool, against brute-force enumeration of pools and draw sequences."""

from __future__ import annotations

import itertools
import json
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.cli import main
from muexact.errors import ParameterError
from muexact.sequential import decision_table, operating_characteristic, table_from_boundaries
from muexact.sequential.pool import (
    all_clean_type_one,
    design_for_pool,
    pool_oc,
    smallest_pool,
)


def _run_table(table, draws: tuple[int, ...]) -> tuple[bool, int]:
    """(safe?, samples used) of ``table`` on one sequence of 0/1 draws, read off the verdicts."""
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        v = int(row[sum(draws[:n])])
        if v != 0:
            return v == 1, n
    raise AssertionError("the last row decides")


def _brute(table, p: Fraction, n_pool: int) -> tuple[Fraction, Fraction]:
    """P(safe) and E[samples]: every pool hit count K, every draw sequence, by enumeration."""
    nmax = table.checkpoints[-1]
    safe = samples = Fraction(0)
    for k in range(n_pool + 1):
        w_k = math.comb(n_pool, k) * p**k * (1 - p) ** (n_pool - k)
        q = Fraction(k, n_pool)
        for draws in itertools.product((0, 1), repeat=nmax):
            pr = w_k * q ** sum(draws) * (1 - q) ** (nmax - sum(draws))
            ok, used = _run_table(table, draws)
            safe += pr * ok
            samples += pr * used
    return safe, samples


@st.composite
def small_tables(draw: st.DrawFn):
    """Threshold tables on at most 3 check points and 7 draws."""
    cps = sorted(draw(st.sets(st.integers(1, 7), min_size=1, max_size=3)))
    acc, rej = [], []
    for i, n in enumerate(cps):
        last = i == len(cps) - 1
        s = draw(st.integers(-1, n))
        u = s + 1 if last else draw(st.integers(s + 1, n + 1))
        acc.append(s)
        rej.append(u)
    return table_from_boundaries(tuple(cps), tuple(acc), tuple(rej))


@settings(max_examples=40, deadline=None)
@given(small_tables(), st.integers(1, 5), st.fractions(0, 1, max_denominator=12))
def test_pool_oc_is_the_enumerated_mixture(table, n_pool: int, p: Fraction) -> None:
    got = pool_oc(table, p, n_pool)
    safe, samples = _brute(table, p, n_pool)
    assert isinstance(got.p_safe, Fraction) and got.p_safe == safe
    assert got.expected_samples == samples and got.p_unsafe == 1 - safe
    approx = pool_oc(table, float(p), n_pool)
    assert approx.p_safe == pytest.approx(float(safe), abs=1e-12)
    assert isinstance(approx.p_unsafe, float)
    assert approx.p_unsafe == pytest.approx(float(1 - safe), abs=1e-12)
    assert approx.expected_samples == pytest.approx(float(samples), rel=1e-9)
    assert sum(approx.stop_probability) == pytest.approx(1.0, abs=1e-12)


def test_pool_oc_at_scale_is_the_mixture_of_nominal_ocs() -> None:
    # a real SPRT table on a pool of 40: the mixture over K of the nominal exact OC at K/40
    t = decision_table("sprt", "0.25", max_samples=60, half_width="0.1")
    p = Fraction(35, 100)  # p0
    want = sum(math.comb(40, k) * p**k * (1 - p) ** (40 - k)
               * operating_characteristic(t, Fraction(k, 40)).p_safe for k in range(41))
    assert pool_oc(t, p, 40).p_safe == want
    # the pool's sampling error raises the type-I error above the nominal one here
    assert want > operating_characteristic(t, p).p_safe


@settings(max_examples=15, deadline=None)
@given(st.fractions(Fraction(1, 100), Fraction(1, 2), max_denominator=200),
       st.integers(1, 60), st.integers(1, 40))
def test_all_clean_bound(p0: Fraction, n_pool: int, samples: int) -> None:
    want = sum(math.comb(n_pool, k) * p0**k * (1 - p0) ** (n_pool - k)
               * Fraction(n_pool - k, n_pool) ** samples for k in range(n_pool + 1))
    assert all_clean_type_one(p0, n_pool, samples) == want
    assert all_clean_type_one(float(p0), n_pool, samples) == pytest.approx(float(want), abs=1e-12)


def test_smallest_pool_is_the_boundary() -> None:
    p0, alpha = Fraction(3, 200), Fraction(1, 20)
    n = smallest_pool(p0, alpha, 300)

    def bound(m: int) -> Fraction:
        return sum(math.comb(m, k) * p0**k * (1 - p0) ** (m - k) * Fraction(m - k, m) ** 300
                   for k in range(m + 1))

    assert bound(n) <= alpha < bound(n - 1)
    with pytest.raises(ParameterError, match="infinite pool"):
        smallest_pool(Fraction(1, 100), Fraction(1, 20), 100)  # 0.99^100 = 0.37 > 0.05


def _all_clean_exact(p0: Fraction, m: int, samples: int) -> Fraction:
    return sum(math.comb(m, k) * p0**k * (1 - p0) ** (m - k) * Fraction(m - k, m) ** samples
               for k in range(m + 1))


@pytest.mark.parametrize("p0", [Fraction(3, 200), Fraction(1, 50), Fraction(1, 7)])
@pytest.mark.parametrize("m", [17, 40, 123])
def test_smallest_pool_is_exact_on_the_boundary(p0: Fraction, m: int) -> None:
    """alpha exactly at (or a hair below) the bound of a pool of m: the float bisection lands a
    pool off, and the exact correction (both ways) must bring it back."""
    samples = 60
    on = _all_clean_exact(p0, m, samples)
    assert smallest_pool(p0, on, samples) == m  # bound(m) <= alpha < bound(m - 1)
    below = on - Fraction(1, 10**40)
    assert smallest_pool(p0, below, samples) == m + 1


def test_designed_for_the_pool_meets_alpha_on_the_pool() -> None:
    opts = {"max_samples": 60, "step": 10}
    made = design_for_pool("0.25", 30, **opts)
    p0 = made.test.config.p0
    eff = sum(math.comb(30, k) * p0**k * (1 - p0) ** (30 - k)
              * operating_characteristic(made.test.table, Fraction(k, 30)).p_safe
              for k in range(31))
    assert eff == made.effective_type_one <= Fraction(1, 20)
    # the same table through decision_table, as the planners build it
    assert decision_table("designed", "0.25", pool=30, **opts).verdict[0].tolist() == \
        made.test.table.verdict[0].tolist()
    # the effective OC decreases in p, so p0 is the worst case of p >= p0
    later = [pool_oc(made.test.table, p0 + Fraction(j, 50), 30).p_safe for j in range(0, 6)]
    assert all(a >= b for a, b in itertools.pairwise(later))


def test_too_small_a_pool_is_refused_naming_the_smallest() -> None:
    need = smallest_pool(Fraction(3, 200), Fraction(1, 20), 300)
    with pytest.raises(ParameterError, match=f"smallest pool that works is {need}"):
        design_for_pool("0.01", need - 1)
    with pytest.raises(ParameterError, match="only the designed test"):
        decision_table("sprt", "0.1", pool=1000)


def test_cli_pool_reports_the_effective_oc(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["oc", "--test", "sprt", "--p-max", "0.25", "--max-samples", "60", "--half-width",
            "0.1", "--true-p", "13/50", "--pool", "40", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    t = decision_table("sprt", "0.25", max_samples=60, half_width="0.1")
    assert doc["pool"] == 40
    assert Fraction(doc["p_safe_exact"]) == pool_oc(t, Fraction(13, 50), 40).p_safe
    assert Fraction(doc["nominal"]["p_safe_exact"]) == \
        operating_characteristic(t, Fraction(13, 50)).p_safe


def test_smallest_pool_can_be_one_world() -> None:
    # one world hit w.p. p0 = 2/3: "all clean" passes w.p. 1/3 = alpha exactly; the float
    # bisection says 2, the exact correction must come down to 1
    assert smallest_pool(Fraction(2, 3), Fraction(1, 3), 5) == 1


def test_the_all_clean_fallback_at_the_smallest_pool() -> None:
    """At the smallest pool only "safe iff every draw is clean" works: the fallback, whose
    table declares safe only after all draws (checked here draw by draw) and whose effective
    type-I error, recomputed by enumeration of the pool, is at most alpha."""
    d = design_for_pool("0.5", 5, max_samples=40)
    assert d.pool == d.smallest_pool == 5 and d.design_alpha == 0
    assert d.test.method == "all-clean fixed-sample (pool fallback)"
    table = d.test.table
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        assert int(row[0]) == (1 if n == 40 else 0)  # clean so far: safe only at the end
        assert all(int(v) == -1 for v in row[1:])     # any collision: unsafe at once
    p0 = Fraction(51, 100)
    want = sum(math.comb(5, k) * p0**k * (1 - p0) ** (5 - k) * Fraction(5 - k, 5) ** 40
               for k in range(6))
    assert d.effective_type_one == want <= Fraction(1, 20)


def test_the_designed_test_is_not_the_fallback_on_a_roomy_pool() -> None:
    d = design_for_pool("0.1", 1000)
    assert d.test.method != "all-clean fixed-sample (pool fallback)"
    assert 0 < d.design_alpha < Fraction(1, 20) and d.effective_type_one <= Fraction(1, 20)
