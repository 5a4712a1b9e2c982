"""A sequential test designed with the exact OC instead of Wald's approximation.

For ``(p_max, d, alpha, N_max, step)`` we look for per-check-point integer boundaries
``s_i < u_i`` (declare safe when the collisions so far are ``<= s_i``, unsafe when ``>= u_i``) with

* exact type-I error ``P_p(safe) <= alpha`` for every ``p >= p0`` (threshold-shaped boundaries
  make ``P_p(safe)`` decrease in ``p``, so the check at ``p0`` suffices; see docs/sprt.md),
* power ``P_p1(safe) >= power_fraction * ceiling``, the ceiling being the power of the most
  powerful fixed-sample test at ``N_max``,

minimising the expected number of samples averaged over ``p = 0, p_max/2, p1``. The search solves
Lagrangian relaxations exactly by backward induction (a Bayes problem over four point masses),
tunes the two multipliers by nested bisection on float OCs, and certifies the winner with the
exact (``Fraction``) DP; the curtailed fixed-sample test is the always-feasible fallback.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np

from muexact import jsonio
from muexact.errors import ParameterError
from muexact.names import DESIGNED_OPTIONS
from muexact.sequential.binomial import cdf_exact, log_coefficients, pmf_float
from muexact.sequential.cache import memoised
from muexact.sequential.config import defaults
from muexact.sequential.designio import (
    DesignConfig,
    DesignedTest,
    FixedSampleTest,
    decode_test,
    encode_config,
    encode_test,
    table_from_boundaries,
)
from muexact.sequential.oc import operating_characteristic
from muexact.sequential.params import (
    MAX_SAMPLES,
    as_fraction,
    as_int,
    check_at_most,
    check_error_rate,
    check_open_unit,
    check_positive_int,
)
from muexact.sequential.store import cached

__all__ = ["DesignConfig", "DesignedTest", "FixedSampleTest", "table_from_boundaries",
           "design_config", "most_powerful_fixed", "design", "design_uncached", "DESIGN_OPTIONS"]


def design_config(
    p_max: Any,
    *,
    half_width: Any = None,
    alpha: Any = None,
    max_samples: int | None = None,
    step: int | None = None,
    first_step: int | None = None,
    region: str = "around",
    power_fraction: Any = Fraction(9, 10),
) -> DesignConfig:
    """Validate the designed test's settings (defaults: the paper's for ``p_max``).

    >>> c = design_config("0.1", region="below"); (c.p0, c.p1, c.checkpoints[:2])
    (Fraction(1, 10), Fraction(2, 25), (10, 20))
    """
    d = defaults(p_max)
    hw = d.half_width if half_width is None else as_fraction(half_width, "half_width")
    a = d.alpha if alpha is None else as_fraction(alpha, "alpha")
    n_max = d.max_samples if max_samples is None else as_int(max_samples, "max_samples")
    st = d.step if step is None else as_int(step, "step")
    if region not in ("around", "below"):
        raise ParameterError("region", f"must be 'around' or 'below', got {region!r}")
    if hw <= 0:
        raise ParameterError("half_width", f"must be positive, got {jsonio.brief(hw)}")
    frac = as_fraction(power_fraction, "power_fraction")
    if not 0 <= frac <= 1:
        raise ParameterError("power_fraction", f"must lie in [0, 1], got {jsonio.brief(frac)}")
    check_error_rate(a, "alpha")
    check_positive_int(st, "step")
    check_positive_int(n_max, "max_samples")
    check_at_most(n_max, MAX_SAMPLES, "max_samples")
    fs = st if first_step is None else as_int(first_step, "first_step")
    check_positive_int(fs, "first_step")
    cfg = DesignConfig(d.p_max, hw, a, n_max, st, fs, region, frac)
    check_open_unit(cfg.p0, "p0")
    check_open_unit(cfg.p1, "p1")
    if n_max < fs:
        raise ParameterError(
            "max_samples", f"N_max = {n_max} is below the first step ({fs} samples)"
        )
    return cfg


def most_powerful_fixed(n: int, p0: Fraction, p1: Fraction, alpha: Fraction) -> FixedSampleTest:
    """Largest ``c`` with ``P_p0(K <= c) <= alpha`` (``K ~ Bin(n, p)``), exactly.

    >>> t = most_powerful_fixed(250, Fraction(11, 100), Fraction(9, 100), Fraction(1, 20))
    >>> t.critical, round(float(t.power), 3)
    (19, 0.259)
    """
    cdf0 = cdf_exact(n, p0)
    c = -1
    while c + 1 <= n and cdf0[c + 1] <= alpha:
        c += 1
    cdf1 = cdf_exact(n, p1)
    return FixedSampleTest(
        n, c, cdf0[c] if c >= 0 else Fraction(0), cdf1[c] if c >= 0 else Fraction(0)
    )


def _log_h(p: float, n: int) -> np.ndarray:
    """``log(p^k (1-p)^(n-k))`` for ``k = 0..n``."""
    k = np.arange(n + 1, dtype=float)
    if p == 0.0:
        out = np.full(n + 1, -np.inf)
        out[0] = 0.0
        return out
    return k * math.log(p) + (n - k) * math.log1p(-p)


class _Designer:
    """Precomputed arrays for repeated Lagrangian solves and float OC evaluations."""

    def __init__(self, cfg: DesignConfig) -> None:
        self.cfg = cfg
        self.cps = cfg.checkpoints
        pts = [float(p) for p in cfg.objective_points]
        self.ps = sorted(set(pts + [float(cfg.p0), float(cfg.p1)]))
        self.i0 = self.ps.index(float(cfg.p0))
        self.i1 = self.ps.index(float(cfg.p1))
        w = np.zeros(len(self.ps))
        for p in pts:
            w[self.ps.index(p)] += 1.0 / len(pts)
        self.w = w
        if self.ps[0] != 0.0:
            raise AssertionError("p = 0 is an objective point")  # pragma: no cover
        self.positive = list(range(1, len(self.ps)))
        self.post: list[np.ndarray] = []  # posterior weights, shape (P, n+1) per check point
        self.log_z: list[np.ndarray] = []
        for n in self.cps:
            lh = np.array([_log_h(p, n) for p in self.ps])
            lz = np.logaddexp.reduce(lh, axis=0)
            self.post.append(np.exp(lh - lz))
            self.log_z.append(lz)
        self.trans: list[np.ndarray | None] = [None]
        for i in range(1, len(self.cps)):
            n, m = self.cps[i - 1], self.cps[i] - self.cps[i - 1]
            kk = np.arange(n + 1)[:, None] + np.arange(m + 1)[None, :]
            logc = log_coefficients(m)
            # predictive probability of j collisions in the next m samples from state (n, k)
            lz_prev = self.log_z[i - 1][:, None]
            self.trans.append(np.exp(logc[None, :] + self.log_z[i][kk] - lz_prev))
        self.kk = [None] + [
            np.arange(self.cps[i - 1] + 1)[:, None]
            + np.arange(self.cps[i] - self.cps[i - 1] + 1)[None, :]
            for i in range(1, len(self.cps))
        ]
        # binomial increments for the forward DP, per distinct p
        self.pmf: dict[int, np.ndarray] = {}
        for i, n in enumerate(self.cps):
            m = n - (self.cps[i - 1] if i else 0)
            if m not in self.pmf:
                self.pmf[m] = np.array([pmf_float(m, p) for p in self.ps])

    def solve(self, lam0: float, lam1: float) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """Bayes-optimal boundaries for the costs ``E_w[N] + lam0 P0(safe) + lam1 P1(unsafe)``."""
        accept: list[int] = []
        reject: list[int] = []
        value = None
        for i in range(len(self.cps) - 1, -1, -1):
            n, post = self.cps[i], self.post[i]
            base = n * (self.w @ post)
            stop_safe = base + lam0 * post[self.i0]
            stop_unsafe = base + lam1 * post[self.i1]
            if value is None:
                act_safe = stop_safe <= stop_unsafe
                act_unsafe = ~act_safe
                v = np.minimum(stop_safe, stop_unsafe)
            else:
                cont = (self.trans[i + 1] * value[self.kk[i + 1]]).sum(axis=1)
                act_safe = (stop_safe <= stop_unsafe) & (stop_safe <= cont)
                act_unsafe = ~act_safe & (stop_unsafe <= cont)
                v = np.minimum(np.minimum(stop_safe, stop_unsafe), cont)
            # threshold shape: the leading run of "safe", the trailing run of "unsafe"
            s = int(np.argmin(act_safe)) - 1 if not act_safe.all() else n
            u = n + 1 - (int(np.argmin(act_unsafe[::-1])) if not act_unsafe.all() else n + 1)
            if value is None:
                u = s + 1
            u = max(u, s + 1)
            accept.append(s)
            reject.append(u)
            value = v
        return tuple(reversed(accept)), tuple(reversed(reject))

    def evaluate(
        self, accept: tuple[int, ...], reject: tuple[int, ...]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Float ``P_p(safe)`` and ``E_p[N]`` at every p of ``self.ps`` (one vectorised DP).

        ``p = 0`` (always among the points) is done in closed form: no collision ever occurs,
        so the test stops at the first check point with ``s_i >= 0`` (or ``u_i = 0``).
        """
        rows = self.positive
        npts = len(rows)
        live = np.ones((npts, 1))
        prev = 0
        p_safe = np.zeros(npts)
        e_n = np.zeros(npts)
        lo = 0  # live[:, t] is the mass on lo + t collisions
        for n, s, u in zip(self.cps, accept, reject, strict=True):
            pmf = self.pmf[n - prev]
            new = np.array([np.convolve(live[r], pmf[q]) for r, q in enumerate(rows)])
            a = min(max(s + 1 - lo, 0), new.shape[1])  # new[:, :a] is safe
            b = min(max(u - lo, a), new.shape[1])  # new[:, b:] is unsafe
            safe = new[:, :a].sum(axis=1)
            stop = safe + new[:, b:].sum(axis=1)
            p_safe += safe
            e_n += n * stop
            if b <= a:
                live = np.zeros((npts, 1))
                lo = n + 1
            else:
                live = new[:, a:b]
                lo += a
            prev = n
        out_safe = np.zeros(len(self.ps))
        out_n = np.zeros(len(self.ps))
        out_safe[rows] = p_safe
        out_n[rows] = e_n
        for n, s, u in zip(self.cps, accept, reject, strict=True):
            if s >= 0 or u <= 0:
                out_safe[0], out_n[0] = float(s >= 0), float(n)
                break
        return out_safe, out_n


