"""The exact OC of a test run on a finite world pool, and the designed test made for that pool.

A planner's test draws worlds with replacement from one pool of ``N`` worlds; if the path hits
``K`` of them, each draw collides with probability ``K / N``, and the test declares safe with
probability ``OC(K / N)``. The pool itself is random: ``K ~ Binomial(N, p)`` for a path of true
collision probability ``p``. So the planner's *effective* OC at ``p`` is

    ``P_eff(safe | p) = sum_K Binom(K; N, p) OC(K / N)``,

a finite sum of exact terms. ``OC`` is a sum over check points ``n_i`` and collision counts
``k`` of ``count[i][k] q^k (1 - q)^(n_i - k)`` (:func:`muexact.sequential.oc.stopping_counts`),
so with ``p = a/b`` every term is an integer over ``b^N N^(N_max)``: Fractions in, Fractions out.
A float ``p`` gives floats.

The effective OC is not the nominal one: for a threshold test ``OC`` is convex where it matters,
and the pool's sampling error raises the type-I error (about 0.065 instead of 0.05 for the
paper's designed test at ``p_max = 0.01`` on 1000 worlds). :func:`design_for_pool` designs the
test whose *effective* type-I error is at most ``alpha`` at every ``p >= p0`` (the mixture of a
decreasing OC over a stochastically increasing family decreases in ``p``, so ``p0`` suffices).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.sequential.binomial import pmf_float
from muexact.sequential.cache import memoised
from muexact.sequential.designed import (
    DesignedTest,
    design,
    design_config,
    most_powerful_fixed,
    table_from_boundaries,
)
from muexact.sequential.designio import decode_test, encode_config, encode_test
from muexact.sequential.oc import (
    homogeneous,
    operating_characteristic,
    stopping_counts,
    true_probability,
)
from muexact.sequential.params import as_int, check_exact_size
from muexact.sequential.store import cached
from muexact.sequential.table import DecisionTable

__all__ = ["PoolOC", "PoolDesign", "pool_oc", "all_clean_type_one", "smallest_pool",
           "design_for_pool", "check_pool", "MAX_POOL", "MAX_EXACT_POOL"]

#: Largest pool for which the effective OC is computed (the sum has N + 1 exact terms).
MAX_POOL = 200_000

#: Largest pool for which the effective OC is computed exactly (Fraction p).
MAX_EXACT_POOL = 20_000


def check_pool(pool: Any, exact: bool = False) -> int:
    """``pool`` as a positive int within the limits, else a ParameterError naming ``pool``."""
    n = as_int(pool, "pool")
    limit = MAX_EXACT_POOL if exact else MAX_POOL
    if not 1 <= n <= limit:
        raise ParameterError("pool", f"must be between 1 and {limit} worlds"
                                     f"{' for an exact OC' if exact else ''}, got {n}")
    return n


@dataclass(frozen=True)
class PoolOC:
    """The effective OC at true ``p`` of a test run on a pool of ``pool`` worlds.

    ``p_safe``, ``p_unsafe``, ``expected_samples`` are Fractions for an exact ``p``, floats for
    a float ``p``; ``stop_probability[i]`` (floats) is the chance of stopping at check point i.
    """

    p: Any
    pool: int
    p_safe: Any
    p_unsafe: Any
    expected_samples: Any
    checkpoints: tuple[int, ...]
    stop_probability: tuple[float, ...]


def pool_oc(table: DecisionTable, p: Any, pool: int) -> PoolOC:
    """The effective OC of ``table`` at true ``p`` on a pool of ``pool`` worlds (see module).

    >>> from muexact.sequential import table_from_boundaries
    >>> t = table_from_boundaries((1,), (0,), (1,))  # one draw: safe iff it is clean
    >>> pool_oc(t, Fraction(1, 3), 2).p_safe  # = E[1 - K/2] = 1 - 1/3
    Fraction(2, 3)
    """
    value = true_probability(p)
    if isinstance(value, Fraction):
        return _pool_oc_exact(table, value, check_pool(pool, exact=True))
    return _pool_oc_float(table, float(value), check_pool(pool))


def _pool_oc_exact(table: DecisionTable, p: Fraction, n_pool: int) -> PoolOC:
    a, b = p.numerator, p.denominator
    cps = table.checkpoints
    nmax = cps[-1]
    counts = stopping_counts(table)
    scale = [n_pool ** (nmax - n) for n in cps]
    safe_w: dict[int, int] = {}
    time_w: dict[int, int] = {}
    binom = 1  # C(N, K)
    for k in range(n_pool + 1):
        s_k = t_k = 0
        for n, sc, (safe, unsafe) in zip(cps, scale, counts, strict=True):
            sv = homogeneous(safe, n, k, n_pool - k)
            s_k += sc * sv
            t_k += n * sc * (sv + homogeneous(unsafe, n, k, n_pool - k))
        safe_w[k] = binom * s_k
        time_w[k] = binom * t_k
        binom = binom * (n_pool - k) // (k + 1)
    c = b - a
    den_exp = n_pool ** nmax
    p_safe = Fraction(homogeneous(safe_w, n_pool, a, c), den_exp) / b ** n_pool
    e_n = Fraction(homogeneous(time_w, n_pool, a, c), den_exp) / b ** n_pool
    stops = _pool_oc_float(table, float(p), n_pool).stop_probability
    return PoolOC(p, n_pool, p_safe, 1 - p_safe, e_n, cps, stops)


def _pool_oc_float(table: DecisionTable, p: float, n_pool: int) -> PoolOC:
    weights = pmf_float(n_pool, p)
    ks = np.flatnonzero(weights > 0)
    w = weights[ks]
    q = ks / n_pool
    with np.errstate(divide="ignore"):
        lq, l1q = np.log(q), np.log1p(-q)
    cps = table.checkpoints
    safe_total = 0.0
    stops = []
    for n, (safe, unsafe) in zip(cps, stopping_counts(table), strict=True):
        stop_i = 0.0
        for part in (safe, unsafe):
            acc = np.zeros(len(q))
            for k, x in part.items():
                with np.errstate(invalid="ignore"):
                    e = math.log(x) + np.where(k == 0, 0.0, k * lq) \
                        + np.where(n - k == 0, 0.0, (n - k) * l1q)
                acc += np.exp(e)
            val = float(w @ acc)
            stop_i += val
            if part is safe:
                safe_total += val
        stops.append(stop_i)
    e_n = float(sum(n * s for n, s in zip(cps, stops, strict=True)))
    return PoolOC(p, n_pool, safe_total, 1.0 - safe_total, e_n, cps, tuple(stops))


def all_clean_type_one(p0: Any, pool: int, samples: int) -> Any:
    """``E[(1 - K/N)^n]`` for ``K ~ Binomial(N, p0)``: the effective P(safe) at ``p0`` of
    "safe iff all ``n`` draws are clean", a lower bound for every test of at most ``n`` draws
    that declares a collision-free path safe (it must pass the all-clean sequence by then).

    >>> all_clean_type_one(Fraction(1, 2), 1, 3)  # the one world is hit w.p. 1/2
    Fraction(1, 2)
    """
    value = true_probability(p0)
    if isinstance(value, Fraction):
        n_pool = check_pool(pool, exact=True)
        a, b = value.numerator, value.denominator
        coeffs = {}
        binom = 1
        for k in range(n_pool + 1):
            coeffs[k] = binom * (n_pool - k) ** samples
            binom = binom * (n_pool - k) // (k + 1)
        return Fraction(homogeneous(coeffs, n_pool, a, b - a), n_pool ** samples) / b ** n_pool
    n_pool = check_pool(pool)
    w = pmf_float(n_pool, float(value))
    return float(w @ (1.0 - np.arange(n_pool + 1) / n_pool) ** samples)


def smallest_pool(p0: Fraction, alpha: Fraction, samples: int) -> int:
    """The smallest pool on which a test of at most ``samples`` draws that passes a collision-
    free path can keep its effective type-I error at ``p0`` at or below ``alpha`` (exact).

    Raises ParameterError when no pool does (``(1 - p0)^samples > alpha``).

    >>> smallest_pool(Fraction(3, 200), Fraction(1, 20), 300)
    336
    """
    p0 = check_exact_size(Fraction(p0), "p0")
    if (1 - p0) ** samples > alpha:
        raise ParameterError("max_samples", f"{samples} clean draws at p0 = {p0} happen with "
                                            f"probability above alpha = {alpha} even on an "
                                            "infinite pool; allow more samples")

    def ok(n: int) -> bool:
        return bool(all_clean_type_one(float(p0), n, samples) <= float(alpha))

    hi = 1
    while not ok(hi):
        hi *= 2
        if hi > MAX_POOL:
            raise ParameterError("pool", f"no pool up to {MAX_POOL} worlds works at p0 = {p0}")
    lo = hi // 2  # not ok (or 0)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    if hi > MAX_EXACT_POOL:
        return hi
    # confirm exactly around the float answer (the function decreases in the pool size)
    while all_clean_type_one(p0, hi, samples) > alpha:
        hi += 1
    while hi > 1 and all_clean_type_one(p0, hi - 1, samples) <= alpha:
        hi -= 1
    return hi


@dataclass(frozen=True)
class PoolDesign:
    """The designed test for a pool: ``test`` (designed at the tightened ``design_alpha``) has
    effective type-I error ``effective_type_one <= alpha`` at ``p0`` on ``pool`` worlds (exact).
    """

    test: DesignedTest
    pool: int
    design_alpha: Fraction
    effective_type_one: Fraction
    smallest_pool: int


def design_for_pool(p_max: Any, pool: int, **options: Any) -> PoolDesign:
    """The designed test whose effective type-I error on ``pool`` worlds is at most ``alpha``.

    The nominal ``alpha`` of :func:`muexact.sequential.design` is tightened until the exact
    effective type-I error at ``p0`` meets the wanted one (memoised); the all-clean fixed test
    is the last resort. A pool below :func:`smallest_pool` is refused in one line naming it.

    >>> d = design_for_pool("0.1", 1000)
    >>> d.effective_type_one <= Fraction(1, 20), d.design_alpha < Fraction(1, 20)
    (True, True)
    """
    n_pool = check_pool(pool, exact=True)
    return memoised(_design_for_pool_stored, (p_max, n_pool), options)


def _design_for_pool_stored(key: tuple[Any, int], **options: Any) -> PoolDesign:
    """:func:`_design_for_pool`, kept on disk by its settings and pool (``store``)."""
    stored = {**encode_config(design_config(key[0], **options)), "pool": key[1]}
    return cached("pool", stored, lambda: _design_for_pool(key, **options), _encode_pool,
                  _decode_pool, notice=False)


def _encode_pool(d: PoolDesign) -> dict[str, Any]:
    return {"test": encode_test(d.test), "pool": d.pool, "design_alpha": str(d.design_alpha),
            "effective_type_one": str(d.effective_type_one), "smallest_pool": d.smallest_pool}


def _decode_pool(doc: dict[str, Any]) -> PoolDesign:
    return PoolDesign(decode_test(doc["test"]), int(doc["pool"]), Fraction(doc["design_alpha"]),
                      Fraction(doc["effective_type_one"]), int(doc["smallest_pool"]))


def _design_for_pool(key: tuple[Any, int], **options: Any) -> PoolDesign:
    p_max, n_pool = key
    cfg = design_config(p_max, **options)
    alpha, nmax = cfg.alpha, cfg.max_samples
    need = smallest_pool(cfg.p0, alpha, nmax)
    if n_pool < need:
        raise ParameterError("pool", f"{n_pool} worlds are too few: no test of at most {nmax} "
                                     f"draws keeps the effective type-I error at p0 = {cfg.p0} "
                                     f"at or below alpha = {alpha}; the smallest pool that "
                                     f"works is {need}")
    trial = alpha
    for _ in range(12):
        opts = {**options, "alpha": trial}
        t = design(p_max, **opts)
        eff_f = _pool_oc_float(t.table, float(cfg.p0), n_pool).p_safe
        if eff_f <= float(alpha) * (1 - 1e-9):
            eff = pool_oc(t.table, cfg.p0, n_pool).p_safe
            if eff <= alpha:
                return PoolDesign(t, n_pool, trial, eff, need)
        # aim a little below: the effective error grows about linearly with the nominal one
        ratio = Fraction(float(alpha) / max(eff_f, 1e-300) * 0.97).limit_denominator(10**6)
        trial = min((trial * ratio).limit_denominator(10**9), alpha)
        if trial <= 0:
            break
    return _all_clean(cfg, n_pool, need)


def _all_clean(cfg: Any, n_pool: int, need: int) -> PoolDesign:
    """The test "safe iff every draw is clean", curtailed: unsafe at the first collision."""
    cps = cfg.checkpoints
    accept = tuple(-1 if n < cfg.max_samples else 0 for n in cps)
    reject = tuple(1 for _ in cps)
    table = table_from_boundaries(cps, accept, reject, cfg)
    ceiling = most_powerful_fixed(cfg.max_samples, cfg.p0, cfg.p1, cfg.alpha)
    type_one = operating_characteristic(table, cfg.p0).p_safe
    power = operating_characteristic(table, cfg.p1).p_safe
    e_n = sum(float(operating_characteristic(table, float(p)).expected_samples)
              for p in cfg.objective_points) / len(cfg.objective_points)
    test = DesignedTest(cfg, table, cps, accept, reject, type_one, power, ceiling, e_n, None,
                        "all-clean fixed-sample (pool fallback)")
    eff = pool_oc(table, cfg.p0, n_pool).p_safe
    return PoolDesign(test, n_pool, Fraction(0), eff, need)
