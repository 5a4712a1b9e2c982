"""The exactly designed test: exact guarantees, the power ceiling, its advantage, validation."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.stats import beta as beta_dist

from muexact.errors import ParameterError
from muexact.sequential import (
    Bernoulli,
    decision_table,
    design,
    design_config,
    most_powerful_fixed,
    operating_characteristic,
    run_table,
    table_from_boundaries,
)

PAPER = ("0.01", "0.1", "0.25")


@pytest.mark.parametrize("p_max, ceiling", [("0.1", 0.259), ("0.25", 0.168), ("0.01", 0.222)])
def test_power_ceiling_of_the_paper_configs(p_max: str, ceiling: float) -> None:
    cfg = design_config(p_max)
    t = most_powerful_fixed(cfg.max_samples, cfg.p0, cfg.p1, cfg.alpha)
    assert round(float(t.power), 3) == ceiling
    assert t.type_one <= cfg.alpha
    # one more collision allowed would break the type-I bound: c is the largest
    bigger = table_from_boundaries((cfg.max_samples,), (t.critical + 1,), (t.critical + 2,))
    assert operating_characteristic(bigger, cfg.p0).p_safe > cfg.alpha


@pytest.mark.parametrize("p_max", PAPER)
def test_designed_meets_its_constraints_exactly(p_max: str) -> None:
    d = design(p_max)
    cfg = d.config
    assert isinstance(d.type_one, Fraction) and d.type_one <= cfg.alpha
    assert d.power >= cfg.power_fraction * d.ceiling.power
    assert operating_characteristic(d.table, cfg.p0).p_safe == d.type_one
    assert operating_characteristic(d.table, cfg.p1).p_safe == d.power
    # the boundaries are the table
    assert table_from_boundaries(d.checkpoints, d.accept, d.reject).boundaries() == (
        d.table.boundaries())
    assert d.table.is_threshold_shaped()
    # the reported objective is the average of the exact expected sample counts
    exact = [operating_characteristic(d.table, p).expected_samples
             for p in cfg.objective_points]
    assert d.expected_samples == pytest.approx(float(sum(exact) / 3), rel=1e-12)


def _objective(table, p_max: str, p1: Fraction) -> float:
    pts = (Fraction(0), Fraction(p_max) / 2, p1)
    return float(sum(operating_characteristic(table, p).expected_samples for p in pts) / 3)


@pytest.mark.parametrize("p_max", PAPER)
def test_designed_beats_the_paper_sprt_and_the_fixed_test(p_max: str) -> None:
    d = design(p_max)
    sprt = decision_table("sprt", p_max)
    assert d.expected_samples < _objective(sprt, p_max, d.config.p1)
    assert d.expected_samples < d.config.max_samples  # the fixed test's sample count


@settings(max_examples=12, deadline=None)
@given(p_max=st.sampled_from(PAPER), i=st.integers(0, 40))
def test_type_one_holds_at_every_p_above_p0(p_max: str, i: int) -> None:
    """Exact P(safe) <= alpha on a grid of p >= p0 (coarse towards 1)."""
    d = design(p_max)
    p0 = d.config.p0
    p = p0 + (1 - p0) * Fraction(i, 40) ** 3
    assert operating_characteristic(d.table, p).p_safe <= d.config.alpha


@pytest.mark.slow
@settings(max_examples=8, deadline=None)
@given(p_max=st.sampled_from(["0.05", "0.1", "0.2", "0.3"]),
       d=st.sampled_from(["0.02", "0.04"]), n_max=st.integers(30, 90),
       step=st.integers(3, 12), region=st.sampled_from(["around", "below"]),
       alpha=st.sampled_from(["0.05", "0.1"]), grid=st.lists(st.integers(0, 20), min_size=3,
                                                            max_size=5))
def test_designed_constraints_on_random_configs(p_max: str, d: str, n_max: int, step: int,
                                                region: str, alpha: str, grid: list) -> None:
    assume(Fraction(p_max) - 2 * Fraction(d) > 0)  # a rejected example, not a silent pass
    t = design(p_max, half_width=d, max_samples=n_max, step=step, region=region, alpha=alpha)
    cfg = t.config
    assert t.power >= cfg.power_fraction * t.ceiling.power
    for i in grid:
        p = cfg.p0 + (1 - cfg.p0) * Fraction(i, 20) ** 2
        assert operating_characteristic(t.table, p).p_safe <= cfg.alpha
    if region == "below":
        assert cfg.p0 == cfg.p_max  # the guarantee holds at p_max itself


def test_region_below_guards_p_max_itself() -> None:
    d = design("0.1", region="below")
    assert d.config.p0 == Fraction(1, 10) and d.config.p1 == Fraction(2, 25)
    assert operating_characteristic(d.table, Fraction(1, 10)).p_safe <= Fraction(1, 20)
    sprt = decision_table("sprt", "0.1")
    assert operating_characteristic(sprt, Fraction(1, 10)).p_safe < Fraction(1, 20)


@pytest.mark.parametrize("kwargs, where", [
    (dict(p_max="0.01", region="below"), "p1"),  # p1 = p_max - 2d = 0
    (dict(p_max="0.1", region="inside"), "region"),
    (dict(p_max="0.1", power_fraction="1.2"), "power_fraction"),
    (dict(p_max="0.1", alpha="0.5"), "alpha"),
    (dict(p_max="0.1", step=0), "step"),
    (dict(p_max="0.1", max_samples=5), "max_samples"),
    (dict(p_max="0.1", half_width="0"), "half_width"),
    (dict(p_max="0.1", beta="0.2"), "beta"),
])
def test_bad_design_parameters(kwargs: dict, where: str) -> None:
    with pytest.raises(ParameterError) as err:
        design(**kwargs)
    assert where in str(err.value)


def test_running_the_designed_table_matches_its_oc() -> None:
    """Seeded runs of the designed table on Bernoulli(p): frequency within a Clopper-Pearson
    interval (Bonferroni over the p values) of the exact P(safe)."""
    d = design("0.1")
    runs, ps = 2000, (0.02, 0.05, 0.09)
    level = 1e-3 / len(ps)
    for j, p in enumerate(ps):
        rng = np.random.default_rng([7, j])
        k = sum(run_table(d.table, Bernoulli(p), rng).safe for _ in range(runs))
        lo = beta_dist.ppf(level / 2, k, runs - k + 1) if k else 0.0
        hi = beta_dist.ppf(1 - level / 2, k + 1, runs - k) if k < runs else 1.0
        assert lo <= operating_characteristic(d.table, p).p_safe <= hi


@pytest.mark.slow
@pytest.mark.parametrize("p_max", ["1e-17", "1e-100"])
def test_tiny_p_max_designs_without_crashing(p_max: str) -> None:
    """Below float resolution the float search may cross boundaries; the exact check decides."""
    t = design(p_max)
    assert t.type_one <= t.config.alpha and t.power >= t.config.power_fraction * t.ceiling.power
    assert t.table.is_threshold_shaped()
