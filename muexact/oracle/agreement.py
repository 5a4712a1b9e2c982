"""Per-test agreement: the number of "safe" verdicts against the sum of the exact OCs.

Given the pool, a test of a prefix whose pool probability is ``q`` declares safe with exactly
``OC(q)`` (draws are uniform with replacement from the pool, fresh for each test). Which tests a
planner runs depends on earlier verdicts, so the centred sum ``safe - sum OC`` is a martingale
with conditional variance ``sum OC (1 - OC)``: the score ``z = (safe - sum OC) / sqrt(var)`` is
approximately standard normal (martingale central limit theorem); ``|z| > 4`` is a bug until
shown otherwise.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol

from muexact.sequential import DecisionTable, operating_characteristic


class PoolRecord(Protocol):
    """One test run on a pool: the pool's exact collision probability and the verdict."""

    @property
    def pool_probability(self) -> Fraction: ...

    @property
    def safe(self) -> bool: ...


@dataclass(frozen=True)
class Agreement:
    """Counts of safe verdicts against their exact expectation and variance."""

    tests: int
    safe: int
    expected: Fraction
    variance: Fraction

    @property
    def z(self) -> float:
        """``(safe - expected) / sqrt(variance)`` (0 when the variance is 0 and they agree)."""
        d = self.safe - self.expected
        if self.variance == 0:
            return 0.0 if d == 0 else math.copysign(math.inf, d)
        return float(d) / math.sqrt(self.variance)

    def __add__(self, other: Agreement) -> Agreement:
        return Agreement(self.tests + other.tests, self.safe + other.safe,
                         self.expected + other.expected, self.variance + other.variance)


EMPTY = Agreement(0, 0, Fraction(0), Fraction(0))
#: per live table, its OC by ``q`` (weak keys: a table's id may be reused once it is gone)
_OC: weakref.WeakKeyDictionary[DecisionTable, dict[Fraction, Fraction]] = (
    weakref.WeakKeyDictionary())


def exact_oc(table: DecisionTable, q: Fraction) -> Fraction:
    """``P(safe)`` of ``table`` at ``q``, exact (cached per table and ``q``)."""
    per = _OC.setdefault(table, {})
    v = per.get(q)
    if v is None:
        v = per[q] = operating_characteristic(table, q).p_safe
    return v


def agreement(records: Iterable[PoolRecord], table: DecisionTable) -> Agreement:
    """The agreement of ``records`` (with ``pool_probability`` and ``safe``) under ``table``."""
    n = safe = 0
    e = v = Fraction(0)
    for r in records:
        oc = exact_oc(table, r.pool_probability)
        n += 1
        safe += bool(r.safe)
        e += oc
        v += oc * (1 - oc)
    return Agreement(n, safe, e, v)
