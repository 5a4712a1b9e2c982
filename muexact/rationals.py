"""Exact numbers from text and back, with limits: the one reader every muexact input goes through.

Files, certificates and command-line flags all turn text into a :class:`~fractions.Fraction` here,
so they refuse the same absurd inputs the same way (``1e999999999`` would build a billion-digit
integer; a 10-million-digit numerator takes minutes). Python refuses to convert integers of more
than 4 300 digits to and from text (``sys.int_info.default_max_str_digits``); exact answers can be
longer than that (``1 - (1/2)**20000`` has 6 021 digits below and above the bar), so this module
converts long integers in pieces instead of lifting that process-wide limit.
"""

from __future__ import annotations

import argparse
import re
from fractions import Fraction

__all__ = [
    "MAX_DIGITS",
    "MAX_EXPONENT",
    "parse_rational",
    "int_from_digits",
    "int_to_str",
    "fraction_to_str",
    "parse_integer",
    "int_arg",
    "float_arg",
]

#: Most digits (all digit runs of one number together) read from text.
MAX_DIGITS = 200_000

#: Largest decimal exponent read exactly.
MAX_EXPONENT = 10_000

#: Conversions below this many digits use Python's own (within its 4 300-digit limit).
_SAFE_DIGITS = 4_000
#: ``10**_SAFE_DIGITS``, computed once (it was computed on every call: 0.1 ms each)
_SAFE_BOUND = 10**_SAFE_DIGITS

_DECIMAL = re.compile(r"\s*([+-]?)([0-9]*)(?:\.([0-9]*))?(?:[eE]([+-]?[0-9]+))?\s*\Z")
_RATIO = re.compile(r"\s*([+-]?)([0-9]+)\s*/\s*([+-]?)([0-9]+)\s*\Z")


def int_from_digits(digits: str) -> int:
    """The integer a run of ASCII decimal digits spells, of any length (no sign, no spaces).

    >>> int_from_digits("0012") == 12 and int_from_digits("9" * 5000) == 10**5000 - 1
    True
    """
    if len(digits) <= _SAFE_DIGITS:
        return int(digits) if digits else 0
    half = len(digits) // 2
    low = len(digits) - half
    return int_from_digits(digits[:half]) * 10**low + int_from_digits(digits[half:])


def int_to_str(n: int) -> str:
    """Decimal text of an integer of any size (Python's ``str`` stops at 4 300 digits).

    >>> int_to_str(-(10**5000)) == "-1" + "0" * 5000
    True
    """
    if n < 0:
        return "-" + int_to_str(-n)
    if n < _SAFE_BOUND:
        return str(n)
    k = _SAFE_DIGITS
    while 10 ** (2 * k) <= n:
        k *= 2
    high, low = divmod(n, 10**k)
    return int_to_str(high) + int_to_str(low).rjust(k, "0")


def fraction_to_str(x: Fraction | int) -> str:
    """``str(Fraction)`` (``"3/10"``, ``"1"``) for numbers of any size.

    >>> fraction_to_str(Fraction(3, 10)), fraction_to_str(Fraction(4))
    ('3/10', '4')
    """
    x = Fraction(x)
    if x.denominator == 1:
        return int_to_str(x.numerator)
    return f"{int_to_str(x.numerator)}/{int_to_str(x.denominator)}"


