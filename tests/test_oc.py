"""The exact operating characteristics: anchors, exactness, monotonicity, the CLI."""

from __future__ import annotations

import csv
import json
import math
from fractions import Fraction

import numpy as np
import pytest
from datapaths import ANCHORS
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.cli import main
from muexact.errors import ParameterError
from muexact.sequential import (
    DecisionTable,
    decision_table,
    oc_curve,
    operating_characteristic,
    sprt_config,
)
from muexact.sequential.table import sprt_bounds

ANCHOR_CSV = ANCHORS / "oc_paper_configs.csv"


def _anchor_rows() -> list[dict[str, str]]:
    with open(ANCHOR_CSV, newline="") as fh:
        return list(csv.DictReader(fh))


def _anchor_table(row: dict[str, str]) -> DecisionTable:
    opts: dict = dict(alpha=row["alpha"], max_samples=int(row["max_samples"]),
                      step=int(row["step"]))
    if row["test"] == "sprt":
        opts.update(half_width=row["half_width"], beta=row["beta"],
                    first_step=int(row["first_step"]))
    else:
        opts.update(initial_samples=int(row["initial_samples"]))
    return decision_table(row["test"], row["p_max"], **opts)


def test_anchor_file_is_there() -> None:
    rows = _anchor_rows()
    assert len(rows) >= 30 and {r["test"] for r in rows} == {"sprt", "ztest"}


@pytest.mark.parametrize("row", _anchor_rows(), ids=lambda r: f"{r['test']}-{r['p_max']}-"
                         f"{r['true_p']}")
def test_dp_reproduces_the_anchors(row: dict[str, str]) -> None:
    table = _anchor_table(row)
    oc = operating_characteristic(table, float(row["true_p"]))
    assert abs(oc.p_safe - float(row["p_safe"])) <= 1e-9
    assert math.isclose(oc.expected_samples, float(row["expected_samples"]), rel_tol=1e-8)
    # the defaults of the paper give the same table (the CSV spells them out)
    default = decision_table(row["test"], row["p_max"])
    assert default.checkpoints == table.checkpoints
    assert all(np.array_equal(a, b) for a, b in zip(default.verdict, table.verdict,
                                                     strict=True))


def test_the_figures_quoted_in_the_issue() -> None:
    t = decision_table("sprt", "0.1")
    assert round(operating_characteristic(t, 0.09).p_safe, 3) == 0.013
    assert round(operating_characteristic(t, 0.05).p_safe, 2) == 0.55
    # the paper's SPRT power at p1: 0.0127, 0.0001, 0.243
    assert round(operating_characteristic(t, 0.09).p_safe, 4) == 0.0127
    assert round(operating_characteristic(decision_table("sprt", "0.25"), 0.24).p_safe, 4) \
        == 0.0001
    assert round(operating_characteristic(decision_table("sprt", "0.01"), 0.005).p_safe, 3) \
        == 0.243


@pytest.mark.parametrize("test, p_max", [("sprt", "0.1"), ("ztest", "0.25"), ("sprt", "0.01"),
                                         ("designed", "0.1")])
def test_fraction_in_fraction_out_and_float_agrees(test: str, p_max: str) -> None:
    t = decision_table(test, p_max)
    for p in (Fraction(0), Fraction(1, 20), Fraction(9, 100), Fraction(1, 3), Fraction(1)):
        exact = operating_characteristic(t, p)
        approx = operating_characteristic(t, float(p))
        assert isinstance(exact.p_safe, Fraction) and isinstance(exact.expected_samples, Fraction)
        assert all(isinstance(x, Fraction) for x in exact.stop_probability)
        assert sum(exact.stop_probability) == 1  # exactly
        assert exact.p_safe + exact.p_unsafe == 1
        assert isinstance(approx.p_safe, float)
        assert abs(float(exact.p_safe) - approx.p_safe) < 1e-12
        assert abs(float(exact.expected_samples) - approx.expected_samples) < 1e-9
    # string and int inputs are exact too
    assert operating_characteristic(t, "9/100").p_safe == operating_characteristic(
        t, Fraction(9, 100)).p_safe
    assert operating_characteristic(t, 0).expected_samples == t.checkpoints[
        next(i for i, row in enumerate(t.verdict) if row[0] != 0)]


def test_small_table_by_hand() -> None:
    """Two checks: after 1 sample safe on 0 collisions; after 2, safe iff at most 1."""
    t = DecisionTable((1, 2), (np.array([1, 0]), np.array([1, 1, -1])))
    p = Fraction(1, 3)
    oc = operating_characteristic(t, p)
    assert oc.p_safe == (1 - p) + p * (1 - p)
    assert oc.expected_samples == 1 * (1 - p) + 2 * p
    assert oc.stop_probability == (1 - p, p)
    assert oc.safe_probability == ((1 - p), p * (1 - p))