#: the keyword options of ``design_config``
DESIGN_OPTIONS = DESIGNED_OPTIONS

#: the search's fixed budgets (deterministic: no time-based cut-offs)
#: log10(lambda1 / N_max) of the grid
LAMBDA1_GRID = tuple(float(x) for x in np.round(np.arange(-1.5, 2.51, 0.2), 10))
BISECTION_STEPS = 10
LOCAL_SEARCH_EVALS = 240

Bounds = tuple[tuple[int, ...], tuple[int, ...]]


def _local_moves(cps: tuple[int, ...], bnd: Bounds) -> list[Bounds]:
    """All boundary changes by one collision that keep ``-1 <= s < u <= n + 1``."""
    acc, rej = list(bnd[0]), list(bnd[1])
    out = []
    last = len(cps) - 1
    for i, n in enumerate(cps):
        s, u = acc[i], rej[i]
        if i == last:
            changes = [(s + 1, u + 1), (s - 1, u - 1)]
        else:
            changes = [(s + 1, u), (s, u - 1), (s - 1, u), (s, u + 1)]
        for s2, u2 in changes:
            if -1 <= s2 < u2 <= n + 1:
                a2, r2 = acc.copy(), rej.copy()
                a2[i], r2[i] = s2, u2
                out.append((tuple(a2), tuple(r2)))
    return out