def parse_rational(text: str, *, max_digits: int = MAX_DIGITS,
                   max_exponent: int = MAX_EXPONENT) -> Fraction:
    """The exact value of a decimal (``0.15``, ``-1e-3``, ``.5``) or ratio (``3/10``) text, in
    ASCII digits (``int`` would also read other scripts' digits).

    Raises ValueError naming what is wrong: not a number, too many digits, an exponent beyond
    ``max_exponent``; ZeroDivisionError for a zero denominator. Never slower than linear-ish in
    the text, never unbounded in memory.

    >>> parse_rational("0.15"), parse_rational(" 3/10 "), parse_rational("1e-2")
    (Fraction(3, 20), Fraction(3, 10), Fraction(1, 100))
    >>> parse_rational("1e999999999")
    Traceback (most recent call last):
    ValueError: exponent 999999999 beyond +-10000
    """
    if not isinstance(text, str):
        raise ValueError(f"expected text, got {type(text).__name__}")
    m = _RATIO.match(text)
    if m:
        sign, num, dsign, den = m.groups()
        _check_digits(len(num) + len(den), max_digits)
        d = int_from_digits(den)
        if d == 0:
            raise ZeroDivisionError("zero denominator")
        value = Fraction(int_from_digits(num), d)
        return -value if (sign == "-") != (dsign == "-") else value
    m = _DECIMAL.match(text)
    if not m or not (m.group(2) or m.group(3)):
        raise ValueError("not a decimal or a/b number")
    sign, whole, frac, exp = m.groups()
    frac = frac or ""
    _check_digits(len(whole) + len(frac), max_digits)
    e = 0
    if exp is not None:
        digits = exp.lstrip("+-").lstrip("0")
        if len(digits) > len(str(max_exponent)) or int(digits or "0") > max_exponent:
            shown = exp if len(exp) <= 20 else exp[:17] + "..."
            raise ValueError(f"exponent {shown} beyond +-{max_exponent}")
        e = int(exp)
    mantissa = int_from_digits(whole + frac)
    e -= len(frac)
    value = Fraction(mantissa * 10**e) if e >= 0 else Fraction(mantissa, 10**-e)
    return -value if sign == "-" else value


def _check_digits(count: int, max_digits: int) -> None:
    if count > max_digits:
        raise ValueError(f"{count} digits, above the limit of {max_digits}")


# --- command-line flags -------------------------------------------------------------------------

#: Most digits of an integer flag (a seed, a count, a size: 40 digits is far beyond any use).
MAX_FLAG_DIGITS = 40

#: Largest magnitude of a real-valued flag (seconds, a level): beyond it a float is no longer exact
#: enough to mean anything, and 1e400 would be infinity.
MAX_FLAG_MAGNITUDE = 10**12

_INTEGER = re.compile(r"\s*([+-]?)([0-9]+)\s*\Z")


def _shown(text: str) -> str:
    """A flag's text for a message: quoted, escaped, cut to 40 characters."""
    return repr(text) if len(text) <= 40 else f"{text[:20]!r}... ({len(text)} characters)"


def parse_integer(text: str, *, max_digits: int = MAX_FLAG_DIGITS) -> int:
    """An integer spelt in ASCII decimal digits (``12``, ``-3``); ValueError otherwise.

    Stricter than ``int``, which also reads ``1_000`` and other scripts' digits (``٣``).

    >>> parse_integer(" 12 "), parse_integer("-3")
    (12, -3)
    >>> parse_integer("1_000")
    Traceback (most recent call last):
    ValueError: expected ASCII decimal digits such as 12
    """
    m = _INTEGER.match(text) if isinstance(text, str) else None
    if not m:
        raise ValueError("expected ASCII decimal digits such as 12")
    _check_digits(len(m.group(2)), max_digits)
    value = int(m.group(2))
    return -value if m.group(1) == "-" else value


def int_arg(text: str) -> int:
    """The argparse type of every integer flag: :func:`parse_integer`, one-line usage error."""
    try:
        return parse_integer(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"invalid int value: {_shown(text)} ({exc})") from None


def _exact_arg(text: str) -> Fraction:
    try:
        value = parse_rational(text)
    except (ValueError, ZeroDivisionError) as exc:
        raise argparse.ArgumentTypeError(f"invalid number: {_shown(text)} ({exc})") from None
    if abs(value) > MAX_FLAG_MAGNITUDE:
        raise argparse.ArgumentTypeError(f"invalid number: {_shown(text)} (beyond +-1e12)")
    return value


def float_arg(text: str) -> float:
    """The argparse type of every real-valued flag (seconds, levels): read exactly by
    :func:`parse_rational` (so ``nan``, ``inf``, ``1e400`` and 10 000-digit exponents are
    refused in one line), bounded by +-1e12, then handed on as the float it rounds to.

    >>> float_arg("0.5"), float_arg("1/4")
    (0.5, 0.25)
    """
    return float(_exact_arg(text))

