"""Exact operating characteristics of a decision table, by dynamic programming.

The state is (samples drawn, collisions so far); between check points the collision count grows
by a binomial increment, and at each check point the mass on decided counts stops. A ``Fraction``
(or int, or a decimal/fraction string) true ``p`` gives exact ``Fraction`` results computed with
integer arithmetic only; a float ``p`` gives floats (numpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact import jsonio
from muexact.errors import ParameterError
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


def _true_p(p: Any) -> Fraction | float:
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
            value = jsonio.rational(p)
        except (ValueError, ZeroDivisionError):
            raise ParameterError("true_p", f"{p!r} is not a number") from None
    else:
        raise ParameterError("true_p", f"expected a probability, got {type(p).__name__}")
    if not 0 <= value <= 1:
        raise ParameterError("true_p", f"must lie in [0, 1], got {value}")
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
    value = _true_p(p)
    if isinstance(value, Fraction):
        return _oc_exact(table, value)
    return _oc_float(table, value)


def _binom_pmf(m: int, p: float) -> np.ndarray:
    j = np.arange(m + 1)
    if p == 0.0:
        return (j == 0).astype(float)
    if p == 1.0:
        return (j == m).astype(float)
    logc = np.array([math.lgamma(m + 1) - math.lgamma(i + 1) - math.lgamma(m - i + 1)
                     for i in range(m + 1)])
    pmf = np.exp(logc + j * math.log(p) + (m - j) * math.log1p(-p))
    return pmf / pmf.sum()  # removes the lgamma rounding (relative 1e-14)


def _oc_float(table: DecisionTable, p: float) -> OperatingCharacteristic:
    live = np.ones(1)
    prev = 0
    pmfs: dict[int, np.ndarray] = {}
    stops, safes = [], []
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        m = n - prev
        pmf = pmfs.get(m)
        if pmf is None:
            pmf = pmfs[m] = _binom_pmf(m, p)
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


def _oc_exact(table: DecisionTable, p: Fraction) -> OperatingCharacteristic:
    a, b = p.numerator, p.denominator
    # live[k] * b**(-n) is the probability of k collisions in n samples with no stop so far
    live: dict[int, int] = {0: 1}
    prev = 0
    weights: dict[int, list[int]] = {}
    stops: list[Fraction] = []
    safes: list[Fraction] = []
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        m = n - prev
        w = weights.get(m)
        if w is None:
            w = weights[m] = [math.comb(m, j) * a**j * (b - a) ** (m - j) for j in range(m + 1)]
        nxt: dict[int, int] = {}
        for k, x in live.items():
            for j, wj in enumerate(w):
                if wj:
                    nxt[k + j] = nxt.get(k + j, 0) + x * wj
        codes = row.tolist()
        safe_num = unsafe_num = 0
        live = {}
        for k, x in nxt.items():
            v = codes[k]
            if v == SAFE:
                safe_num += x
            elif v == UNSAFE:
                unsafe_num += x
            elif x:
                live[k] = x
        den = b**n
        stops.append(Fraction(safe_num + unsafe_num, den))
        safes.append(Fraction(safe_num, den))
        prev = n
    p_safe = sum(safes, Fraction(0))
    total = sum(stops, Fraction(0))
    return OperatingCharacteristic(
        p, p_safe, total - p_safe,
        sum((c * s for c, s in zip(table.checkpoints, stops, strict=True)), Fraction(0)),
        table.checkpoints, tuple(stops), tuple(safes),
    )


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
    ocs = [_oc_float(table, float(_true_p(float(p)))) for p in ps]
    return (np.array([o.p_safe for o in ocs]), np.array([o.expected_samples for o in ocs]))
