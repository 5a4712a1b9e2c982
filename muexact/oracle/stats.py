"""Exact binomial bounds: Clopper-Pearson decisions in ``Fraction`` arithmetic, bounds for show.

The one-sided Clopper-Pearson lower bound ``L`` of a rate at confidence ``C`` after ``k`` events
in ``n`` trials solves ``P_L(X >= k) = 1 - C``. Since ``P_p(X >= k)`` grows with ``p``, ``L > r``
holds exactly when ``P_r(X >= k) < 1 - C``: the verdicts compare exact binomial tails and never
a rounded bound. The bound's value itself (irrational in general) is reported as a float.
"""

from __future__ import annotations

import math
from fractions import Fraction

from muexact.errors import ParameterError
from muexact.sequential.binomial import clopper_pearson


def binomial_tail(k: int, n: int, p: Fraction) -> Fraction:
    """Exactly ``P(X >= k)`` for ``X ~ Binomial(n, p)``.

    >>> binomial_tail(1, 2, Fraction(1, 2))
    Fraction(3, 4)
    """
    if k <= 0:
        return Fraction(1)
    if k > n:
        return Fraction(0)
    q = 1 - p
    return sum((math.comb(n, i) * p**i * q ** (n - i) for i in range(k, n + 1)), Fraction(0))


def binomial_cdf(k: int, n: int, p: Fraction) -> Fraction:
    """Exactly ``P(X <= k)`` for ``X ~ Binomial(n, p)``."""
    return 1 - binomial_tail(k + 1, n, p)


def lower_bound_exceeds(k: int, n: int, rate: Fraction, confidence: Fraction) -> bool:
    """Whether the one-sided Clopper-Pearson lower bound (``k`` of ``n``, at ``confidence``)
    is above ``rate``: decided exactly."""
    if k == 0:
        return False
    return binomial_tail(k, n, rate) < 1 - confidence


def upper_bound_below(k: int, n: int, rate: Fraction, confidence: Fraction) -> bool:
    """Whether the one-sided Clopper-Pearson upper bound is below ``rate``: decided exactly."""
    if k >= n:
        return False
    return binomial_cdf(k, n, rate) < 1 - confidence


def cp_lower(k: int, n: int, confidence: Fraction) -> float:
    """The one-sided Clopper-Pearson lower bound as a float (0 when ``k == 0``): the ``p`` with
    ``P_p(X >= k) = 1 - confidence``, the lower end of the two-sided interval at level
    ``1 - 2 (1 - confidence)`` (:func:`muexact.sequential.binomial.clopper_pearson`, which needs no
    scipy: importing ``scipy.stats`` was most of a ``muexact oracle`` run's start).

    >>> round(cp_lower(5, 10, Fraction(95, 100)), 6)
    0.222441
    """
    if k == 0:
        return 0.0
    return clopper_pearson(k, n, 2 * float(1 - confidence))[0]


def cp_upper(k: int, n: int, confidence: Fraction) -> float:
    """The one-sided Clopper-Pearson upper bound as a float (1 when ``k == n``): the ``p`` with
    ``P_p(X <= k) = 1 - confidence``.

    >>> round(cp_upper(0, 100, Fraction(95, 100)), 6)
    0.029513
    """
    if k >= n:
        return 1.0
    return clopper_pearson(k, n, 2 * float(1 - confidence))[1]


def as_fraction(value: object, name: str) -> Fraction:
    """An exact number from a Fraction, an int, a text (``parse_rational``) or a float (read as
    the decimal it prints as, so ``0.99`` is 99/100)."""
    from muexact.rationals import parse_rational

    if isinstance(value, bool):
        raise ParameterError(name, f"expected a number, got {value!r}")
    if isinstance(value, (Fraction, int)):
        return Fraction(value)
    if isinstance(value, (float, str)):
        try:
            return parse_rational(repr(value) if isinstance(value, float) else value)
        except (ValueError, ZeroDivisionError):
            raise ParameterError(name, f"{value!r} is not a number") from None
    raise ParameterError(name, f"expected a number, got {type(value).__name__}")


def check_confidence(confidence: object, name: str = "confidence") -> Fraction:
    """``confidence`` as a Fraction strictly inside (0, 1)."""
    c = as_fraction(confidence, name)
    if not 0 < c < 1:
        raise ParameterError(name, f"must lie strictly between 0 and 1, got {confidence}")
    return c


def check_rate(rate: object, name: str) -> Fraction:
    """``rate`` as a Fraction in [0, 1]."""
    r = as_fraction(rate, name)
    if not 0 <= r <= 1:
        raise ParameterError(name, f"must lie in [0, 1], got {rate}")
    return r
