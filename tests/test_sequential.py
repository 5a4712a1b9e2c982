"""The SPRT and z-test samplers, their settings, and their agreement with the exact DP.

The samplers (sprt.py, ztest.py) apply the rules sample-count by sample-count in float
arithmetic; the DP (table.py + oc.py) compiles them to integer boundaries exactly. Here the
acceptance frequency over many seeded runs must lie in an exact Clopper-Pearson interval of the
DP's probability, with a Bonferroni-corrected level so the suite does not fail by chance.
"""

from __future__ import annotations

import math
import zlib
from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import pytest
from scipy.stats import beta as beta_dist

from muexact.errors import ParameterError
from muexact.sequential import (
    Bernoulli,
    batch_model,
    decision_table,
    defaults,
    operating_characteristic,
    run_table,
    sprt,
    sprt_config,
    ztest,
    ztest_config,
)
from muexact.sequential.exactlog import ceil_ln_over, ceil_log_ratio, ln_decimal

# --- settings ------------------------------------------------------------------------------


def test_paper_defaults_per_p_max() -> None:
    s = defaults("0.01")
    assert (s.half_width, s.max_samples, s.alpha, s.beta, s.step) == (
        Fraction(1, 200), 300, Fraction(1, 20), Fraction(1, 5), 10)
    assert defaults(0.1).half_width == Fraction(1, 100) and defaults(0.1).max_samples == 250
    assert defaults("0.25").max_samples == 250
    assert defaults("0.002").half_width == Fraction(1, 1000)  # d = p_max / 2 below 0.01
    assert defaults("0.02").half_width == Fraction(1, 100)


@pytest.mark.parametrize("p_max, first, init", [("0.01", 2, 300), ("0.1", 8, 128),
                                                ("0.25", 20, 110)])
def test_first_step_and_initial_samples_of_the_paper(p_max: str, first: int, init: int) -> None:
    cfg = sprt_config(p_max)
    assert cfg.first_step == first
    assert ztest_config(p_max).initial_samples == init
    # the SPRT's first check point at which it could declare safe: 282, 128, 110
    assert cfg.first_safe_checkpoint() == {"0.01": 282, "0.1": 128, "0.25": 110}[p_max]


def test_checkpoints_never_pass_n_max() -> None:
    cfg = sprt_config("0.01")
    assert cfg.checkpoints[-2:] == (292, 300)
    assert all(b - a == 10 for a, b in zip(cfg.checkpoints[:-2], cfg.checkpoints[1:-1],
                                           strict=True))


@pytest.mark.parametrize("kwargs, where", [
    (dict(p_max="0.1", half_width="0.1"), "p1"),       # p1 = 0
    (dict(p_max="0.995", half_width="0.01"), "p0"),     # p0 > 1
    (dict(p_max="0.1", alpha="0.5"), "alpha"),
    (dict(p_max="0.1", alpha="0"), "alpha"),
    (dict(p_max="0.1", beta="0.7"), "beta"),
    (dict(p_max="0.1", max_samples=7), "max_samples"),  # below the first step (8)
    (dict(p_max="0.1", step=0), "step"),
    (dict(p_max="0.1", step=-10), "step"),
    (dict(p_max="0.1", half_width="-0.01"), "half_width"),
    (dict(p_max="0.1", conservative="III"), "conservative"),
    (dict(p_max="0"), "p_max"),
    (dict(p_max="1/0"), "p_max"),
])
def test_bad_sprt_parameters_are_rejected(kwargs: dict, where: str) -> None:
    with pytest.raises(ParameterError) as err:
        sprt_config(**kwargs)
    assert where in str(err.value)


@pytest.mark.parametrize("kwargs, where", [
    (dict(p_max="0.1", alpha="0.6"), "alpha"),
    (dict(p_max="0.1", initial_samples=300), "max_samples"),
    (dict(p_max="0.1", step=0), "step"),
    (dict(p_max="1.2"), "p_max"),
])
def test_bad_ztest_parameters_are_rejected(kwargs: dict, where: str) -> None:
    with pytest.raises(ParameterError) as err:
        ztest_config(**kwargs)
    assert where in str(err.value)


def test_unknown_test_and_options_are_rejected() -> None:
    with pytest.raises(ParameterError):
        decision_table("wald", "0.1")
    with pytest.raises(ParameterError):
        decision_table("ztest", "0.1", conservative="I")


# --- the samplers --------------------------------------------------------------------------


def test_sprt_reasons_and_budget() -> None:
    rng = np.random.default_rng(1)
    # seeded runs repeat exactly (at p = 0 every run is alike, so compare where draws matter)
    runs = [sprt(Bernoulli(0.1), np.random.default_rng(s), "0.1") for s in (7, 7, 8)]
    assert runs[0] == runs[1] and runs[0] != runs[2]  # the seed, not a constant, decides
    r = sprt(Bernoulli(0.0), rng, "0.1")
    assert (r.safe, r.samples, r.collisions, r.reason) == (True, 128, 0, "threshold")
    r = sprt(Bernoulli(1.0), rng, "0.1")
    assert (r.safe, r.samples, r.reason) == (False, 8, "threshold") and r.llr < 0
    # a path in the indifference region mostly runs into "unreachable" under type I
    reasons = {sprt(Bernoulli(0.1), rng, "0.1").reason for _ in range(200)}
    assert "unreachable" in reasons
    for _ in range(100):
        r = sprt(Bernoulli(0.1), rng, "0.1", conservative="II")
        assert r.samples <= 250
        if r.reason in ("unreachable", "budget"):
            assert r.safe


