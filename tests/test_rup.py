"""The forward RUP checker: solver proofs of known-UNSAT formulas pass, wrong proofs fail."""

from __future__ import annotations

import glob
import itertools

import pytest
from datapaths import SATLIB
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pysat.examples.genhard import PHP
from pysat.formula import CNF
from pysat.solvers import Solver

from muexact.exact.rup import check_refutation


def _proof(name: str, clauses: list[list[int]]) -> list[str]:
    with Solver(name=name, bootstrap_with=clauses, with_proof=True) as s:
        assert s.solve() is False
        return list(s.get_proof())


def _all_signs(n: int) -> list[list[int]]:
    return [[v if b else -v for v, b in zip(range(1, n + 1), bs, strict=True)]
            for bs in itertools.product([True, False], repeat=n)]


@pytest.mark.parametrize("holes", [2, 3, 4, 5, 6])
@pytest.mark.parametrize("solver", ["cadical195", "glucose4"])
def test_pigeonhole_proofs_check(holes: int, solver: str) -> None:
    clauses = PHP(holes).clauses
    res = check_refutation(clauses, _proof(solver, clauses))
    assert res.valid, res.reason
    assert res.lemmas_checked >= 1


@pytest.mark.parametrize("path", sorted(glob.glob(
    str(SATLIB / "uuf50-218" / "*.cnf")))[:3])
def test_uuf50_proofs_check(path: str) -> None:
    clauses = CNF(from_file=path).clauses
    assert check_refutation(clauses, _proof("cadical195", clauses)).valid


def test_hand_written_proof() -> None:
    cnf = _all_signs(3)  # every clause over 3 variables: unsatisfiable
    assert check_refutation(cnf, ["1 2 0", "1 0", "2 0", "0"]).valid
    assert not check_refutation(cnf, ["1 2 0", "1 0", "0"]).valid  # one step short
    assert check_refutation(cnf, [[1, 2], [1], [2], []]).valid  # lists work as steps too


def test_wrong_proofs_fail() -> None:
    cnf = PHP(4).clauses
    proof = _proof("cadical195", cnf)
    assert not check_refutation(cnf, ["0"]).valid  # the empty clause is not RUP here
    assert not check_refutation(cnf, []).valid
    bogus = ["1 0", *proof]  # "pigeon 1 sits in hole 1" is not implied
    res = check_refutation(cnf, bogus)
    assert not res.valid and "step 0" in res.reason
    # dropping a clause the proof needs: PHP minus one clause is satisfiable
    assert not check_refutation(cnf[1:], proof).valid
    assert not check_refutation(cnf, ["1 2"]).valid  # no terminating 0: unreadable step


def test_deleting_clauses_is_honoured() -> None:
    cnf = _all_signs(2)
    assert check_refutation(cnf, ["1 0", "0"]).valid
    # deleting [1, 2] first leaves {-1 2, 1 -2, -1 -2}: "1" is no longer RUP
    assert not check_refutation(cnf, ["d 1 2 0", "1 0", "0"]).valid


def test_empty_clause_in_formula() -> None:
    assert check_refutation([[1], []], []).valid


def _satisfiable(clauses: list[list[int]]) -> bool:
    with Solver(name="cadical195", bootstrap_with=clauses) as s:
        return bool(s.solve())


literal = st.integers(1, 5).flatmap(lambda v: st.sampled_from([v, -v]))
clause = st.lists(literal, min_size=1, max_size=3)


@settings(max_examples=150, deadline=None)
@given(st.lists(clause, min_size=1, max_size=25), st.lists(st.lists(literal, max_size=3),
                                                            max_size=12))
def test_soundness_on_random_formulas(clauses: list[list[int]], lemmas: list[list[int]]) -> None:
    """Whatever the lemmas, a formula that passes is unsatisfiable; UNSAT ones get valid proofs."""
    steps = [" ".join([*map(str, c), "0"]) for c in lemmas] + ["0"]
    if check_refutation(clauses, steps).valid:
        assert not _satisfiable(clauses)
    if not _satisfiable(clauses):
        assert check_refutation(clauses, _proof("cadical195", clauses)).valid


