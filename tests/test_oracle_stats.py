"""The oracle's one-sided Clopper-Pearson bounds (muexact.oracle.stats), computed without scipy,
against scipy's beta quantiles over many (hits, trials, confidence), and the oracle's exact
verdicts consistent with them."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction

import pytest
from scipy.stats import beta

from muexact.oracle import stats

CONFIDENCES = ("1/2", "0.8", "0.9", "0.95", "0.99", "0.999", "0.999999")
TRIALS = (1, 2, 3, 7, 20, 61, 200, 1000, 4000)


def _hits(n: int) -> list[int]:
    """Every count for small ``n``; the ends, the middle and a spread for large ``n``."""
    if n <= 20:
        return list(range(n + 1))
    return sorted({0, 1, 2, 3, n // 7, n // 3, n // 2, n - 3, n - 2, n - 1, n})


def _close(ours: float, theirs: float) -> bool:
    return abs(ours - theirs) <= 1e-9 * abs(theirs) + 1e-300


@pytest.mark.parametrize("level", CONFIDENCES)
def test_the_bounds_are_the_beta_quantiles(level: str) -> None:
    c = Fraction(level)
    bad = []
    for n in TRIALS:
        for k in _hits(n):
            low = beta.ppf(float(1 - c), k, n - k + 1) if k else 0.0
            high = beta.ppf(float(c), k + 1, n - k) if k < n else 1.0
            got_low, got_high = stats.cp_lower(k, n, c), stats.cp_upper(k, n, c)
            if not (_close(got_low, low) and _close(got_high, high)):
                bad.append((k, n, got_low, low, got_high, high))
    assert not bad, bad[:5]


@pytest.mark.parametrize("level", ("0.9", "0.99"))
def test_the_exact_verdicts_agree_with_the_bounds(level: str) -> None:
    # "the lower bound exceeds r" is decided on exact tails; away from a tie it must agree with
    # the float bound (ties within 1e-9 are not compared)
    c = Fraction(level)
    for n in (10, 57, 160):
        for k in _hits(n):
            low, high = stats.cp_lower(k, n, c), stats.cp_upper(k, n, c)
            for r in (Fraction(1, 100), Fraction(1, 10), Fraction(1, 4), Fraction(1, 2),
                      Fraction(9, 10)):
                if abs(low - float(r)) > 1e-9:
                    assert stats.lower_bound_exceeds(k, n, r, c) == (low > float(r)), (k, n, r)
                if abs(high - float(r)) > 1e-9:
                    assert stats.upper_bound_below(k, n, r, c) == (high < float(r)), (k, n, r)


def test_the_oracle_does_not_import_scipy() -> None:
    code = ("import sys\nfrom fractions import Fraction\nfrom muexact.oracle import check, "
            "stats\nstats.cp_lower(3, 10, Fraction(99, 100)); stats.cp_upper(3, 10, "
            "Fraction(99, 100))\nprint(sorted(m for m in sys.modules if m.split('.')[0] == "
            "'scipy'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"