def test_sprt_budget_reason_at_n_max() -> None:
    # with a huge B the test can only end at N_max (or on A)
    rng = np.random.default_rng(2)
    seen = set()
    for _ in range(300):
        r = sprt(Bernoulli(0.02), rng, "0.1", max_samples=30, step=7)
        assert r.samples in sprt_config("0.1", max_samples=30, step=7).checkpoints
        seen.add(r.reason)
    assert "budget" in seen or "unreachable" in seen


def test_ztest_reasons() -> None:
    rng = np.random.default_rng(3)
    r = ztest(Bernoulli(0.0), rng, "0.25")
    assert (r.safe, r.samples, r.reason) == (True, 110, "threshold")
    r = ztest(Bernoulli(0.6), rng, "0.25")
    assert (r.safe, r.samples, r.reason) == (False, 110, "unreachable")
    r = ztest(Bernoulli(0.3), rng, "0.01")
    assert (r.safe, r.samples, r.reason) == (False, 300, "budget")


def test_single_sample_and_batch_models_agree() -> None:
    """The same seed gives the same run whether the model draws one sample or a batch."""
    single = lambda rng: rng.random() < 0.08  # noqa: E731
    batch = batch_model(lambda k, rng: rng.random(k) < 0.08)
    for seed in range(20):
        a = sprt(single, np.random.default_rng(seed), "0.1")
        b = sprt(batch, np.random.default_rng(seed), "0.1")
        assert a == b
        assert ztest(single, np.random.default_rng(seed), "0.1") == ztest(
            batch, np.random.default_rng(seed), "0.1")


def test_bad_model_and_rng_are_rejected() -> None:
    with pytest.raises(ParameterError):
        sprt(Bernoulli(0.1), 42, "0.1")  # type: ignore[arg-type]
    with pytest.raises(ParameterError):
        ztest(batch_model(lambda k, rng: [True]), np.random.default_rng(0), "0.1")
    with pytest.raises(ParameterError):
        sprt(Bernoulli(0.1), np.random.default_rng(0))


# --- sampler versus exact DP ---------------------------------------------------------------

CASES = [
    ("sprt", "0.1", {}, (0.03, 0.05, 0.07)),
    ("sprt", "0.25", {}, (0.125, 0.19, 0.21)),
    ("sprt", "0.01", {}, (0.0, 0.005, 0.01)),
    ("sprt", "0.1", {"conservative": "II"}, (0.08, 0.1, 0.13)),
    ("sprt", "0.2", {"half_width": "0.05", "step": 3, "max_samples": 60}, (0.1, 0.2, 0.3)),
    ("sprt", "0.1", {"first_step": 30, "beta": "0.1"}, (0.05, 0.08)),
    ("ztest", "0.1", {}, (0.05, 0.08, 0.1)),
    ("ztest", "0.25", {}, (0.2, 0.23, 0.26)),
    ("ztest", "0.01", {}, (0.005, 0.01)),
    ("ztest", "0.1", {"initial_samples": 40, "step": 7, "max_samples": 120}, (0.03, 0.06)),
]
RUNS = 2500
#: family-wise error of the whole comparison, split evenly (Bonferroni)
FAMILY_LEVEL = 1e-3
N_COMPARISONS = 3 * sum(len(ps) for *_, ps in CASES)


def clopper_pearson(successes: int, trials: int, level: float) -> tuple[float, float]:
    """Exact two-sided binomial confidence interval with coverage ``1 - level``."""
    lo = 0.0 if successes == 0 else beta_dist.ppf(level / 2, successes, trials - successes + 1)
    hi = 1.0 if successes == trials else beta_dist.ppf(1 - level / 2, successes + 1,
                                                       trials - successes)
    return float(lo), float(hi)