def test_bad_tables_and_probabilities_are_rejected() -> None:
    with pytest.raises(ParameterError):
        DecisionTable((2, 2), (np.zeros(3), np.ones(3)))
    with pytest.raises(ParameterError):
        DecisionTable((1, 2), (np.zeros(2), np.array([1, 0, -1])))  # the last row continues
    with pytest.raises(ParameterError):
        DecisionTable((1,), (np.array([1, 2]),))
    with pytest.raises(ParameterError):
        DecisionTable((1,), (np.array([1, 1, 1]),))
    t = decision_table("sprt", "0.1")
    for bad in (-0.1, 1.5, "2", Fraction(-1, 3), "x"):
        with pytest.raises(ParameterError):
            operating_characteristic(t, bad)


def test_table_rows_are_read_only_and_shaped() -> None:
    for test in ("sprt", "ztest", "designed"):
        for p_max in ("0.01", "0.1", "0.25"):
            t = decision_table(test, p_max)
            assert t.checkpoints[-1] == t.max_samples
            assert all(row.dtype == np.int8 and row.shape == (c + 1,)
                       for c, row in zip(t.checkpoints, t.verdict, strict=True))
            assert not (t.verdict[-1] == 0).any()
            assert t.is_threshold_shaped()  # so P(safe) decreases in p (docs/sprt.md)
            with pytest.raises(ValueError):
                t.verdict[0][0] = 1


@settings(max_examples=40, deadline=None)
@given(k=st.integers(0, 60), n=st.integers(1, 60), d=st.sampled_from(["0.01", "0.03", "0.05"]))
def test_sprt_bounds_are_exact(k: int, n: int, d: str) -> None:
    """The compiled bounds agree with the LLR comparison done in exact rational powers."""
    cfg = sprt_config("0.2", half_width=d)
    k = min(k, n)
    s, u = sprt_bounds(cfg, n)
    value = (cfg.p1 / cfg.p0) ** k * ((1 - cfg.p1) / (1 - cfg.p0)) ** (n - k)
    assert (k <= s) == (value >= (1 - cfg.beta) / cfg.alpha)
    assert (k >= u) == (value <= cfg.beta / (1 - cfg.alpha))


@settings(max_examples=20, deadline=None)
@given(p_max=st.sampled_from(["0.05", "0.1", "0.2", "0.3"]),
       step=st.integers(1, 15), conservative=st.sampled_from(["I", "II"]),
       ps=st.lists(st.floats(0, 1), min_size=2, max_size=6))
def test_p_safe_decreases_in_p(p_max: str, step: int, conservative: str, ps: list) -> None:
    """Threshold-shaped tables: P(safe) is non-increasing in the true p (coupling argument)."""
    t = decision_table("sprt", p_max, step=step, conservative=conservative, max_samples=120)
    assert t.is_threshold_shaped()
    ps = sorted(ps)
    values, _ = oc_curve(t, ps)
    assert all(b <= a + 1e-12 for a, b in zip(values, values[1:], strict=False))


def test_oc_curve_matches_pointwise() -> None:
    t = decision_table("ztest", "0.1")
    ps, en = oc_curve(t, [0.0, 0.08, 0.2])
    assert ps[1] == pytest.approx(operating_characteristic(t, 0.08).p_safe, abs=1e-15)
    assert en[0] == 128


# --- the CLI -------------------------------------------------------------------------------


def test_cli_json_exact(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oc", "--test", "sprt", "--p-max", "0.1", "--true-p", "9/100", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert abs(data["p_safe"] - 0.012727146009) < 1e-9
    assert abs(data["expected_samples"] - 148.3441297) < 1e-6
    assert Fraction(data["p_safe_exact"]) == operating_characteristic(
        decision_table("sprt", "1/10"), Fraction(9, 100)).p_safe
    assert sum(s["probability"] for s in data["stopping"]) == pytest.approx(1.0)


def test_cli_decimal_text_is_exact(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oc", "--test", "ztest", "--p-max", "0.25", "--true-p", "0.24", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert Fraction(data["p_safe_exact"]) == operating_characteristic(
        decision_table("ztest", "0.25"), Fraction(24, 100)).p_safe
    assert data["settings"]["initial_samples"] == 110


def test_cli_options_and_text_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oc", "--p-max", "0.1", "--true-p", "0.05", "--half-width", "0.02",
                 "--alpha", "0.1", "--beta", "0.1", "--max-samples", "200", "--step", "5",
                 "--first-step", "12", "--conservative", "II"]) == 0
    out = capsys.readouterr().out
    t = decision_table("sprt", "0.1", half_width="0.02", alpha="0.1", beta="0.1",
                       max_samples=200, step=5, first_step=12, conservative="II")
    assert f"{operating_characteristic(t, 0.05).p_safe:.12g}" in out
    assert "check points 12..200" in out


