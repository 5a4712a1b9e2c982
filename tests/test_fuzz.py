"""The fuzz campaign, kept: mutated files of every format and edge-case flag values, run through
``muexact.cli.main`` in process (a forked child per case), against the promises of the command
line (see ``tests/fuzzing.py`` for the oracle). A few hundred cases here; the long run is
``benchmarks/bench_fuzz.py --cases 10000`` (figures in docs/reliability.md)."""

from __future__ import annotations

import json
import random
import tempfile
from pathlib import Path

import fuzzing
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytestmark = pytest.mark.slow

#: examples per kind in CI (about 0.1 s each; plan and certify cases about 0.3 s)
EXAMPLES = {"grid": 50, "solution": 50, "false-claim": 60, "scene": 25, "poses": 30,
            "dimacs": 50, "cli": 90, "json-type": 60, "names": 60, "sizes": 40,
            "concurrent": 6, "startup-interrupt": 12}


@pytest.fixture(scope="module", autouse=True)
def _corpus() -> None:
    fuzzing.corpus()  # built once, before the first fork


def _check(case: fuzzing.Case) -> None:
    with tempfile.TemporaryDirectory(prefix="muexact-fuzz-") as tmp:
        out = fuzzing.run_case(case, Path(tmp) / "case")
    problems = fuzzing.judge(case, out)
    assert not problems, (
        f"{problems}\nreproducer: {json.dumps(fuzzing.reproducer(case), ensure_ascii=True)[:3000]}"
        f"\nexit {out.code}; stderr: {out.stderr[-1500:]}\n{out.escaped or ''}")


def _test(kind: str):  # type: ignore[no-untyped-def]
    @settings(max_examples=EXAMPLES[kind], deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(rnd=st.randoms(use_true_random=False))
    def test(rnd: random.Random) -> None:
        _check(fuzzing.make_case(kind, rnd))

    test.__name__ = f"test_fuzz_{kind.replace('-', '_')}"
    test.__doc__ = f"Mutated {kind} cases keep every promise of the command line."
    return test


test_fuzz_grid = _test("grid")
test_fuzz_solution = _test("solution")
test_fuzz_false_claim = _test("false-claim")
test_fuzz_scene = _test("scene")
test_fuzz_poses = _test("poses")
test_fuzz_dimacs = _test("dimacs")
test_fuzz_cli = _test("cli")
test_fuzz_json_type = _test("json-type")  # issue 21: every JSON type in every field
test_fuzz_names = _test("names")  # over-long and newline names
test_fuzz_sizes = _test("sizes")  # huge declared sizes
test_fuzz_concurrent = _test("concurrent")  # a sweep into a folder another process holds
test_fuzz_startup_interrupt = _test("startup-interrupt")  # Ctrl-C during the imports, too


def test_seed_files_are_valid() -> None:
    """The unmutated seeds are accepted (exit 0): else every mutation would test only refusal."""
    c = fuzzing.corpus()
    cases = [fuzzing.Case("seed", ["check", "inst.json", "sol.json"],
                          {"inst.json": c.grids[g], "sol.json": sol})
             for (g, _), sol in c.solutions.items()]
    cases += [fuzzing.Case("seed", ["certify", "scene.json", "poses.json",
                                    *fuzzing.CERTIFY_CHEAP],
                           {"scene.json": c.scenes[n], "poses.json": c.poses[n]})
              for n in c.poses]
    cases += [fuzzing.Case("seed", ["reduce", "f.cnf", "-o", "out.json"], {"f.cnf": d})
              for d in c.dimacs.values()]
    for case in cases:
        with tempfile.TemporaryDirectory() as tmp:
            out = fuzzing.run_case(case, Path(tmp) / "case")
        assert out.code == 0, (case.argv, out.stderr, out.escaped)


def test_the_oracle_catches_what_it_should() -> None:
    """The harness itself: a hang, a traceback, a changed input and an accepted false claim are
    each reported (checked with stand-in commands, not muexact's)."""
    case = fuzzing.Case("seed", ["check", "inst.json", "sol.json"], {"inst.json": b"x"},
                        false="p_coll")
    ok = fuzzing.Outcome(0, stderr="")
    assert "check accepted a false claim (p_coll)" in fuzzing.judge(case, ok)
    assert fuzzing.judge(case, fuzzing.Outcome(2, stderr="a\nb\n"))[0].startswith("exit 2 with 2")
    assert fuzzing.judge(case, fuzzing.Outcome(None, died="hang"))
    assert fuzzing.judge(case, fuzzing.Outcome(1, changed=["inst.json"]))
    assert fuzzing.judge(case, fuzzing.Outcome(1, escaped="Traceback...\nValueError: x"))
    assert fuzzing.judge(case, fuzzing.Outcome(3))
    assert not fuzzing.judge(case, fuzzing.Outcome(1, stderr="claims fail\nmore\n"))
    # and the runner sees a real traceback and a real changed file: an argv main cannot parse
    # exits 2 with one line, which the judge accepts
    with tempfile.TemporaryDirectory() as tmp:
        out = fuzzing.run_case(fuzzing.Case("seed", ["no-such-command"], {}), Path(tmp) / "c")
    assert out.code == 2 and len(out.stderr.strip().splitlines()) == 1
