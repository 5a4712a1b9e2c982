"""The naive Monte Carlo z-test of Section VI (Ross, Simulation, ch. 2), run on a model.

Applies the rules step by step in float arithmetic, independently of ``table.py`` and ``oc.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.sequential.cache import memoised
from muexact.sequential.config import ZTestConfig, ztest_config
from muexact.sequential.sampling import Model, collision_counter


@dataclass(frozen=True)
class ZTestResult:
    """Outcome of one z-test run: ``slack`` is the confidence slack at the last check."""

    safe: bool
    samples: int
    collisions: int
    slack: float
    reason: str


def ztest(
    model: Model, rng: np.random.Generator, p_max: Any = None, *,
    config: ZTestConfig | None = None, **options: Any,
) -> ZTestResult:
    """Run the z-test on ``model`` until it decides.

    With ``q = 1 - p_max`` and ``k`` clean samples of ``n``: safe when
    ``q <= k/n - z/n*sqrt(k - k^2/n)`` (slack ``log(1/alpha)/n`` when all are clean).

    >>> from muexact.sequential.sampling import Bernoulli
    >>> r = ztest(Bernoulli(0.0), np.random.default_rng(0), "0.01")
    >>> r.safe, r.samples
    (True, 300)
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng", "must be a numpy.random.Generator")
    if config is None:
        if p_max is None:
            raise ParameterError("p_max", "give p_max or a config")
        config = memoised(ztest_config, p_max, options)
    elif p_max is not None or options:
        raise ParameterError("config", "give either a config or p_max with options, not both")
    q = 1.0 - float(config.p_max)
    n_max = config.max_samples
    count = collision_counter(model)
    log_inv = math.log(1.0 / float(config.alpha))
    n = k = 0
    batch = config.initial_samples
    while True:
        m = min(batch, n_max - n)
        k += count(m, rng)
        n += m
        batch = config.step
        clean = n - k
        if clean == n:
            slack = log_inv / n
        else:
            slack = config.z / n * math.sqrt(clean - clean * clean / n)
        if q <= clean / n - slack:
            return ZTestResult(True, n, k, slack, "threshold")
        if n >= n_max:
            return ZTestResult(False, n, k, slack, "budget")
        if q > (n_max - n + clean) / n_max - slack:
            return ZTestResult(False, n, k, slack, "unreachable")