def _canonical(accept: tuple[int, ...]) -> tuple[int, ...]:
    """``s_i = max(s_i, s_(i-1))``: counts at or below an earlier acceptance bound are never
    live, so this changes no verdict that can be reached (and the OC not at all)."""
    out, run = [], -1
    for s in accept:
        run = max(run, s)
        out.append(run)
    return tuple(out)


def design(p_max: Any, **options: Any) -> DesignedTest:
    """Design boundaries for ``p_max``: memoised for hashable arguments, and kept on disk from
    one process to the next (:mod:`muexact.sequential.store`); see ``design_uncached``.

    >>> design("0.1").table.test
    'designed'
    """
    for key in options:
        if key not in DESIGN_OPTIONS:
            raise ParameterError(key, "is not an option of the designed test")
    return memoised(_design_stored, p_max, options)


def _design_stored(p_max: Any, **options: Any) -> DesignedTest:
    """:func:`design_uncached`, kept on disk by its settings (:mod:`muexact.sequential.store`)."""
    key = encode_config(design_config(p_max, **options))
    return cached("designed", key, lambda: design_uncached(p_max, **options),
                  encode_test, decode_test)


def design_uncached(p_max: Any, **options: Any) -> DesignedTest:
    """Design boundaries for ``p_max`` (options as ``design_config``) and certify them exactly.

    Search: for each ``lambda1`` of a fixed grid, bisect ``lambda0`` to the smallest value whose
    Bayes-optimal test meets the type-I bound; keep every float-feasible test; improve the best
    by single-boundary moves; certify the result with the exact DP (falling back to the next
    candidate, and finally to the curtailed fixed-sample test, which is always feasible).

    >>> t = design_uncached("0.1")
    >>> t.type_one <= t.config.alpha, t.power >= t.config.power_fraction * t.ceiling.power
    (True, True)
    """
    cfg = design_config(p_max, **options)
    ceiling = most_powerful_fixed(cfg.max_samples, cfg.p0, cfg.p1, cfg.alpha)
    target = cfg.power_fraction * ceiling.power
    dz = _Designer(cfg)
    alpha_f = float(cfg.alpha) * (1 - 1e-9)
    target_f = float(target) * (1 + 1e-9)
    # bounds -> (objective, multipliers of the Lagrangian solution it comes from, origin)
    found: dict[Bounds, tuple[float, tuple[float, float] | None, str]] = {}

    def score(bnd: Bounds, lams: tuple[float, float] | None, origin: str,
              evaluated: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[bool, float]:
        ps, en = dz.evaluate(*bnd) if evaluated is None else evaluated
        obj = float(dz.w @ en)
        ok = bool(ps[dz.i0] <= alpha_f and ps[dz.i1] >= target_f)
        if ok and bnd not in found:
            found[bnd] = (obj, lams, origin)
        return ok, obj

    scale = float(cfg.max_samples)
    for g1 in LAMBDA1_GRID:
        lam1 = scale * 10.0 ** float(g1)
        lo, hi = g1 - 1.0, g1 + 3.0
        for _ in range(BISECTION_STEPS):
            mid = (lo + hi) / 2
            bnd = dz.solve(scale * 10.0**mid, lam1)
            ps, en = dz.evaluate(*bnd)
            if ps[dz.i0] <= alpha_f:
                hi = mid
                score(bnd, (scale * 10.0**mid, float(lam1)), "lagrangian", (ps, en))
            else:
                lo = mid
    # the curtailed most powerful fixed-sample test: same OC as the fixed test, always feasible
    c, n_max = ceiling.critical, cfg.max_samples
    fixed: Bounds = (
        tuple(max(-1, c - (n_max - n)) if n < n_max else c for n in cfg.checkpoints),
        tuple(min(n + 1, c + 1) for n in cfg.checkpoints),
    )
    ok_fixed, obj_fixed = score(fixed, None, "curtailed fixed-sample")
    if not ok_fixed:  # only float rounding could do this; keep it as the last resort
        found[fixed] = (obj_fixed, None, "curtailed fixed-sample")
    # local search from the best float-feasible test
    best = min(found, key=lambda b: found[b][0])
    best_obj, best_lams, origin = found[best]
    local = f"{origin} + local search"
    # first improvement, resuming the cyclic scan of moves where the last improvement was made;
    # stops after a full cycle without improvement or when the evaluation budget is spent
    evals, start, tried = 0, 0, set()
    moves = _local_moves(cfg.checkpoints, best)
    since = 0
    while evals < LOCAL_SEARCH_EVALS and since < len(moves):
        j = start % len(moves)
        start, since = j + 1, since + 1
        cand = moves[j]
        if cand in tried:
            continue
        tried.add(cand)
        evals += 1
        ok, obj = score(cand, best_lams, local)
        if ok and obj < best_obj - 1e-9:
            best, best_obj = cand, obj
            moves, start, since = _local_moves(cfg.checkpoints, best), j, 0
    order = sorted(found, key=lambda b: found[b][0])
    order.remove(fixed)
    order.append(fixed)
    for acc_raw, rej in order:
        acc = _canonical(acc_raw)
        try:
            table = table_from_boundaries(cfg.checkpoints, acc, rej, cfg)
        except ParameterError:  # float search near underflow (p_max < 1e-16) can cross s and u
            continue
        t1 = operating_characteristic(table, cfg.p0).p_safe
        pw = operating_characteristic(table, cfg.p1).p_safe
        if t1 <= cfg.alpha and pw >= target:
            obj, lams, method = found[(acc_raw, rej)]
            return DesignedTest(
                cfg, table, cfg.checkpoints, acc, rej, t1, pw, ceiling, obj, lams, method
            )
    raise AssertionError("the curtailed fixed-sample test is always feasible")  # pragma: no cover
