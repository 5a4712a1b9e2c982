"""Validated, frozen settings of the sequential tests, with the paper's defaults per ``p_max``.

Every probability and error rate is held as an exact ``Fraction`` (a float given by the caller is
read as the shortest decimal that spells it, so ``0.1`` is 1/10), so that the decision tables built
from a configuration are exact and the exact OC of a configuration is well defined.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal, localcontext
from fractions import Fraction
from functools import lru_cache
from statistics import NormalDist
from typing import Any, TypeVar

from muexact import jsonio
from muexact.errors import ParameterError

#: the paper's error rates and step (Section VI)
PAPER_ALPHA = Fraction(1, 20)
PAPER_BETA = Fraction(1, 5)
PAPER_STEP = 10

Number = int | float | str | Fraction


def as_fraction(value: Any, name: str) -> Fraction:
    """Read a parameter exactly: int, Fraction, a decimal/fraction string, or a float (by repr).

    >>> as_fraction(0.1, "p_max"), as_fraction("11/100", "p")
    (Fraction(1, 10), Fraction(11, 100))
    """
    if isinstance(value, bool):
        raise ParameterError(name, f"expected a number, got {value!r}")
    if isinstance(value, Fraction):
        return value
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ParameterError(name, f"{value!r} is not a finite number")
        return jsonio.rational(repr(value))
    if isinstance(value, str):
        try:
            return jsonio.rational(value)
        except (ValueError, ZeroDivisionError):
            raise ParameterError(
                name, f"{jsonio.brief(value)} is not a number (use e.g. \"11/100\" or \"0.11\")"
            ) from None
    raise ParameterError(name, f"expected a number, got {type(value).__name__}")


def _as_int(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(name, f"expected an integer, got {value!r}")
    return int(value)


def _open_unit(value: Fraction, name: str) -> None:
    if not 0 < value < 1:
        raise ParameterError(name, f"must lie strictly between 0 and 1, got {jsonio.brief(value)}")


def _error_rate(value: Fraction, name: str) -> None:
    if not 0 < value < Fraction(1, 2):
        raise ParameterError(name, f"must lie strictly between 0 and 1/2, got "
                                   f"{jsonio.brief(value)}")


#: Largest N_max accepted: a decision table holds about N_max^2 / (2 step) verdicts, and the
#: exact OC is a DP over them (the paper uses N_max = 300).
MAX_SAMPLES = 20_000


def _at_most(value: int, limit: int, name: str) -> None:
    if value > limit:
        raise ParameterError(name, f"{value} exceeds the limit of {limit}")


def _positive_int(value: int, name: str) -> None:
    if value <= 0:
        raise ParameterError(name, f"must be a positive integer, got {value}")


#: Most decimal digits in the numerator or denominator of an exact probability or rate of a
#: sequential test (``p_max``, ``half_width``, ``alpha``, ``beta``, the true ``p`` of an exact
#: OC). The exact OC and the exact verdicts raise such numbers to powers up to ``N_max``, so a
#: 1 000-digit ``p`` means 300 000-digit integers; 200 digits keep every command within seconds
#: and still allow ``p_max = 1e-199`` (see docs/sprt.md, "Limits").
MAX_EXACT_DIGITS = 200


def check_exact_size(value: Fraction, name: str) -> Fraction:
    """``value`` if its numerator and denominator have at most MAX_EXACT_DIGITS digits.

    >>> try:
    ...     check_exact_size(Fraction(1, 10**300), "p_max")
    ... except ParameterError as exc:
    ...     print(exc.problem[-65:])
    has more digits than the 200 exact tests allow; give fewer digits
    """
    limit = 10**MAX_EXACT_DIGITS
    if abs(value.numerator) >= limit or value.denominator >= limit:
        raise ParameterError(name, f"{jsonio.brief(value)} has more digits than the "
                                   f"{MAX_EXACT_DIGITS} exact tests allow; give fewer digits")
    return value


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


@dataclass(frozen=True)
class PaperSettings:
    """The published settings for one ``p_max``: indifference half-width, error rates, budget."""

    p_max: Fraction
    half_width: Fraction
    alpha: Fraction
    beta: Fraction
    max_samples: int
    step: int


def defaults(p_max: Number) -> PaperSettings:
    """The paper's settings: ``d = p_max/2, N_max = 300`` if ``p_max <= 0.01``, else ``0.01, 250``.

    >>> s = defaults("0.1"); (s.half_width, s.max_samples)
    (Fraction(1, 100), 250)
    """
    p = as_fraction(p_max, "p_max")
    _open_unit(p, "p_max")
    check_exact_size(p, "p_max")
    if p <= Fraction(1, 100):
        return PaperSettings(p, p / 2, PAPER_ALPHA, PAPER_BETA, 300, PAPER_STEP)
    return PaperSettings(p, Fraction(1, 100), PAPER_ALPHA, PAPER_BETA, 250, PAPER_STEP)


def checkpoints_from(first: int, step: int, max_samples: int) -> tuple[int, ...]:
    """Cumulative sample counts ``first, first+step, ...``, the last cut at ``max_samples``.

    >>> checkpoints_from(2, 10, 30)
    (2, 12, 22, 30)
    """
    out = list(range(first, max_samples, step))
    out.append(max_samples)
    return tuple(out)


@dataclass(frozen=True)
class SPRTConfig:
    """Algorithm 1 with the published settings' semantics (see docs/sprt.md).

    ``p0 = p_max + d`` (H0, unsafe), ``p1 = p_max - d`` (H1, safe); ``first_step`` is the number of
    samples drawn before the first check; ``conservative`` is ``"I"`` (undecided -> unsafe) or
    ``"II"`` (undecided -> safe).
    """

    p_max: Fraction
    half_width: Fraction
    alpha: Fraction
    beta: Fraction
    max_samples: int
    step: int
    first_step: int
    conservative: str

    @property
    def p0(self) -> Fraction:
        """The unsafe simple hypothesis H0."""
        return self.p_max + self.half_width

    @property
    def p1(self) -> Fraction:
        """The safe simple hypothesis H1."""
        return self.p_max - self.half_width

    @property
    def checkpoints(self) -> tuple[int, ...]:
        """Cumulative sample counts after which the test checks."""
        return checkpoints_from(self.first_step, self.step, self.max_samples)

    @property
    def log_thresholds(self) -> tuple[float, float]:
        """``(A, B) = (log(beta/(1-alpha)), log((1-beta)/alpha))`` as floats."""
        return (math.log(self.beta / (1 - self.alpha)), math.log((1 - self.beta) / self.alpha))

    @property
    def log_ratios(self) -> tuple[float, float]:
        """Per-collision ``log(p1/p0)`` and per-clean-sample ``log((1-p1)/(1-p0))`` (floats)."""
        return (math.log(self.p1 / self.p0), math.log((1 - self.p1) / (1 - self.p0)))

    def first_safe_checkpoint(self) -> int | None:
        """The first check point at which all-clean samples reach ``B`` (``None``: never)."""
        need = ceil_log_ratio((1 - self.beta) / self.alpha, (1 - self.p1) / (1 - self.p0))
        for c in self.checkpoints:
            if c >= need:
                return c
        return None


def sprt_config(
    p_max: Number,
    *,
    half_width: Number | None = None,
    alpha: Number | None = None,
    beta: Number | None = None,
    max_samples: int | None = None,
    step: int | None = None,
    first_step: int | None = None,
    conservative: str = "I",
) -> SPRTConfig:
    """Validate SPRT settings, filling the paper's defaults for ``p_max`` (``defaults``).

    The default first step is the smallest sample count that could end the test,
    ``min(ceil(B / log((1-p1)/(1-p0))), ceil(A / log(p1/p0)))``.

    >>> c = sprt_config("0.1"); (c.p0, c.p1, c.first_step, c.max_samples)
    (Fraction(11, 100), Fraction(9, 100), 8, 250)
    """
    d = defaults(p_max)
    hw = d.half_width if half_width is None else as_fraction(half_width, "half_width")
    a = d.alpha if alpha is None else as_fraction(alpha, "alpha")
    b = d.beta if beta is None else as_fraction(beta, "beta")
    n_max = d.max_samples if max_samples is None else _as_int(max_samples, "max_samples")
    st = d.step if step is None else _as_int(step, "step")
    if hw <= 0:
        raise ParameterError("half_width", f"must be positive, got {jsonio.brief(hw)}")
    check_exact_size(hw, "half_width")
    check_exact_size(a, "alpha")
    check_exact_size(b, "beta")
    _open_unit(d.p_max + hw, "p0 = p_max + half_width")
    _open_unit(d.p_max - hw, "p1 = p_max - half_width")
    _error_rate(a, "alpha")
    _error_rate(b, "beta")
    _positive_int(st, "step")
    _positive_int(n_max, "max_samples")
    _at_most(n_max, MAX_SAMPLES, "max_samples")
    if conservative not in ("I", "II"):
        raise ParameterError("conservative", f"must be 'I' or 'II', got {conservative!r}")
    p0, p1 = d.p_max + hw, d.p_max - hw
    if first_step is None:
        fs = min(
            ceil_log_ratio((1 - b) / a, (1 - p1) / (1 - p0)),
            ceil_log_ratio(b / (1 - a), p1 / p0),
        )
    else:
        fs = _as_int(first_step, "first_step")
        _positive_int(fs, "first_step")
    if n_max < fs:
        raise ParameterError(
            "max_samples", f"N_max = {n_max} is below the first step ({jsonio.brief(fs)} "
                           "samples)"
        )
    return SPRTConfig(d.p_max, hw, a, b, n_max, st, fs, conservative)


@dataclass(frozen=True)
class ZTestConfig:
    """The naive Monte Carlo z-test of Section VI (Ross, Simulation, ch. 2).

    ``z`` is the ``1 - alpha`` normal quantile (a float, taken exactly as the rational it spells);
    ``initial_samples`` is the size of the first batch.
    """

    p_max: Fraction
    alpha: Fraction
    max_samples: int
    step: int
    initial_samples: int
    z: float

    @property
    def checkpoints(self) -> tuple[int, ...]:
        """Cumulative sample counts after which the test checks."""
        return checkpoints_from(self.initial_samples, self.step, self.max_samples)


def ztest_config(
    p_max: Number,
    *,
    alpha: Number | None = None,
    max_samples: int | None = None,
    step: int | None = None,
    initial_samples: int | None = None,
    half_width: Number | None = None,
    beta: Number | None = None,
    z: float | None = None,
) -> ZTestConfig:
    """Validate z-test settings with the paper's defaults.

    The default first batch is ``max(N_init, ceil(log(1/alpha)/p_max))`` where ``N_init`` is the
    first check point at which the SPRT with the same settings (``half_width``, ``beta`` are used
    only for this) could declare safe: 300, 128 and 110 samples for ``p_max`` 0.01, 0.1, 0.25.

    >>> ztest_config("0.01").initial_samples, ztest_config("0.25").initial_samples
    (300, 110)
    """
    d = defaults(p_max)
    a = d.alpha if alpha is None else as_fraction(alpha, "alpha")
    _error_rate(a, "alpha")
    check_exact_size(a, "alpha")
    n_max = d.max_samples if max_samples is None else _as_int(max_samples, "max_samples")
    st = d.step if step is None else _as_int(step, "step")
    _positive_int(st, "step")
    _positive_int(n_max, "max_samples")
    _at_most(n_max, MAX_SAMPLES, "max_samples")
    if z is None:
        zq = NormalDist().inv_cdf(1 - float(a))
    else:
        if isinstance(z, bool) or not isinstance(z, (int, float)) or not z > 0:
            raise ParameterError("z", f"must be a positive number, got {z!r}")
        zq = float(z)
    if initial_samples is None:
        need = ceil_ln_over(1 / a, d.p_max)
        sprt = sprt_config(
            p_max, half_width=half_width, alpha=a, beta=beta, max_samples=n_max, step=st
        )
        n_init = sprt.first_safe_checkpoint()
        init = max(n_init or 0, need)
    else:
        init = _as_int(initial_samples, "initial_samples")
        _positive_int(init, "initial_samples")
    if n_max < init:
        raise ParameterError(
            "max_samples", f"N_max = {n_max} is below the first step ({jsonio.brief(init)} "
                           "samples)"
        )
    return ZTestConfig(d.p_max, a, n_max, st, init, zq)



C = TypeVar("C")


@lru_cache(maxsize=512)
def _memo(builder: Callable[..., Any], p_max: Any, options: tuple[tuple[str, Any], ...]) -> Any:
    return builder(p_max, **dict(options))


def memoised(builder: Callable[..., C], p_max: Any, options: dict[str, Any]) -> C:
    """``builder(p_max, **options)``, memoised for hashable arguments (runs repeat them)."""
    try:
        result: C = _memo(builder, p_max, tuple(sorted(options.items())))
    except TypeError:  # unhashable argument
        result = builder(p_max, **options)
    return result
