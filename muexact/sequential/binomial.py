"""The binomial distribution, computed once for the whole package: exact and float.

Exact probabilities of ``p = a/b`` are integers over ``b**n`` (:func:`over_power` reduces them
cheaply); the float pmf is for searches and plots only.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np

__all__ = ["coefficients", "log_coefficients", "pmf_exact", "cdf_exact", "pmf_float",
           "over_power", "clopper_pearson"]


def coefficients(m: int) -> list[int]:
    """``[C(m, 0), ..., C(m, m)]``.

    >>> coefficients(4)
    [1, 4, 6, 4, 1]
    """
    return [math.comb(m, j) for j in range(m + 1)]


def log_coefficients(m: int) -> np.ndarray:
    """``log C(m, j)`` for ``j = 0..m`` (floats, via lgamma)."""
    return np.array([math.lgamma(m + 1) - math.lgamma(j + 1) - math.lgamma(m - j + 1)
                     for j in range(m + 1)])


def pmf_exact(n: int, p: Fraction) -> list[Fraction]:
    """``P(K = k)`` for ``K ~ Binomial(n, p)``, ``k = 0..n``, as exact Fractions.

    >>> [str(x) for x in pmf_exact(2, Fraction(1, 3))]
    ['4/9', '4/9', '1/9']
    """
    return [over_power(x, p.denominator, n) for x in _numerators(n, p)]


def cdf_exact(n: int, p: Fraction) -> list[Fraction]:
    """``P(K <= k)`` for ``K ~ Binomial(n, p)``, ``k = 0..n``, as exact Fractions.

    >>> [str(x) for x in cdf_exact(2, Fraction(1, 3))]
    ['4/9', '8/9', '1']
    """
    acc, out = 0, []
    for x in _numerators(n, p):
        acc += x
        out.append(over_power(acc, p.denominator, n))
    return out


def _numerators(n: int, p: Fraction) -> list[int]:
    """``C(n, k) a^k (b-a)^(n-k)`` for ``p = a/b``: the pmf times ``b**n``."""
    a, b = p.numerator, p.denominator
    return [w * a**k * (b - a) ** (n - k) for k, w in enumerate(coefficients(n))]


def pmf_float(m: int, p: float) -> np.ndarray:
    """``P(K = j)`` for ``K ~ Binomial(m, p)`` as floats, normalised to sum 1."""
    j = np.arange(m + 1)
    if p == 0.0:
        return np.asarray(j == 0, dtype=float)
    if p == 1.0:
        return np.asarray(j == m, dtype=float)
    pmf = np.exp(log_coefficients(m) + j * math.log(p) + (m - j) * math.log1p(-p))
    normalised: np.ndarray = pmf / pmf.sum()  # removes the lgamma rounding (relative 1e-14)
    return normalised


def over_power(num: int, base: int, exponent: int) -> Fraction:
    """``Fraction(num, base**exponent)``, reduced without a gcd of two huge integers.

    The exact OC's probabilities all have the denominator ``b^n`` of ``p = a/b``; their common
    factors with it are found by gcds with ``b`` alone (cheap), and the reduced pair is coprime
    by construction, so it is not normalised again.

    >>> over_power(12, 10, 3), over_power(0, 7, 5), over_power(2**40, 2, 20)
    (Fraction(3, 250), Fraction(0, 1), Fraction(1048576, 1))
    """
    if num == 0:
        return Fraction(0)
    if base == 1 or exponent == 0:
        return Fraction(num)
    taken = 1  # the part of base**exponent divided out of num so far
    rounds = 0
    while rounds < exponent:
        g = math.gcd(num, base)  # each round takes at most one base's worth of each prime
        if g == 1:
            break
        num //= g
        taken *= g
        rounds += 1
    # per prime q of base, taken holds min(v_q(num), exponent * v_q(base)) factors of q: the gcd
    return _coprime(num, base**exponent // taken)


def _coprime(num: int, den: int) -> Fraction:
    """A Fraction from a coprime pair with ``den > 0``, skipping the (costly) normalisation."""
    make = getattr(Fraction, "_from_coprime_ints", None)  # Python 3.12+
    if make is not None:
        result: Fraction = make(num, den)
        return result
    old: Any = Fraction  # Python <= 3.11 takes _normalize, which its stubs do not declare
    try:
        made: Fraction = old(num, den, _normalize=False)
        return made
    except TypeError:  # pragma: no cover - neither private constructor: normalise
        return Fraction(num, den)


def clopper_pearson(hits: int, n: int, alpha: float) -> tuple[float, float]:
    """Two-sided exact binomial interval for ``hits`` out of ``n`` at level ``1 - alpha``.

    Each end is the root in ``p`` of a binomial tail (``P(K >= hits) = alpha / 2`` for the lower,
    ``P(K <= hits) = alpha / 2`` for the upper end), found by bisection to adjacent floats, the
    bracket's outer end returned; the beta quantiles of scipy within about ``1e-12`` relative,
    without importing scipy (that import was half a second of every ``muexact plan``, and most
    of a ``muexact oracle`` run). The certified collision probability
    (:mod:`muexact.planning.check.certify`) and the oracle's bounds use it.

    >>> lo, hi = clopper_pearson(0, 100, 0.05); lo, round(hi, 4)
    (0.0, 0.0362)
    """
    lo = 0.0 if hits == 0 else _tail_root(hits - 1, n, alpha / 2, upper_tail=True)
    hi = 1.0 if hits == n else _tail_root(hits, n, alpha / 2, upper_tail=False)
    return lo, hi


def _tail_root(m: int, n: int, target: float, upper_tail: bool) -> float:
    """The ``p`` where ``P(K > m)`` (``upper_tail``; increasing in ``p``, the low end returned)
    or ``P(K <= m)`` (decreasing, the high end returned) equals ``target``, ``K ~ Bin(n, p)``."""
    log_comb = math.log(math.comb(n, m))
    a, b = 0.0, 1.0
    while True:
        mid = (a + b) / 2
        if mid <= a or mid >= b:
            return a if upper_tail else b
        low, high = _binomial_tails(m, n, mid, log_comb)
        if (high < target) if upper_tail else (low > target):
            a = mid
        else:
            b = mid


def _binomial_tails(m: int, n: int, p: float, log_comb: float) -> tuple[float, float]:
    """``(P(K <= m), P(K > m))`` for ``K ~ Binomial(n, p)``, ``0 < p < 1``, ``0 <= m < n``.

    The smaller tail is summed from its term next to ``m`` outwards (terms decreasing, so none
    overflows and a small tail keeps its relative precision); the other is one minus it.
    ``log_comb`` is ``log C(n, m)``.
    """
    q = 1.0 - p
    log_term = log_comb + m * math.log(p) + (n - m) * math.log1p(-p)
    below = m < math.floor((n + 1) * p)  # m left of the mode: P(K <= m) is the smaller tail
    if log_term < -745.0:  # the pmf at m underflows: m is far out in one tail
        return (0.0, 1.0) if below else (1.0, 0.0)
    term, total = math.exp(log_term), 0.0
    if below:  # P(K <= m): from m down
        j = m
        while j >= 0 and term > total * 1e-17:
            total += term
            term *= j / (n - j + 1) * q / p
            j -= 1
        return total, 1.0 - total
    j = m + 1  # P(K > m): from m + 1 up
    term *= (n - m) / (m + 1) * p / q
    while j <= n and term > total * 1e-17:
        total += term
        term *= (n - j) / (j + 1) * p / q
        j += 1
    return 1.0 - total, total
