"""Validated, frozen settings of the sequential tests, with the paper's defaults per ``p_max``.

Settings are exact ``Fraction``s (read by :mod:`muexact.sequential.params`), so that the decision
tables built from a configuration are exact and the exact OC of a configuration is well defined.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from statistics import NormalDist

from muexact import jsonio
from muexact.errors import ParameterError
from muexact.sequential.exactlog import ceil_ln_over, ceil_log_ratio
from muexact.sequential.params import (
    MAX_SAMPLES,
    Number,
    as_fraction,
    as_int,
    check_at_most,
    check_error_rate,
    check_exact_size,
    check_open_unit,
    check_positive_int,
)

#: the paper's error rates and step (Section VI)
PAPER_ALPHA = Fraction(1, 20)
PAPER_BETA = Fraction(1, 5)
PAPER_STEP = 10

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
    check_open_unit(p, "p_max")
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
    n_max = d.max_samples if max_samples is None else as_int(max_samples, "max_samples")
    st = d.step if step is None else as_int(step, "step")
    if hw <= 0:
        raise ParameterError("half_width", f"must be positive, got {jsonio.brief(hw)}")
    check_exact_size(hw, "half_width")
    check_exact_size(a, "alpha")
    check_exact_size(b, "beta")
    check_open_unit(d.p_max + hw, "p0 = p_max + half_width")
    check_open_unit(d.p_max - hw, "p1 = p_max - half_width")
    check_error_rate(a, "alpha")
    check_error_rate(b, "beta")
    check_positive_int(st, "step")
    check_positive_int(n_max, "max_samples")
    check_at_most(n_max, MAX_SAMPLES, "max_samples")
    if conservative not in ("I", "II"):
        raise ParameterError("conservative", f"must be 'I' or 'II', got {conservative!r}")
    p0, p1 = d.p_max + hw, d.p_max - hw
    if first_step is None:
        fs = min(
            ceil_log_ratio((1 - b) / a, (1 - p1) / (1 - p0)),
            ceil_log_ratio(b / (1 - a), p1 / p0),
        )
    else:
        fs = as_int(first_step, "first_step")
        check_positive_int(fs, "first_step")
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
    check_error_rate(a, "alpha")
    check_exact_size(a, "alpha")
    n_max = d.max_samples if max_samples is None else as_int(max_samples, "max_samples")
    st = d.step if step is None else as_int(step, "step")
    check_positive_int(st, "step")
    check_positive_int(n_max, "max_samples")
    check_at_most(n_max, MAX_SAMPLES, "max_samples")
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
        init = as_int(initial_samples, "initial_samples")
        check_positive_int(init, "initial_samples")
    if n_max < init:
        raise ParameterError(
            "max_samples", f"N_max = {n_max} is below the first step ({jsonio.brief(init)} "
                           "samples)"
        )
    return ZTestConfig(d.p_max, a, n_max, st, init, zq)
