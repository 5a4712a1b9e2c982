"""Exact operating characteristics of a decision table, by dynamic programming.

The state is (samples drawn, collisions so far); between check points the collision count grows
by a binomial increment, and at each check point the mass on decided counts stops. A ``Fraction``
(or int, or a decimal/fraction string) true ``p`` gives exact ``Fraction`` results computed with
integer arithmetic only; a float ``p`` gives floats (numpy).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact import jsonio
from muexact.errors import ParameterError
from muexact.rationals import parse_rational
from muexact.sequential.binomial import coefficients, over_power, pmf_float
from muexact.sequential.params import check_exact_size
from muexact.sequential.table import SAFE, UNSAFE, DecisionTable


@dataclass(frozen=True)
class OperatingCharacteristic:
    """What a test does at one true collision probability ``p``.

    ``p_safe`` is the probability of deciding safe, ``expected_samples`` the mean number of
    samples drawn; ``stop_probability[i]`` (resp. ``safe_probability[i]``) is the probability of
    stopping (resp. stopping safe) at ``checkpoints[i]``: the stopping-time distribution.
    """

    p: Any
    p_safe: Any
    p_unsafe: Any
    expected_samples: Any
    checkpoints: tuple[int, ...]
    stop_probability: tuple[Any, ...]
    safe_probability: tuple[Any, ...]


#: per checkpoint, the paths stopping there safe and unsafe: {collisions: how many paths}
StoppingCounts = tuple[tuple[dict[int, int], dict[int, int]], ...]


def true_probability(p: Any) -> Fraction | float:
    """A true collision probability: a Fraction in [0, 1] (exact input) or a float (float input).
    """
    if isinstance(p, bool):
        raise ParameterError("true_p", f"expected a probability, got {p!r}")
    if isinstance(p, (float, np.floating)):
        value: Fraction | float = float(p)
        if not 0.0 <= value <= 1.0:
            raise ParameterError("true_p", f"must lie in [0, 1], got {p!r}")
        return value
    if isinstance(p, (int, np.integer)):
        value = Fraction(int(p))
    elif isinstance(p, Fraction):
        value = p
    elif isinstance(p, str):
        try:
            value = parse_rational(p)
        except (ValueError, ZeroDivisionError):
            raise ParameterError("true_p", f"{jsonio.brief(p)} is not a number") from None
    else:
        raise ParameterError("true_p", f"expected a probability, got {type(p).__name__}")
    if not 0 <= value <= 1:
        raise ParameterError("true_p", f"must lie in [0, 1], got {jsonio.brief(value)}")
    check_exact_size(value, "true_p")
    return value


def operating_characteristic(table: DecisionTable, p: Any) -> OperatingCharacteristic:
    """The exact OC of ``table`` at true collision probability ``p`` (exact in, exact out).

    >>> from fractions import Fraction
    >>> from muexact.sequential import decision_table
    >>> oc = operating_characteristic(decision_table("sprt", "0.1"), 0.09)
    >>> round(oc.p_safe, 4)
    0.0127
    >>> operating_characteristic(decision_table("sprt", "0.1"), Fraction(0)).expected_samples
    Fraction(128, 1)
    """
    value = true_probability(p)
    if isinstance(value, Fraction):
        return _oc_exact(table, value)
    return _oc_float(table, value)


def _oc_float(table: DecisionTable, p: float) -> OperatingCharacteristic:
    live = np.ones(1)
    prev = 0
    pmfs: dict[int, np.ndarray] = {}
    stops, safes = [], []
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        m = n - prev
        pmf = pmfs.get(m)
        if pmf is None:
            pmf = pmfs[m] = pmf_float(m, p)
        live = np.convolve(live, pmf)
        live = np.concatenate((live, np.zeros(n + 1 - live.size))) if live.size < n + 1 else live
        safe = float(live[row == SAFE].sum())
        unsafe = float(live[row == UNSAFE].sum())
        live = np.where(row == 0, live, 0.0)
        stops.append(safe + unsafe)
        safes.append(safe)
        prev = n
    p_safe = float(sum(safes))
    return OperatingCharacteristic(
        p, p_safe, float(sum(stops)) - p_safe,
        float(sum(c * s for c, s in zip(table.checkpoints, stops, strict=True))),
        table.checkpoints, tuple(stops), tuple(safes),
    )


def stopping_counts(table: DecisionTable) -> StoppingCounts:
    """Per check point, ``(safe, unsafe)``: collision count ``k`` -> number of sample sequences.

    A sequence of ``n = checkpoints[i]`` samples with ``k`` collisions that reaches check point
    ``i`` undecided and stops there safe (unsafe) has probability ``p^k (1-p)^(n-k)``; how many
    there are does not depend on ``p``, so this table is the whole OC (memoised per table).

    >>> from muexact.sequential import table_from_boundaries
    >>> stopping_counts(table_from_boundaries((1, 2), (-1, 0), (1, 1)))
    (({}, {1: 1}), ({0: 1}, {1: 1}))
    """
    cached = _COUNTS.get(table)
    if cached is not None:
        return cached
    count: dict[int, int] = {0: 1}
    prev = 0
    combs: dict[int, list[int]] = {}
    out = []
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        m = n - prev
        w = combs.get(m)
        if w is None:
            w = combs[m] = coefficients(m)
        nxt: dict[int, int] = {}
        for k, x in count.items():
            for j, wj in enumerate(w):
                nxt[k + j] = nxt.get(k + j, 0) + x * wj
        codes = row.tolist()
        safe: dict[int, int] = {}
        unsafe: dict[int, int] = {}
        count = {}
        for k, x in nxt.items():
            v = codes[k]
            if v == SAFE:
                safe[k] = x
            elif v == UNSAFE:
                unsafe[k] = x
            else:
                count[k] = x
        out.append((safe, unsafe))
        prev = n
    result = tuple(out)
    _COUNTS[table] = result
    return result


#: table -> its stopping counts, forgotten with the table
_COUNTS: weakref.WeakKeyDictionary[DecisionTable, StoppingCounts] = weakref.WeakKeyDictionary()


def _oc_exact(table: DecisionTable, p: Fraction) -> OperatingCharacteristic:
    """The exact OC by counting: which (n, k) a run reaches does not depend on ``p``.

    ``count[k]`` is the number of sample sequences of length ``n`` with ``k`` collisions and no
    stop before ``n`` (small integers); each has probability ``a^k (b-a)^(n-k) / b^n``, so the
    probabilities are polynomials in ``a`` and ``b - a`` evaluated once per check point.
    """
    a, b = p.numerator, p.denominator
    c = b - a
    stop_nums: list[int] = []
    safe_nums: list[int] = []
    for n, (safe, unsafe) in zip(table.checkpoints, stopping_counts(table), strict=True):
        safe_num = homogeneous(safe, n, a, c)
        stop_nums.append(safe_num + homogeneous(unsafe, n, a, c))  # over b**n
        safe_nums.append(safe_num)
    cps = table.checkpoints
    stop_total = _over_common(stop_nums, cps, b)
    safe_total = _over_common(safe_nums, cps, b)
    return OperatingCharacteristic(
        p, safe_total, stop_total - safe_total,
        _over_common([cp * x for cp, x in zip(cps, stop_nums, strict=True)], cps, b),
        cps, tuple(over_power(x, b, n) for x, n in zip(stop_nums, cps, strict=True)),
        tuple(over_power(x, b, n) for x, n in zip(safe_nums, cps, strict=True)),
    )


def _over_common(nums: list[int], cps: tuple[int, ...], b: int) -> Fraction:
    """``sum(nums[i] / b**cps[i])`` as one reduced Fraction (one sum of integers, one reduction)."""
    last = max((i for i, x in enumerate(nums) if x), default=-1)
    if last < 0:
        return Fraction(0)
    top = cps[last]
    total = sum(x * b ** (top - n) for x, n in zip(nums[: last + 1], cps, strict=False))
    return over_power(total, b, top)


def homogeneous(coeffs: dict[int, int], n: int, a: int, c: int) -> int:
    """``sum(coeffs[k] * a**k * c**(n - k))`` by Horner's rule over the range of ``k``.

    >>> homogeneous({0: 1, 2: 3}, 2, 5, 7)
    124

    Each step multiplies by ``a`` or a power of ``c`` of one factor, never two large numbers,
    so a 200-digit ``p`` costs little more than a short one.
    """
    if not coeffs:
        return 0
    lo, hi = min(coeffs), max(coeffs)
    total = 0
    c_pow = 1  # c ** (hi - k)
    for k in range(hi, lo - 1, -1):
        total = total * a + coeffs.get(k, 0) * c_pow
        c_pow *= c
    result: int = total * a**lo * c ** (n - hi)  # int ** int is typed Any (a negative power)
    return result


def p_safe(table: DecisionTable, p: Any) -> Any:
    """Shortcut: the probability that ``table`` declares safe at true ``p``."""
    return operating_characteristic(table, p).p_safe


def oc_curve(table: DecisionTable, ps: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(P(safe), E[samples])`` at each float ``p`` of ``ps`` (for plots and sweeps).

    >>> from muexact.sequential import decision_table
    >>> ps, en = oc_curve(decision_table("sprt", 0.1), [0.0, 0.05])
    >>> float(en[0])
    128.0
    """
    ocs = [_oc_float(table, float(true_probability(float(p)))) for p in ps]
    return (np.array([o.p_safe for o in ocs]), np.array([o.expected_samples for o in ocs]))
