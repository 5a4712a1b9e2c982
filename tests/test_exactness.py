"""Exact means exact: every path that claims a rational result yields a Fraction, never a float.

Each test pins a value computed by hand (or by an independent exact formula), so a float slipping
in anywhere on the path (a ``float()``, a ``/`` on ints, a float literal) makes it fail.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from fractions import Fraction

import pytest

from muexact import jsonio
from muexact.check import check_solution
from muexact.errors import InputError, ParameterError
from muexact.examples import demo_grid, demo_path
from muexact.gridio import grid_to_json, parse_grid
from muexact.sequential.config import as_fraction
from muexact.sequential.designed import design
from muexact.sequential.oc import operating_characteristic
from muexact.sequential.table import decision_table
from muexact.solution import Solution
from reductions import CNF, reduce_cnf


def test_decimal_text_is_read_exactly_and_absurd_exponents_are_refused() -> None:
    assert jsonio.rational("0.15") == Fraction(3, 20)
    assert jsonio.rational("1e-300") == Fraction(1, 10**300)
    assert type(jsonio.fraction(jsonio.loads("0.1"), "/x")) is Fraction
    for text in ("1e999999999", "1E-20000"):  # both once took minutes to build the integer
        with pytest.raises(ValueError):
            jsonio.rational(text)
        with pytest.raises(InputError):
            jsonio.fraction(text, "/x")
        with pytest.raises(ParameterError):
            as_fraction(text, "p_max")


def test_grid_probabilities_and_p_coll_are_fractions() -> None:
    doc = grid_to_json(demo_grid())
    doc["p_max"] = jsonio.JsonDecimal("0.25")
    doc["maps"][0]["scenarios"][0]["p"] = jsonio.JsonDecimal("0.1")
    doc["maps"][0]["scenarios"][1]["p"] = jsonio.JsonDecimal("0.9")
    problem = parse_grid(doc)
    assert problem.p_max == Fraction(1, 4) and type(problem.p_max) is Fraction
    report = check_solution(problem, Solution(status="feasible", path=tuple(demo_path())))
    assert type(report.p_coll) is Fraction and report.p_coll == Fraction(1, 10)
    reduced = reduce_cnf(CNF(3, ((1, -2, 3),)))
    assert type(reduced.p_max) is Fraction and reduced.p_max == 1 - Fraction(1, 8)


def test_a_solution_refuses_a_float_p_coll() -> None:
    with pytest.raises(InputError, match="p_coll"):
        Solution(status="feasible", p_coll=0.1)  # type: ignore[arg-type]
    assert type(Solution(status="feasible", p_coll=1).p_coll) is Fraction  # type: ignore[arg-type]


def _p_safe_by_hand(table, p: Fraction) -> Fraction:  # type: ignore[no-untyped-def]
    """P(safe) by summing over every collision sequence count at each check point (no DP)."""
    total, prev, live = Fraction(0), 0, {0: Fraction(1)}
    for n, row in zip(table.checkpoints, table.verdict, strict=True):
        m, nxt = n - prev, {}
        for k, w in live.items():
            for j in range(m + 1):
                nxt[k + j] = nxt.get(k + j, 0) + w * math.comb(m, j) * p**j * (1 - p) ** (m - j)
        live = {k: w for k, w in nxt.items() if row[k] == 0}
        total += sum((w for k, w in nxt.items() if row[k] == 1), Fraction(0))
        prev = n
    return total


@pytest.mark.parametrize("kind", ["sprt", "ztest"])
def test_exact_oc_equals_a_hand_sum(kind: str) -> None:
    table = decision_table(kind, "1/10", max_samples=60)
    oc = operating_characteristic(table, Fraction(9, 100))
    assert type(oc.p_safe) is Fraction and type(oc.expected_samples) is Fraction
    assert all(type(s) is Fraction for s in oc.stop_probability)
    assert oc.p_safe == _p_safe_by_hand(table, Fraction(9, 100))
    assert oc.p_safe + oc.p_unsafe == 1


def test_designed_type_one_claim_is_exact() -> None:
    t = design("1/10", max_samples=60)
    assert type(t.type_one) is Fraction and type(t.power) is Fraction
    assert t.type_one == _p_safe_by_hand(t.table, t.config.p0) and t.type_one <= t.config.alpha


def test_oc_command_prints_the_exact_value() -> None:
    r = subprocess.run([sys.executable, "-m", "muexact", "oc", "--p-max", "0.1", "--true-p",
                        "0.09", "--max-samples", "60", "--json"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    table = decision_table("sprt", "1/10", max_samples=60)
    assert Fraction(out["p_safe_exact"]) == _p_safe_by_hand(table, Fraction(9, 100))
    assert Fraction(out["true_p"]) == Fraction(9, 100)
