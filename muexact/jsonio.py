"""Reading and writing JSON with exact numbers and careful errors.

JSON numbers with a fraction or exponent are kept as the decimal text they spell
(:class:`JsonDecimal`), never as floats, so ``0.15`` reads as ``Fraction(3, 20)``. Writers refuse
to overwrite the files a command read.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from muexact import files, rationals
from muexact.errors import FormatError, InputError

#: Largest input file accepted, in bytes.
MAX_FILE_BYTES = 512 * 1024 * 1024

#: Largest decimal exponent read exactly (``1e999999999`` would build a billion-digit integer).
MAX_EXPONENT = rationals.MAX_EXPONENT


class JsonDecimal(str):
    """The literal text of a JSON number that has a fraction or an exponent (``0.15``, ``1e-2``)."""


def rational(text: str) -> Fraction:
    """The exact value of a decimal or ``a/b`` text; ValueError/ZeroDivisionError if it is none.

    The reader of :mod:`muexact.rationals` (digit and exponent limits shared by every input).

    >>> rational("0.15"), rational(" 3/10 ")
    (Fraction(3, 20), Fraction(3, 10))
    """
    return rationals.parse_rational(text)


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


class _TooLong(ValueError):
    """A JSON integer literal longer than :data:`MAX_INT_DIGITS`."""


#: Longest JSON integer literal read (every integer of our formats is a size, a cell or a count;
#: long exact numbers are written as strings, ``"1/1000..."``, and read by ``rationals``).
MAX_INT_DIGITS = 4_300


def _parse_int(text: str) -> int:
    """A JSON integer literal, refused in one line when it has more than MAX_INT_DIGITS digits."""
    digits = len(text) - text.startswith("-")
    if digits > MAX_INT_DIGITS:
        raise _TooLong(f"an integer literal of {digits} digits, above the limit of "
                       f"{MAX_INT_DIGITS}; write a long exact number as a string such as "
                       '"3/10"')
    return int(text)


def loads(text: str, what: str = "input") -> Any:
    """Parse JSON text, keeping non-integer numbers exact; raise FormatError on malformed JSON.

    Decimal literals keep their text (read later by ``rationals`` with its digit and exponent
    limits); integer literals longer than MAX_INT_DIGITS digits are refused in one line.

    >>> loads('[1, 0.5]')
    [1, '0.5']
    """
    try:
        return json.loads(text, parse_float=JsonDecimal, parse_int=_parse_int,
                          parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise FormatError("", f"{what} is not valid JSON ({exc.msg} at line {exc.lineno}, "
                              f"column {exc.colno})") from None
    except RecursionError:
        raise FormatError("", f"{what} is nested too deeply") from None
    except _TooLong as exc:
        raise FormatError("", f"{what} is not valid JSON for muexact ({exc})") from None
    except ValueError as exc:  # NaN/Infinity
        raise FormatError("", f"{what} is not valid JSON ({exc})") from None


def read_text(path: str | os.PathLike[str], limit: int = MAX_FILE_BYTES) -> str:
    """Read a UTF-8 text file; one-line errors for missing, huge, binary or unreadable files and
    for anything that is not a regular file (a FIFO, ``/dev/zero``): see :mod:`muexact.files`."""
    return files.read_text(path, limit)


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read and parse a JSON file, with one-line errors for missing, huge or malformed files."""
    return loads(read_text(path), what=str(path))


def expect_object(value: Any, where: str) -> dict[str, Any]:
    """``value`` if it is a JSON object, else an InputError naming ``where``."""
    if not isinstance(value, dict):
        raise InputError(where or "/", f"expected a JSON object, got {show(value)}")
    return value


def expect_array(value: Any, where: str) -> list[Any]:
    """``value`` if it is a JSON array, else an InputError naming ``where``."""
    if not isinstance(value, list):
        raise InputError(where, f"expected a JSON array, got {show(value)}")
    return value


def fraction(value: Any, where: str) -> Fraction:
    """An exact rational from a JSON value: int, decimal literal, or a string "3/10" / "0.15".

    A Python float is read as the shortest decimal that spells it (``0.1`` is 1/10).
    """
    if isinstance(value, bool):
        raise InputError(where, f"expected a number, got {json.dumps(value)}")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        # a Python float given directly (not parsed from JSON text): the decimal its repr spells
        if value != value or value in (float("inf"), float("-inf")):
            raise InputError(where, f"{value!r} is not a finite number")
        return rationals.parse_rational(repr(value))
    if isinstance(value, str):
        try:
            return rational(value)
        except ZeroDivisionError:
            raise InputError(where, f"{brief(value)} has a zero denominator") from None
        except ValueError as exc:
            hint = 'use e.g. "3/10" or "0.15"'
            why = str(exc) if _is_number_like(value) else hint
            raise InputError(where, f"{brief(value)} is not a number ({why})") from None
    raise InputError(where, f"expected a number, got {type(value).__name__}")


def _is_number_like(text: str) -> bool:
    """Whether ``text`` is spelt like a number (so the reader's own reason is the useful one)."""
    t = text.strip().lstrip("+-")
    return bool(t) and t[0] in "0123456789." and len(t) < 10 * rationals.MAX_DIGITS