@pytest.mark.slow
@pytest.mark.parametrize("test, p_max, options, ps", CASES)
def test_sampler_matches_exact_dp(test: str, p_max: str, options: dict, ps: tuple) -> None:
    level = FAMILY_LEVEL / N_COMPARISONS
    table = decision_table(test, p_max, **options)
    run = sprt if test == "sprt" else ztest
    for j, p in enumerate(ps):
        rng = np.random.default_rng([zlib.crc32(f"{test}{p_max}{options}".encode()), j])
        oc = operating_characteristic(table, p)
        results = [run(Bernoulli(p), rng, p_max, **options) for _ in range(RUNS)]
        n_safe = sum(r.safe for r in results)
        lo, hi = clopper_pearson(n_safe, RUNS, level)
        assert lo - 1e-9 <= oc.p_safe <= hi + 1e-9, (test, p_max, p, n_safe / RUNS, oc.p_safe)
        # the most likely stopping point: frequency against the DP, same kind of interval
        i = int(np.argmax(oc.stop_probability))
        n_mode = sum(r.samples == table.checkpoints[i] for r in results)
        lo, hi = clopper_pearson(n_mode, RUNS, level)
        assert lo - 1e-9 <= oc.stop_probability[i] <= hi + 1e-9
        # mean samples: Hoeffding's bound for values in [first check point, N_max]
        span = table.max_samples - table.checkpoints[0]
        tol = span * np.sqrt(np.log(2 / level) / (2 * RUNS))
        mean = np.mean([r.samples for r in results])
        assert abs(mean - oc.expected_samples) <= tol + 1e-9
        assert all(r.samples in table.checkpoints for r in results)


@pytest.mark.parametrize("test, p_max, options", [
    ("sprt", "0.01", {}), ("sprt", "0.1", {}), ("sprt", "0.25", {}),
    ("sprt", "0.1", {"conservative": "II"}),
    ("sprt", "0.2", {"half_width": "0.05", "step": 3, "max_samples": 60, "conservative": "II"}),
    ("ztest", "0.01", {}), ("ztest", "0.1", {}), ("ztest", "0.25", {}),
    ("ztest", "0.1", {"initial_samples": 40, "step": 7, "max_samples": 120}),
])
def test_run_table_matches_the_sampler_run_by_run(test: str, p_max: str, options: dict) -> None:
    """Run the compiled table and the sampler on the same seeds: identical verdicts."""
    run = sprt if test == "sprt" else ztest
    table = decision_table(test, p_max, **options)
    for seed in range(80):
        p = float(Fraction(p_max)) * (seed % 5) / 2
        a = run(Bernoulli(p), np.random.default_rng(seed), p_max, **options)
        b = run_table(table, Bernoulli(p), np.random.default_rng(seed))
        assert (a.safe, a.samples, a.collisions) == (b.safe, b.samples, b.collisions)


# ------------------------------------------------------ exact logarithms near 1 (issue 9, item 8)
def _naive_ratio(num: Fraction, den: Fraction, prec: int = 3000) -> Decimal:
    """log(num)/log(den) by the plain formula at a precision far beyond any test's need."""
    with localcontext() as ctx:
        ctx.prec = prec
        ln = lambda x: Decimal(x.numerator).ln() - Decimal(x.denominator).ln()  # noqa: E731
        return ln(num) / ln(den)


@pytest.mark.slow
@pytest.mark.parametrize("e", [1, 20, 100, 199])
def test_ceil_log_ratio_near_one(e: int) -> None:
    p1, p0 = Fraction(1, 2 * 10**e), Fraction(3, 2 * 10**e)
    r0 = (1 - p1) / (1 - p0)
    for num in (Fraction(16), Fraction(4, 19)):
        assert ceil_log_ratio(num, r0) == math.ceil(_naive_ratio(num, r0))


@pytest.mark.slow
def test_ceil_log_ratio_ties_and_huge_exponents() -> None:
    assert ceil_log_ratio(Fraction(1, 2**300), Fraction(1, 2)) == 300
    assert ceil_log_ratio(Fraction(3**200, 7**200), Fraction(3, 7)) == 200
    assert ceil_log_ratio(Fraction(7**200, 3**200), Fraction(3, 7)) == -200
    assert ceil_log_ratio(Fraction(1), Fraction(3, 7)) == 0
    # no huge power is built for a far-off tie candidate: 2 vs (1 + 10^-150)^r, r ~ 6.9e149
    r = ceil_log_ratio(Fraction(2), 1 + Fraction(1, 10**150))
    assert r == math.ceil(_naive_ratio(Fraction(2), 1 + Fraction(1, 10**150)))


def test_ln_decimal_close_to_one() -> None:
    x = 1 - Fraction(1, 10**100)
    with localcontext() as ctx:
        ctx.prec = 400
        want = (Decimal(x.numerator).ln() - Decimal(x.denominator).ln())
    got = ln_decimal(x, 60)
    assert abs(got - want) <= abs(want) * Decimal(10) ** -58
    with localcontext() as ctx:
        ctx.prec = 300
        assert ceil_ln_over(Fraction(20), Fraction(1, 10**100)) == math.ceil(
            Decimal(20).ln() * 10**100)


def test_tiny_p_max_configurations() -> None:
    cfg = sprt_config("1e-150")
    assert cfg.first_step == 2 and cfg.first_safe_checkpoint() is None
    with pytest.raises(ParameterError, match="first step"):  # ceil(log 20 / 1e-150) samples
        ztest_config("1e-150")
    with pytest.raises(ParameterError, match="^p_max: .*give fewer digits"):
        sprt_config("1e-200")
    with pytest.raises(ParameterError, match="^beta: .*give fewer digits"):
        sprt_config("0.1", beta=Fraction(1, 3**500))