def test_literals_beyond_max_var_make_the_proof_invalid() -> None:
    cnf = [[1, 2], [-1, 2], [1, -2], [-1, -2]]
    assert check_refutation(cnf, ["1 0", "0"], max_var=2).valid
    for bad in (["3 0", "1 0", "0"], ["300000000 0"], ["d -3 0", "1 0", "0"], [[10**30], "0"],
                ["9" * 10_000 + " 0"]):
        res = check_refutation(cnf, bad, max_var=2)
        assert not res.valid and "beyond the 2 variables" in res.reason, bad
        assert len(res.reason) < 120
    res = check_refutation([[1, 2], [3]], ["0"], max_var=2)
    assert not res.valid and "clause 1" in res.reason
    # without a bound the table grows as before
    assert check_refutation([[3], [-3]], ["0"]).valid


def test_non_integer_tokens_are_unreadable_steps() -> None:
    cnf = [[1], [-1]]
    assert check_refutation(cnf, ["0"]).valid
    for tok in ("1_0", "+1", "1e3", "0x1", "\u0661", "1.0"):
        res = check_refutation(cnf, [f"{tok} 0", "0"])
        assert not res.valid and "not an integer" in res.reason, tok
    for step in ([True], [1.0], ["1"]):
        assert not check_refutation(cnf, [step, "0"]).valid


def test_binary_literal_codes_are_bounded() -> None:
    from muexact.exact.rup import parse_binary_drup

    nine = bytes([0xFF] * 8 + [0x7F])  # 63 bits: accepted
    assert parse_binary_drup(b"a" + nine + b"\x00")[0][1][0] == -(2**62 - 1)
    with pytest.raises(ValueError, match="longer than 9 bytes"):
        parse_binary_drup(b"a" + b"\xff" * 9 + b"\x01\x00")
    with pytest.raises(ValueError, match="longer than 9 bytes"):
        parse_binary_drup(b"a" + b"\x80" * 1_000_000 + b"\x02\x00")


def test_copies_of_a_clause_are_deleted_one_at_a_time() -> None:
    """A lemma equal to a live clause is kept as a copy: one deletion leaves the other."""
    cnf = _all_signs(2)
    assert check_refutation(cnf, ["1 2 0", "d 1 2 0", "1 0", "0"]).valid  # one copy left
    assert not check_refutation(cnf, ["1 2 0", "d 1 2 0", "d 2 1 0", "1 0", "0"]).valid
    assert not check_refutation([*cnf, [2, 1]], ["d 1 2 0", "d 1 2 0", "1 0", "0"]).valid
    assert check_refutation([*cnf, [2, 1]], ["d 1 2 0", "1 0", "0"]).valid


def _naive_refutes(clauses: list[list[int]], steps: list[tuple[bool, list[int]]]) -> bool:
    """An independent RUP checker: a multiset of clauses, unit propagation by full scans."""
    db = [sorted(set(c)) for c in clauses]

    def conflict(assume: list[int]) -> bool:
        val = set(assume)
        if any(-v in val for v in val):
            return True
        while True:
            unit = None
            for c in db:
                if any(v in val for v in c):
                    continue
                free = [v for v in c if -v not in val]
                if not free:
                    return True
                if len(free) == 1:
                    unit = free[0]
                    break
            if unit is None:
                return False
            val.add(unit)

    for dele, lits in steps:
        key = sorted(set(lits))
        if dele:
            if key in db:
                db.remove(key)
            continue
        if not conflict([-v for v in key]):
            return False
        if not key:
            return True
        db.append(key)
    return conflict([])


@settings(max_examples=200, deadline=None)
@given(st.lists(clause, min_size=1, max_size=12),
       st.lists(st.tuples(st.booleans(), st.lists(literal, max_size=3)), max_size=20))
