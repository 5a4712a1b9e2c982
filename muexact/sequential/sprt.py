"""The SPRT of Algorithm 1, run on a model with the published settings' semantics.

This sampler applies the rules step by step with float log-likelihood-ratio arithmetic; it is
deliberately independent of the decision table and the DP (``table.py``, ``oc.py``) so that the
tests can check one against the other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.sequential.cache import memoised
from muexact.sequential.config import SPRTConfig, sprt_config
from muexact.sequential.sampling import Model, collision_counter


@dataclass(frozen=True)
class SPRTResult:
    """Outcome of one SPRT run.

    ``reason`` is ``threshold`` (A or B crossed), ``unreachable`` (the remaining budget could not
    reach the other threshold) or ``budget`` (``N_max`` reached undecided).
    """

    safe: bool
    samples: int
    collisions: int
    llr: float
    reason: str


def sprt(
    model: Model, rng: np.random.Generator, p_max: Any = None, *,
    config: SPRTConfig | None = None, **options: Any,
) -> SPRTResult:
    """Run the SPRT on ``model`` (``f(rng) -> bool`` or a batch sampler) until it decides.

    Give either ``p_max`` (with optional ``sprt_config`` options) or a ready ``config``.

    >>> from muexact.sequential.sampling import Bernoulli
    >>> r = sprt(Bernoulli(0.0), np.random.default_rng(0), "0.1")
    >>> r.safe, r.samples, r.reason
    (True, 128, 'threshold')
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng", "must be a numpy.random.Generator")
    if config is None:
        if p_max is None:
            raise ParameterError("p_max", "give p_max or a config")
        config = memoised(sprt_config, p_max, options)
    elif p_max is not None or options:
        raise ParameterError("config", "give either a config or p_max with options, not both")
    p0, p1 = float(config.p0), float(config.p1)
    hit = math.log(p1 / p0)
    clean = math.log((1.0 - p1) / (1.0 - p0))
    lo = math.log(float(config.beta) / (1.0 - float(config.alpha)))
    hi = math.log((1.0 - float(config.beta)) / float(config.alpha))
    n_max = config.max_samples
    count = collision_counter(model)
    llr, n, k = 0.0, 0, 0
    batch = config.first_step
    while True:
        m = min(batch, n_max - n)
        c = count(m, rng)
        n += m
        k += c
        llr += c * hit + (m - c) * clean
        batch = config.step
        if llr <= lo:
            return SPRTResult(False, n, k, llr, "threshold")
        if llr >= hi:
            return SPRTResult(True, n, k, llr, "threshold")
        if config.conservative == "I":
            if n >= n_max:
                return SPRTResult(False, n, k, llr, "budget")
            if k * hit + (n_max - k) * clean < hi:
                return SPRTResult(False, n, k, llr, "unreachable")
        else:
            if n >= n_max:
                return SPRTResult(True, n, k, llr, "budget")
            worst = k + n_max - n
            if worst * hit + (n_max - worst) * clean > lo:
                return SPRTResult(True, n, k, llr, "unreachable")
