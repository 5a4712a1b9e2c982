"""Long and absurd exact numbers through every reader and writer of this area (issue 9, item 5)."""

from __future__ import annotations

from fractions import Fraction

import pytest

from muexact import jsonio, rationals
from muexact.errors import FormatError, InputError
from muexact.exact.examples import demo_grid
from muexact.exact.gridio import dump_grid, loads_grid
from muexact.exact.solution import Solution, parse_solution

#: a probability whose numerator and denominator have 10 000 digits (str() refuses both)
LONG = Fraction(10**10_000 - 7, 10**10_000 + 3)


def test_a_ten_thousand_digit_fraction_survives_dumps_and_loads() -> None:
    text = jsonio.dumps({"p": LONG})
    assert len(text) > 20_000
    back = jsonio.fraction(jsonio.loads(text)["p"], "/p")
    assert back == LONG
    assert jsonio.probability(jsonio.loads(jsonio.dumps_pretty([LONG]))[0], "/0") == LONG


def test_a_solution_with_a_long_p_coll_round_trips() -> None:
    sol = Solution("feasible", "min-risk", ((0, 0), (1, 0)), LONG, 1, "sat", True)
    back = parse_solution(jsonio.loads(jsonio.dumps(sol.to_json())))
    assert back.p_coll == LONG and back == sol


def test_a_grid_with_a_long_p_max_round_trips() -> None:
    import dataclasses

    prob = dataclasses.replace(demo_grid(), p_max=LONG)
    assert loads_grid(dump_grid(prob)).p_max == LONG


@pytest.mark.parametrize("text", ["1e999999999", "1e-999999999", "9" * 300_000, "1/0",
                                  "1e10001", "0x10", "nan"])
def test_absurd_number_text_is_one_short_input_error(text: str) -> None:
    with pytest.raises(InputError) as info:
        jsonio.fraction(text, "/p")
    msg = str(info.value)
    assert msg.startswith("/p: ") and "\n" not in msg and len(msg) < 200


def test_long_json_integer_literals_are_refused_in_one_line() -> None:
    assert jsonio.loads("[" + "9" * 4300 + "]")[0] == 10**4300 - 1
    with pytest.raises(FormatError, match="integer literal of 5000 digits") as info:
        jsonio.loads('{"width": -' + "9" * 5000 + "}", what="x.json")
    assert str(info.value).startswith("x.json is not valid JSON")
    assert len(str(info.value)) < 200


def test_out_of_range_long_probabilities_are_named_briefly() -> None:
    with pytest.raises(InputError, match=r"probability 10000000000000000000\.\.\. \(5001 digits\)"):
        jsonio.probability("1e5000", "/p")
    with pytest.raises(InputError, match="probability -1/3 is negative"):
        jsonio.probability("-1/3", "/p")


@pytest.mark.slow
def test_brief_never_converts_a_huge_number_to_text() -> None:
    huge = 7 ** 2_000_000  # about 1.7 million digits; str() would refuse, int_to_str take long
    assert jsonio.brief(huge) == "a number of about 1690197 digits"
    assert jsonio.brief(Fraction(1, huge)) == "a number of about 1 digits over about 1690197"
    assert jsonio.brief(LONG).endswith("(10001 digits below the bar)")
    assert rationals.parse_rational(jsonio.brief(Fraction(-3, 7))) == Fraction(-3, 7)
