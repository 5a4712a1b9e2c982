"""Exact means exact: every path that claims a rational result yields a Fraction, never a float.

Each test pins a value computed by hand (or by an independent exact formula), so a float slipping
in anywhere on the path (a ``float()``, a ``/`` on ints, a float literal) makes it fail.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact import jsonio
from muexact.errors import InputError, ParameterError
from muexact.exact.check import check_solution
from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import grid_to_json, parse_grid
from muexact.exact.solution import Solution
from muexact.sequential.build import decision_table
from muexact.sequential.designed import design
from muexact.sequential.oc import operating_characteristic
from muexact.sequential.params import as_fraction
from muexact.sequential.table import DecisionTable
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


def _by_enumeration(table, p: Fraction) -> tuple[Fraction, Fraction]:  # type: ignore[no-untyped-def]
    """(P(safe), E[samples]) by running the table on every collision sequence of length N_max.

    Independent of the DP in ``muexact.sequential.oc``: each of the 2^N sequences is read one
    check point at a time, exactly as a sampler would, and weighted by p^K (1-p)^(N-K).
    """
    n_max = table.checkpoints[-1]
    assert n_max <= 16, "enumeration is for small tables"
    safe, samples = Fraction(0), Fraction(0)
    for seq in itertools.product((0, 1), repeat=n_max):
        weight = p ** sum(seq) * (1 - p) ** (n_max - sum(seq))
        for c, row in zip(table.checkpoints, table.verdict, strict=True):
            verdict = int(row[sum(seq[:c])])
            if verdict != 0:
                break
        samples += weight * c
        if verdict == 1:
            safe += weight
    return safe, samples


SMALL_TABLES = {
    "sprt": lambda: decision_table("sprt", "3/10", half_width="1/5", first_step=2, step=2,
                                   max_samples=14),
    "ztest": lambda: decision_table("ztest", "3/10", half_width="1/5", initial_samples=4,
                                    step=2, max_samples=14),
    "designed": lambda: decision_table("designed", "3/10", step=2, max_samples=14),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(SMALL_TABLES))
def test_exact_oc_equals_an_enumeration_of_every_sequence(kind: str) -> None:
    table = SMALL_TABLES[kind]()
    for p in (Fraction(0), Fraction(9, 100), Fraction(3, 10), Fraction(1, 2), Fraction(1)):
        oc = operating_characteristic(table, p)
        assert type(oc.p_safe) is Fraction and type(oc.expected_samples) is Fraction
        assert all(type(s) is Fraction for s in oc.stop_probability)
        assert (oc.p_safe, oc.expected_samples) == _by_enumeration(table, p)
        assert oc.p_safe + oc.p_unsafe == 1


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_exact_oc_of_random_tables_equals_the_enumeration(data: st.DataObject) -> None:
    n_max = data.draw(st.integers(1, 10))
    cps = sorted(data.draw(st.sets(st.integers(1, n_max - 1), max_size=4)) | {n_max}) \
        if n_max > 1 else [1]
    rows = [data.draw(st.lists(st.sampled_from((-1, 0, 1)), min_size=c + 1, max_size=c + 1))
            for c in cps[:-1]]
    rows.append(data.draw(st.lists(st.sampled_from((-1, 1)), min_size=n_max + 1,
                                   max_size=n_max + 1)))
    table = DecisionTable(tuple(cps), tuple(np.array(r, dtype=np.int8) for r in rows))
    p = Fraction(data.draw(st.integers(0, 12)), 12)
    oc = operating_characteristic(table, p)
    assert (oc.p_safe, oc.expected_samples) == _by_enumeration(table, p)


def test_designed_type_one_claim_is_exact() -> None:
    t = design("3/10", step=2, max_samples=14)
    assert type(t.type_one) is Fraction and type(t.power) is Fraction
    assert t.type_one == _by_enumeration(t.table, t.config.p0)[0] <= t.config.alpha


def test_oc_command_prints_the_exact_value() -> None:
    r = subprocess.run([sys.executable, "-m", "muexact", "oc", "--p-max", "0.1", "--true-p",
                        "0.09", "--max-samples", "60", "--json"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    table = decision_table("sprt", "1/10", max_samples=60)
    assert Fraction(out["p_safe_exact"]) == operating_characteristic(table, Fraction(9, 100)).p_safe
    assert Fraction(out["true_p"]) == Fraction(9, 100)
