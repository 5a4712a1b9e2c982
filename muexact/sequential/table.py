"""Decision tables: a sequential test compiled to a verdict per (check point, collisions so far).

The planners' checker reads only a ``DecisionTable`` in its hot path, and the exact operating
characteristic (``muexact.sequential.oc``) is a dynamic programme over one. The verdicts of the
SPRT and the z-test are decided exactly (rational arithmetic, with ``decimal`` for the logarithms
that are irrational), so a table does not depend on float rounding at a near tie.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal, localcontext
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.names import SEQUENTIAL_TESTS
from muexact.sequential.config import SPRTConfig, ZTestConfig
from muexact.sequential.exactlog import ln_decimal

SAFE, UNSAFE, CONTINUE = 1, -1, 0

#: the tests ``decision_table`` knows
TESTS = SEQUENTIAL_TESTS


@dataclass(frozen=True, eq=False)
class DecisionTable:
    """A sequential test as a table of verdicts.

    ``checkpoints[i]`` is the cumulative number of samples at the ``i``-th check (strictly
    increasing, the last is ``N_max``); ``verdict[i]`` is a read-only int8 array of length
    ``checkpoints[i] + 1`` indexed by the number of collisions so far: ``1`` safe, ``-1`` unsafe,
    ``0`` go on (the last row has no ``0``). ``test`` names the rule and ``config`` its settings.

    >>> from muexact.sequential import decision_table
    >>> t = decision_table("sprt", "0.1")
    >>> t.checkpoints[:3], int(t.verdict[0][7]), int(t.verdict[0][8])
    ((8, 18, 28), 0, -1)
    """

    checkpoints: tuple[int, ...]
    verdict: tuple[np.ndarray, ...]
    test: str = "custom"
    config: Any = None

    def __post_init__(self) -> None:
        cps = tuple(int(c) for c in self.checkpoints)
        if not cps:
            raise ParameterError("checkpoints", "a decision table needs at least one check point")
        if cps[0] <= 0 or any(b <= a for a, b in zip(cps, cps[1:], strict=False)):
            raise ParameterError("checkpoints", f"must be positive, strictly increasing: {cps}")
        if len(self.verdict) != len(cps):
            raise ParameterError("verdict", "needs one row per check point")
        rows = []
        for i, (c, row) in enumerate(zip(cps, self.verdict, strict=True)):
            arr = np.array(row, dtype=np.int8)
            if arr.shape != (c + 1,):
                raise ParameterError(f"verdict[{i}]", f"needs length {c + 1}, got {arr.shape}")
            if not np.isin(arr, (SAFE, UNSAFE, CONTINUE)).all():
                raise ParameterError(f"verdict[{i}]", "entries must be 1, -1 or 0")
            arr.setflags(write=False)
            rows.append(arr)
        if (rows[-1] == CONTINUE).any():
            raise ParameterError("verdict", "the last row (N_max) must decide every count")
        object.__setattr__(self, "checkpoints", cps)
        object.__setattr__(self, "verdict", tuple(rows))

    @property
    def max_samples(self) -> int:
        """``N_max``: the last check point."""
        return self.checkpoints[-1]

    def decide(self, index: int, collisions: int) -> int:
        """The verdict after check point ``index`` with ``collisions`` collisions so far."""
        return int(self.verdict[index][collisions])

    def is_threshold_shaped(self) -> bool:
        """True when every row is safe for ``k <= s``, unsafe for ``k >= u`` (monotone OC)."""
        for row in self.verdict:
            seen_continue = seen_unsafe = False
            for v in row.tolist():
                if v == SAFE and (seen_continue or seen_unsafe):
                    return False
                if v == CONTINUE:
                    if seen_unsafe:
                        return False
                    seen_continue = True
                if v == UNSAFE:
                    seen_unsafe = True
        return True

    def boundaries(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """Per check point, the largest safe count ``s`` (-1: none) and smallest unsafe ``u``.

        Meaningful for threshold-shaped tables (``is_threshold_shaped``).
        """
        acc, rej = [], []
        for row in self.verdict:
            safe = np.flatnonzero(row == SAFE)
            unsafe = np.flatnonzero(row == UNSAFE)
            acc.append(int(safe[-1]) if safe.size else -1)
            rej.append(int(unsafe[0]) if unsafe.size else len(row))
        return tuple(acc), tuple(rej)


def _llr_at_least(cfg: SPRTConfig, k: int, n: int, threshold: Fraction) -> bool:
    """Exactly: ``LLR(k, n) >= log(threshold)``, as a comparison of rational powers."""
    r1 = cfg.p1 / cfg.p0
    r0 = (1 - cfg.p1) / (1 - cfg.p0)
    return r1**k * r0 ** (n - k) >= threshold


def _llr_at_most(cfg: SPRTConfig, k: int, n: int, threshold: Fraction) -> bool:
    """Exactly: ``LLR(k, n) <= log(threshold)``."""
    r1 = cfg.p1 / cfg.p0
    r0 = (1 - cfg.p1) / (1 - cfg.p0)
    return r1**k * r0 ** (n - k) <= threshold


def sprt_bounds(cfg: SPRTConfig, n: int) -> tuple[int, int]:
    """``(s, u)`` at ``n`` samples: ``LLR >= B`` iff ``k <= s``; ``LLR <= A`` iff ``k >= u``.

    ``s`` lies in ``[-1, n]`` and ``u`` in ``[0, n + 1]``; the LLR decreases in ``k``. A float
    estimate is corrected by exact comparisons, so the result is exact.
    """
    a, b = cfg.log_ratios
    lo_thr, hi_thr = cfg.log_thresholds
    t_safe = (1 - cfg.beta) / cfg.alpha
    t_unsafe = cfg.beta / (1 - cfg.alpha)
    s = int(np.floor((n * b - hi_thr) / (b - a)))
    s = min(max(s, -1), n)
    while s >= 0 and not _llr_at_least(cfg, s, n, t_safe):
        s -= 1
    while s < n and _llr_at_least(cfg, s + 1, n, t_safe):
        s += 1
    u = int(np.ceil((n * b - lo_thr) / (b - a)))
    u = min(max(u, 0), n + 1)
    while u <= n and not _llr_at_most(cfg, u, n, t_unsafe):
        u += 1
    while u > 0 and _llr_at_most(cfg, u - 1, n, t_unsafe):
        u -= 1
    return s, u


def sprt_table(cfg: SPRTConfig) -> DecisionTable:
    """Compile Algorithm 1 (published semantics, see ``sprt_config``) to a decision table.

    >>> from muexact.sequential.config import sprt_config
    >>> t = sprt_table(sprt_config("0.01")); t.checkpoints[-3:]
    (282, 292, 300)
    """
    n_max = cfg.max_samples
    s_end, u_end = sprt_bounds(cfg, n_max)
    rows = []
    for n in cfg.checkpoints:
        s, u = sprt_bounds(cfg, n)
        k = np.arange(n + 1)
        row = np.zeros(n + 1, dtype=np.int8)
        row[k >= u] = UNSAFE
        row[k <= s] = SAFE
        open_ = row == CONTINUE
        if cfg.conservative == "I":
            # unsafe when even all remaining samples clean could not reach B, and at N_max
            row[open_ & ((k > s_end) | (n == n_max))] = UNSAFE
        else:
            # safe when even all remaining samples colliding could not reach A, and at N_max
            row[open_ & ((k + n_max - n < u_end) | (n == n_max))] = SAFE
        rows.append(row)
    return DecisionTable(cfg.checkpoints, tuple(rows), "sprt", cfg)


def _ln_inv_alpha(cfg: ZTestConfig) -> Decimal:
    return ln_decimal(1 / cfg.alpha)


def _z_safe_exact(cfg: ZTestConfig, clean: int, n: int) -> bool:
    """Exactly: ``q <= clean/n - slack`` (``z`` taken as the rational its float spells)."""
    q = 1 - cfg.p_max
    if clean == n:
        # slack log(1/alpha)/n: q <= 1 - log(1/alpha)/n  <=>  n * p_max >= log(1/alpha)
        with localcontext() as ctx:
            ctx.prec = 60
            pm = Decimal(cfg.p_max.numerator) / Decimal(cfg.p_max.denominator)
            return n * pm >= _ln_inv_alpha(cfg)
    lhs = Fraction(clean, n) - q
    if lhs < 0:
        return False
    z = Fraction(cfg.z)
    return lhs * lhs >= z * z * Fraction(clean * (n - clean), n**3)


def _z_unreachable_exact(cfg: ZTestConfig, clean: int, n: int) -> bool:
    """Exactly: ``q > (N_max - n + clean)/N_max - slack`` with the current slack."""
    q = 1 - cfg.p_max
    r = Fraction(cfg.max_samples - n + clean, cfg.max_samples) - q
    if r < 0:
        return True
    if clean == n:
        with localcontext() as ctx:
            ctx.prec = 60
            return _ln_inv_alpha(cfg) > n * (Decimal(r.numerator) / Decimal(r.denominator))
    z = Fraction(cfg.z)
    return z * z * Fraction(clean * (n - clean), n**3) > r * r


def _decide(
    margin: np.ndarray, exact: Callable[[int], bool], strict: bool, tol: float = 1e-9
) -> np.ndarray:
    """``margin >= 0`` (or ``> 0`` if strict) by float, deferring to ``exact(i)`` near zero."""
    out = margin > 0 if strict else margin >= 0
    for i in np.flatnonzero(np.abs(margin) < tol):
        out[i] = exact(int(i))
    return out


def ztest_table(cfg: ZTestConfig) -> DecisionTable:
    """Compile the naive Monte Carlo z-test (Section VI) to a decision table.

    >>> from muexact.sequential.config import ztest_config
    >>> t = ztest_table(ztest_config("0.1")); t.checkpoints[:2], t.max_samples
    ((128, 138), 250)
    """
    q = 1.0 - float(cfg.p_max)
    n_max = cfg.max_samples
    ln_inv = float(np.log(1.0 / float(cfg.alpha)))
    rows = []
    for n in cfg.checkpoints:
        k = np.arange(n + 1)
        clean = n - k
        with np.errstate(invalid="ignore"):
            slack = cfg.z / n * np.sqrt(clean * (n - clean) / n)
        slack[0] = ln_inv / n  # all n samples clean
        def safe_at(i: int, n: int = n) -> bool:
            return _z_safe_exact(cfg, n - i, n)

        def unreachable_at(i: int, n: int = n) -> bool:
            return _z_unreachable_exact(cfg, n - i, n)

        safe = _decide(clean / n - slack - q, safe_at, False)
        row = np.where(safe, SAFE, CONTINUE).astype(np.int8)
        if n == n_max:
            row[~safe] = UNSAFE
        else:
            reach = (n_max - n + clean) / n_max - slack
            unreach = _decide(q - reach, unreachable_at, True)
            row[~safe & unreach] = UNSAFE
        rows.append(row)
    return DecisionTable(cfg.checkpoints, tuple(rows), "ztest", cfg)