def test_copies_and_deletions_against_a_naive_checker(
    clauses: list[list[int]], steps: list[tuple[bool, list[int]]],
) -> None:
    """What the naive checker (every deletion honoured) accepts, ours accepts (it may ignore a
    deletion of a reason, which keeps only implied clauses); what ours accepts is UNSAT."""
    steps = [(d, lits) for d, lits in steps if not any(-v in lits for v in lits)]
    steps = [*steps, (False, [])]
    # deletions of lemmas and clauses we just added repeat often: copy some steps as deletions
    steps = [*[(True, lits) for _, lits in steps[:2]], *steps]
    ours = check_refutation(clauses, steps).valid
    if _naive_refutes(clauses, steps):
        assert ours
    if ours:
        assert not _satisfiable(clauses)


def test_long_steps_and_literals_are_shortened_in_messages() -> None:
    cnf = _all_signs(2)
    long_bad = "1 " * 40 + "x 0"  # 83 characters, not a DRUP step
    reason = check_refutation(cnf, [long_bad]).reason
    assert reason.startswith("step 0: proof step '1 1 1") and "1'... has a token" in reason
    assert len(reason) < 140
    exactly = "9" * 24  # up to 24 characters a literal is shown whole, beyond it shortened
    assert f"literal {exactly} names" in check_refutation(cnf, [f"{exactly} 0"], max_var=2).reason
    longer = "9" * 25
    assert "literal 99999999999999999999... (25 characters) names" in \
        check_refutation(cnf, [f"{longer} 0"], max_var=2).reason


@pytest.mark.parametrize("step", ["1 2", "", "d", "d 1"])
def test_a_step_without_its_zero_is_unreadable(step: str) -> None:
    res = check_refutation(_all_signs(2), [step, "1 0", "0"])
    assert not res.valid and res.reason.endswith("does not end with 0")


def test_deleting_a_long_clause_is_honoured() -> None:
    """A clause of three literals (watched, not listed as binary) deleted is gone: the lemma
    that needed it is refused; kept, the same lemma passes."""
    cnf = _all_signs(3)
    assert check_refutation(cnf, ["1 2 0", "1 0", "2 0", "0"]).valid
    res = check_refutation(cnf, ["d 1 2 3 0", "1 2 0", "1 0", "2 0", "0"])
    assert not res.valid and res.reason.startswith("step 1:")


wide_literal = st.integers(1, 7).flatmap(lambda v: st.sampled_from([v, -v]))


#: found by a random search: a checker whose watch lists kept stale entries passed its last step
STALE_WATCHES = (
    [[3, 6, -1, 4], [1, 2, -6, 5], [3, -3, 6, 4], [-5, -4, 6], [6, -6, -5, -3], [1, -3, 3], [6, 1],
     [-3, 5], [1, -5], [-6, -6, -4, -1], [4, -1, 6], [-5, -5, -2, 5], [1, -4, 4], [-4, 3, -6],
     [5, 6], [-4, 6, 1], [5, -1], [3, 4], [-2, 3, 3], [1, -3, 3, -5], [-5, -1, -6, 5],
     [-6, 2, -1, 2, 2]],
    [[-1, 2, -1, -5], [3, -5], [5, -2, 6], [3]],
)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(wide_literal, min_size=1, max_size=5), min_size=1, max_size=30),
       st.lists(st.lists(wide_literal, max_size=4), max_size=25))
@example(*STALE_WATCHES)
def test_lemma_checks_agree_with_the_naive_checker(
    clauses: list[list[int]], lemmas: list[list[int]],
) -> None:
    """Without deletions RUP is one fixpoint, so the watched-literal checker and the naive one
    (full scans) must give the same verdict on every proof prefix, clauses of up to 5 literals
    moving their watches many times."""
    for k in range(len(lemmas) + 1):
        steps = [(False, lits) for lits in lemmas[:k]] + [(False, [])]
        assert check_refutation(clauses, steps).valid == _naive_refutes(clauses, steps), k
