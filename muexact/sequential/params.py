"""Reading and checking the parameters of the sequential tests, each error naming its field.

Every probability and error rate is held as an exact ``Fraction``: numbers given as text go
through :func:`muexact.rationals.parse_rational` (the one exact-number reader), and a float is
read as the shortest decimal that spells it, so ``0.1`` is 1/10.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

from muexact import jsonio
from muexact.errors import ParameterError
from muexact.rationals import parse_rational

__all__ = [
    "Number", "MAX_SAMPLES", "MAX_EXACT_DIGITS", "as_fraction", "as_int", "check_open_unit",
    "check_error_rate", "check_at_most", "check_positive_int", "check_exact_size",
]

Number = int | float | str | Fraction

#: Largest N_max accepted: a decision table holds about N_max^2 / (2 step) verdicts, and the
#: exact OC is a DP over them (the paper uses N_max = 300).
MAX_SAMPLES = 20_000

#: Most decimal digits in the numerator or denominator of an exact probability or rate of a
#: sequential test (``p_max``, ``half_width``, ``alpha``, ``beta``, the true ``p`` of an exact
#: OC). The exact OC and the exact verdicts raise such numbers to powers up to ``N_max``, so a
#: 1 000-digit ``p`` means 300 000-digit integers; 200 digits keep every command within seconds
#: and still allow ``p_max = 1e-199`` (see docs/sprt.md, "Limits").
MAX_EXACT_DIGITS = 200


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
        return parse_rational(repr(value))
    if isinstance(value, str):
        try:
            return parse_rational(value)
        except (ValueError, ZeroDivisionError):
            raise ParameterError(
                name, f"{jsonio.brief(value)} is not a number (use e.g. \"11/100\" or \"0.11\")"
            ) from None
    raise ParameterError(name, f"expected a number, got {type(value).__name__}")


def as_int(value: Any, name: str) -> int:
    """``value`` if it is an int (not a bool), else a ParameterError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(name, f"expected an integer, got {value!r}")
    return int(value)


def check_open_unit(value: Fraction, name: str) -> None:
    """Refuse ``value`` outside the open interval (0, 1)."""
    if not 0 < value < 1:
        raise ParameterError(name, f"must lie strictly between 0 and 1, got {jsonio.brief(value)}")


def check_error_rate(value: Fraction, name: str) -> None:
    """Refuse an error rate outside (0, 1/2)."""
    if not 0 < value < Fraction(1, 2):
        raise ParameterError(name, f"must lie strictly between 0 and 1/2, got "
                                   f"{jsonio.brief(value)}")


def check_at_most(value: int, limit: int, name: str) -> None:
    """Refuse ``value > limit``."""
    if value > limit:
        raise ParameterError(name, f"{value} exceeds the limit of {limit}")


def check_positive_int(value: int, name: str) -> None:
    """Refuse ``value <= 0``."""
    if value <= 0:
        raise ParameterError(name, f"must be a positive integer, got {value}")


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
