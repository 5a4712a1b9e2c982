"""``check_test``: the real error rates of a sequential test of ``p <= p_max``.

Given a :class:`~muexact.sequential.DecisionTable` the operating characteristic is exact
(``muexact.sequential.operating_characteristic`` at ``Fraction`` probabilities); given a callable
``test(model, rng) -> bool`` (or a result with ``.safe``) it is simulated with
``muexact.sequential.Bernoulli`` models, seeded, and bounded with exact Clopper-Pearson
decisions. Type-I error: declaring safe when ``p >= p0`` (checked at ``p0`` and at points up to 1);
power: declaring safe at ``p1``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.oracle import stats
from muexact.rationals import fraction_to_str
from muexact.sequential import Bernoulli, DecisionTable, defaults, operating_characteristic

#: points above p0 where the type-I error is also measured: p0 + (1 - p0) * i / 8
ABOVE = 8


@dataclass(frozen=True)
class TestPoint:
    """``P(safe)`` at one true ``p``: exact (``low == high == p_safe``) or a simulated estimate
    with its one-sided Clopper-Pearson bounds at the report's confidence."""

    __test__ = False  # not a pytest class

    p: Fraction
    p_safe: Fraction | float
    low: float
    high: float
    runs: int | None = None


@dataclass(frozen=True)
class TestReport:
    """The real type-I error (at ``p0`` and above) and power (at ``p1``) of a test."""

    __test__ = False

    test: str
    exact: bool
    p_max: Fraction
    alpha: Fraction
    p0: Fraction
    p1: Fraction
    type_one: TestPoint
    above: tuple[TestPoint, ...]
    power: TestPoint
    ok: bool
    reasons: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """The report as JSON (probabilities as fraction strings when exact)."""
        def pt(t: TestPoint) -> dict[str, Any]:
            v = fraction_to_str(t.p_safe) if isinstance(t.p_safe, Fraction) else t.p_safe
            return {"p": fraction_to_str(t.p), "p_safe": v, "low": t.low, "high": t.high,
                    "runs": t.runs}
        return {"test": self.test, "exact": self.exact, "p_max": fraction_to_str(self.p_max),
                "alpha": fraction_to_str(self.alpha), "p0": fraction_to_str(self.p0),
                "p1": fraction_to_str(self.p1), "type_one": pt(self.type_one),
                "above": [pt(t) for t in self.above], "power": pt(self.power), "ok": self.ok,
                "reasons": list(self.reasons)}


def _hypotheses(test: Any, p_max: Fraction, p0: Any, p1: Any) -> tuple[Fraction, Fraction]:
    cfg = getattr(test, "config", None)
    d = defaults(p_max).half_width
    h0 = stats.as_fraction(p0, "p0") if p0 is not None else getattr(cfg, "p0", p_max + d)
    h1 = stats.as_fraction(p1, "p1") if p1 is not None else getattr(cfg, "p1", p_max - d)
    if not 0 <= h1 < h0 <= 1:
        raise ParameterError("p0", f"need 0 <= p1 < p0 <= 1, got p1 = {h1}, p0 = {h0}")
    return Fraction(h0), Fraction(h1)


def _simulate(test: Any, p: Fraction, runs: int, rng: np.random.Generator,
              conf: Fraction) -> TestPoint:
    model = Bernoulli(float(p))
    safe = 0
    for _ in range(runs):
        r = test(model, rng)
        safe += bool(getattr(r, "safe", r))
    return TestPoint(p, safe / runs, stats.cp_lower(safe, runs, conf),
                     stats.cp_upper(safe, runs, conf), runs)


def check_test(test: Any, p_max: Any, alpha: Any, *, p0: Any = None, p1: Any = None,
               runs: int = 2000, seed: int = 0, confidence: Any = Fraction(99, 100),
               points: Sequence[Any] | None = None) -> TestReport:
    """Measure ``test`` (a ``DecisionTable`` or a callable) against its nominal ``alpha``.

    ``p0`` / ``p1`` default to the table's configuration, else ``p_max +- d`` with the paper's
    ``d``; ``points`` replaces the default points above ``p0``. Exact: ``ok`` when the type-I
    error is at most ``alpha`` at every point. Simulated (``runs`` runs per point, seeded):
    ``ok`` unless the Clopper-Pearson lower bound of some point's type-I error exceeds ``alpha``.
    """
    pm = stats.check_rate(p_max, "p_max")
    a = stats.check_rate(alpha, "alpha")
    conf = stats.check_confidence(confidence)
    h0, h1 = _hypotheses(test, pm, p0, p1)
    above = [stats.check_rate(x, "points") for x in points] if points is not None else [
        h0 + (1 - h0) * i / ABOVE for i in range(1, ABOVE + 1)]
    exact = isinstance(test, DecisionTable)
    if exact:
        def at(p: Fraction) -> TestPoint:
            v = operating_characteristic(test, p).p_safe
            return TestPoint(p, v, float(v), float(v))
    else:
        if not callable(test):
            raise ParameterError("test", "must be a DecisionTable or a callable test(model, rng)")
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise ParameterError("runs", f"must be a positive integer, got {runs!r}")
        rng = np.random.default_rng(np.random.SeedSequence(seed))

        def at(p: Fraction) -> TestPoint:
            return _simulate(test, p, runs, rng, conf)
    t1 = at(h0)
    ups = tuple(at(p) for p in above)
    power = at(h1)
    reasons = []
    for t in (t1, *ups):
        bad = (t.p_safe > a) if exact else (t.runs is not None and stats.lower_bound_exceeds(
            round(float(t.p_safe) * t.runs), t.runs, a, conf))
        if bad:
            reasons.append(f"type-I error {float(t.p_safe):.4g} at p = {fraction_to_str(t.p)} "
                           f"exceeds alpha = {fraction_to_str(a)}")
    name = getattr(test, "test", None) or getattr(test, "__name__", type(test).__name__)
    return TestReport(str(name), exact, pm, a, h0, h1, t1, ups, power, not reasons,
                      tuple(reasons))