def probability(value: Any, where: str) -> Fraction:
    """An exact probability in [0, 1]."""
    p = fraction(value, where)
    if p < 0:
        raise InputError(where, f"probability {brief(p)} is negative")
    if p > 1:
        raise InputError(where, f"probability {brief(p)} is above 1")
    return p


def brief(value: Any) -> str:
    """A number (or the text of one) for an error line: whole when short, else cut.

    Long numbers show their first 20 characters, ``...`` and their size, so a message never
    echoes a 100 000-digit input (nor trips Python's 4 300-digit limit on ``str(int)``).

    >>> print(brief(Fraction(3, 10)), brief("abc"), brief("1" * 50))
    3/10 'abc' '11111111111111111111'... (50 characters)
    >>> print(brief(Fraction(1, 10**5000)))
    1/100000000000000000... (5001 digits below the bar)
    >>> print(brief(-(10**90000)))
    a negative number of about 90001 digits
    """
    if isinstance(value, str):
        text = value
        if len(text) <= 40:
            return repr(str(text))
        return f"{text[:20]!r}... ({len(text)} characters)"
    if isinstance(value, bool) or not isinstance(value, (int, Fraction)):
        return show(value)
    x = Fraction(value)
    num, den = abs(x.numerator), x.denominator
    if num.bit_length() <= 70_000 and den.bit_length() <= 70_000:  # to text in milliseconds
        text = rationals.fraction_to_str(x)
        if len(text) <= 40:
            return text
        if den == 1:
            return f"{text[:20]}... ({len(text.lstrip('-'))} digits)"
        below = len(rationals.int_to_str(den))
        return f"{text[:20]}... ({below} digits below the bar)"
    return (f"a {'negative ' if x < 0 else ''}number of about {_digits(num)} digits"
            + ("" if den == 1 else f" over about {_digits(den)}"))


def _digits(n: int) -> int:
    """Decimal digits of a positive int, to within one, without converting it to text."""
    return max(1, int(n.bit_length() * 0.30102999566398120) + 1)


def integer(value: Any, where: str) -> int:
    """A JSON integer (``3.0`` and ``true`` are refused)."""
    if isinstance(value, bool) or not isinstance(value, int) or isinstance(value, JsonDecimal):
        raise InputError(where, f"expected an integer, got {show(value)}")
    return value


def string(value: Any, where: str) -> str:
    """A JSON string, else an InputError naming ``where`` (with the value's JSON type)."""
    if not isinstance(value, str):
        raise InputError(where, f"expected a string, got {show(value)}")
    return value


def boolean(value: Any, where: str) -> bool:
    """A JSON ``true`` or ``false``, else an InputError naming ``where``."""
    if not isinstance(value, bool):
        raise InputError(where, f"expected true or false, got {show(value)}")
    return value


def choice(value: Any, where: str, options: Iterable[str]) -> str:
    """One of the strings ``options``, else an InputError naming ``where``.

    The type is checked before the value is looked up, so a list or an object (unhashable) is
    refused in one line like any other wrong value.

    >>> choice(["reach"], "/kind", ("reach", "risk"))
    Traceback (most recent call last):
    muexact.errors.InputError: /kind: expected one of reach, risk, got ["reach"]
    """
    allowed = tuple(options)
    if not isinstance(value, str) or value not in allowed:
        raise InputError(where, f"expected one of {', '.join(allowed)}, got {show(value)}")
    return value


def show(value: Any) -> str:
    """A JSON value for an error line, cut to about 40 characters (numbers by :func:`brief`)."""
    if isinstance(value, JsonDecimal):
        return brief(str(value)).strip("'")
    if isinstance(value, (int, Fraction)) and not isinstance(value, bool):
        return brief(value)
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def dumps(data: Any) -> str:
    """Serialise to JSON text (Fractions as their ``str``)."""
    return json.dumps(data, default=_default, indent=None, separators=(",", ":")) + "\n"


def dumps_pretty(data: Any) -> str:
    """Serialise to indented JSON text (Fractions as their ``str``)."""
    return json.dumps(data, default=_default, indent=2) + "\n"


def _default(obj: Any) -> Any:
    if isinstance(obj, Fraction):
        return rationals.fraction_to_str(obj)
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    raise TypeError(f"cannot serialise {type(obj).__name__}")


def check_output(path: str | os.PathLike[str],
                 protect: Iterable[str | os.PathLike[str]] = ()) -> None:
    """Raise InputError unless ``path`` can be written without touching a ``protect`` file.

    Commands call it on every output before doing any work, so a bad ``-o`` costs nothing and
    never leaves one output written and the next missing. What may be written, and how (special
    files, symbolic links), is :mod:`muexact.files`'s rule.

    >>> check_output("/no/such/dir/x.json")
    Traceback (most recent call last):
    muexact.errors.InputError: /no/such/dir/x.json: directory /no/such/dir does not exist
    """
    files.check_output(path, protect)


def write_text(path: str | os.PathLike[str], text: str,
               protect: Iterable[str | os.PathLike[str]] = ()) -> None:
    """Write ``text`` to ``path`` refusing to overwrite any of the ``protect`` files: atomically
    for a regular file, into the file for a device or FIFO (:mod:`muexact.files`)."""
    files.write_text(path, text, protect)