@pytest.mark.parametrize("argv", [
    ["--p-max", "0.1", "--true-p", "0.1", "--alpha", "0.5"],
    ["--p-max", "0.1", "--true-p", "0.1", "--beta", "0"],
    ["--p-max", "0.1", "--true-p", "0.1", "--half-width", "0.1"],
    ["--p-max", "0.1", "--true-p", "0.1", "--max-samples", "5"],
    ["--p-max", "0.1", "--true-p", "0.1", "--step", "0"],
    ["--p-max", "0.1", "--true-p", "1.1"],
    ["--p-max", "0.1", "--true-p", "abc"],
    ["--test", "ztest", "--p-max", "0.1", "--true-p", "0.1", "--first-step", "3"],
    ["--test", "designed", "--p-max", "0.1", "--true-p", "0.1", "--beta", "0.2"],
    ["--test", "ztest", "--p-max", "0.1", "--true-p", "0.1", "--initial-samples", "260"],
])
def test_cli_bad_parameters_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["oc", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("muexact oc: error:") and err.count("\n") == 1


# ------------------------------------------------------------ tiny probabilities (issue 9, item 8)
@pytest.mark.parametrize(("argv", "flag"), [
    (["--p-max", "1e-400", "--true-p", "0"], "--p-max"),
    (["--p-max", "1e-9999", "--true-p", "0"], "--p-max"),
    (["--p-max", "1e5000", "--true-p", "0"], "--p-max"),
    (["--p-max", "0.1", "--true-p", "1e-1000"], "--true-p"),
    (["--p-max", "0.1", "--true-p", "1e-9999"], "--true-p"),
    (["--p-max", "0.1", "--true-p", "1e5000"], "--true-p"),
    (["--test", "designed", "--p-max", "0.1", "--true-p", "1e-9999"], "--true-p"),
    (["--p-max", "0.1", "--true-p", "0.1", "--half-width", "1e-300"], "--half-width"),
    (["--p-max", "0.1", "--true-p", "0.1", "--alpha", "1e-300"], "--alpha"),
    (["--p-max", "abc", "--true-p", "0.1"], "--p-max"),
    (["--p-max", "0.1", "--true-p", "0.1", "--max-samples", "5"], "--max-samples"),
])
def test_cli_refuses_oversized_exact_numbers_naming_the_flag(
    argv: list[str], flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["oc", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"muexact oc: error: {flag}") and err.count("\n") == 1
    assert len(err) < 250


def _p_safe_plain(table: DecisionTable, p: Fraction) -> Fraction:
    """P(safe) by a plain Fraction DP over (n, k) (a reference written apart from the module)."""
    dist = {0: Fraction(1)}
    prev, safe = 0, Fraction(0)
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        for _ in range(n - prev):
            step: dict[int, Fraction] = {}
            for k, x in dist.items():
                step[k] = step.get(k, Fraction(0)) + x * (1 - p)
                step[k + 1] = step.get(k + 1, Fraction(0)) + x * p
            dist = step
        safe += sum((x for k, x in dist.items() if row[k] == 1), Fraction(0))
        dist = {k: x for k, x in dist.items() if row[k] == 0}
        prev = n
    return safe


@pytest.mark.parametrize("p", [Fraction(3, 7 * 10**49), Fraction(1, 3), Fraction(0), Fraction(1),
                               Fraction(10**60 - 1, 10**61)])
def test_exact_oc_with_long_p_matches_a_plain_dp(p: Fraction) -> None:
    table = decision_table("sprt", "0.1", max_samples=60, step=7)
    oc = operating_characteristic(table, p)
    assert oc.p_safe == _p_safe_plain(table, p)
    assert oc.p_safe + oc.p_unsafe == 1
    assert sum(oc.stop_probability) == 1


def test_tiny_p_max_works_exactly() -> None:
    table = decision_table("sprt", "1e-100")
    cfg = table.config
    assert (cfg.p0, cfg.p1) == (Fraction(3, 2 * 10**100), Fraction(1, 2 * 10**100))
    # one collision among the first samples is decisive (log(p1/p0) = log(1/3) per collision):
    # A / log(1/3) = log(0.2/0.95) / log(1/3) = 1.418..., so 2 samples
    assert cfg.first_step == 2
    # all clean: the LLR gains about 1e-100 a sample and never reaches B within 300 samples
    assert cfg.first_safe_checkpoint() is None
    # so conservative I declares unsafe at the first check point: B is out of reach
    oc = operating_characteristic(table, Fraction(0))
    assert (oc.p_safe, oc.expected_samples) == (0, 2)
    at = operating_characteristic(table, Fraction(1, 10**150))
    assert (at.p_safe, at.p_unsafe, at.stop_probability[0]) == (0, 1, 1)
