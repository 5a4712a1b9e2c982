"""Exact decisions about logarithms of rationals: ``ln`` to any precision, exact ceilings.

The SPRT's boundaries and first steps are ceilings of ratios of logarithms; they are decided
exactly (precision grows until the value is clear of an integer, ties proved by integer powers),
so a table built from exact settings does not depend on float rounding.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from decimal import Decimal, localcontext
from fractions import Fraction

from muexact import jsonio
from muexact.errors import ParameterError

__all__ = ["ln_decimal", "ceil_log_ratio", "ceil_ln_over"]


#: Digits beyond the wanted ones carried by the logarithm helpers below.
_GUARD = 20

#: Most digits a logarithm helper works with before it gives up on a near tie.
_MAX_PREC = 40_000


def ln_decimal(x: Fraction, prec: int = 60) -> Decimal:
    """``ln(x)`` for rational ``x > 0`` to ``prec`` significant digits, even when ``x`` is near 1.

    ``ln(num) - ln(den)`` would cancel to nothing for ``x = 1 - 10^-100`` at 60 digits; close to
    1 the series of ``2 atanh((x-1)/(x+1))`` is used instead (its terms shrink by ``10^-6`` or
    faster there).

    >>> float(ln_decimal(1 - Fraction(1, 10**100)) * 10**100)
    -1.0
    """
    if x <= 0:
        raise ParameterError("log", f"undefined for {jsonio.brief(x)}")
    num, den = x.numerator, x.denominator
    with localcontext() as ctx:
        ctx.prec = prec + _GUARD
        if abs(num - den) * 1000 >= den:  # |x - 1| >= 1/1000: at most 3 digits cancel
            return +(Decimal(num) / Decimal(den)).ln()
        t = Decimal(num - den) / Decimal(num + den)
        t2 = t * t
        term, total, k = t, t, 1
        tiny = abs(t).scaleb(-(prec + _GUARD))
        while abs(term) > tiny:
            term *= t2
            k += 2
            total += term / k
        result = 2 * total
    with localcontext() as ctx:
        ctx.prec = prec
        return +result


def _ceil_exact(value: Callable[[int], Decimal], is_integer: Callable[[int], bool]) -> int:
    """``ceil(v)`` of a real ``v`` given by ``value(prec)`` (``prec`` correct digits, relative).

    ``is_integer(r)`` says exactly whether ``v == r``; precision grows until ``v`` is clear of
    the nearest integer or proved equal to it.
    """
    prec = 60
    while True:
        x = value(prec)
        mag = 0 if x.is_zero() else max(x.adjusted(), 0)  # digits before the point, less one
        if mag + 30 > prec:  # not even the integer part is known yet
            prec = mag + 60
            continue
        r = int(x.to_integral_value())
        err = Decimal(10) ** (mag - prec + 5)  # generous bound on the error of x
        if abs(x - r) > err:
            return math.ceil(x)
        if is_integer(r):
            return r
        if prec > _MAX_PREC:
            raise ParameterError("log ratio", "too close to an integer to decide; give other "
                                              "settings")
        prec *= 2


def _height_bits(x: Fraction) -> int:
    return max(abs(x.numerator), x.denominator).bit_length()


def ceil_log_ratio(num: Fraction, den: Fraction) -> int:
    """``ceil(log(num) / log(den))`` decided exactly (ties resolved by exact integer powers).

    Precision grows with the size of the answer (``log(1/2)/log(1 - 10^-100)`` is about
    ``7e99``); a tie ``num == den**r`` is tested only when the sizes of ``num`` and ``den`` allow
    it, so no huge power is ever built.

    >>> ceil_log_ratio(Fraction(1, 8), Fraction(1, 2))
    3
    >>> r0 = (1 - Fraction(1, 2 * 10**100)) / (1 - Fraction(3, 2 * 10**100))
    >>> str(ceil_log_ratio(Fraction(16), r0))[:30], len(str(ceil_log_ratio(Fraction(16), r0)))
    ('277258872223978123766892848583', 101)
    """
    if num <= 0 or den <= 0 or den == 1:
        raise ParameterError("log ratio", f"undefined for {jsonio.brief(num)} and "
                                          f"{jsonio.brief(den)}")

    def value(prec: int) -> Decimal:
        with localcontext() as ctx:
            ctx.prec = prec + _GUARD
            return ln_decimal(num, prec + _GUARD) / ln_decimal(den, prec + _GUARD)

    def tie(r: int) -> bool:
        if r == 0:
            return num == 1
        # |numerator| and denominator of den**r are those of den to the |r| (coprime powers)
        if abs(r) * (_height_bits(den) - 1) > _height_bits(num):
            return False
        return den**r == num if r > 0 else (1 / den) ** (-r) == num

    return _ceil_exact(value, tie)


def ceil_ln_over(x: Fraction, p: Fraction) -> int:
    """``ceil(ln(x) / p)`` for rational ``x != 1``: ``ln(x)`` is irrational, so there is no tie.

    >>> ceil_ln_over(Fraction(20), Fraction(1, 100))
    300
    """
    if x <= 0 or x == 1 or p <= 0:
        raise ParameterError("log bound", f"undefined for {jsonio.brief(x)} and "
                                          f"{jsonio.brief(p)}")

    def value(prec: int) -> Decimal:
        with localcontext() as ctx:
            ctx.prec = prec + _GUARD
            return ln_decimal(x, prec + _GUARD) * p.denominator / p.numerator

    return _ceil_exact(value, lambda r: False)
